//! The CSV text of the cylinder commands (`dsm::scenes::cylinder::design::report`
//! and the buckling row of `dsm::scenes::cylinder::buckling`): rows of
//! hand-built reports against lines written out by hand from the documented
//! formats, and the θ-averaged profile on a coarse cylinder against what the
//! geometry gives by hand (a field linear in the height averages, over a row
//! of equal-area triangles with centroids at a third and two thirds of the
//! row, to the row's middle height).

use dsm::scenes::cylinder::design::report::{
    barriers_csv, design_row, profile_csv, rings_csv, thickness_profile, ProfileRow, DESIGN_HEADER,
    PROFILE_HEADER, RINGS_HEADER,
};
use dsm::scenes::cylinder::design::{Barrier, DesignRow, RingState};
use dsm::scenes::cylinder::label::Label;
use dsm::scenes::cylinder::states::State;
use dsm::scenes::cylinder::{Cylinder, CylinderScene};

fn row(intermediate: Option<(f64, String)>, probe_z: Option<f64>) -> DesignRow {
    DesignRow {
        design: "designed".into(),
        mass_ratio: 1.01,
        beta: 0.25,
        from: "0".into(),
        to: "1x1".into(),
        from_energy_r: 0.0,
        barrier: Barrier {
            from_energy_r: 0.0,
            to_energy_r: -0.5,
            string_barrier_r: 1.5,
            barrier_r: 1.25,
            saddle_energy_r: Some(1.25),
            saddle: None,
            refined: true,
            descends_to: Some((0.0, -0.5)),
            path: Vec::new(),
            path_energy_r: Vec::new(),
            intermediate,
            outcome: "saddle".into(),
            seconds: 12.34,
        },
        change_percent: 12.5,
        probe_z,
        lowest: true,
        thickness: Vec::new(),
    }
}

#[test]
fn barrier_rows_by_hand() {
    assert_eq!(DESIGN_HEADER.split(',').count(), 20);
    let r = row(None, Some(0.4));
    assert_eq!(
        design_row(&r, (40, 21)),
        "designed,1.01000000,0.250000,1.25000000,12.500,40x21,0,1x1,0.00000000,1.50000000,\
1.25000000,1,saddle,0.00000000,-0.50000000,12.3,0.4,1,,"
    );
    let mut s = row(Some((0.75, "1x2".into())), None);
    s.barrier.saddle_energy_r = None;
    s.barrier.descends_to = None;
    s.barrier.refined = false;
    s.lowest = false;
    assert_eq!(
        design_row(&s, (40, 21)),
        "designed,1.01000000,0.250000,1.25000000,12.500,40x21,0,1x1,0.00000000,1.50000000,\
,0,saddle,,,12.3,,0,0.75000000,1x2"
    );
    let text = barriers_csv(&[r.clone(), s.clone()], (40, 21));
    assert_eq!(
        text,
        format!(
            "{DESIGN_HEADER}\n{}\n{}\n",
            design_row(&r, (40, 21)),
            design_row(&s, (40, 21))
        )
    );
    assert_eq!(barriers_csv(&[], (1, 1)), format!("{DESIGN_HEADER}\n"));
}

#[test]
fn ring_rows_by_hand() {
    let ring = RingState {
        seeded: 8,
        state: State {
            x: Vec::new(),
            energy_r: 3.25,
            w: Vec::new(),
            label: Label {
                text: "1x8".into(),
                rows: 1,
                dimples: 8,
                per_row: vec![8],
                found: Vec::new(),
            },
            negative: 0,
            lowest: 0.1,
            converged: true,
        },
    };
    assert_eq!(
        rings_csv(&[ring]),
        format!("{RINGS_HEADER}\n8,1x8,3.25000000,0\n")
    );
}

#[test]
fn profile_rows_by_hand() {
    let p = [ProfileRow {
        row: 3,
        z_over_l0: 0.125,
        delta_w_mean: 2.5,
        t_over_t0: 1.5,
    }];
    assert_eq!(
        profile_csv(&p),
        format!("{PROFILE_HEADER}\n3,0.125000,2.50000000e0,1.50000000\n")
    );
}

fn coarse() -> Cylinder {
    CylinderScene {
        aspect: 0.3,
        resolution: 2.0,
        ..Default::default()
    }
    .build()
    .unwrap()
}

/// `Δw_e` = centroid height: its row average is the row's middle height
/// `(row + ½) L0 / rows`; a uniform `1.5 t0` gives `t/t0 = 1.5` on every row.
#[test]
fn profile_of_a_linear_field() {
    let cyl = coarse();
    let p = &cyl.mesh.points;
    let zc: Vec<f64> = cyl
        .mesh
        .triangles
        .iter()
        .map(|t| t.iter().map(|&n| p[n][2]).sum::<f64>() / 3.0)
        .collect();
    let t = vec![1.5 * cyl.thickness; zc.len()];
    let prof = thickness_profile(&cyl, &zc, &t).unwrap();
    let rows = cyl.n_along - 1;
    let length = cyl.scene.length();
    assert_eq!(prof.len(), rows);
    for (k, r) in prof.iter().enumerate() {
        let mid = (k as f64 + 0.5) / rows as f64;
        assert_eq!(r.row, k);
        assert!((r.z_over_l0 - mid).abs() < 1e-12, "{r:?}");
        assert!(
            (r.delta_w_mean - mid * length).abs() < 1e-9 * length,
            "{r:?} against {}",
            mid * length
        );
        assert!((r.t_over_t0 - 1.5).abs() < 1e-12, "{r:?}");
    }
    assert!(thickness_profile(&cyl, &zc, &t[1..]).is_err());
    assert!(thickness_profile(&cyl, &zc[1..], &t).is_err());
}

/// The `dsm cylinder buckling` row: A0 and R0/t as given, λ with 8 decimals.
#[test]
fn buckling_row_by_hand() {
    use dsm::scenes::cylinder::buckling::{BucklingReport, BUCKLING_HEADER};
    let r = BucklingReport {
        aspect: 0.8,
        rt: 247.0,
        nodes: 1234,
        critical_lambda: 0.9985,
        bracket: 1e-5,
        classical_lambda: 0.99766,
        samples: Vec::new(),
    };
    assert_eq!(
        BUCKLING_HEADER,
        "aspect,rt,nodes,critical_lambda,classical_lambda"
    );
    assert_eq!(r.csv_row(), "0.8,247,1234,0.99850000,0.99766000");
}

//! Thickness design of the cylinder (thesis §3.4.5–3.4.6,
//! `dsm::scenes::cylinder::design`): the mass constraint, the biasing
//! amplitude, the thickness → network mapping and the energy-density split.
//! All on a coarse short cylinder (seconds); no barrier runs.

use dsm::scenes::cylinder::design::{
    self, buckling_field, element_parameters, energy_density, ring_seed, row_average,
    stabilising_field,
};
use dsm::scenes::cylinder::{label, states, Cylinder, CylinderScene, NU};

fn coarse() -> Cylinder {
    CylinderScene {
        aspect: 0.3,
        resolution: 2.0,
        ..Default::default()
    }
    .build()
    .unwrap()
}

/// Σ A_e t_e with the areas computed here from the mesh (Heron's formula,
/// independent of the library's cross-product areas).
fn direct_mass(cyl: &Cylinder, t: &[f64]) -> f64 {
    let p = &cyl.mesh.points;
    let d = |a: usize, b: usize| {
        ((p[a][0] - p[b][0]).powi(2) + (p[a][1] - p[b][1]).powi(2) + (p[a][2] - p[b][2]).powi(2))
            .sqrt()
    };
    cyl.mesh
        .triangles
        .iter()
        .zip(t)
        .map(|(tri, &tk)| {
            let (a, b, c) = (d(tri[0], tri[1]), d(tri[1], tri[2]), d(tri[2], tri[0]));
            let s = 0.5 * (a + b + c);
            tk * (s * (s - a) * (s - b) * (s - c)).sqrt()
        })
        .sum()
}

/// A non-trivial state: the unbuckled state plus a ring of five dimples (not relaxed).
fn dimpled(cyl: &Cylinder) -> (Vec<f64>, Vec<f64>) {
    let unb = cyl.unbuckled().unwrap().x;
    let t = cyl.thickness;
    let y = ring_seed(
        cyl,
        &unb,
        5,
        0.5 * cyl.scene.length(),
        0.3,
        3.0 * t,
        0.08 * cyl.scene.radius,
    )
    .unwrap();
    (unb, y)
}

#[test]
fn mass_constraints_of_both_designs() {
    let cyl = coarse();
    let t0 = cyl.thickness;
    let ntri = cyl.mesh.triangles.len();
    let m0 = direct_mass(&cyl, &vec![t0; ntri]);
    let (unb, y) = dimpled(&cyl);
    let w1 = energy_density(&cyl, &y).unwrap();
    let w0 = energy_density(&cyl, &unb).unwrap();
    let dw: Vec<f64> = w1.iter().zip(&w0).map(|(a, b)| a - b).collect();
    // buckling design: +1% and +3% mass
    for m in [0.01, 0.03] {
        let t = buckling_field(&cyl, &dw, m, false).unwrap();
        let rel = direct_mass(&cyl, &t) / m0 - (1.0 + m);
        assert!(rel.abs() < 1e-12, "buckling design mass off by {rel:e}");
        assert!((design::mass(&cyl, &t).unwrap() / m0 - (1.0 + m)).abs() < 1e-12);
        // θ-averaged: one thickness per row of triangles
        let rows = design::triangle_rows(&cyl);
        for (k, &r) in rows.iter().enumerate() {
            let first = rows.iter().position(|&q| q == r).unwrap();
            assert!((t[k] - t[first]).abs() <= 1e-14 * t0);
        }
        // thicker where the energy rose: the largest row change gets the largest thickness
        let kmax = (0..ntri)
            .max_by(|&a, &b| {
                row_average(&cyl, &dw).unwrap()[a].total_cmp(&row_average(&cyl, &dw).unwrap()[b])
            })
            .unwrap();
        assert!(t.iter().all(|&v| v <= t[kmax] * (1.0 + 1e-14)));
        // the positive-part reading: same mass, no triangle thinner than t0
        let tp = buckling_field(&cyl, &dw, m, true).unwrap();
        let rel = direct_mass(&cyl, &tp) / m0 - (1.0 + m);
        assert!(
            rel.abs() < 1e-12,
            "positive-part design mass off by {rel:e}"
        );
        assert!(tp.iter().all(|&v| v >= t0 * (1.0 - 1e-14)));
    }
    // stabilising design: mass unchanged at every β
    for beta in [0.0, 0.05, 0.2, 1.0] {
        let t = stabilising_field(&cyl, &w1, beta).unwrap();
        let rel = direct_mass(&cyl, &t) / m0 - 1.0;
        assert!(rel.abs() < 1e-12, "stabilising design mass off by {rel:e}");
    }
    // the uniform thickening
    let u = design::uniform_field(&cyl, 0.01);
    assert!((direct_mass(&cyl, &u) / m0 - 1.01).abs() < 1e-12);
}

#[test]
fn biasing_amplitude_is_tmax_over_tmin_minus_one() {
    let cyl = coarse();
    let (_, y) = dimpled(&cyl);
    let w = energy_density(&cyl, &y).unwrap();
    for beta in [0.0, 0.05, 0.1, 0.2] {
        let t = stabilising_field(&cyl, &w, beta).unwrap();
        let (lo, hi) = t
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        assert!(
            (hi / lo - 1.0 - beta).abs() < 1e-12,
            "beta {beta}: {}",
            hi / lo - 1.0
        );
        assert!((design::biasing_amplitude(&t).unwrap() - beta).abs() < 1e-12);
        // thinnest where the density is largest, thickest where it is smallest
        let kmax = (0..w.len()).max_by(|&a, &b| w[a].total_cmp(&w[b])).unwrap();
        let kmin = (0..w.len()).min_by(|&a, &b| w[a].total_cmp(&w[b])).unwrap();
        assert_eq!(t[kmax], lo);
        assert_eq!(t[kmin], hi);
    }
    assert!(stabilising_field(&cyl, &w, -0.1).is_err());
    // an empty field, or one with a thickness that is not finite and positive
    for bad in [
        vec![],
        vec![1.0, 0.0],
        vec![1.0, -2.0],
        vec![1.0, f64::NAN],
        vec![f64::INFINITY],
    ] {
        let e = design::biasing_amplitude(&bad).unwrap_err();
        assert_eq!(e.status, dsm::Status::InvalidArgument, "{bad:?}: {e}");
    }
    assert!(stabilising_field(&cyl, &w[1..], 0.1).is_err());
}

#[test]
fn element_parameters_match_the_closed_form() {
    let cyl = coarse();
    let t0 = cyl.thickness;
    let y = cyl.scene.young;
    let ntri = cyl.mesh.triangles.len();
    // uniform field: the scene's own S = Y t and B = Y t³ / (12 (1 − ν²)) (built through ShellMaterial)
    let (s, b) = element_parameters(&cyl, &vec![t0; ntri]).unwrap();
    let s_closed = y * t0;
    let b_closed = y * t0.powi(3) / (12.0 * (1.0 - NU * NU));
    for (k, (&si, &li)) in s.iter().zip(&cyl.legacy.arrays.s).enumerate() {
        assert!(
            (si - li).abs() <= 1e-12 * li,
            "bond {k}: {si} vs scene {li}"
        );
        assert!((si - s_closed).abs() <= 1e-12 * s_closed);
    }
    for (k, (&bi, &li)) in b.iter().zip(&cyl.legacy.arrays.b).enumerate() {
        assert!(
            (bi - li).abs() <= 1e-12 * li,
            "dihedral {k}: {bi} vs scene {li}"
        );
        assert!((bi - b_closed).abs() <= 1e-12 * b_closed);
    }
    // and kb of the scene (the unit of E_r) is 2B/√3 of that B
    assert!((cyl.kb - 2.0 * b_closed / 3f64.sqrt()).abs() <= 1e-12 * cyl.kb);

    // a varying field: each element's mean thickness by brute-force search of its triangles
    let t: Vec<f64> = (0..ntri)
        .map(|k| t0 * (1.0 + 0.3 * ((k as f64) * 0.7).sin()))
        .collect();
    let (s, b) = element_parameters(&cyl, &t).unwrap();
    let mean_over = |i: usize, j: usize| {
        let tris: Vec<usize> = (0..ntri)
            .filter(|&k| {
                let tri = cyl.mesh.triangles[k];
                tri.contains(&i) && tri.contains(&j)
            })
            .collect();
        assert!(!tris.is_empty() && tris.len() <= 2);
        tris.iter().map(|&k| t[k]).sum::<f64>() / tris.len() as f64
    };
    for row in cyl.legacy.bond_rows() {
        let tb = mean_over(row[0] as usize - 1, row[1] as usize - 1);
        let k = row[2] as usize - 1;
        assert!((s[k] - y * tb).abs() <= 1e-12 * s[k]);
    }
    for row in cyl.legacy.dihedral_rows() {
        let th = mean_over(row[1] as usize - 1, row[2] as usize - 1);
        let k = row[4] as usize - 1;
        let closed = y * th.powi(3) / (12.0 * (1.0 - NU * NU));
        assert!((b[k] - closed).abs() <= 1e-12 * closed);
    }
    // bad fields are errors, not panics
    assert!(element_parameters(&cyl, &t[1..]).is_err());
    let mut neg = t.clone();
    neg[3] = -1.0;
    assert!(element_parameters(&cyl, &neg).is_err());
    neg[3] = f64::NAN;
    assert!(element_parameters(&cyl, &neg).is_err());
}

#[test]
fn uniform_thickening_scales_membrane_and_bending_energy() {
    // Model built from a uniform 1.01 t0 field: at any state, the energy is
    // 1.01 × the bonds' energy + 1.01³ × the hinges' energy of the original
    // shell (S ∝ t, B ∝ t³), split by term with the io density helper.
    let mut cyl = coarse();
    let (_, y) = dimpled(&cyl);
    let x = cyl.expand(&y).unwrap();
    let terms = dsm::io::vtk::energy_density_by_term(
        cyl.problem().model(),
        &cyl.mesh.triangles,
        &cyl.legacy.coordinates,
        &x,
    )
    .unwrap();
    let area = design::triangle_areas(&cyl);
    let by: Vec<(&str, f64)> = terms
        .iter()
        .map(|(n, d)| (*n, d.iter().zip(&area).map(|(a, b)| a * b).sum()))
        .collect();
    let bond = by.iter().find(|(n, _)| *n == "bond").unwrap().1;
    let bend = by.iter().find(|(n, _)| *n == "dihedral").unwrap().1;
    let e0 = cyl.problem().elastic_energy(&y).unwrap();
    assert!((bond + bend - e0).abs() < 1e-10 * e0);
    let uniform = design::uniform_field(&cyl, 0.01);
    design::apply_thickness(&mut cyl, Some(&uniform)).unwrap();
    let e1 = cyl.problem().elastic_energy(&y).unwrap();
    let expect = 1.01 * bond + 1.01f64.powi(3) * bend;
    assert!((e1 - expect).abs() < 1e-10 * expect, "{e1} vs {expect}");
    design::apply_thickness(&mut cyl, None).unwrap();
    assert!((cyl.problem().elastic_energy(&y).unwrap() - e0).abs() < 1e-12 * e0);
}

#[test]
fn energy_density_split_conserves_the_energy() {
    let mut cyl = coarse();
    let (unb, y) = dimpled(&cyl);
    let area = design::triangle_areas(&cyl);
    let t0 = cyl.thickness;
    let ntri = area.len();
    let varying: Vec<f64> = (0..ntri)
        .map(|k| t0 * (1.0 + 0.2 * ((k as f64) * 0.37).cos()))
        .collect();
    for field in [None, Some(varying)] {
        design::apply_thickness(&mut cyl, field.as_deref()).unwrap();
        for state in [&unb, &y] {
            let w = energy_density(&cyl, state).unwrap();
            let total: f64 = w.iter().zip(&area).map(|(a, b)| a * b).sum();
            let e = cyl.problem().elastic_energy(state).unwrap();
            assert!((total - e).abs() < 1e-10 * e, "Σ A w = {total}, E = {e}");
        }
    }
}

#[test]
fn row_average_keeps_row_integrals() {
    let cyl = coarse();
    let area = design::triangle_areas(&cyl);
    let v: Vec<f64> = (0..area.len()).map(|k| ((k * 7919) % 13) as f64).collect();
    let avg = row_average(&cyl, &v).unwrap();
    let rows = design::triangle_rows(&cyl);
    assert_eq!(*rows.iter().max().unwrap(), cyl.n_along - 2);
    for r in 0..cyl.n_along - 1 {
        let (mut a, mut b, mut n) = (0.0, 0.0, 0);
        for k in 0..v.len() {
            if rows[k] == r {
                a += area[k] * v[k];
                b += area[k] * avg[k];
                n += 1;
            }
        }
        // every row holds 2 n_around triangles of the staggered tube
        assert_eq!(n, 2 * cyl.n_around);
        assert!((a - b).abs() < 1e-10 * a.abs().max(1.0));
    }
}

#[test]
fn ring_seed_has_the_seeded_dimples() {
    let cyl = coarse();
    let unb = cyl.unbuckled().unwrap().x;
    for n in [3, 5] {
        let y = ring_seed(
            &cyl,
            &unb,
            n,
            0.5 * cyl.scene.length(),
            0.0,
            4.0 * cyl.thickness,
            0.12 * cyl.scene.radius,
        )
        .unwrap();
        let w = cyl.radial_displacement(&y).unwrap();
        let l = label::label(&cyl.lattice(), &w, &states::label_options(&cyl));
        assert_eq!(l.text, format!("1x{n}"));
    }
    assert!(ring_seed(&cyl, &unb, 0, 1.0, 0.0, 1.0, 1.0).is_err());
    assert!(ring_seed(&cyl, &unb, 3, 1.0, 0.0, 1.0, 0.0).is_err());
}

#[test]
fn buckling_field_rejects_bad_inputs() {
    let cyl = coarse();
    let n = cyl.mesh.triangles.len();
    // a change with no positive integral cannot be thickened in proportion
    assert!(buckling_field(&cyl, &vec![-1.0; n], 0.01, false).is_err());
    assert!(buckling_field(&cyl, &vec![-1.0; n], 0.01, true).is_err());
    assert!(buckling_field(&cyl, &vec![1.0; n], 0.0, false).is_err());
    assert!(buckling_field(&cyl, &vec![1.0; n], f64::NAN, false).is_err());
    assert!(buckling_field(&cyl, &vec![1.0; n - 1], 0.01, false).is_err());
    // a constant change gives the uniform thickening
    let t = buckling_field(&cyl, &vec![2.0; n], 0.01, false).unwrap();
    assert!(t
        .iter()
        .all(|&v| (v - 1.01 * cyl.thickness).abs() < 1e-12 * cyl.thickness));
}

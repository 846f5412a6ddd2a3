//! The legacy topology builder: rest state, node order, types, and rejected meshes.

use dsm::mesh::{cylinder, rectangle_equilateral, spherical_cap, TriMesh};
use dsm::topology::{build_legacy, BuildOptions, LegacyModel, Orientation};
use faer::{Mat, Side};

fn build(mesh: &TriMesh, opts: &BuildOptions) -> dsm::Result<LegacyModel> {
    build_legacy(&mesh.points, &mesh.triangles, 2.0, 0.5, opts)
}

/// A flat sheet with every node jittered in and out of plane (irregular, curved rest shape).
fn jittered_sheet() -> TriMesh {
    rectangle_equilateral(5, 4, 1.0).map_points(|[x, y, z]| {
        [
            x + 0.13 * (3.1 * x + 1.7 * y).sin(),
            y + 0.11 * (2.3 * x - 0.7 * y).cos(),
            z + 0.2 * (1.3 * x * y).sin(),
        ]
    })
}

/// Rest state: energy and gradient vanish (oracle: the construction r = r0,
/// phi - phi0 = pi), and the Hessian is PSD with exactly the 6 rigid-body zero
/// modes of a free body (oracle: invariance under translations and rotations).
#[test]
fn rest_state_is_a_minimum_with_six_zero_modes() {
    let meshes = [
        ("spherical cap", spherical_cap(3, 2.0, 0.6)),
        ("jittered sheet", jittered_sheet()),
        ("cylinder", cylinder(8, 4, 1.0, 1.2)),
        ("flat sheet", rectangle_equilateral(4, 4, 1.0)),
    ];
    for (name, mesh) in meshes {
        let legacy = build(&mesh, &BuildOptions::default()).unwrap();
        let model = legacy.to_model().unwrap();
        let x = &legacy.coordinates;
        let n = model.ndof();
        let mut g = vec![0.0; n];
        let e = model.energy_gradient(x, &mut g).unwrap();
        let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(e.abs() < 1e-12, "{name}: rest energy {e}");
        assert!(gmax < 1e-12, "{name}: rest gradient {gmax}");
        let mut h = vec![0.0; n * n];
        model.hessian_dense(x, &mut h).unwrap();
        let m = Mat::from_fn(n, n, |i, j| h[i + n * j]);
        let ev = m.self_adjoint_eigenvalues(Side::Lower).unwrap();
        let top = ev[n - 1];
        let zero = ev.iter().filter(|v| v.abs() < 1e-9 * top).count();
        assert_eq!(zero, 6, "{name}: eigenvalues {:?}", &ev[..8]);
        assert!(ev[0] > -1e-9 * top, "{name}: negative eigenvalue {}", ev[0]);
        assert!(
            ev[6] > 1e-6 * top,
            "{name}: 7th eigenvalue {} too small",
            ev[6]
        );
    }
}

/// Counts: one bond per edge, one dihedral per interior edge. Oracle: Euler's
/// formula for the equilateral sheet (E = V + F - 1 for a disc) and the
/// boundary length 2 (nx + ny) of the generator.
#[test]
fn counts_match_euler_and_wings_are_opposite() {
    let (nx, ny) = (5usize, 3usize);
    let mesh = rectangle_equilateral(nx, ny, 1.0);
    let legacy = build(&mesh, &BuildOptions::default()).unwrap();
    let v = mesh.nnode();
    let f = mesh.triangles.len();
    assert_eq!(legacy.arrays.blist_rows, v + f - 1);
    assert_eq!(legacy.arrays.dlist_rows, v + f - 1 - 2 * (nx + ny));
    for d in legacy.dihedral_rows() {
        // the wings are not on the shared edge and the four nodes are distinct
        let mut ids = d[..4].to_vec();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), 4, "{d:?}");
        // flat rest: phi0 = 0 (phi = pi on a flat hinge in kernel order)
        assert!(legacy.arrays.phi0[d[4] as usize - 1].abs() < 1e-12);
    }
    for bnd in legacy.bond_rows() {
        assert!(1 <= bnd[0] && bnd[0] < bnd[1] && bnd[1] as usize <= v);
    }
}

/// Type merging: an equilateral sheet has one rest length and one (flat) phi0;
/// with tolerances all bonds share one type and the rest state is still exact.
#[test]
fn merging_types_on_an_equilateral_sheet() {
    let mesh = rectangle_equilateral(4, 4, 0.5);
    let opts = BuildOptions {
        r0_tolerance: Some(1e-9),
        phi0_tolerance: Some(1e-9),
        ..Default::default()
    };
    let legacy = build(&mesh, &opts).unwrap();
    assert_eq!(legacy.arrays.r0.len(), 1);
    assert_eq!(legacy.arrays.phi0.len(), 1);
    assert!((legacy.arrays.r0[0] - 0.5).abs() < 1e-12);
    let model = legacy.to_model().unwrap();
    assert!(model.energy(&legacy.coordinates).unwrap().abs() < 1e-14);
    // the regular (right-triangle) mesh has two lengths: a and a sqrt(2)
    let reg = dsm::mesh::rectangle_regular(3, 3, 3.0, 3.0);
    let legacy = build(&reg, &opts).unwrap();
    assert_eq!(legacy.arrays.r0.len(), 2);
    assert!((legacy.arrays.r0[1] - 2f64.sqrt()).abs() < 1e-12);
}

fn two_triangles() -> TriMesh {
    TriMesh {
        points: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.2],
        ],
        triangles: vec![[0, 1, 2], [1, 3, 2]],
    }
}

fn err(mesh: &TriMesh, opts: &BuildOptions) -> String {
    let e = build(mesh, opts).unwrap_err();
    assert_eq!(e.status, dsm::Status::InvalidArgument);
    e.message
}

#[test]
fn rejects_bad_meshes_naming_the_triangle() {
    let d = BuildOptions::default();
    let mut m = two_triangles();
    m.triangles.push([2, 1, 0]);
    assert!(err(&m, &d).contains("triangle 3 = [3, 2, 1] duplicates triangle 1"));

    let mut m = two_triangles();
    m.points.push([0.5, -1.0, 0.3]);
    m.points.push([0.5, 0.5, 1.0]);
    m.triangles.push([0, 4, 1]);
    m.triangles.push([0, 1, 5]); // third triangle on edge 1-2
    let msg = err(&m, &d);
    assert!(
        msg.contains("triangle 4 makes edge 1-2 non-manifold"),
        "{msg}"
    );

    let mut m = two_triangles();
    m.points.push([2.0, 0.0, 0.0]); // collinear with nodes 1, 2
    m.triangles.push([0, 1, 4]);
    let msg = err(&m, &d);
    assert!(
        msg.contains("triangle 3 = [1, 2, 5] is degenerate"),
        "{msg}"
    );

    let mut m = two_triangles();
    m.triangles[1] = [1, 2, 3];
    let msg = err(&m, &d);
    assert!(
        msg.contains("triangles 1 and 2 are oriented inconsistently"),
        "{msg}"
    );

    let mut m = two_triangles();
    m.triangles[1] = [1, 3, 7];
    assert!(err(&m, &d).contains("triangle 2 names node 8 but the mesh has 4 nodes"));

    let mut m = two_triangles();
    m.points[3][2] = f64::NAN;
    assert_eq!(build(&m, &d).unwrap_err().status, dsm::Status::NonFinite);
}

/// Re-orientation flips exactly the triangles that disagree with the first one,
/// and yields the same model as the consistently oriented mesh.
#[test]
fn reorient_recovers_the_consistent_mesh() {
    let mesh = spherical_cap(2, 1.5, 0.5);
    let reference = build(&mesh, &BuildOptions::default()).unwrap();
    let mut bad = mesh.clone();
    let flips = [3usize, 4, 10];
    for &t in &flips {
        bad.triangles[t].swap(0, 1);
    }
    let opts = BuildOptions {
        orientation: Orientation::Reorient,
        ..Default::default()
    };
    assert!(build(&bad, &BuildOptions::default()).is_err());
    let fixed = build(&bad, &opts).unwrap();
    assert_eq!(fixed.flipped, flips.len());
    assert_eq!(fixed.arrays.blist, reference.arrays.blist);
    assert_eq!(fixed.arrays.dlist_rows, reference.arrays.dlist_rows);
    let model = fixed.to_model().unwrap();
    assert!(model.energy(&fixed.coordinates).unwrap().abs() < 1e-12);
}

/// A Möbius strip cannot be oriented: the re-orienting builder says so.
#[test]
fn mobius_strip_is_not_orientable() {
    let n = 12;
    let mut points = Vec::new();
    for k in 0..n {
        let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        for s in [-0.3, 0.3] {
            let (c, sn) = ((t / 2.0).cos(), (t / 2.0).sin());
            points.push([(1.0 + s * c) * t.cos(), (1.0 + s * c) * t.sin(), s * sn]);
        }
    }
    let mut triangles = Vec::new();
    for k in 0..n {
        let (a, b) = (2 * k, 2 * k + 1);
        let (c, d) = if k + 1 < n {
            (2 * k + 2, 2 * k + 3)
        } else {
            (1, 0)
        };
        triangles.push([a, c, b]);
        triangles.push([b, c, d]);
    }
    let mesh = TriMesh { points, triangles };
    let opts = BuildOptions {
        orientation: Orientation::Reorient,
        ..Default::default()
    };
    let msg = build(&mesh, &opts).unwrap_err().message;
    assert!(msg.contains("not orientable"), "{msg}");
}

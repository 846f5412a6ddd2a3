//! The scene layer: fixed DOFs, loads, indenter, reduced derivatives.
//! Oracles: central finite differences, hyper-dual numbers, closed-form force law.

mod common;
use common::network_cap;

use std::sync::Arc;

use dsm::mesh::spherical_cap;
use dsm::problem::{boundary_nodes, Indenter, Problem};
use dsm::solve::{lbfgs, Objective, StopCriteria};
use dsm::Status;
use nalgebra::Vector3;

/// A small network cap (R = 10, α = 0.5, 3 rings: 37 nodes), edge kept in z = 0, apex fixed in x–y.
fn cap_problem() -> Problem {
    network_cap(3, 1.0).0
}

fn apex_of(p: &Problem) -> usize {
    let x = p.reference();
    (0..x.len() / 3)
        .find(|&i| x[3 * i] == 0.0 && x[3 * i + 1] == 0.0)
        .unwrap()
}

#[test]
fn fixed_dofs_never_move_and_count_is_right() {
    let mut p = cap_problem();
    let nb = boundary_nodes(&spherical_cap(3, 10.0, 0.5).triangles).len();
    assert_eq!(nb, 18); // 6 rings-of-3 hexagon perimeter: 6 * 3 nodes
    assert_eq!(p.dim(), 3 * 37 - nb - 2);
    let apex = apex_of(&p);
    p.add_point_force(apex, [0.0, 0.0, -5.0]).unwrap();
    let y0 = p.reference_free();
    let r = lbfgs::minimize(
        &p,
        &y0,
        &lbfgs::LbfgsOptions {
            stop: StopCriteria::grad_max(1e-9),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r.converged(), "{:?}", r.reason);
    let x = p.expand(&r.x).unwrap();
    let x0 = p.reference();
    let mut moved = 0;
    for i in 0..x.len() {
        if p.is_fixed(i / 3, i % 3) {
            assert_eq!(x[i], x0[i], "fixed DOF {i} moved");
        } else if (x[i] - x0[i]).abs() > 1e-6 {
            moved += 1;
        }
    }
    assert!(moved > 10, "the load should deform the cap");
    // the apex went down under a downward load
    assert!(x[3 * apex + 2] < x0[3 * apex + 2]);
}

fn fd_gradient_check(p: &Problem, y: &[f64]) {
    let mut g = vec![0.0; p.dim()];
    p.value_gradient(y, &mut g).unwrap();
    let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let h = 1e-6;
    for k in 0..p.dim() {
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[k] += h;
        ym[k] -= h;
        let fd = (p.value(&yp).unwrap() - p.value(&ym).unwrap()) / (2.0 * h);
        assert!(
            (fd - g[k]).abs() <= 1e-6 * gmax.max(1.0),
            "dof {k}: fd {fd} vs {}",
            g[k]
        );
    }
}

/// A deformed state: the reference with a smooth perturbation.
fn perturbed(p: &Problem) -> Vec<f64> {
    p.reference_free()
        .iter()
        .enumerate()
        .map(|(i, v)| v + 0.05 * ((i as f64) * 1.3).sin())
        .collect()
}

#[test]
fn gradient_with_loads_and_indenter_matches_finite_differences() {
    let mut p = cap_problem();
    let apex = apex_of(&p);
    p.add_point_force(apex, [0.3, -0.2, -5.0]).unwrap();
    let edge: Vec<usize> = boundary_nodes(&spherical_cap(3, 10.0, 0.5).triangles);
    p.add_line_force(&edge[..4], [0.0, 1.0, 0.5]).unwrap();
    let z_apex = p.reference()[3 * apex + 2];
    // an indenter overlapping the apex region
    p.set_indenter(Some(
        Indenter::new([0.1, 0.0, z_apex + 2.0], 3.0, 50.0).unwrap(),
    ));
    let y = perturbed(&p);
    fd_gradient_check(&p, &y);
    // the indenter pushes (net force on the shell points down, away from the centre above)
    assert!(p.indenter_force(&y).unwrap()[2] < 0.0);
}

#[test]
fn reduced_hessian_matches_differences_and_hvp() {
    let mut p = cap_problem();
    let apex = apex_of(&p);
    let z_apex = p.reference()[3 * apex + 2];
    p.set_indenter(Some(
        Indenter::new([0.0, 0.2, z_apex + 2.0], 3.0, 50.0).unwrap(),
    ));
    let y = perturbed(&p);
    let n = p.dim();
    let h = p.hessian(&y).unwrap();
    let dense = h.to_dense();
    let hmax = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .fold(0.0f64, |m, (i, j)| m.max(dense[(i, j)].abs()));
    let eps = 1e-6;
    let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
    let mut hv = vec![0.0; n];
    let mut e = vec![0.0; n];
    for j in 0..n {
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[j] += eps;
        ym[j] -= eps;
        p.value_gradient(&yp, &mut gp).unwrap();
        p.value_gradient(&ym, &mut gm).unwrap();
        e[j] = 1.0;
        p.hvp(&y, &e, &mut hv).unwrap();
        e[j] = 0.0;
        for i in 0..n {
            let fd = (gp[i] - gm[i]) / (2.0 * eps);
            assert!(
                (fd - dense[(i, j)]).abs() <= 1e-6 * hmax,
                "H[{i},{j}] = {} vs fd {fd}",
                dense[(i, j)]
            );
            assert!(
                (hv[i] - dense[(i, j)]).abs() <= 1e-12 * hmax,
                "hvp vs H at [{i},{j}]"
            );
        }
    }
}

#[test]
fn indenter_closed_form_matches_hyper_dual_and_force_law() {
    let ind = Indenter::new([0.1, -0.2, 0.3], 1.5, 10000.0).unwrap();
    for x in [
        Vector3::new(0.5, 0.4, -0.6),
        Vector3::new(0.2, -0.1, 1.2),
        Vector3::new(1.0, 0.0, 0.0),
    ] {
        let (e, g, h) = ind.node_energy_gradient_hessian(&x);
        let (ed, gd, hd) = num_dual::hessian(
            |v: nalgebra::SVector<num_dual::Dual2SVec64<3>, 3>| {
                ind.node_energy_generic(&[v[0], v[1], v[2]])
            },
            &x,
        );
        assert!((e - ed).abs() <= 1e-13 * e.abs());
        assert!((g - gd).norm() <= 1e-12 * g.norm());
        assert!((h - hd).norm() <= 1e-12 * h.norm());
        // force law of LAMMPS fix indent: |F| = K (r - r0)^2, radially outward
        let d = x - Vector3::new(0.1, -0.2, 0.3);
        let r = d.norm();
        assert!(r < 1.5);
        let f = -g;
        assert!((f.norm() - 10000.0 * (r - 1.5).powi(2)).abs() <= 1e-10 * f.norm());
        assert!(f.dot(&d) > 0.0);
        // FD of the energy
        for k in 0..3 {
            let mut xp = x;
            let mut xm = x;
            xp[k] += 1e-6;
            xm[k] -= 1e-6;
            let fd = (ind.node_energy(&xp) - ind.node_energy(&xm)) / 2e-6;
            assert!((fd - g[k]).abs() <= 1e-6 * g.norm());
        }
    }
    // outside: nothing
    let (e, g, _) = ind.node_energy_gradient_hessian(&Vector3::new(3.0, 0.0, 0.0));
    assert_eq!((e, g.norm()), (0.0, 0.0));
}

#[test]
fn bad_input_is_a_clear_error() {
    let mut p = cap_problem();
    assert_eq!(
        p.fix_dof(1000, 0).unwrap_err().status,
        Status::InvalidArgument
    );
    assert_eq!(p.fix_dof(0, 3).unwrap_err().status, Status::InvalidArgument);
    assert_eq!(
        p.expand(&[0.0; 3]).unwrap_err().status,
        Status::ShapeMismatch
    );
    let mut y = p.reference_free();
    y[0] = f64::NAN;
    assert_eq!(p.value(&y).unwrap_err().status, Status::NonFinite);
    assert_eq!(
        p.add_point_force(0, [f64::NAN, 0.0, 0.0])
            .unwrap_err()
            .status,
        Status::NonFinite
    );
    assert_eq!(
        Indenter::new([0.0; 3], -1.0, 1.0).unwrap_err().status,
        Status::InvalidArgument
    );
    let model = Arc::clone(p.model());
    assert_eq!(
        Problem::new(model, vec![0.0; 5]).unwrap_err().status,
        Status::ShapeMismatch
    );
}

/// Issue 15 item 3: an indenter so stiff that its force overflows (radius 1e5,
/// K = 1e300, both legal) used to give `f = (NaN, NaN, -inf)` with success;
/// the force is now rejected like the energy, which always was.
#[test]
fn overflowing_indenter_force_is_an_error() {
    let mut p = cap_problem();
    let c = [0.3, 0.2, 0.5];
    p.set_indenter(Some(Indenter::new(c, 1e5, 1e300).unwrap()));
    let y = p.reference_free();
    let e = p.indenter_force(&y).unwrap_err();
    assert_eq!(e.status, Status::NonFinite);
    assert!(
        e.message.starts_with("indenter force (x, y, z) = (")
            && e.message.ends_with(
                ") is not finite (overflow: the indenter's K or radius is too large for these \
                 coordinates)"
            ),
        "{}",
        e.message
    );
    let mut g = vec![0.0; y.len()];
    assert_eq!(
        p.value_gradient(&y, &mut g).unwrap_err().status,
        Status::NonFinite
    );
    // a moderate indenter still gives a finite force
    p.set_indenter(Some(Indenter::new(c, 1.0, 10.0).unwrap()));
    assert!(p.indenter_force(&y).unwrap().iter().all(|v| v.is_finite()));
}

/// Issue 23 item 17: a line load `q` per unit width on the staggered tip column
/// of Chapter 2's equilateral cantilever. Theory: the load resultant is
/// `∫ q dy = q W` over the edge's width `W` (here `q W = P = 1`), every
/// interior tip node carries `q h` and each corner `q h / 2`, `h = a √3 / 2`
/// the row pitch; lumping by the zigzag's own segment lengths (`a` each)
/// would give `2/√3 × q W`, the error the committed table had.
#[test]
fn edge_force_on_a_zigzag_edge_sums_to_the_load_times_the_width() {
    use dsm::scenes::chapter2::{Cantilever, CANTILEVER_LOAD};
    use dsm::shell::recommend::MeshKind;
    use dsm::shell::{shell_model, Bending};
    let c = Cantilever::new(MeshKind::Equilateral, 50).unwrap();
    let (a, ny) = (1000.0 / 50.0, c.tip.len() - 1);
    let h = a * 3f64.sqrt() / 2.0;
    assert!((c.width - ny as f64 * h).abs() < 1e-9 * c.width);
    let xs: Vec<f64> = c.tip.iter().map(|&i| c.mesh.points[i][0]).collect();
    assert!(
        xs.windows(2).all(|w| (w[0] - w[1]).abs() == a / 2.0),
        "a zigzag: {xs:?}"
    );
    let model = Arc::new(shell_model(&c.mesh, c.material, Bending::Hinge).unwrap());
    let p = c.problem(&model, true).unwrap();
    let q = CANTILEVER_LOAD / c.width;
    let f = p.forces();
    let total: [f64; 3] = std::array::from_fn(|d| f.iter().skip(d).step_by(3).sum());
    assert_eq!(total[0], 0.0);
    assert_eq!(total[1], 0.0);
    assert!((total[2] - q * c.width).abs() < 1e-14, "total {}", total[2]);
    for (k, &i) in c.tip.iter().enumerate() {
        let share = if k == 0 || k == ny { 0.5 } else { 1.0 };
        assert!(
            (f[3 * i + 2] - share * q * h).abs() < 1e-15,
            "node {k}: {}",
            f[3 * i + 2]
        );
    }
    // the same load by path length: the zigzag is 2/√3 longer than the edge
    let mut by_path = Problem::new(Arc::clone(&model), c.mesh.coordinates()).unwrap();
    by_path.add_line_force(&c.tip, [0.0, 0.0, q]).unwrap();
    let path_total: f64 = by_path.forces().iter().skip(2).step_by(3).sum();
    assert!((path_total / (q * c.width) - 2.0 / 3f64.sqrt()).abs() < 1e-12);
    // a straight edge (the regular mesh's tip): both lumpings agree
    let r = Cantilever::new(MeshKind::Regular, 50).unwrap();
    let rm = Arc::new(shell_model(&r.mesh, r.material, Bending::Hinge).unwrap());
    let mut by_edge = Problem::new(Arc::clone(&rm), r.mesh.coordinates()).unwrap();
    by_edge
        .add_edge_force(&r.tip, [0.0, -2.0, 0.0], [0.0, 0.0, 1.0])
        .unwrap();
    let mut by_path = Problem::new(rm, r.mesh.coordinates()).unwrap();
    by_path.add_line_force(&r.tip, [0.0, 0.0, 1.0]).unwrap();
    for (u, v) in by_edge.forces().iter().zip(by_path.forces()) {
        assert!((u - v).abs() <= 1e-15 * r.width, "{u} {v}");
    }
    // one node carries no segment; a bad direction is refused
    let mut p0 = Problem::new(Arc::clone(&model), c.mesh.coordinates()).unwrap();
    p0.add_edge_force(&c.tip[..1], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
        .unwrap();
    assert!(p0.forces().iter().all(|&v| v == 0.0));
    let err = p0
        .add_edge_force(&c.tip, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
        .unwrap_err();
    assert_eq!(err.status, Status::InvalidArgument);
    assert!(
        err.to_string()
            .contains("edge direction [0.0, 0.0, 0.0] must be a nonzero finite vector"),
        "{err}"
    );
    let err = p0
        .add_edge_force(&c.tip, [f64::NAN, 1.0, 0.0], [0.0, 0.0, 1.0])
        .unwrap_err();
    assert_eq!(err.status, Status::NonFinite, "{err}");
}

//! Small-deflection solve `K u = f` of a scene on its free DOFs: against a
//! dense Cholesky of the same restricted Hessian (nalgebra, an independent
//! factorisation), and against Euler–Bernoulli for a slender cantilever strip
//! (quadratic fit, nu = 0).

use std::sync::Arc;

use dsm::mesh::rectangle_regular;
use dsm::problem::Problem;
use dsm::shell::linear::solve_linear_static;
use dsm::shell::{shell_model, Bending, Koiter};
use dsm::{Model, Status};

/// A scene: the DOFs with `fixed[k]` fixed at the rest state, the nodal forces `f`.
fn scene(model: &Arc<Model>, x0: &[f64], fixed: &[bool], f: &[f64]) -> Problem {
    let mut p = Problem::new(Arc::clone(model), x0.to_vec()).unwrap();
    for (d, _) in fixed.iter().enumerate().filter(|(_, &fx)| fx) {
        p.fix_dof(d / 3, d % 3).unwrap();
    }
    for (i, fi) in f.chunks(3).enumerate() {
        p.add_point_force(i, [fi[0], fi[1], fi[2]]).unwrap();
    }
    p
}

#[test]
fn matches_dense_cholesky_and_rejects_underconstrained() {
    let mesh = rectangle_regular(6, 3, 6.0, 3.0);
    let model = shell_model(
        &mesh,
        Koiter::new(100.0, 0.3, 0.1).unwrap(),
        Bending::QuadFit,
    )
    .unwrap();
    let n = model.ndof();
    let x0 = mesh.coordinates();
    let fixed: Vec<bool> = (0..n).map(|d| mesh.points[d / 3][0] < 1.5).collect();
    let f: Vec<f64> = (0..n).map(|d| ((d * 7 % 5) as f64 - 2.0) * 0.01).collect();
    let model = Arc::new(model);
    let u = solve_linear_static(&scene(&model, &x0, &fixed, &f)).unwrap();
    let mut h = vec![0.0; n * n];
    model.hessian_dense(&x0, &mut h).unwrap();
    let free: Vec<usize> = (0..n).filter(|&d| !fixed[d]).collect();
    let m = free.len();
    let k = nalgebra::DMatrix::from_fn(m, m, |r, c| h[free[r] + n * free[c]]);
    let b = nalgebra::DVector::from_fn(m, |r, _| f[free[r]]);
    let ud = k.cholesky().unwrap().solve(&b);
    let scale = ud.amax();
    for (i, &d) in free.iter().enumerate() {
        assert!(
            (u[d] - ud[i]).abs() < 1e-8 * scale,
            "dof {d}: {} vs {}",
            u[d],
            ud[i]
        );
    }
    assert!(fixed.iter().zip(&u).all(|(&fx, &v)| !fx || v == 0.0));
    // nothing fixed: rigid modes make K singular -> NumericalFailure, not a panic
    let err = solve_linear_static(&scene(&model, &x0, &vec![false; n], &f)).unwrap_err();
    assert_eq!(err.status, Status::NumericalFailure);
    // everything fixed: no free DOF, zero displacement
    let u = solve_linear_static(&scene(&model, &x0, &vec![true; n], &f)).unwrap();
    assert!(u.iter().all(|&v| v == 0.0));
}

/// Strip 200 x 10 (t = 1, E = 1000, nu = 0), 80 x 4 regular elements, two
/// clamped node columns, unit end load: Euler–Bernoulli P L³/(3 E I) with
/// L from the second clamped column to the tip, I = W t³/12. Tolerance 3 %.
#[test]
fn cantilever_matches_beam_theory() {
    let (len, w, t, e) = (200.0, 10.0, 1.0, 1000.0);
    let (nx, ny) = (80, 4);
    let mesh = rectangle_regular(nx, ny, len, w);
    let model = shell_model(&mesh, Koiter::new(e, 0.0, t).unwrap(), Bending::QuadFit).unwrap();
    let n = model.ndof();
    let dx = len / nx as f64;
    let fixed: Vec<bool> = (0..n).map(|d| mesh.points[d / 3][0] < 1.5 * dx).collect();
    let tip: Vec<usize> = (0..mesh.nnode())
        .filter(|&i| mesh.points[i][0] > len - 1e-9)
        .collect();
    let mut f = vec![0.0; n];
    for (k, &i) in tip.iter().enumerate() {
        let wgt = if k == 0 || k == tip.len() - 1 {
            0.5
        } else {
            1.0
        };
        f[3 * i + 2] = wgt / ny as f64;
    }
    let model = Arc::new(model);
    let u = solve_linear_static(&scene(&model, &mesh.coordinates(), &fixed, &f)).unwrap();
    let got = tip.iter().map(|&i| u[3 * i + 2]).sum::<f64>() / tip.len() as f64;
    let l = len - dx;
    let want = l.powi(3) / (3.0 * e * w * t.powi(3) / 12.0);
    assert!(
        ((got - want) / want).abs() < 3e-2,
        "tip {got} vs beam {want}"
    );
}

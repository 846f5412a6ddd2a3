//! Minimizers on analytic functions whose minimisers are known by construction.

use dsm::solve::{cg, fire, lbfgs, newton, FnObjective, MinResult, Objective, StopCriteria};
use dsm::Status;

/// Rosenbrock `f = (1 − x)² + 100 (y − x²)²`: unique minimum f = 0 at (1, 1)
/// (Rosenbrock 1960; the value is exact by inspection).
fn rosenbrock() -> FnObjective {
    FnObjective::new(2, |x, g| {
        let (a, b) = (x[0], x[1]);
        g[0] = -2.0 * (1.0 - a) - 400.0 * a * (b - a * a);
        g[1] = 200.0 * (b - a * a);
        (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
    })
    .with_hessian(|x, h| {
        let (a, b) = (x[0], x[1]);
        h[0] = 2.0 - 400.0 * (b - a * a) + 800.0 * a * a;
        h[1] = -400.0 * a;
        h[2] = -400.0 * a;
        h[3] = 200.0;
    })
}

/// `f = ½ (x − x*)ᵀ A (x − x*)` with an SPD tridiagonal A (diagonally dominant)
/// and a chosen `x*`: the minimiser is `x*` and the minimum 0 by construction.
fn quadratic(n: usize) -> (FnObjective, Vec<f64>) {
    let xs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() + 0.5).collect();
    let xs2 = xs.clone();
    let diag: Vec<f64> = (0..n).map(|i| 3.0 + i as f64).collect();
    let apply = move |d: &[f64], out: &mut [f64]| {
        for i in 0..d.len() {
            out[i] = diag[i] * d[i];
            if i > 0 {
                out[i] -= d[i - 1];
            }
            if i + 1 < d.len() {
                out[i] -= d[i + 1];
            }
        }
    };
    let obj = FnObjective::new(n, move |x, g| {
        let d: Vec<f64> = x.iter().zip(&xs2).map(|(a, b)| a - b).collect();
        apply(&d, g);
        0.5 * d.iter().zip(g.iter()).map(|(a, b)| a * b).sum::<f64>()
    });
    (obj, xs)
}

/// `f = ½ 10⁶ b² + ¼ a⁴ − ½ a²`: a stiff direction and a soft double well,
/// minima at (±1, 0) with f = −¼ (by inspection), a saddle at the origin.
fn stiff_soft_saddle() -> FnObjective {
    FnObjective::new(2, |x, g| {
        let (a, b) = (x[0], x[1]);
        g[0] = a * a * a - a;
        g[1] = 1e6 * b;
        0.5e6 * b * b + 0.25 * a.powi(4) - 0.5 * a * a
    })
    .with_hessian(|x, h| {
        h[0] = 3.0 * x[0] * x[0] - 1.0;
        h[1] = 0.0;
        h[2] = 0.0;
        h[3] = 1e6;
    })
}

fn check(r: &MinResult, xs: &[f64], tol: f64, what: &str) {
    assert!(
        r.converged(),
        "{what}: not converged, {:?} after {} iterations",
        r.reason,
        r.iterations
    );
    for (a, b) in r.x.iter().zip(xs) {
        assert!(
            (a - b).abs() < tol,
            "{what}: x = {:?}, expected {xs:?}",
            r.x
        );
    }
}

#[test]
fn rosenbrock_all_minimizers() {
    let f = rosenbrock();
    let x0 = [-1.2, 1.0]; // the classical start point
    let stop = StopCriteria::grad_max(1e-9);
    let r = lbfgs::minimize(
        &f,
        &x0,
        &lbfgs::LbfgsOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    check(&r, &[1.0, 1.0], 1e-7, "L-BFGS");
    assert!(
        r.iterations < 100,
        "L-BFGS took {} iterations",
        r.iterations
    );
    let r = cg::minimize(
        &f,
        &x0,
        &cg::CgOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    check(&r, &[1.0, 1.0], 1e-7, "CG");
    let r = newton::minimize(
        &f,
        &x0,
        &newton::NewtonOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    check(&r, &[1.0, 1.0], 1e-7, "Newton");
    assert!(r.iterations < 50, "Newton took {} iterations", r.iterations);
    let opt = fire::FireOptions {
        dt: 1e-3,
        dt_max: 1e-2,
        max_step: 0.05,
        stop: StopCriteria {
            grad_max: 1e-6,
            max_iterations: 200_000,
            max_evaluations: 1_000_000,
            ..Default::default()
        },
        ..Default::default()
    };
    let r = fire::minimize(&f, &x0, &opt).unwrap();
    check(&r, &[1.0, 1.0], 1e-5, "FIRE");
}

#[test]
fn quadratic_all_minimizers() {
    let n = 20;
    let (f, xs) = quadratic(n);
    let x0 = vec![0.0; n];
    let stop = StopCriteria::grad_max(1e-10);
    let r = lbfgs::minimize(
        &f,
        &x0,
        &lbfgs::LbfgsOptions {
            stop,
            memory: 5,
            ..Default::default()
        },
    )
    .unwrap();
    check(&r, &xs, 1e-9, "L-BFGS");
    assert!(r.energy.abs() < 1e-18);
    let r = cg::minimize(
        &f,
        &x0,
        &cg::CgOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    check(&r, &xs, 1e-9, "CG");
    // Newton (FD Hessian, exact for a quadratic up to rounding) needs very few steps
    let r = newton::minimize(
        &f,
        &x0,
        &newton::NewtonOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    check(&r, &xs, 1e-9, "Newton");
    assert!(
        r.iterations <= 3,
        "Newton on a quadratic took {} iterations",
        r.iterations
    );
    let opt = fire::FireOptions {
        dt: 0.05,
        dt_max: 0.2,
        max_step: 1.0,
        stop: StopCriteria {
            grad_max: 1e-10,
            ..Default::default()
        },
        ..Default::default()
    };
    let r = fire::minimize(&f, &x0, &opt).unwrap();
    check(&r, &xs, 1e-9, "FIRE");
}

#[test]
fn stop_reasons_are_reported() {
    let f = rosenbrock();
    let x0 = [-1.2, 1.0];
    let stop = StopCriteria {
        max_iterations: 3,
        ..Default::default()
    };
    let r = lbfgs::minimize(
        &f,
        &x0,
        &lbfgs::LbfgsOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.reason, dsm::solve::StopReason::MaxIterations);
    assert!(!r.converged());
    assert_eq!(r.iterations, 3);
    let stop = StopCriteria {
        grad_max: 0.0,
        grad_norm: 1e-3,
        ..Default::default()
    };
    let r = cg::minimize(
        &f,
        &x0,
        &cg::CgOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.reason, dsm::solve::StopReason::GradientNorm);
    assert!(r.grad_norm() <= 1e-3);
    // the relative energy criterion needs a non-zero minimum: Rosenbrock + 10
    let shifted = FnObjective::new(2, move |x, g| {
        rosenbrock().value_gradient(x, g).unwrap() + 10.0
    });
    let stop = StopCriteria {
        grad_max: 0.0,
        energy_change: 1e-6,
        ..Default::default()
    };
    let r = lbfgs::minimize(
        &shifted,
        &x0,
        &lbfgs::LbfgsOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.reason, dsm::solve::StopReason::EnergyChange);
    let stop = StopCriteria {
        max_evaluations: 5,
        ..Default::default()
    };
    let r = cg::minimize(
        &f,
        &x0,
        &cg::CgOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.reason, dsm::solve::StopReason::MaxEvaluations);
}

#[test]
fn bad_input_is_a_clear_error() {
    let f = rosenbrock();
    let e = lbfgs::minimize(&f, &[f64::NAN, 1.0], &Default::default()).unwrap_err();
    assert_eq!(e.status, Status::NonFinite);
    let e = cg::minimize(&f, &[1.0, 1.0, 1.0], &Default::default()).unwrap_err();
    assert_eq!(e.status, Status::ShapeMismatch);
    let e = newton::minimize(&f, &[f64::INFINITY, 1.0], &Default::default()).unwrap_err();
    assert_eq!(e.status, Status::NonFinite);
    let e = fire::minimize(&f, &[0.0], &Default::default()).unwrap_err();
    assert_eq!(e.status, Status::ShapeMismatch);
    let opt = lbfgs::LbfgsOptions {
        memory: 0,
        ..Default::default()
    };
    assert_eq!(
        lbfgs::minimize(&f, &[0.0, 0.0], &opt).unwrap_err().status,
        Status::InvalidArgument
    );
    let opt = fire::FireOptions {
        dt: -1.0,
        ..Default::default()
    };
    assert_eq!(
        fire::minimize(&f, &[0.0, 0.0], &opt).unwrap_err().status,
        Status::InvalidArgument
    );
    // an objective returning NaN is reported, not propagated silently
    let bad = FnObjective::new(1, |x, g| {
        g[0] = 1.0;
        if x[0] < 0.0 {
            f64::NAN
        } else {
            x[0]
        }
    });
    assert_eq!(bad.dim(), 1);
    let e = lbfgs::minimize(&bad, &[-1.0], &Default::default()).unwrap_err();
    assert_eq!(e.status, Status::NonFinite);
}

/// Issue 15: with a gradient tolerance the arithmetic cannot reach (1e-300)
/// and no iteration or evaluation limit, L-BFGS and CG stop at the rounding
/// floor with `Stagnated` instead of running until every evaluation is used.
/// Scene: two triangles of the legacy network, five unit-rest-length bonds
/// (so the diagonal is frustrated) and one hinge, started out of plane (the
/// scene of tests/c/test_limits.c; before the fix both ran to the 200 000
/// evaluation limit here, the line search finding "acceptable" steps in the
/// rounding noise). Oracles: the stop reason; the reachable tolerance 1e-8 is
/// met by both; the work after that is bounded by one idle window.
#[test]
fn unreachable_tolerance_stops_at_the_rounding_floor() {
    use dsm::network::LegacyInput;
    use dsm::problem::Problem;
    use dsm::solve::{StopReason, STAGNATION_WINDOW};
    use std::sync::Arc;
    let blist = [1, 2, 3, 2, 4, 2, 3, 1, 4, 3, 1, 1, 1, 1, 1];
    let dlist = [1, 2, 3, 4, 1];
    let model = LegacyInput {
        blist: &blist,
        blist_rows: 5,
        blist_cols: 3,
        dlist: &dlist,
        dlist_rows: 1,
        dlist_cols: 5,
        s: &[2.0],
        r0: &[1.0],
        b: &[0.5],
        phi0: &[0.0],
        nnode: 4,
    }
    .build()
    .unwrap();
    let x0 = vec![0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0.4];
    let p = Problem::new(Arc::new(model), x0.clone()).unwrap();
    let stop = StopCriteria {
        grad_max: 1e-300,
        max_iterations: usize::MAX,
        max_evaluations: usize::MAX,
        ..Default::default()
    };
    let reachable = StopCriteria {
        grad_max: 1e-8,
        ..stop
    };
    for what in ["L-BFGS", "CG"] {
        let run = |stop| {
            match what {
                "L-BFGS" => lbfgs::minimize(
                    &p,
                    &x0,
                    &lbfgs::LbfgsOptions {
                        stop,
                        ..Default::default()
                    },
                ),
                _ => cg::minimize(
                    &p,
                    &x0,
                    &cg::CgOptions {
                        stop,
                        ..Default::default()
                    },
                ),
            }
            .unwrap()
        };
        let easy = run(reachable);
        assert_eq!(easy.reason, StopReason::GradientMaxNorm, "{what}");
        let r = run(stop);
        assert_eq!(r.reason, StopReason::Stagnated, "{what}: {:?}", r.reason);
        assert!(!r.converged());
        assert!(r.grad_max() <= 1e-8 && r.energy <= easy.energy + 1e-15);
        assert!(
            r.iterations <= easy.iterations + 2 * STAGNATION_WINDOW,
            "{what}: {} iterations (tolerance 1e-8: {})",
            r.iterations,
            easy.iterations
        );
        println!(
            "{what}: tolerance 1e-8 in {} iterations; 1e-300 stagnated after {} iterations, \
             {} evaluations, |g| = {:e}, E = {:e}",
            easy.iterations,
            r.iterations,
            r.evaluations,
            r.grad_max(),
            r.energy
        );
    }
}

/// A stiff direction (curvature 1e6) beside a soft double well
/// `f = ½·1e6·y² + x⁴/4 − x²/2`: minima at (±1, 0) with f = −1/4 (by
/// inspection), a saddle at the origin with curvature −1. Started next to the
/// saddle, where the Hessian is indefinite and shifted steps are needed, both
/// the default first shift (1e-3 max|H_ii|, σ = 1e3) and 1e-8 reach the
/// minimum on the start's side. `first_shift` outside (0, 1e10] is rejected
/// by name.
#[test]
fn newton_first_shift_on_a_stiff_soft_saddle() {
    let f = stiff_soft_saddle();
    let x0 = [1e-3, 0.1];
    let run = |first_shift: f64| {
        newton::minimize(
            &f,
            &x0,
            &newton::NewtonOptions {
                first_shift,
                stop: StopCriteria {
                    grad_max: 1e-10,
                    max_iterations: 100_000,
                    ..Default::default()
                },
                ..Default::default()
            },
        )
    };
    let slow = run(1e-3).unwrap();
    let fast = run(1e-8).unwrap();
    for r in [&slow, &fast] {
        check(r, &[1.0, 0.0], 1e-8, "Newton");
        assert!((r.energy + 0.25).abs() < 1e-12);
    }
    assert!(fast.iterations < 30, "{} iterations", fast.iterations);
    for bad in [0.0, -1.0, f64::NAN, 1e11] {
        let e = run(bad).unwrap_err();
        assert!(e.message.contains("first_shift"), "{}", e.message);
    }
}

/// A curved, nearly flat valley like a dimple sliding on a fine lattice:
/// `f = ½ k (r − 1)² + ε (1 − x/r) + Σ_i (½ z_i² + ¼ z_i⁴)` with `r = |(x, y)|`,
/// minimum f = 0 at (1, 0, 0, …) by inspection. The tangential curvature ε
/// (1e-10) is far below the radial k = 1, and at the start (θ = 0.5 on the
/// circle) the tangential force ε sin θ ≈ 5e-11 is already below the
/// tolerance, but the Newton step along the tangent is −tan θ, which leaves
/// the circle and raises the energy (the start is near convergence, z_i at
/// 1e-2: from z_i = 1 the first full step is accepted and lands on the axis). The Hessian is closed form; the test
/// checks it against central differences of the gradient first.
fn curved_valley() -> FnObjective {
    const K: f64 = 1.0;
    const EPS: f64 = 1e-10;
    FnObjective::new(5, |v, g| {
        let (x, y) = (v[0], v[1]);
        let r = (x * x + y * y).sqrt();
        g[0] = K * (r - 1.0) * x / r - EPS * (1.0 / r - x * x / r.powi(3));
        g[1] = K * (r - 1.0) * y / r + EPS * x * y / r.powi(3);
        let mut f = 0.5 * K * (r - 1.0).powi(2) + EPS * (1.0 - x / r);
        for i in 2..5 {
            let z = v[i];
            g[i] = z + z * z * z;
            f += 0.5 * z * z + 0.25 * z.powi(4);
        }
        f
    })
    .with_hessian(|v, h| {
        let n = 5;
        h.iter_mut().for_each(|a| *a = 0.0);
        let (x, y) = (v[0], v[1]);
        let r = (x * x + y * y).sqrt();
        let u = [x, y];
        for a in 0..2 {
            for b in 0..2 {
                let id = if a == b { 1.0 } else { 0.0 };
                let radial =
                    K * (u[a] * u[b] / (r * r) + (r - 1.0) / r * (id - u[a] * u[b] / (r * r)));
                let ex = |i: usize| if i == 0 { 1.0 } else { 0.0 };
                // ∂²(−x/r)/∂u_a∂u_b
                let tang = ex(a) * u[b] / r.powi(3) + u[a] * ex(b) / r.powi(3) + x * id / r.powi(3)
                    - 3.0 * x * u[a] * u[b] / r.powi(5);
                h[a * n + b] = radial + EPS * tang;
            }
        }
        for i in 2..5 {
            h[i * n + i] = 1.0 + 3.0 * v[i] * v[i];
        }
    })
}

/// Newton's trust region converges in the curved flat valley where the line
/// search stalls (the failure measured on the cylinder at resolution 8: a probe
/// step stopped at 300 iterations with the line search, 11 with the trust
/// region). The line search is run to show the failure is real on this
/// problem: it scales the whole step, so the stiff `z_i` converge only
/// linearly.
#[test]
fn newton_trust_region_in_a_curved_flat_valley() {
    let f = curved_valley();
    // near convergence, as after a push-off: the stiff z_i at 1e-2
    let x0 = [0.5f64.cos(), 0.5f64.sin(), 1e-2, -7e-3, 4e-3];
    // the closed-form Hessian against differences of the gradient
    let h = f.hessian(&x0).unwrap().to_dense();
    let n = 5;
    let mut g0 = vec![0.0; n];
    let mut g1 = vec![0.0; n];
    for j in 0..n {
        let step = 1e-6;
        let mut xp = x0.to_vec();
        xp[j] += step;
        let mut xm = x0.to_vec();
        xm[j] -= step;
        f.value_gradient(&xp, &mut g0).unwrap();
        f.value_gradient(&xm, &mut g1).unwrap();
        for i in 0..n {
            let fd = (g0[i] - g1[i]) / (2.0 * step);
            assert!(
                (fd - h[(i, j)]).abs() < 1e-8,
                "H[{i},{j}] = {} against {fd}",
                h[(i, j)]
            );
        }
    }
    let run = |globalisation| {
        newton::minimize(
            &f,
            &x0,
            &newton::NewtonOptions {
                globalisation,
                max_step: 1.0,
                stop: StopCriteria {
                    grad_max: 1e-9,
                    max_iterations: 200,
                    ..Default::default()
                },
                ..Default::default()
            },
        )
        .unwrap()
    };
    let tr = run(newton::Globalisation::TrustRegion);
    assert!(
        tr.converged(),
        "{:?} after {} iterations",
        tr.reason,
        tr.iterations
    );
    assert!(tr.iterations < 15, "{} iterations", tr.iterations);
    // converged where the force is below tolerance: z at 0, on the circle;
    // the angle is free to within the (sub-tolerance) tangential force
    for z in &tr.x[2..] {
        assert!(z.abs() < 1e-9, "{:?}", tr.x);
    }
    let r = (tr.x[0].powi(2) + tr.x[1].powi(2)).sqrt();
    assert!((r - 1.0).abs() < 1e-8, "r = {r}");
    assert!(tr.energy < 1e-10 && tr.energy >= 0.0, "{}", tr.energy);
    let ls = run(newton::Globalisation::LineSearch);
    assert!(
        !ls.converged(),
        "the line search converged in {} iterations",
        ls.iterations
    );
}

/// The trust region on the classical tests: Rosenbrock from (−1.2, 1), the
/// stiff-soft saddle start, and a 30-variable quadratic (one step: the
/// Newton step fits the radius and the model is exact).
#[test]
fn newton_trust_region_on_the_classical_problems() {
    let opt = |max_step: f64| newton::NewtonOptions {
        globalisation: newton::Globalisation::TrustRegion,
        max_step,
        stop: StopCriteria::grad_max(1e-9),
        ..Default::default()
    };
    let r = newton::minimize(&rosenbrock(), &[-1.2, 1.0], &opt(f64::INFINITY)).unwrap();
    check(&r, &[1.0, 1.0], 1e-7, "trust-region Newton, Rosenbrock");
    assert!(r.iterations < 60, "{} iterations", r.iterations);
    let r = newton::minimize(&rosenbrock(), &[-1.2, 1.0], &opt(0.1)).unwrap();
    check(
        &r,
        &[1.0, 1.0],
        1e-7,
        "trust-region Newton, Rosenbrock, max_step 0.1",
    );
    let (q, xs) = quadratic(30);
    let r = newton::minimize(&q, &vec![0.0; 30], &opt(f64::INFINITY)).unwrap();
    check(&r, &xs, 1e-8, "trust-region Newton, quadratic");
    assert!(r.iterations <= 2, "{} iterations", r.iterations);
    let r = newton::minimize(&stiff_soft_saddle(), &[1e-3, 0.1], &opt(f64::INFINITY)).unwrap();
    check(
        &r,
        &[1.0, 0.0],
        1e-8,
        "trust-region Newton, stiff-soft saddle",
    );
}

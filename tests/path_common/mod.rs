//! Shared analytic landscapes of the path tests (each test file says which
//! reference values it checks against).
#![allow(dead_code)]

use dsm::solve::{lbfgs, FnObjective, StopCriteria};

const A: [f64; 4] = [-200.0, -100.0, -170.0, 15.0];
const AA: [f64; 4] = [-1.0, -1.0, -6.5, 0.7];
const BB: [f64; 4] = [0.0, 0.0, 11.0, 0.6];
const CC: [f64; 4] = [-10.0, -10.0, -6.5, 0.7];
const X0: [f64; 4] = [1.0, 0.0, -0.5, -1.0];
const Y0: [f64; 4] = [0.0, 0.5, 1.5, 1.0];

/// The Müller–Brown surface (Müller & Brown, Theor. Chim. Acta 53, 75 (1979)).
pub fn muller_brown() -> FnObjective {
    FnObjective::new(2, |p, g| {
        let (mut e, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for k in 0..4 {
            let (dx, dy) = (p[0] - X0[k], p[1] - Y0[k]);
            let t = A[k] * (AA[k] * dx * dx + BB[k] * dx * dy + CC[k] * dy * dy).exp();
            e += t;
            gx += t * (2.0 * AA[k] * dx + BB[k] * dy);
            gy += t * (BB[k] * dx + 2.0 * CC[k] * dy);
        }
        g[0] = gx;
        g[1] = gy;
        e
    })
}

/// E(x, y) = (x² − 1)² + y⁴ − 2y²(1 − x²) + y²/2 with its exact Hessian:
/// minima (±1, 0), an index-2 saddle (0, 0) with E = 1, first-order saddles
/// (0, ±√3/2) with E = 7/16 (derived by hand in tests/path_saddle_order.rs).
pub fn index_two_landscape() -> FnObjective {
    FnObjective::new(2, |p, g| {
        let (x, y) = (p[0], p[1]);
        g[0] = 4.0 * x * (x * x - 1.0) + 4.0 * x * y * y;
        g[1] = 4.0 * y * y * y - 4.0 * y * (1.0 - x * x) + y;
        (x * x - 1.0).powi(2) + y.powi(4) - 2.0 * y * y * (1.0 - x * x) + 0.5 * y * y
    })
    .with_hessian(|p, h| {
        let (x, y) = (p[0], p[1]);
        h[0] = 12.0 * x * x - 4.0 + 4.0 * y * y;
        h[1] = 8.0 * x * y;
        h[2] = 8.0 * x * y;
        h[3] = 12.0 * y * y - 4.0 + 4.0 * x * x + 1.0;
    })
}

/// The minimum of `f` by L-BFGS from `guess`, to max|g| <= 1e-10 (asserted converged).
pub fn minimum(f: &FnObjective, guess: &[f64]) -> Vec<f64> {
    let r = lbfgs::minimize(
        f,
        guess,
        &lbfgs::LbfgsOptions {
            stop: StopCriteria::grad_max(1e-10),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r.converged());
    r.x
}

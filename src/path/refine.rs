//! Refining an approximate transition state (e.g. the climbing image of a
//! string or NEB band) to a stationary point: Newton–Raphson on `∇E = 0`
//! with the exact sparse Hessian, `H p = −g` solved by sparse LU (faer;
//! H is indefinite at a saddle, so Cholesky does not apply), steps capped
//! at `max_step` per component and backtracked on `|g|²` (the Newton step
//! is a descent direction of `|g|²`: its slope is `−2|g|²`). Newton–Raphson
//! converges to the nearest stationary point of any index, so the result is
//! followed by a saddle check ([`super::saddle::check`]): a first-order
//! saddle has exactly one negative eigenvalue.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::saddle::{self, SaddleOptions};
use super::StationaryPoint;
use crate::error::{DsmError, Result};
use crate::linalg::lu::LuSolver;
use crate::solve::Objective;

/// Options of [`refine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineOptions {
    /// Converged when `max|g_i| <= tol` (force units).
    pub tol: f64,
    /// Largest change of any variable in one step (length).
    pub max_step: f64,
    /// Newton–Raphson iterations (default 50).
    pub max_iterations: usize,
    /// Eigen-solver options of the final saddle check.
    pub saddle: SaddleOptions,
}

pub(crate) fn gmax(g: &[f64]) -> f64 {
    g.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

fn gsq(g: &[f64]) -> f64 {
    g.iter().map(|v| v * v).sum()
}

/// An accepted point of [`backtrack_on_gradient`].
pub(crate) struct Trial {
    /// The point.
    pub x: Vec<f64>,
    /// Its energy.
    pub e: f64,
    /// Its gradient.
    pub g: Vec<f64>,
    /// `|g|²` there.
    pub g2: f64,
    /// The accepted fraction α of the (capped) step.
    pub alpha: f64,
}

/// The step `p` from `x` (gradient `g` there), capped at `max_step` per
/// component and halved (α = 1, 1/2, …, 20 times) until `|g|²` falls by the
/// fraction `1e-4 α`; `None` when `p` is zero or not finite, or no length is
/// accepted. A (damped) Newton step is a descent direction of `|g|²`.
pub(crate) fn backtrack_on_gradient(
    obj: &dyn Objective,
    x: &[f64],
    g: &[f64],
    p: &[f64],
    max_step: f64,
) -> Option<Trial> {
    let pmax = gmax(p);
    if !(pmax > 0.0 && pmax.is_finite()) {
        return None;
    }
    let cap = (max_step / pmax).min(1.0);
    let g2 = gsq(g);
    let mut alpha = 1.0;
    let mut gt = vec![0.0; g.len()];
    for _ in 0..20 {
        let c = alpha * cap;
        let xt: Vec<f64> = x.iter().zip(p).map(|(a, b)| a + c * b).collect();
        if let Ok(et) = obj.value_gradient(&xt, &mut gt) {
            let gt2 = gsq(&gt);
            if gt2 <= (1.0 - 1e-4 * alpha) * g2 {
                return Some(Trial {
                    x: xt,
                    e: et,
                    g: gt,
                    g2: gt2,
                    alpha,
                });
            }
        }
        alpha *= 0.5;
    }
    None
}

/// Newton–Raphson from `x0` to a stationary point of `obj`, then a saddle check.
/// The result's `converged` is the gradient test (`grad_max <= tol`) and a
/// first-order index; `mode` is `None` and the costs are not counted.
pub fn refine(obj: &dyn Objective, x0: &[f64], opt: &RefineOptions) -> Result<StationaryPoint> {
    crate::solve::check_start(obj, x0)?;
    if !(opt.tol > 0.0 && opt.max_step > 0.0) {
        return Err(DsmError::invalid(format!(
            "refine needs tol > 0 and max_step > 0 (got {}, {})",
            opt.tol, opt.max_step
        )));
    }
    let n = obj.dim();
    let mut x = x0.to_vec();
    let mut g = vec![0.0; n];
    let mut e = obj.value_gradient(&x, &mut g)?;
    let mut it = 0;
    let mut lu = LuSolver::default();
    while gmax(&g) > opt.tol && it < opt.max_iterations {
        it += 1;
        let h = obj.hessian(&x)?;
        let Some(y) = lu.solve(&h, &g) else { break };
        let p: Vec<f64> = y.iter().map(|v| -v).collect();
        let Some(t) = backtrack_on_gradient(obj, &x, &g, &p, opt.max_step) else {
            break;
        };
        x = t.x;
        e = t.e;
        g.copy_from_slice(&t.g);
    }
    let check = saddle::check(obj, &x, &opt.saddle)?;
    let grad_max = gmax(&g);
    Ok(StationaryPoint {
        x,
        energy: e,
        grad_max,
        converged: grad_max <= opt.tol && check.is_first_order_saddle(),
        index: check.negative,
        lowest: check.lowest,
        mode: None,
        iterations: it,
        gradient_calls: 0,
        hvps: 0,
    })
}

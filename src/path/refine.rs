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

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};

use super::saddle::{self, SaddleCheck, SaddleOptions};
use crate::error::{DsmError, Result};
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

/// Outcome of [`refine`].
#[derive(Clone, Debug, PartialEq)]
pub struct Refined {
    /// The refined point.
    pub x: Vec<f64>,
    /// Its energy.
    pub energy: f64,
    /// `max|g_i|` at `x`.
    pub grad_max: f64,
    /// Iterations made.
    pub iterations: usize,
    /// True when `grad_max <= tol`.
    pub converged: bool,
    /// Saddle check at `x`.
    pub saddle: SaddleCheck,
}

fn gmax(g: &[f64]) -> f64 {
    g.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

fn gsq(g: &[f64]) -> f64 {
    g.iter().map(|v| v * v).sum()
}

/// Newton–Raphson from `x0` to a stationary point of `obj`, then a saddle check.
pub fn refine(obj: &dyn Objective, x0: &[f64], opt: &RefineOptions) -> Result<Refined> {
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
    // the symbolic LU of the Hessian's pattern, reused while the pattern stays
    let mut symbolic: Option<(Vec<usize>, Vec<usize>, SymbolicLu<usize>)> = None;
    while gmax(&g) > opt.tol && it < opt.max_iterations {
        it += 1;
        let h = obj.hessian(&x)?;
        let sym = h.symbolic();
        let same = symbolic.as_ref().is_some_and(|(cp, ri, _)| {
            cp.as_slice() == sym.col_ptr() && ri.as_slice() == sym.row_idx()
        });
        if !same {
            let Ok(s) = SymbolicLu::try_new(sym) else {
                break;
            };
            symbolic = Some((sym.col_ptr().to_vec(), sym.row_idx().to_vec(), s));
        }
        let s = symbolic
            .as_ref()
            .map(|(_, _, s)| s.clone())
            .expect("set above");
        let Ok(lu) = Lu::try_new_with_symbolic(s, h.as_ref()) else {
            break;
        };
        let mut p = faer::Mat::<f64>::from_fn(n, 1, |i, _| -g[i]);
        lu.solve_in_place(p.as_mut());
        let mut p: Vec<f64> = (0..n).map(|i| p[(i, 0)]).collect();
        if !p.iter().all(|v| v.is_finite()) {
            break;
        }
        let pmax = gmax(&p);
        if pmax > opt.max_step {
            p.iter_mut().for_each(|v| *v *= opt.max_step / pmax);
        }
        let g2 = gsq(&g);
        let mut alpha = 1.0;
        let mut gt = vec![0.0; n];
        let mut accepted = None;
        for _ in 0..20 {
            let xt: Vec<f64> = x.iter().zip(&p).map(|(a, b)| a + alpha * b).collect();
            if let Ok(et) = obj.value_gradient(&xt, &mut gt) {
                if gsq(&gt) <= (1.0 - 1e-4 * alpha) * g2 {
                    accepted = Some((xt, et));
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some((xt, et)) = accepted else { break };
        x = xt;
        e = et;
        g.copy_from_slice(&gt);
    }
    let check = saddle::check(obj, &x, &opt.saddle)?;
    let grad_max = gmax(&g);
    Ok(Refined {
        x,
        energy: e,
        grad_max,
        iterations: it,
        converged: grad_max <= opt.tol,
        saddle: check,
    })
}

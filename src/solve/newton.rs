//! Newton's method with the exact sparse Hessian: the step solves
//! `(H + τ I) p = −g` by sparse Cholesky (`faer`), with `τ = 0` first and, when
//! the factorisation fails (H not positive definite), `τ` raised from
//! `1e-3 max|H_ii|` by factors of 10 ("Cholesky with added multiple of the
//! identity", Nocedal & Wright Algorithm 3.3). If no shift up to
//! `1e10 max|H_ii|` works, the step is steepest descent. A strong-Wolfe line
//! search (`c2 = 0.9`, first trial `α = 1`) globalises it.

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use faer::sparse::SparseColMat;

use super::linesearch::{strong_wolfe, WolfeParams};
use super::{check_start, dot, norms, Counter, MinResult, Objective, StopCriteria, StopReason};
use crate::cholesky::{self, SymbolicCache};
use crate::error::{DsmError, Result};

/// Options of [`minimize`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonOptions {
    /// Largest allowed change of any variable in one step (default `inf`).
    pub max_step: f64,
    /// Line-search parameters (default `c1 = 1e-4`, `c2 = 0.9`).
    pub wolfe: WolfeParams,
    /// Stop criteria.
    pub stop: StopCriteria,
    /// First shift σ tried when the Hessian is not positive definite, times
    /// `max|H_ii|` (then ×10 up to `1e10 max|H_ii|`; default 1e-3). On a thin
    /// shell the bending eigenvalues are ~(t/a)² of the membrane ones that set
    /// `max|H_ii|`, so a large first shift turns every step through an
    /// unstable region into a short steepest-descent step in the soft
    /// directions; 1e-8 lands within a factor 10 of the smallest shift that
    /// works, for up to five more factorisations.
    pub first_shift: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            first_shift: 1e-3,
            max_step: f64::INFINITY,
            wolfe: WolfeParams::new(0.9),
            stop: StopCriteria {
                max_iterations: 500,
                ..StopCriteria::default()
            },
        }
    }
}

/// A descent direction from the (shifted) Newton system, or steepest descent.
fn direction(
    h: &SparseColMat<usize, f64>,
    g: &[f64],
    first_shift: f64,
    cache: &SymbolicCache,
) -> Vec<f64> {
    let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
    // τ = 0, then τ from first_shift max|H_ii| by factors of 10 up to 1e10 max|H_ii|
    let shifts = cholesky::Shifts {
        zero_first: true,
        first: first_shift,
        last: 1e10,
    };
    cholesky::first_accepted(h, &shifts, Some(cache), |f, _| {
        cholesky::solve(&f, &rhs).filter(|p| dot(p, g) < 0.0)
    })
    .unwrap_or(rhs)
}

/// Minimises `obj` from `x0` with (shifted) Newton steps. `x0` is not modified.
/// The symbolic Cholesky factorisation of the Hessian's pattern is computed
/// once and reused by every step and shift of this call.
pub fn minimize(obj: &dyn Objective, x0: &[f64], opt: &NewtonOptions) -> Result<MinResult> {
    minimize_with_cache(obj, x0, opt, &SymbolicCache::default())
}

/// [`minimize`] with a caller-held symbolic factorisation `cache`, for many
/// minimisations of one sparsity pattern (a probe sequence, a survey): the
/// fill-reducing ordering is computed on the first call and whenever the
/// pattern changes, and results do not depend on the cache's history.
pub fn minimize_with_cache(
    obj: &dyn Objective,
    x0: &[f64],
    opt: &NewtonOptions,
    cache: &SymbolicCache,
) -> Result<MinResult> {
    check_start(obj, x0)?;
    opt.stop.validate()?;
    if !(opt.first_shift > 0.0 && opt.first_shift <= 1e10) {
        return Err(DsmError::invalid(format!(
            "Newton first_shift = {} must be in (0, 1e10]",
            opt.first_shift
        )));
    }
    if !(opt.max_step > 0.0) {
        return Err(DsmError::invalid(format!(
            "Newton max_step = {} must be > 0",
            opt.max_step
        )));
    }
    let n = obj.dim();
    let mut c = Counter {
        obj,
        evaluations: 0,
    };
    let mut x = x0.to_vec();
    let mut g = vec![0.0; n];
    let mut f = c.eval(&x, &mut g)?;
    let mut iterations = 0;
    let finish = |x, f, g, it, ev, reason| MinResult {
        x,
        energy: f,
        gradient: g,
        iterations: it,
        evaluations: ev,
        reason,
    };
    loop {
        if let Some(r) = opt.stop.before_step(&g, iterations, c.evaluations) {
            return Ok(finish(x, f, g, iterations, c.evaluations, r));
        }
        let h = obj.hessian(&x)?;
        let p = direction(&h, &g, opt.first_shift, cache);
        let d0 = dot(&g, &p);
        let alpha_max = (opt.max_step / norms(&p).0).min(1e20);
        let ls = strong_wolfe(&mut c, &x, f, d0, &p, 1.0, alpha_max, &opt.wolfe)?;
        iterations += 1;
        let Some(out) = ls else {
            return Ok(finish(
                x,
                f,
                g,
                iterations,
                c.evaluations,
                StopReason::LineSearchFailed,
            ));
        };
        let f_old = f;
        (x, f, g) = (out.trial.x, out.trial.f, out.trial.g);
        if opt.stop.energy_met(f_old, f) {
            return Ok(finish(
                x,
                f,
                g,
                iterations,
                c.evaluations,
                StopReason::EnergyChange,
            ));
        }
    }
}

//! Newton's method with the exact sparse Hessian: the step solves
//! `(H + τ I) p = −g` by sparse Cholesky (`faer`), with `τ = 0` first and, when
//! the factorisation fails (H not positive definite), `τ` raised from
//! `1e-3 max|H_ii|` by factors of 10 ("Cholesky with added multiple of the
//! identity", Nocedal & Wright Algorithm 3.3). If no shift up to
//! `1e10 max|H_ii|` works, the step is steepest descent. A strong-Wolfe line
//! search (`c2 = 0.9`, first trial `α = 1`) globalises it, or, with
//! [`Globalisation::TrustRegion`], a trust region whose steps are
//! Levenberg–Marquardt steps `(H + τI) p = −g` (Nocedal & Wright Alg. 4.1).
//!
//! **Why the trust region.** A line search scales the whole Newton step. On a
//! shell with a near-zero mode that is not an exact symmetry (a dimple that
//! slides along a fine lattice: eigenvalue 1e-15 at 48k DOFs), the Newton
//! step along that mode, `g_s/λ_s`, is of order the thickness even when
//! `g_s` is far below the force tolerance, and it raises the energy (the
//! valley is curved). The line search then cuts `α` to ~1e-2 and the stiff
//! components, which Newton would settle in one step, converge linearly:
//! measured at the cylinder's resolution 8, a probe step stopped at 300
//! iterations. The shift `τ` instead damps only the components with
//! eigenvalues below `τ` and leaves the stiff ones their full Newton step.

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
    /// How a step is made safe: line search (default) or trust region.
    pub globalisation: Globalisation,
}

/// The globalisation of [`minimize`]'s Newton steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Globalisation {
    /// Strong-Wolfe line search along the (shifted) Newton direction, the
    /// step capped at [`NewtonOptions::max_step`].
    #[default]
    LineSearch,
    /// Trust region of radius Δ in the max-norm (at most
    /// [`NewtonOptions::max_step`], start `max_step`, or the first Newton
    /// step when that is infinite). A step longer than Δ is replaced by
    /// `(H + τI) p = −g` with τ raised by factors of 10 from `1e-3 |g|/Δ`
    /// (`|g|/Δ` bounds the step by Δ) until it fits; the step is taken when
    /// the energy falls by at least 1e-4 of the quadratic model's
    /// prediction, and Δ shrinks to a quarter of the step when the model is
    /// poor (ratio below 1/4) and doubles when it is good (above 3/4). Each
    /// trial counts as an iteration. Δ below 1e-15 (1 + max|x_i|) ends the
    /// run with [`StopReason::LineSearchFailed`].
    TrustRegion,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            first_shift: 1e-3,
            globalisation: Globalisation::LineSearch,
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
    shifted_direction(h, g, first_shift, cache)
        .map_or_else(|| g.iter().map(|v| -v).collect(), |(p, _)| p)
}

/// The (shifted) Newton direction and the absolute shift that gave it
/// (`None` when no shift up to `1e10 max|H_ii|` gives a descent direction).
fn shifted_direction(
    h: &SparseColMat<usize, f64>,
    g: &[f64],
    first_shift: f64,
    cache: &SymbolicCache,
) -> Option<(Vec<f64>, f64)> {
    let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
    // τ = 0, then τ from first_shift max|H_ii| by factors of 10 up to 1e10 max|H_ii|
    let shifts = cholesky::Shifts {
        zero_first: true,
        first: first_shift,
        last: 1e10,
    };
    cholesky::first_accepted(h, &shifts, Some(cache), |f, sigma| {
        cholesky::solve(&f, &rhs)
            .filter(|p| dot(p, g) < 0.0)
            .map(|p| (p, sigma))
    })
}

/// The trust-region step of radius `delta` (max-norm): the (shifted) Newton
/// step when it fits, else the Levenberg–Marquardt step `(H + (σ + τ)I) p =
/// −g` with the smallest τ of `1e-3 |g|/Δ · 10^k` (k = 0…3) that fits, σ the
/// shift that made the Newton system positive definite. Steepest descent cut
/// to Δ when nothing fits.
///
/// `newton` is [`shifted_direction`] at this `h` and `g` (computed once per
/// Hessian: a rejected trial retries with the same one and a smaller Δ).
fn trust_step(
    h: &SparseColMat<usize, f64>,
    g: &[f64],
    delta: f64,
    newton: &Option<(Vec<f64>, f64)>,
    cache: &SymbolicCache,
) -> Vec<f64> {
    let fits = |p: &[f64]| norms(p).0 <= delta;
    let sigma = match newton {
        Some((p, _)) if fits(p) => return p.clone(),
        Some((_, sigma)) => *sigma,
        None => f64::NAN,
    };
    if sigma.is_finite() {
        let gn = norms(g).1;
        let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
        for k in 0..4 {
            let tau = sigma + 1e-3 * 10f64.powi(k) * gn / delta;
            let p = cholesky::factor(h, tau, Some(cache))
                .and_then(|f| cholesky::solve(&f, &rhs))
                .filter(|p| dot(p, g) < 0.0 && fits(p));
            if let Some(p) = p {
                return p;
            }
        }
    }
    let gmax = norms(g).0.max(f64::MIN_POSITIVE);
    g.iter().map(|v| -v * delta / gmax).collect()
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
    if opt.globalisation == Globalisation::TrustRegion {
        return trust_region(&mut c, x, f, g, opt, cache);
    }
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

/// The trust-region loop of [`Globalisation::TrustRegion`] from `x` (energy
/// `f`, gradient `g`).
fn trust_region(
    c: &mut Counter<'_>,
    mut x: Vec<f64>,
    mut f: f64,
    mut g: Vec<f64>,
    opt: &NewtonOptions,
    cache: &SymbolicCache,
) -> Result<MinResult> {
    let n = x.len();
    let mut delta = opt.max_step;
    let mut iterations = 0;
    let mut h = None;
    loop {
        let (it, ev) = (iterations, c.evaluations);
        let finish = |x, f, g, reason| MinResult {
            x,
            energy: f,
            gradient: g,
            iterations: it,
            evaluations: ev,
            reason,
        };
        if let Some(r) = opt.stop.before_step(&g, iterations, c.evaluations) {
            return Ok(finish(x, f, g, r));
        }
        if !(delta > 1e-15 * (1.0 + norms(&x).0)) {
            return Ok(finish(x, f, g, StopReason::LineSearchFailed));
        }
        let (hx, newton) = match h.take() {
            Some(kept) => kept,
            None => {
                let hx = c.obj.hessian(&x)?;
                let newton = shifted_direction(&hx, &g, opt.first_shift, cache);
                (hx, newton)
            }
        };
        let p = trust_step(&hx, &g, delta, &newton, cache);
        let step = norms(&p).0;
        if !delta.is_finite() {
            delta = step;
        }
        let predicted = dot(&g, &p) + 0.5 * dot(&p, &crate::sparse::csc_mul_vec(&hx, &p));
        let trial: Vec<f64> = x.iter().zip(&p).map(|(a, b)| a + b).collect();
        let mut gt = vec![0.0; n];
        let ft = c.eval(&trial, &mut gt);
        iterations += 1;
        let ratio = match ft {
            Ok(ft) if ft.is_finite() && predicted < 0.0 => (ft - f) / predicted,
            // a trial outside the energy's domain (inverted element) or a
            // model that predicts no decrease: shrink
            _ => f64::NEG_INFINITY,
        };
        if ratio < 0.25 {
            delta = 0.25 * step;
        } else if ratio > 0.75 {
            delta = opt.max_step.min(delta.max(2.0 * step));
        }
        if let (true, Ok(ft)) = (ratio > 1e-4, ft) {
            let f_old = f;
            (x, f, g) = (trial, ft, gt);
            if opt.stop.energy_met(f_old, f) {
                return Ok(MinResult {
                    x,
                    energy: f,
                    gradient: g,
                    iterations,
                    evaluations: c.evaluations,
                    reason: StopReason::EnergyChange,
                });
            }
        } else {
            // rejected: the Hessian at x and its Newton step serve the
            // next, shorter trial
            h = Some((hx, newton));
        }
    }
}

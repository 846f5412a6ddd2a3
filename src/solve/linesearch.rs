//! Strong-Wolfe line search (Nocedal & Wright, *Numerical Optimization*, 2nd
//! ed., Algorithms 3.5 and 3.6, with safeguarded cubic interpolation in the
//! zoom), used by L-BFGS, CG and Newton (thesis eqs. 3.7–3.8 / 3.13–3.14, with
//! the strong form `|φ'(α)| <= c2 |φ'(0)|`).
//!
//! Near the limit of floating-point precision the approximate Wolfe
//! conditions of Hager & Zhang replace sufficient decrease.
//!
//! A trial point where the objective fails with [`Status::NonFinite`] (e.g. a
//! step so long the energy overflows) is treated as `+inf` and the step shrinks.

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use super::{dot, Counter};
use crate::error::{Result, Status};

/// Parameters of the strong-Wolfe line search, `0 < c1 < c2 < 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WolfeParams {
    /// Sufficient-decrease constant (default `1e-4`).
    pub c1: f64,
    /// Curvature constant (`0.9` for quasi-Newton/Newton, `0.1` for CG).
    pub c2: f64,
    /// Maximum number of evaluations per line search (default 30).
    pub max_evaluations: usize,
}

impl WolfeParams {
    /// `c1 = 1e-4`, the given `c2`, 30 evaluations.
    pub fn new(c2: f64) -> Self {
        Self {
            c1: 1e-4,
            c2,
            max_evaluations: 30,
        }
    }
}

/// One evaluated trial point `x + α p`.
#[derive(Clone, Debug)]
pub struct Trial {
    /// Step length α.
    pub alpha: f64,
    /// Objective value.
    pub f: f64,
    /// Directional derivative `g(x + α p) · p`.
    pub d: f64,
    /// Point `x + α p`.
    pub x: Vec<f64>,
    /// Gradient at the point.
    pub g: Vec<f64>,
}

/// Outcome of a line search: the accepted point and whether it satisfies the
/// strong Wolfe conditions (`false`: only sufficient decrease, the best found).
pub struct LineSearchOutcome {
    /// Accepted point.
    pub trial: Trial,
    /// True when both strong Wolfe conditions hold.
    pub wolfe: bool,
}

fn evaluate(c: &mut Counter<'_>, x: &[f64], p: &[f64], alpha: f64) -> Result<Trial> {
    let xt: Vec<f64> = x.iter().zip(p).map(|(a, b)| a + alpha * b).collect();
    let mut g = vec![0.0; x.len()];
    match c.eval(&xt, &mut g) {
        Ok(f) => Ok(Trial {
            alpha,
            f,
            d: dot(&g, p),
            x: xt,
            g,
        }),
        Err(e) if e.status == Status::NonFinite => Ok(Trial {
            alpha,
            f: f64::INFINITY,
            d: f64::NAN,
            x: xt,
            g: vec![f64::NAN; x.len()],
        }),
        Err(e) => Err(e),
    }
}

/// Minimiser of the cubic through `(a, fa, da)` and `(b, fb, db)`, if defined.
fn cubic_min(a: f64, fa: f64, da: f64, b: f64, fb: f64, db: f64) -> Option<f64> {
    let d1 = da + db - 3.0 * (fa - fb) / (a - b);
    let disc = d1 * d1 - da * db;
    if !(disc >= 0.0) {
        return None;
    }
    let d2 = (b - a).signum() * disc.sqrt();
    let t = b - (b - a) * (db + d2 - d1) / (db - da + 2.0 * d2);
    t.is_finite().then_some(t)
}

/// Searches along descent direction `p` from `x` (value `f0`, directional
/// derivative `d0 = g0·p < 0`), starting at `alpha0`, never beyond `alpha_max`.
/// Returns `None` when no point with sufficient decrease was found.
#[allow(clippy::too_many_arguments)]
pub(crate) fn strong_wolfe(
    c: &mut Counter<'_>,
    x: &[f64],
    f0: f64,
    d0: f64,
    p: &[f64],
    alpha0: f64,
    alpha_max: f64,
    par: &WolfeParams,
) -> Result<Option<LineSearchOutcome>> {
    // Sufficient decrease, or Hager & Zhang's approximate form (SIAM J. Optim.
    // 16 (2005) 170, eq. 4.1) once the decrease is below rounding of f0: the
    // slope shows descent, `φ'(α) <= (2 c1 − 1) φ'(0)`, and `φ(α) <= φ(0) + ε |φ(0)|`.
    let eps_f = 1e-12 * f0.abs();
    let armijo = |t: &Trial| {
        t.f <= f0 + par.c1 * t.alpha * d0 || (t.f <= f0 + eps_f && t.d <= (2.0 * par.c1 - 1.0) * d0)
    };
    let curvature = |t: &Trial| t.d.abs() <= -par.c2 * d0;
    let mut prev = Trial {
        alpha: 0.0,
        f: f0,
        d: d0,
        x: x.to_vec(),
        g: Vec::new(),
    };
    let mut alpha = alpha0.min(alpha_max);
    let mut evals = 0;
    let (mut lo, mut hi);
    loop {
        let t = evaluate(c, x, p, alpha)?;
        evals += 1;
        let noisy = (t.f - prev.f).abs() <= eps_f;
        if !armijo(&t) || (evals > 1 && t.f >= prev.f && !noisy) {
            (lo, hi) = (prev, t);
            break;
        }
        if curvature(&t) {
            return Ok(Some(LineSearchOutcome {
                trial: t,
                wolfe: true,
            }));
        }
        if t.d >= 0.0 {
            (lo, hi) = (t, prev);
            break;
        }
        if alpha >= alpha_max || evals >= par.max_evaluations {
            return Ok(Some(LineSearchOutcome {
                trial: t,
                wolfe: false,
            }));
        }
        prev = t;
        alpha = (2.0 * alpha).min(alpha_max);
    }
    // zoom: lo satisfies sufficient decrease and has the lowest value so far
    while evals < par.max_evaluations {
        let (a, b) = (lo.alpha, hi.alpha);
        let width = (b - a).abs();
        if width <= 1e-16 * a.abs().max(b.abs()).max(1e-300) {
            break;
        }
        let (l, h) = (a.min(b), a.max(b));
        let mut t = if hi.f.is_finite() && hi.d.is_finite() {
            cubic_min(a, lo.f, lo.d, b, hi.f, hi.d).unwrap_or(0.5 * (a + b))
        } else {
            0.5 * (a + b)
        };
        if !(t > l + 0.1 * width && t < h - 0.1 * width) {
            t = 0.5 * (a + b);
        }
        let tr = evaluate(c, x, p, t)?;
        evals += 1;
        // below rounding of f, compare slopes instead of values
        let noisy = (tr.f - lo.f).abs() <= eps_f;
        if !armijo(&tr) || (tr.f >= lo.f && !noisy) {
            hi = tr;
        } else {
            if curvature(&tr) {
                return Ok(Some(LineSearchOutcome {
                    trial: tr,
                    wolfe: true,
                }));
            }
            if tr.d * (hi.alpha - lo.alpha) >= 0.0 {
                hi = lo;
            }
            lo = tr;
        }
    }
    if lo.alpha > 0.0 && lo.f <= f0 + eps_f {
        Ok(Some(LineSearchOutcome {
            trial: lo,
            wolfe: false,
        }))
    } else {
        Ok(None)
    }
}

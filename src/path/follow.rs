//! Eigenvector following to a first-order saddle from any start: a band top
//! of higher index, a point near a minimum, or a stationary point of any
//! index (hybrid eigenvector following, Munro & Wales, Phys. Rev. B 59, 3969
//! (1999), with the exact sparse Hessian instead of a Rayleigh–Ritz mode).
//!
//! Every iteration takes the `modes` lowest Hessian Ritz pairs
//! ([`saddle::lowest_ritz_pairs`]: in a cluster of nearly equal unstable
//! eigenvalues the vectors converge slowly, but each still has negative
//! curvature, its Rayleigh quotient, and may be descended along) and follows
//! one of them uphill: at the start the one
//! most parallel to the given `direction`, afterwards the one most parallel
//! to the previous followed mode (mode tracking). The step is, with `g_i =
//! g·v_i` and `s_i = √(λ_i² + 4 g_i²)`,
//! - along the followed mode `v`: `h = 2 g_v / (s_v − λ_v)`, the uphill
//!   eigenvector-following step (Newton's `−g/λ` when `λ < 0`, a full uphill
//!   step when `λ > 0`);
//! - along the other computed modes: `h = −2 g_i / (λ_i + s_i)`, the downhill
//!   step (Newton when `λ_i > 0`; along an extra unstable mode a full
//!   downhill step, so a stationary point of index > 1 is left along it);
//! - on the rest of the space: the Newton step `−P H⁻¹ P g` (sparse LU; `P`
//!   projects out the computed modes), whose eigenvalues are all above the
//!   computed ones; when every computed mode is unstable, the rest may hold
//!   more unstable modes and the step is `−P (H + σI)⁻¹ P g` with `σ` just
//!   above `−λ_min` (sparse Cholesky), a damped descent.
//!
//! The step is scaled to a trust radius (largest component, length units)
//! that grows by 1.5 when the step agrees with the quadratic model
//! (the actual gradient change differs from the predicted `H p` by less than
//! 30% of it) and halves when it does not (more than 60%); a step missing by
//! more than 100% is retried with half the radius. Where only the followed
//! mode is unstable (the region of the saddle) the step is Newton's on the
//! whole space, capped at `max_step` and backtracked on `|g|²` as in
//! [`super::refine`]: there the EF step with exact modes is Newton's, and a
//! trust radius would cut it short along soft modes; so the last iterations
//! converge quadratically. When the Newton step has to be cut below a
//! quarter, damped steps `(H + σI)⁻¹ g` with `σ` = 1/8, 1/4, 1/2 of the
//! followed mode's `|λ|` are tried too (Levenberg–Marquardt on `∇E = 0`:
//! `σ` tames the soft stable modes and keeps the unstable one unstable) and
//! the one that lowers `|g|²` most is taken. The result is checked by [`saddle::check`].

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use faer::sparse::SparseColMat;

use super::refine::{backtrack_on_gradient, gmax, Trial};
use super::saddle::{self, Mode, SaddleOptions};
use super::StationaryPoint;
use crate::cholesky;
use crate::error::{DsmError, Result};
use crate::linalg::lu::LuSolver;
use crate::solve::{dot, Objective};

/// Options of [`follow`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowOptions {
    /// Converged when `max|g_i| <= tol` (force units) at a first-order saddle.
    pub tol: f64,
    /// Largest change of any variable in one step (length units).
    pub max_step: f64,
    /// Iterations (each one Hessian, one eigen-solve and one sparse LU).
    pub max_iterations: usize,
    /// Lowest eigenpairs computed per iteration (at least 2).
    pub modes: usize,
    /// Eigen-solver options (per iteration and for the final check).
    pub saddle: SaddleOptions,
}

impl Default for FollowOptions {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            max_step: 0.1,
            max_iterations: 200,
            modes: 8,
            saddle: SaddleOptions::default(),
        }
    }
}

use crate::sparse::csc_mul_vec as matvec;

/// Removes the components along the (orthonormal) `modes` from `v`.
fn project_out(v: &mut [f64], modes: &[Mode]) {
    for m in modes {
        let c = dot(v, &m.vector);
        v.iter_mut().zip(&m.vector).for_each(|(a, b)| *a -= c * b);
    }
}

/// The uphill step along a mode of curvature `lambda` and slope `g`
/// (`2g/(s − λ)`, written stably as `(s + λ)/(2g)` when `λ > 0`); where the
/// mode is stable (`λ > 0`) both sides rise and `sign` picks the side.
fn uphill(lambda: f64, g: f64, sign: f64) -> f64 {
    let s = (lambda * lambda + 4.0 * g * g).sqrt();
    if lambda <= 0.0 {
        if s - lambda > 0.0 {
            2.0 * g / (s - lambda)
        } else {
            0.0
        }
    } else if g != 0.0 {
        // both sides rise: keep the side being followed (at a minimum the
        // sign of g is rounding noise)
        sign * ((s + lambda) / (2.0 * g)).abs()
    } else {
        sign * f64::INFINITY
    }
}

/// The downhill step along a mode (`−2g/(λ + s)`, written stably as
/// `−(s − λ)/(2g)` when `λ < 0`; a full step of either sign when `g = 0`).
fn downhill(lambda: f64, g: f64) -> f64 {
    let s = (lambda * lambda + 4.0 * g * g).sqrt();
    if lambda >= 0.0 {
        if lambda + s > 0.0 {
            -2.0 * g / (lambda + s)
        } else {
            0.0
        }
    } else if g != 0.0 {
        -(s - lambda) / (2.0 * g)
    } else {
        -f64::INFINITY
    }
}

/// The Newton (or, when `shift > 0`, shifted) solve `(H + shift I) y = rhs`;
/// `None` when the factorisation fails or the solution is not finite.
fn solve_rest(
    h: &SparseColMat<usize, f64>,
    rhs: &[f64],
    shift: f64,
    lu: &mut LuSolver,
) -> Option<Vec<f64>> {
    if shift > 0.0 {
        let dmax = cholesky::max_diag(h).max(1e-300);
        let mut sigma = shift;
        for _ in 0..30 {
            if let Some(f) = cholesky::factor(h, sigma, None) {
                return cholesky::solve(&f, rhs);
            }
            sigma = (2.0 * sigma).max(1e-10 * dmax);
        }
        return None;
    }
    lu.solve(h, rhs)
}

/// `(H + σI)⁻¹ rhs` by sparse LU (any sign of σ); `None` when singular or
/// not finite.
fn solve_lu(
    h: &SparseColMat<usize, f64>,
    rhs: &[f64],
    sigma: f64,
    lu: &mut LuSolver,
) -> Option<Vec<f64>> {
    lu.solve(&cholesky::shifted(h, sigma)?, rhs)
}

/// Takes the step `p` from `x` scaled to the trust radius (`infinite`: `p`
/// is a direction, scaled to the radius exactly; else at most `p` itself),
/// halving the radius while the quadratic model misses the new gradient by
/// more than 100%; updates `x`, `e`, `g` and `trust`. Returns whether it moved.
#[allow(clippy::too_many_arguments)]
fn take_step(
    obj: &dyn Objective,
    h: &SparseColMat<usize, f64>,
    x: &mut Vec<f64>,
    e: &mut f64,
    g: &mut [f64],
    p: &[f64],
    infinite: bool,
    trust: &mut f64,
    max_step: f64,
) -> bool {
    let n = x.len();
    let pmax = gmax(p);
    if !(pmax > 0.0 && pmax.is_finite()) {
        return false;
    }
    let min_trust = 1e-9 * max_step;
    let hp = matvec(h, p);
    let hp_norm = dot(&hp, &hp).sqrt();
    let g_norm = dot(g, g).sqrt();
    let mut gt = vec![0.0; n];
    for _ in 0..30 {
        let r = *trust / pmax;
        let c = if infinite { r } else { r.min(1.0) };
        let xt: Vec<f64> = x.iter().zip(p).map(|(a, b)| a + c * b).collect();
        let cmax = c * pmax;
        let Ok(et) = obj.value_gradient(&xt, &mut gt) else {
            *trust = 0.5 * cmax;
            continue;
        };
        // quality of the quadratic model: the relative error of the
        // predicted gradient change (the energy is no merit function here)
        let miss: f64 = gt
            .iter()
            .zip(g.iter())
            .zip(&hp)
            .map(|((a, b), d)| (a - b - c * d).powi(2))
            .sum::<f64>()
            .sqrt();
        let quality = miss / (c * hp_norm).max(g_norm).max(f64::MIN_POSITIVE);
        if !(quality <= 1.0) && *trust > min_trust {
            *trust = 0.5 * cmax;
            continue;
        }
        if quality < 0.3 {
            *trust = (1.5 * trust.max(cmax)).min(max_step);
        } else if quality > 0.6 {
            *trust = (0.5 * cmax).max(min_trust);
        }
        *x = xt;
        *e = et;
        g.copy_from_slice(&gt);
        return true;
    }
    false
}

/// Index of the mode most parallel to `d` (by `|v·d|`).
fn most_parallel(modes: &[Mode], d: &[f64]) -> usize {
    modes
        .iter()
        .enumerate()
        .max_by(|a, b| {
            dot(&a.1.vector, d)
                .abs()
                .total_cmp(&dot(&b.1.vector, d).abs())
        })
        .map(|(i, _)| i)
        .unwrap_or(0)
}

/// Follows from `x0` uphill along the Hessian mode most parallel to
/// `direction` (length `obj.dim()`, not zero; its sign picks the side when the
/// start is stationary along the mode) to a first-order saddle of `obj`.
/// Returns the last iterate whether or not it converged (`converged`:
/// `max|g| <= tol` at a point the saddle check finds of index 1; `mode`: the
/// followed mode at the last iterate, its unstable mode when converged;
/// costs not counted); errors only on bad input.
pub fn follow(
    obj: &dyn Objective,
    x0: &[f64],
    direction: &[f64],
    opt: &FollowOptions,
) -> Result<StationaryPoint> {
    crate::solve::check_start(obj, x0)?;
    let n = obj.dim();
    if direction.len() != n {
        return Err(DsmError::shape(format!(
            "the direction has {} entries, the objective {n}",
            direction.len()
        )));
    }
    crate::error::check_finite("direction", direction)?;
    let dn = dot(direction, direction).sqrt();
    if !(dn > 0.0 && dn.is_finite()) {
        return Err(DsmError::invalid("the direction must be nonzero"));
    }
    if !(opt.tol > 0.0 && opt.max_step > 0.0 && opt.modes >= 2) {
        return Err(DsmError::invalid(format!(
            "follow needs tol > 0, max_step > 0 and modes >= 2 (got {}, {}, {})",
            opt.tol, opt.max_step, opt.modes
        )));
    }
    let mut x = x0.to_vec();
    let mut g = vec![0.0; n];
    let mut e = obj.value_gradient(&x, &mut g)?;
    let mut track: Vec<f64> = direction.iter().map(|a| a / dn).collect();
    let mut trust = opt.max_step;
    let mut lu = LuSolver::default();
    let mut mode: Option<Mode> = None;
    let mut it = 0;
    let rel = opt.saddle.rel_tol;
    while it < opt.max_iterations {
        let h = obj.hessian(&x)?;
        let mut modes = saddle::ritz_pairs_of(&h, opt.modes, &opt.saddle)?;
        if modes.is_empty() {
            break;
        }
        // curvature along each (possibly unconverged) Ritz vector: its
        // Rayleigh quotient
        for m in &mut modes {
            m.value = dot(&m.vector, &matvec(&h, &m.vector));
        }
        let scale = cholesky::max_diag(&h)
            .max(modes.iter().fold(0.0f64, |m, md| m.max(md.value.abs())))
            .max(f64::MIN_POSITIVE);
        let f = most_parallel(&modes, &track);
        let negative = modes.iter().filter(|m| m.value < -rel * scale).count();
        let followed_negative = modes[f].value < -rel * scale;
        mode = Some(modes[f].clone());
        if gmax(&g) <= opt.tol && negative == 1 && followed_negative {
            break;
        }
        it += 1;
        // in the region of the saddle (only the followed mode unstable):
        // Newton's step on the whole space (the EF step with exact modes),
        // capped at `max_step` and backtracked on |g|² as in
        // [`super::refine`] (a trust radius would cut it along the soft modes)
        if negative == 1 && followed_negative {
            let lv = modes[f].value;
            let mut best: Option<Trial> = None;
            for sigma in [0.0, -lv / 8.0, -lv / 4.0, -lv / 2.0] {
                let Some(y) = solve_lu(&h, &g, sigma, &mut lu) else {
                    continue;
                };
                if sigma == 0.0 {
                    let along = -dot(&y, &modes[f].vector);
                    let orient = if along < 0.0 { -1.0 } else { 1.0 };
                    track = modes[f].vector.iter().map(|v| orient * v).collect();
                }
                let p: Vec<f64> = y.iter().map(|v| -v).collect();
                if let Some(t) = backtrack_on_gradient(obj, &x, &g, &p, opt.max_step) {
                    // at least a quarter of the (capped) step
                    let full = t.alpha >= 0.25;
                    if best.as_ref().is_none_or(|b| t.g2 < b.g2) {
                        best = Some(t);
                    }
                    if full {
                        break;
                    }
                }
            }
            if let Some(t) = best {
                x = t.x;
                e = t.e;
                g.copy_from_slice(&t.g);
                continue;
            }
        }
        // the rest of the space: Newton when a computed mode is stable
        // (all unstable modes are then among the computed ones)
        let mut g_rest = g.clone();
        project_out(&mut g_rest, &modes);
        let all_unstable = modes.iter().all(|m| m.value < -rel * scale);
        let lowest = modes.iter().fold(f64::INFINITY, |m, md| m.min(md.value));
        let shift = if all_unstable {
            -lowest + 1e-3 * lowest.abs().max(1e-8 * scale)
        } else {
            0.0
        };
        let rest = match solve_rest(&h, &g_rest, shift, &mut lu) {
            Some(y) => y,
            None => solve_rest(&h, &g_rest, -lowest.min(0.0) + 1e-8 * scale, &mut lu)
                .unwrap_or_else(|| g_rest.iter().map(|v| v / scale).collect()),
        };
        let mut p: Vec<f64> = rest.iter().map(|v| -v).collect();
        project_out(&mut p, &modes);
        // along the computed modes (followed: uphill; others: downhill)
        let sign = dot(&modes[f].vector, &track).signum();
        let along: Vec<f64> = modes
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let gi = dot(&g, &m.vector);
                if i == f {
                    uphill(m.value, gi, if sign == 0.0 { 1.0 } else { sign })
                } else {
                    downhill(m.value, gi)
                }
            })
            .collect();
        // scale to the trust radius: a full (infinite) step is trust-sized
        let infinite = along.iter().any(|a| a.is_infinite());
        if infinite {
            p.iter_mut().for_each(|v| *v = 0.0);
        }
        for (m, &a) in modes.iter().zip(&along) {
            let a = if infinite {
                if a.is_infinite() {
                    a.signum()
                } else {
                    0.0
                }
            } else {
                a
            };
            p.iter_mut()
                .zip(&m.vector)
                .for_each(|(pi, vi)| *pi += a * vi);
        }
        let pmax = gmax(&p);
        if !(pmax > 0.0 && pmax.is_finite()) {
            break;
        }
        let moved = take_step(
            obj,
            &h,
            &mut x,
            &mut e,
            &mut g,
            &p,
            infinite,
            &mut trust,
            opt.max_step,
        );
        // track the followed mode, oriented along its uphill step
        let orient = if along[f] < 0.0 { -1.0 } else { 1.0 };
        track = modes[f].vector.iter().map(|v| orient * v).collect();
        if !moved {
            break;
        }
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
        mode: mode.map(|m| m.vector),
        iterations: it,
        gradient_calls: 0,
        hvps: 0,
    })
}

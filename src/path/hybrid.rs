//! A single-ended search for a first-order saddle that works where the
//! lowest Hessian modes form a dense cluster: hybrid eigenvector following
//! (OPTIM's `BFGSTS`; Munro & Wales, Phys. Rev. B 59, 3969 (1999); pele's
//! `FindTransitionState`) on Hessian-vector products only.
//!
//! Each iteration
//! 1. finds the lowest Hessian modes at `x` by matrix-free Lanczos
//!    ([`crate::linalg::lanczos`]) started from the previous mode, and keeps
//!    following the mode of the previous iteration: among the lowest Ritz
//!    pairs with negative curvature, the one with the largest overlap with it
//!    (the band's tangent at the first iteration). In a cluster of nearly
//!    equal unstable modes the lowest one changes identity from step to step;
//!    the overlap keeps the same one;
//! 2. steps uphill along that mode `v` (curvature `λ`, slope `F = g·v`) by
//!    the eigenvector-following step `2F / (|λ| + √(λ² + 4F²))`, capped by a
//!    trust radius that grows by 1.1 when the change of `F` agrees with `λ`
//!    and shrinks by 1.1 when it does not; where `λ ≥ 0` the step is the full
//!    radius (OPTIM's `MAXMAX`);
//! 3. minimises the energy in the space orthogonal to `v` by L-BFGS (memory
//!    kept across iterations, steps capped and backtracked on the energy):
//!    `tangent_steps[0]` steps while the mode still turns (overlap with the
//!    previous one below `converged_overlap`), `tangent_steps[1]` once it has
//!    settled. This is what removes the other unstable directions of a band
//!    top: they are descended. Where the orthogonal gradient vanishes with
//!    another unstable mode left (a symmetric point), a small step down
//!    along it breaks the symmetry.
//!
//! Converged when `max|g_i| <= tol` at negative curvature along `v`; then an
//! iterative index check ([`index_check`]: Lanczos on Hessian-vector products
//! for the lowest eigenvalues until a non-negative one is resolved, OPTIM's
//! `CHECKINDEX`) must find exactly one negative eigenvalue; if it finds more,
//! the search steps down along the second one and goes on. The cost (value
//! and gradient calls, Hessian-vector products) is counted and returned.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::stationary::StationaryPoint;
use crate::error::{check_finite, DsmError, Result};
use crate::linalg::lanczos::{self, LanczosOptions, RitzPair};
use crate::linalg::lobpcg;
use crate::linalg::precond::Preconditioner;
use crate::solve::lbfgs::{two_loop, two_loop_with, Pairs};
use crate::solve::{dot, norms, Counted, Objective};

/// Options of [`index_check`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IndexOptions {
    /// An eigenvalue counts as negative when `θ < −rel_tol ‖H‖` (so the zero
    /// modes of unbroken symmetries are not counted). Default `1e-6`.
    pub rel_tol: f64,
    /// Largest number of eigenvalues resolved (the index reported is at most
    /// this). Default 6.
    pub max_index: usize,
    /// Lanczos options of each run (its `wanted`/`vectors` are set to 1).
    /// Default: at most 100 steps, relative residual 0.1.
    pub lanczos: LanczosOptions,
}

impl Default for IndexOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-6,
            max_index: 6,
            lanczos: LanczosOptions {
                max_steps: 100,
                min_steps: 4,
                rel_residual: 0.1,
                ..Default::default()
            },
        }
    }
}

/// Outcome of [`index_check`].
#[derive(Clone, Debug, PartialEq)]
pub struct IndexCheck {
    /// Number of negative eigenvalues found (at most `max_index`).
    pub index: usize,
    /// The eigenvalues found, in the order found (ascending up to
    /// rounding): the `index` negative ones and the first non-negative one.
    pub lowest: Vec<f64>,
    /// The corresponding Ritz pairs (unit vectors).
    pub pairs: Vec<RitzPair>,
    /// True when every run resolved its pair (see [`lanczos`]).
    pub resolved: bool,
    /// Estimate of `‖H‖`.
    pub norm: f64,
    /// Hessian-vector products spent.
    pub hvps: usize,
}

/// The Hessian index of `obj` at `x` by Lanczos on Hessian-vector products
/// with successive deflation: the lowest eigenpair, then the lowest of the
/// Hessian on the complement of the pairs found (from a fresh start), and
/// so on until one is not negative or `max_index` are negative. A single
/// Krylov sequence holds one vector of each eigenspace and so cannot count
/// a degenerate cluster of unstable modes; the deflated restarts can.
/// `start` (e.g. the expected unstable mode) is mixed with a generic vector
/// for the first run.
pub fn index_check(
    obj: &dyn Objective,
    x: &[f64],
    start: Option<&[f64]>,
    opt: &IndexOptions,
) -> Result<IndexCheck> {
    index_check_with(obj, x, start, opt, None)
}

/// [`index_check`] with each run by LOBPCG preconditioned with `precond`
/// when given (for stiff Hessians; Lanczos otherwise).
pub fn index_check_with(
    obj: &dyn Objective,
    x: &[f64],
    start: Option<&[f64]>,
    opt: &IndexOptions,
    precond: Option<&dyn Preconditioner>,
) -> Result<IndexCheck> {
    crate::solve::check_start(obj, x)?;
    if !(opt.rel_tol >= 0.0 && opt.rel_tol.is_finite()) || opt.max_index == 0 {
        return Err(DsmError::invalid(format!(
            "index check needs rel_tol >= 0 and max_index >= 1 (got {opt:?})"
        )));
    }
    let n = obj.dim();
    let mut s = lanczos::default_start(n, 1);
    if let Some(v) = start {
        if v.len() != n {
            return Err(DsmError::shape(format!(
                "index check start has {} entries, the objective {n}",
                v.len()
            )));
        }
        check_finite("index check start", v)?;
        let nv = dot(v, v).sqrt();
        if nv > 0.0 {
            s.iter_mut()
                .zip(v)
                .for_each(|(a, b)| *a = 0.3 * *a + b / nv);
        }
    }
    // successive deflation: the lowest eigenpair, then the lowest on the
    // complement of those found, until one is not negative
    let lo = LanczosOptions {
        wanted: 1,
        vectors: 1,
        ..opt.lanczos
    };
    let (mut pairs, mut hvps, mut norm, mut resolved) = (Vec::<RitzPair>::new(), 0, 0.0f64, true);
    let mut negative = 0;
    while pairs.len() < n {
        let deflate: Vec<Vec<f64>> = pairs.iter().map(|p| p.vector.clone()).collect();
        let s = if pairs.is_empty() {
            s.clone()
        } else {
            lanczos::default_start(n, pairs.len() + 1)
        };
        let hvp = |v: &[f64], out: &mut [f64]| obj.hvp(x, v, out);
        let r = match precond {
            Some(t) => lobpcg::lowest_pair_preconditioned(n, Some(&s), &deflate, &lo, t, hvp)?,
            None => lanczos::lowest_pairs_deflated(n, Some(&s), &deflate, &lo, hvp)?,
        };
        hvps += r.products;
        norm = norm.max(r.norm);
        resolved &= r.resolved;
        let Some(p) = r.pairs.into_iter().next() else {
            break;
        };
        let is_negative = p.value < -opt.rel_tol * norm;
        pairs.push(p);
        if !is_negative {
            break;
        }
        negative += 1;
        if negative >= opt.max_index {
            break;
        }
    }
    Ok(IndexCheck {
        index: negative,
        lowest: pairs.iter().map(|p| p.value).collect(),
        pairs,
        resolved,
        norm,
        hvps,
    })
}

/// Options of [`search`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HybridOptions {
    /// Converged when `max|g_i| <= tol` (force units). Default `1e-6`.
    pub tol: f64,
    /// Outer iterations (mode, uphill step, tangent minimisation). Default 300.
    pub max_iterations: usize,
    /// Largest uphill step along the mode (length; OPTIM's `MAXMAX`), also
    /// the initial trust radius. Default 0.1.
    pub max_uphill: f64,
    /// Smallest trust radius of the uphill step (length). Default `1e-4`.
    pub min_uphill: f64,
    /// Tangent-space L-BFGS steps per iteration while the mode still turns
    /// and once it has settled. Default `[10, 50]`.
    pub tangent_steps: [usize; 2],
    /// Largest change of any variable in one tangent-space step (length). Default 0.1.
    pub tangent_max_step: f64,
    /// Tangent-space L-BFGS memory (pairs). Default 10.
    pub tangent_memory: usize,
    /// The mode counts as settled when its overlap with the previous one
    /// exceeds this. Default 0.999.
    pub converged_overlap: f64,
    /// Lowest Ritz pairs considered when tracking the mode by overlap. Default 4.
    pub track: usize,
    /// Lanczos options of the mode search of each iteration (its `vectors`
    /// is set to `track`). Default: at most 20 steps, stop at a relative
    /// residual of 0.01 or a relative change of the lowest value below `1e-4`.
    pub mode: LanczosOptions,
    /// The final index check.
    pub check: IndexOptions,
}

impl Default for HybridOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            max_iterations: 300,
            max_uphill: 0.1,
            min_uphill: 1e-4,
            tangent_steps: [10, 50],
            tangent_max_step: 0.1,
            tangent_memory: 10,
            converged_overlap: 0.999,
            track: 4,
            mode: LanczosOptions {
                max_steps: 20,
                min_steps: 3,
                rel_residual: 1e-2,
                value_tol: 1e-4,
                ..Default::default()
            },
            check: IndexOptions::default(),
        }
    }
}

impl HybridOptions {
    fn validate(&self) -> Result<()> {
        let pos = |v: f64| v > 0.0 && v.is_finite();
        if !(pos(self.tol)
            && pos(self.max_uphill)
            && pos(self.min_uphill)
            && self.min_uphill <= self.max_uphill
            && pos(self.tangent_max_step)
            && self.tangent_memory >= 1
            && self.track >= 1)
        {
            return Err(DsmError::invalid(format!(
                "hybrid saddle search needs tol, max_uphill, tangent_max_step > 0, \
                 0 < min_uphill <= max_uphill, tangent_memory >= 1 and track >= 1 (got {self:?})"
            )));
        }
        Ok(())
    }
}

fn gmax(v: &[f64]) -> f64 {
    norms(v).0
}

/// `v − (v·u) u` for a unit `u`.
fn project(v: &[f64], u: &[f64]) -> Vec<f64> {
    let c = dot(v, u);
    v.iter().zip(u).map(|(a, b)| a - c * b).collect()
}

/// A point with its energy and gradient.
struct Point {
    x: Vec<f64>,
    e: f64,
    g: Vec<f64>,
}

/// The mode followed at `p`: Lanczos (LOBPCG with `precond`) from `prev`, then among the lowest
/// pairs with negative curvature the one most parallel to `prev` (the
/// lowest pair when none is negative), oriented along `prev`. Returns it,
/// its overlap with `prev`, the other negative pairs and the estimate of `‖H‖`.
fn follow_mode(
    obj: &dyn Objective,
    p: &Point,
    prev: &[f64],
    opt: &HybridOptions,
    precond: Option<&dyn Preconditioner>,
) -> Result<(RitzPair, f64, Vec<RitzPair>, f64)> {
    let lo = LanczosOptions {
        vectors: opt.track.max(opt.mode.wanted),
        ..opt.mode
    };
    let hvp = |v: &[f64], out: &mut [f64]| obj.hvp(&p.x, v, out);
    let r = match precond {
        // preconditioned: one pair from the previous mode (LOBPCG stays
        // near its start inside a cluster, which is the tracking)
        Some(t) => lobpcg::lowest_pair_preconditioned(obj.dim(), Some(prev), &[], &lo, t, hvp)?,
        None => lanczos::lowest_pairs(obj.dim(), Some(prev), &lo, hvp)?,
    };
    let negative_tol = -1e-12 * r.norm;
    let mut pairs = r.pairs;
    let pick = pairs
        .iter()
        .enumerate()
        .filter(|(_, q)| q.value < negative_tol)
        .max_by(|a, b| {
            dot(&a.1.vector, prev)
                .abs()
                .total_cmp(&dot(&b.1.vector, prev).abs())
        })
        .map(|(i, _)| i)
        .unwrap_or(0);
    let mut mode = pairs.swap_remove(pick);
    let overlap = dot(&mode.vector, prev);
    if overlap < 0.0 {
        mode.vector.iter_mut().for_each(|a| *a = -*a);
    }
    let others = pairs
        .into_iter()
        .filter(|q| q.value < negative_tol)
        .collect();
    Ok((mode, overlap.abs(), others, r.norm))
}

/// L-BFGS in the space orthogonal to a unit vector, its memory kept across
/// calls (pele's transverse walker).
struct Tangent {
    pairs: Pairs,
    memory: usize,
    gamma: Option<f64>,
}

impl Tangent {
    /// Up to `steps` energy-decreasing steps from `p` orthogonal to `v`
    /// (`curvature`: an estimate of the largest Hessian eigenvalue, whose
    /// inverse scales the first step); returns true when the orthogonal
    /// gradient reached `tol`.
    #[allow(clippy::too_many_arguments)]
    fn minimise(
        &mut self,
        obj: &dyn Objective,
        p: &mut Point,
        v: &[f64],
        steps: usize,
        tol: f64,
        max_step: f64,
        curvature: f64,
        precond: Option<&dyn Preconditioner>,
    ) -> Result<bool> {
        let n = p.x.len();
        let mut gt = vec![0.0; n];
        let mut failure: Option<DsmError> = None;
        let mut tz = vec![0.0; n];
        for _ in 0..steps {
            let pg = project(&p.g, v);
            let pgmax = gmax(&pg);
            if pgmax <= tol {
                return Ok(true);
            }
            let gamma = match self.pairs.back() {
                Some((s, y, _)) => dot(s, y) / dot(y, y),
                None => self.gamma.unwrap_or(1.0 / curvature.max(f64::MIN_POSITIVE)),
            };
            let hg = match precond {
                // H_0 = P T P: the preconditioner in the space orthogonal to v
                Some(t) => two_loop_with(&self.pairs, &pg, &mut |q| {
                    let pq = project(q, v);
                    if let Err(e) = t.apply(&pq, &mut tz) {
                        failure = Some(e);
                    }
                    q.copy_from_slice(&project(&tz, v));
                }),
                None => two_loop(&self.pairs, &pg, gamma),
            };
            if let Some(e) = failure.take() {
                return Err(e);
            }
            let mut d: Vec<f64> = project(&hg, v).iter().map(|a| -a).collect();
            if !(dot(&d, &pg) < 0.0) {
                self.pairs.clear();
                d = pg.iter().map(|a| -gamma * a).collect();
            }
            let dmax = gmax(&d);
            if dmax > max_step {
                d.iter_mut().for_each(|a| *a *= max_step / dmax);
            }
            let mut accepted = None;
            for _ in 0..20 {
                let xt: Vec<f64> = p.x.iter().zip(&d).map(|(a, b)| a + b).collect();
                let et = obj.value_gradient(&xt, &mut gt)?;
                if et <= p.e + 4.0 * f64::EPSILON * p.e.abs() {
                    accepted = Some((xt, et));
                    break;
                }
                // the model overshot: forget the curvature and shorten the
                // step to the minimum of the quadratic through the energy
                // and slope at x and the energy at x + d (at most halved)
                self.pairs.clear();
                let slope = dot(&d, &pg);
                let rise = et - p.e - slope;
                let alpha = if rise > 0.0 && slope < 0.0 {
                    (-slope / (2.0 * rise)).clamp(1e-6, 0.5)
                } else {
                    0.5
                };
                d.iter_mut().for_each(|a| *a *= alpha);
            }
            let Some((xt, et)) = accepted else {
                return Ok(false);
            };
            let s: Vec<f64> = xt.iter().zip(&p.x).map(|(a, b)| a - b).collect();
            let pgt = project(&gt, v);
            let y: Vec<f64> = pgt.iter().zip(&pg).map(|(a, b)| a - b).collect();
            let sy = dot(&s, &y);
            if sy > 1e-12 * norms(&s).1 * norms(&y).1 && sy > 0.0 {
                if self.pairs.len() == self.memory {
                    self.pairs.pop_front();
                }
                self.gamma = Some(sy / dot(&y, &y));
                self.pairs.push_back((s, y, 1.0 / sy));
            }
            p.x = xt;
            p.e = et;
            p.g.copy_from_slice(&gt);
        }
        Ok(gmax(&project(&p.g, v)) <= tol)
    }
}

/// Searches from `x0` for a first-order saddle of `obj` (see the module
/// doc); `guess` is the expected unstable direction (e.g. a band's tangent
/// at its maximum; `None`: the lowest mode). Returns the last point whether
/// or not it converged ([`StationaryPoint::converged`]), with the index
/// check's result and the cost; errors on bad input or when `obj` fails.
pub fn search(
    obj: &dyn Objective,
    x0: &[f64],
    guess: Option<&[f64]>,
    opt: &HybridOptions,
) -> Result<StationaryPoint> {
    search_with(obj, x0, guess, opt, None)
}

/// [`search`] preconditioned by `precond` (e.g. [`ShiftedCholesky`] at `x0`)
/// when given: the modes and the index check by LOBPCG, and `P T P` as the
/// tangent-space L-BFGS's initial inverse Hessian. For stiff problems
/// (shells), where the plain Krylov and L-BFGS iterations need hundreds of
/// products per low mode.
///
/// [`ShiftedCholesky`]: crate::linalg::precond::ShiftedCholesky
pub fn search_with(
    obj: &dyn Objective,
    x0: &[f64],
    guess: Option<&[f64]>,
    opt: &HybridOptions,
    precond: Option<&dyn Preconditioner>,
) -> Result<StationaryPoint> {
    crate::solve::check_start(obj, x0)?;
    opt.validate()?;
    let n = obj.dim();
    let mut prev = match guess {
        Some(d) => {
            if d.len() != n {
                return Err(DsmError::shape(format!(
                    "the guessed direction has {} entries, the objective {n}",
                    d.len()
                )));
            }
            check_finite("guessed direction", d)?;
            let nd = dot(d, d).sqrt();
            if !(nd > 0.0) {
                return Err(DsmError::invalid("the guessed direction must be nonzero"));
            }
            d.iter().map(|a| a / nd).collect()
        }
        None => lanczos::default_start(n, 0),
    };
    let counted = Counted::new(obj);
    let obj: &dyn Objective = &counted;
    let mut g = vec![0.0; n];
    let e = obj.value_gradient(x0, &mut g)?;
    let mut p = Point {
        x: x0.to_vec(),
        e,
        g,
    };
    let mut tangent = Tangent {
        pairs: Pairs::new(),
        memory: opt.tangent_memory,
        gamma: None,
    };
    let mut trust = opt.max_uphill;
    let mut check: Option<IndexCheck> = None;
    let mut it = 0;
    while it < opt.max_iterations {
        it += 1;
        let (mode, overlap, others, norm) = follow_mode(obj, &p, &prev, opt, precond)?;
        let (v, lambda) = (mode.vector, mode.value);
        prev.clone_from(&v);
        if gmax(&p.g) <= opt.tol && lambda < 0.0 {
            let c = index_check_with(obj, &p.x, Some(&v), &opt.check, precond)?;
            let second = (c.index >= 2).then(|| c.pairs.get(1).cloned()).flatten();
            let done = c.index == 1 && c.resolved;
            check = Some(c);
            if done {
                break;
            }
            match second {
                // a higher-order saddle: step down along the second unstable mode
                Some(q) => step_down(obj, &mut p, &q.vector, 0.5 * opt.max_uphill)?,
                None => break,
            }
            continue;
        }
        // uphill along v
        let f = dot(&p.g, &v);
        let h = if lambda < 0.0 {
            let h = 2.0 * f / (lambda.abs() + (lambda * lambda + 4.0 * f * f).sqrt());
            h.clamp(-trust, trust)
        } else if f < 0.0 {
            -trust
        } else {
            trust
        };
        if h != 0.0 {
            let xt: Vec<f64> = p.x.iter().zip(&v).map(|(a, b)| a + h * b).collect();
            p.e = obj.value_gradient(&xt, &mut p.g)?;
            p.x = xt;
            if lambda < 0.0 {
                // trust ratio of the curvature model along v (pele/OPTIM)
                let fnew = dot(&p.g, &v);
                let a1 = (1.0 - (fnew - f) / (h * lambda)).abs();
                let a2 = (1.0 - (-fnew - f) / (h * lambda)).abs();
                trust = if a1.min(a2) > 2.0 {
                    (trust / 1.1).max(opt.min_uphill)
                } else {
                    (trust * 1.1).min(opt.max_uphill)
                };
            }
        }
        // minimise in the space orthogonal to v
        let steps = if overlap > opt.converged_overlap {
            opt.tangent_steps[1]
        } else {
            opt.tangent_steps[0]
        };
        let flat = tangent.minimise(
            obj,
            &mut p,
            &v,
            steps,
            opt.tol,
            opt.tangent_max_step,
            norm,
            precond,
        )?;
        if flat {
            // at a symmetric point of the orthogonal space with another
            // unstable mode left: break the symmetry downhill along it
            if let Some(q) = others.iter().find(|q| dot(&q.vector, &v).abs() < 0.5) {
                let u = project(&q.vector, &v);
                let nu = dot(&u, &u).sqrt();
                if nu > 0.5 {
                    // the slope along u is below tol here, so with negative
                    // curvature a step of 0.1 max_uphill goes down
                    let u: Vec<f64> = u.iter().map(|a| a / nu).collect();
                    step_down(obj, &mut p, &u, 0.1 * opt.max_uphill)?;
                }
            }
        }
    }
    let check = match check {
        Some(c) if gmax(&p.g) <= opt.tol => c,
        _ => index_check_with(obj, &p.x, Some(&prev), &opt.check, precond)?,
    };
    let grad_max = gmax(&p.g);
    Ok(StationaryPoint {
        converged: grad_max <= opt.tol && check.index == 1 && check.resolved,
        index: check.index,
        lowest: check.lowest,
        mode: Some(prev),
        x: p.x,
        energy: p.e,
        grad_max,
        iterations: it,
        gradient_calls: counted.gradients(),
        hvps: counted.hvps(),
    })
}

/// Moves `p` by `len` along the unit `u`, downhill by the gradient's sign
/// (`+u` when the slope is zero), and evaluates there.
fn step_down(obj: &dyn Objective, p: &mut Point, u: &[f64], len: f64) -> Result<()> {
    let s = if dot(&p.g, u) > 0.0 { -len } else { len };
    let xt: Vec<f64> = p.x.iter().zip(u).map(|(a, b)| a + s * b).collect();
    p.e = obj.value_gradient(&xt, &mut p.g)?;
    p.x = xt;
    Ok(())
}

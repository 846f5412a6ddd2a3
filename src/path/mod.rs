//! Minimum energy paths between two minima (thesis §3.2.3): the nudged elastic
//! band with the improved tangent and a climbing image ([`neb`], Box 3.3) and
//! the string method with cubic-spline reparametrisation and a final climbing
//! step ([`string`], Box 3.4), plus a first-order-saddle check ([`saddle`]).
//!
//! A path is a list of images, each a vector of the objective's length
//! (`dim`, 0-based); images 0 and `m` are the fixed end states. Energies of the
//! images are evaluated in parallel (rayon), one objective evaluation each.
//! Both methods move the images with FIRE or a force-based L-BFGS
//! ([`PathOptimizer`]) on the projected forces (the NEB force is not a
//! gradient, so line searches do not apply).

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod budget;
pub mod dneb;
pub mod follow;
pub mod hybrid;
pub mod neb;
pub mod newton_step;
pub mod order;
pub mod pipeline;
pub mod refine;
pub mod rollback;
pub mod saddle;
pub mod spline;
pub mod stationary;
pub mod string;

use rayon::prelude::*;

use crate::error::{check_finite, DsmError, Result, Status};
use crate::progress::Progress;
use crate::solve::fire::{Fire, FireOptions};
use crate::solve::lbfgs::ForceLbfgs;
use crate::solve::{dot, Objective};
pub use rollback::RollbackOptions;
pub use stationary::StationaryPoint;

/// How the images are moved by their (projected) forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathOptimizer {
    /// FIRE damped dynamics (robust; the thesis's LAMMPS runs use damped dynamics too).
    Fire(FireOptions),
    /// L-BFGS on the force without line search (ASE-style; much faster on stiff
    /// shells): `memory` pairs, steps capped at `max_step` per component.
    Lbfgs {
        /// Number of stored pairs.
        memory: usize,
        /// Largest change of any variable in one step (length units).
        max_step: f64,
    },
    /// Hessian-preconditioned steps: each image solves a shifted Newton system
    /// with its exact sparse Hessian perpendicular to its tangent
    /// ([`newton_step`]); one Hessian and one sparse Cholesky per image and
    /// iteration, but 10–100× fewer iterations on stiff shells.
    Newton {
        /// Largest change of any variable in one step (length units).
        max_step: f64,
        /// Iterations each image's factorisation serves (≥ 1; 1 = a fresh
        /// Hessian and Cholesky every iteration). With `k > 1` an image
        /// keeps its factor as the preconditioner of the next `k − 1` steps
        /// (a modified Newton step, still downhill: the factor is positive
        /// definite), refreshed early when the step factor is cut; the band
        /// then holds one factor per image (refused up front, falling back
        /// to `k = 1`, when they would not fit a quarter of the memory).
        refresh: usize,
    },
}

impl Default for PathOptimizer {
    fn default() -> Self {
        Self::Fire(FireOptions::default())
    }
}

/// A stepping state for a [`PathOptimizer`].
pub(crate) enum Stepper {
    Fire(Fire),
    Lbfgs(ForceLbfgs),
    Newton(newton_step::NewtonStepper),
}

impl Stepper {
    pub(crate) fn new(opt: &PathOptimizer, n: usize) -> Result<Self> {
        Ok(match opt {
            PathOptimizer::Fire(f) => Self::Fire(Fire::new(n, f)?),
            PathOptimizer::Lbfgs { memory, max_step } => {
                Self::Lbfgs(ForceLbfgs::new(*memory, *max_step)?)
            }
            PathOptimizer::Newton { max_step, refresh } => {
                Self::Newton(newton_step::NewtonStepper::new(*max_step)?.with_refresh(*refresh)?)
            }
        })
    }
    /// True for the Hessian-preconditioned stepper (the driver computes its
    /// step with [`newton_step::image_steps`] and calls [`Stepper::apply`]).
    pub(crate) fn is_newton(&self) -> bool {
        matches!(self, Self::Newton(_))
    }
    /// Steps of the Newton stepper's images (see [`newton_step::image_steps`]);
    /// for other steppers a fresh symbolic cache is used.
    pub(crate) fn newton_steps(
        &self,
        obj: &dyn Objective,
        images: &[newton_step::ImageData],
    ) -> Result<Vec<f64>> {
        match self {
            Self::Newton(s) => newton_step::image_steps(obj, images, s.cache(), s.reuse()),
            _ => newton_step::image_steps(
                obj,
                images,
                &Default::default(),
                &newton_step::Reuse::default(),
            ),
        }
    }
    /// A force step (FIRE, L-BFGS). The drivers never call it for Newton, which
    /// needs Hessians ([`Stepper::newton_steps`]); there `f` would be taken as
    /// the step itself, without adapting the step factor.
    pub(crate) fn step(&mut self, x: &mut [f64], f: &[f64]) {
        match self {
            Self::Fire(s) => s.step(x, f),
            Self::Lbfgs(s) => s.step(x, f),
            Self::Newton(s) => s.apply_fixed(x, f),
        }
    }
    /// Applies a precomputed Newton step `d` (`fmax`: current largest force component).
    pub(crate) fn apply(&mut self, x: &mut [f64], d: &[f64], fmax: f64) {
        match self {
            Self::Newton(s) => s.apply(x, d, fmax),
            other => other.step(x, d),
        }
    }
    /// The variables were moved externally (string reparametrisation): FIRE keeps
    /// its velocities, L-BFGS its pairs but not the one spanning the move.
    pub(crate) fn remapped(&mut self) {
        match self {
            Self::Lbfgs(s) => s.forget_last(),
            Self::Newton(s) => s.reset(),
            Self::Fire(_) => {}
        }
    }
    /// Multiplies the step cap by `factor` (after a rollback).
    pub(crate) fn scale_max_step(&mut self, factor: f64) {
        match self {
            Self::Fire(s) => s.scale_max_step(factor),
            Self::Lbfgs(s) => s.scale_max_step(factor),
            Self::Newton(s) => s.scale_max_step(factor),
        }
    }
    /// Forget velocities / curvature (after the force law or the variables changed).
    pub(crate) fn reset(&mut self) {
        match self {
            Self::Fire(s) => s.stop(),
            Self::Lbfgs(s) => s.reset(),
            Self::Newton(s) => s.reset(),
        }
    }
}

/// The outcome of a path calculation.
#[derive(Clone, Debug, PartialEq)]
pub struct PathResult {
    /// Images `0..=m`, each of length `dim`.
    pub images: Vec<Vec<f64>>,
    /// Energy of every image.
    pub energies: Vec<f64>,
    /// Cumulative Euclidean arc length along the images (0 at image 0).
    pub arc_length: Vec<f64>,
    /// The thesis's reaction coordinate `s = Σ_k |a_k − a_k⁰|` (L1 distance of
    /// every image from image 0, summed over DOFs).
    pub s_l1: Vec<f64>,
    /// Index of the highest-energy image (the climbing image / transition state).
    pub ts_index: usize,
    /// Barrier `E[ts] − E[0]` (energy units).
    pub barrier: f64,
    /// Per iteration: the largest component of the perpendicular potential force
    /// over the interior images, and the largest image energy.
    pub history: Vec<(f64, f64)>,
    /// Iterations performed.
    pub iterations: usize,
    /// True when the force tolerance was reached.
    pub converged: bool,
    /// Rollbacks of the divergence guard ([`RollbackOptions`]) during the run.
    pub rollbacks: usize,
}

/// Straight-line initial path with `m + 1` images from `a` to `b` (Box 3.3 step 1).
pub fn linear_path(a: &[f64], b: &[f64], m: usize) -> Result<Vec<Vec<f64>>> {
    if a.len() != b.len() {
        return Err(DsmError::shape(format!(
            "end states have {} and {} entries",
            a.len(),
            b.len()
        )));
    }
    if m < 2 {
        return Err(DsmError::invalid(format!(
            "a path needs m >= 2 segments (at least one movable image), got m = {m}"
        )));
    }
    Ok((0..=m)
        .map(|i| {
            let t = i as f64 / m as f64;
            a.iter()
                .zip(b)
                .map(|(x, y)| (1.0 - t) * x + t * y)
                .collect()
        })
        .collect())
}

/// Checks a band: at least 3 images, all of length `obj.dim()`, finite.
pub fn check_images(obj: &dyn Objective, images: &[Vec<f64>]) -> Result<()> {
    if images.len() < 3 {
        return Err(DsmError::invalid(format!(
            "a path needs at least 3 images (two end states and one movable), got {}",
            images.len()
        )));
    }
    for (i, im) in images.iter().enumerate() {
        if im.len() != obj.dim() {
            return Err(DsmError::shape(format!(
                "image {i} has {} entries, the objective has dim = {} (all images must have the same size)",
                im.len(),
                obj.dim()
            )));
        }
        check_finite(&format!("image {i}"), im)?;
    }
    Ok(())
}

/// Energies and gradients of `images` (in parallel). Returns `(energies, gradients)`.
pub fn evaluate(obj: &dyn Objective, images: &[Vec<f64>]) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let out: Result<Vec<(f64, Vec<f64>)>> = images
        .par_iter()
        .map(|im| {
            let mut g = vec![0.0; im.len()];
            let e = obj.value_gradient(im, &mut g)?;
            Ok((e, g))
        })
        .collect();
    Ok(out?.into_iter().unzip())
}

/// Energies and gradients of a set of images.
pub(crate) type Evaluation = (Vec<f64>, Vec<Vec<f64>>);

/// Like [`evaluate`], but a non-finite energy or gradient (an image crushed
/// by a runaway step) gives `Ok(None)` instead of an error, so the driver can
/// roll back; other errors pass through.
pub(crate) fn evaluate_or_diverged(
    obj: &dyn Objective,
    images: &[Vec<f64>],
) -> Result<Option<Evaluation>> {
    match evaluate(obj, images) {
        Ok((e, g)) => {
            let finite = e.iter().all(|v| v.is_finite())
                && g.iter().all(|gi| gi.iter().all(|v| v.is_finite()));
            Ok(finite.then_some((e, g)))
        }
        Err(err) if err.status == Status::NonFinite => Ok(None),
        Err(err) => Err(err),
    }
}

/// Errors of a step that the divergence guard handles by a rollback (a
/// non-finite value or a failed factorisation after a runaway step).
fn recoverable(e: &DsmError) -> bool {
    matches!(e.status, Status::NonFinite | Status::NumericalFailure)
}

/// One guarded step of a path driver: sets the guard's energy ceiling on the
/// first call (`e_end`: the lower end state's energy), judges the state
/// `(fmax, emax)` and, when it may continue, moves `x` with the stepper: by
/// `force` for FIRE and L-BFGS, by Newton steps of `images` (the movable
/// images as evaluated, in the order `x` concatenates them) for Newton. A
/// Newton step that fails with a non-finite value or a failed factorisation
/// counts as a divergence. Returns the guard's verdict.
#[allow(clippy::too_many_arguments)]
pub(crate) fn guarded_step(
    obj: &dyn Objective,
    guard: &mut rollback::Rollback,
    stepper: &mut Stepper,
    x: &mut [f64],
    (fmax, emax): (f64, f64),
    e_end: f64,
    force: &[f64],
    images: &[newton_step::ImageData],
) -> Result<rollback::Verdict> {
    use rollback::Verdict;
    if !guard.has_ceiling() {
        guard.set_ceiling(emax, e_end);
    }
    let verdict = guard.check(x, Some((fmax, emax)), stepper);
    if verdict != Verdict::Continue {
        return Ok(verdict);
    }
    if !stepper.is_newton() {
        stepper.step(x, force);
        return Ok(Verdict::Continue);
    }
    match stepper.newton_steps(obj, images) {
        Ok(d) => {
            stepper.apply(x, &d, fmax);
            Ok(Verdict::Continue)
        }
        Err(e) if recoverable(&e) => Ok(guard.check(x, None, stepper)),
        Err(e) => Err(e),
    }
}

/// After a relaxation that did not converge, loads an evaluated band that did
/// not diverge into `movable` (the images that `x` concatenates) and their
/// `energies`: the last state `x` if it evaluates finite and below the
/// guard's energy ceiling (and `restore` is false), else the guard's best.
pub(crate) fn settle(
    obj: &dyn Objective,
    guard: &rollback::Rollback,
    x: &mut [f64],
    movable: &mut [Vec<f64>],
    energies: &mut [f64],
    restore: bool,
    what: &str,
) -> Result<()> {
    let dim = obj.dim();
    let mut restore = restore;
    loop {
        if restore {
            guard.restore_best(x);
        }
        for (k, im) in movable.iter_mut().enumerate() {
            im.copy_from_slice(&x[k * dim..(k + 1) * dim]);
        }
        match evaluate_or_diverged(obj, movable)? {
            Some((e, _)) if restore || !guard.above_ceiling(max_of(&e)) => {
                energies.copy_from_slice(&e);
                return Ok(());
            }
            Some(_) | None if !restore => restore = true,
            _ => {
                return Err(DsmError::non_finite(format!(
                    "{what}: the best band no longer evaluates to finite values"
                )))
            }
        }
    }
}

/// Largest entry (−∞ for an empty slice).
pub(crate) fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// The improved tangent of Henkelman & Jónsson, J. Chem. Phys. 113, 9978
/// (2000), eqs. 8–11, at image `i` (interior), normalised; also returns the
/// two segment lengths `(|R_{i+1} − R_i|, |R_i − R_{i−1}|)`.
pub fn improved_tangent(images: &[Vec<f64>], e: &[f64], i: usize) -> (Vec<f64>, f64, f64) {
    let tp = sub(&images[i + 1], &images[i]);
    let tm = sub(&images[i], &images[i - 1]);
    let (ep, e0, em) = (e[i + 1], e[i], e[i - 1]);
    let mut t: Vec<f64> = if ep > e0 && e0 > em {
        tp.clone()
    } else if ep < e0 && e0 < em {
        tm.clone()
    } else {
        let dmax = (ep - e0).abs().max((em - e0).abs());
        let dmin = (ep - e0).abs().min((em - e0).abs());
        let (wp, wm) = if ep > em { (dmax, dmin) } else { (dmin, dmax) };
        tp.iter().zip(&tm).map(|(a, b)| wp * a + wm * b).collect()
    };
    let mut n = norm(&t);
    if !(n > 0.0) {
        // flat energies: plain bisector
        t = tp.iter().zip(&tm).map(|(a, b)| a + b).collect();
        n = norm(&t).max(1e-300);
    }
    t.iter_mut().for_each(|v| *v /= n);
    (t, norm(&tp), norm(&tm))
}

/// `−g + (g·τ) τ`: the potential force perpendicular to the path.
pub fn perpendicular_force(g: &[f64], tau: &[f64]) -> Vec<f64> {
    let gt = dot(g, tau);
    g.iter().zip(tau).map(|(gi, ti)| -gi + gt * ti).collect()
}

/// `−g + 2 (g·τ) τ`: the climbing-image force (thesis eq. 3.33).
pub fn climbing_force(g: &[f64], tau: &[f64]) -> Vec<f64> {
    let gt = dot(g, tau);
    g.iter()
        .zip(tau)
        .map(|(gi, ti)| -gi + 2.0 * gt * ti)
        .collect()
}

/// Assembles a [`PathResult`] from final images and energies.
pub(crate) fn finish(
    images: Vec<Vec<f64>>,
    energies: Vec<f64>,
    history: Vec<(f64, f64)>,
    iterations: usize,
    converged: bool,
) -> PathResult {
    let mut arc = vec![0.0];
    for w in images.windows(2) {
        arc.push(arc.last().unwrap() + norm(&sub(&w[1], &w[0])));
    }
    let s_l1 = images
        .iter()
        .map(|im| im.iter().zip(&images[0]).map(|(a, b)| (a - b).abs()).sum())
        .collect();
    let ts_index = (0..energies.len())
        .max_by(|&a, &b| energies[a].total_cmp(&energies[b]))
        .unwrap_or(0);
    PathResult {
        barrier: energies[ts_index] - energies[0],
        images,
        energies,
        arc_length: arc,
        s_l1,
        ts_index,
        history,
        iterations,
        converged,
        rollbacks: 0,
    }
}

/// Reports the state of iteration `it` to `sink` every `every` iterations (when `enabled`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn progress(
    sink: &dyn Progress,
    enabled: bool,
    method: &str,
    it: usize,
    every: usize,
    fmax: f64,
    emax: f64,
) {
    if enabled && every > 0 && it.is_multiple_of(every) {
        sink.update(
            it as u64,
            &format!("{method}: max perpendicular force {fmax:.3e}, max energy {emax:.6e}"),
        );
    }
}

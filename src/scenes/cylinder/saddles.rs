//! First-order saddles of the cylinder: a band's top image refined to one
//! (`refine_saddle_along`), and single-ended searches out of a minimum
//! along its softest modes ([`escape_saddles`]).
//!
//! A band top is first refined by Newton–Raphson ([`refine`], to 100× the
//! minimiser's force tolerance); an index-2 result is pushed off along its
//! second unstable mode (± t/2) and refined again. When neither gives a
//! first-order saddle (Newton–Raphson lands on whatever stationary point is
//! nearest: a minimum, or a top of index 5 when the band is symmetric),
//! eigenvector following ([`follow`]) climbs from the band top along the
//! mode most parallel to the band's tangent and descends along all others,
//! which ends on a first-order saddle from any start. Failing all three,
//! the climbing image itself is taken when it is a first-order saddle
//! within the band tolerance.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::states::{eig_options, pushed_along};
use super::Cylinder;
use crate::error::Result;
use crate::path::follow::{follow, FollowOptions};
use crate::path::pipeline::{Methods, TransitionOptions};
use crate::path::refine::{refine, RefineOptions};
use crate::path::saddle::{self, lowest_modes, Mode};
use crate::path::{PathOptimizer, RollbackOptions, StationaryPoint};
use crate::solve::Objective;

/// Options of the Newton–Raphson refinement: to 100× the minimiser's force
/// tolerance, steps up to t/2, 40 iterations.
fn refine_options(cyl: &Cylinder) -> RefineOptions {
    RefineOptions {
        tol: 100.0 * cyl.gtol(),
        max_step: 0.5 * cyl.thickness,
        max_iterations: 40,
        saddle: eig_options(),
    }
}

/// Options of the eigenvector following: the refinement's tolerance, trust
/// radius up to t/2, 8 modes per iteration, `max_iterations` iterations.
pub fn follow_options(cyl: &Cylinder, max_iterations: usize) -> FollowOptions {
    FollowOptions {
        tol: 100.0 * cyl.gtol(),
        max_step: 0.5 * cyl.thickness,
        max_iterations,
        modes: 8,
        saddle: eig_options(),
    }
}

/// Why [`refine_saddle_along`] found no first-order saddle, with the
/// point where its last method stopped (eigenvector following's end, else
/// Newton–Raphson's), so a log can say what was reached.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NoSaddle {
    /// Outcome word, e.g. `no-saddle-refined-gmax-…-negative-…-followed-…`.
    pub why: String,
    /// Where the last method stopped (not a qualifying saddle).
    pub reached: StationaryPoint,
}

/// Refines a band's top image `guess` (free DOFs) to a first-order saddle of
/// `cyl` (see the module docs); `tangent` is the band's direction at the top
/// (e.g. the next image minus the previous one). `Ok(Err(..))` when no
/// first-order saddle qualifies.
pub(crate) fn refine_saddle_along(
    cyl: &Cylinder,
    guess: &[f64],
    tangent: Option<&[f64]>,
) -> Result<std::result::Result<StationaryPoint, NoSaddle>> {
    let t = cyl.thickness;
    let ropt = refine_options(cyl);
    let mut r = refine(cyl.problem(), guess, &ropt)?;
    // stored when first order and at least as stationary as the band's tolerance
    let band_tol = transition_options(cyl, false, 0).tol;
    let qualifies = |r: &StationaryPoint| r.is_first_order_saddle() && r.grad_max <= band_tol;
    if r.index == 2 && r.grad_max <= ropt.tol {
        // a second, soft unstable mode (a dimple pinned on a lattice site
        // that is a saddle for sliding): push off along it (± t/2) and refine again
        let modes = lowest_modes(cyl.problem(), &r.x, 2, &eig_options())?;
        if let Some(v) = modes.get(1) {
            for sign in [1.0, -1.0] {
                let y = pushed_along(&r.x, &v.vector, sign * 0.5 * t);
                let r2 = refine(cyl.problem(), &y, &ropt)?;
                if qualifies(&r2) {
                    r = r2;
                    break;
                }
            }
        }
    }
    if qualifies(&r) {
        return Ok(Ok(r));
    }
    // eigenvector following from the band top along its tangent
    let direction = match tangent {
        Some(d) => d.to_vec(),
        None => match lowest_modes(cyl.problem(), guess, 1, &eig_options())?.first() {
            Some(m) => m.vector.clone(),
            None => Vec::new(),
        },
    };
    let mut followed = None;
    if direction.iter().any(|v| *v != 0.0) {
        let f = follow(cyl.problem(), guess, &direction, &follow_options(cyl, 60))?;
        if qualifies(&f) {
            return Ok(Ok(f));
        }
        followed = Some(f);
    }
    // fall back on the climbing image itself when it qualifies
    let mut g = vec![0.0; guess.len()];
    let e = cyl.problem().value_gradient(guess, &mut g)?;
    let gm = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let check = saddle::check(cyl.problem(), guess, &eig_options())?;
    if !(check.is_first_order_saddle() && gm <= band_tol) {
        let ef = followed
            .as_ref()
            .map(|f| format!("-followed-gmax-{:.1e}-negative-{}", f.grad_max, f.index))
            .unwrap_or_default();
        let why = format!(
            "no-saddle-refined-gmax-{:.1e}-negative-{}{ef}-image-gmax-{gm:.1e}-negative-{}",
            r.grad_max, r.index, check.negative
        );
        let mut reached = followed.unwrap_or(r);
        reached.converged = false;
        return Ok(Err(NoSaddle { why, reached }));
    }
    Ok(Ok(StationaryPoint {
        x: guess.to_vec(),
        energy: e,
        grad_max: gm,
        index: check.negative,
        lowest: check.lowest,
        mode: None,
        converged: false,
        iterations: 0,
        gradient_calls: 0,
        hvps: 0,
    }))
}

/// One single-ended search out of a minimum.
#[derive(Clone, Debug, PartialEq)]
pub struct EscapeSearch {
    /// Index (0-based, ascending eigenvalue) of the minimum's mode followed.
    pub mode: usize,
    /// Side of the mode (+1 or −1).
    pub sign: f64,
    /// The search's last point: a first-order saddle when `converged`.
    pub result: StationaryPoint,
}

/// One eigenvector-following search out of the minimum `x` (free DOFs)
/// along its Hessian mode `mode` on side `sign`, started from `x` moved t/4
/// (largest component) along the mode; at most `max_iterations` iterations.
pub fn escape_search(
    cyl: &Cylinder,
    x: &[f64],
    mode: &Mode,
    sign: f64,
    max_iterations: usize,
) -> Result<StationaryPoint> {
    let d: Vec<f64> = mode.vector.iter().map(|v| sign * v).collect();
    escape_along(cyl, x, &d, max_iterations)
}

/// [`escape_search`] along the direction `d` (free DOFs, any nonzero
/// length): eigenvector following from `x` moved t/4 (largest component)
/// along `d`.
pub fn escape_along(
    cyl: &Cylinder,
    x: &[f64],
    d: &[f64],
    max_iterations: usize,
) -> Result<StationaryPoint> {
    let x0 = pushed_along(x, d, 0.25 * cyl.thickness);
    follow(cyl.problem(), &x0, d, &follow_options(cyl, max_iterations))
}

/// [`escape_search`] along each of the `modes` softest Hessian modes of the
/// minimum `x`, on both sides. Returns every search (converged or not), in
/// the order mode 0 +, mode 0 −, mode 1 +, ….
pub fn escape_saddles(
    cyl: &Cylinder,
    x: &[f64],
    modes: usize,
    max_iterations: usize,
) -> Result<Vec<EscapeSearch>> {
    let found = lowest_modes(cyl.problem(), x, modes, &eig_options())?;
    let mut out = Vec::new();
    for (k, m) in found.iter().enumerate() {
        for sign in [1.0, -1.0] {
            out.push(EscapeSearch {
                mode: k,
                sign,
                result: escape_search(cyl, x, m, sign, max_iterations)?,
            });
        }
    }
    Ok(out)
}

/// The band options of the survey's paths: the string method (and NEB when
/// `neb`) with Newton-preconditioned images, a loose tolerance `2e-3 kb/t`
/// (the top image only seeds the refinement of [`super::saddles`]), at most `path_iterations`
/// iterations per round, pushed off higher-order saddles by amplitude t.
pub(crate) fn transition_options(
    cyl: &Cylinder,
    neb: bool,
    path_iterations: usize,
) -> TransitionOptions {
    let t = cyl.thickness;
    // a loose band: its top image only seeds the Newton–Raphson refinement
    let tol = 2e-3 * cyl.kb / t;
    TransitionOptions {
        methods: Methods { neb, string: true },
        optimizer: PathOptimizer::Newton {
            max_step: t,
            refresh: 1,
        },
        tol,
        climb_threshold: Some(20.0 * tol),
        spring: None,
        max_iterations: path_iterations,
        rollback: RollbackOptions {
            patience: 100,
            ..Default::default()
        },
        push_amplitude: t,
        saddle: eig_options(),
    }
}

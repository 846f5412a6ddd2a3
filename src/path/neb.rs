//! Nudged elastic band (thesis §3.2.3.1, Box 3.3) with the improved tangent
//! (Henkelman & Jónsson, J. Chem. Phys. 113, 9978 (2000)) and the climbing
//! image (Henkelman, Uberuaga & Jónsson, J. Chem. Phys. 113, 9901 (2000)).
//!
//! Force on interior image `i`: `F⊥ + k (|R_{i+1} − R_i| − |R_i − R_{i−1}|) τ̂`
//! (eqs. 3.29–3.30 with the improved `τ̂`); once the band is roughly relaxed the
//! highest image gets `−∇E + 2 (∇E·τ̂) τ̂` instead (eq. 3.33). The band is
//! relaxed with FIRE, force L-BFGS or Newton steps ([`super::newton_step`]; there
//! the springs' part is replaced by the move that equalises the spacing,
//! `spacing_moves`) on the concatenated interior images.

use super::newton_step::{AlongTangent, ImageData};
use super::rollback::{Rollback, RollbackOptions, Verdict};
use super::{
    check_images, climbing_force, evaluate, evaluate_or_diverged, finish, guarded_step,
    improved_tangent, perpendicular_force, progress, settle, PathResult,
};
use super::{PathOptimizer, Stepper};
use crate::error::{DsmError, Result};
use crate::progress::{Progress, Silent};
use crate::solve::{norms, Objective};

/// Options of [`run`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NebOptions {
    /// Spring constant `k` (energy per length², > 0). Default 1.
    pub spring: f64,
    /// Use a climbing image. Default true.
    pub climbing: bool,
    /// The climbing image switches on once the largest NEB-force component is
    /// below this (default `inf`: from the start).
    pub climb_threshold: f64,
    /// Converged when the largest component of the NEB force (with the climbing
    /// image, when on) is `<= tol`. Default `1e-6`.
    pub tol: f64,
    /// Iteration limit. Default 20 000.
    pub max_iterations: usize,
    /// How images move (default FIRE with default parameters; its stop criteria are ignored).
    pub optimizer: PathOptimizer,
    /// Periodic progress reports to the sink given to [`run_with`]. Default true.
    pub progress: bool,
    /// Iterations between progress reports. Default 100.
    pub progress_every: usize,
    /// Divergence guard: roll back to the best band and halve the step cap
    /// when the force blows up or stagnates (see [`RollbackOptions`]).
    pub rollback: RollbackOptions,
}

impl Default for NebOptions {
    fn default() -> Self {
        Self {
            spring: 1.0,
            climbing: true,
            climb_threshold: f64::INFINITY,
            tol: 1e-6,
            max_iterations: 20_000,
            optimizer: PathOptimizer::default(),
            progress: true,
            progress_every: 100,
            rollback: RollbackOptions::default(),
        }
    }
}

/// Relaxes the band `images` (endpoints fixed) to a minimum energy path.
pub fn run(obj: &dyn Objective, images: Vec<Vec<f64>>, opt: &NebOptions) -> Result<PathResult> {
    run_with(obj, images, opt, &Silent)
}

/// As [`run`], reporting progress to `sink` every `opt.progress_every` iterations.
pub fn run_with(
    obj: &dyn Objective,
    images: Vec<Vec<f64>>,
    opt: &NebOptions,
    sink: &dyn Progress,
) -> Result<PathResult> {
    check_images(obj, &images)?;
    if !(opt.spring > 0.0 && opt.spring.is_finite() && opt.tol > 0.0) {
        return Err(DsmError::invalid(format!(
            "NEB needs spring > 0 and tol > 0 (got {}, {})",
            opt.spring, opt.tol
        )));
    }
    if !opt.rollback.is_valid() {
        return Err(DsmError::invalid(format!(
            "NEB rollback options need growth > 1 and shrink in (0, 1] (got {:?})",
            opt.rollback
        )));
    }
    let m = images.len() - 1;
    let dim = obj.dim();
    let mut images = images;
    let (end_e, _) = evaluate(obj, &[images[0].clone(), images[m].clone()])?;
    let mut x: Vec<f64> = images[1..m].concat();
    let mut fire = Stepper::new(&opt.optimizer, x.len())?;
    let mut climbing = opt.climbing && opt.climb_threshold.is_infinite();
    let mut history = Vec::new();
    let mut energies = vec![0.0; m + 1];
    energies[0] = end_e[0];
    energies[m] = end_e[1];
    let mut force = vec![0.0; x.len()];
    let mut guard = Rollback::new(&x, opt.rollback);
    let mut gave_up = false;
    for it in 0..=opt.max_iterations {
        for i in 1..m {
            images[i].copy_from_slice(&x[(i - 1) * dim..i * dim]);
        }
        let Some((e, g)) = evaluate_or_diverged(obj, &images[1..m])? else {
            match guard.check(&mut x, None, &mut fire) {
                Verdict::GiveUp => {
                    gave_up = true;
                    break;
                }
                _ => continue,
            }
        };
        energies[1..m].copy_from_slice(&e);
        let imax = (1..m)
            .max_by(|&a, &b| energies[a].total_cmp(&energies[b]))
            .unwrap();
        let mut fperp_max = 0.0f64;
        let mut tangents = Vec::with_capacity(m - 1);
        // the spacing moves are used by Newton steps only
        let shifts = if fire.is_newton() {
            spacing_moves(&images, climbing.then_some(imax))
        } else {
            vec![0.0; m + 1]
        };
        for i in 1..m {
            let (tau, lp, lm) = improved_tangent(&images, &energies, i);
            let gi = &g[i - 1];
            let fp = perpendicular_force(gi, &tau);
            fperp_max = fperp_max.max(norms(&fp).0);
            let fi = if climbing && i == imax {
                climbing_force(gi, &tau)
            } else {
                let ks = opt.spring * (lp - lm);
                fp.iter().zip(&tau).map(|(a, t)| a + ks * t).collect()
            };
            force[(i - 1) * dim..i * dim].copy_from_slice(&fi);
            let along = if climbing && i == imax {
                AlongTangent::Climb
            } else {
                AlongTangent::Move(shifts[i])
            };
            tangents.push((tau, along));
        }
        let fmax = norms(&force).0;
        let emax = energies.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        history.push((fperp_max, emax));
        progress(
            sink,
            opt.progress,
            "neb",
            it,
            opt.progress_every,
            fperp_max,
            emax,
        );
        if opt.climbing && !climbing && fmax <= opt.climb_threshold {
            climbing = true;
            fire.reset();
            guard.restart(&x);
            continue;
        }
        if fmax <= opt.tol && (climbing || !opt.climbing) {
            let mut r = finish(images, energies, history, it, true);
            r.rollbacks = guard.rollbacks();
            return Ok(r);
        }
        if it == opt.max_iterations {
            break;
        }
        let data: Vec<ImageData> = (1..m)
            .map(|i| ImageData {
                x: &images[i],
                g: &g[i - 1],
                tau: &tangents[i - 1].0,
                along: tangents[i - 1].1,
            })
            .collect();
        let e_end = energies[0].min(energies[m]);
        let verdict = guarded_step(
            obj,
            &mut guard,
            &mut fire,
            &mut x,
            (fmax, emax),
            e_end,
            &force,
            &data,
        )?;
        match verdict {
            Verdict::Continue => {}
            Verdict::RolledBack => continue,
            Verdict::GiveUp => {
                gave_up = true;
                break;
            }
        }
    }
    // not converged: report an evaluated band that did not diverge
    settle(
        obj,
        &guard,
        &mut x,
        &mut images[1..m],
        &mut energies[1..m],
        gave_up,
        "NEB",
    )?;
    let iterations = history.len().saturating_sub(1);
    let mut r = finish(images, energies, history, iterations, false);
    r.rollbacks = guard.rollbacks();
    Ok(r)
}

/// Moves along the tangent that make the band equally spaced to first order
/// (the equilibrium of equal springs): with segment lengths `l_j = |R_j −
/// R_{j−1}|` and mean `L` over a run of images between fixed ones, image `i`
/// moves by `s_i = Σ_{j ≤ i} (L − l_j)`. With a climbing image `c` the runs
/// `0..=c` and `c..=m` are spaced separately (the climbing image has no
/// springs). Entry `i` is image `i`'s move (0 for fixed and climbing images).
fn spacing_moves(images: &[Vec<f64>], climbing: Option<usize>) -> Vec<f64> {
    let m = images.len() - 1;
    let seg: Vec<f64> = (1..=m)
        .map(|j| {
            images[j]
                .iter()
                .zip(&images[j - 1])
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let mut s = vec![0.0; m + 1];
    let runs: Vec<(usize, usize)> = match climbing {
        Some(c) if c > 0 && c < m => vec![(0, c), (c, m)],
        _ => vec![(0, m)],
    };
    for (a, b) in runs {
        let mean = seg[a..b].iter().sum::<f64>() / (b - a) as f64;
        let mut acc = 0.0;
        for i in a + 1..b {
            acc += mean - seg[i - 1];
            s[i] = acc;
        }
    }
    s
}

//! Doubly nudged elastic band (Trygubenko & Wales, J. Chem. Phys. 120,
//! 2082 (2004)) relaxed by force L-BFGS: gradients only, no Hessian, so one
//! band costs `(images − 1) ×` iterations gradient calls.
//!
//! Force on interior image `i` with the improved tangent `τ̂` (Henkelman &
//! Jónsson 2000): the perpendicular potential force `F⊥ = −∇E + (∇E·τ̂) τ̂`,
//! the parallel spring force `k (|R_{i+1} − R_i| − |R_i − R_{i−1}|) τ̂`, and
//! the DNEB term — the perpendicular part of the full spring force
//! `F̃ = k (R_{i+1} − 2 R_i + R_{i−1})`, `F̃⊥ = F̃ − (F̃·τ̂) τ̂`, with its
//! component along `F⊥` removed: `F̃⊥ − (F̃⊥·F̂⊥) F̂⊥`. The extra term keeps
//! the band from kinking where `F⊥` is small without pulling it off the
//! path (the reason plain NEB needs many iterations with L-BFGS).
//!
//! The band only seeds the saddle searches of [`super::hybrid`], so it need
//! not converge tightly: the driver stops at `tol` or `max_iterations`,
//! whichever comes first, and reports an evaluated band either way. The
//! divergence guard of [`super::rollback`] applies.

use super::rollback::{Rollback, RollbackOptions, Verdict};
use super::{
    check_images, evaluate, evaluate_or_diverged, finish, guarded_step, improved_tangent,
    perpendicular_force, progress, settle, PathOptimizer, PathResult, Stepper,
};
use crate::error::{DsmError, Result};
use crate::progress::{Progress, Silent};
use crate::solve::{dot, norms, Objective};

/// Options of [`run`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DnebOptions {
    /// Spring constant `k` (energy per length², > 0). Default 1.
    pub spring: f64,
    /// Converged when the largest component of the DNEB force is `<= tol`. Default `1e-2`.
    pub tol: f64,
    /// Iteration limit (one gradient per interior image each). Default 200.
    pub max_iterations: usize,
    /// L-BFGS memory (pairs). Default 10.
    pub memory: usize,
    /// Largest change of any variable in one step (length units). Default 0.1.
    pub max_step: f64,
    /// Periodic progress reports to the sink given to [`run_with`]. Default false.
    pub progress: bool,
    /// Iterations between progress reports. Default 100.
    pub progress_every: usize,
    /// Divergence guard (see [`RollbackOptions`]).
    pub rollback: RollbackOptions,
}

impl Default for DnebOptions {
    fn default() -> Self {
        Self {
            spring: 1.0,
            tol: 1e-2,
            max_iterations: 200,
            memory: 10,
            max_step: 0.1,
            progress: false,
            progress_every: 100,
            rollback: RollbackOptions::default(),
        }
    }
}

/// The DNEB force on an interior image: gradient `g`, improved tangent
/// `tau`, neighbours `prev`, `next`, the image `x`, spring constant `k`.
/// Returns the force and the largest component of its `F⊥` part.
fn dneb_force(
    g: &[f64],
    tau: &[f64],
    prev: &[f64],
    x: &[f64],
    next: &[f64],
    (lp, lm): (f64, f64),
    k: f64,
) -> (Vec<f64>, f64) {
    let fp = perpendicular_force(g, tau);
    let fp_norm = dot(&fp, &fp).sqrt();
    // full spring force and its perpendicular part
    let mut fs: Vec<f64> = (0..x.len())
        .map(|j| k * (next[j] - 2.0 * x[j] + prev[j]))
        .collect();
    let along = dot(&fs, tau);
    fs.iter_mut().zip(tau).for_each(|(a, t)| *a -= along * t);
    if fp_norm > 0.0 {
        let c = dot(&fs, &fp) / (fp_norm * fp_norm);
        fs.iter_mut().zip(&fp).for_each(|(a, b)| *a -= c * b);
    }
    let ks = k * (lp - lm);
    let f = fp
        .iter()
        .zip(&fs)
        .zip(tau)
        .map(|((a, b), t)| a + b + ks * t)
        .collect();
    (f, norms(&fp).0)
}

/// Relaxes the band `images` (endpoints fixed) by DNEB.
pub fn run(obj: &dyn Objective, images: Vec<Vec<f64>>, opt: &DnebOptions) -> Result<PathResult> {
    run_with(obj, images, opt, &Silent)
}

/// As [`run`], reporting progress to `sink` every `opt.progress_every` iterations.
pub fn run_with(
    obj: &dyn Objective,
    images: Vec<Vec<f64>>,
    opt: &DnebOptions,
    sink: &dyn Progress,
) -> Result<PathResult> {
    check_images(obj, &images)?;
    if !(opt.spring > 0.0 && opt.spring.is_finite() && opt.tol > 0.0) {
        return Err(DsmError::invalid(format!(
            "DNEB needs spring > 0 and tol > 0 (got {}, {})",
            opt.spring, opt.tol
        )));
    }
    if !opt.rollback.is_valid() {
        return Err(DsmError::invalid(format!(
            "DNEB rollback options need growth > 1 and shrink in (0, 1] (got {:?})",
            opt.rollback
        )));
    }
    let m = images.len() - 1;
    let dim = obj.dim();
    let mut images = images;
    let (end_e, _) = evaluate(obj, &[images[0].clone(), images[m].clone()])?;
    let mut x: Vec<f64> = images[1..m].concat();
    let mut stepper = Stepper::new(
        &PathOptimizer::Lbfgs {
            memory: opt.memory,
            max_step: opt.max_step,
        },
        x.len(),
    )?;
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
            match guard.check(&mut x, None, &mut stepper) {
                Verdict::GiveUp => {
                    gave_up = true;
                    break;
                }
                _ => continue,
            }
        };
        energies[1..m].copy_from_slice(&e);
        let mut fperp_max = 0.0f64;
        for i in 1..m {
            let (tau, lp, lm) = improved_tangent(&images, &energies, i);
            let (fi, fpm) = dneb_force(
                &g[i - 1],
                &tau,
                &images[i - 1],
                &images[i],
                &images[i + 1],
                (lp, lm),
                opt.spring,
            );
            fperp_max = fperp_max.max(fpm);
            force[(i - 1) * dim..i * dim].copy_from_slice(&fi);
        }
        let fmax = norms(&force).0;
        let emax = energies.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        history.push((fperp_max, emax));
        progress(
            sink,
            opt.progress,
            "dneb",
            it,
            opt.progress_every,
            fperp_max,
            emax,
        );
        if fmax <= opt.tol {
            let mut r = finish(images, energies, history, it, true);
            r.rollbacks = guard.rollbacks();
            return Ok(r);
        }
        if it == opt.max_iterations {
            break;
        }
        let e_end = energies[0].min(energies[m]);
        match guarded_step(
            obj,
            &mut guard,
            &mut stepper,
            &mut x,
            (fmax, emax),
            e_end,
            &force,
            &[],
        )? {
            Verdict::Continue | Verdict::RolledBack => {}
            Verdict::GiveUp => {
                gave_up = true;
                break;
            }
        }
    }
    settle(
        obj,
        &guard,
        &mut x,
        &mut images[1..m],
        &mut energies[1..m],
        gave_up,
        "DNEB",
    )?;
    let iterations = history.len().saturating_sub(1);
    let mut r = finish(images, energies, history, iterations, false);
    r.rollbacks = guard.rollbacks();
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With `F⊥ = 0` and a straight, evenly spaced band the DNEB force is
    /// zero; on a kinked band the perpendicular spring term pulls the middle
    /// image back towards the chord (hand computation below).
    #[test]
    fn dneb_force_by_hand() {
        let (prev, x, next) = ([0.0, 0.0], [1.0, 1.0], [2.0, 0.0]);
        // tangent along x, gradient zero: F⊥ = 0, so F̃⊥ is kept whole
        let tau = [1.0, 0.0];
        let (f, fpm) = dneb_force(&[0.0, 0.0], &tau, &prev, &x, &next, (1.0, 1.0), 2.0);
        assert_eq!(fpm, 0.0);
        // F̃ = 2 (next − 2x + prev) = (0, −4); perpendicular to τ: (0, −4)
        assert!((f[0]).abs() < 1e-15 && (f[1] + 4.0).abs() < 1e-15, "{f:?}");
        // a gradient along y: F⊥ = (0, −3) ∥ F̃⊥, so the DNEB term vanishes
        let (f, _) = dneb_force(&[0.0, 3.0], &tau, &prev, &x, &next, (1.0, 1.0), 2.0);
        assert!((f[0]).abs() < 1e-15 && (f[1] + 3.0).abs() < 1e-15, "{f:?}");
    }
}

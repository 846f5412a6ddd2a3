//! The string method (thesis §3.2.3.2, Box 3.4; E, Ren & Vanden-Eijnden,
//! J. Chem. Phys. 126, 164103 (2007), "simplified string"): images move with
//! the perpendicular potential force only, and every `reparam_every`
//! iterations they are redistributed at equal arc length along a natural cubic
//! spline. Once the string is relaxed, the highest image climbs with
//! `−∇E + 2 (∇E·τ̂) τ̂` (eq. 3.33) between its fixed neighbours.

use super::newton_step::{AlongTangent, ImageData};
use super::rollback::{Rollback, RollbackOptions, Verdict};
use super::spline::reparametrise_equal_arc;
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
pub struct StringOptions {
    /// Converged when the largest perpendicular-force component is `<= tol`
    /// (and, for the climbing step, the largest climbing-force component). Default `1e-6`.
    pub tol: f64,
    /// Iterations between spline reparametrisations (`j_max` of Box 3.4). Default 10.
    pub reparam_every: usize,
    /// Run the final climbing step. Default true.
    pub climbing: bool,
    /// Iteration limit of the string relaxation and (separately) of the climbing step. Default 20 000.
    pub max_iterations: usize,
    /// How images move (default FIRE with default parameters; its stop criteria are ignored).
    pub optimizer: PathOptimizer,
    /// Periodic progress reports to the sink given to [`run_with`]. Default true.
    pub progress: bool,
    /// Iterations between progress reports. Default 100.
    pub progress_every: usize,
    /// Divergence guard of the string relaxation and of the climbing step
    /// (see [`RollbackOptions`]).
    pub rollback: RollbackOptions,
}

impl Default for StringOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            reparam_every: 10,
            climbing: true,
            max_iterations: 20_000,
            optimizer: PathOptimizer::default(),
            progress: true,
            progress_every: 100,
            rollback: RollbackOptions::default(),
        }
    }
}

/// Relaxes the string `images` (endpoints fixed) to a minimum energy path.
pub fn run(obj: &dyn Objective, images: Vec<Vec<f64>>, opt: &StringOptions) -> Result<PathResult> {
    run_with(obj, images, opt, &Silent)
}

/// As [`run`], reporting progress to `sink` every `opt.progress_every` iterations.
pub fn run_with(
    obj: &dyn Objective,
    images: Vec<Vec<f64>>,
    opt: &StringOptions,
    sink: &dyn Progress,
) -> Result<PathResult> {
    check_images(obj, &images)?;
    if !(opt.tol > 0.0) || opt.reparam_every == 0 {
        return Err(DsmError::invalid(format!(
            "string method needs tol > 0 and reparam_every >= 1 (got {}, {})",
            opt.tol, opt.reparam_every
        )));
    }
    if !opt.rollback.is_valid() {
        return Err(DsmError::invalid(format!(
            "string rollback options need growth > 1 and shrink in (0, 1] (got {:?})",
            opt.rollback
        )));
    }
    let m = images.len() - 1;
    let dim = obj.dim();
    let mut images = images;
    reparametrise_equal_arc(&mut images)?;
    let (end_e, _) = evaluate(obj, &[images[0].clone(), images[m].clone()])?;
    let mut energies = vec![0.0; m + 1];
    energies[0] = end_e[0];
    energies[m] = end_e[1];
    let mut x: Vec<f64> = images[1..m].concat();
    let mut fire = Stepper::new(&opt.optimizer, x.len())?;
    let mut history = Vec::new();
    let mut force = vec![0.0; x.len()];
    let mut string_converged = false;
    let mut it = 0;
    let mut guard = Rollback::new(&x, opt.rollback);
    let mut gave_up = false;
    while it <= opt.max_iterations {
        for i in 1..m {
            images[i].copy_from_slice(&x[(i - 1) * dim..i * dim]);
        }
        let Some((e, g)) = evaluate_or_diverged(obj, &images[1..m])? else {
            if guard.check(&mut x, None, &mut fire) == Verdict::GiveUp {
                gave_up = true;
                break;
            }
            fire.remapped();
            it += 1;
            continue;
        };
        energies[1..m].copy_from_slice(&e);
        let mut tangents = Vec::with_capacity(m - 1);
        for i in 1..m {
            let (tau, _, _) = improved_tangent(&images, &energies, i);
            force[(i - 1) * dim..i * dim].copy_from_slice(&perpendicular_force(&g[i - 1], &tau));
            tangents.push(tau);
        }
        let fmax = norms(&force).0;
        let emax = energies.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        history.push((fmax, emax));
        progress(
            sink,
            opt.progress,
            "string",
            it,
            opt.progress_every,
            fmax,
            emax,
        );
        if fmax <= opt.tol {
            string_converged = true;
            break;
        }
        if it == opt.max_iterations {
            break;
        }
        let data: Vec<ImageData> = (1..m)
            .map(|i| ImageData {
                x: &images[i],
                g: &g[i - 1],
                tau: &tangents[i - 1],
                along: AlongTangent::Move(0.0),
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
            Verdict::RolledBack => {
                it += 1;
                continue;
            }
            Verdict::GiveUp => {
                gave_up = true;
                break;
            }
        }
        it += 1;
        if it.is_multiple_of(opt.reparam_every) {
            for i in 1..m {
                images[i].copy_from_slice(&x[(i - 1) * dim..i * dim]);
            }
            reparametrise_equal_arc(&mut images)?;
            x = images[1..m].concat();
            fire.remapped();
        }
    }
    if !string_converged {
        // report (and climb from) an evaluated string that did not diverge
        settle(
            obj,
            &guard,
            &mut x,
            &mut images[1..m],
            &mut energies[1..m],
            gave_up,
            "string",
        )?;
    }
    let mut rollbacks = guard.rollbacks();
    if !opt.climbing {
        let mut r = finish(images, energies, history, it, string_converged);
        r.rollbacks = rollbacks;
        return Ok(r);
    }
    // climbing step on the highest image, neighbours fixed (Box 3.4 steps 7–8)
    let imax = (1..m)
        .max_by(|&a, &b| energies[a].total_cmp(&energies[b]))
        .unwrap();
    let mut y = images[imax].clone();
    let mut fire = Stepper::new(&opt.optimizer, dim)?;
    let mut climbed = false;
    let mut climb_gave_up = false;
    let mut guard = Rollback::new(&y, opt.rollback);
    for cit in 0..=opt.max_iterations {
        images[imax].copy_from_slice(&y);
        let Some((e, g)) = evaluate_or_diverged(obj, std::slice::from_ref(&y))? else {
            if guard.check(&mut y, None, &mut fire) == Verdict::GiveUp {
                climb_gave_up = true;
                break;
            }
            continue;
        };
        let g = g.into_iter().next().unwrap_or_default();
        energies[imax] = e[0];
        let (tau, _, _) = improved_tangent(&images, &energies, imax);
        let f = climbing_force(&g, &tau);
        let fmax = norms(&f).0;
        history.push((norms(&perpendicular_force(&g, &tau)).0, energies[imax]));
        progress(
            sink,
            opt.progress,
            "string climb",
            cit,
            opt.progress_every,
            fmax,
            energies[imax],
        );
        it += 1;
        if fmax <= opt.tol {
            climbed = true;
            break;
        }
        let data = [ImageData {
            x: &images[imax],
            g: &g,
            tau: &tau,
            along: AlongTangent::Climb,
        }];
        let e_end = energies[0].min(energies[m]);
        let verdict = guarded_step(
            obj,
            &mut guard,
            &mut fire,
            &mut y,
            (fmax, energies[imax]),
            e_end,
            &f,
            &data,
        )?;
        if verdict == Verdict::GiveUp {
            climb_gave_up = true;
            break;
        }
    }
    if !climbed {
        // report an evaluated climbing state that did not diverge
        settle(
            obj,
            &guard,
            &mut y,
            &mut images[imax..=imax],
            &mut energies[imax..=imax],
            climb_gave_up,
            "string climb",
        )?;
    }
    rollbacks += guard.rollbacks();
    let mut r = finish(images, energies, history, it, string_converged && climbed);
    r.rollbacks = rollbacks;
    Ok(r)
}

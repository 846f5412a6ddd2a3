//! FIRE, the fast inertial relaxation engine (Bitzek, Koskinen, Gähler,
//! Moseler & Gumbsch, PRL 97, 170201 (2006)), in the form of ASE's `FIRE`:
//! unit masses, semi-implicit Euler steps, velocity mixing `v ← (1−a) v + a |v| F̂`
//! while the power `F·v` is positive, and a reset (`v = 0`, `dt ← f_dec dt`)
//! when it is not. Each step's largest component is capped at `max_step`.
//!
//! [`relax`] runs the loop on any force field (also the non-conservative
//! NEB/string forces); [`minimize`] uses `F = −∇E` of an [`Objective`].

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use super::{check_start, norms, MinResult, Objective, StopCriteria, StopReason};
use crate::error::{DsmError, Result};

/// Options of FIRE (defaults from Bitzek et al. 2006 except `dt`, `dt_max`,
/// `max_step`, which depend on the problem's units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FireOptions {
    /// Initial time step (default 0.1).
    pub dt: f64,
    /// Largest time step (default 1.0).
    pub dt_max: f64,
    /// Steps with positive power before `dt` may grow (default 5).
    pub n_min: usize,
    /// Time-step growth factor (default 1.1).
    pub f_inc: f64,
    /// Time-step shrink factor on a reset (default 0.5).
    pub f_dec: f64,
    /// Initial mixing parameter (default 0.1).
    pub alpha_start: f64,
    /// Mixing decay factor (default 0.99).
    pub f_alpha: f64,
    /// Largest change of any variable in one step (default 0.1, as LAMMPS `dmax`).
    pub max_step: f64,
    /// Stop criteria (the gradient criteria apply to the force).
    pub stop: StopCriteria,
}

impl Default for FireOptions {
    fn default() -> Self {
        Self {
            dt: 0.1,
            dt_max: 1.0,
            n_min: 5,
            f_inc: 1.1,
            f_dec: 0.5,
            alpha_start: 0.1,
            f_alpha: 0.99,
            max_step: 0.1,
            stop: StopCriteria::default(),
        }
    }
}

impl FireOptions {
    fn validate(&self) -> Result<()> {
        self.stop.validate()?;
        let ok = self.dt > 0.0
            && self.dt_max >= self.dt
            && self.f_inc >= 1.0
            && self.f_dec > 0.0
            && self.f_dec < 1.0
            && self.alpha_start > 0.0
            && self.alpha_start < 1.0
            && self.f_alpha > 0.0
            && self.f_alpha <= 1.0
            && self.max_step > 0.0;
        if ok {
            Ok(())
        } else {
            Err(DsmError::invalid(format!("invalid FIRE options {self:?}")))
        }
    }
}

/// The FIRE integrator state (velocities, time step, mixing), for drivers
/// that interleave their own operations (e.g. string reparametrisation) with steps.
#[derive(Clone, Debug)]
pub struct Fire {
    opt: FireOptions,
    v: Vec<f64>,
    dt: f64,
    a: f64,
    npos: usize,
}

impl Fire {
    /// A state at rest for `n` variables.
    pub fn new(n: usize, opt: &FireOptions) -> Result<Self> {
        opt.validate()?;
        Ok(Self {
            opt: *opt,
            v: vec![0.0; n],
            dt: opt.dt,
            a: opt.alpha_start,
            npos: 0,
        })
    }

    /// Current time step.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Multiplies the step cap and the time step (and its ceiling) by `factor`
    /// (> 0), e.g. 0.5 after a rollback.
    pub fn scale_max_step(&mut self, factor: f64) {
        if factor > 0.0 && factor.is_finite() {
            self.opt.max_step *= factor;
            self.opt.dt_max *= factor;
            self.dt = (self.dt * factor).min(self.opt.dt_max);
        }
    }

    /// Zeroes the velocities (keeps the time step).
    pub fn stop(&mut self) {
        self.v.iter_mut().for_each(|v| *v = 0.0);
        self.a = self.opt.alpha_start;
        self.npos = 0;
    }

    /// One FIRE step: updates velocities from the force `f` at `x` and moves `x`.
    pub fn step(&mut self, x: &mut [f64], f: &[f64]) {
        let opt = &self.opt;
        let v = &mut self.v;
        let power: f64 = f.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
        if power > 0.0 {
            let (vn, fnorm) = (norms(v).1, norms(f).1);
            let s = if fnorm > 0.0 {
                self.a * vn / fnorm
            } else {
                0.0
            };
            for (vi, fi) in v.iter_mut().zip(f) {
                *vi = (1.0 - self.a) * *vi + s * fi;
            }
            if self.npos > opt.n_min {
                self.dt = (self.dt * opt.f_inc).min(opt.dt_max);
                self.a *= opt.f_alpha;
            }
            self.npos += 1;
        } else {
            v.iter_mut().for_each(|vi| *vi = 0.0);
            self.a = opt.alpha_start;
            self.dt *= opt.f_dec;
            self.npos = 0;
        }
        let dt = self.dt;
        let mut big = 0.0f64;
        for (vi, fi) in v.iter_mut().zip(f) {
            *vi += dt * fi;
            big = big.max((dt * *vi).abs());
        }
        let scale = if big > opt.max_step {
            opt.max_step / big
        } else {
            1.0
        };
        for (xi, vi) in x.iter_mut().zip(v.iter()) {
            *xi += scale * dt * vi;
        }
    }
}

/// Result of [`relax`]: final point, its force and value, counts and stop reason.
#[derive(Clone, Debug, PartialEq)]
pub struct RelaxResult {
    /// Final point.
    pub x: Vec<f64>,
    /// Force at `x`.
    pub force: Vec<f64>,
    /// Value returned by the force closure at `x` (the energy for [`minimize`]).
    pub value: f64,
    /// Iterations (= force evaluations − 1).
    pub iterations: usize,
    /// Why the loop stopped.
    pub reason: StopReason,
}

/// Runs FIRE from `x0` on the force field `force(x, f) -> value`. After each
/// evaluation `done(x, f, value)` may return a convergence reason; otherwise the
/// gradient criteria of `opt.stop` are checked on `f` and the energy criterion on `value`.
pub fn relax(
    x0: &[f64],
    opt: &FireOptions,
    mut force: impl FnMut(&[f64], &mut [f64]) -> Result<f64>,
    mut done: impl FnMut(&[f64], &[f64], f64) -> Option<StopReason>,
) -> Result<RelaxResult> {
    let mut fire = Fire::new(x0.len(), opt)?;
    crate::error::check_finite("start point x0", x0)?;
    let mut x = x0.to_vec();
    let mut f = vec![0.0; x.len()];
    let mut value = force(&x, &mut f)?;
    let mut iterations = 0;
    let mut prev_value = f64::NAN;
    loop {
        let reason = done(&x, &f, value)
            .or_else(|| opt.stop.gradient_met(&f))
            .or_else(|| {
                opt.stop
                    .energy_met(prev_value, value)
                    .then_some(StopReason::EnergyChange)
            })
            .or_else(|| {
                (iterations >= opt.stop.max_iterations).then_some(StopReason::MaxIterations)
            })
            .or_else(|| {
                (iterations + 1 >= opt.stop.max_evaluations).then_some(StopReason::MaxEvaluations)
            });
        if let Some(reason) = reason {
            return Ok(RelaxResult {
                x,
                force: f,
                value,
                iterations,
                reason,
            });
        }
        fire.step(&mut x, &f);
        prev_value = value;
        value = force(&x, &mut f)?;
        iterations += 1;
    }
}

/// Minimises `obj` from `x0` with FIRE on `F = −∇E`. `x0` is not modified.
pub fn minimize(obj: &dyn Objective, x0: &[f64], opt: &FireOptions) -> Result<MinResult> {
    check_start(obj, x0)?;
    let mut evaluations = 0;
    let r = relax(
        x0,
        opt,
        |x, f| {
            evaluations += 1;
            let e = obj.value_gradient(x, f)?;
            f.iter_mut().for_each(|v| *v = -*v);
            Ok(e)
        },
        |_, _, _| None,
    )?;
    Ok(MinResult {
        x: r.x,
        energy: r.value,
        gradient: r.force.iter().map(|v| -v).collect(),
        iterations: r.iterations,
        evaluations,
        reason: r.reason,
    })
}

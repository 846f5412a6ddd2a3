//! Polak–Ribière+ nonlinear conjugate gradient (thesis Box 3.1; Nocedal &
//! Wright §5.2, eq. 5.45): `β = max(0, g_{k+1}·(g_{k+1} − g_k) / g_k·g_k)`, with
//! restarts along steepest descent every `restart_every` iterations, when
//! consecutive gradients are far from orthogonal (Powell's test
//! `|g_{k+1}·g_k| >= 0.2 |g_{k+1}|²`), or when the direction is not a descent
//! direction. Strong-Wolfe line search with `c2 = 0.1`; initial step from
//! N&W eq. 3.60.

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use super::linesearch::{strong_wolfe, WolfeParams};
use super::{
    check_start, dot, norms, Counter, MinResult, Objective, Stagnation, StopCriteria, StopReason,
};
use crate::error::{DsmError, Result};

/// Options of [`minimize`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CgOptions {
    /// Restart along steepest descent every this many iterations (default: `dim`, 0 means `dim`).
    pub restart_every: usize,
    /// Largest allowed change of any variable in one step (default `inf`).
    pub max_step: f64,
    /// Line-search parameters (default `c1 = 1e-4`, `c2 = 0.1`).
    pub wolfe: WolfeParams,
    /// Stop criteria.
    pub stop: StopCriteria,
}

impl Default for CgOptions {
    fn default() -> Self {
        Self {
            restart_every: 0,
            max_step: f64::INFINITY,
            wolfe: WolfeParams::new(0.1),
            stop: StopCriteria::default(),
        }
    }
}

/// Minimises `obj` from `x0` with PR+ conjugate gradients. `x0` is not modified.
pub fn minimize(obj: &dyn Objective, x0: &[f64], opt: &CgOptions) -> Result<MinResult> {
    check_start(obj, x0)?;
    opt.stop.validate()?;
    if !(opt.max_step > 0.0) {
        return Err(DsmError::invalid(format!(
            "CG max_step = {} must be > 0",
            opt.max_step
        )));
    }
    let n = obj.dim();
    let restart = if opt.restart_every == 0 {
        n.max(1)
    } else {
        opt.restart_every
    };
    let mut c = Counter {
        obj,
        evaluations: 0,
    };
    let mut x = x0.to_vec();
    let mut g = vec![0.0; n];
    let mut f = c.eval(&x, &mut g)?;
    let mut stagnation = Stagnation::new(f, &g);
    let mut p: Vec<f64> = g.iter().map(|v| -v).collect();
    let mut alpha_prev = 1.0 / norms(&p).1.max(1e-300);
    let mut dprev = dot(&g, &p);
    let mut since_restart = 0;
    let mut iterations = 0;
    let finish = |x, f, g, it, ev, reason| MinResult {
        x,
        energy: f,
        gradient: g,
        iterations: it,
        evaluations: ev,
        reason,
    };
    loop {
        if let Some(r) = opt.stop.before_step(&g, iterations, c.evaluations) {
            return Ok(finish(x, f, g, iterations, c.evaluations, r));
        }
        let mut d0 = dot(&g, &p);
        if !(d0 < 0.0) {
            p = g.iter().map(|v| -v).collect();
            d0 = dot(&g, &p);
            since_restart = 0;
        }
        let alpha0 = if iterations == 0 {
            alpha_prev
        } else {
            alpha_prev * dprev / d0
        };
        let alpha_max = (opt.max_step / norms(&p).0).min(1e20);
        let ls = strong_wolfe(
            &mut c,
            &x,
            f,
            d0,
            &p,
            alpha0.min(alpha_max),
            alpha_max,
            &opt.wolfe,
        )?;
        iterations += 1;
        let Some(out) = ls else {
            if since_restart > 0 {
                p = g.iter().map(|v| -v).collect();
                since_restart = 0;
                alpha_prev = 1.0 / norms(&p).1.max(1e-300);
                dprev = dot(&g, &p);
                continue;
            }
            return Ok(finish(
                x,
                f,
                g,
                iterations,
                c.evaluations,
                StopReason::LineSearchFailed,
            ));
        };
        let t = out.trial;
        alpha_prev = t.alpha;
        dprev = d0;
        let gg = dot(&g, &g);
        let beta = (dot(&t.g, &t.g) - dot(&t.g, &g)) / gg;
        let powell = dot(&t.g, &g).abs() >= 0.2 * dot(&t.g, &t.g);
        since_restart += 1;
        let restart_now = since_restart >= restart || powell || !beta.is_finite();
        let beta = if restart_now { 0.0 } else { beta.max(0.0) };
        if restart_now {
            since_restart = 0;
        }
        for (pi, gi) in p.iter_mut().zip(&t.g) {
            *pi = -gi + beta * *pi;
        }
        let f_old = f;
        (x, f, g) = (t.x, t.f, t.g);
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
        if stagnation.stalled(f, &g) {
            return Ok(finish(
                x,
                f,
                g,
                iterations,
                c.evaluations,
                StopReason::Stagnated,
            ));
        }
    }
}

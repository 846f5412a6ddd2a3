//! The minimizers as the C ABI describes them: the `DSM_MIN_*` and
//! `DSM_STOP_*` codes, the options and result structs (C layout) and the one
//! body ([`minimize_on`]) that `dsm_minimize`, `dsm_model_minimize` and the
//! global `dsm_legacy_minimize` share (`minimize_api.rs`, `model_ops.rs`).

use super::problem_api::{check_ndof, finite, finite_out};
use super::{out_ptr, read_opt, slice_in, slice_out, write_out};
use dsm::error::{DsmError, Result, Status};
use dsm::problem::Problem;
use dsm::solve::fire::FireOptions;
use dsm::solve::{cg, fire, lbfgs, newton, MinResult, StopCriteria, StopReason};

/// Minimizer codes of `dsm_minimize` (`DSM_MIN_*` in `dsm.h`).
pub const MIN_LBFGS: i32 = 0;
/// Polak–Ribière+ conjugate gradients.
pub const MIN_CG: i32 = 1;
/// FIRE damped dynamics.
pub const MIN_FIRE: i32 = 2;
/// Newton with the exact sparse Hessian.
pub const MIN_NEWTON: i32 = 3;

/// The stable numeric code of a [`StopReason`] (`DSM_STOP_*` in `dsm.h`, never renumbered).
pub fn stop_reason_code(r: StopReason) -> i32 {
    match r {
        StopReason::GradientMaxNorm => 1,
        StopReason::GradientNorm => 2,
        StopReason::EnergyChange => 3,
        StopReason::MaxIterations => 4,
        StopReason::MaxEvaluations => 5,
        StopReason::LineSearchFailed => 6,
        StopReason::Stagnated => 7,
    }
}

/// Options of `dsm_minimize` (C layout; initialise with `dsm_min_options_default`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DsmMinOptions {
    /// Stop when `max_i |g_i| <= grad_max` on the free DOFs (energy / length; 0 = off). Default 1e-8.
    pub grad_max: f64,
    /// Stop when `|g|_2 <= grad_norm` (0 = off). Default 0.
    pub grad_norm: f64,
    /// Stop on a relative energy change below this (0 = off). Default 0.
    pub energy_change: f64,
    /// Iteration limit. Default 10 000.
    pub max_iterations: usize,
    /// Evaluation limit. Default 100 000.
    pub max_evaluations: usize,
    /// L-BFGS memory (pairs, >= 1; other methods ignore it but it must be valid). Default 10.
    pub memory: usize,
    /// Largest change of any variable in one step (length); 0 = the solver's
    /// default (unbounded for L-BFGS, CG, Newton; 0.1 for FIRE). Default 0.
    pub max_step: f64,
}

impl Default for DsmMinOptions {
    fn default() -> Self {
        let s = StopCriteria::default();
        Self {
            grad_max: s.grad_max,
            grad_norm: s.grad_norm,
            energy_change: s.energy_change,
            max_iterations: s.max_iterations,
            max_evaluations: s.max_evaluations,
            memory: lbfgs::LbfgsOptions::default().memory,
            max_step: 0.0,
        }
    }
}

/// The outcome of `dsm_minimize` (C layout).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DsmMinResult {
    /// Total energy (elastic + loads + indenter) at the final point.
    pub energy: f64,
    /// `max_i |g_i|` over the free DOFs at the final point.
    pub grad_max: f64,
    /// `|g|_2` over the free DOFs at the final point.
    pub grad_norm: f64,
    /// Iterations performed.
    pub iterations: usize,
    /// Objective (energy + gradient) evaluations.
    pub evaluations: usize,
    /// Which criterion stopped the run (`DSM_STOP_*`).
    pub reason: i32,
    /// 1 when a convergence criterion stopped the run, 0 for a limit or a failed line search.
    pub converged: i32,
}

pub(super) fn nonneg(name: &str, v: f64) -> Result<()> {
    if v >= 0.0 && !v.is_nan() {
        Ok(())
    } else {
        Err(DsmError::invalid(format!("{name} = {v} must be >= 0")))
    }
}

pub(super) fn nonneg_finite(name: &str, v: f64) -> Result<()> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(DsmError::invalid(format!(
            "{name} = {v} must be finite and >= 0"
        )))
    }
}

/// The minimizer a `DsmMinOptions` describes, validated.
enum Minimizer {
    Lbfgs(lbfgs::LbfgsOptions),
    Cg(cg::CgOptions),
    Fire(fire::FireOptions),
    Newton(newton::NewtonOptions),
}

fn minimizer(method: i32, o: &DsmMinOptions) -> Result<Minimizer> {
    nonneg_finite("opt->grad_max", o.grad_max)?;
    nonneg_finite("opt->grad_norm", o.grad_norm)?;
    nonneg_finite("opt->energy_change", o.energy_change)?;
    nonneg("opt->max_step", o.max_step)?;
    if o.memory == 0 {
        return Err(DsmError::invalid("opt->memory = 0 must be >= 1"));
    }
    let stop = StopCriteria {
        grad_max: o.grad_max,
        grad_norm: o.grad_norm,
        energy_change: o.energy_change,
        max_iterations: o.max_iterations,
        max_evaluations: o.max_evaluations,
    };
    let step = |default: f64| {
        if o.max_step == 0.0 {
            default
        } else {
            o.max_step
        }
    };
    Ok(match method {
        MIN_LBFGS => Minimizer::Lbfgs(lbfgs::LbfgsOptions {
            memory: o.memory,
            max_step: step(f64::INFINITY),
            stop,
            ..Default::default()
        }),
        MIN_CG => Minimizer::Cg(cg::CgOptions {
            max_step: step(f64::INFINITY),
            stop,
            ..Default::default()
        }),
        MIN_FIRE => Minimizer::Fire(fire::FireOptions {
            max_step: step(FireOptions::default().max_step),
            stop,
            ..Default::default()
        }),
        MIN_NEWTON => Minimizer::Newton(newton::NewtonOptions {
            max_step: step(f64::INFINITY),
            stop,
            ..Default::default()
        }),
        m => {
            return Err(DsmError::invalid(format!(
                "method = {m} is not a minimizer (0 = DSM_MIN_LBFGS, 1 = DSM_MIN_CG, \
                 2 = DSM_MIN_FIRE, 3 = DSM_MIN_NEWTON)"
            )))
        }
    })
}

fn run_minimizer(p: &Problem, m: &Minimizer, y0: &[f64]) -> Result<MinResult> {
    match m {
        Minimizer::Lbfgs(o) => lbfgs::minimize(p, y0, o),
        Minimizer::Cg(o) => cg::minimize(p, y0, o),
        Minimizer::Fire(o) => fire::minimize(p, y0, o),
        Minimizer::Newton(o) => newton::minimize(p, y0, o),
    }
}

fn min_result(r: &MinResult) -> DsmMinResult {
    DsmMinResult {
        energy: r.energy,
        grad_max: r.grad_max(),
        grad_norm: r.grad_norm(),
        iterations: r.iterations,
        evaluations: r.evaluations,
        reason: stop_reason_code(r.reason),
        converged: r.converged() as i32,
    }
}

/// Shared body of `dsm_minimize` and `dsm_model_minimize`.
///
/// # Safety
/// Pointer contract of `dsm_minimize`.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn minimize_on(
    p: &Problem,
    method: i32,
    opt: *const DsmMinOptions,
    x0: *const f64,
    ndof: usize,
    x_out: *mut f64,
    res: *mut DsmMinResult,
) -> Result<()> {
    // SAFETY: forwarded pointer contract.
    let o = unsafe { read_opt(opt)? };
    let m = minimizer(method, &o)?;
    check_ndof(p, "ndof", ndof)?;
    // x0 is copied before x_out is borrowed, so x_out == x0 (in place) is allowed.
    let y0 = {
        // SAFETY: forwarded pointer contract (`ndof` readable doubles).
        let x0 = unsafe { slice_in(x0, ndof, "x0")? };
        finite("x0", x0)?;
        p.restrict(x0)?
    };
    if x_out.is_null() && ndof > 0 {
        return Err(DsmError::new(Status::NullPointer, "x_out is NULL"));
    }
    let res = out_ptr(res, "res")?;
    let r = run_minimizer(p, &m, &y0)?;
    let x = p.expand(&r.x)?;
    finite_out("x_out", &x)?;
    finite_out("energy", &[r.energy])?;
    // SAFETY: forwarded pointer contract (`ndof` writable doubles); no other
    // borrow of the caller's arrays is alive.
    let x_out = unsafe { slice_out(x_out, ndof, "x_out")? };
    x_out.copy_from_slice(&x);
    // SAFETY: checked by `out_ptr`.
    unsafe { write_out(res, min_result(&r)) };
    Ok(())
}

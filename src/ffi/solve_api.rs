//! Scenes, minimizers, paths and the saddle check through the C ABI:
//! `dsm_problem_*`, `dsm_minimize`, `dsm_model_minimize`, `dsm_neb`,
//! `dsm_string`, `dsm_saddle_check` (see `include/dsm.h`).
//!
//! A [`DsmProblem`] wraps a [`Problem`] made from a model handle; it shares the
//! model (an `Arc`), so it stays valid after `dsm_model_free`. Every array
//! crossing this boundary is a **full** coordinate vector (`ndof = 3 nnode`,
//! node-major `x[3 i + d]`); entries at fixed DOFs are ignored on input (the
//! problem's reference or prescribed values are used) and written with those
//! values on output. Gradients are full vectors with zeros at fixed DOFs.
//! Node and component arguments follow `index_base` (0 or 1), like every other
//! index of `dsm.h`: with base 1, nodes are `1..=nnode` and components `1..=3`.

use super::handle::{check_base, DsmModel};
use super::model_api::handle;
use super::{guard, out_ptr, slice_in, slice_out, write_out};
use crate::error::{DsmError, Result, Status};
use crate::path::{neb, saddle, string, PathOptimizer, PathResult};
use crate::problem::{Indenter, Problem};
use crate::solve::fire::FireOptions;
use crate::solve::{cg, fire, lbfgs, newton, MinResult, Objective, StopCriteria, StopReason};

/// An opaque scene for the C ABI: a model plus fixed DOFs, prescribed values,
/// point forces and an optional spherical indenter.
#[derive(Debug)]
pub struct DsmProblem {
    problem: Problem,
}

/// Minimizer codes of `dsm_minimize` (`DSM_MIN_*` in `dsm.h`).
pub const MIN_LBFGS: i32 = 0;
/// Polak–Ribière+ conjugate gradients.
pub const MIN_CG: i32 = 1;
/// FIRE damped dynamics.
pub const MIN_FIRE: i32 = 2;
/// Newton with the exact sparse Hessian.
pub const MIN_NEWTON: i32 = 3;

/// Path optimizer codes of `DsmPathOptions::optimizer` (`DSM_PATH_*` in `dsm.h`).
pub const PATH_FIRE: i32 = 0;
/// Force-based L-BFGS.
pub const PATH_LBFGS: i32 = 1;
/// Hessian-preconditioned (Newton) image steps.
pub const PATH_NEWTON: i32 = 2;

/// Step cap used when `max_step == 0` for FIRE and the path optimizers (length units).
pub const DEFAULT_PATH_MAX_STEP: f64 = 0.1;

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

/// Options of `dsm_neb` and `dsm_string` (C layout; initialise with `dsm_path_options_default`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DsmPathOptions {
    /// Force tolerance (largest force component, energy / length, > 0). Default 1e-6.
    pub tol: f64,
    /// Iteration limit (string: of the relaxation and, separately, of the climbing step). Default 20 000.
    pub max_iterations: usize,
    /// NEB spring constant (energy / length², > 0; the string ignores it but it must be valid). Default 1.
    pub spring: f64,
    /// NEB: the climbing image switches on once the largest force component is
    /// below this (>= 0; +inf = from the start). Default +inf.
    pub climb_threshold: f64,
    /// String: iterations between spline reparametrisations (>= 1). Default 10.
    pub reparam_every: usize,
    /// 1: climbing image (NEB) / final climbing step (string); 0: none. Default 1.
    pub climbing: i32,
    /// `DSM_PATH_FIRE` (0), `DSM_PATH_LBFGS` (1) or `DSM_PATH_NEWTON` (2). Default FIRE.
    pub optimizer: i32,
    /// L-BFGS memory of the path optimizer (>= 1). Default 10.
    pub memory: usize,
    /// Largest change of any variable in one step (length); 0 = 0.1. Default 0.
    pub max_step: f64,
}

impl Default for DsmPathOptions {
    fn default() -> Self {
        let n = neb::NebOptions::default();
        let s = string::StringOptions::default();
        Self {
            tol: n.tol,
            max_iterations: n.max_iterations,
            spring: n.spring,
            climb_threshold: n.climb_threshold,
            reparam_every: s.reparam_every,
            climbing: 1,
            optimizer: PATH_FIRE,
            memory: 10,
            max_step: 0.0,
        }
    }
}

/// The outcome of `dsm_neb` / `dsm_string` (C layout).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DsmPathResult {
    /// `E[ts_index] - E[0]` (energy units).
    pub barrier: f64,
    /// Largest perpendicular-force component over the interior images at the last iteration.
    pub max_force: f64,
    /// 0-based index of the highest-energy image (the climbing image / transition state).
    pub ts_index: usize,
    /// Iterations performed.
    pub iterations: usize,
    /// 1 when the force tolerance was reached, 0 otherwise.
    pub converged: i32,
}

/// Borrows a problem pointer.
///
/// # Safety
/// `p` must be NULL or a live pointer from `dsm_problem_new`.
unsafe fn problem_ref<'a>(p: *const DsmProblem) -> Result<&'a Problem> {
    if p.is_null() {
        return Err(DsmError::new(Status::NullPointer, "problem is NULL"));
    }
    // SAFETY: non-NULL, live by the caller's contract.
    Ok(unsafe { &(*p).problem })
}

/// Borrows a problem pointer mutably.
///
/// # Safety
/// `p` must be NULL or a live pointer from `dsm_problem_new` not used by another thread.
unsafe fn problem_mut<'a>(p: *mut DsmProblem) -> Result<&'a mut Problem> {
    if p.is_null() {
        return Err(DsmError::new(Status::NullPointer, "problem is NULL"));
    }
    // SAFETY: non-NULL, live and exclusive by the caller's contract.
    Ok(unsafe { &mut (*p).problem })
}

/// Decodes a `(node, comp)` pair given in `index_base` into 0-based indices.
fn dof(p: &Problem, node: i64, comp: i32, index_base: i32) -> Result<(usize, usize)> {
    let base = check_base(index_base)? as i64;
    let nnode = p.model().nnode() as i64;
    if node < base || node >= nnode + base {
        return Err(DsmError::invalid(format!(
            "node = {node} is outside {base}..={} (nnode = {nnode}, index_base = {base})",
            nnode - 1 + base
        )));
    }
    let c = comp as i64;
    if c < base || c > 2 + base {
        return Err(DsmError::invalid(format!(
            "comp = {comp} is outside {base}..={} (x, y, z; index_base = {base})",
            2 + base
        )));
    }
    Ok(((node - base) as usize, (c - base) as usize))
}

fn check_ndof(p: &Problem, what: &str, got: usize) -> Result<()> {
    let n = p.model().ndof();
    if got == n {
        Ok(())
    } else {
        Err(DsmError::shape(format!(
            "{what} = {got}, expected ndof = {n} (3 * nnode)"
        )))
    }
}

/// Rejects NaN / Inf, naming the 0-based entry as C indexes it.
fn finite(what: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|a| !a.is_finite()) {
        None => Ok(()),
        Some(i) => Err(DsmError::non_finite(format!(
            "{what}[{i}] = {} is not finite (0-based index)",
            v[i]
        ))),
    }
}

/// Rejects a non-finite result before it is written (a success never carries NaN or Inf).
fn finite_out(what: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|a| !a.is_finite()) {
        None => Ok(()),
        Some(i) => Err(DsmError::non_finite(format!(
            "result {what}[{i}] = {} is not finite (0-based index; overflow?)",
            v[i]
        ))),
    }
}

fn nonneg(name: &str, v: f64) -> Result<()> {
    if v >= 0.0 && !v.is_nan() {
        Ok(())
    } else {
        Err(DsmError::invalid(format!("{name} = {v} must be >= 0")))
    }
}

fn nonneg_finite(name: &str, v: f64) -> Result<()> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(DsmError::invalid(format!(
            "{name} = {v} must be finite and >= 0"
        )))
    }
}

/// Reads an options pointer (NULL = defaults).
///
/// # Safety
/// `opt` NULL or valid for one read.
unsafe fn read_opt<T: Copy + Default>(opt: *const T) -> Result<T> {
    if opt.is_null() {
        return Ok(T::default());
    }
    if !(opt as usize).is_multiple_of(std::mem::align_of::<T>()) {
        return Err(DsmError::invalid("opt is not aligned"));
    }
    // SAFETY: non-NULL, aligned, readable by the caller's contract.
    Ok(unsafe { opt.read() })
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
    // SAFETY: forwarded pointer contract (`ndof` readable / writable doubles).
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

/// Writes the default minimizer options to `*opt`.
///
/// # Safety
/// `opt` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_min_options_default(opt: *mut DsmMinOptions) -> i32 {
    guard(|| {
        let opt = out_ptr(opt, "opt")?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(opt, DsmMinOptions::default()) };
        Ok(())
    })
}

/// Writes the default path options to `*opt`.
///
/// # Safety
/// `opt` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_path_options_default(opt: *mut DsmPathOptions) -> i32 {
    guard(|| {
        let opt = out_ptr(opt, "opt")?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(opt, DsmPathOptions::default()) };
        Ok(())
    })
}

/// A scene on model `m` with every DOF free and reference coordinates `x_ref`
/// (`ndof` values); `*out` set only on success. The problem shares the model.
///
/// # Safety
/// `m` a live model handle; `x_ref` readable for `ndof` doubles; `out` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_new(
    m: *const DsmModel,
    x_ref: *const f64,
    ndof: usize,
    out: *mut *mut DsmProblem,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let h = unsafe { handle(m)? };
        let out = out_ptr(out, "out")?;
        if ndof != h.ndof() {
            return Err(DsmError::shape(format!(
                "ndof = {ndof}, expected ndof = {} (3 * nnode)",
                h.ndof()
            )));
        }
        // SAFETY: forwarded pointer contract.
        let x_ref = unsafe { slice_in(x_ref, ndof, "x_ref")? };
        finite("x_ref", x_ref)?;
        let problem = Problem::new(h.shared_model(), x_ref.to_vec())?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(out, Box::into_raw(Box::new(DsmProblem { problem }))) };
        Ok(())
    })
}

/// Frees a problem (NULL is a no-op). No other thread may be using it.
///
/// # Safety
/// `p` NULL or a live pointer from `dsm_problem_new`, freed at most once.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_free(p: *mut DsmProblem) {
    if p.is_null() {
        return;
    }
    let _ = super::quietly(|| {
        // SAFETY: from `Box::into_raw` in `dsm_problem_new`, not freed before.
        drop(unsafe { Box::from_raw(p) });
    });
}

/// Number of free DOFs into `*nfree`.
///
/// # Safety
/// `p` a live problem; `nfree` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_nfree(p: *const DsmProblem, nfree: *mut usize) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_ref(p)? };
        let nfree = out_ptr(nfree, "nfree")?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(nfree, p.dim()) };
        Ok(())
    })
}

/// The full reference coordinates (prescribed values at prescribed DOFs).
///
/// # Safety
/// `p` a live problem; `x` writable for `ndof` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_reference(
    p: *const DsmProblem,
    x: *mut f64,
    ndof: usize,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_ref(p)? };
        check_ndof(p, "ndof", ndof)?;
        // SAFETY: forwarded pointer contract.
        let x = unsafe { slice_out(x, ndof, "x")? };
        x.copy_from_slice(p.reference());
        Ok(())
    })
}

/// Fixes component `comp` of `node` (both in `index_base`) at its reference value.
///
/// # Safety
/// `p` a live problem not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_fix_dof(
    p: *mut DsmProblem,
    node: i64,
    comp: i32,
    index_base: i32,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_mut(p)? };
        let (n, c) = dof(p, node, comp, index_base)?;
        p.fix_dof(n, c)
    })
}

/// Fixes all three components of `node` (in `index_base`).
///
/// # Safety
/// `p` a live problem not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_fix_node(
    p: *mut DsmProblem,
    node: i64,
    index_base: i32,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_mut(p)? };
        let (n, _) = dof(p, node, index_base, index_base)?;
        p.fix_node(n)
    })
}

/// Fixes component `comp` of `node` (in `index_base`) at `value` (rigid loading).
///
/// # Safety
/// `p` a live problem not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_prescribe(
    p: *mut DsmProblem,
    node: i64,
    comp: i32,
    value: f64,
    index_base: i32,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_mut(p)? };
        let (n, c) = dof(p, node, comp, index_base)?;
        if !value.is_finite() {
            return Err(DsmError::non_finite(format!(
                "value = {value} is not finite"
            )));
        }
        p.prescribe(n, c, value)
    })
}

/// Adds a constant force `f` (force units) on `node` (in `index_base`): energy `-f . x_node`.
///
/// # Safety
/// `p` a live problem not used by another thread; `f` readable for 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_add_point_force(
    p: *mut DsmProblem,
    node: i64,
    f: *const f64,
    index_base: i32,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let (p, f) = unsafe { (problem_mut(p)?, slice_in(f, 3, "f")?) };
        let (n, _) = dof(p, node, index_base, index_base)?;
        finite("f", f)?;
        p.add_point_force(n, [f[0], f[1], f[2]])
    })
}

/// Removes all point forces.
///
/// # Safety
/// `p` a live problem not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_clear_forces(p: *mut DsmProblem) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        unsafe { problem_mut(p)? }.clear_forces();
        Ok(())
    })
}

/// Sets (or moves) the spherical indenter: centre (length), radius `r0 > 0`,
/// constant `k > 0` (energy / length^3); node energy `k (r0 - r)^3 / 3` for `r < r0`.
///
/// # Safety
/// `p` a live problem not used by another thread; `centre` readable for 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_set_indenter(
    p: *mut DsmProblem,
    centre: *const f64,
    radius: f64,
    k: f64,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let (p, c) = unsafe { (problem_mut(p)?, slice_in(centre, 3, "centre")?) };
        finite("centre", c)?;
        let ind = Indenter::new([c[0], c[1], c[2]], radius, k)?;
        p.set_indenter(Some(ind));
        Ok(())
    })
}

/// Removes the indenter.
///
/// # Safety
/// `p` a live problem not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_clear_indenter(p: *mut DsmProblem) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        unsafe { problem_mut(p)? }.set_indenter(None);
        Ok(())
    })
}

/// Total force the indenter exerts on the shell at full coordinates `x` (zero without one).
///
/// # Safety
/// `p` a live problem; `x` readable for `ndof` doubles; `f` writable for 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_indenter_force(
    p: *const DsmProblem,
    x: *const f64,
    ndof: usize,
    f: *mut f64,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_ref(p)? };
        check_ndof(p, "ndof", ndof)?;
        // SAFETY: forwarded pointer contract.
        let (x, f) = unsafe { (slice_in(x, ndof, "x")?, slice_out(f, 3, "f")?) };
        finite("x", x)?;
        let force = p.indenter_force(&p.restrict(x)?)?;
        f.copy_from_slice(&force);
        Ok(())
    })
}

/// Total energy (elastic + loads + indenter) and its gradient at full `x`;
/// `g` is full (`ndof`) with zeros at fixed DOFs.
///
/// # Safety
/// `p` a live problem; `x` readable and `g` writable for `ndof` doubles; `e` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_problem_energy_gradient(
    p: *const DsmProblem,
    x: *const f64,
    ndof: usize,
    e: *mut f64,
    g: *mut f64,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_ref(p)? };
        check_ndof(p, "ndof", ndof)?;
        // SAFETY: forwarded pointer contract.
        let (x, g) = unsafe { (slice_in(x, ndof, "x")?, slice_out(g, ndof, "g")?) };
        let e = out_ptr(e, "e")?;
        finite("x", x)?;
        let y = p.restrict(x)?;
        let mut gy = vec![0.0; y.len()];
        let energy = p.value_gradient(&y, &mut gy)?;
        finite_out("g", &gy)?;
        g.iter_mut().for_each(|v| *v = 0.0);
        for (k, &i) in p.free_dofs().iter().enumerate() {
            g[i] = gy[k];
        }
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(e, energy) };
        Ok(())
    })
}

/// Minimises the scene from `x0` with `method` (`DSM_MIN_*`); `opt` NULL = defaults.
/// `x_out` (full, fixed DOFs at their reference/prescribed values) and `*res`
/// are written only on success; not converging within the limits is a success
/// (`res->converged == 0`, `res->reason` says why). `x_out` may be `x0` (in place).
///
/// # Safety
/// `p` a live problem; `x0` readable and `x_out` writable for `ndof` doubles;
/// `opt` NULL or one read; `res` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_minimize(
    p: *const DsmProblem,
    method: i32,
    opt: *const DsmMinOptions,
    x0: *const f64,
    ndof: usize,
    x_out: *mut f64,
    res: *mut DsmMinResult,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_ref(p)? };
        // SAFETY: forwarded pointer contract.
        unsafe { minimize_on(p, method, opt, x0, ndof, x_out, res) }
    })
}

/// As `dsm_minimize` on the model alone: every DOF free, no loads.
///
/// # Safety
/// `m` a live model handle; otherwise as `dsm_minimize`.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_minimize(
    m: *const DsmModel,
    method: i32,
    opt: *const DsmMinOptions,
    x0: *const f64,
    ndof: usize,
    x_out: *mut f64,
    res: *mut DsmMinResult,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let h = unsafe { handle(m)? };
        if ndof != h.ndof() {
            return Err(DsmError::shape(format!(
                "ndof = {ndof}, expected ndof = {} (3 * nnode)",
                h.ndof()
            )));
        }
        // SAFETY: forwarded pointer contract.
        let x = unsafe { slice_in(x0, ndof, "x0")? };
        finite("x0", x)?;
        let p = Problem::new(h.shared_model(), x.to_vec())?;
        // SAFETY: forwarded pointer contract.
        unsafe { minimize_on(&p, method, opt, x0, ndof, x_out, res) }
    })
}

fn path_optimizer(o: &DsmPathOptions) -> Result<PathOptimizer> {
    if o.memory == 0 {
        return Err(DsmError::invalid("opt->memory = 0 must be >= 1"));
    }
    nonneg("opt->max_step", o.max_step)?;
    let max_step = if o.max_step == 0.0 {
        DEFAULT_PATH_MAX_STEP
    } else {
        o.max_step
    };
    match o.optimizer {
        PATH_FIRE => Ok(PathOptimizer::Fire(FireOptions {
            max_step,
            ..Default::default()
        })),
        PATH_LBFGS => Ok(PathOptimizer::Lbfgs {
            memory: o.memory,
            max_step,
        }),
        PATH_NEWTON => Ok(PathOptimizer::Newton {
            max_step,
            refresh: 1,
        }),
        k => Err(DsmError::invalid(format!(
            "opt->optimizer = {k} must be 0 (DSM_PATH_FIRE), 1 (DSM_PATH_LBFGS) or 2 (DSM_PATH_NEWTON)"
        ))),
    }
}

fn check_path_options(o: &DsmPathOptions) -> Result<PathOptimizer> {
    if !(o.tol > 0.0 && o.tol.is_finite()) {
        return Err(DsmError::invalid(format!(
            "opt->tol = {} must be finite and > 0",
            o.tol
        )));
    }
    if !(o.spring > 0.0 && o.spring.is_finite()) {
        return Err(DsmError::invalid(format!(
            "opt->spring = {} must be finite and > 0",
            o.spring
        )));
    }
    nonneg("opt->climb_threshold", o.climb_threshold)?;
    if o.reparam_every == 0 {
        return Err(DsmError::invalid("opt->reparam_every = 0 must be >= 1"));
    }
    if !(o.climbing == 0 || o.climbing == 1) {
        return Err(DsmError::invalid(format!(
            "opt->climbing = {} must be 0 or 1",
            o.climbing
        )));
    }
    path_optimizer(o)
}

#[derive(Clone, Copy)]
enum PathMethod {
    Neb,
    String,
}

/// Shared body of `dsm_neb` and `dsm_string`.
///
/// # Safety
/// Pointer contract of `dsm_neb`.
#[allow(clippy::too_many_arguments)]
unsafe fn path_on(
    which: PathMethod,
    p: *const DsmProblem,
    opt: *const DsmPathOptions,
    images: *const f64,
    nimages: usize,
    ndof: usize,
    images_out: *mut f64,
    energies_out: *mut f64,
    res: *mut DsmPathResult,
) -> Result<()> {
    // SAFETY: forwarded pointer contract.
    let (p, o) = unsafe { (problem_ref(p)?, read_opt(opt)?) };
    let optimizer = check_path_options(&o)?;
    if nimages < 3 {
        return Err(DsmError::invalid(format!(
            "nimages = {nimages}: a path needs at least 3 images (two end states and one movable)"
        )));
    }
    check_ndof(p, "ndof", ndof)?;
    let total = nimages
        .checked_mul(ndof)
        .ok_or_else(|| DsmError::shape("nimages * ndof overflows"))?;
    // The input band is copied before the outputs are borrowed, so
    // images_out == images (in place) is allowed.
    let band: Vec<Vec<f64>> = {
        // SAFETY: forwarded pointer contract (`nimages * ndof` readable doubles).
        let im = unsafe { slice_in(images, total, "images")? };
        finite("images", im)?;
        im.chunks_exact(ndof)
            .map(|c| p.restrict(c))
            .collect::<Result<_>>()?
    };
    for (ptr_null, name) in [
        (images_out.is_null(), "images_out"),
        (energies_out.is_null(), "energies_out"),
    ] {
        if ptr_null {
            return Err(DsmError::new(
                Status::NullPointer,
                format!("{name} is NULL"),
            ));
        }
    }
    let res = out_ptr(res, "res")?;
    let climbing = o.climbing == 1;
    let r: PathResult = match which {
        PathMethod::Neb => neb::run(
            p,
            band,
            &neb::NebOptions {
                spring: o.spring,
                climbing,
                climb_threshold: o.climb_threshold,
                tol: o.tol,
                max_iterations: o.max_iterations,
                optimizer,
                progress: false,
                ..Default::default()
            },
        )?,
        PathMethod::String => string::run(
            p,
            band,
            &string::StringOptions {
                tol: o.tol,
                reparam_every: o.reparam_every,
                climbing,
                max_iterations: o.max_iterations,
                optimizer,
                progress: false,
                ..Default::default()
            },
        )?,
    };
    let Some(&(max_force, _)) = r.history.last() else {
        return Err(DsmError::new(
            Status::NumericalFailure,
            "the path diverged before its first complete iteration",
        ));
    };
    let mut full = Vec::new();
    crate::error::reserve(&mut full, "the output images", total)?;
    for y in &r.images {
        full.extend(p.expand(y)?);
    }
    finite_out("images_out", &full)?;
    finite_out("energies_out", &r.energies)?;
    finite_out("barrier", &[r.barrier, max_force])?;
    // SAFETY: forwarded pointer contract (`nimages * ndof` and `nimages`
    // writable doubles); the input borrow ended above.
    let (im_out, e_out) = unsafe {
        (
            slice_out(images_out, total, "images_out")?,
            slice_out(energies_out, nimages, "energies_out")?,
        )
    };
    im_out.copy_from_slice(&full);
    e_out.copy_from_slice(&r.energies);
    let out = DsmPathResult {
        barrier: r.barrier,
        max_force,
        ts_index: r.ts_index,
        iterations: r.iterations,
        converged: r.converged as i32,
    };
    // SAFETY: checked by `out_ptr`.
    unsafe { write_out(res, out) };
    Ok(())
}

/// Nudged elastic band (improved tangent, climbing image) on the scene.
/// `images` holds `nimages` full coordinate vectors image-major (image `k` at
/// `images[k * ndof]`); the first and last are the fixed end states. Outputs
/// (same shape, `nimages` energies, `*res`) are written only on success; not
/// converging within `max_iterations` is a success with `res->converged == 0`.
/// `images_out` may be `images` (in place).
///
/// # Safety
/// `p` a live problem; `images` readable and `images_out` writable for
/// `nimages * ndof` doubles; `energies_out` writable for `nimages`; `opt` NULL or one read.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_neb(
    p: *const DsmProblem,
    opt: *const DsmPathOptions,
    images: *const f64,
    nimages: usize,
    ndof: usize,
    images_out: *mut f64,
    energies_out: *mut f64,
    res: *mut DsmPathResult,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        unsafe {
            path_on(
                PathMethod::Neb,
                p,
                opt,
                images,
                nimages,
                ndof,
                images_out,
                energies_out,
                res,
            )
        }
    })
}

/// The string method (cubic-spline reparametrisation, final climbing step); as `dsm_neb`.
///
/// # Safety
/// As `dsm_neb`.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_string(
    p: *const DsmProblem,
    opt: *const DsmPathOptions,
    images: *const f64,
    nimages: usize,
    ndof: usize,
    images_out: *mut f64,
    energies_out: *mut f64,
    res: *mut DsmPathResult,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        unsafe {
            path_on(
                PathMethod::String,
                p,
                opt,
                images,
                nimages,
                ndof,
                images_out,
                energies_out,
                res,
            )
        }
    })
}

/// Number of negative Hessian eigenvalues on the free DOFs at full `x`
/// (relative threshold 1e-8 of the largest |eigenvalue|; dense up to 3000 free
/// DOFs, shift-invert Lanczos beyond); optionally the `nlowest` (<= 6 and <=
/// nfree) lowest eigenvalues, ascending.
///
/// # Safety
/// `p` a live problem; `x` readable for `ndof`; `negative` one write; `lowest`
/// NULL (only with `nlowest == 0`) or writable for `nlowest` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_saddle_check(
    p: *const DsmProblem,
    x: *const f64,
    ndof: usize,
    negative: *mut usize,
    lowest: *mut f64,
    nlowest: usize,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded pointer contract.
        let p = unsafe { problem_ref(p)? };
        check_ndof(p, "ndof", ndof)?;
        let cap = 6.min(p.dim());
        if nlowest > cap {
            return Err(DsmError::invalid(format!(
                "nlowest = {nlowest} must be <= {cap} (at most 6 and at most nfree = {})",
                p.dim()
            )));
        }
        // SAFETY: forwarded pointer contract; both lengths checked above.
        let (x, lowest) = unsafe {
            (
                slice_in(x, ndof, "x")?,
                slice_out(lowest, nlowest, "lowest")?,
            )
        };
        let negative = out_ptr(negative, "negative")?;
        finite("x", x)?;
        let s = saddle::check(p, &p.restrict(x)?, &saddle::SaddleOptions::default())?;
        if s.lowest.len() < nlowest {
            return Err(DsmError::new(
                Status::NumericalFailure,
                format!(
                    "only {} eigenvalues were found, nlowest = {nlowest}",
                    s.lowest.len()
                ),
            ));
        }
        finite_out("lowest", &s.lowest[..nlowest])?;
        lowest.copy_from_slice(&s.lowest[..nlowest]);
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(negative, s.negative) };
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn problem_handle_is_send_and_sync() {
        assert_send_sync::<DsmProblem>();
    }

    #[test]
    fn structs_have_no_padding_but_the_path_result_tail() {
        // Every field is 8 bytes except the i32 pairs; C computes the same.
        assert_eq!(std::mem::size_of::<DsmMinOptions>(), 7 * 8);
        assert_eq!(std::mem::size_of::<DsmMinResult>(), 5 * 8 + 2 * 4);
        assert_eq!(std::mem::size_of::<DsmPathOptions>(), 7 * 8 + 2 * 4);
        assert_eq!(std::mem::size_of::<DsmPathResult>(), 4 * 8 + 8);
    }
}

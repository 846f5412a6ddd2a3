//! Transition paths and the saddle check through the C ABI: `dsm_neb`,
//! `dsm_string`, `dsm_saddle_check` on a scene, the path options and result
//! structs and the `DSM_PATH_*` codes (see `include/dsm.h`).
//!
//! A band is `nimages` full coordinate vectors, image-major; the first and the
//! last image are the fixed end states. Not converging within the limits is a
//! success (`converged == 0`).

use super::minimize::nonneg;
use super::problem_api::{check_ndof, finite, finite_out, problem_ref, DsmProblem};
use super::{guard, out_ptr, read_opt, slice_in, slice_out, write_out};
use dsm::error::{DsmError, Result, Status};
use dsm::path::{neb, saddle, string, PathOptimizer, PathResult};
use dsm::solve::fire::FireOptions;
use dsm::solve::Objective;

/// Path optimizer codes of `DsmPathOptions::optimizer` (`DSM_PATH_*` in `dsm.h`).
pub const PATH_FIRE: i32 = 0;
/// Force-based L-BFGS.
pub const PATH_LBFGS: i32 = 1;
/// Hessian-preconditioned (Newton) image steps.
pub const PATH_NEWTON: i32 = 2;

/// Step cap used when `max_step == 0` for FIRE and the path optimizers (length units).
pub const DEFAULT_PATH_MAX_STEP: f64 = 0.1;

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
    dsm::error::reserve(&mut full, "the output images", total)?;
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

    #[test]
    fn structs_have_no_padding_but_the_path_result_tail() {
        // Every field is 8 bytes except the i32 pairs; C computes the same.
        assert_eq!(std::mem::size_of::<DsmPathOptions>(), 7 * 8 + 2 * 4);
        assert_eq!(std::mem::size_of::<DsmPathResult>(), 4 * 8 + 8);
    }
}

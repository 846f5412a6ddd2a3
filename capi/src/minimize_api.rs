//! The minimizers through the C ABI: `dsm_minimize` on a scene,
//! `dsm_model_minimize` on a model handle (and, through `model_ops.rs`, the
//! global `dsm_legacy_minimize`); their options and result structs, the
//! `DSM_MIN_*` / `DSM_STOP_*` codes and the shared body are in `minimize.rs`
//! (see `include/dsm.h`).
//!
//! Not converging within the limits is a success (`converged == 0`, `reason`
//! says why); `x_out` and `*res` are written only on success.

use super::handle::handle;
use super::minimize::{minimize_on, DsmMinOptions, DsmMinResult};
use super::model_ops;
use super::problem_api::{problem_ref, DsmProblem};
use super::{guard, out_ptr, write_out, DsmModel};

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

/// As `dsm_minimize` on the model alone: every DOF free, no loads (the body
/// `dsm_legacy_minimize` shares).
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
        // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
        unsafe { model_ops::minimize(handle(m)?, method, opt, x0, ndof, x_out, res) }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structs_have_no_padding() {
        // Every field is 8 bytes except the i32 pair; C computes the same.
        assert_eq!(std::mem::size_of::<DsmMinOptions>(), 7 * 8);
        assert_eq!(std::mem::size_of::<DsmMinResult>(), 5 * 8 + 2 * 4);
    }
}

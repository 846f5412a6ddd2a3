//! The C ABI declared in `include/dsm.h` (the only module with `unsafe`).
//!
//! Two families of calls:
//! - [`handle`]-based calls (`dsm_model_*`): an opaque [`DsmModel`] built from
//!   the legacy arrays; many may coexist and be used from different threads at
//!   once (evaluation is read-only, the handle is `Send + Sync`).
//! - [`solve_api`] scene calls (`dsm_problem_*` on a [`DsmProblem`] made from a
//!   model handle) and the minimizers, NEB, string and saddle check on them.
//! - [`legacy`] global-state calls (`dsm_legacy_*`) on which the Fortran module
//!   `fortran/dsm.f90` sits: `init` replaces the one global model.
//!
//! Rules every entry point follows:
//! - it returns a stable [`Status`] code (`0` = success);
//! - on failure a message naming the argument and entry is kept per thread and
//!   retrievable with [`error::dsm_last_error_message`]; a successful call clears it;
//! - outputs are written only on success (no partial results);
//! - NULL pointers are rejected with `Status::NullPointer` (a NULL is accepted
//!   only for a zero-length array);
//! - a Rust panic is caught and reported as `Status::Internal`, it never
//!   crosses the boundary.
//!
//! Index base: legacy lists (`blist`, `dlist`) are 1-based, column-major, as
//! Fortran stores them. Coordinates are node-major `x[3 i + d]`; dense
//! matrices `ndof x ndof` column-major. Sparse outputs take an explicit
//! `index_base` (0 or 1). Inputs and outputs must not overlap.

#![allow(unsafe_code)]
#![deny(unsafe_op_in_unsafe_fn)]

pub mod error;
pub mod handle;
pub mod legacy;
pub mod model_api;
pub mod solve_api;
pub mod topology;

use std::panic::{self, AssertUnwindSafe};

use crate::error::{DsmError, Result, Status};
pub use handle::DsmModel;
pub use solve_api::DsmProblem;

/// Runs `f`, converts its result (or a panic) to a status code and records
/// the message of a failure in the thread's last-error slot.
pub(crate) fn guard(f: impl FnOnce() -> Result<()>) -> i32 {
    match panic::catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => {
            error::clear_last_error();
            Status::Ok.code()
        }
        Ok(Err(e)) => {
            error::set_last_error(&e.message);
            e.status.code()
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            error::set_last_error(&format!(
                "internal error (Rust panic: {what}); please report it"
            ));
            Status::Internal.code()
        }
    }
}

/// Borrows `len` values at `ptr` as a slice; NULL is accepted only when `len == 0`.
///
/// # Safety
/// When `len > 0`, `ptr` must be valid for reads of `len` properly aligned `T`
/// for the duration of the returned borrow, and not written meanwhile.
pub(crate) unsafe fn slice_in<'a, T>(ptr: *const T, len: usize, name: &str) -> Result<&'a [T]> {
    if len == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(null(name));
    }
    check_aligned(ptr, name)?;
    // SAFETY: non-null and aligned (checked above); the caller guarantees
    // `len` readable elements that stay unmodified while borrowed.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// Borrows `len` values at `ptr` as a mutable slice; NULL is accepted only when `len == 0`.
///
/// # Safety
/// When `len > 0`, `ptr` must be valid for writes of `len` properly aligned `T`
/// and not aliased by any other argument for the duration of the borrow.
pub(crate) unsafe fn slice_out<'a, T>(ptr: *mut T, len: usize, name: &str) -> Result<&'a mut [T]> {
    if len == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(null(name));
    }
    check_aligned(ptr as *const T, name)?;
    // SAFETY: non-null and aligned (checked above); the caller guarantees
    // `len` writable elements that nothing else accesses while borrowed.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// Checks that a scalar output pointer is non-NULL and aligned, returning it.
pub(crate) fn out_ptr<T>(ptr: *mut T, name: &str) -> Result<*mut T> {
    if ptr.is_null() {
        return Err(null(name));
    }
    check_aligned(ptr as *const T, name)?;
    Ok(ptr)
}

/// Writes `value` through a pointer already checked by [`out_ptr`].
///
/// # Safety
/// `ptr` must be valid for a write of one `T`.
pub(crate) unsafe fn write_out<T>(ptr: *mut T, value: T) {
    // SAFETY: the caller passes a pointer checked non-NULL and aligned by
    // `out_ptr` and guarantees it is writable.
    unsafe { ptr.write(value) }
}

fn check_aligned<T>(ptr: *const T, name: &str) -> Result<()> {
    if (ptr as usize).is_multiple_of(std::mem::align_of::<T>()) {
        Ok(())
    } else {
        Err(DsmError::invalid(format!("{name} is not aligned")))
    }
}

fn null(name: &str) -> DsmError {
    DsmError::new(Status::NullPointer, format!("{name} is NULL"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_internal_with_a_message() {
        let code = guard(|| panic!("boom"));
        assert_eq!(code, Status::Internal.code());
        let msg = error::last_error_string();
        assert!(
            msg.contains("boom") && msg.contains("internal error"),
            "{msg}"
        );
        // A successful call clears the message.
        assert_eq!(guard(|| Ok(())), 0);
        assert_eq!(error::last_error_string(), "");
    }

    #[test]
    fn null_is_rejected_unless_empty() {
        // SAFETY: NULL with len 0 is never dereferenced; NULL with len 3 is rejected.
        unsafe {
            assert!(slice_in::<f64>(std::ptr::null(), 0, "x")
                .unwrap()
                .is_empty());
            let e = slice_in::<f64>(std::ptr::null(), 3, "x").unwrap_err();
            assert_eq!(e.status, Status::NullPointer);
            assert_eq!(e.message, "x is NULL");
        }
    }
}

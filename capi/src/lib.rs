//! The C ABI declared in `include/dsm.h`, over the safe library `dsm`: the
//! workspace's only crate with `unsafe` (each block says why it is sound).
//! Built as `libdsm_capi.{so,a}`, installed by `make install` as
//! `libdsm.so` and `libdsm.a`.
//!
//! Three families of calls (plus the per-element kernels `dsm_element_*`):
//! - handle-based calls (`dsm_model_*`): an opaque [`DsmModel`] built from
//!   the legacy arrays; many may coexist and be used from different threads at
//!   once (evaluation is read-only, the handle is `Send + Sync`).
//! - scene calls (`dsm_problem_*` on a [`DsmProblem`] made from a
//!   model handle) and the minimizers, NEB, string and saddle check on them.
//! - global-state calls (`dsm_legacy_*`) on which the Fortran module
//!   `fortran/dsm.f90` sits: `init` replaces the one global model.
//!
//! Files: `model_api` (handles) and `legacy` (the global model) find their
//! model and run the body the two share in `model_ops`; `problem_api`
//! (scenes), `minimize_api` (minimizers) and `path_api` (NEB, string, saddle
//! check) are the three solver APIs; `minimize` holds the minimizers' codes,
//! C structs and the body the handle, scene and global calls share;
//! `element_api`, `topology` and `error` (last-error text, status names) the
//! rest; `handle` is the model behind `DsmModel *` (and `handle()`, which
//! borrows one).
//!
//! Rules every entry point follows:
//! - it returns a stable [`Status`] code (`0` = success);
//! - on failure a message naming the argument and entry is kept per thread and
//!   retrievable with [`dsm_last_error_message`]; a successful call clears it;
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

#![deny(unsafe_op_in_unsafe_fn)]

mod element_api;
mod error;
mod handle;
mod legacy;
mod minimize;
mod minimize_api;
mod model_api;
mod model_ops;
mod path_api;
mod problem_api;
mod topology;

// The C ABI is flat (`dsm_capi::dsm_*`, as in `include/dsm.h`); the modules
// that implement it, and their helpers, are private.
pub use element_api::*;
pub use error::*;
pub use legacy::*;
pub use minimize::{
    stop_reason_code, DsmMinOptions, DsmMinResult, MIN_CG, MIN_FIRE, MIN_LBFGS, MIN_NEWTON,
};
pub use minimize_api::*;
pub use model_api::*;
pub use path_api::*;
pub use problem_api::*;
pub use topology::*;

use std::cell::{Cell, RefCell};
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

use dsm::error::{DsmError, Result, Status};
pub use handle::DsmModel;

thread_local! {
    /// Depth of [`quietly`] calls on this thread: a panic while it is > 0 is
    /// reported through the status and message only, never printed.
    static QUIET_DEPTH: Cell<u32> = const { Cell::new(0) };
    /// Where the last quiet panic on this thread happened (`file:line`).
    static PANIC_AT: RefCell<Option<String>> = const { RefCell::new(None) };
}

static QUIET_HOOK: Once = Once::new();

/// Installs (once per process) a panic hook that is silent for panics inside
/// [`quietly`] and hands every other panic to the hook that was installed
/// before, so panics outside the boundary print exactly as they did.
fn install_quiet_hook() {
    if std::thread::panicking() {
        return; // set_hook may not be called while panicking
    }
    QUIET_HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if QUIET_DEPTH.try_with(|d| d.get() > 0).unwrap_or(false) {
                let at = info
                    .location()
                    .map(|l| format!("{}:{}", l.file(), l.line()));
                let _ = PANIC_AT.try_with(|p| *p.borrow_mut() = at);
            } else {
                previous(info);
            }
        }));
    });
}

/// Runs `f` catching a panic, with the panic message kept out of stderr.
pub(crate) fn quietly<R>(f: impl FnOnce() -> R) -> std::thread::Result<R> {
    install_quiet_hook();
    QUIET_DEPTH.with(|d| d.set(d.get() + 1));
    let r = panic::catch_unwind(AssertUnwindSafe(f));
    QUIET_DEPTH.with(|d| d.set(d.get() - 1));
    r
}

/// Runs `f`, converts its result (or a panic) to a status code and records
/// the message of a failure in the thread's last-error slot. A panic prints
/// nothing; its message and location go into the last-error text.
pub(crate) fn guard(f: impl FnOnce() -> Result<()>) -> i32 {
    match quietly(f) {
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
            let at = PANIC_AT
                .with(|p| p.borrow_mut().take())
                .map_or(String::new(), |a| format!(" at {a}"));
            error::set_last_error(&format!(
                "internal error (Rust panic{at}: {what}); please report it"
            ));
            Status::Internal.code()
        }
    }
}

/// Rejects an array length whose byte size cannot exist (`> isize::MAX`):
/// a shape error before anything is read.
pub(crate) fn check_byte_len<T>(len: usize, name: &str) -> Result<()> {
    if len > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(DsmError::shape(format!(
            "{name}: length {len} is larger than any array can be"
        )));
    }
    Ok(())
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
    check_byte_len::<T>(len, name)?;
    if ptr.is_null() {
        return Err(null(name));
    }
    check_aligned(ptr, name)?;
    // SAFETY: non-null and aligned (checked above), `len * size_of::<T>()`
    // fits `isize`; the caller guarantees `len` readable elements that stay unmodified while borrowed.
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
    check_byte_len::<T>(len, name)?;
    if ptr.is_null() {
        return Err(null(name));
    }
    check_aligned(ptr as *const T, name)?;
    // SAFETY: non-null and aligned (checked above), `len * size_of::<T>()`
    // fits `isize`; the caller guarantees `len` writable elements that nothing else accesses while borrowed.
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

/// Reads an options pointer (NULL = defaults).
///
/// # Safety
/// `opt` NULL or valid for one read.
pub(crate) unsafe fn read_opt<T: Copy + Default>(opt: *const T) -> Result<T> {
    if opt.is_null() {
        return Ok(T::default());
    }
    if !(opt as usize).is_multiple_of(std::mem::align_of::<T>()) {
        return Err(DsmError::invalid("opt is not aligned"));
    }
    // SAFETY: non-NULL, aligned, readable by the caller's contract.
    Ok(unsafe { opt.read() })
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

    /// Child half of `panics_inside_the_boundary_are_silent`: panics inside
    /// `guard` and outside it, then prints the last-error text on stdout.
    #[test]
    fn panic_child() {
        if std::env::var_os("DSM_PANIC_CHILD").is_none() {
            return;
        }
        assert_eq!(guard(|| panic!("inside-boom")), Status::Internal.code());
        println!("last error: {}", error::last_error_string());
        let outside = std::panic::catch_unwind(|| panic!("outside-boom"));
        assert!(outside.is_err());
    }

    /// Issue 15: a panic caught by `guard` prints nothing (not even with
    /// RUST_BACKTRACE) and its message and location go into the last-error
    /// text; a panic outside the boundary still reaches the previous hook.
    #[test]
    fn panics_inside_the_boundary_are_silent() {
        let out = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "tests::panic_child",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("DSM_PANIC_CHILD", "1")
            .env("RUST_BACKTRACE", "1")
            .output()
            .unwrap();
        let (stdout, stderr) = (
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
        );
        assert!(out.status.success(), "{stdout}\n{stderr}");
        assert!(!stderr.contains("inside-boom"), "printed: {stderr}");
        assert!(
            stderr.contains("outside-boom"),
            "outside panic not printed: {stderr}"
        );
        let at = stdout
            .find("last error: ")
            .unwrap_or_else(|| panic!("no message in {stdout}"));
        let line = stdout[at..].lines().next().unwrap();
        assert!(
            line.starts_with("last error: internal error (Rust panic at capi/src/lib.rs:")
                && line.ends_with(": inside-boom); please report it"),
            "{line}"
        );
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

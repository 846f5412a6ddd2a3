//! `dsm_legacy_*`: the global-state calls under the Fortran module.
//!
//! One global model behind a `RwLock`. `dsm_legacy_init` builds a new model
//! and swaps it in only on success (a failed `init` keeps the previous model);
//! evaluations take a reference-counted snapshot, so a re-init from another
//! thread never invalidates a running evaluation. Calls before `init` fail
//! with `Status::NotInitialized`. `dsm_legacy_init` reads `DSM_NUM_THREADS`
//! (default 1, `0` = all cores) for the number of threads the model uses, so an
//! unchanged legacy program can use more than one core.
//!
//! Every call after `init` finds the global model and runs the body it shares
//! with its `dsm_model_*` twin (`model_ops.rs`), so both give the same status
//! and message for the same mistake.

use std::sync::{Arc, RwLock};

use super::guard;
use super::handle::DsmModel;
use super::minimize::{DsmMinOptions, DsmMinResult};
use super::model_api::read_legacy;
use super::model_ops::{self, HESSIAN_FASTEST};
use dsm::error::{DsmError, Result, Status};

/// The legacy `comphdiff` step (`eps0 = 1d-5` in the thesis).
pub const COMPHDIFF_EPS: f64 = 1e-5;

static GLOBAL: RwLock<Option<Arc<DsmModel>>> = RwLock::new(None);

fn current() -> Result<Arc<DsmModel>> {
    let g = GLOBAL.read().unwrap_or_else(|p| p.into_inner());
    g.clone().ok_or_else(|| {
        DsmError::new(
            Status::NotInitialized,
            "no model: call init (C: dsm_legacy_init) first",
        )
    })
}

fn replace(model: Option<Arc<DsmModel>>) {
    let old = {
        let mut g = GLOBAL.write().unwrap_or_else(|p| p.into_inner());
        std::mem::replace(&mut *g, model)
    };
    drop(old); // freed outside the lock
}

/// The legacy `init`: validates the arrays and replaces the global model (only on success).
///
/// # Safety
/// Array pointers readable for their stated lengths (NULL only with length 0).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_legacy_init(
    blist: *const i32,
    blist_rows: usize,
    blist_cols: usize,
    dlist: *const i32,
    dlist_rows: usize,
    dlist_cols: usize,
    s: *const f64,
    ns: usize,
    r0: *const f64,
    nr0: usize,
    b: *const f64,
    nb: usize,
    phi0: *const f64,
    nphi0: usize,
    nnode: i64,
) -> i32 {
    guard(|| {
        // SAFETY: pointer contract forwarded from the caller.
        let arrays = unsafe {
            read_legacy(
                blist, blist_rows, blist_cols, dlist, dlist_rows, dlist_cols, s, ns, r0, nr0, b,
                nb, phi0, nphi0, nnode,
            )?
        };
        let model = DsmModel::with_threads(arrays, threads_from_env()?)?;
        replace(Some(Arc::new(model)));
        Ok(())
    })
}

/// The environment variable that sets the legacy model's threads at `init`.
pub const NUM_THREADS_VAR: &str = "DSM_NUM_THREADS";

/// Threads for a new global model: `DSM_NUM_THREADS` (`0` = all cores), 1
/// when unset. A count above the cores is clamped to the cores, with a
/// warning on stderr (a legacy program has no other channel), before any
/// thread is spawned.
fn threads_from_env() -> Result<usize> {
    let requested = match std::env::var(NUM_THREADS_VAR) {
        Err(std::env::VarError::NotPresent) => return Ok(1),
        Ok(v) if v.trim().is_empty() => return Ok(1),
        Ok(v) => v.trim().parse::<usize>().map_err(|_| {
            DsmError::invalid(format!(
                "{NUM_THREADS_VAR} = '{}' is not a thread count (a non-negative integer; 0 = all cores)",
                dsm::limits::echo(&v)
            ))
        })?,
        Err(std::env::VarError::NotUnicode(_)) => {
            return Err(DsmError::invalid(format!(
                "{NUM_THREADS_VAR} is not valid Unicode"
            )))
        }
    };
    let (n, warning) = dsm::limits::thread_count(requested);
    if let Some(w) = warning {
        eprintln!("dsm: warning: {NUM_THREADS_VAR}: {w}");
    }
    Ok(n)
}

/// Number of threads the global model evaluates with, into `*n`.
///
/// # Safety
/// `n` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_threads(n: *mut usize) -> i32 {
    // SAFETY: pointer contract forwarded from the caller.
    guard(|| unsafe { model_ops::threads(&*current()?, n) })
}

/// Frees the global model (later calls fail with `NotInitialized` until the next init).
#[no_mangle]
pub extern "C" fn dsm_legacy_free() -> i32 {
    guard(|| {
        replace(None);
        Ok(())
    })
}

/// Degrees of freedom of the global model into `*ndof`.
///
/// # Safety
/// `ndof` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_ndof(ndof: *mut usize) -> i32 {
    // SAFETY: pointer contract forwarded from the caller.
    guard(|| unsafe { model_ops::ndof(&*current()?, ndof) })
}

/// Energy only (new entry point, Fortran `compe`).
///
/// # Safety
/// `x` readable for `nx` doubles; `e` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_compe(x: *const f64, nx: usize, e: *mut f64) -> i32 {
    // SAFETY: pointer contract forwarded from the caller.
    guard(|| unsafe { model_ops::energy(&*current()?, x, nx, e) })
}

/// The legacy `compev`: energy and gradient.
///
/// # Safety
/// `x` readable for `nx`, `v` writable for `nv` doubles; `e` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_compev(
    x: *const f64,
    nx: usize,
    e: *mut f64,
    v: *mut f64,
    nv: usize,
) -> i32 {
    // SAFETY: pointer contract forwarded from the caller.
    guard(|| unsafe { model_ops::energy_gradient(&*current()?, x, nx, e, v, nv, "v") })
}

/// The legacy `comph`: exact dense Hessian (fastest exact method).
///
/// # Safety
/// `x` readable for `nx`, `h` writable for `nh` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_comph(x: *const f64, nx: usize, h: *mut f64, nh: usize) -> i32 {
    // SAFETY: pointer contract forwarded from the caller.
    guard(|| unsafe { model_ops::hessian(&*current()?, HESSIAN_FASTEST, x, nx, h, nh) })
}

/// The legacy `comphdiff`: central differences of the gradient, `eps = 1e-5`.
///
/// # Safety
/// `x` readable for `nx`, `h` writable for `nh` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_comphdiff(
    x: *const f64,
    nx: usize,
    h: *mut f64,
    nh: usize,
) -> i32 {
    // SAFETY: pointer contract forwarded from the caller.
    guard(|| unsafe { model_ops::hessian_fd(&*current()?, x, nx, COMPHDIFF_EPS, h, nh) })
}

/// Sparse-Hessian entry count of the global model into `*nnz`.
///
/// # Safety
/// `nnz` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_sparse_nnz(nnz: *mut usize) -> i32 {
    // SAFETY: pointer contract forwarded from the caller.
    guard(|| unsafe { model_ops::sparse_nnz(&*current()?, nnz) })
}

/// CSC pattern of the global model's Hessian (as `dsm_model_sparse_pattern`).
///
/// # Safety
/// `col_ptr`, `row_idx` writable for their stated lengths.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_sparse_pattern(
    index_base: i32,
    col_ptr: *mut i64,
    ncol_ptr: usize,
    row_idx: *mut i64,
    nrow_idx: usize,
) -> i32 {
    guard(|| {
        let m = current()?;
        // SAFETY: pointer contract forwarded from the caller.
        unsafe { model_ops::sparse_pattern(&m, index_base, col_ptr, ncol_ptr, row_idx, nrow_idx) }
    })
}

/// Sparse Hessian values of the global model (fastest exact method).
///
/// # Safety
/// `x` readable for `nx`, `values` writable for `nvalues` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_sparse_values(
    x: *const f64,
    nx: usize,
    values: *mut f64,
    nvalues: usize,
) -> i32 {
    guard(|| {
        let m = current()?;
        // SAFETY: pointer contract forwarded from the caller.
        unsafe { model_ops::sparse_values(&m, HESSIAN_FASTEST, x, nx, values, nvalues) }
    })
}

/// Hessian-vector product `out = H(x) v` of the global model.
///
/// # Safety
/// `x`, `v` readable and `out` writable for their stated lengths.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_hvp(
    x: *const f64,
    nx: usize,
    v: *const f64,
    nv: usize,
    out: *mut f64,
    nout: usize,
) -> i32 {
    guard(|| {
        let m = current()?;
        // SAFETY: pointer contract forwarded from the caller.
        unsafe { model_ops::hvp(&m, HESSIAN_FASTEST, x, nx, v, nv, out, nout) }
    })
}

/// Number of degenerate elements of the global model at `x` into `*count`.
///
/// # Safety
/// `x` readable for `nx` doubles; `count` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_degenerate_count(
    x: *const f64,
    nx: usize,
    count: *mut usize,
) -> i32 {
    // SAFETY: pointer contract forwarded from the caller.
    guard(|| unsafe { model_ops::degenerate_count(&*current()?, x, nx, count) })
}

/// Minimises the global model from `x0` with every DOF free and no loads
/// (Fortran: `minimize`); as `dsm_model_minimize`.
///
/// # Safety
/// `x0` readable and `x_out` writable for `ndof` doubles; `opt` NULL or one
/// read; `res` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_minimize(
    method: i32,
    opt: *const DsmMinOptions,
    x0: *const f64,
    ndof: usize,
    x_out: *mut f64,
    res: *mut DsmMinResult,
) -> i32 {
    guard(|| {
        let m = current()?;
        // SAFETY: pointer contract forwarded from the caller.
        unsafe { model_ops::minimize(&m, method, opt, x0, ndof, x_out, res) }
    })
}

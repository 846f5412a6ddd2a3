//! `dsm_legacy_*`: the global-state calls under the Fortran module.
//!
//! One global model behind a `RwLock`. `dsm_legacy_init` builds a new model
//! and swaps it in only on success (a failed `init` keeps the previous model);
//! evaluations take a reference-counted snapshot, so a re-init from another
//! thread never invalidates a running evaluation. Calls before `init` fail
//! with `Status::NotInitialized`. `dsm_legacy_init` reads `DSM_NUM_THREADS`
//! (default 1, `0` = all cores) for the number of threads the model uses, so an
//! unchanged legacy program can use more than one core.

use std::sync::{Arc, RwLock};

use super::handle::{DsmModel, Want};
use super::model_api::read_legacy;
use super::solve_api::{minimize_on, DsmMinOptions, DsmMinResult};
use super::{guard, out_ptr, slice_in, slice_out, write_out};
use crate::error::{DsmError, Result, Status};
use crate::problem::Problem;
use crate::term::HessianMethod;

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
                crate::limits::echo(&v)
            ))
        })?,
        Err(std::env::VarError::NotUnicode(_)) => {
            return Err(DsmError::invalid(format!(
                "{NUM_THREADS_VAR} is not valid Unicode"
            )))
        }
    };
    let (n, warning) = crate::limits::thread_count(requested);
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
    guard(|| {
        let m = current()?;
        let n = out_ptr(n, "n")?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(n, m.threads()) };
        Ok(())
    })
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
    guard(|| {
        let m = current()?;
        let ndof = out_ptr(ndof, "ndof")?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(ndof, m.ndof()) };
        Ok(())
    })
}

/// Energy only (new entry point, Fortran `compe`).
///
/// # Safety
/// `x` readable for `nx` doubles; `e` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_compe(x: *const f64, nx: usize, e: *mut f64) -> i32 {
    guard(|| {
        let m = current()?;
        m.expect_len("x", nx, Want::X)?;
        // SAFETY: pointer contract forwarded from the caller; length checked.
        let x = unsafe { slice_in(x, nx, "x")? };
        let e = out_ptr(e, "e")?;
        let energy = m.energy(x)?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(e, energy) };
        Ok(())
    })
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
    guard(|| {
        let m = current()?;
        m.expect_len("x", nx, Want::X)?;
        m.expect_len("gradient", nv, Want::Ndof)?;
        // SAFETY: pointer contract forwarded from the caller; lengths checked.
        let (x, v) = unsafe { (slice_in(x, nx, "x")?, slice_out(v, nv, "v")?) };
        let e = out_ptr(e, "e")?;
        let energy = m.energy_gradient(x, v)?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(e, energy) };
        Ok(())
    })
}

/// The legacy `comph`: exact dense Hessian (fastest exact method).
///
/// # Safety
/// `x` readable for `nx`, `h` writable for `nh` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_comph(x: *const f64, nx: usize, h: *mut f64, nh: usize) -> i32 {
    guard(|| {
        let m = current()?;
        m.expect_len("x", nx, Want::X)?;
        m.expect_len("h", nh, Want::Dense)?;
        // SAFETY: pointer contract forwarded from the caller; lengths checked.
        let (x, h) = unsafe { (slice_in(x, nx, "x")?, slice_out(h, nh, "h")?) };
        m.hessian(HessianMethod::Fastest, x, h)
    })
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
    guard(|| {
        let m = current()?;
        m.expect_len("x", nx, Want::X)?;
        m.expect_len("h", nh, Want::Dense)?;
        // SAFETY: pointer contract forwarded from the caller; lengths checked.
        let (x, h) = unsafe { (slice_in(x, nx, "x")?, slice_out(h, nh, "h")?) };
        m.hessian_fd(x, COMPHDIFF_EPS, h)
    })
}

/// Sparse-Hessian entry count of the global model into `*nnz`.
///
/// # Safety
/// `nnz` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_legacy_sparse_nnz(nnz: *mut usize) -> i32 {
    guard(|| {
        let m = current()?;
        let nnz = out_ptr(nnz, "nnz")?;
        let n = m.sparse_nnz()?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(nnz, n) };
        Ok(())
    })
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
        super::handle::check_base(index_base)?;
        m.expect_len("col_ptr", ncol_ptr, Want::ColPtr)?;
        m.expect_len("row_idx", nrow_idx, Want::Nnz)?;
        // SAFETY: pointer contract forwarded from the caller; lengths checked.
        let (cp, ri) = unsafe {
            (
                slice_out(col_ptr, ncol_ptr, "col_ptr")?,
                slice_out(row_idx, nrow_idx, "row_idx")?,
            )
        };
        m.sparse_pattern(index_base, cp, ri)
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
        m.expect_len("x", nx, Want::X)?;
        m.expect_len("values", nvalues, Want::Nnz)?;
        // SAFETY: pointer contract forwarded from the caller; lengths checked.
        let (x, v) = unsafe { (slice_in(x, nx, "x")?, slice_out(values, nvalues, "values")?) };
        m.sparse_values(HessianMethod::Fastest, x, v)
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
        m.expect_len("x", nx, Want::X)?;
        m.expect_len("v", nv, Want::Ndof)?;
        m.expect_len("out", nout, Want::Ndof)?;
        // SAFETY: pointer contract forwarded from the caller; lengths checked.
        let (x, v, o) = unsafe {
            (
                slice_in(x, nx, "x")?,
                slice_in(v, nv, "v")?,
                slice_out(out, nout, "out")?,
            )
        };
        m.hvp(HessianMethod::Fastest, x, v, o)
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
    guard(|| {
        let m = current()?;
        m.expect_len("x", nx, Want::X)?;
        // SAFETY: pointer contract forwarded from the caller; length checked.
        let x = unsafe { slice_in(x, nx, "x")? };
        let count = out_ptr(count, "count")?;
        let n = m.degenerate(x)?.len();
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(count, n) };
        Ok(())
    })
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
        if ndof != m.ndof() {
            return Err(DsmError::shape(format!(
                "ndof = {ndof}, expected ndof = {} (3 * nnode)",
                m.ndof()
            )));
        }
        // SAFETY: pointer contract forwarded from the caller.
        let x = unsafe { slice_in(x0, ndof, "x")? };
        crate::error::check_finite("x", x)?;
        let p = Problem::new(m.shared_model(), x.to_vec())?;
        // SAFETY: pointer contract forwarded from the caller.
        unsafe { minimize_on(&p, method, opt, x0, ndof, x_out, res) }
    })
}

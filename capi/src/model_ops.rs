//! The one body of every model call that exists twice in the C ABI: once on a
//! handle (`dsm_model_*`, `model_api.rs`) and once on the global model of the
//! Fortran `init` (`dsm_legacy_*`, `legacy.rs`).
//!
//! Each entry point only finds its model (the handle, or the global snapshot)
//! and calls the function here, so the two paths check the same things in the
//! same order and give the same status and message for the same mistake. The
//! only differences are the ones the header spells: the name of an argument
//! where the two prototypes name it differently (`g` / `v`), and the Hessian
//! method and difference step a legacy call fixes.
//!
//! Coordinates are checked as the model checks them: a wrong length is
//! `DSM_SHAPE_MISMATCH` ("x has 5 entries, expected ndof = 3 * nnode = 6") and
//! a NaN or Inf is `DSM_NON_FINITE` naming the 1-based entry in Fortran
//! notation ("x(5) = NaN is not finite"), the notation of the legacy arrays
//! and of the Fortran module that sits on these calls.

use super::handle::{hessian_method, DsmModel, Want};
use super::minimize::{minimize_on, DsmMinOptions, DsmMinResult};
use super::problem_api::check_ndof_len;
use super::{out_ptr, slice_in, slice_out, write_out};
use dsm::error::{check_finite, Result};
use dsm::problem::Problem;

/// `DSM_HESSIAN_FASTEST`, the method of every legacy Hessian call.
pub(crate) const HESSIAN_FASTEST: i32 = 0;

/// Checks the lengths of `x` (`nx`) and of one output array (`name`, `nout`
/// entries, length `want`), in that order, then borrows both.
///
/// # Safety
/// `x` readable for `nx` doubles, `out` writable for `nout` values.
unsafe fn x_and_out<'a, T>(
    m: &DsmModel,
    x: *const f64,
    nx: usize,
    (out, nout, name, want): (*mut T, usize, &str, Want),
) -> Result<(&'a [f64], &'a mut [T])> {
    m.expect_len("x", nx, Want::X)?;
    m.expect_len(name, nout, want)?;
    // SAFETY: pointer contract forwarded from the caller; lengths checked.
    unsafe { Ok((slice_in(x, nx, "x")?, slice_out(out, nout, name)?)) }
}

/// Writes the number of degrees of freedom to `*ndof`.
///
/// # Safety
/// `ndof` valid for one write.
pub(crate) unsafe fn ndof(m: &DsmModel, ndof: *mut usize) -> Result<()> {
    let ndof = out_ptr(ndof, "ndof")?;
    // SAFETY: checked by `out_ptr`; writable by the caller's contract.
    unsafe { write_out(ndof, m.ndof()) };
    Ok(())
}

/// Writes the number of threads the model evaluates with to `*n`.
///
/// # Safety
/// `n` valid for one write.
pub(crate) unsafe fn threads(m: &DsmModel, n: *mut usize) -> Result<()> {
    let n = out_ptr(n, "n")?;
    // SAFETY: checked by `out_ptr`; writable by the caller's contract.
    unsafe { write_out(n, m.threads()) };
    Ok(())
}

/// Energy at `x` into `*e`.
///
/// # Safety
/// `x` readable for `nx` doubles; `e` valid for one write.
pub(crate) unsafe fn energy(m: &DsmModel, x: *const f64, nx: usize, e: *mut f64) -> Result<()> {
    m.expect_len("x", nx, Want::X)?;
    // SAFETY: pointer contract forwarded from the caller; length checked.
    let x = unsafe { slice_in(x, nx, "x")? };
    let e = out_ptr(e, "e")?;
    let energy = m.energy(x)?;
    // SAFETY: checked by `out_ptr`.
    unsafe { write_out(e, energy) };
    Ok(())
}

/// Energy into `*e` and gradient into `g` (`ng` doubles; `g_name` is the
/// argument's name in the entry point's prototype, for a NULL message).
///
/// # Safety
/// `x` readable for `nx`, `g` writable for `ng` doubles; `e` valid for one write.
pub(crate) unsafe fn energy_gradient(
    m: &DsmModel,
    x: *const f64,
    nx: usize,
    e: *mut f64,
    g: *mut f64,
    ng: usize,
    g_name: &str,
) -> Result<()> {
    m.expect_len("x", nx, Want::X)?;
    m.expect_len("gradient", ng, Want::Ndof)?;
    // SAFETY: pointer contract forwarded from the caller; lengths checked.
    let (x, g) = unsafe { (slice_in(x, nx, "x")?, slice_out(g, ng, g_name)?) };
    let e = out_ptr(e, "e")?;
    let energy = m.energy_gradient(x, g)?;
    // SAFETY: checked by `out_ptr`.
    unsafe { write_out(e, energy) };
    Ok(())
}

/// Dense exact Hessian by the C `method` code (decoded after the length checks).
///
/// # Safety
/// `x` readable for `nx`, `h` writable for `nh` doubles.
pub(crate) unsafe fn hessian(
    m: &DsmModel,
    method: i32,
    x: *const f64,
    nx: usize,
    h: *mut f64,
    nh: usize,
) -> Result<()> {
    // SAFETY: pointer contract forwarded from the caller.
    let (x, h) = unsafe { x_and_out(m, x, nx, (h, nh, "h", Want::Dense))? };
    m.hessian(hessian_method(method)?, x, h)
}

/// Central-difference Hessian with step `eps`.
///
/// # Safety
/// `x` readable for `nx`, `h` writable for `nh` doubles.
pub(crate) unsafe fn hessian_fd(
    m: &DsmModel,
    x: *const f64,
    nx: usize,
    eps: f64,
    h: *mut f64,
    nh: usize,
) -> Result<()> {
    // SAFETY: pointer contract forwarded from the caller.
    let (x, h) = unsafe { x_and_out(m, x, nx, (h, nh, "h", Want::Dense))? };
    m.hessian_fd(x, eps, h)
}

/// Number of stored sparse-Hessian entries into `*nnz`.
///
/// # Safety
/// `nnz` valid for one write.
pub(crate) unsafe fn sparse_nnz(m: &DsmModel, nnz: *mut usize) -> Result<()> {
    let nnz = out_ptr(nnz, "nnz")?;
    let n = m.sparse_nnz()?;
    // SAFETY: checked by `out_ptr`; writable by the caller's contract.
    unsafe { write_out(nnz, n) };
    Ok(())
}

/// The CSC pattern shifted by `index_base`.
///
/// # Safety
/// `col_ptr`, `row_idx` writable for their stated lengths.
pub(crate) unsafe fn sparse_pattern(
    m: &DsmModel,
    index_base: i32,
    col_ptr: *mut i64,
    ncol_ptr: usize,
    row_idx: *mut i64,
    nrow_idx: usize,
) -> Result<()> {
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
}

/// Sparse Hessian values by the C `method` code (decoded after the length checks).
///
/// # Safety
/// `x` readable for `nx`, `values` writable for `nvalues` doubles.
pub(crate) unsafe fn sparse_values(
    m: &DsmModel,
    method: i32,
    x: *const f64,
    nx: usize,
    values: *mut f64,
    nvalues: usize,
) -> Result<()> {
    // SAFETY: pointer contract forwarded from the caller.
    let (x, v) = unsafe { x_and_out(m, x, nx, (values, nvalues, "values", Want::Nnz))? };
    m.sparse_values(hessian_method(method)?, x, v)
}

/// `out = H(x) v` by the C `method` code (decoded after the length checks).
///
/// # Safety
/// `x`, `v` readable and `out` writable for their stated lengths.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn hvp(
    m: &DsmModel,
    method: i32,
    x: *const f64,
    nx: usize,
    v: *const f64,
    nv: usize,
    out: *mut f64,
    nout: usize,
) -> Result<()> {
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
    m.hvp(hessian_method(method)?, x, v, o)
}

/// Number of degenerate elements at `x` into `*count`.
///
/// # Safety
/// `x` readable for `nx` doubles; `count` valid for one write.
pub(crate) unsafe fn degenerate_count(
    m: &DsmModel,
    x: *const f64,
    nx: usize,
    count: *mut usize,
) -> Result<()> {
    m.expect_len("x", nx, Want::X)?;
    // SAFETY: pointer contract forwarded from the caller; length checked.
    let x = unsafe { slice_in(x, nx, "x")? };
    let count = out_ptr(count, "count")?;
    let n = m.degenerate(x)?.len();
    // SAFETY: checked by `out_ptr`.
    unsafe { write_out(count, n) };
    Ok(())
}

/// Minimises the model from `x0` with every DOF free and no loads. A NULL
/// `x0` is named as the C argument (`x0 is NULL`); a NaN or Inf in it as the
/// model names coordinates (`x(k)`, 1-based), the text the Fortran
/// `minimize(x, ...)` shows.
///
/// # Safety
/// `x0` readable and `x_out` writable for `ndof` doubles; `opt` NULL or one
/// read; `res` one write.
pub(crate) unsafe fn minimize(
    m: &DsmModel,
    method: i32,
    opt: *const DsmMinOptions,
    x0: *const f64,
    ndof: usize,
    x_out: *mut f64,
    res: *mut DsmMinResult,
) -> Result<()> {
    check_ndof_len("ndof", ndof, m.ndof())?;
    // SAFETY: pointer contract forwarded from the caller; length checked.
    let x = unsafe { slice_in(x0, ndof, "x0")? };
    check_finite("x", x)?;
    let p = Problem::new(m.shared_model(), x.to_vec())?;
    // SAFETY: pointer contract forwarded from the caller.
    unsafe { minimize_on(&p, method, opt, x0, ndof, x_out, res) }
}

//! `dsm_model_*`: handle-based calls. See `include/dsm.h` for shapes and index bases.
//!
//! Every call with a `dsm_legacy_*` twin borrows the handle and runs the body
//! the two share (`model_ops.rs`), so both give the same status and message for
//! the same mistake.

use super::handle::{handle, DsmModel, Want};
use super::model_ops;
use super::{guard, out_ptr, slice_in, slice_out, write_out};
use dsm::error::{try_copy, Result};
use dsm::network::LegacyArrays;

/// Copies the legacy `init` arrays from C pointers (shared with `dsm_legacy_init`).
///
/// # Safety
/// Every pointer must be NULL (only with a zero length) or valid for reads of
/// its stated length (`blist`: `blist_rows * blist_cols`, `dlist`: `dlist_rows * dlist_cols`).
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn read_legacy(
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
) -> Result<LegacyArrays> {
    // Every size is checked before any caller memory is touched.
    dsm::network::check_legacy_sizes(
        blist_rows, blist_cols, dlist_rows, dlist_cols, ns, nr0, nb, nphi0, nnode,
    )?;
    // Cannot overflow: check_legacy_sizes bounded the row counts.
    let (nbl, ndl) = (blist_rows * blist_cols, dlist_rows * dlist_cols);
    // SAFETY (all six reads): the caller guarantees each pointer is readable for
    // its stated length; `slice_in` rejects NULL with a non-zero length.
    let arrays = unsafe {
        LegacyArrays {
            blist: try_copy("blist", slice_in(blist, nbl, "blist")?)?,
            blist_rows,
            blist_cols,
            dlist: try_copy("dlist", slice_in(dlist, ndl, "dlist")?)?,
            dlist_rows,
            dlist_cols,
            s: try_copy("S", slice_in(s, ns, "S")?)?,
            r0: try_copy("r0_", slice_in(r0, nr0, "r0_")?)?,
            b: try_copy("B", slice_in(b, nb, "B")?)?,
            phi0: try_copy("phi0_", slice_in(phi0, nphi0, "phi0_")?)?,
            nnode,
        }
    };
    Ok(arrays)
}

/// Builds a model from the legacy `init` arrays; `*out` is set only on success.
///
/// # Safety
/// Array pointers as in `include/dsm.h`; `out` must be valid for one write.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_model_new_legacy(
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
    out: *mut *mut DsmModel,
) -> i32 {
    guard(|| {
        let out = out_ptr(out, "out")?;
        // SAFETY: pointer contract forwarded from this function's caller.
        let arrays = unsafe {
            read_legacy(
                blist, blist_rows, blist_cols, dlist, dlist_rows, dlist_cols, s, ns, r0, nr0, b,
                nb, phi0, nphi0, nnode,
            )?
        };
        let model = Box::new(DsmModel::new(arrays)?);
        // SAFETY: `out` checked non-NULL and aligned; the caller guarantees it is writable.
        unsafe { write_out(out, Box::into_raw(model)) };
        Ok(())
    })
}

/// Frees a handle (NULL is a no-op). The handle must not be in use by another thread.
///
/// # Safety
/// `m` must be NULL or a live handle from `dsm_model_new_legacy`, freed at most once.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_free(m: *mut DsmModel) {
    if m.is_null() {
        return;
    }
    let _ = super::quietly(|| {
        // SAFETY: the caller passes a pointer from `Box::into_raw` in
        // `dsm_model_new_legacy` that was not freed before.
        drop(unsafe { Box::from_raw(m) });
    });
}

/// Writes the number of degrees of freedom (`3 nnode`) to `*ndof`.
///
/// # Safety
/// `m` a live handle; `ndof` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_ndof(m: *const DsmModel, ndof: *mut usize) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; `ndof` as the caller promises.
    guard(|| unsafe { model_ops::ndof(handle(m)?, ndof) })
}

/// Energy at `x` (`nx = ndof` values) into `*e`.
///
/// # Safety
/// `m` a live handle; `x` readable for `nx` doubles; `e` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_energy(
    m: *const DsmModel,
    x: *const f64,
    nx: usize,
    e: *mut f64,
) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
    guard(|| unsafe { model_ops::energy(handle(m)?, x, nx, e) })
}

/// Energy and gradient at `x`.
///
/// # Safety
/// `m` a live handle; `x` readable for `nx`, `g` writable for `ng` doubles; `e` one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_energy_gradient(
    m: *const DsmModel,
    x: *const f64,
    nx: usize,
    e: *mut f64,
    g: *mut f64,
    ng: usize,
) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
    guard(|| unsafe { model_ops::energy_gradient(handle(m)?, x, nx, e, g, ng, "g") })
}

/// Dense exact Hessian (`ndof x ndof`, column-major) by `method` (0 fastest, 1 hyper-dual).
///
/// # Safety
/// `m` a live handle; `x` readable for `nx`, `h` writable for `nh` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_hessian(
    m: *const DsmModel,
    method: i32,
    x: *const f64,
    nx: usize,
    h: *mut f64,
    nh: usize,
) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
    guard(|| unsafe { model_ops::hessian(handle(m)?, method, x, nx, h, nh) })
}

/// The legacy central-difference Hessian (column i = (g(x+eps e_i) - g(x-eps e_i)) / (2 eps)).
///
/// # Safety
/// `m` a live handle; `x` readable for `nx`, `h` writable for `nh` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_hessian_fd(
    m: *const DsmModel,
    x: *const f64,
    nx: usize,
    eps: f64,
    h: *mut f64,
    nh: usize,
) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
    guard(|| unsafe { model_ops::hessian_fd(handle(m)?, x, nx, eps, h, nh) })
}

/// Number of stored entries (both triangles) of the sparse Hessian into `*nnz`.
///
/// # Safety
/// `m` a live handle; `nnz` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_sparse_nnz(m: *const DsmModel, nnz: *mut usize) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; `nnz` as the caller promises.
    guard(|| unsafe { model_ops::sparse_nnz(handle(m)?, nnz) })
}

/// Copies the CSC pattern: `col_ptr` (`ndof + 1`), `row_idx` (`nnz`), indices shifted by `index_base`.
///
/// # Safety
/// `m` a live handle; `col_ptr`, `row_idx` writable for their stated lengths.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_sparse_pattern(
    m: *const DsmModel,
    index_base: i32,
    col_ptr: *mut i64,
    ncol_ptr: usize,
    row_idx: *mut i64,
    nrow_idx: usize,
) -> i32 {
    guard(|| {
        // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
        unsafe {
            model_ops::sparse_pattern(handle(m)?, index_base, col_ptr, ncol_ptr, row_idx, nrow_idx)
        }
    })
}

/// Sparse Hessian values (`nnz`, aligned with `row_idx` of the pattern).
///
/// # Safety
/// `m` a live handle; `x` readable for `nx`, `values` writable for `nvalues` doubles.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_sparse_values(
    m: *const DsmModel,
    method: i32,
    x: *const f64,
    nx: usize,
    values: *mut f64,
    nvalues: usize,
) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
    guard(|| unsafe { model_ops::sparse_values(handle(m)?, method, x, nx, values, nvalues) })
}

/// Hessian-vector product `out = H(x) v` without forming `H`.
///
/// # Safety
/// `m` a live handle; `x`, `v` readable and `out` writable for their stated lengths.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_model_hvp(
    m: *const DsmModel,
    method: i32,
    x: *const f64,
    nx: usize,
    v: *const f64,
    nv: usize,
    out: *mut f64,
    nout: usize,
) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
    guard(|| unsafe { model_ops::hvp(handle(m)?, method, x, nx, v, nv, out, nout) })
}

/// Number of degenerate elements at `x` into `*count`.
///
/// # Safety
/// `m` a live handle; `x` readable for `nx` doubles; `count` valid for one write.
#[no_mangle]
pub unsafe extern "C" fn dsm_model_degenerate_count(
    m: *const DsmModel,
    x: *const f64,
    nx: usize,
    count: *mut usize,
) -> i32 {
    // SAFETY: `m` is NULL (refused by `handle`) or a live handle; arrays as the caller promises.
    guard(|| unsafe { model_ops::degenerate_count(handle(m)?, x, nx, count) })
}

/// Lists degenerate elements: `terms[k]` (bonds = base + 0, dihedrals = base + 1) and
/// `elements[k]` (row of `blist`/`dlist`, shifted by `index_base`), `cap` entries each.
///
/// # Safety
/// `m` a live handle; `x` readable for `nx`; `terms`, `elements` writable for `cap`;
/// `count` valid for one write.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_model_degenerate_list(
    m: *const DsmModel,
    x: *const f64,
    nx: usize,
    index_base: i32,
    terms: *mut i32,
    elements: *mut i64,
    cap: usize,
    count: *mut usize,
) -> i32 {
    guard(|| {
        // SAFETY: `m` is NULL (refused by `handle`) or a live handle from dsm_model_new_legacy, the caller's contract.
        let m = unsafe { handle(m)? };
        m.expect_len("x", nx, Want::X)?;
        // SAFETY: pointer contract forwarded from the caller; x's length checked,
        // terms and elements are caller arrays of `cap` entries.
        let (x, t, e) = unsafe {
            (
                slice_in(x, nx, "x")?,
                slice_out(terms, cap, "terms")?,
                slice_out(elements, cap, "elements")?,
            )
        };
        let count = out_ptr(count, "count")?;
        let n = m.degenerate_list(x, index_base, t, e)?;
        // SAFETY: checked by `out_ptr`.
        unsafe { write_out(count, n) };
        Ok(())
    })
}

//! Scenes through the C ABI: `dsm_problem_*` (see `include/dsm.h`).
//!
//! A [`DsmProblem`] wraps a [`Problem`] made from a model handle; it shares the
//! model (an `Arc`), so it stays valid after `dsm_model_free`. Every array
//! crossing this boundary is a **full** coordinate vector (`ndof = 3 nnode`,
//! node-major `x[3 i + d]`); entries at fixed DOFs are ignored on input (the
//! problem's reference or prescribed values are used) and written with those
//! values on output. Gradients are full vectors with zeros at fixed DOFs.
//! Node and component arguments follow `index_base` (0 or 1), like every other
//! index of `dsm.h`: with base 1, nodes are `1..=nnode` and components `1..=3`.
//! A NaN or Inf in an input vector is named as C indexes it
//! (`x0[5] = NaN is not finite (0-based index)`); the minimizers and paths
//! (`minimize_api.rs`, `path_api.rs`) use these checks too.

use super::handle::{check_base, handle, DsmModel};
use super::{guard, out_ptr, slice_in, slice_out, write_out};
use dsm::error::{DsmError, Result, Status};
use dsm::problem::{Indenter, Problem};
use dsm::solve::Objective;

/// An opaque scene for the C ABI: a model plus fixed DOFs, prescribed values,
/// point forces and an optional spherical indenter.
#[derive(Debug)]
pub struct DsmProblem {
    problem: Problem,
}

/// Borrows a problem pointer.
///
/// # Safety
/// `p` must be NULL or a live pointer from `dsm_problem_new`.
pub(super) unsafe fn problem_ref<'a>(p: *const DsmProblem) -> Result<&'a Problem> {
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
pub(super) unsafe fn problem_mut<'a>(p: *mut DsmProblem) -> Result<&'a mut Problem> {
    if p.is_null() {
        return Err(DsmError::new(Status::NullPointer, "problem is NULL"));
    }
    // SAFETY: non-NULL, live and exclusive by the caller's contract.
    Ok(unsafe { &mut (*p).problem })
}

/// Decodes a `(node, comp)` pair given in `index_base` into 0-based indices.
pub(super) fn dof(p: &Problem, node: i64, comp: i32, index_base: i32) -> Result<(usize, usize)> {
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

/// Checks that length argument `what` is the scene's `ndof`.
pub(super) fn check_ndof(p: &Problem, what: &str, got: usize) -> Result<()> {
    check_ndof_len(what, got, p.model().ndof())
}

/// Checks that length argument `what` (`got`) is the model's `ndof = n`.
pub(crate) fn check_ndof_len(what: &str, got: usize, n: usize) -> Result<()> {
    if got == n {
        Ok(())
    } else {
        Err(DsmError::shape(format!(
            "{what} = {got}, expected ndof = {n} (3 * nnode)"
        )))
    }
}

/// Rejects NaN / Inf, naming the 0-based entry as C indexes it.
pub(super) fn finite(what: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|a| !a.is_finite()) {
        None => Ok(()),
        Some(i) => Err(DsmError::non_finite(format!(
            "{what}[{i}] = {} is not finite (0-based index)",
            v[i]
        ))),
    }
}

/// Rejects a non-finite result before it is written (a success never carries NaN or Inf).
pub(super) fn finite_out(what: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|a| !a.is_finite()) {
        None => Ok(()),
        Some(i) => Err(DsmError::non_finite(format!(
            "result {what}[{i}] = {} is not finite (0-based index; overflow?)",
            v[i]
        ))),
    }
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
        check_ndof_len("ndof", ndof, h.ndof())?;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn problem_handle_is_send_and_sync() {
        assert_send_sync::<DsmProblem>();
    }
}

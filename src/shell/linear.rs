//! Small-deflection (linear) statics: solve `K u = f` on the free degrees of
//! freedom with the exact sparse Hessian `K` at a rest state.
//!
//! This is the one Newton step from the rest state that small-deflection
//! benchmarks need (thesis Figs. 2.8/2.9); the full nonlinear Newton solver
//! lives in `crate::solve`. `K` is assembled once ([`crate::Model::hessian_sparse`]),
//! restricted to the free DOFs and factorised by faer's sparse Cholesky.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

use crate::error::{check_finite, DsmError, Result, Status};
use crate::model::Model;
use crate::sparse::SparseHessian;

/// Displacement `u` (length `ndof`, zero on fixed DOFs) solving `K(x0) u = f`
/// on the DOFs with `fixed[k] == false`. `x0` is the state (usually the rest
/// shape) where `K` is taken, `f` the nodal forces (length `ndof`; entries on
/// fixed DOFs are ignored). Fails with `NumericalFailure` when the reduced `K`
/// is not positive definite (e.g. too few DOFs fixed), with `ShapeMismatch`
/// on wrong lengths.
pub fn solve_linear_static(
    model: &Model,
    x0: &[f64],
    fixed: &[bool],
    f: &[f64],
) -> Result<Vec<f64>> {
    let n = model.ndof();
    model.check_coordinates("x0", x0)?;
    if fixed.len() != n || f.len() != n {
        return Err(DsmError::shape(format!(
            "fixed has {} and f has {} entries, expected ndof = {n}",
            fixed.len(),
            f.len()
        )));
    }
    check_finite("f", f)?;
    let mut k = SparseHessian::new(model.sparse_pattern());
    model.hessian_sparse(x0, &mut k)?;
    let mut map = vec![usize::MAX; n];
    let mut free = Vec::new();
    for dof in 0..n {
        if !fixed[dof] {
            map[dof] = free.len();
            free.push(dof);
        }
    }
    let m = free.len();
    if m == 0 {
        return Ok(vec![0.0; n]);
    }
    let (cp, ri, vals) = (k.pattern().col_ptr(), k.pattern().row_idx(), k.values());
    let mut trip = Vec::new();
    for (jc, &c) in free.iter().enumerate() {
        for p in cp[c]..cp[c + 1] {
            let r = map[ri[p]];
            if r != usize::MAX && r >= jc {
                trip.push(Triplet::new(r, jc, vals[p]));
            }
        }
    }
    let kr = SparseColMat::<usize, f64>::try_new_from_triplets(m, m, &trip).map_err(|e| {
        DsmError::new(
            Status::Internal,
            format!("sparse matrix creation failed: {e:?}"),
        )
    })?;
    let llt = kr.sp_cholesky(Side::Lower).map_err(|e| {
        DsmError::new(
            Status::NumericalFailure,
            format!("stiffness on the free DOFs is not positive definite ({e:?}): fix more DOFs"),
        )
    })?;
    let mut rhs = Mat::<f64>::from_fn(m, 1, |i, _| f[free[i]]);
    llt.solve_in_place(&mut rhs);
    let mut u = vec![0.0; n];
    for (i, &dof) in free.iter().enumerate() {
        u[dof] = rhs[(i, 0)];
    }
    check_finite("displacement", &u)?;
    Ok(u)
}

//! Small-deflection (linear) statics of a scene: one Newton step from its
//! reference state, `K u = −∇E(x_ref)` on the free degrees of freedom, with
//! the exact sparse Hessian `K` at the reference.
//!
//! At a stress-free rest state the gradient is the scene's external load
//! (point and line forces of [`Problem`], prescribed displacements through
//! their coupling), so this is the `K u = f` that small-deflection benchmarks
//! need (thesis Figs. 2.8/2.9); the full nonlinear Newton solver lives in
//! `crate::solve`. `K` is factorised by sparse Cholesky ([`crate::cholesky`]).

use crate::cholesky;
use crate::error::{check_finite, DsmError, Result, Status};
use crate::problem::Problem;
use crate::solve::Objective;

/// Displacement `u = x − x_ref` (length `ndof`) of the linear solve on the
/// problem's free DOFs (see the module docs). Fixed DOFs keep their
/// prescribed values (`u = 0` on DOFs fixed at the reference). Fails with
/// `NumericalFailure` when the reduced `K` is not positive definite (e.g. too
/// few DOFs fixed to stop the rigid motions).
pub fn solve_linear_static(problem: &Problem) -> Result<Vec<f64>> {
    let y0 = problem.reference_free();
    let x_ref = problem.reference();
    if y0.is_empty() {
        let x = problem.expand(&y0)?;
        return Ok(x.iter().zip(x_ref).map(|(a, b)| a - b).collect());
    }
    let mut g = vec![0.0; y0.len()];
    problem.value_gradient(&y0, &mut g)?;
    let k = problem.hessian(&y0)?;
    let factor = cholesky::factor(&k, 0.0, None).ok_or_else(|| {
        DsmError::new(
            Status::NumericalFailure,
            "stiffness on the free DOFs is not positive definite: fix more DOFs",
        )
    })?;
    let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
    let du = cholesky::solve(&factor, &rhs)
        .ok_or_else(|| DsmError::non_finite("the linear displacement is not finite"))?;
    let y: Vec<f64> = y0.iter().zip(&du).map(|(a, b)| a + b).collect();
    let x = problem.expand(&y)?;
    let u: Vec<f64> = x.iter().zip(x_ref).map(|(a, b)| a - b).collect();
    check_finite("displacement", &u)?;
    Ok(u)
}

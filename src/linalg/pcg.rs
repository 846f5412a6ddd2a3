//! Preconditioned conjugate gradients for `A x = b` with a symmetric `A` given
//! as a product (e.g. exact Hessian-vector products) and a symmetric positive
//! definite preconditioner `P⁻¹` (Saad, *Iterative Methods for Sparse Linear
//! Systems*, Algorithm 9.1), from `x₀ = 0`.
//!
//! Convergence is measured in the preconditioned norm, `‖r‖_{P⁻¹} =
//! √(rᵀP⁻¹r) <= rel_tol ‖b‖_{P⁻¹}` (the norm CG itself works in; it weighs
//! stiff and soft components by the preconditioner, not by their units).
//! **Negative curvature**: when a search direction `d` has `dᵀAd <= 0`, `A`
//! is not positive definite and the iteration stops; the iterate so far (the
//! minimiser of `½xᵀAx − bᵀx` on the Krylov space built before, on which `A`
//! is positive definite) is returned with [`PcgEnd::NegativeCurvature`]. For
//! `x₀ = 0` every iterate `x_j`, `j >= 1`, then has `bᵀx_j > 0`: for
//! `b = −g` it is a descent direction.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::error::{DsmError, Result, Status};
use crate::solve::dot;

/// Options of [`pcg`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PcgOptions {
    /// Stop when `‖r‖_{P⁻¹} <= rel_tol ‖b‖_{P⁻¹}` (default 1e-2).
    pub rel_tol: f64,
    /// Iteration limit (default 500).
    pub max_iterations: usize,
}

impl Default for PcgOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-2,
            max_iterations: 500,
        }
    }
}

/// Why [`pcg`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PcgEnd {
    /// The residual met the tolerance.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// A direction of non-positive curvature was met (see the module docs).
    NegativeCurvature,
}

/// The result of [`pcg`].
#[derive(Clone, Debug, PartialEq)]
pub struct PcgResult {
    /// The last iterate.
    pub x: Vec<f64>,
    /// Products with `A` used.
    pub iterations: usize,
    /// `‖r‖_{P⁻¹} / ‖b‖_{P⁻¹}` at `x`.
    pub rel_residual: f64,
    /// Why it stopped.
    pub end: PcgEnd,
}

/// Solves `A x = b` by PCG from `x = 0`: `apply(v, out)` writes `A v`,
/// `precondition(r, out)` writes `P⁻¹ r` (see the module docs).
pub fn pcg(
    b: &[f64],
    mut apply: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
    mut precondition: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
    opt: &PcgOptions,
) -> Result<PcgResult> {
    if !(opt.rel_tol > 0.0) || opt.max_iterations == 0 {
        return Err(DsmError::invalid(format!(
            "PCG needs rel_tol > 0 and max_iterations >= 1 (got {opt:?})"
        )));
    }
    let n = b.len();
    let mut x = vec![0.0; n];
    let mut r = b.to_vec();
    let mut z = vec![0.0; n];
    precondition(&r, &mut z)?;
    let mut rz = dot(&r, &z);
    if !(rz >= 0.0) {
        return Err(DsmError::new(
            Status::NumericalFailure,
            format!("PCG: the preconditioner is not positive definite (rᵀP⁻¹r = {rz:e})"),
        ));
    }
    let b_norm = rz.sqrt();
    if b_norm == 0.0 {
        return Ok(PcgResult {
            x,
            iterations: 0,
            rel_residual: 0.0,
            end: PcgEnd::Converged,
        });
    }
    let mut d = z.clone();
    let mut ad = vec![0.0; n];
    let mut iterations = 0;
    loop {
        let rel = rz.sqrt() / b_norm;
        if rel <= opt.rel_tol {
            return Ok(PcgResult {
                x,
                iterations,
                rel_residual: rel,
                end: PcgEnd::Converged,
            });
        }
        if iterations >= opt.max_iterations {
            return Ok(PcgResult {
                x,
                iterations,
                rel_residual: rel,
                end: PcgEnd::MaxIterations,
            });
        }
        apply(&d, &mut ad)?;
        iterations += 1;
        let dad = dot(&d, &ad);
        if !(dad > 0.0) {
            return Ok(PcgResult {
                x,
                iterations,
                rel_residual: rel,
                end: PcgEnd::NegativeCurvature,
            });
        }
        let alpha = rz / dad;
        x.iter_mut().zip(&d).for_each(|(xi, di)| *xi += alpha * di);
        r.iter_mut().zip(&ad).for_each(|(ri, ai)| *ri -= alpha * ai);
        precondition(&r, &mut z)?;
        let rz_new = dot(&r, &z);
        if !(rz_new >= 0.0) {
            return Err(DsmError::new(
                Status::NumericalFailure,
                format!("PCG: the preconditioner is not positive definite (rᵀP⁻¹r = {rz_new:e})"),
            ));
        }
        let beta = rz_new / rz;
        rz = rz_new;
        d.iter_mut()
            .zip(&z)
            .for_each(|(di, zi)| *di = zi + beta * *di);
    }
}

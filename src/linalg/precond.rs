//! Preconditioners for the eigen-solvers and tangent-space minimisations of
//! stiff problems (shells, where the Hessian's condition number is 10⁴ and
//! more and an unpreconditioned Krylov method needs about `√κ` products per
//! low mode): [`Preconditioner`] and [`ShiftedCholesky`], the sparse
//! Cholesky factor of `H(x₀) + σI` at one point, reused at nearby points.

use crate::cholesky::{self, Factor, Shifts};
use crate::error::{DsmError, Result, Status};
use crate::solve::Objective;

/// A symmetric positive definite approximation `M⁻¹` of an operator's
/// inverse (shifted to be definite).
pub trait Preconditioner: Sync {
    /// `out = M⁻¹ r` (both of the operator's length).
    fn apply(&self, r: &[f64], out: &mut [f64]) -> Result<()>;
    /// A scale of the operator's norm, for relative tolerances (e.g. its
    /// largest diagonal entry).
    fn scale(&self) -> f64;
}

/// `(H(x₀) + σI)⁻¹` by a sparse Cholesky factorisation, with σ the first of
/// `0, 10⁻⁶, 10⁻⁵, …, 10¹²` times `max|H_ii|` for which `H + σI` is positive
/// definite (so σ exceeds `−λ_min` by at most a factor of about 10: the
/// lowest modes are amplified most, as in shift-invert).
pub struct ShiftedCholesky {
    factor: Factor,
    sigma: f64,
    scale: f64,
}

impl ShiftedCholesky {
    /// Factors the Hessian of `obj` at `x`.
    pub fn new(obj: &dyn Objective, x: &[f64]) -> Result<Self> {
        crate::solve::check_start(obj, x)?;
        let h = obj.hessian(x)?;
        let shifts = Shifts {
            zero_first: true,
            first: 1e-6,
            last: 1e12,
        };
        let (factor, sigma) = cholesky::factor_shifted(&h, &shifts, None, "the Hessian")?;
        Ok(Self {
            factor,
            sigma,
            scale: cholesky::max_diag(&h),
        })
    }

    /// The shift σ used.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
}

impl Preconditioner for ShiftedCholesky {
    fn apply(&self, r: &[f64], out: &mut [f64]) -> Result<()> {
        let y = cholesky::solve(&self.factor, r).ok_or_else(|| {
            DsmError::new(
                Status::NumericalFailure,
                "preconditioner solve gave a non-finite value",
            )
        })?;
        out.copy_from_slice(&y);
        Ok(())
    }
    fn scale(&self) -> f64 {
        self.scale
    }
}

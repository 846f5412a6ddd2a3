//! Linear algebra shared by the path and landscape code: a matrix-free
//! Lanczos eigen-solver for the lowest eigenpairs of a symmetric operator
//! given only by its products ([`lanczos`]), e.g. Hessian-vector products;
//! its preconditioned counterpart for stiff problems ([`lobpcg`]) and the
//! preconditioners ([`precond`]); for Newton–Krylov relaxations,
//! preconditioned conjugate gradients ([`pcg`]) and the lowest pairs of a
//! pencil `H x = θ P x` by Lanczos without reorthogonalisation ([`pencil`],
//! a fixed handful of vectors for a million DOFs); sparse LU of indefinite
//! Hessians (`lu`, crate-internal) and the shift-invert Lanczos of the
//! saddle checks (`shift_invert`, crate-internal).
//!
//! The sparse Cholesky helper ([`crate::cholesky`]) stays a module of its
//! own below [`crate::solve`]: Newton's method uses it, and this module sits
//! above `solve` (it uses its `Objective`).

pub mod lanczos;
pub mod lobpcg;
pub(crate) mod lu;
pub mod pcg;
pub mod pencil;
pub mod precond;
pub(crate) mod shift_invert;

/// The leading `m × m` part of the symmetric tridiagonal matrix with
/// diagonal `alpha` and off-diagonal `beta` (the Lanczos recurrence's `T`).
pub(crate) fn tridiagonal(alpha: &[f64], beta: &[f64], m: usize) -> faer::Mat<f64> {
    faer::Mat::<f64>::from_fn(m, m, |i, j| {
        if i == j {
            alpha[i]
        } else if i == j + 1 || j == i + 1 {
            beta[i.min(j)]
        } else {
            0.0
        }
    })
}

//! Linear algebra shared by the path and landscape code: a matrix-free
//! Lanczos eigen-solver for the lowest eigenpairs of a symmetric operator
//! given only by its products ([`lanczos`]), e.g. Hessian-vector products;
//! its preconditioned counterpart for stiff problems ([`lobpcg`]) and the
//! preconditioners ([`precond`]).

pub mod lanczos;
pub mod lobpcg;
pub mod precond;

//! Linear algebra shared by the path and landscape code: a matrix-free
//! Lanczos eigen-solver for the lowest eigenpairs of a symmetric operator
//! given only by its products ([`lanczos`]), e.g. Hessian-vector products;
//! its preconditioned counterpart for stiff problems ([`lobpcg`]) and the
//! preconditioners ([`precond`]); for Newton–Krylov relaxations,
//! preconditioned conjugate gradients ([`pcg`]) and the lowest pairs of a
//! pencil `H x = θ P x` by Lanczos without reorthogonalisation ([`pencil`],
//! a fixed handful of vectors for a million DOFs).

pub mod lanczos;
pub mod lobpcg;
pub mod pcg;
pub mod pencil;
pub mod precond;

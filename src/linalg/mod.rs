//! Linear algebra shared by the path and landscape code: a matrix-free
//! Lanczos eigen-solver for the lowest eigenpairs of a symmetric operator
//! given only by its products ([`lanczos`]), e.g. Hessian-vector products.

pub mod lanczos;

//! Element kernels: one file per energy term.
//!
//! A kernel maps the coordinates of its few nodes to an energy, and on request
//! a gradient and an exact Hessian. Local degree-of-freedom order is always
//! node-major: `[x1, y1, z1, x2, y2, z2, ...]` in the node order the element
//! lists. Hessians are `nalgebra` fixed-size matrices (symmetric, so storage
//! order does not matter).
//!
//! Each kernel also exposes its energy as a function generic over
//! [`num_dual::DualNum`], so the same formula yields exact derivatives by
//! hyper-dual arithmetic; closed forms are checked against it in tests.

pub mod bond;
pub mod bond_element;
pub mod bond_fast;
pub mod dihedral;
pub mod dihedral_element;
pub mod dihedral_fast;
pub mod dihedral_hessian;

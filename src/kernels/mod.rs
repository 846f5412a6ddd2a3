//! Element kernels of the legacy network: one file per energy, one per
//! faster path of it, and one per element family.
//!
//! A kernel maps the coordinates of its few nodes to an energy, and on request
//! a gradient and an exact Hessian. Local degree-of-freedom order is always
//! node-major: `[x1, y1, z1, x2, y2, z2, ...]` in the node order the element
//! lists. Hessians are `nalgebra` fixed-size matrices (symmetric, so storage
//! order does not matter) or column-major slices (the `_into` forms).
//!
//! Each kernel also exposes its energy as a function generic over
//! [`num_dual::DualNum`], so the same formula yields exact derivatives by
//! hyper-dual arithmetic; closed forms are checked against it in tests.
//!
//! - [`bond`], [`bond_fast`]: the edge spring and its closed-form Hessian on plain arrays;
//! - [`dihedral`], [`dihedral_fast`], [`dihedral_hessian`]: the hinge kernel,
//!   its vectorised energy/gradient loop and its closed-form Hessian;
//! - [`bond_element`], [`dihedral_element`]: the element families
//!   ([`crate::element::Element`]) built on them; the dihedral family is both
//!   the network's dihedral and the shell's hinge.
//!
//! The shell's own element energies (membrane, averaged and quadratic-fit
//! bending, substrate) live in [`crate::shell`].

pub mod bond;
pub mod bond_element;
pub mod bond_fast;
pub mod dihedral;
pub mod dihedral_element;
pub mod dihedral_fast;
pub mod dihedral_hessian;

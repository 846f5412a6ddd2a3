//! Element kernels: one file per element energy, of the legacy network and of
//! the Koiter shell models alike, below the models that assemble them.
//!
//! A kernel maps the coordinates of its few nodes to an energy, a gradient and
//! an exact Hessian. The energy is written once, generic over
//! [`num_dual::DualNum`], so hyper-dual numbers give the reference
//! derivatives; closed forms and vectorised loops are faster paths checked
//! against it in tests. Each element family implements
//! [`crate::element::Element`] and becomes a [`crate::Term`] through the one
//! adapter [`crate::element::ElementTerm`]. The material
//! ([`crate::material::Koiter`]) sits below the kernels; meshes, topology and
//! model builders sit above them.
//!
//! Local degree-of-freedom order is node-major, `[x1, y1, z1, x2, ...]`, in
//! the node order the element lists; local Hessians are column-major.
//!
//! By element:
//! - edge spring: [`bond`] (the kernel on plain arrays), [`bond_fast`] (its
//!   closed-form Hessian), [`bond_element`] (the element family);
//! - dihedral, shared by the network's dihedral and the shell's hinge
//!   ([`crate::shell::hinge`] computes the hinge's constants): [`dihedral`],
//!   [`dihedral_fast`] (the vectorised energy/gradient loop),
//!   [`dihedral_hessian`] (closed-form Hessian), [`dihedral_element`];
//! - [`membrane`]: the Koiter constant-strain triangle;
//! - [`averaged`], [`quadfit`]: triangle-averaged and quadratic-fit bending
//!   on the 6-node stencils of [`stencil`];
//! - [`substrate`]: the liquid substrate (lumped or consistent area weight);
//! - [`geom`]: vector helpers generic over dual numbers, and the rest-area check.
//!
//! The shell files are also reachable as `dsm::shell::membrane` and so on,
//! where the shell models are described ([`crate::shell`]).

pub mod averaged;
pub mod bond;
pub mod bond_element;
pub mod bond_fast;
pub mod dihedral;
pub mod dihedral_element;
pub mod dihedral_fast;
pub mod dihedral_hessian;
pub mod geom;
pub mod membrane;
pub mod quadfit;
pub mod stencil;
pub mod substrate;

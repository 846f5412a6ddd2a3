//! # dsm — discrete thin-shell mechanics
//!
//! A drop-in replacement for the Fortran module `dsm` of Chen's thesis
//! (Appendix B): edge springs plus dihedral bending on a triangle mesh, with
//! energy, gradient and **exact** Hessians (closed form or hyper-dual numbers),
//! dense or sparse.
//!
//! Layers, data flowing one way (each module's own docs say more):
//! - [`mesh`] and [`topology`]: triangle meshes, edges and hinges; [`io`]:
//!   ABAQUS in, legacy text, LAMMPS data and VTK out;
//! - [`material`]: the thin-shell material behind every model;
//! - [`term`], [`element`]: families of elements and the one adapter from an
//!   element energy to a term;
//! - [`kernels`]: the element energies, one file each (the legacy network's
//!   springs and dihedrals, shared with the shell's hinge; Koiter membrane,
//!   averaged and quadratic-fit bending, the liquid substrate);
//! - [`network`] and [`shell`]: the legacy spring network and the Koiter
//!   shell models built from those kernels;
//! - [`model`], [`sparse`], [`hessian_sink`]: assembly of energy, gradient
//!   and Hessians, the sparse pattern, and where terms add their Hessians;
//!   [`problem`]: fixed DOFs, loads and indenters on a model;
//! - [`cholesky`], [`linalg`]: sparse factorisations with dsm's own thread
//!   count, Lanczos / LOBPCG / PCG and preconditioners;
//! - [`solve`]: minimizers (L-BFGS, CG, FIRE, Newton); [`path`]: NEB, string,
//!   DNEB, saddle refinement and searches;
//! - [`landscape`]: the database of minima and transition states, the
//!   connection engine, lowest-route barriers, disconnectivity graphs;
//! - [`scenes`]: the thesis's studies as library code (cap, cylinder, Lamé,
//!   Chapter 2 benchmarks);
//! - [`error`], [`limits`], [`progress`], [`fd`]: errors with C status codes,
//!   size and memory checks, progress sinks, finite differences for tests.
//!
//! The C ABI under `include/dsm.h` (on which `fortran/dsm.f90` sits) is the
//! workspace's second crate, `dsm-capi` (`capi/`): this one has no `unsafe`.
//!
//! Conventions: node ids are 0-based in the Rust API and 1-based in the legacy
//! (C/Fortran) API; coordinates are node-major `x[3 i + d]`; dense matrices are
//! column-major; angles are radians.

#![forbid(unsafe_code)]

pub mod cholesky;
pub mod element;
pub mod error;
pub mod fd;
pub mod hessian_sink;
pub mod io;
pub mod kernels;
pub mod landscape;
pub mod limits;
pub mod linalg;
pub mod material;
pub mod mesh;
pub mod model;
pub mod network;
pub mod path;
pub mod problem;
pub mod progress;
pub mod scenes;
pub mod shell;
pub mod solve;
pub mod sparse;
pub mod term;
pub mod topology;

pub use error::{DsmError, Result, Status};
pub use model::Model;
pub use term::{HessianMethod, Term};

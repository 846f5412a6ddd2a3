//! The thesis's Koiter-based discrete shell models (Chapter 2): a membrane
//! energy and three bending energies, and the builders that assemble a
//! [`crate::Model`] from a mesh and a material.
//!
//! The element formulas live in [`crate::kernels`], one file each, and are
//! re-exported here under their model names so that `dsm::shell::membrane`
//! and the like keep their paths; the material is [`crate::material`]. What
//! this module adds is the model level: which terms a shell gets
//! ([`Bending`], [`shell_model`], [`add_bending`]), the hinge's constants from
//! the mesh, single elements for distributed engines, linear statics,
//! continuum references and model advice.
//!
//! - [`membrane`]: constant-strain triangle, exact Koiter energy for homogeneous strain;
//! - [`hinge`]: hinge bending `k [1 - cos(theta - theta_rest)]` on the shared dihedral kernel;
//! - [`averaged`]: triangle-averaged bending;
//! - [`quadfit`]: quadratic-fit bending;
//! - [`substrate`]: liquid substrate `½ K ∫ζ² dA` (lumped or consistent area weight);
//! - [`stencil`]: triangle neighbours and the boundary rule of the 6-node models;
//! - [`element`]: one element of any model from its own nodes (the LAMMPS plugin's kernels);
//! - [`linear`]: small-deflection statics `K u = f` by sparse Cholesky;
//! - [`continuum`]: Koiter reference energies of smooth graphs (quadrature);
//! - [`recommend`]: "model no more than a scene needs".

pub mod continuum;
pub mod element;
pub mod hinge;
pub mod linear;
pub mod recommend;

pub use crate::kernels::{averaged, geom, membrane, quadfit, stencil, substrate};

/// The material lives below the models that use it ([`crate::material`]);
/// re-exported here, where the shell models are.
pub use crate::material::{self, Koiter};

use crate::error::Result;
use crate::mesh::TriMesh;
use crate::model::Model;

/// The discrete bending model of a shell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Bending {
    /// No bending energy (membrane only).
    None,
    /// Hinge model (§2.3.2.1).
    Hinge,
    /// Triangle-averaged model (§2.3.2.2).
    Averaged,
    /// Quadratic-fit model (§2.3.2.3).
    QuadFit,
}

impl Bending {
    /// The three bending models, cheapest first.
    pub const ALL: [Bending; 3] = [Bending::Hinge, Bending::Averaged, Bending::QuadFit];
    /// Short name (`"hinge"`, `"averaged"`, `"quadfit"`, `"none"`).
    pub fn name(self) -> &'static str {
        match self {
            Bending::None => "none",
            Bending::Hinge => "hinge",
            Bending::Averaged => "averaged",
            Bending::QuadFit => "quadfit",
        }
    }
}

impl std::str::FromStr for Bending {
    type Err = crate::error::DsmError;
    /// Parses [`Bending::name`]'s names: `hinge`, `averaged`, `quadfit`, `none`.
    fn from_str(s: &str) -> Result<Self> {
        let all = [
            Bending::Hinge,
            Bending::Averaged,
            Bending::QuadFit,
            Bending::None,
        ];
        crate::error::parse_name(&all, Bending::name, "bending model", s)
    }
}

/// Adds the bending term of `bending` for a mesh at rest in `mesh.points`.
pub fn add_bending(
    model: &mut Model,
    mesh: &TriMesh,
    material: Koiter,
    bending: Bending,
) -> Result<()> {
    let rest = mesh.coordinates();
    match bending {
        Bending::None => Ok(()),
        Bending::Hinge => model.add_term(Box::new(hinge::HingeTerm::new(
            &rest,
            &mesh.triangles,
            material,
        )?)),
        Bending::Averaged => model.add_term(Box::new(averaged::AveragedTerm::new(
            &rest,
            &mesh.triangles,
            material,
        )?)),
        Bending::QuadFit => model.add_term(Box::new(quadfit::QuadFitTerm::new(
            &rest,
            &mesh.triangles,
            material,
        )?)),
    }
}

/// A Koiter shell whose rest (zero-energy) shape is `mesh`: membrane plus `bending`.
pub fn shell_model(mesh: &TriMesh, material: Koiter, bending: Bending) -> Result<Model> {
    let mut model = Model::new(mesh.nnode());
    model.add_term(Box::new(membrane::MembraneTerm::new(
        &mesh.coordinates(),
        &mesh.triangles,
        material,
    )?))?;
    add_bending(&mut model, mesh, material, bending)?;
    Ok(model)
}

/// A model with only the bending term of `bending` (no membrane), rest shape `mesh`.
pub fn bending_model(mesh: &TriMesh, material: Koiter, bending: Bending) -> Result<Model> {
    let mut model = Model::new(mesh.nnode());
    add_bending(&mut model, mesh, material, bending)?;
    Ok(model)
}

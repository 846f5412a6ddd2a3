//! Single-element kernels of the Koiter shell models, from the rest and the
//! current coordinates of the element's own nodes: what a distributed engine
//! (the LAMMPS plugin in `plugins/lammps/`, through the C ABI's
//! `dsm_element_*`) evaluates per element, with each rank holding only its
//! atoms.
//!
//! Each function builds the model's term for that one element (the same
//! constructor and the same energy/gradient code as [`super::shell_model`]),
//! so there is one implementation of the physics. Coordinates are node-major
//! (`[x0, y0, z0, x1, …]`), in the node order of the term:
//! - membrane: the triangle `[n0, n1, n2]` (any order: the energy is symmetric);
//! - hinge: `[wing1, i, j, wing2]` as [`crate::topology::Topology::hinges`]
//!   (triangles `(wing1, i, j)` and `(wing2, j, i)`);
//! - triangle-averaged and quadratic-fit: the stencil `[c0, c1, c2, o0, o1, o2]`
//!   of [`crate::kernels::stencil`] with its area `weight` (own plus borrowed rest area,
//!   the boundary rule there).
//!
//! Each returns the energy and its gradient (energy/length) with respect to
//! the current coordinates; the force is minus the gradient. Non-finite input
//! or output is `DsmError` (`NonFinite`), a degenerate rest element (a
//! zero-area rest triangle; for the 6-node kinds also a zero-area neighbour
//! triangle `(c_{i+1}, c_{i+2}, o_i)`, [`crate::kernels::stencil::check_nodes`]) is
//! `InvalidArgument`.

use super::hinge::HingeTerm;
use crate::error::{check_finite, DsmError, Result};
use crate::kernels::averaged::AveragedTerm;
use crate::kernels::geom::rest_area;
use crate::kernels::membrane::MembraneTerm;
use crate::kernels::quadfit::QuadFitTerm;
use crate::kernels::stencil::Stencil;
use crate::material::Koiter;
use crate::term::{node, Term};

/// The four element kinds of the Koiter shell models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ElementKind {
    /// Koiter membrane of one triangle (3 nodes).
    Membrane,
    /// Hinge bending of one interior edge (4 nodes).
    Hinge,
    /// Triangle-averaged bending of one stencil (6 nodes).
    Averaged,
    /// Quadratic-fit bending of one stencil (6 nodes).
    QuadFit,
}

impl ElementKind {
    /// Number of nodes of the element (3, 4, 6, 6).
    pub fn nodes(self) -> usize {
        match self {
            ElementKind::Membrane => 3,
            ElementKind::Hinge => 4,
            ElementKind::Averaged | ElementKind::QuadFit => 6,
        }
    }
    /// Short name (`"membrane"`, `"hinge"`, `"averaged"`, `"quadfit"`).
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Membrane => "membrane",
            ElementKind::Hinge => "hinge",
            ElementKind::Averaged => "averaged",
            ElementKind::QuadFit => "quadfit",
        }
    }
}

/// Energy and gradient of one element of `kind`: `rest` and `x` are the rest
/// and current coordinates of its `kind.nodes()` nodes (node-major, `3 n`
/// values each), `weight` the stencil's area weight (used by the 6-node
/// kinds only, ignored otherwise). `gradient` (`3 n` values) is written
/// only on success.
pub fn energy_gradient(
    kind: ElementKind,
    rest: &[f64],
    x: &[f64],
    material: Koiter,
    weight: f64,
    gradient: &mut [f64],
) -> Result<f64> {
    let ndof = 3 * kind.nodes();
    for (name, len) in [
        ("rest", rest.len()),
        ("x", x.len()),
        ("gradient", gradient.len()),
    ] {
        if len != ndof {
            return Err(DsmError::shape(format!(
                "{name}: a {} element needs {ndof} coordinates, got {len}",
                kind.name()
            )));
        }
    }
    check_finite("rest", rest)?;
    check_finite("x", x)?;
    let mut g = [0.0; 18];
    let g = &mut g[..ndof];
    let energy = match kind {
        ElementKind::Membrane => {
            MembraneTerm::new(rest, &[[0, 1, 2]], material)?.energy_gradient(0, x, g)
        }
        ElementKind::Hinge => {
            HingeTerm::from_hinges(rest, vec![[0, 1, 2, 3]], material)?.energy_gradient(0, x, g)
        }
        ElementKind::Averaged => {
            AveragedTerm::from_stencils(rest, vec![stencil(rest, weight)?], material)?
                .energy_gradient(0, x, g)
        }
        ElementKind::QuadFit => {
            QuadFitTerm::from_stencils(rest, vec![stencil(rest, weight)?], material)?
                .energy_gradient(0, x, g)
        }
    };
    if !energy.is_finite() {
        return Err(DsmError::non_finite(format!(
            "{} element energy is {energy}",
            kind.name()
        )));
    }
    check_finite("gradient", g)?;
    gradient.copy_from_slice(g);
    Ok(energy)
}

/// The stencil `[0, 1, 2, 3, 4, 5]` of a 6-node element with area weight `weight`.
fn stencil(rest: &[f64], weight: f64) -> Result<Stencil> {
    let area = rest_area(0, &node(rest, 0), &node(rest, 1), &node(rest, 2))?;
    if !(weight.is_finite() && weight > 0.0) {
        return Err(DsmError::invalid(format!(
            "weight = {weight} must be positive and finite (the stencil's rest area, own plus borrowed)"
        )));
    }
    Ok(Stencil {
        nodes: [0, 1, 2, 3, 4, 5],
        triangle: 0,
        area,
        weight,
    })
}

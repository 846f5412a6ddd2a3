//! Liquid substrate (Winkler foundation): hydrostatic pressure `p = −K ζ` on a
//! floating sheet, `K = ρ g`, with `ζ = z − level` the out-of-plane deflection
//! from the undisturbed liquid surface (thesis §4.2, eq. 4.17):
//!
//! $$U_{subst} = \frac{K}{2}\int \zeta^2\,dA .$$
//!
//! The area element is the **rest** (reference) area of the flat sheet, so the
//! energy is exactly quadratic in the `z` coordinates and independent of the
//! in-plane ones. The liquid's energy is really an integral over the current,
//! horizontally projected area; the two differ by the in-plane area strain,
//! `O(γ/Y)` (≈ 3e-3 in the thesis's Lamé cases), which is neglected here as in
//! the thesis's ABAQUS model (pressure per element proportional to deflection).
//!
//! Two area weights ([`AreaWeight`]):
//! - **lumped** (the default): one element per node, `E_i = ½ K w_i ζ_i²` with
//!   `w_i` one third of the rest area of the triangles around node `i`;
//!   Hessian `K w_i` on the node's `z` DOF. It is the vertex (trapezoid) rule,
//!   exact for `∫ζ²` of a piecewise-constant field and, on a uniform grid, for
//!   `cos²(kx)` sampled at the nodes; cheapest (a diagonal Hessian).
//! - **consistent**: one element per triangle, `E = ½ K ζᵀ M ζ` with the
//!   linear-triangle mass matrix `M = (A/12)[[2,1,1],[1,2,1],[1,1,2]]`, the
//!   exact `∫ζ²` of the piecewise-linear interpolant; a 9 × 9 element Hessian
//!   with nonzeros only in the `z` rows and columns.
//!
//! Each weight is an element family ([`Substrates`], one node or one
//! triangle) behind the one adapter ([`crate::element::ElementTerm`]). Both
//! Hessians are closed forms (the energy is quadratic), checked against
//! hyper-dual numbers and finite differences in `tests/lame.rs` and
//! `tests/element_adapter.rs`.
//! Local DOF order: `[x, y, z]` of the node (lumped), or
//! `[x0, y0, z0, x1, y1, z1, x2, y2, z2]` of the triangle (consistent).

use std::ops::Range;

use num_dual::DualNum;

use super::geom::rest_area;
use crate::element::{Element, ElementTerm};
use crate::error::{check_finite, DsmError, Result};
use crate::hessian_sink::HessianSink;
use crate::term::{node, HessianMethod, Term};

/// How the substrate energy weights the nodes (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AreaWeight {
    /// Vertex rule: `½ K Σ w_i ζ_i²`, `w_i` = a third of the adjacent rest areas.
    #[default]
    Lumped,
    /// Exact `½ K ∫ζ²` of the linear interpolant (consistent mass matrix).
    Consistent,
}

/// The substrate element family of `N` nodes: one node each (`N = 1`,
/// lumped weight) or one triangle each (`N = 3`, consistent weight).
#[derive(Clone, Debug)]
pub struct Substrates<const N: usize> {
    stiffness: f64,
    level: f64,
    /// Lumped: `[i]` per node; consistent: the triangles.
    elements: Vec<[usize; N]>,
    /// Lumped: `w_i` per node; consistent: rest area per triangle.
    areas: Vec<f64>,
}

impl<const N: usize> Substrates<N> {
    /// `K A_e` of element `e`.
    fn weight(&self, e: usize) -> f64 {
        self.stiffness * self.areas[e]
    }
    /// Deflections `ζ = z − level` of the element's nodes from its local coordinates.
    fn zeta(&self, x: &[f64]) -> [f64; N] {
        std::array::from_fn(|a| x[3 * a + 2] - self.level)
    }
}

impl Element<1, 3> for Substrates<1> {
    fn name(&self) -> &'static str {
        "substrate"
    }
    fn len(&self) -> usize {
        self.elements.len()
    }
    fn nodes(&self, e: usize) -> &[usize; 1] {
        &self.elements[e]
    }
    fn energy_dual<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 3]) -> T {
        let z = x[2].clone() - self.level;
        z.clone() * z * (0.5 * self.weight(e))
    }
    fn energy(&self, e: usize, x: &[f64; 3]) -> f64 {
        let [z] = self.zeta(x);
        0.5 * self.weight(e) * z * z
    }
    fn energy_gradient(&self, e: usize, x: &[f64; 3], g: &mut [f64]) -> f64 {
        let k = self.weight(e);
        let [z] = self.zeta(x);
        g.iter_mut().for_each(|v| *v = 0.0);
        g[2] = k * z;
        0.5 * k * z * z
    }
    fn energy_gradient_hessian(&self, e: usize, x: &[f64; 3], g: &mut [f64], h: &mut [f64]) -> f64 {
        let en = self.energy_gradient(e, x, g);
        h.iter_mut().for_each(|v| *v = 0.0);
        h[2 + 2 * 3] = self.weight(e);
        en
    }
}

/// `M ζ` for the consistent mass matrix divided by `A/12`.
fn mass_times(z: &[f64; 3]) -> [f64; 3] {
    let s = z[0] + z[1] + z[2];
    [s + z[0], s + z[1], s + z[2]]
}

impl Element<3, 9> for Substrates<3> {
    fn name(&self) -> &'static str {
        "substrate"
    }
    fn len(&self) -> usize {
        self.elements.len()
    }
    fn nodes(&self, e: usize) -> &[usize; 3] {
        &self.elements[e]
    }
    fn energy_dual<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 9]) -> T {
        let z: [T; 3] = std::array::from_fn(|a| x[3 * a + 2].clone() - self.level);
        let s = z[0].clone() + z[1].clone() + z[2].clone();
        let q = s.clone() * s
            + z[0].clone() * z[0].clone()
            + z[1].clone() * z[1].clone()
            + z[2].clone() * z[2].clone();
        q * (0.5 * self.weight(e) / 12.0)
    }
    fn energy(&self, e: usize, x: &[f64; 9]) -> f64 {
        let z = self.zeta(x);
        let m = mass_times(&z);
        0.5 * self.weight(e) / 12.0 * (z[0] * m[0] + z[1] * m[1] + z[2] * m[2])
    }
    fn energy_gradient(&self, e: usize, x: &[f64; 9], g: &mut [f64]) -> f64 {
        let k = self.weight(e);
        let z = self.zeta(x);
        let m = mass_times(&z);
        g.iter_mut().for_each(|v| *v = 0.0);
        for a in 0..3 {
            g[3 * a + 2] = k / 12.0 * m[a];
        }
        0.5 * k / 12.0 * (z[0] * m[0] + z[1] * m[1] + z[2] * m[2])
    }
    fn energy_gradient_hessian(&self, e: usize, x: &[f64; 9], g: &mut [f64], h: &mut [f64]) -> f64 {
        let en = self.energy_gradient(e, x, g);
        let k = self.weight(e);
        h.iter_mut().for_each(|v| *v = 0.0);
        for a in 0..3 {
            for b in 0..3 {
                let m = if a == b { 2.0 } else { 1.0 };
                h[(3 * a + 2) + (3 * b + 2) * 9] = k / 12.0 * m;
            }
        }
        en
    }
}

/// The element family of each area weight, behind the adapter.
#[derive(Clone, Debug)]
enum Family {
    Lumped(ElementTerm<Substrates<1>, 1, 3>),
    Consistent(ElementTerm<Substrates<3>, 3, 9>),
}

/// Liquid-substrate energy `½ K ∫ (z − level)² dA` over a flat rest mesh.
#[derive(Clone, Debug)]
pub struct SubstrateTerm {
    family: Family,
}

/// Evaluates `$body` with `$t` bound to the adapter of either weight.
macro_rules! with_family {
    ($self:expr, $t:ident => $body:expr) => {
        match &$self.family {
            Family::Lumped($t) => $body,
            Family::Consistent($t) => $body,
        }
    };
}

impl SubstrateTerm {
    /// The substrate under a mesh with rest coordinates `rest` (node-major,
    /// length `3 nnode`) and 0-based `triangles`: stiffness `stiffness = ρ g`
    /// (force per length³, ≥ 0), liquid surface at `z = level`. Fails on a
    /// negative or non-finite stiffness, a node id out of range or a
    /// zero-area rest triangle (named 1-based).
    pub fn new(
        rest: &[f64],
        triangles: &[[usize; 3]],
        stiffness: f64,
        level: f64,
        weight: AreaWeight,
    ) -> Result<Self> {
        check_finite("substrate stiffness and level", &[stiffness, level])?;
        if stiffness < 0.0 {
            return Err(DsmError::invalid(format!(
                "substrate stiffness K = {stiffness} must be >= 0"
            )));
        }
        let nnode = rest.len() / 3;
        let mut tri_areas = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&n) = tri.iter().find(|&&n| n >= nnode) {
                return Err(DsmError::invalid(format!(
                    "substrate: triangle {} names node {n} (0-based) but there are {nnode} nodes",
                    t + 1
                )));
            }
            let [a, b, c] = tri.map(|n| node(rest, n));
            tri_areas.push(rest_area(t, &a, &b, &c)?);
        }
        let family = match weight {
            AreaWeight::Consistent => Family::Consistent(ElementTerm::from_kernel(Substrates {
                stiffness,
                level,
                elements: triangles.to_vec(),
                areas: tri_areas,
            })),
            AreaWeight::Lumped => {
                let mut w = vec![0.0; nnode];
                for (tri, a) in triangles.iter().zip(&tri_areas) {
                    for &n in tri {
                        w[n] += a / 3.0;
                    }
                }
                let used: Vec<usize> = (0..nnode).filter(|&i| w[i] > 0.0).collect();
                Family::Lumped(ElementTerm::from_kernel(Substrates {
                    stiffness,
                    level,
                    elements: used.iter().map(|&i| [i]).collect(),
                    areas: used.iter().map(|&i| w[i]).collect(),
                }))
            }
        };
        Ok(Self { family })
    }

    /// The area weight in use.
    pub fn weight(&self) -> AreaWeight {
        match self.family {
            Family::Lumped(_) => AreaWeight::Lumped,
            Family::Consistent(_) => AreaWeight::Consistent,
        }
    }

    /// Substrate stiffness `K = ρ g`.
    pub fn stiffness(&self) -> f64 {
        with_family!(self, t => t.kernel().stiffness)
    }

    /// Total rest area the substrate acts on.
    pub fn total_area(&self) -> f64 {
        with_family!(self, t => t.kernel().areas.iter().sum())
    }

    /// Energy of element `e` from its local coordinates `xl` (length `3k`,
    /// node-major), generic over dual numbers: the reference for the closed
    /// forms.
    pub fn energy_generic<T: DualNum<Primitive = f64>>(&self, e: usize, xl: &[T]) -> T {
        with_family!(self, t => t.kernel().energy_dual(e, &std::array::from_fn(|i| xl[i].clone())))
    }
}

impl Term for SubstrateTerm {
    fn name(&self) -> &'static str {
        "substrate"
    }
    fn len(&self) -> usize {
        with_family!(self, t => t.len())
    }
    fn nodes_per_element(&self) -> usize {
        with_family!(self, t => t.nodes_per_element())
    }
    fn nodes(&self, e: usize) -> &[usize] {
        with_family!(self, t => t.nodes(e))
    }
    fn energy(&self, e: usize, x: &[f64]) -> f64 {
        with_family!(self, t => t.energy(e, x))
    }
    fn energy_gradient(&self, e: usize, x: &[f64], g: &mut [f64]) -> f64 {
        with_family!(self, t => t.energy_gradient(e, x, g))
    }
    fn energy_gradient_hessian(
        &self,
        e: usize,
        x: &[f64],
        method: HessianMethod,
        g: &mut [f64],
        h: &mut [f64],
    ) -> f64 {
        with_family!(self, t => t.energy_gradient_hessian(e, x, method, g, h))
    }
    fn is_degenerate(&self, e: usize, x: &[f64]) -> bool {
        with_family!(self, t => t.is_degenerate(e, x))
    }
    fn sum_energy(&self, elements: Range<usize>, x: &[f64]) -> f64 {
        with_family!(self, t => t.sum_energy(elements, x))
    }
    fn add_energy_gradient(&self, elements: Range<usize>, x: &[f64], g: &mut [f64]) -> f64 {
        with_family!(self, t => t.add_energy_gradient(elements, x, g))
    }
    fn add_hessian(
        &self,
        elements: Range<usize>,
        x: &[f64],
        method: HessianMethod,
        sink: &mut HessianSink<'_>,
    ) {
        with_family!(self, t => t.add_hessian(elements, x, method, sink))
    }
}

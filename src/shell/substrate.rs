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
//! Both Hessians are closed forms (the energy is quadratic), checked against
//! `num-dual` and finite differences in `tests/shell_substrate.rs`.
//! Local DOF order: `[x, y, z]` of the node (lumped), or
//! `[x0, y0, z0, x1, y1, z1, x2, y2, z2]` of the triangle (consistent).

use num_dual::DualNum;

use super::geom::rest_area;
use crate::error::{check_finite, DsmError, Result};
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

/// Liquid-substrate energy `½ K ∫ (z − level)² dA` over a flat rest mesh.
#[derive(Clone, Debug)]
pub struct SubstrateTerm {
    weight: AreaWeight,
    stiffness: f64,
    level: f64,
    /// Lumped: `[i]` per node; consistent: the triangles.
    elements: Vec<[usize; 3]>,
    /// Lumped: `w_i` per node; consistent: rest area per triangle.
    areas: Vec<f64>,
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
        let (elements, areas) = match weight {
            AreaWeight::Consistent => (triangles.to_vec(), tri_areas),
            AreaWeight::Lumped => {
                let mut w = vec![0.0; nnode];
                for (tri, a) in triangles.iter().zip(&tri_areas) {
                    for &n in tri {
                        w[n] += a / 3.0;
                    }
                }
                let used: Vec<usize> = (0..nnode).filter(|&i| w[i] > 0.0).collect();
                (
                    used.iter().map(|&i| [i, i, i]).collect(),
                    used.iter().map(|&i| w[i]).collect(),
                )
            }
        };
        Ok(Self {
            weight,
            stiffness,
            level,
            elements,
            areas,
        })
    }

    /// The area weight in use.
    pub fn weight(&self) -> AreaWeight {
        self.weight
    }

    /// Substrate stiffness `K = ρ g`.
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// Total rest area the substrate acts on.
    pub fn total_area(&self) -> f64 {
        self.areas.iter().sum()
    }

    /// Energy of element `e` from its local coordinates `xl` (length `3k`,
    /// node-major), generic over dual numbers: the reference for the closed
    /// forms.
    pub fn energy_generic<T: DualNum<Primitive = f64>>(&self, e: usize, xl: &[T]) -> T {
        let k = self.stiffness * self.areas[e];
        let z: Vec<T> = (0..self.nodes_per_element())
            .map(|a| xl[3 * a + 2].clone() - self.level)
            .collect();
        match self.weight {
            AreaWeight::Lumped => z[0].clone() * z[0].clone() * (0.5 * k),
            AreaWeight::Consistent => {
                let s = z[0].clone() + z[1].clone() + z[2].clone();
                let q = s.clone() * s
                    + z[0].clone() * z[0].clone()
                    + z[1].clone() * z[1].clone()
                    + z[2].clone() * z[2].clone();
                q * (0.5 * k / 12.0)
            }
        }
    }

    fn zeta<const N: usize>(&self, e: usize, x: &[f64]) -> [f64; N] {
        std::array::from_fn(|a| x[3 * self.elements[e][a] + 2] - self.level)
    }
}

/// `M ζ` for the consistent mass matrix divided by `A/12`.
fn mass_times(z: &[f64; 3]) -> [f64; 3] {
    let s = z[0] + z[1] + z[2];
    [s + z[0], s + z[1], s + z[2]]
}

impl Term for SubstrateTerm {
    fn name(&self) -> &'static str {
        "substrate"
    }
    fn len(&self) -> usize {
        self.elements.len()
    }
    fn nodes_per_element(&self) -> usize {
        match self.weight {
            AreaWeight::Lumped => 1,
            AreaWeight::Consistent => 3,
        }
    }
    fn nodes(&self, e: usize) -> &[usize] {
        &self.elements[e][..self.nodes_per_element()]
    }
    fn energy(&self, e: usize, x: &[f64]) -> f64 {
        let k = self.stiffness * self.areas[e];
        match self.weight {
            AreaWeight::Lumped => {
                let [z] = self.zeta::<1>(e, x);
                0.5 * k * z * z
            }
            AreaWeight::Consistent => {
                let z = self.zeta::<3>(e, x);
                let m = mass_times(&z);
                0.5 * k / 12.0 * (z[0] * m[0] + z[1] * m[1] + z[2] * m[2])
            }
        }
    }
    fn energy_gradient(&self, e: usize, x: &[f64], g: &mut [f64]) -> f64 {
        let k = self.stiffness * self.areas[e];
        g.iter_mut().for_each(|v| *v = 0.0);
        match self.weight {
            AreaWeight::Lumped => {
                let [z] = self.zeta::<1>(e, x);
                g[2] = k * z;
                0.5 * k * z * z
            }
            AreaWeight::Consistent => {
                let z = self.zeta::<3>(e, x);
                let m = mass_times(&z);
                for a in 0..3 {
                    g[3 * a + 2] = k / 12.0 * m[a];
                }
                0.5 * k / 12.0 * (z[0] * m[0] + z[1] * m[1] + z[2] * m[2])
            }
        }
    }
    fn energy_gradient_hessian(
        &self,
        e: usize,
        x: &[f64],
        _method: HessianMethod,
        g: &mut [f64],
        h: &mut [f64],
    ) -> f64 {
        // quadratic energy: the closed form is exact, whatever the method
        let en = self.energy_gradient(e, x, g);
        let k = self.stiffness * self.areas[e];
        h.iter_mut().for_each(|v| *v = 0.0);
        let n = 3 * self.nodes_per_element();
        match self.weight {
            AreaWeight::Lumped => h[2 + 2 * n] = k,
            AreaWeight::Consistent => {
                for a in 0..3 {
                    for b in 0..3 {
                        let m = if a == b { 2.0 } else { 1.0 };
                        h[(3 * a + 2) + (3 * b + 2) * n] = k / 12.0 * m;
                    }
                }
            }
        }
        en
    }
}

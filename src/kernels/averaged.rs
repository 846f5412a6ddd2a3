//! Triangle-averaged bending (thesis §2.3.2.2, eqs. 2.45–2.53), one element per
//! 6-node stencil ([`super::stencil`]).
//!
//! The curvature change of the central triangle averages its three hinges:
//!
//! $$\kappa = \sum_i \frac{\theta_i - \bar\theta_i}{2 A L_i}\, T_i \otimes T_i \qquad (2.45)$$
//!
//! with $T_i$ the rest in-plane vector perpendicular to edge $i$ with $|T_i| = L_i$,
//! $A$ the rest area and $\theta_i$ the signed angle between the central
//! triangle's normal and its neighbour's across edge $i$. Then
//! $E_b = A_w\,[\alpha(\mathrm{tr}\,\kappa)^2 + \beta\,\mathrm{tr}(\kappa^2)]$
//! (α, β of eqs. 2.51–2.52, $A_w$ the stencil's area weight), which is eq. 2.50
//! **with its missing factor $1/A$** (erratum of the printed eq. 2.50; docs/errata.md):
//! $E_b = \frac{1}{4A}[\alpha(\sum_i\delta_iL_i)^2 + \beta\sum_{ij}\delta_i\delta_jT_{ij}^2/(L_iL_j)]$.
//!
//! Measured (`tests/shell_continuum.rs`, `docs/README-shells.md`): exact to
//! < 0.5 % for cylinder, sphere and saddle on equilateral and regular meshes,
//! but 27–35 % too stiff on the irregular mesh at every resolution — it does
//! not converge there, as the thesis reports.
//!
//! Angles use `atan2` of the normals' cross and dot products and
//! $\delta = \theta - \bar\theta$ is wrapped to $(-\pi, \pi]$ via
//! $\sin/\cos$ of the difference, so flat hinges are smooth.
//! Degenerate deformed geometry (a zero normal) sets that hinge's
//! $\delta_i = 0$: finite energy, never NaN.
//!
//! Local DOF order: `[c0, c1, c2, o0, o1, o2]`, 3 coordinates each (18).

use num_dual::DualNum;

use super::geom::{bending_density, cross, dot, sub};
use super::stencil::{stencils, Stencil};
use crate::element::{gather, Element, ElementTerm};
use crate::error::Result;
use crate::material::Koiter;

#[derive(Clone, Debug)]
struct RestStencil {
    stencil: Stencil,
    /// `(sin, cos)` of the rest angle of each edge.
    rest: [(f64, f64); 3],
    /// `T_i ⊗ T_i / (2 A L_i)` as `[k11, k12, k22]` in the rest frame.
    coef: [[f64; 3]; 3],
}

/// The triangle-averaged bending element family: one 6-node stencil each.
#[derive(Clone, Debug)]
pub struct AveragedStencils {
    elements: Vec<RestStencil>,
    alpha: f64,
    beta: f64,
}

/// Triangle-averaged bending over every interior-triangle stencil of a mesh.
pub type AveragedTerm = ElementTerm<AveragedStencils, 6, 18>;

/// Signed angle data `(sin theta, cos theta)` between the central normal and the
/// neighbour's across edge `i`; `None` when a normal or the edge vanishes.
fn hinge_sin_cos<T: DualNum<Primitive = f64>>(x: &[T; 18], i: usize) -> Option<(T, T)> {
    let (p, q, w) = ((i + 1) % 3, (i + 2) % 3, i);
    let o = 3 + i;
    let n1 = cross(&sub(x, p, w), &sub(x, q, w));
    let n2 = cross(&sub(x, p, q), &sub(x, o, q));
    let e = sub(x, q, p);
    let (l1, l2, le) = (dot(&n1, &n1), dot(&n2, &n2), dot(&e, &e));
    if !(l1.re() > 0.0 && l2.re() > 0.0 && le.re() > 0.0) {
        return None;
    }
    let inv = (l1 * l2).sqrt().recip();
    let c = dot(&n1, &n2) * inv.clone();
    let s = dot(&cross(&n1, &n2), &e) * inv * le.sqrt().recip();
    Some((s, c))
}

impl AveragedTerm {
    /// Stencils of `triangles` with rest shape `rest` (node-major). Fails on a
    /// zero-area rest triangle (naming it), an invalid material, or a mesh with
    /// no interior triangle.
    pub fn new(rest: &[f64], triangles: &[[usize; 3]], material: Koiter) -> Result<Self> {
        Self::from_stencils(rest, stencils(rest, triangles)?, material)
    }
    /// Stencils given directly (as [`stencils`] builds them; each stencil's
    /// nodes must lie in `rest`, node-major): the constructor of a single
    /// element (`dsm::shell::element`). Fails on an invalid material.
    pub fn from_stencils(rest: &[f64], stencils: Vec<Stencil>, material: Koiter) -> Result<Self> {
        material.validate()?;
        super::stencil::check_nodes(rest, &stencils)?;
        let elements = stencils
            .into_iter()
            .map(|st| {
                let xl: [f64; 18] = gather(rest, &st.nodes);
                let rest_sc = std::array::from_fn(|i| hinge_sin_cos(&xl, i).unwrap_or((0.0, 1.0)));
                let c = |k: usize| nalgebra::Vector3::new(xl[3 * k], xl[3 * k + 1], xl[3 * k + 2]);
                let eu = (c(1) - c(0)).normalize();
                let n = (c(1) - c(0)).cross(&(c(2) - c(0))).normalize();
                let ev = n.cross(&eu);
                let coef = std::array::from_fn(|i| {
                    let e = c((i + 2) % 3) - c((i + 1) % 3);
                    let t = e.cross(&n);
                    let (tu, tv, l) = (t.dot(&eu), t.dot(&ev), e.norm());
                    let s = 1.0 / (2.0 * st.area * l);
                    [s * tu * tu, s * tu * tv, s * tv * tv]
                });
                RestStencil {
                    stencil: st,
                    rest: rest_sc,
                    coef,
                }
            })
            .collect();
        Ok(Self::from_kernel(AveragedStencils {
            elements,
            alpha: material.alpha(),
            beta: material.beta(),
        }))
    }

    /// The stencil of element `e`.
    pub fn stencil(&self, e: usize) -> &Stencil {
        &self.kernel().elements[e].stencil
    }
    /// Curvature change `[k11, k12, k22]` (rest frame of the central triangle), generic.
    pub fn curvature<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 18]) -> [T; 3] {
        self.kernel().curvature(e, x)
    }
    /// Element energy generic over dual numbers.
    pub fn energy_generic<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 18]) -> T {
        self.kernel().energy_dual(e, x)
    }
}

impl AveragedStencils {
    /// Curvature change `[k11, k12, k22]` (rest frame of the central triangle), generic.
    pub fn curvature<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 18]) -> [T; 3] {
        let el = &self.elements[e];
        let mut k = [T::from(0.0), T::from(0.0), T::from(0.0)];
        for i in 0..3 {
            if let Some((s, c)) = hinge_sin_cos(x, i) {
                let (s0, c0) = el.rest[i];
                let d = (s.clone() * c0 - c.clone() * s0).atan2(c * c0 + s * s0);
                for (km, cm) in k.iter_mut().zip(el.coef[i]) {
                    *km += d.clone() * cm;
                }
            }
        }
        k
    }
}

impl Element<6, 18> for AveragedStencils {
    fn name(&self) -> &'static str {
        "averaged"
    }
    fn len(&self) -> usize {
        self.elements.len()
    }
    fn nodes(&self, e: usize) -> &[usize; 6] {
        &self.elements[e].stencil.nodes
    }
    fn energy_dual<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 18]) -> T {
        let k = self.curvature(e, x);
        bending_density(&k, self.alpha, self.beta) * self.elements[e].stencil.weight
    }
    fn is_degenerate(&self, _e: usize, xl: &[f64; 18]) -> bool {
        (0..3).any(|i| hinge_sin_cos(xl, i).is_none())
    }
}

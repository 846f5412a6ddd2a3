//! Quadratic-fit bending (thesis §2.3.2.3, eqs. 2.54–2.67), one element per
//! 6-node stencil ([`super::stencil`]).
//!
//! In the rest frame of the central triangle (origin $c_0$,
//! $E_u = (c_1 - c_0)/|c_1 - c_0|$, $N$ its normal, $E_v = N\times E_u$,
//! eqs. 2.54–2.56) the six stencil nodes have in-plane coordinates
//! $(U_k, V_k)$. The height field $w = a_1 + a_2u + a_3v + a_4u^2 + a_5uv + a_6v^2$
//! interpolates the heights of the six nodes (eq. 2.60); with $M$ the $6\times6$
//! matrix of rows $[1, U_k, V_k, U_k^2, U_kV_k, V_k^2]$ and the central heights
//! zero, $(a_4, a_5, a_6) = C\,(w_{o_0}, w_{o_1}, w_{o_2})$ with $C$ rows 4–6,
//! columns 4–6 of $M^{-1}$ (eqs. 2.62/2.65). The rest heights $W$ give
//! $A_{4..6}$, the deformed heights $w_k = (x_{o_k} - x_{c_0})\cdot n$ above the
//! deformed central plane give $a_{4..6}$, and
//!
//! $$\kappa = \begin{pmatrix}2(a_4 - A_4) & a_5 - A_5\\ a_5 - A_5 & 2(a_6-A_6)\end{pmatrix}\qquad(2.66)$$
//! $$E_b = A_w\,[\alpha(\mathrm{tr}\,\kappa)^2 + \beta\,\mathrm{tr}(\kappa^2)] = 4\alpha A_w[(a_4-A_4)+(a_6-A_6)]^2 + \beta A_w[4(a_4-A_4)^2 + 2(a_5-A_5)^2 + 4(a_6-A_6)^2],$$
//!
//! eq. 2.67 **with the factor $A$ on its β term** (erratum of the printed eq. 2.67; docs/errata.md).
//! $C$ uses the rest $(U_k, V_k)$ (the thesis: "coefficients depending on
//! $(U_i, V_i)$"), so only the heights are re-evaluated; this is exact for
//! bending without in-plane strain and rigid-motion invariant. We use the
//! exact heights, not the thesis's further approximation $w_j \approx D_j\theta_j$.
//!
//! **Erratum (found here):** eqs. 2.61/2.64 state $a_1 = a_2 = a_3 = 0$. That
//! is false in general (a quadratic vanishing at three points need not have
//! zero linear part, e.g. $u(u-1)$ at $(0,0), (1,0), (0,1)$), but those
//! coefficients do not enter κ, so using rows 4–6 of $M^{-1}$ is still right.
//!
//! A stencil whose six rest points lie on a conic makes $M$ singular: that is
//! a construction error naming the triangle. Degenerate deformed central
//! triangles (zero normal) set $w = 0$: finite energy, never NaN.
//!
//! Local DOF order: `[c0, c1, c2, o0, o1, o2]`, 3 coordinates each (18).

use nalgebra::{SMatrix, Vector3};
use num_dual::DualNum;

use super::geom::{bending_density, cross, dot, dual_gradient, sub};
use super::stencil::{stencils, Stencil};
use crate::element::{gather, Element, ElementTerm};
use crate::error::{DsmError, Result};
use crate::material::Koiter;

#[derive(Clone, Debug)]
struct RestStencil {
    stencil: Stencil,
    /// `(a4, a5, a6) = C w`, C row-major 3 x 3.
    c: [[f64; 3]; 3],
    /// Rest `(A4, A5, A6)`.
    rest: [f64; 3],
}

/// The quadratic-fit bending element family: one 6-node stencil each.
#[derive(Clone, Debug)]
pub struct QuadFitStencils {
    elements: Vec<RestStencil>,
    alpha: f64,
    beta: f64,
}

/// Quadratic-fit bending over every interior-triangle stencil of a mesh.
pub type QuadFitTerm = ElementTerm<QuadFitStencils, 6, 18>;

/// Heights of the three wing nodes above the central triangle's plane, generic.
fn heights<T: DualNum<Primitive = f64>>(x: &[T; 18]) -> [T; 3] {
    let n = cross(&sub(x, 1, 0), &sub(x, 2, 0));
    let l = dot(&n, &n);
    if l.re() <= 0.0 || !l.re().is_finite() {
        return [T::from(0.0), T::from(0.0), T::from(0.0)];
    }
    let inv = l.sqrt().recip();
    std::array::from_fn(|k| dot(&sub(x, 3 + k, 0), &n) * inv.clone())
}

impl QuadFitTerm {
    /// Stencils of `triangles` with rest shape `rest` (node-major). Fails on a
    /// zero-area rest triangle, a singular fit (naming the 1-based triangle),
    /// an invalid material, or a mesh with no interior triangle.
    pub fn new(rest: &[f64], triangles: &[[usize; 3]], material: Koiter) -> Result<Self> {
        Self::from_stencils(rest, stencils(rest, triangles)?, material)
    }
    /// Stencils given directly (as [`stencils`] builds them; each stencil's
    /// nodes must lie in `rest`, node-major): the constructor of a single
    /// element (`dsm::shell::element`). Fails on an invalid material or a
    /// singular fit (naming the stencil's 1-based triangle).
    pub fn from_stencils(rest: &[f64], stencils: Vec<Stencil>, material: Koiter) -> Result<Self> {
        material.validate()?;
        super::stencil::check_nodes(rest, &stencils)?;
        let mut elements = Vec::with_capacity(stencils.len());
        for st in stencils {
            let xl: [f64; 18] = gather(rest, &st.nodes);
            let p = |k: usize| Vector3::new(xl[3 * k], xl[3 * k + 1], xl[3 * k + 2]);
            let eu = (p(1) - p(0)).normalize();
            let n = (p(1) - p(0)).cross(&(p(2) - p(0))).normalize();
            let ev = n.cross(&eu);
            let scale = (p(1) - p(0)).norm();
            // rows [1, U, V, U², UV, V²] in units of the first edge (conditioning)
            let m = SMatrix::<f64, 6, 6>::from_fn(|r, col| {
                let d = p(r) - p(0);
                let (u, v) = (d.dot(&eu) / scale, d.dot(&ev) / scale);
                [1.0, u, v, u * u, u * v, v * v][col]
            });
            let svd = m.svd(false, false);
            let smin = svd.singular_values.min();
            let smax = svd.singular_values.max();
            let inv = m.try_inverse().filter(|_| smin > 1e-10 * smax).ok_or_else(|| {
                DsmError::invalid(format!(
                    "quadratic-fit stencil of triangle {} is singular (its 6 rest nodes lie on a conic)",
                    st.triangle + 1
                ))
            })?;
            // back to physical units: a_{4..6} carry 1/scale²
            let c: [[f64; 3]; 3] = std::array::from_fn(|r| {
                std::array::from_fn(|k| inv[(3 + r, 3 + k)] / (scale * scale))
            });
            let w = heights(&xl);
            let rest_a = std::array::from_fn(|r| (0..3).map(|k| c[r][k] * w[k]).sum());
            elements.push(RestStencil {
                stencil: st,
                c,
                rest: rest_a,
            });
        }
        Ok(Self::from_kernel(QuadFitStencils {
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
    /// Energy and closed-form gradient of element `e` at local coordinates `xl`
    /// ([`QuadFitStencils::energy_gradient_closed`]).
    pub fn energy_gradient_closed(&self, e: usize, xl: &[f64; 18], g: &mut [f64]) -> f64 {
        self.kernel().energy_gradient_closed(e, xl, g)
    }
    /// Energy and gradient of element `e` by dual numbers (the reference path).
    pub fn energy_gradient_dual(&self, e: usize, xl: &[f64; 18], g: &mut [f64]) -> f64 {
        dual_gradient(xl, |v| self.energy_generic(e, v), g)
    }
    /// Element energy generic over dual numbers.
    pub fn energy_generic<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 18]) -> T {
        self.kernel().energy_dual(e, x)
    }
}

impl QuadFitStencils {
    /// Curvature change `[k11, k12, k22]` (rest frame of the central triangle), generic.
    pub fn curvature<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 18]) -> [T; 3] {
        let el = &self.elements[e];
        let w = heights(x);
        let a: [T; 3] = std::array::from_fn(|r| {
            w[0].clone() * el.c[r][0] + w[1].clone() * el.c[r][1] + w[2].clone() * el.c[r][2]
                - el.rest[r]
        });
        [a[0].clone() * 2.0, a[1].clone(), a[2].clone() * 2.0]
    }

    /// Energy and closed-form gradient of element `e` at local coordinates `xl`
    /// (checked against [`QuadFitTerm::energy_gradient_dual`] and finite differences).
    ///
    /// With $n = (c_1 - c_0)\times(c_2 - c_0)$, $\hat n = n/|n|$ and
    /// $w_k = (o_k - c_0)\cdot\hat n$: $\partial w_k/\partial o_k = \hat n$,
    /// $\partial w_k/\partial n = (I - \hat n\hat n^T)(o_k - c_0)/|n|$, and
    /// $q\cdot\delta n = \delta c_1\cdot(e_2\times q) + \delta c_2\cdot(q\times e_1)$ with
    /// $\delta c_0$ taking minus both; $\partial E/\partial w_k$ follows from
    /// $E = A_w W(\kappa)$ and the linear map $w \mapsto \kappa$.
    pub fn energy_gradient_closed(&self, e: usize, xl: &[f64; 18], g: &mut [f64]) -> f64 {
        let el = &self.elements[e];
        let p = |k: usize| Vector3::new(xl[3 * k], xl[3 * k + 1], xl[3 * k + 2]);
        let (e1, e2) = (p(1) - p(0), p(2) - p(0));
        let n = e1.cross(&e2);
        let l = n.norm();
        let ok = l > 0.0 && l.is_finite();
        let nh = if ok { n / l } else { Vector3::zeros() };
        let d: [Vector3<f64>; 3] = std::array::from_fn(|k| p(3 + k) - p(0));
        let w: [f64; 3] = std::array::from_fn(|k| d[k].dot(&nh));
        let a: [f64; 3] =
            std::array::from_fn(|r| (0..3).map(|k| el.c[r][k] * w[k]).sum::<f64>() - el.rest[r]);
        let kap = [2.0 * a[0], a[1], 2.0 * a[2]];
        let tr = kap[0] + kap[2];
        let wgt = el.stencil.weight;
        let energy = wgt * bending_density(&kap, self.alpha, self.beta);
        g.iter_mut().for_each(|v| *v = 0.0);
        if !ok {
            return energy;
        }
        let dk = [
            2.0 * self.alpha * tr + 2.0 * self.beta * kap[0],
            4.0 * self.beta * kap[1],
            2.0 * self.alpha * tr + 2.0 * self.beta * kap[2],
        ];
        let gw: [f64; 3] = std::array::from_fn(|k| {
            wgt * (dk[0] * 2.0 * el.c[0][k] + dk[1] * el.c[1][k] + dk[2] * 2.0 * el.c[2][k])
        });
        let mut q = Vector3::zeros();
        let mut sum_gw = 0.0;
        for k in 0..3 {
            q += gw[k] * (d[k] - nh * nh.dot(&d[k])) / l;
            sum_gw += gw[k];
            for c in 0..3 {
                g[3 * (3 + k) + c] += gw[k] * nh[c];
            }
        }
        let (g1, g2) = (e2.cross(&q), q.cross(&e1));
        for c in 0..3 {
            g[3 + c] += g1[c];
            g[6 + c] += g2[c];
            g[c] += -g1[c] - g2[c] - sum_gw * nh[c];
        }
        energy
    }
}

impl Element<6, 18> for QuadFitStencils {
    fn name(&self) -> &'static str {
        "quadfit"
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
    fn energy_gradient(&self, e: usize, xl: &[f64; 18], g: &mut [f64]) -> f64 {
        self.energy_gradient_closed(e, xl, g)
    }
    fn is_degenerate(&self, _e: usize, xl: &[f64; 18]) -> bool {
        let n = cross(&sub(xl, 1, 0), &sub(xl, 2, 0));
        dot(&n, &n) <= 0.0
    }
}

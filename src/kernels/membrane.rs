//! Koiter membrane energy of a triangle (thesis §2.3.1, eqs. 2.15–2.36).
//!
//! Per triangle, with $s_i = l_i^2 - L_i^2$ the change of the squared length of
//! edge $i$ (edge $i$ is opposite local node $i$: edge 0 = (1, 2), edge 1 = (2, 0),
//! edge 2 = (0, 1)),
//!
//! $$E_m = \frac{A}{2}\, a_{ip}\, s_i s_p \qquad (2.29)$$
//!
//! **Derivation.** For a constant-strain triangle the deformed metric in rest
//! coordinates is $a = M^{-T} G M^{-1}$, with $M = [E_2\;E_1']$ the rest edge
//! vectors $X_1 - X_0$, $X_2 - X_0$ in the rest triangle's plane and $G$ the Gram
//! matrix of the deformed ones. $G$ is linear in the squared lengths
//! ($G_{11} = l_2^2$, $G_{22} = l_1^2$, $G_{12} = (l_1^2 + l_2^2 - l_0^2)/2$), so
//! $\varepsilon = (a - I)/2 = \sum_i s_i Q_i$ with constant $Q_i$. The Koiter
//! density $W_m = (Y/2)[(1-\nu)\,\mathrm{tr}\,\varepsilon^2 + \nu(\mathrm{tr}\,\varepsilon)^2]$
//! times $A$ is then (2.29) with
//! $a_{ip} = Y[(1-\nu)\,\mathrm{tr}(Q_iQ_p) + \nu\,\mathrm{tr}Q_i\,\mathrm{tr}Q_p]$.
//! This equals eqs. 2.30–2.36 ($Q_i = \pm(T_j\otimes T_k + T_k\otimes T_j)/(16A^2)$),
//! which `tests/shell_membrane.rs` checks as a second derivation. The energy is
//! exact (to round-off) for any homogeneous deformation and any $\nu$ — it is
//! the Koiter energy of the affine interpolant, with no small-strain truncation
//! beyond Koiter's own.
//!
//! Local DOF order: `[x0, y0, z0, x1, y1, z1, x2, y2, z2]`.
//!
//! Degenerate deformed triangles: the energy is a polynomial of the
//! coordinates, so it stays finite (a collapsed triangle simply has
//! $l_i = 0$ and a large, finite energy).

use nalgebra::{Matrix2, Vector3};
use num_dual::DualNum;

use super::geom::{dot, rest_area, sub};
use crate::element::{Element, ElementTerm};
use crate::error::Result;
use crate::material::Koiter;
use crate::term::node;

/// Local edge `i` joins local nodes `EDGE[i]` (edge `i` is opposite node `i`).
pub const EDGE: [[usize; 2]; 3] = [[1, 2], [2, 0], [0, 1]];

/// Rest data of one membrane triangle.
#[derive(Clone, Debug)]
struct RestTriangle {
    nodes: [usize; 3],
    area: f64,
    /// Rest squared lengths `L_i²`.
    l2: [f64; 3],
    /// Symmetric coefficients `a_ip` (eq. 2.30), row-major.
    a: [[f64; 3]; 3],
}

/// The Koiter membrane element family: one constant-strain triangle each.
#[derive(Clone, Debug)]
pub struct Membranes {
    elements: Vec<RestTriangle>,
    material: Koiter,
}

/// Koiter membrane on every triangle of a mesh (one element per triangle).
pub type MembraneTerm = ElementTerm<Membranes, 3, 9>;

/// The constant strain matrices `Q_i` (strain per unit `s_i`) of a rest triangle.
fn strain_matrices(x0: &Vector3<f64>, x1: &Vector3<f64>, x2: &Vector3<f64>) -> [Matrix2<f64>; 3] {
    // rest triangle in its own plane: X0 = (0, 0), X1 = (|E|, 0), X2 = (p, q)
    let e = x1 - x0;
    let f = x2 - x0;
    let le = e.norm();
    let p = e.dot(&f) / le;
    let q = e.cross(&f).norm() / le;
    let m = Matrix2::new(le, p, 0.0, q);
    let minv = m.try_inverse().unwrap_or_else(Matrix2::zeros);
    let dg = [
        Matrix2::new(0.0, -0.5, -0.5, 0.0),
        Matrix2::new(0.0, 0.5, 0.5, 1.0),
        Matrix2::new(1.0, 0.5, 0.5, 0.0),
    ];
    dg.map(|d| 0.5 * minv.transpose() * d * minv)
}

/// The coefficients `a_ip` of eq. 2.29 for a rest triangle and a material.
pub fn coefficients(
    x0: &Vector3<f64>,
    x1: &Vector3<f64>,
    x2: &Vector3<f64>,
    material: &Koiter,
) -> [[f64; 3]; 3] {
    let q = strain_matrices(x0, x1, x2);
    let (y, nu) = (material.membrane_stiffness(), material.poisson);
    std::array::from_fn(|i| {
        std::array::from_fn(|p| {
            y * ((1.0 - nu) * (q[i] * q[p]).trace() + nu * q[i].trace() * q[p].trace())
        })
    })
}

impl MembraneTerm {
    /// One element per triangle (0-based node triples) with rest shape `rest`
    /// (node-major, length `3 nnode`). Fails naming the 1-based triangle when a
    /// rest triangle has zero area, or on an invalid material.
    pub fn new(rest: &[f64], triangles: &[[usize; 3]], material: Koiter) -> Result<Self> {
        material.validate()?;
        let mut elements = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let [x0, x1, x2] = tri.map(|n| node(rest, n));
            let area = rest_area(t, &x0, &x1, &x2)?;
            let xs = [x0, x1, x2];
            let l2 = EDGE.map(|[p, q]| (xs[p] - xs[q]).norm_squared());
            elements.push(RestTriangle {
                nodes: *tri,
                area,
                l2,
                a: coefficients(&x0, &x1, &x2, &material),
            });
        }
        Ok(Self::from_kernel(Membranes { elements, material }))
    }
    /// The material.
    pub fn material(&self) -> &Koiter {
        &self.kernel().material
    }
    /// Rest area of element `e`.
    pub fn rest_area(&self, e: usize) -> f64 {
        self.kernel().elements[e].area
    }
    /// Coefficients `a_ip` of element `e` (eq. 2.30).
    pub fn coefficient_matrix(&self, e: usize) -> [[f64; 3]; 3] {
        self.kernel().elements[e].a
    }
    /// The element energy generic over dual numbers (the reference for the closed form).
    pub fn energy_generic<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 9]) -> T {
        self.kernel().energy_dual(e, x)
    }
}

impl Membranes {
    fn s(&self, e: usize, x: &[f64; 9]) -> [f64; 3] {
        let el = &self.elements[e];
        std::array::from_fn(|i| {
            let [p, q] = EDGE[i];
            (0..3)
                .map(|d| (x[3 * p + d] - x[3 * q + d]).powi(2))
                .sum::<f64>()
                - el.l2[i]
        })
    }
}

impl Element<3, 9> for Membranes {
    fn name(&self) -> &'static str {
        "membrane"
    }
    fn len(&self) -> usize {
        self.elements.len()
    }
    fn nodes(&self, e: usize) -> &[usize; 3] {
        &self.elements[e].nodes
    }
    fn energy_dual<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 9]) -> T {
        let el = &self.elements[e];
        let s: [T; 3] = std::array::from_fn(|i| {
            let [p, q] = EDGE[i];
            let v = sub(x, p, q);
            dot(&v, &v) - el.l2[i]
        });
        let mut acc = T::from(0.0);
        for i in 0..3 {
            for p in 0..3 {
                acc += s[i].clone() * s[p].clone() * el.a[i][p];
            }
        }
        acc * (0.5 * el.area)
    }
    fn energy(&self, e: usize, x: &[f64; 9]) -> f64 {
        let el = &self.elements[e];
        let s = self.s(e, x);
        let mut acc = 0.0;
        for i in 0..3 {
            for p in 0..3 {
                acc += el.a[i][p] * s[i] * s[p];
            }
        }
        0.5 * el.area * acc
    }
    fn energy_gradient(&self, e: usize, xl: &[f64; 9], g: &mut [f64]) -> f64 {
        let el = &self.elements[e];
        let s = self.s(e, xl);
        let mut energy = 0.0;
        g.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..3 {
            let asi: f64 = (0..3).map(|p| el.a[i][p] * s[p]).sum();
            energy += 0.5 * el.area * asi * s[i];
            let [p, q] = EDGE[i];
            for d in 0..3 {
                let dv = 2.0 * (xl[3 * p + d] - xl[3 * q + d]) * el.area * asi;
                g[3 * p + d] += dv;
                g[3 * q + d] -= dv;
            }
        }
        energy
    }
    fn energy_gradient_hessian(
        &self,
        e: usize,
        xl: &[f64; 9],
        g: &mut [f64],
        h: &mut [f64],
    ) -> f64 {
        let el = &self.elements[e];
        let energy = self.energy_gradient(e, xl, g);
        let s = self.s(e, xl);
        // grad s_i (9 entries each)
        let ds: [[f64; 9]; 3] = std::array::from_fn(|i| {
            let [p, q] = EDGE[i];
            let mut v = [0.0; 9];
            for d in 0..3 {
                let diff = 2.0 * (xl[3 * p + d] - xl[3 * q + d]);
                v[3 * p + d] = diff;
                v[3 * q + d] = -diff;
            }
            v
        });
        h.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..3 {
            for p in 0..3 {
                let c = el.area * el.a[i][p];
                for col in 0..9 {
                    if ds[p][col] == 0.0 {
                        continue;
                    }
                    for row in 0..9 {
                        h[row + 9 * col] += c * ds[i][row] * ds[p][col];
                    }
                }
            }
            // A (a s)_i * Hess(s_i), Hess(s_i) = 2 [[I, -I], [-I, I]] on edge (p, q)
            let asi: f64 = (0..3).map(|p| el.a[i][p] * s[p]).sum::<f64>() * el.area * 2.0;
            let [p, q] = EDGE[i];
            for d in 0..3 {
                h[(3 * p + d) + 9 * (3 * p + d)] += asi;
                h[(3 * q + d) + 9 * (3 * q + d)] += asi;
                h[(3 * p + d) + 9 * (3 * q + d)] -= asi;
                h[(3 * q + d) + 9 * (3 * p + d)] -= asi;
            }
        }
        energy
    }
}

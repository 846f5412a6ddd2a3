//! Continuum Koiter reference energies of smooth shapes, for validation.
//!
//! For a flat rest sheet displaced to the graph $z = f(x, y)$ the exact second
//! fundamental form in the rest coordinates is
//! $b_{ij} = f_{,ij}/\sqrt{1 + f_{,x}^2 + f_{,y}^2}$ and, the rest metric being
//! the identity, $\kappa = b$ and $W_b = \alpha(\mathrm{tr}\,\kappa)^2 + \beta\,\mathrm{tr}(\kappa^2)$.
//! [`graph_bending_energy`] integrates $W_b$ over the rest triangles with the
//! 7-point degree-5 Dunavant rule, from analytic derivatives of $f$ (no mesh
//! approximation of the curvature; the only error is quadrature, which is
//! checked by refinement in the tests).

use crate::material::Koiter;
use crate::mesh::TriMesh;

/// Derivatives `[f_x, f_y, f_xx, f_xy, f_yy]` of a height field at `(x, y)`.
pub type GraphDerivatives = [f64; 5];

const DUNAVANT5: [([f64; 3], f64); 7] = {
    const A1: f64 = 0.059_715_871_789_770;
    const B1: f64 = 0.470_142_064_105_115;
    const W1: f64 = 0.132_394_152_788_506;
    const A2: f64 = 0.797_426_985_353_087;
    const B2: f64 = 0.101_286_507_323_456;
    const W2: f64 = 0.125_939_180_544_827;
    [
        ([1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0], 0.225),
        ([A1, B1, B1], W1),
        ([B1, A1, B1], W1),
        ([B1, B1, A1], W1),
        ([A2, B2, B2], W2),
        ([B2, A2, B2], W2),
        ([B2, B2, A2], W2),
    ]
};

/// Koiter bending energy density of the graph at one point.
pub fn graph_bending_density(material: &Koiter, d: GraphDerivatives) -> f64 {
    let s = 1.0 / (1.0 + d[0] * d[0] + d[1] * d[1]).sqrt();
    material.bending_density(d[2] * s, d[3] * s, d[4] * s)
}

/// `∫ W_b dA` over the (flat, `z = 0`) rest triangles of `mesh` for the graph
/// `z = f(x, y)` whose derivatives `deriv(x, y)` returns. Energy units.
pub fn graph_bending_energy(
    mesh: &TriMesh,
    material: &Koiter,
    deriv: impl Fn(f64, f64) -> GraphDerivatives,
) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|n| mesh.points[n]);
            let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])).abs();
            DUNAVANT5
                .iter()
                .map(|(l, w)| {
                    let x = l[0] * a[0] + l[1] * b[0] + l[2] * c[0];
                    let y = l[0] * a[1] + l[1] * b[1] + l[2] * c[1];
                    w * graph_bending_density(material, deriv(x, y))
                })
                .sum::<f64>()
                * area
        })
        .sum()
}

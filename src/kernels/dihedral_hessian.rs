//! Closed-form exact Hessian of the legacy hinge energy `E = kb (1 + cos(phi - phi0))`.
//!
//! Same kernel, node order and degenerate guard as [`super::dihedral`]; this
//! file only adds a faster exact second derivative. The reference it is tested
//! against is the hyper-dual one, [`super::dihedral::energy_gradient_hessian_dual`].
//!
//! Local DOF order: `[x1, y1, z1, x2, y2, z2, x3, y3, z3, x4, y4, z4]`.
//!
//! ## Derivation (chain rule through phi)
//!
//! `H = E'(phi) ∇²phi + E''(phi) ∇phi ∇phiᵀ`, with
//! `E' = -kb sin(phi - phi0)` and `E'' = -kb cos(phi - phi0)`, both evaluated
//! from the kernel's `cos(phi)`, `sin(phi)` without any `acos`.
//!
//! With `F = x1 - x2`, `G = x2 - x3`, `H = x4 - x3` (the kernel's `vb1`,
//! `vb2m`, `vb3`), `A = F × G`, `B = H × G`, `g = |G|`, the gradient of phi is
//! (Blondel & Karplus, J. Comput. Chem. 17 (1996) 1132, which is also the
//! LAMMPS/thesis force):
//!
//! - `d1 = ∂phi/∂x1 = -g A/|A|²`, `d4 = ∂phi/∂x4 = g B/|B|²`,
//! - `d2 = -(1 + α) d1 - β d4`, `d3 = α d1 + (β - 1) d4`, with
//!   `α = F·G/g²`, `β = H·G/g²`.
//!
//! Differentiating once more (derived here, checked against hyper-duals in
//! the tests): for `w(A) = A/|A|²`, `dw = M_A dA` with
//! `M_A = (I - 2 Â Âᵀ)/|A|²`; `dA = -[G]× dF + [F]× dG`, `dB = -[G]× dH + [H]× dG`,
//! `dg = Gᵀ dG / g`. Hence
//!
//! - `∂d1/∂F = g M_A [G]×`, `∂d1/∂G = -(A/|A|²) Gᵀ/g - g M_A [F]×`,
//! - `∂d4/∂H = -g M_B [G]×`, `∂d4/∂G = (B/|B|²) Gᵀ/g + g M_B [H]×`,
//! - `∂α/∂F = G/g²`, `∂α/∂G = F/g² - 2 (F·G) G/g⁴` (and `β` likewise with `H`),
//!
//! mapped to nodes by `∂/∂x1 = ∂F`, `∂/∂x2 = -∂F + ∂G`, `∂/∂x3 = -∂G - ∂H`,
//! `∂/∂x4 = ∂H`. Rows 2 and 3 of `∇²phi` follow from the product rule on
//! `d2`, `d3`. The assembled matrix is symmetrised (it is symmetric in exact
//! arithmetic), which makes it bit-for-bit symmetric.
//!
//! Degenerate guard: exactly the kernel's — when `|G|`, `|A|²` or `|B|²` is zero
//! or its inverse overflows, the energy is `kb` and gradient and Hessian are zero.

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::dihedral::{HingeGradient, HingeHessian, HingeNodes};

/// Inverse with the legacy guard: 0 when `v` is zero or the inverse is not finite
/// (identical to the kernel's guard in [`super::dihedral`]).
#[inline]
fn guarded_inverse(v: f64) -> f64 {
    let inv = 1.0 / v;
    if v > 0.0 && inv.is_finite() {
        inv
    } else {
        0.0
    }
}

/// The skew matrix `[v]×` with `[v]× u = v × u`.
#[inline]
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Energy, gradient and exact Hessian of one hinge in closed form.
///
/// `x` are the four node positions in element order, `kb` the bending
/// constant (energy units), `phi0` the phase (radians). The gradient is the
/// kernel's; the Hessian agrees with the hyper-dual one to rounding.
#[inline]
pub fn energy_gradient_hessian(
    x: &HingeNodes,
    kb: f64,
    phi0: f64,
) -> (f64, HingeGradient, HingeHessian) {
    let f = x[0] - x[1];
    let gv = x[1] - x[2];
    let hv = x[3] - x[2];
    let a = f.cross(&gv);
    let b = hv.cross(&gv);
    let rasq = a.norm_squared();
    let rbsq = b.norm_squared();
    let rgsq = gv.norm_squared();
    let rg = rgsq.sqrt();
    let ra2inv = guarded_inverse(rasq);
    let rb2inv = guarded_inverse(rbsq);
    let rginv = guarded_inverse(rg);
    if ra2inv == 0.0 || rb2inv == 0.0 || rginv == 0.0 {
        return (kb, HingeGradient::zeros(), HingeHessian::zeros());
    }
    let rabinv = (ra2inv * rb2inv).sqrt();
    let c = (a.dot(&b) * rabinv).clamp(-1.0, 1.0);
    let s = rg * rabinv * a.dot(&hv);
    let (sin0, cos0) = phi0.sin_cos();
    let energy = kb * (1.0 + c * cos0 + s * sin0);
    // E'(phi) = -kb sin(phi - phi0), E''(phi) = -kb cos(phi - phi0)
    let de = -kb * (s * cos0 - c * sin0);
    let dde = -kb * (c * cos0 + s * sin0);

    let g2inv = rginv * rginv;
    let fg = f.dot(&gv);
    let hg = hv.dot(&gv);
    let alpha = fg * g2inv;
    let beta = hg * g2inv;
    let wa = a * ra2inv; // A/|A|^2
    let wb = b * rb2inv; // B/|B|^2
    let d1 = wa * (-rg);
    let d4 = wb * rg;
    let d2 = d1 * (-(1.0 + alpha)) - d4 * beta;
    let d3 = d1 * alpha + d4 * (beta - 1.0);

    // M_A = (I - 2 A A^T/|A|^2)/|A|^2, likewise M_B.
    let ma = (Matrix3::identity() - a * wa.transpose() * 2.0) * ra2inv;
    let mb = (Matrix3::identity() - b * wb.transpose() * 2.0) * rb2inv;
    let (sg, sf, sh) = (skew(&gv), skew(&f), skew(&hv));
    let gt = gv.transpose() * rginv; // G^T / g
                                     // Partial derivatives of d1 (w.r.t. F, G) and d4 (w.r.t. H, G).
    let d1_f = ma * sg * rg;
    let d1_g = -(wa * gt) - ma * sf * rg;
    let d4_h = -(mb * sg * rg);
    let d4_g = wb * gt + mb * sh * rg;
    // Gradients of alpha and beta w.r.t. F, G, H.
    let al_f = gv * g2inv;
    let al_g = f * g2inv - gv * (2.0 * fg * g2inv * g2inv);
    let be_h = gv * g2inv;
    let be_g = hv * g2inv - gv * (2.0 * hg * g2inv * g2inv);

    // Node blocks (3 x 3) of ∂d1/∂x_k and ∂d4/∂x_k, and 3-vectors ∂α/∂x_k, ∂β/∂x_k.
    let z = Matrix3::zeros();
    let j1 = [d1_f, d1_g - d1_f, -d1_g, z];
    let j4 = [z, d4_g, -d4_h - d4_g, d4_h];
    let zv = Vector3::zeros();
    let ga = [al_f, al_g - al_f, -al_g, zv];
    let gb = [zv, be_g, -be_h - be_g, be_h];

    let grad_phi = [d1, d2, d3, d4];
    let mut hess = HingeHessian::zeros();
    for k in 0..4 {
        // rows of node r, columns of node k
        let blocks: [Matrix3<f64>; 4] = [
            j1[k],
            -(j1[k] * (1.0 + alpha))
                - j4[k] * beta
                - d1 * ga[k].transpose()
                - d4 * gb[k].transpose(),
            j1[k] * alpha + j4[k] * (beta - 1.0) + d1 * ga[k].transpose() + d4 * gb[k].transpose(),
            j4[k],
        ];
        for (r, blk) in blocks.iter().enumerate() {
            let full = blk * de + grad_phi[r] * grad_phi[k].transpose() * dde;
            hess.fixed_view_mut::<3, 3>(3 * r, 3 * k).copy_from(&full);
        }
    }
    symmetrize(&mut hess);

    let mut grad = HingeGradient::zeros();
    for (k, d) in grad_phi.iter().enumerate() {
        grad.fixed_rows_mut::<3>(3 * k).copy_from(&(d * de));
    }
    (energy, grad, hess)
}

/// Replaces `h` by `(h + hᵀ)/2`.
#[inline]
fn symmetrize(h: &mut SMatrix<f64, 12, 12>) {
    for c in 0..12 {
        for r in 0..c {
            let m = 0.5 * (h[(r, c)] + h[(c, r)]);
            h[(r, c)] = m;
            h[(c, r)] = m;
        }
    }
}

//! Harmonic edge spring of the legacy module: `E = ks (r - r0)^2`, no factor 1/2.
//!
//! Local DOF order: `[x_i, y_i, z_i, x_j, y_j, z_j]`.
//!
//! Degenerate guard (as the thesis and LAMMPS): at `r = 0` the spring exerts no
//! force. The energy there is `ks r0^2`; the Hessian we return there is the one
//! of the regular part `ks r^2` of `(r - r0)^2 = r^2 - 2 r r0 + r0^2`, i.e.
//! `2 ks [I, -I; -I, I]` — finite and positive semi-definite. The cone term
//! `-2 ks r0 r` has no Hessian at `r = 0`; its sub-gradient there contains 0,
//! which is the zero force of the guard.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use num_dual::DualNum;

/// Local gradient of one bond (6 entries, node-major).
pub type BondGradient = SVector<f64, 6>;
/// Local Hessian of one bond (6 x 6).
pub type BondHessian = SMatrix<f64, 6, 6>;

/// Spring constant of a bond type from the legacy parameter `S` (2-D Young's modulus):
/// `ks = S sqrt(3)/4` (thesis Appendix B, Seung–Nelson network).
pub fn spring_constant(s: f64) -> f64 {
    s * 3f64.sqrt() / 4.0
}

/// Energy `ks (r - r0)^2` of a bond between `xi` and `xj`.
#[inline]
pub fn energy(xi: &Vector3<f64>, xj: &Vector3<f64>, ks: f64, r0: f64) -> f64 {
    let dr = (xi - xj).norm() - r0;
    ks * dr * dr
}

/// Energy and local gradient. At `r = 0` the gradient is zero (see module docs).
#[inline]
pub fn energy_gradient(
    xi: &Vector3<f64>,
    xj: &Vector3<f64>,
    ks: f64,
    r0: f64,
) -> (f64, BondGradient) {
    let del = xi - xj;
    let r = del.norm();
    let dr = r - r0;
    let mut g = BondGradient::zeros();
    if r > 0.0 {
        let f = 2.0 * ks * dr / r;
        for k in 0..3 {
            g[k] = f * del[k];
            g[3 + k] = -f * del[k];
        }
    }
    (ks * dr * dr, g)
}

/// Energy, gradient and exact Hessian in closed form:
/// `H_ii = 2 ks [(1 - r0/r) I + (r0/r) n n^T]`, `H_ij = -H_ii`, `n = (xi - xj)/r`.
#[inline]
pub fn energy_gradient_hessian(
    xi: &Vector3<f64>,
    xj: &Vector3<f64>,
    ks: f64,
    r0: f64,
) -> (f64, BondGradient, BondHessian) {
    let (e, g) = energy_gradient(xi, xj, ks, r0);
    let del = xi - xj;
    let r = del.norm();
    let block = if r > 0.0 {
        let n = del / r;
        (Matrix3::identity() * (1.0 - r0 / r) + n * n.transpose() * (r0 / r)) * (2.0 * ks)
    } else {
        Matrix3::identity() * (2.0 * ks)
    };
    (e, g, assemble_two_node_hessian(&block))
}

/// `[B, -B; -B, B]` from the 3 x 3 block `B`.
fn assemble_two_node_hessian(block: &Matrix3<f64>) -> BondHessian {
    let mut h = BondHessian::zeros();
    h.fixed_view_mut::<3, 3>(0, 0).copy_from(block);
    h.fixed_view_mut::<3, 3>(3, 3).copy_from(block);
    h.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-block));
    h.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-block));
    h
}

/// The energy as a function of the 6 local coordinates, generic over dual numbers.
///
/// At `r = 0` it returns the guarded regular part `ks (r^2 + r0^2)` so that
/// hyper-dual derivatives match [`energy_gradient_hessian`] there too.
pub fn energy_generic<T: DualNum<Primitive = f64>>(x: &[T; 6], ks: f64, r0: f64) -> T {
    let dx = x[0].clone() - x[3].clone();
    let dy = x[1].clone() - x[4].clone();
    let dz = x[2].clone() - x[5].clone();
    let rsq = dx.clone() * dx + dy.clone() * dy + dz.clone() * dz;
    if rsq.re() > 0.0 {
        let dr = rsq.sqrt() - r0;
        dr.clone() * dr * ks
    } else {
        (rsq + r0 * r0) * ks
    }
}

/// Energy, gradient and Hessian by hyper-dual numbers (`num-dual`): the reference
/// against which [`energy_gradient_hessian`] is tested.
pub fn energy_gradient_hessian_dual(
    xi: &Vector3<f64>,
    xj: &Vector3<f64>,
    ks: f64,
    r0: f64,
) -> (f64, BondGradient, BondHessian) {
    let flat = BondGradient::new(xi[0], xi[1], xi[2], xj[0], xj[1], xj[2]);
    num_dual::hessian(
        |v: SVector<num_dual::Dual2SVec64<6>, 6>| {
            let arr: [num_dual::Dual2SVec64<6>; 6] = std::array::from_fn(|i| v[i]);
            energy_generic(&arr, ks, r0)
        },
        &flat,
    )
}

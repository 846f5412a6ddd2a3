//! Small vector helpers generic over `num_dual::DualNum`, and rest-geometry checks.

use crate::error::{DsmError, Result};
use nalgebra::SVector;
use nalgebra::Vector3;
use num_dual::{gradient, hessian, Dual2SVec64, DualNum, DualSVec64};

/// `p[3 i + d] - p[3 j + d]` for local nodes `i`, `j`.
#[inline]
pub(crate) fn sub<T: DualNum<Primitive = f64>, const N: usize>(
    p: &[T; N],
    i: usize,
    j: usize,
) -> [T; 3] {
    std::array::from_fn(|d| p[3 * i + d].clone() - p[3 * j + d].clone())
}

/// Cross product.
#[inline]
pub(crate) fn cross<T: DualNum<Primitive = f64>>(u: &[T; 3], v: &[T; 3]) -> [T; 3] {
    [
        u[1].clone() * v[2].clone() - u[2].clone() * v[1].clone(),
        u[2].clone() * v[0].clone() - u[0].clone() * v[2].clone(),
        u[0].clone() * v[1].clone() - u[1].clone() * v[0].clone(),
    ]
}

/// Dot product.
#[inline]
pub(crate) fn dot<T: DualNum<Primitive = f64>>(u: &[T; 3], v: &[T; 3]) -> T {
    u[0].clone() * v[0].clone() + u[1].clone() * v[1].clone() + u[2].clone() * v[2].clone()
}

/// Area of the rest triangle `(a, b, c)`; fails naming the 1-based triangle
/// `t + 1` when the area is zero or negligible (`< 1e-12 × longest edge²`).
pub fn rest_area(t: usize, a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> Result<f64> {
    let area = 0.5 * (b - a).cross(&(c - a)).norm();
    let l2 = (b - a)
        .norm_squared()
        .max((c - b).norm_squared())
        .max((a - c).norm_squared());
    if !area.is_finite() || area <= 1e-12 * l2 {
        return Err(DsmError::invalid(format!(
            "triangle {} has zero rest area (degenerate rest triangle)",
            t + 1
        )));
    }
    Ok(area)
}

/// Gathers the local coordinates of `nodes` from the global vector (node-major).
pub fn gather<const N: usize>(x: &[f64], nodes: &[usize]) -> [f64; N] {
    std::array::from_fn(|k| x[3 * nodes[k / 3] + k % 3])
}

/// Energy, gradient and Hessian (column-major into `g`, `h`) of an `N`-dof element
/// energy by hyper-dual numbers: one evaluation of `f` for all entries.
pub fn dual_hessian<const N: usize>(
    x: &[f64; N],
    f: impl Fn(&[Dual2SVec64<N>; N]) -> Dual2SVec64<N>,
    g: &mut [f64],
    h: &mut [f64],
) -> f64 {
    let flat = SVector::<f64, N>::from_column_slice(x);
    let (e, gr, hs) = hessian(
        |v: SVector<Dual2SVec64<N>, N>| {
            let arr: [Dual2SVec64<N>; N] = std::array::from_fn(|i| v[i]);
            f(&arr)
        },
        &flat,
    );
    g.copy_from_slice(gr.as_slice());
    h.copy_from_slice(hs.as_slice());
    e
}

/// Energy and gradient of an `N`-dof element energy by dual numbers (one evaluation).
pub fn dual_gradient<const N: usize>(
    x: &[f64; N],
    f: impl Fn(&[DualSVec64<N>; N]) -> DualSVec64<N>,
    g: &mut [f64],
) -> f64 {
    let flat = SVector::<f64, N>::from_column_slice(x);
    let (e, gr) = gradient(
        |v: SVector<DualSVec64<N>, N>| {
            let arr: [DualSVec64<N>; N] = std::array::from_fn(|i| v[i]);
            f(&arr)
        },
        &flat,
    );
    g.copy_from_slice(gr.as_slice());
    e
}

/// Koiter density `alpha (tr k)² + beta tr(k²)` of `[k11, k12, k22]`, generic.
#[inline]
pub fn bending_density<T: DualNum<Primitive = f64>>(k: &[T; 3], alpha: f64, beta: f64) -> T {
    let tr = k[0].clone() + k[2].clone();
    tr.clone() * tr * alpha
        + (k[0].clone() * k[0].clone()
            + k[1].clone() * k[1].clone() * 2.0
            + k[2].clone() * k[2].clone())
            * beta
}

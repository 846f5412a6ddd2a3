//! Small vector helpers generic over `num_dual::DualNum`, and rest-geometry checks.

use crate::error::{DsmError, Result};
use nalgebra::Vector3;
use num_dual::DualNum;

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

pub use crate::element::{dual_gradient, dual_hessian, gather};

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

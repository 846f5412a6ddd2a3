//! Central finite differences of a gradient: the one implementation behind
//! the legacy `comphdiff` ([`crate::Model::hessian_central_difference`]) and
//! the default Hessian-vector product and Hessian of an
//! [`crate::solve::Objective`].

use crate::error::{DsmError, Result};

/// `out = (g(x + h v) − g(x − h v)) / (2 h)`, the central difference of the
/// gradient `grad` along `v` (second-order accurate in `h`). `grad(x, g)`
/// writes the gradient at `x` into `g` (length `x.len()`).
pub fn gradient_difference(
    x: &[f64],
    v: &[f64],
    h: f64,
    mut grad: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
    out: &mut [f64],
) -> Result<()> {
    let n = x.len();
    let xp: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + h * b).collect();
    let xm: Vec<f64> = x.iter().zip(v).map(|(a, b)| a - h * b).collect();
    let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
    grad(&xp, &mut gp)?;
    grad(&xm, &mut gm)?;
    for i in 0..n {
        out[i] = (gp[i] - gm[i]) / (2.0 * h);
    }
    Ok(())
}

/// The dense `n x n` (column-major) matrix whose column `i` is the central
/// difference of `grad` along unit vector `e_i` with step `eps`, not
/// symmetrised (the thesis's `comphdiff`). Rejects a step that is not
/// positive and finite, or so small that `x_i ± eps == x_i` for some `i`
/// (the difference would be meaningless: zero or rounding noise).
pub fn hessian_columns(
    x: &[f64],
    eps: f64,
    mut grad: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<Vec<f64>> {
    if !(eps > 0.0 && eps.is_finite()) {
        return Err(DsmError::invalid(format!(
            "eps = {eps} must be positive and finite"
        )));
    }
    if let Some(i) = x.iter().position(|&xi| xi + eps == xi || xi - eps == xi) {
        return Err(DsmError::invalid(format!(
            "eps = {eps:e} is below the rounding of x[{i}] = {:e}: x ± eps == x",
            x[i]
        )));
    }
    let n = x.len();
    let len = n
        .checked_mul(n)
        .ok_or_else(|| DsmError::shape(format!("a dense {n} x {n} matrix overflows")))?;
    let mut dense = crate::error::try_vec("the finite-difference Hessian", len, 0.0)?;
    let mut e = vec![0.0; n];
    for i in 0..n {
        e[i] = 1.0;
        gradient_difference(x, &e, eps, &mut grad, &mut dense[n * i..n * (i + 1)])?;
        e[i] = 0.0;
    }
    Ok(dense)
}

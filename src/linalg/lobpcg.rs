//! Preconditioned lowest eigenpair by LOBPCG (Knyazev, SIAM J. Sci. Comput.
//! 23, 517 (2001)) with block size one: Rayleigh–Ritz on `[x, T r, p]` (the
//! iterate, its preconditioned residual and the previous direction), one
//! product `A v` per iteration. With `T ≈ (A + σI)⁻¹` it converges in a few
//! iterations where Lanczos on a stiff operator needs hundreds. Deflation as
//! in [`super::lanczos::lowest_pairs_deflated`]: everything is kept
//! orthogonal to the given vectors, so successive calls count a degenerate
//! cluster.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::lanczos::{default_start, LanczosOptions, LowestPairs, RitzPair};
use super::precond::Preconditioner;
use crate::error::{check_finite, DsmError, Result, Status};
use crate::solve::dot;

fn orthogonalise(w: &mut [f64], basis: &[Vec<f64>]) {
    for _ in 0..2 {
        for q in basis {
            let c = dot(w, q);
            w.iter_mut().zip(q).for_each(|(a, b)| *a -= c * b);
        }
    }
}

/// Orthonormalises `v` against `basis` (two Gram–Schmidt passes) and appends
/// it with its image `A v`: updated from `av` (the image of the given `v`)
/// by the same combination, or computed by `apply` when `av` is `None`.
/// Returns false (nothing appended) when `v` lies in the span of `basis`.
fn push_orthonormal(
    basis: &mut Vec<Vec<f64>>,
    images: &mut Vec<Vec<f64>>,
    mut v: Vec<f64>,
    av: Option<Vec<f64>>,
    apply: &mut impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<bool> {
    let n0 = dot(&v, &v).sqrt();
    let m = basis.len();
    let mut coef = Vec::with_capacity(2 * m);
    for _ in 0..2 {
        for q in basis.iter() {
            let c = dot(&v, q);
            v.iter_mut().zip(q).for_each(|(a, b)| *a -= c * b);
            coef.push(c);
        }
    }
    let nv = dot(&v, &v).sqrt();
    if !(nv > 1e-10 * n0.max(f64::MIN_POSITIVE)) || !(nv > 0.0) {
        return Ok(false);
    }
    v.iter_mut().for_each(|a| *a /= nv);
    let av = match av {
        Some(mut av) => {
            // A v' = (A v − Σ c_i A q_i) / |·|, with the coefficients of both passes
            for (k, c) in coef.iter().enumerate() {
                av.iter_mut()
                    .zip(&images[k % m])
                    .for_each(|(a, b)| *a -= c * b);
            }
            av.iter_mut().for_each(|a| *a /= nv);
            av
        }
        None => {
            let mut out = vec![0.0; v.len()];
            apply(&v, &mut out)?;
            check_finite("LOBPCG product", &out)?;
            out
        }
    };
    basis.push(v);
    images.push(av);
    Ok(true)
}

/// The lowest eigenpair of the symmetric operator `apply` on the orthogonal
/// complement of the orthonormal `deflate`, by LOBPCG preconditioned with
/// `precond`, from `start` (`None` or zero: a generic vector). Uses
/// `opt.max_steps` (products), `opt.min_steps`, `opt.rel_residual` and
/// `opt.abs_residual` (relative to `precond.scale()`) as [`super::lanczos`]
/// does; `wanted`, `vectors` and `value_tol` are ignored (one pair).
pub fn lowest_pair_preconditioned(
    n: usize,
    start: Option<&[f64]>,
    deflate: &[Vec<f64>],
    opt: &LanczosOptions,
    precond: &dyn Preconditioner,
    mut apply: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<LowestPairs> {
    if n == 0 || opt.max_steps == 0 {
        return Err(DsmError::invalid(
            "LOBPCG needs a dimension n >= 1 and max_steps >= 1",
        ));
    }
    if deflate.iter().any(|u| u.len() != n) || deflate.len() >= n {
        return Err(DsmError::shape(format!(
            "LOBPCG: {} deflation vectors for dimension {n} (each of length n, fewer than n)",
            deflate.len()
        )));
    }
    let scale = precond.scale().abs().max(f64::MIN_POSITIVE);
    let mut x = match start {
        Some(s) if s.len() != n => {
            return Err(DsmError::shape(format!(
                "LOBPCG start vector has {} entries, the operator {n}",
                s.len()
            )))
        }
        Some(s) => {
            check_finite("LOBPCG start vector", s)?;
            s.to_vec()
        }
        None => default_start(n, 0),
    };
    orthogonalise(&mut x, deflate);
    let mut k = 0;
    while !(dot(&x, &x).sqrt() > 1e-8) && k < 8 {
        k += 1;
        x = default_start(n, k);
        orthogonalise(&mut x, deflate);
    }
    let nx = dot(&x, &x).sqrt();
    if !(nx > 1e-8) {
        return Err(DsmError::new(
            Status::NumericalFailure,
            "LOBPCG: no start vector orthogonal to the deflated ones found",
        ));
    }
    x.iter_mut().for_each(|a| *a /= nx);
    let mut ax = vec![0.0; n];
    apply(&x, &mut ax)?;
    check_finite("LOBPCG product", &ax)?;
    let mut products = 1;
    let mut theta = dot(&x, &ax);
    let mut p: Option<(Vec<f64>, Vec<f64>)> = None;
    let mut w = vec![0.0; n];
    loop {
        let mut r: Vec<f64> = ax.iter().zip(&x).map(|(a, b)| a - theta * b).collect();
        orthogonalise(&mut r, deflate);
        let res = dot(&r, &r).sqrt();
        let resolved = res <= (opt.rel_residual * theta.abs()).max(opt.abs_residual * scale);
        if (resolved && products >= opt.min_steps.max(1)) || products >= opt.max_steps {
            return Ok(LowestPairs {
                pairs: vec![RitzPair {
                    value: theta,
                    vector: x,
                    residual: res,
                }],
                values: vec![theta],
                products,
                resolved,
                norm: scale,
            });
        }
        precond.apply(&r, &mut w)?;
        check_finite("preconditioned residual", &w)?;
        orthogonalise(&mut w, deflate);
        // basis [x, w, p], orthonormalised with its images kept in step
        let mut basis = vec![x.clone()];
        let mut images = vec![ax.clone()];
        if push_orthonormal(&mut basis, &mut images, w.clone(), None, &mut apply)? {
            products += 1;
        }
        if let Some((pv, ap)) = p.take() {
            push_orthonormal(&mut basis, &mut images, pv, Some(ap), &mut apply)?;
        }
        let m = basis.len();
        if m == 1 {
            // the preconditioned residual lies in the span of x: converged as far as it goes
            return Ok(LowestPairs {
                pairs: vec![RitzPair {
                    value: theta,
                    vector: x,
                    residual: res,
                }],
                values: vec![theta],
                products,
                resolved,
                norm: scale,
            });
        }
        let g = faer::Mat::<f64>::from_fn(m, m, |i, j| {
            0.5 * (dot(&basis[i], &images[j]) + dot(&basis[j], &images[i]))
        });
        let evd = g.self_adjoint_eigen(faer::Side::Lower).map_err(|e| {
            DsmError::new(
                Status::NumericalFailure,
                format!("LOBPCG Rayleigh–Ritz failed: {e:?}"),
            )
        })?;
        let (vals, u) = (evd.S().column_vector(), evd.U());
        let lowest = (0..m)
            .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
            .expect("m >= 1");
        let c: Vec<f64> = (0..m).map(|i| u[(i, lowest)]).collect();
        let mut xn = vec![0.0; n];
        let mut axn = vec![0.0; n];
        let mut pn = vec![0.0; n];
        let mut apn = vec![0.0; n];
        for i in 0..m {
            xn.iter_mut()
                .zip(&basis[i])
                .for_each(|(a, b)| *a += c[i] * b);
            axn.iter_mut()
                .zip(&images[i])
                .for_each(|(a, b)| *a += c[i] * b);
            if i > 0 {
                pn.iter_mut()
                    .zip(&basis[i])
                    .for_each(|(a, b)| *a += c[i] * b);
                apn.iter_mut()
                    .zip(&images[i])
                    .for_each(|(a, b)| *a += c[i] * b);
            }
        }
        let nx = dot(&xn, &xn).sqrt();
        xn.iter_mut().for_each(|a| *a /= nx);
        axn.iter_mut().for_each(|a| *a /= nx);
        x = xn;
        ax = axn;
        theta = dot(&x, &ax);
        p = Some((pn, apn));
    }
}

#[cfg(test)]
mod tests {
    //! Oracle: the chosen spectrum of `Q diag(λ) Qᵀ` (random orthogonal `Q`).
    use super::*;
    use crate::linalg::lanczos::{lowest_pairs, LanczosOptions};
    use crate::mesh::XorShift;
    use nalgebra::{DMatrix, DVector};

    struct Dense(DMatrix<f64>);

    impl Preconditioner for Dense {
        fn apply(&self, r: &[f64], out: &mut [f64]) -> Result<()> {
            out.copy_from_slice((&self.0 * DVector::from_column_slice(r)).as_slice());
            Ok(())
        }
        fn scale(&self) -> f64 {
            1e6
        }
    }

    /// A stiff spectrum (condition 10⁶) with one negative value: plain
    /// Lanczos does not resolve the lowest pair in 30 products, LOBPCG
    /// preconditioned with `(A + σI)⁻¹` (σ = 2) does in a few, to rounding;
    /// with the lowest deflated it finds the second.
    #[test]
    fn preconditioned_lowest_pair_of_a_stiff_operator() {
        let n = 60;
        let mut rng = XorShift::new(3);
        let lambda: Vec<f64> = (0..n)
            .map(|i| match i {
                0 => -1.0,
                1 => 0.5,
                _ => 10f64.powf(6.0 * rng.next_f64()),
            })
            .collect();
        let q = DMatrix::from_fn(n, n, |_, _| rng.next_f64() - 0.5).qr().q();
        let a = &q * DMatrix::from_diagonal(&DVector::from_column_slice(&lambda)) * q.transpose();
        let shifted: Vec<f64> = lambda.iter().map(|l| 1.0 / (l + 2.0)).collect();
        let t = Dense(&q * DMatrix::from_diagonal(&DVector::from_vec(shifted)) * q.transpose());
        let apply = |v: &[f64], out: &mut [f64]| {
            out.copy_from_slice((&a * DVector::from_column_slice(v)).as_slice());
            Ok(())
        };
        let opt = LanczosOptions {
            max_steps: 30,
            rel_residual: 1e-10,
            ..Default::default()
        };
        let plain = lowest_pairs(n, None, &opt, apply).unwrap();
        assert!(!plain.resolved);
        let r = lowest_pair_preconditioned(n, None, &[], &opt, &t, apply).unwrap();
        assert!(r.resolved && r.products < 20, "{} products", r.products);
        assert!((r.pairs[0].value + 1.0).abs() < 1e-9, "{:?}", r.values);
        let d = vec![r.pairs[0].vector.clone()];
        let r2 = lowest_pair_preconditioned(n, None, &d, &opt, &t, apply).unwrap();
        assert!((r2.pairs[0].value - 0.5).abs() < 1e-9, "{:?}", r2.values);
        assert!(dot(&r2.pairs[0].vector, &d[0]).abs() < 1e-10);
        assert!(lowest_pair_preconditioned(n, Some(&[1.0]), &[], &opt, &t, apply).is_err());
    }
}

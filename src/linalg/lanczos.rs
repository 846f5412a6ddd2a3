//! Lanczos iteration with full reorthogonalisation for the lowest eigenpairs
//! of a symmetric operator `A` known only through its products `v ↦ A v`
//! (matrix-free: for a Hessian, one Hessian-vector product per step and no
//! assembled matrix), the lowest-mode search of eOn (Olsen, Kroes, Henkelman,
//! Arnaldsson & Jónsson, J. Chem. Phys. 121, 9776 (2004)).
//!
//! After `m` steps the Ritz pairs `(θ_i, y_i = Q s_i)` of the tridiagonal
//! `T_m = Qᵀ A Q` approximate the extreme eigenpairs of `A`, the lowest from
//! above (Cauchy interlacing: `θ_k ≥ λ_k`). With full reorthogonalisation
//! the residual of each pair is `‖A y_i − θ_i y_i‖ = β_m |s_{m,i}|` (up to
//! rounding), so it costs no extra product, and some eigenvalue of `A` lies
//! within it of `θ_i`. A pair is *resolved* when its residual is at most
//! `max(rel_residual |θ|, abs_residual ‖A‖)`, `‖A‖` estimated by the largest
//! `|θ|`. In a dense cluster of eigenvalues every vector of the cluster has
//! a residual of the order of the cluster's width, so the values resolve
//! long before the individual vectors do.
//!
//! When the Krylov space becomes invariant (`β ≈ 0`) before the wanted
//! pairs are resolved, the iteration goes on from a new deterministic vector
//! orthogonal to the basis (`T` gets a zero off-diagonal entry), so an
//! eigenvalue that the start vector does not see is still found.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use faer::Side;

use crate::error::{check_finite, DsmError, Result, Status};
use crate::solve::{dot, Objective};

/// Options of [`lowest_pairs`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LanczosOptions {
    /// Largest number of products (Krylov dimension), at least 1; capped at
    /// the dimension `n`. Default 40.
    pub max_steps: usize,
    /// Fewest products before the iteration may stop (a Ritz value after one
    /// or two steps is a Rayleigh quotient, not yet an extreme eigenvalue);
    /// capped at `n`. Default 3.
    pub min_steps: usize,
    /// Number of lowest Ritz pairs that must be resolved, at least 1. Default 1.
    pub wanted: usize,
    /// Number of lowest Ritz pairs returned with their vectors (at least
    /// `wanted`). Default 1.
    pub vectors: usize,
    /// Relative residual that resolves a pair (see the module doc). Default `1e-3`.
    pub rel_residual: f64,
    /// Residual relative to `‖A‖` that resolves a pair near zero. Default `1e-10`.
    pub abs_residual: f64,
    /// Also stop once the lowest Ritz value changes by at most
    /// `value_tol |θ|` over one step (eOn's criterion; the pairs may then be
    /// unresolved). `0` turns it off. Default 0.
    pub value_tol: f64,
}

impl Default for LanczosOptions {
    fn default() -> Self {
        Self {
            max_steps: 40,
            min_steps: 3,
            wanted: 1,
            vectors: 1,
            rel_residual: 1e-3,
            abs_residual: 1e-10,
            value_tol: 0.0,
        }
    }
}

/// One Ritz pair: `value` (θ), unit `vector` (length `n`) and its residual
/// `‖A y − θ y‖` (estimate `β_m |s_m|`).
#[derive(Clone, Debug, PartialEq)]
pub struct RitzPair {
    /// Ritz value θ.
    pub value: f64,
    /// Unit Ritz vector.
    pub vector: Vec<f64>,
    /// Residual norm `‖A y − θ y‖`.
    pub residual: f64,
}

/// Outcome of [`lowest_pairs`].
#[derive(Clone, Debug, PartialEq)]
pub struct LowestPairs {
    /// The lowest `min(vectors, steps)` Ritz pairs, ascending.
    pub pairs: Vec<RitzPair>,
    /// All Ritz values after the last step, ascending.
    pub values: Vec<f64>,
    /// Products `A v` applied.
    pub products: usize,
    /// True when the `wanted` lowest pairs are resolved.
    pub resolved: bool,
    /// Estimate of `‖A‖`: the largest `|θ|`.
    pub norm: f64,
}

/// A deterministic, non-special unit vector of length `n` (a golden-ratio
/// sequence shifted by `k`), used as default start and for restarts.
pub fn default_start(n: usize, k: usize) -> Vec<f64> {
    let shift = (k as f64 * std::f64::consts::SQRT_2).fract();
    let mut v: Vec<f64> = (0..n)
        .map(|i| ((i as f64 + 1.0) * 0.618_033_988_749_895 + shift).fract() - 0.5)
        .collect();
    let nv = dot(&v, &v).sqrt();
    if nv > 0.0 {
        v.iter_mut().for_each(|a| *a /= nv);
    }
    v
}

fn check_options(n: usize, opt: &LanczosOptions) -> Result<()> {
    if n == 0 {
        return Err(DsmError::invalid("Lanczos needs a dimension n >= 1"));
    }
    let ok = |v: f64| v >= 0.0 && v.is_finite();
    if opt.max_steps == 0
        || opt.wanted == 0
        || !ok(opt.rel_residual)
        || !ok(opt.abs_residual)
        || !ok(opt.value_tol)
    {
        return Err(DsmError::invalid(format!(
            "Lanczos needs max_steps >= 1, wanted >= 1 and finite tolerances >= 0 (got {opt:?})"
        )));
    }
    Ok(())
}

/// Removes from `w` its components along the orthonormal `basis` (twice:
/// classical Gram–Schmidt with one reorthogonalisation).
fn orthogonalise(w: &mut [f64], basis: &[Vec<f64>]) {
    for _ in 0..2 {
        for q in basis {
            let c = dot(w, q);
            w.iter_mut().zip(q).for_each(|(a, b)| *a -= c * b);
        }
    }
}

/// Eigen-decomposition of the symmetric tridiagonal matrix with diagonal
/// `alpha` and off-diagonal `beta` (`beta.len() == alpha.len() - 1`):
/// values ascending and the column-major eigenvector matrix (`m × m`).
fn tridiagonal_eigen(alpha: &[f64], beta: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let m = alpha.len();
    let t = super::tridiagonal(alpha, beta, m);
    let evd = t.self_adjoint_eigen(Side::Lower).map_err(|e| {
        DsmError::new(
            Status::NumericalFailure,
            format!("tridiagonal eigen-decomposition failed: {e:?}"),
        )
    })?;
    let (vals, u) = (evd.S().column_vector(), evd.U());
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
    let values = order.iter().map(|&c| vals[c]).collect();
    let mut s = vec![0.0; m * m];
    for (k, &c) in order.iter().enumerate() {
        for r in 0..m {
            s[r + m * k] = u[(r, c)];
        }
    }
    Ok((values, s))
}

/// The lowest eigenpairs of the symmetric `n × n` operator `apply`
/// (`apply(v, out)` writes `A v`), by Lanczos from `start` (any nonzero
/// vector of length `n`; `None` or zero: [`default_start`]). Stops when the
/// `wanted` lowest pairs are resolved, on `value_tol`, or after `max_steps`
/// products; see the module doc. Errors on bad options, a start of the
/// wrong length or not finite, a non-finite product, or an error of `apply`.
pub fn lowest_pairs(
    n: usize,
    start: Option<&[f64]>,
    opt: &LanczosOptions,
    apply: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<LowestPairs> {
    lowest_pairs_deflated(n, start, &[], opt, apply)
}

/// [`lowest_pairs`] of the operator restricted to the orthogonal complement
/// of the orthonormal vectors `deflate` (`P A P` with `P = I − Σ u uᵀ`):
/// the start, every restart and every product are orthogonalised against
/// them. Successive calls, each deflating the pairs found before, find the
/// eigenvalues of a degenerate cluster one by one, which a single Krylov
/// sequence cannot (it holds one vector of each eigenspace).
pub fn lowest_pairs_deflated(
    n: usize,
    start: Option<&[f64]>,
    deflate: &[Vec<f64>],
    opt: &LanczosOptions,
    mut apply: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<LowestPairs> {
    check_options(n, opt)?;
    if deflate.iter().any(|u| u.len() != n) || deflate.len() >= n {
        return Err(DsmError::shape(format!(
            "Lanczos: {} deflation vectors for dimension {n} (each of length n, fewer than n)",
            deflate.len()
        )));
    }
    let mut v = match start {
        Some(s) => {
            if s.len() != n {
                return Err(DsmError::shape(format!(
                    "Lanczos start vector has {} entries, the operator {n}",
                    s.len()
                )));
            }
            check_finite("Lanczos start vector", s)?;
            s.to_vec()
        }
        None => default_start(n, 0),
    };
    orthogonalise(&mut v, deflate);
    let mut nv = dot(&v, &v).sqrt();
    let mut k = 0;
    while !(nv > 1e-8) && k < 8 {
        k += 1;
        v = default_start(n, k);
        orthogonalise(&mut v, deflate);
        nv = dot(&v, &v).sqrt();
    }
    if !(nv > 1e-8) {
        return Err(DsmError::new(
            Status::NumericalFailure,
            "Lanczos: no start vector orthogonal to the deflated ones found",
        ));
    }
    v.iter_mut().for_each(|a| *a /= nv);
    let n_free = n - deflate.len();
    let max_steps = opt.max_steps.min(n_free);
    let min_steps = opt.min_steps.clamp(1, max_steps);
    let wanted = opt.wanted.min(n_free);
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(max_steps);
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut w = vec![0.0; n];
    let mut restarts = 0;
    let mut last_lowest: Option<f64> = None;
    loop {
        q.push(v.clone());
        apply(&v, &mut w)?;
        check_finite("Lanczos product A v", &w)?;
        let a = dot(&w, &v);
        alpha.push(a);
        // deflated directions once more after the basis: a small β would
        // magnify their rounding-level remains, and Lanczos amplifies them
        orthogonalise(&mut w, deflate);
        orthogonalise(&mut w, &q);
        orthogonalise(&mut w, deflate);
        let b = dot(&w, &w).sqrt();
        let m = alpha.len();
        let (values, s) = tridiagonal_eigen(&alpha, &beta)?;
        let norm = values.iter().fold(0.0f64, |acc, t| acc.max(t.abs()));
        let residual = |i: usize| b * s[(m - 1) + m * i].abs();
        let resolved = |i: usize| {
            residual(i) <= (opt.rel_residual * values[i].abs()).max(opt.abs_residual * norm)
        };
        let all_resolved = m >= wanted && (0..wanted).all(resolved);
        let settled = opt.value_tol > 0.0
            && last_lowest
                .is_some_and(|p| (values[0] - p).abs() <= opt.value_tol * values[0].abs());
        last_lowest = Some(values[0]);
        let invariant = !(b > 1e-12 * norm.max(f64::MIN_POSITIVE));
        let done = m >= max_steps || (m >= min_steps && (all_resolved || settled));
        if done || (invariant && m >= n_free) {
            let keep = opt.vectors.max(wanted).min(m);
            let pairs = (0..keep)
                .map(|i| {
                    let mut y = vec![0.0; n];
                    for (j, qj) in q.iter().enumerate() {
                        let c = s[j + m * i];
                        y.iter_mut().zip(qj).for_each(|(yi, qv)| *yi += c * qv);
                    }
                    let ny = dot(&y, &y).sqrt().max(f64::MIN_POSITIVE);
                    y.iter_mut().for_each(|a| *a /= ny);
                    RitzPair {
                        value: values[i],
                        vector: y,
                        residual: residual(i),
                    }
                })
                .collect();
            return Ok(LowestPairs {
                pairs,
                resolved: all_resolved,
                norm,
                products: m,
                values,
            });
        }
        if invariant {
            // the Krylov space is invariant: go on from a fresh vector
            // orthogonal to it (zero coupling in T)
            let mut fresh = None;
            while fresh.is_none() && restarts < 8 {
                restarts += 1;
                let mut r = default_start(n, restarts);
                orthogonalise(&mut r, deflate);
                orthogonalise(&mut r, &q);
                let nr = dot(&r, &r).sqrt();
                if nr > 1e-8 {
                    r.iter_mut().for_each(|a| *a /= nr);
                    fresh = Some(r);
                }
            }
            let Some(r) = fresh else {
                return Err(DsmError::new(
                    Status::NumericalFailure,
                    "Lanczos: no vector orthogonal to the Krylov basis found",
                ));
            };
            beta.push(0.0);
            v = r;
        } else {
            beta.push(b);
            v = w.iter().map(|a| a / b).collect();
        }
    }
}

/// The lowest Hessian eigenpairs of `obj` at `x` by [`lowest_pairs`] on
/// Hessian-vector products ([`Objective::hvp`]; no Hessian is assembled).
pub fn hessian_lowest_pairs(
    obj: &dyn Objective,
    x: &[f64],
    start: Option<&[f64]>,
    opt: &LanczosOptions,
) -> Result<LowestPairs> {
    crate::solve::check_start(obj, x)?;
    lowest_pairs(obj.dim(), start, opt, |v, out| obj.hvp(x, v, out))
}

#[cfg(test)]
mod tests {
    //! Oracle: a dense symmetric eigen-decomposition (nalgebra) of matrices
    //! built as `Q diag(λ) Qᵀ` with a random orthogonal `Q` and a chosen
    //! spectrum `λ` (so the exact eigenvalues are known twice).
    use super::*;
    use crate::mesh::XorShift;
    use nalgebra::{DMatrix, DVector};

    fn random_orthogonal(n: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = XorShift::new(seed);
        let a = DMatrix::from_fn(n, n, |_, _| rng.next_f64() - 0.5);
        a.qr().q()
    }

    fn matrix_with_spectrum(lambda: &[f64], seed: u64) -> DMatrix<f64> {
        let n = lambda.len();
        let q = random_orthogonal(n, seed);
        &q * DMatrix::from_diagonal(&DVector::from_column_slice(lambda)) * q.transpose()
    }

    fn apply(a: &DMatrix<f64>) -> impl FnMut(&[f64], &mut [f64]) -> Result<()> + '_ {
        move |v, out| {
            let y = a * DVector::from_column_slice(v);
            out.copy_from_slice(y.as_slice());
            Ok(())
        }
    }

    #[test]
    fn lowest_pairs_match_a_dense_decomposition_with_a_dense_cluster() {
        // one negative eigenvalue below a dense cluster of 39 values in [8, 8.08]
        let n = 40;
        let mut lambda: Vec<f64> = (0..n).map(|i| 8.0 + 0.002 * i as f64).collect();
        lambda[17] = -4.0;
        let a = matrix_with_spectrum(&lambda, 7);
        let mut exact: Vec<f64> = a
            .clone()
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .copied()
            .collect();
        exact.sort_by(|x, y| x.total_cmp(y));
        let opt = LanczosOptions {
            wanted: 2,
            vectors: 2,
            rel_residual: 1e-2,
            ..Default::default()
        };
        let r = lowest_pairs(n, None, &opt, apply(&a)).unwrap();
        assert!(r.resolved, "{r:?}");
        // Temple's bound: 0 <= θ − λ_1 <= r² / (λ_2 − θ)
        let (t0, r0) = (r.pairs[0].value, r.pairs[0].residual);
        assert!(t0 >= exact[0] - 1e-12, "{:?}", r.values);
        assert!(
            t0 - exact[0] <= r0 * r0 / (exact[1] - t0) + 1e-12,
            "{:?}",
            r.values
        );
        // the second lies in the cluster: within its residual of an eigenvalue
        let t = r.pairs[1].value;
        assert!(t >= exact[1] - 1e-12 && t <= exact[n - 1] + 1e-12);
        assert!(r.pairs[1].residual <= 1e-2 * t.abs());
        // the reported residuals are the true ones
        for p in &r.pairs {
            let y = DVector::from_column_slice(&p.vector);
            let res = (&a * &y - p.value * &y).norm();
            assert!(
                (res - p.residual).abs() < 1e-8 * (1.0 + res),
                "{res} vs {}",
                p.residual
            );
        }
        // far fewer products than n for the isolated lowest value
        assert!(r.products < n, "{} products", r.products);
        // a tight tolerance gives the lowest value to rounding
        let tight = LanczosOptions {
            rel_residual: 1e-10,
            ..opt
        };
        let r = lowest_pairs(n, None, &tight, apply(&a)).unwrap();
        assert!(
            (r.pairs[0].value - exact[0]).abs() < 1e-10,
            "{:?}",
            r.values
        );
    }

    #[test]
    fn a_start_on_an_eigenvector_restarts_and_finds_the_lowest() {
        // diagonal operator, start = an eigenvector of the largest value:
        // the Krylov space is invariant after one step
        let d = [3.0, -1.0, 2.0, 5.0, 0.5];
        let mut e = vec![0.0; 5];
        e[3] = 1.0;
        let opt = LanczosOptions {
            wanted: 2,
            vectors: 2,
            ..Default::default()
        };
        let r = lowest_pairs(5, Some(&e), &opt, |v, out| {
            out.iter_mut()
                .zip(v)
                .zip(&d)
                .for_each(|((o, a), b)| *o = a * b);
            Ok(())
        })
        .unwrap();
        assert!((r.pairs[0].value + 1.0).abs() < 1e-12, "{:?}", r.values);
        assert!((r.pairs[1].value - 0.5).abs() < 1e-12, "{:?}", r.values);
    }

    #[test]
    fn successive_deflation_counts_an_exactly_degenerate_cluster() {
        // three equal unstable eigenvalues: in exact arithmetic one Krylov
        // sequence holds a single vector of their eigenspace (only rounding
        // lets a long one find the others); successive deflation finds all
        // three, each from a fresh start
        let n = 20;
        let mut lambda: Vec<f64> = (0..n).map(|i| 8.0 + 0.01 * i as f64).collect();
        for i in [3, 9, 14] {
            lambda[i] = -4.0;
        }
        let a = matrix_with_spectrum(&lambda, 5);
        let opt = LanczosOptions {
            max_steps: 12,
            rel_residual: 1e-8,
            ..Default::default()
        };
        let one = LanczosOptions {
            wanted: 1,
            vectors: 1,
            ..opt
        };
        let mut found: Vec<Vec<f64>> = Vec::new();
        let mut values = Vec::new();
        for k in 0..4 {
            let r =
                lowest_pairs_deflated(n, Some(&default_start(n, k + 1)), &found, &one, apply(&a))
                    .unwrap();
            values.push(r.pairs[0].value);
            found.push(r.pairs[0].vector.clone());
        }
        for v in &values[..3] {
            assert!((v + 4.0).abs() < 1e-8, "{values:?}");
        }
        // then the bottom of the stable cluster, from above (interlacing)
        assert!(values[3] >= 8.0 - 1e-12 && values[3] < 8.01, "{values:?}");
        // the deflation vectors must be of length n, fewer than n
        assert!(lowest_pairs_deflated(2, None, &[vec![1.0]], &one, |_, _| Ok(())).is_err());
    }

    #[test]
    fn bad_input_is_an_error() {
        let ok = |_: &[f64], _: &mut [f64]| Ok(());
        let opt = LanczosOptions::default();
        assert!(lowest_pairs(0, None, &opt, ok).is_err());
        assert!(lowest_pairs(3, Some(&[1.0, 2.0]), &opt, ok).is_err());
        assert!(lowest_pairs(2, Some(&[1.0, f64::NAN]), &opt, ok).is_err());
        let bad = LanczosOptions {
            max_steps: 0,
            ..opt
        };
        assert!(lowest_pairs(2, None, &bad, ok).is_err());
        let nan = |_: &[f64], out: &mut [f64]| {
            out[0] = f64::NAN;
            Ok(())
        };
        assert!(lowest_pairs(2, None, &opt, nan).is_err());
    }
}

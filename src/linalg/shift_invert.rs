//! Shift-invert Lanczos for the lowest eigenpairs of a sparse symmetric
//! (possibly indefinite) Hessian: a sparse Cholesky of `H + σI` with σ raised
//! until it succeeds (which bounds `λ_min > −σ`), then Lanczos steps with
//! full reorthogonalisation on `(H + σI)⁻¹`, whose largest Ritz values are
//! the lowest eigenvalues of `H`. The saddle checks and lowest modes of
//! [`crate::path::saddle`] are built on it.

use faer::sparse::SparseColMat;
use faer::Side;

use crate::cholesky::{self, max_diag, Factor, Shifts};
use crate::error::{DsmError, Result, Status};
use crate::solve::dot;

/// The error of a failed dense eigen-decomposition.
pub(crate) fn eig_error(e: impl std::fmt::Debug) -> DsmError {
    DsmError::new(
        Status::NumericalFailure,
        format!("eigen-decomposition failed: {e:?}"),
    )
}

/// Cholesky factor of `H + σI` with σ raised (from 1e-6 of the largest
/// diagonal entry, ×10, up to 1e12 of it) until it succeeds; returns
/// `(factor, σ, max diagonal)`.
pub(crate) fn shift_invert(h: &SparseColMat<usize, f64>) -> Result<(Factor, f64, f64)> {
    let shifts = Shifts {
        zero_first: false,
        first: 1e-6,
        last: 1e12,
    };
    let (f, sigma) = cholesky::factor_shifted(h, &shifts, None, "the Hessian")?;
    Ok((f, sigma, max_diag(h)))
}

/// Ritz values of a symmetric operator after `k` Lanczos steps with full
/// reorthogonalisation (its extreme eigenvalues converge first).
/// Ritz values, Ritz vectors, shift σ and `max|H_ii|` of [`shift_invert_lanczos`].
pub(crate) type ShiftInvertRitz = (Vec<f64>, Vec<Vec<f64>>, f64, f64);

/// Shift-invert Lanczos at `x`: `steps` Lanczos steps on `(H + σI)⁻¹`
/// ([`shift_invert`]); returns its Ritz values `μ` (ascending; `λ = 1/μ − σ`),
/// the Ritz vectors when `vectors`, σ and `max|H_ii|`.
pub(crate) fn shift_invert_lanczos(
    h: &SparseColMat<usize, f64>,
    steps: usize,
    vectors: bool,
) -> Result<ShiftInvertRitz> {
    let n = h.nrows();
    let (llt, sigma, dmax) = shift_invert(h)?;
    let apply = |v: &[f64], out: &mut [f64]| {
        let mut m = faer::Mat::<f64>::from_fn(n, 1, |i, _| v[i]);
        llt.solve_in_place(m.as_mut());
        for (i, o) in out.iter_mut().enumerate() {
            *o = m[(i, 0)];
        }
    };
    let (mu, vecs) = lanczos_pairs(n, steps.min(n).max(2), apply, vectors)?;
    Ok((mu, vecs, sigma, dmax))
}

/// Ritz pairs (values ascending; vectors of length `n` when `vectors`).
pub(crate) fn lanczos_pairs(
    n: usize,
    k: usize,
    apply: impl Fn(&[f64], &mut [f64]),
    vectors: bool,
) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(k);
    // deterministic, non-special start vector
    let mut v: Vec<f64> = (0..n)
        .map(|i| ((i as f64 + 1.0) * 0.618_033_988_7).fract() - 0.5)
        .collect();
    let nv = dot(&v, &v).sqrt();
    v.iter_mut().for_each(|a| *a /= nv);
    let (mut alpha, mut beta) = (Vec::new(), Vec::new());
    let mut w = vec![0.0; n];
    for j in 0..k {
        q.push(v.clone());
        apply(&v, &mut w);
        let a = dot(&w, &v);
        alpha.push(a);
        for _ in 0..2 {
            for qi in &q {
                let c = dot(&w, qi);
                w.iter_mut().zip(qi).for_each(|(wi, qv)| *wi -= c * qv);
            }
        }
        let b = dot(&w, &w).sqrt();
        if j + 1 == k || b <= 1e-14 * a.abs().max(1e-300) {
            break;
        }
        beta.push(b);
        v = w.iter().map(|a| a / b).collect();
    }
    let m = alpha.len();
    let t = super::tridiagonal(&alpha, &beta, m);
    if !vectors {
        return Ok((
            t.self_adjoint_eigenvalues(Side::Lower).map_err(eig_error)?,
            Vec::new(),
        ));
    }
    let evd = t.self_adjoint_eigen(Side::Lower).map_err(eig_error)?;
    let (vals, u) = (evd.S().column_vector(), evd.U());
    let values: Vec<f64> = (0..m).map(|i| vals[i]).collect();
    let vecs = (0..m)
        .map(|c| {
            let mut y = vec![0.0; n];
            for (j, qj) in q.iter().enumerate().take(m) {
                let w = u[(j, c)];
                y.iter_mut().zip(qj).for_each(|(yi, qv)| *yi += w * qv);
            }
            y
        })
        .collect();
    Ok((values, vecs))
}

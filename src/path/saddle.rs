//! First-order-saddle check: the number of negative eigenvalues of the Hessian
//! on the free DOFs. Small systems (`dim <= dense_limit`) use a dense
//! self-adjoint eigen-decomposition (`faer`) of the sparse Hessian; larger ones
//! use shift-invert Lanczos: a sparse Cholesky of `H + σI` (σ raised until it
//! succeeds, which bounds `λ_min > −σ`) and `lanczos_steps` Lanczos steps with
//! full reorthogonalisation on `(H + σI)⁻¹`, whose largest Ritz values give the
//! lowest eigenvalues of `H` (the solver lives in `linalg::shift_invert`).
//!
//! An eigenvalue counts as negative when `λ < −rel_tol · max|λ|`, so the zero
//! modes left by incomplete constraints (rigid rotations) are not counted.

use faer::sparse::SparseColMat;
use faer::Side;

use crate::error::Result;
use crate::linalg::shift_invert::{eig_error, shift_invert_lanczos};
use crate::solve::{dot, Objective};

/// Options of [`check`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SaddleOptions {
    /// Relative threshold for "negative" (default `1e-8`).
    pub rel_tol: f64,
    /// Largest dimension for the dense path (default 3000).
    pub dense_limit: usize,
    /// Lanczos steps for larger systems (default 60).
    pub lanczos_steps: usize,
}

impl Default for SaddleOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-8,
            dense_limit: 3000,
            lanczos_steps: 60,
        }
    }
}

/// The outcome of a saddle check.
#[derive(Clone, Debug, PartialEq)]
pub struct SaddleCheck {
    /// Number of negative eigenvalues.
    pub negative: usize,
    /// The lowest (up to 6) eigenvalues (or Ritz values), ascending.
    pub lowest: Vec<f64>,
    /// Largest |eigenvalue| found (the scale of `rel_tol`).
    pub scale: f64,
    /// `"dense"` or `"lanczos"`.
    pub method: &'static str,
}

impl SaddleCheck {
    /// True for exactly one negative eigenvalue.
    pub fn is_first_order_saddle(&self) -> bool {
        self.negative == 1
    }
}

fn summarise(eigs: &[f64], rel_tol: f64, method: &'static str) -> SaddleCheck {
    let scale = eigs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    SaddleCheck {
        negative: eigs.iter().filter(|&&l| l < -rel_tol * scale).count(),
        lowest: eigs.iter().take(6).copied().collect(),
        scale,
        method,
    }
}

/// Counts negative Hessian eigenvalues of `obj` at `x`.
pub fn check(obj: &dyn Objective, x: &[f64], opt: &SaddleOptions) -> Result<SaddleCheck> {
    crate::solve::check_start(obj, x)?;
    let n = obj.dim();
    if n <= opt.dense_limit {
        let h = obj.hessian(x)?.to_dense();
        let eigs = h.self_adjoint_eigenvalues(Side::Lower).map_err(eig_error)?;
        return Ok(summarise(&eigs, opt.rel_tol, "dense"));
    }
    // shift-invert Lanczos: factor H + σ I (σ raised until positive definite, which
    // proves λ_min > −σ), then Lanczos on (H + σ I)⁻¹, whose largest eigenvalues
    // μ = 1 / (λ + σ) belong to the lowest λ and converge in a few steps.
    let (ritz, _, sigma, dmax) = shift_invert_lanczos(&obj.hessian(x)?, opt.lanczos_steps, false)?;
    let mut eigs: Vec<f64> = ritz
        .iter()
        .filter(|&&mu| mu > 0.0)
        .map(|&mu| 1.0 / mu - sigma)
        .collect();
    eigs.sort_by(|a, b| a.total_cmp(b));
    let scale = dmax;
    Ok(SaddleCheck {
        negative: eigs.iter().filter(|&&l| l < -opt.rel_tol * scale).count(),
        lowest: eigs.iter().take(6).copied().collect(),
        scale,
        method: "lanczos",
    })
}

/// One Hessian eigenpair on the free DOFs: `value` (energy per length²) and a
/// unit `vector` of length `obj.dim()`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// Eigenvalue.
    pub value: f64,
    /// Unit eigenvector.
    pub vector: Vec<f64>,
}

/// The `count` lowest Hessian eigenpairs of `obj` at `x`, ascending: dense
/// decomposition up to `opt.dense_limit`, shift-invert Lanczos (Ritz pairs,
/// `opt.lanczos_steps` steps) beyond, keeping only pairs whose residual
/// `‖H v − λ v‖` (by [`Objective::hvp`]) is at most `1e-6 · max|H_ii|`, so
/// fewer than `count` may be returned.
pub fn lowest_modes(
    obj: &dyn Objective,
    x: &[f64],
    count: usize,
    opt: &SaddleOptions,
) -> Result<Vec<Mode>> {
    crate::solve::check_start(obj, x)?;
    lowest_pairs(Some((obj, x)), &obj.hessian(x)?, count, opt)
}

/// The `count` lowest Ritz pairs of `obj` at `x` as [`lowest_modes`] finds
/// them, ascending, but without its residual filter: in a cluster of nearly
/// equal eigenvalues (a dimple ring's many unstable modes) the Ritz values
/// are accurate long before the vectors are, and each vector still spans the
/// cluster (orthonormal, with its Ritz value as curvature estimate).
pub fn lowest_ritz_pairs(
    obj: &dyn Objective,
    x: &[f64],
    count: usize,
    opt: &SaddleOptions,
) -> Result<Vec<Mode>> {
    crate::solve::check_start(obj, x)?;
    ritz_pairs_of(&obj.hessian(x)?, count, opt)
}

/// [`lowest_ritz_pairs`] of the Hessian `h` (`n × n`, already assembled).
pub(crate) fn ritz_pairs_of(
    h: &SparseColMat<usize, f64>,
    count: usize,
    opt: &SaddleOptions,
) -> Result<Vec<Mode>> {
    lowest_pairs(None, h, count, opt)
}

/// The `count` lowest pairs of `h`; with `filter = Some((obj, x))` only the
/// Ritz pairs that pass the residual test of [`lowest_modes`].
fn lowest_pairs(
    filter: Option<(&dyn Objective, &[f64])>,
    h: &SparseColMat<usize, f64>,
    count: usize,
    opt: &SaddleOptions,
) -> Result<Vec<Mode>> {
    let n = h.nrows();
    let count = count.min(n);
    if n <= opt.dense_limit {
        let h = h.to_dense();
        let evd = h.self_adjoint_eigen(Side::Lower).map_err(eig_error)?;
        let (vals, u) = (evd.S().column_vector(), evd.U());
        return Ok((0..count)
            .map(|c| Mode {
                value: vals[c],
                vector: (0..n).map(|i| u[(i, c)]).collect(),
            })
            .collect());
    }
    let (mu, vecs, sigma, dmax) = shift_invert_lanczos(h, opt.lanczos_steps, true)?;
    let mut modes: Vec<Mode> = mu
        .iter()
        .zip(vecs)
        .filter(|(&m, _)| m > 0.0)
        .map(|(&m, v)| {
            let nv = dot(&v, &v).sqrt().max(1e-300);
            Mode {
                value: 1.0 / m - sigma,
                vector: v.iter().map(|a| a / nv).collect(),
            }
        })
        .collect();
    modes.sort_by(|a, b| a.value.total_cmp(&b.value));
    // keep converged Ritz pairs only: ‖H v − λ v‖ ≤ 1e-6 · max|H_ii| (an
    // unconverged pair could pass for an extra unstable mode)
    let scale = dmax.max(f64::MIN_POSITIVE);
    let mut hv = vec![0.0; n];
    let mut kept = Vec::with_capacity(count);
    for md in modes {
        if kept.len() == count {
            break;
        }
        let Some((obj, x)) = filter else {
            kept.push(md);
            continue;
        };
        obj.hvp(x, &md.vector, &mut hv)?;
        let r: f64 = hv
            .iter()
            .zip(&md.vector)
            .map(|(a, b)| (a - md.value * b).powi(2))
            .sum::<f64>()
            .sqrt();
        if r <= 1e-6 * scale {
            kept.push(md);
        }
    }
    Ok(kept)
}

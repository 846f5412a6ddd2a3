//! Lowest eigenpairs of a symmetric operator `H` (given as products) by
//! preconditioned Lanczos: the generalised pencil `H x = θ P x` with a
//! symmetric positive definite `P` (given as `P⁻¹`), i.e. Lanczos on `P⁻¹H`,
//! which is self-adjoint in the `P` inner product (Saad, *Numerical Methods
//! for Large Eigenvalue Problems*, §6.3; Parlett, *The Symmetric Eigenvalue
//! Problem*, §15). With `u_j = P q_j` carried alongside `q_j`, no product
//! with `P` itself is needed.
//!
//! **Why the pencil.** By Sylvester's law of inertia `H` and `P^{−1/2} H
//! P^{−1/2}` have the same number of negative eigenvalues, so the sign of the
//! lowest pencil value `θ₁` decides stability, and a good `P` (spectrum of
//! `P⁻¹H` clustered near 1) lets the soft modes converge in a few hundred
//! steps where plain Lanczos on `H` (condition number ~ in-plane stiffness /
//! substrate) would need far more. The Ritz vector's Euclidean Rayleigh
//! quotient `xᵀHx / xᵀx` is reported too: an upper bound on `λ_min(H)`,
//! negative whenever `H` is shown indefinite.
//!
//! **Memory: a fixed handful of vectors**, whatever the number of steps: the
//! three-term recurrence runs without reorthogonalisation (Cullum and
//! Willoughby, *Lanczos Algorithms for Large Symmetric Eigenvalue
//! Computations*, ch. 4). Orthogonality is then lost as Ritz values
//! converge, which makes converged values reappear as copies ("ghosts") but
//! does not move them: the lowest Ritz value still converges to `θ₁`. Copies
//! are merged (values within `1e-8` relative of each other count once). The
//! Ritz vectors come from a second, identical run of the recurrence (same
//! arithmetic, same bits) that accumulates them, stopped where the lowest
//! value converged, and their residuals `‖Hx − θPx‖_{P⁻¹}` are then
//! computed, not estimated.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use faer::Side;

use crate::error::{DsmError, Result, Status};
use crate::solve::dot;

/// One Ritz pair of the pencil `(H, P)`.
#[derive(Clone, Debug, PartialEq)]
pub struct PencilPair {
    /// Ritz value `θ` of `H x = θ P x`.
    pub value: f64,
    /// Ritz vector, `P`-normalised (`xᵀPx = 1`).
    pub vector: Vec<f64>,
    /// `xᵀHx / xᵀx` (upper bound on the lowest eigenvalue of `H`).
    pub rayleigh: f64,
    /// `‖Hx − θPx‖_{P⁻¹}` (with `xᵀPx = 1`: some eigenvalue of the pencil
    /// lies within this distance of `θ`).
    pub residual: f64,
}

/// The Lanczos recurrence on `P⁻¹H` from the fixed start `P⁻¹s`, `P`-normalised.
struct Recurrence<A, M> {
    apply: A,
    precondition: M,
    q: Vec<f64>,
    q_prev: Vec<f64>,
    u: Vec<f64>,
    u_prev: Vec<f64>,
    beta_prev: f64,
}

impl<A, M> Recurrence<A, M>
where
    A: FnMut(&[f64], &mut [f64]) -> Result<()>,
    M: FnMut(&[f64], &mut [f64]) -> Result<()>,
{
    fn new(n: usize, apply: A, mut precondition: M) -> Result<Self> {
        let s: Vec<f64> = (0..n)
            .map(|i| ((i as f64 + 1.0) * 0.618_033_988_7).fract() - 0.5)
            .collect();
        let mut q = vec![0.0; n];
        precondition(&s, &mut q)?;
        let nrm = dot(&q, &s).sqrt();
        if !(nrm > 0.0 && nrm.is_finite()) {
            return Err(DsmError::new(
                Status::NumericalFailure,
                "Lanczos: the preconditioner is not positive definite",
            ));
        }
        Ok(Self {
            apply,
            precondition,
            q: q.iter().map(|v| v / nrm).collect(),
            q_prev: vec![0.0; n],
            u: s.iter().map(|v| v / nrm).collect(),
            u_prev: vec![0.0; n],
            beta_prev: 0.0,
        })
    }

    /// One step: returns `(α_j, β_j)` and moves to `q_{j+1}` (`β_j = 0`: breakdown).
    fn step(&mut self, w: &mut [f64], z: &mut [f64]) -> Result<(f64, f64)> {
        (self.apply)(&self.q, w)?;
        let a = dot(&self.q, w);
        // P z = w − α u − β u_prev, z = P⁻¹ w − α q − β q_prev
        (self.precondition)(w, z)?;
        let bp = self.beta_prev;
        for i in 0..z.len() {
            z[i] -= a * self.q[i] + bp * self.q_prev[i];
            w[i] -= a * self.u[i] + bp * self.u_prev[i];
        }
        let b = dot(z, w).max(0.0).sqrt();
        if !(b > 1e-14 * a.abs().max(1e-300)) || !b.is_finite() {
            return Ok((a, 0.0));
        }
        std::mem::swap(&mut self.q_prev, &mut self.q);
        std::mem::swap(&mut self.u_prev, &mut self.u);
        for i in 0..z.len() {
            self.q[i] = z[i] / b;
            self.u[i] = w[i] / b;
        }
        self.beta_prev = b;
        Ok((a, b))
    }
}

/// Eigen-decomposition of the leading `m × m` part of the tridiagonal
/// `(alpha, beta)`: values ascending and eigenvectors (columns).
fn tridiagonal_eigen(alpha: &[f64], beta: &[f64], m: usize) -> Result<(Vec<f64>, faer::Mat<f64>)> {
    let t = super::tridiagonal(alpha, beta, m);
    let evd = t.self_adjoint_eigen(Side::Lower).map_err(|e| {
        DsmError::new(
            Status::NumericalFailure,
            format!("Lanczos: tridiagonal eigen-decomposition failed: {e:?}"),
        )
    })?;
    let vals = evd.S().column_vector();
    Ok(((0..m).map(|i| vals[i]).collect(), evd.U().to_owned()))
}

/// The `count` lowest distinct Ritz pairs of `H x = θ P x` from at most
/// `steps` Lanczos steps from a fixed pseudo-random start (deterministic):
/// `apply(v, out)` writes `H v`, `precondition(r, out)` writes `P⁻¹ r`.
///
/// The first pass stops early once the lowest Ritz value has converged:
/// its estimated residual `β_j |s_{j,1}|` (checked every 10 steps) is below
/// `rel_tol` times its magnitude (or `1e-12` times the largest Ritz value's).
/// Before that step no copy of it can have formed, so the Ritz vectors of the
/// second pass (the same number of steps) are clean.
pub fn lowest_pencil_pairs(
    n: usize,
    steps: usize,
    count: usize,
    rel_tol: f64,
    mut apply: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
    mut precondition: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<Vec<PencilPair>> {
    if n == 0 || steps == 0 || !(rel_tol > 0.0) {
        return Err(DsmError::invalid(
            "Lanczos needs n >= 1, steps >= 1 and rel_tol > 0",
        ));
    }
    let k = steps.min(n);
    let (mut w, mut z) = (vec![0.0; n], vec![0.0; n]);
    // pass 1: the tridiagonal, until the lowest Ritz value converges
    let (mut alpha, mut beta) = (Vec::with_capacity(k), Vec::with_capacity(k));
    {
        let mut rec = Recurrence::new(n, &mut apply, &mut precondition)?;
        for j in 0..k {
            let (a, b) = rec.step(&mut w, &mut z)?;
            alpha.push(a);
            if b == 0.0 || j + 1 == k {
                break;
            }
            beta.push(b);
            let m = j + 1;
            if m % 10 == 0 {
                let (vals, s) = tridiagonal_eigen(&alpha, &beta, m)?;
                let scale = vals.iter().fold(0.0f64, |x, v| x.max(v.abs()));
                let estimate = b * s[(m - 1, 0)].abs();
                if estimate <= (rel_tol * vals[0].abs()).max(1e-12 * scale) {
                    break;
                }
            }
        }
    }
    let m = alpha.len();
    let (vals, s) = tridiagonal_eigen(&alpha, &beta, m)?;
    // distinct values, ascending (copies merged)
    let scale = vals.iter().fold(0.0f64, |x, v| x.max(v.abs())).max(1e-300);
    let mut chosen: Vec<usize> = Vec::new();
    for c in 0..m {
        if chosen.len() == count {
            break;
        }
        if chosen
            .last()
            .is_none_or(|&p| vals[c] - vals[p] > 1e-8 * scale)
        {
            chosen.push(c);
        }
    }
    // pass 2: the Ritz vectors (x and P x)
    let mut xs = vec![vec![0.0; n]; chosen.len()];
    let mut pxs = vec![vec![0.0; n]; chosen.len()];
    {
        let mut rec = Recurrence::new(n, &mut apply, &mut precondition)?;
        for j in 0..m {
            for (i, &c) in chosen.iter().enumerate() {
                let wgt = s[(j, c)];
                xs[i]
                    .iter_mut()
                    .zip(&rec.q)
                    .for_each(|(x, q)| *x += wgt * q);
                pxs[i]
                    .iter_mut()
                    .zip(&rec.u)
                    .for_each(|(x, u)| *x += wgt * u);
            }
            if j + 1 < m {
                rec.step(&mut w, &mut z)?;
            }
        }
    }
    let mut out = Vec::with_capacity(chosen.len());
    for (x, px) in xs.into_iter().zip(pxs) {
        // normalise (lost orthogonality makes ‖x‖_P drift from 1)
        let xpx = dot(&x, &px);
        if !(xpx > 0.0) {
            continue;
        }
        let nrm = xpx.sqrt();
        let x: Vec<f64> = x.iter().map(|v| v / nrm).collect();
        let px: Vec<f64> = px.iter().map(|v| v / nrm).collect();
        apply(&x, &mut w)?;
        let theta = dot(&x, &w);
        let r: Vec<f64> = w.iter().zip(&px).map(|(h, p)| h - theta * p).collect();
        precondition(&r, &mut z)?;
        out.push(PencilPair {
            value: theta,
            rayleigh: theta / dot(&x, &x).max(f64::MIN_POSITIVE),
            residual: dot(&r, &z).max(0.0).sqrt(),
            vector: x,
        });
    }
    out.sort_by(|a, b| a.value.total_cmp(&b.value));
    Ok(out)
}

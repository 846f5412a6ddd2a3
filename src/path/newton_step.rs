//! Hessian-preconditioned image steps for NEB and the string method
//! ([`super::PathOptimizer::Newton`]).
//!
//! On a stiff shell (membrane stiffness `E t` against bending `E t³`) the
//! perpendicular force is dominated by a few stiff directions, and
//! force-driven L-BFGS or FIRE needs tens of thousands of tiny steps, or runs
//! away. With the exact sparse Hessian each image instead takes a Newton step
//! in the hyperplane perpendicular to its tangent `τ̂`:
//!
//! - perpendicular part: the minimiser of `½ dᵀPd − F⊥·d` subject to
//!   `τ̂·d = 0`, i.e. `d⊥ = P⁻¹F⊥ − (τ̂·P⁻¹F⊥ / τ̂·P⁻¹τ̂) P⁻¹τ̂` (projecting
//!   `P⁻¹F⊥` instead converges slowly: it discards the part that keeps the
//!   step perpendicular), with `P = H + σ I`, σ = 0 or
//!   the smallest of `1e-8·max|H_ii|·10^k` that makes the sparse Cholesky
//!   succeed (so `P` is positive definite and `d⊥` goes downhill);
//! - along `τ̂`: for a NEB image the move that makes the band equally spaced
//!   to first order (the equilibrium of equal springs, independent of the
//!   spring constant; a local Jacobi move `(l₊ − l₋)/4` needs ~m² iterations
//!   to even out m images); for a string image
//!   nothing (the spline reparametrisation spaces them); for the climbing image
//!   the uphill Newton step `(∇E·τ̂) / |τ̂ᵀ H τ̂|` (curvature floored at
//!   `1e-6·max|H_ii|`).
//!
//! The driver scales the whole band step by an adaptive factor and caps its
//! largest component (see [`NewtonStepper`]).

use rayon::prelude::*;

use super::perpendicular_force;
pub(crate) use crate::cholesky::SymbolicCache;
use crate::cholesky::{self, max_diag, Factor, Shifts};
use crate::error::{DsmError, Result};
use crate::solve::{dot, Objective};

/// What moves an image along its tangent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum AlongTangent {
    /// A displacement fixed by the driver (NEB spacing; 0 for string images).
    Move(f64),
    /// The climbing image: uphill Newton step along `τ̂`.
    Climb,
}

/// One image's data for [`image_steps`].
pub(crate) struct ImageData<'a> {
    pub x: &'a [f64],
    pub g: &'a [f64],
    pub tau: &'a [f64],
    pub along: AlongTangent,
}

fn hvp_sparse(h: &faer::sparse::SparseColMat<usize, f64>, v: &[f64]) -> Vec<f64> {
    let sym = h.symbolic();
    let (cp, ri) = (sym.col_ptr(), sym.row_idx());
    let mut out = vec![0.0; h.nrows()];
    for j in 0..h.ncols() {
        for k in cp[j]..cp[j + 1] {
            out[ri[k]] += h.val()[k] * v[j];
        }
    }
    out
}

/// Cholesky factor of `H + σI` (σ = 0, else raised from `1e-8·max|H_ii|` by
/// factors of 10 up to `1e10·max|H_ii|` until the factorisation succeeds),
/// with the band's cached symbolic factorisation.
fn factor_positive(
    h: &faer::sparse::SparseColMat<usize, f64>,
    cache: &SymbolicCache,
) -> Result<Factor> {
    // a pattern the symbolic step rejects is an error of its own
    cache.get(h)?;
    let shifts = Shifts {
        zero_first: true,
        first: 1e-8,
        last: 1e10,
    };
    cholesky::factor_shifted(h, &shifts, Some(cache), "an image Hessian").map(|(f, _)| f)
}

/// The preconditioned step of one image: the minimiser of `½ dᵀPd − F⊥·d`
/// subject to `τ̂·d = 0`, i.e. `d⊥ = P⁻¹F⊥ − (τ̂·P⁻¹F⊥ / τ̂·P⁻¹τ̂) P⁻¹τ̂`
/// (one factorisation, two solves), plus the move along `τ̂`.
fn image_step(obj: &dyn Objective, im: &ImageData, cache: &SymbolicCache) -> Result<Vec<f64>> {
    let h = obj.hessian(im.x)?;
    let n = h.nrows();
    let fperp = perpendicular_force(im.g, im.tau);
    let llt = factor_positive(&h, cache)?;
    let mut rhs = faer::Mat::<f64>::from_fn(n, 2, |i, j| if j == 0 { fperp[i] } else { im.tau[i] });
    llt.solve_in_place(rhs.as_mut());
    let pf: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
    let pt: Vec<f64> = (0..n).map(|i| rhs[(i, 1)]).collect();
    let tpt = dot(im.tau, &pt);
    let c = if tpt > 0.0 {
        dot(im.tau, &pf) / tpt
    } else {
        0.0
    };
    let mut p: Vec<f64> = pf.iter().zip(&pt).map(|(a, b)| a - c * b).collect();
    // remove the rounding remainder along τ̂
    let rest = dot(&p, im.tau);
    p.iter_mut().zip(im.tau).for_each(|(a, t)| *a -= rest * t);
    let along = match im.along {
        AlongTangent::Move(s) => s,
        AlongTangent::Climb => {
            let d = max_diag(&h).max(1e-300);
            let curv = dot(im.tau, &hvp_sparse(&h, im.tau)).abs().max(1e-6 * d);
            dot(im.g, im.tau) / curv
        }
    };
    p.iter_mut().zip(im.tau).for_each(|(a, t)| *a += along * t);
    if p.iter().all(|v| v.is_finite()) {
        Ok(p)
    } else {
        Err(DsmError::non_finite(
            "a preconditioned image step is not finite",
        ))
    }
}

/// Steps of all images (in parallel), concatenated in image order.
pub(crate) fn image_steps(
    obj: &dyn Objective,
    images: &[ImageData],
    cache: &SymbolicCache,
) -> Result<Vec<f64>> {
    let steps: Result<Vec<Vec<f64>>> = images
        .par_iter()
        .map(|im| image_step(obj, im, cache))
        .collect();
    Ok(steps?.concat())
}

/// Smallest step factor of [`NewtonStepper`].
const ALPHA_MIN: f64 = 1.0 / 1024.0;

/// The band-level state of the Newton path optimizer: a step factor `α`
/// (starts at 1; ×0.5 when the largest force component more than doubled
/// since the last step, ×1.1 up to 1 when it fell; halved with the cap at a
/// rollback of the divergence guard) and a cap on the largest component.
/// Full Newton steps overshoot where the Hessian changes fast (coarse meshes
/// in the snap-through region); shrinking on every increase instead stalls,
/// as the NEB force is not monotone even under good steps (tried: ×0.5 on
/// any increase, and ×0.8 on small increases — both stall on Müller–Brown).
pub struct NewtonStepper {
    max_step: f64,
    alpha: f64,
    last_fmax: f64,
    cache: SymbolicCache,
}

impl std::fmt::Debug for NewtonStepper {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "NewtonStepper {{ max_step: {}, alpha: {} }}",
            self.max_step, self.alpha
        )
    }
}

impl NewtonStepper {
    /// A stepper with component cap `max_step > 0` (length units).
    pub fn new(max_step: f64) -> Result<Self> {
        if !(max_step > 0.0 && max_step.is_finite()) {
            return Err(DsmError::invalid(format!(
                "the Newton path optimizer needs a finite max_step > 0 (got {max_step})"
            )));
        }
        Ok(Self {
            max_step,
            alpha: 1.0,
            last_fmax: f64::INFINITY,
            cache: SymbolicCache::default(),
        })
    }

    /// The symbolic-factorisation cache shared by all image steps.
    pub(crate) fn cache(&self) -> &SymbolicCache {
        &self.cache
    }

    /// Forgets the force history (the force law or the variables changed).
    pub fn reset(&mut self) {
        self.last_fmax = f64::INFINITY;
    }

    /// Multiplies the step cap and the step factor by `factor` (> 0).
    pub fn scale_max_step(&mut self, factor: f64) {
        if factor > 0.0 && factor.is_finite() {
            self.max_step *= factor;
            self.alpha = (self.alpha * factor).max(ALPHA_MIN);
        }
    }

    /// Moves `x` by `α d`, capped so no component moves more than `max_step`;
    /// `fmax`, the current largest force component, adapts `α` first.
    pub fn apply(&mut self, x: &mut [f64], d: &[f64], fmax: f64) {
        if fmax > 2.0 * self.last_fmax {
            self.alpha = (self.alpha * 0.5).max(ALPHA_MIN);
        } else if fmax < self.last_fmax {
            self.alpha = (self.alpha * 1.1).min(1.0);
        }
        self.last_fmax = fmax;
        self.apply_fixed(x, d);
    }

    /// Moves `x` by `α d` (capped) without adapting `α`.
    pub fn apply_fixed(&mut self, x: &mut [f64], d: &[f64]) {
        let big = d.iter().fold(0.0f64, |m, v| m.max(v.abs())) * self.alpha;
        let scale = if big > self.max_step {
            self.alpha * self.max_step / big
        } else {
            self.alpha
        };
        x.iter_mut().zip(d).for_each(|(a, b)| *a += scale * b);
    }
}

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

use std::sync::Mutex;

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

/// What an image's previous factorisation tells the next one: the shift
/// it needed (relative to `max|H_ii|`), and how many iterations to wait
/// before trying a smaller one again (doubled, up to 16, after each failed
/// try: near a saddle the needed shift stays put, and each failed try costs
/// a full factorisation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ShiftHint {
    rel: f64,
    wait: u32,
    backoff: u32,
}

/// Smallest nonzero relative shift of the ladder.
const LOWEST_SHIFT: f64 = 1e-8;

/// Cholesky factor of `H + σI` with the band's cached symbolic
/// factorisation, and the hint for this image's next factorisation. Without
/// a hint σ = 0 is tried first, then σ from `1e-8·max|H_ii|` up by factors
/// of 10 up to `1e10·max|H_ii|` until the factorisation succeeds. With one
/// the ladder starts at the shift the image needed last time, one factor of
/// 10 below it when the hint's wait is over: a failed factorisation costs as
/// much as a successful one, and an image near a saddle otherwise fails five
/// or six times per iteration before its shift is found. The shift decays
/// by a factor of 10 per try once the image leaves the indefinite region,
/// back to σ = 0.
fn factor_positive(
    h: &faer::sparse::SparseColMat<usize, f64>,
    cache: &SymbolicCache,
    hint: Option<ShiftHint>,
) -> Result<(Factor, ShiftHint)> {
    // a pattern the symbolic step rejects is an error of its own
    cache.get(h)?;
    let from_zero = Shifts {
        zero_first: true,
        first: LOWEST_SHIFT,
        last: 1e10,
    };
    let (shifts, lowering) = match hint {
        Some(hh) if hh.rel > 1.5 * LOWEST_SHIFT => {
            let lowering = hh.wait == 0;
            let first = if lowering { hh.rel / 10.0 } else { hh.rel };
            let shifts = Shifts {
                zero_first: false,
                first: first.max(LOWEST_SHIFT),
                last: 1e10,
            };
            (shifts, lowering)
        }
        _ => (from_zero, false),
    };
    let d = max_diag(h).max(1e-300);
    let (f, sigma) = cholesky::factor_shifted(h, &shifts, Some(cache), "an image Hessian")?;
    let rel = sigma / d;
    let next = match hint {
        Some(hh) if hh.rel > 1.5 * LOWEST_SHIFT => {
            if rel > 3.0 * hh.rel {
                // the image needs more than before: start afresh
                ShiftHint {
                    rel,
                    wait: 0,
                    backoff: 1,
                }
            } else if lowering && rel > 0.3 * hh.rel {
                // the smaller shift failed: wait before trying it again
                ShiftHint {
                    rel,
                    wait: hh.backoff,
                    backoff: (hh.backoff * 2).min(16),
                }
            } else {
                ShiftHint {
                    rel,
                    wait: hh.wait.saturating_sub(1),
                    backoff: hh.backoff,
                }
            }
        }
        _ => ShiftHint {
            rel,
            wait: 0,
            backoff: 1,
        },
    };
    Ok((f, next))
}

/// The preconditioned step of one image: the minimiser of `½ dᵀPd − F⊥·d`
/// subject to `τ̂·d = 0`, i.e. `d⊥ = P⁻¹F⊥ − (τ̂·P⁻¹F⊥ / τ̂·P⁻¹τ̂) P⁻¹τ̂`
/// (one factorisation, two solves), plus the move along `τ̂`.
/// What one image keeps between iterations: its shift hint, and (when the
/// stepper reuses factorisations) its last factor and how many steps it has
/// served.
#[derive(Default)]
pub(crate) struct ImageMemory {
    hint: Option<ShiftHint>,
    factor: Option<(Factor, usize)>,
}

/// The per-image memory of a band's Newton steps and how long a factor
/// serves (see [`super::PathOptimizer::Newton`]'s `refresh`).
pub(crate) struct Reuse {
    refresh: usize,
    images: Mutex<Vec<ImageMemory>>,
    /// Set when the step factor is cut: every image refactors next step.
    stale: std::sync::atomic::AtomicBool,
}

impl Default for Reuse {
    fn default() -> Self {
        Self {
            refresh: 1,
            images: Mutex::new(Vec::new()),
            stale: std::sync::atomic::AtomicBool::new(false),
        }
    }
}

impl Reuse {
    /// Forces a fresh factorisation of every image at the next step.
    pub(crate) fn invalidate(&self) {
        self.stale.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// The step of one image, updating its memory: a fresh Hessian and
/// factorisation unless the kept factor still serves (`refresh > 1`, fewer
/// than `refresh` steps old, no cut since, not the climbing image).
fn image_step(
    obj: &dyn Objective,
    im: &ImageData,
    cache: &SymbolicCache,
    refresh: usize,
    mem: &mut ImageMemory,
) -> Result<Vec<f64>> {
    let climbing = matches!(im.along, AlongTangent::Climb);
    let reuse = !climbing && mem.factor.as_ref().is_some_and(|(_, age)| *age < refresh);
    let mut h = None;
    if !reuse {
        let hm = obj.hessian(im.x)?;
        let (f, hint) = factor_positive(&hm, cache, mem.hint)?;
        mem.hint = Some(hint);
        mem.factor = Some((f, 0));
        h = Some(hm);
    }
    let (llt, age) = mem.factor.as_mut().ok_or_else(|| {
        DsmError::new(
            crate::error::Status::NumericalFailure,
            "an image step without a factor",
        )
    })?;
    *age += 1;
    let n = im.x.len();
    let fperp = perpendicular_force(im.g, im.tau);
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
    let along = match (im.along, &h) {
        (AlongTangent::Move(s), _) => s,
        (AlongTangent::Climb, Some(h)) => {
            let d = max_diag(h).max(1e-300);
            let curv = dot(im.tau, &hvp_sparse(h, im.tau)).abs().max(1e-6 * d);
            dot(im.g, im.tau) / curv
        }
        (AlongTangent::Climb, None) => {
            return Err(DsmError::new(
                crate::error::Status::NumericalFailure,
                "the climbing image reused a factor",
            ))
        }
    };
    if refresh <= 1 {
        // nothing to keep: free the factor now
        mem.factor = None;
    }
    p.iter_mut().zip(im.tau).for_each(|(a, t)| *a += along * t);
    if p.iter().all(|v| v.is_finite()) {
        Ok(p)
    } else {
        Err(DsmError::non_finite(
            "a preconditioned image step is not finite",
        ))
    }
}

/// Steps of all images (in parallel), concatenated in image order, with
/// each image's memory in `reuse` (reset when the image count changes).
/// When the kept factors would take more than a quarter of the memory
/// ([`crate::limits::memory_bytes`]) they are dropped after each step, as
/// with `refresh = 1`.
pub(crate) fn image_steps(
    obj: &dyn Objective,
    images: &[ImageData],
    cache: &SymbolicCache,
    reuse: &Reuse,
) -> Result<Vec<f64>> {
    let mut mems = reuse.images.lock().unwrap_or_else(|e| e.into_inner());
    if mems.len() != images.len() {
        mems.clear();
        mems.resize_with(images.len(), ImageMemory::default);
    }
    if reuse
        .stale
        .swap(false, std::sync::atomic::Ordering::Relaxed)
    {
        mems.iter_mut().for_each(|m| m.factor = None);
    }
    let refresh = reuse.refresh;
    let steps: Result<Vec<Vec<f64>>> = images
        .par_iter()
        .zip(mems.par_iter_mut())
        .map(|(im, mem)| image_step(obj, im, cache, refresh, mem))
        .collect();
    let steps = steps?;
    if refresh > 1 {
        let held: usize = mems
            .iter()
            .filter_map(|m| m.factor.as_ref().map(|(f, _)| f.value_bytes()))
            .sum();
        let limit = crate::limits::memory_bytes().map_or(f64::INFINITY, |b| b as f64 / 4.0);
        if held as f64 > limit {
            log::warn!(
                "the band's {} image factors take {}: refactoring every step",
                images.len(),
                crate::limits::human_bytes(held as f64)
            );
            mems.iter_mut().for_each(|m| m.factor = None);
        }
    }
    Ok(steps.concat())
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
    reuse: Reuse,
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
            reuse: Reuse::default(),
        })
    }

    /// The same stepper with each image's factorisation serving `refresh`
    /// steps (≥ 1; see [`super::PathOptimizer::Newton`]).
    pub fn with_refresh(mut self, refresh: usize) -> Result<Self> {
        if refresh == 0 {
            return Err(DsmError::invalid(
                "the Newton path optimizer's refresh must be >= 1 (1 = refactor every step)",
            ));
        }
        self.reuse.refresh = refresh;
        Ok(self)
    }

    /// The symbolic-factorisation cache shared by all image steps.
    pub(crate) fn cache(&self) -> &SymbolicCache {
        &self.cache
    }

    /// Each image's memory between steps (see [`image_steps`]).
    pub(crate) fn reuse(&self) -> &Reuse {
        &self.reuse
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
            self.reuse.invalidate();
        }
    }

    /// Moves `x` by `α d`, capped so no component moves more than `max_step`;
    /// `fmax`, the current largest force component, adapts `α` first.
    pub fn apply(&mut self, x: &mut [f64], d: &[f64], fmax: f64) {
        if fmax > 2.0 * self.last_fmax {
            self.alpha = (self.alpha * 0.5).max(ALPHA_MIN);
            self.reuse.invalidate();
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

#[cfg(test)]
mod tests {
    use super::{factor_positive, ShiftHint, SymbolicCache};

    fn diag(values: &[f64]) -> faer::sparse::SparseColMat<usize, f64> {
        let n = values.len();
        let triplets: Vec<faer::sparse::Triplet<usize, usize, f64>> = values
            .iter()
            .enumerate()
            .map(|(i, &v)| faer::sparse::Triplet::new(i, i, v))
            .collect();
        faer::sparse::SparseColMat::try_new_from_triplets(n, n, &triplets).unwrap()
    }

    /// The shift ladder's memory on hand-computed cases. `diag(−1, 10)`
    /// (max diagonal 10) factors first at σ = 10, relative shift 1 (σ = 1
    /// leaves a zero pivot); with that hint the next call tries 0.1 first,
    /// fails, takes 1 and waits one call before trying lower again, then
    /// two; a positive-definite `diag(1, 10)` with the same hint takes the
    /// lower shift at once and the hint decays by 10 per call, down to
    /// σ = 0 once it reaches the ladder's bottom.
    #[test]
    fn shift_hints_follow_the_needed_shift() {
        let cache = SymbolicCache::default();
        let h = diag(&[-1.0, 10.0]);
        let (_, first) = factor_positive(&h, &cache, None).unwrap();
        assert_eq!(first.wait, 0);
        assert!((first.rel - 1.0).abs() < 1e-12, "{first:?}");
        let (_, second) = factor_positive(&h, &cache, Some(first)).unwrap();
        assert!((second.rel - 1.0).abs() < 1e-12 && second.wait == 1 && second.backoff == 2);
        let (_, third) = factor_positive(&h, &cache, Some(second)).unwrap();
        assert!((third.rel - 1.0).abs() < 1e-12 && third.wait == 0 && third.backoff == 2);
        let (_, fourth) = factor_positive(&h, &cache, Some(third)).unwrap();
        assert!(fourth.wait == 2 && fourth.backoff == 4, "{fourth:?}");

        let pd = diag(&[1.0, 10.0]);
        let mut hint = ShiftHint {
            rel: 1.0,
            wait: 0,
            backoff: 1,
        };
        for k in 1..=8 {
            let (_, next) = factor_positive(&pd, &cache, Some(hint)).unwrap();
            let expected = 10f64.powi(-k);
            assert!((next.rel / expected - 1.0).abs() < 1e-9, "{k}: {next:?}");
            hint = next;
        }
        // at the ladder's bottom (1e-8) the next call tries σ = 0 first
        let (_, zero) = factor_positive(&pd, &cache, Some(hint)).unwrap();
        assert_eq!(zero.rel, 0.0);
    }
}

//! Minimizers on an [`Objective`]: L-BFGS ([`lbfgs`]), Polak–Ribière+
//! conjugate gradient ([`cg`]), both with a strong-Wolfe line search
//! ([`linesearch`], thesis §3.2.2 Boxes 3.1–3.2); FIRE damped dynamics
//! ([`fire`]); and Newton with the exact sparse Hessian ([`newton`]). The
//! linear pieces of Newton–Krylov methods (preconditioned conjugate
//! gradients, pencil Lanczos) are in [`crate::linalg`].
//!
//! All minimizers share [`StopCriteria`] and return a [`MinResult`] that says
//! which criterion stopped them. Vectors are plain `&[f64]` of length
//! [`Objective::dim`] (0-based); for a [`crate::problem::Problem`] they are the
//! free degrees of freedom only.
//!
//! Why not `argmin`: its solvers own the state through their own `Executor`
//! and `State` types, clone the parameter vector at each iteration, and its
//! line searches report failures as generic errors; our NEB/string drivers need
//! the FIRE loop on a non-gradient force and a stop reason per criterion. The
//! algorithms here are short (≈100 lines each) and follow Nocedal & Wright.

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod cg;
pub mod counted;
pub mod fire;
pub mod lbfgs;
pub mod linesearch;
pub mod newton;
pub mod objective;

pub use counted::Counted;
pub use objective::{FnObjective, Objective};

use crate::error::{check_finite, DsmError, Result};

/// When a minimizer stops. A criterion set to `0` (or `usize::MAX` for counts) is off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopCriteria {
    /// Stop when `max_i |g_i| <= grad_max` (energy units per length). Default `1e-8`.
    pub grad_max: f64,
    /// Stop when `|g|_2 <= grad_norm`. Default `0` (off).
    pub grad_norm: f64,
    /// Stop when `|E_{k+1} - E_k| <= energy_change * (|E_k| + |E_{k+1}|) / 2 + 1e-300`
    /// (relative, as LAMMPS `etol`). Default `0` (off).
    pub energy_change: f64,
    /// Maximum number of iterations. Default `10_000`.
    pub max_iterations: usize,
    /// Maximum number of objective evaluations. Default `100_000`.
    pub max_evaluations: usize,
}

impl Default for StopCriteria {
    fn default() -> Self {
        Self {
            grad_max: 1e-8,
            grad_norm: 0.0,
            energy_change: 0.0,
            max_iterations: 10_000,
            max_evaluations: 100_000,
        }
    }
}

impl StopCriteria {
    /// Criteria with only the gradient max-norm tolerance changed.
    pub fn grad_max(tol: f64) -> Self {
        Self {
            grad_max: tol,
            ..Self::default()
        }
    }

    /// Checks that tolerances are non-negative and finite.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("grad_max", self.grad_max),
            ("grad_norm", self.grad_norm),
            ("energy_change", self.energy_change),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(DsmError::invalid(format!(
                    "stop criterion {name} = {v} must be finite and >= 0"
                )));
            }
        }
        Ok(())
    }

    /// The gradient criterion met by `g`, if any.
    pub fn gradient_met(&self, g: &[f64]) -> Option<StopReason> {
        let (gmax, gnorm) = norms(g);
        if gmax <= self.grad_max {
            Some(StopReason::GradientMaxNorm)
        } else if gnorm <= self.grad_norm {
            Some(StopReason::GradientNorm)
        } else {
            None
        }
    }

    /// The criterion that stops a minimizer before its next step, if any: the
    /// gradient criteria first, then the iteration and evaluation limits.
    pub fn before_step(
        &self,
        g: &[f64],
        iterations: usize,
        evaluations: usize,
    ) -> Option<StopReason> {
        self.gradient_met(g)
            .or_else(|| (iterations >= self.max_iterations).then_some(StopReason::MaxIterations))
            .or_else(|| (evaluations >= self.max_evaluations).then_some(StopReason::MaxEvaluations))
    }

    /// True when the energy change from `e0` to `e1` meets the criterion.
    pub fn energy_met(&self, e0: f64, e1: f64) -> bool {
        self.energy_change > 0.0
            && (e1 - e0).abs() <= self.energy_change * 0.5 * (e0.abs() + e1.abs()) + 1e-300
    }
}

/// Which criterion stopped a minimizer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StopReason {
    /// The gradient max-norm fell below [`StopCriteria::grad_max`] (converged).
    GradientMaxNorm,
    /// The gradient 2-norm fell below [`StopCriteria::grad_norm`] (converged).
    GradientNorm,
    /// The relative energy change fell below [`StopCriteria::energy_change`] (converged).
    EnergyChange,
    /// The iteration limit was reached (not converged).
    MaxIterations,
    /// The evaluation limit was reached (not converged).
    MaxEvaluations,
    /// The line search could not find an acceptable step (not converged; the
    /// point is the best found, often at the limit of floating-point precision).
    LineSearchFailed,
    /// No progress at the rounding floor (not converged): over
    /// [`STAGNATION_WINDOW`] accepted steps the energy did not fall by more than
    /// its rounding (`4 ε |E|`) and `max |g_i|` did not halve. A gradient
    /// tolerance below what the arithmetic can reach ends here instead of at
    /// the evaluation limit.
    Stagnated,
}

impl StopReason {
    /// True for the criteria that mean convergence.
    pub fn converged(self) -> bool {
        matches!(
            self,
            Self::GradientMaxNorm | Self::GradientNorm | Self::EnergyChange
        )
    }
}

/// The outcome of a minimization.
#[derive(Clone, Debug, PartialEq)]
pub struct MinResult {
    /// Final point (length `dim`).
    pub x: Vec<f64>,
    /// Objective value at `x`.
    pub energy: f64,
    /// Gradient at `x`.
    pub gradient: Vec<f64>,
    /// Number of iterations performed.
    pub iterations: usize,
    /// Number of objective (value + gradient) evaluations.
    pub evaluations: usize,
    /// The criterion that stopped the run.
    pub reason: StopReason,
}

impl MinResult {
    /// True when a convergence criterion (not a limit or a failure) stopped the run.
    pub fn converged(&self) -> bool {
        self.reason.converged()
    }
    /// `max_i |g_i|` at the final point.
    pub fn grad_max(&self) -> f64 {
        norms(&self.gradient).0
    }
    /// `|g|_2` at the final point.
    pub fn grad_norm(&self) -> f64 {
        norms(&self.gradient).1
    }
}

/// Accepted steps without progress after which L-BFGS and CG stop with
/// [`StopReason::Stagnated`].
pub const STAGNATION_WINDOW: usize = 100;

/// Watches accepted steps for progress (see [`StopReason::Stagnated`]): a step
/// makes progress when the energy has fallen by more than its rounding
/// (`4 ε |E|`), or `max |g_i|` has halved, since the last step that did.
pub(crate) struct Stagnation {
    /// Energy and `max |g_i|` at the last step that counted as progress.
    reference_energy: f64,
    reference_grad: f64,
    idle: usize,
}

impl Stagnation {
    /// Starts from the energy and gradient of the start point.
    pub fn new(energy: f64, g: &[f64]) -> Self {
        Self {
            reference_energy: energy,
            reference_grad: norms(g).0,
            idle: 0,
        }
    }

    /// Records an accepted step; true when the last [`STAGNATION_WINDOW`]
    /// steps made no progress.
    pub fn stalled(&mut self, energy: f64, g: &[f64]) -> bool {
        let gmax = norms(g).0;
        let e0 = self.reference_energy;
        if energy < e0 - 4.0 * f64::EPSILON * e0.abs() || gmax < 0.5 * self.reference_grad {
            self.reference_energy = energy;
            self.reference_grad = gmax;
            self.idle = 0;
        } else {
            self.idle += 1;
        }
        self.idle >= STAGNATION_WINDOW
    }
}

/// `(max_i |v_i|, |v|_2)`.
pub(crate) fn norms(v: &[f64]) -> (f64, f64) {
    let mut m = 0.0f64;
    let mut s = 0.0;
    for &x in v {
        m = m.max(x.abs());
        s += x * x;
    }
    (m, s.sqrt())
}

/// Dot product.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Checks a start point against an objective: right length, finite entries.
pub fn check_start(obj: &dyn Objective, x0: &[f64]) -> Result<()> {
    if x0.len() != obj.dim() {
        return Err(DsmError::shape(format!(
            "start point has {} entries, the objective has dim = {}",
            x0.len(),
            obj.dim()
        )));
    }
    check_finite("start point x0", x0)
}

/// Counts evaluations and enforces the evaluation limit.
pub(crate) struct Counter<'a> {
    pub obj: &'a dyn Objective,
    pub evaluations: usize,
}

impl Counter<'_> {
    pub fn eval(&mut self, x: &[f64], g: &mut [f64]) -> Result<f64> {
        self.evaluations += 1;
        self.obj.value_gradient(x, g)
    }
}

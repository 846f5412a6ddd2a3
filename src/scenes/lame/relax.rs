//! Relaxation to a stable wrinkled state from a perturbed flat state.
//!
//! **Method: shifted Newton** with the exact sparse Hessian of the free DOFs.
//! Each step solves `(H + τI) p = −g` by sparse Cholesky with the symbolic
//! factorisation computed once; `τ = 0` when `H` is positive definite, else
//! the smallest value of a ×4 ladder that factors (started from a quarter of
//! the previous step's shift, so a step costs 1–2 numeric factorisations).
//! With `τ` just above `−λ_min` the step amplifies the unstable wrinkle modes
//! by `1/(λ + τ)`, so a tiny perturbation grows to the wrinkle amplitude in a
//! few tens of steps; a strong-Wolfe line search (first trial `α = 1`) with
//! the step's largest component capped at `max_step` globalises it, and near
//! the minimum the shift vanishes and convergence is quadratic. Why not the
//! alternatives (measured in `docs/README-lame.md`): FIRE and damped
//! dynamics take a time step limited by the stiffest in-plane mode
//! (`Y/h²` against bending `B/h⁴` and the wrinkles' slow coarsening), i.e.
//! tens of thousands of gradient steps; plain `solve::newton` shifts by at
//! least `1e-3 max|H_ii|`, which is the *in-plane* scale (≈ 10³ × the `z`
//! block's), so its steps crawl along the unstable modes.
//!
//! After convergence the state is checked with [`crate::path::saddle::check`]
//! (negative Hessian eigenvalues on the free DOFs). If it is a saddle, it is
//! pushed along its lowest mode by `max_step` and relaxed again (at most
//! `max_pushes` times).
//!
//! **Restart.** Every `checkpoint_every` iterations (and at the end) the
//! caller's `checkpoint` closure receives the iteration and the full
//! coordinates; a run continued from such a state is the same run (Newton
//! keeps no history but `τ`).
//!
//! **Perturbations** (thesis Table 4.3 / Fig. 4.9 compare the two): a uniform
//! out-of-plane displacement `ζ = a` of every node, or independent uniform
//! random `ζ_i ∈ [−a, a]` (xorshift, seeded). The thesis applies a small
//! uniform or random *pressure*; a displacement is its quasi-static analogue.
//! With the uniform one, symmetry is broken only by the mesh (rings with
//! different node counts) and rounding, as in the thesis's ABAQUS runs.

// `!(a < b)` deliberately treats NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::time::Instant;

use faer::sparse::SparseColMat;

use super::Lame;
use crate::cholesky::{self, max_diag};
use crate::error::{DsmError, Result, Status};
use crate::mesh::XorShift;
use crate::path::saddle::{self, SaddleOptions};
use crate::progress::Progress;
use crate::solve::linesearch::{strong_wolfe, WolfeParams};
use crate::solve::{dot, fire, norms, Counter, Objective, StopCriteria};

/// The initial out-of-plane perturbation of the flat state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Perturbation {
    /// `ζ = amplitude` at every node.
    Uniform,
    /// `ζ_i` uniform in `[−amplitude, amplitude]`, seeded.
    Random,
}

/// The relaxation algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RelaxMethod {
    /// Shifted Newton (see the module docs): the default.
    Newton,
    /// FIRE on the free DOFs (for comparison; `max_iterations` counts FIRE steps).
    Fire,
}

/// Options of [`relax`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelaxOptions {
    /// Kind of perturbation (default random).
    pub perturbation: Perturbation,
    /// Perturbation amplitude (length; default 1e-3).
    pub amplitude: f64,
    /// Seed of the random perturbation (default 1).
    pub seed: u64,
    /// Algorithm (default Newton).
    pub method: RelaxMethod,
    /// Converged when `max |g| <= grad_tol` (force units; default 1e-7).
    pub grad_tol: f64,
    /// Iteration limit (default 400).
    pub max_iterations: usize,
    /// Largest change of any coordinate per step (length; default 0.05).
    pub max_step: f64,
    /// Pushes off saddles before giving up (default 3).
    pub max_pushes: usize,
    /// Call the checkpoint closure every this many iterations (0 = only at the end; default 10).
    pub checkpoint_every: usize,
    /// Lanczos steps of the final stability check (default 80).
    pub lanczos_steps: usize,
}

impl Default for RelaxOptions {
    fn default() -> Self {
        Self {
            perturbation: Perturbation::Random,
            amplitude: 1e-3,
            seed: 1,
            method: RelaxMethod::Newton,
            grad_tol: 1e-7,
            max_iterations: 400,
            max_step: 0.05,
            max_pushes: 3,
            checkpoint_every: 10,
            lanczos_steps: 80,
        }
    }
}

/// The result of [`relax`].
#[derive(Clone, Debug, PartialEq)]
pub struct RelaxReport {
    /// Full coordinates of the final state.
    pub x: Vec<f64>,
    /// Its total energy (elastic minus the work of the edge loads from rest).
    pub total_energy: f64,
    /// `max |g|` on the free DOFs at the end.
    pub grad_max: f64,
    /// True when `grad_max <= grad_tol`.
    pub converged: bool,
    /// Iterations (Newton steps or FIRE steps), all pushes included.
    pub iterations: usize,
    /// Numeric Cholesky factorisations (Newton).
    pub factorizations: usize,
    /// Negative Hessian eigenvalues at the end (0 = a stable minimum); `None` if not checked.
    pub negative_eigenvalues: Option<usize>,
    /// Lowest Hessian eigenvalues at the end (ascending).
    pub lowest_eigenvalues: Vec<f64>,
    /// Pushes off saddles.
    pub pushes: usize,
    /// `(iteration, total energy, max |g|, shift τ)` per iteration.
    pub history: Vec<(usize, f64, f64, f64)>,
    /// Seconds: iterations, stability checks.
    pub seconds: [f64; 2],
}

/// The flat state `flat` (full coordinates) with the perturbation of `opt` added to every `z`.
pub fn perturbed(flat: &[f64], opt: &RelaxOptions) -> Vec<f64> {
    let mut x = flat.to_vec();
    let mut rng = XorShift::new(opt.seed);
    for i in 0..x.len() / 3 {
        x[3 * i + 2] += match opt.perturbation {
            Perturbation::Uniform => opt.amplitude,
            Perturbation::Random => opt.amplitude * (2.0 * rng.next_f64() - 1.0),
        };
    }
    x
}

/// Cholesky of `H + τI` with a cached symbolic factorisation ([`cholesky`]),
/// counting the numeric factorisations.
#[derive(Default)]
struct Factorizer {
    symbolic: cholesky::SymbolicCache,
    count: usize,
}

impl Factorizer {
    fn factor(
        &mut self,
        h: &SparseColMat<usize, f64>,
        tau: f64,
    ) -> Result<Option<cholesky::Factor>> {
        // a pattern the symbolic step rejects is an error, not an indefinite matrix
        self.symbolic.get(h)?;
        self.count += 1;
        Ok(cholesky::factor(h, tau, Some(&self.symbolic)))
    }
}

/// Relaxes `lame` from full coordinates `start` (e.g. [`perturbed`] flat
/// state, or a checkpoint) to a stable state. `checkpoint(iteration, x)` is
/// called every `opt.checkpoint_every` iterations and at the end.
pub fn relax(
    lame: &Lame,
    start: &[f64],
    opt: &RelaxOptions,
    progress: &dyn Progress,
    checkpoint: &mut dyn FnMut(usize, &[f64]) -> Result<()>,
) -> Result<RelaxReport> {
    if !(opt.amplitude.is_finite() && opt.max_step > 0.0 && opt.grad_tol > 0.0) {
        return Err(DsmError::invalid(format!("invalid relax options {opt:?}")));
    }
    let p = &lame.problem;
    let offset = lame.load_offset();
    let mut y = p.restrict(start)?;
    let t0 = Instant::now();
    let mut history = Vec::new();
    let mut iterations = 0;
    let mut pushes = 0;
    let mut fact = Factorizer::default();
    let mut t_check = 0.0;
    let mut check = None;
    progress.start("relax", Some(opt.max_iterations as u64));
    loop {
        let grad_max = match opt.method {
            RelaxMethod::Newton => newton_loop(
                lame,
                &mut y,
                opt,
                &mut iterations,
                &mut fact,
                &mut history,
                progress,
                checkpoint,
            )?,
            RelaxMethod::Fire => {
                let fo = fire::FireOptions {
                    dt: 0.02,
                    dt_max: 0.2,
                    max_step: opt.max_step,
                    stop: StopCriteria {
                        grad_max: opt.grad_tol,
                        max_iterations: opt.max_iterations.saturating_sub(iterations),
                        ..StopCriteria::default()
                    },
                    ..fire::FireOptions::default()
                };
                let r = fire::minimize(p, &y, &fo)?;
                iterations += r.iterations;
                y = r.x.clone();
                history.push((iterations, r.energy + offset, r.grad_max(), 0.0));
                r.grad_max()
            }
        };
        if grad_max > opt.grad_tol {
            break;
        }
        let tc = Instant::now();
        progress.start("relax: stability check", None);
        let sopt = SaddleOptions {
            lanczos_steps: opt.lanczos_steps,
            ..SaddleOptions::default()
        };
        let c = saddle::check(p, &y, &sopt)?;
        progress.finish();
        t_check += tc.elapsed().as_secs_f64();
        let negative = c.negative;
        check = Some(c);
        if negative == 0 || pushes >= opt.max_pushes || iterations >= opt.max_iterations {
            break;
        }
        let modes = saddle::lowest_modes(p, &y, 1, &sopt)?;
        let Some(mode) = modes.first() else { break };
        let vmax = norms(&mode.vector).0.max(1e-300);
        for (yi, vi) in y.iter_mut().zip(&mode.vector) {
            *yi += opt.max_step * vi / vmax;
        }
        pushes += 1;
        progress.note(&format!(
            "relax: saddle with {negative} negative eigenvalues (lowest {:.3e}); push {pushes}",
            mode.value
        ));
        check = None;
    }
    progress.finish();
    let mut g = vec![0.0; y.len()];
    let e = p.value_gradient(&y, &mut g)?;
    let grad_max = norms(&g).0;
    let x = p.expand(&y)?;
    checkpoint(iterations, &x)?;
    Ok(RelaxReport {
        total_energy: e + offset,
        grad_max,
        converged: grad_max <= opt.grad_tol,
        iterations,
        factorizations: fact.count,
        negative_eigenvalues: check.as_ref().map(|c| c.negative),
        lowest_eigenvalues: check.map(|c| c.lowest).unwrap_or_default(),
        pushes,
        history,
        x,
        seconds: [t0.elapsed().as_secs_f64() - t_check, t_check],
    })
}

/// Shifted Newton until `max|g| <= grad_tol` or the iteration limit; returns the final `max|g|`.
#[allow(clippy::too_many_arguments)]
fn newton_loop(
    lame: &Lame,
    y: &mut Vec<f64>,
    opt: &RelaxOptions,
    iterations: &mut usize,
    fact: &mut Factorizer,
    history: &mut Vec<(usize, f64, f64, f64)>,
    progress: &dyn Progress,
    checkpoint: &mut dyn FnMut(usize, &[f64]) -> Result<()>,
) -> Result<f64> {
    let p = &lame.problem;
    let offset = lame.load_offset();
    let mut c = Counter {
        obj: p,
        evaluations: 0,
    };
    let mut g = vec![0.0; y.len()];
    let mut f = c.eval(y, &mut g)?;
    let mut tau = 0.0f64;
    let wolfe = WolfeParams::new(0.9);
    loop {
        let gmax = norms(&g).0;
        if gmax <= opt.grad_tol || *iterations >= opt.max_iterations {
            return Ok(gmax);
        }
        let h = p.hessian_free(y)?;
        let tau_min = 1e-9 * max_diag(&h).max(1e-300);
        let mut trial = if tau / 4.0 < tau_min { 0.0 } else { tau / 4.0 };
        let llt = loop {
            if let Some(l) = fact.factor(&h, trial)? {
                break l;
            }
            trial = if trial == 0.0 { tau_min } else { 4.0 * trial };
            if trial > 1e12 * tau_min {
                return Err(DsmError::new(
                    Status::NumericalFailure,
                    "relax: no positive-definite shift of the Hessian found",
                ));
            }
        };
        tau = trial;
        let n = y.len();
        let mut rhs = faer::Mat::<f64>::from_fn(n, 1, |i, _| -g[i]);
        llt.solve_in_place(rhs.as_mut());
        let dir: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        let d0 = dot(&g, &dir);
        if !(d0 < 0.0) {
            return Err(DsmError::new(
                Status::NumericalFailure,
                "relax: the shifted Newton step is not a descent direction",
            ));
        }
        let alpha_max = (opt.max_step / norms(&dir).0.max(1e-300)).min(1e20);
        let ls = strong_wolfe(
            &mut c,
            y,
            f,
            d0,
            &dir,
            1.0f64.min(alpha_max),
            alpha_max,
            &wolfe,
        )?;
        *iterations += 1;
        let Some(out) = ls else {
            // rounding limit: report where we are
            return Ok(gmax);
        };
        *y = out.trial.x;
        f = out.trial.f;
        g = out.trial.g;
        let gm = norms(&g).0;
        history.push((*iterations, f + offset, gm, tau));
        progress.update(
            *iterations as u64,
            &format!(
                "E = {:.10e}, max|g| = {gm:.2e}, shift {tau:.1e}",
                f + offset
            ),
        );
        if opt.checkpoint_every > 0 && iterations.is_multiple_of(opt.checkpoint_every) {
            checkpoint(*iterations, &p.expand(y)?)?;
        }
    }
}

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

use super::krylov::LeanHessian;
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

impl Perturbation {
    /// Short name (`"uniform"`, `"random"`), as in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Perturbation::Uniform => "uniform",
            Perturbation::Random => "random",
        }
    }
}

impl std::str::FromStr for Perturbation {
    type Err = DsmError;
    /// Parses [`Perturbation::name`]'s names: `uniform`, `random`.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "uniform" => Ok(Perturbation::Uniform),
            "random" => Ok(Perturbation::Random),
            other => Err(DsmError::invalid(format!(
                "perturbation must be random or uniform (got {other})"
            ))),
        }
    }
}

/// The relaxation algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RelaxMethod {
    /// [`RelaxMethod::Newton`] up to [`RelaxOptions::lean_above_nodes`]
    /// nodes, [`RelaxMethod::Lbfgs`] above (the faster of the two lean
    /// methods as measured in `docs/README-lame.md`): the default.
    Auto,
    /// Shifted Newton with the sparse Cholesky of the full Hessian (see the module docs).
    Newton,
    /// Shifted Newton with the step by PCG on exact Hessian products
    /// ([`super::krylov`]): the memory-lean method.
    Krylov,
    /// L-BFGS preconditioned by the block preconditioner of [`super::krylov`]:
    /// memory-lean like [`RelaxMethod::Krylov`], more iterations but each far
    /// cheaper (no Krylov solve).
    Lbfgs,
    /// FIRE on the free DOFs (for comparison; `max_iterations` counts FIRE steps).
    Fire,
}

/// Peak memory per node of a direct relaxation ([`RelaxMethod::Newton`]: the
/// sparse Cholesky fill of the full free Hessian): 31 KiB measured on a
/// Table 4.4 row (`docs/README-lame.md`), 13–20 kB on the Table 4.1 meshes.
pub const DIRECT_BYTES_PER_NODE: f64 = 32.0 * 1024.0;
/// Peak memory per node of a memory-lean relaxation ([`RelaxMethod::Krylov`],
/// [`RelaxMethod::Lbfgs`]): 9.0–9.8 KiB measured.
pub const LEAN_BYTES_PER_NODE: f64 = 10.0 * 1024.0;
/// Peak memory per node of the direct flat state and of FIRE (the in-plane
/// Newton factors the free-DOF Hessian at `z = 0`; about 13 kB measured).
pub const FLAT_BYTES_PER_NODE: f64 = 16.0 * 1024.0;

impl RelaxMethod {
    /// Peak memory per node of a relaxation by this method (resolved; see
    /// [`DIRECT_BYTES_PER_NODE`], [`LEAN_BYTES_PER_NODE`]).
    pub fn bytes_per_node(self) -> f64 {
        match self {
            RelaxMethod::Auto | RelaxMethod::Newton => DIRECT_BYTES_PER_NODE,
            RelaxMethod::Krylov | RelaxMethod::Lbfgs => LEAN_BYTES_PER_NODE,
            RelaxMethod::Fire => FLAT_BYTES_PER_NODE,
        }
    }
    /// Short name (`"auto"`, `"newton"`, `"krylov"`, `"lbfgs"`, `"fire"`).
    pub fn name(self) -> &'static str {
        match self {
            RelaxMethod::Auto => "auto",
            RelaxMethod::Newton => "newton",
            RelaxMethod::Krylov => "krylov",
            RelaxMethod::Lbfgs => "lbfgs",
            RelaxMethod::Fire => "fire",
        }
    }
    /// The method used on a scene of `nodes` nodes ([`RelaxMethod::Auto`] resolved).
    pub fn resolve(self, nodes: usize, lean_above_nodes: usize) -> Self {
        match self {
            RelaxMethod::Auto if nodes > lean_above_nodes => RelaxMethod::Lbfgs,
            RelaxMethod::Auto => RelaxMethod::Newton,
            m => m,
        }
    }
    /// True for the methods without a factor of the full Hessian.
    pub fn is_lean(self) -> bool {
        matches!(self, RelaxMethod::Krylov | RelaxMethod::Lbfgs)
    }
}

impl std::str::FromStr for RelaxMethod {
    type Err = DsmError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(RelaxMethod::Auto),
            "newton" => Ok(RelaxMethod::Newton),
            "krylov" => Ok(RelaxMethod::Krylov),
            "lbfgs" => Ok(RelaxMethod::Lbfgs),
            "fire" => Ok(RelaxMethod::Fire),
            other => Err(DsmError::invalid(format!(
                "the relaxation method must be auto, newton, krylov, lbfgs or fire (got {other})"
            ))),
        }
    }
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
    /// Algorithm (default [`RelaxMethod::Auto`]).
    pub method: RelaxMethod,
    /// [`RelaxMethod::Auto`] takes the lean method above this many nodes (default 10 000).
    pub lean_above_nodes: usize,
    /// PCG iteration limit per Krylov step (default 400).
    pub max_pcg: usize,
    /// Correction pairs of [`RelaxMethod::Lbfgs`] (default 10).
    pub lbfgs_memory: usize,
    /// [`RelaxMethod::Lbfgs`] refreshes its preconditioner every this many iterations (default 20).
    pub lbfgs_refresh: usize,
    /// Converged when `max |g| <= grad_tol` (force units; default 1e-7).
    pub grad_tol: f64,
    /// Iteration limit (default 400; Newton, Krylov and FIRE steps).
    pub max_iterations: usize,
    /// Iteration limit of [`RelaxMethod::Lbfgs`] (default 40 000).
    pub lbfgs_max_iterations: usize,
    /// Largest change of any coordinate per step (length; default 0.05).
    pub max_step: f64,
    /// Pushes off saddles before giving up (default 3).
    pub max_pushes: usize,
    /// Call the checkpoint closure every this many iterations (0 = only at the end; default 10).
    pub checkpoint_every: usize,
    /// Lanczos steps of the final stability check (default 80; shift-invert, direct methods).
    pub lanczos_steps: usize,
    /// Lanczos steps of the lean methods' stability check (default 400; preconditioned,
    /// without reorthogonalisation, see [`crate::linalg::pencil`]).
    pub pencil_steps: usize,
}

impl Default for RelaxOptions {
    fn default() -> Self {
        Self {
            perturbation: Perturbation::Random,
            amplitude: 1e-3,
            seed: 1,
            method: RelaxMethod::Auto,
            lean_above_nodes: 10_000,
            max_pcg: 400,
            lbfgs_memory: 10,
            lbfgs_refresh: 20,
            grad_tol: 1e-7,
            max_iterations: 400,
            lbfgs_max_iterations: 40_000,
            max_step: 0.05,
            max_pushes: 3,
            checkpoint_every: 10,
            lanczos_steps: 80,
            pencil_steps: 400,
        }
    }
}

/// The result of [`relax`].
#[derive(Clone, Debug, PartialEq)]
pub struct RelaxReport {
    /// The method used ([`RelaxMethod::Auto`] resolved).
    pub method: RelaxMethod,
    /// Hessian-vector products (lean methods: PCG and Lanczos).
    pub products: usize,
    /// How stability was checked: `"dense"` or `"lanczos"` (shift-invert, direct
    /// methods), `"pencil-lanczos"` (preconditioned, lean methods).
    pub check_method: &'static str,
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
    /// Lowest Hessian eigenvalues at the end (ascending; lean methods: the
    /// Rayleigh quotients `xᵀHx/xᵀx` of the lowest pencil Ritz vectors, upper
    /// bounds on the eigenvalues).
    pub lowest_eigenvalues: Vec<f64>,
    /// Lean methods: the lowest Ritz value `θ` of `H x = θ P x` and its residual.
    pub pencil_lowest: Option<(f64, f64)>,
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

/// The outcome of a stability check: negative eigenvalues, the lowest
/// (estimates), the lowest pencil value with its residual (lean methods),
/// and the direction of the lowest mode (free DOFs) when it is unstable.
struct Stability {
    negative: usize,
    lowest: Vec<f64>,
    pencil: Option<(f64, f64)>,
    mode: Option<Vec<f64>>,
    method: &'static str,
}

/// Stability at free DOFs `y`: shift-invert Lanczos on the full Hessian
/// (direct methods) or preconditioned Lanczos on products (lean ones).
fn stability(
    lame: &Lame,
    y: &[f64],
    lean: Option<&mut LeanHessian<'_>>,
    opt: &RelaxOptions,
) -> Result<Stability> {
    let p = &lame.problem;
    let sopt = SaddleOptions {
        lanczos_steps: opt.lanczos_steps,
        ..SaddleOptions::default()
    };
    match lean {
        None => {
            let c = saddle::check(p, y, &sopt)?;
            let mode = if c.negative > 0 {
                saddle::lowest_modes(p, y, 1, &sopt)?
                    .into_iter()
                    .next()
                    .map(|m| m.vector)
            } else {
                None
            };
            Ok(Stability {
                negative: c.negative,
                lowest: c.lowest,
                pencil: None,
                mode,
                method: c.method,
            })
        }
        Some(lean) => {
            let pairs = lean.lowest_pairs(y, opt.pencil_steps, 6)?;
            let negative = pairs.iter().filter(|q| q.value < -1e-8).count();
            Ok(Stability {
                negative,
                lowest: pairs.iter().map(|q| q.rayleigh).collect(),
                pencil: pairs.first().map(|q| (q.value, q.residual)),
                mode: (negative > 0)
                    .then(|| pairs.first().map(|q| q.vector.clone()))
                    .flatten(),
                method: "pencil-lanczos",
            })
        }
    }
}

/// Relaxes `lame` from full coordinates `start` (e.g. [`perturbed`] flat
/// state, or a checkpoint) to a stable state. `flat` is the flat state's
/// full coordinates ([`Lame::flat_state`]; length `3 nnode`): the lean
/// methods factor their in-plane preconditioner block there, never at
/// `start`, whose in-plane part may be far from it (a checkpoint taken
/// mid-way can hold crushed triangles, where that block is indefinite).
/// `checkpoint(iteration, x)` is called every `opt.checkpoint_every`
/// iterations and at the end.
pub fn relax(
    lame: &Lame,
    flat: &[f64],
    start: &[f64],
    opt: &RelaxOptions,
    progress: &dyn Progress,
    checkpoint: &mut dyn FnMut(usize, &[f64]) -> Result<()>,
) -> Result<RelaxReport> {
    if !(opt.amplitude.is_finite()
        && opt.max_step > 0.0
        && opt.grad_tol > 0.0
        && opt.max_pcg > 0
        && opt.lbfgs_memory > 0
        && opt.lbfgs_refresh > 0
        && opt.lanczos_steps > 1
        && opt.pencil_steps > 1)
    {
        return Err(DsmError::invalid(format!("invalid relax options {opt:?}")));
    }
    let ndof = 3 * lame.nnode();
    if flat.len() != ndof || start.len() != ndof {
        return Err(DsmError::shape(format!(
            "relax: flat and start must hold 3 nnode = {ndof} coordinates (got {} and {})",
            flat.len(),
            start.len()
        )));
    }
    if let Some(i) = flat.iter().skip(2).step_by(3).position(|z| *z != 0.0) {
        return Err(DsmError::invalid(format!(
            "relax: flat is not a flat state (node {i} has z = {})",
            flat[3 * i + 2]
        )));
    }
    let method = opt.method.resolve(lame.nnode(), opt.lean_above_nodes);
    let p = &lame.problem;
    let offset = lame.load_offset();
    let mut y = p.restrict(start)?;
    let t0 = Instant::now();
    let mut history = Vec::new();
    let mut iterations = 0;
    let mut pushes = 0;
    let mut fact = Factorizer::default();
    let mut lean = if method.is_lean() {
        Some(LeanHessian::new(lame, flat)?)
    } else {
        None
    };
    let mut t_check = 0.0;
    let mut check = None;
    let limit = if method == RelaxMethod::Lbfgs {
        opt.lbfgs_max_iterations
    } else {
        opt.max_iterations
    };
    progress.start("relax", Some(limit as u64));
    loop {
        let grad_max = match (method, lean.as_mut()) {
            (RelaxMethod::Krylov, Some(lean)) => {
                let max_pcg = opt.max_pcg;
                let mut dir = |y: &[f64], g: &[f64], tau: f64| {
                    lean.assemble(y)?;
                    let (d, t, _) = lean.direction(g, tau, max_pcg)?;
                    Ok((d, t))
                };
                newton_loop(
                    lame,
                    &mut y,
                    opt,
                    &mut iterations,
                    &mut dir,
                    &mut history,
                    progress,
                    checkpoint,
                )?
            }
            (RelaxMethod::Lbfgs, Some(lean)) => lbfgs_loop(
                lame,
                &mut y,
                opt,
                &mut iterations,
                lean,
                &mut history,
                progress,
                checkpoint,
            )?,
            (RelaxMethod::Fire, _) => {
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
            _ => {
                let mut dir =
                    |y: &[f64], g: &[f64], tau: f64| direct_direction(p, &mut fact, y, g, tau);
                newton_loop(
                    lame,
                    &mut y,
                    opt,
                    &mut iterations,
                    &mut dir,
                    &mut history,
                    progress,
                    checkpoint,
                )?
            }
        };
        if grad_max > opt.grad_tol {
            break;
        }
        let tc = Instant::now();
        progress.start("relax: stability check", None);
        let c = stability(lame, &y, lean.as_mut(), opt)?;
        progress.finish();
        t_check += tc.elapsed().as_secs_f64();
        let negative = c.negative;
        let mode = c.mode.clone();
        let lowest = c.lowest.first().copied().unwrap_or(f64::NAN);
        check = Some(c);
        if negative == 0 || pushes >= opt.max_pushes || iterations >= limit {
            break;
        }
        let Some(mode) = mode else { break };
        let vmax = norms(&mode).0.max(1e-300);
        for (yi, vi) in y.iter_mut().zip(&mode) {
            *yi += opt.max_step * vi / vmax;
        }
        pushes += 1;
        progress.note(&format!(
            "relax: saddle with {negative} negative eigenvalues (lowest {lowest:.3e}); push {pushes}"
        ));
        check = None;
    }
    progress.finish();
    let mut g = vec![0.0; y.len()];
    let e = p.value_gradient(&y, &mut g)?;
    let grad_max = norms(&g).0;
    let x = p.expand(&y)?;
    checkpoint(iterations, &x)?;
    let (factorizations, products) = match &lean {
        Some(l) => (l.factorizations, l.products()),
        None => (fact.count, 0),
    };
    Ok(RelaxReport {
        method,
        products,
        check_method: check.as_ref().map_or("", |c| c.method),
        total_energy: e + offset,
        grad_max,
        converged: grad_max <= opt.grad_tol,
        iterations,
        factorizations,
        negative_eigenvalues: check.as_ref().map(|c| c.negative),
        pencil_lowest: check.as_ref().and_then(|c| c.pencil),
        lowest_eigenvalues: check.map(|c| c.lowest).unwrap_or_default(),
        pushes,
        history,
        x,
        seconds: [t0.elapsed().as_secs_f64() - t_check, t_check],
    })
}

/// The direct shifted Newton direction: `(H + τI) p = −g` by sparse Cholesky
/// of the full free Hessian, `τ` the smallest of the ×4 ladder from
/// `previous / 4` that factors. Returns `(p, τ)`.
fn direct_direction(
    p: &crate::problem::Problem,
    fact: &mut Factorizer,
    y: &[f64],
    g: &[f64],
    previous: f64,
) -> Result<(Vec<f64>, f64)> {
    let h = p.hessian_free(y)?;
    let tau_min = 1e-9 * max_diag(&h).max(1e-300);
    let mut trial = if previous / 4.0 < tau_min {
        0.0
    } else {
        previous / 4.0
    };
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
    drop(h);
    let n = y.len();
    let mut rhs = faer::Mat::<f64>::from_fn(n, 1, |i, _| -g[i]);
    llt.solve_in_place(rhs.as_mut());
    Ok(((0..n).map(|i| rhs[(i, 0)]).collect(), trial))
}

/// A direction `(p, τ)` from `(y, g, previous τ)`.
type DirectionFn<'a> = dyn FnMut(&[f64], &[f64], f64) -> Result<(Vec<f64>, f64)> + 'a;

/// Shifted Newton (direction from `direction`) until `max|g| <= grad_tol` or
/// the iteration limit; returns the final `max|g|`.
#[allow(clippy::too_many_arguments)]
fn newton_loop(
    lame: &Lame,
    y: &mut Vec<f64>,
    opt: &RelaxOptions,
    iterations: &mut usize,
    direction: &mut DirectionFn<'_>,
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
        let (dir, t) = direction(y, &g, tau)?;
        tau = t;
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

/// L-BFGS (two-loop recursion, Nocedal & Wright Algorithm 7.4) with the
/// initial matrix `γ P⁻¹`, `P` the block preconditioner of
/// [`super::krylov`] refreshed (re-assembled at the current state, shift
/// ladder from a quarter of the last shift) every `opt.lbfgs_refresh`
/// iterations, `γ = sᵀy / yᵀP⁻¹y` of the newest pair. A direction that is
/// not a descent one, or a failed line search, drops the pairs and refreshes
/// `P`; a second failure in a row ends the loop. Returns the final `max|g|`.
#[allow(clippy::too_many_arguments)]
fn lbfgs_loop(
    lame: &Lame,
    y: &mut Vec<f64>,
    opt: &RelaxOptions,
    iterations: &mut usize,
    lean: &mut LeanHessian<'_>,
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
    let n = y.len();
    let mut g = vec![0.0; n];
    let mut f = c.eval(y, &mut g)?;
    let mut tau = 0.0f64;
    let mut since_refresh = usize::MAX;
    let mut pairs: std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)> =
        std::collections::VecDeque::new();
    let mut gamma = 1.0;
    let mut failed = false;
    let wolfe = WolfeParams::new(0.9);
    let mut pq = vec![0.0; n];
    loop {
        let gmax = norms(&g).0;
        if gmax <= opt.grad_tol || *iterations >= opt.lbfgs_max_iterations {
            return Ok(gmax);
        }
        if since_refresh >= opt.lbfgs_refresh {
            lean.assemble(y)?;
            tau = lean.refresh_preconditioner(tau)?;
            since_refresh = 0;
        }
        // two-loop recursion: dir = −H_k g with H_k⁰ = γ P⁻¹
        let mut q = g.clone();
        let mut alphas = Vec::with_capacity(pairs.len());
        for (s, yv, rho) in pairs.iter().rev() {
            let a = rho * dot(s, &q);
            q.iter_mut().zip(yv).for_each(|(qi, yi)| *qi -= a * yi);
            alphas.push(a);
        }
        lean.apply_preconditioner(&q, &mut pq)?;
        let mut r: Vec<f64> = pq.iter().map(|v| gamma * v).collect();
        for ((s, yv, rho), a) in pairs.iter().zip(alphas.iter().rev()) {
            let b = rho * dot(yv, &r);
            r.iter_mut().zip(s).for_each(|(ri, si)| *ri += (a - b) * si);
        }
        let dir: Vec<f64> = r.iter().map(|v| -v).collect();
        let d0 = dot(&g, &dir);
        let ls = if d0 < 0.0 {
            let alpha_max = (opt.max_step / norms(&dir).0.max(1e-300)).min(1e20);
            strong_wolfe(
                &mut c,
                y,
                f,
                d0,
                &dir,
                1.0f64.min(alpha_max),
                alpha_max,
                &wolfe,
            )?
        } else {
            None
        };
        let Some(out) = ls else {
            if failed {
                return Ok(gmax);
            }
            failed = true;
            pairs.clear();
            gamma = 1.0;
            since_refresh = usize::MAX;
            continue;
        };
        failed = false;
        *iterations += 1;
        since_refresh += 1;
        let s: Vec<f64> = out
            .trial
            .x
            .iter()
            .zip(y.iter())
            .map(|(a, b)| a - b)
            .collect();
        let yv: Vec<f64> = out.trial.g.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy = dot(&s, &yv);
        if sy > 1e-12 * dot(&s, &s).sqrt() * dot(&yv, &yv).sqrt() {
            lean.apply_preconditioner(&yv, &mut pq)?;
            let ypy = dot(&yv, &pq);
            if ypy > 0.0 {
                gamma = sy / ypy;
            }
            if pairs.len() == opt.lbfgs_memory {
                pairs.pop_front();
            }
            pairs.push_back((s, yv, 1.0 / sy));
        }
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

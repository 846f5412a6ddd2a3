//! Stable states of the compressed cylinder (thesis §3.4.2, Fig. 3.11):
//! seeds, relaxation, the stability check and the catalogue of distinct minima.
//!
//! Seeds:
//! - [`probe`]: the thesis's local probe (§3.3.4, Fig. 3.12A): a spherical
//!   indenter (LAMMPS `fix indent`, K = 100 Y, radius 0.08 R0) is pushed
//!   radially into a state at (θ, z) in steps of t/4, each relaxed by Newton,
//!   until the shell snaps off it (its force drops to ≤ 0 after being
//!   positive) or the travel reaches 20 t; then it is removed and the last
//!   state relaxed. The probing states give the probe energy curve and a band
//!   from the start state to the released one;
//! - [`mode_seeds`]: the unbuckled state plus ± a low Hessian mode of it,
//!   scaled to a largest radial component of `amplitude`;
//! - [`random_seed`]: the unbuckled state plus a few inward Gaussian bumps
//!   (depth 2–5 t, width 0.15 R0) at random positions (deterministic
//!   generator).
//!
//! [`relax`] runs Newton on the exact sparse Hessian and counts negative
//! eigenvalues on the free DOFs; a state with one is pushed off along it
//! (both signs) and relaxed again. [`Catalogue::insert`] rejects duplicates:
//! same `E_r` within `energy_tol` and radial fields within `shape_tol`
//! (RMS, length) up to rotation and reflection ([`super::label::shape_distance`]).

use std::f64::consts::PI;

use super::label::{self, Label, LabelOptions};
use super::Cylinder;
use crate::error::Result;
use crate::mesh::XorShift;
use crate::path::saddle::{self, lowest_modes, SaddleOptions};
use crate::problem::Indenter;
use crate::progress::Progress;
use crate::solve::MinResult;

/// Eigen-solver options of the stability checks (dense up to 1500 free DOFs,
/// shift-invert Lanczos beyond).
pub fn eig_options() -> SaddleOptions {
    SaddleOptions {
        dense_limit: 1500,
        lanczos_steps: 40,
        ..Default::default()
    }
}

/// A relaxed stationary state.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Free-DOF coordinates.
    pub x: Vec<f64>,
    /// `E_r` (energy / kb).
    pub energy_r: f64,
    /// Radial displacement per node.
    pub w: Vec<f64>,
    /// Dimple label.
    pub label: Label,
    /// Negative Hessian eigenvalues on the free DOFs.
    pub negative: usize,
    /// Lowest Hessian eigenvalue found (energy / length²).
    pub lowest: f64,
    /// True when Newton met the force tolerance.
    pub converged: bool,
}

/// Labels and checks a relaxed state.
pub fn describe(cyl: &Cylinder, min: &MinResult) -> Result<State> {
    let w = cyl.radial_displacement(&min.x)?;
    let check = saddle::check(cyl.problem(), &min.x, &eig_options())?;
    Ok(State {
        label: label::label(&cyl.lattice(), &w, &label_options(cyl)),
        energy_r: cyl.energy_r(min.energy),
        w,
        negative: check.negative,
        lowest: check.lowest.first().copied().unwrap_or(f64::NAN),
        x: min.x.clone(),
        converged: min.converged(),
    })
}

/// Label thresholds of the scene: absolute depth t/2.
pub fn label_options(cyl: &Cylinder) -> LabelOptions {
    LabelOptions {
        abs: 0.5 * cyl.thickness,
        ..Default::default()
    }
}

/// `x` moved along `v` (same length as `x`) so that its largest change is
/// `step` (length; negative: the other way): `x + step · v / max|v_i|`.
pub(crate) fn pushed_along(x: &[f64], v: &[f64], step: f64) -> Vec<f64> {
    let vmax = v.iter().fold(0.0f64, |m, a| m.max(a.abs())).max(1e-300);
    x.iter().zip(v).map(|(a, d)| a + step * d / vmax).collect()
}

/// The states [`relax`]ed from the saddle `x` pushed by −t/2 and +t/2 along
/// its unstable mode (the lowest Hessian mode); `None` when no mode converged.
pub(crate) fn descents(cyl: &Cylinder, x: &[f64]) -> Result<Option<[State; 2]>> {
    let modes = lowest_modes(cyl.problem(), x, 1, &eig_options())?;
    let Some(v) = modes.first() else {
        return Ok(None);
    };
    let half = 0.5 * cyl.thickness;
    let minus = relax(cyl, &pushed_along(x, &v.vector, -half))?;
    let plus = relax(cyl, &pushed_along(x, &v.vector, half))?;
    Ok(Some([minus, plus]))
}

/// Newton from `y0`; when the result has negative eigenvalues, pushed along
/// the lowest mode (amplitude t, then −t) and relaxed again (at most twice).
pub fn relax(cyl: &Cylinder, y0: &[f64]) -> Result<State> {
    let mut st = describe(cyl, &cyl.minimise(y0)?)?;
    for _ in 0..2 {
        if st.negative == 0 {
            break;
        }
        let modes = lowest_modes(cyl.problem(), &st.x, 1, &eig_options())?;
        let Some(m) = modes.first() else { break };
        let mut best: Option<State> = None;
        for sign in [1.0, -1.0] {
            let y = pushed_along(&st.x, &m.vector, sign * cyl.thickness);
            let s = describe(cyl, &cyl.minimise(&y)?)?;
            if best.as_ref().is_none_or(|b| s.energy_r < b.energy_r) {
                best = Some(s);
            }
        }
        st = best.expect("two tries");
    }
    Ok(st)
}

/// One probing step.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeSample {
    /// Indenter travel from first contact (length).
    pub travel: f64,
    /// Inward radial force of the indenter on the shell (force).
    pub force: f64,
    /// Elastic `E_r` of the shell (indenter energy excluded).
    pub energy_r: f64,
    /// The relaxed state under the indenter (free DOFs).
    pub state: Vec<f64>,
}

/// A probe run: the samples and the released state.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// Azimuth θ (radians) and rest height z of the indenter's axis.
    pub at: (f64, f64),
    /// Samples from the start state (travel 0) to the last push.
    pub samples: Vec<ProbeSample>,
    /// The state after removing the indenter.
    pub released: State,
    /// True when the shell snapped off the indenter (force ≤ 0 after being positive).
    pub snapped: bool,
}

/// Indenter radius of the probe (0.08 R0, as the thesis's 2.35 mm on 28.6 mm).
pub fn probe_radius(cyl: &Cylinder) -> f64 {
    0.08 * cyl.scene.radius
}

/// Where a probe stands after an accepted step: enough to resume it.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeStep {
    /// The step reached (1-based; the travel is `step · t / 4`).
    pub step: usize,
    /// True once the indenter's force has been positive.
    pub pushed: bool,
    /// The relaxed state under the indenter at this step (free DOFs).
    pub y: Vec<f64>,
}

/// Steps of a probe at most (travel 20 t).
pub const PROBE_STEPS: usize = 80;

/// The local probe at azimuth `theta` and rest height `z` from state `from`
/// (see the module docs).
pub fn probe(
    cyl: &mut Cylinder,
    from: &[f64],
    theta: f64,
    z: f64,
    progress: &dyn Progress,
) -> Result<Probe> {
    let mut go_on = |_: &Cylinder, _: &ProbeStep, _: &ProbeSample| Ok(true);
    let run = probe_resumable(cyl, from, theta, z, None, &mut go_on, progress)?;
    Ok(run.expect("a probe that is never stopped finishes"))
}

/// [`probe`], resumable: `on_step` is called after every accepted step with
/// the scene, where the probe stands and that step's sample (a caller
/// checkpoints it there; the step at which the shell snaps off is not
/// reported, the release follows it), and returns false to stop the probe, which then returns
/// `Ok(None)` with the indenter removed. `resume` (a [`ProbeStep`] an
/// earlier `on_step` was given for the same `from`, `theta` and `z`) starts
/// at that step instead of travel 0: the first sample is then the resumed
/// state, and the steps after it are those an uninterrupted probe takes.
pub fn probe_resumable(
    cyl: &mut Cylinder,
    from: &[f64],
    theta: f64,
    z: f64,
    resume: Option<&ProbeStep>,
    on_step: &mut dyn FnMut(&Cylinder, &ProbeStep, &ProbeSample) -> Result<bool>,
    progress: &dyn Progress,
) -> Result<Option<Probe>> {
    let dim = cyl.problem().free_dofs().len();
    if from.len() != dim || resume.is_some_and(|r| r.y.len() != dim) {
        return Err(crate::error::DsmError::shape(format!(
            "a probe's start and resumed states hold the scene's {dim} free DOFs"
        )));
    }
    if let Some(r) = resume.filter(|r| r.step == 0 || r.step > PROBE_STEPS) {
        return Err(crate::error::DsmError::invalid(format!(
            "a probe resumes at a step from 1 to {PROBE_STEPS} (got {})",
            r.step
        )));
    }
    let t = cyl.thickness;
    let r_ind = probe_radius(cyl);
    let zc = cyl.lambda() * z;
    let (c, s) = (theta.cos(), theta.sin());
    // radius of the surface under the indenter in the start state
    let x = cyl.expand(from)?;
    let near = (0..cyl.nnode())
        .min_by(|&a, &b| {
            let d = |n: usize| {
                let p = &x[3 * n..3 * n + 3];
                (p[0] - cyl.scene.radius * c).powi(2)
                    + (p[1] - cyl.scene.radius * s).powi(2)
                    + (p[2] - zc).powi(2)
            };
            d(a).total_cmp(&d(b))
        })
        .expect("nodes");
    let r_surface = (x[3 * near].powi(2) + x[3 * near + 1].powi(2)).sqrt();
    let centre = |travel: f64| {
        let r = r_surface + r_ind - travel;
        [r * c, r * s, zc]
    };
    let travel_at = |step: usize| 0.25 * t * step as f64;
    let k = 100.0 * cyl.scene.young;
    let first = resume.map_or(0, |r| r.step);
    cyl.problem_mut()
        .set_indenter(Some(Indenter::new(centre(travel_at(first)), r_ind, k)?));
    let mut y = resume.map_or_else(|| from.to_vec(), |r| r.y.clone());
    let mut pushed = resume.is_some_and(|r| r.pushed);
    let mut snapped = false;
    let mut stopped = false;
    let mut samples = Vec::new();
    progress.start("probe", Some(PROBE_STEPS as u64));
    let run = (|| {
        // the first sample: the start state (no contact yet) or the resumed one
        let force = if resume.is_some() {
            let f = cyl.problem().indenter_force(&y)?;
            -(f[0] * c + f[1] * s)
        } else {
            0.0
        };
        samples.push(ProbeSample {
            travel: travel_at(first),
            force,
            energy_r: cyl.energy_r(cyl.problem().elastic_energy(&y)?),
            state: y.clone(),
        });
        for step in first + 1..=PROBE_STEPS {
            let travel = travel_at(step);
            if let Some(ind) = cyl.problem_mut().indenter_mut() {
                ind.move_to(centre(travel));
            }
            let r = cyl.minimise(&y)?;
            let (its, reason) = (r.iterations, r.reason);
            y = r.x;
            let f = cyl.problem().indenter_force(&y)?;
            let force = -(f[0] * c + f[1] * s);
            let sample = ProbeSample {
                travel,
                force,
                energy_r: cyl.energy_r(cyl.problem().elastic_energy(&y)?),
                state: y.clone(),
            };
            progress.update(
                step as u64,
                &format!("travel {travel:.2}, force {force:.3e}, Newton {its} ({reason:?})"),
            );
            if force > 0.0 {
                pushed = true;
            } else if pushed {
                // snapped off: the release follows (a kill before it redoes this step)
                snapped = true;
                samples.push(sample);
                break;
            }
            let at = ProbeStep {
                step,
                pushed,
                y: y.clone(),
            };
            let go_on = on_step(cyl, &at, &sample)?;
            samples.push(sample);
            if !go_on {
                stopped = true;
                break;
            }
        }
        Ok(())
    })();
    progress.finish();
    cyl.problem_mut().set_indenter(None);
    run?;
    if stopped {
        return Ok(None);
    }
    let released = relax(cyl, &y)?;
    Ok(Some(Probe {
        at: (theta, z),
        samples,
        released,
        snapped,
    }))
}

/// Unit-free scaling of a mode: the free-DOF vector `v` times `amplitude / max|radial component|`.
fn scaled_radially(cyl: &Cylinder, v: &[f64], amplitude: f64) -> Vec<f64> {
    let free = cyl.problem().free_dofs();
    let x = cyl.problem().reference();
    let mut full = vec![0.0; x.len()];
    for (k, &i) in free.iter().enumerate() {
        full[i] = v[k];
    }
    let mut amax = 0.0f64;
    for n in 0..cyl.nnode() {
        let (px, py) = (x[3 * n], x[3 * n + 1]);
        let r = (px * px + py * py).sqrt().max(1e-300);
        amax = amax.max(((full[3 * n] * px + full[3 * n + 1] * py) / r).abs());
    }
    let f = amplitude / amax.max(1e-300);
    v.iter().map(|a| a * f).collect()
}

/// Seeds from the `count` lowest Hessian modes at `unbuckled`: `unbuckled ±
/// amplitude · mode` (largest radial component = `amplitude`).
pub fn mode_seeds(
    cyl: &Cylinder,
    unbuckled: &[f64],
    count: usize,
    amplitude: f64,
) -> Result<Vec<Vec<f64>>> {
    let modes = lowest_modes(cyl.problem(), unbuckled, count, &eig_options())?;
    let mut out = Vec::new();
    for m in modes {
        let d = scaled_radially(cyl, &m.vector, amplitude);
        for sign in [1.0, -1.0] {
            out.push(
                unbuckled
                    .iter()
                    .zip(&d)
                    .map(|(a, b)| a + sign * b)
                    .collect(),
            );
        }
    }
    Ok(out)
}

/// The unbuckled state plus `bumps` inward Gaussian dimples at random positions
/// (θ uniform, z in the middle half), depth 2–5 t, width 0.15 R0.
pub fn random_seed(cyl: &Cylinder, unbuckled: &[f64], bumps: usize, seed: u64) -> Vec<f64> {
    let mut rng = XorShift::new(seed);
    let (l0, t) = (cyl.scene.length(), cyl.thickness);
    let centres: Vec<(f64, f64, f64)> = (0..bumps)
        .map(|_| {
            (
                2.0 * PI * rng.next_f64(),
                l0 * (0.25 + 0.5 * rng.next_f64()),
                t * (2.0 + 3.0 * rng.next_f64()),
            )
        })
        .collect();
    with_dimples(cyl, unbuckled, &centres, 0.15 * cyl.scene.radius)
}

/// The unbuckled state plus a regular dimple pattern: `rows` rings of
/// `per_row` inward Gaussian dimples (depth `depth`, width 0.15 R0), ring `k`
/// at height `L0 (k + 1) / (rows + 1)`, successive rings staggered by half a
/// spacing (the Yoshimura-like arrangement); seeds for labels such as `1x8`
/// or `2x9`.
pub fn pattern_seed(
    cyl: &Cylinder,
    unbuckled: &[f64],
    rows: usize,
    per_row: usize,
    depth: f64,
) -> Vec<f64> {
    let l0 = cyl.scene.length();
    let spacing = 2.0 * PI / per_row.max(1) as f64;
    let centres: Vec<(f64, f64, f64)> = (0..rows)
        .flat_map(|k| {
            let z = l0 * (k + 1) as f64 / (rows + 1) as f64;
            let offset = 0.5 * spacing * (k % 2) as f64;
            (0..per_row).map(move |i| (offset + spacing * i as f64, z, depth))
        })
        .collect();
    with_dimples(cyl, unbuckled, &centres, 0.15 * cyl.scene.radius)
}

/// `unbuckled` plus inward Gaussian dimples `(θ, z, depth)` of width (standard
/// deviation, length) `width`, tapered to zero at the held ends by
/// `sin(π z / L0)` (free DOFs).
pub(crate) fn with_dimples(
    cyl: &Cylinder,
    unbuckled: &[f64],
    centres: &[(f64, f64, f64)],
    width: f64,
) -> Vec<f64> {
    let (r0, l0) = (cyl.scene.radius, cyl.scene.length());
    let lat = cyl.lattice();
    let mut x = cyl.expand(unbuckled).expect("a state of the problem");
    for n in 0..cyl.nnode() {
        let (th, z) = (lat.theta(n), lat.z(n));
        let mut dw = 0.0;
        for &(tc, zc, depth) in centres {
            let dth = (th - tc + PI).rem_euclid(2.0 * PI) - PI;
            let d2 = (r0 * dth).powi(2) + (z - zc).powi(2);
            dw -= depth * (-d2 / (2.0 * width * width)).exp();
        }
        // taper to zero at the held ends
        dw *= (PI * z / l0).sin();
        let (px, py) = (x[3 * n], x[3 * n + 1]);
        let r = (px * px + py * py).sqrt();
        x[3 * n] += dw * px / r;
        x[3 * n + 1] += dw * py / r;
    }
    cyl.problem().restrict(&x).expect("full coordinates")
}

/// Options of [`Catalogue`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DedupOptions {
    /// Largest `|ΔE_r|` of duplicates (default 1e-4).
    pub energy_tol: f64,
    /// Largest symmetry-reduced RMS radial difference of duplicates, in
    /// thicknesses (default 0.05).
    pub shape_tol: f64,
}

impl Default for DedupOptions {
    fn default() -> Self {
        Self {
            energy_tol: 1e-4,
            shape_tol: 0.05,
        }
    }
}

/// Distinct minima, in the order found.
#[derive(Clone, Debug, Default)]
pub struct Catalogue {
    /// The minima.
    pub minima: Vec<State>,
    /// Dedup thresholds.
    pub options: DedupOptions,
}

impl Catalogue {
    /// The index of a known minimum equal to `s` up to symmetry, if any.
    pub fn find(&self, lat: &label::Lattice, thickness: f64, s: &State) -> Option<usize> {
        self.minima.iter().position(|m| {
            (m.energy_r - s.energy_r).abs() <= self.options.energy_tol
                && label::shape_distance(lat, &m.w, &s.w).0 <= self.options.shape_tol * thickness
        })
    }
    /// Adds `s` unless known; returns its index and whether it is new.
    pub fn insert(&mut self, lat: &label::Lattice, thickness: f64, s: State) -> (usize, bool) {
        if let Some(i) = self.find(lat, thickness, &s) {
            return (i, false);
        }
        self.minima.push(s);
        (self.minima.len() - 1, true)
    }
}

//! The transition pipeline: from a band of probing states to a checked
//! transition state.
//!
//! Steps (what a study does between two minima, e.g. the spherical cap's
//! natural and inverted states, thesis §3.3.3):
//! 1. [`band_from_states`]: a band through states the caller already has
//!    (probing states from an indentation, or just the two minima), spaced at
//!    equal arc length along a spline and resampled to `m + 1` images;
//! 2. the caller may perturb it (e.g. to break a symmetry);
//! 3. [`push_off_higher_saddle`]: move the band along the extra unstable
//!    modes of its highest image (a symmetric band can otherwise relax onto a
//!    higher-order saddle);
//! 4. [`run`]: NEB and/or the string method (climbing image), each relaxed
//!    with [`order::relax_to_first_order`] (pushed off higher-order saddles
//!    again if it ends on one), then a saddle check of the transition state.
//!
//! The report ([`TransitionReport`]) has, per method, the path, its barrier,
//! iterations, rollbacks, pushes and wall time, and the saddle index of the
//! transition state. Progress goes to a [`Progress`] sink; nothing is printed.

use std::time::Instant;

use super::order::{self, PushOptions};
use super::saddle::{self, SaddleCheck, SaddleOptions};
use super::spline::reparametrise_equal_arc;
use super::{neb, string, PathOptimizer, PathResult, RollbackOptions};
use crate::error::{DsmError, Result};
use crate::progress::Progress;
use crate::solve::Objective;

/// Which path methods [`run`] uses (at least one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Methods {
    /// Nudged elastic band with climbing image.
    pub neb: bool,
    /// String method with a final climbing step.
    pub string: bool,
}

impl Default for Methods {
    fn default() -> Self {
        Self {
            neb: true,
            string: true,
        }
    }
}

/// Options of [`run`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransitionOptions {
    /// The methods to run.
    pub methods: Methods,
    /// How images move.
    pub optimizer: PathOptimizer,
    /// Converged when the largest perpendicular (and climbing) force component
    /// is `<= tol` (force units).
    pub tol: f64,
    /// The NEB climbing image switches on below this force (default `20 tol`
    /// when `None`).
    pub climb_threshold: Option<f64>,
    /// NEB spring constant (energy per length²); `None`: [`spring_for`] the band.
    pub spring: Option<f64>,
    /// Iteration limit of each relaxation.
    pub max_iterations: usize,
    /// Divergence guard of both methods.
    pub rollback: RollbackOptions,
    /// Largest component of a push off a higher-order saddle, at mid-path
    /// (length units; e.g. one shell thickness).
    pub push_amplitude: f64,
    /// Eigen-solver options of the pushes and of the final saddle check.
    pub saddle: SaddleOptions,
}

/// One method's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodReport {
    /// The relaxed path (after the last push, if any).
    pub path: PathResult,
    /// Pushes off higher-order saddles made after relaxations.
    pub pushes: usize,
    /// Wall-clock seconds of this method (relaxations and pushes).
    pub seconds: f64,
}

/// The outcome of [`run`].
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionReport {
    /// NEB, when run.
    pub neb: Option<MethodReport>,
    /// String method, when run.
    pub string: Option<MethodReport>,
    /// Saddle check of the transition state of the first converged method
    /// (NEB first; the last method run when none converged).
    pub saddle: SaddleCheck,
    /// Wall-clock seconds of the saddle check.
    pub saddle_seconds: f64,
}

impl TransitionReport {
    /// The method whose transition state was checked (a converged one if any).
    pub fn checked(&self) -> &MethodReport {
        let methods = [self.neb.as_ref(), self.string.as_ref()];
        methods
            .iter()
            .flatten()
            .find(|m| m.path.converged)
            .or_else(|| methods.iter().flatten().last())
            .expect("run() ran at least one method")
    }

    /// The lowest barrier among the converged methods (`None` when none converged).
    pub fn barrier(&self) -> Option<f64> {
        [self.neb.as_ref(), self.string.as_ref()]
            .iter()
            .flatten()
            .filter(|m| m.path.converged)
            .map(|m| m.path.barrier)
            .reduce(f64::min)
    }
}

/// `m + 1` images at equal arc length along the spline through `states`
/// (at least two states, all of the same length; consecutive states distinct).
pub fn band_from_states(states: &[Vec<f64>], m: usize) -> Result<Vec<Vec<f64>>> {
    if states.len() < 2 || m < 2 {
        return Err(DsmError::invalid(format!(
            "a band needs at least 2 states and 2 intervals (got {} states, {m} intervals)",
            states.len()
        )));
    }
    let mut band = states.to_vec();
    if band.len() >= 3 {
        reparametrise_equal_arc(&mut band)?;
    }
    resample(&band, m)
}

/// `m + 1` images at equal arc length along the spline through `band`
/// (densified by linear interpolation of the band first).
pub fn resample(band: &[Vec<f64>], m: usize) -> Result<Vec<Vec<f64>>> {
    let n = band.len() - 1;
    let mut out: Vec<Vec<f64>> = (0..=m)
        .map(|i| {
            let u = i as f64 * n as f64 / m as f64;
            let k = (u.floor() as usize).min(n - 1);
            let f = u - k as f64;
            band[k]
                .iter()
                .zip(&band[k + 1])
                .map(|(a, b)| (1.0 - f) * a + f * b)
                .collect()
        })
        .collect();
    reparametrise_equal_arc(&mut out)?;
    Ok(out)
}

/// A NEB spring constant for `band`: the largest gradient norm along it over
/// the spacing of its first interval (energy per length²).
pub fn spring_for(obj: &dyn Objective, band: &[Vec<f64>]) -> f64 {
    let d: f64 = band[1]
        .iter()
        .zip(&band[0])
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    let mut g = vec![0.0; obj.dim()];
    let gmax = band
        .iter()
        .map(|im| {
            obj.value_gradient(im, &mut g).unwrap_or(0.0);
            g.iter().map(|v| v * v).sum::<f64>().sqrt()
        })
        .fold(0.0, f64::max);
    (gmax / d).max(1e-12)
}

/// Moves `band` along the extra unstable modes of its highest interior image
/// (amplitude `amplitude` at mid-path); returns their eigenvalues (empty when
/// there are none and the band was left alone). On a relaxed band these are
/// the symmetry-breaking modes of a higher-order saddle; on an unrelaxed
/// probing band (not a stationary point) they are a well-aimed choice of
/// symmetry-breaking directions.
pub fn push_off_higher_saddle(
    obj: &dyn Objective,
    band: &mut [Vec<f64>],
    amplitude: f64,
    saddle_opt: &SaddleOptions,
) -> Result<Vec<f64>> {
    let mut g = vec![0.0; obj.dim()];
    let e: Vec<f64> = band
        .iter()
        .map(|im| obj.value_gradient(im, &mut g))
        .collect::<Result<_>>()?;
    let top = (1..band.len() - 1)
        .max_by(|&a, &b| e[a].total_cmp(&e[b]))
        .unwrap_or(1);
    let extra = order::extra_unstable_modes(obj, band, top, 6, saddle_opt)?;
    if extra.is_empty() {
        return Ok(Vec::new());
    }
    order::displace_band(band, &extra, amplitude)?;
    Ok(extra.iter().map(|m| m.value).collect())
}

/// Relaxes `band` with the chosen methods (each pushed off higher-order
/// saddles, at most 3 times) and checks the transition state's saddle index.
pub fn run(
    obj: &dyn Objective,
    band: Vec<Vec<f64>>,
    opt: &TransitionOptions,
    progress: &dyn Progress,
) -> Result<TransitionReport> {
    if !opt.methods.neb && !opt.methods.string {
        return Err(DsmError::invalid(
            "the transition pipeline needs NEB, the string method or both",
        ));
    }
    if !(opt.push_amplitude > 0.0 && opt.push_amplitude.is_finite()) {
        return Err(DsmError::invalid(format!(
            "push amplitude must be > 0 (got {})",
            opt.push_amplitude
        )));
    }
    let push = PushOptions {
        saddle: opt.saddle,
        ..PushOptions::new(opt.push_amplitude)
    };
    let neb = if opt.methods.neb {
        let nopt = neb::NebOptions {
            spring: opt.spring.unwrap_or_else(|| spring_for(obj, &band)),
            tol: opt.tol,
            climb_threshold: opt.climb_threshold.unwrap_or(20.0 * opt.tol),
            optimizer: opt.optimizer,
            max_iterations: opt.max_iterations,
            rollback: opt.rollback,
            ..Default::default()
        };
        Some(relax("NEB", obj, band.clone(), &push, progress, |b| {
            neb::run_with(obj, b, &nopt, progress)
        })?)
    } else {
        None
    };
    let string = if opt.methods.string {
        let sopt = string::StringOptions {
            tol: opt.tol,
            optimizer: opt.optimizer,
            max_iterations: opt.max_iterations,
            rollback: opt.rollback,
            ..Default::default()
        };
        Some(relax("string", obj, band, &push, progress, |b| {
            string::run_with(obj, b, &sopt, progress)
        })?)
    } else {
        None
    };
    let t = Instant::now();
    let mut report = TransitionReport {
        neb,
        string,
        saddle: SaddleCheck {
            negative: 0,
            lowest: Vec::new(),
            scale: 0.0,
            method: "dense",
        },
        saddle_seconds: 0.0,
    };
    let ts = report.checked();
    let check = saddle::check(obj, &ts.path.images[ts.path.ts_index], &opt.saddle)?;
    progress.note(&format!(
        "climbing image: {} negative eigenvalue(s), lowest {:?}",
        check.negative,
        &check.lowest[..3.min(check.lowest.len())]
    ));
    report.saddle = check;
    report.saddle_seconds = t.elapsed().as_secs_f64();
    Ok(report)
}

/// One method, relaxed off higher-order saddles ([`order::relax_to_first_order`]).
fn relax(
    what: &str,
    obj: &dyn Objective,
    band: Vec<Vec<f64>>,
    push: &PushOptions,
    progress: &dyn Progress,
    run: impl Fn(Vec<Vec<f64>>) -> Result<PathResult>,
) -> Result<MethodReport> {
    let start = Instant::now();
    let mut round = 0;
    progress.start(what, None);
    let (path, pushes) = order::relax_to_first_order(obj, band, push, |b| {
        let r = run(b)?;
        progress.note(&format!(
            "{what} (round {round}): barrier {:.6e}, {} iterations, {} rollbacks, converged {}",
            r.barrier, r.iterations, r.rollbacks, r.converged
        ));
        round += 1;
        Ok(r)
    })?;
    progress.finish();
    if pushes > 0 {
        progress.note(&format!(
            "{what}: pushed off a higher-order saddle {pushes} time(s)"
        ));
    }
    Ok(MethodReport {
        path,
        pushes,
        seconds: start.elapsed().as_secs_f64(),
    })
}

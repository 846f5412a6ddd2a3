//! Two studies of one cap scene (`dsm cap --convergence`,
//! `dsm cap --compare-optimizers`), each a plain result struct with `to_csv`:
//! - [`convergence`]: indentation and release at several mesh resolutions
//!   ([`Convergence`], `convergence.csv`);
//! - [`compare_optimizers`]: the transition pipeline (NEB and string) with
//!   each path optimizer ([`OptimizerComparison`], `optimizers.csv`), keeping
//!   each run's force history for a force-against-time chart.
//!
//! Each study also has a one-item function ([`resolution`],
//! [`optimizer_runs`]) so a driver can report rows as they finish.

use std::time::Instant;

use super::{indent, release, run, transition_options, CapScene, PathOptimizerKind};
use crate::error::{DsmError, Result};
use crate::io::csv_text;
use crate::progress::Progress;

/// Rings of [`convergence`] in `dsm cap --convergence`.
pub const CONVERGENCE_RINGS: [usize; 4] = [8, 11, 14, 18];

/// One mesh resolution of [`convergence`].
#[derive(Clone, Debug, PartialEq)]
pub struct ResolutionRow {
    /// Rings of nodes around the apex.
    pub rings: usize,
    /// Mesh nodes.
    pub nodes: usize,
    /// Nominal element size `R α / rings` (length).
    pub element_size: f64,
    /// Largest indenter force over the indentation (force).
    pub max_force: f64,
    /// Apex height z of the released state (length; < 0: stays inverted).
    pub released_apex_z: f64,
    /// Wall-clock seconds of this resolution (build, indentation, release).
    pub seconds: f64,
}

/// Header of `convergence.csv`: rings, nodes, element size (length), largest
/// indenter force (force), released apex height z (length), seconds.
pub const CONVERGENCE_HEADER: &str =
    "rings,nodes,element_size,max_indent_force,released_apex_z,seconds";

impl ResolutionRow {
    /// The row of `convergence.csv` (columns of [`CONVERGENCE_HEADER`], no newline).
    pub fn csv_row(&self) -> String {
        format!(
            "{},{},{:.4},{:.6e},{:.6},{:.2}",
            self.rings,
            self.nodes,
            self.element_size,
            self.max_force,
            self.released_apex_z,
            self.seconds
        )
    }
}

/// The outcome of [`convergence`]: one row per resolution, in the order given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Convergence {
    /// The resolutions.
    pub rows: Vec<ResolutionRow>,
}

impl Convergence {
    /// `convergence.csv`: [`CONVERGENCE_HEADER`] and one row per resolution.
    pub fn to_csv(&self) -> String {
        csv_text(CONVERGENCE_HEADER, self.rows.iter().map(|r| r.csv_row()))
    }
}

/// Indentation and release of `scene` with `rings` rings (its other keys kept).
pub fn resolution(
    scene: &CapScene,
    rings: usize,
    progress: &dyn Progress,
) -> Result<ResolutionRow> {
    let start = Instant::now();
    let s = CapScene {
        rings,
        ..scene.clone()
    };
    let mut cap = s.build()?;
    let samples = indent(&mut cap, progress)?;
    let max_force = samples.iter().map(|s| s.force).fold(0.0, f64::max);
    let rel = release(&cap, &samples)?;
    Ok(ResolutionRow {
        rings,
        nodes: cap.mesh.nnode(),
        element_size: s.radius * s.alpha / rings as f64,
        max_force,
        released_apex_z: rel.apex_z,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// [`resolution`] at each of `rings` (e.g. [`CONVERGENCE_RINGS`]).
pub fn convergence(
    scene: &CapScene,
    rings: &[usize],
    progress: &dyn Progress,
) -> Result<Convergence> {
    let rows = rings
        .iter()
        .map(|&r| resolution(scene, r, progress))
        .collect::<Result<_>>()?;
    Ok(Convergence { rows })
}

/// The path optimizers of [`compare_optimizers`] in `dsm cap --compare-optimizers`.
pub const OPTIMIZERS: [PathOptimizerKind; 3] = [
    PathOptimizerKind::Newton,
    PathOptimizerKind::Lbfgs,
    PathOptimizerKind::Fire,
];

/// One method (NEB or string) relaxed with one path optimizer.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimizerRun {
    /// The path optimizer.
    pub optimizer: PathOptimizerKind,
    /// `"neb"` or `"string"`.
    pub method: &'static str,
    /// True when the force tolerance was reached.
    pub converged: bool,
    /// Iterations performed.
    pub iterations: usize,
    /// Rollbacks of the divergence guard.
    pub rollbacks: usize,
    /// Barrier `E[ts] − E[0]` of the final band (energy).
    pub barrier: f64,
    /// Wall-clock seconds of the method (relaxations and pushes).
    pub seconds: f64,
    /// Per iteration: the largest perpendicular force component over the
    /// interior images (force), as [`crate::path::PathResult::history`] has it.
    pub force_history: Vec<f64>,
}

/// Header of `optimizers.csv`: optimizer, method, converged, iterations,
/// rollbacks, barrier (energy), seconds.
pub const OPTIMIZERS_HEADER: &str =
    "optimizer,method,converged,iterations,rollbacks,barrier,seconds";

impl OptimizerRun {
    /// The row of `optimizers.csv` (columns of [`OPTIMIZERS_HEADER`], no newline).
    pub fn csv_row(&self) -> String {
        format!(
            "{},{},{},{},{},{:.9e},{:.2}",
            self.optimizer.name(),
            self.method,
            self.converged,
            self.iterations,
            self.rollbacks,
            self.barrier,
            self.seconds
        )
    }

    /// The smallest force so far after each iteration (force L-BFGS and FIRE
    /// bands are noisy); the same length as `force_history`.
    pub fn best_force(&self) -> Vec<f64> {
        let mut best = f64::INFINITY;
        self.force_history
            .iter()
            .map(|&f| {
                best = best.min(f);
                best
            })
            .collect()
    }

    /// Mean wall-clock seconds per iteration (`seconds / max(1, history length)`).
    pub fn seconds_per_iteration(&self) -> f64 {
        self.seconds / self.force_history.len().max(1) as f64
    }
}

/// The outcome of [`compare_optimizers`] (`Default`: no runs, `tol` 0).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OptimizerComparison {
    /// The runs: per optimizer in the order given, NEB then string (each when
    /// the scene runs it).
    pub runs: Vec<OptimizerRun>,
    /// The pipeline's force tolerance (force; [`transition_options`]).
    pub tol: f64,
}

impl OptimizerComparison {
    /// `optimizers.csv`: [`OPTIMIZERS_HEADER`] and one row per run.
    pub fn to_csv(&self) -> String {
        csv_text(OPTIMIZERS_HEADER, self.runs.iter().map(|r| r.csv_row()))
    }

    /// Appends `other`'s runs and takes its `tol`.
    pub fn append(&mut self, other: OptimizerComparison) {
        self.runs.extend(other.runs);
        self.tol = other.tol;
    }
}

/// [`run`] of `scene` with path optimizer `kind`: its NEB and string runs.
/// An error when the cap is not bistable (no transition to compare).
pub fn optimizer_runs(
    scene: &CapScene,
    kind: PathOptimizerKind,
    progress: &dyn Progress,
) -> Result<OptimizerComparison> {
    let s = CapScene {
        path_optimizer: kind,
        ..scene.clone()
    };
    let (cap, report) = run(&s, progress)?;
    let Some(t) = &report.transition else {
        return Err(DsmError::invalid(
            "the cap is not bistable: nothing to compare",
        ));
    };
    let runs = [("neb", &t.neb), ("string", &t.string)]
        .into_iter()
        .filter_map(|(method, m)| {
            let m = m.as_ref()?;
            let r = &m.path;
            Some(OptimizerRun {
                optimizer: kind,
                method,
                converged: r.converged,
                iterations: r.iterations,
                rollbacks: r.rollbacks,
                barrier: r.barrier,
                seconds: m.seconds,
                force_history: r.history.iter().map(|h| h.0).collect(),
            })
        })
        .collect();
    Ok(OptimizerComparison {
        runs,
        tol: transition_options(&cap).tol,
    })
}

/// [`optimizer_runs`] with each of `kinds` (e.g. [`OPTIMIZERS`]); `tol` is
/// the last one's (it does not depend on the optimizer).
pub fn compare_optimizers(
    scene: &CapScene,
    kinds: &[PathOptimizerKind],
    progress: &dyn Progress,
) -> Result<OptimizerComparison> {
    let mut all = OptimizerComparison::default();
    for &kind in kinds {
        all.append(optimizer_runs(scene, kind, progress)?);
    }
    Ok(all)
}

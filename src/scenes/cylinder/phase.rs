//! A coarse phase diagram of the lowest minimum found (thesis Fig. 3.11F):
//! at every (A0, λ) of a grid, a paths-free [`survey`] (probes, probe chains,
//! dimple patterns, modes, random seeds; minima only) into its own database
//! `DIR/a<A0>_l<λ>/`, then the lowest minimum it holds.
//!
//! Restartable: each point's survey resumes from its database (seeds already
//! run are skipped), and `DIR/phase.csv` is rewritten after every point.
//! "Global minimum" here means the lowest minimum the seeds reached: the
//! search is not exhaustive, and the note of each point says how many minima
//! it found.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::survey::{survey, SurveyOptions};
use super::CylinderScene;
use crate::error::{DsmError, Result};
use crate::landscape::Database;
use crate::progress::Progress;

/// One grid point of [`phase_diagram`].
#[derive(Clone, Debug, PartialEq)]
pub struct PhasePoint {
    /// Aspect ratio A0.
    pub aspect: f64,
    /// Shortening ratio λ.
    pub lambda: f64,
    /// Mesh nodes.
    pub nodes: usize,
    /// Distinct minima in the point's database.
    pub minima: usize,
    /// Label of the lowest minimum (`0`, `1x9`, `2x6`, …).
    pub global_label: String,
    /// Its `E_r`.
    pub global_energy_r: f64,
    /// `E_r` of the unbuckled state.
    pub unbuckled_energy_r: f64,
    /// Wall-clock seconds of this run of the point (a resumed point only
    /// rebuilds the unbuckled state and skips the seeds already run).
    pub seconds: f64,
}

/// CSV header of `phase.csv`.
pub const PHASE_HEADER: &str =
    "aspect,lambda,nodes,minima,global_label,global_energy_r,unbuckled_energy_r,seconds";

impl PhasePoint {
    /// The point as a `phase.csv` row (without newline).
    pub fn csv_row(&self) -> String {
        format!(
            "{},{},{},{},{},{:.6},{:.6},{:.1}",
            self.aspect,
            self.lambda,
            self.nodes,
            self.minima,
            self.global_label,
            self.global_energy_r,
            self.unbuckled_energy_r,
            self.seconds
        )
    }
}

/// The database directory of grid point (A0, λ) under `dir`.
pub fn point_dir(dir: &Path, aspect: f64, lambda: f64) -> PathBuf {
    dir.join(format!("a{aspect}_l{lambda}"))
}

/// Runs (or resumes) the grid `aspects × lambdas` of `base` (its other keys:
/// R0/t, resolution, threads, ends) with `opt` (its `paths` is ignored: no
/// paths are computed), writing `dir/phase.csv` after every point: the rows
/// of points outside this grid that the file already holds are kept, in
/// their order, and a point's row is replaced in place or appended.
pub fn phase_diagram(
    base: &CylinderScene,
    aspects: &[f64],
    lambdas: &[f64],
    opt: &SurveyOptions,
    dir: &Path,
    progress: &dyn Progress,
) -> Result<Vec<PhasePoint>> {
    if aspects.is_empty() || lambdas.is_empty() {
        return Err(DsmError::invalid(
            "phase diagram: give at least one aspect ratio and one lambda",
        ));
    }
    let opt = SurveyOptions {
        paths: false,
        ..opt.clone()
    };
    std::fs::create_dir_all(dir).map_err(|e| DsmError::io("create", dir, e))?;
    let csv = dir.join("phase.csv");
    let mut rows = existing_rows(&csv)?;
    let mut points = Vec::new();
    let total = aspects.len() * lambdas.len();
    // every point's scene and options are checked before the first runs
    for &aspect in aspects {
        for &lambda in lambdas {
            let scene = CylinderScene {
                aspect,
                lambda,
                ..base.clone()
            };
            scene.validate()?;
            opt.validate(&scene.build()?)?;
        }
    }
    for &aspect in aspects {
        for &lambda in lambdas {
            let scene = CylinderScene {
                aspect,
                lambda,
                ..base.clone()
            };
            progress.note(&format!(
                "phase point {}/{total}: A0 = {aspect}, lambda = {lambda}",
                points.len() + 1
            ));
            let t0 = Instant::now();
            let mut cyl = scene.build()?;
            let mut db =
                Database::open_or_create_for(point_dir(dir, aspect, lambda), &scene.record()?)?;
            survey(&mut cyl, &mut db, &opt, progress)?;
            let unbuckled = db
                .minima()
                .iter()
                .find(|m| m.label == "0")
                .map_or(f64::NAN, |m| m.energy_r);
            let lowest = db
                .minima()
                .iter()
                .min_by(|a, b| a.energy_r.total_cmp(&b.energy_r))
                .ok_or_else(|| DsmError::invalid("phase diagram: a survey stored no minimum"))?;
            let point = PhasePoint {
                aspect,
                lambda,
                nodes: cyl.nnode(),
                minima: db.minima().len(),
                global_label: lowest.label.clone(),
                global_energy_r: lowest.energy_r,
                unbuckled_energy_r: unbuckled,
                seconds: t0.elapsed().as_secs_f64(),
            };
            progress.note(&format!(
                "A0 = {aspect}, lambda = {lambda}: lowest {} (E_r = {:.5}) of {} minima",
                point.global_label, point.global_energy_r, point.minima
            ));
            upsert_row(&mut rows, &point);
            points.push(point);
            let mut text = String::from(PHASE_HEADER);
            text.push('\n');
            for (_, row) in &rows {
                text.push_str(row);
                text.push('\n');
            }
            crate::landscape::table::write_atomic(&csv, text.as_bytes())?;
        }
    }
    Ok(points)
}

/// The `(aspect, lambda)` key of a `phase.csv` row: its first two fields.
fn row_key(row: &str) -> (String, String) {
    let mut it = row.split(',');
    (
        it.next().unwrap_or("").to_string(),
        it.next().unwrap_or("").to_string(),
    )
}

/// The data rows of an existing `phase.csv` (none when the file is absent),
/// keyed by `(aspect, lambda)` as written; a file with another header is an
/// error (it is not ours to overwrite).
fn existing_rows(csv: &Path) -> Result<Vec<((String, String), String)>> {
    let Ok(text) = std::fs::read_to_string(csv) else {
        return Ok(Vec::new());
    };
    let mut lines = text.lines();
    match lines.next() {
        None => return Ok(Vec::new()),
        Some(h) if h == PHASE_HEADER => {}
        Some(h) => {
            return Err(DsmError::invalid(format!(
                "{}: header {h:?} is not {PHASE_HEADER:?}",
                csv.display()
            )))
        }
    }
    Ok(lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| (row_key(l), l.to_string()))
        .collect())
}

/// Replaces the row of `p`'s (aspect, lambda) in `rows`, or appends it.
fn upsert_row(rows: &mut Vec<((String, String), String)>, p: &PhasePoint) {
    let row = p.csv_row();
    let key = row_key(&row);
    match rows.iter_mut().find(|(k, _)| *k == key) {
        Some(slot) => slot.1 = row,
        None => rows.push((key, row)),
    }
}

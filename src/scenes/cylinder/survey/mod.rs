//! A landscape survey of the compressed cylinder (thesis §3.4.2–3.4.4):
//! minima from seeds, transition states from minimum energy paths, all in a
//! restartable [`Database`].
//!
//! Order of work (each step saved to the database as soon as it is done, so
//! an interrupted survey resumes where it stopped; seeds already run are
//! listed in `DIR/seeds_done.txt`, paths already tried in `attempts.csv`):
//! 1. the unbuckled state (relaxed axisymmetric state);
//! 2. local probes of the unbuckled state at the heights `probe_z` (fractions
//!    of L0), each followed by a chain of `chain` probes, every one pushing
//!    the last minimum of the chain at the height of its dimple row and the
//!    azimuth of the widest gap between its dimples (dimple-adding steps,
//!    the thesis's path A);
//! 3. `modes` low buckling modes of the unbuckled state, ± `mode_amplitude` t;
//! 4. regular dimple `patterns` (`rows` rings of `per_row` dimples, e.g. `1x8`,
//!    `pattern_depth` t deep);
//! 5. `random` random dimple fields;
//! 6. unless `paths` is false, for every new minimum, a path from its parent
//!    (probe: the probed state, with the probing states as the initial band;
//!    other seeds: the nearest known minimum up to symmetry, aligned by
//!    [`transform`]).
//!
//! A path is relaxed by the string method (and NEB too on the
//! first path, as a cross-check) through [`pipeline::run`]. A path whose
//! profile has an interior local minimum deeper than `split_tol` below both
//! neighbouring maxima is split there: the image is relaxed to a minimum and
//! both halves are connected recursively (at most `split_depth` levels). The
//! highest image of an elementary path is refined to a stationary point
//! ([`refine`], to 100× the minimiser's force tolerance); a first-order
//! saddle (exactly one negative eigenvalue) whose largest force component is
//! at most the band tolerance is stored (columns `grad_max`, and `refined` =
//! 1 when the refinement met its own tolerance; when Newton–Raphson lands on
//! another stationary point, e.g. of index 2, it is pushed off along the
//! second unstable mode (± t/2) and refined again, and failing that the
//! climbing image itself is stored if it qualifies, with `refined` = 0)
//! with the two minima it
//! descends to along ± its unstable mode (which may differ from the path's
//! ends; new ones are added). Transition states that duplicate known ones
//! (same minima, `E_r` within `energy_tol`) are not stored twice.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod records;
mod seeds;

use std::f64::consts::PI;
use std::time::Instant;

pub use records::{
    read_path_profiles, read_probe_profiles, PathProfile, PathRecord, ProbeProfile, ProbeRecord,
    SurveyLog, PATHS_HEADER, PROBES_HEADER,
};
use seeds::Seeds;
pub use seeds::SEEDS_FILE;

use super::label::{shape_distance, Symmetry};
use super::saddles::{band_tangent, escape_search, refine_saddle_along};
use super::states::{self, eig_options, State};
use super::Cylinder;
use crate::error::{DsmError, Result};
use crate::landscape::{Database, Minimum, StateKind, TransitionState};
use crate::path::pipeline::{self, Methods, TransitionOptions};
use crate::path::refine::Refined;
use crate::path::saddle::lowest_modes;
use crate::path::{PathOptimizer, RollbackOptions};
use crate::progress::Progress;
use crate::solve::Objective;

/// Options of [`survey`].
#[derive(Clone, Debug, PartialEq)]
pub struct SurveyOptions {
    /// Heights (fractions of L0) of the probes of the unbuckled state.
    pub probe_z: Vec<f64>,
    /// Dimple-adding probes after each probe of the unbuckled state.
    pub chain: usize,
    /// Low buckling modes used as seeds (each with both signs).
    pub modes: usize,
    /// Largest radial component of a mode seed, in thicknesses.
    pub mode_amplitude: f64,
    /// Random dimple-field seeds.
    pub random: usize,
    /// Regular dimple-pattern seeds `(rows, per_row)` (see [`states::pattern_seed`]).
    pub patterns: Vec<(usize, usize)>,
    /// Depth of the pattern seeds' dimples, in thicknesses (finite, > 0;
    /// default 3). Below the linear buckling load shallow seeds relax back to
    /// the unbuckled state.
    pub pattern_depth: f64,
    /// Connect new minima by transition paths (false: minima only, e.g. for
    /// a phase diagram of global minima).
    pub paths: bool,
    /// Intervals of a band (images − 1).
    pub images: usize,
    /// Run NEB beside the string method on the first path (cross-check).
    pub neb_check: bool,
    /// Iteration limit of each band relaxation.
    pub path_iterations: usize,
    /// Levels of path splitting at intermediate minima.
    pub split_depth: usize,
    /// Least depth (`E_r`) of an intermediate minimum in a path profile.
    pub split_tol: f64,
    /// Largest `|ΔE_r|` of duplicate states.
    pub energy_tol: f64,
    /// Largest symmetry-reduced RMS radial difference of duplicate minima (thicknesses).
    pub shape_tol: f64,
    /// Start no new seed after this many seconds (`None`: no limit); the
    /// survey can be resumed later.
    pub time_limit: Option<f64>,
    /// After the seeds, run again every path whose last attempt found no
    /// first-order saddle (outcome `no-saddle…`), from the straight band
    /// between its minima aligned by symmetry (a database made before the
    /// eigenvector-following fallback of [`super::saddles`] gains the
    /// saddles that fallback finds).
    pub retry_failed: bool,
}

impl Default for SurveyOptions {
    fn default() -> Self {
        Self {
            probe_z: vec![0.5, 0.3],
            chain: 8,
            modes: 3,
            mode_amplitude: 4.0,
            random: 4,
            patterns: Vec::new(),
            pattern_depth: 3.0,
            paths: true,
            images: 12,
            neb_check: true,
            path_iterations: 60,
            split_depth: 2,
            split_tol: 1e-3,
            energy_tol: 1e-4,
            shape_tol: 0.05,
            time_limit: None,
            retry_failed: false,
        }
    }
}

/// Most buckling modes used as seeds or followed by escape searches.
pub const MAX_MODES: usize = 64;

impl SurveyOptions {
    /// Rejects bad options for `cyl` with a message naming the option,
    /// before any computation: probe heights in (0, 1); at most as many chain
    /// steps as nodes around; modes in `0..=MAX_MODES` and below the DOFs;
    /// patterns that fit the mesh (rows at most half the rings, dimples per
    /// row at most half the nodes around); finite positive depths,
    /// amplitudes and tolerances; the band's size within memory.
    pub fn validate(&self, cyl: &Cylinder) -> Result<()> {
        let dim = cyl.problem().dim();
        let echo = |v: f64| crate::limits::echo(&v.to_string());
        if let Some(&z) = self.probe_z.iter().find(|z| !(**z > 0.0 && **z < 1.0)) {
            return Err(DsmError::invalid(format!(
                "probe_z = {}: probe heights are fractions of L0 in (0, 1)",
                echo(z)
            )));
        }
        if self.chain > cyl.n_around {
            return Err(DsmError::invalid(format!(
                "chain = {}: at most {} dimple-adding probes (the nodes around the mesh)",
                self.chain, cyl.n_around
            )));
        }
        if self.modes > MAX_MODES.min(dim.saturating_sub(1)) {
            return Err(DsmError::invalid(format!(
                "modes = {}: at most {} buckling modes (and fewer than the {dim} free DOFs)",
                self.modes, MAX_MODES
            )));
        }
        for (what, v) in [
            ("mode_amplitude", self.mode_amplitude),
            ("pattern_depth", self.pattern_depth),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(DsmError::invalid(format!(
                    "{what} = {}: must be finite and > 0 thicknesses",
                    echo(v)
                )));
            }
        }
        let (max_rows, max_per_row) = (cyl.n_along / 2, cyl.n_around / 2);
        if let Some(&(r, n)) = self
            .patterns
            .iter()
            .find(|(r, n)| !(1..=max_rows).contains(r) || !(1..=max_per_row).contains(n))
        {
            return Err(DsmError::invalid(format!(
                "pattern {r}x{n} does not fit this mesh ({} x {} nodes): at most {max_rows} rows \
                 of at most {max_per_row} dimples",
                cyl.n_around, cyl.n_along
            )));
        }
        if self.random > MAX_RANDOM_SEEDS {
            return Err(DsmError::invalid(format!(
                "random = {}: at most {MAX_RANDOM_SEEDS} random seeds",
                self.random
            )));
        }
        for (what, v) in [
            ("split_tol", self.split_tol),
            ("energy_tol", self.energy_tol),
            ("shape_tol", self.shape_tol),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(DsmError::invalid(format!(
                    "{what} = {}: must be finite and >= 0",
                    echo(v)
                )));
            }
        }
        if let Some(t) = self.time_limit {
            if !(t >= 0.0 && t.is_finite()) {
                return Err(DsmError::invalid(format!(
                    "time_limit = {}: must be finite and >= 0 seconds",
                    echo(t)
                )));
            }
        }
        if self.paths {
            crate::path::budget::check_band(dim, self.images, self.path_iterations)?;
        }
        Ok(())
    }
}

/// Most random dimple-field seeds of one survey.
pub const MAX_RANDOM_SEEDS: usize = 100_000;

/// Outcome of [`survey`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurveyReport {
    /// Paths run in this call.
    pub paths: Vec<PathRecord>,
    /// Probe curves run in this call.
    pub probes: Vec<ProbeRecord>,
    /// Seeds skipped because already done.
    pub skipped_seeds: usize,
    /// Wall-clock seconds: seeds (relaxations, probes), paths, total.
    pub seconds_seeds: f64,
    /// See `seconds_seeds`.
    pub seconds_paths: f64,
    /// See `seconds_seeds`.
    pub seconds_total: f64,
}

/// `x` (full coordinates) under lattice symmetry `g`: node `n` moves to
/// `image(n, g)` with its position rotated by `g.shift` spacings, reflected
/// y → −y (`flip_theta`) and z → λ L0 − z (`flip_z`).
pub fn transform(cyl: &Cylinder, x: &[f64], g: Symmetry) -> Vec<f64> {
    let lat = cyl.lattice();
    let phi = 2.0 * PI * g.shift as f64 / cyl.n_around as f64;
    let (c, s) = (phi.cos(), phi.sin());
    let zl = cyl.lambda() * cyl.scene.length();
    let mut out = vec![0.0; x.len()];
    for n in 0..cyl.nnode() {
        let p = &x[3 * n..3 * n + 3];
        let mut q = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
        if g.flip_theta {
            q[1] = -q[1];
        }
        if g.flip_z {
            q[2] = zl - q[2];
        }
        let m = lat.image(n, g);
        out[3 * m..3 * m + 3].copy_from_slice(&q);
    }
    out
}

/// `band` without the states that lie within `tol` (Euclidean distance) of
/// the previous kept one; the last state always ends the band (it replaces a
/// coinciding predecessor), so both ends are kept.
pub(crate) fn drop_coincident(band: &[Vec<f64>], tol: f64) -> Vec<Vec<f64>> {
    let mut kept: Vec<Vec<f64>> = Vec::with_capacity(band.len());
    for (k, im) in band.iter().enumerate() {
        let close = kept.last().is_some_and(|p: &Vec<f64>| {
            p.iter()
                .zip(im)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
                < tol
        });
        if !close {
            kept.push(im.clone());
        } else if k == band.len() - 1 {
            *kept.last_mut().expect("kept") = im.clone();
        }
    }
    kept
}

/// The first interior image `k` of an energy profile `e` that is a local
/// minimum lying more than `tol` below the highest energy on each side of it
/// (where a band is split at an intermediate minimum).
pub(crate) fn interior_minimum(e: &[f64], tol: f64) -> Option<usize> {
    let m = e.len().checked_sub(1)?;
    (1..m).find(|&k| {
        let left = e[..k].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let right = e[k + 1..].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        e[k] <= e[k - 1] && e[k] <= e[k + 1] && left - e[k] > tol && right - e[k] > tol
    })
}

/// The band options of the survey's paths: the string method (and NEB when
/// `neb`) with Newton-preconditioned images, a loose tolerance `2e-3 kb/t`
/// (the top image only seeds the refinement of [`super::saddles`]), at most `path_iterations`
/// iterations per round, pushed off higher-order saddles by amplitude t.
pub(crate) fn transition_options(
    cyl: &Cylinder,
    neb: bool,
    path_iterations: usize,
) -> TransitionOptions {
    let t = cyl.thickness;
    // a loose band: its top image only seeds the Newton–Raphson refinement
    let tol = 2e-3 * cyl.kb / t;
    TransitionOptions {
        methods: Methods { neb, string: true },
        optimizer: PathOptimizer::Newton { max_step: t },
        tol,
        climb_threshold: Some(20.0 * tol),
        spring: None,
        max_iterations: path_iterations,
        rollback: RollbackOptions {
            patience: 100,
            ..Default::default()
        },
        push_amplitude: t,
        saddle: eig_options(),
    }
}

/// The survey's working state: the scene, the database and the known minima.
struct Survey<'a> {
    cyl: &'a mut Cylinder,
    db: &'a mut Database,
    opt: &'a SurveyOptions,
    progress: &'a dyn Progress,
    /// Radial fields of the database's minima (by id).
    w: Vec<Vec<f64>>,
    /// Unbuckled state (free DOFs), the origin of `s`.
    origin: Vec<f64>,
    report: SurveyReport,
    first_path: bool,
    start: Instant,
    /// Run paths again whose last attempt found no saddle.
    retrying: bool,
    /// The seeds done (`seeds_done.txt`).
    done: Seeds,
    /// The profile files (`paths.csv`, `probes.csv`).
    log: SurveyLog,
}

impl<'a> Survey<'a> {
    /// Checks that `db` belongs to this scene (`scene.toml`; a database
    /// without one must already hold this scene's unbuckled state), loads its
    /// minima (checked against the scene's DOFs), its seeds and profiles, and
    /// adds the unbuckled state; returns the survey and the unbuckled id.
    fn open(
        cyl: &'a mut Cylinder,
        db: &'a mut Database,
        opt: &'a SurveyOptions,
        progress: &'a dyn Progress,
        start: Instant,
    ) -> Result<(Self, usize)> {
        if !db.writable() {
            return Err(DsmError::invalid(format!(
                "database {} was opened read-only; a survey writes to it",
                db.dir().display()
            )));
        }
        let record = cyl.scene.record()?;
        let recorded = db.scene().is_some();
        if recorded {
            db.adopt_scene(&record)?;
        }
        let mut w = Vec::new();
        for m in db.minima() {
            let x = db.load_coordinates(StateKind::Minimum, m.id)?;
            if x.len() != cyl.problem().dim() {
                return Err(DsmError::invalid(format!(
                    "database {}: minimum {} has {} coordinates, this scene has {} free DOFs \
                     (another mesh or scene?)",
                    db.dir().display(),
                    m.id,
                    x.len(),
                    cyl.problem().dim()
                )));
            }
            w.push(cyl.radial_displacement(&x)?);
        }
        let done = Seeds::open(db.dir(), db.minima().len())?;
        let log = SurveyLog::open(db.dir(), db.attempts().len(), &done)?;
        let unb = cyl.unbuckled()?;
        let origin = unb.x.clone();
        let mut sv = Survey {
            cyl,
            db,
            opt,
            progress,
            w,
            origin,
            report: SurveyReport::default(),
            first_path: true,
            start,
            retrying: false,
            done,
            log,
        };
        let st0 = states::describe(sv.cyl, &unb)?;
        if !recorded {
            // a database made before scene records: adopt this scene only
            // if the database already holds its unbuckled state
            if !sv.db.minima().is_empty() && sv.find_minimum(&st0)?.is_none() {
                return Err(DsmError::invalid(format!(
                    "database {} has no {} and does not hold this scene's unbuckled state \
                     (E_r = {:.6}): it belongs to another scene",
                    sv.db.dir().display(),
                    crate::landscape::database::SCENE_FILE,
                    st0.energy_r
                )));
            }
            sv.db.adopt_scene(&record)?;
        }
        let (u, _) = sv.add_minimum(&st0, "unbuckled")?;
        Ok((sv, u))
    }
}

impl Survey<'_> {
    /// True when the time limit is reached (no new seed is started).
    fn out_of_time(&self) -> bool {
        self.opt
            .time_limit
            .is_some_and(|t| self.start.elapsed().as_secs_f64() > t)
    }

    fn load_minimum(&self, id: usize) -> Result<Vec<f64>> {
        self.db.load_coordinates(StateKind::Minimum, id)
    }

    /// The known minimum equal to `st` up to symmetry (energy and shape tolerances), if any.
    fn find_minimum(&self, st: &State) -> Result<Option<usize>> {
        let lat = self.cyl.lattice();
        let tol = self.opt.shape_tol * self.cyl.thickness;
        let w = &self.w;
        self.db.find_by(st.energy_r, self.opt.energy_tol, tol, |m| {
            Ok(shape_distance(&lat, &w[m.id], &st.w).0)
        })
    }

    /// Adds `st` unless a known minimum equals it up to symmetry; returns its id and whether new.
    fn add_minimum(&mut self, st: &State, origin: &str) -> Result<(usize, bool)> {
        if let Some(id) = self.find_minimum(st)? {
            return Ok((id, false));
        }
        let mut m = Minimum::new(
            st.energy_r,
            st.energy_r * self.cyl.kb,
            st.label.text.clone(),
        );
        m.rows = st.label.rows;
        m.dimples = st.label.dimples;
        m.negative_eigenvalues = st.negative;
        m.extra.insert("lowest_eigenvalue".into(), st.lowest);
        m.extra.insert(
            "max_inward".into(),
            st.w.iter().fold(0.0f64, |a, &v| a.max(-v)),
        );
        let id = self.db.add_minimum(m)?;
        self.db.save_coordinates(StateKind::Minimum, id, &st.x)?;
        self.db.save()?;
        self.w.push(st.w.clone());
        self.progress.note(&format!(
            "minimum {id}: E_r = {:.5}, {} ({} negative eigenvalues; from {origin})",
            st.energy_r, st.label.text, st.negative
        ));
        Ok((id, true))
    }

    fn s_of(&self, y: &[f64]) -> Result<f64> {
        self.cyl.path_s(y, &self.origin)
    }

    fn transition_options(&self, neb: bool) -> TransitionOptions {
        transition_options(self.cyl, neb, self.opt.path_iterations)
    }

    /// Relaxes the band from minimum `a` to minimum `b` (ends: `band[0]`,
    /// `band[last]`), splitting at intermediate minima; stores what it finds.
    fn connect(&mut self, a: usize, b: usize, band: Vec<Vec<f64>>, depth: usize) -> Result<()> {
        if a == b || !self.opt.paths {
            return Ok(());
        }
        if let (0, Some(t)) = (depth, self.db.attempted(a, b)) {
            if !(self.retrying && t.outcome.starts_with("no-saddle")) {
                return Ok(());
            }
        }
        let start = Instant::now();
        let neb = self.opt.neb_check && self.first_path;
        self.first_path = false;
        let opt = self.transition_options(neb);
        // drop states that coincide with the previous one (a probe's last
        // state may already be the released minimum)
        let kept = drop_coincident(&band, 1e-3 * self.cyl.thickness);
        if kept.len() < 2 {
            self.db.record_attempt(a, b, "ends-coincide")?;
            self.db.save()?;
            return Ok(());
        }
        let band = pipeline::resample(&kept, self.opt.images)?;
        self.progress
            .note(&format!("path {a} -> {b} (depth {depth})"));
        let rep = pipeline::run(self.cyl.problem(), band, &opt, self.progress)?;
        let string = rep.string.as_ref().expect("string ran");
        let path = &string.path;
        let e: Vec<f64> = path
            .energies
            .iter()
            .map(|&v| self.cyl.energy_r(v))
            .collect();
        let s: Vec<f64> = path
            .images
            .iter()
            .map(|im| self.s_of(im))
            .collect::<Result<_>>()?;
        let mut record = PathRecord {
            a,
            b,
            s,
            energy_r: e.clone(),
            string_barrier: self.cyl.energy_r(path.barrier),
            neb_barrier: rep.neb.as_ref().map(|r| self.cyl.energy_r(r.path.barrier)),
            ts: None,
            outcome: String::new(),
            seconds: 0.0,
        };
        // an interior local minimum deep enough below its neighbouring maxima?
        let m = e.len() - 1;
        let split = interior_minimum(&e, self.opt.split_tol);
        if let (Some(k), true) = (split, depth < self.opt.split_depth) {
            let st = states::relax(self.cyl, &path.images[k])?;
            if st.negative == 0 && st.converged {
                let (mid, _) = self.add_minimum(&st, &format!("path {a} -> {b}"))?;
                if mid != a && mid != b {
                    record.outcome = format!("split at {mid}");
                    record.seconds = start.elapsed().as_secs_f64();
                    let mut left = path.images[..=k].to_vec();
                    left[k] = st.x.clone();
                    let mut right = path.images[k..].to_vec();
                    right[0] = st.x.clone();
                    self.connect(a, mid, left, depth + 1)?;
                    self.connect(mid, b, right, depth + 1)?;
                    self.finish_path(record, &format!("split-at-{mid}"))?;
                    return Ok(());
                }
            }
        }
        let outcome = if path.ts_index == 0 || path.ts_index == m {
            "no-interior-maximum".to_string()
        } else {
            let k = path.ts_index;
            let tangent = band_tangent(&path.images, k);
            self.store_saddle(&path.images[k], &tangent, a, b, &mut record)?
        };
        record.outcome = outcome.clone();
        record.seconds = start.elapsed().as_secs_f64();
        self.progress.note(&format!(
            "path {a} -> {b}: string barrier {:.5} E_r{}; {outcome} ({:.1} s)",
            record.string_barrier,
            record
                .neb_barrier
                .map(|v| format!(", NEB {v:.5}"))
                .unwrap_or_default(),
            record.seconds
        ));
        self.finish_path(record, &outcome)
    }

    /// Records the attempt of band `record` with `outcome`: its profile
    /// first (`paths.csv`, tagged with the attempt's index), then the attempt
    /// (`attempts.csv`), so a kill between the two only repeats the work.
    fn finish_path(&mut self, record: PathRecord, outcome: &str) -> Result<()> {
        self.log.add_path(&record, self.db.attempts().len())?;
        self.db.record_attempt(record.a, record.b, outcome)?;
        self.db.save()?;
        self.report.paths.push(record);
        Ok(())
    }

    /// Refines `guess` (band tangent `tangent`) to a first-order saddle and
    /// stores it ([`Self::store_refined`]).
    fn store_saddle(
        &mut self,
        guess: &[f64],
        tangent: &[f64],
        a: usize,
        b: usize,
        record: &mut PathRecord,
    ) -> Result<String> {
        match refine_saddle_along(self.cyl, guess, Some(tangent))? {
            Ok(r) => self.store_refined(r, a, b, &mut record.ts, "band"),
            Err(outcome) => Ok(outcome),
        }
    }

    /// Descends from the first-order saddle `r` along ± its unstable mode
    /// and stores it between the minima reached (found from minima `a`, `b`
    /// by `how`); sets `ts` to its id.
    fn store_refined(
        &mut self,
        r: Refined,
        a: usize,
        b: usize,
        ts_id: &mut Option<usize>,
        how: &str,
    ) -> Result<String> {
        let Some(sides) = states::descents(self.cyl, &r.x)? else {
            return Ok("no-mode".into());
        };
        if sides.iter().any(|st| st.negative != 0 || !st.converged) {
            return Ok("descent-not-minimum".into());
        }
        let mut ends = Vec::new();
        for st in &sides {
            ends.push(self.add_minimum(st, "descent")?.0);
        }
        let (ma, mb) = (ends[0], ends[1]);
        self.progress.note(&format!(
            "descents from the saddle at E_r = {:.5}: minima {ma} and {mb}",
            self.cyl.energy_r(r.energy)
        ));
        if ma == mb {
            return Ok(format!("descends-to-one-minimum-{ma}"));
        }
        let energy_r = self.cyl.energy_r(r.energy);
        let dup = self.db.transition_states().iter().find(|ts| {
            ((ts.min_a == ma && ts.min_b == mb) || (ts.min_a == mb && ts.min_b == ma))
                && (ts.energy_r - energy_r).abs() <= self.opt.energy_tol
        });
        if let Some(ts) = dup {
            *ts_id = Some(ts.id);
            return Ok(format!("ts-known-{}", ts.id));
        }
        let mut ts = TransitionState::new(ma, mb, energy_r, r.energy);
        ts.negative_eigenvalues = r.saddle.negative;
        ts.path_length = self.cyl.path_s(&r.x, &self.load_minimum(ma)?)?;
        ts.extra.insert("s_from_unbuckled".into(), self.s_of(&r.x)?);
        ts.extra.insert("grad_max".into(), r.grad_max);
        ts.extra
            .insert("refined".into(), if r.converged { 1.0 } else { 0.0 });
        ts.extra.insert(
            "negative_eigenvalue".into(),
            r.saddle.lowest.first().copied().unwrap_or(f64::NAN),
        );
        let id = self.db.add_transition_state(ts)?;
        self.db
            .save_coordinates(StateKind::TransitionState, id, &r.x)?;
        self.db.save()?;
        *ts_id = Some(id);
        self.progress.note(&format!(
            "transition state {id}: {ma} <-> {mb}, E_r = {energy_r:.5} ({how} {a} -> {b})"
        ));
        Ok(if (ma, mb) == (a, b) || (ma, mb) == (b, a) {
            "ts".into()
        } else {
            format!("ts-between-{ma}-{mb}")
        })
    }

    /// The known minimum nearest to `w` up to symmetry (excluding `not`), with the symmetry.
    fn nearest(&self, w: &[f64], not: usize) -> Option<(usize, Symmetry)> {
        let lat = self.cyl.lattice();
        self.w
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != not)
            .map(|(i, wi)| {
                let (d, g) = shape_distance(&lat, wi, w);
                (i, d, g)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _, g)| (i, g))
    }

    /// Runs again every path whose last attempt found no first-order saddle,
    /// from the straight band between its minima (the first aligned to the
    /// second by the symmetry of least shape distance).
    fn retry_failed(&mut self) -> Result<()> {
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for t in self.db.attempts() {
            let key = (t.min_a.min(t.min_b), t.min_a.max(t.min_b));
            if !pairs.contains(&key) {
                pairs.push(key);
            }
        }
        pairs.retain(|&(a, b)| {
            self.db
                .attempted(a, b)
                .is_some_and(|t| t.outcome.starts_with("no-saddle"))
        });
        self.retrying = true;
        for (a, b) in pairs {
            if self.out_of_time() {
                break;
            }
            let lat = self.cyl.lattice();
            let (_, g) = shape_distance(&lat, &self.w[a], &self.w[b]);
            let xa = self.cyl.expand(&self.load_minimum(a)?)?;
            let aligned = self.cyl.problem().restrict(&transform(self.cyl, &xa, g))?;
            let xb = self.load_minimum(b)?;
            let t1 = Instant::now();
            self.progress.note(&format!("retrying path {a} -> {b}"));
            self.connect(a, b, vec![aligned, xb], 0)?;
            self.report.seconds_paths += t1.elapsed().as_secs_f64();
        }
        self.retrying = false;
        Ok(())
    }

    /// Relaxes a seed and connects it to its nearest known minimum.
    fn seed(&mut self, name: &str, y0: &[f64]) -> Result<()> {
        if self.done.contains(name) || self.out_of_time() {
            self.report.skipped_seeds += 1;
            return Ok(());
        }
        let t0 = Instant::now();
        let st = states::relax(self.cyl, y0)?;
        self.report.seconds_seeds += t0.elapsed().as_secs_f64();
        if st.negative != 0 || !st.converged {
            self.progress.note(&format!(
                "seed {name}: not a minimum ({} negative, converged {})",
                st.negative, st.converged
            ));
            self.done.add(name, None)?;
            return Ok(());
        }
        let (id, new) = self.add_minimum(&st, name)?;
        if new {
            if let Some((p, g)) = self.nearest(&st.w, id) {
                let xp = self.cyl.expand(&self.load_minimum(p)?)?;
                let aligned = self.cyl.problem().restrict(&transform(self.cyl, &xp, g))?;
                let t1 = Instant::now();
                self.connect(p, id, vec![aligned, st.x.clone()], 0)?;
                self.report.seconds_paths += t1.elapsed().as_secs_f64();
            }
        }
        self.done.add(name, Some(id))
    }

    /// A probe of minimum `from` at (θ, z); connects it to the released state.
    fn probe(&mut self, name: &str, from: usize, theta: f64, z: f64) -> Result<Option<usize>> {
        if self.out_of_time() && !self.done.contains(name) {
            return Ok(None);
        }
        if self.done.contains(name) {
            self.report.skipped_seeds += 1;
            return Ok(self.done.child(name));
        }
        let t0 = Instant::now();
        let y = self.load_minimum(from)?;
        let pr = states::probe(self.cyl, &y, theta, z, self.progress)?;
        self.report.seconds_seeds += t0.elapsed().as_secs_f64();
        let st = &pr.released;
        if st.negative != 0 || !st.converged {
            self.done.add(name, None)?;
            return Ok(None);
        }
        let (id, _) = self.add_minimum(st, name)?;
        let s = pr
            .samples
            .iter()
            .map(|p| self.s_of(&p.state))
            .collect::<Result<Vec<_>>>()?;
        let record = ProbeRecord {
            name: name.into(),
            from,
            to: id,
            s,
            energy_r: pr.samples.iter().map(|p| p.energy_r).collect(),
            force: pr.samples.iter().map(|p| p.force).collect(),
        };
        // the profile is on disk before the seed is listed as done
        self.log.add_probe(&record)?;
        self.report.probes.push(record);
        if id != from {
            let mut band: Vec<Vec<f64>> = pr.samples.iter().map(|p| p.state.clone()).collect();
            band.push(st.x.clone());
            // drop probing states that coincide with the released state
            let t1 = Instant::now();
            self.connect(from, id, band, 0)?;
            self.report.seconds_paths += t1.elapsed().as_secs_f64();
        }
        self.done.add(name, Some(id))?;
        Ok(Some(id))
    }
}

/// Where to probe a buckled minimum next: the height of its row nearest
/// mid-length and the middle of the widest azimuthal gap between its dimples.
pub fn next_probe_site(cyl: &Cylinder, st: &State) -> Option<(f64, f64)> {
    let dimples = &st.label.found;
    if dimples.is_empty() {
        return None;
    }
    let mid = 0.5 * cyl.scene.length();
    let zrow = dimples
        .iter()
        .map(|d| d.z)
        .min_by(|a, b| (a - mid).abs().total_cmp(&(b - mid).abs()))?;
    let size = 0.25 * cyl.scene.length();
    let mut th: Vec<f64> = dimples
        .iter()
        .filter(|d| (d.z - zrow).abs() < size)
        .map(|d| d.theta)
        .collect();
    th.sort_by(|a, b| a.total_cmp(b));
    let mut best = (th[0] + PI, 2.0 * PI); // one dimple: opposite side
    if th.len() > 1 {
        best = (0.0, 0.0);
        for k in 0..th.len() {
            let (a, b) = (
                th[k],
                if k + 1 < th.len() {
                    th[k + 1]
                } else {
                    th[0] + 2.0 * PI
                },
            );
            if b - a > best.1 {
                best = (0.5 * (a + b), b - a);
            }
        }
    }
    if th.len() == 1 {
        // next to the dimple, one dimple width away, rather than opposite
        best.0 = th[0] + 2.0 * PI / 9.0;
    }
    Some((best.0.rem_euclid(2.0 * PI), zrow))
}

/// Runs (or resumes) a survey of `cyl` at its λ into `db` (see the module docs).
pub fn survey(
    cyl: &mut Cylinder,
    db: &mut Database,
    opt: &SurveyOptions,
    progress: &dyn Progress,
) -> Result<SurveyReport> {
    opt.validate(cyl)?;
    let start = Instant::now();
    let (mut sv, u) = Survey::open(cyl, db, opt, progress, start)?;
    // probes and dimple-adding chains, named by their height (a later run
    // with other heights probes them too)
    for &zf in &opt.probe_z {
        let z = zf * sv.cyl.scene.length();
        let k = format!("-z{zf}");
        let mut cur = sv.probe(&format!("probe{k}"), u, 0.0, z)?;
        for c in 0..opt.chain {
            let Some(from) = cur else { break };
            if from == u {
                break;
            }
            let y = sv.load_minimum(from)?;
            let st = State {
                label: super::label::label(
                    &sv.cyl.lattice(),
                    &sv.w[from],
                    &states::label_options(sv.cyl),
                ),
                x: y,
                energy_r: 0.0,
                w: sv.w[from].clone(),
                negative: 0,
                lowest: 0.0,
                converged: true,
            };
            let Some((theta, zrow)) = next_probe_site(sv.cyl, &st) else {
                break;
            };
            let next = sv.probe(&format!("probe{k}-chain{c}"), from, theta, zrow)?;
            if next == Some(from) {
                break;
            }
            cur = next;
        }
    }
    // buckling-mode seeds
    if opt.modes > 0 {
        let seeds = states::mode_seeds(
            sv.cyl,
            &sv.origin,
            opt.modes,
            opt.mode_amplitude * sv.cyl.thickness,
        )?;
        for (k, y) in seeds.iter().enumerate() {
            sv.seed(&format!("mode{}{}", k / 2, ["+", "-"][k % 2]), y)?;
        }
    }
    // regular dimple patterns
    for &(rows, per_row) in &opt.patterns {
        let depth = opt.pattern_depth;
        let y = states::pattern_seed(sv.cyl, &sv.origin, rows, per_row, depth * sv.cyl.thickness);
        // the default depth keeps the seed names of earlier databases
        let name = if depth == 3.0 {
            format!("pattern{rows}x{per_row}")
        } else {
            format!("pattern{rows}x{per_row}-depth{depth}")
        };
        sv.seed(&name, &y)?;
    }
    // random seeds
    for k in 0..opt.random {
        let bumps = 1 + (k * 4) % 9;
        let y = states::random_seed(sv.cyl, &sv.origin, bumps, 1000 + k as u64);
        sv.seed(&format!("random{k}"), &y)?;
    }
    if opt.retry_failed && opt.paths {
        sv.retry_failed()?;
    }
    let mut report = sv.report;
    report.seconds_total = start.elapsed().as_secs_f64();
    Ok(report)
}

/// Options of [`escape`].
#[derive(Clone, Debug, PartialEq)]
pub struct EscapeOptions {
    /// Database ids of the minima to search out of (empty: every minimum).
    pub minima: Vec<usize>,
    /// Softest Hessian modes of each minimum followed (each on both sides).
    pub modes: usize,
    /// Iteration limit of each eigenvector-following search.
    pub max_iterations: usize,
}

impl Default for EscapeOptions {
    fn default() -> Self {
        Self {
            minima: Vec::new(),
            modes: 3,
            max_iterations: 250,
        }
    }
}

/// One single-ended search of [`escape`].
#[derive(Clone, Debug, PartialEq)]
pub struct EscapeRecord {
    /// Minimum searched out of (database id).
    pub minimum: usize,
    /// Mode followed (0-based, ascending eigenvalue) and its side (±1).
    pub mode: usize,
    /// See `mode`.
    pub sign: f64,
    /// `E_r` of the search's end point and its number of negative eigenvalues.
    pub energy_r: f64,
    /// See `energy_r`.
    pub negative: usize,
    /// Iterations of the search.
    pub iterations: usize,
    /// Outcome (`"ts"`, `"ts-between-3-7"`, `"ts-known-2"`, `"not-converged-…"`, …).
    pub outcome: String,
    /// Transition state stored or matched (database id).
    pub ts: Option<usize>,
    /// Wall-clock seconds of the search and descent.
    pub seconds: f64,
}

/// Single-ended saddle searches out of known minima (eigenvector following
/// along each minimum's `modes` softest modes, both sides,
/// [`super::saddles::escape_search`]); every first-order saddle found is
/// descended along ± its unstable mode and stored between the minima
/// reached, as a band's is (new minima are added). The lowest stored
/// transition state adjacent to a minimum bounds its escape barrier from
/// above. Searches already run are listed in `DIR/seeds_done.txt`
/// (`escape<id>-mode<k><+|->`) and skipped on a rerun; `opt` gives the
/// duplicate tolerances and the time limit (no search starts after it).
pub fn escape(
    cyl: &mut Cylinder,
    db: &mut Database,
    opt: &SurveyOptions,
    esc: &EscapeOptions,
    progress: &dyn Progress,
) -> Result<Vec<EscapeRecord>> {
    if esc.modes > MAX_MODES {
        return Err(DsmError::invalid(format!(
            "modes = {}: at most {MAX_MODES} modes per minimum",
            esc.modes
        )));
    }
    if esc.max_iterations == 0 {
        return Err(DsmError::invalid("max_iterations must be at least 1"));
    }
    let known = db.minima().len();
    if let Some(&bad) = esc.minima.iter().find(|&&id| id >= known) {
        return Err(DsmError::invalid(format!(
            "minimum {bad} is not in the database (it holds {known})"
        )));
    }
    let start = Instant::now();
    let (mut sv, _) = Survey::open(cyl, db, opt, progress, start)?;
    let ids: Vec<usize> = if esc.minima.is_empty() {
        sv.db.minima().iter().map(|m| m.id).collect()
    } else {
        esc.minima.clone()
    };
    let known = sv.db.minima().len();
    if let Some(&bad) = ids.iter().find(|&&id| id >= known) {
        return Err(DsmError::invalid(format!(
            "minimum {bad} is not in the database (it holds {known})"
        )));
    }
    let band_tol = transition_options(sv.cyl, false, 0).tol;
    let mut out = Vec::new();
    for id in ids {
        let x = sv.load_minimum(id)?;
        let modes = lowest_modes(sv.cyl.problem(), &x, esc.modes, &eig_options())?;
        for (k, m) in modes.iter().enumerate() {
            for sign in [1.0, -1.0] {
                let name = format!("escape{id}-mode{k}{}", if sign > 0.0 { "+" } else { "-" });
                if sv.done.contains(&name) || sv.out_of_time() {
                    continue;
                }
                let t0 = Instant::now();
                let r = escape_search(sv.cyl, &x, m, sign, esc.max_iterations)?;
                let mut ts = None;
                let (energy_r, negative, iterations) =
                    (sv.cyl.energy_r(r.energy), r.saddle.negative, r.iterations);
                let outcome = if r.saddle.is_first_order_saddle() && r.grad_max <= band_tol {
                    sv.store_refined(r, id, id, &mut ts, "escape from")?
                } else {
                    format!("not-converged-gmax-{:.1e}-negative-{negative}", r.grad_max)
                };
                let seconds = t0.elapsed().as_secs_f64();
                sv.progress.note(&format!(
                    "{name}: {outcome}, E_r = {energy_r:.5} ({iterations} iterations, {seconds:.1} s)"
                ));
                sv.done.add(&name, ts)?;
                out.push(EscapeRecord {
                    minimum: id,
                    mode: k,
                    sign,
                    energy_r,
                    negative,
                    iterations,
                    outcome,
                    ts,
                    seconds,
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::{drop_coincident, interior_minimum};

    /// Hand-made profiles: a dip of 0.5 between maxima 2 and 3 is found at its
    /// index; a dip shallower than the tolerance, a monotone profile and a
    /// too-short profile give none.
    #[test]
    fn interior_minimum_of_hand_made_profiles() {
        assert_eq!(interior_minimum(&[0.0, 2.0, 1.5, 3.0, 0.0], 0.4), Some(2));
        assert_eq!(interior_minimum(&[0.0, 2.0, 1.5, 3.0, 0.0], 0.6), None);
        assert_eq!(interior_minimum(&[0.0, 1.0, 2.0, 3.0], 0.0), None);
        assert_eq!(interior_minimum(&[1.0], 0.0), None);
        assert_eq!(interior_minimum(&[], 0.0), None);
    }

    /// States within the tolerance of the previous kept one are dropped; the
    /// last state replaces a coinciding predecessor, so both ends survive.
    #[test]
    fn drop_coincident_keeps_both_ends() {
        let band = vec![
            vec![0.0],
            vec![1e-6],
            vec![1.0],
            vec![2.0],
            vec![2.0 + 1e-6],
        ];
        assert_eq!(
            drop_coincident(&band, 1e-3),
            vec![vec![0.0], vec![1.0], vec![2.0 + 1e-6]]
        );
    }
}

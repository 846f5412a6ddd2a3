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
//! 6. unless `paths` is false, every new minimum is connected to the
//!    unbuckled state before the next seed starts, by the connection engine
//!    ([`crate::landscape::connect`] with [`super::system::CylinderSystem`]):
//!    the missing-connection Dijkstra search picks each gap, a band is
//!    relaxed between its ends (`method`: Newton-preconditioned string or
//!    DNEB), every interior band maximum is refined to a stationary point,
//!    a first-order saddle is pushed off along ± its mode, both sides
//!    relaxed and the saddle stored between the minima it actually joins;
//!    minima found on the way are stored too. A pair tried `max_tries`
//!    times is given up; a connection stops after `max_attempts` bands.
//! 7. a final sweep over minima still not connected to the unbuckled state;
//!    what is left is reported in [`SurveyReport::unconnected`].
//!
//! A probe in progress is checkpointed after every indenter step
//! (`DIR/probes_in_progress/`, see `probe_checkpoint`) and resumed there.
//!
//! Each band's profile goes to `paths.csv` (with its attempt number) before
//! the attempt is recorded, so a killed survey loses no profile of work it
//! recorded. Transition states that duplicate known ones (same minima,
//! `E_r` within `energy_tol`) are not stored twice.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod probe_checkpoint;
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

pub use super::connect::ConnectMethod;
use super::connect::{engine_options, ConnectRun, ConnectSettings};
use super::label::{shape_distance, Symmetry};
use super::saddles::escape_search;
use super::states::{self, eig_options, State};
use super::system::{CylinderSystem, SystemOptions};
use super::Cylinder;
use crate::error::{DsmError, Result};
use crate::landscape::connect::{AttemptReport, ConnectOptions, Connector, SaddleResult};
use crate::landscape::{Database, Minimum, StateKind};
use crate::path::saddle::lowest_modes;
use crate::path::StationaryPoint;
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
    /// Intervals of a first band (images − 1); a retry of a pair uses more.
    pub images: usize,
    /// Iteration limit of a pair's first band relaxation (the `t`-th retry
    /// of a pair uses `t + 1` times the intervals and the iterations).
    pub path_iterations: usize,
    /// Band iterations each image's Hessian factorisation serves
    /// ([`ConnectSettings::band_refresh`]; default 3).
    pub band_refresh: usize,
    /// Attempts of one pair of minima before the gap search gives it up.
    pub max_tries: usize,
    /// Attempts (bands) of one connection of a new minimum to the unbuckled
    /// state before it is left unconnected (a later run tries again).
    pub max_attempts: usize,
    /// Band dips relaxed to stepping-stone minima per attempt that leaves
    /// its pair apart ([`ConnectSettings::band_minima`]; 0 = none).
    pub band_minima: usize,
    /// Failed saddle searches whose end points are relaxed to stepping-stone
    /// minima per attempt that leaves its pair apart
    /// ([`ConnectSettings::search_minima`]; 0 = none).
    pub search_minima: usize,
    /// Softest modes followed by the escape searches out of a minimum that
    /// has ended `max_tries` attempts without a transition state, once the
    /// gap search has no pair left ([`ConnectSettings::escape_modes`]; 0 = none).
    pub escape_modes: usize,
    /// Iteration limit of each escape search
    /// ([`ConnectSettings::escape_iterations`]).
    pub escape_iterations: usize,
    /// Flat bands join their pair without a saddle search
    /// ([`ConnectSettings::band_joins`]).
    pub band_joins: bool,
    /// How bands are relaxed and their maxima refined (default:
    /// Newton-preconditioned string and Newton–Raphson on the exact Hessian).
    pub method: ConnectMethod,
    /// Largest `|ΔE_r|` of duplicate states.
    pub energy_tol: f64,
    /// Largest symmetry-reduced RMS radial difference of duplicate minima (thicknesses).
    pub shape_tol: f64,
    /// Wall-clock limit of the whole run in seconds (`None`: no limit): no
    /// connection attempt starts after it, and no new seed starts once the
    /// time left is less than the mean cost of a seed plus a connection so
    /// far in this run (so the last seed's minimum is still connected); the
    /// survey can be resumed later.
    pub time_limit: Option<f64>,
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
            path_iterations: 60,
            band_refresh: 3,
            max_tries: 2,
            max_attempts: 50,
            band_minima: ConnectSettings::default().band_minima,
            search_minima: ConnectSettings::default().search_minima,
            escape_modes: ConnectSettings::default().escape_modes,
            escape_iterations: ConnectSettings::default().escape_iterations,
            band_joins: ConnectSettings::default().band_joins,
            method: ConnectMethod::Newton,
            energy_tol: 1e-4,
            shape_tol: 0.05,
            time_limit: None,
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
        if self.max_tries == 0 {
            return Err(DsmError::invalid("max_tries must be at least 1"));
        }
        if self.max_attempts == 0 {
            return Err(DsmError::invalid("max_attempts must be at least 1"));
        }
        for (what, v) in [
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
            if self.band_refresh == 0 {
                return Err(DsmError::invalid(
                    "band_refresh must be at least 1 (1 = refactor every band iteration)",
                ));
            }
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
    /// Minima not connected to the unbuckled state when the run stopped
    /// (always empty when paths are off or the unbuckled state is a saddle:
    /// nothing is connected then).
    pub unconnected: Vec<usize>,
}

/// `x` (full coordinates) under lattice symmetry `g` ([`Cylinder::symmetry_image`]).
pub fn transform(cyl: &Cylinder, x: &[f64], g: Symmetry) -> Vec<f64> {
    cyl.symmetry_image(x, g)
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
    start: Instant,
    /// The unbuckled state's id: every minimum is connected to its component.
    root: usize,
    /// The seeds done (`seeds_done.txt`).
    done: Seeds,
    /// The profile files (`paths.csv`, `probes.csv`).
    log: SurveyLog,
    /// False when the root is not a minimum (no connection can reach it).
    connectable: bool,
    /// Seeds and probes relaxed in this run, and their seconds.
    seeds_timed: (usize, f64),
    /// Connections of new minima that ran in this run, and their seconds.
    connections_timed: (usize, f64),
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
            start,
            root: 0,
            done,
            log,
            connectable: true,
            seeds_timed: (0, 0.0),
            connections_timed: (0, 0.0),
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
        if st0.negative > 0 && sv.opt.paths {
            // past this mesh's own λ_c: the root is a saddle, which no
            // relaxation reaches, so connections to it cannot succeed
            sv.connectable = false;
            sv.progress.note(&format!(
                "warning: the unbuckled state is not a minimum of this scene \
                 ({} negative eigenvalue(s), lowest {:.3e}): λ = {} is past \
                 this mesh's buckling load; minima only, no paths",
                st0.negative, st0.lowest, sv.cyl.scene.lambda
            ));
        }
        let (u, _) = sv.add_minimum(&st0, "unbuckled")?;
        sv.root = u;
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

    /// True when no new seed should start: the time left is less than the
    /// mean cost of a seed and of a connection so far in this run (so the
    /// last seed's minimum still gets its connection within the limit).
    fn no_time_for_a_seed(&self) -> bool {
        let Some(limit) = self.opt.time_limit else {
            return false;
        };
        let mean = |(n, t): (usize, f64)| if n == 0 { 0.0 } else { t / n as f64 };
        let left = limit - self.start.elapsed().as_secs_f64();
        left <= 0.0 || left < mean(self.seeds_timed) + mean(self.connections_timed)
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

    /// The engine's options for this survey, with what is left of the time limit.
    fn engine_options(&self) -> (SystemOptions, ConnectOptions) {
        engine_options(
            self.cyl,
            &ConnectSettings {
                method: self.opt.method,
                images: self.opt.images,
                path_iterations: self.opt.path_iterations,
                band_refresh: self.opt.band_refresh,
                max_tries: self.opt.max_tries,
                max_attempts: self.opt.max_attempts,
                band_minima: self.opt.band_minima,
                search_minima: self.opt.search_minima,
                escape_modes: self.opt.escape_modes,
                escape_iterations: self.opt.escape_iterations,
                band_joins: self.opt.band_joins,
                energy_tol: self.opt.energy_tol,
                shape_tol: self.opt.shape_tol,
                time_limit: self
                    .opt
                    .time_limit
                    .map(|l| (l - self.start.elapsed().as_secs_f64()).max(0.0)),
            },
        )
    }

    /// Connects minimum `id` to the unbuckled state `root` with the engine
    /// ([`crate::landscape::connect`]); each band's profile goes to
    /// `paths.csv` before its attempt is recorded. Minima the engine finds
    /// are added to the survey's fields.
    fn connect(&mut self, root: usize, id: usize) -> Result<()> {
        if !self.opt.paths
            || !self.connectable
            || root == id
            || self.db.connected(root, id)
            || self.out_of_time()
        {
            return Ok(());
        }
        let t0 = Instant::now();
        let (sysopt, copt) = self.engine_options();
        let Survey {
            cyl,
            db,
            progress,
            origin,
            report,
            log,
            ..
        } = self;
        let cyl: &Cylinder = cyl;
        let sys = CylinderSystem::new(cyl, sysopt)?.with_origin(origin.to_vec());
        let mut write_profile = |rep: &AttemptReport, attempt: usize| {
            let record = path_record(cyl, origin, rep)?;
            if !record.s.is_empty() {
                log.add_path(&record, attempt)?;
            }
            report.paths.push(record);
            Ok(())
        };
        let mut c = Connector::new(&sys, db, copt, *progress)?;
        c.on_attempt(&mut write_profile);
        let pr = c.connect(root, id)?;
        drop(c);
        self.progress.note(&format!(
            "connect {root}-{id}: {:?} after {} attempts ({:.1} s)",
            pr.stop,
            pr.attempts.len(),
            t0.elapsed().as_secs_f64()
        ));
        let took = t0.elapsed().as_secs_f64();
        self.report.seconds_paths += took;
        self.connections_timed.0 += 1;
        self.connections_timed.1 += took;
        self.sync_minima()
    }

    /// Stores the first-order saddle `sp` through the engine (descents on
    /// both sides, new minima, the saddle between the minima reached);
    /// returns the outcome word and the transition state's id.
    fn store_saddle(&mut self, sp: &StationaryPoint) -> Result<(String, Option<usize>)> {
        let mut sp = sp.clone();
        if sp.mode.is_none() {
            // eigenvector following does not hand back its mode: the
            // descents need it
            sp.mode = lowest_modes(self.cyl.problem(), &sp.x, 1, &eig_options())?
                .into_iter()
                .next()
                .map(|m| m.vector);
        }
        let (sysopt, copt) = self.engine_options();
        let cyl: &Cylinder = self.cyl;
        let sys = CylinderSystem::new(cyl, sysopt)?.with_origin(self.origin.clone());
        let mut c = Connector::new(&sys, self.db, copt, self.progress)?;
        let r = c.store_saddle(&sp)?;
        drop(c);
        self.sync_minima()?;
        Ok(match r {
            SaddleResult::Stored(t) => (format!("ts-stored-{t}"), Some(t)),
            SaddleResult::Known(t) => (format!("ts-known-{t}"), Some(t)),
            SaddleResult::OneMinimum(m) => (format!("descends-to-one-minimum-{m}"), None),
            SaddleResult::DescentNotMinimum => ("descent-not-minimum".into(), None),
            other => (format!("{other:?}").to_lowercase(), None),
        })
    }

    /// Loads the radial fields of minima the engine added.
    fn sync_minima(&mut self) -> Result<()> {
        for id in self.w.len()..self.db.minima().len() {
            let x = self.load_minimum(id)?;
            self.w.push(self.cyl.radial_displacement(&x)?);
        }
        Ok(())
    }

    /// Counts a seed or probe that started at `t0`.
    fn timed_seed(&mut self, t0: Instant) {
        let took = t0.elapsed().as_secs_f64();
        self.report.seconds_seeds += took;
        self.seeds_timed.0 += 1;
        self.seeds_timed.1 += took;
    }

    /// Relaxes a seed and connects it to the unbuckled state.
    fn seed(&mut self, name: &str, y0: &[f64]) -> Result<()> {
        if self.done.contains(name) || self.no_time_for_a_seed() {
            self.report.skipped_seeds += 1;
            return Ok(());
        }
        let t0 = Instant::now();
        let st = states::relax(self.cyl, y0)?;
        self.timed_seed(t0);
        if st.negative != 0 || !st.converged {
            self.progress.note(&format!(
                "seed {name}: not a minimum ({} negative, converged {})",
                st.negative, st.converged
            ));
            self.done.add(name, None)?;
            return Ok(());
        }
        let (id, _) = self.add_minimum(&st, name)?;
        self.connect(self.root, id)?;
        self.done.add(name, Some(id))
    }

    /// A probe of minimum `from` at (θ, z); connects it to the released state.
    fn probe(&mut self, name: &str, from: usize, theta: f64, z: f64) -> Result<Option<usize>> {
        if self.no_time_for_a_seed() && !self.done.contains(name) {
            return Ok(None);
        }
        if self.done.contains(name) {
            self.report.skipped_seeds += 1;
            return Ok(self.done.child(name));
        }
        let t0 = Instant::now();
        let y = self.load_minimum(from)?;
        let ck_dir = probe_checkpoint::dir_of(self.db.dir(), name);
        let resumed = probe_checkpoint::read(&ck_dir, from, y.len())?;
        if let Some(ck) = &resumed {
            self.progress.note(&format!(
                "probe {name}: resumed at step {} of {}",
                ck.at.step,
                states::PROBE_STEPS
            ));
        }
        // rows (s, E_r, force) of every sample up to the last accepted step
        let mut rows: Vec<[f64; 3]> = match &resumed {
            Some(ck) => (0..=ck.at.step)
                .map(|k| [ck.s[k], ck.energy_r[k], ck.force[k]])
                .collect(),
            None => {
                let e = self.cyl.energy_r(self.cyl.problem().elastic_energy(&y)?);
                vec![[self.s_of(&y)?, e, 0.0]]
            }
        };
        // the probe's first sample repeats the last of these
        let before = rows.len() - 1;
        let (origin, limit, start) = (&self.origin, self.opt.time_limit, self.start);
        let mut on_step = |cyl: &Cylinder, at: &states::ProbeStep, p: &states::ProbeSample| {
            rows.push([cyl.path_s(&p.state, origin)?, p.energy_r, p.force]);
            let column = |c: usize| rows.iter().map(|r| r[c]).collect();
            let ck = probe_checkpoint::ProbeCheckpoint {
                from,
                at: at.clone(),
                s: column(0),
                energy_r: column(1),
                force: column(2),
            };
            probe_checkpoint::write(&ck_dir, &ck)?;
            Ok(limit.is_none_or(|l| start.elapsed().as_secs_f64() < l))
        };
        let run = states::probe_resumable(
            self.cyl,
            &y,
            theta,
            z,
            resumed.as_ref().map(|ck| &ck.at),
            &mut on_step,
            self.progress,
        )?;
        self.timed_seed(t0);
        let Some(pr) = run else {
            self.progress.note(&format!(
                "probe {name}: stopped at the time limit, checkpointed in {}",
                ck_dir.display()
            ));
            return Ok(None);
        };
        let st = &pr.released;
        if st.negative != 0 || !st.converged {
            self.done.add(name, None)?;
            probe_checkpoint::remove(&ck_dir)?;
            return Ok(None);
        }
        let (id, _) = self.add_minimum(st, name)?;
        // the checkpointed samples before this run's first, then this run's
        let head = &rows[..before];
        let mut s: Vec<f64> = head.iter().map(|r| r[0]).collect();
        for p in &pr.samples {
            s.push(self.s_of(&p.state)?);
        }
        let record = ProbeRecord {
            name: name.into(),
            from,
            to: id,
            s,
            energy_r: head
                .iter()
                .map(|r| r[1])
                .chain(pr.samples.iter().map(|p| p.energy_r))
                .collect(),
            force: head
                .iter()
                .map(|r| r[2])
                .chain(pr.samples.iter().map(|p| p.force))
                .collect(),
        };
        // the profile is on disk before the seed is listed as done
        self.log.add_probe(&record)?;
        self.report.probes.push(record);
        self.connect(self.root, id)?;
        self.done.add(name, Some(id))?;
        probe_checkpoint::remove(&ck_dir)?;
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
    // a last sweep: every minimum the run knows, joined to the unbuckled state
    // (minima the sweep itself finds included)
    if opt.paths && sv.connectable {
        let mut id = 0;
        while id < sv.db.minima().len() && !sv.out_of_time() {
            sv.connect(u, id)?;
            id += 1;
        }
        sv.report.unconnected = (0..sv.db.minima().len())
            .filter(|&m| !sv.db.connected(u, m))
            .collect();
    }
    let mut report = sv.report;
    report.seconds_total = start.elapsed().as_secs_f64();
    Ok(report)
}

/// The profile of one engine attempt as a `paths.csv` record: `s` of
/// every band image from `origin` (eq. 3.4), energies in `E_r`, the
/// transition state stored or matched.
fn path_record(cyl: &Cylinder, origin: &[f64], rep: &AttemptReport) -> Result<PathRecord> {
    let (a, b) = rep.pair;
    let s = rep
        .band
        .iter()
        .map(|im| cyl.path_s(im, origin))
        .collect::<Result<Vec<_>>>()?;
    let e: Vec<f64> = rep.band_energies.iter().map(|&v| cyl.energy_r(v)).collect();
    let top = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let stored = rep.saddles.iter().find_map(|sr| match sr.result {
        SaddleResult::Stored(t) | SaddleResult::Known(t) => Some(t),
        _ => None,
    });
    Ok(PathRecord {
        a,
        b,
        string_barrier: e.first().map_or(f64::NAN, |e0| top - e0),
        s,
        energy_r: e,
        neb_barrier: None,
        ts: stored,
        outcome: rep.outcome.to_string(),
        seconds: rep.seconds,
    })
}

/// Connects a survey's database `db` (which must belong to `cyl`'s scene)
/// with the engine: every minimum to the unbuckled state's component when
/// `pairs` is empty, else each pair in turn (`opt.time_limit` bounds the
/// whole call: no pair starts after it); with `direct`, each pair gets one
/// attempt on exactly that pair ([`Connector::attempt_pair`]) instead of
/// the gap search's choices. Each band's profile goes to
/// `paths.csv` before its attempt is recorded, as in [`survey`].
pub fn connect_database(
    cyl: &Cylinder,
    db: &mut Database,
    system: SystemOptions,
    opt: ConnectOptions,
    pairs: &[(usize, usize)],
    direct: bool,
    progress: &dyn Progress,
) -> Result<ConnectRun> {
    let start = Instant::now();
    db.adopt_scene(&cyl.scene.record()?)?;
    let n = db.minima().len();
    if let Some(&(a, b)) = pairs.iter().find(|(a, b)| *a >= n || *b >= n) {
        return Err(DsmError::invalid(format!(
            "pair {a},{b}: the database has minima 0 to {}",
            n.saturating_sub(1)
        )));
    }
    let root = super::connect::root(db)?;
    let origin = db.load_coordinates(StateKind::Minimum, root)?;
    if origin.len() != cyl.problem().dim() {
        return Err(DsmError::invalid(format!(
            "database {}: minimum {root} has {} coordinates, the scene {}",
            db.dir().display(),
            origin.len(),
            cyl.problem().dim()
        )));
    }
    let seeds = Seeds::open(db.dir(), n)?;
    let mut log = SurveyLog::open(db.dir(), db.attempts().len(), &seeds)?;
    let sys = CylinderSystem::new(cyl, system)?.with_origin(origin.clone());
    let mut write_profile = |rep: &AttemptReport, attempt: usize| {
        let record = path_record(cyl, &origin, rep)?;
        if !record.s.is_empty() {
            log.add_path(&record, attempt)?;
        }
        Ok(())
    };
    if pairs.is_empty() {
        let mut c = Connector::new(&sys, db, opt, progress)?;
        c.on_attempt(&mut write_profile);
        return Ok(ConnectRun::All(c.connect_unconnected(root)?));
    }
    let mut out = Vec::new();
    for &(a, b) in pairs {
        let mut o = opt;
        if let Some(limit) = opt.time_limit {
            let left = limit - start.elapsed().as_secs_f64();
            if left <= 0.0 {
                break;
            }
            o.time_limit = Some(left);
        }
        let mut c = Connector::new(&sys, db, o, progress)?;
        c.on_attempt(&mut write_profile);
        out.push(if direct {
            c.attempt_pair(a, b)?
        } else {
            c.connect(a, b)?
        });
    }
    Ok(ConnectRun::Pairs(out))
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
    /// Outcome: `ts-stored-<id>` / `ts-known-<id>` (transition-state id),
    /// `descends-to-one-minimum-<id>`, `descent-not-minimum`,
    /// `not-converged-gmax-…-negative-…`.
    pub outcome: String,
    /// Transition state stored or matched (database id).
    pub ts: Option<usize>,
    /// Wall-clock seconds of the search and descent.
    pub seconds: f64,
}

/// Header of [`append_escapes`].
pub const ESCAPES_HEADER: &str = "minimum,label,minimum_energy_r,mode,sign,end_energy_r,\
negative_eigenvalues,iterations,outcome,ts,seconds";

/// Appends one row per record to `path` (`escapes.csv`, header
/// [`ESCAPES_HEADER`] when new), rewriting it atomically; labels and
/// energies of the minima from `db`.
pub fn append_escapes(
    path: &std::path::Path,
    db: &Database,
    records: &[EscapeRecord],
) -> Result<()> {
    let mut text = if crate::io::exists(path) {
        crate::io::check_regular_file(path, None)?;
        crate::io::read_text(path)?
    } else {
        format!("{ESCAPES_HEADER}\n")
    };
    for r in records {
        let m = db.minima().get(r.minimum).ok_or_else(|| {
            DsmError::invalid(format!(
                "escape record names minimum {}, not in the database",
                r.minimum
            ))
        })?;
        text.push_str(&format!(
            "{},{},{:.8},{},{},{:.8},{},{},{},{},{:.1}\n",
            r.minimum,
            m.label,
            m.energy_r,
            r.mode,
            if r.sign > 0.0 { "+" } else { "-" },
            r.energy_r,
            r.negative,
            r.iterations,
            r.outcome,
            r.ts.map(|t| t.to_string()).unwrap_or_default(),
            r.seconds
        ));
    }
    crate::io::write_atomic(path, text.as_bytes())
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
    // a saddle is stored when its largest force is at most the band tolerance
    let band_tol = 2e-3 * sv.cyl.kb / sv.cyl.thickness;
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
                    (sv.cyl.energy_r(r.energy), r.index, r.iterations);
                let outcome = if r.is_first_order_saddle() && r.grad_max <= band_tol {
                    let sp = r;
                    let (result, ts_id) = sv.store_saddle(&sp)?;
                    ts = ts_id;
                    result
                } else {
                    format!("not-converged-gmax-{:.1e}-negative-{negative}", r.grad_max)
                };
                let seconds = t0.elapsed().as_secs_f64();
                sv.progress.note(&format!(
                    "{name}: {outcome}, E_r = {energy_r:.5} ({iterations} iterations, {seconds:.1} s)"
                ));
                sv.done.add(&name, None)?;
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

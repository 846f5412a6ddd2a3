//! A restartable on-disk database of stationary points: minima, transition
//! states joining pairs of minima, and a record of attempted connections.
//!
//! Layout of a database directory `DIR` (columns in `docs/README-landscape.md`):
//! - `DIR/minima.csv` — header `id,energy_r,label,rows,dimples,negative_eigenvalues,energy[,extra…]`;
//! - `DIR/transition_states.csv` — header
//!   `id,min_a,min_b,energy_r,negative_eigenvalues,energy,path_length,barrier_from_a,barrier_from_b[,extra…]`;
//! - `DIR/attempts.csv` — header `min_a,min_b,outcome`;
//! - `DIR/states/min_<id>.f64`, `DIR/states/ts_<id>.f64` — coordinates
//!   (8 bytes `DSMSTATE`, `u64` count `n`, `n` `f64`, all little-endian).
//!
//! - `DIR/scene.toml` — the scene the database belongs to (its keys as a
//!   scene file gives them), written at creation by
//!   [`Database::open_or_create_for`] and checked on every later open: a
//!   database of another scene is refused, naming the keys that differ;
//! - `DIR/lock` — the pid of the process writing the database. A writer
//!   holds an advisory lock on it (released by the OS when the process ends,
//!   even by `kill -9`); a second writer is refused with the holder's pid.
//!
//! Only regular files are read (a FIFO or device in the directory is refused
//! before it is opened, so it cannot block a reader; so is a symlink out of
//! the directory).
//!
//! Ids are 0-based and equal the record's position (`minima()[id].id == id`).
//! Changes live in memory until [`Database::save`], which rewrites the three
//! CSV files, each through a temporary file and a rename, in the order minima,
//! transition states, attempts: an interrupted save leaves every file either
//! old or new, and never a transition state naming a minimum that is not on
//! disk. Leftover `*.tmp` files are ignored on opening and replaced on saving.

use std::collections::{BTreeMap, BTreeSet};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::states;
use super::table::{check_field, push_extra, write_atomic, Table};
use crate::error::{DsmError, Result};

/// Fixed leading columns of `minima.csv`.
pub const MINIMA_COLUMNS: [&str; 7] = [
    "id",
    "energy_r",
    "label",
    "rows",
    "dimples",
    "negative_eigenvalues",
    "energy",
];
/// Fixed leading columns of `transition_states.csv`.
pub const TS_COLUMNS: [&str; 9] = [
    "id",
    "min_a",
    "min_b",
    "energy_r",
    "negative_eigenvalues",
    "energy",
    "path_length",
    "barrier_from_a",
    "barrier_from_b",
];
/// Columns of `attempts.csv`.
pub const ATTEMPT_COLUMNS: [&str; 3] = ["min_a", "min_b", "outcome"];

/// A local minimum of the energy.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Minimum {
    /// 0-based id, assigned by [`Database::add_minimum`].
    pub id: usize,
    /// Dimensionless energy used for ranking and graphs (the survey's `E_r`).
    pub energy_r: f64,
    /// Short human label (e.g. a dimple pattern `1x9`); no `,`, `"` or line break.
    pub label: String,
    /// Pattern descriptor: number of rows (e.g. of dimples); 0 if not applicable.
    pub rows: usize,
    /// Pattern descriptor: number of dimples; 0 if not applicable.
    pub dimples: usize,
    /// Number of negative Hessian eigenvalues found on the free DOFs (0 for a true minimum).
    pub negative_eigenvalues: usize,
    /// Raw energy in the model's own units.
    pub energy: f64,
    /// Optional extra numeric columns (name → finite value), written after the fixed ones.
    pub extra: BTreeMap<String, f64>,
}

impl Minimum {
    /// A minimum with the given energies and label, every other field 0/empty.
    pub fn new(energy_r: f64, energy: f64, label: impl Into<String>) -> Self {
        Self {
            energy_r,
            energy,
            label: label.into(),
            ..Self::default()
        }
    }
}

/// The extra column that marks a [`TransitionState`] as a band join (value
/// 1): the highest sampled state of a band whose whole profile spans at
/// most the duplicate energy tolerance, stored in place of a refined saddle
/// (see [`crate::landscape::connect::ConnectOptions::band_joins`]).
pub const BAND_JOIN_COLUMN: &str = "band_join";

/// A transition state (first-order saddle) joining two minima, or a band
/// join ([`TransitionState::is_band_join`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TransitionState {
    /// 0-based id, assigned by [`Database::add_transition_state`].
    pub id: usize,
    /// Id of the minimum on one side.
    pub min_a: usize,
    /// Id of the minimum on the other side.
    pub min_b: usize,
    /// Dimensionless energy (same scale as [`Minimum::energy_r`]).
    pub energy_r: f64,
    /// Number of negative Hessian eigenvalues on the free DOFs (1 for a first-order saddle).
    pub negative_eigenvalues: usize,
    /// Raw energy in the model's own units.
    pub energy: f64,
    /// Length of the path from `min_a` to `min_b` through this state (caller's measure, e.g. eq. 3.4).
    pub path_length: f64,
    /// `energy_r - minima[min_a].energy_r`, set by [`Database::add_transition_state`].
    pub barrier_from_a: f64,
    /// `energy_r - minima[min_b].energy_r`, set by [`Database::add_transition_state`].
    pub barrier_from_b: f64,
    /// Optional extra numeric columns (name → finite value).
    pub extra: BTreeMap<String, f64>,
}

impl TransitionState {
    /// A transition state between `min_a` and `min_b`, one negative
    /// eigenvalue, every other field 0/empty.
    pub fn new(min_a: usize, min_b: usize, energy_r: f64, energy: f64) -> Self {
        Self {
            min_a,
            min_b,
            energy_r,
            energy,
            negative_eigenvalues: 1,
            ..Self::default()
        }
    }

    /// True for a band join: not a refined saddle but the highest sampled
    /// state of a band between `min_a` and `min_b` whose profile spans at
    /// most the duplicate energy tolerance, so `energy_r` is an upper bound
    /// of a barrier below the database's energy resolution
    /// (`negative_eigenvalues` is 0: the state is not a stationary point).
    pub fn is_band_join(&self) -> bool {
        self.extra.get(BAND_JOIN_COLUMN) == Some(&1.0)
    }
}

/// One attempt to connect two minima, so a resumed survey need not repeat it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Attempt {
    /// Id of the first minimum.
    pub min_a: usize,
    /// Id of the second minimum.
    pub min_b: usize,
    /// Free-form outcome word chosen by the caller (e.g. `connected`, `failed`); no `,`, `"` or line break.
    pub outcome: String,
}

/// Which kind of stationary point a coordinate file belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateKind {
    /// A minimum: `states/min_<id>.f64`.
    Minimum,
    /// A transition state: `states/ts_<id>.f64`.
    TransitionState,
}

/// The file naming the scene a database belongs to.
pub const SCENE_FILE: &str = "scene.toml";
/// The writer's lock file.
pub const LOCK_FILE: &str = "lock";

/// The database: records in memory, persisted to a directory by [`Database::save`].
#[derive(Clone, Debug)]
pub struct Database {
    dir: PathBuf,
    minima: Vec<Minimum>,
    transition_states: Vec<TransitionState>,
    attempts: Vec<Attempt>,
    /// Connected components of the minima through the transition states.
    components: crate::landscape::UnionFind,
    /// The scene the database belongs to (`DIR/scene.toml`), if recorded.
    scene: Option<toml::Table>,
    /// The writer's lock (`None`: opened read-only, [`Database::save`] refuses).
    lock: Option<Arc<std::fs::File>>,
}

impl Database {
    /// Opens the database in `dir` for writing, creating the directory (and
    /// `dir/states`) if needed; an empty or new directory gives an empty
    /// database. Takes the writer's lock (`DIR/lock`): fails if another
    /// process (or another open database in this one) holds it, naming its pid.
    /// A recorded scene (`DIR/scene.toml`) is read but not checked (see
    /// [`Database::open_or_create_for`]). Errors name the file and 1-based
    /// line at fault.
    pub fn open_or_create(dir: impl AsRef<Path>) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        let states = dir.join("states");
        std::fs::create_dir_all(&states).map_err(|e| DsmError::io("create", &states, e))?;
        let lock = take_lock(&dir)?;
        let mut db = Self::read(dir)?;
        db.lock = Some(Arc::new(lock));
        Ok(db)
    }

    /// [`Database::open_or_create`] for the scene `scene` (its keys as a
    /// scene file gives them): a new (empty) database records it in
    /// `DIR/scene.toml`; one with a recorded scene must have been made for
    /// the same scene, else the open fails naming every key that differs. A
    /// database made before scenes were recorded (minima but no
    /// `scene.toml`) is opened with no scene: the caller checks that its
    /// states fit before it calls [`Database::adopt_scene`] (the cylinder
    /// survey checks the DOF count and the unbuckled state).
    pub fn open_or_create_for(dir: impl AsRef<Path>, scene: &toml::Table) -> Result<Self> {
        let mut db = Self::open_or_create(dir)?;
        if db.scene.is_some() || db.minima.is_empty() {
            db.adopt_scene(scene)?;
        }
        Ok(db)
    }

    /// Checks that the database belongs to `scene` (the keys that differ are
    /// named in the error); a database with no recorded scene records
    /// `scene` now (`DIR/scene.toml`, atomically).
    pub fn adopt_scene(&mut self, scene: &toml::Table) -> Result<()> {
        match &self.scene {
            Some(recorded) => check_same_scene(&self.dir, recorded, scene),
            None => {
                self.check_writable()?;
                let text = toml::to_string(scene).map_err(|e| {
                    DsmError::invalid(format!("cannot write the scene record: {e}"))
                })?;
                write_atomic(&self.dir.join(SCENE_FILE), text.as_bytes())?;
                self.scene = Some(scene.clone());
                Ok(())
            }
        }
    }

    /// Opens an existing database in `dir` for reading only (no lock is
    /// taken, nothing is created; [`Database::save`] and
    /// [`Database::save_coordinates`] refuse). Files are replaced atomically
    /// by a writer, so a reader sees each file old or new.
    pub fn open_read_only(dir: impl AsRef<Path>) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        if !dir.is_dir() {
            return Err(DsmError::invalid(format!(
                "{}: no such database directory",
                dir.display()
            )));
        }
        Self::read(dir)
    }

    /// The scene the database belongs to (`DIR/scene.toml`), if recorded.
    pub fn scene(&self) -> Option<&toml::Table> {
        self.scene.as_ref()
    }

    /// Whether this handle may write (it holds the lock).
    pub fn writable(&self) -> bool {
        self.lock.is_some()
    }

    fn read(dir: PathBuf) -> Result<Self> {
        let mut db = Self {
            dir,
            minima: Vec::new(),
            transition_states: Vec::new(),
            attempts: Vec::new(),
            components: crate::landscape::UnionFind::new(0),
            scene: None,
            lock: None,
        };
        let scene_path = db.dir.join(SCENE_FILE);
        if crate::io::exists(&scene_path) {
            crate::io::check_regular_file(&scene_path, Some(&db.dir))?;
            let text = crate::io::read_text(&scene_path)?;
            let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
                DsmError::invalid(format!(
                    "{}: {}",
                    scene_path.display(),
                    crate::limits::echo_lines(e.to_string().trim_end())
                ))
            })?;
            db.scene = Some(table);
        }
        if let Some(t) = db.read_table("minima.csv", &MINIMA_COLUMNS)? {
            db.minima = parse_minima(&t)?;
        }
        if let Some(t) = db.read_table("transition_states.csv", &TS_COLUMNS)? {
            db.transition_states = parse_transition_states(&t, db.minima.len())?;
        }
        if let Some(t) = db.read_table("attempts.csv", &ATTEMPT_COLUMNS)? {
            db.attempts = parse_attempts(&t, db.minima.len())?;
        }
        db.components = crate::landscape::UnionFind::new(db.minima.len());
        for t in &db.transition_states {
            db.components.union(t.min_a, t.min_b);
        }
        Ok(db)
    }

    fn read_table(&self, name: &str, fixed: &[&str]) -> Result<Option<Table>> {
        let path = self.dir.join(name);
        if !crate::io::exists(&path) {
            return Ok(None);
        }
        crate::io::check_regular_file(&path, Some(&self.dir))?;
        let text = crate::io::read_text(&path)?;
        Table::parse(&path, &text, fixed).map(Some)
    }

    /// The database directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// All minima, indexed by id.
    pub fn minima(&self) -> &[Minimum] {
        &self.minima
    }

    /// All transition states, indexed by id.
    pub fn transition_states(&self) -> &[TransitionState] {
        &self.transition_states
    }

    /// All recorded connection attempts, oldest first.
    pub fn attempts(&self) -> &[Attempt] {
        &self.attempts
    }

    /// Adds a minimum (its `id` field is overwritten) and returns its new id.
    /// Fails on non-finite energies, a label with `,`/`"`/line break, or a bad extra column.
    pub fn add_minimum(&mut self, mut m: Minimum) -> Result<usize> {
        check_energy("minimum energy_r", m.energy_r)?;
        check_energy("minimum energy", m.energy)?;
        check_field("minimum label", &m.label)?;
        check_extra(&m.extra, &MINIMA_COLUMNS)?;
        m.id = self.minima.len();
        self.minima.push(m);
        self.components.push();
        Ok(self.minima.len() - 1)
    }

    /// Adds a transition state (its `id`, `barrier_from_a` and `barrier_from_b`
    /// are overwritten from the stored minima) and returns its new id. Both
    /// minima must exist. A state below one of its minima is accepted (its
    /// barrier is then negative); graphs treat it as joining at the higher minimum.
    pub fn add_transition_state(&mut self, mut ts: TransitionState) -> Result<usize> {
        check_energy("transition-state energy_r", ts.energy_r)?;
        check_energy("transition-state energy", ts.energy)?;
        check_energy("transition-state path_length", ts.path_length)?;
        check_extra(&ts.extra, &TS_COLUMNS)?;
        for (name, m) in [("min_a", ts.min_a), ("min_b", ts.min_b)] {
            if m >= self.minima.len() {
                return Err(DsmError::invalid(format!(
                    "transition state {name} = {m}: no such minimum (the database has {})",
                    self.minima.len()
                )));
            }
        }
        ts.id = self.transition_states.len();
        ts.barrier_from_a = ts.energy_r - self.minima[ts.min_a].energy_r;
        ts.barrier_from_b = ts.energy_r - self.minima[ts.min_b].energy_r;
        self.components.union(ts.min_a, ts.min_b);
        self.transition_states.push(ts);
        Ok(self.transition_states.len() - 1)
    }

    /// Records an attempt to connect minima `a` and `b` with outcome word `outcome`.
    pub fn record_attempt(&mut self, a: usize, b: usize, outcome: &str) -> Result<()> {
        check_field("attempt outcome", outcome)?;
        if outcome.is_empty() {
            return Err(DsmError::invalid("attempt outcome may not be empty"));
        }
        for m in [a, b] {
            if m >= self.minima.len() {
                return Err(DsmError::invalid(format!("attempt: no minimum {m}")));
            }
        }
        self.attempts.push(Attempt {
            min_a: a,
            min_b: b,
            outcome: outcome.to_string(),
        });
        Ok(())
    }

    /// The latest recorded attempt between `a` and `b` (in either order), if any.
    pub fn attempted(&self, a: usize, b: usize) -> Option<&Attempt> {
        self.attempts
            .iter()
            .rev()
            .find(|t| (t.min_a, t.min_b) == (a, b) || (t.min_a, t.min_b) == (b, a))
    }

    /// The first minimum for which `pred` holds.
    pub fn find_minimum(&self, pred: impl FnMut(&&Minimum) -> bool) -> Option<usize> {
        self.minima.iter().find(pred).map(|m| m.id)
    }

    /// Duplicate check: among minima with `|energy_r - m.energy_r| <= energy_tol`,
    /// the one nearest by the caller's `distance` (which knows the system's
    /// symmetries and may load coordinates), if that distance is `<= distance_tol`.
    pub fn find_by(
        &self,
        energy_r: f64,
        energy_tol: f64,
        distance_tol: f64,
        mut distance: impl FnMut(&Minimum) -> Result<f64>,
    ) -> Result<Option<usize>> {
        let mut best: Option<(usize, f64)> = None;
        for m in &self.minima {
            if (m.energy_r - energy_r).abs() <= energy_tol {
                let d = distance(m)?;
                if d <= distance_tol && best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((m.id, d));
                }
            }
        }
        Ok(best.map(|(id, _)| id))
    }

    /// The lowest transition state joining `a` and `b` directly, if any.
    pub fn direct_transition_state(&self, a: usize, b: usize) -> Option<usize> {
        self.transition_states
            .iter()
            .filter(|t| (t.min_a, t.min_b) == (a, b) || (t.min_a, t.min_b) == (b, a))
            .min_by(|x, y| x.energy_r.total_cmp(&y.energy_r))
            .map(|t| t.id)
    }

    /// Whether `a` and `b` are joined by a chain of transition states (at any
    /// energy); `false` for an id out of range. `O(log n)`, kept up to date by
    /// [`Database::add_transition_state`].
    pub fn connected(&self, a: usize, b: usize) -> bool {
        a < self.minima.len()
            && b < self.minima.len()
            && self.components.root(a) == self.components.root(b)
    }

    /// Number of connected components of the minima through the transition
    /// states (each isolated minimum is one; 0 for an empty database).
    pub fn component_count(&self) -> usize {
        (0..self.minima.len())
            .filter(|&i| self.components.root(i) == i)
            .count()
    }

    /// Path of the coordinate file of state `id` of kind `kind`.
    pub fn coordinates_path(&self, kind: StateKind, id: usize) -> PathBuf {
        let name = match kind {
            StateKind::Minimum => format!("min_{id}.f64"),
            StateKind::TransitionState => format!("ts_{id}.f64"),
        };
        self.dir.join("states").join(name)
    }

    /// Fails unless this handle holds the writer's lock.
    fn check_writable(&self) -> Result<()> {
        if self.lock.is_none() {
            return Err(DsmError::invalid(format!(
                "database {} was opened read-only",
                self.dir.display()
            )));
        }
        Ok(())
    }

    /// Writes the coordinates of an existing state now (atomically; independent of [`Database::save`]).
    pub fn save_coordinates(&self, kind: StateKind, id: usize, x: &[f64]) -> Result<()> {
        self.check_writable()?;
        let n = match kind {
            StateKind::Minimum => self.minima.len(),
            StateKind::TransitionState => self.transition_states.len(),
        };
        if id >= n {
            return Err(DsmError::invalid(format!(
                "save_coordinates: no {kind:?} with id {id} (the database has {n})"
            )));
        }
        states::write(&self.coordinates_path(kind, id), x)
    }

    /// Reads the coordinates of a state written by [`Database::save_coordinates`].
    pub fn load_coordinates(&self, kind: StateKind, id: usize) -> Result<Vec<f64>> {
        let path = self.coordinates_path(kind, id);
        crate::io::check_regular_file(&path, Some(&self.dir))?;
        states::read(&path)
    }

    /// Writes `minima.csv`, `transition_states.csv` and `attempts.csv`, each atomically, in that order.
    pub fn save(&self) -> Result<()> {
        self.check_writable()?;
        let names = extra_names(self.minima.iter().map(|m| &m.extra));
        let mut s = header(&MINIMA_COLUMNS, &names);
        for m in &self.minima {
            s.push_str(&format!(
                "{},{},{},{},{},{},{}",
                m.id, m.energy_r, m.label, m.rows, m.dimples, m.negative_eigenvalues, m.energy
            ));
            push_extra(&mut s, &names, &m.extra);
            s.push('\n');
        }
        write_atomic(&self.dir.join("minima.csv"), s.as_bytes())?;

        let names = extra_names(self.transition_states.iter().map(|t| &t.extra));
        let mut s = header(&TS_COLUMNS, &names);
        for t in &self.transition_states {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{}",
                t.id,
                t.min_a,
                t.min_b,
                t.energy_r,
                t.negative_eigenvalues,
                t.energy,
                t.path_length,
                t.barrier_from_a,
                t.barrier_from_b
            ));
            push_extra(&mut s, &names, &t.extra);
            s.push('\n');
        }
        write_atomic(&self.dir.join("transition_states.csv"), s.as_bytes())?;

        let mut s = header(&ATTEMPT_COLUMNS, &[]);
        for a in &self.attempts {
            s.push_str(&format!("{},{},{}\n", a.min_a, a.min_b, a.outcome));
        }
        write_atomic(&self.dir.join("attempts.csv"), s.as_bytes())
    }
}

/// Takes the writer's lock on `DIR/lock` (creating the file) and writes this
/// process's pid into it; fails naming the holder's pid when it is taken.
fn take_lock(dir: &Path) -> Result<std::fs::File> {
    let path = dir.join(LOCK_FILE);
    if crate::io::exists(&path) {
        crate::io::check_regular_file(&path, Some(dir))?;
    }
    let err = |e: std::io::Error| DsmError::io("lock", &path, e);
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(err)?;
    match f.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = f.read_to_string(&mut holder);
            let holder = crate::limits::echo(holder.trim());
            return Err(DsmError::invalid(format!(
                "database {} is in use by process {holder} (it holds {}); \
                 wait for it to finish, or give another directory",
                dir.display(),
                path.display()
            )));
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(err(e)),
    }
    f.set_len(0).map_err(err)?;
    f.rewind().map_err(err)?;
    writeln!(f, "{}", std::process::id()).map_err(err)?;
    f.sync_all().map_err(err)?;
    Ok(f)
}

/// Fails unless the scene records `recorded` (the database's) and `wanted`
/// have the same keys and values, naming every key that differs.
fn check_same_scene(dir: &Path, recorded: &toml::Table, wanted: &toml::Table) -> Result<()> {
    let keys: BTreeSet<&String> = recorded.keys().chain(wanted.keys()).collect();
    let show = |v: Option<&toml::Value>| v.map_or("(unset)".to_string(), |v| v.to_string());
    let diffs: Vec<String> = keys
        .into_iter()
        .filter(|k| recorded.get(*k) != wanted.get(*k))
        .map(|k| {
            format!(
                "{k} = {} there, {} here",
                crate::limits::echo(&show(recorded.get(k))),
                crate::limits::echo(&show(wanted.get(k)))
            )
        })
        .collect();
    if diffs.is_empty() {
        return Ok(());
    }
    Err(DsmError::invalid(format!(
        "database {} belongs to another scene ({}): {}",
        dir.display(),
        dir.join(SCENE_FILE).display(),
        diffs.join("; ")
    )))
}

fn check_energy(what: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(DsmError::non_finite(format!("{what} = {v} is not finite")))
    }
}

fn check_extra(extra: &BTreeMap<String, f64>, fixed: &[&str]) -> Result<()> {
    for (k, v) in extra {
        check_field("extra column name", k)?;
        if k.is_empty() || fixed.contains(&k.as_str()) {
            return Err(DsmError::invalid(format!(
                "extra column name '{k}' is empty or a fixed column"
            )));
        }
        check_energy(&format!("extra column {k}"), *v)?;
    }
    Ok(())
}

fn extra_names<'a>(it: impl Iterator<Item = &'a BTreeMap<String, f64>>) -> Vec<String> {
    let set: BTreeSet<&String> = it.flat_map(|e| e.keys()).collect();
    set.into_iter().cloned().collect()
}

fn header(fixed: &[&str], extra: &[String]) -> String {
    let mut s = fixed.join(",");
    for n in extra {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    s
}

fn check_id(t: &Table, line: usize, id: usize, expected: usize) -> Result<()> {
    if id != expected {
        return Err(t.error(
            line,
            &format!("id {id} out of order, expected {expected} (ids are 0, 1, 2, ... in order)"),
        ));
    }
    Ok(())
}

fn check_min_ref(t: &Table, line: usize, m: usize, n_minima: usize) -> Result<()> {
    if m >= n_minima {
        return Err(t.error(
            line,
            &format!("minimum {m} does not exist (minima.csv has {n_minima})"),
        ));
    }
    Ok(())
}

fn parse_minima(t: &Table) -> Result<Vec<Minimum>> {
    let mut out = Vec::with_capacity(t.rows.len());
    for (line, r) in &t.rows {
        let line = *line;
        let id = t.usize(line, r, 0)?;
        check_id(t, line, id, out.len())?;
        out.push(Minimum {
            id,
            energy_r: t.f64(line, r, 1)?,
            label: r[2].clone(),
            rows: t.usize(line, r, 3)?,
            dimples: t.usize(line, r, 4)?,
            negative_eigenvalues: t.usize(line, r, 5)?,
            energy: t.f64(line, r, 6)?,
            extra: t.extra(line, r, MINIMA_COLUMNS.len())?,
        });
    }
    Ok(out)
}

fn parse_transition_states(t: &Table, n_minima: usize) -> Result<Vec<TransitionState>> {
    let mut out = Vec::with_capacity(t.rows.len());
    for (line, r) in &t.rows {
        let line = *line;
        let id = t.usize(line, r, 0)?;
        check_id(t, line, id, out.len())?;
        let (min_a, min_b) = (t.usize(line, r, 1)?, t.usize(line, r, 2)?);
        check_min_ref(t, line, min_a, n_minima)?;
        check_min_ref(t, line, min_b, n_minima)?;
        out.push(TransitionState {
            id,
            min_a,
            min_b,
            energy_r: t.f64(line, r, 3)?,
            negative_eigenvalues: t.usize(line, r, 4)?,
            energy: t.f64(line, r, 5)?,
            path_length: t.f64(line, r, 6)?,
            barrier_from_a: t.f64(line, r, 7)?,
            barrier_from_b: t.f64(line, r, 8)?,
            extra: t.extra(line, r, TS_COLUMNS.len())?,
        });
    }
    Ok(out)
}

fn parse_attempts(t: &Table, n_minima: usize) -> Result<Vec<Attempt>> {
    let mut out = Vec::with_capacity(t.rows.len());
    for (line, r) in &t.rows {
        let line = *line;
        let (min_a, min_b) = (t.usize(line, r, 0)?, t.usize(line, r, 1)?);
        check_min_ref(t, line, min_a, n_minima)?;
        check_min_ref(t, line, min_b, n_minima)?;
        if r[2].is_empty() {
            return Err(t.error(line, "empty outcome"));
        }
        out.push(Attempt {
            min_a,
            min_b,
            outcome: r[2].clone(),
        });
    }
    Ok(out)
}

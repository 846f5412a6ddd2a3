//! The [`Connector`]: the connect loop of [`super`] over a database.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use super::band::{band_tangent, end_neighbour, flat, significant_maxima, significant_minima};
use super::gap;
use super::{BandMethod, ConnectOptions, Outcome, Relaxed, System};
use crate::error::{DsmError, Result, Status};
use crate::landscape::{Database, StateKind, TransitionState, BAND_JOIN_COLUMN};
use crate::path::dneb::{self, DnebOptions};
use crate::path::string::{self, StringOptions};
use crate::path::StationaryPoint;
use crate::progress::Progress;
use crate::solve::Counted;

/// What became of one saddle search from a band maximum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SaddleResult {
    /// A new transition state, stored with this id.
    Stored(usize),
    /// An equal transition state between the same minima was stored already.
    Known(usize),
    /// Both descents reached this one minimum.
    OneMinimum(usize),
    /// A descent did not end on a checked minimum.
    DescentNotMinimum,
    /// The same saddle as an earlier search of the attempt.
    Duplicate,
    /// The search did not converge on a first-order saddle.
    NotFirstOrder,
    /// The search failed numerically (a non-finite energy).
    Failed,
}

/// One saddle search of an attempt.
#[derive(Clone, Debug, PartialEq)]
pub struct SaddleReport {
    /// The band image it started from.
    pub image: usize,
    /// Its result point (`None` when the search failed numerically).
    pub point: Option<StationaryPoint>,
    /// What became of it.
    pub result: SaddleResult,
    /// Wall-clock seconds of the search (the descents excluded).
    pub seconds: f64,
}

/// One attempt: a band between a pair and the searches from its maxima.
#[derive(Clone, Debug, PartialEq)]
pub struct AttemptReport {
    /// The pair (minimum ids) attempted.
    pub pair: (usize, usize),
    /// Earlier attempts of this pair (0 for the first).
    pub try_index: usize,
    /// The outcome recorded in the database.
    pub outcome: Outcome,
    /// Raw energies along the relaxed band (empty when there was none).
    pub band_energies: Vec<f64>,
    /// The relaxed band's states, ends included (empty when there was none).
    pub band: Vec<Vec<f64>>,
    /// Whether the band relaxation reached its tolerance.
    pub band_converged: bool,
    /// Value-and-gradient calls of the band relaxation.
    pub band_gradient_calls: usize,
    /// The saddle searches, highest band maximum first.
    pub saddles: Vec<SaddleReport>,
    /// The band's interior local minima relaxed when its saddles did not
    /// connect the pair (lowest first).
    pub band_minima: Vec<BandMinimum>,
    /// Minima reached from the end points of failed saddle searches when
    /// the attempt left the pair apart ([`super::ConnectOptions::search_minima`];
    /// `image` is the search's start image), in search order.
    pub search_minima: Vec<BandMinimum>,
    /// Wall-clock seconds of the attempt.
    pub seconds: f64,
    /// Wall-clock seconds of the band relaxation alone.
    pub band_seconds: f64,
    /// Wall-clock seconds of the saddle searches from the band's maxima.
    pub search_seconds: f64,
    /// Wall-clock seconds of the descents from the saddles found (both
    /// relaxations and their minimum checks, deduplication, storing).
    pub descent_seconds: f64,
    /// Numeric sparse Cholesky factorisations during the attempt (band,
    /// saddle searches, relaxations) and how many of them failed (an
    /// indefinite shift). Process-wide counts: with several attempts running
    /// at once they include the others' (see [`crate::cholesky::factorisation_counts`]).
    pub factorisations: (usize, usize),
}

/// A band image at an interior local minimum of the profile, relaxed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandMinimum {
    /// The image (0-based, ends included in the count).
    pub image: usize,
    /// The minimum it relaxed to, when the relaxation ended on a checked
    /// minimum.
    pub minimum: Option<usize>,
    /// Whether that minimum was new to the database.
    pub new: bool,
    /// Wall-clock seconds of the relaxation and the store.
    pub seconds: f64,
}

/// Why [`Connector::connect`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The two minima are in one connected component.
    Connected,
    /// Every route has a pair tried `max_tries` times.
    NoPair,
    /// `max_attempts` attempts were made.
    AttemptLimit,
    /// The time limit was reached.
    TimeLimit,
}

/// The attempts made to connect two minima.
#[derive(Clone, Debug, PartialEq)]
pub struct PairReport {
    /// First minimum.
    pub a: usize,
    /// Second minimum.
    pub b: usize,
    /// Why it stopped.
    pub stop: Stop,
    /// The attempts, in order.
    pub attempts: Vec<AttemptReport>,
}

/// The outcome of [`Connector::connect_unconnected`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConnectReport {
    /// The root minimum.
    pub root: usize,
    /// One report per minimum that was not connected to the root when its turn came.
    pub pairs: Vec<PairReport>,
    /// Minima still not connected to the root at the end.
    pub unconnected: Vec<usize>,
    /// True when the time limit ended the run.
    pub time_limit_reached: bool,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// A caller's hook run on every attempt before it is recorded: the report
/// and the 0-based row its outcome will take in `attempts.csv`.
pub type AttemptHook<'a> = &'a mut dyn FnMut(&AttemptReport, usize) -> Result<()>;

/// The connect loop over a database for one [`System`] (see [`super`]).
/// Keeps the minima's coordinates and their pair distances in memory.
pub struct Connector<'a> {
    sys: &'a dyn System,
    db: &'a mut Database,
    opt: ConnectOptions,
    progress: &'a dyn Progress,
    minima: Vec<Vec<f64>>,
    ts: HashMap<usize, Option<Vec<f64>>>,
    distances: HashMap<(usize, usize), f64>,
    hook: Option<AttemptHook<'a>>,
}

fn recoverable(e: &DsmError) -> bool {
    matches!(e.status, Status::NonFinite | Status::NumericalFailure)
}

fn pushed(x: &[f64], v: &[f64], a: f64) -> Vec<f64> {
    x.iter().zip(v).map(|(p, q)| p + a * q).collect()
}

/// New minima among an attempt's stepping stones.
fn new_minima(rep: &AttemptReport) -> usize {
    rep.band_minima
        .iter()
        .chain(&rep.search_minima)
        .filter(|m| m.new)
        .count()
}

/// The outcome of an attempt whose searches are in `rep`; `pair_connected`:
/// its pair is now in one component.
fn outcome_of(rep: &AttemptReport, pair_connected: bool) -> Outcome {
    let stored = rep
        .saddles
        .iter()
        .filter(|s| matches!(s.result, SaddleResult::Stored(_)))
        .count();
    let lowest = |f: fn(&SaddleResult) -> Option<usize>| {
        rep.saddles.iter().filter_map(|s| f(&s.result)).min()
    };
    if stored > 0 {
        if pair_connected {
            Outcome::Connected { stored }
        } else {
            Outcome::TsStored { stored }
        }
    } else if new_minima(rep) > 0 {
        Outcome::MinimaStored {
            stored: new_minima(rep),
        }
    } else if let Some(id) = lowest(|r| match r {
        SaddleResult::Known(id) => Some(*id),
        _ => None,
    }) {
        Outcome::TsKnown(id)
    } else if let Some(id) = lowest(|r| match r {
        SaddleResult::OneMinimum(id) => Some(*id),
        _ => None,
    }) {
        Outcome::DescendsToOneMinimum(id)
    } else if rep
        .saddles
        .iter()
        .any(|s| s.result == SaddleResult::DescentNotMinimum)
    {
        Outcome::DescentNotMinimum
    } else {
        Outcome::NoSaddle
    }
}

impl<'a> Connector<'a> {
    /// A connector on `db` (its minima's coordinates are loaded and checked
    /// against the system's dimension).
    pub fn new(
        sys: &'a dyn System,
        db: &'a mut Database,
        opt: ConnectOptions,
        progress: &'a dyn Progress,
    ) -> Result<Self> {
        if opt.max_tries == 0 {
            return Err(DsmError::invalid("connect: max_tries must be at least 1"));
        }
        if opt.escape_after == 0 {
            return Err(DsmError::invalid(
                "connect: escape_after must be at least 1",
            ));
        }
        if let Some(t) = opt.time_limit {
            if !(t >= 0.0 && t.is_finite()) {
                return Err(DsmError::invalid(format!(
                    "connect: time limit {t} s must be finite and >= 0"
                )));
            }
        }
        let dim = sys.objective().dim();
        let mut minima = Vec::with_capacity(db.minima().len());
        for m in db.minima() {
            let x = db.load_coordinates(StateKind::Minimum, m.id)?;
            if x.len() != dim {
                return Err(DsmError::invalid(format!(
                    "database {}: minimum {} has {} coordinates, the system {dim}",
                    db.dir().display(),
                    m.id,
                    x.len()
                )));
            }
            minima.push(x);
        }
        Ok(Self {
            sys,
            db,
            opt,
            progress,
            minima,
            ts: HashMap::new(),
            distances: HashMap::new(),
            hook: None,
        })
    }

    /// The database.
    pub fn database(&self) -> &Database {
        self.db
    }

    /// Runs `hook` on every later attempt before its outcome is recorded
    /// (e.g. to write the band's profile, so that a kill between the two
    /// loses nothing the database lists as done).
    pub fn on_attempt(&mut self, hook: AttemptHook<'a>) {
        self.hook = Some(hook);
    }

    /// Stores the first-order saddle `sp` (found by any search): descends on
    /// both sides along its mode, stores new minima and the saddle between
    /// the two minima reached, and saves.
    pub fn store_saddle(&mut self, sp: &StationaryPoint) -> Result<SaddleResult> {
        if !sp.is_first_order_saddle() {
            return Ok(SaddleResult::NotFirstOrder);
        }
        let r = self.descend(sp)?;
        self.db.save()?;
        Ok(r)
    }

    /// Coordinates of minimum `id`.
    pub fn minimum(&self, id: usize) -> Option<&[f64]> {
        self.minima.get(id).map(|v| v.as_slice())
    }

    /// Relaxes `x` and stores the minimum reached (saved at once); `None`
    /// when the relaxation does not end on a checked minimum. Returns the
    /// id and whether it is new.
    pub fn add_minimum(&mut self, x: &[f64]) -> Result<Option<(usize, bool)>> {
        let r = self.sys.relax(x)?;
        if !r.minimum {
            return Ok(None);
        }
        let out = self.store_relaxed(&r)?;
        self.db.save()?;
        Ok(Some(out))
    }

    /// Stores a checked minimum unless an equal one is known.
    fn store_relaxed(&mut self, r: &Relaxed) -> Result<(usize, bool)> {
        let mut rec = self.sys.describe(&r.x, r.energy)?;
        let tol = self.sys.tolerances();
        let (sys, minima) = (self.sys, &self.minima);
        let found = self
            .db
            .find_by(rec.energy_r, tol.energy_r, tol.distance, |m| {
                Ok(sys.align(&minima[m.id], &r.x)?.0)
            })?;
        if let Some(id) = found {
            return Ok((id, false));
        }
        rec.energy = r.energy;
        rec.negative_eigenvalues = 0;
        let id = self.db.add_minimum(rec)?;
        self.db.save_coordinates(StateKind::Minimum, id, &r.x)?;
        self.minima.push(r.x.clone());
        Ok((id, true))
    }

    /// The next pair to try towards connecting `a` and `b` ([`gap::next_gap`]).
    pub fn next_gap(&mut self, a: usize, b: usize) -> Result<Option<(usize, usize)>> {
        let Self {
            sys,
            db,
            minima,
            distances,
            opt,
            ..
        } = self;
        gap::next_gap(db, a, b, opt.max_tries, |i, j| {
            let k = (i.min(j), i.max(j));
            if let Some(&d) = distances.get(&k) {
                return Ok(d);
            }
            let d = sys.align(&minima[k.0], &minima[k.1])?.0;
            distances.insert(k, d);
            Ok(d)
        })
    }

    /// Connects minima `a` and `b` (see [`super`]); saves after every attempt.
    pub fn connect(&mut self, a: usize, b: usize) -> Result<PairReport> {
        let deadline = self.deadline();
        self.connect_until(a, b, deadline)
    }

    /// One attempt on exactly the pair `(a, b)`, whatever pair the gap
    /// search would pick (e.g. a pair the missing-connection search passes
    /// over because others are nearer); recorded and saved as any attempt.
    /// No attempt when the two are connected already (`Stop::Connected`);
    /// else `Stop::Connected` or `Stop::AttemptLimit` after the one attempt.
    pub fn attempt_pair(&mut self, a: usize, b: usize) -> Result<PairReport> {
        self.check_id(a)?;
        self.check_id(b)?;
        let mut attempts = Vec::new();
        if a != b && !self.db.connected(a, b) {
            let tries = self.tries(a, b);
            let rep = self.attempt(a, b, tries)?;
            self.note_attempt(&format!("attempt {a}-{b}"), &rep);
            attempts.push(rep);
        }
        let stop = if self.db.connected(a, b) {
            Stop::Connected
        } else {
            Stop::AttemptLimit
        };
        Ok(PairReport {
            a,
            b,
            stop,
            attempts,
        })
    }

    /// Single-ended escape searches out of minimum `m` (see [`super`]):
    /// along ± each of its [`ConnectOptions::escape_modes`] softest modes
    /// ([`System::escape_directions`], [`System::escape_search`]); each new
    /// first-order saddle is descended and stored, the failed searches'
    /// ends are relaxed to stepping stones
    /// ([`ConnectOptions::search_minima`]). Recorded and saved as an attempt
    /// on the pair `(m, m)`; `saddles[k].image` is the search's position
    /// (direction `k / 2`, side `+` for even `k`).
    ///
    /// [`ConnectOptions::escape_modes`]: super::ConnectOptions::escape_modes
    /// [`ConnectOptions::search_minima`]: super::ConnectOptions::search_minima
    pub fn escape(&mut self, m: usize) -> Result<AttemptReport> {
        self.check_id(m)?;
        let tries = self.tries(m, m);
        self.recorded(m, m, tries, |c, rep| c.escape_inner(m, rep))
    }

    /// The minimum to escape from when the gap search has no pair left to
    /// join `a` and `b`: one of their two components with `escape_after` failed attempts
    /// (no transition state stored) and no escape yet; the one with the most
    /// failures, then one of `b`'s component, then the lowest id.
    fn escape_due(&self, a: usize, b: usize) -> Option<usize> {
        if self.opt.escape_modes == 0 {
            return None;
        }
        let mut failures: HashMap<usize, usize> = HashMap::new();
        let mut escaped = std::collections::HashSet::new();
        for t in self.db.attempts() {
            if t.min_a == t.min_b {
                escaped.insert(t.min_a);
            } else if t
                .outcome
                .parse::<Outcome>()
                .is_ok_and(|o| !o.stored_any() && o != Outcome::EndsCoincide)
            {
                *failures.entry(t.min_a).or_default() += 1;
                *failures.entry(t.min_b).or_default() += 1;
            }
        }
        failures
            .into_iter()
            .filter(|&(m, f)| f >= self.opt.escape_after && !escaped.contains(&m))
            .filter(|&(m, _)| self.db.connected(a, m) || self.db.connected(b, m))
            .max_by_key(|&(m, f)| (f, self.db.connected(b, m), std::cmp::Reverse(m)))
            .map(|(m, _)| m)
    }

    /// The pairs through known minima that attempt `rep` points at
    /// ([`ConnectOptions::through_known`]), in the order its stepping stones
    /// reached them.
    ///
    /// [`ConnectOptions::through_known`]: super::ConnectOptions::through_known
    fn pairs_through_known(&self, rep: &AttemptReport) -> Vec<(usize, usize)> {
        let (i, j) = rep.pair;
        if self.db.connected(i, j) && i != j {
            return Vec::new();
        }
        let mut out = Vec::new();
        let known = rep
            .band_minima
            .iter()
            .chain(&rep.search_minima)
            .filter_map(|m| m.minimum);
        for k in known {
            let pair = if i == j {
                // an escape out of i reached k's basin
                (!self.db.connected(i, k)).then_some((i, k))
            } else if k == i || k == j {
                None
            } else if self.db.connected(k, i) && !self.db.connected(k, j) {
                Some((k, j))
            } else if self.db.connected(k, j) && !self.db.connected(k, i) {
                Some((i, k))
            } else {
                None
            };
            if let Some(p) = pair.filter(|p| !out.contains(p)) {
                out.push(p);
            }
        }
        out
    }

    fn deadline(&self) -> Option<Instant> {
        self.opt
            .time_limit
            .map(|t| Instant::now() + Duration::from_secs_f64(t))
    }

    fn check_id(&self, id: usize) -> Result<()> {
        let n = self.db.minima().len();
        if id >= n {
            return Err(DsmError::invalid(format!(
                "connect: no minimum {id} (the database has {n})"
            )));
        }
        Ok(())
    }

    fn connect_until(
        &mut self,
        a: usize,
        b: usize,
        deadline: Option<Instant>,
    ) -> Result<PairReport> {
        self.check_id(a)?;
        self.check_id(b)?;
        let mut attempts = Vec::new();
        let mut through: Vec<(usize, usize)> = Vec::new();
        let stop = loop {
            if self.db.connected(a, b) {
                break Stop::Connected;
            }
            if attempts.len() >= self.opt.max_attempts {
                break Stop::AttemptLimit;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                break Stop::TimeLimit;
            }
            through.retain(|&(i, j)| {
                !self.db.connected(i, j) && self.tries(i, j) < self.opt.max_tries
            });
            // bands first: an escape (several single-ended searches) only
            // once the gap search has no pair left to try
            let rep = if !through.is_empty() {
                let (i, j) = through.remove(0);
                let tries = self.tries(i, j);
                self.attempt(i, j, tries)?
            } else if let Some((i, j)) = self.next_gap(a, b)? {
                let tries = self.tries(i, j);
                self.attempt(i, j, tries)?
            } else if let Some(m) = self.escape_due(a, b) {
                self.escape(m)?
            } else {
                break Stop::NoPair;
            };
            self.note_attempt(&format!("connect {a}-{b}"), &rep);
            if self.opt.through_known {
                for p in self.pairs_through_known(&rep) {
                    if !through.contains(&p) {
                        through.push(p);
                    }
                }
            }
            attempts.push(rep);
        };
        Ok(PairReport {
            a,
            b,
            stop,
            attempts,
        })
    }

    /// Connects every minimum to the connected component of `root`, in id
    /// order, sweeping again while a sweep stored transition states and
    /// minima remain apart. Stops at the time limit.
    pub fn connect_unconnected(&mut self, root: usize) -> Result<ConnectReport> {
        let start = Instant::now();
        let deadline = self.deadline();
        self.check_id(root)?;
        let apart = |db: &Database| {
            (0..db.minima().len())
                .filter(|&m| !db.connected(root, m))
                .collect::<Vec<_>>()
        };
        let mut pairs = Vec::new();
        let mut time_limit_reached = false;
        self.progress
            .start("connect", Some(apart(self.db).len() as u64));
        'sweeps: loop {
            let stored_before = (self.db.transition_states().len(), self.db.minima().len());
            let mut m = 0;
            while m < self.db.minima().len() {
                if !self.db.connected(root, m) {
                    if deadline.is_some_and(|d| Instant::now() >= d) {
                        time_limit_reached = true;
                        break 'sweeps;
                    }
                    let rep = self.connect_until(root, m, deadline)?;
                    let stop = rep.stop;
                    pairs.push(rep);
                    let left = apart(self.db).len();
                    self.progress
                        .update(pairs.len() as u64, &format!("{left} minima apart"));
                    if stop == Stop::TimeLimit {
                        time_limit_reached = true;
                        break 'sweeps;
                    }
                }
                m += 1;
            }
            let stored_after = (self.db.transition_states().len(), self.db.minima().len());
            if stored_after == stored_before || apart(self.db).is_empty() {
                break;
            }
        }
        self.progress.finish();
        Ok(ConnectReport {
            root,
            pairs,
            unconnected: apart(self.db),
            time_limit_reached,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// Progress notes of one attempt (`head` starts each line): its saddle
    /// searches, its outcome and costs, its stepping stones.
    fn note_attempt(&self, head: &str, rep: &AttemptReport) {
        let (i, j) = rep.pair;
        let tries = rep.try_index;
        for sr in &rep.saddles {
            let (index, iterations, gmax) = sr
                .point
                .as_ref()
                .map_or((0, 0, f64::NAN), |p| (p.index, p.iterations, p.grad_max));
            self.progress.note(&format!(
                "{head}: pair {i}-{j}: search from image {}: {:?} (index {index}, {iterations} iterations, max|g| {gmax:.1e}, {:.2} s)",
                sr.image, sr.result, sr.seconds
            ));
        }
        self.progress.note(&format!(
            "{head}: pair {i}-{j} (try {}): {} ({:.2} s: band {:.2} s, {} saddle searches {:.2} s, descents {:.2} s; {} factorisations, {} failed)",
            tries + 1,
            rep.outcome,
            rep.seconds,
            rep.band_seconds,
            rep.saddles.len(),
            rep.search_seconds,
            rep.descent_seconds,
            rep.factorisations.0,
            rep.factorisations.1
        ));
        let stones = rep
            .band_minima
            .iter()
            .map(|m| ("band minimum at", m))
            .chain(rep.search_minima.iter().map(|m| ("search end from", m)));
        for (kind, bm) in stones {
            self.progress.note(&format!(
                "{head}: pair {i}-{j}: {kind} image {}: {} ({:.2} s)",
                bm.image,
                match (bm.minimum, bm.new) {
                    (Some(id), true) => format!("new minimum {id}"),
                    (Some(id), false) => format!("known minimum {id}"),
                    (None, _) => "no checked minimum".into(),
                },
                bm.seconds
            ));
        }
    }

    /// Relaxes `x` and stores the minimum reached: its id and whether it
    /// was new, `(None, false)` when the relaxation failed numerically or
    /// did not end on a checked minimum.
    fn relax_and_store(&mut self, x: &[f64]) -> Result<(Option<usize>, bool)> {
        let relaxed = match self.sys.relax(x) {
            Ok(r) => Some(r).filter(|r| r.minimum),
            Err(e) if recoverable(&e) => None,
            Err(e) => return Err(e),
        };
        match relaxed {
            Some(r) => {
                let (id, new) = self.store_relaxed(&r)?;
                Ok((Some(id), new))
            }
            None => Ok((None, false)),
        }
    }

    /// Attempts recorded so far on the pair `{i, j}`.
    fn tries(&self, i: usize, j: usize) -> usize {
        self.db
            .attempts()
            .iter()
            .filter(|t| (t.min_a, t.min_b) == (i, j) || (t.min_a, t.min_b) == (j, i))
            .count()
    }

    /// One attempt on the pair `(i, j)`, its `tries`-th; records and saves.
    fn attempt(&mut self, i: usize, j: usize, tries: usize) -> Result<AttemptReport> {
        self.recorded(i, j, tries, |c, rep| c.attempt_inner(i, j, tries, rep))
    }

    /// Runs `body` as the `tries`-th attempt on `(i, j)`: times it, counts
    /// its factorisations, runs the hook, records its outcome and saves.
    fn recorded(
        &mut self,
        i: usize,
        j: usize,
        tries: usize,
        body: impl FnOnce(&mut Self, &mut AttemptReport) -> Result<Outcome>,
    ) -> Result<AttemptReport> {
        let start = Instant::now();
        let mut rep = AttemptReport {
            pair: (i, j),
            try_index: tries,
            outcome: Outcome::NoSaddle,
            band_energies: Vec::new(),
            band: Vec::new(),
            band_converged: false,
            band_gradient_calls: 0,
            saddles: Vec::new(),
            band_minima: Vec::new(),
            search_minima: Vec::new(),
            seconds: 0.0,
            band_seconds: 0.0,
            search_seconds: 0.0,
            descent_seconds: 0.0,
            factorisations: (0, 0),
        };
        let before = crate::cholesky::factorisation_counts();
        rep.outcome = body(self, &mut rep)?;
        rep.seconds = start.elapsed().as_secs_f64();
        let after = crate::cholesky::factorisation_counts();
        rep.factorisations = (after.0 - before.0, after.1 - before.1);
        if let Some(h) = self.hook.as_mut() {
            h(&rep, self.db.attempts().len())?;
        }
        self.db.record_attempt(i, j, &rep.outcome.to_string())?;
        self.db.save()?;
        rep.seconds = start.elapsed().as_secs_f64();
        Ok(rep)
    }

    fn attempt_inner(
        &mut self,
        i: usize,
        j: usize,
        tries: usize,
        rep: &mut AttemptReport,
    ) -> Result<Outcome> {
        let sys = self.sys;
        let tol = sys.tolerances();
        let (d, xb) = sys.align(&self.minima[i], &self.minima[j])?;
        if d <= tol.distance {
            return Ok(Outcome::EndsCoincide);
        }
        let scale = tries + 1;
        let segments = (sys.band_images().max(3) - 1) * scale;
        let band0 = sys.initial_band(&self.minima[i], &xb, segments + 1)?;
        let counted = Counted::new(sys.objective());
        let band_start = Instant::now();
        let band = match self.opt.band {
            BandMethod::Dneb(o) => dneb::run(
                &counted,
                band0,
                &DnebOptions {
                    max_iterations: o.max_iterations.saturating_mul(scale),
                    ..o
                },
            ),
            BandMethod::String(o) => string::run_with(
                &counted,
                band0,
                &StringOptions {
                    max_iterations: o.max_iterations.saturating_mul(scale),
                    ..o
                },
                self.progress,
            ),
        };
        rep.band_gradient_calls = counted.gradients();
        rep.band_seconds = band_start.elapsed().as_secs_f64();
        let path = match band {
            Ok(p) => p,
            Err(e) if recoverable(&e) => return Ok(Outcome::BandFailed),
            Err(e) => return Err(e),
        };
        rep.band_energies.clone_from(&path.energies);
        rep.band.clone_from(&path.images);
        rep.band_converged = path.converged;
        let profile_r: Vec<f64> = path.energies.iter().map(|&e| sys.energy_r(e)).collect();
        if self.opt.band_joins {
            if let Some(id) = self.band_join(i, j, &path.images, &path.energies, &profile_r)? {
                return Ok(Outcome::BandJoin(id));
            }
        }
        let maxima = significant_maxima(&profile_r, tol.energy_r);
        let end_seed = end_neighbour(&profile_r);
        if maxima.is_empty() && end_seed.is_none() {
            return Ok(Outcome::NoMaximum);
        }
        let mut found: Vec<(f64, Vec<f64>)> = Vec::new();
        for &k in &maxima {
            self.search_at(&path.images, k, &mut found, rep)?;
        }
        // no saddle joins two minima and the band's highest image is an end:
        // its barrier lies within the first interval, unresolved; follow up
        // from the image beside it
        let joined = |rep: &AttemptReport| {
            rep.saddles
                .iter()
                .any(|s| matches!(s.result, SaddleResult::Stored(_) | SaddleResult::Known(_)))
        };
        if let Some(k) = end_seed.filter(|_| !joined(rep)) {
            // first from just beside the end minimum along the band's way out
            let end = if k == 1 { 0 } else { path.images.len() - 1 };
            self.search_beside_end(&path.images[end], &path.images[k], end, &mut found, rep)?;
            if !joined(rep) && !maxima.contains(&k) {
                self.search_at(&path.images, k, &mut found, rep)?;
            }
        }
        // the band dips into another basin between its ends and its saddles
        // did not join the pair: relax its lowest dips (stepping stones)
        if !self.db.connected(i, j) {
            for k in significant_minima(&profile_r, tol.energy_r)
                .into_iter()
                .take(self.opt.band_minima)
            {
                let t0 = Instant::now();
                let (minimum, new) = self.relax_and_store(&path.images[k])?;
                rep.band_minima.push(BandMinimum {
                    image: k,
                    minimum,
                    new,
                    seconds: t0.elapsed().as_secs_f64(),
                });
            }
        }
        // failed searches descended from the band top: relax both sides of
        // where they stopped (stepping stones on the way between the ends)
        if !self.db.connected(i, j) {
            self.search_stones(rep)?;
        }
        if maxima.is_empty() && found.is_empty() {
            return Ok(if new_minima(rep) > 0 {
                Outcome::MinimaStored {
                    stored: new_minima(rep),
                }
            } else {
                Outcome::NoMaximum
            });
        }
        Ok(outcome_of(rep, self.db.connected(i, j)))
    }

    /// Stores the relaxed band `images` (raw `energies`, dimensionless
    /// `profile_r`) between minima `i`
    /// and `j` as a band join when it is flat: its profile at the images and
    /// at the midpoints between consecutive images spans at most the
    /// duplicate energy tolerance. The highest sampled state is stored, with
    /// `negative_eigenvalues` 0, its `max|g|` and the [`BAND_JOIN_COLUMN`]
    /// marker. `None` when the band is not flat (or a midpoint's energy is
    /// not finite).
    fn band_join(
        &mut self,
        i: usize,
        j: usize,
        images: &[Vec<f64>],
        energies: &[f64],
        profile_r: &[f64],
    ) -> Result<Option<usize>> {
        let sys = self.sys;
        let tol = sys.tolerances().energy_r;
        if !flat(profile_r, tol) {
            return Ok(None);
        }
        let top = (0..energies.len()).fold(0, |b, k| if energies[k] > energies[b] { k } else { b });
        let (mut top_energy, mut top_x) = (energies[top], images[top].clone());
        let mut sampled = profile_r.to_vec();
        for w in images.windows(2) {
            let mid: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| 0.5 * (a + b)).collect();
            let e = match sys.objective().value(&mid) {
                Ok(e) if e.is_finite() => e,
                Ok(_) => return Ok(None),
                Err(e) if recoverable(&e) => return Ok(None),
                Err(e) => return Err(e),
            };
            sampled.push(sys.energy_r(e));
            if !flat(&sampled, tol) {
                return Ok(None);
            }
            if e > top_energy {
                (top_energy, top_x) = (e, mid);
            }
        }
        let mut g = vec![0.0; top_x.len()];
        sys.objective().value_gradient(&top_x, &mut g)?;
        let grad_max = crate::path::refine::gmax(&g);
        let mut ts = TransitionState::new(i, j, sys.energy_r(top_energy), top_energy);
        ts.negative_eigenvalues = 0;
        ts.path_length = sys.path_length(&self.minima[i], &top_x, &self.minima[j])?;
        for (name, v) in sys.saddle_columns(&top_x)? {
            ts.extra.insert(name, v);
        }
        ts.extra.insert("grad_max".into(), grad_max);
        ts.extra.insert(BAND_JOIN_COLUMN.into(), 1.0);
        let id = self.db.add_transition_state(ts)?;
        self.db
            .save_coordinates(StateKind::TransitionState, id, &top_x)?;
        self.ts.insert(id, Some(top_x));
        Ok(Some(id))
    }

    /// The searches of [`Connector::escape`] out of minimum `m`.
    fn escape_inner(&mut self, m: usize, rep: &mut AttemptReport) -> Result<Outcome> {
        let sys = self.sys;
        let x = self.minima[m].clone();
        let t0 = Instant::now();
        let directions = match sys.escape_directions(&x, self.opt.escape_modes.max(1)) {
            Ok(d) => d,
            Err(e) if recoverable(&e) => Vec::new(),
            Err(e) => return Err(e),
        };
        rep.search_seconds += t0.elapsed().as_secs_f64();
        let mut k = 0;
        for d in &directions {
            for sign in [1.0, -1.0] {
                let d: Vec<f64> = d.iter().map(|v| sign * v).collect();
                let t0 = Instant::now();
                let searched = sys.escape_search(&x, &d, &self.opt.saddle);
                let seconds = t0.elapsed().as_secs_f64();
                rep.search_seconds += seconds;
                // no deduplication within the escape: saddles equal in
                // energy and shape near a shallow minimum may still lead to
                // different minima (the store compares the minima joined)
                self.record_search(k, searched, seconds, &mut Vec::new(), rep)?;
                k += 1;
            }
        }
        self.search_stones(rep)?;
        if rep.saddles.is_empty() {
            return Ok(Outcome::NoSaddle);
        }
        Ok(outcome_of(rep, false))
    }

    /// Relaxes both sides (± [`System::push_off`] along its mode) of the
    /// end points of the lowest [`ConnectOptions::search_minima`] failed
    /// searches of `rep` and stores the minima reached.
    ///
    /// [`ConnectOptions::search_minima`]: super::ConnectOptions::search_minima
    fn search_stones(&mut self, rep: &mut AttemptReport) -> Result<()> {
        let sys = self.sys;
        let mut ends: Vec<(usize, StationaryPoint)> = rep
            .saddles
            .iter()
            .filter(|s| s.result == SaddleResult::NotFirstOrder)
            .filter_map(|s| s.point.clone().map(|p| (s.image, p)))
            .collect();
        ends.sort_by(|a, b| a.1.energy.total_cmp(&b.1.energy));
        for (image, sp) in ends.into_iter().take(self.opt.search_minima) {
            let t0 = Instant::now();
            let starts = match &sp.mode {
                Some(m) => {
                    let push = sys.push_off();
                    vec![pushed(&sp.x, m, push), pushed(&sp.x, m, -push)]
                }
                None => vec![sp.x.clone()],
            };
            let mut reached = Vec::new();
            for x in &starts {
                reached.push(self.relax_and_store(x)?);
            }
            let seconds = t0.elapsed().as_secs_f64() / reached.len() as f64;
            for (minimum, new) in reached {
                rep.search_minima.push(BandMinimum {
                    image,
                    minimum,
                    new,
                    seconds,
                });
            }
        }
        Ok(())
    }

    /// Searches a saddle from band image `k` (seeded with the band's
    /// direction there), descends from it when it is a new first-order
    /// saddle of this attempt, and records the search in `rep`.
    fn search_at(
        &mut self,
        images: &[Vec<f64>],
        k: usize,
        found: &mut Vec<(f64, Vec<f64>)>,
        rep: &mut AttemptReport,
    ) -> Result<()> {
        let sys = self.sys;
        let tangent = band_tangent(images, k);
        // a collapsed band has no direction there: start from the lowest mode
        let guess = tangent
            .iter()
            .any(|v| *v != 0.0)
            .then_some(tangent.as_slice());
        let search_start = Instant::now();
        let searched = sys.search_saddle(&images[k], guess, &self.opt.saddle);
        let search_seconds = search_start.elapsed().as_secs_f64();
        rep.search_seconds += search_seconds;
        self.record_search(k, searched, search_seconds, found, rep)
    }

    /// Searches a saddle beside the band's end minimum `x_end` (band image
    /// `end`) towards its neighbour image `next` ([`System::end_search`])
    /// and records it in `rep` as a search from image `end`.
    fn search_beside_end(
        &mut self,
        x_end: &[f64],
        next: &[f64],
        end: usize,
        found: &mut Vec<(f64, Vec<f64>)>,
        rep: &mut AttemptReport,
    ) -> Result<()> {
        let mut d: Vec<f64> = next.iter().zip(x_end).map(|(a, b)| a - b).collect();
        let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return Ok(());
        }
        d.iter_mut().for_each(|v| *v /= norm);
        let t0 = Instant::now();
        let searched = self.sys.end_search(x_end, &d, &self.opt.saddle);
        let seconds = t0.elapsed().as_secs_f64();
        rep.search_seconds += seconds;
        self.record_search(end, searched, seconds, found, rep)
    }

    /// Records the search from `image` (its result `searched`, its
    /// `search_seconds`) in `rep`; descends from it when it is a first-order
    /// saddle not among the attempt's `found` ones.
    fn record_search(
        &mut self,
        image: usize,
        searched: Result<StationaryPoint>,
        search_seconds: f64,
        found: &mut Vec<(f64, Vec<f64>)>,
        rep: &mut AttemptReport,
    ) -> Result<()> {
        let k = image;
        let sys = self.sys;
        let tol = sys.tolerances();
        let sp = match searched {
            Ok(sp) => sp,
            Err(e) if recoverable(&e) => {
                rep.saddles.push(SaddleReport {
                    image: k,
                    point: None,
                    result: SaddleResult::Failed,
                    seconds: search_seconds,
                });
                return Ok(());
            }
            Err(e) => return Err(e),
        };
        let result = if !sp.converged {
            SaddleResult::NotFirstOrder
        } else {
            let er = sys.energy_r(sp.energy);
            let mut dup = false;
            for (e, x) in found.iter() {
                if (e - er).abs() <= tol.energy_r && sys.align(x, &sp.x)?.0 <= tol.distance {
                    dup = true;
                    break;
                }
            }
            if dup {
                SaddleResult::Duplicate
            } else {
                found.push((er, sp.x.clone()));
                let descent_start = Instant::now();
                let r = self.descend(&sp)?;
                rep.descent_seconds += descent_start.elapsed().as_secs_f64();
                r
            }
        };
        rep.saddles.push(SaddleReport {
            image: k,
            point: Some(sp),
            result,
            seconds: search_seconds,
        });
        Ok(())
    }

    /// Coordinates of transition state `id` (cached; `None` when its file
    /// cannot be read).
    fn ts_coordinates(&mut self, id: usize) -> Option<&Vec<f64>> {
        let db = &*self.db;
        self.ts
            .entry(id)
            .or_insert_with(|| db.load_coordinates(StateKind::TransitionState, id).ok())
            .as_ref()
    }

    /// Descends from the first-order saddle `sp` on both sides and stores
    /// it between the minima reached.
    fn descend(&mut self, sp: &StationaryPoint) -> Result<SaddleResult> {
        let sys = self.sys;
        let tol = sys.tolerances();
        let Some(mode) = sp.mode.as_ref() else {
            return Ok(SaddleResult::NotFirstOrder);
        };
        let push = sys.push_off();
        let plus = sys.relax(&pushed(&sp.x, mode, push))?;
        let minus = sys.relax(&pushed(&sp.x, mode, -push))?;
        if !(plus.minimum && minus.minimum) {
            return Ok(SaddleResult::DescentNotMinimum);
        }
        let (ma, _) = self.store_relaxed(&plus)?;
        let (mb, _) = self.store_relaxed(&minus)?;
        if ma == mb {
            return Ok(SaddleResult::OneMinimum(ma));
        }
        let er = sys.energy_r(sp.energy);
        let candidates: Vec<usize> = self
            .db
            .transition_states()
            .iter()
            .filter(|t| {
                ((t.min_a, t.min_b) == (ma, mb) || (t.min_a, t.min_b) == (mb, ma))
                    && (t.energy_r - er).abs() <= tol.energy_r
            })
            .map(|t| t.id)
            .collect();
        for id in candidates {
            // a transition state without readable coordinates is compared by energy alone
            let same = match self.ts_coordinates(id).cloned() {
                Some(x) => sys.align(&x, &sp.x)?.0 <= tol.distance,
                None => true,
            };
            if same {
                return Ok(SaddleResult::Known(id));
            }
        }
        let mut ts = TransitionState::new(ma, mb, er, sp.energy);
        ts.negative_eigenvalues = sp.index;
        ts.path_length = sys.path_length(&self.minima[ma], &sp.x, &self.minima[mb])?;
        for (name, v) in sys.saddle_columns(&sp.x)? {
            ts.extra.insert(name, v);
        }
        ts.extra.insert("grad_max".into(), sp.grad_max);
        if let Some(&l) = sp.lowest.first() {
            ts.extra.insert("lowest_eigenvalue".into(), l);
        }
        ts.extra
            .insert("gradient_calls".into(), sp.gradient_calls as f64);
        ts.extra.insert("hvps".into(), sp.hvps as f64);
        let id = self.db.add_transition_state(ts)?;
        self.db
            .save_coordinates(StateKind::TransitionState, id, &sp.x)?;
        self.ts.insert(id, Some(sp.x.clone()));
        Ok(SaddleResult::Stored(id))
    }
}

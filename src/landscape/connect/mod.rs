//! The connection engine: fills a [`Database`](crate::landscape::Database) with the minima and
//! first-order saddles that join given minima, generic over a [`System`]
//! (pele's `DoubleEndedConnect`, OPTIM/PATHSAMPLE's `NEWCONNECT`).
//!
//! To connect minima `a` and `b`, [`Connector::connect`] repeats until they
//! are in one connected component, or no pair is left to try, or the
//! attempt or time limit is reached:
//! 1. choose the pair by the missing-connection Dijkstra search of [`gap`];
//! 2. relax a band between the pair (its second minimum aligned to the
//!    first): a doubly nudged elastic band on L-BFGS ([`crate::path::dneb`])
//!    or the string method ([`crate::path::string`]); the `t`-th retry of a
//!    pair uses `t + 1` times the segments and the iterations; when the
//!    band is flat (its profile, images and midpoints, spans at most the
//!    duplicate energy tolerance), store it as a band join and stop
//!    ([`ConnectOptions::band_joins`]): its barrier is below resolution;
//! 3. refine the interior local maxima of the band's profile (the
//!    highest, and each other one whose prominence reaches the duplicate
//!    energy tolerance, [`band::significant_maxima`]) to a
//!    first-order saddle by [`System::search_saddle`]: by default the hybrid
//!    eigenvector-following search on Hessian-vector products
//!    ([`crate::path::hybrid`]), seeded with the band's direction there
//!    (preconditioned by [`System::preconditioner`] when the system gives
//!    one); a system may search its own way (the cylinder: Newton–Raphson
//!    along the band); when no saddle found joins two minima and the band's
//!    highest image is one of its ends (the barrier then lies within the
//!    band's first interval), also from just beside that end minimum along
//!    the band's way out ([`System::end_search`]) and, failing that, from the
//!    image beside it;
//! 4. from each new first-order saddle, step off along ± its unstable mode
//!    ([`System::push_off`]), relax both sides ([`System::relax`]),
//!    deduplicate the minima against the database (energy tolerance first,
//!    then the system's distance after alignment), store new minima, and
//!    store the saddle between the two minima it actually joins (unless an
//!    equal one joins them already);
//! 5. when the saddles leave the pair apart, relax the band's lowest
//!    interior local minima ([`ConnectOptions::band_minima`]) and store the
//!    new minima: stepping stones the gap search tries next;
//! 6. record the attempt's [`Outcome`] in `attempts.csv` and save.
//!
//! After an attempt that leaves its pair apart, a stepping stone that
//! relaxed to a known minimum of one end's component pairs that minimum
//! with the other end for the next attempt ([`ConnectOptions::through_known`]).
//!
//! When the gap search has no pair left to try, a minimum of the two
//! components being joined that has ended [`ConnectOptions::escape_after`]
//! attempts without a transition state is escaped from, once
//! ([`Connector::escape`]): single-ended searches
//! along ± its softest modes ([`System::escape_search`]), each first-order
//! saddle found descended and stored as in step 4, the failed searches'
//! ends relaxed as in step 5. A band whose top is a ridge of many soft
//! modes rarely refines to a saddle; the saddles out of its end minima
//! lead to the neighbours the gap search tries next. An escape is recorded
//! in `attempts.csv` as an attempt whose two minima are the same.
//!
//! [`Connector::connect_unconnected`] connects every minimum to the
//! component of a root minimum. Everything it decides from is on disk (the
//! attempts count towards the `max_tries` limit of a pair), so a rerun
//! resumes, and a rerun after everything is connected does nothing.

pub mod band;
mod engine;
pub mod gap;
mod outcome;
mod system;

pub use engine::{
    AttemptHook, AttemptReport, BandMinimum, ConnectReport, Connector, PairReport, SaddleReport,
    SaddleResult, Stop,
};
pub use outcome::Outcome;
pub use system::{Analytic, Relaxed, System, Tolerances};

use crate::path::dneb::DnebOptions;
use crate::path::hybrid::HybridOptions;
use crate::path::string::StringOptions;

/// How the band between a pair is relaxed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BandMethod {
    /// Doubly nudged elastic band on force L-BFGS (gradients only).
    Dneb(DnebOptions),
    /// The string method (e.g. with the Newton-preconditioned optimizer).
    String(StringOptions),
}

impl Default for BandMethod {
    fn default() -> Self {
        Self::Dneb(DnebOptions::default())
    }
}

/// Options of the [`Connector`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConnectOptions {
    /// A pair attempted this many times without a direct transition state
    /// gets weight ∞ in the gap search (≥ 1). Default 2.
    pub max_tries: usize,
    /// Attempts per [`Connector::connect`] call. Default 50.
    pub max_attempts: usize,
    /// The band relaxation.
    pub band: BandMethod,
    /// The saddle search from each band maximum.
    pub saddle: HybridOptions,
    /// When an attempt's saddles leave the pair apart, this many of the
    /// band's interior local minima (those deeper than the duplicate energy
    /// tolerance, lowest first, [`band::significant_minima`]) are relaxed
    /// and stored as new minima: a band that dips below its ends crosses
    /// another basin. 0 turns this off. Default 2.
    pub band_minima: usize,
    /// When an attempt's saddles leave the pair apart, the end points of
    /// this many of its failed saddle searches (lowest first) are relaxed on
    /// both sides of their followed mode (± [`System::push_off`]; the point
    /// itself when the search gives no mode) and the minima reached stored:
    /// a search that wandered off a band top of higher index has descended
    /// towards the intermediate minima the band passes over. 0 turns this
    /// off. Default 2.
    pub search_minima: usize,
    /// Softest modes of a minimum followed (each on both sides) by the
    /// single-ended escape searches out of it ([`System::escape_search`]),
    /// run once per minimum when the gap search has no pair left and a
    /// minimum of the two components being joined has ended `escape_after`
    /// attempts without a transition state. 0 turns escapes off. Default 2.
    pub escape_modes: usize,
    /// Failed attempts (no transition state stored) of a minimum before it
    /// is escaped from (≥ 1). Default 2.
    pub escape_after: usize,
    /// A relaxed band whose profile, sampled at its images and at the
    /// midpoints between them, spans at most the duplicate energy tolerance
    /// ([`Tolerances::energy_r`]) joins its pair without a saddle search: its
    /// highest sampled state is stored as a band join
    /// ([`crate::landscape::TransitionState::is_band_join`]; outcome
    /// [`Outcome::BandJoin`]), an upper bound of a barrier the database
    /// cannot resolve. Such pairs are copies of one state that the mesh
    /// pins at neighbouring sites (a dimple that slides almost freely); the
    /// saddle between them is too flat for a refinement to converge on
    /// (measured on the cylinder at resolution 6: 60 s searches ending at
    /// index 0). Default true.
    pub band_joins: bool,
    /// When an attempt on `(i, j)` leaves the pair apart and one of its
    /// stepping stones (a band dip or a failed search's end) relaxes to a
    /// known minimum `k` of `i`'s component (of `j`'s), the band passed
    /// through `k`'s basin: `(k, j)` (`(i, k)`) is attempted next, before
    /// the gap search's choice (NEWCONNECT's split at an intermediate
    /// minimum). After an escape out of `m`, every known minimum its
    /// searches' ends reach outside `m`'s component is paired with `m`.
    /// Pairs already tried `max_tries` times are skipped. Kept in memory only
    /// (a rerun goes back to the gap search). Measured on the A0 = 0.8
    /// cylinder at resolution 3: the bands from the 1x7s to the 1x8s dip
    /// into the 1x9 on almost every attempt, while the gap search keeps
    /// choosing the nearer 1x7s; the band 1x9–1x8 joins in one attempt
    /// (24 s). Default true.
    pub through_known: bool,
    /// Wall-clock limit in seconds of one `connect` or
    /// `connect_unconnected` call (checked before each attempt). Default none.
    pub time_limit: Option<f64>,
}

impl Default for ConnectOptions {
    fn default() -> Self {
        Self {
            max_tries: 2,
            max_attempts: 50,
            band: BandMethod::default(),
            saddle: HybridOptions::default(),
            band_minima: 2,
            search_minima: 2,
            escape_modes: 2,
            escape_after: 2,
            band_joins: true,
            through_known: true,
            time_limit: None,
        }
    }
}

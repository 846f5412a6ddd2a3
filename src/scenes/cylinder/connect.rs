//! Connecting a cylinder database with the generic engine
//! ([`crate::landscape::connect`]): every minimum to the unbuckled state's
//! component, or given pairs, through first-order saddles.

use super::system::SystemOptions;
use super::{Cylinder, CylinderScene};
use crate::error::{DsmError, Result};
use crate::landscape::connect::{BandMethod, ConnectOptions, ConnectReport, PairReport};
use crate::landscape::Database;
use crate::path::dneb::DnebOptions;
use crate::path::hybrid::HybridOptions;
use crate::path::string::StringOptions;
use crate::path::{PathOptimizer, RollbackOptions};

/// How connection attempts on the cylinder relax bands and refine their maxima.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ConnectMethod {
    /// The string method with Newton-preconditioned images (one sparse
    /// Cholesky per image and iteration), maxima refined by Newton–Raphson
    /// on the exact sparse Hessian with an eigenvector-following fallback.
    #[default]
    Newton,
    /// A doubly nudged elastic band on L-BFGS (gradients only), maxima
    /// refined by the hybrid eigenvector-following search on
    /// Hessian-vector products (the generic engine's defaults).
    Hvp,
}

impl std::str::FromStr for ConnectMethod {
    type Err = DsmError;
    /// Parses `newton` or `hvp` (the CLI's `--method`).
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "newton" => Ok(ConnectMethod::Newton),
            "hvp" => Ok(ConnectMethod::Hvp),
            _ => Err(DsmError::invalid(format!(
                "expected newton or hvp, got {s:?}"
            ))),
        }
    }
}

/// The knobs of a cylinder connection run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConnectSettings {
    /// Band relaxation and saddle refinement.
    pub method: ConnectMethod,
    /// Band intervals of a first attempt.
    pub images: usize,
    /// Iteration limit of each band relaxation.
    pub path_iterations: usize,
    /// Band iterations each image's Hessian factorisation serves with
    /// [`ConnectMethod::Newton`] (`PathOptimizer::Newton`'s `refresh`;
    /// 1 = refactor every iteration). Default 3.
    pub band_refresh: usize,
    /// Attempts of a pair before the gap search gives it up.
    pub max_tries: usize,
    /// Attempts (bands) of one connection before it is given up.
    pub max_attempts: usize,
    /// Band dips relaxed to stepping-stone minima per attempt that leaves
    /// its pair apart ([`ConnectOptions::band_minima`]; 0 = none).
    pub band_minima: usize,
    /// Failed saddle searches whose end points are relaxed to stepping-stone
    /// minima per attempt that leaves its pair apart
    /// ([`ConnectOptions::search_minima`]; 0 = none).
    pub search_minima: usize,
    /// Softest modes of a minimum followed (both sides) by the escape
    /// searches out of it, once it has ended `max_tries` attempts without a
    /// transition state and the gap search has no pair left
    /// ([`ConnectOptions::escape_modes`]; 0 = none).
    pub escape_modes: usize,
    /// Iteration limit of each escape search
    /// ([`SystemOptions::escape_iterations`]).
    pub escape_iterations: usize,
    /// Flat bands (profile within `energy_tol`) join their pair as band
    /// joins, without a saddle search ([`ConnectOptions::band_joins`]).
    pub band_joins: bool,
    /// Largest `|ΔE_r|` of duplicates.
    pub energy_tol: f64,
    /// Largest symmetry-reduced RMS radial difference of duplicates (thicknesses).
    pub shape_tol: f64,
    /// Wall-clock limit (seconds).
    pub time_limit: Option<f64>,
}

impl Default for ConnectSettings {
    fn default() -> Self {
        Self {
            method: ConnectMethod::Newton,
            images: 12,
            path_iterations: 60,
            band_refresh: 3,
            max_tries: 2,
            max_attempts: 50,
            band_minima: ConnectOptions::default().band_minima,
            search_minima: ConnectOptions::default().search_minima,
            escape_modes: ConnectOptions::default().escape_modes,
            escape_iterations: SystemOptions::default().escape_iterations,
            band_joins: true,
            energy_tol: 1e-4,
            shape_tol: 0.05,
            time_limit: None,
        }
    }
}

/// The engine's options for `cyl`, in the scene's units: bands to
/// `2e-3 kb/t` (their maxima only seed the refinement), saddles to
/// `100 ×` the minimiser's force tolerance, steps of at most t (band) and
/// t/4 (saddle search).
pub fn engine_options(cyl: &Cylinder, s: &ConnectSettings) -> (SystemOptions, ConnectOptions) {
    let t = cyl.thickness;
    let tol = 2e-3 * cyl.kb / t;
    let band = match s.method {
        ConnectMethod::Newton => BandMethod::String(StringOptions {
            tol,
            climbing: false,
            max_iterations: s.path_iterations,
            optimizer: PathOptimizer::Newton {
                max_step: t,
                refresh: s.band_refresh,
            },
            progress: false,
            rollback: RollbackOptions {
                patience: 100,
                ..Default::default()
            },
            ..Default::default()
        }),
        ConnectMethod::Hvp => BandMethod::Dneb(DnebOptions {
            spring: cyl.kb / (t * t),
            tol,
            max_iterations: s.path_iterations,
            max_step: t,
            ..Default::default()
        }),
    };
    let system = SystemOptions {
        energy_tol: s.energy_tol,
        shape_tol: s.shape_tol,
        images: s.images,
        hybrid: s.method == ConnectMethod::Hvp,
        escape_iterations: s.escape_iterations,
    };
    let connect = ConnectOptions {
        max_tries: s.max_tries,
        max_attempts: s.max_attempts,
        band,
        saddle: HybridOptions {
            tol: 100.0 * cyl.gtol(),
            max_uphill: 0.25 * t,
            tangent_max_step: 0.25 * t,
            ..Default::default()
        },
        band_minima: s.band_minima,
        search_minima: s.search_minima,
        escape_modes: s.escape_modes,
        escape_after: s.max_tries,
        band_joins: s.band_joins,
        through_known: true,
        time_limit: s.time_limit,
    };
    (system, connect)
}

/// The cylinder scene a database belongs to, from its `DIR/scene.toml`,
/// with `threads` threads (the record leaves threads out).
pub fn scene_of(db: &Database, threads: usize) -> Result<CylinderScene> {
    let Some(t) = db.scene() else {
        return Err(DsmError::invalid(format!(
            "database {} records no scene (no scene.toml): run `dsm cylinder survey` \
             with its scene options on it once to record one",
            db.dir().display()
        )));
    };
    let mut scene: CylinderScene = t.clone().try_into().map_err(|e: toml::de::Error| {
        DsmError::invalid(format!(
            "{}/scene.toml is not a cylinder scene: {}",
            db.dir().display(),
            crate::limits::echo_lines(e.to_string().trim_end())
        ))
    })?;
    scene.threads = threads;
    scene.validate()?;
    Ok(scene)
}

/// The root of a cylinder database's graph: its lowest-id unbuckled minimum
/// (label `0`), else minimum 0.
pub fn root(db: &Database) -> Result<usize> {
    if db.minima().is_empty() {
        return Err(DsmError::invalid(format!(
            "database {} holds no minimum to connect",
            db.dir().display()
        )));
    }
    Ok(db.find_minimum(|m| m.label == "0").unwrap_or(0))
}

/// What [`super::survey::connect_database`] did: the sweep (when no pairs were given) or one report per pair.
#[derive(Clone, Debug, PartialEq)]
pub enum ConnectRun {
    /// Every minimum connected to the root's component.
    All(ConnectReport),
    /// The given pairs.
    Pairs(Vec<PairReport>),
}

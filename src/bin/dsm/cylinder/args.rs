//! What the `dsm cylinder` subcommands share: the scene flags, the parsers
//! of their choice-valued flags and the message of a failed write.

use std::path::{Path, PathBuf};

use clap::Args;
use dsm::scenes::cylinder::connect::ConnectSettings;
use dsm::scenes::cylinder::survey::ConnectMethod;
use dsm::scenes::cylinder::{CylinderScene, EndRings};
use dsm::{DsmError, Result};

/// Scene keys shared by the subcommands (flags override the scene file,
/// which overrides the defaults: A0 = 0.8, R0/t = 247, λ = 0.9986, 5 edges per wavelength).
#[derive(Args, Debug)]
pub(super) struct SceneArgs {
    /// Scene file (TOML; keys of `dsm::scenes::cylinder::CylinderScene`).
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Aspect ratio A0 = L0 / (2 R0).
    #[arg(long)]
    aspect: Option<f64>,
    /// Relative thickness R0 / t.
    #[arg(long)]
    rt: Option<f64>,
    /// Element edges per classical buckling wavelength.
    #[arg(long)]
    resolution: Option<f64>,
    /// Threads of the model's assembly and of the sparse factorisations
    /// (clamped to the cores; results are deterministic for a given count).
    #[arg(long)]
    threads: Option<usize>,
    /// Held end rings: clamped (two rings at R0: displacement and slope), pinned
    /// (one ring at R0) or membrane (one ring at the Poisson-expanded radius).
    #[arg(long, value_parser = parse_ends)]
    ends: Option<EndRings>,
}

/// The connection engine's flags, shared by `survey` and `connect`
/// (library: [`ConnectSettings`]).
#[derive(Args, Debug)]
pub(super) struct EngineArgs {
    /// Band intervals (images − 1) of a pair's first attempt.
    #[arg(long, default_value_t = 12)]
    pub images: usize,
    /// Iteration limit of each band relaxation.
    #[arg(long, default_value_t = 60)]
    pub path_iterations: usize,
    /// Band iterations each image's Hessian factorisation serves (newton
    /// method; 1 = refactor every iteration).
    #[arg(long, default_value_t = 3)]
    pub band_refresh: usize,
    /// Band relaxation and saddle refinement: newton (string with
    /// Newton-preconditioned images, Newton–Raphson on the exact Hessian)
    /// or hvp (DNEB on L-BFGS, the hybrid search on Hessian-vector products).
    #[arg(long, default_value = "newton", value_parser = parse_method)]
    pub method: ConnectMethod,
    /// Attempts of one pair of minima before the gap search gives it up.
    #[arg(long, default_value_t = 2)]
    pub max_tries: usize,
    /// Band attempts of one connection before it is left unconnected.
    #[arg(long, default_value_t = 50)]
    pub max_attempts: usize,
    /// Interior dips of a band relaxed to stepping-stone minima when an
    /// attempt leaves its pair apart (0 = none).
    #[arg(long, default_value_t = 2)]
    pub band_minima: usize,
    /// Failed saddle searches whose end points are relaxed (both sides of
    /// their mode) to stepping-stone minima when an attempt leaves its
    /// pair apart (0 = none).
    #[arg(long, default_value_t = 2)]
    pub search_minima: usize,
    /// Softest modes of a minimum followed (both sides) by single-ended
    /// escape searches out of it, once it has ended max-tries attempts
    /// without a transition state and the gap search has no pair left to
    /// try (0 = none).
    #[arg(long, default_value_t = 2)]
    pub escape_modes: usize,
    /// Iteration limit of each escape search.
    #[arg(long, default_value_t = 150)]
    pub escape_iterations: usize,
    /// Refine every band, even one whose profile stays within the
    /// duplicate energy tolerance (1e-4 E_r) of its ends; by default such a
    /// flat band joins its pair as a band join (a barrier below resolution,
    /// stored with `band_join` = 1 in transition_states.csv).
    #[arg(long)]
    pub no_band_joins: bool,
}

impl EngineArgs {
    /// The library's settings of these flags, with the run's `time_limit`
    /// (seconds); the duplicate tolerances stay at their defaults.
    pub(super) fn settings(&self, time_limit: Option<f64>) -> ConnectSettings {
        ConnectSettings {
            method: self.method,
            images: self.images,
            path_iterations: self.path_iterations,
            band_refresh: self.band_refresh,
            max_tries: self.max_tries,
            max_attempts: self.max_attempts,
            band_minima: self.band_minima,
            search_minima: self.search_minima,
            escape_modes: self.escape_modes,
            escape_iterations: self.escape_iterations,
            band_joins: !self.no_band_joins,
            time_limit,
            ..Default::default()
        }
    }
}

impl SceneArgs {
    /// The scene: the file's (or the default), the flags applied, validated.
    pub(super) fn scene(&self) -> Result<CylinderScene> {
        let mut s: CylinderScene = match &self.scene {
            Some(p) => dsm::scenes::from_toml_file(p)?,
            None => CylinderScene::default(),
        };
        if let Some(v) = self.aspect {
            s.aspect = v;
        }
        if let Some(v) = self.rt {
            s.rt = v;
        }
        if let Some(v) = self.resolution {
            s.resolution = v;
        }
        if let Some(v) = self.threads {
            // the model's assembly and the sparse factorisations alike
            // (each clamped to the cores, with a warning)
            s.threads = dsm::cholesky::set_solver_threads(v);
        }
        if let Some(v) = self.ends {
            s.ends = v;
        }
        s.validate()?;
        Ok(s)
    }
}

/// `--method newton|hvp` ([`ConnectMethod`]'s `FromStr`).
pub(super) fn parse_method(s: &str) -> std::result::Result<ConnectMethod, String> {
    s.parse().map_err(|e: DsmError| e.message)
}

/// `--ends clamped|pinned|membrane` ([`EndRings`]'s `FromStr`).
fn parse_ends(s: &str) -> std::result::Result<EndRings, String> {
    s.parse().map_err(|e: DsmError| e.message)
}

/// `--patterns 1x8,2x9`: `(rows, per_row)` pairs
/// ([`dsm::scenes::cylinder::label::parse_pattern`]).
pub(super) fn parse_pattern(s: &str) -> std::result::Result<(usize, usize), String> {
    dsm::scenes::cylinder::label::parse_pattern(s).map_err(|e| e.message)
}

/// The error of a failed write (or chart) of `path`.
pub(super) fn io_err(path: &Path, e: impl std::fmt::Display) -> DsmError {
    DsmError::new(
        dsm::Status::Io,
        format!("cannot write {}: {e}", path.display()),
    )
}

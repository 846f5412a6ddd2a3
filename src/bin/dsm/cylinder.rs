//! `dsm cylinder`: the axially compressed cylinder of thesis §3.4 (library:
//! `dsm::scenes::cylinder`).
//!
//! ```text
//! dsm cylinder buckling --aspect 0.8 --rt 247 [--resolution 5]   # CSV: aspect,rt,nodes,critical_lambda,classical_lambda
//! dsm cylinder survey --aspect 0.8 --lambda 0.9986 --out DIR      # landscape database + graph + paths + .vtu
//! dsm cylinder phase --aspects 0.4,0.8 --lambdas 0.9986,0.998 --out DIR   # lowest minima: phase.csv, phase.png
//! dsm cylinder design buckling --lambda 0.9986 --resolution 3 --out DIR     # barrier table (Fig. 3.14)
//! dsm cylinder design stabilise --lambda 0.9986 --resolution 3 --out DIR    # barrier table (Fig. 3.15)
//! ```
//!
//! `design` writes `DIR/barriers.csv` (header `design,mass_ratio,beta,barrier_r,change_percent,nodes,...`,
//! one row per design and path), `DIR/thickness_rows.csv` (buckling: the
//! θ-averaged relative thickness per row of triangles) and `DIR/<design>.vtu`
//! (the design's saddle, or the rest mesh, with cell data `thickness`).
//!
//! `survey` writes into DIR: `minima.csv`, `transition_states.csv`,
//! `attempts.csv`, `states/` (the database, resumable), `seeds_done.txt`,
//! `paths.csv` (`a,b,image,s,energy_r,attempt` per band image) and
//! `probes.csv` (`name,from,to,step,s,energy_r,force`), both written by the
//! library as each band or probe is done (`dsm::scenes::cylinder::survey`),
//! `graph.png` (disconnectivity graph), `energy_vs_s.png` (band and probe
//! profiles against the eq. 3.4 coordinate s) and `vtk/min_<id>.vtu`,
//! `vtk/ts_<id>.vtu` (point data `radial_displacement`). Progress goes to stderr.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use dsm::io::vtk::VtuWriter;
use dsm::landscape::disconnectivity::{build, GraphOptions};
use dsm::landscape::{Database, StateKind};
use dsm::scenes::cylinder::survey::{
    self, ConnectMethod, PathProfile, ProbeProfile, SurveyOptions,
};
use dsm::scenes::cylinder::{buckling, Cylinder, CylinderScene, EndRings};
use dsm::{DsmError, Result};
use plotters::prelude::*;

use super::cylinder_convergence::{run_convergence, ConvergenceArgs};
use super::cylinder_design::{run_design, DesignCommand};
use super::cylinder_escape::{run_escape, EscapeArgs};
use super::cylinder_phase::{parse_pattern, run_phase};
use super::cylinder_routes::{run_routes, RoutesArgs};
use super::disconnectivity::{draw, GraphStyle};
use super::progress::CliProgress;

/// Arguments of `dsm cylinder`.
#[derive(Args, Debug)]
pub struct CylinderArgs {
    #[command(subcommand)]
    command: CylinderCommand,
}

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

/// `--method newton|hvp`.
fn parse_method(s: &str) -> std::result::Result<ConnectMethod, String> {
    match s {
        "newton" => Ok(ConnectMethod::Newton),
        "hvp" => Ok(ConnectMethod::Hvp),
        _ => Err(format!("expected newton or hvp, got {s:?}")),
    }
}

/// `--ends clamped|pinned|membrane`.
fn parse_ends(s: &str) -> std::result::Result<EndRings, String> {
    match s {
        "clamped" => Ok(EndRings::Clamped),
        "pinned" => Ok(EndRings::Pinned),
        "membrane" => Ok(EndRings::Membrane),
        _ => Err(format!("expected clamped, pinned or membrane, got {s:?}")),
    }
}

impl SceneArgs {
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

#[derive(Subcommand, Debug)]
enum CylinderCommand {
    /// Linear buckling: λ_c where the lowest Hessian eigenvalue of the unbuckled
    /// state crosses zero, against the classical value. CSV on stdout.
    Buckling {
        #[command(flatten)]
        scene: SceneArgs,
        /// Final bracket of λ_c relative to the classical strain.
        #[arg(long, default_value_t = 1e-4)]
        rel_tol: f64,
        /// Skip the eigenvalue estimates (stability by Cholesky only).
        #[arg(long)]
        no_eigenvalues: bool,
        /// Omit the CSV header line.
        #[arg(long)]
        no_header: bool,
    },
    /// Landscape survey at one λ: minima, transition states, graph, paths (resumable from --out).
    Survey {
        #[command(flatten)]
        scene: SceneArgs,
        /// Shortening ratio λ = L / L0.
        #[arg(long)]
        lambda: f64,
        /// Output and database directory.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Heights of the probes of the unbuckled state (fractions of L0, comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "0.5,0.3")]
        probe_z: Vec<f64>,
        /// Dimple-adding probes after each probe of the unbuckled state.
        #[arg(long, default_value_t = 8)]
        chain: usize,
        /// Low buckling modes used as seeds (each with both signs).
        #[arg(long, default_value_t = 3)]
        modes: usize,
        /// Random dimple-field seeds.
        #[arg(long, default_value_t = 4)]
        random: usize,
        /// Regular dimple-pattern seeds, ROWSxPER_ROW (comma-separated, e.g. 1x8,2x9).
        #[arg(long, value_delimiter = ',', value_parser = parse_pattern)]
        patterns: Vec<(usize, usize)>,
        /// Depth of the pattern seeds' dimples (thicknesses).
        #[arg(long, default_value_t = 3.0)]
        pattern_depth: f64,
        /// Band intervals (images − 1).
        #[arg(long, default_value_t = 12)]
        images: usize,
        /// Iteration limit of each band relaxation.
        #[arg(long, default_value_t = 60)]
        path_iterations: usize,
        /// Band iterations each image's Hessian factorisation serves (newton
        /// method; 1 = refactor every iteration).
        #[arg(long, default_value_t = 3)]
        band_refresh: usize,
        /// Band relaxation and saddle refinement: newton (string with
        /// Newton-preconditioned images, Newton–Raphson on the exact Hessian)
        /// or hvp (DNEB on L-BFGS, the hybrid search on Hessian-vector products).
        #[arg(long, default_value = "newton", value_parser = parse_method)]
        method: ConnectMethod,
        /// Attempts of one pair of minima before the gap search gives it up.
        #[arg(long, default_value_t = 2)]
        max_tries: usize,
        /// Band attempts of one connection before it is left unconnected.
        #[arg(long, default_value_t = 50)]
        max_attempts: usize,
        /// Interior dips of a band relaxed to stepping-stone minima when an
        /// attempt leaves its pair apart (0 = none).
        #[arg(long, default_value_t = 2)]
        band_minima: usize,
        /// Failed saddle searches whose end points are relaxed (both sides of
        /// their mode) to stepping-stone minima when an attempt leaves its
        /// pair apart (0 = none).
        #[arg(long, default_value_t = 2)]
        search_minima: usize,
        /// Softest modes of a minimum followed (both sides) by single-ended
        /// escape searches out of it, once it has ended max-tries attempts
        /// without a transition state (0 = none).
        #[arg(long, default_value_t = 2)]
        escape_modes: usize,
        /// Iteration limit of each escape search.
        #[arg(long, default_value_t = 150)]
        escape_iterations: usize,
        /// Skip the .vtu files.
        #[arg(long)]
        no_vtk: bool,
        /// Wall-clock limit of the whole run: no connection attempt starts
        /// after it, and no new seed once the time left is less than the mean
        /// cost of a seed plus a connection so far (resume later with the same --out).
        #[arg(long, value_name = "SECONDS")]
        time_limit: Option<f64>,
    },
    /// Coarse phase diagram of the lowest minimum found over a grid of A0 × λ
    /// (minima only, no paths; resumable from --out). Writes DIR/phase.csv, DIR/phase.png.
    Phase {
        #[command(flatten)]
        scene: SceneArgs,
        /// Aspect ratios A0 (comma-separated).
        #[arg(long, value_delimiter = ',', required = true)]
        aspects: Vec<f64>,
        /// Shortening ratios λ (comma-separated).
        #[arg(long, value_delimiter = ',', required = true)]
        lambdas: Vec<f64>,
        /// Output directory (one database per point, phase.csv, phase.png).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Heights of the probes of the unbuckled state (fractions of L0).
        #[arg(long, value_delimiter = ',', default_value = "0.5")]
        probe_z: Vec<f64>,
        /// Dimple-adding probes after each probe.
        #[arg(long, default_value_t = 10)]
        chain: usize,
        /// Regular dimple-pattern seeds, ROWSxPER_ROW (comma-separated).
        #[arg(long, value_delimiter = ',', value_parser = parse_pattern,
              default_value = "1x6,1x7,1x8,1x9,1x10,2x6,2x7,2x8,2x9")]
        patterns: Vec<(usize, usize)>,
        /// Depth of the pattern seeds' dimples (thicknesses).
        #[arg(long, default_value_t = 3.0)]
        pattern_depth: f64,
        /// Low buckling modes used as seeds (each with both signs).
        #[arg(long, default_value_t = 0)]
        modes: usize,
        /// Random dimple-field seeds.
        #[arg(long, default_value_t = 0)]
        random: usize,
        /// Start no new seed at a point after this many seconds there.
        #[arg(long, value_name = "SECONDS")]
        time_limit: Option<f64>,
    },
    /// Single-ended saddle searches out of a survey's minima (eigenvector
    /// following along their softest modes); adds what it finds to the database.
    Escape(EscapeArgs),
    /// Energy against path length along the lowest routes between two
    /// minima of a database, sharing no transition state (Fig. 3.12B);
    /// writes DIR/routes.csv and DIR/routes.png.
    Routes(RoutesArgs),
    /// Mesh convergence of the landscape figures (0 → 1x1 barrier from the graph, ring-state
    /// energies) over resolutions, one database each in DIR/r<R>/; writes DIR/convergence.csv
    /// (with Richardson limits) and DIR/convergence.png (distance from the limit against cost).
    /// Resumable from --out
    Convergence(ConvergenceArgs),
    /// The connect loop alone on an existing database (scene from DIR/scene.toml):
    /// every minimum joined to the unbuckled state's component through
    /// first-order saddles, or the given pairs; redraws DIR/graph.png.
    Connect {
        /// The database directory.
        #[arg(long, value_name = "DIR")]
        db: PathBuf,
        /// Pairs of minimum ids to connect (comma-separated, taken two by two:
        /// `3,7` or `3,7,2,9`; default: every minimum to the unbuckled state).
        #[arg(long, value_delimiter = ',')]
        pairs: Vec<usize>,
        /// One attempt on exactly each pair of `--pairs` (a band between the
        /// two), instead of the gap search's choice of pairs on a route.
        #[arg(long, requires = "pairs")]
        direct: bool,
        /// Band intervals of a first attempt.
        #[arg(long, default_value_t = 12)]
        images: usize,
        /// Attempts of a pair before the gap search gives it up.
        #[arg(long, default_value_t = 2)]
        max_tries: usize,
        /// Band attempts of one connection before it is left unconnected.
        #[arg(long, default_value_t = 50)]
        max_attempts: usize,
        /// Interior dips of a band relaxed to stepping-stone minima when an
        /// attempt leaves its pair apart (0 = none).
        #[arg(long, default_value_t = 2)]
        band_minima: usize,
        /// Failed saddle searches whose end points are relaxed (both sides of
        /// their mode) to stepping-stone minima when an attempt leaves its
        /// pair apart (0 = none).
        #[arg(long, default_value_t = 2)]
        search_minima: usize,
        /// Softest modes of a minimum followed (both sides) by single-ended
        /// escape searches out of it, once it has ended max-tries attempts
        /// without a transition state (0 = none).
        #[arg(long, default_value_t = 2)]
        escape_modes: usize,
        /// Iteration limit of each escape search.
        #[arg(long, default_value_t = 150)]
        escape_iterations: usize,
        /// Iteration limit of each band relaxation.
        #[arg(long, default_value_t = 60)]
        path_iterations: usize,
        /// Band iterations each image's Hessian factorisation serves (newton
        /// method; 1 = refactor every iteration).
        #[arg(long, default_value_t = 3)]
        band_refresh: usize,
        /// Band relaxation and saddle refinement (newton or hvp, as for survey).
        #[arg(long, default_value = "newton", value_parser = parse_method)]
        method: ConnectMethod,
        /// Threads of the model's assembly and of the factorisations.
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Start no new attempt after this many seconds (resume with the same --db).
        #[arg(long, value_name = "SECONDS")]
        time_limit: Option<f64>,
    },
    /// Landscape design by thickness (thesis §3.4.5–3.4.6): barrier tables as CSV.
    Design {
        #[command(subcommand)]
        what: DesignCommand,
    },
}

/// Runs `dsm cylinder`.
pub fn run(args: CylinderArgs) -> Result<()> {
    match args.command {
        CylinderCommand::Buckling {
            scene,
            rel_tol,
            no_eigenvalues,
            no_header,
        } => {
            let sc = scene.scene()?;
            let progress = CliProgress::new();
            let opt = buckling::BucklingOptions {
                rel_tol,
                eigenvalues: !no_eigenvalues,
            };
            let r = buckling::critical_lambda(&sc, &opt, &progress)?;
            if !no_header {
                println!("aspect,rt,nodes,critical_lambda,classical_lambda");
            }
            println!(
                "{},{},{},{:.8},{:.8}",
                r.aspect, r.rt, r.nodes, r.critical_lambda, r.classical_lambda
            );
            Ok(())
        }
        CylinderCommand::Survey {
            scene,
            lambda,
            out,
            probe_z,
            chain,
            modes,
            random,
            patterns,
            pattern_depth,
            images,
            path_iterations,
            band_refresh,
            method,
            max_tries,
            max_attempts,
            band_minima,
            search_minima,
            escape_modes,
            escape_iterations,
            no_vtk,
            time_limit,
        } => {
            let mut sc = scene.scene()?;
            sc.lambda = lambda;
            let opt = SurveyOptions {
                probe_z,
                chain,
                modes,
                random,
                patterns,
                pattern_depth,
                images,
                path_iterations,
                band_refresh,
                method,
                max_tries,
                max_attempts,
                band_minima,
                search_minima,
                escape_modes,
                escape_iterations,
                time_limit,
                ..Default::default()
            };
            run_survey(&sc, &opt, &out, !no_vtk)
        }
        CylinderCommand::Phase {
            scene,
            aspects,
            lambdas,
            out,
            probe_z,
            chain,
            patterns,
            pattern_depth,
            modes,
            random,
            time_limit,
        } => {
            let sc = scene.scene()?;
            let opt = SurveyOptions {
                probe_z,
                chain,
                modes,
                random,
                patterns,
                pattern_depth,
                time_limit,
                paths: false,
                ..Default::default()
            };
            run_phase(&sc, &aspects, &lambdas, &opt, &out)
        }
        CylinderCommand::Escape(args) => run_escape(args),
        CylinderCommand::Routes(args) => run_routes(args),
        CylinderCommand::Convergence(args) => run_convergence(args),
        CylinderCommand::Connect {
            db,
            pairs,
            direct,
            images,
            max_tries,
            max_attempts,
            band_minima,
            search_minima,
            escape_modes,
            escape_iterations,
            path_iterations,
            band_refresh,
            method,
            threads,
            time_limit,
        } => {
            let settings = dsm::scenes::cylinder::connect::ConnectSettings {
                method,
                images,
                path_iterations,
                band_refresh,
                max_tries,
                max_attempts,
                band_minima,
                search_minima,
                escape_modes,
                escape_iterations,
                time_limit,
                ..Default::default()
            };
            run_connect(&db, &pairs, direct, settings, threads)
        }
        CylinderCommand::Design { what } => run_design(what),
    }
}

pub(super) fn io_err(path: &Path, e: impl std::fmt::Display) -> DsmError {
    DsmError::invalid(format!("cannot write {}: {e}", path.display()))
}

fn run_connect(
    dir: &Path,
    pairs: &[usize],
    direct: bool,
    settings: dsm::scenes::cylinder::connect::ConnectSettings,
    threads: usize,
) -> Result<()> {
    use dsm::scenes::cylinder::connect::{self, ConnectRun};
    let start = std::time::Instant::now();
    let time_limit = settings.time_limit;
    if !pairs.len().is_multiple_of(2) {
        return Err(DsmError::invalid(format!(
            "--pairs takes minimum ids two by two; {} given",
            pairs.len()
        )));
    }
    if let Some(t) = time_limit {
        if !(t >= 0.0 && t.is_finite()) {
            return Err(DsmError::invalid(format!(
                "--time-limit {t}: must be finite and >= 0 seconds"
            )));
        }
    }
    for (flag, v) in [
        ("--max-attempts", settings.max_attempts),
        ("--max-tries", settings.max_tries),
        ("--path-iterations", settings.path_iterations),
        ("--band-refresh", settings.band_refresh),
    ] {
        if v == 0 {
            return Err(DsmError::invalid(format!("{flag} must be at least 1")));
        }
    }
    if !dir.join("minima.csv").exists() {
        return Err(DsmError::invalid(format!(
            "{}: no minima.csv (not a landscape database)",
            dir.display()
        )));
    }
    let threads = dsm::cholesky::set_solver_threads(threads);
    let mut db = Database::open_or_create(dir)?;
    let sc = connect::scene_of(&db, threads)?;
    let cyl = sc.build()?;
    let pairs: Vec<(usize, usize)> = pairs.chunks(2).map(|p| (p[0], p[1])).collect();
    let (system, opt) = connect::engine_options(&cyl, &settings);
    let progress = CliProgress::new();
    let run = dsm::scenes::cylinder::survey::connect_database(
        &cyl, &mut db, system, opt, &pairs, direct, &progress,
    )?;
    draw_graph(&cyl, &db, dir)?;
    let comps = db.component_count();
    let (attempts, left) = match &run {
        ConnectRun::All(r) => (
            r.pairs.iter().map(|p| p.attempts.len()).sum::<usize>(),
            format!("{} minima not connected to the root", r.unconnected.len()),
        ),
        ConnectRun::Pairs(ps) => (
            ps.iter().map(|p| p.attempts.len()).sum::<usize>(),
            format!(
                "pairs: {}",
                ps.iter()
                    .map(|p| format!("{}-{} {:?}", p.a, p.b, p.stop))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ),
    };
    eprintln!(
        "dsm: connect: {} minima, {} transition states, {comps} connected component(s); \
         {attempts} attempts this run; {left}; {:.0} s",
        db.minima().len(),
        db.transition_states().len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn run_survey(sc: &CylinderScene, opt: &SurveyOptions, out: &Path, vtk: bool) -> Result<()> {
    let start = std::time::Instant::now();
    let mut cyl = sc.build()?;
    let progress = CliProgress::new();
    eprintln!(
        "dsm: cylinder A0 = {}, R0/t = {}, lambda = {}: {} x {} nodes ({} free DOFs)",
        sc.aspect,
        sc.rt,
        sc.lambda,
        cyl.n_around,
        cyl.n_along,
        dsm::solve::Objective::dim(cyl.problem())
    );
    opt.validate(&cyl)?;
    let mut db = Database::open_or_create_for(out, &sc.record()?)?;
    let report = survey::survey(&mut cyl, &mut db, opt, &progress)?;
    write_outputs(&cyl, &db, out, vtk)?;
    eprintln!(
        "dsm: survey: {} minima, {} transition states, {} connected component(s), {} minima not \
         connected to the unbuckled state{}; this run: {} band attempts, {} probes, {} seeds skipped; \
         seeds {:.0} s, paths {:.0} s, total {:.0} s (with outputs {:.0} s)",
        db.minima().len(),
        db.transition_states().len(),
        db.component_count(),
        report.unconnected.len(),
        if report.unconnected.is_empty() {
            String::new()
        } else {
            format!(
                " ({})",
                report
                    .unconnected
                    .iter()
                    .map(|m| m.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            )
        },
        report.paths.len(),
        report.probes.len(),
        report.skipped_seeds,
        report.seconds_seeds,
        report.seconds_paths,
        report.seconds_total,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn write_outputs(cyl: &Cylinder, db: &Database, out: &Path, vtk: bool) -> Result<()> {
    draw_graph(cyl, db, out)?;
    let paths = survey::read_path_profiles(out)?;
    let probes = survey::read_probe_profiles(out)?;
    plot_profiles(&out.join("energy_vs_s.png"), &paths, &probes)
        .map_err(|e| io_err(&out.join("energy_vs_s.png"), e))?;
    if vtk {
        let dir = out.join("vtk");
        std::fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
        let tris = &cyl.mesh.triangles;
        for (kind, n, tag) in [
            (StateKind::Minimum, db.minima().len(), "min"),
            (
                StateKind::TransitionState,
                db.transition_states().len(),
                "ts",
            ),
        ] {
            for id in 0..n {
                let y = db.load_coordinates(kind, id)?;
                let x = cyl.expand(&y)?;
                let w = cyl.radial_displacement(&y)?;
                VtuWriter::from_coordinates(&x, tris)
                    .point_scalar("radial_displacement", &w)
                    .write(&dir.join(format!("{tag}_{id}.vtu")))?;
            }
        }
    }
    Ok(())
}

/// Draws the database's disconnectivity graph into `DIR/graph.png` (nothing
/// without transition states).
pub(super) fn draw_graph(cyl: &Cylinder, db: &Database, out: &Path) -> Result<()> {
    if !db.transition_states().is_empty() {
        let g = build(
            db,
            &GraphOptions {
                include_isolated: true,
                ..Default::default()
            },
        )?;
        let style = GraphStyle::from_database(
            db,
            format!(
                "A0 = {}, lambda = {}, R0/t = {}",
                cyl.scene.aspect, cyl.scene.lambda, cyl.scene.rt
            ),
        );
        draw(&out.join("graph.png"), &g, &style)?;
    }
    Ok(())
}

type PlotResult = std::result::Result<(), Box<dyn std::error::Error>>;

/// E_r against s (eq. 3.4, from the unbuckled state) of every band and probe
/// the database directory holds: bands solid, probes dashed.
fn plot_profiles(path: &Path, paths: &[PathProfile], probes: &[ProbeProfile]) -> PlotResult {
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let pts = paths
        .iter()
        .flat_map(|p| p.s.iter().copied().zip(p.energy_r.iter().copied()))
        .chain(
            probes
                .iter()
                .flat_map(|p| p.s.iter().copied().zip(p.energy_r.iter().copied())),
        );
    let (mut x0, mut x1, mut y0, mut y1) = (0.0f64, 1.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for (s, e) in pts {
        x0 = x0.min(s);
        x1 = x1.max(s);
        y0 = y0.min(e);
        y1 = y1.max(e);
    }
    if !y0.is_finite() {
        (y0, y1) = (0.0, 1.0);
    }
    let pad = 0.05 * (y1 - y0).max(1e-6);
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "E_r along the bands (solid) and probes (dashed)",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1 * 1.02, (y0 - pad)..(y1 + pad))?;
    ch.configure_mesh()
        .x_desc("s = sum_i |a_i - a_i^0| (from the unbuckled state)")
        .y_desc("E_r")
        .draw()?;
    for (k, p) in paths.iter().enumerate() {
        let c = Palette99::pick(k).to_rgba();
        ch.draw_series(LineSeries::new(
            p.s.iter().copied().zip(p.energy_r.iter().copied()),
            c.stroke_width(2),
        ))?
        .label(format!("band {} -> {}", p.a, p.b))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    for p in probes {
        ch.draw_series(DashedLineSeries::new(
            p.s.iter().copied().zip(p.energy_r.iter().copied()),
            5,
            4,
            BLACK.into(),
        ))?
        .label(format!("probe {}", p.name))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

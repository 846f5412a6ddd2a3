//! `dsm cylinder connect`: the connect loop alone on an existing database
//! (library: `dsm::scenes::cylinder::connect`), redrawing `DIR/graph.png`.

use std::path::{Path, PathBuf};

use clap::Args;
use dsm::landscape::Database;
use dsm::scenes::cylinder::connect::{self, ConnectRun, ConnectSettings};
use dsm::{DsmError, Result};

use super::args::EngineArgs;
use super::graph::draw_graph;
use crate::progress::CliProgress;

/// Options of `dsm cylinder connect`.
#[derive(Args, Debug)]
pub(super) struct ConnectArgs {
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
    #[command(flatten)]
    engine: EngineArgs,
    /// Threads of the model's assembly and of the factorisations.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Start no new attempt after this many seconds (resume with the same --db).
    #[arg(long, value_name = "SECONDS")]
    time_limit: Option<f64>,
}

/// Runs `dsm cylinder connect`.
pub(super) fn run(a: ConnectArgs) -> Result<()> {
    let settings = a.engine.settings(a.time_limit);
    run_connect(&a.db, &a.pairs, a.direct, settings, a.threads)
}

fn run_connect(
    dir: &Path,
    pairs: &[usize],
    direct: bool,
    settings: ConnectSettings,
    threads: usize,
) -> Result<()> {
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

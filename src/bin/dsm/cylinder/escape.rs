//! `dsm cylinder escape`: single-ended saddle searches out of the minima of
//! a survey database (library: `dsm::scenes::cylinder::survey::escape`).
//!
//! ```text
//! dsm cylinder escape --aspect 0.8 --lambda 0.9986 --resolution 3 --out DIR --minima 3,4 --modes 3
//! ```
//!
//! `DIR` is a survey's database (the scene options must be the survey's).
//! Appends one row per search to `DIR/escapes.csv` (header
//! `minimum,label,minimum_energy_r,mode,sign,end_energy_r,negative_eigenvalues,iterations,outcome,ts,seconds`),
//! rewrites `DIR/escape_barriers.csv` (header
//! `minimum,label,energy_r,transition_states,lowest_ts,lowest_ts_energy_r,escape_barrier_r,graph_escape_barrier_r,graph_escape_to`:
//! the lowest stored transition state adjacent to each minimum, then the
//! escape barrier from the graph, `dsm::landscape::barriers::escape_table`)
//! and redraws `DIR/graph.png`.

use std::path::PathBuf;

use clap::Args;
use dsm::landscape::Database;
use dsm::scenes::cylinder::survey::{self, EscapeOptions, SurveyOptions};
use dsm::Result;

use super::args::SceneArgs;
use super::graph::draw_graph;
use crate::progress::CliProgress;

/// Options of `dsm cylinder escape`.
#[derive(Args, Debug)]
pub(super) struct EscapeArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Shortening ratio λ = L / L0 (the survey's).
    #[arg(long)]
    lambda: f64,
    /// The survey's database directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Minima to search out of (database ids, comma-separated; default: all).
    #[arg(long, value_delimiter = ',')]
    minima: Vec<usize>,
    /// Softest modes of each minimum followed (each on both sides).
    #[arg(long, default_value_t = 3)]
    modes: usize,
    /// Iteration limit of each search.
    #[arg(long, default_value_t = 250)]
    max_iterations: usize,
    /// Start no new search after this many seconds (resume with the same --out).
    #[arg(long, value_name = "SECONDS")]
    time_limit: Option<f64>,
}

/// Runs `dsm cylinder escape`.
pub(super) fn run(args: EscapeArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let mut sc = args.scene.scene()?;
    sc.lambda = args.lambda;
    let mut cyl = sc.build()?;
    let mut db = Database::open_or_create_for(&args.out, &sc.record()?)?;
    let opt = SurveyOptions {
        time_limit: args.time_limit,
        ..Default::default()
    };
    let esc = EscapeOptions {
        minima: args.minima.clone(),
        modes: args.modes,
        max_iterations: args.max_iterations,
    };
    let progress = CliProgress::new();
    let records = survey::escape(&mut cyl, &mut db, &opt, &esc, &progress)?;
    survey::append_escapes(&args.out.join("escapes.csv"), &db, &records)?;
    let barriers = args.out.join("escape_barriers.csv");
    dsm::io::write_text(&barriers, &dsm::landscape::barriers::escape_table(&db))?;
    draw_graph(&cyl, &db, &args.out)?;
    eprintln!(
        "dsm: escape: {} searches in this run, {} minima, {} transition states, {:.0} s",
        records.len(),
        db.minima().len(),
        db.transition_states().len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

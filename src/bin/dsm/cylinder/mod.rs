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
//! One file per subcommand, each with its options and its `run`; `args`
//! holds the scene flags and flag parsers they share, `graph` the
//! disconnectivity graph survey, connect and escape redraw.

mod args;
mod buckling;
mod connect;
mod convergence;
mod design;
mod escape;
mod graph;
mod phase;
mod routes;
mod survey;

use clap::{Args, Subcommand};
use dsm::Result;

/// Arguments of `dsm cylinder`.
#[derive(Args, Debug)]
pub struct CylinderArgs {
    #[command(subcommand)]
    command: CylinderCommand,
}

#[derive(Subcommand, Debug)]
enum CylinderCommand {
    /// Linear buckling: λ_c where the lowest Hessian eigenvalue of the unbuckled
    /// state crosses zero, against the classical value. CSV on stdout.
    Buckling(buckling::BucklingArgs),
    /// Landscape survey at one λ: minima, transition states, graph, paths (resumable from --out).
    Survey(survey::SurveyArgs),
    /// Coarse phase diagram of the lowest minimum found over a grid of A0 × λ
    /// (minima only, no paths; resumable from --out). Writes DIR/phase.csv, DIR/phase.png.
    Phase(phase::PhaseArgs),
    /// Single-ended saddle searches out of a survey's minima (eigenvector
    /// following along their softest modes); adds what it finds to the database.
    Escape(escape::EscapeArgs),
    /// Energy against path length along the lowest routes between two
    /// minima of a database, sharing no transition state (Fig. 3.12B);
    /// writes DIR/routes.csv and DIR/routes.png.
    Routes(routes::RoutesArgs),
    /// Mesh convergence of the landscape figures (0 → 1x1 barrier from the graph, ring-state
    /// energies) over resolutions, one database each in DIR/r<R>/; writes DIR/convergence.csv
    /// (with Richardson limits) and DIR/convergence.png (distance from the limit against cost).
    /// Resumable from --out
    Convergence(convergence::ConvergenceArgs),
    /// The connect loop alone on an existing database (scene from DIR/scene.toml):
    /// every minimum joined to the unbuckled state's component through
    /// first-order saddles, or the given pairs; redraws DIR/graph.png.
    Connect(connect::ConnectArgs),
    /// Landscape design by thickness (thesis §3.4.5–3.4.6): barrier tables as CSV.
    Design {
        #[command(subcommand)]
        what: design::DesignCommand,
    },
}

/// Runs `dsm cylinder`.
pub fn run(args: CylinderArgs) -> Result<()> {
    match args.command {
        CylinderCommand::Buckling(a) => buckling::run(a),
        CylinderCommand::Survey(a) => survey::run(a),
        CylinderCommand::Phase(a) => phase::run(a),
        CylinderCommand::Escape(a) => escape::run(a),
        CylinderCommand::Routes(a) => routes::run(a),
        CylinderCommand::Convergence(a) => convergence::run(a),
        CylinderCommand::Connect(a) => connect::run(a),
        CylinderCommand::Design { what } => design::run(what),
    }
}

//! `dsm cylinder buckling`: the linear buckling strain of the unbuckled
//! cylinder against the classical value (library:
//! `dsm::scenes::cylinder::buckling`), one CSV row on stdout.

use clap::Args;
use dsm::scenes::cylinder::buckling;
use dsm::Result;

use super::args::SceneArgs;
use crate::progress::CliProgress;

/// Options of `dsm cylinder buckling`.
#[derive(Args, Debug)]
pub(super) struct BucklingArgs {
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
}

/// Runs `dsm cylinder buckling`.
pub(super) fn run(a: BucklingArgs) -> Result<()> {
    let sc = a.scene.scene()?;
    let progress = CliProgress::new();
    let opt = buckling::BucklingOptions {
        rel_tol: a.rel_tol,
        eigenvalues: !a.no_eigenvalues,
    };
    let r = buckling::critical_lambda(&sc, &opt, &progress)?;
    if !a.no_header {
        println!("{}", buckling::BUCKLING_HEADER);
    }
    println!("{}", r.csv_row());
    Ok(())
}

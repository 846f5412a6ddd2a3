//! Snap-through of the default spherical cap (thesis §3.3: α = 0.2, λ_d = 5)
//! through the library's scene and protocol (`dsm::scenes::cap`); the full
//! study with files and charts is `dsm cap` (see `dsm cap --help`).
//!
//! `cargo run --release --example snap_through`

use dsm::progress::LogProgress;
use dsm::scenes::cap::{self, CapScene};

fn main() -> dsm::Result<()> {
    let (_, report) = cap::run(&CapScene::default(), &LogProgress)?;
    println!(
        "alpha = {}, lambda_d = {}: {}, max indenter force {:.4e}",
        report.scene.alpha,
        report.scene.lambda_d,
        report.regime(),
        report.max_force
    );
    if let Some(t) = &report.transition {
        for (name, m) in [("NEB", &t.neb), ("string", &t.string)] {
            if let Some(m) = m {
                println!(
                    "{name}: barrier {:.6e} ({} iterations, converged {})",
                    m.path.barrier, m.path.iterations, m.path.converged
                );
            }
        }
        println!(
            "transition state: {} negative eigenvalue(s)",
            t.saddle.negative
        );
    }
    Ok(())
}

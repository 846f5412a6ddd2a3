//! `dsm cylinder`: the axially compressed cylinder of thesis §3.4 (library:
//! `dsm::scenes::cylinder`).
//!
//! ```text
//! dsm cylinder buckling --aspect 0.8 --rt 247 [--resolution 5]   # CSV: aspect,rt,nodes,critical_lambda,classical_lambda
//! ```
//!
//! Progress goes to stderr.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use dsm::scenes::cylinder::{buckling, CylinderScene};
use dsm::Result;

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
struct SceneArgs {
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
    /// Threads of the model's assembly.
    #[arg(long)]
    threads: Option<usize>,
}

impl SceneArgs {
    fn scene(&self) -> Result<CylinderScene> {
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
            s.threads = v;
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
    }
}

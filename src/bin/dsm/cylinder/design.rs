//! `dsm cylinder design buckling|stabilise`: landscape design by thickness
//! (thesis §3.4.5–3.4.6; library: `dsm::scenes::cylinder::design`, the CSV
//! text from its `report`), writing the barrier tables as CSV and the fields
//! as `.vtu`.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use dsm::io::vtk::VtuWriter;
use dsm::io::write_text;
use dsm::scenes::cylinder::design;
use dsm::scenes::cylinder::design::report;
use dsm::Result;

use super::args::{io_err, SceneArgs};
use crate::progress::CliProgress;

/// Band options shared by the design subcommands.
#[derive(Args, Debug)]
pub(super) struct DesignBandArgs {
    /// Shortening ratio λ = L / L0.
    #[arg(long, default_value_t = 0.9986)]
    lambda: f64,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Band intervals (images − 1).
    #[arg(long, default_value_t = 10)]
    images: usize,
    /// Iteration limit of each band relaxation round.
    #[arg(long, default_value_t = 60)]
    path_iterations: usize,
    /// Skip the .vtu files.
    #[arg(long)]
    no_vtk: bool,
}

impl DesignBandArgs {
    fn barrier(&self) -> design::BarrierOptions {
        design::BarrierOptions {
            images: self.images,
            path_iterations: self.path_iterations,
            ..Default::default()
        }
    }
}

#[derive(Subcommand, Debug)]
pub(super) enum DesignCommand {
    /// Buckling resistance (Fig. 3.14): the 0 → 1 dimple barrier of the original,
    /// the designed (thickness from the transition state's energy-density change)
    /// and the uniformly thickened cylinder of the same mass.
    Buckling {
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        band: DesignBandArgs,
        /// Relative mass increase of both designs.
        #[arg(long, default_value_t = 0.01)]
        mass: f64,
        /// Probe heights seeding the single dimple (fractions of L0, comma-separated);
        /// a design's barrier is the lowest of its paths.
        #[arg(long, value_delimiter = ',', default_value = "0.5,0.4,0.3,0.2")]
        probe_z: Vec<f64>,
        /// Thicken by the positive part of the θ-averaged energy-density change only
        /// (no row thinner than t0).
        #[arg(long)]
        positive_part: bool,
    },
    /// Stabilising a ring state 1xn (Fig. 3.15): thickness decreasing with the
    /// state's energy density at biasing amplitudes β, mass unchanged.
    Stabilise {
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        band: DesignBandArgs,
        /// Dimples n of the target state 1xn.
        #[arg(long, default_value_t = 8)]
        dimples: usize,
        /// Biasing amplitudes β = t_max/t_min − 1 (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "0,0.05,0.1,0.2")]
        betas: Vec<f64>,
        /// Skip the barrier out of 1x(n+1).
        #[arg(long)]
        no_neighbour: bool,
        /// Ring seed depth (thicknesses).
        #[arg(long, default_value_t = 5.0)]
        seed_depth: f64,
        /// Ring seed width (standard deviation, classical wavelengths).
        #[arg(long, default_value_t = 0.5)]
        seed_width: f64,
    },
}

pub(super) fn run(what: DesignCommand) -> Result<()> {
    let start = std::time::Instant::now();
    let progress = CliProgress::new();
    match what {
        DesignCommand::Buckling {
            scene,
            band,
            mass,
            probe_z,
            positive_part,
        } => {
            let mut sc = scene.scene()?;
            sc.lambda = band.lambda;
            sc.validate()?;
            std::fs::create_dir_all(&band.out).map_err(|e| io_err(&band.out, e))?;
            let opt = design::BucklingDesignOptions {
                mass_increase: mass,
                probe_z,
                positive_part,
                barrier: band.barrier(),
            };
            let rep = design::buckling_design(&sc, &opt, &progress)?;
            write_text(
                &band.out.join("barriers.csv"),
                &report::barriers_csv(&rep.rows, rep.nodes),
            )?;
            let cyl = sc.build()?;
            let profile = report::designed_profile(&cyl, &rep)?;
            write_text(
                &band.out.join("thickness_rows.csv"),
                &report::profile_csv(&profile),
            )?;
            if !band.no_vtk {
                for (r, saddle) in rep.rows.iter().zip(&rep.saddles) {
                    let y = saddle.clone().unwrap_or_else(|| rep.unbuckled.clone());
                    let x = cyl.expand(&y)?;
                    VtuWriter::from_coordinates(&x, &cyl.mesh.triangles)
                        .point_scalar("radial_displacement", &cyl.radial_displacement(&y)?)
                        .cell_scalar("thickness", &r.thickness)
                        .cell_scalar("delta_energy_density", &rep.delta_w)
                        .write(&band.out.join(format!(
                            "{}_z{}.vtu",
                            r.design,
                            r.probe_z.unwrap_or(0.0)
                        )))?;
                }
            }
            eprintln!(
                "dsm: design buckling: {} x {} nodes, {:.0} s",
                rep.nodes.0,
                rep.nodes.1,
                start.elapsed().as_secs_f64()
            );
        }
        DesignCommand::Stabilise {
            scene,
            band,
            dimples,
            betas,
            no_neighbour,
            seed_depth,
            seed_width,
        } => {
            let mut sc = scene.scene()?;
            sc.lambda = band.lambda;
            sc.validate()?;
            std::fs::create_dir_all(&band.out).map_err(|e| io_err(&band.out, e))?;
            let opt = design::StabiliseOptions {
                dimples,
                betas,
                neighbour_escape: !no_neighbour,
                seed_depth,
                seed_width,
                barrier: band.barrier(),
                ..Default::default()
            };
            let rep = design::stabilising_design(&sc, &opt, &progress)?;
            write_text(
                &band.out.join("barriers.csv"),
                &report::barriers_csv(&rep.rows, rep.nodes),
            )?;
            write_text(&band.out.join("rings.csv"), &report::rings_csv(&rep.rings))?;
            if !band.no_vtk {
                let cyl = sc.build()?;
                for r in &rep.rings {
                    let x = cyl.expand(&r.state.x)?;
                    VtuWriter::from_coordinates(&x, &cyl.mesh.triangles)
                        .point_scalar("radial_displacement", &r.state.w)
                        .write(&band.out.join(format!("ring_{}.vtu", r.seeded)))?;
                }
                let mut seen = Vec::new();
                for r in &rep.rows {
                    if seen.contains(&r.beta.to_bits()) {
                        continue;
                    }
                    seen.push(r.beta.to_bits());
                    let x = cyl.expand(&rep.rings[1].state.x)?;
                    VtuWriter::from_coordinates(&x, &cyl.mesh.triangles)
                        .cell_scalar("thickness", &r.thickness)
                        .write(&band.out.join(format!("stabilised_beta{:.3}.vtu", r.beta)))?;
                }
            }
            eprintln!(
                "dsm: design stabilise: {} x {} nodes, {:.0} s",
                rep.nodes.0,
                rep.nodes.1,
                start.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}

//! `dsm cylinder design buckling|stabilise`: landscape design by thickness
//! (thesis §3.4.5–3.4.6; library: `dsm::scenes::cylinder::design`), writing
//! the barrier tables as CSV and the fields as `.vtu`.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use dsm::io::vtk::VtuWriter;
use dsm::scenes::cylinder::design;
use dsm::{DsmError, Result};

use super::cylinder::{io_err, SceneArgs};
use super::progress::CliProgress;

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

const DESIGN_HEADER: &str = "design,mass_ratio,beta,barrier_r,change_percent,nodes,from,to,\
from_energy_r,string_barrier_r,saddle_energy_r,refined,outcome,descends_to_a,descends_to_b,seconds,probe_z,lowest,intermediate_energy_r,intermediate_label";

fn design_row(r: &design::DesignRow, nodes: (usize, usize)) -> String {
    let b = &r.barrier;
    let opt = |v: Option<f64>| v.map(|v| format!("{v:.8}")).unwrap_or_default();
    format!(
        "{},{:.8},{:.6},{:.8},{:.3},{}x{},{},{},{:.8},{:.8},{},{},{},{},{},{:.1},{},{},{},{}",
        r.design,
        r.mass_ratio,
        r.beta,
        b.barrier_r,
        r.change_percent,
        nodes.0,
        nodes.1,
        r.from,
        r.to,
        r.from_energy_r,
        b.string_barrier_r,
        opt(b.saddle_energy_r),
        u8::from(b.refined),
        b.outcome,
        opt(b.descends_to.map(|d| d.0)),
        opt(b.descends_to.map(|d| d.1)),
        b.seconds,
        r.probe_z.map(|z| format!("{z}")).unwrap_or_default(),
        u8::from(r.lowest),
        opt(b.intermediate.as_ref().map(|i| i.0)),
        b.intermediate
            .as_ref()
            .map(|i| i.1.clone())
            .unwrap_or_default()
    )
}

fn write_lines(path: &Path, header: &str, rows: &[String]) -> Result<()> {
    let mut text = format!("{header}\n");
    for r in rows {
        text.push_str(r);
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| io_err(path, e))
}

pub(super) fn run_design(what: DesignCommand) -> Result<()> {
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
            let rows: Vec<String> = rep.rows.iter().map(|r| design_row(r, rep.nodes)).collect();
            write_lines(&band.out.join("barriers.csv"), DESIGN_HEADER, &rows)?;
            let cyl = sc.build()?;
            let t0 = cyl.thickness;
            let rows_of = design::triangle_rows(&cyl);
            let nrows = cyl.n_along - 1;
            let h = sc.length() / nrows as f64;
            let dw = design::row_average(&cyl, &rep.delta_w)?;
            let designed = rep
                .rows
                .iter()
                .find(|r| r.design == "designed")
                .ok_or_else(|| DsmError::invalid("no designed row"))?;
            let mut prof = Vec::new();
            for row in 0..nrows {
                let Some(k) = rows_of.iter().position(|&r| r == row) else {
                    continue;
                };
                prof.push(format!(
                    "{row},{:.6},{:.8e},{:.8}",
                    (row as f64 + 0.5) * h / sc.length(),
                    dw[k],
                    designed.thickness[k] / t0
                ));
            }
            write_lines(
                &band.out.join("thickness_rows.csv"),
                "row,z_over_l0,delta_w_mean,t_over_t0",
                &prof,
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
            let rows: Vec<String> = rep.rows.iter().map(|r| design_row(r, rep.nodes)).collect();
            write_lines(&band.out.join("barriers.csv"), DESIGN_HEADER, &rows)?;
            let rings: Vec<String> = rep
                .rings
                .iter()
                .map(|r| {
                    format!(
                        "{},{},{:.8},{}",
                        r.seeded, r.state.label.text, r.state.energy_r, r.state.negative
                    )
                })
                .collect();
            write_lines(
                &band.out.join("rings.csv"),
                "seeded,label,energy_r,negative_eigenvalues",
                &rings,
            )?;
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

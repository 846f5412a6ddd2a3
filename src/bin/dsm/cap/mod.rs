//! `dsm cap`: the spherical-cap snap-through of thesis §3.3 (library:
//! `dsm::scenes::cap`), into an output directory.
//!
//! ```text
//! dsm cap [--scene cap.toml] [--out DIR]            # one cap (default α = 0.2, λ_d = 5)
//! dsm cap --scan [--out DIR]                        # the 8 caps of Table 3.1
//! dsm cap --convergence                             # mesh convergence of the default cap
//! dsm cap --compare-optimizers                      # NEB/string with each path optimizer
//! ```
//!
//! Files in DIR: `cap.csv` (one row per cap, also printed to stdout),
//! `indentation_<tag>.csv`, `path_<tag>_{neb,string}.csv`,
//! `snap_<tag>_{natural,transition,inverted}.vtu` (bistable caps; point data
//! `radial_displacement` and `displacement`), `fig3_8_energy_<tag>.png` and
//! `fig3_9_states_<tag>.png` (bistable caps), and with `--scan`
//! `fig3_6_force.png`, `fig3_7_regimes.png`. `<tag>` is `a<α>_l<λ_d>`.

mod plots;

use std::path::{Path, PathBuf};

use clap::Args;
use dsm::progress::Progress;
use dsm::scenes::cap::{
    self, report, studies, Cap, CapModel, CapReport, CapScene, PathOptimizerKind,
};
use dsm::{DsmError, Result};

use crate::progress::CliProgress;

/// Arguments of `dsm cap`. Flags override the scene file, which overrides the defaults.
#[derive(Args, Debug)]
pub struct CapArgs {
    /// Scene file (TOML; keys as in `dsm::scenes::cap::CapScene`, e.g.
    /// `alpha = 0.2`, `lambda_d = 5.0`, `rings = 14`, `path_optimizer = "newton"`).
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/cap")]
    out: PathBuf,
    /// Run the 8 caps of Table 3.1 (α ∈ {0.2, 0.6}, λ_d ∈ {4, 4.5, 5, 6}).
    #[arg(long)]
    scan: bool,
    /// Mesh convergence of the scene's cap (indentation and release at 8, 11, 14, 18 rings).
    #[arg(long)]
    convergence: bool,
    /// NEB and string with each path optimizer (newton, lbfgs, fire): CSV and a chart.
    #[arg(long)]
    compare_optimizers: bool,
    /// Half-opening angle α (radians).
    #[arg(long, allow_negative_numbers = true)]
    alpha: Option<f64>,
    /// λ_d of eq. 3.40.
    #[arg(long, allow_negative_numbers = true)]
    lambda_d: Option<f64>,
    /// Rings of nodes around the apex (element size R α / rings).
    #[arg(long)]
    rings: Option<usize>,
    /// Indentation steps to twice the cap height.
    #[arg(long)]
    steps: Option<usize>,
    /// Intervals of the band (images − 1).
    #[arg(long)]
    images: Option<usize>,
    /// How path images move: newton, lbfgs or fire.
    #[arg(long, value_name = "KIND", value_parser = parse_optimizer)]
    path_optimizer: Option<PathOptimizerKind>,
    /// Energy model: koiter-hinge, koiter-averaged, koiter-quadfit or network.
    #[arg(long, value_parser = parse_model)]
    model: Option<CapModel>,
    /// Use the thicknesses printed in Table 3.1 instead of eq. 3.40.
    #[arg(long)]
    table_thickness: bool,
    /// Disable the divergence guard of NEB and string (for comparisons).
    #[arg(long)]
    no_rollback: bool,
    /// Skip the `.vtu` files.
    #[arg(long)]
    no_vtk: bool,
}

fn parse_optimizer(s: &str) -> std::result::Result<PathOptimizerKind, String> {
    s.parse().map_err(|e: DsmError| e.message)
}

fn parse_model(s: &str) -> std::result::Result<CapModel, String> {
    s.parse().map_err(|e: DsmError| e.message)
}

impl CapArgs {
    /// The scene: defaults, then the scene file, then the flags; validated.
    fn scene(&self) -> Result<CapScene> {
        let mut s: CapScene = match &self.scene {
            Some(path) => dsm::scenes::from_toml_file(path)?,
            None => CapScene::default(),
        };
        macro_rules! set {
            ($($field:ident),*) => {$(if let Some(v) = self.$field { s.$field = v; })*};
        }
        set!(alpha, lambda_d, rings, steps, images, path_optimizer, model);
        if self.table_thickness {
            s.table_thickness = true;
        }
        if self.no_rollback {
            s.rollback = false;
        }
        s.validate()?;
        Ok(s)
    }
}

/// Runs `dsm cap`.
pub fn run(args: &CapArgs) -> Result<()> {
    let scene = args.scene()?;
    let progress = CliProgress::new();
    std::fs::create_dir_all(&args.out).map_err(|e| io_error(&args.out, e))?;
    if args.convergence {
        return convergence(&scene, &args.out, &progress);
    }
    if args.compare_optimizers {
        return compare_optimizers(&scene, &args.out, &progress);
    }
    let scenes: Vec<CapScene> = if args.scan {
        cap::table_3_1_cases()
            .into_iter()
            .map(|(alpha, lambda_d)| CapScene {
                alpha,
                lambda_d,
                ..scene.clone()
            })
            .collect()
    } else {
        vec![scene]
    };
    // every scene is checked before the first one runs
    for s in &scenes {
        s.validate()?;
    }
    println!("{}", report::CAP_HEADER);
    let mut reports = Vec::new();
    for (k, s) in scenes.iter().enumerate() {
        progress.note(&format!(
            "cap {}/{}: alpha = {}, lambda_d = {}",
            k + 1,
            scenes.len(),
            s.alpha,
            s.lambda_d
        ));
        let (cap, r) = cap::run(s, &progress)?;
        println!("{}", report::cap_row(&r));
        write_case_files(&args.out, &cap, &r, !args.no_vtk)?;
        reports.push(r);
        // the table so far, so an interrupted scan keeps what it found
        write_file(&args.out.join("cap.csv"), &report::cap_csv(&reports))?;
    }
    if args.scan {
        plots::force_displacement(&args.out.join("fig3_6_force.png"), &reports)
            .map_err(plot_error)?;
        plots::regimes(&args.out.join("fig3_7_regimes.png"), &reports).map_err(plot_error)?;
    }
    progress.note(&format!("wrote {}", args.out.display()));
    Ok(())
}

/// `a<α>_l<λ_d>`.
pub fn tag(s: &CapScene) -> String {
    format!("a{}_l{}", s.alpha, s.lambda_d)
}

/// The indentation curve, the paths, the `.vtu` states and the two figures of one cap.
fn write_case_files(out: &Path, cap: &Cap, r: &CapReport, vtk: bool) -> Result<()> {
    let tag = tag(&r.scene);
    write_file(
        &out.join(format!("indentation_{tag}.csv")),
        &report::indentation_csv(&r.samples),
    )?;
    let Some(t) = &r.transition else {
        return Ok(());
    };
    for (name, m) in [("neb", &t.neb), ("string", &t.string)] {
        if let Some(m) = m {
            write_file(
                &out.join(format!("path_{tag}_{name}.csv")),
                &report::path_csv(cap, &m.path)?,
            )?;
        }
    }
    let ts = &t.checked().path;
    let transition = &ts.images[ts.ts_index];
    let states = [
        ("natural", cap.natural()),
        ("transition", transition.clone()),
        ("inverted", r.release.state.clone()),
    ];
    if vtk {
        for (name, y) in &states {
            write_vtu(&out.join(format!("snap_{tag}_{name}.vtu")), cap, y)?;
        }
    }
    plots::energy_apex(&out.join(format!("fig3_8_energy_{tag}.png")), cap, r)
        .map_err(plot_error)?;
    let labelled = [
        ("A: natural", states[0].1.clone()),
        ("B: transition", states[1].1.clone()),
        ("C: inverted", states[2].1.clone()),
    ];
    plots::states(
        &out.join(format!("fig3_9_states_{tag}.png")),
        cap,
        &labelled,
    )
    .map_err(plot_error)?;
    Ok(())
}

/// ParaView file of one state: point data `radial_displacement` (distance
/// from the sphere centre minus R) and `displacement`.
fn write_vtu(path: &Path, cap: &Cap, y: &[f64]) -> Result<()> {
    let x = cap.problem.expand(y)?;
    let x0 = cap.problem.reference();
    let radial = cap.radial_displacement(y)?;
    let displacement: Vec<f64> = x.iter().zip(x0).map(|(a, b)| a - b).collect();
    dsm::io::vtk::VtuWriter::from_coordinates(&x, &cap.mesh.triangles)
        .point_scalar("radial_displacement", &radial)
        .point_vector("displacement", &displacement)
        .write(path)
}

/// Indentation and release of the scene's cap at several mesh resolutions.
fn convergence(scene: &CapScene, out: &Path, progress: &dyn Progress) -> Result<()> {
    println!("{}", studies::CONVERGENCE_HEADER);
    let mut study = studies::Convergence::default();
    for rings in studies::CONVERGENCE_RINGS {
        let row = studies::resolution(scene, rings, progress)?;
        println!("{}", row.csv_row());
        study.rows.push(row);
    }
    write_file(&out.join("convergence.csv"), &study.to_csv())
}

/// NEB and string with each path optimizer on the scene's cap.
fn compare_optimizers(scene: &CapScene, out: &Path, progress: &dyn Progress) -> Result<()> {
    println!("{}", studies::OPTIMIZERS_HEADER);
    let mut all = studies::OptimizerComparison::default();
    for kind in studies::OPTIMIZERS {
        let c = studies::optimizer_runs(scene, kind, progress)?;
        c.runs.iter().for_each(|r| println!("{}", r.csv_row()));
        all.append(c);
    }
    write_file(&out.join("optimizers.csv"), &all.to_csv())?;
    // the chart: force (smallest so far) against time, an iteration's wall
    // time taken as the run's mean
    let curves: Vec<(String, Vec<(f64, f64)>)> = all
        .runs
        .iter()
        .map(|r| {
            let per = r.seconds_per_iteration();
            let running = r.best_force();
            let pts = running
                .iter()
                .enumerate()
                .step_by((running.len() / 2000).max(1))
                .filter(|(_, f)| **f > 0.0)
                .map(|(k, f)| (per * (k + 1) as f64, *f))
                .collect();
            (format!("{} {}", r.optimizer.name(), r.method), pts)
        })
        .collect();
    plots::optimizers(
        &out.join("path_optimizers.png"),
        &curves,
        all.tol,
        &format!(
            "NEB / string on the α = {}, λ_d = {} cap: force vs time",
            scene.alpha, scene.lambda_d
        ),
    )
    .map_err(plot_error)
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| io_error(path, e))
}

fn io_error(path: &Path, e: std::io::Error) -> DsmError {
    DsmError::invalid(format!("{}: {e}", path.display()))
}

fn plot_error(e: Box<dyn std::error::Error>) -> DsmError {
    DsmError::invalid(format!("chart: {e}"))
}

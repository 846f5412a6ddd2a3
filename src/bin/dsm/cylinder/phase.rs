//! `dsm cylinder phase`: the coarse phase diagram of lowest minima over a
//! grid of (A0, λ) (library: `dsm::scenes::cylinder::phase`), as
//! `DIR/phase.csv` (written by the library) and `DIR/phase.png`.

use std::path::{Path, PathBuf};

use clap::Args;
use dsm::scenes::cylinder::phase::{phase_diagram, PhasePoint};
use dsm::scenes::cylinder::survey::SurveyOptions;
use dsm::scenes::cylinder::CylinderScene;
use dsm::{DsmError, Result};
use plotters::prelude::*;

use super::args::{parse_pattern, SceneArgs};
use crate::chart::PlotResult;
use crate::progress::CliProgress;

/// Options of `dsm cylinder phase`.
#[derive(Args, Debug)]
pub(super) struct PhaseArgs {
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
}

/// Runs `dsm cylinder phase`.
pub(super) fn run(a: PhaseArgs) -> Result<()> {
    let sc = a.scene.scene()?;
    let opt = SurveyOptions {
        probe_z: a.probe_z,
        chain: a.chain,
        modes: a.modes,
        random: a.random,
        patterns: a.patterns,
        pattern_depth: a.pattern_depth,
        time_limit: a.time_limit,
        paths: false,
        ..Default::default()
    };
    run_phase(&sc, &a.aspects, &a.lambdas, &opt, &a.out)
}

/// Runs the grid and writes `phase.csv` (by the library) and `phase.png`.
fn run_phase(
    base: &CylinderScene,
    aspects: &[f64],
    lambdas: &[f64],
    opt: &SurveyOptions,
    out: &Path,
) -> Result<()> {
    let start = std::time::Instant::now();
    let progress = CliProgress::new();
    let points = phase_diagram(base, aspects, lambdas, opt, out, &progress)?;
    let png = out.join("phase.png");
    plot_phase(&png, &points)
        .map_err(|e| DsmError::invalid(format!("cannot write {}: {e}", png.display())))?;
    eprintln!(
        "dsm: phase diagram: {} points in {:.0} s; {} and {}",
        points.len(),
        start.elapsed().as_secs_f64(),
        out.join("phase.csv").display(),
        png.display()
    );
    Ok(())
}

/// Lowest-minimum labels on the (A0, 1 − λ) plane, coloured by dimple rows.
fn plot_phase(path: &Path, points: &[PhasePoint]) -> PlotResult {
    let root = BitMapBackend::new(path, (800, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let strain = |p: &PhasePoint| 1.0 - p.lambda;
    let (mut a0, mut a1) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut e0, mut e1) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        a0 = a0.min(p.aspect.ln());
        a1 = a1.max(p.aspect.ln());
        e0 = e0.min(strain(p));
        e1 = e1.max(strain(p));
    }
    let pad_a = 0.15 * (a1 - a0).max(0.5);
    let pad_e = 0.15 * (e1 - e0).max(2e-4);
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "lowest minimum found (label = rows x dimples per row)",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((a0 - pad_a)..(a1 + pad_a), (e0 - pad_e)..(e1 + pad_e))?;
    ch.configure_mesh()
        .x_desc("ln A0")
        .y_desc("1 - lambda")
        .draw()?;
    // unbuckled blue, one ring red, two rings green, anything else (more
    // rings, irregular `a+b+c` patterns) purple
    let colour = |label: &str| -> RGBColor {
        if label == "0" {
            return BLUE;
        }
        match label.split_once('x').map(|(r, _)| r) {
            Some("1") => RED,
            Some("2") => RGBColor(0, 140, 0),
            _ => RGBColor(150, 0, 150),
        }
    };
    for p in points {
        let c = colour(&p.global_label);
        let at = (p.aspect.ln(), strain(p));
        ch.draw_series(std::iter::once(Circle::new(at, 5, c.filled())))?;
        ch.draw_series(std::iter::once(Text::new(
            format!("{} ({})", p.global_label, p.minima),
            at,
            ("sans-serif", 16).into_font().color(&c),
        )))?;
    }
    root.present()?;
    Ok(())
}

//! `dsm cylinder phase`: the coarse phase diagram of lowest minima over a
//! grid of (A0, λ) (library: `dsm::scenes::cylinder::phase`), as
//! `DIR/phase.csv` and `DIR/phase.png`.

use std::path::Path;

use dsm::scenes::cylinder::phase::{phase_diagram, PhasePoint};
use dsm::scenes::cylinder::survey::SurveyOptions;
use dsm::scenes::cylinder::CylinderScene;
use dsm::{DsmError, Result};
use plotters::prelude::*;

use super::progress::CliProgress;

/// `--patterns 1x8,2x9`: `(rows, per_row)` pairs.
pub fn parse_pattern(s: &str) -> std::result::Result<(usize, usize), String> {
    let bad = || format!("expected ROWSxPER_ROW such as 1x8, got {s:?}");
    let (r, n) = s.split_once('x').ok_or_else(bad)?;
    let rows: usize = r.trim().parse().map_err(|_| bad())?;
    let per_row: usize = n.trim().parse().map_err(|_| bad())?;
    if rows == 0 || per_row == 0 {
        return Err(bad());
    }
    Ok((rows, per_row))
}

/// Runs the grid and writes `phase.csv` (by the library) and `phase.png`.
pub fn run_phase(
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

type PlotResult = std::result::Result<(), Box<dyn std::error::Error>>;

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

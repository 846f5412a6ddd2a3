//! `dsm cylinder convergence`: the landscape figures against the mesh
//! (library: `dsm::scenes::cylinder::convergence`).
//!
//! ```text
//! dsm cylinder convergence --aspect 0.8 --lambda 0.9986 --resolutions 3,4,5,6 --out DIR
//! ```
//!
//! Writes one database per resolution (`DIR/r<R>/`), then
//! `DIR/convergence.csv` (header
//! `resolution,nodes,free_dofs,seconds,e_unbuckled,barrier_0_1x1,e_1x1,e_1x8,e_1x9`,
//! energies in E_r, figures relative to the unbuckled state, then a `limit`
//! row with each figure's Richardson estimate and an `order` row) and
//! `DIR/convergence.png`: each figure's relative distance from its limit
//! against the seconds its resolution cost, one point per resolution.
//! Resumable with the same `--out`.

use std::path::{Path, PathBuf};

use clap::Args;
use dsm::scenes::cylinder::connect::ConnectSettings;
use dsm::scenes::cylinder::convergence::{self, ConvergenceOptions, ConvergenceRow};
use dsm::Result;
use plotters::prelude::*;

use super::args::{io_err, SceneArgs};
use crate::chart::PlotResult;
use crate::progress::CliProgress;

/// Options of `dsm cylinder convergence`.
#[derive(Args, Debug)]
pub(super) struct ConvergenceArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Shortening ratio λ = L / L0.
    #[arg(long)]
    lambda: f64,
    /// Output directory (one database per resolution inside).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Resolutions (edges per classical wavelength, increasing, comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "3,4,5,6")]
    resolutions: Vec<f64>,
    /// Dimples of the one-row ring states followed (1 is always included).
    #[arg(long, value_delimiter = ',', default_value = "1,8,9")]
    rings: Vec<usize>,
    /// Depth of the ring seeds' dimples (thicknesses).
    #[arg(long, default_value_t = 3.0)]
    seed_depth: f64,
    /// Wall-clock limit of each resolution's 0 → 1x1 connection (seconds).
    #[arg(long, value_name = "SECONDS")]
    time_limit: Option<f64>,
    /// Only rewrite the table and chart from the databases already in --out.
    #[arg(long)]
    table_only: bool,
}

/// Runs `dsm cylinder convergence`.
pub(super) fn run(a: ConvergenceArgs) -> Result<()> {
    let mut sc = a.scene.scene()?;
    sc.lambda = a.lambda;
    let opt = ConvergenceOptions {
        resolutions: a.resolutions,
        rings: a.rings,
        seed_depth: a.seed_depth,
        connect: ConnectSettings {
            time_limit: a.time_limit,
            ..Default::default()
        },
    };
    opt.validate()?;
    if !a.table_only {
        convergence::run(&sc, &a.out, &opt, &CliProgress::new())?;
    }
    let rows = convergence::table(&a.out, &opt)?;
    let csv = a.out.join("convergence.csv");
    convergence::write_csv(&csv, &rows)?;
    let png = a.out.join("convergence.png");
    plot(&png, &rows).map_err(|e| io_err(&png, e))?;
    eprintln!(
        "dsm: convergence: {} resolutions; wrote {} and {}",
        rows.len(),
        csv.display(),
        png.display()
    );
    Ok(())
}

/// Each figure's `|v − limit| / |limit|` against the seconds of its
/// resolution (log–log), figures without a limit left out.
fn plot(path: &Path, rows: &[ConvergenceRow]) -> PlotResult {
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let limits = convergence::limits(rows);
    let mut series = Vec::new();
    for (k, (name, lim)) in limits.iter().enumerate() {
        let Some(lim) = lim else { continue };
        let pts: Vec<(f64, f64, f64)> = rows
            .iter()
            .filter_map(|r| {
                r.figures()[k].1.map(|v| {
                    let err = ((v - lim.limit) / lim.limit).abs().max(1e-6);
                    (r.cost.seconds.max(1.0), err, r.resolution)
                })
            })
            .collect();
        series.push((name.clone(), pts));
    }
    let all = series.iter().flat_map(|(_, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for &(x, y, _) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (1.0, 10.0, 1e-3, 1.0);
    }
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "distance from the Richardson limit against cost (one point per resolution)",
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(
            ((x0 / 1.5)..(x1 * 1.5)).log_scale(),
            ((y0 / 2.0)..(y1 * 2.0)).log_scale(),
        )?;
    ch.configure_mesh()
        .x_desc("seconds spent on the resolution (this machine)")
        .y_desc("|figure - limit| / |limit|")
        .draw()?;
    for (k, (name, pts)) in series.iter().enumerate() {
        let c = Palette99::pick(k).to_rgba();
        ch.draw_series(LineSeries::new(
            pts.iter().map(|&(x, y, _)| (x, y)),
            c.stroke_width(2),
        ))?
        .label(name.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        ch.draw_series(pts.iter().map(|&(x, y, r)| {
            EmptyElement::at((x, y))
                + Circle::new((0, 0), 4, c.filled())
                + Text::new(format!("R{r}"), (6, -12), ("sans-serif", 12))
        }))?;
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

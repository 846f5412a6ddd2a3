//! `dsm lame-table`: composes the relaxations of thesis Table 4.4 rows
//! (`dsm::scenes::lame::report::table`: the directories `DIR/<row id>_n<per wavelength>/` written by
//! `scripts/lame_table4_4.sh`, each with `summary.csv` and the driver's
//! `time.txt`) into one CSV, and draws the regime diagram (Fig. 4.11I
//! style): `B_o` against `τ − 2` on log axes, every Table 4.4 row as an open
//! circle, the rows run coloured by regime, and the line `B_o^c ∝
//! (τ − 2)^{−3.4}` (eq. 4.39).

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use dsm::io::write_text;
use dsm::scenes::lame::report::{fitted_prefactor, read_runs, table_csv, RunFilter, TableRun};
use dsm::scenes::lame::table4_4;
use dsm::{DsmError, Result};

/// Arguments of `dsm lame-table`.
#[derive(clap::Args, Debug)]
pub struct LameTableArgs {
    /// Directory with one subdirectory per relaxed row (`<id>_n<N>`).
    #[arg(long, value_name = "DIR")]
    dir: PathBuf,
    /// Output CSV.
    #[arg(long, value_name = "FILE")]
    csv: PathBuf,
    /// Output regime diagram (PNG).
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// Only runs with this many elements per substrate wavelength.
    #[arg(long)]
    per_wavelength: Option<f64>,
    /// Only this row id (e.g. tau3.1_t0.1191; for a mesh series).
    #[arg(long, value_name = "ID")]
    row: Option<String>,
    /// Prefactor c of the drawn line B_o = c (τ − 2)^-3.4 (default: fitted
    /// between the two regimes when the points separate, else none drawn).
    #[arg(long)]
    prefactor: Option<f64>,
}

fn err(e: impl std::fmt::Display) -> DsmError {
    DsmError::invalid(format!("lame-table: {e}"))
}

/// Runs `dsm lame-table`.
pub fn run(a: &LameTableArgs) -> Result<()> {
    let filter = RunFilter {
        per_wavelength: a.per_wavelength,
        row: a.row.as_deref(),
    };
    let runs = read_runs(&a.dir, &filter).map_err(|e| e.prefixed("lame-table"))?;
    write_text(&a.csv, &table_csv(&runs))?;
    eprintln!("{} runs -> {}", runs.len(), a.csv.display());
    if let Some(png) = &a.png {
        diagram(png, &runs, a.prefactor)?;
    }
    Ok(())
}

fn diagram(path: &Path, runs: &[TableRun], prefactor: Option<f64>) -> Result<()> {
    let root = BitMapBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let c = prefactor.or_else(|| fitted_prefactor(runs));
    let caption = match (prefactor, c) {
        (Some(c), _) => format!("Table 4.4 regime diagram; line B_o = {c:.3} (τ−2)^-3.4 (given)"),
        (None, Some(c)) => {
            format!("Table 4.4 regime diagram; line B_o = {c:.3} (τ−2)^-3.4 (between the regimes)")
        }
        (None, None) => {
            "Table 4.4 regime diagram; grey: slope (τ−2)^-3.4 only (prefactor not in the text)"
                .to_string()
        }
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((0.9f64..2.6f64).log_scale(), (0.5f64..400.0f64).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("τ − 2")
        .y_desc("B_o = ρg R_in² / γ_in")
        .draw()
        .map_err(err)?;
    chart
        .draw_series(
            table4_4::ROWS
                .iter()
                .map(|r| Circle::new((r.tau - 2.0, r.b_o()), 6, BLACK.stroke_width(1))),
        )
        .map_err(err)?
        .label("Table 4.4 row")
        .legend(|(x, y)| Circle::new((x, y), 5, BLACK.stroke_width(1)));
    for (name, colour) in [("defect-free", BLUE), ("defect-rich", RED)] {
        let pts: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.summary.get("regime").map(String::as_str) == Some(name))
            .map(|r| (r.row.tau - 2.0, r.row.b_o()))
            .collect();
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 5, colour.filled())))
            .map_err(err)?
            .label(format!("dsm: {name}"))
            .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
    }
    let xs: Vec<f64> = (0..=50)
        .map(|i| 0.9 * (2.6f64 / 0.9).powf(i as f64 / 50.0))
        .collect();
    let (c_line, style) = match c {
        Some(c) => (c, BLACK.stroke_width(2)),
        // slope only: through the middle of the plotted range
        None => (20.0 * 1.5f64.powf(3.4), BLACK.mix(0.5).stroke_width(1)),
    };
    chart
        .draw_series(LineSeries::new(
            xs.iter()
                .map(|&x| (x, table4_4::boundary(c_line, x + 2.0)))
                .filter(|p| p.1 > 0.5 && p.1 < 400.0),
            style,
        ))
        .map_err(err)?
        .label("B_o^c ∝ (τ − 2)^-3.4 (eq. 4.39)")
        .legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], style));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

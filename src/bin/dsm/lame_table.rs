//! `dsm lame-table`: composes the relaxations of thesis Table 4.4 rows (the
//! directories `DIR/<row id>_n<per wavelength>/` written by
//! `scripts/lame_table4_4.sh`, each with `summary.csv` and the driver's
//! `time.txt`) into one CSV, and draws the regime diagram (Fig. 4.11I
//! style): `B_o` against `τ − 2` on log axes, every Table 4.4 row as an open
//! circle, the rows run coloured by regime, and the line `B_o^c ∝
//! (τ − 2)^{−3.4}` (eq. 4.39).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use dsm::io::{read_text, write_text};
use dsm::scenes::lame::table4_4::{self, Row};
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

/// One relaxed row.
struct Run {
    row: Row,
    per_wavelength: f64,
    summary: BTreeMap<String, String>,
    seconds: String,
    peak_mb: String,
}

fn err(e: impl std::fmt::Display) -> DsmError {
    DsmError::invalid(format!("lame-table: {e}"))
}

/// Header → value of a two-line CSV.
fn read_summary(path: &Path) -> Result<BTreeMap<String, String>> {
    let t = read_text(path)?;
    let mut lines = t.lines();
    let (Some(h), Some(v)) = (lines.next(), lines.next()) else {
        return Err(err(format!("{}: not a summary", path.display())));
    };
    Ok(h.split(',')
        .map(str::to_string)
        .zip(v.split(',').map(str::to_string))
        .collect())
}

fn runs(a: &LameTableArgs) -> Result<Vec<Run>> {
    let mut out = Vec::new();
    let entries = std::fs::read_dir(&a.dir).map_err(|e| DsmError::io("read", &a.dir, e))?;
    for e in entries {
        let e = e.map_err(err)?;
        let name = e.file_name().to_string_lossy().into_owned();
        let Some((id, n)) = name.rsplit_once("_n") else {
            continue;
        };
        let (Some(row), Ok(n)) = (table4_4::find(id), n.parse::<f64>()) else {
            continue;
        };
        if a.per_wavelength.is_some_and(|p| p != n) || a.row.as_deref().is_some_and(|r| r != id) {
            continue;
        }
        let s = e.path().join("summary.csv");
        if !s.exists() {
            continue;
        }
        let (seconds, peak_mb) = match read_text(&e.path().join("time.txt")) {
            Ok(t) => {
                let v: Vec<&str> = t.split_whitespace().collect();
                let mb = v
                    .get(1)
                    .and_then(|k| k.parse::<f64>().ok())
                    .map_or(String::new(), |k| format!("{:.1}", k / 1024.0));
                (v.first().map_or(String::new(), |s| s.to_string()), mb)
            }
            Err(_) => (String::new(), String::new()),
        };
        out.push(Run {
            row,
            per_wavelength: n,
            summary: read_summary(&s)?,
            seconds,
            peak_mb,
        });
    }
    out.sort_by(|x, y| {
        (x.row.tau, x.row.b_o(), x.per_wavelength)
            .partial_cmp(&(y.row.tau, y.row.b_o(), y.per_wavelength))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(out)
}

const SUMMARY_COLUMNS: [&str; 18] = [
    "m_zone_inner",
    "m_zone_outer",
    "m_min",
    "m_max",
    "m_substrate_inner",
    "m_substrate_outer",
    "tracking",
    "terminations",
    "constant_fraction",
    "two_peak_rings",
    "l_par_median",
    "l_par_over_lambda_bar_median",
    "method",
    "iterations",
    "converged",
    "negative_eigenvalues",
    "pencil_lowest",
    "total_energy",
];

/// Runs `dsm lame-table`.
pub fn run(a: &LameTableArgs) -> Result<()> {
    let runs = runs(a)?;
    let mut csv = String::from(
        "tau,b_o,thickness,rho_g,nodes,regime,per_wavelength,b_o_printed,inv_eps,lambda_bar,",
    );
    csv.push_str(&SUMMARY_COLUMNS.join(","));
    csv.push_str(",seconds,peak_memory_mb\n");
    for r in &runs {
        let get = |k: &str| r.summary.get(k).cloned().unwrap_or_default();
        let mut line = format!(
            "{},{:.4},{},{},{},{},{},{},{:.0},{:.4}",
            r.row.tau,
            r.row.b_o(),
            r.row.thickness,
            r.row.rho_g,
            get("nodes"),
            get("regime"),
            r.per_wavelength,
            r.row.printed_b_o,
            r.row.tau * 2500.0 / r.row.bending(),
            r.row.lambda_bar()
        );
        for k in SUMMARY_COLUMNS {
            line.push(',');
            line.push_str(&get(k));
        }
        line.push_str(&format!(",{},{}\n", r.seconds, r.peak_mb));
        csv.push_str(&line);
    }
    write_text(&a.csv, &csv)?;
    eprintln!("{} runs -> {}", runs.len(), a.csv.display());
    if let Some(png) = &a.png {
        diagram(png, &runs, a.prefactor)?;
    }
    Ok(())
}

/// `c = B_o (τ − 2)^{3.4}` of a point: the prefactor of the line through it.
fn prefactor_of(row: &Row) -> f64 {
    row.b_o() * (row.tau - 2.0).powf(3.4)
}

/// The prefactor between the regimes when every defect-free point lies
/// below every defect-rich one (geometric mean of the two closest), else None.
fn fitted_prefactor(runs: &[Run]) -> Option<f64> {
    let of = |name: &str| -> Vec<f64> {
        runs.iter()
            .filter(|r| r.summary.get("regime").map(String::as_str) == Some(name))
            .map(|r| prefactor_of(&r.row))
            .collect()
    };
    let free = of("defect-free");
    let rich = of("defect-rich");
    let hi = free.iter().copied().fold(f64::NAN, f64::max);
    let lo = rich.iter().copied().fold(f64::NAN, f64::min);
    (hi < lo).then(|| (hi * lo).sqrt())
}

fn diagram(path: &Path, runs: &[Run], prefactor: Option<f64>) -> Result<()> {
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

//! Thesis Table 4.4 from relaxed rows (`dsm lame-table`): the directories
//! `DIR/<row id>_n<per wavelength>/` written by `scripts/lame_table4_4.sh`,
//! each with the run's `summary.csv` ([`super::summary_csv`]) and the
//! driver's `time.txt` (`seconds peak-KiB`), composed into one CSV; and the
//! prefactor of the regime boundary `B_o^c = c (τ − 2)^{−3.4}` (eq. 4.39)
//! between the runs' regimes.

use std::collections::BTreeMap;
use std::path::Path;

use super::super::table4_4::{self, Row};
use crate::error::{DsmError, Result};
use crate::io::csv_text;
use crate::io::read_text;

/// One relaxed row of Table 4.4.
#[derive(Clone, Debug, PartialEq)]
pub struct TableRun {
    /// The table's row.
    pub row: Row,
    /// Fine-zone elements per substrate wavelength of the run.
    pub per_wavelength: f64,
    /// Column → value of the run's `summary.csv`.
    pub summary: BTreeMap<String, String>,
    /// Wall-clock seconds from `time.txt` as written (empty without one).
    pub seconds: String,
    /// Peak memory (MiB, 1 decimal) from `time.txt` (empty without one).
    pub peak_mb: String,
}

/// Which runs [`read_runs`] keeps (`None`: any).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunFilter<'a> {
    /// Only runs with this many elements per substrate wavelength.
    pub per_wavelength: Option<f64>,
    /// Only this row id (e.g. `tau3.1_t0.1191`).
    pub row: Option<&'a str>,
}

/// Column → value of a `summary.csv` text (its first two lines); `what`
/// names the source in the error when there are fewer than two lines.
pub fn parse_summary(text: &str, what: &str) -> Result<BTreeMap<String, String>> {
    let mut lines = text.lines();
    let (Some(h), Some(v)) = (lines.next(), lines.next()) else {
        return Err(DsmError::invalid(format!("{what}: not a summary")));
    };
    Ok(h.split(',')
        .map(str::to_string)
        .zip(v.split(',').map(str::to_string))
        .collect())
}

/// `(seconds, peak MiB)` of a `time.txt` text `seconds peak-KiB`: the first
/// token as written, the second divided by 1024 with 1 decimal (empty when
/// missing or not a number).
pub fn parse_time(text: &str) -> (String, String) {
    let v: Vec<&str> = text.split_whitespace().collect();
    let mb = v
        .get(1)
        .and_then(|k| k.parse::<f64>().ok())
        .map_or(String::new(), |k| format!("{:.1}", k / 1024.0));
    (v.first().map_or(String::new(), |s| s.to_string()), mb)
}

/// The runs under `dir` that `filter` keeps: subdirectories named
/// `<row id>_n<per wavelength>` of a Table 4.4 row with a `summary.csv`
/// (others are skipped), sorted by `τ`, `B_o`, then per wavelength.
pub fn read_runs(dir: &Path, filter: &RunFilter) -> Result<Vec<TableRun>> {
    let mut out = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|e| DsmError::io("read", dir, e))?;
    for e in entries {
        let e = e.map_err(|e| DsmError::io("read", dir, e))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let Some((id, n)) = name.rsplit_once("_n") else {
            continue;
        };
        let (Some(row), Ok(n)) = (table4_4::find(id), n.parse::<f64>()) else {
            continue;
        };
        if filter.per_wavelength.is_some_and(|p| p != n) || filter.row.is_some_and(|r| r != id) {
            continue;
        }
        let s = e.path().join("summary.csv");
        if !s.exists() {
            continue;
        }
        let (seconds, peak_mb) = match read_text(&e.path().join("time.txt")) {
            Ok(t) => parse_time(&t),
            Err(_) => (String::new(), String::new()),
        };
        out.push(TableRun {
            row,
            per_wavelength: n,
            summary: parse_summary(&read_text(&s)?, &s.display().to_string())?,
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

/// The `summary.csv` columns copied into the table, in order.
pub const SUMMARY_COLUMNS: [&str; 18] = [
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

/// The table's CSV: per run the row's `τ`, `B_o` (eq. 4.4, 4 decimals),
/// thickness, `ρg`, the run's nodes and regime, per wavelength, the printed
/// `B_o` column, `ε⁻¹ = γ_i R_i²/B` (0 decimals), `λ̄` (4 decimals), the
/// [`SUMMARY_COLUMNS`] (empty where the summary lacks one), seconds and peak
/// memory (MiB).
pub fn table_csv(runs: &[TableRun]) -> String {
    let header = format!(
        "tau,b_o,thickness,rho_g,nodes,regime,per_wavelength,b_o_printed,inv_eps,lambda_bar,{},\
         seconds,peak_memory_mb",
        SUMMARY_COLUMNS.join(",")
    );
    let rows = runs.iter().map(|r| {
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
        line.push_str(&format!(",{},{}", r.seconds, r.peak_mb));
        line
    });
    csv_text(&header, rows)
}

/// `c = B_o (τ − 2)^{3.4}` of a row: the prefactor of the boundary line
/// (eq. 4.39) through its point.
pub fn prefactor_of(row: &Row) -> f64 {
    row.b_o() * (row.tau - 2.0).powf(3.4)
}

/// The prefactor between the regimes when every defect-free run's
/// [`prefactor_of`] lies below every defect-rich one's (the geometric mean of
/// the two closest), else `None` (also when either regime has no run).
pub fn fitted_prefactor(runs: &[TableRun]) -> Option<f64> {
    let of = |name: &str| -> Vec<f64> {
        runs.iter()
            .filter(|r| r.summary.get("regime").map(String::as_str) == Some(name))
            .map(|r| prefactor_of(&r.row))
            .collect()
    };
    let hi = of("defect-free").into_iter().fold(f64::NAN, f64::max);
    let lo = of("defect-rich").into_iter().fold(f64::NAN, f64::min);
    (hi < lo).then(|| (hi * lo).sqrt())
}

//! The files of a relaxed Lamé pattern (`dsm lame --relax`): `wrinkles.csv`
//! (one row per analysed ring), `m_of_r.csv` (one row per defect-zone ring)
//! and `summary.csv` (one header line, one value line).

use std::f64::consts::PI;

use super::super::defects::DefectReport;
use super::super::pattern::WrinklePattern;
use super::super::relax::{Perturbation, RelaxReport};
use super::super::theory::substrate_wavelength;
use super::super::LameScene;
use crate::io::csv_text;

/// Header of `wrinkles.csv`. Columns: ring radius `r` (length), `r / R_in`,
/// dominant wrinkle number, its amplitude and the ring's RMS `ζ` (length);
/// the two-peak reading `k₁`, `k₂`, `l_∥/λ` and `l_∥` (length; empty without
/// two strong peaks); the substrate law `2πr/λ̄`; the pattern's extents
/// `L_amp`, `L_stress` (empty when the hoop stress never turns positive) and
/// tension-field theory's `τR_in/2` (lengths, the same on every row).
pub const WRINKLES_HEADER: &str = "radius,r_over_r_in,wrinkle_number,amplitude,rms,k1,k2,\
l_par_over_lambda,l_par,m_substrate,extent_amplitude,extent_stress,extent_tft";

/// `wrinkles.csv` of `pattern`, a relaxed state of `scene`: [`WRINKLES_HEADER`]
/// and one row per ring of `pattern`, in its order.
pub fn wrinkles_csv(scene: &LameScene, pattern: &WrinklePattern) -> String {
    let lam = substrate_wavelength(scene.bending, scene.substrate);
    let rows = pattern.rings.iter().map(|r| {
        let (k1, k2, lr, lp) = match r.two_peaks {
            Some(t) => (
                t.k1.to_string(),
                t.k2.to_string(),
                format!("{:.4}", t.l_par_over_lambda),
                format!("{:.4}", t.l_par(r.radius)),
            ),
            None => Default::default(),
        };
        format!(
            "{:.4},{:.4},{},{:.4e},{:.4e},{k1},{k2},{lr},{lp},{:.2},{:.3},{},{:.3}",
            r.radius,
            r.radius / scene.r_in,
            r.wrinkle_number,
            r.amplitude,
            r.rms,
            2.0 * PI * r.radius / lam,
            pattern.extent_amplitude,
            fixed(pattern.extent_stress, 3),
            pattern.extent_theory
        )
    });
    csv_text(WRINKLES_HEADER, rows)
}

/// Header of `m_of_r.csv`. Columns: zone ring radius (length), dominant
/// wrinkle number, crossing count, RMS `ζ` (length), substrate law `2πr/λ̄`.
pub const M_OF_R_HEADER: &str = "radius,wrinkle_number,crossing_count,rms,m_substrate";

/// `m_of_r.csv` of a defect classification: [`M_OF_R_HEADER`] and one row
/// per zone ring of `defects` (`lambda_bar`: the substrate wavelength `λ̄`).
pub fn m_of_r_csv(defects: &DefectReport, lambda_bar: f64) -> String {
    let rows = defects
        .per_ring
        .iter()
        .map(|(r, m, n, a)| format!("{r:.4},{m},{n},{a:.4e},{:.3}", 2.0 * PI * r / lambda_bar));
    csv_text(M_OF_R_HEADER, rows)
}

/// The median of `v` (mean of the two middle values for an even count),
/// `None` when empty; NaN sorts last ([`f64::total_cmp`]).
pub fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(|a, b| a.total_cmp(b));
    (!v.is_empty()).then(|| 0.5 * (v[(v.len() - 1) / 2] + v[v.len() / 2]))
}

/// `l_∥` over the two-peak rings of a pattern (eq. 4.38).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LparSummary {
    /// Rings with a two-peak reading.
    pub rings: usize,
    /// Median `l_∥` (length).
    pub median: Option<f64>,
    /// Median `l_∥ / λ̄`.
    pub over_lambda_bar_median: Option<f64>,
    /// Median `l_∥ / λ` (`λ` the ring's carrier wavelength).
    pub over_lambda_median: Option<f64>,
}

/// [`LparSummary`] of `pattern`'s two-peak rings (`lambda_bar`: `λ̄`).
pub fn l_par_summary(pattern: &WrinklePattern, lambda_bar: f64) -> LparSummary {
    let lpar: Vec<(f64, f64)> = pattern
        .rings
        .iter()
        .filter_map(|r| {
            r.two_peaks
                .map(|t| (t.l_par(r.radius), t.l_par_over_lambda))
        })
        .collect();
    LparSummary {
        rings: lpar.len(),
        median: median(lpar.iter().map(|p| p.0).collect()),
        over_lambda_bar_median: median(lpar.iter().map(|p| p.0 / lambda_bar).collect()),
        over_lambda_median: median(lpar.iter().map(|p| p.1).collect()),
    }
}

/// What `summary.csv` reports of one relaxation.
#[derive(Clone, Copy, Debug)]
pub struct RelaxedRun<'a> {
    /// The scene relaxed.
    pub scene: &'a LameScene,
    /// Mesh nodes.
    pub nodes: usize,
    /// The perturbation of the flat state.
    pub perturbation: Perturbation,
    /// The relaxation (of this run, after a resume: its second part).
    pub report: &'a RelaxReport,
    /// Iterations done before a resumed run started (0 otherwise).
    pub iterations_before: usize,
    /// Total energy of the flat state.
    pub flat_energy: f64,
    /// The pattern of the relaxed state.
    pub pattern: &'a WrinklePattern,
    /// Its defect classification (`None`: no ring carries an amplitude).
    pub defects: Option<&'a DefectReport>,
}

/// `summary.csv`'s `(column, value)` pairs in order: the scene, the run
/// (`iterations` counts those before a resume), its stability check, energies,
/// the pattern's amplitude and extents, timings and method, the defect
/// classification (empty values without one), `λ̄` and the `l_∥` medians.
pub fn summary_fields(run: &RelaxedRun) -> Vec<(&'static str, String)> {
    let (s, rep, pat) = (run.scene, run.report, run.pattern);
    let sci = |v: Option<f64>, prec: usize| v.map_or(String::new(), |v| format!("{v:.prec$e}"));
    let mut fields: Vec<(&'static str, String)> = vec![
        ("r_in", s.r_in.to_string()),
        ("r_out", s.r_out.to_string()),
        ("bending", s.bending.to_string()),
        ("stretching", s.stretching.to_string()),
        ("gamma_in", s.gamma_in.to_string()),
        ("gamma_out", s.gamma_out.to_string()),
        ("substrate", s.substrate.to_string()),
        ("poisson", s.poisson.to_string()),
        ("nodes", run.nodes.to_string()),
        ("perturbation", run.perturbation.name().to_string()),
        (
            "iterations",
            (rep.iterations + run.iterations_before).to_string(),
        ),
        ("factorizations", rep.factorizations.to_string()),
        ("converged", rep.converged.to_string()),
        ("grad_max", format!("{:.3e}", rep.grad_max)),
        (
            "negative_eigenvalues",
            rep.negative_eigenvalues
                .map_or(String::new(), |v| v.to_string()),
        ),
        (
            "lowest_eigenvalue",
            sci(rep.lowest_eigenvalues.first().copied(), 4),
        ),
        ("total_energy", format!("{:.10e}", rep.total_energy)),
        ("flat_energy", format!("{:.10e}", run.flat_energy)),
        ("max_rms", format!("{:.4e}", pat.max_rms)),
        ("max_rms_radius", format!("{:.3}", pat.max_rms_radius)),
        ("extent_amplitude", format!("{:.3}", pat.extent_amplitude)),
        ("extent_stress", fixed(pat.extent_stress, 3)),
        ("extent_tft", format!("{:.3}", pat.extent_theory)),
        ("seconds_relax", format!("{:.1}", rep.seconds[0])),
        ("seconds_check", format!("{:.1}", rep.seconds[1])),
        ("method", rep.method.name().to_string()),
        ("hessian_products", rep.products.to_string()),
        ("check_method", rep.check_method.to_string()),
        ("pencil_lowest", sci(rep.pencil_lowest.map(|p| p.0), 4)),
        ("pencil_residual", sci(rep.pencil_lowest.map(|p| p.1), 2)),
    ];
    const DEFECT_COLUMNS: [&str; 13] = [
        "regime",
        "zone_inner",
        "zone_outer",
        "zone_rings",
        "m_min",
        "m_max",
        "m_zone_inner",
        "m_zone_outer",
        "m_substrate_inner",
        "m_substrate_outer",
        "tracking",
        "terminations",
        "constant_fraction",
    ];
    let defect_values = match run.defects {
        Some(d) => [
            d.regime.name().to_string(),
            format!("{:.3}", d.zone.0),
            format!("{:.3}", d.zone.1),
            d.rings.to_string(),
            d.m_range.0.to_string(),
            d.m_range.1.to_string(),
            d.m_ends.0.to_string(),
            d.m_ends.1.to_string(),
            format!("{:.2}", d.m_substrate.0),
            format!("{:.2}", d.m_substrate.1),
            format!("{:.4}", d.tracking),
            d.terminations.to_string(),
            format!("{:.3}", d.constant_fraction),
        ],
        None => Default::default(),
    };
    fields.extend(DEFECT_COLUMNS.into_iter().zip(defect_values));
    let lambda_bar = substrate_wavelength(s.bending, s.substrate);
    let l = l_par_summary(pat, lambda_bar);
    fields.extend([
        ("lambda_bar", format!("{lambda_bar:.4}")),
        ("two_peak_rings", l.rings.to_string()),
        ("l_par_median", fixed(l.median, 4)),
        (
            "l_par_over_lambda_bar_median",
            fixed(l.over_lambda_bar_median, 4),
        ),
        ("l_par_over_lambda_median", fixed(l.over_lambda_median, 4)),
    ]);
    fields
}

/// `summary.csv` of `run`: the columns of [`summary_fields`] on one line,
/// their values on the next.
pub fn summary_csv(run: &RelaxedRun) -> String {
    let fields = summary_fields(run);
    let names: Vec<&str> = fields.iter().map(|f| f.0).collect();
    let values: Vec<&str> = fields.iter().map(|f| f.1.as_str()).collect();
    csv_text(&names.join(","), [values.join(",")])
}

/// `v` with `prec` decimals, empty for `None`.
fn fixed(v: Option<f64>, prec: usize) -> String {
    v.map_or(String::new(), |v| format!("{v:.prec$}"))
}

//! The CSV text of `dsm lame` runs (`dsm::scenes::lame::report`) against
//! hand-built reports: every expected line is written out by hand from the
//! documented formats (`{:.4}` fixed, `{:.4e}` Rust exponent), with the
//! substrate wavelength `λ̄ = 2π(B/K)^{1/4} = 2π` for `B = K = 1`
//! (eq. 4.25) and `l_∥ = 2πr/(k₂ − k₁)`, `l_∥/λ = (k₁ + k₂)/(2(k₂ − k₁))`
//! (eq. 4.38) worked out by hand.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use dsm::scenes::lame::buckling::{BucklingReport, ModeShape, Scaling};
use dsm::scenes::lame::defects::{DefectReport, Regime};
use dsm::scenes::lame::pattern::{RingSpectrum, WrinklePattern};
use dsm::scenes::lame::relax::{Perturbation, RelaxMethod, RelaxReport};
use dsm::scenes::lame::report::{
    buckling_row, fitted_prefactor, l_par_summary, m_of_r_csv, median, parse_summary, parse_time,
    prefactor_of, read_runs, summary_csv, summary_fields, table_csv, wrinkles_csv, RelaxedRun,
    RunFilter, TableRun, BUCKLING_HEADER, M_OF_R_HEADER, WRINKLES_HEADER,
};
use dsm::scenes::lame::spectrum::TwoPeaks;
use dsm::scenes::lame::table4_4;
use dsm::scenes::lame::LameScene;

/// `R_in = 10`, `R_out = 30`, `B = K = 1` (so `λ̄ = 2π`), `Y = 100`,
/// `γ_in = 4`, `γ_out = 1`, `ν = 0.3`.
fn scene() -> LameScene {
    LameScene {
        r_in: 10.0,
        r_out: 30.0,
        bending: 1.0,
        stretching: 100.0,
        gamma_in: 4.0,
        gamma_out: 1.0,
        substrate: 1.0,
        poisson: 0.3,
        ..LameScene::default()
    }
}

fn ring(
    radius: f64,
    m: usize,
    amplitude: f64,
    rms: f64,
    peaks: Option<(usize, usize)>,
) -> RingSpectrum {
    RingSpectrum {
        radius,
        wrinkle_number: m,
        amplitude,
        rms,
        two_peaks: peaks.map(|(k1, k2)| TwoPeaks {
            k1,
            k2,
            ratio: 0.8,
            l_par_over_lambda: (k1 + k2) as f64 / (2.0 * (k2 - k1) as f64),
        }),
        spectrum: Vec::new(),
        profile: Vec::new(),
    }
}

/// Rings at r = 15 (two peaks 10, 14: l_∥ = 2π·15/4 = 23.5619, l_∥/λ = 3)
/// and r = 20 (one peak, then peaks 8, 12 in `two_ring_pattern`).
fn pattern(second_peaks: Option<(usize, usize)>) -> WrinklePattern {
    WrinklePattern {
        rings: vec![
            ring(15.0, 12, 0.0123, 0.00456, Some((10, 14))),
            ring(20.0, 9, 0.001, 0.002, second_peaks),
        ],
        max_rms: 0.00456,
        max_rms_radius: 15.0,
        extent_amplitude: 20.0,
        extent_stress: None,
        extent_theory: 25.5,
        hoop_stress: Vec::new(),
    }
}

#[test]
fn wrinkles_rows_by_hand() {
    let text = wrinkles_csv(&scene(), &pattern(None));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], WRINKLES_HEADER);
    assert_eq!(WRINKLES_HEADER.split(',').count(), 13);
    // m_substrate = 2π r / λ̄ = r
    assert_eq!(
        lines[1],
        "15.0000,1.5000,12,1.2300e-2,4.5600e-3,10,14,3.0000,23.5619,15.00,20.000,,25.500"
    );
    assert_eq!(
        lines[2],
        "20.0000,2.0000,9,1.0000e-3,2.0000e-3,,,,,20.00,20.000,,25.500"
    );
    assert_eq!(lines.len(), 3);
    assert!(text.ends_with('\n'));
    // L_stress, when found, fills its column on every row
    let mut p = pattern(None);
    p.extent_stress = Some(18.25);
    let text = wrinkles_csv(&scene(), &p);
    assert!(text
        .lines()
        .skip(1)
        .all(|l| l.ends_with(",20.000,18.250,25.500")));
}

#[test]
fn m_of_r_rows_by_hand() {
    let d = defects();
    let text = m_of_r_csv(&d, 2.0 * PI);
    assert_eq!(
        text,
        format!(
            "{M_OF_R_HEADER}\n15.0000,12,11,1.2300e-2,15.000\n20.0000,13,13,5.0000e-4,20.000\n"
        )
    );
}

#[test]
fn median_of_odd_even_and_empty() {
    assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
    assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), Some(2.5));
    assert_eq!(median(vec![7.0]), Some(7.0));
    assert_eq!(median(Vec::new()), None);
}

#[test]
fn l_par_medians_by_hand() {
    // r = 15, k 10/14: l_∥ = 7.5π, l_∥/λ = 3; r = 20, k 8/12: l_∥ = 10π, l_∥/λ = 2.5
    let l = l_par_summary(&pattern(Some((8, 12))), 2.0 * PI);
    assert_eq!(l.rings, 2);
    let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-12 * b;
    assert!(close(l.median, 8.75 * PI), "{l:?}");
    assert!(close(l.over_lambda_bar_median, 4.375), "{l:?}");
    assert!(close(l.over_lambda_median, 2.75), "{l:?}");
    let none = l_par_summary(&pattern(None), 2.0 * PI);
    assert_eq!(none.rings, 1);
    let empty = l_par_summary(
        &WrinklePattern {
            rings: Vec::new(),
            ..pattern(None)
        },
        2.0 * PI,
    );
    assert_eq!((empty.rings, empty.median), (0, None));
}

fn defects() -> DefectReport {
    DefectReport {
        regime: Regime::DefectRich,
        zone: (15.0, 20.0),
        rings: 2,
        m_range: (12, 13),
        m_ends: (12, 13),
        m_substrate: (15.0, 20.0),
        tracking: 0.25,
        terminations: 1,
        constant_fraction: 0.5,
        per_ring: vec![(15.0, 12, 11, 0.0123), (20.0, 13, 13, 0.0005)],
    }
}

fn relax_report() -> RelaxReport {
    RelaxReport {
        method: RelaxMethod::Newton,
        products: 0,
        check_method: "dense",
        x: Vec::new(),
        total_energy: -1.25,
        grad_max: 3.5e-9,
        converged: true,
        iterations: 40,
        factorizations: 52,
        negative_eigenvalues: Some(0),
        lowest_eigenvalues: vec![2.5e-3, 1.0],
        pencil_lowest: None,
        pushes: 0,
        history: Vec::new(),
        seconds: [12.34, 0.56],
    }
}

#[test]
fn summary_by_hand() {
    let (s, rep, pat, d) = (scene(), relax_report(), pattern(Some((8, 12))), defects());
    let run = RelaxedRun {
        scene: &s,
        nodes: 1234,
        perturbation: Perturbation::Uniform,
        report: &rep,
        iterations_before: 10,
        flat_energy: -1.0,
        pattern: &pat,
        defects: Some(&d),
    };
    let text = summary_csv(&run);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2);
    let want = "r_in,r_out,bending,stretching,gamma_in,gamma_out,substrate,poisson,nodes,\
perturbation,iterations,factorizations,converged,grad_max,negative_eigenvalues,lowest_eigenvalue,\
total_energy,flat_energy,max_rms,max_rms_radius,extent_amplitude,extent_stress,extent_tft,\
seconds_relax,seconds_check,method,hessian_products,check_method,pencil_lowest,pencil_residual,\
regime,zone_inner,zone_outer,zone_rings,m_min,m_max,m_zone_inner,m_zone_outer,m_substrate_inner,\
m_substrate_outer,tracking,terminations,constant_fraction,lambda_bar,two_peak_rings,l_par_median,\
l_par_over_lambda_bar_median,l_par_over_lambda_median";
    assert_eq!(lines[0], want);
    // iterations 40 + 10 before; l_∥ median 8.75π = 27.4889, / 2π = 4.375
    let values = "10,30,1,100,4,1,1,0.3,1234,uniform,50,52,true,3.500e-9,0,2.5000e-3,\
-1.2500000000e0,-1.0000000000e0,4.5600e-3,15.000,20.000,,25.500,12.3,0.6,newton,0,dense,,,\
defect-rich,15.000,20.000,2,12,13,12,13,15.00,20.00,0.2500,1,0.500,6.2832,2,27.4889,4.3750,2.7500";
    assert_eq!(lines[1], values);
    // without a classification its 13 columns stay, empty
    let run = RelaxedRun {
        defects: None,
        ..run
    };
    let f = summary_fields(&run);
    assert_eq!(f.len(), 48);
    let regime = f.iter().position(|c| c.0 == "regime").unwrap();
    assert!(f[regime..regime + 13].iter().all(|c| c.1.is_empty()));
    assert_eq!(f[regime + 13], ("lambda_bar", "6.2832".to_string()));
}

fn buckling_report(found: bool) -> BucklingReport {
    BucklingReport {
        nodes: 321,
        dofs: 300,
        scaling: Scaling::Inner,
        critical_load_factor: found.then_some(1.5),
        critical_tensions: found.then_some((6.0, 1.0)),
        critical_mode: found.then(|| ModeShape {
            eigenvalue: 0.0,
            wrinkle_number: 17,
            radius: 12.0,
            by_ring: Vec::new(),
        }),
        modes_at_load: Vec::new(),
        history: Vec::new(),
        check_at_critical: None,
        hessian_nnz: 0,
        seconds: [0.0; 3],
        factorizations: 0,
    }
}

#[test]
fn buckling_row_by_hand() {
    assert_eq!(BUCKLING_HEADER.split(',').count(), 13);
    assert_eq!(
        buckling_row(&scene(), &buckling_report(true)),
        "10,30,1,100,4,1,1,321,1.50000000,17,inner,6.00000000,1.00000000"
    );
    assert_eq!(
        buckling_row(&scene(), &buckling_report(false)),
        "10,30,1,100,4,1,1,321,inf,0,inner,inf,inf"
    );
}

#[test]
fn summary_and_time_parsing() {
    let m = parse_summary("a,b,c\n1,,x\nignored\n", "s").unwrap();
    let want: BTreeMap<String, String> = [("a", "1"), ("b", ""), ("c", "x")]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    assert_eq!(m, want);
    let e = parse_summary("a,b\n", "dir/summary.csv").unwrap_err();
    assert!(
        e.message.contains("dir/summary.csv: not a summary"),
        "{}",
        e.message
    );
    // 2048 KiB = 2.0 MiB
    assert_eq!(parse_time("123.4 2048\n"), ("123.4".into(), "2.0".into()));
    assert_eq!(parse_time("7 lots"), ("7".into(), String::new()));
    assert_eq!(parse_time(""), (String::new(), String::new()));
}

fn run_of(row: table4_4::Row, n: f64, regime: &str) -> TableRun {
    TableRun {
        row,
        per_wavelength: n,
        summary: [("regime", regime), ("nodes", "999"), ("method", "lbfgs")]
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
        seconds: "61".into(),
        peak_mb: "2.0".into(),
    }
}

/// Row `tau3.1_t0.1191` (`ρg = 0.00129`): `B_o = 0.00129 · 50²/3.1 =
/// 1.0403` and `ε⁻¹` within 0.1 % of the table's printed 100104; the
/// summary's columns copied where present, empty elsewhere.
#[test]
fn table_rows_against_the_thesis_table() {
    let row = table4_4::find("tau3.1_t0.1191").unwrap();
    let text = table_csv(&[run_of(row, 10.0, "defect-free")]);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2);
    let head: Vec<&str> = lines[0].split(',').collect();
    let cells: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(head.len(), 30);
    assert_eq!(cells.len(), 30);
    let get = |k: &str| cells[head.iter().position(|h| *h == k).unwrap()];
    assert_eq!(get("tau"), "3.1");
    assert_eq!(get("b_o"), "1.0403");
    assert_eq!(get("thickness"), "0.1191");
    assert_eq!(get("rho_g"), "0.00129");
    assert_eq!(get("nodes"), "999");
    assert_eq!(get("regime"), "defect-free");
    assert_eq!(get("per_wavelength"), "10");
    assert_eq!(get("b_o_printed"), "0.96");
    let inv_eps: f64 = get("inv_eps").parse().unwrap();
    assert!((inv_eps / 100104.0 - 1.0).abs() < 1e-3, "{inv_eps}");
    assert_eq!(get("method"), "lbfgs");
    assert_eq!(get("m_min"), "");
    assert_eq!((get("seconds"), get("peak_memory_mb")), ("61", "2.0"));
    assert_eq!(
        table_csv(&[]),
        format!("{}\n", lines[0]),
        "no runs: the header alone"
    );
}

/// `c = B_o (τ − 2)^{3.4}`: between a defect-free run below and a
/// defect-rich run above, the geometric mean of the two; none when they overlap.
#[test]
fn prefactor_between_the_regimes() {
    let low = table4_4::find("tau3.1_t0.1191").unwrap(); // B_o 1.04
    let high = table4_4::find("tau3.1_t0.0236").unwrap(); // B_o 133.3
    let c = |r: &table4_4::Row| r.rho_g * 2500.0 / r.tau * 1.1f64.powf(3.4);
    assert!((prefactor_of(&low) / c(&low) - 1.0).abs() < 1e-12);
    let runs = [
        run_of(low, 10.0, "defect-free"),
        run_of(high, 10.0, "defect-rich"),
    ];
    let want = (c(&low) * c(&high)).sqrt();
    assert!((fitted_prefactor(&runs).unwrap() / want - 1.0).abs() < 1e-12);
    let swapped = [
        run_of(low, 10.0, "defect-rich"),
        run_of(high, 10.0, "defect-free"),
    ];
    assert_eq!(fitted_prefactor(&swapped), None);
    assert_eq!(fitted_prefactor(&runs[..1]), None);
}

/// Directories of relaxed rows: only `<row id>_n<N>` of a Table 4.4 row
/// with a summary count, sorted by τ, then B_o, then N; the filter keeps
/// one N or one row.
#[test]
fn runs_read_from_a_directory() {
    let dir = std::env::temp_dir().join(format!("dsm_lame_runs_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let summary = "nodes,regime\n77,defect-rich\n";
    for (name, with_summary, time) in [
        ("tau3.1_t0.0236_n10", true, Some("12.5 1024")),
        ("tau3.1_t0.1191_n12", true, None),
        ("tau3.1_t0.1191_n10", true, Some("3 512")),
        ("tau3.3_t0.0215_n10", false, None),
        ("nonsense_n10", true, None),
        ("tau9.9_t0.5_n10", true, None),
    ] {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        if with_summary {
            std::fs::write(d.join("summary.csv"), summary).unwrap();
        }
        if let Some(t) = time {
            std::fs::write(d.join("time.txt"), t).unwrap();
        }
    }
    let runs = read_runs(&dir, &RunFilter::default()).unwrap();
    let ids: Vec<(String, f64)> = runs
        .iter()
        .map(|r| (r.row.id(), r.per_wavelength))
        .collect();
    assert_eq!(
        ids,
        [
            ("tau3.1_t0.1191".to_string(), 10.0),
            ("tau3.1_t0.1191".to_string(), 12.0),
            ("tau3.1_t0.0236".to_string(), 10.0)
        ]
    );
    assert_eq!(
        (runs[0].seconds.as_str(), runs[0].peak_mb.as_str()),
        ("3", "0.5")
    );
    assert_eq!(
        (runs[1].seconds.as_str(), runs[1].peak_mb.as_str()),
        ("", "")
    );
    assert_eq!(runs[2].summary["nodes"], "77");
    let ten = RunFilter {
        per_wavelength: Some(10.0),
        ..Default::default()
    };
    assert_eq!(read_runs(&dir, &ten).unwrap().len(), 2);
    let one = RunFilter {
        row: Some("tau3.1_t0.0236"),
        ..Default::default()
    };
    assert_eq!(read_runs(&dir, &one).unwrap().len(), 1);
    std::fs::write(
        dir.join("tau3.1_t0.1191_n10").join("summary.csv"),
        "only a header\n",
    )
    .unwrap();
    assert!(read_runs(&dir, &ten).is_err());
    assert!(read_runs(&dir.join("missing"), &ten).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The perturbation names parse back to their variants; another word is an
/// error naming the choices.
#[test]
fn perturbation_names_parse() {
    for p in [Perturbation::Uniform, Perturbation::Random] {
        assert_eq!(p.name().parse::<Perturbation>().unwrap(), p);
    }
    assert_eq!(Perturbation::Uniform.name(), "uniform");
    let e = "gaussian".parse::<Perturbation>().unwrap_err();
    assert_eq!(
        e.message,
        "perturbation must be random or uniform (got gaussian)"
    );
}

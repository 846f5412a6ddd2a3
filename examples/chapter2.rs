//! Thesis Chapter 2 benchmarks: bending energy of a flat plate under two
//! prescribed modes (Figs. 2.6, 2.7) and a small-deflection cantilever under an
//! end line load and an end twisting couple (Figs. 2.8, 2.9), for the hinge,
//! triangle-averaged and quadratic-fit models on equilateral, regular and
//! irregular meshes.
//!
//! Run: `cargo run --release --example chapter2` from the repository root
//! (add `-- --quick` for a short run into the temporary directory). Writes
//! `docs/chapter2.csv`, `docs/chapter2_cost.csv` and `docs/chapter2_*.png`
//! (cost chart: colour = model, marker = mesh: circle equilateral, triangle
//! regular, cross irregular), and copies the two tables to `src/shell/data/`,
//! where the model recommendation compiles them in. `-- --recommend` prints
//! the model recommendation for the three mesh types from the table compiled
//! into the library (rebuild after regenerating the table).
//!
//! The cases and their references are [`dsm::scenes::chapter2`] (plate modes:
//! the exact Koiter energy of the displaced graph; cantilever: Euler–Bernoulli
//! and Saint-Venant/Kirchhoff with `nu = 0`); `tests/results_drift.rs`
//! recomputes the cheapest rows of the committed table from the same code.

use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

use dsm::mesh::{quality, rectangle_equilateral, rectangle_irregular, rectangle_regular};
use dsm::scenes::chapter2::{plate_case, plate_material, Cantilever, PlateMode, MESH_KINDS};
use dsm::shell::linear::solve_linear_static;
use dsm::shell::{bending_model, shell_model, Bending};
use plotters::prelude::*;

const MESHES: [&str; 3] = ["equilateral", "regular", "irregular"];

#[derive(Clone, Debug)]
struct Row {
    test: &'static str,
    model: &'static str,
    mesh: &'static str,
    n: usize,
    ndof: usize,
    value: f64,
    reference: f64,
    seconds: f64,
}

impl Row {
    fn rel_error(&self) -> f64 {
        (self.value - self.reference) / self.reference
    }
}

/// Wall time (s) of one energy + gradient evaluation (best of `reps`).
fn time_gradient(model: &dsm::Model, x: &[f64], reps: usize) -> f64 {
    let mut g = vec![0.0; model.ndof()];
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            model.energy_gradient(x, &mut g).unwrap();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Wall time (s) of one sparse-Hessian assembly (pattern built beforehand; best of `reps`).
fn time_hessian(model: &dsm::Model, x: &[f64], reps: usize) -> f64 {
    let mut h = dsm::sparse::SparseHessian::new(model.sparse_pattern());
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            model.hessian_sparse(x, &mut h).unwrap();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Cost rows: (model, mesh, n, n_dof, gradient seconds, Hessian seconds).
type CostRow = (&'static str, &'static str, usize, usize, f64, f64);

fn plate_tests(refine: &[usize], rows: &mut Vec<Row>, costs: &mut Vec<CostRow>) {
    let mat = plate_material();
    for kind in MESH_KINDS {
        for &n in refine {
            for mode in PlateMode::ALL {
                let case = plate_case(kind, n, mode).unwrap();
                if mode == PlateMode::BendSin {
                    let q = quality(&case.mesh);
                    eprintln!(
                        "plate {} n={n}: {} nodes, angles {:.1}..{:.1}°",
                        kind.name(),
                        case.mesh.nnode(),
                        q.min_angle,
                        q.max_angle
                    );
                }
                for b in Bending::ALL {
                    let model = bending_model(&case.mesh, mat, b).unwrap();
                    let value = model.energy(&case.x).unwrap();
                    let reps = if n >= 100 && b == Bending::Averaged {
                        1
                    } else {
                        3
                    };
                    let grad_secs = time_gradient(&model, &case.x, reps);
                    // Hessian timing up to 100 elements per edge (keeps the run short)
                    if mode == PlateMode::BendSin && n <= 100 {
                        let hess_secs = time_hessian(&model, &case.x, if n >= 100 { 1 } else { 2 });
                        costs.push((b.name(), kind.name(), n, model.ndof(), grad_secs, hess_secs));
                    }
                    rows.push(Row {
                        test: mode.name(),
                        model: b.name(),
                        mesh: kind.name(),
                        n,
                        ndof: model.ndof(),
                        value,
                        reference: case.reference,
                        seconds: grad_secs,
                    });
                }
            }
        }
    }
}

fn cantilever_tests(refine: &[usize], rows: &mut Vec<Row>) {
    for kind in MESH_KINDS {
        for &n in refine {
            let c = Cantilever::new(kind, n).unwrap();
            let ndof = 3 * c.mesh.nnode();
            for b in Bending::ALL {
                let model = Arc::new(shell_model(&c.mesh, c.material, b).unwrap());
                for (bend, test) in [(true, "cantilever_bend"), (false, "cantilever_twist")] {
                    let problem = c.problem(&model, bend).unwrap();
                    let t0 = Instant::now();
                    let u = solve_linear_static(&problem).unwrap();
                    let seconds = t0.elapsed().as_secs_f64();
                    let (value, reference) = if bend {
                        (c.tip_deflection(&u), c.beam_deflection())
                    } else {
                        (c.tip_twist(&u), c.beam_twist())
                    };
                    rows.push(Row {
                        test,
                        model: b.name(),
                        mesh: kind.name(),
                        n,
                        ndof,
                        value,
                        reference,
                        seconds,
                    });
                }
            }
            eprintln!("cantilever {} n={n}: {ndof} dof done", kind.name());
        }
    }
}

fn write_csv(rows: &[Row], path: &str) {
    let mut s =
        String::from("test,model,mesh,n_long_edge,n_dof,value,reference,rel_error,seconds\n");
    for r in rows {
        writeln!(
            s,
            "{},{},{},{},{},{:.12e},{:.12e},{:.6e},{:.4e}",
            r.test,
            r.model,
            r.mesh,
            r.n,
            r.ndof,
            r.value,
            r.reference,
            r.rel_error(),
            r.seconds
        )
        .unwrap();
    }
    std::fs::write(path, s).unwrap();
}

const COLORS: [RGBColor; 3] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 120, 200),
    RGBColor(20, 150, 60),
];

fn plot_refinement(rows: &[Row], test: &str, path: &str) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (1500, 450)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 3));
    for (panel, mesh) in panels.iter().zip(MESHES) {
        let sel: Vec<&Row> = rows
            .iter()
            .filter(|r| r.test == test && r.mesh == mesh)
            .collect();
        let nmax = sel.iter().map(|r| r.n).max().unwrap_or(10) as f64;
        let nmin = sel.iter().map(|r| r.n).min().unwrap_or(10) as f64;
        let emin = sel
            .iter()
            .map(|r| r.rel_error().abs())
            .fold(f64::INFINITY, f64::min)
            .max(1e-8);
        let emax = sel
            .iter()
            .map(|r| r.rel_error().abs())
            .fold(0.0, f64::max)
            .max(emin * 10.0);
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{test}: {mesh}"), ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (nmin * 0.8..nmax * 1.25).log_scale(),
                (emin * 0.5..emax * 2.0).log_scale(),
            )?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_labels(6)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_desc("elements on the long edge")
            .y_desc("|relative error|")
            .draw()?;
        for (b, color) in Bending::ALL.iter().zip(COLORS) {
            let pts: Vec<(f64, f64)> = sel
                .iter()
                .filter(|r| r.model == b.name())
                .map(|r| (r.n as f64, r.rel_error().abs().max(1e-8)))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
                .label(b.name())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn plot_cost(rows: &[Row], path: &str) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (1100, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    for (panel, test) in panels.iter().zip(["bend_sin", "bend_sincos"]) {
        let sel: Vec<&Row> = rows.iter().filter(|r| r.test == test).collect();
        let smin = sel
            .iter()
            .map(|r| r.seconds)
            .fold(f64::INFINITY, f64::min)
            .max(1e-7);
        let smax = sel
            .iter()
            .map(|r| r.seconds)
            .fold(0.0, f64::max)
            .max(smin * 10.0);
        let emin = sel
            .iter()
            .map(|r| r.rel_error().abs())
            .fold(f64::INFINITY, f64::min)
            .max(1e-8);
        let emax = sel
            .iter()
            .map(|r| r.rel_error().abs())
            .fold(0.0, f64::max)
            .max(emin * 10.0);
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{test}: error vs cost"), ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (smin * 0.5..smax * 2.0).log_scale(),
                (emin * 0.5..emax * 2.0).log_scale(),
            )?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_desc("seconds per energy+gradient")
            .y_desc("|relative error|")
            .draw()?;
        for (b, color) in Bending::ALL.iter().zip(COLORS) {
            for (mi, mesh) in MESHES.iter().enumerate() {
                let pts: Vec<(f64, f64)> = sel
                    .iter()
                    .filter(|r| r.model == b.name() && r.mesh == *mesh)
                    .map(|r| (r.seconds.max(1e-7), r.rel_error().abs().max(1e-8)))
                    .collect();
                let style = color.stroke_width(if mi == 0 { 3 } else { 1 });
                let s = chart.draw_series(LineSeries::new(pts.clone(), style))?;
                if mi == 0 {
                    s.label(b.name())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
                }
                match mi {
                    0 => {
                        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?
                    }
                    1 => chart.draw_series(
                        pts.iter()
                            .map(|&p| TriangleMarker::new(p, 5, color.filled())),
                    )?,
                    _ => chart.draw_series(
                        pts.iter().map(|&p| Cross::new(p, 4, color.stroke_width(2))),
                    )?,
                };
            }
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn main() {
    if std::env::args().any(|a| a == "--recommend") {
        print_recommendations();
        return;
    }
    let quick = std::env::args().any(|a| a == "--quick");
    let plate_refine: &[usize] = if quick {
        &[10, 20, 40]
    } else {
        &[10, 20, 50, 100, 200]
    };
    let cant_refine: &[usize] = if quick {
        &[50, 100]
    } else {
        &[50, 100, 150, 200]
    };
    let t0 = Instant::now();
    let mut rows = Vec::new();
    let mut costs = Vec::new();
    plate_tests(plate_refine, &mut rows, &mut costs);
    cantilever_tests(cant_refine, &mut rows);
    let dir = if quick {
        std::env::temp_dir()
    } else {
        std::path::PathBuf::from("docs")
    };
    std::fs::create_dir_all(&dir).unwrap();
    let p = |name: &str| dir.join(name).to_string_lossy().into_owned();
    write_csv(&rows, &p("chapter2.csv"));
    let mut c = String::from("model,mesh,n_long_edge,n_dof,gradient_seconds,hessian_seconds\n");
    for (m, k, n, d, g, h) in &costs {
        writeln!(c, "{m},{k},{n},{d},{g:.4e},{h:.4e}").unwrap();
    }
    std::fs::write(p("chapter2_cost.csv"), c).unwrap();
    for test in [
        "bend_sin",
        "bend_sincos",
        "cantilever_bend",
        "cantilever_twist",
    ] {
        plot_refinement(&rows, test, &p(&format!("chapter2_{test}.png"))).unwrap();
    }
    plot_cost(&rows, &p("chapter2_cost.png")).unwrap();
    if !quick {
        // the recommendation's compiled-in copies (dsm::shell::recommend)
        for name in ["chapter2.csv", "chapter2_cost.csv"] {
            std::fs::copy(p(name), format!("src/shell/data/{name}")).unwrap();
        }
    }
    println!(
        "{:<17} {:<9} {:<12} {:>5} {:>8} {:>12} {:>10}",
        "test", "model", "mesh", "n", "n_dof", "rel_error", "seconds"
    );
    for r in &rows {
        println!(
            "{:<17} {:<9} {:<12} {:>5} {:>8} {:>12.3e} {:>10.3e}",
            r.test,
            r.model,
            r.mesh,
            r.n,
            r.ndof,
            r.rel_error(),
            r.seconds
        );
    }
    println!(
        "wrote {} in {:.1} s",
        p("chapter2.csv"),
        t0.elapsed().as_secs_f64()
    );
}

/// "Model no more than a scene needs" for the three mesh types at 50 elements
/// per wavelength (uses the table compiled into the library, i.e. the
/// `docs/chapter2*.csv` present at build time).
fn print_recommendations() {
    use dsm::shell::recommend::recommend;
    let meshes = [
        ("equilateral", rectangle_equilateral(40, 46, 1.0)),
        ("regular", rectangle_regular(40, 40, 40.0, 40.0)),
        ("irregular", rectangle_irregular(40, 40, 40.0, 40.0, 0.3, 7)),
    ];
    println!("recommendation at 50 elements per wavelength:");
    for target in [0.05, 0.005] {
        for (name, mesh) in &meshes {
            let r = recommend(mesh, target, 50.0).unwrap();
            println!(
                "  target {target:<6} {name:<12} -> {:<9} expected error {:.2e}, cost {:.2e} s/dof, meets target: {} (min angle {:.1}°, valence-6 {:.0} %)",
                r.model.name(),
                r.expected_error,
                r.cost_per_dof,
                r.meets_target,
                r.quality.min_angle,
                100.0 * r.quality.valence6_fraction()
            );
        }
    }
}

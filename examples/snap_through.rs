//! Snap-through of a spherical cap (thesis §3.3, Table 3.1, Figs. 3.6–3.9).
//!
//! A cap of sphere radius R = 151, E = 71000, ν = −0.3, half-angle α, thickness
//! t from λ_d = [12(1 − ν²)]^{1/4} √(R/t) α (eq. 3.40); Koiter membrane + hinge
//! bending on a near-equilateral circular-outline mesh. Edge nodes keep
//! u_z = 0 (free to rotate and slide radially), the apex keeps u_x = u_y = 0;
//! one edge node on the +x axis also keeps u_y = 0, which only removes the
//! rigid rotation about z (no torque about z acts in this problem).
//!
//! Steps (§3.3.3): a spherical indenter (K = 10000, r0 = 0.1 R sin α) pushes
//! the apex down to twice the cap height, recording force vs displacement;
//! the indenter is removed and the shell minimised; the cap is bistable when
//! it stays inverted (apex below the base plane). For bistable caps, the MEP
//! between the natural and the inverted state is computed with NEB and with
//! the string method, starting from the probing (indentation) states, and
//! the climbing image is checked for exactly one negative Hessian eigenvalue.
//! Images move by Hessian-preconditioned Newton steps (`--path-optimizer
//! newton`, default; `lbfgs` and `fire` are the force-based alternatives).
//! The probing band is axisymmetric; it is pushed along the extra unstable
//! (symmetry-breaking) modes of its top image before relaxing, and again
//! after a relaxation that ends on a higher-order saddle.
//!
//! `cargo run --release --example snap_through` runs α = 0.2, λ_d = 5 end to end.
//! `-- --scan` runs all 8 caps of Table 3.1, prints CSV to stdout and writes
//! PNG plots to `--out` (default `docs`) and VTK files to `--vtk-dir`.
//! `-- --convergence` runs α = 0.2, λ_d = 5 at several mesh resolutions.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use clap::Parser;
use dsm::mesh::{spherical_cap_circular, TriMesh};
use dsm::path::{
    neb, order, saddle, spline::reparametrise_equal_arc, string, PathOptimizer, PathResult,
};
use dsm::problem::{Indenter, Problem};
use dsm::shell::{shell_model, Bending, Koiter};
use dsm::solve::{newton, MinResult, Objective, StopCriteria};
use dsm::Result;
use plotters::prelude::*;

const R: f64 = 151.0;
const YOUNG: f64 = 71000.0;
const NU: f64 = -0.3;
const K_INDENT: f64 = 10000.0;

#[derive(Parser, Debug)]
#[command(about = "Spherical-cap snap-through (thesis §3.3)")]
struct Args {
    /// Run all 8 caps of Table 3.1 and print CSV.
    #[arg(long)]
    scan: bool,
    /// Mesh-convergence check for α = 0.2, λ_d = 5.
    #[arg(long)]
    convergence: bool,
    /// NEB and string with each path optimizer (newton, lbfgs, fire) on the
    /// single-run cap: iterations, seconds and barriers as CSV.
    #[arg(long)]
    compare_optimizers: bool,
    /// Rings of nodes around the apex (element size R α / rings).
    #[arg(long, default_value_t = 14)]
    rings: usize,
    /// Indentation steps to twice the cap height.
    #[arg(long, default_value_t = 40)]
    steps: usize,
    /// Intervals of the band/string (images − 1).
    #[arg(long, default_value_t = 12)]
    images: usize,
    /// Single run: half-opening angle α (radians).
    #[arg(long, default_value_t = 0.2)]
    alpha: f64,
    /// Single run: λ_d (eq. 3.40).
    #[arg(long, default_value_t = 5.0)]
    lambda: f64,
    /// Use the thicknesses printed in Table 3.1 instead of eq. 3.40 (they differ for α = 0.6).
    #[arg(long)]
    table_t: bool,
    /// Directory for PNG plots.
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    /// How NEB and string images move: `newton` (Hessian-preconditioned),
    /// `lbfgs` (force L-BFGS) or `fire`.
    #[arg(long, default_value = "newton")]
    path_optimizer: String,
    /// Disable the divergence guard of NEB and string (for comparisons).
    #[arg(long)]
    no_rollback: bool,
    /// Directory for VTK files.
    #[arg(long, default_value = "target/snap_through")]
    vtk_dir: PathBuf,
}

/// Thickness from eq. 3.40: t = R α² √(12 (1 − ν²)) / λ_d².
fn thickness(alpha: f64, lambda: f64) -> f64 {
    R * alpha * alpha * (12.0 * (1.0 - NU * NU)).sqrt() / (lambda * lambda)
}

struct Cap {
    alpha: f64,
    lambda: f64,
    t: f64,
    height: f64,
    mesh: TriMesh,
    apex: usize,
    problem: Problem,
}

/// Thickness printed in Table 3.1 (for α = 0.6 it is ≈ 0.35 × eq. 3.40).
fn table_thickness(alpha: f64, lambda: f64) -> Option<f64> {
    let rows = [
        (0.2, 4.0, 1.2475),
        (0.2, 4.5, 0.9857),
        (0.2, 5.0, 0.7984),
        (0.2, 6.0, 0.5544),
        (0.6, 4.0, 3.9504),
        (0.6, 4.5, 3.1213),
        (0.6, 5.0, 2.5283),
        (0.6, 6.0, 1.7557),
    ];
    rows.iter()
        .find(|r| r.0 == alpha && r.1 == lambda)
        .map(|r| r.2)
}

fn build_cap(alpha: f64, lambda: f64, rings: usize, table_t: bool) -> Result<Cap> {
    let t = if table_t {
        table_thickness(alpha, lambda)
            .ok_or_else(|| dsm::DsmError::invalid("no Table 3.1 row for this (α, λ_d)"))?
    } else {
        thickness(alpha, lambda)
    };
    let (mesh, boundary) = spherical_cap_circular(rings, R, alpha);
    let model = shell_model(&mesh, Koiter::new(YOUNG, NU, t)?, Bending::Hinge)?;
    let mut problem = Problem::new(Arc::new(model), mesh.coordinates())?;
    problem.fix_components(&boundary, &[2])?;
    let apex = 0; // spherical_cap_circular puts the apex first
    problem.fix_components(&[apex], &[0, 1])?;
    let xaxis = *boundary
        .iter()
        .max_by(|&&a, &&b| mesh.points[a][0].total_cmp(&mesh.points[b][0]))
        .unwrap();
    problem.fix_dof(xaxis, 1)?;
    let height = R * (1.0 - alpha.cos());
    Ok(Cap {
        alpha,
        lambda,
        t,
        height,
        mesh,
        apex,
        problem,
    })
}

/// Force scale for stopping: E t h² / R (a membrane force of a strain h/R on one element).
fn gtol(cap: &Cap) -> f64 {
    let h = R * cap.alpha / 14.0;
    1e-8 * YOUNG * cap.t * h
}

fn minimise(p: &Problem, y0: &[f64], tol: f64, max_step: f64) -> Result<MinResult> {
    let opt = newton::NewtonOptions {
        max_step,
        stop: StopCriteria {
            grad_max: tol,
            max_iterations: 400,
            ..Default::default()
        },
        ..Default::default()
    };
    newton::minimize(p, y0, &opt)
}

struct Sample {
    travel: f64,
    apex_z: f64,
    force: f64,
    energy: f64,
    y: Vec<f64>,
}

fn apex_z(cap: &Cap, y: &[f64]) -> Result<f64> {
    Ok(cap.problem.expand(y)?[3 * cap.apex + 2])
}

/// Indents to twice the cap height; returns the samples (force = downward force on the shell).
fn indent(cap: &mut Cap, steps: usize) -> Result<Vec<Sample>> {
    let r0 = 0.1 * R * cap.alpha.sin();
    let z0 = cap.height + r0;
    cap.problem
        .set_indenter(Some(Indenter::new([0.0, 0.0, z0], r0, K_INDENT)?));
    let mut y = cap.problem.reference_free();
    let tol = gtol(cap);
    let mut out = vec![Sample {
        travel: 0.0,
        apex_z: cap.height,
        force: 0.0,
        energy: 0.0,
        y: y.clone(),
    }];
    for s in 1..=steps {
        let travel = 2.0 * cap.height * s as f64 / steps as f64;
        cap.problem
            .indenter_mut()
            .unwrap()
            .move_to([0.0, 0.0, z0 - travel]);
        let r = minimise(&cap.problem, &y, tol, cap.height / 10.0)?;
        if !r.converged() {
            eprintln!(
                "  indentation step {s}: {:?} (|g|max {:.2e})",
                r.reason,
                r.grad_max()
            );
        }
        y = r.x;
        out.push(Sample {
            travel,
            apex_z: apex_z(cap, &y)?,
            force: -cap.problem.indenter_force(&y)?[2],
            energy: cap.problem.elastic_energy(&y)?,
            y: y.clone(),
        });
    }
    cap.problem.set_indenter(None);
    Ok(out)
}

struct Outcome {
    bistable: bool,
    max_force: f64,
    samples: Vec<Sample>,
    neb: Option<PathResult>,
    string: Option<PathResult>,
    ts_negative: Option<usize>,
    inverted: Option<Vec<f64>>,
    seconds: f64,
    /// Wall-clock seconds of the NEB and of the string relaxation.
    path_seconds: (f64, f64),
}

fn optimizer_for(cap: &Cap, name: &str) -> Result<PathOptimizer> {
    Ok(match name {
        "newton" => PathOptimizer::Newton { max_step: cap.t },
        "lbfgs" => PathOptimizer::Lbfgs {
            memory: 20,
            max_step: 0.05 * cap.t,
        },
        "fire" => PathOptimizer::Fire(dsm::solve::fire::FireOptions {
            dt: 0.002,
            dt_max: 0.02,
            max_step: 0.01 * cap.t,
            ..Default::default()
        }),
        other => {
            return Err(dsm::DsmError::invalid(format!(
                "--path-optimizer must be newton, lbfgs or fire (got {other:?})"
            )))
        }
    })
}

fn run_cap(cap: &mut Cap, args: &Args) -> Result<Outcome> {
    let start = Instant::now();
    let samples = indent(cap, args.steps)?;
    let max_force = samples.iter().map(|s| s.force).fold(0.0, f64::max);
    let last = samples.last().unwrap().y.clone();
    let released = minimise(&cap.problem, &last, gtol(cap), cap.height / 10.0)?;
    let z = apex_z(cap, &released.x)?;
    let bistable = z < 0.0;
    eprintln!(
        "α = {}, λ_d = {}: t = {:.4}, h = {:.3}, max force {:.4e}, released apex z = {:.4} ({}; {:?})",
        cap.alpha, cap.lambda, cap.t, cap.height, max_force, z,
        if bistable { "inverted: bistable" } else { "natural: monostable" }, released.reason
    );
    let mut out = Outcome {
        bistable,
        max_force,
        samples,
        neb: None,
        string: None,
        ts_negative: None,
        inverted: None,
        seconds: 0.0,
        path_seconds: (0.0, 0.0),
    };
    if bistable {
        let natural = cap.problem.reference_free();
        let inverted = released.x.clone();
        // initial band: natural, the probing states, inverted; equal arc length
        let mut band: Vec<Vec<f64>> = vec![natural.clone()];
        // probing states while the indenter still pushes (before the snap)
        band.extend(
            out.samples
                .iter()
                .skip(1)
                .take_while(|s| s.force > 0.0)
                .map(|s| s.y.clone()),
        );
        band.push(inverted.clone());
        reparametrise_equal_arc(&mut band)?;
        let mut band = resample(&band, args.images)?;
        break_symmetry(cap, &mut band);
        push_off_higher_saddle(cap, "initial band", &mut band)?;
        let tol = 20.0 * gtol(cap);
        // Newton steps cost a Hessian and a factorisation per image but converge
        // in hundreds instead of tens of thousands of iterations
        let newton = args.path_optimizer == "newton";
        let max_iterations = if newton { 3_000 } else { 30_000 };
        let rollback = if args.no_rollback {
            dsm::path::RollbackOptions::disabled()
        } else {
            dsm::path::RollbackOptions {
                patience: if newton { 300 } else { usize::MAX },
                ..Default::default()
            }
        };
        let nopt = neb::NebOptions {
            spring: spring_for(cap, &band),
            tol,
            climb_threshold: 20.0 * tol,
            optimizer: optimizer_for(cap, &args.path_optimizer)?,
            max_iterations,
            rollback,
            ..Default::default()
        };
        let t_neb = Instant::now();
        let nr = relax_off_higher_saddles(cap, "NEB", band.clone(), |b| {
            neb::run(&cap.problem, b, &nopt)
        })?;
        let sopt = string::StringOptions {
            tol,
            optimizer: optimizer_for(cap, &args.path_optimizer)?,
            max_iterations,
            rollback,
            ..Default::default()
        };
        let t_string = Instant::now();
        let sr =
            relax_off_higher_saddles(cap, "string", band, |b| string::run(&cap.problem, b, &sopt))?;
        out.path_seconds = (
            (t_string - t_neb).as_secs_f64(),
            t_string.elapsed().as_secs_f64(),
        );
        let ts = if nr.converged { &nr } else { &sr };
        let sc = saddle::check(&cap.problem, &ts.images[ts.ts_index], &saddle_options())?;
        eprintln!(
            "  climbing image: {} negative eigenvalue(s), lowest {:?}",
            sc.negative,
            &sc.lowest[..3.min(sc.lowest.len())]
        );
        out.ts_negative = Some(sc.negative);
        out.neb = Some(nr);
        out.string = Some(sr);
        out.inverted = Some(inverted);
    }
    out.seconds = start.elapsed().as_secs_f64();
    Ok(out)
}

/// Relaxes `band` with `run`; while the top image is a saddle with more than
/// one negative Hessian eigenvalue, moves the band along the extra unstable
/// modes (amplitude one shell thickness at mid-path) and relaxes again
/// (`dsm::path::order::relax_to_first_order`, at most 3 pushes).
fn relax_off_higher_saddles(
    cap: &Cap,
    what: &str,
    band: Vec<Vec<f64>>,
    run: impl Fn(Vec<Vec<f64>>) -> Result<PathResult>,
) -> Result<PathResult> {
    let opt = order::PushOptions {
        saddle: saddle_options(),
        ..order::PushOptions::new(cap.t)
    };
    let mut round = 0;
    let (r, pushes) = order::relax_to_first_order(&cap.problem, band, &opt, |b| {
        let r = run(b)?;
        eprintln!(
            "  {what} (round {round}): barrier {:.6e}, {} iterations, {} rollbacks, converged {}",
            r.barrier, r.iterations, r.rollbacks, r.converged
        );
        round += 1;
        Ok(r)
    })?;
    if pushes > 0 {
        eprintln!("  {what}: pushed off a higher-order saddle {pushes} time(s)");
    }
    Ok(r)
}

/// Moves `band` along the extra unstable modes at its highest image
/// (amplitude one shell thickness at mid-path); false when there are none.
/// On a relaxed band these are the symmetry-breaking modes of a higher-order
/// saddle; on the unrelaxed probing band (not a stationary point) they are a
/// heuristic choice of symmetry-breaking directions, better aimed than the
/// fixed cos θ / cos 2θ bump of `break_symmetry`.
fn push_off_higher_saddle(cap: &Cap, what: &str, band: &mut [Vec<f64>]) -> Result<bool> {
    let mut g = vec![0.0; cap.problem.dim()];
    let e: Vec<f64> = band
        .iter()
        .map(|im| cap.problem.value_gradient(im, &mut g))
        .collect::<Result<_>>()?;
    let top = (1..band.len() - 1)
        .max_by(|&a, &b| e[a].total_cmp(&e[b]))
        .unwrap_or(1);
    let extra = order::extra_unstable_modes(&cap.problem, band, top, 6, &saddle_options())?;
    if extra.is_empty() {
        return Ok(false);
    }
    eprintln!(
        "  {what}: image {top} has {} extra unstable mode(s) (eigenvalues {:?}): displacing the band",
        extra.len(),
        extra.iter().map(|m| m.value).collect::<Vec<_>>()
    );
    order::displace_band(band, &extra, cap.t)?;
    Ok(true)
}

fn saddle_options() -> saddle::SaddleOptions {
    saddle::SaddleOptions {
        dense_limit: 6000,
        ..Default::default()
    }
}

/// Adds a small non-axisymmetric z perturbation (cos θ and cos 2θ shapes,
/// amplitude 0.2 t, vanishing at the edge and at the end images): a symmetric
/// band stays symmetric and can converge to an axisymmetric higher-order saddle.
fn break_symmetry(cap: &Cap, band: &mut [Vec<f64>]) {
    let m = band.len() - 1;
    let a = R * cap.alpha.sin();
    let free = cap.problem.free_dofs().to_vec();
    for (k, im) in band.iter_mut().enumerate().take(m).skip(1) {
        let w = (std::f64::consts::PI * k as f64 / m as f64).sin();
        for (j, &i) in free.iter().enumerate() {
            if i % 3 == 2 {
                let (x, y) = (cap.mesh.points[i / 3][0] / a, cap.mesh.points[i / 3][1] / a);
                im[j] += 0.2 * cap.t * w * (x + x * x - y * y) * (1.0 - x * x - y * y);
            }
        }
    }
}

/// `m + 1` images at equal arc length along the spline through `band`.
fn resample(band: &[Vec<f64>], m: usize) -> Result<Vec<Vec<f64>>> {
    // densify by linear interpolation of the (already spline-spaced) band, then respace
    let n = band.len() - 1;
    let mut out: Vec<Vec<f64>> = (0..=m)
        .map(|i| {
            let u = i as f64 * n as f64 / m as f64;
            let k = (u.floor() as usize).min(n - 1);
            let f = u - k as f64;
            band[k]
                .iter()
                .zip(&band[k + 1])
                .map(|(a, b)| (1.0 - f) * a + f * b)
                .collect()
        })
        .collect();
    reparametrise_equal_arc(&mut out)?;
    Ok(out)
}

/// Spring constant: comparable to the largest gradient along the band divided by the spacing.
fn spring_for(cap: &Cap, band: &[Vec<f64>]) -> f64 {
    let d: f64 = band[1]
        .iter()
        .zip(&band[0])
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    let mut g = vec![0.0; cap.problem.dim()];
    let gmax = band
        .iter()
        .map(|im| {
            cap.problem.value_gradient(im, &mut g).unwrap_or(0.0);
            g.iter().map(|v| v * v).sum::<f64>().sqrt()
        })
        .fold(0.0, f64::max);
    (gmax / d).max(1e-12)
}

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if args.images < 2 || args.steps < 1 || args.rings < 2 {
        return Err(format!(
            "need --images >= 2, --steps >= 1 and --rings >= 2 (got {}, {}, {})",
            args.images, args.steps, args.rings
        )
        .into());
    }
    if !["newton", "lbfgs", "fire"].contains(&args.path_optimizer.as_str()) {
        return Err(format!(
            "--path-optimizer must be newton, lbfgs or fire (got {:?})",
            args.path_optimizer
        )
        .into());
    }
    if args.convergence {
        return convergence(&args);
    }
    if args.compare_optimizers {
        return compare_optimizers(&args);
    }
    std::fs::create_dir_all(&args.out)?;
    std::fs::create_dir_all(&args.vtk_dir)?;
    let cases: Vec<(f64, f64)> = if args.scan {
        [0.2, 0.6]
            .iter()
            .flat_map(|&a| [4.0, 4.5, 5.0, 6.0].map(|l| (a, l)))
            .collect()
    } else {
        vec![(args.alpha, args.lambda)]
    };
    println!("alpha,lambda_d,regime,max_indent_force,barrier,neb_barrier,string_barrier,ts_negative_eigenvalues,seconds");
    let mut results = Vec::new();
    for &(alpha, lambda) in &cases {
        let mut cap = build_cap(alpha, lambda, args.rings, args.table_t)?;
        let o = run_cap(&mut cap, &args)?;
        let (b, nb, sb, neg) = match (&o.neb, &o.string, o.ts_negative) {
            (Some(n), Some(s), Some(k)) => {
                // a field stays empty when its method did not converge
                let f = |p: &PathResult| {
                    if p.converged {
                        format!("{:.6e}", p.barrier)
                    } else {
                        String::new()
                    }
                };
                let best = [n, s]
                    .iter()
                    .filter(|p| p.converged)
                    .map(|p| p.barrier)
                    .fold(f64::NAN, f64::min);
                (
                    if best.is_nan() {
                        String::new()
                    } else {
                        format!("{best:.6e}")
                    },
                    f(n),
                    f(s),
                    k.to_string(),
                )
            }
            _ => Default::default(),
        };
        println!(
            "{alpha},{lambda},{},{:.6e},{b},{nb},{sb},{neg},{:.2}",
            if o.bistable { "bistable" } else { "monostable" },
            o.max_force,
            o.seconds
        );
        if let (Some(nr), Some(sr)) = (&o.neb, &o.string) {
            // transition state from a converged method (NEB first)
            let n = if nr.converged { nr } else { sr };
            let tag = format!("a{alpha}_l{lambda}");
            write_vtu(
                &args.vtk_dir.join(format!("snap_{tag}_natural.vtu")),
                &cap,
                &cap.problem.reference_free(),
            )?;
            write_vtu(
                &args.vtk_dir.join(format!("snap_{tag}_transition.vtu")),
                &cap,
                &n.images[n.ts_index],
            )?;
            write_vtu(
                &args.vtk_dir.join(format!("snap_{tag}_inverted.vtu")),
                &cap,
                o.inverted.as_ref().unwrap(),
            )?;
            if alpha == 0.2 && lambda == 5.0 {
                plot_energy_apex(&args.out.join("snap_fig3_8.png"), &cap, &o)?;
                let states = [
                    ("A: natural", cap.problem.reference_free()),
                    ("B: transition", n.images[n.ts_index].clone()),
                    ("C: inverted", o.inverted.clone().unwrap()),
                ];
                plot_states(&args.out.join("snap_fig3_9.png"), &cap, &states)?;
            }
        }
        results.push((alpha, lambda, o));
    }
    if args.scan {
        plot_force(&args.out.join("snap_fig3_6.png"), &results)?;
        plot_regimes(&args.out.join("snap_fig3_7.png"), &results)?;
    }
    Ok(())
}

fn compare_optimizers(args: &Args) -> std::result::Result<(), Box<dyn std::error::Error>> {
    println!("optimizer,method,converged,iterations,rollbacks,barrier,seconds");
    let mut curves = Vec::new();
    let mut tol = 0.0;
    for name in ["newton", "lbfgs", "fire"] {
        let mut a = Args::parse_from(["snap_through"]);
        a.alpha = args.alpha;
        a.lambda = args.lambda;
        a.rings = args.rings;
        a.images = args.images;
        a.path_optimizer = name.to_string();
        let mut cap = build_cap(a.alpha, a.lambda, a.rings, a.table_t)?;
        let o = run_cap(&mut cap, &a)?;
        let (Some(n), Some(s)) = (&o.neb, &o.string) else {
            return Err("the cap is not bistable: nothing to compare".into());
        };
        for (method, r, secs) in [
            ("neb", n, o.path_seconds.0),
            ("string", s, o.path_seconds.1),
        ] {
            println!(
                "{name},{method},{},{},{},{:.9e},{secs:.2}",
                r.converged, r.iterations, r.rollbacks, r.barrier
            );
            // wall time of an iteration taken as the run's mean; the force as
            // the smallest so far (force L-BFGS and FIRE bands are noisy)
            let per = secs / r.history.len().max(1) as f64;
            let mut best = f64::INFINITY;
            let running: Vec<f64> = r
                .history
                .iter()
                .map(|h| {
                    best = best.min(h.0);
                    best
                })
                .collect();
            let pts: Vec<(f64, f64)> = running
                .iter()
                .enumerate()
                .step_by((running.len() / 2000).max(1))
                .filter(|(_, f)| **f > 0.0)
                .map(|(k, f)| (per * (k + 1) as f64, *f))
                .collect();
            curves.push((format!("{name} {method}"), pts));
        }
        tol = 20.0 * gtol(&cap);
    }
    std::fs::create_dir_all(&args.out)?;
    plot_optimizers(&args.out.join("snap_path_optimizers.png"), &curves, tol)?;
    Ok(())
}

/// Largest perpendicular force (the smallest value so far) against
/// (estimated) wall-clock seconds, one
/// curve per optimizer and method, with the tolerance as a dashed line.
fn plot_optimizers(path: &Path, curves: &[(String, Vec<(f64, f64)>)], tol: f64) -> PlotResult {
    let root = BitMapBackend::new(path, (800, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let all = curves.iter().flat_map(|c| c.1.iter());
    let (xmax, ymin, ymax) = all.fold((1.0f64, tol, tol), |(a, b, c), p| {
        (a.max(p.0), b.min(p.1), c.max(p.1))
    });
    let xmin = curves
        .iter()
        .filter_map(|c| c.1.first().map(|p| p.0))
        .fold(xmax, f64::min);
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "NEB / string on the α = 0.2, λ_d = 5 cap: force vs time",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (0.5 * xmin..2.0 * xmax).log_scale(),
            (0.5 * ymin..2.0 * ymax).log_scale(),
        )?;
    ch.configure_mesh()
        .x_desc("wall-clock seconds (mean time per iteration × iterations)")
        .y_desc("largest perpendicular force (smallest so far)")
        .draw()?;
    let colours = [RED, RED, BLUE, BLUE, GREEN, GREEN];
    for (k, (label, pts)) in curves.iter().enumerate() {
        let c = colours[k % colours.len()];
        if label.ends_with("string") {
            ch.draw_series(DashedLineSeries::new(pts.clone(), 6, 4, c.into()))?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        } else {
            ch.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
    }
    ch.draw_series(DashedLineSeries::new(
        vec![(0.5 * xmin, tol), (2.0 * xmax, tol)],
        3,
        3,
        BLACK.into(),
    ))?
    .label("tolerance")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn convergence(args: &Args) -> std::result::Result<(), Box<dyn std::error::Error>> {
    println!("rings,nodes,element_size,max_indent_force,released_apex_z,seconds");
    for rings in [8, 11, 14, 18] {
        let start = Instant::now();
        let mut cap = build_cap(0.2, 5.0, rings, false)?;
        let samples = indent(&mut cap, args.steps)?;
        let maxf = samples.iter().map(|s| s.force).fold(0.0, f64::max);
        let last = samples.last().unwrap().y.clone();
        let rel = minimise(&cap.problem, &last, gtol(&cap), cap.height / 10.0)?;
        println!(
            "{rings},{},{:.4},{maxf:.6e},{:.6},{:.2}",
            cap.mesh.nnode(),
            R * 0.2 / rings as f64,
            apex_z(&cap, &rel.x)?,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// ParaView file of one state (`dsm::io::vtk`): point data "radial_displacement"
/// (distance from the sphere centre minus R) and the displacement vector.
fn write_vtu(path: &Path, cap: &Cap, y: &[f64]) -> Result<()> {
    let x = cap.problem.expand(y)?;
    let x0 = cap.problem.reference();
    let zc = -R * cap.alpha.cos();
    let radial: Vec<f64> = x
        .chunks_exact(3)
        .map(|p| (p[0] * p[0] + p[1] * p[1] + (p[2] - zc).powi(2)).sqrt() - R)
        .collect();
    let displacement: Vec<f64> = x.iter().zip(x0).map(|(a, b)| a - b).collect();
    dsm::io::vtk::VtuWriter::from_coordinates(&x, &cap.mesh.triangles)
        .point_scalar("radial_displacement", &radial)
        .point_vector("displacement", &displacement)
        .write(path)
}

type PlotResult = std::result::Result<(), Box<dyn std::error::Error>>;

/// Fig. 3.8: elastic energy vs apex position, probing (integrated force) and MEPs.
fn plot_energy_apex(path: &Path, cap: &Cap, o: &Outcome) -> PlotResult {
    // probing energy: trapezoidal integral of force dz over indenter travel
    let mut probe = vec![(cap.height, 0.0)];
    let mut w = 0.0;
    for s in o.samples.windows(2) {
        w += 0.5 * (s[0].force + s[1].force) * (s[1].travel - s[0].travel);
        probe.push((s[1].apex_z, w));
    }
    let mep = |p: &PathResult| -> Vec<(f64, f64)> {
        p.images
            .iter()
            .zip(&p.energies)
            .map(|(y, e)| (apex_z(cap, y).unwrap(), *e))
            .collect()
    };
    let elastic: Vec<(f64, f64)> = o
        .samples
        .iter()
        .take_while(|s| s.force > 0.0 || s.travel == 0.0)
        .map(|s| (s.apex_z, s.energy))
        .collect();
    let neb = mep(o.neb.as_ref().unwrap());
    let st = mep(o.string.as_ref().unwrap());
    let emax = probe.iter().chain(&neb).map(|p| p.1).fold(0.0, f64::max) * 1.1;
    let root = BitMapBackend::new(path, (800, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "Spherical cap α = 0.2, λ_d = 5: energy vs apex position",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(-1.1 * cap.height..1.1 * cap.height, 0.0..emax)?;
    ch.configure_mesh()
        .x_desc("apex z")
        .y_desc("energy")
        .draw()?;
    ch.draw_series(LineSeries::new(probe.clone(), &BLUE))?
        .label("probing (∫F dz)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    ch.draw_series(elastic.iter().map(|&p| TriangleMarker::new(p, 4, BLUE)))?
        .label("probing (elastic energy)")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 4, BLUE));
    ch.draw_series(LineSeries::new(neb.clone(), &RED))?
        .label("MEP (NEB)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    ch.draw_series(neb.iter().map(|&p| Circle::new(p, 3, RED.filled())))?;
    ch.draw_series(st.iter().map(|&p| Cross::new(p, 4, BLACK)))?
        .label("MEP (string)")
        .legend(|(x, y)| Cross::new((x + 10, y), 4, BLACK));
    ch.configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Fig. 3.6: indenter force vs displacement, one panel per α.
fn plot_force(path: &Path, results: &[(f64, f64, Outcome)]) -> PlotResult {
    let root = BitMapBackend::new(path, (1200, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    for (panel, alpha) in panels.iter().zip([0.2, 0.6]) {
        let sel: Vec<&(f64, f64, Outcome)> = results.iter().filter(|r| r.0 == alpha).collect();
        let fmax = sel.iter().map(|r| r.2.max_force).fold(0.0, f64::max) * 1.1;
        let dmax = sel
            .iter()
            .flat_map(|r| r.2.samples.iter().map(|s| s.travel))
            .fold(0.0, f64::max);
        let mut ch = ChartBuilder::on(panel)
            .caption(format!("α = {alpha}"), ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..dmax, 0.0..fmax.max(1e-12))?;
        ch.configure_mesh()
            .x_desc("indenter displacement")
            .y_desc("indenter force")
            .draw()?;
        for (k, r) in sel.iter().enumerate() {
            let c = Palette99::pick(k).to_rgba();
            ch.draw_series(LineSeries::new(
                r.2.samples.iter().map(|s| (s.travel, s.force)),
                c,
            ))?
            .label(format!("λ_d = {}", r.1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        }
        ch.configure_series_labels()
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Fig. 3.7: regime diagram in (α, λ_d), with the experimental threshold λ_d ≈ 4.6.
fn plot_regimes(path: &Path, results: &[(f64, f64, Outcome)]) -> PlotResult {
    let root = BitMapBackend::new(path, (640, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ch = ChartBuilder::on(&root)
        .caption("Monostable (o) / bistable (x)", ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..0.8, 3.5..6.5)?;
    ch.configure_mesh().x_desc("α").y_desc("λ_d").draw()?;
    ch.draw_series(
        results
            .iter()
            .filter(|r| !r.2.bistable)
            .map(|r| Circle::new((r.0, r.1), 6, BLUE)),
    )?;
    ch.draw_series(
        results
            .iter()
            .filter(|r| r.2.bistable)
            .map(|r| Cross::new((r.0, r.1), 6, RED.stroke_width(2))),
    )?;
    ch.draw_series(DashedLineSeries::new(
        vec![(0.0, 4.6), (0.8, 4.6)],
        5,
        5,
        BLACK.into(),
    ))?;
    root.present()?;
    Ok(())
}

/// Fig. 3.9: top views of states coloured by radial displacement, with their
/// x–z profiles (nodes near y = 0), rendered from the same data as the `.vtu` files.
fn plot_states(path: &Path, cap: &Cap, states: &[(&str, Vec<f64>)]) -> PlotResult {
    let zc = -R * cap.alpha.cos();
    let xs: Vec<Vec<f64>> = states
        .iter()
        .map(|(_, y)| cap.problem.expand(y).unwrap())
        .collect();
    let radial = |x: &[f64], i: usize| {
        (x[3 * i].powi(2) + x[3 * i + 1].powi(2) + (x[3 * i + 2] - zc).powi(2)).sqrt() - R
    };
    let n = cap.mesh.nnode();
    let umin = xs
        .iter()
        .flat_map(|x| (0..n).map(move |i| radial(x, i)))
        .fold(0.0, f64::min);
    let umax = xs
        .iter()
        .flat_map(|x| (0..n).map(move |i| radial(x, i)))
        .fold(0.0, f64::max);
    let root = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(420);
    let a = R * cap.alpha.sin() * 1.05;
    for ((panel, (name, _)), x) in top.split_evenly((1, 3)).iter().zip(states).zip(&xs) {
        let mut ch = ChartBuilder::on(panel)
            .caption(
                format!("{name}: radial displacement [{umin:.2}, {umax:.2}]"),
                ("sans-serif", 15),
            )
            .margin(8)
            .build_cartesian_2d(-a..a, -a..a)?;
        ch.draw_series(cap.mesh.triangles.iter().map(|t| {
            let u = t.iter().map(|&i| radial(x, i)).sum::<f64>() / 3.0;
            let c = ViridisRGB::get_color_normalized(u, umin, umax.max(umin + 1e-12));
            Polygon::new(
                t.iter()
                    .map(|&i| (x[3 * i], x[3 * i + 1]))
                    .collect::<Vec<_>>(),
                c.filled(),
            )
        }))?;
    }
    let h = cap.height * 1.2;
    let mut ch = ChartBuilder::on(&bottom)
        .caption(
            "profiles (nodes with |y| < element size)",
            ("sans-serif", 15),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(-a..a, -h..h)?;
    ch.configure_mesh().x_desc("x").y_desc("z").draw()?;
    let hy = R * cap.alpha / 14.0;
    for (k, ((name, _), x)) in states.iter().zip(&xs).enumerate() {
        let c = Palette99::pick(k).to_rgba();
        let mut pts: Vec<(f64, f64)> = (0..n)
            .filter(|&i| x[3 * i + 1].abs() < 0.5 * hy)
            .map(|i| (x[3 * i], x[3 * i + 2]))
            .collect();
        pts.sort_by(|p, q| p.0.total_cmp(&q.0));
        ch.draw_series(LineSeries::new(pts, c))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    ch.configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

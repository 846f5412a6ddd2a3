//! Cost of the connection engine on coupled double wells,
//! `E(x) = Σ_i (x_i² − 1)² + ε Σ_i x_i x_{i+1}` (n coordinates, open chain),
//! whose lowest Hessian modes form a dense cluster (all eigenvalues near 8
//! at a minimum; near −4 for every well a band top crosses).
//!
//! Part 1 connects the minimum near x = (1, …, 1) with `--targets` minima
//! that each differ from it in `--flips` random wells
//! (`Connector::connect_unconnected`, DNEB bands + hybrid saddle searches),
//! and prints the time per connected minimum, per attempt, the gradients
//! and Hessian-vector products per saddle search, and the share of saddle
//! searches that end on a first-order saddle.
//!
//! Part 2 ("before and after") starts three saddle searches from every
//! interior maximum of the relaxed first band of each target: the hybrid
//! search on Hessian-vector products, Newton–Raphson with the exact Hessian
//! (`path::refine`) and eigenvector following with the exact Hessian
//! (`path::follow`), and prints for each the share ending on a first-order
//! saddle (checked by a dense eigen-decomposition) and its cost.
//!
//! ```text
//! nice cargo run --release --example connect_bench -- [--n 50] [--eps 0.05] [--targets 6] [--flips 6] [--images 10]
//! ```

use std::time::Instant;

use dsm::landscape::connect::{Analytic, ConnectOptions, Connector, SaddleResult};
use dsm::landscape::Database;
use dsm::mesh::XorShift;
use dsm::path::dneb::{self, DnebOptions};
use dsm::path::follow::{self, FollowOptions};
use dsm::path::hybrid::{self, HybridOptions};
use dsm::path::refine::{self, RefineOptions};
use dsm::path::{linear_path, StationaryPoint};
use dsm::progress::Silent;
use dsm::solve::objective::dense_to_sparse;
use dsm::solve::{Counted, Objective};
use faer::sparse::SparseColMat;

/// The coupled wells with exact gradient, Hessian-vector product and Hessian.
struct Coupled {
    n: usize,
    eps: f64,
}

impl Coupled {
    fn diag(&self, x: f64) -> f64 {
        12.0 * x * x - 4.0
    }
}

impl Objective for Coupled {
    fn dim(&self) -> usize {
        self.n
    }
    fn value_gradient(&self, x: &[f64], g: &mut [f64]) -> dsm::Result<f64> {
        let mut e = 0.0;
        for i in 0..self.n {
            let t = x[i] * x[i] - 1.0;
            e += t * t;
            g[i] = 4.0 * x[i] * t;
        }
        for i in 0..self.n - 1 {
            e += self.eps * x[i] * x[i + 1];
            g[i] += self.eps * x[i + 1];
            g[i + 1] += self.eps * x[i];
        }
        Ok(e)
    }
    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) -> dsm::Result<()> {
        for i in 0..self.n {
            out[i] = self.diag(x[i]) * v[i];
            if i > 0 {
                out[i] += self.eps * v[i - 1];
            }
            if i + 1 < self.n {
                out[i] += self.eps * v[i + 1];
            }
        }
        Ok(())
    }
    fn hessian(&self, x: &[f64]) -> dsm::Result<SparseColMat<usize, f64>> {
        let n = self.n;
        let mut d = vec![0.0; n * n];
        for i in 0..n {
            d[i + n * i] = self.diag(x[i]);
            if i + 1 < n {
                d[i + n * (i + 1)] = self.eps;
                d[i + 1 + n * i] = self.eps;
            }
        }
        dense_to_sparse(n, &d)
    }
}

/// Index and `max|g|` of `x` by a dense eigen-decomposition (nalgebra).
fn dense_check(f: &Coupled, x: &[f64]) -> (usize, f64) {
    let n = f.n;
    let h = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            f.diag(x[i])
        } else if i.abs_diff(j) == 1 {
            f.eps
        } else {
            0.0
        }
    });
    let ev = h.symmetric_eigen().eigenvalues;
    let scale = ev.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut g = vec![0.0; n];
    f.value_gradient(x, &mut g).unwrap();
    (
        ev.iter().filter(|v| **v < -1e-8 * scale).count(),
        g.iter().fold(0.0f64, |m, v| m.max(v.abs())),
    )
}

fn arg(args: &[String], name: &str, default: f64) -> f64 {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map(|v| v.parse().expect("a number"))
        .unwrap_or(default)
}

/// Totals of one saddle method over its searches.
#[derive(Default)]
struct Tally {
    searches: usize,
    first_order: usize,
    gradients: usize,
    hvps: usize,
    hessians: usize,
    seconds: f64,
}

impl Tally {
    fn print(&self, name: &str) {
        let k = self.searches.max(1) as f64;
        println!(
            "| {name} | {} | {:.0}% | {:.1} | {:.1} | {:.1} | {:.2} |",
            self.searches,
            100.0 * self.first_order as f64 / k,
            self.gradients as f64 / k,
            self.hvps as f64 / k,
            self.hessians as f64 / k,
            1e3 * self.seconds / k
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n = arg(&args, "--n", 50.0) as usize;
    let eps = arg(&args, "--eps", 0.05);
    let targets = arg(&args, "--targets", 6.0) as usize;
    let flips = arg(&args, "--flips", 6.0) as usize;
    let images = arg(&args, "--images", 10.0) as usize;
    let f = Coupled { n, eps };
    let mut sys = Analytic::new(&f);
    sys.images = images;
    let opt = ConnectOptions::default();
    let tol = opt.saddle.tol;
    println!("# connect_bench: n = {n}, eps = {eps}, {targets} targets of {flips} flips, {images} images");

    // the targets: random sign patterns `flips` away from (1, ..., 1)
    let mut rng = XorShift::new(42);
    let mut seeds = Vec::new();
    for _ in 0..targets {
        let mut y = vec![1.0; n];
        let mut k = 0;
        while k < flips {
            let i = (rng.next_f64() * n as f64) as usize;
            if y[i] > 0.0 {
                y[i] = -1.0;
                k += 1;
            }
        }
        seeds.push(y);
    }

    // part 1: connect everything to the base minimum
    let dir = std::env::temp_dir().join(format!("dsm_connect_bench_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut db = Database::open_or_create(&dir).expect("database");
    let t0 = Instant::now();
    let (report, minima) = {
        let mut c = Connector::new(&sys, &mut db, opt, &Silent).expect("connector");
        let base = c.add_minimum(&vec![1.0; n]).unwrap().expect("a minimum").0;
        let mut minima = vec![base];
        for y in &seeds {
            minima.push(c.add_minimum(y).unwrap().expect("a minimum").0);
        }
        (c.connect_unconnected(base).expect("connect"), minima)
    };
    let seconds = t0.elapsed().as_secs_f64();
    let attempts: Vec<_> = report.pairs.iter().flat_map(|p| &p.attempts).collect();
    let mut hyb = Tally::default();
    let mut band_gradients = 0;
    for a in &attempts {
        band_gradients += a.band_gradient_calls;
        for s in &a.saddles {
            hyb.searches += 1;
            if let Some(p) = &s.point {
                hyb.gradients += p.gradient_calls;
                hyb.hvps += p.hvps;
                if p.converged {
                    hyb.first_order += 1;
                }
            }
        }
    }
    let stored = attempts
        .iter()
        .flat_map(|a| &a.saddles)
        .filter(|s| matches!(s.result, SaddleResult::Stored(_)))
        .count();
    // every stored transition state is first order by a dense check
    let mut verified = 0;
    for t in db.transition_states() {
        let x = db
            .load_coordinates(dsm::landscape::StateKind::TransitionState, t.id)
            .unwrap();
        let (index, g) = dense_check(&f, &x);
        if index == 1 && g <= tol {
            verified += 1;
        } else {
            eprintln!(
                "warning: transition state {} fails the dense check (index {index}, max|g| {g:.3e})",
                t.id
            );
        }
    }
    let connected = targets - report.unconnected.len().min(targets);
    println!("\n## Part 1: connect_unconnected (DNEB + hybrid search)\n");
    println!("| targets connected | minima | transition states (dense index 1) | attempts | saddle searches | on a first-order saddle | s per connected target | s per attempt | band gradients per attempt | gradients per saddle search | HVPs per saddle search |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let k = hyb.searches.max(1) as f64;
    println!(
        "| {connected}/{targets} | {} | {} ({verified}) | {} | {} | {:.0}% | {:.3} | {:.4} | {:.0} | {:.1} | {:.1} |",
        db.minima().len(),
        db.transition_states().len(),
        attempts.len(),
        hyb.searches,
        100.0 * hyb.first_order as f64 / k,
        seconds / connected.max(1) as f64,
        seconds / attempts.len().max(1) as f64,
        band_gradients as f64 / attempts.len().max(1) as f64,
        hyb.gradients as f64 / k,
        hyb.hvps as f64 / k,
    );
    let _ = (stored, minima);
    let _ = std::fs::remove_dir_all(&dir);

    // part 2: three searches from every maximum of each target's first band
    let relax = |y: &[f64]| {
        dsm::solve::lbfgs::minimize(&f, y, &Default::default())
            .unwrap()
            .x
    };
    let base = relax(&vec![1.0; n]);
    let (mut hy, mut nr, mut ef) = (Tally::default(), Tally::default(), Tally::default());
    let ok = |p: &StationaryPoint| {
        let (index, g) = dense_check(&f, &p.x);
        index == 1 && g <= tol
    };
    for y in &seeds {
        let b = relax(y);
        let band = linear_path(&base, &b, images - 1).unwrap();
        let path = dneb::run(&f, band, &DnebOptions::default()).unwrap();
        for k in dsm::landscape::connect::band::interior_maxima(&path.energies) {
            let x0 = &path.images[k];
            let tangent = dsm::landscape::connect::band::band_tangent(&path.images, k);
            for (tally, method) in [(&mut hy, 0), (&mut nr, 1), (&mut ef, 2)] {
                let c = Counted::new(&f);
                let t = Instant::now();
                let p: StationaryPoint = match method {
                    0 => hybrid::search(&c, x0, Some(&tangent), &HybridOptions::default()).unwrap(),
                    1 => refine::refine(
                        &c,
                        x0,
                        &RefineOptions {
                            tol,
                            max_step: 0.1,
                            max_iterations: 100,
                            saddle: Default::default(),
                        },
                    )
                    .unwrap(),
                    _ => follow::follow(
                        &c,
                        x0,
                        &tangent,
                        &FollowOptions {
                            tol,
                            ..Default::default()
                        },
                    )
                    .unwrap(),
                };
                tally.seconds += t.elapsed().as_secs_f64();
                tally.searches += 1;
                tally.gradients += c.gradients();
                tally.hvps += c.hvps();
                tally.hessians += c.hessians();
                if ok(&p) {
                    tally.first_order += 1;
                }
            }
        }
    }
    println!("\n## Part 2: saddle searches from the maxima of the first bands\n");
    println!("| method | searches | on a first-order saddle (dense check) | gradients per search | HVPs per search | Hessians per search | ms per search |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    hy.print("hybrid EF on HVPs (path::hybrid)");
    nr.print("Newton–Raphson (path::refine)");
    ef.print("eigenvector following (path::follow)");
}

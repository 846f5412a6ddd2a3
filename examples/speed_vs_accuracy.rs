//! Speed vs accuracy of every Hessian (and gradient) method dsm offers or the
//! thesis used, on three scenes:
//!
//! - `unit`: a perturbed cylinder of radius 1 (unit-scale coordinates);
//! - `offset750`: the same shell translated so that coordinates are of order
//!   750 (as in the thesis's ABAQUS sample); the exact Hessian is unchanged,
//!   but absolute finite-difference steps lose digits;
//! - `stiff`: a cylinder with R/t = 247, S = E t, B = E t³/(12(1−ν²)), so
//!   stretching is ~7e5 times stiffer than bending.
//!
//! Errors are `max_ij |H_ij − H*_ij| / max_ij |H*_bend,ij|`: relative to the
//! largest entry of the exact *bending* Hessian (the hinge term alone). For the
//! two unit scenes that scale is within a factor of a few of the full matrix's;
//! for the stiff scene it says whether the bending part survives at all. The
//! exact reference `H*` is the closed form; the closed form itself is compared
//! with the `num-dual` hyper-dual Hessian. Gradient errors are relative to
//! `max |g*_bend|` likewise (reference: the `num-dual` gradient).
//!
//! ```text
//! nice cargo run --release --example speed_vs_accuracy
//! ```
//! writes `docs/speed_vs_accuracy.csv`, `docs/speed_vs_accuracy_hessian.png`
//! and `docs/speed_vs_accuracy_gradient.png`.

use std::time::Instant;

use dsm::kernels::{bond, dihedral};
use dsm::mesh;
use dsm::network::{BondTerm, DihedralTerm};
use dsm::term::node;
use dsm::topology::{hinge_angle, Topology};
use dsm::{HessianMethod, Model};
use nalgebra::SVector;
use num_dual::{DualSVec64, HyperDual64};
use plotters::prelude::*;

struct Scene {
    name: &'static str,
    nnode: usize,
    x: Vec<f64>,
    bonds: BondTerm,
    hinges: DihedralTerm,
}

impl Scene {
    fn new(name: &'static str, radius: f64, offset: f64, s: f64, b: f64) -> Scene {
        let (n_around, n_along) = (12, 9);
        let length = radius * 1.5;
        let m = mesh::cylinder(n_around, n_along, radius, length);
        let topo = Topology::new(m.nnode(), &m.triangles).unwrap();
        let rest = m.coordinates();
        let r0: Vec<f64> = topo
            .edges
            .iter()
            .map(|&[i, j]| (node(&rest, i) - node(&rest, j)).norm())
            .collect();
        let phi0: Vec<f64> = topo
            .hinges
            .iter()
            .map(|h| hinge_angle(&rest, h) - std::f64::consts::PI)
            .collect();
        let (nb, nh) = (r0.len(), phi0.len());
        let bonds = BondTerm::new(
            topo.edges,
            (0..nb).collect(),
            vec![bond::spring_constant(s); nb],
            r0,
        );
        let hinges = DihedralTerm::new(
            topo.hinges,
            (0..nh).collect(),
            vec![dihedral::bending_constant(b); nh],
            phi0,
        );
        // a perturbed, translated evaluation point (perturbation ~3% of an edge)
        let edge = 2.0 * std::f64::consts::PI * radius / n_around as f64;
        let x = rest
            .iter()
            .enumerate()
            .map(|(k, v)| v + offset + 0.03 * edge * (1.7 * k as f64).sin())
            .collect();
        Scene {
            name,
            nnode: m.nnode(),
            x,
            bonds,
            hinges,
        }
    }

    fn model(&self, with_bonds: bool) -> Model {
        let mut m = Model::new(self.nnode);
        if with_bonds {
            m.add_term(Box::new(self.bonds.clone())).unwrap();
        }
        m.add_term(Box::new(self.hinges.clone())).unwrap();
        m
    }

    fn elements(&self) -> usize {
        self.bonds.pairs().len() + self.hinges.quads().len()
    }
}

/// One measured point.
struct Point {
    scene: &'static str,
    quantity: &'static str,
    method: &'static str,
    step: f64,
    ns_per_element: f64,
    error: f64,
}

/// Minimum time over repetitions (at least 2, up to ~0.3 s).
fn time_min<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let start = Instant::now();
    let mut best = f64::INFINITY;
    let mut out = f();
    let mut reps = 0;
    while reps < 2 || (start.elapsed().as_secs_f64() < 0.3 && reps < 20) {
        let t = Instant::now();
        out = f();
        best = best.min(t.elapsed().as_secs_f64());
        reps += 1;
    }
    (best, out)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// The thesis's scheme: one hyper-dual energy evaluation per Hessian entry
/// (36 per bond, 144 per hinge), scattered into a dense matrix.
fn thesis_per_entry_hessian(scene: &Scene, x: &[f64]) -> Vec<f64> {
    let n = 3 * scene.nnode;
    let mut h = vec![0.0; n * n];
    fn entries<const M: usize>(
        xl: [f64; M],
        energy: impl Fn(&[HyperDual64; M]) -> HyperDual64,
        mut put: impl FnMut(usize, usize, f64),
    ) {
        for i in 0..M {
            for j in 0..M {
                let mut v: [HyperDual64; M] = xl.map(HyperDual64::from_re);
                v[i].eps1 += 1.0;
                v[j].eps2 += 1.0;
                put(i, j, energy(&v).eps1eps2);
            }
        }
    }
    for (e, &[a, b]) in scene.bonds.pairs().iter().enumerate() {
        let (ks, r0) = scene.bonds.params(e);
        let idx: [usize; 6] = std::array::from_fn(|k| 3 * [a, b][k / 3] + k % 3);
        let xl = idx.map(|i| x[i]);
        entries(
            xl,
            |v| bond::energy_generic(v, ks, r0),
            |i, j, val| h[idx[i] + n * idx[j]] += val,
        );
    }
    for (e, q) in scene.hinges.quads().iter().enumerate() {
        let (kb, phi0) = scene.hinges.params(e);
        let idx: [usize; 12] = std::array::from_fn(|k| 3 * q[k / 3] + k % 3);
        let xl = idx.map(|i| x[i]);
        entries(
            xl,
            |v| dihedral::energy_generic(v, kb, phi0),
            |i, j, val| h[idx[i] + n * idx[j]] += val,
        );
    }
    h
}

/// Forward differences of the gradient: column i = (g(x + h e_i) − g(x)) / h.
fn forward_difference_hessian(model: &Model, x: &[f64], step: f64) -> Vec<f64> {
    let n = x.len();
    let mut h = vec![0.0; n * n];
    let mut g0 = vec![0.0; n];
    let mut g1 = vec![0.0; n];
    model.energy_gradient(x, &mut g0).unwrap();
    let mut xp = x.to_vec();
    for i in 0..n {
        xp[i] = x[i] + step;
        model.energy_gradient(&xp, &mut g1).unwrap();
        xp[i] = x[i];
        for r in 0..n {
            h[r + n * i] = (g1[r] - g0[r]) / step;
        }
    }
    h
}

/// Gradient by forward-mode AD (`num-dual`, one 12-wide dual evaluation per element).
fn ad_gradient(scene: &Scene, x: &[f64]) -> Vec<f64> {
    let mut g = vec![0.0; x.len()];
    fn grad<const M: usize>(
        xl: SVector<f64, M>,
        f: impl Fn(&[DualSVec64<M>; M]) -> DualSVec64<M>,
    ) -> SVector<f64, M> {
        num_dual::gradient(
            |v: SVector<DualSVec64<M>, M>| f(&std::array::from_fn(|i| v[i])),
            &xl,
        )
        .1
    }
    for (e, &[a, b]) in scene.bonds.pairs().iter().enumerate() {
        let (ks, r0) = scene.bonds.params(e);
        let idx: [usize; 6] = std::array::from_fn(|k| 3 * [a, b][k / 3] + k % 3);
        let gl = grad(SVector::from(idx.map(|i| x[i])), |v| {
            bond::energy_generic(v, ks, r0)
        });
        idx.iter().zip(gl.iter()).for_each(|(&i, v)| g[i] += v);
    }
    for (e, q) in scene.hinges.quads().iter().enumerate() {
        let (kb, phi0) = scene.hinges.params(e);
        let idx: [usize; 12] = std::array::from_fn(|k| 3 * q[k / 3] + k % 3);
        let gl = grad(SVector::from(idx.map(|i| x[i])), |v| {
            dihedral::energy_generic(v, kb, phi0)
        });
        idx.iter().zip(gl.iter()).for_each(|(&i, v)| g[i] += v);
    }
    g
}

/// Central differences of the energy for the gradient.
fn central_difference_gradient(model: &Model, x: &[f64], step: f64) -> Vec<f64> {
    let mut xp = x.to_vec();
    (0..x.len())
        .map(|i| {
            xp[i] = x[i] + step;
            let ep = model.energy(&xp).unwrap();
            xp[i] = x[i] - step;
            let em = model.energy(&xp).unwrap();
            xp[i] = x[i];
            (ep - em) / (2.0 * step)
        })
        .collect()
}

fn measure(scene: &Scene, out: &mut Vec<Point>) {
    let mut model = scene.model(true);
    let bend = scene.model(false);
    let n = model.ndof();
    let per = |t: f64| t * 1e9 / scene.elements() as f64;
    let x = &scene.x;
    // exact references
    let mut h_exact = vec![0.0; n * n];
    model.hessian_dense(x, &mut h_exact).unwrap();
    let mut h_bend = vec![0.0; n * n];
    bend.hessian_dense(x, &mut h_bend).unwrap();
    let hscale = max_abs(&h_bend);
    let mut push = |quantity, method, step, t: f64, err: f64| {
        out.push(Point {
            scene: scene.name,
            quantity,
            method,
            step,
            ns_per_element: per(t),
            error: err,
        })
    };
    // closed form (vs hyper-dual) and hyper-dual (vs closed form)
    let mut h = vec![0.0; n * n];
    let (t_cf, _) = time_min(|| model.hessian_dense(x, &mut h).unwrap());
    model.set_hessian_method(HessianMethod::HyperDual);
    let mut h_hd = vec![0.0; n * n];
    let (t_hd, _) = time_min(|| model.hessian_dense(x, &mut h_hd).unwrap());
    model.set_hessian_method(HessianMethod::Fastest);
    let e_cf = max_diff(&h_exact, &h_hd) / hscale;
    push("hessian", "closed form (dsm default)", 0.0, t_cf, e_cf);
    push("hessian", "num-dual hyper-dual", 0.0, t_hd, e_cf);
    let (t_th, h_th) = time_min(|| thesis_per_entry_hessian(scene, x));
    push(
        "hessian",
        "thesis per-entry hyper-dual",
        0.0,
        t_th,
        max_diff(&h_th, &h_exact) / hscale,
    );
    for k in 2..=10 {
        let step = 10f64.powi(-k);
        let (t, ()) = time_min(|| model.hessian_central_difference(x, step, &mut h).unwrap());
        push(
            "hessian",
            "central FD",
            step,
            t,
            max_diff(&h, &h_exact) / hscale,
        );
        let (t, hf) = time_min(|| forward_difference_hessian(&model, x, step));
        push(
            "hessian",
            "forward FD",
            step,
            t,
            max_diff(&hf, &h_exact) / hscale,
        );
    }
    // gradient
    let g_ad_ref = ad_gradient(scene, x);
    let mut gb = vec![0.0; n];
    bend.energy_gradient(x, &mut gb).unwrap();
    let gscale = max_abs(&gb);
    let mut g = vec![0.0; n];
    let (t_g, _) = time_min(|| model.energy_gradient(x, &mut g).unwrap());
    push(
        "gradient",
        "closed form (dsm default)",
        0.0,
        t_g,
        max_diff(&g, &g_ad_ref) / gscale,
    );
    let (t_ad, g_ad) = time_min(|| ad_gradient(scene, x));
    push(
        "gradient",
        "num-dual AD",
        0.0,
        t_ad,
        max_diff(&g_ad, &g) / gscale,
    );
    for k in 2..=10 {
        let step = 10f64.powi(-k);
        let (t, gf) = time_min(|| central_difference_gradient(&model, x, step));
        push(
            "gradient",
            "central FD",
            step,
            t,
            max_diff(&gf, &g_ad_ref) / gscale,
        );
    }
}

const METHODS: [(&str, RGBColor); 6] = [
    ("closed form (dsm default)", RGBColor(0, 114, 178)),
    ("num-dual hyper-dual", RGBColor(230, 159, 0)),
    ("thesis per-entry hyper-dual", RGBColor(213, 94, 0)),
    ("central FD", RGBColor(0, 158, 115)),
    ("forward FD", RGBColor(204, 121, 167)),
    ("num-dual AD", RGBColor(230, 159, 0)),
];

fn plot(points: &[Point], quantity: &str, path: &str, scenes: &[&str]) {
    let root = BitMapBackend::new(path, (1500, 520)).into_drawing_area();
    root.fill(&WHITE).unwrap();
    let panels = root.split_evenly((1, scenes.len()));
    let floor = 1e-17;
    for (panel, &scene) in panels.iter().zip(scenes) {
        let pts: Vec<&Point> = points
            .iter()
            .filter(|p| p.scene == scene && p.quantity == quantity)
            .collect();
        let (tmin, tmax) = pts.iter().fold((f64::MAX, 0.0f64), |(a, b), p| {
            (a.min(p.ns_per_element), b.max(p.ns_per_element))
        });
        let emax = pts.iter().fold(1.0f64, |a, p| a.max(p.error));
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("{quantity}: {scene} (108 nodes)"),
                ("sans-serif", 22),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (tmin / 3.0..tmax * 3.0).log_scale(),
                (floor..emax * 10.0).log_scale(),
            )
            .unwrap();
        chart
            .configure_mesh()
            .x_desc("time per element (ns)")
            .y_desc("max error / max |exact bending entry|")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .unwrap();
        for (k, &(method, color)) in METHODS.iter().enumerate() {
            let series: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| p.method == method)
                .map(|p| (p.ns_per_element, p.error.max(floor)))
                .collect();
            if series.is_empty() {
                continue;
            }
            chart
                .draw_series(LineSeries::new(series.clone(), color.mix(0.4)))
                .unwrap();
            let style = color.filled();
            let cross = color.stroke_width(2);
            let shape = k % 3;
            let drawn = match shape {
                0 => chart.draw_series(series.iter().map(|&p| Circle::new(p, 6, style))),
                1 => chart.draw_series(series.iter().map(|&p| TriangleMarker::new(p, 7, style))),
                _ => chart.draw_series(series.iter().map(|&p| Cross::new(p, 6, cross))),
            }
            .unwrap();
            drawn
                .label(method)
                .legend(move |(x, y)| -> DynElement<_, _> {
                    match shape {
                        0 => Circle::new((x + 10, y), 5, style).into_dyn(),
                        1 => TriangleMarker::new((x + 10, y), 6, style).into_dyn(),
                        _ => Cross::new((x + 10, y), 5, cross).into_dyn(),
                    }
                });
        }
        // step labels on the central-FD curve
        for p in pts.iter().filter(|p| p.method == "central FD") {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{:.0e}", p.step),
                    (p.ns_per_element * 1.1, p.error.max(floor) * 1.8),
                    ("sans-serif", 12),
                )))
                .unwrap();
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .unwrap();
    }
    root.present().unwrap();
}

fn main() {
    // stiff shell: R = 1, t = R/247, E = 1, nu = 0.3
    let t: f64 = 1.0 / 247.0;
    let nu: f64 = 0.3;
    let (s_stiff, b_stiff) = (t, t.powi(3) / (12.0 * (1.0 - nu * nu)));
    let scenes = [
        Scene::new("unit", 1.0, 0.0, 1.0, 0.5),
        Scene::new("offset750", 1.0, 750.0, 1.0, 0.5),
        Scene::new("stiff R/t=247", 1.0, 0.0, s_stiff, b_stiff),
    ];
    let mut points = Vec::new();
    for s in &scenes {
        eprintln!(
            "measuring {} ({} nodes, {} elements)",
            s.name,
            s.nnode,
            s.elements()
        );
        measure(s, &mut points);
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("scene,quantity,method,step,ns_per_element,error\n");
    for p in &points {
        csv += &format!(
            "{},{},{},{:.0e},{:.4e},{:.3e}\n",
            p.scene, p.quantity, p.method, p.step, p.ns_per_element, p.error
        );
    }
    std::fs::write(dir.join("speed_vs_accuracy.csv"), &csv).unwrap();
    print!("{csv}");
    let names: Vec<&str> = scenes.iter().map(|s| s.name).collect();
    for q in ["hessian", "gradient"] {
        let path = dir.join(format!("speed_vs_accuracy_{q}.png"));
        plot(&points, q, path.to_str().unwrap(), &names);
        eprintln!("wrote {}", path.display());
    }
}

//! Shared fixtures and finite-difference oracles for the legacy-network tests.
#![allow(dead_code)]

use dsm::mesh::{cylinder, rectangle_equilateral, spherical_cap, TriMesh};
use dsm::network::LegacyArrays;
use dsm::topology::{hinge_angle, Topology};
use dsm::Model;

#[path = "../common/mod.rs"]
mod common;
// not every test that includes this module uses it
#[allow(unused_imports)]
pub use common::dense_hessian;

/// A deterministic pseudo-random sequence in [-1, 1) (xorshift64*), so fixtures
/// are reproducible without a `rand` dependency.
pub struct Jitter(dsm::mesh::XorShift);

impl Jitter {
    pub fn new(seed: u64) -> Self {
        Self(dsm::mesh::XorShift::new(seed))
    }
    pub fn next(&mut self) -> f64 {
        self.0.next_signed()
    }
    pub fn perturb(&mut self, x: &mut [f64], amplitude: f64) {
        for v in x {
            *v += amplitude * self.next();
        }
    }
}

/// The three curved/flat fixtures of issue 2: a perturbed flat sheet, a cylinder, a spherical cap.
pub fn fixtures() -> Vec<(&'static str, TriMesh)> {
    vec![
        ("flat", rectangle_equilateral(5, 4, 1.0)),
        ("cylinder", cylinder(9, 5, 1.3, 2.0)),
        ("cap", spherical_cap(3, 4.0, 0.6)),
    ]
}

/// Legacy `init` arrays for `mesh` with `nbt` bond types and `ndt` dihedral types
/// (elements assigned to types round-robin). Each type's `r0` and `phi0` are the
/// mean rest length / rest angle minus pi of its elements, so the rest state is
/// curved (`phi0 != 0`) but not exactly energy-free.
pub fn arrays_from_mesh(mesh: &TriMesh, nbt: usize, ndt: usize) -> LegacyArrays {
    {
        let topo = Topology::new(mesh.nnode(), &mesh.triangles).unwrap();
        let x = mesh.coordinates();
        let nbond = topo.edges.len();
        let ndih = topo.hinges.len();
        let mut blist = vec![0i32; 3 * nbond];
        let mut r0_sum = vec![(0.0, 0usize); nbt];
        for (e, &[i, j]) in topo.edges.iter().enumerate() {
            let t = e % nbt;
            blist[e] = i as i32 + 1;
            blist[e + nbond] = j as i32 + 1;
            blist[e + 2 * nbond] = t as i32 + 1;
            let d: f64 = (0..3).map(|k| (x[3 * i + k] - x[3 * j + k]).powi(2)).sum();
            r0_sum[t].0 += d.sqrt();
            r0_sum[t].1 += 1;
        }
        let mut dlist = vec![0i32; 5 * ndih];
        let mut phi_sum = vec![(0.0, 0usize); ndt];
        for (e, h) in topo.hinges.iter().enumerate() {
            let t = e % ndt;
            for (c, &n) in h.iter().enumerate() {
                dlist[e + c * ndih] = n as i32 + 1;
            }
            dlist[e + 4 * ndih] = t as i32 + 1;
            let mut phi = hinge_angle(&x, h);
            if phi < 0.0 {
                phi += 2.0 * std::f64::consts::PI;
            }
            phi_sum[t].0 += phi - std::f64::consts::PI;
            phi_sum[t].1 += 1;
        }
        let mean = |(s, n): (f64, usize)| if n > 0 { s / n as f64 } else { 0.0 };
        LegacyArrays {
            blist,
            blist_rows: nbond,
            blist_cols: 3,
            dlist,
            dlist_rows: ndih,
            dlist_cols: 5,
            s: (0..nbt).map(|t| 10.0 + 3.0 * t as f64).collect(),
            r0: r0_sum.into_iter().map(mean).collect(),
            b: (0..ndt).map(|t| 0.5 + 0.25 * t as f64).collect(),
            phi0: phi_sum.into_iter().map(mean).collect(),
            nnode: mesh.nnode() as i64,
        }
    }
}

/// Builds the model of `arrays` (panics on invalid input: test fixture).
pub fn build(arrays: &LegacyArrays) -> Model {
    arrays.input().build().unwrap()
}

/// Result of a finite-difference sweep: the error at each step, and the best.
pub struct Sweep {
    pub errors: Vec<(f64, f64)>,
}

impl Sweep {
    pub fn best(&self) -> (f64, f64) {
        self.errors.iter().copied().fold(
            (f64::NAN, f64::INFINITY),
            |a, b| if b.1 < a.1 { b } else { a },
        )
    }
    pub fn report(&self) -> String {
        self.errors
            .iter()
            .map(|(h, e)| format!("h={h:.0e}: rel.err {e:.2e}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

pub const STEPS: [f64; 7] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];

/// Central differences of the energy vs the analytic gradient, error relative to max |g|.
pub fn gradient_sweep(model: &Model, x: &[f64]) -> Sweep {
    let n = x.len();
    let mut g = vec![0.0; n];
    model.energy_gradient(x, &mut g).unwrap();
    let scale = g.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let errors = STEPS
        .iter()
        .map(|&h| {
            let mut xp = x.to_vec();
            let mut worst = 0.0f64;
            for i in 0..n {
                xp[i] = x[i] + h;
                let ep = model.energy(&xp).unwrap();
                xp[i] = x[i] - h;
                let em = model.energy(&xp).unwrap();
                xp[i] = x[i];
                worst = worst.max(((ep - em) / (2.0 * h) - g[i]).abs());
            }
            (h, worst / scale)
        })
        .collect();
    Sweep { errors }
}

/// Central differences of the gradient vs a dense Hessian `h` (column-major),
/// error relative to max |H|.
pub fn hessian_sweep(model: &Model, x: &[f64], h: &[f64]) -> Sweep {
    let n = x.len();
    let scale = h.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let errors = STEPS
        .iter()
        .map(|&step| {
            let mut fd = vec![0.0; n * n];
            model.hessian_central_difference(x, step, &mut fd).unwrap();
            let worst = fd
                .iter()
                .zip(h)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            (step, worst / scale)
        })
        .collect();
    Sweep { errors }
}

/// Max |a - b| over two equal-length slices.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Max |a|.
pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

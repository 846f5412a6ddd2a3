//! The default scene: a curved shell (a spherical cap spring network whose
//! rest state is the cap), pressed at the apex. Prints the energy, the gradient
//! norm, and the exact Hessian checked against the legacy central-difference
//! Hessian (eps = 1e-5), dense and sparse.
//!
//! Run: `cargo run --release --example demo [-- RINGS]` (default 8 rings).

use std::time::Instant;

use dsm::kernels::{bond, dihedral};
use dsm::mesh::spherical_cap;
use dsm::sparse::SparseHessian;
use dsm::topology::network_at_rest;
use dsm::HessianMethod;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rings: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(8);
    // Cap of sphere radius 20 and half-angle 0.5 rad; E t = 1000, B = 1 (legacy S, B).
    let mesh = spherical_cap(rings, 20.0, 0.5);
    let mut model = network_at_rest(
        &mesh,
        bond::spring_constant(1000.0),
        dihedral::bending_constant(1.0),
    )?;
    let n = model.ndof();
    println!(
        "spherical cap: {} nodes, {} triangles, ndof {n}",
        mesh.nnode(),
        mesh.triangles.len()
    );
    for t in model.terms() {
        println!("  term {:>8}: {} elements", t.name(), t.len());
    }

    // Press the apex region down: a smooth dimple of depth 0.5 and width 3.
    let mut x = mesh.coordinates();
    for p in x.chunks_mut(3) {
        let r2 = p[0] * p[0] + p[1] * p[1];
        p[2] -= 0.5 * (-r2 / 9.0).exp();
    }

    let mut g = vec![0.0; n];
    let e = model.energy_gradient(&x, &mut g)?;
    let gnorm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
    println!("energy            {e:.12e}");
    println!("|gradient|_2      {gnorm:.12e}");

    let mut h = vec![0.0; n * n];
    let t0 = Instant::now();
    model.hessian_dense(&x, &mut h)?;
    let t_exact = t0.elapsed();
    model.set_hessian_method(HessianMethod::HyperDual);
    let mut h_dual = vec![0.0; n * n];
    model.hessian_dense(&x, &mut h_dual)?;
    let mut h_fd = vec![0.0; n * n];
    let t0 = Instant::now();
    model.hessian_central_difference(&x, 1e-5, &mut h_fd)?;
    let t_fd = t0.elapsed();

    let max_abs = |a: &[f64]| a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    let scale = max_abs(&h);
    println!("max |H|                         {scale:.6e}");
    println!(
        "max |H_exact - H_hyperdual|     {:.3e}  (rel {:.1e})",
        max_diff(&h, &h_dual),
        max_diff(&h, &h_dual) / scale
    );
    println!(
        "max |H_exact - H_fd(eps=1e-5)|  {:.3e}  (rel {:.1e})",
        max_diff(&h, &h_fd),
        max_diff(&h, &h_fd) / scale
    );
    println!(
        "time: exact dense Hessian {:.2} ms, central-difference Hessian {:.2} ms",
        t_exact.as_secs_f64() * 1e3,
        t_fd.as_secs_f64() * 1e3
    );

    let mut sparse = SparseHessian::new(model.sparse_pattern());
    model.hessian_sparse(&x, &mut sparse)?;
    let sparse_diff = (0..n)
        .flat_map(|c| (0..n).map(move |r| (r, c)))
        .fold(0.0f64, |m, (r, c)| {
            m.max((sparse.get(r, c) - h_dual[r + n * c]).abs())
        });
    println!(
        "sparse Hessian: nnz {} ({:.2}% of dense), max |sparse - dense| {sparse_diff:.1e}",
        sparse.pattern().nnz(),
        100.0 * sparse.pattern().nnz() as f64 / (n * n) as f64
    );
    let degenerate = model.degenerate_elements(&x)?;
    println!("degenerate elements: {}", degenerate.len());
    Ok(())
}

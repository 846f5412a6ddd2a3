//! Shared oracles for the shell tests: finite-difference sweeps and comparisons
//! (the dense Hessian is the common test support's, `tests/common`).
#![allow(dead_code)]

#[path = "../common/mod.rs"]
mod common;
pub use common::dense_hessian;

use dsm::{HessianMethod, Model};

/// A deterministic pseudo-random perturbation of amplitude `amp` (no `rand` crate).
pub fn perturb(x: &[f64], amp: f64, seed: u64) -> Vec<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    x.iter()
        .map(|v| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            v + amp * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        })
        .collect()
}

/// Central-difference gradient check over a sweep of steps `scale * 10^-k`,
/// `k = 2..=6`. Passes when the best step agrees to `tol` relative to `max |g|`;
/// otherwise panics listing the error of every step.
pub fn check_gradient(model: &Model, x: &[f64], scale: f64, tol: f64) {
    let n = model.ndof();
    let mut g = vec![0.0; n];
    model.energy_gradient(x, &mut g).unwrap();
    let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let mut errs = Vec::new();
    for k in 2..=6 {
        let h = scale * 10f64.powi(-k);
        let mut worst = 0.0f64;
        let mut xp = x.to_vec();
        for i in 0..n {
            xp[i] = x[i] + h;
            let ep = model.energy(&xp).unwrap();
            xp[i] = x[i] - h;
            let em = model.energy(&xp).unwrap();
            xp[i] = x[i];
            worst = worst.max(((ep - em) / (2.0 * h) - g[i]).abs() / gmax);
        }
        errs.push((h, worst));
    }
    let best = errs.iter().map(|e| e.1).fold(f64::INFINITY, f64::min);
    assert!(
        best < tol,
        "gradient vs central FD (step, rel. error): {errs:?}"
    );
}

/// Max |a - b| / max |a|.
pub fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let m = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / m
}

/// Hessian checks: `Fastest` vs `HyperDual` to `tol_exact`, and vs central
/// differences of the gradient over a step sweep to `tol_fd` (best step).
pub fn check_hessian(model: &mut Model, x: &[f64], scale: f64, tol_exact: f64, tol_fd: f64) {
    let n = model.ndof();
    model.set_hessian_method(HessianMethod::Fastest);
    let h = dense_hessian(model, x);
    model.set_hessian_method(HessianMethod::HyperDual);
    let hd = dense_hessian(model, x);
    model.set_hessian_method(HessianMethod::Fastest);
    let d = rel_diff(&hd, &h);
    assert!(d < tol_exact, "Fastest vs HyperDual Hessian: rel. diff {d}");
    let mut errs = Vec::new();
    for k in 3..=6 {
        let eps = scale * 10f64.powi(-k);
        let mut hf = vec![0.0; n * n];
        model.hessian_central_difference(x, eps, &mut hf).unwrap();
        errs.push((eps, rel_diff(&h, &hf)));
    }
    let best = errs.iter().map(|e| e.1).fold(f64::INFINITY, f64::min);
    assert!(
        best < tol_fd,
        "Hessian vs FD of gradient (step, rel. error): {errs:?}"
    );
}

/// Applies a rigid rotation (about axis (1, 2, 3)/|.| by 0.7 rad) and a translation.
pub fn rigid(x: &[f64]) -> Vec<f64> {
    let r = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(nalgebra::Vector3::new(1.0, 2.0, 3.0)),
        0.7,
    );
    x.chunks(3)
        .flat_map(|p| {
            let q = r * nalgebra::Vector3::new(p[0], p[1], p[2])
                + nalgebra::Vector3::new(3.0, -1.0, 2.0);
            [q.x, q.y, q.z]
        })
        .collect()
}

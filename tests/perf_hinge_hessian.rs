//! Closed-form hinge Hessian vs the hyper-dual reference (`num-dual`), which is
//! an independent derivation (automatic differentiation of the energy formula).
//! Tolerance: 1e-13 relative to the largest entry of the reference Hessian.

mod common;
use common::Rng;

use dsm::kernels::{dihedral, dihedral_hessian};
use nalgebra::{Rotation3, Vector3};

/// Compares closed form and hyper-dual. Errors are relative to the element's
/// natural scales: `kb |∇phi|` for the gradient (the gradient itself vanishes at
/// `phi = phi0`) and the largest reference Hessian entry for the Hessian.
fn compare(x: &dihedral::HingeNodes, kb: f64, phi0: f64, what: &str) -> f64 {
    let (e0, g0, h0) = dihedral::energy_gradient_hessian_dual(x, kb, phi0);
    let (e1, g1, h1) = dihedral_hessian::energy_gradient_hessian(x, kb, phi0);
    let hscale = h0.amax().max(f64::MIN_POSITIVE);
    let herr = (h1 - h0).amax() / hscale;
    // With phi0' = phi - pi/2 the kernel gradient is -kb ∇phi.
    let (c, s) = dihedral::cos_sin_phi(x);
    let (_, gphi) = dihedral::energy_gradient(x, kb, s.atan2(c) - std::f64::consts::FRAC_PI_2);
    let gscale = gphi.amax().max(f64::MIN_POSITIVE);
    let gerr = (g1 - g0).amax() / gscale;
    assert!(
        (e1 - e0).abs() <= 1e-14 * e0.abs().max(kb),
        "{what}: energy {e1} vs {e0}"
    );
    assert!(gerr <= 1e-13, "{what}: gradient rel err {gerr:e}");
    assert!(
        herr <= 1e-13,
        "{what}: Hessian rel err {herr:e} (scale {hscale:e})"
    );
    assert!(h1.iter().all(|v| v.is_finite()));
    assert_eq!(h1, h1.transpose(), "{what}: not symmetric");
    herr
}

/// Random hinges whose wing triangles are not close to degenerate (wing height
/// at least 5% of the shared edge, edge at least 5% of the box): near-degenerate
/// hinges amplify rounding of the inputs in both methods alike (condition
/// number ~ |G|^2/|A|), so they say nothing about the formula.
fn well_conditioned(x: &dihedral::HingeNodes) -> bool {
    let g = x[1] - x[2];
    let ha = (x[0] - x[1]).cross(&g).norm() / g.norm_squared();
    let hb = (x[3] - x[2]).cross(&g).norm() / g.norm_squared();
    g.norm() > 0.1 && ha > 0.05 && hb > 0.05
}

/// A hinge with shared edge (x2, x3) on a rotated, shifted axis, wings at
/// half-plane angles 0 and `theta` about the edge.
fn hinge_at(theta: f64, rng: &mut Rng) -> dihedral::HingeNodes {
    let rot = Rotation3::new(rng.signed_vector() * 3.0);
    let shift = rng.signed_vector() * 2.0;
    let p = [
        Vector3::new(0.3 + 0.2 * rng.signed(), 0.9 + 0.1 * rng.signed(), 0.0),
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.1, 0.0, 0.0),
        Vector3::new(
            0.6 + 0.2 * rng.signed(),
            0.8 * theta.cos(),
            0.8 * theta.sin(),
        ),
    ];
    p.map(|v| rot * v + shift)
}

#[test]
fn closed_form_matches_hyper_dual_on_random_hinges() {
    let mut rng = Rng::new(0x1234_5678_9abc_def1);
    let mut worst: f64 = 0.0;
    let mut i = 0;
    while i < 2000 {
        let x: dihedral::HingeNodes = std::array::from_fn(|_| rng.signed_vector() * 2.0);
        if !well_conditioned(&x) {
            continue;
        }
        i += 1;
        let kb = 0.1 + rng.signed().abs() * 5.0;
        let phi0 = 3.2 * rng.signed();
        worst = worst.max(compare(&x, kb, phi0, &format!("random hinge {i}")));
    }
    eprintln!("worst relative Hessian error on random hinges: {worst:e}");
}

#[test]
fn closed_form_matches_hyper_dual_near_flat_and_folded() {
    let mut rng = Rng::new(42);
    let pi = std::f64::consts::PI;
    let thetas = [
        0.0,
        1e-8,
        -1e-8,
        1e-4,
        pi,
        -pi,
        pi + 1e-8,
        pi - 1e-8,
        pi + 1e-4,
        pi - 1e-4,
        0.5 * pi,
        -0.5 * pi,
    ];
    for &theta in &thetas {
        for phi0 in [0.0, 0.3, -1.0, pi, 2.0] {
            for rep in 0..5 {
                let x = hinge_at(theta, &mut rng);
                compare(
                    &x,
                    1.7,
                    phi0,
                    &format!("theta {theta} phi0 {phi0} rep {rep}"),
                );
            }
        }
    }
}

#[test]
fn closed_form_covers_phi_zero_and_pi() {
    // The set of test hinges reaches both cos(phi) = 1 and cos(phi) = -1.
    let mut rng = Rng::new(7);
    let (c0, _) = dihedral::cos_sin_phi(&hinge_at(0.0, &mut rng));
    let (c1, _) = dihedral::cos_sin_phi(&hinge_at(std::f64::consts::PI, &mut rng));
    assert!((c0.abs() - 1.0).abs() < 1e-12 && (c1.abs() - 1.0).abs() < 1e-12);
    assert!(c0 * c1 < 0.0);
}

#[test]
fn closed_form_matches_hyper_dual_at_large_and_small_scale() {
    // Coordinates of order 750 (thesis's ABAQUS sample) and of order 1e-3.
    let mut rng = Rng::new(99);
    for scale in [1e-3, 1.0, 750.0] {
        for _ in 0..200 {
            let offset = Vector3::new(750.0, -320.0, 15.0) * (scale / 750.0);
            let x: dihedral::HingeNodes =
                std::array::from_fn(|_| rng.signed_vector() * scale + offset);
            if !well_conditioned(&x.map(|p| (p - offset) / scale)) {
                continue;
            }
            compare(&x, 2.0, 0.4, &format!("scale {scale}"));
        }
    }
}

#[test]
fn degenerate_hinges_have_zero_hessian() {
    let p = Vector3::new(0.3, 0.2, 0.1);
    let e = Vector3::new(1.0, 0.0, 0.0);
    let cases: [dihedral::HingeNodes; 3] = [
        // zero-length shared edge
        [
            Vector3::new(0.0, 1.0, 0.0),
            p,
            p,
            Vector3::new(0.0, 0.0, 1.0),
        ],
        // wing 1 collinear with the edge
        [p + e * 2.0, p, p + e, Vector3::new(0.0, 0.0, 1.0)],
        // wing 2 collinear with the edge
        [Vector3::new(0.0, 1.0, 0.0), p, p + e, p - e],
    ];
    for (i, x) in cases.iter().enumerate() {
        assert!(dihedral::is_degenerate(x));
        let (en, g, h) = dihedral_hessian::energy_gradient_hessian(x, 1.5, 0.2);
        assert_eq!(en, 1.5, "case {i}: energy must be kb");
        assert!(
            g.iter().all(|&v| v == 0.0) && h.iter().all(|&v| v == 0.0),
            "case {i}"
        );
        let (_, gd, hd) = dihedral::energy_gradient_hessian_dual(x, 1.5, 0.2);
        assert!(
            gd.iter().all(|&v| v == 0.0) && hd.iter().all(|&v| v == 0.0),
            "case {i}"
        );
    }
}

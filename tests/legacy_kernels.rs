//! Kernel-level tests of the legacy bond and dihedral (issue 2): a second,
//! independent derivation of the hinge energy, the angle convention, flat and
//! folded hinges, and the degenerate guards.

mod legacy_support;

use dsm::kernels::{bond, dihedral};
use legacy_support::{max_abs, max_abs_diff, Jitter};
use nalgebra::{SVector, Vector3};
use num_dual::{hessian, Dual2SVec64, DualNum};
use std::f64::consts::PI;

/// Second derivation of the hinge energy: project the wings onto the plane
/// normal to the shared edge and take the signed angle between the projections
/// with `atan2`, then `E = kb (1 + cos(phi - phi0))` evaluated with a cosine.
/// Shares no code with the kernel (which works with the cross products a, b).
fn hinge_energy_by_projection<T: DualNum<Primitive = f64>>(x: &[T; 12], kb: f64, phi0: f64) -> T {
    let p = |k: usize| [x[3 * k].clone(), x[3 * k + 1].clone(), x[3 * k + 2].clone()];
    let sub = |a: [T; 3], b: [T; 3]| -> [T; 3] {
        [
            a[0].clone() - b[0].clone(),
            a[1].clone() - b[1].clone(),
            a[2].clone() - b[2].clone(),
        ]
    };
    let dot = |a: &[T; 3], b: &[T; 3]| -> T {
        a[0].clone() * b[0].clone() + a[1].clone() * b[1].clone() + a[2].clone() * b[2].clone()
    };
    let e = sub(p(2), p(1));
    let elen = dot(&e, &e).sqrt();
    let ehat: [T; 3] = std::array::from_fn(|d| e[d].clone() / elen.clone());
    let perp = |u: [T; 3]| -> [T; 3] {
        let along = dot(&u, &ehat);
        std::array::from_fn(|d| u[d].clone() - ehat[d].clone() * along.clone())
    };
    let u = perp(sub(p(0), p(1)));
    let w = perp(sub(p(3), p(2)));
    let cross = [
        u[1].clone() * w[2].clone() - u[2].clone() * w[1].clone(),
        u[2].clone() * w[0].clone() - u[0].clone() * w[2].clone(),
        u[0].clone() * w[1].clone() - u[1].clone() * w[0].clone(),
    ];
    let phi = dot(&ehat, &cross).atan2(dot(&u, &w));
    ((phi - phi0).cos() + 1.0) * kb
}

fn by_projection(
    x: &dihedral::HingeNodes,
    kb: f64,
    phi0: f64,
) -> (f64, SVector<f64, 12>, nalgebra::SMatrix<f64, 12, 12>) {
    let flat = SVector::<f64, 12>::from_iterator(x.iter().flat_map(|p| p.iter().copied()));
    hessian(
        |v: SVector<Dual2SVec64<12>, 12>| {
            let arr: [Dual2SVec64<12>; 12] = std::array::from_fn(|i| v[i]);
            hinge_energy_by_projection(&arr, kb, phi0)
        },
        &flat,
    )
}

/// A hinge with shared edge along x from (0,0,0) to (1.2,0,0), wing 1 in the
/// xy-plane and wing 2 rotated by `psi` about the edge: psi = 0 folds the wings
/// onto each other, psi = pi lays the hinge flat.
fn hinge(psi: f64) -> dihedral::HingeNodes {
    [
        Vector3::new(0.3, 1.0, 0.0),
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.2, 0.0, 0.0),
        Vector3::new(0.8, 0.9 * psi.cos(), 0.9 * psi.sin()),
    ]
}

fn random_hinge(j: &mut Jitter) -> dihedral::HingeNodes {
    let mut h = hinge(PI * j.next());
    for p in &mut h {
        for d in 0..3 {
            p[d] += 0.2 * j.next();
        }
    }
    h
}

#[test]
fn hyperdual_hessian_agrees_with_a_second_derivation() {
    let mut j = Jitter::new(42);
    for trial in 0..50 {
        let x = random_hinge(&mut j);
        let (kb, phi0) = (1.0 + j.next().abs(), PI * j.next());
        let (e, g, h) = dihedral::energy_gradient_hessian_dual(&x, kb, phi0);
        let (e2, g2, h2) = by_projection(&x, kb, phi0);
        assert!((e - e2).abs() <= 1e-13 * kb, "trial {trial}: {e} vs {e2}");
        assert!(
            max_abs_diff(g.as_slice(), g2.as_slice()) <= 1e-13 * max_abs(g2.as_slice()).max(kb)
        );
        let scale = max_abs(h2.as_slice());
        let diff = max_abs_diff(h.as_slice(), h2.as_slice());
        assert!(
            diff <= 1e-13 * scale,
            "trial {trial}: rel {:e}",
            diff / scale
        );
        // the closed-form gradient (thesis / LAMMPS force expressions) agrees too
        let (ec, gc) = dihedral::energy_gradient(&x, kb, phi0);
        assert!((ec - e).abs() <= 1e-14 * kb);
        assert!(max_abs_diff(gc.as_slice(), g.as_slice()) <= 1e-13 * max_abs(g.as_slice()).max(kb));
    }
}

#[test]
fn angle_convention_matches_design_contract() {
    // Oracle: the construction angle psi. the legacy dihedral (README, Conventions): cos(phi) = a.b/(|a||b|);
    // with wings folded onto each other (psi = 0) a and b are parallel.
    for &psi in &[0.0, 0.3, 1.0, PI / 2.0, 2.5, PI, -2.0] {
        let (c, s) = dihedral::cos_sin_phi(&hinge(psi));
        assert!((c - psi.cos()).abs() < 1e-14, "psi {psi}: cos {c}");
        assert!(
            (s.abs() - psi.sin().abs()).abs() < 1e-14,
            "psi {psi}: sin {s}"
        );
    }
    // flat rest hinge with phi0 = 0 has zero energy (phi = pi)
    assert!(dihedral::energy(&hinge(PI), 2.0, 0.0).abs() < 1e-15);
    // phi0 = pi makes the flat state the maximum 2 kb
    assert!((dihedral::energy(&hinge(PI), 2.0, PI) - 4.0).abs() < 1e-14);
    // swapping only the edge nodes flips the sign of phi
    let x = hinge(1.0);
    let swapped = [x[0], x[2], x[1], x[3]];
    let (_, s1) = dihedral::cos_sin_phi(&x);
    let (_, s2) = dihedral::cos_sin_phi(&swapped);
    assert!((s1 + s2).abs() < 1e-14 && s1.abs() > 0.5);
}

/// Flat (phi = ±pi), folded (phi = 0) and nearly flat hinges: everything finite,
/// the gradient matches central differences of the energy and the Hessian
/// matches central differences of the gradient and the second derivation.
#[test]
fn flat_folded_and_nearly_flat_hinges_are_smooth() {
    let cases = [0.0, PI, -PI, PI - 1e-8, PI + 1e-8, 1e-8, -1e-8];
    for &psi in &cases {
        for &phi0 in &[0.0, 0.4, -2.0, PI] {
            let x = hinge(psi);
            let kb = 1.7;
            let (e, g, h) = dihedral::energy_gradient_hessian_dual(&x, kb, phi0);
            assert!(
                e.is_finite() && g.iter().all(|v| v.is_finite()) && h.iter().all(|v| v.is_finite())
            );
            let (_, _, h2) = by_projection(&x, kb, phi0);
            assert!(
                max_abs_diff(h.as_slice(), h2.as_slice()) <= 1e-12 * max_abs(h2.as_slice()).max(kb)
            );
            let step = 1e-6;
            for i in 0..12 {
                let mut xp = x;
                xp[i / 3][i % 3] += step;
                let (ep, gp) = dihedral::energy_gradient(&xp, kb, phi0);
                let mut xm = x;
                xm[i / 3][i % 3] -= step;
                let (em, gm) = dihedral::energy_gradient(&xm, kb, phi0);
                let fd = (ep - em) / (2.0 * step);
                assert!(
                    (fd - g[i]).abs() < 1e-8 * kb,
                    "psi {psi} phi0 {phi0} dof {i}: {fd} vs {}",
                    g[i]
                );
                for r in 0..12 {
                    let fdh = (gp[r] - gm[r]) / (2.0 * step);
                    assert!(
                        (fdh - h[(r, i)]).abs() < 1e-6 * kb,
                        "psi {psi} H({r},{i}) {fdh} vs {}",
                        h[(r, i)]
                    );
                }
            }
        }
    }
}

#[test]
fn degenerate_hinges_give_kb_and_no_force() {
    let kb = 2.5;
    let ok = hinge(1.0);
    let zero_edge = [ok[0], ok[1], ok[1], ok[3]];
    let collinear_wing1 = [Vector3::new(0.6, 0.0, 0.0), ok[1], ok[2], ok[3]];
    let collinear_wing2 = [ok[0], ok[1], ok[2], Vector3::new(-3.0, 0.0, 0.0)];
    for (name, x) in [
        ("zero edge", zero_edge),
        ("wing 1", collinear_wing1),
        ("wing 2", collinear_wing2),
    ] {
        assert!(dihedral::is_degenerate(&x), "{name}");
        for phi0 in [0.0, 1.0] {
            let (e, g) = dihedral::energy_gradient(&x, kb, phi0);
            assert_eq!(e, kb, "{name}");
            assert!(g.iter().all(|&v| v == 0.0), "{name}: {g:?}");
            let (e2, g2, h2) = dihedral::energy_gradient_hessian_dual(&x, kb, phi0);
            assert_eq!(e2, kb);
            assert!(g2.iter().chain(h2.iter()).all(|&v| v == 0.0), "{name}");
        }
    }
    assert!(!dihedral::is_degenerate(&ok));
}

#[test]
fn zero_length_bond_has_no_force_and_a_finite_hessian() {
    let p = Vector3::new(0.3, -1.0, 2.0);
    let (ks, r0) = (4.0, 0.7);
    let (e, g, h) = bond::energy_gradient_hessian(&p, &p, ks, r0);
    assert_eq!(e, ks * r0 * r0);
    assert!(g.iter().all(|&v| v == 0.0));
    // documented: the Hessian of the regular part ks r^2, i.e. 2 ks [I -I; -I I]
    for r in 0..6 {
        for c in 0..6 {
            let want = if r == c {
                2.0 * ks
            } else if r % 3 == c % 3 {
                -2.0 * ks
            } else {
                0.0
            };
            assert_eq!(h[(r, c)], want);
        }
    }
    let (e2, g2, h2) = bond::energy_gradient_hessian_dual(&p, &p, ks, r0);
    assert_eq!(e2, e);
    assert!(g2.iter().all(|&v| v == 0.0));
    assert!(max_abs_diff(h.as_slice(), h2.as_slice()) == 0.0);
}

#[test]
fn closed_form_bond_hessian_agrees_with_hyperdual() {
    let mut j = Jitter::new(1);
    for _ in 0..50 {
        let xi = Vector3::new(j.next(), j.next(), j.next());
        let xj = Vector3::new(j.next(), j.next(), j.next()) * 2.0;
        let (ks, r0) = (1.0 + j.next().abs(), 0.5 + j.next().abs());
        let (e, g, h) = bond::energy_gradient_hessian(&xi, &xj, ks, r0);
        let (e2, g2, h2) = bond::energy_gradient_hessian_dual(&xi, &xj, ks, r0);
        assert!((e - e2).abs() <= 1e-14 * e2.abs().max(1.0));
        assert!(
            max_abs_diff(g.as_slice(), g2.as_slice()) <= 1e-14 * max_abs(g2.as_slice()).max(ks)
        );
        assert!(max_abs_diff(h.as_slice(), h2.as_slice()) <= 1e-13 * max_abs(h2.as_slice()));
    }
}

#[test]
fn model_reports_degenerate_elements_and_stays_finite() {
    use dsm::network::{BondTerm, DihedralTerm};
    let model = dsm::Model::new(4)
        .with_term(BondTerm::new(
            vec![[0, 1], [1, 2]],
            vec![0, 0],
            vec![1.0],
            vec![1.0],
        ))
        .unwrap()
        .with_term(DihedralTerm::new(
            vec![[0, 1, 2, 3]],
            vec![0],
            vec![1.0],
            vec![0.0],
        ))
        .unwrap();
    // nodes 1 and 2 coincide: zero bond 1 and zero hinge edge
    let x = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 0.0];
    let bad = model.degenerate_elements(&x).unwrap();
    let names: Vec<_> = bad.iter().map(|d| (d.term, d.element)).collect();
    assert_eq!(names, vec![("bond", 1), ("dihedral", 0)]);
    let mut g = vec![0.0; 12];
    let e = model.energy_gradient(&x, &mut g).unwrap();
    assert!(e.is_finite() && g.iter().all(|v| v.is_finite()));
    let mut h = vec![0.0; 144];
    model.hessian_dense(&x, &mut h).unwrap();
    assert!(h.iter().all(|v| v.is_finite()));
}

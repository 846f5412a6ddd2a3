//! Hinge bending (thesis §2.3.2.1): derivatives, invariances, rest state,
//! and the cylinder test that fixes its constant k = D L² / (A1 + A2).

mod shell_common;
use shell_common::*;

use dsm::mesh::{rectangle_equilateral, wrap_cylinder, wrap_sphere};
use dsm::shell::hinge::HingeTerm;
use dsm::shell::{bending_model, Bending, Koiter};
use dsm::Term;
use nalgebra::Vector3;

fn mat(nu: f64) -> Koiter {
    Koiter::new(1.0e4, nu, 0.3).unwrap()
}

#[test]
fn derivatives_match_fd() {
    let mesh = rectangle_equilateral(4, 4, 1.0).map_points(|[x, y, _]| [x, y, 0.2 * (x - y).sin()]);
    let mut model = bending_model(&mesh, mat(0.3), Bending::Hinge).unwrap();
    let x = perturb(&mesh.coordinates(), 0.3, 7);
    check_gradient(&model, &x, 1.0, 1e-7);
    check_hessian(&mut model, &x, 1.0, 1e-12, 1e-6);
}

#[test]
fn zero_at_curved_rest_and_rigid_invariance() {
    let mesh = dsm::mesh::cylinder(12, 6, 2.0, 3.0);
    let model = bending_model(&mesh, mat(0.3), Bending::Hinge).unwrap();
    let x0 = mesh.coordinates();
    let mut g = vec![0.0; model.ndof()];
    let e0 = model.energy_gradient(&x0, &mut g).unwrap();
    assert!(e0.abs() < 1e-10, "rest energy {e0}");
    assert!(g.iter().all(|v| v.abs() < 1e-8), "rest gradient not zero");
    let x = perturb(&x0, 0.2, 9);
    let (e, er) = (model.energy(&x).unwrap(), model.energy(&rigid(&x)).unwrap());
    assert!(((e - er) / e).abs() < 1e-10, "{e} vs rotated {er}");
}

/// Koiter energy density D/(2R²) of the isometric cylinder (any nu), integrated
/// over the area the hinges represent, sum (A1 + A2)/3. Equilateral mesh 40 x 40,
/// edge 1, R = 160, both lattice orientations; tolerance 1.5 % (boundary hinges
/// and O(a/R) terms; measured 0.3 % and 0.85 %).
#[test]
fn cylinder_fixes_the_constant() {
    for nu in [0.0, 0.3] {
        let m = mat(nu);
        let flat = rectangle_equilateral(40, 40, 1.0);
        for rotate in [false, true] {
            let flat = if rotate {
                flat.clone().map_points(|[x, y, z]| [y, x, z])
            } else {
                flat.clone()
            };
            let term = HingeTerm::new(&flat.coordinates(), &flat.triangles, m).unwrap();
            let bent = wrap_cylinder(flat.clone(), 160.0);
            let x = bent.coordinates();
            let e: f64 = (0..term.len()).map(|h| term.energy(h, &x)).sum();
            let p = |i: usize| Vector3::from(flat.points[i]);
            let area: f64 = (0..term.len())
                .map(|h| {
                    let [w1, i, j, w2] = term.nodes(h).try_into().unwrap();
                    let a1 = 0.5 * (p(i) - p(w1)).cross(&(p(j) - p(w1))).norm();
                    let a2 = 0.5 * (p(j) - p(w2)).cross(&(p(i) - p(w2))).norm();
                    (a1 + a2) / 3.0
                })
                .sum();
            let want = m.bending_stiffness() / (2.0 * 160.0f64.powi(2)) * area;
            assert!(
                ((e - want) / want).abs() < 1.5e-2,
                "nu {nu} rotate {rotate}: {e} vs {want}"
            );
        }
    }
}

/// On a sphere the hinge model gives (2/3) D/R² per unit area for any nu (module
/// docs), i.e. Koiter's D(1+nu)/R² only at nu = -1/3. Reference: that value (an
/// independent probe over three refinements gave 0.6656 D/R²); tolerance 1 %.
#[test]
fn sphere_has_no_poisson_dependence() {
    let flat = rectangle_equilateral(30, 30, 1.0).map_points(|[x, y, z]| [x - 15.0, y - 13.0, z]);
    let r = 60.0;
    let bent = wrap_sphere(flat.clone(), r);
    for nu in [0.0, -1.0 / 3.0] {
        let m = mat(nu);
        let term = HingeTerm::new(&flat.coordinates(), &flat.triangles, m).unwrap();
        let x = bent.coordinates();
        let e: f64 = (0..term.len()).map(|h| term.energy(h, &x)).sum();
        let area: f64 = (0..term.len()).map(|h| term.stiffness(h)).sum::<f64>();
        // sum of (A1 + A2)/3 = sum D L^2 / (3 k) with L = 1 on this mesh
        let area_rep: f64 = (0..term.len())
            .map(|h| m.bending_stiffness() / (3.0 * term.stiffness(h)))
            .sum();
        assert!(area > 0.0);
        let want = 2.0 * m.bending_stiffness() / (3.0 * r * r) * area_rep;
        assert!(((e - want) / want).abs() < 1e-2, "nu {nu}: {e} vs {want}");
        if nu < -0.3 {
            let koiter = m.bending_stiffness() * (1.0 + nu) / (r * r) * area_rep;
            assert!(((e - koiter) / koiter).abs() < 1e-2);
        }
    }
}

//! Koiter membrane (thesis §2.3.1): exactness for homogeneous strain, a second
//! derivation of the coefficients (eqs. 2.30–2.36), derivatives, invariances,
//! degenerate triangles.

mod shell_common;
use shell_common::*;

use dsm::mesh::{rectangle_equilateral, rectangle_regular, TriMesh};
use dsm::shell::membrane::MembraneTerm;
use dsm::shell::{shell_model, Bending, Koiter};
use dsm::{Model, Status};
use nalgebra::{Matrix2, Matrix3x2, Vector3};

fn membrane_model(mesh: &TriMesh, mat: Koiter) -> Model {
    shell_model(mesh, mat, Bending::None).unwrap()
}

/// Reference: Koiter's W_m = (Y/2)[(1-nu) tr(e^2) + nu (tr e)^2] of the exact
/// Green strain e = (F^T F - I)/2 of a homogeneous deformation, times the area.
#[test]
fn homogeneous_stretch_and_shear_exact_for_any_poisson() {
    let meshes = [
        rectangle_regular(6, 5, 3.0, 2.0),
        rectangle_equilateral(6, 5, 0.5),
        dsm::mesh::rectangle_irregular(7, 6, 3.0, 2.0, 0.3, 11),
    ];
    let gradients = [
        Matrix3x2::new(1.1, 0.0, 0.0, 0.95, 0.0, 0.0), // biaxial stretch
        Matrix3x2::new(1.0, 0.2, 0.0, 1.0, 0.0, 0.0),  // simple shear
        Matrix3x2::new(1.05, -0.1, 0.07, 0.9, 0.3, 0.2), // general, out of plane too
    ];
    for mesh in &meshes {
        let area: f64 = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|n| Vector3::from(mesh.points[n]));
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum();
        for nu in [-0.3, 0.0, 0.3, 0.49] {
            let mat = Koiter::new(2.0e3, nu, 0.1).unwrap();
            let model = membrane_model(mesh, mat);
            for f in &gradients {
                let x: Vec<f64> = mesh
                    .points
                    .iter()
                    .flat_map(|p| {
                        let q = f * nalgebra::Vector2::new(p[0], p[1]);
                        [q.x, q.y, q.z]
                    })
                    .collect();
                let e = 0.5 * (f.transpose() * f - Matrix2::identity());
                let w = mat.membrane_density(e[(0, 0)], e[(0, 1)], e[(1, 1)]);
                let got = model.energy(&x).unwrap();
                let want = w * area;
                assert!(
                    ((got - want) / want).abs() < 1e-11,
                    "nu {nu}: energy {got} vs Koiter {want}"
                );
            }
        }
    }
}

/// Second derivation: eqs. 2.30–2.36 of the thesis, coded from the printed T-vector formulas.
#[test]
fn coefficients_match_thesis_eqs_2_30_to_2_36() {
    let x = [
        Vector3::new(0.1, -0.2, 0.3),
        Vector3::new(1.3, 0.1, 0.5),
        Vector3::new(0.4, 0.9, -0.2),
    ];
    let mat = Koiter::new(7.0, 0.27, 0.4).unwrap();
    let rest: Vec<f64> = x.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    let term = MembraneTerm::new(&rest, &[[0, 1, 2]], mat).unwrap();
    let a = term.coefficient_matrix(0);
    // thesis numbering 1..3 = our 0..2, V_ij = X_i - X_j
    let v = |i: usize, j: usize| x[i] - x[j];
    let n = v(1, 0).cross(&v(2, 1)).normalize();
    let t = [v(2, 1).cross(&n), v(0, 2).cross(&n), v(1, 0).cross(&n)];
    let area = 0.5 * v(1, 0).cross(&v(2, 1)).norm();
    let nu = mat.poisson;
    let d = |i: usize, j: usize| t[i].dot(&t[j]);
    let star = |i: usize, j: usize| -> f64 {
        match (i, j) {
            (0, 0) => (nu + 1.0) * d(1, 2).powi(2) - (nu - 1.0) * d(1, 1) * d(2, 2),
            (1, 1) => (nu + 1.0) * d(0, 2).powi(2) - (nu - 1.0) * d(0, 0) * d(2, 2),
            (2, 2) => (nu + 1.0) * d(0, 1).powi(2) - (nu - 1.0) * d(0, 0) * d(1, 1),
            (0, 1) | (1, 0) => (nu + 1.0) * d(0, 2) * d(1, 2) - (nu - 1.0) * d(0, 1) * d(2, 2),
            (0, 2) | (2, 0) => (nu + 1.0) * d(0, 1) * d(1, 2) - (nu - 1.0) * d(0, 2) * d(1, 1),
            _ => (nu + 1.0) * d(0, 1) * d(0, 2) - (nu - 1.0) * d(0, 0) * d(1, 2),
        }
    };
    let c = mat.young * mat.thickness / (128.0 * (1.0 - nu * nu) * area.powi(4));
    for i in 0..3 {
        for j in 0..3 {
            let want = c * star(i, j);
            assert!(
                (a[i][j] - want).abs() < 1e-12 * a[0][0].abs(),
                "a_{}{}: {} vs eq. 2.3x {}",
                i + 1,
                j + 1,
                a[i][j],
                want
            );
        }
    }
}

#[test]
fn derivatives_match_fd_and_hyperdual() {
    let mesh = rectangle_equilateral(4, 3, 1.0).map_points(|[x, y, _]| [x, y, 0.1 * x * y]);
    let mut model = membrane_model(&mesh, Koiter::new(10.0, 0.3, 0.2).unwrap());
    let x = perturb(&mesh.coordinates(), 0.2, 3);
    check_gradient(&model, &x, 1.0, 1e-7);
    check_hessian(&mut model, &x, 1.0, 1e-12, 1e-6);
}

#[test]
fn rigid_motion_invariance_and_zero_at_curved_rest() {
    let mesh = dsm::mesh::cylinder(10, 6, 2.0, 3.0);
    let model = membrane_model(&mesh, Koiter::new(10.0, 0.3, 0.2).unwrap());
    let x0 = mesh.coordinates();
    let mut g = vec![0.0; model.ndof()];
    let e0 = model.energy_gradient(&x0, &mut g).unwrap();
    assert!(e0.abs() < 1e-20, "rest energy {e0}");
    assert!(g.iter().all(|v| v.abs() < 1e-12), "rest gradient not zero");
    let x = perturb(&x0, 0.1, 5);
    let e = model.energy(&x).unwrap();
    let er = model.energy(&rigid(&x)).unwrap();
    assert!(((e - er) / e).abs() < 1e-10, "{e} vs rotated {er}");
}

#[test]
fn degenerate_triangles() {
    // zero-area rest triangle: clear error naming triangle 2 (1-based)
    let mesh = TriMesh {
        points: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
        ],
        triangles: vec![[0, 1, 2], [0, 1, 3]],
    };
    let err = MembraneTerm::new(
        &mesh.coordinates(),
        &mesh.triangles,
        Koiter::new(1.0, 0.3, 0.1).unwrap(),
    )
    .unwrap_err();
    assert_eq!(err.status, Status::InvalidArgument);
    assert!(err.message.contains("triangle 2"), "{}", err.message);
    // collapsed deformed triangle: finite energy, gradient, Hessian
    let mesh = rectangle_regular(1, 1, 1.0, 1.0);
    let model = membrane_model(&mesh, Koiter::new(1.0, 0.3, 0.1).unwrap());
    let x = vec![0.0; model.ndof()];
    let mut g = vec![0.0; model.ndof()];
    let e = model.energy_gradient(&x, &mut g).unwrap();
    assert!(e.is_finite() && e > 0.0);
    let h = dense_hessian(&model, &x);
    assert!(h.iter().all(|v| v.is_finite()));
    // bad material
    assert_eq!(
        Koiter::new(1.0, 0.6, 0.1).unwrap_err().status,
        Status::InvalidArgument
    );
    assert_eq!(
        Koiter::new(f64::NAN, 0.3, 0.1).unwrap_err().status,
        Status::NonFinite
    );
}

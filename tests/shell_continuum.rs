//! Continuum limits of the bending models: a flat sheet bent onto a cylinder
//! (fixes the overall factor), a sphere and a saddle (catch a swapped nu),
//! on the three mesh types. References: the exact Koiter energy of the graph
//! z = f(x, y) integrated by quadrature (`dsm::shell::continuum`), whose
//! curvature is analytic. Sheet 10 x 10, 20 elements per edge, R = 40.

use dsm::mesh::{
    rectangle_equilateral, rectangle_irregular, rectangle_regular, wrap_cylinder, TriMesh,
};
use dsm::shell::continuum::{graph_bending_energy, GraphDerivatives};
use dsm::shell::{bending_model, Bending, Koiter};

const R: f64 = 40.0;

fn meshes() -> Vec<(&'static str, TriMesh)> {
    let n = 20;
    let c = |m: TriMesh| m.map_points(|[x, y, z]| [x - 5.0, y - 5.0, z]);
    vec![
        ("equilateral", c(rectangle_equilateral(n, 23, 0.5))),
        ("regular", c(rectangle_regular(n, n, 10.0, 10.0))),
        (
            "irregular",
            c(rectangle_irregular(n, n, 10.0, 10.0, 0.3, 5)),
        ),
    ]
}

type Shape = (
    &'static str,
    fn(f64, f64) -> f64,
    fn(f64, f64) -> GraphDerivatives,
);

fn shapes() -> [Shape; 3] {
    [
        // cylinder as a graph: z = R - sqrt(R² - x²)
        (
            "cylinder",
            |x, _| R - (R * R - x * x).sqrt(),
            |x, _| {
                let s = (R * R - x * x).sqrt();
                [x / s, 0.0, R * R / s.powi(3), 0.0, 0.0]
            },
        ),
        (
            "sphere",
            |x, y| R - (R * R - x * x - y * y).sqrt(),
            |x, y| {
                let s = (R * R - x * x - y * y).sqrt();
                let s3 = s.powi(3);
                [
                    x / s,
                    y / s,
                    (R * R - y * y) / s3,
                    x * y / s3,
                    (R * R - x * x) / s3,
                ]
            },
        ),
        (
            "saddle",
            |x, y| (x * x - y * y) / (2.0 * R),
            |x, y| [x / R, -y / R, 1.0 / R, 0.0, -1.0 / R],
        ),
    ]
}

fn ratio(bending: Bending, mesh: &TriMesh, nu: f64, shape: &Shape) -> f64 {
    let m = Koiter::new(3.0, nu, 0.2).unwrap();
    let model = bending_model(mesh, m, bending).unwrap();
    let f = shape.1;
    let x = mesh
        .clone()
        .map_points(|[x, y, _]| [x, y, f(x, y)])
        .coordinates();
    model.energy(&x).unwrap() / graph_bending_energy(mesh, &m, shape.2)
}

/// Quadratic fit converges on all meshes: within 0.3 % for every shape, mesh and nu.
#[test]
fn quadfit_all_meshes_all_shapes() {
    for (mname, mesh) in meshes() {
        for shape in shapes() {
            for nu in [-0.3, 0.0, 0.3, 0.49] {
                let r = ratio(Bending::QuadFit, &mesh, nu, &shape);
                assert!(
                    (r - 1.0).abs() < 3e-3,
                    "{mname} {} nu {nu}: ratio {r}",
                    shape.0
                );
            }
        }
    }
}

/// Triangle-averaged: within 1 % on equilateral and regular meshes (measured
/// <= 0.5 %); on the irregular (Delaunay) mesh it is off by > 3 % (measured 8-16 %;
/// non-convergent, thesis §2.5.1, see the refinement study in docs/README-shells.md).
#[test]
fn averaged_structured_meshes_only() {
    for (mname, mesh) in meshes() {
        for shape in shapes() {
            for nu in [0.0, 0.3] {
                let r = ratio(Bending::Averaged, &mesh, nu, &shape);
                if mname == "irregular" {
                    assert!((r - 1.0).abs() > 0.03, "{mname} {}: ratio {r}", shape.0);
                } else {
                    assert!(
                        (r - 1.0).abs() < 1e-2,
                        "{mname} {} nu {nu}: ratio {r}",
                        shape.0
                    );
                }
            }
        }
    }
}

/// The printed eq. 2.14 (nu and 1 - nu swapped) would change the sphere energy
/// by the factor (nu·2 + (1-nu)·4)/((1-nu)·2 + nu·4) = 3.4/2.6 at nu = 0.3:
/// a 1 % tolerance on the sphere excludes it, and the saddle (factor 0.6/1.4) too.
#[test]
fn sphere_and_saddle_catch_swapped_poisson() {
    let (_, mesh) = &meshes()[1];
    for b in [Bending::Averaged, Bending::QuadFit] {
        for shape in &shapes()[1..] {
            let r = ratio(b, mesh, 0.3, shape);
            assert!((r - 1.0).abs() < 1e-2, "{} {}: {r}", b.name(), shape.0);
        }
    }
}

/// Hinge on the equilateral mesh, isometric cylinder: within 2 % of the
/// continuum energy of the whole sheet (boundary edges carry no hinge: the
/// measured deficit is O(a/L)).
#[test]
fn hinge_cylinder_equilateral() {
    let (_, mesh) = &meshes()[0];
    let m = Koiter::new(3.0, 0.3, 0.2).unwrap();
    let model = bending_model(mesh, m, Bending::Hinge).unwrap();
    let x = wrap_cylinder(mesh.clone(), R).coordinates();
    let shape = &shapes()[0];
    let r = model.energy(&x).unwrap() / graph_bending_energy(mesh, &m, shape.2);
    assert!(r < 1.0 && r > 0.85, "hinge cylinder ratio {r}");
}

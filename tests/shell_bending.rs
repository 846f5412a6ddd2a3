//! Triangle-averaged and quadratic-fit bending: derivatives (FD sweep and
//! hyper-dual), rigid-motion invariance, zero energy/gradient at curved rest
//! shapes, the boundary rule, degenerate triangles.

mod shell_common;
use shell_common::*;

use dsm::mesh::{rectangle_irregular, rectangle_regular, spherical_cap_circular, TriMesh};
use dsm::shell::stencil::stencils;
use dsm::shell::{bending_model, shell_model, Bending, Koiter};
use dsm::Status;

fn mat() -> Koiter {
    Koiter::new(1.0e3, 0.3, 0.2).unwrap()
}

#[test]
fn derivatives_match_fd_and_hyperdual() {
    let mesh = rectangle_irregular(4, 4, 4.0, 4.0, 0.3, 2)
        .map_points(|[x, y, _]| [x, y, 0.3 * (0.7 * x).sin() * y]);
    for b in [Bending::Averaged, Bending::QuadFit] {
        let mut model = bending_model(&mesh, mat(), b).unwrap();
        let x = perturb(&mesh.coordinates(), 0.2, 13);
        check_gradient(&model, &x, 1.0, 1e-7);
        // both methods are hyper-dual here; FD is the independent check
        check_hessian(&mut model, &x, 1.0, 1e-13, 1e-6);
    }
    // full shell (membrane + quadfit): sparse Hessian equals dense
    let model = shell_model(&mesh, mat(), Bending::QuadFit).unwrap();
    let x = perturb(&mesh.coordinates(), 0.2, 17);
    let n = model.ndof();
    let mut h = vec![0.0; n * n];
    model.hessian_dense(&x, &mut h).unwrap();
    let mut sp = dsm::sparse::SparseHessian::new(model.sparse_pattern());
    model.hessian_sparse(&x, &mut sp).unwrap();
    for c in 0..n {
        for r in 0..n {
            assert!((sp.get(r, c) - h[r + n * c]).abs() <= 1e-12 * (1.0 + h[r + n * c].abs()));
        }
    }
}

#[test]
fn zero_at_curved_rest_and_rigid_invariance() {
    let (cap, _) = spherical_cap_circular(5, 3.0, 0.8);
    for b in Bending::ALL {
        let model = shell_model(&cap, mat(), b).unwrap();
        let x0 = cap.coordinates();
        let mut g = vec![0.0; model.ndof()];
        let x = perturb(&x0, 0.1, 21);
        let mut gp = vec![0.0; model.ndof()];
        let escale = model.energy_gradient(&x, &mut gp).unwrap();
        let gscale = gp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // relative to the perturbed state's energy and gradient (round-off only)
        let e0 = model.energy_gradient(&x0, &mut g).unwrap();
        assert!(e0.abs() < 1e-12 * escale, "{}: rest energy {e0}", b.name());
        assert!(
            g.iter().all(|v| v.abs() < 1e-10 * gscale),
            "{}: rest gradient",
            b.name()
        );
        let (e, er) = (model.energy(&x).unwrap(), model.energy(&rigid(&x)).unwrap());
        assert!(
            e > 0.0 && ((e - er) / e).abs() < 1e-9,
            "{}: {e} vs {er}",
            b.name()
        );
    }
}

/// Boundary rule "borrow": every triangle's area is carried by exactly one
/// interior stencil, so the weights sum to the mesh area.
#[test]
fn boundary_rule_conserves_area() {
    let mesh = rectangle_regular(5, 4, 5.0, 4.0);
    let st = stencils(&mesh.coordinates(), &mesh.triangles).unwrap();
    let total: f64 = st.iter().map(|s| s.weight).sum();
    assert!((total - 20.0).abs() < 1e-12, "weights sum {total}");
    assert!(st.iter().all(|s| s.weight >= s.area));
    // a single triangle has no interior triangle: clear error
    let one = rectangle_regular(1, 1, 1.0, 1.0);
    let err = bending_model(&one, mat(), Bending::QuadFit).unwrap_err();
    assert_eq!(err.status, Status::InvalidArgument);
}

#[test]
fn degenerate_triangles() {
    let mut mesh = rectangle_regular(3, 3, 3.0, 3.0);
    // collapse triangle 8 (0-based 7) at rest: move a node onto a neighbour's line
    let bad = mesh.triangles[7];
    mesh.points[bad[2]] = [
        0.5 * (mesh.points[bad[0]][0] + mesh.points[bad[1]][0]),
        0.5 * (mesh.points[bad[0]][1] + mesh.points[bad[1]][1]),
        0.0,
    ];
    for b in Bending::ALL {
        let err = shell_model(&mesh, mat(), b).unwrap_err();
        assert_eq!(err.status, Status::InvalidArgument);
        assert!(err.message.contains("zero rest area"), "{}", err.message);
    }
    // degenerate deformed configuration (all nodes at one point): finite output
    let mesh = rectangle_regular(3, 3, 3.0, 3.0);
    for b in Bending::ALL {
        let model = shell_model(&mesh, mat(), b).unwrap();
        let x = vec![0.5; model.ndof()];
        let mut g = vec![0.0; model.ndof()];
        let e = model.energy_gradient(&x, &mut g).unwrap();
        assert!(
            e.is_finite() && g.iter().all(|v| v.is_finite()),
            "{}",
            b.name()
        );
        let h = dense_hessian(&model, &x);
        assert!(h.iter().all(|v| v.is_finite()), "{}", b.name());
        assert!(!model.degenerate_elements(&x).unwrap().is_empty());
    }
}

/// Six nodes on a conic make the fit singular: the error names the triangle.
#[test]
fn singular_quadfit_stencil_is_an_error() {
    // central triangle and three wings, all on the unit circle
    let p = |t: f64| [t.cos(), t.sin(), 0.0];
    let mesh = TriMesh {
        points: vec![p(0.0), p(2.1), p(4.2), p(1.05), p(3.15), p(5.25)],
        triangles: vec![[0, 1, 2], [2, 1, 4], [0, 2, 5], [1, 0, 3]],
    };
    // node order: c0=0, c1=1, c2=2; wings across (1,2)->4, (2,0)->5, (0,1)->3
    let err = bending_model(&mesh, mat(), Bending::QuadFit).unwrap_err();
    assert!(
        err.message.contains("triangle 1") && err.message.contains("singular"),
        "{}",
        err.message
    );
    // the averaged model has no fit and accepts it
    let model = bending_model(&mesh, mat(), Bending::Averaged).unwrap();
    assert_eq!(model.terms()[0].len(), 1);
}

/// Closed-form quadratic-fit gradient vs the dual-number gradient (a second
/// derivation), on a perturbed irregular mesh: agreement to 1e-12 relative.
#[test]
fn quadfit_closed_gradient_matches_dual() {
    use dsm::shell::quadfit::QuadFitTerm;
    let mesh = rectangle_irregular(5, 5, 5.0, 5.0, 0.3, 4);
    let term = QuadFitTerm::new(&mesh.coordinates(), &mesh.triangles, mat()).unwrap();
    let x = perturb(&mesh.coordinates(), 0.4, 31);
    for e in 0..dsm::Term::len(&term) {
        let nodes = dsm::Term::nodes(&term, e);
        let xl: [f64; 18] = std::array::from_fn(|k| x[3 * nodes[k / 3] + k % 3]);
        let (mut g1, mut g2) = ([0.0; 18], [0.0; 18]);
        let e1 = term.energy_gradient_closed(e, &xl, &mut g1);
        let e2 = term.energy_gradient_dual(e, &xl, &mut g2);
        assert!((e1 - e2).abs() <= 1e-13 * e2.abs().max(1e-300));
        let d = rel_diff(&g2, &g1);
        assert!(d < 1e-12, "element {e}: rel diff {d}");
    }
}

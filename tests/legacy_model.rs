//! Model-level tests of the legacy spring network (issue 2): derivatives against
//! finite differences on curved multi-type meshes, sparse vs dense, symmetry,
//! rigid-motion invariance and the rest-state spectrum.

mod legacy_support;

use dsm::sparse::SparseHessian;
use dsm::topology::network_at_rest;
use dsm::HessianMethod;
use faer::{Mat, Side};
use legacy_support::*;

/// Oracle: central finite differences of the energy (sweep of steps). The best
/// step must reach 1e-8 relative; the message lists the error at every step.
#[test]
fn gradient_matches_central_differences_on_curved_multitype_meshes() {
    for (name, mesh) in fixtures() {
        let arrays = arrays_from_mesh(&mesh, 3, 2);
        let model = build(&arrays);
        let mut x = mesh.coordinates();
        Jitter::new(7).perturb(&mut x, 0.05);
        let sweep = gradient_sweep(&model, &x);
        let (h, err) = sweep.best();
        assert!(
            err < 1e-8,
            "{name}: best step {h:e} err {err:e}; {}",
            sweep.report()
        );
        // and it fails as expected at a too-large step (truncation error dominates)
        assert!(sweep.errors[0].1 > err, "{name}: {}", sweep.report());
    }
}

/// Oracle: central finite differences of the closed-form gradient.
#[test]
fn exact_hessian_matches_differences_of_the_gradient() {
    for (name, mesh) in fixtures() {
        let model = build(&arrays_from_mesh(&mesh, 2, 3));
        let mut x = mesh.coordinates();
        Jitter::new(11).perturb(&mut x, 0.05);
        let h = dense_hessian(&model, &x);
        let sweep = hessian_sweep(&model, &x, &h);
        let (step, err) = sweep.best();
        let scale = max_abs(&h);
        println!(
            "{name}: ndof {} max|H| {scale:.3e}: best max |exact - FD| = {:.2e} (rel. {err:.2e}) \
             at step {step:e}; legacy eps 1e-5: rel. {:.2e}",
            x.len(),
            err * scale,
            sweep.errors[3].1
        );
        assert!(err < 1e-7, "{name}: {}", sweep.report());
    }
}

#[test]
fn hessian_is_symmetric_and_both_methods_agree() {
    for (name, mesh) in fixtures() {
        let mut model = build(&arrays_from_mesh(&mesh, 2, 2));
        let mut x = mesh.coordinates();
        Jitter::new(3).perturb(&mut x, 0.1);
        let n = x.len();
        let fast = dense_hessian(&model, &x);
        model.set_hessian_method(HessianMethod::HyperDual);
        let dual = dense_hessian(&model, &x);
        let scale = max_abs(&dual);
        assert!(max_abs_diff(&fast, &dual) <= 1e-13 * scale, "{name}");
        for c in 0..n {
            for r in 0..c {
                let (a, b) = (fast[r + n * c], fast[c + n * r]);
                assert!(
                    (a - b).abs() <= 1e-14 * scale,
                    "{name}: H({r},{c}) {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn sparse_hessian_and_hessian_vector_product_equal_the_dense_hessian() {
    let mesh = cylinder_fixture();
    let model = build(&arrays_from_mesh(&mesh, 3, 3));
    let mut x = mesh.coordinates();
    Jitter::new(5).perturb(&mut x, 0.05);
    let n = x.len();
    let dense = dense_hessian(&model, &x);
    let mut sparse = SparseHessian::new(model.sparse_pattern());
    model.hessian_sparse(&x, &mut sparse).unwrap();
    let scale = max_abs(&dense);
    for c in 0..n {
        for r in 0..n {
            assert!((sparse.get(r, c) - dense[r + n * c]).abs() <= 1e-14 * scale);
        }
    }
    let mut v: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).cos()).collect();
    Jitter::new(9).perturb(&mut v, 0.5);
    let mut hv = vec![0.0; n];
    model.hessian_vector_product(&x, &v, &mut hv).unwrap();
    let mut hv_sparse = vec![0.0; n];
    sparse.mul_vec(&v, &mut hv_sparse);
    let reference: Vec<f64> = (0..n)
        .map(|r| (0..n).map(|c| dense[r + n * c] * v[c]).sum())
        .collect();
    assert!(max_abs_diff(&hv, &reference) <= 1e-12 * max_abs(&reference));
    assert!(max_abs_diff(&hv_sparse, &reference) <= 1e-12 * max_abs(&reference));
}

fn cylinder_fixture() -> dsm::mesh::TriMesh {
    fixtures().remove(1).1
}

/// Oracle: invariance of the energy under rigid motions; the gradient rotates with the body.
#[test]
fn energy_is_invariant_under_rigid_motions() {
    for (name, mesh) in fixtures() {
        let model = build(&arrays_from_mesh(&mesh, 2, 2));
        let mut x = mesh.coordinates();
        Jitter::new(17).perturb(&mut x, 0.1);
        let rot = nalgebra::Rotation3::from_euler_angles(0.4, -1.1, 2.3);
        let shift = nalgebra::Vector3::new(3.0, -2.0, 0.5);
        let moved: Vec<f64> = x
            .chunks(3)
            .flat_map(|p| {
                let q = rot * nalgebra::Vector3::new(p[0], p[1], p[2]) + shift;
                [q[0], q[1], q[2]]
            })
            .collect();
        let n = x.len();
        let (mut g, mut gm) = (vec![0.0; n], vec![0.0; n]);
        let e = model.energy_gradient(&x, &mut g).unwrap();
        let em = model.energy_gradient(&moved, &mut gm).unwrap();
        assert!((e - em).abs() <= 1e-12 * e.abs(), "{name}: {e} vs {em}");
        let g_rot: Vec<f64> = g
            .chunks(3)
            .flat_map(|p| {
                let q = rot * nalgebra::Vector3::new(p[0], p[1], p[2]);
                [q[0], q[1], q[2]]
            })
            .collect();
        assert!(max_abs_diff(&g_rot, &gm) <= 1e-11 * max_abs(&g), "{name}");
    }
}

/// Oracle: a free body at a stress-free rest state has exactly six zero modes
/// (rigid motions) and is stable otherwise (dense symmetric eigenvalues, faer).
#[test]
fn free_rest_state_has_six_zero_eigenvalues_and_the_rest_positive() {
    for (name, mesh) in fixtures() {
        let model = network_at_rest(&mesh, 5.0, 0.7).unwrap();
        let x = mesh.coordinates();
        let n = x.len();
        let mut g = vec![0.0; n];
        let e = model.energy_gradient(&x, &mut g).unwrap();
        assert!(
            e.abs() < 1e-12 && max_abs(&g) < 1e-10,
            "{name}: not at rest: e={e}"
        );
        let h = dense_hessian(&model, &x);
        let eig = Mat::from_fn(n, n, |r, c| h[r + n * c])
            .self_adjoint_eigenvalues(Side::Lower)
            .unwrap();
        let top = eig[n - 1];
        let zero = eig.iter().filter(|v| v.abs() < 1e-9 * top).count();
        let negative = eig.iter().filter(|&&v| v < -1e-9 * top).count();
        assert_eq!(negative, 0, "{name}: negative eigenvalues {:?}", &eig[..8]);
        assert_eq!(zero, 6, "{name}: eigenvalues {:?}", &eig[..8]);
    }
}

#[test]
fn zero_bonds_or_zero_dihedrals_are_legal() {
    let empty = dsm::network::LegacyInput {
        blist: &[],
        blist_rows: 0,
        blist_cols: 3,
        dlist: &[],
        dlist_rows: 0,
        dlist_cols: 5,
        s: &[],
        r0: &[],
        b: &[],
        phi0: &[],
        nnode: 3,
    }
    .build()
    .unwrap();
    let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let mut g = [1.0; 9];
    assert_eq!(empty.energy_gradient(&x, &mut g).unwrap(), 0.0);
    assert_eq!(g, [0.0; 9]);
    let mut h = [1.0; 81];
    empty.hessian_dense(&x, &mut h).unwrap();
    assert_eq!(h, [0.0; 81]);
}

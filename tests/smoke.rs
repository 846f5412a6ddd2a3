use dsm::mesh::cylinder;
use dsm::topology::network_at_rest;

#[test]
fn smoke_gradient_and_hessian_match_fd() {
    let mesh = cylinder(8, 5, 1.0, 1.5);
    let model = network_at_rest(&mesh, 2.0, 0.3).unwrap();
    let mut x = mesh.coordinates();
    for (k, v) in x.iter_mut().enumerate() {
        *v += 0.05 * ((k as f64 * 1.7).sin());
    }
    let n = model.ndof();
    let mut g = vec![0.0; n];
    let e = model.energy_gradient(&x, &mut g).unwrap();
    assert!(e > 0.0);
    let h_step = 1e-6;
    for i in 0..n {
        let mut xp = x.clone();
        xp[i] += h_step;
        let ep = model.energy(&xp).unwrap();
        xp[i] -= 2.0 * h_step;
        let em = model.energy(&xp).unwrap();
        let fd = (ep - em) / (2.0 * h_step);
        assert!((fd - g[i]).abs() < 1e-6, "dof {i}: fd {fd} vs {}", g[i]);
    }
    let mut h = vec![0.0; n * n];
    model.hessian_dense(&x, &mut h).unwrap();
    let mut hfd = vec![0.0; n * n];
    model
        .hessian_central_difference(&x, 1e-5, &mut hfd)
        .unwrap();
    let max = h
        .iter()
        .zip(&hfd)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(max < 1e-5, "max diff {max}");
    let pattern = model.sparse_pattern();
    let mut sp = dsm::sparse::SparseHessian::new(pattern);
    model.hessian_sparse(&x, &mut sp).unwrap();
    for c in 0..n {
        for r in 0..n {
            assert!((sp.get(r, c) - h[r + n * c]).abs() < 1e-12);
        }
    }
}

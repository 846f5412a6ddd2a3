//! Threaded assembly vs the serial path, fast legacy loops vs the per-element
//! kernels, and the Hessian paths against each other.
//!
//! References: the per-element kernels of `dsm::kernels` (the serial,
//! element-by-element definition of the model), the hyper-dual Hessian
//! (independent automatic differentiation), and dense `H v` products.

mod common;
use common::Rng;

use dsm::kernels::{bond, dihedral};
use dsm::mesh;
use dsm::model::PARALLEL_MIN_ELEMENTS;
use dsm::network::{BondTerm, DihedralTerm};
use dsm::sparse::SparseHessian;
use dsm::term::{node, HessianMethod, Term};
use dsm::topology::Topology;
use dsm::Model;

/// A legacy network on a perturbed cylinder with 3 bond and 4 hinge types,
/// elements in random order, and the evaluation point.
fn scene(n_around: usize, n_along: usize, seed: u64) -> (BondTerm, DihedralTerm, usize, Vec<f64>) {
    let m = mesh::cylinder(n_around, n_along, 1.0, 2.0);
    let topo = Topology::new(m.nnode(), &m.triangles).unwrap();
    let mut rng = Rng::new(seed);
    let mut edges = topo.edges.clone();
    let mut hinges = topo.hinges.clone();
    rng.shuffle(&mut edges);
    rng.shuffle(&mut hinges);
    let btypes: Vec<usize> = edges.iter().map(|_| rng.below(3)).collect();
    let htypes: Vec<usize> = hinges.iter().map(|_| rng.below(4)).collect();
    let bonds = BondTerm::new(edges, btypes, vec![1.0, 2.5, 0.7], vec![0.1, 0.12, 0.09]);
    let dih = DihedralTerm::new(
        hinges,
        htypes,
        vec![0.3, 1.1, 0.05, 2.0],
        vec![0.0, 0.4, -2.9, 3.1],
    );
    let x: Vec<f64> = m
        .coordinates()
        .iter()
        .map(|v| v + 0.02 * (rng.next() - 0.5))
        .collect();
    (bonds, dih, m.nnode(), x)
}

fn model(bonds: &BondTerm, dih: &DihedralTerm, nnode: usize, threads: usize) -> Model {
    let mut m = Model::new(nnode)
        .with_term(bonds.clone())
        .unwrap()
        .with_term(dih.clone())
        .unwrap();
    m.set_threads(threads).unwrap();
    m
}

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Serial per-element reference: the nalgebra kernels, one element at a time.
fn reference(bonds: &BondTerm, dih: &DihedralTerm, x: &[f64]) -> (f64, Vec<f64>) {
    let mut g = vec![0.0; x.len()];
    let mut e = 0.0;
    for (k, &[i, j]) in bonds.pairs().iter().enumerate() {
        let (ks, r0) = bonds.params(k);
        let (en, gl) = bond::energy_gradient(&node(x, i), &node(x, j), ks, r0);
        e += en;
        for d in 0..3 {
            g[3 * i + d] += gl[d];
            g[3 * j + d] += gl[3 + d];
        }
    }
    for (k, q) in dih.quads().iter().enumerate() {
        let (kb, phi0) = dih.params(k);
        let (en, gl) = dihedral::energy_gradient(&q.map(|n| node(x, n)), kb, phi0);
        e += en;
        for (a, &n) in q.iter().enumerate() {
            for d in 0..3 {
                g[3 * n + d] += gl[3 * a + d];
            }
        }
    }
    (e, g)
}

#[test]
fn threaded_energy_gradient_equals_serial_and_kernels() {
    let (bonds, dih, nnode, x) = scene(70, 60, 11);
    assert!(
        bonds.len() + dih.len() >= PARALLEL_MIN_ELEMENTS,
        "scene too small to go parallel"
    );
    let (e_ref, g_ref) = reference(&bonds, &dih, &x);
    let mut g1 = vec![0.0; x.len()];
    let e1 = model(&bonds, &dih, nnode, 1)
        .energy_gradient(&x, &mut g1)
        .unwrap();
    assert!((e1 - e_ref).abs() <= 1e-12 * e_ref.abs(), "{e1} vs {e_ref}");
    assert!(
        rel_diff(&g1, &g_ref) <= 1e-12,
        "{:e}",
        rel_diff(&g1, &g_ref)
    );
    for threads in [2, 3, 0] {
        let m = model(&bonds, &dih, nnode, threads);
        let mut g = vec![0.0; x.len()];
        let e = m.energy_gradient(&x, &mut g).unwrap();
        assert!(
            (e - e1).abs() <= 1e-12 * e1.abs(),
            "threads {threads}: {e} vs {e1}"
        );
        assert!(
            rel_diff(&g, &g1) <= 1e-12,
            "threads {threads}: {:e}",
            rel_diff(&g, &g1)
        );
        let en = m.energy(&x).unwrap();
        assert!(
            (en - e1).abs() <= 1e-12 * e1.abs(),
            "threads {threads} energy: {en} vs {e1}"
        );
        // deterministic for a given thread count
        let mut g2 = vec![0.0; x.len()];
        assert_eq!(m.energy_gradient(&x, &mut g2).unwrap(), e);
        assert_eq!(g2, g);
    }
}

#[test]
fn set_threads_reports_the_count() {
    let mut m = Model::new(3);
    assert_eq!(m.threads(), 1);
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    m.set_threads(3).unwrap();
    // more threads than cores are clamped to the cores (issue 23, item 10)
    assert_eq!(m.threads(), 3.min(cores));
    m.set_threads(0).unwrap();
    assert_eq!(m.threads(), cores);
    m.set_threads(usize::MAX).unwrap();
    assert_eq!(m.threads(), cores);
}

/// A term that only implements the required methods (wraps the bond kernel),
/// so assembly goes through the default `sum_energy` / `add_energy_gradient`.
#[derive(Debug)]
struct PlainBonds(BondTerm);
impl Term for PlainBonds {
    fn name(&self) -> &'static str {
        "plain bond"
    }
    fn len(&self) -> usize {
        self.0.len()
    }
    fn nodes_per_element(&self) -> usize {
        2
    }
    fn nodes(&self, e: usize) -> &[usize] {
        self.0.nodes(e)
    }
    fn energy(&self, e: usize, x: &[f64]) -> f64 {
        self.0.energy(e, x)
    }
    fn energy_gradient(&self, e: usize, x: &[f64], g: &mut [f64]) -> f64 {
        self.0.energy_gradient(e, x, g)
    }
    fn energy_gradient_hessian(
        &self,
        e: usize,
        x: &[f64],
        method: HessianMethod,
        g: &mut [f64],
        h: &mut [f64],
    ) -> f64 {
        self.0.energy_gradient_hessian(e, x, method, g, h)
    }
}

#[test]
fn default_term_methods_thread_like_the_fast_ones() {
    let (bonds, _, nnode, x) = scene(70, 60, 5);
    // the same bonds twice, so that the model is large enough to go parallel
    let fast = Model::new(nnode)
        .with_term(bonds.clone())
        .unwrap()
        .with_term(bonds.clone())
        .unwrap();
    let mut plain = Model::new(nnode)
        .with_term(PlainBonds(bonds.clone()))
        .unwrap()
        .with_term(PlainBonds(bonds.clone()))
        .unwrap()
        .with_term(PlainBonds(BondTerm::new(vec![], vec![], vec![], vec![])))
        .unwrap();
    assert!(2 * bonds.len() >= PARALLEL_MIN_ELEMENTS);
    plain.set_threads(2).unwrap();
    let (mut g1, mut g2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    let e1 = fast.energy_gradient(&x, &mut g1).unwrap();
    let e2 = plain.energy_gradient(&x, &mut g2).unwrap();
    assert!((e1 - e2).abs() <= 1e-12 * e1.abs());
    assert!(rel_diff(&g2, &g1) <= 1e-12);
    let en = plain.energy(&x).unwrap();
    assert!((en - e1).abs() <= 1e-12 * e1.abs());
}

#[test]
fn closed_form_model_hessian_matches_hyper_dual_sparse_and_hvp() {
    let (bonds, dih, nnode, x) = scene(9, 7, 3);
    let mut m = model(&bonds, &dih, nnode, 1);
    let n = m.ndof();
    let mut h_fast = vec![0.0; n * n];
    m.hessian_dense(&x, &mut h_fast).unwrap();
    m.set_hessian_method(HessianMethod::HyperDual);
    let mut h_dual = vec![0.0; n * n];
    m.hessian_dense(&x, &mut h_dual).unwrap();
    assert!(
        rel_diff(&h_fast, &h_dual) <= 1e-13,
        "{:e}",
        rel_diff(&h_fast, &h_dual)
    );
    m.set_hessian_method(HessianMethod::Fastest);
    // sparse refill equals the dense matrix
    let mut sp = SparseHessian::new(m.sparse_pattern());
    m.hessian_sparse(&x, &mut sp).unwrap();
    let scale = h_fast.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for c in 0..n {
        for r in 0..n {
            assert!((sp.get(r, c) - h_fast[r + n * c]).abs() <= 1e-14 * scale);
        }
    }
    // Hessian-vector product equals the dense product
    let v: Vec<f64> = (0..n).map(|k| (0.37 * k as f64).sin()).collect();
    let mut hv = vec![0.0; n];
    m.hessian_vector_product(&x, &v, &mut hv).unwrap();
    let dense_hv: Vec<f64> = (0..n)
        .map(|r| (0..n).map(|c| h_fast[r + n * c] * v[c]).sum())
        .collect();
    assert!(rel_diff(&hv, &dense_hv) <= 1e-13);
    let mut spv = vec![0.0; n];
    sp.mul_vec(&v, &mut spv);
    assert!(rel_diff(&spv, &dense_hv) <= 1e-13);
}

#[test]
fn threaded_sparse_hessian_and_hvp_equal_serial_bit_for_bit() {
    let (bonds, dih, nnode, x) = scene(70, 60, 21);
    let serial = model(&bonds, &dih, nnode, 1);
    let mut sp1 = SparseHessian::new(serial.sparse_pattern());
    serial.hessian_sparse(&x, &mut sp1).unwrap();
    let v: Vec<f64> = (0..x.len()).map(|k| (0.11 * k as f64).cos()).collect();
    let mut hv1 = vec![0.0; x.len()];
    serial.hessian_vector_product(&x, &v, &mut hv1).unwrap();
    // H v from the assembled sparse matrix (independent of the HVP code path)
    let mut spv = vec![0.0; x.len()];
    sp1.mul_vec(&v, &mut spv);
    assert!(rel_diff(&hv1, &spv) <= 1e-13, "{:e}", rel_diff(&hv1, &spv));
    for threads in [2, 3] {
        let m = model(&bonds, &dih, nnode, threads);
        let mut sp = SparseHessian::new(m.sparse_pattern());
        m.hessian_sparse(&x, &mut sp).unwrap();
        assert_eq!(sp.values(), sp1.values(), "threads {threads}");
        let mut hv = vec![0.0; x.len()];
        m.hessian_vector_product(&x, &v, &mut hv).unwrap();
        assert_eq!(hv, hv1, "threads {threads}");
    }
}

#[test]
fn sparse_refill_rejects_a_foreign_pattern_and_keeps_values() {
    let (bonds, dih, nnode, x) = scene(9, 7, 4);
    let m = model(&bonds, &dih, nnode, 1);
    let other = Model::new(nnode).with_term(bonds.clone()).unwrap();
    let mut sp = SparseHessian::new(other.sparse_pattern());
    other.hessian_sparse(&x, &mut sp).unwrap();
    let before = sp.values().to_vec();
    let err = m.hessian_sparse(&x, &mut sp).unwrap_err();
    assert_eq!(err.status, dsm::Status::InvalidArgument);
    assert_eq!(sp.values(), &before[..]);
    // a refill after a successful one gives the same values again
    other.hessian_sparse(&x, &mut sp).unwrap();
    assert_eq!(sp.values(), &before[..]);
}

#[test]
fn dense_hessian_equals_direct_element_scatter() {
    // Reference: element Hessians scattered straight into a dense matrix
    // (independent of the sparse pattern that `hessian_dense` goes through).
    let (bonds, dih, nnode, x) = scene(9, 7, 8);
    let m = model(&bonds, &dih, nnode, 1);
    let n = m.ndof();
    let mut direct = vec![0.0; n * n];
    m.for_each_element_hessian(&x, |nodes, hl| {
        dsm::model::scatter_matrix(nodes, hl, |r, c, v| direct[r + n * c] += v)
    })
    .unwrap();
    let mut h = vec![f64::NAN; n * n];
    m.hessian_dense(&x, &mut h).unwrap();
    assert!(
        rel_diff(&h, &direct) <= 1e-15,
        "{:e}",
        rel_diff(&h, &direct)
    );
}

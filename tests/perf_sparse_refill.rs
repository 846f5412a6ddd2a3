//! The round-2 speed paths: the array bond Hessian kernel, the precomputed
//! `sin/cos(phi0)` hinge Hessian entry point, the counting-sort sparse
//! pattern and the block scatter of the sparse refill.
//!
//! References: the `nalgebra` closed-form bond Hessian and the hyper-dual
//! (`num-dual`) Hessians (independent derivations); for the pattern, the
//! neighbour sets computed independently here with `BTreeSet`s; for the
//! refill, a dense matrix assembled here entry by entry with
//! `Model::for_each_element_hessian` + `scatter_matrix`.

mod common;
use common::Rng;

use std::collections::BTreeSet;

use dsm::kernels::{bond, bond_fast, dihedral_hessian};
use dsm::mesh;
use dsm::model::scatter_matrix;
use dsm::network::{BondTerm, DihedralTerm};
use dsm::sparse::SparseHessian;
use dsm::term::{node, HessianMethod};
use dsm::topology::Topology;
use dsm::Model;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn array_bond_hessian_matches_nalgebra_closed_form_and_hyper_dual() {
    let mut rng = Rng::new(5);
    for case in 0..500 {
        let xi = [rng.next(), rng.next(), rng.next()].map(|v| 4.0 * v - 2.0);
        // case 0: coincident nodes (the r = 0 guard); others random
        let xj = if case == 0 {
            xi
        } else {
            [rng.next(), rng.next(), rng.next()].map(|v| 4.0 * v - 2.0)
        };
        let (ks, r0) = (0.1 + 3.0 * rng.next(), 0.5 * rng.next());
        let (mut g, mut h) = ([0.0; 6], [0.0; 36]);
        let e = bond_fast::energy_gradient_hessian_into(&xi, &xj, ks, r0, &mut g, &mut h);
        let (vi, vj) = (node(&xi, 0), node(&xj, 0));
        let (e_ref, g_ref, h_ref) = bond::energy_gradient_hessian(&vi, &vj, ks, r0);
        let scale = max_abs(h_ref.as_slice());
        assert!((e - e_ref).abs() <= 1e-15 * e_ref.abs().max(1e-300));
        for k in 0..6 {
            assert!((g[k] - g_ref[k]).abs() <= 1e-15 * max_abs(g_ref.as_slice()).max(1e-300));
        }
        for (k, (a, b)) in h.iter().zip(h_ref.as_slice()).enumerate() {
            assert!((a - b).abs() <= 1e-15 * scale, "case {case} entry {k}");
        }
        if case > 0 {
            let (_, _, h_dual) = bond::energy_gradient_hessian_dual(&vi, &vj, ks, r0);
            for (a, b) in h.iter().zip(h_dual.as_slice()) {
                assert!((a - b).abs() <= 1e-13 * scale);
            }
        }
    }
}

#[test]
fn hinge_hessian_with_precomputed_sin_cos_is_the_phi0_path() {
    let mut rng = Rng::new(9);
    for _ in 0..200 {
        let xs: [nalgebra::Vector3<f64>; 4] = std::array::from_fn(|_| {
            nalgebra::Vector3::new(rng.next(), rng.next(), rng.next() - 0.5)
        });
        let (kb, phi0) = (0.1 + rng.next(), 6.0 * rng.next() - 3.0);
        let (mut g1, mut h1) = ([0.0; 12], [0.0; 144]);
        let (mut g2, mut h2) = ([0.0; 12], [0.0; 144]);
        let e1 = dihedral_hessian::energy_gradient_hessian_into(&xs, kb, phi0, &mut g1, &mut h1);
        let (s0, c0) = phi0.sin_cos();
        let e2 =
            dihedral_hessian::energy_gradient_hessian_into_sc(&xs, kb, s0, c0, &mut g2, &mut h2);
        assert_eq!(e1.to_bits(), e2.to_bits());
        assert_eq!(g1, g2);
        assert_eq!(h1.to_vec(), h2.to_vec());
    }
}

/// A cylinder network with random element order and types, plus an extra
/// term whose elements repeat a node, and a few isolated nodes.
fn model() -> (Model, Vec<f64>) {
    let m = mesh::cylinder(9, 7, 1.0, 1.5);
    let topo = Topology::new(m.nnode(), &m.triangles).unwrap();
    let mut rng = Rng::new(17);
    let nnode = m.nnode() + 3; // the last 3 nodes are isolated
    let mut edges = topo.edges.clone();
    let mut hinges = topo.hinges.clone();
    for i in (1..edges.len()).rev() {
        edges.swap(i, rng.below(i + 1));
    }
    for i in (1..hinges.len()).rev() {
        hinges.swap(i, rng.below(i + 1));
    }
    let bt: Vec<usize> = edges.iter().map(|_| rng.below(2)).collect();
    let ht: Vec<usize> = hinges.iter().map(|_| rng.below(3)).collect();
    // a bond from a node to itself (degenerate but legal): its local Hessian
    // has both blocks on the same node block
    let selfish = BondTerm::new(vec![[3, 3], [5, 7]], vec![0, 0], vec![0.4], vec![0.2]);
    let model = Model::new(nnode)
        .with_term(BondTerm::new(edges, bt, vec![1.0, 2.0], vec![0.2, 0.25]))
        .unwrap()
        .with_term(selfish)
        .unwrap()
        .with_term(DihedralTerm::new(
            hinges,
            ht,
            vec![0.3, 1.2, 0.7],
            vec![0.1, -2.5, 3.0],
        ))
        .unwrap();
    let mut x = m.coordinates();
    x.extend_from_slice(&[5.0, 0.0, 0.0, 6.0, 0.0, 0.0, 7.0, 1.0, 0.0]);
    let x = x.iter().map(|v| v + 0.03 * (rng.next() - 0.5)).collect();
    (model, x)
}

#[test]
fn counting_sort_pattern_equals_independent_neighbour_sets() {
    let (model, _) = model();
    let nnode = model.nnode();
    let mut sets: Vec<BTreeSet<usize>> = (0..nnode).map(|n| BTreeSet::from([n])).collect();
    for t in model.terms() {
        for e in 0..t.len() {
            for &b in t.nodes(e) {
                sets[b].extend(t.nodes(e).iter().copied());
            }
        }
    }
    let mut col_ptr = vec![0usize];
    let mut row_idx = Vec::new();
    for s in &sets {
        for _ in 0..3 {
            for &m in s {
                row_idx.extend([3 * m, 3 * m + 1, 3 * m + 2]);
            }
            col_ptr.push(row_idx.len());
        }
    }
    let p = model.sparse_pattern();
    assert_eq!(p.col_ptr(), &col_ptr[..]);
    assert_eq!(p.row_idx(), &row_idx[..]);
}

#[test]
fn block_scatter_refill_equals_entrywise_dense_assembly() {
    let (model, x) = model();
    let n = model.ndof();
    let mut dense = vec![0.0; n * n];
    model
        .for_each_element_hessian(&x, |nodes, h| {
            scatter_matrix(nodes, h, |r, c, v| dense[r + n * c] += v)
        })
        .unwrap();
    let mut sp = SparseHessian::new(model.sparse_pattern());
    // twice: the second refill reuses the spare value array
    for _ in 0..2 {
        model.hessian_sparse(&x, &mut sp).unwrap();
        let scale = max_abs(&dense);
        for c in 0..n {
            for r in 0..n {
                assert!((sp.get(r, c) - dense[r + n * c]).abs() <= 1e-14 * scale);
            }
        }
    }
    // and against the hyper-dual reference path
    let (mut m2, _) = self::model();
    m2.set_hessian_method(HessianMethod::HyperDual);
    let mut sp2 = SparseHessian::new(m2.sparse_pattern());
    m2.hessian_sparse(&x, &mut sp2).unwrap();
    let scale = max_abs(sp2.values());
    for (a, b) in sp.values().iter().zip(sp2.values()) {
        assert!((a - b).abs() <= 1e-13 * scale);
    }
}

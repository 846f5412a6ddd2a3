//! The round-3 speed paths (issue 14): the lane (structure-of-arrays) loops
//! of `BondTerm`/`DihedralTerm` behind `Model::energy` and
//! `Model::energy_gradient`, at 1 and 2 threads, and the sparse refill.
//!
//! Oracles:
//! - the reference kernels `dsm::kernels::dihedral::energy_gradient` and
//!   `dsm::kernels::bond::energy_gradient` (nalgebra, `phi0` passed as an
//!   angle, an independent transcription of the thesis's formulas), summed
//!   here element by element: agreement to ≤ 1e-13 relative;
//! - the scalar round-2 kernel `dihedral_fast::energy_gradient` and the
//!   scalar bond formula, scattered here in element order: the lane loops
//!   must reproduce them bit for bit at 1 thread;
//! - for the refill, the hyper-dual (`num-dual`) element Hessians
//!   (`HessianMethod::HyperDual`), assembled here densely entry by entry.
//!
//! The mesh is a perturbed equilateral sheet (more elements than
//! `PARALLEL_MIN_ELEMENTS`, so 2 threads really split the work) plus
//! isolated hinges that are degenerate (zero shared edge, collinear wing),
//! flat (phi = 0 and ±1e-8) and folded (phi = ±pi and pi - 1e-8).

mod common;
use common::Rng;

use dsm::kernels::{bond, dihedral, dihedral_fast};
use dsm::mesh;
use dsm::model::{scatter_matrix, PARALLEL_MIN_ELEMENTS};
use dsm::network::{BondTerm, DihedralTerm};
use dsm::sparse::SparseHessian;
use dsm::term::node;
use dsm::topology::Topology;
use dsm::{HessianMethod, Model};

/// A legacy network: coordinates, bonds and hinges with per-element types.
struct Net {
    x: Vec<f64>,
    bonds: Vec<[usize; 2]>,
    hinges: Vec<[usize; 4]>,
    ks: Vec<f64>,
    r0: Vec<f64>,
    kb: Vec<f64>,
    phi0: Vec<f64>,
}

/// Four nodes of a hinge with shared edge along x and dihedral angle `phi`
/// between the wings (phi = pi flat in the usual sense); `scale` stretches it.
fn hinge_nodes(phi: f64, edge: f64, wing: f64) -> [[f64; 3]; 4] {
    [
        [0.3, wing, 0.0],
        [0.0, 0.0, 0.0],
        [edge, 0.0, 0.0],
        [0.6, wing * phi.cos(), wing * phi.sin()],
    ]
}

fn network(n: usize, seed: u64) -> Net {
    let m = mesh::rectangle_equilateral(n, n, 1.0);
    let topo = Topology::new(m.nnode(), &m.triangles).unwrap();
    let mut rng = Rng::new(seed);
    let mut x: Vec<f64> = m
        .coordinates()
        .iter()
        .map(|v| v + 0.15 * (rng.next() - 0.5))
        .collect();
    let mut hinges = topo.hinges.clone();
    let mut bonds = topo.edges.clone();
    // isolated special hinges (their own four nodes each)
    let specials: Vec<[[f64; 3]; 4]> = vec![
        hinge_nodes(0.0, 1.0, 1.0),                  // folded onto itself
        hinge_nodes(1e-8, 1.0, 1.0),                 // nearly folded
        hinge_nodes(-1e-8, 1.0, 1.0),                // nearly folded, other side
        hinge_nodes(std::f64::consts::PI, 1.0, 1.0), // flat
        hinge_nodes(std::f64::consts::PI - 1e-8, 1.0, 1.0),
        hinge_nodes(-std::f64::consts::PI + 1e-8, 1.0, 1.0),
        hinge_nodes(1.0, 0.0, 1.0),   // zero shared edge: degenerate
        hinge_nodes(1.0, 1.0, 0.0),   // wings on the edge line: degenerate
        hinge_nodes(2.0, 0.05, 20.0), // long thin wings
    ];
    for s in &specials {
        let base = x.len() / 3;
        for p in s {
            x.extend_from_slice(p);
        }
        hinges.push([base, base + 1, base + 2, base + 3]);
        bonds.push([base + 1, base + 2]);
    }
    // a zero-length bond (r = 0 guard)
    let base = x.len() / 3;
    x.extend_from_slice(&[5.0, 5.0, 5.0, 5.0, 5.0, 5.0]);
    bonds.push([base, base + 1]);
    let nb = bonds.len();
    let nh = hinges.len();
    let ks = (0..nb).map(|_| 0.5 + rng.next()).collect();
    let r0 = (0..nb).map(|_| 0.9 + 0.2 * rng.next()).collect();
    let kb = (0..nh).map(|_| 0.1 + rng.next()).collect();
    let phi0 = (0..nh).map(|_| 0.4 * (rng.next() - 0.5)).collect();
    Net {
        x,
        bonds,
        hinges,
        ks,
        r0,
        kb,
        phi0,
    }
}

impl Net {
    fn nnode(&self) -> usize {
        self.x.len() / 3
    }
    fn model(&self, threads: usize) -> Model {
        let nb = self.bonds.len();
        let nh = self.hinges.len();
        let mut m = Model::new(self.nnode())
            .with_term(BondTerm::new(
                self.bonds.clone(),
                (0..nb).collect(),
                self.ks.clone(),
                self.r0.clone(),
            ))
            .unwrap()
            .with_term(DihedralTerm::new(
                self.hinges.clone(),
                (0..nh).collect(),
                self.kb.clone(),
                self.phi0.clone(),
            ))
            .unwrap();
        m.set_threads(threads).unwrap();
        m
    }
    fn hinge_x(&self, h: &[usize; 4]) -> dihedral::HingeNodes {
        [0, 1, 2, 3].map(|k| node(&self.x, h[k]))
    }
    /// Reference energy and gradient from the nalgebra kernels.
    fn reference(&self) -> (f64, Vec<f64>) {
        let mut g = vec![0.0; self.x.len()];
        let mut e = 0.0;
        for (k, &[i, j]) in self.bonds.iter().enumerate() {
            let (en, gl) =
                bond::energy_gradient(&node(&self.x, i), &node(&self.x, j), self.ks[k], self.r0[k]);
            e += en;
            for d in 0..3 {
                g[3 * i + d] += gl[d];
                g[3 * j + d] += gl[3 + d];
            }
        }
        for (k, h) in self.hinges.iter().enumerate() {
            let (en, gl) = dihedral::energy_gradient(&self.hinge_x(h), self.kb[k], self.phi0[k]);
            e += en;
            for (a, &n) in h.iter().enumerate() {
                for d in 0..3 {
                    g[3 * n + d] += gl[3 * a + d];
                }
            }
        }
        (e, g)
    }
    /// The round-2 scalar loops (scalar kernels, element order, term by term).
    fn scalar(&self) -> (f64, Vec<f64>) {
        let mut g = vec![0.0; self.x.len()];
        let (eb, eh) = self.scalar_ranges(0..self.bonds.len(), 0..self.hinges.len(), &mut g);
        (eb + eh, g)
    }
    /// The scalar loops over a bond range and a hinge range, adding into `g`;
    /// returns the two energies.
    fn scalar_ranges(
        &self,
        bonds: std::ops::Range<usize>,
        hinges: std::ops::Range<usize>,
        g: &mut [f64],
    ) -> (f64, f64) {
        let p = |i: usize| [self.x[3 * i], self.x[3 * i + 1], self.x[3 * i + 2]];
        let mut eb = 0.0;
        for k in bonds {
            let [i, j] = self.bonds[k];
            let (xi, xj) = (p(i), p(j));
            let del = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
            let r = (del[0] * del[0] + del[1] * del[1] + del[2] * del[2]).sqrt();
            let dr = r - self.r0[k];
            eb += self.ks[k] * dr * dr;
            if r > 0.0 {
                let f = 2.0 * self.ks[k] * dr / r;
                for d in 0..3 {
                    g[3 * i + d] += f * del[d];
                }
                for d in 0..3 {
                    g[3 * j + d] -= f * del[d];
                }
            }
        }
        let mut eh = 0.0;
        for k in hinges {
            let h = &self.hinges[k];
            let (sin0, cos0) = self.phi0[k].sin_cos();
            let xs = [p(h[0]), p(h[1]), p(h[2]), p(h[3])];
            let (en, gl) = dihedral_fast::energy_gradient(&xs, self.kb[k], sin0, cos0);
            eh += en;
            for (a, &n) in h.iter().enumerate() {
                for d in 0..3 {
                    g[3 * n + d] += gl[a][d];
                }
            }
        }
        (eb, eh)
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn lane_loops_match_reference_kernels_at_one_and_two_threads() {
    let net = network(110, 0x9E37_79B9_7F4A_7C15);
    assert!(net.bonds.len() + net.hinges.len() > PARALLEL_MIN_ELEMENTS);
    let (e_ref, g_ref) = net.reference();
    let scale = max_abs(&g_ref);
    assert!(scale > 0.0);
    for threads in [1, 2] {
        let model = net.model(threads);
        let mut g = vec![f64::NAN; model.ndof()];
        let e = model.energy_gradient(&net.x, &mut g).unwrap();
        let e_only = model.energy(&net.x).unwrap();
        assert!(
            (e - e_ref).abs() <= 1e-13 * e_ref.abs(),
            "{threads} threads: energy {e} vs reference {e_ref}"
        );
        assert!(
            (e_only - e_ref).abs() <= 1e-13 * e_ref.abs(),
            "{threads} threads: energy-only {e_only} vs reference {e_ref}"
        );
        let d = max_diff(&g, &g_ref);
        assert!(
            d <= 1e-13 * scale,
            "{threads} threads: gradient off by {d:e} (scale {scale:e})"
        );
    }
}

#[test]
fn lane_loops_reproduce_the_scalar_loops_bit_for_bit() {
    let net = network(40, 7);
    let (e_s, g_s) = net.scalar();
    let model = net.model(1);
    let mut g = vec![0.0; model.ndof()];
    let e = model.energy_gradient(&net.x, &mut g).unwrap();
    assert_eq!(e.to_bits(), e_s.to_bits(), "energy {e} vs scalar {e_s}");
    for (k, (a, b)) in g.iter().zip(&g_s).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "gradient entry {k}: {a} vs {b}");
    }
    assert_eq!(model.energy(&net.x).unwrap().to_bits(), e_s.to_bits());
}

#[test]
fn special_hinges_match_the_reference_kernel_one_by_one() {
    // every lane position of a chunk, including a partial last chunk
    let net = network(3, 11);
    for (k, h) in net.hinges.iter().enumerate() {
        let one = Model::new(net.nnode())
            .with_term(DihedralTerm::new(
                vec![*h],
                vec![0],
                vec![net.kb[k]],
                vec![net.phi0[k]],
            ))
            .unwrap();
        let mut g = vec![0.0; one.ndof()];
        let e = one.energy_gradient(&net.x, &mut g).unwrap();
        let (e_ref, g_ref) = dihedral::energy_gradient(&net.hinge_x(h), net.kb[k], net.phi0[k]);
        let scale = max_abs(g_ref.as_slice()).max(net.kb[k]);
        assert!(
            (e - e_ref).abs() <= 1e-13 * e_ref.abs().max(net.kb[k]),
            "hinge {k}"
        );
        for (a, &n) in h.iter().enumerate() {
            for d in 0..3 {
                let (v, r) = (g[3 * n + d], g_ref[3 * a + d]);
                assert!(
                    (v - r).abs() <= 1e-13 * scale,
                    "hinge {k} node {a}: {v} vs {r}"
                );
            }
        }
    }
}

#[test]
fn two_thread_energy_and_gradient_are_deterministic() {
    let net = network(110, 3);
    let model = net.model(2);
    let mut g1 = vec![0.0; model.ndof()];
    let mut g2 = vec![0.0; model.ndof()];
    let e1 = model.energy_gradient(&net.x, &mut g1).unwrap();
    let e2 = model.energy_gradient(&net.x, &mut g2).unwrap();
    assert_eq!(e1.to_bits(), e2.to_bits());
    assert!(g1.iter().zip(&g2).all(|(a, b)| a.to_bits() == b.to_bits()));
    // the documented split (round 2 and now): range t = len*t/n..len*(t+1)/n of
    // every term into buffer t, buffers added in task order
    let half = |len: usize, t: usize| len * t / 2..len * (t + 1) / 2;
    let (nb, nh) = (net.bonds.len(), net.hinges.len());
    let mut b0 = vec![0.0; model.ndof()];
    let mut b1 = vec![0.0; model.ndof()];
    let (e0b, e0h) = net.scalar_ranges(half(nb, 0), half(nh, 0), &mut b0);
    let (e1b, e1h) = net.scalar_ranges(half(nb, 1), half(nh, 1), &mut b1);
    let e_split = (e0b + e0h) + (e1b + e1h);
    assert_eq!(e1.to_bits(), e_split.to_bits(), "{e1} vs {e_split}");
    for (k, (a, (p, q))) in g1.iter().zip(b0.iter().zip(&b1)).enumerate() {
        assert_eq!(a.to_bits(), (p + q).to_bits(), "entry {k}");
    }
}

#[test]
fn sparse_refill_matches_hyper_dual_assembly_and_is_thread_independent() {
    let net = network(110, 5);
    let n = 3 * net.nnode();
    // reference: hyper-dual element Hessians, scattered densely by column blocks
    // (only the entries of a few node columns, to keep the dense part small)
    let mut reference = net.model(1);
    reference.set_hessian_method(HessianMethod::HyperDual);
    let mut cols: Vec<usize> = (0..n).step_by(97).chain(n - 40..n).collect();
    cols.sort_unstable();
    cols.dedup();
    let mut dense: Vec<Vec<f64>> = vec![vec![0.0; n]; cols.len()];
    let col_pos = |c: usize| cols.iter().position(|&k| k == c);
    reference
        .for_each_element_hessian(&net.x, |nodes, h| {
            scatter_matrix(nodes, h, |r, c, v| {
                if let Some(p) = col_pos(c) {
                    dense[p][r] += v;
                }
            })
        })
        .unwrap();
    let mut values: Option<Vec<f64>> = None;
    for threads in [1, 2] {
        let model = net.model(threads);
        let mut sp = SparseHessian::new(model.sparse_pattern());
        model.hessian_sparse(&net.x, &mut sp).unwrap();
        // twice: the second refill reuses the spare array
        model.hessian_sparse(&net.x, &mut sp).unwrap();
        for (p, &c) in cols.iter().enumerate() {
            let scale = max_abs(&dense[p]).max(1.0);
            for (r, &want) in dense[p].iter().enumerate() {
                let got = sp.get(r, c);
                assert!(
                    (got - want).abs() <= 1e-13 * scale,
                    "{threads} threads: H({r},{c}) = {got} vs hyper-dual {want}"
                );
            }
        }
        match &values {
            None => values = Some(sp.values().to_vec()),
            Some(v) => assert!(
                v.iter()
                    .zip(sp.values())
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "sparse Hessian differs between 1 and 2 threads"
            ),
        }
    }
}

#[test]
fn two_thread_buffers_follow_a_model_that_grows() {
    // the per-thread gradient buffers and spans are cached between calls;
    // adding a term afterwards must not reuse stale spans
    let net = network(110, 13);
    let nb = net.bonds.len();
    let mut grown = Model::new(net.nnode())
        .with_term(BondTerm::new(
            net.bonds.clone(),
            (0..nb).collect(),
            net.ks.clone(),
            net.r0.clone(),
        ))
        .unwrap();
    grown.set_threads(2).unwrap();
    let mut g = vec![0.0; grown.ndof()];
    grown.energy_gradient(&net.x, &mut g).unwrap();
    let nh = net.hinges.len();
    grown
        .add_term(Box::new(DihedralTerm::new(
            net.hinges.clone(),
            (0..nh).collect(),
            net.kb.clone(),
            net.phi0.clone(),
        )))
        .unwrap();
    let e = grown.energy_gradient(&net.x, &mut g).unwrap();
    let fresh = net.model(2);
    let mut g2 = vec![0.0; fresh.ndof()];
    let e2 = fresh.energy_gradient(&net.x, &mut g2).unwrap();
    assert_eq!(e.to_bits(), e2.to_bits());
    assert!(g.iter().zip(&g2).all(|(a, b)| a.to_bits() == b.to_bits()));
    let (e_ref, g_ref) = net.reference();
    assert!((e - e_ref).abs() <= 1e-13 * e_ref.abs());
    assert!(max_diff(&g, &g_ref) <= 1e-13 * max_abs(&g_ref));
}

/// The refill's documented summation order, rebuilt here independently of
/// the refill: every value is `0.0` plus its element contributions in term
/// order, then element order (`for_each_element_hessian` + `scatter_matrix`,
/// entries located in the CSC arrays by binary search).
fn in_order_refill(model: &Model, x: &[f64], sp: &SparseHessian) -> Vec<f64> {
    let (col_ptr, row_idx) = (sp.pattern().col_ptr(), sp.pattern().row_idx());
    let mut values = vec![0.0; row_idx.len()];
    model
        .for_each_element_hessian(x, |nodes, h| {
            scatter_matrix(nodes, h, |r, c, v| {
                let (lo, hi) = (col_ptr[c], col_ptr[c + 1]);
                let k = row_idx[lo..hi].binary_search(&r).expect("entry in pattern");
                values[lo + k] += v;
            })
        })
        .unwrap();
    values
}

/// A permutation of `0..n` (Fisher–Yates with `rng`).
fn permutation(n: usize, rng: &mut Rng) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = ((rng.next() * (i + 1) as f64) as usize).min(i);
        p.swap(i, j);
    }
    p
}

/// Round 4 (the one-pass refill): each column is zeroed just before its first
/// contribution and scanned just after its last one, following a schedule of
/// element batches. Checked bit for bit against the summation order rebuilt
/// in the test, on models where that schedule is stressed: the natural
/// (sorted) element order, a shuffled and a reversed order (so batches touch
/// columns far apart), an empty first term, a hinge term before the bond
/// term, nodes that no element touches, and refills that reuse a spare array
/// holding another point's values; at 1 and 2 threads (the 2-thread split
/// cuts the columns inside the mesh, so elements straddle it).
#[test]
fn one_pass_refill_adds_in_element_order_bit_for_bit() {
    let net = network(110, 11);
    let mut rng = Rng::new(23);
    let other: Vec<f64> = net.x.iter().map(|v| v + 0.1 * (rng.next() - 0.5)).collect();
    let nb = net.bonds.len();
    let nh = net.hinges.len();
    let shuffled = (permutation(nb, &mut rng), permutation(nh, &mut rng));
    let reversed = ((0..nb).rev().collect(), (0..nh).rev().collect());
    let natural = ((0..nb).collect(), (0..nh).collect());
    let orders = [
        ("natural", natural),
        ("shuffled", shuffled),
        ("reversed", reversed),
    ];
    for (name, (bo, ho)) in &orders {
        for layout in 0..2 {
            let bonds = BondTerm::new(
                bo.iter().map(|&k| net.bonds[k]).collect(),
                bo.clone(),
                net.ks.clone(),
                net.r0.clone(),
            );
            let hinges = DihedralTerm::new(
                ho.iter().map(|&k| net.hinges[k]).collect(),
                ho.clone(),
                net.kb.clone(),
                net.phi0.clone(),
            );
            // layout 1: an empty term first, hinges before bonds, and 4 extra
            // nodes (at the end) that no element touches
            let extra = if layout == 1 { 4 } else { 0 };
            let mut x = net.x.clone();
            let mut y = other.clone();
            x.extend((0..3 * extra).map(|k| k as f64));
            y.extend((0..3 * extra).map(|k| 2.0 * k as f64));
            for threads in [1, 2] {
                let mut model = Model::new(net.nnode() + extra);
                if layout == 0 {
                    model.add_term(Box::new(bonds.clone())).unwrap();
                    model.add_term(Box::new(hinges.clone())).unwrap();
                } else {
                    model
                        .add_term(Box::new(BondTerm::new(vec![], vec![], vec![], vec![])))
                        .unwrap();
                    model.add_term(Box::new(hinges.clone())).unwrap();
                    model.add_term(Box::new(bonds.clone())).unwrap();
                }
                model.set_threads(threads).unwrap();
                let mut sp = SparseHessian::new(model.sparse_pattern());
                // at `y`, then `x` twice: the spare arrays hold `y`'s values
                // and then `x`'s (a column left unzeroed would show)
                for (at, point) in [&y, &x, &x].iter().enumerate() {
                    model.hessian_sparse(point, &mut sp).unwrap();
                    let want = in_order_refill(&model, point, &sp);
                    let same = want
                        .iter()
                        .zip(sp.values())
                        .all(|(a, b)| a.to_bits() == b.to_bits());
                    assert!(
                        same,
                        "{name} order, layout {layout}, {threads} threads, refill {at}: values differ"
                    );
                }
            }
        }
    }
}

/// The finiteness scan is fused into the refill's last term: an overflowing
/// element (bond constant 1e308, so `2 ks` is infinite) is reported as
/// `Status::NonFinite` wherever it sits, in the first, a middle or the last
/// batch of the first term or of the last term, at 1 and 2 threads, and the
/// previous values stay in place.
#[test]
fn one_pass_refill_reports_an_overflow_wherever_it_is() {
    let net = network(110, 13);
    let nb = net.bonds.len();
    let nh = net.hinges.len();
    for threads in [1, 2] {
        for bad in [0, 1, nb / 2, nb - 70, nb - 1] {
            for bonds_last in [false, true] {
                let mut types: Vec<usize> = (0..nb).collect();
                types[bad] = nb; // the overflowing type
                let mut ks = net.ks.clone();
                ks.push(1e308);
                let mut r0 = net.r0.clone();
                r0.push(1.0);
                let bonds = BondTerm::new(net.bonds.clone(), types, ks, r0);
                let hinges = DihedralTerm::new(
                    net.hinges.clone(),
                    (0..nh).collect(),
                    net.kb.clone(),
                    net.phi0.clone(),
                );
                let mut model = Model::new(net.nnode());
                if bonds_last {
                    model.add_term(Box::new(hinges)).unwrap();
                    model.add_term(Box::new(bonds)).unwrap();
                } else {
                    model.add_term(Box::new(bonds)).unwrap();
                    model.add_term(Box::new(hinges)).unwrap();
                }
                model.set_threads(threads).unwrap();
                let mut sp = SparseHessian::new(model.sparse_pattern());
                let before = sp.values().to_vec();
                let err = model.hessian_sparse(&net.x, &mut sp).unwrap_err();
                assert_eq!(
                    err.status,
                    dsm::Status::NonFinite,
                    "bond {bad}, {threads} threads: {}",
                    err.message
                );
                assert!(err.message.contains("hessian"), "{}", err.message);
                assert_eq!(sp.values(), &before[..], "values must stay on failure");
            }
        }
    }
}

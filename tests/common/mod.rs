//! Test support shared across test files: the seeded generator, the dense
//! Hessian, and the small network cap that the solver and constraint tests
//! load.
#![allow(dead_code)]

use std::sync::Arc;

use dsm::kernels::{bond, dihedral};
use dsm::mesh::{spherical_cap, XorShift};
use dsm::problem::{boundary_nodes, Problem};
use dsm::topology::network_at_rest;
use dsm::Model;
use nalgebra::Vector3;

/// The crate's xorshift64* generator ([`XorShift`]) started from a raw state,
/// so each test's sequence is the one it was written against.
pub struct Rng(XorShift);

impl Rng {
    /// A generator whose internal state is `state` ([`XorShift::from_state`]).
    pub fn new(state: u64) -> Self {
        Self(XorShift::from_state(state))
    }
    /// Uniform in `[0, 1)`.
    pub fn next(&mut self) -> f64 {
        self.0.next_f64()
    }
    /// Uniform in `[-1, 1)`.
    pub fn signed(&mut self) -> f64 {
        self.0.next_signed()
    }
    /// A vector of three [`Rng::signed`] components.
    pub fn signed_vector(&mut self) -> Vector3<f64> {
        Vector3::new(self.signed(), self.signed(), self.signed())
    }
    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() * n as f64) as usize % n
    }
    /// Fisher–Yates shuffle of `v`.
    pub fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            v.swap(i, self.below(i + 1));
        }
    }
}

/// Dense Hessian of `model` at `x` (column-major), by the model's Hessian method.
pub fn dense_hessian(model: &Model, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut h = vec![0.0; n * n];
    model.hessian_dense(x, &mut h).unwrap();
    h
}

/// A small spherical cap (R = 10, α = 0.5) of `rings` rings as a legacy
/// network at rest (spring constant from `S = 100`, bending constant from
/// `B = bending`), its edge kept in z = 0 and its apex fixed in x–y.
/// Returns the problem and the apex node (0-based).
pub fn network_cap(rings: usize, bending: f64) -> (Problem, usize) {
    let mesh = spherical_cap(rings, 10.0, 0.5);
    let model = network_at_rest(
        &mesh,
        bond::spring_constant(100.0),
        dihedral::bending_constant(bending),
    )
    .unwrap();
    let mut p = Problem::new(Arc::new(model), mesh.coordinates()).unwrap();
    p.fix_components(&boundary_nodes(&mesh.triangles), &[2])
        .unwrap();
    let apex = (0..mesh.nnode())
        .find(|&i| mesh.points[i][0] == 0.0 && mesh.points[i][1] == 0.0)
        .unwrap();
    p.fix_components(&[apex], &[0, 1]).unwrap();
    (p, apex)
}

//! The edge-spring element family ([`Bonds`]): the [`Element`] form of the
//! legacy spring [`super::bond`], with per-type `ks` and `r0`, its closed-form
//! Hessian ([`super::bond_fast`]) and the assembly's fast loops.

use std::ops::Range;

use super::{bond, bond_fast};
use crate::element::{Element, ElementTerm};
use crate::hessian_sink::HessianSink;
use crate::term::{add_hessian_default, HessianMethod};

/// Harmonic edge springs `E = ks (r - r0)^2` between 0-based node pairs, with
/// per-type `ks` and `r0` (the kernel of [`crate::network::BondTerm`]).
#[derive(Clone, Debug)]
pub struct Bonds {
    pub(crate) nodes: Vec<[usize; 2]>,
    pub(crate) types: Vec<usize>,
    pub(crate) ks: Vec<f64>,
    pub(crate) r0: Vec<f64>,
}

impl Bonds {
    /// Spring constant `ks` and rest length `r0` of bond `e`.
    #[inline(always)]
    pub fn params(&self, e: usize) -> (f64, f64) {
        let t = self.types[e];
        (self.ks[t], self.r0[t])
    }
}

/// The two node positions of a local coordinate array.
#[inline(always)]
fn ends(x: &[f64; 6]) -> (&[f64; 3], &[f64; 3]) {
    let (xi, xj) = x.split_at(3);
    (
        xi.try_into().expect("3 entries"),
        xj.try_into().expect("3 entries"),
    )
}

#[inline(always)]
fn vec3(p: &[f64; 3]) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(p[0], p[1], p[2])
}

impl Element<2, 6> for Bonds {
    fn name(&self) -> &'static str {
        "bond"
    }
    fn len(&self) -> usize {
        self.nodes.len()
    }
    fn nodes(&self, e: usize) -> &[usize; 2] {
        &self.nodes[e]
    }
    fn energy_dual<T: num_dual::DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 6]) -> T {
        let (ks, r0) = self.params(e);
        bond::energy_generic(x, ks, r0)
    }
    fn energy(&self, e: usize, x: &[f64; 6]) -> f64 {
        let (ks, r0) = self.params(e);
        let (xi, xj) = ends(x);
        bond::energy(&vec3(xi), &vec3(xj), ks, r0)
    }
    fn energy_gradient(&self, e: usize, x: &[f64; 6], g: &mut [f64]) -> f64 {
        let (ks, r0) = self.params(e);
        let (xi, xj) = ends(x);
        let (en, gl) = bond::energy_gradient(&vec3(xi), &vec3(xj), ks, r0);
        g.copy_from_slice(gl.as_slice());
        en
    }
    fn energy_gradient_hessian(&self, e: usize, x: &[f64; 6], g: &mut [f64], h: &mut [f64]) -> f64 {
        let (ks, r0) = self.params(e);
        let (xi, xj) = ends(x);
        bond_fast::energy_gradient_hessian_into(xi, xj, ks, r0, g, h)
    }
    fn is_degenerate(&self, _e: usize, x: &[f64; 6]) -> bool {
        let (xi, xj) = ends(x);
        vec3(xi) == vec3(xj)
    }
    fn sum_energy(&self, elements: Range<usize>, x: &[f64]) -> f64 {
        let pts = x.as_chunks::<3>().0;
        let mut energy = 0.0;
        for e in elements {
            let [i, j] = self.nodes[e];
            let (ks, r0) = self.params(e);
            let (xi, xj) = (&pts[i], &pts[j]);
            let del = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
            let dr = (del[0] * del[0] + del[1] * del[1] + del[2] * del[2]).sqrt() - r0;
            energy += ks * dr * dr;
        }
        energy
    }
    /// A straight scalar loop: a lane (structure-of-arrays) version of it,
    /// vectorised under AVX2, measured no faster (issue 14: the bond is one
    /// `sqrt` and one division; gathering into lanes costs as much as it saves).
    fn add_energy_gradient(&self, elements: Range<usize>, x: &[f64], g: &mut [f64]) -> f64 {
        let (pts, gs) = (x.as_chunks::<3>().0, g.as_chunks_mut::<3>().0);
        let mut energy = 0.0;
        for e in elements {
            let [i, j] = self.nodes[e];
            let (ks, r0) = self.params(e);
            let (xi, xj) = (&pts[i], &pts[j]);
            let del = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
            let r = (del[0] * del[0] + del[1] * del[1] + del[2] * del[2]).sqrt();
            let dr = r - r0;
            energy += ks * dr * dr;
            if r > 0.0 {
                let f = 2.0 * ks * dr / r;
                let gi = &mut gs[i];
                for d in 0..3 {
                    gi[d] += f * del[d];
                }
                let gj = &mut gs[j];
                for d in 0..3 {
                    gj[d] -= f * del[d];
                }
            }
        }
        energy
    }
    /// The closed-form kernel ([`bond_fast::energy_gradient_hessian_into`],
    /// inlined) and [`HessianSink::add_pair`], which adds `[B, -B; -B, B]`
    /// from `B` alone: the values of the default loop, bit for bit, with a
    /// quarter of the local Hessian read back. Hyper-dual: the default loop.
    /// (A lane version, 8 bonds per AVX2 `sqrt`/`div`, measured slower: the
    /// gather and the per-lane transposition cost more than the divisions.)
    fn add_hessian(
        &self,
        term: &ElementTerm<Self, 2, 6>,
        elements: Range<usize>,
        x: &[f64],
        method: HessianMethod,
        sink: &mut HessianSink<'_>,
    ) {
        if method != HessianMethod::Fastest {
            return add_hessian_default(term, elements, x, method, sink);
        }
        let pts = x.as_chunks::<3>().0;
        let (mut g, mut h) = ([0.0; 6], [0.0; 36]);
        for e in elements {
            let pair = &self.nodes[e];
            if !sink.wants(pair) {
                continue;
            }
            let (ks, r0) = self.params(e);
            let (xi, xj) = (&pts[pair[0]], &pts[pair[1]]);
            bond_fast::energy_gradient_hessian_into(xi, xj, ks, r0, &mut g, &mut h);
            // B = rows 0..3 of columns 0..3 (column-major)
            let b: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| h[6 * c + r]));
            sink.add_pair(e, pair, &b);
        }
    }
}

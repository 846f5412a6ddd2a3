//! The dihedral (hinge) element family ([`Dihedrals`]): the [`Element`] form
//! of the legacy kernel [`super::dihedral`], shared by the network's dihedral
//! bending ([`crate::network::DihedralTerm`]) and the shell's hinge bending
//! ([`crate::shell::hinge::HingeTerm`]); the two differ only in name and in
//! how their constants are computed, so both get the closed-form Hessian
//! ([`super::dihedral_hessian`]) and the vectorised energy/gradient loop
//! ([`super::dihedral_fast`]).

use std::marker::PhantomData;
use std::ops::Range;

use super::{dihedral, dihedral_fast, dihedral_hessian};
use crate::element::Element;

/// Which model a [`Dihedrals`] family belongs to: its name in reports.
pub trait DihedralFamily: Clone + Copy + std::fmt::Debug + Send + Sync + 'static {
    /// Short name of the term (`"dihedral"`, `"hinge"`).
    const NAME: &'static str;
}

/// Hinges `E = kb (1 + cos(phi - phi0))` over 0-based nodes
/// `(wing1, edge1, edge2, wing2)`, with per-type `kb` and `phi0` (radians).
#[derive(Clone, Debug)]
pub struct Dihedrals<F> {
    pub(crate) nodes: Vec<[usize; 4]>,
    pub(crate) types: Vec<usize>,
    pub(crate) kb: Vec<f64>,
    pub(crate) phi0: Vec<f64>,
    /// `(sin(phi0), cos(phi0))` per type, for the fast loops.
    sin_cos_phi0: Vec<(f64, f64)>,
    family: PhantomData<F>,
}

impl<F: DihedralFamily> Dihedrals<F> {
    /// Hinges `nodes` whose `types[e]` (0-based) index `kb` and `phi0`.
    pub fn new(nodes: Vec<[usize; 4]>, types: Vec<usize>, kb: Vec<f64>, phi0: Vec<f64>) -> Self {
        let sin_cos_phi0 = phi0.iter().map(|p| p.sin_cos()).collect();
        Self {
            nodes,
            types,
            kb,
            phi0,
            sin_cos_phi0,
            family: PhantomData,
        }
    }
    /// Constant `kb` and phase `phi0` (radians) of hinge `e`.
    #[inline(always)]
    pub fn params(&self, e: usize) -> (f64, f64) {
        let t = self.types[e];
        (self.kb[t], self.phi0[t])
    }

    /// The energy (and with `GRAD` the gradient, added into `g`) of
    /// `elements`, [`dihedral_fast::LANES`] hinges at a time: gathered into
    /// lanes, evaluated by the vectorised kernel, then added in element order
    /// (the same sums, in the same order, as a scalar loop). Inlined into the
    /// caller's `pulp` dispatch so that the lane loop uses AVX2 where present.
    #[inline(always)]
    fn lanes_loop<const GRAD: bool>(
        &self,
        elements: Range<usize>,
        x: &[f64],
        g: &mut [f64],
    ) -> f64 {
        use dihedral_fast::{HingeLanes, LANES};
        let mut energy = 0.0;
        let mut lanes = HingeLanes::default();
        let mut e = [0.0; LANES];
        let mut grad = [[[0.0; LANES]; 3]; 4];
        let (pts, gs) = (x.as_chunks::<3>().0, g.as_chunks_mut::<3>().0);
        let mut start = elements.start;
        while start < elements.end {
            let used = (elements.end - start).min(LANES);
            for l in 0..used {
                let n = self.nodes[start + l];
                let t = self.types[start + l];
                let (sin0, cos0) = self.sin_cos_phi0[t];
                lanes.kb[l] = self.kb[t];
                lanes.sin0[l] = sin0;
                lanes.cos0[l] = cos0;
                for (k, &nk) in n.iter().enumerate() {
                    for (d, &v) in pts[nk].iter().enumerate() {
                        lanes.x[k][d][l] = v;
                    }
                }
            }
            // lanes past `used` keep the previous chunk's (finite, unused) values
            dihedral_fast::energy_gradient_lanes(&lanes, &mut e, &mut grad);
            for l in 0..used {
                energy += e[l];
                if GRAD {
                    for (k, &nk) in self.nodes[start + l].iter().enumerate() {
                        let gk = &mut gs[nk];
                        for d in 0..3 {
                            gk[d] += grad[k][d][l];
                        }
                    }
                }
            }
            start += used;
        }
        energy
    }
}

/// The four node positions of a local coordinate array.
#[inline(always)]
fn corners(x: &[f64; 12]) -> dihedral::HingeNodes {
    std::array::from_fn(|k| nalgebra::Vector3::new(x[3 * k], x[3 * k + 1], x[3 * k + 2]))
}

impl<F: DihedralFamily> Element<4, 12> for Dihedrals<F> {
    fn name(&self) -> &'static str {
        F::NAME
    }
    fn len(&self) -> usize {
        self.nodes.len()
    }
    fn nodes(&self, e: usize) -> &[usize; 4] {
        &self.nodes[e]
    }
    fn energy_dual<T: num_dual::DualNum<Primitive = f64>>(&self, e: usize, x: &[T; 12]) -> T {
        let (kb, phi0) = self.params(e);
        dihedral::energy_generic(x, kb, phi0)
    }
    fn energy(&self, e: usize, x: &[f64; 12]) -> f64 {
        let (kb, phi0) = self.params(e);
        dihedral::energy(&corners(x), kb, phi0)
    }
    fn energy_gradient(&self, e: usize, x: &[f64; 12], g: &mut [f64]) -> f64 {
        let (kb, phi0) = self.params(e);
        let (en, gl) = dihedral::energy_gradient(&corners(x), kb, phi0);
        g.copy_from_slice(gl.as_slice());
        en
    }
    fn energy_gradient_hessian(
        &self,
        e: usize,
        x: &[f64; 12],
        g: &mut [f64],
        h: &mut [f64],
    ) -> f64 {
        let t = self.types[e];
        let (sin0, cos0) = self.sin_cos_phi0[t];
        dihedral_hessian::energy_gradient_hessian_into_sc(&corners(x), self.kb[t], sin0, cos0, g, h)
    }
    fn is_degenerate(&self, _e: usize, x: &[f64; 12]) -> bool {
        dihedral::is_degenerate(&corners(x))
    }
    fn sum_energy(&self, elements: Range<usize>, x: &[f64]) -> f64 {
        pulp::Arch::new().dispatch(|| self.lanes_loop::<false>(elements, x, &mut []))
    }
    fn add_energy_gradient(&self, elements: Range<usize>, x: &[f64], g: &mut [f64]) -> f64 {
        pulp::Arch::new().dispatch(|| self.lanes_loop::<true>(elements, x, g))
    }
}

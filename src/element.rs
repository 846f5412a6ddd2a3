//! One element energy, one adapter: the [`Element`] trait states an element
//! energy of `N` nodes once, generic over dual numbers, and [`ElementTerm`]
//! turns any such element family into a [`Term`].
//!
//! The adapter does what every term used to repeat: it gathers the element's
//! local coordinates (node-major, `D = 3 N` entries), routes
//! [`HessianMethod::HyperDual`] to hyper-dual numbers on
//! [`Element::energy_dual`] and [`HessianMethod::Fastest`] to the element's
//! closed form where it has one, asks the element about degenerate geometry,
//! and scatters local gradients into the global one. A new model is one
//! `Element` implementation (its energy formula) and its tests; closed-form
//! derivatives and faster batch loops are optional overrides, checked
//! against the hyper-dual reference.

use std::ops::Range;

use nalgebra::SVector;
use num_dual::{gradient, hessian, Dual2SVec64, DualNum, DualSVec64};

use crate::hessian_sink::HessianSink;
use crate::term::{add_hessian_default, HessianMethod, Term};

/// A family of elements of `N` nodes (`D = 3 N` local coordinates) sharing
/// one energy formula.
///
/// Local arrays are node-major (`[x1, y1, z1, x2, …]`) in the node order of
/// [`Element::nodes`]; local Hessians are `D x D`, column-major. Only
/// [`Element::energy_dual`] and the bookkeeping methods are required; every
/// other method has a default (hyper-dual derivatives, element-by-element
/// loops) that an implementation may replace by a closed form or a faster
/// loop giving the same values.
pub trait Element<const N: usize, const D: usize>: Clone + std::fmt::Debug + Send + Sync {
    /// Short name used in messages and reports (e.g. `"bond"`, `"hinge"`).
    fn name(&self) -> &'static str;
    /// Number of elements.
    fn len(&self) -> usize;
    /// True when the family has no elements.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The 0-based node ids of element `e`.
    fn nodes(&self, e: usize) -> &[usize; N];
    /// Energy of element `e` at local coordinates `x`, generic over dual
    /// numbers: the one statement of the formula, the reference of every
    /// closed form.
    fn energy_dual<T: DualNum<Primitive = f64>>(&self, e: usize, x: &[T; D]) -> T;
    /// Energy of element `e` (default: [`Element::energy_dual`] on `f64`).
    #[inline]
    fn energy(&self, e: usize, x: &[f64; D]) -> f64 {
        self.energy_dual(e, x)
    }
    /// Energy and local gradient `g` (`D` entries) of element `e`
    /// (default: dual numbers on [`Element::energy_dual`]).
    #[inline]
    fn energy_gradient(&self, e: usize, x: &[f64; D], g: &mut [f64]) -> f64 {
        dual_gradient(x, |v| self.energy_dual(e, v), g)
    }
    /// Energy, gradient `g` and Hessian `h` (`D x D`, column-major) of element
    /// `e` by the fastest exact path: the closed form where the element has
    /// one (default: hyper-dual numbers, [`Element::energy_gradient_hessian_dual`]).
    #[inline]
    fn energy_gradient_hessian(&self, e: usize, x: &[f64; D], g: &mut [f64], h: &mut [f64]) -> f64 {
        self.energy_gradient_hessian_dual(e, x, g, h)
    }
    /// Energy, gradient and Hessian by hyper-dual numbers on
    /// [`Element::energy_dual`]: the reference path ([`HessianMethod::HyperDual`]).
    #[inline]
    fn energy_gradient_hessian_dual(
        &self,
        e: usize,
        x: &[f64; D],
        g: &mut [f64],
        h: &mut [f64],
    ) -> f64 {
        dual_hessian(x, |v| self.energy_dual(e, v), g, h)
    }
    /// True when element `e` hits its degenerate-geometry guard at `x`.
    fn is_degenerate(&self, _e: usize, _x: &[f64; D]) -> bool {
        false
    }
    /// Sum of the energies of `elements` at the global coordinates `x`
    /// ([`Term::sum_energy`]); the default loops over [`Element::energy`].
    #[inline]
    fn sum_energy(&self, elements: Range<usize>, x: &[f64]) -> f64 {
        elements
            .map(|e| self.energy(e, &gather(x, self.nodes(e))))
            .sum()
    }
    /// Adds the gradient of `elements` into the global `g` and returns their
    /// energy ([`Term::add_energy_gradient`]); the default loops over
    /// [`Element::energy_gradient`] and scatters in element order.
    #[inline]
    fn add_energy_gradient(&self, elements: Range<usize>, x: &[f64], g: &mut [f64]) -> f64 {
        let mut local = [0.0; D];
        let mut energy = 0.0;
        for e in elements {
            let nodes = self.nodes(e);
            energy += self.energy_gradient(e, &gather(x, nodes), &mut local);
            for (a, &n) in nodes.iter().enumerate() {
                for d in 0..3 {
                    g[3 * n + d] += local[3 * a + d];
                }
            }
        }
        energy
    }
    /// Adds the local Hessians (by `method`) of `elements` into `sink`
    /// ([`Term::add_hessian`]); `term` is the adapter around `self`. The
    /// default is the crate's element-order refill loop.
    #[inline]
    fn add_hessian(
        &self,
        term: &ElementTerm<Self, N, D>,
        elements: Range<usize>,
        x: &[f64],
        method: HessianMethod,
        sink: &mut HessianSink<'_>,
    ) {
        add_hessian_default(term, elements, x, method, sink);
    }
}

/// The [`Term`] of an [`Element`] family: the one adapter doing gather,
/// method dispatch, degeneracy checks and scatter for every element type.
#[derive(Clone, Debug)]
pub struct ElementTerm<K, const N: usize, const D: usize> {
    kernel: K,
}

impl<K: Element<N, D>, const N: usize, const D: usize> ElementTerm<K, N, D> {
    /// Wraps an element family.
    pub fn from_kernel(kernel: K) -> Self {
        const { assert!(D == 3 * N && N <= crate::term::MAX_NODES) };
        Self { kernel }
    }
    /// The element family.
    pub fn kernel(&self) -> &K {
        &self.kernel
    }
}

impl<K: Element<N, D>, const N: usize, const D: usize> Term for ElementTerm<K, N, D> {
    fn name(&self) -> &'static str {
        self.kernel.name()
    }
    fn len(&self) -> usize {
        self.kernel.len()
    }
    fn nodes_per_element(&self) -> usize {
        N
    }
    fn nodes(&self, e: usize) -> &[usize] {
        self.kernel.nodes(e)
    }
    fn energy(&self, e: usize, x: &[f64]) -> f64 {
        self.kernel.energy(e, &gather(x, self.kernel.nodes(e)))
    }
    fn energy_gradient(&self, e: usize, x: &[f64], g: &mut [f64]) -> f64 {
        self.kernel
            .energy_gradient(e, &gather(x, self.kernel.nodes(e)), g)
    }
    fn energy_gradient_hessian(
        &self,
        e: usize,
        x: &[f64],
        method: HessianMethod,
        g: &mut [f64],
        h: &mut [f64],
    ) -> f64 {
        let xl = gather(x, self.kernel.nodes(e));
        match method {
            HessianMethod::Fastest => self.kernel.energy_gradient_hessian(e, &xl, g, h),
            HessianMethod::HyperDual => self.kernel.energy_gradient_hessian_dual(e, &xl, g, h),
        }
    }
    fn is_degenerate(&self, e: usize, x: &[f64]) -> bool {
        self.kernel
            .is_degenerate(e, &gather(x, self.kernel.nodes(e)))
    }
    fn sum_energy(&self, elements: Range<usize>, x: &[f64]) -> f64 {
        self.kernel.sum_energy(elements, x)
    }
    fn add_energy_gradient(&self, elements: Range<usize>, x: &[f64], g: &mut [f64]) -> f64 {
        self.kernel.add_energy_gradient(elements, x, g)
    }
    fn add_hessian(
        &self,
        elements: Range<usize>,
        x: &[f64],
        method: HessianMethod,
        sink: &mut HessianSink<'_>,
    ) {
        self.kernel.add_hessian(self, elements, x, method, sink);
    }
}

/// Gathers the local coordinates of `nodes` from the global vector `x`
/// (node-major, 0-based node ids): `D = 3 nodes.len()` entries.
#[inline]
pub fn gather<const D: usize>(x: &[f64], nodes: &[usize]) -> [f64; D] {
    std::array::from_fn(|k| x[3 * nodes[k / 3] + k % 3])
}

/// Energy, gradient and Hessian (column-major into `g`, `h`) of a `D`-dof
/// element energy by hyper-dual numbers: one evaluation of `f` for all entries.
pub fn dual_hessian<const D: usize>(
    x: &[f64; D],
    f: impl Fn(&[Dual2SVec64<D>; D]) -> Dual2SVec64<D>,
    g: &mut [f64],
    h: &mut [f64],
) -> f64 {
    let flat = SVector::<f64, D>::from_column_slice(x);
    let (e, gr, hs) = hessian(
        |v: SVector<Dual2SVec64<D>, D>| {
            let arr: [Dual2SVec64<D>; D] = std::array::from_fn(|i| v[i]);
            f(&arr)
        },
        &flat,
    );
    g.copy_from_slice(gr.as_slice());
    h.copy_from_slice(hs.as_slice());
    e
}

/// Energy and gradient of a `D`-dof element energy by dual numbers (one evaluation).
pub fn dual_gradient<const D: usize>(
    x: &[f64; D],
    f: impl Fn(&[DualSVec64<D>; D]) -> DualSVec64<D>,
    g: &mut [f64],
) -> f64 {
    let flat = SVector::<f64, D>::from_column_slice(x);
    let (e, gr) = gradient(
        |v: SVector<DualSVec64<D>, D>| {
            let arr: [DualSVec64<D>; D] = std::array::from_fn(|i| v[i]);
            f(&arr)
        },
        &flat,
    );
    g.copy_from_slice(gr.as_slice());
    e
}

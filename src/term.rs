//! The [`Term`] trait: a family of elements that share one kernel.
//!
//! A model is a list of terms (edge springs, hinges, later membrane triangles,
//! substrates, loads …). Assembly (in [`crate::model`]) gathers each element's
//! coordinates, calls the term, and scatters the result; a term knows nothing
//! of threads or global matrices. Element families are written against
//! [`crate::element::Element`] and become terms through its one adapter,
//! [`crate::element::ElementTerm`].

/// Largest number of nodes an element may have (the quadratic-fit stencil has 6);
/// assembly ([`crate::model`], [`crate::sparse`]) sizes its local buffers by it.
pub const MAX_NODES: usize = 8;

/// How element Hessians are computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum HessianMethod {
    /// The fastest exact path each term offers (closed form where it has one).
    #[default]
    Fastest,
    /// Hyper-dual numbers (`num-dual`) on the element energy: the reference path.
    HyperDual,
}

/// A family of elements that share one energy kernel.
///
/// Node ids are 0-based. Local arrays are node-major (`[x1, y1, z1, x2, …]`);
/// local Hessians are `3k x 3k` for `k = nodes_per_element()` and stored
/// column-major (they are symmetric).
pub trait Term: Send + Sync + std::fmt::Debug {
    /// Short name used in messages and reports (e.g. `"bond"`, `"dihedral"`).
    fn name(&self) -> &'static str;
    /// Number of elements.
    fn len(&self) -> usize;
    /// True when the term has no elements.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Number of nodes of every element of this term.
    fn nodes_per_element(&self) -> usize;
    /// The 0-based node ids of element `e`.
    fn nodes(&self, e: usize) -> &[usize];
    /// Energy of element `e`; `x` is the global coordinate vector (length `3 nnode`).
    fn energy(&self, e: usize, x: &[f64]) -> f64;
    /// Energy of element `e`, writing its local gradient into `g` (length `3k`).
    fn energy_gradient(&self, e: usize, x: &[f64], g: &mut [f64]) -> f64;
    /// Energy, local gradient `g` (length `3k`) and local Hessian `h`
    /// (`3k x 3k`, column-major) of element `e`.
    fn energy_gradient_hessian(
        &self,
        e: usize,
        x: &[f64],
        method: HessianMethod,
        g: &mut [f64],
        h: &mut [f64],
    ) -> f64;
    /// True when element `e` hits its kernel's degenerate-geometry guard at `x`.
    fn is_degenerate(&self, _e: usize, _x: &[f64]) -> bool {
        false
    }
    /// Sum of the energies of elements `elements` (in increasing order) at `x`.
    ///
    /// Assembly calls this on element ranges (one per thread); the default loops
    /// over [`Term::energy`]. Terms may override it with a faster loop that
    /// gives the same values.
    fn sum_energy(&self, elements: std::ops::Range<usize>, x: &[f64]) -> f64 {
        elements.map(|e| self.energy(e, x)).sum()
    }
    /// Adds the gradient of elements `elements` (in increasing order) into the
    /// global gradient `g` (length `3 nnode`, node-major) and returns the sum of
    /// their energies.
    ///
    /// Assembly calls this on element ranges (one per thread, each with its own
    /// `g`); the default loops over [`Term::energy_gradient`] and scatters.
    /// Terms may override it with a faster loop that gives the same values.
    fn add_energy_gradient(
        &self,
        elements: std::ops::Range<usize>,
        x: &[f64],
        g: &mut [f64],
    ) -> f64 {
        let k = self.nodes_per_element();
        let mut local = vec![0.0; 3 * k];
        let mut energy = 0.0;
        for e in elements {
            energy += self.energy_gradient(e, x, &mut local);
            for (a, &n) in self.nodes(e).iter().enumerate() {
                for d in 0..3 {
                    g[3 * n + d] += local[3 * a + d];
                }
            }
        }
        energy
    }
    /// Adds the local Hessians (by `method`) of elements `elements` (in
    /// increasing order) into `sink`, the part of a sparse Hessian that one
    /// refill task owns ([`crate::Model::hessian_sparse`]).
    ///
    /// The default computes each element `sink` wants
    /// ([`crate::hessian_sink::HessianSink::wants`]) with
    /// [`Term::energy_gradient_hessian`] and adds it
    /// ([`crate::hessian_sink::HessianSink::add`]); it is compiled per term type,
    /// so the kernel is called directly. Terms may override it with a faster
    /// loop that adds the same values in the same order.
    fn add_hessian(
        &self,
        elements: std::ops::Range<usize>,
        x: &[f64],
        method: HessianMethod,
        sink: &mut crate::hessian_sink::HessianSink<'_>,
    ) {
        add_hessian_default(self, elements, x, method, sink);
    }
}

/// Refill helper of [`Term::add_hessian`]: the local Hessians of `elements`
/// that `sink` wants, from [`Term::energy_gradient_hessian`], added in
/// element order. Generic, so each term's loop calls its kernel directly.
#[inline(always)]
pub(crate) fn add_hessian_default<T: Term + ?Sized>(
    term: &T,
    elements: std::ops::Range<usize>,
    x: &[f64],
    method: HessianMethod,
    sink: &mut crate::hessian_sink::HessianSink<'_>,
) {
    let k = term.nodes_per_element();
    let mut g = [0.0; 3 * MAX_NODES];
    let mut h = [0.0; 9 * MAX_NODES * MAX_NODES];
    let (g, h) = (&mut g[..3 * k], &mut h[..9 * k * k]);
    for e in elements {
        let nodes = term.nodes(e);
        if !sink.wants(nodes) {
            continue;
        }
        term.energy_gradient_hessian(e, x, method, g, h);
        sink.add(e, nodes, h);
    }
}

/// Coordinates of node `i` (0-based) from the global vector.
#[inline]
pub fn node(x: &[f64], i: usize) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2])
}

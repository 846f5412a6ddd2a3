//! [`Counted`]: an [`Objective`] wrapper that counts the calls made through
//! it, so a method's cost can be reported the way eOn reports saddle
//! searches (gradient calls and Hessian-vector products).

use std::sync::atomic::{AtomicUsize, Ordering};

use faer::sparse::SparseColMat;

use super::Objective;
use crate::error::Result;

/// Counts [`Objective::value_gradient`] (and [`Objective::value`]) calls,
/// [`Objective::hvp`] calls and [`Objective::hessian`] assemblies made
/// through it; every call is forwarded to `inner` unchanged. An `hvp` of an
/// objective without an exact one costs two gradients inside `inner`, which
/// are not counted as gradient calls here.
pub struct Counted<'a> {
    inner: &'a dyn Objective,
    gradients: AtomicUsize,
    hvps: AtomicUsize,
    hessians: AtomicUsize,
}

impl<'a> Counted<'a> {
    /// A counter around `inner`, all counts 0.
    pub fn new(inner: &'a dyn Objective) -> Self {
        Self {
            inner,
            gradients: AtomicUsize::new(0),
            hvps: AtomicUsize::new(0),
            hessians: AtomicUsize::new(0),
        }
    }
    /// Value-and-gradient calls so far.
    pub fn gradients(&self) -> usize {
        self.gradients.load(Ordering::Relaxed)
    }
    /// Hessian-vector products so far.
    pub fn hvps(&self) -> usize {
        self.hvps.load(Ordering::Relaxed)
    }
    /// Hessian assemblies so far.
    pub fn hessians(&self) -> usize {
        self.hessians.load(Ordering::Relaxed)
    }
}

impl Objective for Counted<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn value_gradient(&self, x: &[f64], g: &mut [f64]) -> Result<f64> {
        self.gradients.fetch_add(1, Ordering::Relaxed);
        self.inner.value_gradient(x, g)
    }
    fn value(&self, x: &[f64]) -> Result<f64> {
        self.gradients.fetch_add(1, Ordering::Relaxed);
        self.inner.value(x)
    }
    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        self.hvps.fetch_add(1, Ordering::Relaxed);
        self.inner.hvp(x, v, out)
    }
    fn hessian(&self, x: &[f64]) -> Result<SparseColMat<usize, f64>> {
        self.hessians.fetch_add(1, Ordering::Relaxed);
        self.inner.hessian(x)
    }
}

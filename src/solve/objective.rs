//! The [`Objective`] trait solvers minimise, and [`FnObjective`] for plain closures.

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use faer::sparse::{SparseColMat, Triplet};

use crate::error::{check_finite, DsmError, Result, Status};

/// A smooth scalar function of `dim` variables (0-based vector of length `dim`).
///
/// Implemented by [`crate::problem::Problem`] (free DOFs of a shell scene) and
/// by [`FnObjective`] (closures, for analytic test functions). `Sync` so that
/// path methods can evaluate several images in parallel.
pub trait Objective: Sync {
    /// Number of variables.
    fn dim(&self) -> usize;

    /// Value at `x`, writing the gradient into `g` (length `dim`).
    fn value_gradient(&self, x: &[f64], g: &mut [f64]) -> Result<f64>;

    /// Value at `x` (default: via [`Objective::value_gradient`]).
    fn value(&self, x: &[f64]) -> Result<f64> {
        let mut g = vec![0.0; self.dim()];
        self.value_gradient(x, &mut g)
    }

    /// Hessian-vector product `out = H(x) v`. Default: central difference of
    /// the gradient with step `1e-6 (1 + |x|) / |v|` (second-order accurate).
    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        let vn = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if vn == 0.0 {
            out.iter_mut().for_each(|o| *o = 0.0);
            return Ok(());
        }
        let xn = x.iter().map(|a| a * a).sum::<f64>().sqrt();
        let h = 1e-6 * (1.0 + xn) / vn;
        crate::fd::gradient_difference(x, v, h, |x, g| self.value_gradient(x, g).map(|_| ()), out)
    }

    /// Sparse Hessian at `x` (`dim x dim`, both triangles, diagonal always stored).
    /// Default: dense central differences of the gradient, symmetrised — only
    /// for small analytic test problems.
    fn hessian(&self, x: &[f64]) -> Result<SparseColMat<usize, f64>> {
        hessian_by_differences(self, x)
    }
}

/// Dense Hessian by [`Objective::hvp`] on the unit vectors, symmetrised, as a
/// sparse matrix with every entry stored (small problems only: `dim` HVPs).
pub fn hessian_by_differences<O: Objective + ?Sized>(
    obj: &O,
    x: &[f64],
) -> Result<SparseColMat<usize, f64>> {
    let n = obj.dim();
    let mut cols = vec![vec![0.0; n]; n];
    let mut e = vec![0.0; n];
    for (j, col) in cols.iter_mut().enumerate() {
        e[j] = 1.0;
        obj.hvp(x, &e, col)?;
        e[j] = 0.0;
    }
    let mut dense = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            dense[i + n * j] = 0.5 * (cols[j][i] + cols[i][j]);
        }
    }
    dense_to_sparse(n, &dense)
}

/// A dense `n x n` column-major matrix as a faer sparse matrix with every entry stored.
pub fn dense_to_sparse(n: usize, dense: &[f64]) -> Result<SparseColMat<usize, f64>> {
    let mut t = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            t.push(Triplet::new(i, j, dense[i + n * j]));
        }
    }
    SparseColMat::try_new_from_triplets(n, n, &t)
        .map_err(|e| DsmError::new(Status::Internal, format!("sparse matrix creation: {e:?}")))
}

type GradFn = dyn Fn(&[f64], &mut [f64]) -> f64 + Send + Sync;
type HessFn = dyn Fn(&[f64], &mut [f64]) + Send + Sync;

/// An objective from closures: `f(x, g) -> value` writes the gradient, and an
/// optional `h(x, hess)` writes the dense `dim x dim` column-major Hessian.
pub struct FnObjective {
    dim: usize,
    f: Box<GradFn>,
    h: Option<Box<HessFn>>,
}

impl FnObjective {
    /// An objective of `dim` variables from a value-and-gradient closure.
    pub fn new(dim: usize, f: impl Fn(&[f64], &mut [f64]) -> f64 + Send + Sync + 'static) -> Self {
        Self {
            dim,
            f: Box::new(f),
            h: None,
        }
    }
    /// Adds an exact dense Hessian (column-major `dim x dim`).
    pub fn with_hessian(mut self, h: impl Fn(&[f64], &mut [f64]) + Send + Sync + 'static) -> Self {
        self.h = Some(Box::new(h));
        self
    }
}

impl std::fmt::Debug for FnObjective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FnObjective {{ dim: {} }}", self.dim)
    }
}

impl Objective for FnObjective {
    fn dim(&self) -> usize {
        self.dim
    }
    fn value_gradient(&self, x: &[f64], g: &mut [f64]) -> Result<f64> {
        if x.len() != self.dim || g.len() != self.dim {
            return Err(DsmError::shape(format!(
                "x has {} and g {} entries, the objective has dim = {}",
                x.len(),
                g.len(),
                self.dim
            )));
        }
        let v = (self.f)(x, g);
        check_finite("objective value", &[v])?;
        check_finite("objective gradient", g)?;
        Ok(v)
    }
    fn hessian(&self, x: &[f64]) -> Result<SparseColMat<usize, f64>> {
        match &self.h {
            Some(h) => {
                let n = self.dim;
                let mut dense = vec![0.0; n * n];
                h(x, &mut dense);
                check_finite("objective Hessian", &dense)?;
                dense_to_sparse(n, &dense)
            }
            None => hessian_by_differences(self, x),
        }
    }
}

//! The model handle behind `DsmModel *`, and the safe operations both the
//! handle calls and the legacy global-state calls share.

use std::sync::{Arc, Mutex, OnceLock};

use dsm::error::{DsmError, Result, Status};
use dsm::model::Model;
use dsm::network::LegacyArrays;
use dsm::sparse::{SparseHessian, SparsePattern};
use dsm::term::HessianMethod;

/// An opaque, immutable model for the C ABI. `Send + Sync`: any number of
/// threads may evaluate the same handle at once.
#[derive(Debug)]
pub struct DsmModel {
    arrays: LegacyArrays,
    /// Threads every evaluation uses (see [`Model::set_threads`]).
    threads: usize,
    /// Shared with every `DsmProblem` made from this handle, so a problem keeps
    /// the model alive after `dsm_model_free`.
    fastest: Arc<Model>,
    hyper_dual: OnceLock<Model>,
    pattern: OnceLock<SparsePattern>,
    /// Reusable sparse Hessians (one per concurrent caller at most).
    pool: Mutex<Vec<SparseHessian>>,
}

/// Decodes the C `method` argument: 0 = fastest exact, 1 = hyper-dual.
pub(crate) fn hessian_method(method: i32) -> Result<HessianMethod> {
    match method {
        0 => Ok(HessianMethod::Fastest),
        1 => Ok(HessianMethod::HyperDual),
        m => Err(DsmError::invalid(format!(
            "method = {m} is not a Hessian method (0 = DSM_HESSIAN_FASTEST, 1 = DSM_HESSIAN_HYPER_DUAL)"
        ))),
    }
}

pub(crate) fn check_base(index_base: i32) -> Result<usize> {
    match index_base {
        0 | 1 => Ok(index_base as usize),
        b => Err(DsmError::invalid(format!(
            "index_base = {b} must be 0 or 1"
        ))),
    }
}

fn check_len(what: &str, got: usize, want: usize, how: &str) -> Result<()> {
    if got == want {
        Ok(())
    } else {
        Err(DsmError::shape(format!(
            "{what} has {got} entries, expected {how} = {want}"
        )))
    }
}

/// The length an array argument of a model call must have (checked before the
/// C ABI forms a slice over the caller's memory).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Want {
    /// Coordinates: `ndof`, message as [`Model::check_coordinates`].
    X,
    /// Another `ndof` vector.
    Ndof,
    /// A dense `ndof x ndof` matrix.
    Dense,
    /// CSC column pointers, `ndof + 1`.
    ColPtr,
    /// Sparse entries, `nnz`.
    Nnz,
}

impl DsmModel {
    /// Checks that array `what` of `got` entries has the length `want` asks for.
    pub(crate) fn expect_len(&self, what: &str, got: usize, want: Want) -> Result<()> {
        let n = self.ndof();
        match want {
            Want::X => check_len(what, got, n, "ndof = 3 * nnode"),
            Want::Ndof => check_len(what, got, n, "ndof"),
            Want::Dense => check_len(what, got, self.dense_len()?, "ndof * ndof"),
            Want::ColPtr => check_len(what, got, n + 1, "ndof + 1"),
            Want::Nnz => check_len(what, got, self.sparse_nnz()?, "nnz"),
        }
    }

    /// Validates the legacy arrays and builds the model (messages name the Fortran argument).
    pub(crate) fn new(arrays: LegacyArrays) -> Result<Self> {
        Self::with_threads(arrays, 1)
    }

    /// As [`DsmModel::new`], evaluating with `threads` threads (`0` = all cores;
    /// see [`Model::set_threads`] for what is parallel and what is deterministic).
    pub(crate) fn with_threads(arrays: LegacyArrays, threads: usize) -> Result<Self> {
        let mut model = arrays.input().build()?;
        model.set_threads(threads)?;
        let threads = model.threads();
        Ok(Self {
            arrays,
            threads,
            fastest: Arc::new(model),
            hyper_dual: OnceLock::new(),
            pattern: OnceLock::new(),
            pool: Mutex::new(Vec::new()),
        })
    }

    /// The model evaluated with `method` (the hyper-dual one is built on first use).
    pub(crate) fn model(&self, method: HessianMethod) -> Result<&Model> {
        match method {
            HessianMethod::Fastest => Ok(&*self.fastest),
            HessianMethod::HyperDual => {
                if let Some(m) = self.hyper_dual.get() {
                    return Ok(m);
                }
                let mut m = self.arrays.input().build()?;
                m.set_hessian_method(HessianMethod::HyperDual);
                m.set_threads(self.threads)?;
                Ok(self.hyper_dual.get_or_init(|| m))
            }
        }
    }

    /// Number of threads evaluation uses.
    pub(crate) fn threads(&self) -> usize {
        self.threads
    }

    /// The fastest-method model as a shared pointer (what a `DsmProblem` holds).
    pub(crate) fn shared_model(&self) -> Arc<Model> {
        Arc::clone(&self.fastest)
    }

    /// Degrees of freedom, `3 nnode`.
    pub(crate) fn ndof(&self) -> usize {
        self.fastest.ndof()
    }

    /// The Hessian's CSC pattern (built on first use; `OutOfMemory` when it does not fit).
    pub(crate) fn pattern(&self) -> Result<&SparsePattern> {
        if let Some(p) = self.pattern.get() {
            return Ok(p);
        }
        let p = self.fastest.try_sparse_pattern()?;
        Ok(self.pattern.get_or_init(|| p))
    }

    /// Energy at `x`.
    pub(crate) fn energy(&self, x: &[f64]) -> Result<f64> {
        self.fastest.energy(x)
    }

    /// Energy and gradient; `g` written only on success.
    pub(crate) fn energy_gradient(&self, x: &[f64], g: &mut [f64]) -> Result<f64> {
        self.fastest.check_coordinates("x", x)?;
        check_len("gradient", g.len(), self.ndof(), "ndof")?;
        self.fastest.energy_gradient(x, g)
    }

    /// Dense exact Hessian, `ndof x ndof` column-major; written only on success.
    pub(crate) fn hessian(&self, method: HessianMethod, x: &[f64], h: &mut [f64]) -> Result<()> {
        self.fastest.check_coordinates("x", x)?;
        check_len("h", h.len(), self.dense_len()?, "ndof * ndof")?;
        self.model(method)?.hessian_dense(x, h)
    }

    /// The legacy central-difference Hessian with step `eps`; written only on success.
    pub(crate) fn hessian_fd(&self, x: &[f64], eps: f64, h: &mut [f64]) -> Result<()> {
        self.fastest.check_coordinates("x", x)?;
        check_len("h", h.len(), self.dense_len()?, "ndof * ndof")?;
        self.fastest.hessian_central_difference(x, eps, h)
    }

    /// `ndof * ndof`, the length of a dense Hessian (cannot overflow: `nnode <= MAX_NNODE`).
    fn dense_len(&self) -> Result<usize> {
        let n = self.ndof();
        n.checked_mul(n)
            .ok_or_else(|| DsmError::shape(format!("ndof * ndof overflows (ndof = {n})")))
    }

    /// Number of stored entries of the sparse Hessian (both triangles).
    pub(crate) fn sparse_nnz(&self) -> Result<usize> {
        Ok(self.pattern()?.nnz())
    }

    /// Copies the CSC pattern (`col_ptr`: ndof + 1, `row_idx`: nnz) shifted by `index_base`.
    pub(crate) fn sparse_pattern(
        &self,
        index_base: i32,
        col_ptr: &mut [i64],
        row_idx: &mut [i64],
    ) -> Result<()> {
        let base = check_base(index_base)? as i64;
        let p = self.pattern()?;
        check_len("col_ptr", col_ptr.len(), p.ndof() + 1, "ndof + 1")?;
        check_len("row_idx", row_idx.len(), p.nnz(), "nnz")?;
        for (o, &v) in col_ptr.iter_mut().zip(p.col_ptr()) {
            *o = v as i64 + base;
        }
        for (o, &v) in row_idx.iter_mut().zip(p.row_idx()) {
            *o = v as i64 + base;
        }
        Ok(())
    }

    /// Sparse Hessian values aligned with the pattern's `row_idx`; written only on success.
    pub(crate) fn sparse_values(
        &self,
        method: HessianMethod,
        x: &[f64],
        values: &mut [f64],
    ) -> Result<()> {
        self.fastest.check_coordinates("x", x)?;
        check_len("values", values.len(), self.sparse_nnz()?, "nnz")?;
        let model = self.model(method)?;
        let taken = self.pool.lock().unwrap_or_else(|p| p.into_inner()).pop();
        let mut sp = match taken {
            Some(sp) => sp,
            None => SparseHessian::try_new(self.pattern()?.try_clone()?)?,
        };
        let result = model.hessian_sparse(x, &mut sp);
        if result.is_ok() {
            values.copy_from_slice(sp.values());
        }
        self.pool.lock().unwrap_or_else(|p| p.into_inner()).push(sp);
        result
    }

    /// `out = H(x) v`; written only on success.
    pub(crate) fn hvp(
        &self,
        method: HessianMethod,
        x: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.fastest.check_coordinates("x", x)?;
        check_len("v", v.len(), self.ndof(), "ndof")?;
        check_len("out", out.len(), self.ndof(), "ndof")?;
        self.model(method)?.hessian_vector_product(x, v, out)
    }

    /// Degenerate elements at `x` as `(term, element)` 0-based pairs
    /// (term 0 = bonds, 1 = dihedrals).
    pub(crate) fn degenerate(&self, x: &[f64]) -> Result<Vec<(usize, usize)>> {
        Ok(self
            .fastest
            .degenerate_elements(x)?
            .into_iter()
            .map(|d| (d.term_index, d.element))
            .collect())
    }

    /// Writes the degenerate list shifted by `index_base`; fails with
    /// `BufferTooSmall` (writing nothing) when `cap` is below the count.
    pub(crate) fn degenerate_list(
        &self,
        x: &[f64],
        index_base: i32,
        terms: &mut [i32],
        elements: &mut [i64],
    ) -> Result<usize> {
        let base = check_base(index_base)?;
        let list = self.degenerate(x)?;
        if terms.len() < list.len() || elements.len() < list.len() {
            return Err(DsmError::new(
                Status::BufferTooSmall,
                format!(
                    "cap = {} but there are {} degenerate elements",
                    terms.len().min(elements.len()),
                    list.len()
                ),
            ));
        }
        for (k, &(t, e)) in list.iter().enumerate() {
            terms[k] = (t + base) as i32;
            elements[k] = (e + base) as i64;
        }
        Ok(list.len())
    }
}

/// Borrows a handle pointer.
///
/// # Safety
/// `m` must be NULL or a pointer returned by `dsm_model_new_legacy` and not yet freed.
pub(crate) unsafe fn handle<'a>(m: *const DsmModel) -> Result<&'a DsmModel> {
    if m.is_null() {
        return Err(DsmError::new(Status::NullPointer, "model is NULL"));
    }
    // SAFETY: non-NULL, and the caller guarantees a live handle from `dsm_model_new_legacy`.
    Ok(unsafe { &*m })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn handle_is_send_and_sync() {
        assert_send_sync::<DsmModel>();
    }
}

//! Sparse Cholesky of a shifted Hessian `H + σI` (faer), with the shift
//! strategy every caller shares: try σ = 0 (optionally), then σ from
//! `first · max|H_ii|` up by factors of 10 while `σ <= last · max|H_ii|`,
//! and take the first factorisation the caller accepts. Used by the Newton
//! minimizer ([`crate::solve::newton`]), the shift-invert Lanczos of the
//! saddle check ([`crate::path::saddle`]), the Newton image steps of NEB and
//! the string method ([`crate::path::newton_step`]) and the linear solves of
//! [`crate::shell::linear`]. Matrices store both triangles and their diagonal;
//! the factorisation reads the lower triangle.
//!
//! Parallelism: every sparse factorisation and solve of the crate (this
//! module and the sparse LU) runs with [`solver_par`], set process-wide by
//! [`set_solver_threads`] (default 1: sequential). faer's own default would
//! use every core of the machine, and its dense kernels split work by the
//! thread count, so results would change in the last bits from one machine
//! to another. With an explicit count, the same inputs and count give the
//! same bits on any machine.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky};
use faer::sparse::SparseColMat;
use faer::{Conj, Par, Side};

use crate::error::{DsmError, Result, Status};

/// Numeric factorisations attempted and those that failed (not positive
/// definite), process-wide; read by [`factorisation_counts`].
static NUMERIC_CALLS: AtomicUsize = AtomicUsize::new(0);
static NUMERIC_FAILURES: AtomicUsize = AtomicUsize::new(0);

/// Numeric Cholesky factorisations attempted in this process and how many of
/// them failed (a shift that left the matrix indefinite). For cost reports:
/// the difference of two readings counts the factorisations in between.
pub fn factorisation_counts() -> (usize, usize) {
    (
        NUMERIC_CALLS.load(Ordering::Relaxed),
        NUMERIC_FAILURES.load(Ordering::Relaxed),
    )
}

/// Threads of the sparse factorisations and solves (see the module docs).
static SOLVER_THREADS: AtomicUsize = AtomicUsize::new(1);

/// Sets the threads of every sparse factorisation and solve in this process
/// (`0` = all cores; more than the cores are clamped, with a `log` warning).
/// Returns the count set. Results are deterministic for a given count.
pub fn set_solver_threads(n: usize) -> usize {
    let (n, warning) = crate::limits::thread_count(n);
    if let Some(w) = warning {
        log::warn!("solver threads: {w}");
    }
    SOLVER_THREADS.store(n, Ordering::Relaxed);
    n
}

/// Threads of the sparse factorisations and solves ([`set_solver_threads`]).
pub fn solver_threads() -> usize {
    SOLVER_THREADS.load(Ordering::Relaxed).max(1)
}

/// The faer parallelism of [`solver_threads`]: sequential for 1.
pub fn solver_par() -> Par {
    match solver_threads() {
        1 => Par::Seq,
        n => Par::rayon(n),
    }
}

/// A numeric Cholesky factor `L Lᵀ = P (H + σI) Pᵀ` (with its symbolic part).
#[derive(Clone, Debug)]
pub struct Factor {
    symbolic: Arc<SymbolicCholesky<usize>>,
    values: Vec<f64>,
}

impl Factor {
    /// Bytes held by the numeric factor's values.
    pub fn value_bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<f64>()
    }

    /// Overwrites `rhs` (n × k, column-major) with `(H + σI)⁻¹ rhs`.
    pub fn solve_in_place(&self, rhs: faer::MatMut<'_, f64>) {
        let par = solver_par();
        let req = self
            .symbolic
            .solve_in_place_scratch::<f64>(rhs.ncols(), par);
        let mut buf = MemBuffer::new(req);
        LltRef::<'_, usize, f64>::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            par,
            MemStack::new(&mut buf),
        );
    }
}

/// The symbolic Cholesky factorisation of `h`'s pattern (lower triangle, AMD ordering).
fn symbolic_of(h: &SparseColMat<usize, f64>) -> Result<Arc<SymbolicCholesky<usize>>> {
    factorize_symbolic_cholesky(
        h.symbolic(),
        Side::Lower,
        Default::default(),
        Default::default(),
    )
    .map(Arc::new)
    .map_err(|e| {
        DsmError::new(
            Status::NumericalFailure,
            format!("symbolic Cholesky factorisation failed: {e:?}"),
        )
    })
}

/// The numeric factor of `m` with the symbolic factorisation `symbolic`;
/// `None` when `m` is not positive definite or memory runs out.
fn numeric(symbolic: Arc<SymbolicCholesky<usize>>, m: &SparseColMat<usize, f64>) -> Option<Factor> {
    NUMERIC_CALLS.fetch_add(1, Ordering::Relaxed);
    let f = numeric_inner(symbolic, m);
    if f.is_none() {
        NUMERIC_FAILURES.fetch_add(1, Ordering::Relaxed);
    }
    f
}

fn numeric_inner(
    symbolic: Arc<SymbolicCholesky<usize>>,
    m: &SparseColMat<usize, f64>,
) -> Option<Factor> {
    let par = solver_par();
    let mut values = Vec::new();
    values.try_reserve_exact(symbolic.len_val()).ok()?;
    values.resize(symbolic.len_val(), 0.0);
    let req = symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default());
    let mut buf = MemBuffer::try_new(req).ok()?;
    symbolic
        .factorize_numeric_llt(
            &mut values,
            m.as_ref(),
            Side::Lower,
            LltRegularization::default(),
            par,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .ok()?;
    Some(Factor { symbolic, values })
}

/// The shifts to try, relative to the largest diagonal entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shifts {
    /// Try σ = 0 first.
    pub zero_first: bool,
    /// First nonzero shift, times `max|H_ii|`.
    pub first: f64,
    /// Largest shift tried, times `max|H_ii|`.
    pub last: f64,
}

impl Shifts {
    /// Only σ = 0 (a plain Cholesky).
    pub const NONE: Self = Self {
        zero_first: true,
        first: 1.0,
        last: 0.0,
    };

    /// The absolute shifts for `h`, in the order tried.
    pub fn values(&self, h: &SparseColMat<usize, f64>) -> Vec<f64> {
        let d = max_diag(h).max(1e-300);
        let mut out = Vec::new();
        if self.zero_first {
            out.push(0.0);
        }
        let mut s = self.first * d;
        while s <= self.last * d {
            out.push(s);
            s *= 10.0;
        }
        out
    }
}

/// The symbolic factorisation (fill-reducing ordering, elimination tree) of a
/// sparsity pattern, computed once and reused while the pattern stays the
/// same (every image and iteration of a band has the same pattern, and the
/// symbolic step costs about as much as the numeric one on a shell).
#[derive(Default)]
pub struct SymbolicCache(Mutex<Option<CachedSymbolic>>);

impl std::fmt::Debug for SymbolicCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let held = self.0.lock().map(|s| s.is_some()).unwrap_or(false);
        f.debug_struct("SymbolicCache")
            .field("held", &held)
            .finish()
    }
}

/// A pattern (column pointers, row indices) and its symbolic factorisation.
type CachedSymbolic = (Vec<usize>, Vec<usize>, Arc<SymbolicCholesky<usize>>);

impl SymbolicCache {
    /// The symbolic factorisation of `h`'s pattern (computed on a pattern change).
    pub fn get(&self, h: &SparseColMat<usize, f64>) -> Result<Arc<SymbolicCholesky<usize>>> {
        let sym = h.symbolic();
        let mut slot = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((cp, ri, s)) = slot.as_ref() {
            if cp.as_slice() == sym.col_ptr() && ri.as_slice() == sym.row_idx() {
                return Ok(s.clone());
            }
        }
        let s = symbolic_of(h)?;
        *slot = Some((sym.col_ptr().to_vec(), sym.row_idx().to_vec(), s.clone()));
        Ok(s)
    }
}

/// The process-wide symbolic cache of calls that bring none: the saddle
/// checks, eigenvector following and preconditioners factor many Hessians of
/// one pattern in turn, and the symbolic step costs about as much as the
/// numeric one. The symbolic factorisation is a function of the pattern
/// alone, so sharing it changes no result.
pub fn shared_cache() -> &'static SymbolicCache {
    static SHARED: std::sync::OnceLock<SymbolicCache> = std::sync::OnceLock::new();
    SHARED.get_or_init(SymbolicCache::default)
}

/// Largest absolute diagonal entry of a sparse matrix (0 when none is stored).
pub fn max_diag(h: &SparseColMat<usize, f64>) -> f64 {
    let sym = h.symbolic();
    let (cp, ri) = (sym.col_ptr(), sym.row_idx());
    let vals = h.val();
    let mut m = 0.0f64;
    for j in 0..h.ncols() {
        for k in cp[j]..cp[j + 1] {
            if ri[k] == j {
                m = m.max(vals[k].abs());
            }
        }
    }
    m
}

/// `h + σI`; `None` when a diagonal entry is not stored.
pub fn shifted(h: &SparseColMat<usize, f64>, sigma: f64) -> Option<SparseColMat<usize, f64>> {
    let mut m = h.clone();
    if sigma != 0.0 {
        let sym = h.symbolic();
        let (cp, ri) = (sym.col_ptr(), sym.row_idx());
        let vals = m.val_mut();
        let mut found = 0;
        for j in 0..h.ncols() {
            for k in cp[j]..cp[j + 1] {
                if ri[k] == j {
                    vals[k] += sigma;
                    found += 1;
                }
            }
        }
        if found != h.ncols() {
            return None;
        }
    }
    Some(m)
}

/// The Cholesky factor of `h + σI` (with `cache`'s symbolic factorisation,
/// else the [`shared_cache`]'s); `None` when it is not positive definite or a
/// diagonal is missing.
pub fn factor(
    h: &SparseColMat<usize, f64>,
    sigma: f64,
    cache: Option<&SymbolicCache>,
) -> Option<Factor> {
    let m = shifted(h, sigma)?;
    let symbolic = cache.unwrap_or_else(|| shared_cache()).get(h).ok()?;
    numeric(symbolic, &m)
}

/// Tries the shifts in order; returns the first `accept(factor, σ)` that is
/// `Some` (the factor is handed over, so `accept` may keep it), or `None`
/// when no shift factors and is accepted.
pub fn first_accepted<T>(
    h: &SparseColMat<usize, f64>,
    shifts: &Shifts,
    cache: Option<&SymbolicCache>,
    mut accept: impl FnMut(Factor, f64) -> Option<T>,
) -> Option<T> {
    shifts
        .values(h)
        .into_iter()
        .find_map(|sigma| factor(h, sigma, cache).and_then(|f| accept(f, sigma)))
}

/// The first factorisation of `h + σI` over `shifts`, with its σ; an error
/// naming `what` when none succeeds.
pub fn factor_shifted(
    h: &SparseColMat<usize, f64>,
    shifts: &Shifts,
    cache: Option<&SymbolicCache>,
    what: &str,
) -> Result<(Factor, f64)> {
    first_accepted(h, shifts, cache, |f, sigma| Some((f, sigma))).ok_or_else(|| {
        DsmError::new(
            Status::NumericalFailure,
            format!("no positive-definite shift of {what} found"),
        )
    })
}

/// `x = F⁻¹ rhs`; `None` when the solution is not finite.
pub fn solve(f: &Factor, rhs: &[f64]) -> Option<Vec<f64>> {
    let n = rhs.len();
    let mut x = faer::Mat::<f64>::from_fn(n, 1, |i, _| rhs[i]);
    f.solve_in_place(x.as_mut());
    let out: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
    out.iter().all(|v| v.is_finite()).then_some(out)
}

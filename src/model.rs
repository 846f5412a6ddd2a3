//! Assembly: a [`Model`] is a list of [`Term`]s over `nnode` nodes, and
//! evaluates energy, gradient, dense and sparse Hessians and Hessian-vector
//! products of their sum.
//!
//! Global vectors are node-major, `x[3 i + d]` for 0-based node `i` and
//! component `d` — the same memory as the legacy `x(3*i-2:3*i)` for 1-based `i`.
//! Dense Hessians are `ndof x ndof`, column-major (symmetric).

use std::sync::Mutex;

use crate::error::{check_finite, DsmError, Result, Status};
use crate::sparse::{SparseHessian, SparsePattern};
use crate::term::{HessianMethod, Term, MAX_NODES};

mod parallel;
use parallel::Threads;

pub use parallel::PARALLEL_MIN_ELEMENTS;

/// An element that hit its kernel's degenerate-geometry guard.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DegenerateElement {
    /// Name of the term (e.g. `"dihedral"`).
    pub term: &'static str,
    /// 0-based index of the term within the model.
    pub term_index: usize,
    /// 0-based element index within the term.
    pub element: usize,
}

/// A set of energy terms over `nnode` nodes (3 degrees of freedom each).
///
/// Evaluation runs on one thread unless [`Model::set_threads`] asks for more.
#[derive(Debug)]
pub struct Model {
    nnode: usize,
    terms: Vec<Box<dyn Term>>,
    hessian_method: HessianMethod,
    threads: Threads,
    /// Reused `ndof` work array of [`Model::energy_gradient`] (a fresh
    /// multi-megabyte allocation per call costs page faults at 100k nodes).
    /// Taken with `try_lock`: concurrent callers fall back to a new array.
    scratch: Mutex<Vec<f64>>,
}

impl Model {
    /// An empty model over `nnode` nodes (zero energy until terms are added).
    pub fn new(nnode: usize) -> Self {
        Self {
            nnode,
            terms: Vec::new(),
            hessian_method: HessianMethod::default(),
            threads: Threads::default(),
            scratch: Mutex::new(Vec::new()),
        }
    }

    /// Sets the number of threads that energy and energy+gradient evaluation use
    /// (`0` = all available cores). The default is 1: results are then summed in
    /// element order, term by term, exactly as a serial loop would.
    ///
    /// With `n > 1` threads and at least [`PARALLEL_MIN_ELEMENTS`] elements, the
    /// elements of every term are split into `n` contiguous ranges; range `t`
    /// of every term is accumulated (in element order) into its own gradient
    /// buffer and energy, and the buffers are then added in order `0, 1, …, n-1`.
    /// The result is deterministic for a given `n`, and differs from the
    /// one-thread result only by rounding (≤ 1e-12 relative in our tests).
    /// Memory: one extra `ndof`-sized gradient buffer per extra thread, kept
    /// by the model between calls (each call clears and adds back only the
    /// degrees of freedom that thread's elements touch).
    ///
    /// Hessians (dense, sparse) and Hessian-vector products use the same
    /// threads by owner-computes (each thread owns the columns/rows of a range
    /// of nodes); their results are identical whatever `n`.
    /// `n = 0` means all cores; `n` above the cores is clamped to the cores
    /// (a `log` warning; [`crate::limits::thread_count`] gives it to callers
    /// that report it). Fails with [`Status::InvalidArgument`] if the thread
    /// pool cannot be built.
    pub fn set_threads(&mut self, n: usize) -> Result<()> {
        self.threads = Threads::new(n)?;
        Ok(())
    }

    /// Number of threads evaluation uses (see [`Model::set_threads`]).
    pub fn threads(&self) -> usize {
        self.threads.count()
    }

    /// Adds a term; fails when an element names a node `>= nnode`.
    pub fn with_term(mut self, term: impl Term + 'static) -> Result<Self> {
        self.add_term(Box::new(term))?;
        Ok(self)
    }

    /// Adds a boxed term; fails when an element names a node `>= nnode` or has
    /// more than [`MAX_NODES`] nodes.
    pub fn add_term(&mut self, term: Box<dyn Term>) -> Result<()> {
        if term.nodes_per_element() > MAX_NODES {
            return Err(DsmError::invalid(format!(
                "{} elements have {} nodes; at most {MAX_NODES} are supported",
                term.name(),
                term.nodes_per_element()
            )));
        }
        for e in 0..term.len() {
            if let Some(&n) = term.nodes(e).iter().find(|&&n| n >= self.nnode) {
                return Err(DsmError::invalid(format!(
                    "{} element {} names node {} (0-based) but the model has {} nodes",
                    term.name(),
                    e,
                    n,
                    self.nnode
                )));
            }
        }
        self.terms.push(term);
        Ok(())
    }

    /// Selects how element Hessians are computed (default: [`HessianMethod::Fastest`]).
    pub fn set_hessian_method(&mut self, method: HessianMethod) {
        self.hessian_method = method;
    }

    /// The current element-Hessian method.
    pub fn hessian_method(&self) -> HessianMethod {
        self.hessian_method
    }

    /// Number of nodes.
    pub fn nnode(&self) -> usize {
        self.nnode
    }

    /// Number of degrees of freedom, `3 nnode`.
    pub fn ndof(&self) -> usize {
        3 * self.nnode
    }

    /// The terms, in the order they were added.
    pub fn terms(&self) -> &[Box<dyn Term>] {
        &self.terms
    }

    /// Checks that `x` has `ndof` finite entries; `what` names it in the message.
    pub fn check_coordinates(&self, what: &str, x: &[f64]) -> Result<()> {
        if x.len() != self.ndof() {
            return Err(DsmError::shape(format!(
                "{what} has {} entries, expected ndof = 3 * nnode = {}",
                x.len(),
                self.ndof()
            )));
        }
        check_finite(what, x)
    }

    fn check_output(&self, what: &str, values: &[f64]) -> Result<()> {
        if all_finite(values) {
            return Ok(());
        }
        check_finite(what, values).map_err(|e| {
            DsmError::new(
                Status::NonFinite,
                format!(
                    "{} (overflow: coordinates too large for the parameters?)",
                    e.message
                ),
            )
        })
    }

    /// Total energy at `x` (length `ndof`).
    pub fn energy(&self, x: &[f64]) -> Result<f64> {
        self.check_coordinates("x", x)?;
        let e = parallel::energy(&self.threads, &self.terms, x);
        self.check_output("energy", &[e])?;
        Ok(e)
    }

    /// Energy and gradient at `x`; `g` (length `ndof`) is overwritten only on success.
    pub fn energy_gradient(&self, x: &[f64], g: &mut [f64]) -> Result<f64> {
        self.check_coordinates("x", x)?;
        self.check_len("gradient", g.len(), self.ndof())?;
        let mut guard = self.scratch.try_lock().ok();
        let mut own = Vec::new();
        let grad: &mut Vec<f64> = guard.as_deref_mut().unwrap_or(&mut own);
        grad.clear();
        crate::error::reserve(grad, "the gradient work array", self.ndof())?;
        grad.resize(self.ndof(), 0.0);
        let energy = parallel::energy_gradient(&self.threads, &self.terms, x, grad);
        self.check_output("energy", &[energy])?;
        self.check_output("gradient", grad)?;
        g.copy_from_slice(grad);
        Ok(energy)
    }

    /// Calls `visit(nodes, local_hessian)` for every element, with the local
    /// Hessian `3k x 3k` column-major. Returns the total energy.
    pub fn for_each_element_hessian(
        &self,
        x: &[f64],
        mut visit: impl FnMut(&[usize], &[f64]),
    ) -> Result<f64> {
        self.check_coordinates("x", x)?;
        let mut energy = 0.0;
        let mut g = [0.0; 3 * MAX_NODES];
        let mut h = vec![0.0; 9 * MAX_NODES * MAX_NODES];
        for t in &self.terms {
            let k = t.nodes_per_element();
            let (gl, hl) = (&mut g[..3 * k], &mut h[..9 * k * k]);
            for e in 0..t.len() {
                energy += t.energy_gradient_hessian(e, x, self.hessian_method, gl, hl);
                visit(t.nodes(e), hl);
            }
        }
        Ok(energy)
    }

    /// Dense Hessian at `x`: `h` is `ndof x ndof` column-major, overwritten only on success.
    ///
    /// Assembled through the sparse pattern (O(nnz) work memory; threaded like
    /// [`Model::hessian_sparse`]), then written into `h` in one pass, so the
    /// `ndof²` matrix is touched once.
    pub fn hessian_dense(&self, x: &[f64], h: &mut [f64]) -> Result<()> {
        let n = self.ndof();
        self.check_len("hessian", h.len(), dense_len(n)?)?;
        let mut sparse = SparseHessian::try_new(self.try_sparse_pattern()?)?;
        self.hessian_sparse(x, &mut sparse)?;
        let pattern = sparse.pattern();
        let (col_ptr, row_idx, values) = (pattern.col_ptr(), pattern.row_idx(), sparse.values());
        for (c, col) in h.chunks_exact_mut(n.max(1)).enumerate().take(n) {
            col.fill(0.0);
            for k in col_ptr[c]..col_ptr[c + 1] {
                col[row_idx[k]] = values[k];
            }
        }
        Ok(())
    }

    /// The sparsity pattern of the Hessian (both triangles), built once per model.
    /// Panics when memory runs out ([`Model::try_sparse_pattern`] reports it).
    pub fn sparse_pattern(&self) -> SparsePattern {
        SparsePattern::new(self.ndof(), &self.terms)
    }

    /// The sparsity pattern, or [`Status::OutOfMemory`] when it does not fit in memory.
    pub fn try_sparse_pattern(&self) -> Result<SparsePattern> {
        SparsePattern::try_new(self.ndof(), &self.terms)
    }

    /// Refills the values of a sparse Hessian built on this model's pattern
    /// ([`Model::sparse_pattern`]); values are overwritten only on success.
    pub fn hessian_sparse(&self, x: &[f64], out: &mut SparseHessian) -> Result<()> {
        let expected: usize = self
            .terms
            .iter()
            .map(|t| t.len() * t.nodes_per_element().pow(2))
            .sum();
        let pattern = out.pattern();
        let same_terms = pattern.term_lengths().len() == self.terms.len()
            && pattern
                .term_lengths()
                .iter()
                .zip(&self.terms)
                .all(|(&n, t)| n == t.len());
        if pattern.ndof() != self.ndof() || pattern.positions().len() != expected || !same_terms {
            return Err(DsmError::invalid(
                "sparse Hessian was built on a different model's pattern",
            ));
        }
        let mut values = out.take_spare();
        let result = self.fill_sparse(x, out.pattern(), &mut values);
        match result {
            Ok(()) => {
                out.commit_values(values);
                Ok(())
            }
            Err(e) => {
                out.return_spare(values);
                Err(e)
            }
        }
    }

    /// Assembles the Hessian values on `pattern` into `values` (`nnz` long,
    /// any prior contents). With several threads, each owns the columns of a
    /// range of nodes (elements on a range boundary are evaluated by both
    /// owners); every value receives its contributions in element order,
    /// starting from `+0.0`, so the result is the same bit for bit whatever
    /// the thread count (and the same as zeroing the whole array first).
    ///
    /// One pass over the value array: following the pattern's schedule
    /// ([`SparsePattern::batches`]), the first term with elements zeroes each
    /// column just before its first contribution, and the last one scans each
    /// column for finiteness just after its last contribution, both while the
    /// column is in cache. Columns no element touches are zeroed (and scanned)
    /// at the end.
    fn fill_sparse(&self, x: &[f64], pattern: &SparsePattern, values: &mut [f64]) -> Result<()> {
        use crate::sparse::REFILL_BATCH;
        use std::sync::atomic::{AtomicBool, Ordering};
        self.check_coordinates("x", x)?;
        let first = self.terms.iter().position(|t| !t.is_empty());
        let last = self.terms.iter().rposition(|t| !t.is_empty());
        let bad = AtomicBool::new(false);
        parallel::by_node_ranges(
            &self.threads,
            &self.terms,
            self.nnode,
            values,
            |n| pattern.node_value_start(n),
            |owned, piece, offset| {
                // value index (in `piece`) of node `n`'s first column, `n` in owned
                let at = |n: usize| pattern.node_value_start(n) - offset;
                // the owned node columns `..zeroed` are zeroed, `..scanned` checked
                let (mut zeroed, mut scanned) = (owned.start, owned.start);
                let mut finite = true;
                for (ti, t) in self.terms.iter().enumerate() {
                    let positions = pattern.term_positions(ti);
                    for (j, batch) in pattern.batches(ti).iter().enumerate() {
                        if Some(ti) == first {
                            let upto = batch.ahead.clamp(owned.start, owned.end);
                            if upto > zeroed {
                                piece[at(zeroed)..at(upto)].fill(0.0);
                                zeroed = upto;
                            }
                        }
                        let elements = j * REFILL_BATCH..((j + 1) * REFILL_BATCH).min(t.len());
                        let mut sink = pattern.sink(positions, owned.clone(), piece, offset);
                        t.add_hessian(elements, x, self.hessian_method, &mut sink);
                        if Some(ti) == last {
                            let upto = batch.behind.clamp(owned.start, owned.end);
                            if upto > scanned {
                                finite &= all_finite(&piece[at(scanned)..at(upto)]);
                                scanned = upto;
                            }
                        }
                    }
                    if Some(ti) == first && zeroed < owned.end {
                        // columns only later terms (or no element) touch
                        piece[at(zeroed)..].fill(0.0);
                        zeroed = owned.end;
                    }
                }
                if zeroed < owned.end {
                    // no term has elements
                    piece[at(zeroed)..].fill(0.0);
                }
                if scanned < owned.end {
                    finite &= all_finite(&piece[at(scanned)..]);
                }
                if !finite {
                    bad.store(true, Ordering::Relaxed);
                }
            },
        );
        if bad.load(Ordering::Relaxed) {
            self.check_output("hessian", values)?;
            // a scan found a non-finite value that the full check did not
            return Err(DsmError::new(Status::NonFinite, "non-finite Hessian value"));
        }
        Ok(())
    }

    /// `out = H(x) v` without forming `H` (O(elements) work, O(ndof) memory).
    /// Threaded like [`Model::hessian_sparse`] (each thread owns a range of
    /// rows); the result does not depend on the thread count.
    pub fn hessian_vector_product(&self, x: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        let n = self.ndof();
        self.check_coordinates("x", x)?;
        self.check_len("v", v.len(), n)?;
        self.check_len("out", out.len(), n)?;
        check_finite("v", v)?;
        let mut hv = crate::error::try_vec("the Hessian-vector product", n, 0.0)?;
        parallel::by_node_ranges(
            &self.threads,
            &self.terms,
            self.nnode,
            &mut hv,
            |node| 3 * node,
            |owned, piece, offset| {
                let mut g = [0.0; 3 * MAX_NODES];
                let mut h = vec![0.0; 9 * MAX_NODES * MAX_NODES];
                for t in &self.terms {
                    let k = t.nodes_per_element();
                    let (gl, hl) = (&mut g[..3 * k], &mut h[..9 * k * k]);
                    for e in 0..t.len() {
                        let nodes = t.nodes(e);
                        if !nodes.iter().any(|nd| owned.contains(nd)) {
                            continue;
                        }
                        t.energy_gradient_hessian(e, x, self.hessian_method, gl, hl);
                        scatter_matrix(nodes, hl, |r, c, val| {
                            if owned.contains(&(r / 3)) {
                                piece[r - offset] += val * v[c];
                            }
                        });
                    }
                }
            },
        );
        self.check_output("hessian-vector product", &hv)?;
        out.copy_from_slice(&hv);
        Ok(())
    }

    /// The legacy `comphdiff`: column `i` of `h` is `(g(x + eps e_i) - g(x - eps e_i)) / (2 eps)`
    /// (not symmetrised, as in the thesis). `h` is `ndof x ndof` column-major,
    /// overwritten only on success. `eps` must be finite, positive and large
    /// enough that `x(i) + eps` and `x(i) - eps` differ from `x(i)` for every `i`
    /// (a smaller step would give a zero or meaningless column).
    pub fn hessian_central_difference(&self, x: &[f64], eps: f64, h: &mut [f64]) -> Result<()> {
        let n = self.ndof();
        self.check_coordinates("x", x)?;
        self.check_len("hessian", h.len(), dense_len(n)?)?;
        let dense =
            crate::fd::hessian_columns(x, eps, |x, g| self.energy_gradient(x, g).map(|_| ()))?;
        self.check_output("hessian", &dense)?;
        h.copy_from_slice(&dense);
        Ok(())
    }

    /// Elements that hit their degenerate-geometry guard at `x`.
    pub fn degenerate_elements(&self, x: &[f64]) -> Result<Vec<DegenerateElement>> {
        self.check_coordinates("x", x)?;
        let mut out = Vec::new();
        for (ti, t) in self.terms.iter().enumerate() {
            for e in 0..t.len() {
                if t.is_degenerate(e, x) {
                    out.push(DegenerateElement {
                        term: t.name(),
                        term_index: ti,
                        element: e,
                    });
                }
            }
        }
        Ok(out)
    }

    fn check_len(&self, what: &str, got: usize, want: usize) -> Result<()> {
        if got == want {
            Ok(())
        } else {
            Err(DsmError::shape(format!(
                "{what} has {got} entries, expected {want}"
            )))
        }
    }
}

/// True when every entry is finite: a branch-free scan in blocks of 8 (it
/// vectorises, unlike a search that stops at the first bad entry); the
/// caller finds the first bad entry only when this says there is one.
fn all_finite(values: &[f64]) -> bool {
    let (blocks, rest) = values.as_chunks::<8>();
    blocks.chunks(512).all(|run| {
        !run.iter().fold(false, |bad, b| {
            b.iter().fold(bad, |bad, v| bad | !v.is_finite())
        })
    }) && rest.iter().all(|v| v.is_finite())
}

/// `n * n` entries of a dense `n x n` matrix, or a shape error when that overflows.
fn dense_len(n: usize) -> Result<usize> {
    n.checked_mul(n).ok_or_else(|| {
        DsmError::shape(format!(
            "a dense {n} x {n} Hessian has more entries than memory can hold"
        ))
    })
}

/// Adds a local node-major vector into the global one.
#[inline]
pub fn scatter_vector(nodes: &[usize], local: &[f64], global: &mut [f64]) {
    for (a, &n) in nodes.iter().enumerate() {
        for d in 0..3 {
            global[3 * n + d] += local[3 * a + d];
        }
    }
}

/// Calls `add(global_row, global_col, value)` for every entry of a local
/// `3k x 3k` column-major Hessian.
#[inline]
pub fn scatter_matrix(nodes: &[usize], local: &[f64], mut add: impl FnMut(usize, usize, f64)) {
    let m = 3 * nodes.len();
    for (b, &nb) in nodes.iter().enumerate() {
        for db in 0..3 {
            let c = 3 * b + db;
            for (a, &na) in nodes.iter().enumerate() {
                for da in 0..3 {
                    add(3 * na + da, 3 * nb + db, local[3 * a + da + m * c]);
                }
            }
        }
    }
}

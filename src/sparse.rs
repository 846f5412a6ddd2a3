//! Sparse Hessians in compressed sparse column (CSC) form, with the pattern
//! built once per model and the values refilled at every evaluation.
//!
//! The pattern is node-blocked: node `n` couples to the sorted set of nodes it
//! shares an element with (itself included), and every one of its three columns
//! holds the same `3 x deg(n)` rows. Both triangles are stored. For each element
//! the pattern keeps, per local node pair `(a, b)`, the position of node `a`'s
//! block in node `b`'s columns (`k^2` `u32`s per element), so refilling is a
//! direct scatter with no search and no sort.
//!
//! The pattern also keeps, per term, a schedule of its elements in batches of
//! `REFILL_BATCH`: which node columns must be zeroed before a batch runs
//! and which are final after it. The refill uses it to zero each column just
//! before its first contribution and to scan it for finiteness just after
//! its last one, while it is still in cache, instead of three extra passes
//! over the whole value array.

use crate::error::{reserve, try_copy, try_vec, Result};
use crate::term::Term;

pub use crate::hessian_sink::HessianSink;

/// `H v` for a `faer` CSC matrix storing both triangles (`v.len()` columns).
pub fn csc_mul_vec(h: &faer::sparse::SparseColMat<usize, f64>, v: &[f64]) -> Vec<f64> {
    let sym = h.symbolic();
    let (cp, ri, val) = (sym.col_ptr(), sym.row_idx(), h.val());
    let mut out = vec![0.0; h.nrows()];
    for (j, &vj) in v.iter().enumerate() {
        for k in cp[j]..cp[j + 1] {
            out[ri[k]] += val[k] * vj;
        }
    }
    out
}

/// Local node indices are packed below this factor (elements have at most
/// [`crate::term::MAX_NODES`] nodes).
const MAX_LOCAL: usize = crate::term::MAX_NODES;

/// Elements per batch of the refill schedule ([`SparsePattern::batches`]).
pub(crate) const REFILL_BATCH: usize = 64;

/// One batch of [`REFILL_BATCH`] consecutive elements of a term (the last
/// batch may be shorter), for the refill schedule. Node ids are 0-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Batch {
    /// One past the largest node of this term's elements in this batch and
    /// all earlier ones: the node columns `..ahead` must be zeroed before it.
    pub(crate) ahead: usize,
    /// The smallest node of this term's elements in all later batches
    /// (`nnode` when there are none): once the batch is added, columns
    /// `..behind` receive nothing more from this term.
    pub(crate) behind: usize,
}

/// The CSC pattern of a model's Hessian and the scatter table of its elements.
#[derive(Clone, Debug)]
pub struct SparsePattern {
    ndof: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Offset of node `n`'s first column entry block: `9 * nbr_ptr[n]`.
    nbr_ptr: Vec<usize>,
    /// Per element (in model order), `k^2` block positions, column node major.
    positions: Vec<u32>,
    /// Element count of every term the pattern was built from.
    term_len: Vec<usize>,
    /// Term `t`'s block positions are `positions[term_pos[t]..term_pos[t + 1]]`.
    term_pos: Vec<usize>,
    /// Term `t`'s batches are `batches[batch_ptr[t]..batch_ptr[t + 1]]`.
    batch_ptr: Vec<usize>,
    /// The refill schedule of every term, in term order.
    batches: Vec<Batch>,
}

impl SparsePattern {
    /// Builds the pattern for `ndof = 3 nnode` degrees of freedom from the model's terms.
    ///
    /// Panics when memory runs out; [`SparsePattern::try_new`] reports that instead.
    pub fn new(ndof: usize, terms: &[Box<dyn Term>]) -> Self {
        Self::try_new(ndof, terms).unwrap_or_else(|e| panic!("{}", e.message))
    }

    /// Builds the pattern, failing with [`crate::Status::OutOfMemory`] (and
    /// allocating nothing that outlives the call) when a buffer cannot be had.
    ///
    /// O(total element-node incidences) time, no per-node allocation: a CSR
    /// node → (element, local node) incidence is built by counting sort; each
    /// node's neighbour list is then collected with a marker array (sorted, it
    /// is short) and each element's block positions are read from a slot array.
    pub fn try_new(ndof: usize, terms: &[Box<dyn Term>]) -> Result<Self> {
        let nnode = ndof / 3;
        // First position-table entry of each term, and its nodes per element.
        let mut term_start = Vec::with_capacity(terms.len());
        let mut total = 0usize;
        for t in terms {
            term_start.push(total);
            total += t.len() * t.nodes_per_element().pow(2);
        }
        // Incidence CSR: for node n, entries inc[inc_ptr[n]..inc_ptr[n + 1]]
        // are (term, element, local index) packed as (term, element * 8 + local).
        let mut inc_ptr = try_vec("the sparse pattern (node incidences)", nnode + 1, 0usize)?;
        for t in terms {
            for e in 0..t.len() {
                for &n in t.nodes(e) {
                    inc_ptr[n + 1] += 1;
                }
            }
        }
        for n in 0..nnode {
            inc_ptr[n + 1] += inc_ptr[n];
        }
        let mut fill = try_copy("the sparse pattern (node incidences)", &inc_ptr)?;
        let mut inc: Vec<(u32, usize)> = try_vec(
            "the sparse pattern (node incidences)",
            inc_ptr[nnode],
            (0, 0),
        )?;
        for (ti, t) in terms.iter().enumerate() {
            for e in 0..t.len() {
                for (b, &n) in t.nodes(e).iter().enumerate() {
                    inc[fill[n]] = (ti as u32, e * MAX_LOCAL + b);
                    fill[n] += 1;
                }
            }
        }
        drop(fill);
        const WHAT: &str = "the sparse pattern";
        let mut nbr_ptr = Vec::new();
        reserve(&mut nbr_ptr, WHAT, nnode + 1)?;
        nbr_ptr.push(0usize);
        let mut nbr: Vec<usize> = Vec::new();
        reserve(&mut nbr, WHAT, 8 * nnode)?;
        let mut positions = try_vec(WHAT, total, 0u32)?;
        let mut mark = try_vec(WHAT, nnode, usize::MAX)?;
        let mut slot = try_vec(WHAT, nnode, 0u32)?;
        for n in 0..nnode {
            let start = nbr.len();
            // at most the node itself plus every node of every incident element
            let most: usize = 1 + inc[inc_ptr[n]..inc_ptr[n + 1]]
                .iter()
                .map(|&(ti, _)| terms[ti as usize].nodes_per_element())
                .sum::<usize>();
            if nbr.capacity() - nbr.len() < most {
                let grow = most.max(nbr.len()); // amortised doubling
                reserve(&mut nbr, WHAT, grow)?;
            }
            mark[n] = n;
            nbr.push(n);
            for &(ti, code) in &inc[inc_ptr[n]..inc_ptr[n + 1]] {
                for &a in terms[ti as usize].nodes(code / MAX_LOCAL) {
                    if mark[a] != n {
                        mark[a] = n;
                        nbr.push(a);
                    }
                }
            }
            nbr[start..].sort_unstable();
            for (p, &a) in nbr[start..].iter().enumerate() {
                slot[a] = p as u32;
            }
            for &(ti, code) in &inc[inc_ptr[n]..inc_ptr[n + 1]] {
                let t = &terms[ti as usize];
                let k = t.nodes_per_element();
                let (e, b) = (code / MAX_LOCAL, code % MAX_LOCAL);
                let at = term_start[ti as usize] + e * k * k + b * k;
                for (a, &na) in t.nodes(e).iter().enumerate() {
                    positions[at + a] = slot[na];
                }
            }
            nbr_ptr.push(nbr.len());
        }
        drop((inc, mark, slot));
        let (term_len, batch_ptr, batches) = schedule(nnode, terms)?;
        term_start.push(total);
        let mut col_ptr = Vec::new();
        reserve(&mut col_ptr, WHAT, ndof + 1)?;
        let mut row_idx = Vec::new();
        reserve(&mut row_idx, WHAT, 9 * nbr.len())?;
        col_ptr.push(0);
        for n in 0..nnode {
            let list = &nbr[nbr_ptr[n]..nbr_ptr[n + 1]];
            for _ in 0..3 {
                for &m in list {
                    row_idx.extend_from_slice(&[3 * m, 3 * m + 1, 3 * m + 2]);
                }
                col_ptr.push(row_idx.len());
            }
        }
        Ok(Self {
            ndof,
            col_ptr,
            row_idx,
            nbr_ptr,
            positions,
            term_len,
            term_pos: term_start,
            batch_ptr,
            batches,
        })
    }

    /// A copy, or [`crate::Status::OutOfMemory`] when it does not fit.
    pub fn try_clone(&self) -> Result<Self> {
        const WHAT: &str = "a copy of the sparse pattern";
        Ok(Self {
            ndof: self.ndof,
            col_ptr: try_copy(WHAT, &self.col_ptr)?,
            row_idx: try_copy(WHAT, &self.row_idx)?,
            nbr_ptr: try_copy(WHAT, &self.nbr_ptr)?,
            positions: try_copy(WHAT, &self.positions)?,
            term_len: try_copy(WHAT, &self.term_len)?,
            term_pos: try_copy(WHAT, &self.term_pos)?,
            batch_ptr: try_copy(WHAT, &self.batch_ptr)?,
            batches: try_copy(WHAT, &self.batches)?,
        })
    }

    /// Matrix dimension (`ndof`).
    pub fn ndof(&self) -> usize {
        self.ndof
    }
    /// Number of stored entries (both triangles).
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
    /// Column pointers, length `ndof + 1` (0-based).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }
    /// Row indices, sorted within each column (0-based).
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
    /// The per-element block-position table (for assembly).
    pub(crate) fn positions(&self) -> &[u32] {
        &self.positions
    }
    /// Term `t`'s part of the block-position table (`k^2` per element).
    pub(crate) fn term_positions(&self, t: usize) -> &[u32] {
        &self.positions[self.term_pos[t]..self.term_pos[t + 1]]
    }
    /// Element count of every term the pattern was built from, in term order.
    pub(crate) fn term_lengths(&self) -> &[usize] {
        &self.term_len
    }
    /// The refill schedule of term `t`: batch `j` covers its elements
    /// `j * REFILL_BATCH..min((j + 1) * REFILL_BATCH, len)`.
    pub(crate) fn batches(&self, t: usize) -> &[Batch] {
        &self.batches[self.batch_ptr[t]..self.batch_ptr[t + 1]]
    }
    /// Index in the value array of node `n`'s first column (`n = nnode` gives `nnz`).
    #[inline]
    pub(crate) fn node_value_start(&self, n: usize) -> usize {
        9 * self.nbr_ptr[n]
    }
    /// The sink of one refill task: the owned node columns `owned`, whose
    /// values are `piece` (starting at value index `offset`), for the term
    /// whose block positions are `positions` ([`SparsePattern::term_positions`]).
    pub(crate) fn sink<'a>(
        &'a self,
        positions: &'a [u32],
        owned: std::ops::Range<usize>,
        piece: &'a mut [f64],
        offset: usize,
    ) -> HessianSink<'a> {
        HessianSink::new(&self.nbr_ptr, positions, owned, piece, offset)
    }
}

/// The element count of every term, the start of every term's batches, and
/// the batches of all terms (see [`schedule`]).
type Schedule = (Vec<usize>, Vec<usize>, Vec<Batch>);

/// The refill schedule of `terms` over `nnode` nodes: the element count of
/// every term, and per term its batches (see [`Batch`]), concatenated.
/// O(element-node incidences) time.
fn schedule(nnode: usize, terms: &[Box<dyn Term>]) -> Result<Schedule> {
    const WHAT: &str = "the sparse pattern (refill schedule)";
    let term_len: Vec<usize> = terms.iter().map(|t| t.len()).collect();
    let mut batch_ptr = Vec::new();
    reserve(&mut batch_ptr, WHAT, terms.len() + 1)?;
    batch_ptr.push(0);
    let total: usize = term_len.iter().map(|n| n.div_ceil(REFILL_BATCH)).sum();
    let mut batches = Vec::new();
    reserve(&mut batches, WHAT, total)?;
    for t in terms {
        let first = batches.len();
        let mut ahead = 0usize;
        for lo in (0..t.len()).step_by(REFILL_BATCH) {
            let mut least = usize::MAX;
            for e in lo..(lo + REFILL_BATCH).min(t.len()) {
                for &n in t.nodes(e) {
                    ahead = ahead.max(n + 1);
                    least = least.min(n);
                }
            }
            // `behind` holds this batch's own smallest node until the suffix pass
            batches.push(Batch {
                ahead,
                behind: least,
            });
        }
        let mut later = nnode;
        for b in batches[first..].iter_mut().rev() {
            let own = b.behind;
            b.behind = later;
            later = later.min(own);
        }
        batch_ptr.push(batches.len());
    }
    Ok((term_len, batch_ptr, batches))
}

/// A sparse Hessian: a pattern and its values (CSC, both triangles).
///
/// Memory: the pattern (`nnz` row indices plus `k²` `u32`s per element) and,
/// once values have been refilled, two value arrays of `nnz` entries: the
/// refill assembles into the spare one and swaps it in only on success.
#[derive(Clone, Debug)]
pub struct SparseHessian {
    pattern: SparsePattern,
    values: Vec<f64>,
    /// Spare value array for refills (empty until the first refill).
    spare: Vec<f64>,
}

impl SparseHessian {
    /// A zero matrix on `pattern`.
    pub fn new(pattern: SparsePattern) -> Self {
        let values = vec![0.0; pattern.nnz()];
        Self {
            pattern,
            values,
            spare: Vec::new(),
        }
    }
    /// A zero matrix on `pattern`, failing with [`crate::Status::OutOfMemory`]
    /// when its value arrays cannot be allocated (both are reserved here, so a
    /// later refill does not allocate).
    pub fn try_new(pattern: SparsePattern) -> Result<Self> {
        let values = try_vec("the sparse Hessian values", pattern.nnz(), 0.0)?;
        let mut spare = Vec::new();
        reserve(&mut spare, "the sparse Hessian values", pattern.nnz())?;
        Ok(Self {
            pattern,
            values,
            spare,
        })
    }
    /// Takes the spare value array, `nnz` entries of stale values (the refill
    /// zeroes every column before its first contribution); it is zeroed only
    /// when it has to be allocated or resized.
    pub(crate) fn take_spare(&mut self) -> Vec<f64> {
        let mut v = std::mem::take(&mut self.spare);
        if v.len() != self.pattern.nnz() {
            v.clear();
            v.resize(self.pattern.nnz(), 0.0);
        }
        v
    }
    /// Makes `values` the current values; the old ones become the spare array.
    pub(crate) fn commit_values(&mut self, values: Vec<f64>) {
        debug_assert_eq!(values.len(), self.values.len());
        self.spare = std::mem::replace(&mut self.values, values);
    }
    /// Returns an unused spare array (after a failed refill).
    pub(crate) fn return_spare(&mut self, values: Vec<f64>) {
        self.spare = values;
    }
    /// The pattern.
    pub fn pattern(&self) -> &SparsePattern {
        &self.pattern
    }
    /// The values, aligned with [`SparsePattern::row_idx`].
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Mutable values.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }
    /// Entry `(row, col)` (0-based), zero when outside the pattern.
    pub fn get(&self, row: usize, col: usize) -> f64 {
        let (lo, hi) = (self.pattern.col_ptr[col], self.pattern.col_ptr[col + 1]);
        match self.pattern.row_idx[lo..hi].binary_search(&row) {
            Ok(k) => self.values[lo + k],
            Err(_) => 0.0,
        }
    }
    /// `out = H v`.
    pub fn mul_vec(&self, v: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for (c, &vc) in v.iter().enumerate() {
            let (lo, hi) = (self.pattern.col_ptr[c], self.pattern.col_ptr[c + 1]);
            for k in lo..hi {
                out[self.pattern.row_idx[k]] += self.values[k] * vc;
            }
        }
    }
    /// Copies into a `faer` sparse matrix (for faer's sparse solvers).
    pub fn to_faer(&self) -> faer::sparse::SparseColMat<usize, f64> {
        let n = self.pattern.ndof;
        let symbolic = faer::sparse::SymbolicSparseColMat::new_checked(
            n,
            n,
            self.pattern.col_ptr.clone(),
            None,
            self.pattern.row_idx.clone(),
        );
        faer::sparse::SparseColMat::new(symbolic, self.values.clone())
    }
}

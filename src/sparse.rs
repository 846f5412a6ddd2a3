//! Sparse Hessians in compressed sparse column (CSC) form, with the pattern
//! built once per model and the values refilled at every evaluation.
//!
//! The pattern is node-blocked: node `n` couples to the sorted set of nodes it
//! shares an element with (itself included), and every one of its three columns
//! holds the same `3 x deg(n)` rows. Both triangles are stored. For each element
//! the pattern keeps, per local node pair `(a, b)`, the position of node `a`'s
//! block in node `b`'s columns (`k^2` `u32`s per element), so refilling is a
//! direct scatter with no search and no sort.

use crate::term::Term;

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
}

impl SparsePattern {
    /// Builds the pattern for `ndof = 3 nnode` degrees of freedom from the model's terms.
    pub fn new(ndof: usize, terms: &[Box<dyn Term>]) -> Self {
        let nnode = ndof / 3;
        let mut nbrs: Vec<Vec<usize>> = (0..nnode).map(|n| vec![n]).collect();
        for t in terms {
            for e in 0..t.len() {
                let nodes = t.nodes(e);
                for &b in nodes {
                    nbrs[b].extend_from_slice(nodes);
                }
            }
        }
        for list in &mut nbrs {
            list.sort_unstable();
            list.dedup();
        }
        let mut nbr_ptr = Vec::with_capacity(nnode + 1);
        nbr_ptr.push(0);
        for list in &nbrs {
            nbr_ptr.push(nbr_ptr.last().unwrap() + list.len());
        }
        let mut col_ptr = Vec::with_capacity(ndof + 1);
        let mut row_idx = Vec::with_capacity(9 * nbr_ptr[nnode]);
        col_ptr.push(0);
        for list in &nbrs {
            for _ in 0..3 {
                for &m in list {
                    row_idx.extend_from_slice(&[3 * m, 3 * m + 1, 3 * m + 2]);
                }
                col_ptr.push(row_idx.len());
            }
        }
        let mut positions = Vec::new();
        for t in terms {
            for e in 0..t.len() {
                let nodes = t.nodes(e);
                for &b in nodes {
                    for &a in nodes {
                        let pos = nbrs[b].binary_search(&a).expect("node in its own pattern");
                        positions.push(pos as u32);
                    }
                }
            }
        }
        Self {
            ndof,
            col_ptr,
            row_idx,
            nbr_ptr,
            positions,
        }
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
    /// Index in the value array of node `n`'s first column (`n = nnode` gives `nnz`).
    #[inline]
    pub(crate) fn node_value_start(&self, n: usize) -> usize {
        9 * self.nbr_ptr[n]
    }
    /// Index in the value array of the first entry of column `3 b_node + db`:
    /// entry `(3 a + da, 3 b_node + db)` is at `column_base(b_node, db) + 3 pos + da`,
    /// where `pos` is node `a`'s block position in `b_node`'s columns.
    #[inline]
    pub(crate) fn column_base(&self, b_node: usize, db: usize) -> usize {
        let deg = self.nbr_ptr[b_node + 1] - self.nbr_ptr[b_node];
        9 * self.nbr_ptr[b_node] + 3 * deg * db
    }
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
    /// Takes the spare value array, zeroed, with `nnz` entries (for refills).
    pub(crate) fn take_spare(&mut self) -> Vec<f64> {
        let mut v = std::mem::take(&mut self.spare);
        v.clear();
        v.resize(self.pattern.nnz(), 0.0);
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

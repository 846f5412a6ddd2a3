//! Where local element Hessians go during a sparse refill: the
//! [`HessianSink`] that [`crate::Term::add_hessian`] writes into.
//!
//! A sink is one refill task's view of a sparse Hessian
//! ([`crate::sparse::SparseHessian`]): the values of the node columns the task
//! owns and the block positions of one term's elements. It holds the pattern's
//! node offsets, not the pattern itself, so that terms can name it without
//! depending on the pattern builder (which depends on terms).

/// Index in the value array of node `n`'s first column and the distance
/// between its columns (`3 deg(n)`), in a pattern whose node `n` has the
/// neighbour blocks `nbr_ptr[n]..nbr_ptr[n + 1]`: entry `(3 a + da, 3 n + db)`
/// is at `start + db * stride + 3 pos + da`, `pos` = node `a`'s block position.
#[inline]
pub(crate) fn node_columns(nbr_ptr: &[usize], n: usize) -> (usize, usize) {
    let (lo, hi) = (nbr_ptr[n], nbr_ptr[n + 1]);
    (9 * lo, 3 * (hi - lo))
}

/// Where a term's local Hessians go during a sparse refill
/// ([`crate::Model::hessian_sparse`]): the part of the value array that one
/// thread owns (the columns of a range of nodes) and the term's block
/// positions. Handed to [`crate::Term::add_hessian`].
#[derive(Debug)]
pub struct HessianSink<'a> {
    /// Per node, the index of its first neighbour block in the pattern
    /// ([`node_columns`]).
    nbr_ptr: &'a [usize],
    /// This term's block positions, `k^2` per element (column node major).
    positions: &'a [u32],
    /// Nodes whose columns this sink holds (0-based, contiguous).
    owned: std::ops::Range<usize>,
    /// Values of the owned columns; `piece[0]` is value `offset`.
    piece: &'a mut [f64],
    offset: usize,
}

impl<'a> HessianSink<'a> {
    /// A sink over the owned node columns `owned`, whose values are `piece`
    /// (starting at value index `offset`), for the term whose block
    /// positions are `positions`, in a pattern whose node `n` has the
    /// neighbour blocks `nbr_ptr[n]..nbr_ptr[n + 1]`.
    pub(crate) fn new(
        nbr_ptr: &'a [usize],
        positions: &'a [u32],
        owned: std::ops::Range<usize>,
        piece: &'a mut [f64],
        offset: usize,
    ) -> Self {
        Self {
            nbr_ptr,
            positions,
            owned,
            piece,
            offset,
        }
    }

    /// True when an element on `nodes` (0-based) has a column in this sink,
    /// i.e. when [`HessianSink::add`] would add anything.
    #[inline]
    pub fn wants(&self, nodes: &[usize]) -> bool {
        nodes.iter().any(|n| self.owned.contains(n))
    }

    /// Adds the local Hessian `h` (`3k x 3k`, column-major, `k =
    /// nodes.len()`) of element `e` (0-based within its term, on `nodes`) to
    /// the owned columns, entry by entry in a fixed order.
    #[inline(always)]
    pub fn add(&mut self, e: usize, nodes: &[usize], h: &[f64]) {
        match nodes.len() {
            2 => self.add_k::<2>(e, nodes, h),
            3 => self.add_k::<3>(e, nodes, h),
            4 => self.add_k::<4>(e, nodes, h),
            k => self.add_any(k, e, nodes, h),
        }
    }

    /// [`HessianSink::add`] for a two-node element whose local Hessian is
    /// `[B, -B; -B, B]` (a bond), given `B` (`b[row][col]`): the same values
    /// added in the same order (`x + (-v)` is `x - v` in IEEE arithmetic).
    #[inline(always)]
    pub fn add_pair(&mut self, e: usize, nodes: &[usize; 2], b: &[[f64; 3]; 3]) {
        let pos: &[u32; 4] = self.positions[4 * e..4 * e + 4]
            .try_into()
            .expect("4 positions");
        for (c, &nc) in nodes.iter().enumerate() {
            if !self.owned.contains(&nc) {
                continue;
            }
            let (base, stride) = node_columns(self.nbr_ptr, nc);
            let base = base - self.offset;
            for r in 0..2 {
                let at = base + 3 * pos[2 * c + r] as usize;
                for (db, col) in [0, stride, 2 * stride].into_iter().enumerate() {
                    let out: &mut [f64; 3] = (&mut self.piece[at + col..at + col + 3])
                        .try_into()
                        .expect("3 rows");
                    if r == c {
                        out[0] += b[0][db];
                        out[1] += b[1][db];
                        out[2] += b[2][db];
                    } else {
                        out[0] -= b[0][db];
                        out[1] -= b[1][db];
                        out[2] -= b[2][db];
                    }
                }
            }
        }
    }

    /// [`HessianSink::add`] for `K` nodes per element (unrolled).
    #[inline(always)]
    fn add_k<const K: usize>(&mut self, e: usize, nodes: &[usize], h: &[f64]) {
        let nodes: &[usize; K] = nodes.try_into().expect("K nodes");
        let pos: &[u32] = &self.positions[e * K * K..(e + 1) * K * K];
        let h = &h[..9 * K * K];
        let m = 3 * K;
        for (b, &nb) in nodes.iter().enumerate() {
            if !self.owned.contains(&nb) {
                continue;
            }
            // node nb's three columns start at base, base + stride, base + 2 stride
            let (base, stride) = node_columns(self.nbr_ptr, nb);
            let base = base - self.offset;
            let cols = &h[3 * m * b..3 * m * (b + 1)];
            for (a, &p) in pos[b * K..(b + 1) * K].iter().enumerate() {
                add_block(self.piece, base + 3 * p as usize, stride, cols, m, 3 * a);
            }
        }
    }

    /// [`HessianSink::add`] for any `k`.
    fn add_any(&mut self, k: usize, e: usize, nodes: &[usize], h: &[f64]) {
        let pos: &[u32] = &self.positions[e * k * k..(e + 1) * k * k];
        let m = 3 * k;
        for (b, &nb) in nodes.iter().enumerate() {
            if !self.owned.contains(&nb) {
                continue;
            }
            let (base, stride) = node_columns(self.nbr_ptr, nb);
            let base = base - self.offset;
            let cols = &h[3 * m * b..3 * m * (b + 1)];
            for (a, &p) in pos[b * k..(b + 1) * k].iter().enumerate() {
                add_block(self.piece, base + 3 * p as usize, stride, cols, m, 3 * a);
            }
        }
    }
}

/// Adds the 3 x 3 block at rows `r..r + 3` of the three `m`-long columns
/// `cols` into `dst[at..at + 3]`, `dst[at + stride..]`, `dst[at + 2 stride..]`.
#[inline(always)]
fn add_block(dst: &mut [f64], at: usize, stride: usize, cols: &[f64], m: usize, r: usize) {
    for db in 0..3 {
        let src: &[f64; 3] = cols[m * db + r..m * db + r + 3].try_into().expect("3 rows");
        let out: &mut [f64; 3] = (&mut dst[at + db * stride..at + db * stride + 3])
            .try_into()
            .expect("3 rows");
        out[0] += src[0];
        out[1] += src[1];
        out[2] += src[2];
    }
}

//! Threaded assembly of energy and gradient over element ranges.
//!
//! Work split: the elements of every term are cut into `n` contiguous ranges;
//! task `t` handles range `t` of every term, in term order and element order,
//! into its own gradient buffer (task 0 writes straight into the output).
//! The buffers are then added in task order, in parallel over blocks of
//! degrees of freedom. The summation order therefore depends only on `n`,
//! never on scheduling: results are deterministic.

use std::ops::Range;
use std::sync::Arc;

use rayon::prelude::*;

use crate::error::{DsmError, Result};
use crate::term::Term;

/// Below this many elements (all terms together) evaluation stays on one
/// thread whatever [`crate::Model::set_threads`] says: spawning costs more
/// than it saves.
pub const PARALLEL_MIN_ELEMENTS: usize = 20_000;

/// Degrees of freedom per block when adding per-task gradient buffers.
const REDUCE_BLOCK: usize = 1 << 14;

/// The thread setting of a model: a count and, when it is above 1, a pool.
#[derive(Debug, Default)]
pub(crate) struct Threads {
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl Threads {
    /// `n` threads; `0` means all available cores.
    pub(crate) fn new(n: usize) -> Result<Self> {
        let n = if n == 0 {
            std::thread::available_parallelism().map_or(1, |c| c.get())
        } else {
            n
        };
        if n == 1 {
            return Ok(Self { pool: None });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| DsmError::invalid(format!("cannot start {n} threads: {e}")))?;
        Ok(Self {
            pool: Some(Arc::new(pool)),
        })
    }

    /// Number of threads (1 when there is no pool).
    pub(crate) fn count(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    /// The pool, when the model is large enough to use it.
    fn pool_for(&self, terms: &[Box<dyn Term>]) -> Option<&rayon::ThreadPool> {
        let elements: usize = terms.iter().map(|t| t.len()).sum();
        self.pool
            .as_deref()
            .filter(|_| elements >= PARALLEL_MIN_ELEMENTS)
    }
}

/// Range `t` of `n` near-equal contiguous ranges of `0..len`.
fn chunk(len: usize, n: usize, t: usize) -> Range<usize> {
    (len * t / n)..(len * (t + 1) / n)
}

/// Total energy; serial (term order, element order) or split as the module says.
pub(crate) fn energy(threads: &Threads, terms: &[Box<dyn Term>], x: &[f64]) -> f64 {
    match threads.pool_for(terms) {
        None => terms.iter().map(|t| t.sum_energy(0..t.len(), x)).sum(),
        Some(pool) => {
            let n = pool.current_num_threads();
            let parts: Vec<f64> = pool.install(|| {
                (0..n)
                    .into_par_iter()
                    .map(|tid| {
                        terms
                            .iter()
                            .map(|t| t.sum_energy(chunk(t.len(), n, tid), x))
                            .sum::<f64>()
                    })
                    .collect()
            });
            parts.iter().sum()
        }
    }
}

/// Total energy, with the gradient accumulated into `grad` (length `ndof`, zeroed by the caller).
pub(crate) fn energy_gradient(
    threads: &Threads,
    terms: &[Box<dyn Term>],
    x: &[f64],
    grad: &mut [f64],
) -> f64 {
    let Some(pool) = threads.pool_for(terms) else {
        return terms
            .iter()
            .map(|t| t.add_energy_gradient(0..t.len(), x, grad))
            .sum();
    };
    let n = pool.current_num_threads();
    let ndof = grad.len();
    let mut extra: Vec<Vec<f64>> = Vec::with_capacity(n - 1);
    let mut parts = vec![0.0; n];
    pool.install(|| {
        extra = (1..n).into_par_iter().map(|_| vec![0.0; ndof]).collect();
        let buffers = std::iter::once(&mut *grad).chain(extra.iter_mut().map(|b| b.as_mut_slice()));
        let jobs: Vec<(usize, &mut [f64], &mut f64)> = buffers
            .zip(parts.iter_mut())
            .enumerate()
            .map(|(tid, (b, e))| (tid, b, e))
            .collect();
        jobs.into_par_iter().for_each(|(tid, buf, e)| {
            *e = terms
                .iter()
                .map(|t| t.add_energy_gradient(chunk(t.len(), n, tid), x, buf))
                .sum();
        });
        grad.par_chunks_mut(REDUCE_BLOCK)
            .enumerate()
            .for_each(|(blk, out)| {
                let (lo, len) = (blk * REDUCE_BLOCK, out.len());
                for b in &extra {
                    for (o, v) in out.iter_mut().zip(&b[lo..lo + len]) {
                        *o += v;
                    }
                }
            });
    });
    parts.iter().sum()
}

/// Splits the nodes `0..nnode` into `parts` contiguous ranges of about equal
/// `weight` (a non-decreasing prefix sum over nodes, `weight(0) = 0`): returns
/// `parts + 1` node boundaries.
fn node_boundaries(nnode: usize, parts: usize, weight: impl Fn(usize) -> usize) -> Vec<usize> {
    let total = weight(nnode);
    let mut bounds = vec![0usize; parts + 1];
    let mut n = 0usize;
    for (p, b) in bounds.iter_mut().enumerate().skip(1) {
        let target = total * p / parts;
        while n < nnode && weight(n) < target {
            n += 1;
        }
        *b = if p == parts { nnode } else { n };
    }
    bounds
}

/// Owner-computes assembly over node ranges: `out` is cut at
/// `start(node boundary)` into one piece per node range, and `work(nodes,
/// piece, piece_start)` fills each piece (in parallel when the model is large
/// enough). Each output entry belongs to one range, and every range visits
/// the elements in model order, so the result is identical to the serial one.
pub(crate) fn by_node_ranges(
    threads: &Threads,
    terms: &[Box<dyn Term>],
    nnode: usize,
    out: &mut [f64],
    start: impl Fn(usize) -> usize + Sync,
    work: impl Fn(Range<usize>, &mut [f64], usize) + Sync,
) {
    let Some(pool) = threads.pool_for(terms) else {
        work(0..nnode, out, 0);
        return;
    };
    let parts = pool.current_num_threads();
    let bounds = node_boundaries(nnode, parts, &start);
    let mut pieces: Vec<(Range<usize>, &mut [f64], usize)> = Vec::with_capacity(parts);
    let mut rest = out;
    for w in bounds.windows(2) {
        let (lo, hi) = (start(w[0]), start(w[1]));
        let (piece, tail) = rest.split_at_mut(hi - lo);
        pieces.push((w[0]..w[1], piece, lo));
        rest = tail;
    }
    pool.install(|| {
        pieces
            .into_par_iter()
            .for_each(|(nodes, piece, lo)| work(nodes, piece, lo));
    });
}

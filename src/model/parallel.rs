//! Threaded assembly of energy and gradient over element ranges.
//!
//! Work split: the elements of every term are cut into `n` contiguous ranges;
//! task `t` handles range `t` of every term, in term order and element order,
//! into its own gradient buffer (task 0 writes straight into the output).
//! The buffers are then added in task order, in parallel over blocks of
//! degrees of freedom. The summation order therefore depends only on `n`,
//! never on scheduling: results are deterministic.

use std::ops::Range;
use std::sync::{Arc, Mutex};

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
    /// Gradient work arrays of tasks `1..n`, kept between calls (taken with
    /// `try_lock`; concurrent callers make their own).
    scratch: Mutex<GradientScratch>,
}

/// Per-task gradient buffers and the degrees of freedom each task touches.
#[derive(Debug, Default)]
struct GradientScratch {
    /// Element count of every term when `spans` was computed (the terms of a
    /// model only grow, so equal counts mean the same elements).
    key: Vec<usize>,
    /// For tasks `1..n`: the range of degrees of freedom its elements touch
    /// (only that part of its buffer is zeroed and added).
    spans: Vec<Range<usize>>,
    /// For tasks `1..n`: an `ndof` buffer, zero outside its span.
    buffers: Vec<Vec<f64>>,
}

impl GradientScratch {
    /// Makes the spans and buffers fit `n` tasks over `terms` and `ndof`.
    fn prepare(&mut self, terms: &[Box<dyn Term>], n: usize, ndof: usize) -> Result<()> {
        let key: Vec<usize> = terms.iter().map(|t| t.len()).collect();
        if self.key != key
            || self.spans.len() != n - 1
            || self.buffers.iter().any(|b| b.len() != ndof)
        {
            self.spans = (1..n)
                .map(|tid| {
                    let (mut lo, mut hi) = (usize::MAX, 0usize);
                    for t in terms {
                        for e in chunk(t.len(), n, tid) {
                            for &node in t.nodes(e) {
                                lo = lo.min(node);
                                hi = hi.max(node + 1);
                            }
                        }
                    }
                    if lo < hi {
                        3 * lo..3 * hi
                    } else {
                        0..0
                    }
                })
                .collect();
            self.buffers.clear();
            for _ in 1..n {
                self.buffers.push(crate::error::try_vec(
                    "a per-thread gradient buffer",
                    ndof,
                    0.0,
                )?);
            }
            self.key = key;
        }
        Ok(())
    }
}

impl Threads {
    /// `n` threads; `0` means all available cores. More than the cores are
    /// clamped to the cores (with a `log` warning) before any is spawned.
    pub(crate) fn new(n: usize) -> Result<Self> {
        let (n, warning) = crate::limits::thread_count(n);
        if let Some(w) = warning {
            log::warn!("{w}");
        }
        if n == 1 {
            return Ok(Self::default());
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| DsmError::invalid(format!("cannot start {n} threads: {e}")))?;
        Ok(Self {
            pool: Some(Arc::new(pool)),
            scratch: Mutex::default(),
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
    let mut guard = threads.scratch.try_lock().ok();
    let mut own = GradientScratch::default();
    let scratch: &mut GradientScratch = guard.as_deref_mut().unwrap_or(&mut own);
    if let Err(e) = scratch.prepare(terms, n, ndof) {
        // out of memory for the buffers: evaluate serially instead
        log::warn!("{}; energy+gradient runs on one thread", e.message);
        return terms
            .iter()
            .map(|t| t.add_energy_gradient(0..t.len(), x, grad))
            .sum();
    }
    let GradientScratch { spans, buffers, .. } = scratch;
    let spans: &[Range<usize>] = spans;
    let mut parts = vec![0.0; n];
    pool.install(|| {
        // task t's buffer is zero outside its span: only the span is cleared
        let all = std::iter::once(&mut *grad).chain(buffers.iter_mut().map(|b| b.as_mut_slice()));
        let jobs: Vec<(usize, &mut [f64], &mut f64)> = all
            .zip(parts.iter_mut())
            .enumerate()
            .map(|(tid, (b, e))| (tid, b, e))
            .collect();
        jobs.into_par_iter().for_each(|(tid, buf, e)| {
            if tid > 0 {
                buf[spans[tid - 1].clone()].fill(0.0);
            }
            *e = terms
                .iter()
                .map(|t| t.add_energy_gradient(chunk(t.len(), n, tid), x, buf))
                .sum();
        });
        let extra: &[Vec<f64>] = &buffers[..];
        grad.par_chunks_mut(REDUCE_BLOCK)
            .enumerate()
            .for_each(|(blk, out)| {
                let (lo, hi) = (blk * REDUCE_BLOCK, blk * REDUCE_BLOCK + out.len());
                // added in task order, as before; outside a task's span its
                // buffer holds zeros, which would not change the sum
                for (b, span) in extra.iter().zip(spans) {
                    let (a, z) = (lo.max(span.start), hi.min(span.end));
                    if a < z {
                        for (o, v) in out[a - lo..z - lo].iter_mut().zip(&b[a..z]) {
                            *o += v;
                        }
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

//! Barriers read off the transition-state network: the lowest path energy
//! between minima (the highest point of the best path, which is where their
//! branches meet in a disconnectivity graph) and the barrier to escape a
//! minimum's branch towards a lower minimum.
//!
//! A transition state counts at least at its two minima's energies; one
//! joining a minimum to itself is ignored. Energies are `energy_r`.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::Database;

/// For every minimum, the lowest possible highest energy (`energy_r`) on a
/// path of transition states from minimum `from` (`from` itself: its own
/// energy), or `None` when no path exists or `from` is out of range.
/// Bottleneck Dijkstra, `O((M + T) log M)`.
pub fn lowest_path_energies(db: &Database, from: usize) -> Vec<Option<f64>> {
    let m = db.minima();
    let mut best: Vec<Option<f64>> = vec![None; m.len()];
    if from >= m.len() {
        return best;
    }
    let mut adj: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m.len()];
    for t in db.transition_states() {
        if t.min_a != t.min_b {
            let e = t.energy_r.max(m[t.min_a].energy_r).max(m[t.min_b].energy_r);
            adj[t.min_a].push((t.min_b, e));
            adj[t.min_b].push((t.min_a, e));
        }
    }
    let mut heap = BinaryHeap::new();
    heap.push(Reverse((Key(m[from].energy_r), from)));
    while let Some(Reverse((Key(e), i))) = heap.pop() {
        if best[i].is_some() {
            continue;
        }
        best[i] = Some(e);
        for &(j, w) in &adj[i] {
            if best[j].is_none() {
                heap.push(Reverse((Key(e.max(w)), j)));
            }
        }
    }
    best
}

/// The barrier to escape minimum `id`'s branch: the lowest path energy to any
/// strictly lower minimum, minus `energy_r(id)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Escape {
    /// `saddle_energy - energy_r(id)` (>= 0).
    pub barrier: f64,
    /// Highest energy on the best path out (the branch's joining energy).
    pub saddle_energy: f64,
    /// A lower minimum reached at that energy (the lowest such).
    pub to: usize,
}

/// The escape barrier of minimum `id` (see [`Escape`]); `None` for a global
/// minimum of its connected component, an unconnected minimum or an id out of range.
pub fn escape_barrier(db: &Database, id: usize) -> Option<Escape> {
    let m = db.minima();
    let e0 = m.get(id)?.energy_r;
    let best = lowest_path_energies(db, id);
    let mut out: Option<Escape> = None;
    for (j, b) in best.iter().enumerate() {
        let Some(s) = *b else { continue };
        if m[j].energy_r < e0 {
            let better = match out {
                None => true,
                Some(o) => {
                    s < o.saddle_energy
                        || (s == o.saddle_energy && m[j].energy_r < m[o.to].energy_r)
                }
            };
            if better {
                out = Some(Escape {
                    barrier: s - e0,
                    saddle_energy: s,
                    to: j,
                });
            }
        }
    }
    out
}

/// `f64` ordered by `total_cmp`, for the heap.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Key(f64);

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

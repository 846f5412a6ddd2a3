//! Energy landscapes: a restartable on-disk database of stationary points
//! (minima, transition states, attempted connections) and the
//! disconnectivity-graph construction built from it.
//!
//! Generic over the physical system: the caller supplies energies, labels,
//! coordinates and, for duplicate detection, a shape-distance closure that
//! knows the system's symmetries. Ids of minima and transition states are
//! `usize`, 0-based, assigned in insertion order and never reused.
//! The on-disk format is documented in `docs/README-landscape.md`.

pub mod barriers;
pub mod connect;
pub mod database;
pub mod disconnectivity;
pub(crate) mod states;
pub(crate) mod table;

pub use database::{Attempt, Database, Minimum, StateKind, TransitionState, BAND_JOIN_COLUMN};

/// Disjoint sets over `0..n` with path halving and union by size.
#[derive(Clone, Debug)]
pub(crate) struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    /// `n` singleton sets.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }

    /// Adds a new singleton set `n` (the previous size).
    pub(crate) fn push(&mut self) {
        self.parent.push(self.parent.len());
        self.size.push(1);
    }

    /// The representative of `i`'s set, without path compression (depth is
    /// `O(log n)` thanks to union by size).
    pub(crate) fn root(&self, mut i: usize) -> usize {
        while self.parent[i] != i {
            i = self.parent[i];
        }
        i
    }

    /// The representative of `i`'s set.
    pub(crate) fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    /// Merges the sets of `a` and `b`; returns whether they were distinct.
    pub(crate) fn union(&mut self, a: usize, b: usize) -> bool {
        let (mut ra, mut rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        if self.size[ra] < self.size[rb] {
            std::mem::swap(&mut ra, &mut rb);
        }
        self.parent[rb] = ra;
        self.size[ra] += self.size[rb];
        true
    }
}

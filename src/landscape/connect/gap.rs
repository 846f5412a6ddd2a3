//! The choice of the next pair of minima to connect: a missing-connection
//! Dijkstra search over the database (pele's `DoubleEndedConnect`, OPTIM's
//! `NEWCONNECT` with `DIJKSTRA`).
//!
//! Every pair of minima `(i, j)` is an edge of weight
//! - 0 when a transition state joins them directly,
//! - ∞ (no edge) when the pair was attempted `max_tries` times or more
//!   (every attempt recorded in `attempts.csv` counts: a pair still without a
//!   direct transition state was not connected by them),
//! - `d(i, j)²` otherwise, `d` the system's distance after alignment.
//!
//! The lowest-weight path from `a` to `b` is the best guess of a route; the
//! pair to try next is its first edge whose minima are not yet in one
//! connected component (with weight > 0: a same-component pair always has
//! a route of weight 0). Squared distances favour several short gaps over
//! one long one.

use std::collections::{HashMap, HashSet};

use crate::error::{DsmError, Result};
use crate::landscape::Database;

/// Unordered pair key `(min, max)`.
fn key(i: usize, j: usize) -> (usize, usize) {
    (i.min(j), i.max(j))
}

/// The minima on the lowest-weight path from `a` to `b` (both included, in
/// order), with the weights above; `distance(i, j)` gives `d(i, j)` (called
/// only for pairs that need it). `None` when every route has an edge of
/// weight ∞. Ties go to the lower id. `O(M²)` in the number of minima `M`.
pub fn missing_connection_path(
    db: &Database,
    a: usize,
    b: usize,
    max_tries: usize,
    mut distance: impl FnMut(usize, usize) -> Result<f64>,
) -> Result<Option<Vec<usize>>> {
    let n = db.minima().len();
    if a >= n || b >= n {
        return Err(DsmError::invalid(format!(
            "missing-connection search between minima {a} and {b}: the database has {n}"
        )));
    }
    if max_tries == 0 {
        return Err(DsmError::invalid("max_tries must be at least 1"));
    }
    let direct: HashSet<(usize, usize)> = db
        .transition_states()
        .iter()
        .filter(|t| t.min_a != t.min_b)
        .map(|t| key(t.min_a, t.min_b))
        .collect();
    let mut tries: HashMap<(usize, usize), usize> = HashMap::new();
    for t in db.attempts() {
        *tries.entry(key(t.min_a, t.min_b)).or_default() += 1;
    }
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut done = vec![false; n];
    dist[a] = 0.0;
    loop {
        let mut i = usize::MAX;
        for k in 0..n {
            if !done[k] && dist[k].is_finite() && (i == usize::MAX || dist[k] < dist[i]) {
                i = k;
            }
        }
        if i == usize::MAX {
            return Ok(None);
        }
        if i == b {
            break;
        }
        done[i] = true;
        for j in 0..n {
            if done[j] || j == i {
                continue;
            }
            let k = key(i, j);
            let w = if direct.contains(&k) {
                0.0
            } else if tries.get(&k).copied().unwrap_or(0) >= max_tries {
                continue;
            } else {
                let d = distance(i, j)?;
                if !(d >= 0.0 && d.is_finite()) {
                    return Err(DsmError::non_finite(format!(
                        "distance between minima {i} and {j} is {d}"
                    )));
                }
                d * d
            };
            if dist[i] + w < dist[j] {
                dist[j] = dist[i] + w;
                prev[j] = i;
            }
        }
    }
    let mut path = vec![b];
    while let Some(&last) = path.last() {
        if last == a {
            break;
        }
        path.push(prev[last]);
    }
    path.reverse();
    Ok(Some(path))
}

/// The next pair to try when connecting `a` and `b`: the first edge of the
/// [`missing_connection_path`] whose minima lie in different connected
/// components. `None` when `a` and `b` are already connected, or no route
/// without an exhausted pair exists.
pub fn next_gap(
    db: &Database,
    a: usize,
    b: usize,
    max_tries: usize,
    distance: impl FnMut(usize, usize) -> Result<f64>,
) -> Result<Option<(usize, usize)>> {
    if db.connected(a, b) {
        return Ok(None);
    }
    let Some(path) = missing_connection_path(db, a, b, max_tries, distance)? else {
        return Ok(None);
    };
    Ok(path
        .windows(2)
        .find(|w| !db.connected(w[0], w[1]))
        .map(|w| (w[0], w[1])))
}

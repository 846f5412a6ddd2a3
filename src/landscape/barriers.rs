//! Barriers read off the transition-state network, never off one band: the
//! lowest path energy between minima (the highest point of the best path,
//! which is where their branches meet in a disconnectivity graph), the
//! lowest route between two sets of minima with the saddle that sets it
//! ([`lowest_route`]), and the barrier to escape a minimum or a well (a set
//! of minima) towards a lower minimum ([`escape_barrier`], [`well_escape`]).
//!
//! A transition state counts at least at its two minima's energies; one
//! joining a minimum to itself is ignored. Energies are `energy_r`.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};

use super::Database;

/// The result of a bottleneck Dijkstra search from a set of minima: for
/// each minimum its lowest highest energy on a path from the set, the step
/// that reached it on such a path and the transition state at that energy.
struct Bottleneck {
    /// Lowest highest energy (`None`: unreachable).
    best: Vec<Option<f64>>,
    /// `(previous minimum, transition state)` of the step into each minimum
    /// (`None` for the sources and the unreachable).
    step: Vec<Option<(usize, usize)>>,
    /// The transition state that sets `best` (`None` for the sources).
    top: Vec<Option<usize>>,
}

/// Bottleneck Dijkstra from `sources` (ids out of range are ignored), each
/// starting at its own energy; a transition state counts at least at its
/// two minima's energies, one joining a minimum to itself is ignored. Ties
/// go to the lower id. `O((M + T) log M)`.
fn bottleneck(db: &Database, sources: &[usize]) -> Bottleneck {
    bottleneck_without(db, sources, &HashSet::new())
}

/// [`bottleneck`] on the graph without the transition states `excluded`.
fn bottleneck_without(db: &Database, sources: &[usize], excluded: &HashSet<usize>) -> Bottleneck {
    let m = db.minima();
    let n = m.len();
    let mut out = Bottleneck {
        best: vec![None; n],
        step: vec![None; n],
        top: vec![None; n],
    };
    let mut adj: Vec<Vec<(usize, f64, usize)>> = vec![Vec::new(); n];
    for t in db.transition_states() {
        if t.min_a != t.min_b && !excluded.contains(&t.id) {
            let e = t.energy_r.max(m[t.min_a].energy_r).max(m[t.min_b].energy_r);
            adj[t.min_a].push((t.min_b, e, t.id));
            adj[t.min_b].push((t.min_a, e, t.id));
        }
    }
    // heap entries: (energy, minimum, step into it, transition state at the top)
    let mut heap = BinaryHeap::new();
    for &s in sources.iter().filter(|&&s| s < n) {
        heap.push(Reverse((Key(m[s].energy_r), s, None, None)));
    }
    while let Some(Reverse((Key(e), i, step, top))) = heap.pop() {
        if out.best[i].is_some() {
            continue;
        }
        out.best[i] = Some(e);
        out.step[i] = step;
        out.top[i] = top;
        for &(j, w, t) in &adj[i] {
            if out.best[j].is_none() {
                let top = if w >= e { Some(t) } else { top };
                heap.push(Reverse((Key(e.max(w)), j, Some((i, t)), top)));
            }
        }
    }
    out
}

/// For every minimum, the lowest possible highest energy (`energy_r`) on a
/// path of transition states from minimum `from` (`from` itself: its own
/// energy), or `None` when no path exists or `from` is out of range.
/// Bottleneck Dijkstra, `O((M + T) log M)`.
pub fn lowest_path_energies(db: &Database, from: usize) -> Vec<Option<f64>> {
    bottleneck(db, &[from]).best
}

/// The lowest route between two sets of minima: the path of transition
/// states whose highest energy is lowest (the minimax path; where the two
/// sets' branches join in a disconnectivity graph).
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    /// The route's highest energy (`energy_r`): the barrier top between the sets.
    pub energy: f64,
    /// The transition state at that energy (`None` when the sets share a
    /// minimum, so the route has no step).
    pub saddle: Option<usize>,
    /// The minima along the route, from a minimum of the first set to one of
    /// the second.
    pub minima: Vec<usize>,
    /// The transition states between consecutive `minima`.
    pub transition_states: Vec<usize>,
}

impl Route {
    /// First minimum (in the first set).
    pub fn from(&self) -> usize {
        self.minima[0]
    }
    /// Last minimum (in the second set).
    pub fn to(&self) -> usize {
        self.minima[self.minima.len() - 1]
    }
}

/// The lowest route from any minimum of `from` to any of `to` (see
/// [`Route`]); among equally high routes, the one ending at the lowest
/// minimum (then the lower id). `None` when no route exists (or a set is
/// empty, or has no id in range).
pub fn lowest_route(db: &Database, from: &[usize], to: &[usize]) -> Option<Route> {
    lowest_route_without(db, from, to, &HashSet::new())
}

/// Up to `count` lowest routes from `from` to `to` that share no
/// transition state: the first is [`lowest_route`]; each next one is the
/// lowest route of the graph without every transition state of the routes
/// before it (so each is as low as a route can be that does not reuse an
/// earlier route's steps; thesis Fig. 3.12B's "multiple minimum energy
/// paths"). Fewer when the graph has fewer such routes; a route without a
/// step (the sets share a minimum) ends the list.
pub fn distinct_routes(db: &Database, from: &[usize], to: &[usize], count: usize) -> Vec<Route> {
    let mut used = HashSet::new();
    let mut out = Vec::new();
    while out.len() < count {
        let Some(r) = lowest_route_without(db, from, to, &used) else {
            break;
        };
        let stepless = r.transition_states.is_empty();
        used.extend(r.transition_states.iter().copied());
        out.push(r);
        if stepless {
            break;
        }
    }
    out
}

/// [`lowest_route`] on the graph without the transition states `excluded`.
fn lowest_route_without(
    db: &Database,
    from: &[usize],
    to: &[usize],
    excluded: &HashSet<usize>,
) -> Option<Route> {
    let m = db.minima();
    let b = bottleneck_without(db, from, excluded);
    let end = to
        .iter()
        .copied()
        .filter(|&j| j < m.len())
        .filter_map(|j| b.best[j].map(|e| (e, j)))
        .min_by(|x, y| {
            x.0.total_cmp(&y.0)
                .then(m[x.1].energy_r.total_cmp(&m[y.1].energy_r))
                .then(x.1.cmp(&y.1))
        })?;
    let (energy, j) = end;
    let mut minima = vec![j];
    let mut transition_states = Vec::new();
    let mut k = j;
    while let Some((i, t)) = b.step[k] {
        minima.push(i);
        transition_states.push(t);
        k = i;
    }
    minima.reverse();
    transition_states.reverse();
    Some(Route {
        energy,
        saddle: b.top[j],
        minima,
        transition_states,
    })
}

/// The escape of a well (a set of minima) towards lower ground.
#[derive(Clone, Debug, PartialEq)]
pub struct WellEscape {
    /// The well's lowest minimum (the lower id on a tie).
    pub bottom: usize,
    /// `route.energy − energy_r(bottom)` (>= 0).
    pub barrier: f64,
    /// The lowest route from `bottom` to a minimum outside the well that
    /// lies strictly below `bottom`.
    pub route: Route,
}

/// The escape barrier of the well `well` (ids of minima): the lowest route
/// from its lowest minimum to any minimum outside it that is strictly lower
/// (see [`WellEscape`]). `None` when the well is empty (or has no id in
/// range), holds the lowest minimum of its component, or is unconnected.
pub fn well_escape(db: &Database, well: &[usize]) -> Option<WellEscape> {
    let m = db.minima();
    let bottom = well
        .iter()
        .copied()
        .filter(|&i| i < m.len())
        .min_by(|&x, &y| m[x].energy_r.total_cmp(&m[y].energy_r).then(x.cmp(&y)))?;
    let e0 = m[bottom].energy_r;
    let targets: Vec<usize> = (0..m.len())
        .filter(|j| !well.contains(j) && m[*j].energy_r < e0)
        .collect();
    let route = lowest_route(db, &[bottom], &targets)?;
    Some(WellEscape {
        bottom,
        barrier: route.energy - e0,
        route,
    })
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

/// The escape barrier of minimum `id` (see [`Escape`]; the well `{id}` of
/// [`well_escape`]); `None` for a global minimum of its connected
/// component, an unconnected minimum or an id out of range.
pub fn escape_barrier(db: &Database, id: usize) -> Option<Escape> {
    let w = well_escape(db, &[id])?;
    Some(Escape {
        barrier: w.barrier,
        saddle_energy: w.route.energy,
        to: w.route.to(),
    })
}

/// Header of [`escape_table`].
pub const ESCAPE_TABLE_HEADER: &str = "minimum,label,energy_r,transition_states,lowest_ts,\
lowest_ts_energy_r,escape_barrier_r,graph_escape_barrier_r,graph_escape_to";

/// One row per minimum (`energy_r` units): its adjacent transition states,
/// the lowest of them and its height above the minimum (`escape_barrier_r`:
/// where a single-ended search out of it left, which need not lead to lower
/// ground), then the escape barrier from the graph ([`escape_barrier`]: the
/// lowest route to any strictly lower minimum) and that minimum; empty
/// cells where a value does not exist. Header [`ESCAPE_TABLE_HEADER`].
pub fn escape_table(db: &Database) -> String {
    let mut text = format!("{ESCAPE_TABLE_HEADER}\n");
    for m in db.minima() {
        let adjacent: Vec<_> = db
            .transition_states()
            .iter()
            .filter(|t| t.min_a == m.id || t.min_b == m.id)
            .collect();
        let lowest = adjacent
            .iter()
            .min_by(|a, b| a.energy_r.total_cmp(&b.energy_r).then(a.id.cmp(&b.id)));
        let near = match lowest {
            Some(t) => format!("{},{:.8},{:.8}", t.id, t.energy_r, t.energy_r - m.energy_r),
            None => ",,".to_string(),
        };
        let graph = match escape_barrier(db, m.id) {
            Some(e) => format!("{:.8},{}", e.barrier, e.to),
            None => ",".to_string(),
        };
        text.push_str(&format!(
            "{},{},{:.8},{},{near},{graph}\n",
            m.id,
            m.label,
            m.energy_r,
            adjacent.len()
        ));
    }
    text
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

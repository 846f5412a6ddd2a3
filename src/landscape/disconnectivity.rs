//! Disconnectivity graphs (Becker & Karplus 1997; Wales, Miller & Walsh 1998;
//! the construction of Wales' `disconnectionDPS`), built from a [`Database`].
//!
//! Energy levels `E_0 < E_1 < … < E_{n-1}` are evenly spaced from the lowest
//! minimum to the top (the highest transition state, or a given energy). At
//! level `E_k` the *superbasins* are the connected components of the graph
//! whose vertices are the minima with energy `<= E_k` and whose edges are the
//! transition states with energy `<= E_k` (union-find over the states sorted
//! by energy). Each superbasin at `E_k` lies in one superbasin at `E_{k+1}`,
//! which gives a tree (a forest if the top level has several superbasins).
//!
//! The tree is *compressed*: a [`Node`] is a superbasin over the range of
//! levels in which its set of minima does not change; it is drawn as a
//! vertical line from `(x, top)` down to `(x, bottom)`, with a line from
//! `(x, bottom)` to each child's `(x, top)` (one level lower, or at the
//! child's own energy for a minimum that first appears between the two
//! levels). A leaf is one minimum (or one cluster) and ends at its energy.
//!
//! Layout: the children of every node are ordered by the lowest energy in
//! their subtree (lowest on the left, or in the middle with
//! [`GraphOptions::centre_lowest`]), leaves take x = 0, 1, 2, … in that order
//! and a parent sits at the mean x of its children, so subtrees occupy
//! disjoint x-intervals and no two lines cross.
//!
//! A transition state below one of its minima (bad data) counts at the higher
//! minimum's energy; one joining a minimum to itself is ignored.

use std::cmp::Ordering;

use super::{Database, Minimum, UnionFind};
use crate::error::{DsmError, Result};

/// Which minima may be merged into one leaf by [`GraphOptions::cluster_below`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ClusterKey {
    /// Only minima with the same [`Minimum::dimples`] (the thesis's Fig. 3.13C rule).
    #[default]
    Dimples,
    /// Only minima with the same [`Minimum::label`].
    Label,
    /// Any minima.
    Any,
}

/// Options of [`build`].
#[derive(Clone, Debug, PartialEq)]
pub struct GraphOptions {
    /// Number of energy levels `n >= 2` (including the lowest minimum and the top).
    pub levels: usize,
    /// Top level; `None` = the highest transition state (or the highest
    /// minimum when there is none). Minima above it are left out.
    pub top: Option<f64>,
    /// Clustering barrier `ΔE > 0` (energy units of `energy_r`): minima `a`, `b`
    /// of the same [`ClusterKey`] whose interconversion barriers are both
    /// `< ΔE` (i.e. the lowest path between them never rises `ΔE` above the
    /// lower of the two; equivalently each lies in the other's superbasin at
    /// its own energy + ΔE) are drawn as one leaf, transitively.
    pub cluster_below: Option<f64>,
    /// Which minima may share a cluster.
    pub cluster_key: ClusterKey,
    /// Draw minima with no transition state below the top as separate
    /// one-leaf trees on the right (otherwise they are only listed in
    /// [`Graph::isolated`]).
    pub include_isolated: bool,
    /// Put the lowest child of every node in the middle instead of on the left.
    pub centre_lowest: bool,
}

impl Default for GraphOptions {
    fn default() -> Self {
        Self {
            levels: 20,
            top: None,
            cluster_below: None,
            cluster_key: ClusterKey::Dimples,
            include_isolated: false,
            centre_lowest: false,
        }
    }
}

/// One node of the compressed tree: a superbasin, or a leaf (one minimum or cluster).
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// Energy of the upper end of the node's vertical line (where it hangs from its parent).
    pub top: f64,
    /// Energy of the lower end: the level at which it splits, or the leaf's minimum energy.
    pub bottom: f64,
    /// Horizontal position (leaves at 0, 1, 2, …; a parent at the mean of its children).
    pub x: f64,
    /// Index of the parent in [`Graph::nodes`], `None` for a root.
    pub parent: Option<usize>,
    /// Indices of the children in [`Graph::nodes`], in drawing order (left to right).
    pub children: Vec<usize>,
    /// Ids of all minima in the superbasin (for a leaf: the cluster), ascending.
    pub minima: Vec<usize>,
    /// For a leaf, the id of its representative (lowest) minimum.
    pub minimum: Option<usize>,
}

/// One energy level and its superbasins.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// The level's energy.
    pub energy: f64,
    /// The superbasins at this level: sets of minimum ids (each ascending),
    /// ordered by their lowest minimum id.
    pub basins: Vec<Vec<usize>>,
}

/// A straight line of the drawing, from `(x, energy)` to `(x, energy)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Upper end `(x, energy)`.
    pub from: (f64, f64),
    /// Lower end `(x, energy)`.
    pub to: (f64, f64),
    /// The representative minimum when the segment belongs to a leaf (its
    /// vertical line or the line into it), for colouring.
    pub minimum: Option<usize>,
}

/// A disconnectivity graph: the compressed tree plus what was left out.
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    /// All nodes; children and parents are indices into this vector.
    pub nodes: Vec<Node>,
    /// Roots in drawing order (left to right).
    pub roots: Vec<usize>,
    /// The levels, lowest first, with their superbasins.
    pub levels: Vec<Level>,
    /// Minima with no transition state at or below the top (drawn only with
    /// [`GraphOptions::include_isolated`]), ascending.
    pub isolated: Vec<usize>,
    /// Minima above the top level (never drawn), ascending.
    pub above_top: Vec<usize>,
}

impl Graph {
    /// Indices of the leaves, left to right.
    pub fn leaves(&self) -> Vec<usize> {
        let mut out: Vec<usize> = (0..self.nodes.len())
            .filter(|&i| self.nodes[i].children.is_empty())
            .collect();
        out.sort_by(|&a, &b| self.nodes[a].x.total_cmp(&self.nodes[b].x));
        out
    }

    /// Every line of the drawing: each node's vertical line (omitted when
    /// of zero length) and the line from each node's bottom to each child's top.
    pub fn segments(&self) -> Vec<Segment> {
        let mut out = Vec::new();
        for n in &self.nodes {
            if n.top > n.bottom {
                out.push(Segment {
                    from: (n.x, n.top),
                    to: (n.x, n.bottom),
                    minimum: n.minimum,
                });
            }
            for &c in &n.children {
                let c = &self.nodes[c];
                out.push(Segment {
                    from: (n.x, n.bottom),
                    to: (c.x, c.top),
                    minimum: c.minimum,
                });
            }
        }
        out
    }
}

/// Most energy levels of a graph (a drawing has far fewer pixels).
pub const MAX_LEVELS: usize = 10_000;

/// Largest `|energy_r|` a graph accepts: beyond it the level spacing and a
/// drawing's axis lose all precision.
pub const MAX_ENERGY: f64 = 1e15;

/// Builds the disconnectivity graph of `db` (energies `energy_r`).
///
/// Fails if `levels` is not in `2..=MAX_LEVELS` or the level table (levels ×
/// minima) would not fit in memory, `top` is not finite, `cluster_below` is
/// not positive and finite, or an energy is beyond `±MAX_ENERGY`. Time and
/// memory are `O(levels × minima + T log T)`.
pub fn build(db: &Database, opts: &GraphOptions) -> Result<Graph> {
    if !(2..=MAX_LEVELS).contains(&opts.levels) {
        return Err(DsmError::invalid(format!(
            "disconnectivity graph: levels = {} must be in [2, {MAX_LEVELS}]",
            opts.levels
        )));
    }
    crate::limits::check_memory(
        &format!(
            "a disconnectivity graph of {} levels over {} minima",
            opts.levels,
            db.minima().len()
        ),
        16.0 * opts.levels as f64 * db.minima().len() as f64,
    )?;
    let out_of_range = db
        .minima()
        .iter()
        .map(|m| (format!("minimum {}", m.id), m.energy_r))
        .chain(
            db.transition_states()
                .iter()
                .map(|t| (format!("transition state {}", t.id), t.energy_r)),
        )
        .find(|(_, e)| !e.is_finite() || e.abs() > MAX_ENERGY);
    if let Some((what, e)) = out_of_range {
        return Err(DsmError::invalid(format!(
            "disconnectivity graph: {what} has energy_r = {e:e}, beyond +-{MAX_ENERGY:e}"
        )));
    }
    if let Some(t) = opts.top {
        if !t.is_finite() {
            return Err(DsmError::non_finite(format!(
                "disconnectivity graph: top = {t} is not finite"
            )));
        }
    }
    if let Some(d) = opts.cluster_below {
        if !(d.is_finite() && d > 0.0) {
            return Err(DsmError::invalid(format!(
                "disconnectivity graph: cluster_below = {d} must be positive and finite"
            )));
        }
    }
    let minima = db.minima();
    let e: Vec<f64> = minima.iter().map(|m| m.energy_r).collect();
    // edges (a, b, effective energy), self-loops dropped, sorted by energy
    let mut edges: Vec<(usize, usize, f64)> = db
        .transition_states()
        .iter()
        .filter(|t| t.min_a != t.min_b)
        .map(|t| (t.min_a, t.min_b, t.energy_r.max(e[t.min_a]).max(e[t.min_b])))
        .collect();
    edges.sort_by(|x, y| x.2.total_cmp(&y.2));
    let top = opts.top.unwrap_or_else(|| match edges.last() {
        Some(t) => t.2,
        None => e.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    });
    edges.retain(|t| t.2 <= top);
    let above_top: Vec<usize> = (0..e.len()).filter(|&i| e[i] > top).collect();
    let mut has_edge = vec![false; e.len()];
    for &(a, b, _) in &edges {
        has_edge[a] = true;
        has_edge[b] = true;
    }
    let isolated: Vec<usize> = (0..e.len())
        .filter(|&i| e[i] <= top && !has_edge[i])
        .collect();
    let included: Vec<usize> = (0..e.len())
        .filter(|&i| e[i] <= top && (has_edge[i] || opts.include_isolated))
        .collect();

    // clusters: representative = lowest member (ties: lowest id)
    let mut cl = UnionFind::new(e.len());
    if let Some(de) = opts.cluster_below {
        cluster(minima, &edges, de, opts.cluster_key, &mut cl);
    }
    let mut rep = vec![usize::MAX; e.len()];
    for &i in &included {
        let r = cl.find(i);
        if rep[r] == usize::MAX || lower(&e, i, rep[r]) {
            rep[r] = i;
        }
    }
    let unit_of: Vec<usize> = (0..e.len())
        .map(|i| {
            if e[i] <= top {
                rep[cl.find(i)]
            } else {
                usize::MAX
            }
        })
        .collect();
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); e.len()];
    for &i in &included {
        members[unit_of[i]].push(i);
    }
    let mut units: Vec<usize> = included
        .iter()
        .copied()
        .filter(|&i| unit_of[i] == i)
        .collect();
    units.sort_by(|&a, &b| e[a].total_cmp(&e[b]).then(a.cmp(&b)));

    let lowest = units.first().map_or(top, |&u| e[u]);
    let span = if top > lowest { top - lowest } else { 1.0 };
    let n = opts.levels;
    let energies: Vec<f64> = (0..n)
        .map(|k| {
            if k + 1 == n {
                lowest + span
            } else {
                lowest + span * k as f64 / (n - 1) as f64
            }
        })
        .collect();

    // bottom-up sweep: comp[k][u] = component root of unit u at level k (MAX if absent)
    let mut uf = UnionFind::new(e.len());
    let mut comp = vec![vec![usize::MAX; e.len()]; n];
    let (mut nu, mut ne) = (0, 0);
    let mut levels = Vec::with_capacity(n);
    for k in 0..n {
        while nu < units.len() && e[units[nu]] <= energies[k] {
            nu += 1;
        }
        while ne < edges.len() && edges[ne].2 <= energies[k] {
            let (a, b) = (unit_of[edges[ne].0], unit_of[edges[ne].1]);
            if a != usize::MAX && b != usize::MAX {
                uf.union(a, b);
            }
            ne += 1;
        }
        let mut basins: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for &u in &units[..nu] {
            let r = uf.find(u);
            comp[k][u] = r;
            basins.entry(r).or_default().extend(&members[u]);
        }
        let mut basins: Vec<Vec<usize>> = basins.into_values().collect();
        for b in &mut basins {
            b.sort_unstable();
        }
        basins.sort();
        levels.push(Level {
            energy: energies[k],
            basins,
        });
    }

    // top-down construction of the compressed tree
    let mut g = Graph {
        nodes: Vec::new(),
        roots: Vec::new(),
        levels,
        isolated,
        above_top,
    };
    let ctx = Ctx {
        e: &e,
        comp: &comp,
        energies: &energies,
        members: &members,
    };
    let mut roots: Vec<Vec<usize>> = group(&units, |u| comp[n - 1][u]);
    roots.sort_by(|a, b| e[a[0]].total_cmp(&e[b[0]]).then(a[0].cmp(&b[0])));
    let (connected, lonely): (Vec<_>, Vec<_>) = roots
        .into_iter()
        .partition(|s| s.len() > 1 || has_edge_unit(s[0], &members, &has_edge));
    for s in connected.into_iter().chain(lonely) {
        let r = ctx.make(&mut g, s, n - 1, energies[n - 1], None);
        g.roots.push(r);
    }
    let low = subtree_minima(&g, &e);
    for i in 0..g.nodes.len() {
        order_children(&mut g, i, &low, opts.centre_lowest);
    }
    let mut next = 0.0;
    let roots = g.roots.clone();
    for r in roots {
        place(&mut g, r, &mut next);
    }
    Ok(g)
}

fn has_edge_unit(u: usize, members: &[Vec<usize>], has_edge: &[bool]) -> bool {
    members[u].iter().any(|&m| has_edge[m])
}

fn lower(e: &[f64], a: usize, b: usize) -> bool {
    e[a].total_cmp(&e[b]).then(a.cmp(&b)) == Ordering::Less
}

/// Groups `items` (already sorted by energy) by `key`, keeping the order of first appearance.
fn group(items: &[usize], key: impl Fn(usize) -> usize) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut index: std::collections::HashMap<usize, usize> = Default::default();
    for &i in items {
        let k = key(i);
        let slot = *index.entry(k).or_insert_with(|| {
            out.push(Vec::new());
            out.len() - 1
        });
        out[slot].push(i);
    }
    out
}

struct Ctx<'a> {
    e: &'a [f64],
    comp: &'a [Vec<usize>],
    energies: &'a [f64],
    members: &'a [Vec<usize>],
}

impl Ctx<'_> {
    /// Adds the node of the component `s` (units sorted by energy) of level
    /// `k`, hanging at energy `top`, and its subtree; returns its index.
    fn make(
        &self,
        g: &mut Graph,
        s: Vec<usize>,
        k: usize,
        top: f64,
        parent: Option<usize>,
    ) -> usize {
        let id = g.nodes.len();
        let mut minima: Vec<usize> = s
            .iter()
            .flat_map(|&u| self.members[u].iter().copied())
            .collect();
        minima.sort_unstable();
        g.nodes.push(Node {
            top,
            bottom: top,
            x: 0.0,
            parent,
            children: Vec::new(),
            minima,
            minimum: None,
        });
        if s.len() == 1 {
            g.nodes[id].bottom = self.e[s[0]];
            g.nodes[id].minimum = Some(s[0]);
            return id;
        }
        // descend while the set stays one component with all its units present
        let mut j = k;
        while j > 0
            && s.iter().all(|&u| {
                self.comp[j - 1][u] != usize::MAX && self.comp[j - 1][u] == self.comp[j - 1][s[0]]
            })
        {
            j -= 1;
        }
        g.nodes[id].bottom = self.energies[j];
        let mut children = Vec::new();
        if j == 0 {
            for &u in &s {
                children.push(self.make(g, vec![u], 0, self.e[u], Some(id)));
            }
        } else {
            let (present, absent): (Vec<usize>, Vec<usize>) =
                s.iter().partition(|&&u| self.comp[j - 1][u] != usize::MAX);
            for sub in group(&present, |u| self.comp[j - 1][u]) {
                children.push(self.make(g, sub, j - 1, self.energies[j - 1], Some(id)));
            }
            for u in absent {
                children.push(self.make(g, vec![u], j - 1, self.e[u], Some(id)));
            }
        }
        g.nodes[id].children = children;
        id
    }
}

/// Lowest `(energy, id)` among the minima of every node (a node's minima
/// include every descendant's).
fn subtree_minima(g: &Graph, e: &[f64]) -> Vec<(f64, usize)> {
    g.nodes
        .iter()
        .map(|n| {
            n.minima
                .iter()
                .map(|&m| (e[m], m))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
                .unwrap_or((f64::INFINITY, usize::MAX))
        })
        .collect()
}

fn order_children(g: &mut Graph, i: usize, low: &[(f64, usize)], centre: bool) {
    let mut c = std::mem::take(&mut g.nodes[i].children);
    c.sort_by(|&a, &b| low[a].0.total_cmp(&low[b].0).then(low[a].1.cmp(&low[b].1)));
    if centre && c.len() > 2 {
        // lowest in the middle, then alternately right and left of it
        let mut out = std::collections::VecDeque::new();
        for (k, x) in c.into_iter().enumerate() {
            if k % 2 == 1 {
                out.push_front(x);
            } else {
                out.push_back(x);
            }
        }
        c = out.into();
    }
    g.nodes[i].children = c;
}

fn place(g: &mut Graph, i: usize, next: &mut f64) {
    if g.nodes[i].children.is_empty() {
        g.nodes[i].x = *next;
        *next += 1.0;
        return;
    }
    let c = g.nodes[i].children.clone();
    let mut sum = 0.0;
    for &k in &c {
        place(g, k, next);
        sum += g.nodes[k].x;
    }
    g.nodes[i].x = sum / c.len() as f64;
}

/// Merges into `cl` the minima that [`GraphOptions::cluster_below`] clusters:
/// a Kruskal sweep over `edges` (sorted, effective energies); when two
/// components meet at energy `E_t`, the minima of each within `de` of `E_t`
/// (both interconversion barriers `< de`) are joined across if their keys match.
fn cluster(
    minima: &[Minimum],
    edges: &[(usize, usize, f64)],
    de: f64,
    key: ClusterKey,
    cl: &mut UnionFind,
) {
    let n = minima.len();
    let mut uf = UnionFind::new(n);
    let mut list: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    let same = |a: usize, b: usize| match key {
        ClusterKey::Dimples => minima[a].dimples == minima[b].dimples,
        ClusterKey::Label => minima[a].label == minima[b].label,
        ClusterKey::Any => true,
    };
    for &(a, b, et) in edges {
        let (ra, rb) = (uf.find(a), uf.find(b));
        if ra == rb {
            continue;
        }
        let near = |l: &Vec<usize>| -> Vec<usize> {
            l.iter()
                .copied()
                .filter(|&m| minima[m].energy_r > et - de)
                .collect()
        };
        let (na, nb) = (near(&list[ra]), near(&list[rb]));
        for &p in &na {
            for &q in &nb {
                if same(p, q) {
                    cl.union(p, q);
                }
            }
        }
        uf.union(ra, rb);
        let r = uf.find(ra);
        let other = if r == ra { rb } else { ra };
        let moved = std::mem::take(&mut list[other]);
        list[r].extend(moved);
    }
}

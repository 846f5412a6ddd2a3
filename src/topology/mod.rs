//! Connectivity of a triangle mesh: its edges (bonds) and interior-edge hinges
//! (dihedrals) in the node order the dihedral kernel needs, orientation, and the
//! mesh checks every builder runs. The legacy spring network built on it lives
//! in the private `legacy` submodule (re-exported here, so `dsm::topology::build_legacy` etc. keep
//! their paths).

use std::collections::HashMap;

use crate::error::{check_finite, DsmError, Result};
use crate::kernels::dihedral;
use crate::term::node;

mod legacy;

pub use legacy::{build_legacy, network_at_rest, BuildOptions, LegacyModel, ShellMaterial};

/// Edges and hinges of a consistently oriented, manifold triangle mesh.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topology {
    /// Unique edges as 0-based `[low, high]` node pairs, sorted.
    pub edges: Vec<[usize; 2]>,
    /// One hinge per interior edge, 0-based `[wing1, i, j, wing2]`: the first
    /// triangle contains the directed edge `i -> j` and `wing1`, the second
    /// `j -> i` and `wing2`. With this order a flat hinge has `phi = pi`.
    pub hinges: Vec<[usize; 4]>,
}

impl Topology {
    /// Length of every edge of [`Topology::edges`] at coordinates `x` (node-major, length `3 nnode`).
    pub fn edge_lengths(&self, x: &[f64]) -> Vec<f64> {
        self.edges
            .iter()
            .map(|&[i, j]| (node(x, i) - node(x, j)).norm())
            .collect()
    }

    /// Dihedral angle `phi` (radians, `(-pi, pi]`, flat = `pi`) of every hinge at `x`.
    pub fn hinge_angles(&self, x: &[f64]) -> Vec<f64> {
        self.hinges.iter().map(|h| hinge_angle(x, h)).collect()
    }

    /// Builds edges and hinges. Fails (naming the 1-based triangle) on a node id
    /// out of range, a repeated node within a triangle, an edge shared by more than
    /// two triangles, or two neighbours with inconsistent orientation.
    pub fn new(nnode: usize, triangles: &[[usize; 3]]) -> Result<Self> {
        let mut directed: HashMap<(usize, usize), (usize, usize)> = HashMap::new();
        for (t, tri) in triangles.iter().enumerate() {
            check_triangle_nodes(t, tri, nnode)?;
            for k in 0..3 {
                let (i, j, w) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
                if let Some(&(other, _)) = directed.get(&(i, j)) {
                    return Err(DsmError::invalid(format!(
                        "triangles {} and {} both contain the directed edge {} -> {}: \
                         the edge is non-manifold or the two are oriented inconsistently",
                        other + 1,
                        t + 1,
                        i + 1,
                        j + 1
                    )));
                }
                directed.insert((i, j), (t, w));
            }
        }
        let mut edges: Vec<[usize; 2]> = directed
            .keys()
            .map(|&(i, j)| [i.min(j), i.max(j)])
            .collect();
        edges.sort_unstable();
        edges.dedup();
        let hinges = edges
            .iter()
            .filter_map(|&[i, j]| {
                let (_, w1) = directed.get(&(i, j))?;
                let (_, w2) = directed.get(&(j, i))?;
                Some([*w1, i, j, *w2])
            })
            .collect();
        Ok(Self { edges, hinges })
    }
}

/// Rest dihedral angle `phi` (radians, in `(-pi, pi]`) of a hinge at `x`.
pub fn hinge_angle(x: &[f64], hinge: &[usize; 4]) -> f64 {
    let (c, s) = dihedral::cos_sin_phi(&hinge.map(|n| node(x, n)));
    s.atan2(c)
}

/// What the builder does with triangles whose orientation disagrees with a neighbour's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Orientation {
    /// Reject the mesh, naming the two triangles (the default: a mesher that
    /// writes inconsistent normals usually has a bug worth seeing).
    #[default]
    Reject,
    /// Re-orient by breadth-first search from the first triangle of each
    /// connected component (which keeps its orientation); fails only on a
    /// non-orientable surface (e.g. a Möbius strip).
    Reorient,
}

/// Checks triangle `t` (0-based, named 1-based in messages) of a mesh with
/// `nnode` nodes: every node id in range and no node repeated.
fn check_triangle_nodes(t: usize, tri: &[usize; 3], nnode: usize) -> Result<()> {
    if let Some(&n) = tri.iter().find(|&&n| n >= nnode) {
        return Err(DsmError::invalid(format!(
            "triangle {} names node {} but the mesh has {nnode} nodes",
            t + 1,
            n + 1
        )));
    }
    if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
        return Err(DsmError::invalid(format!(
            "triangle {} = {:?} repeats a node",
            t + 1,
            tri.map(|n| n + 1)
        )));
    }
    Ok(())
}

/// Checks a triangle list (0-based ids) for the defects the builder rejects and
/// returns it consistently oriented, with the number of flipped triangles.
///
/// Errors (each naming the 1-based triangle): node id out of range, repeated
/// node, degenerate triangle (area `<= degenerate_tolerance * longest_edge²`),
/// duplicate triangle (same three nodes), an edge shared by more than two
/// triangles, and — under [`Orientation::Reject`] — two neighbours that traverse
/// their shared edge in the same direction.
pub fn check_mesh(
    points: &[[f64; 3]],
    triangles: &[[usize; 3]],
    orientation: Orientation,
    degenerate_tolerance: f64,
) -> Result<(Vec<[usize; 3]>, usize)> {
    let nnode = points.len();
    check_finite(
        "node coordinates",
        &points.iter().flatten().copied().collect::<Vec<_>>(),
    )?;
    let mut seen: HashMap<[usize; 3], usize> = HashMap::with_capacity(triangles.len());
    // the (at most two) triangles on each edge; NONE marks a free slot
    let mut edge_use: HashMap<[usize; 2], [usize; 2]> = HashMap::with_capacity(2 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        check_triangle_nodes(t, tri, nnode)?;
        let p = tri.map(|n| nalgebra::Vector3::from(points[n]));
        let area2 = (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
        let longest = [(p[1] - p[0]), (p[2] - p[1]), (p[0] - p[2])]
            .iter()
            .map(|e| e.norm_squared())
            .fold(0.0, f64::max);
        if 0.5 * area2 <= degenerate_tolerance * longest {
            return Err(DsmError::invalid(format!(
                "triangle {} = {:?} is degenerate (area {:.3e}, longest edge {:.3e})",
                t + 1,
                tri.map(|n| n + 1),
                0.5 * area2,
                longest.sqrt()
            )));
        }
        let mut key = *tri;
        key.sort_unstable();
        if let Some(&first) = seen.get(&key) {
            return Err(DsmError::invalid(format!(
                "triangle {} = {:?} duplicates triangle {}",
                t + 1,
                tri.map(|n| n + 1),
                first + 1
            )));
        }
        seen.insert(key, t);
        for k in 0..3 {
            let (i, j) = (tri[k], tri[(k + 1) % 3]);
            let users = edge_use.entry([i.min(j), i.max(j)]).or_insert([NONE; 2]);
            if users[0] == NONE {
                users[0] = t;
            } else if users[1] == NONE {
                users[1] = t;
            } else {
                return Err(DsmError::invalid(format!(
                    "triangle {} makes edge {}-{} non-manifold: triangles {}, {} and {} share it",
                    t + 1,
                    i.min(j) + 1,
                    i.max(j) + 1,
                    users[0] + 1,
                    users[1] + 1,
                    t + 1
                )));
            }
        }
    }
    // neighbour across edge k -> k+1 of every triangle (NONE on the boundary)
    let nbr: Vec<[usize; 3]> = triangles
        .iter()
        .enumerate()
        .map(|(t, tri)| {
            std::array::from_fn(|k| {
                let (i, j) = (tri[k], tri[(k + 1) % 3]);
                let [a, b] = edge_use[&[i.min(j), i.max(j)]];
                if a == t {
                    b
                } else {
                    a
                }
            })
        })
        .collect();
    orient(triangles, &nbr, orientation)
}

/// Sentinel for "no triangle".
const NONE: usize = usize::MAX;

/// True when triangle `tri` traverses the edge `i -> j` (in that direction).
fn has_directed(tri: &[usize; 3], i: usize, j: usize) -> bool {
    (0..3).any(|k| tri[k] == i && tri[(k + 1) % 3] == j)
}

fn orient(
    triangles: &[[usize; 3]],
    nbr: &[[usize; 3]],
    policy: Orientation,
) -> Result<(Vec<[usize; 3]>, usize)> {
    let mut tris = triangles.to_vec();
    // (neighbour, i, j) across each edge i -> j of triangle t as currently oriented
    let neighbours = |tri: &[usize; 3], t: usize| {
        let row = nbr[t];
        let tri = *tri;
        (0..3).filter_map(move |k| {
            // edge k of the input triangle; a flip (swap of nodes 1, 2) keeps the edge set
            let (i, j) = (triangles[t][k], triangles[t][(k + 1) % 3]);
            let (i, j) = if has_directed(&tri, i, j) {
                (i, j)
            } else {
                (j, i)
            };
            (row[k] != NONE).then_some((row[k], i, j))
        })
    };
    if policy == Orientation::Reject {
        for (t, tri) in tris.iter().enumerate() {
            for (u, i, j) in neighbours(tri, t) {
                if has_directed(&tris[u], i, j) {
                    return Err(DsmError::invalid(format!(
                        "triangles {} and {} are oriented inconsistently: both traverse \
                         edge {} -> {} (re-orient the mesh, or use Orientation::Reorient)",
                        t.min(u) + 1,
                        t.max(u) + 1,
                        i + 1,
                        j + 1
                    )));
                }
            }
        }
        return Ok((tris, 0));
    }
    let mut visited = vec![false; tris.len()];
    let mut flipped = 0;
    for start in 0..tris.len() {
        if visited[start] {
            continue;
        }
        visited[start] = true;
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(t) = queue.pop_front() {
            let tri = tris[t];
            for (u, i, j) in neighbours(&tri, t) {
                let clash = has_directed(&tris[u], i, j);
                if visited[u] {
                    if clash {
                        return Err(DsmError::invalid(format!(
                            "the surface is not orientable: triangles {} and {} cannot be \
                             oriented consistently",
                            t + 1,
                            u + 1
                        )));
                    }
                } else {
                    if clash {
                        tris[u].swap(1, 2);
                        flipped += 1;
                    }
                    visited[u] = true;
                    queue.push_back(u);
                }
            }
        }
    }
    Ok((tris, flipped))
}

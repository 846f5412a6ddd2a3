//! Six-node stencils of the triangle-averaged and quadratic-fit models, and
//! their **boundary rule**.
//!
//! The stencil of an interior triangle `(c0, c1, c2)` (all three edges shared)
//! is `[c0, c1, c2, o0, o1, o2]`, `o_i` the vertex opposite edge `i` =
//! `(c_{i+1}, c_{i+2})` in the neighbouring triangle.
//!
//! **Boundary rule: borrow.** A triangle with a boundary edge has no complete
//! stencil. Its rest area is added to the weight of the nearest interior
//! triangle (fewest edge-adjacency steps, ties to the lowest index), whose
//! curvature it therefore shares. Why: the curvature of a smooth shell varies
//! by O(h) over a stencil, so borrowing costs O(h) in a strip of width O(h)
//! (O(h²) overall), keeps every element a full 6-node stencil with a
//! well-posed fit, and adds no ghost node whose position would have to be
//! invented (a reflected ghost makes the boundary edge artificially flat and
//! biases free edges; dropping the triangle loses O(h) of the energy).
//! A mesh without any interior triangle is an error; a connected component
//! without one (e.g. a detached sliver) carries no bending energy.

use std::collections::{HashMap, VecDeque};

use super::geom::rest_area;
use crate::error::{DsmError, Result};
use crate::term::node;

/// One 6-node stencil: nodes, the 0-based central triangle, and the area weight.
#[derive(Clone, Debug, PartialEq)]
pub struct Stencil {
    /// `[c0, c1, c2, o0, o1, o2]` (0-based node ids).
    pub nodes: [usize; 6],
    /// 0-based index of the central triangle.
    pub triangle: usize,
    /// Rest area of the central triangle.
    pub area: f64,
    /// Rest area whose energy this stencil carries (own plus borrowed).
    pub weight: f64,
}

/// Builds the stencils of a consistently oriented mesh with rest shape `rest`
/// (node-major). Fails naming the 1-based triangle on a zero-area rest triangle,
/// an out-of-range node, or when no triangle has three neighbours.
pub fn stencils(rest: &[f64], triangles: &[[usize; 3]]) -> Result<Vec<Stencil>> {
    let nnode = rest.len() / 3;
    let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
    let mut areas = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        if let Some(&n) = tri.iter().find(|&&n| n >= nnode) {
            return Err(DsmError::invalid(format!(
                "triangle {} names node {} but the mesh has {nnode} nodes",
                t + 1,
                n + 1
            )));
        }
        let [a, b, c] = tri.map(|n| node(rest, n));
        areas.push(rest_area(t, &a, &b, &c)?);
        for k in 0..3 {
            directed.insert((tri[k], tri[(k + 1) % 3]), t);
        }
    }
    // neighbour across edge i (opposite node i) and its opposite vertex
    let nbr: Vec<[Option<(usize, usize)>; 3]> = triangles
        .iter()
        .map(|tri| {
            std::array::from_fn(|i| {
                let (p, q) = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
                directed.get(&(q, p)).map(|&u| {
                    let o = *triangles[u].iter().find(|&&n| n != p && n != q).unwrap();
                    (u, o)
                })
            })
        })
        .collect();
    let interior: Vec<bool> = nbr.iter().map(|n| n.iter().all(Option::is_some)).collect();
    // multi-source BFS from interior triangles: owner of every triangle
    let mut owner = vec![usize::MAX; triangles.len()];
    let mut queue = VecDeque::new();
    for t in 0..triangles.len() {
        if interior[t] {
            owner[t] = t;
            queue.push_back(t);
        }
    }
    if queue.is_empty() {
        return Err(DsmError::invalid(
            "no triangle of the mesh has three neighbours: the 6-node bending models need at least one interior triangle",
        ));
    }
    while let Some(t) = queue.pop_front() {
        for (u, _) in nbr[t].iter().flatten() {
            if owner[*u] == usize::MAX {
                owner[*u] = owner[t];
                queue.push_back(*u);
            }
        }
    }
    let mut weight = vec![0.0; triangles.len()];
    for t in 0..triangles.len() {
        if owner[t] != usize::MAX {
            weight[owner[t]] += areas[t];
        }
    }
    Ok((0..triangles.len())
        .filter(|&t| interior[t])
        .map(|t| {
            let tri = triangles[t];
            let o: [usize; 3] = std::array::from_fn(|i| nbr[t][i].unwrap().1);
            Stencil {
                nodes: [tri[0], tri[1], tri[2], o[0], o[1], o[2]],
                triangle: t,
                area: areas[t],
                weight: weight[t],
            }
        })
        .collect())
}

/// Checks that every stencil names nodes of `rest` (node-major), has a
/// positive, finite area and weight, and that its central triangle and its three
/// neighbour triangles `(c_{i+1}, c_{i+2}, o_i)` are non-degenerate at rest (the
/// [`rest_area`] test): a zero-area neighbour has no normal, so neither 6-node
/// model has a rest curvature to measure from. Fails naming the 1-based triangle.
pub fn check_nodes(rest: &[f64], stencils: &[Stencil]) -> Result<()> {
    let nnode = rest.len() / 3;
    for st in stencils {
        if st.nodes.iter().any(|&n| n >= nnode) {
            return Err(DsmError::invalid(format!(
                "stencil of triangle {} names a node beyond the {nnode} nodes",
                st.triangle + 1
            )));
        }
        for (what, v) in [("area", st.area), ("weight", st.weight)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(DsmError::invalid(format!(
                    "stencil of triangle {}: {what} = {v} must be positive and finite",
                    st.triangle + 1
                )));
            }
        }
        let p = |k: usize| node(rest, st.nodes[k]);
        rest_area(st.triangle, &p(0), &p(1), &p(2))?;
        for i in 0..3 {
            let (a, b) = ((i + 1) % 3, (i + 2) % 3);
            if rest_area(st.triangle, &p(a), &p(b), &p(3 + i)).is_err() {
                return Err(DsmError::invalid(format!(
                    "stencil of triangle {}: degenerate rest stencil: the neighbour triangle \
                     (c{a}, c{b}, o{i}) across edge {i} has zero rest area",
                    st.triangle + 1
                )));
            }
        }
    }
    Ok(())
}

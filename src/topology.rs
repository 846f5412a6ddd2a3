//! Topology of a triangle mesh: its edges (bonds) and interior-edge hinges
//! (dihedrals) in the node order the dihedral kernel needs, and the legacy
//! spring network whose rest state is a given shape.

use std::collections::HashMap;

use crate::error::{DsmError, Result};
use crate::kernels::dihedral;
use crate::mesh::TriMesh;
use crate::model::Model;
use crate::network::{BondTerm, DihedralTerm};
use crate::term::node;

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
    /// Builds edges and hinges. Fails (naming the 1-based triangle) on a node id
    /// out of range, a repeated node within a triangle, an edge shared by more than
    /// two triangles, or two neighbours with inconsistent orientation.
    pub fn new(nnode: usize, triangles: &[[usize; 3]]) -> Result<Self> {
        let mut directed: HashMap<(usize, usize), (usize, usize)> = HashMap::new();
        for (t, tri) in triangles.iter().enumerate() {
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

/// The legacy spring network whose rest state (zero energy, a minimum) is
/// `mesh`'s shape: every bond its own type with `r0` its rest length, every
/// hinge its own type with `phi0 = phi_rest - pi`. `ks` and `kb` are the kernel
/// constants (from the legacy `S`, `B` via [`crate::kernels::bond::spring_constant`]
/// and [`crate::kernels::dihedral::bending_constant`]).
pub fn network_at_rest(mesh: &TriMesh, ks: f64, kb: f64) -> Result<Model> {
    let topo = Topology::new(mesh.nnode(), &mesh.triangles)?;
    let x = mesh.coordinates();
    let r0: Vec<f64> = topo
        .edges
        .iter()
        .map(|&[i, j]| (node(&x, i) - node(&x, j)).norm())
        .collect();
    let phi0: Vec<f64> = topo
        .hinges
        .iter()
        .map(|h| hinge_angle(&x, h) - std::f64::consts::PI)
        .collect();
    let nb = topo.edges.len();
    let nh = topo.hinges.len();
    Model::new(mesh.nnode())
        .with_term(BondTerm::new(
            topo.edges,
            (0..nb).collect(),
            vec![ks; nb],
            r0,
        ))?
        .with_term(DihedralTerm::new(
            topo.hinges,
            (0..nh).collect(),
            vec![kb; nh],
            phi0,
        ))
}

//! The `dsm info` report of an ABAQUS mesh as text: counts, edges and Euler
//! characteristic, bounding box, edge lengths, areas, angles and shape
//! quality ([`crate::mesh::quality`]), and the node and element sets.

use std::fmt::Write as _;

use super::abaqus::AbaqusMesh;
use super::lammps::bounding_box;
use crate::error::{DsmError, Result};

/// The report of `mesh` read from `name` (one `key: value` line each, then
/// one line per set). An error, prefixed with `name`, when the geometry
/// overflows (no NaN or inf is printed).
pub fn info_text(name: &str, mesh: &AbaqusMesh) -> Result<String> {
    let mut s = String::new();
    let _ = writeln!(s, "file:       {name}");
    let _ = writeln!(s, "nodes:      {}", mesh.points.len());
    let _ = writeln!(s, "triangles:  {}", mesh.triangles.len());
    let tri = mesh.to_trimesh();
    let q = crate::mesh::quality(&tri);
    let _ = writeln!(
        s,
        "edges:      {} ({} interior = dihedrals, {} boundary, {} non-manifold)",
        q.edges,
        q.interior_edges(),
        q.boundary_edges,
        q.nonmanifold_edges
    );
    let _ = writeln!(
        s,
        "euler char: {} (V - E + F over the {} nodes used by triangles)",
        q.euler_characteristic(tri.triangles.len()),
        q.used_nodes
    );
    let x: Vec<f64> = tri.points.iter().flatten().copied().collect();
    let (lo, hi) = bounding_box(&x);
    let _ = writeln!(s, "bbox min:   {:.6e} {:.6e} {:.6e}", lo[0], lo[1], lo[2]);
    let _ = writeln!(s, "bbox max:   {:.6e} {:.6e} {:.6e}", hi[0], hi[1], hi[2]);
    if !tri.triangles.is_empty() {
        if !q.is_finite() {
            return Err(DsmError::non_finite(
                "edge lengths or triangle areas overflow: the coordinates are too large \
                 to measure in double precision (rescale the mesh)",
            )
            .prefixed(name));
        }
        let _ = writeln!(
            s,
            "edge:       min {:.6e}  max {:.6e}  mean {:.6e}",
            q.min_edge, q.max_edge, q.mean_side
        );
        let _ = writeln!(
            s,
            "area:       min {:.6e}  max {:.6e}  total {:.6e}",
            q.min_area, q.max_area, q.total_area
        );
        let _ = writeln!(s, "min angle:  {:.3} deg (equilateral: 60)", q.min_angle);
        let _ = writeln!(
            s,
            "quality:    worst {:.4}, mean {:.4} (q = 4 sqrt(3) area / sum of squared edges; 1 = equilateral, 0 = degenerate); \
             {:.1} % of triangles have q > 0.9",
            q.worst_shape,
            q.mean_shape,
            100.0 * q.near_equilateral as f64 / tri.triangles.len() as f64
        );
    }
    for (kind, sets) in [("nset", &mesh.nsets), ("elset", &mesh.elsets)] {
        for (set, members) in sets.iter() {
            let _ = writeln!(s, "{kind:<6}      {set}: {} members", members.len());
        }
    }
    Ok(s)
}

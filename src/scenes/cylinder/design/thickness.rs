//! Thickness → network: rest areas of the triangles, the mass of a
//! per-triangle thickness field, and the per-bond `S` / per-dihedral `B`
//! that field gives the spring network (see the parent module's docs).

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::collections::HashMap;

use crate::error::{DsmError, Result};
use crate::scenes::cylinder::{Cylinder, NU};

/// Rest area of every triangle of the mesh (length²), in the mesh's order.
pub fn triangle_areas(cyl: &Cylinder) -> Vec<f64> {
    let p = &cyl.mesh.points;
    cyl.mesh
        .triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (p[t[0]], p[t[1]], p[t[2]]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
        })
        .collect()
}

/// Mass `Σ_e A_e t_e` of a per-triangle thickness field (unit density).
pub fn mass(cyl: &Cylinder, thickness: &[f64]) -> Result<f64> {
    check_field(cyl, "thickness", thickness)?;
    Ok(triangle_areas(cyl)
        .iter()
        .zip(thickness)
        .map(|(a, t)| a * t)
        .sum())
}

pub(super) fn check_field(cyl: &Cylinder, what: &str, v: &[f64]) -> Result<()> {
    let n = cyl.mesh.triangles.len();
    if v.len() != n {
        return Err(DsmError::shape(format!(
            "{what}: {} values given, the mesh has {n} triangles",
            v.len()
        )));
    }
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(DsmError::invalid(format!(
            "{what}: value {} of triangle {k} is not finite",
            v[k]
        )));
    }
    Ok(())
}

/// Triangles (0-based, mesh order) containing each undirected edge.
fn edge_triangles(cyl: &Cylinder) -> HashMap<(usize, usize), Vec<usize>> {
    let mut map: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (k, t) in cyl.mesh.triangles.iter().enumerate() {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            map.entry((a.min(b), a.max(b))).or_default().push(k);
        }
    }
    map
}

/// Per-bond `S` and per-dihedral `B` (indexed by type, one type per element
/// as the scene builds them; [`Cylinder::set_model`]'s input) of a
/// per-triangle thickness field: `S = Y t_bond`, `B = Y t_hinge³ / (12 (1 − ν²))`
/// with `t_bond`, `t_hinge` the mean thickness of the element's triangles.
/// Thicknesses must be finite and > 0.
pub fn element_parameters(cyl: &Cylinder, thickness: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    check_field(cyl, "thickness", thickness)?;
    if let Some(k) = thickness.iter().position(|&t| !(t > 0.0)) {
        return Err(DsmError::invalid(format!(
            "thickness of triangle {k} is {} (must be > 0)",
            thickness[k]
        )));
    }
    let lm = &cyl.legacy;
    if lm.arrays.s.len() != lm.arrays.blist_rows || lm.arrays.b.len() != lm.arrays.dlist_rows {
        return Err(DsmError::invalid(
            "the cylinder's network shares element types; per-element parameters need one type per element",
        ));
    }
    let edges = edge_triangles(cyl);
    let y = cyl.scene.young;
    let mean_t = |a: i32, b: i32| -> Result<f64> {
        let (a, b) = ((a - 1) as usize, (b - 1) as usize);
        let tris = edges.get(&(a.min(b), a.max(b))).ok_or_else(|| {
            DsmError::invalid(format!("edge ({a}, {b}) of the network is on no triangle"))
        })?;
        Ok(tris.iter().map(|&k| thickness[k]).sum::<f64>() / tris.len() as f64)
    };
    let mut s = vec![0.0; lm.arrays.s.len()];
    for row in lm.bond_rows() {
        s[(row[2] - 1) as usize] = y * mean_t(row[0], row[1])?;
    }
    let mut b = vec![0.0; lm.arrays.b.len()];
    for row in lm.dihedral_rows() {
        let t = mean_t(row[1], row[2])?;
        b[(row[4] - 1) as usize] = y * t.powi(3) / (12.0 * (1.0 - NU * NU));
    }
    Ok((s, b))
}

/// Remodels `cyl` with a per-triangle thickness field (`None`: the uniform
/// shell of the scene). Keeps λ; states of the old model must be re-relaxed.
pub fn apply_thickness(cyl: &mut Cylinder, thickness: Option<&[f64]>) -> Result<()> {
    let params = thickness.map(|t| element_parameters(cyl, t)).transpose()?;
    cyl.set_model(params)
}

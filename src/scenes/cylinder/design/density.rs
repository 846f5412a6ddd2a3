//! Per-triangle elastic energy densities of a state and their θ average
//! over the rows of triangles (see the parent module's docs).

use super::thickness::{check_field, triangle_areas};
use crate::error::Result;
use crate::scenes::cylinder::Cylinder;

/// Elastic energy per unit rest area of every triangle at free-DOF state `y`
/// on the current model (energy / length²; see the module docs).
pub fn energy_density(cyl: &Cylinder, y: &[f64]) -> Result<Vec<f64>> {
    let x = cyl.expand(y)?;
    let terms = crate::io::vtk::energy_density_by_term(
        cyl.problem().model(),
        &cyl.mesh.triangles,
        &cyl.legacy.coordinates,
        &x,
    )?;
    let mut w = vec![0.0; cyl.mesh.triangles.len()];
    for (_, d) in terms {
        for (a, b) in w.iter_mut().zip(d) {
            *a += b;
        }
    }
    Ok(w)
}

/// Row (0-based, from z = 0) of every triangle: its centroid's rest height
/// binned into the `n_along − 1` intervals between rings.
pub fn triangle_rows(cyl: &Cylinder) -> Vec<usize> {
    let rows = cyl.n_along - 1;
    let h = cyl.scene.length() / rows as f64;
    cyl.mesh
        .triangles
        .iter()
        .map(|t| {
            let zc = t.iter().map(|&n| cyl.mesh.points[n][2]).sum::<f64>() / 3.0;
            ((zc / h).floor().max(0.0) as usize).min(rows - 1)
        })
        .collect()
}

/// The area-weighted mean of a per-triangle field over each row of
/// triangles ([`triangle_rows`]), given back per triangle (the θ average).
pub fn row_average(cyl: &Cylinder, v: &[f64]) -> Result<Vec<f64>> {
    check_field(cyl, "field", v)?;
    let rows = triangle_rows(cyl);
    let area = triangle_areas(cyl);
    let mut sum = vec![0.0; cyl.n_along - 1];
    let mut wsum = vec![0.0; cyl.n_along - 1];
    for k in 0..v.len() {
        sum[rows[k]] += area[k] * v[k];
        wsum[rows[k]] += area[k];
    }
    Ok(rows.iter().map(|&r| sum[r] / wsum[r]).collect())
}

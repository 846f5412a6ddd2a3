//! CSV text of the design studies (`dsm cylinder design buckling|stabilise`):
//! the barrier table `barriers.csv` (both studies), the buckling design's
//! thickness profile `thickness_rows.csv` and the stabilising study's ring
//! states `rings.csv`. Each builder returns the text (rows end in `\n`); the
//! caller writes it. Energies are `E_r` (units of the uniform shell's `kb`).

use super::{row_average, triangle_rows, BucklingDesignReport, DesignRow, RingState};
use crate::error::{DsmError, Result};
use crate::io::csv_text;
use crate::scenes::cylinder::Cylinder;

/// Header of `barriers.csv`. Columns: design name, mass ratio, `β`, barrier
/// `E_r`, change against the reference row (percent), nodes `around x
/// along`, the `from` and `to` labels, `E_r` of `from`, string barrier, saddle
/// `E_r` (empty without a saddle), refined (`1`/`0`), outcome, `E_r` of the
/// minima the saddle descends to (empty without), seconds, probe height
/// (fraction of L0; empty for stabilising rows), lowest (`1`/`0`), the
/// intermediate minimum's `E_r` and label (empty without one).
pub const DESIGN_HEADER: &str = "design,mass_ratio,beta,barrier_r,change_percent,nodes,from,to,\
from_energy_r,string_barrier_r,saddle_energy_r,refined,outcome,descends_to_a,descends_to_b,seconds,\
probe_z,lowest,intermediate_energy_r,intermediate_label";

/// One `barriers.csv` row of `r` on a mesh of `nodes = (around, along)`
/// (columns of [`DESIGN_HEADER`], no newline).
pub fn design_row(r: &DesignRow, nodes: (usize, usize)) -> String {
    let b = &r.barrier;
    let opt = |v: Option<f64>| v.map(|v| format!("{v:.8}")).unwrap_or_default();
    format!(
        "{},{:.8},{:.6},{:.8},{:.3},{}x{},{},{},{:.8},{:.8},{},{},{},{},{},{:.1},{},{},{},{}",
        r.design,
        r.mass_ratio,
        r.beta,
        b.barrier_r,
        r.change_percent,
        nodes.0,
        nodes.1,
        r.from,
        r.to,
        r.from_energy_r,
        b.string_barrier_r,
        opt(b.saddle_energy_r),
        u8::from(b.refined),
        b.outcome,
        opt(b.descends_to.map(|d| d.0)),
        opt(b.descends_to.map(|d| d.1)),
        b.seconds,
        r.probe_z.map(|z| format!("{z}")).unwrap_or_default(),
        u8::from(r.lowest),
        opt(b.intermediate.as_ref().map(|i| i.0)),
        b.intermediate
            .as_ref()
            .map(|i| i.1.clone())
            .unwrap_or_default()
    )
}

/// `barriers.csv`: [`DESIGN_HEADER`] and one [`design_row`] per row, in order.
pub fn barriers_csv(rows: &[DesignRow], nodes: (usize, usize)) -> String {
    csv_text(DESIGN_HEADER, rows.iter().map(|r| design_row(r, nodes)))
}

/// One row of triangles of a thickness profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileRow {
    /// Row index (0-based, from z = 0; [`triangle_rows`]).
    pub row: usize,
    /// Height of the row's middle over L0.
    pub z_over_l0: f64,
    /// θ average of the energy-density change (energy / length²).
    pub delta_w_mean: f64,
    /// Thickness over the uniform shell's `t0` (of the row's first triangle;
    /// the fields of the designs are constant along θ).
    pub t_over_t0: f64,
}

/// The θ-averaged profile of a design on `cyl`: per row of triangles that
/// holds any, the area-weighted mean of `delta_w` ([`row_average`]) and
/// `thickness / t0`; both per triangle. An error when either does not have
/// one value per triangle.
pub fn thickness_profile(
    cyl: &Cylinder,
    delta_w: &[f64],
    thickness: &[f64],
) -> Result<Vec<ProfileRow>> {
    if thickness.len() != cyl.mesh.triangles.len() {
        return Err(DsmError::shape(format!(
            "thickness has {} values for {} triangles",
            thickness.len(),
            cyl.mesh.triangles.len()
        )));
    }
    let rows_of = triangle_rows(cyl);
    let nrows = cyl.n_along - 1;
    let length = cyl.scene.length();
    let h = length / nrows as f64;
    let dw = row_average(cyl, delta_w)?;
    Ok((0..nrows)
        .filter_map(|row| {
            let k = rows_of.iter().position(|&r| r == row)?;
            Some(ProfileRow {
                row,
                z_over_l0: (row as f64 + 0.5) * h / length,
                delta_w_mean: dw[k],
                t_over_t0: thickness[k] / cyl.thickness,
            })
        })
        .collect())
}

/// The profile of the buckling study's `"designed"` row ([`thickness_profile`]
/// of `rep.delta_w` and its thickness); an error without such a row.
pub fn designed_profile(cyl: &Cylinder, rep: &BucklingDesignReport) -> Result<Vec<ProfileRow>> {
    let designed = rep
        .rows
        .iter()
        .find(|r| r.design == "designed")
        .ok_or_else(|| DsmError::invalid("no designed row"))?;
    thickness_profile(cyl, &rep.delta_w, &designed.thickness)
}

/// Header of `thickness_rows.csv` (the fields of [`ProfileRow`]).
pub const PROFILE_HEADER: &str = "row,z_over_l0,delta_w_mean,t_over_t0";

/// `thickness_rows.csv`: [`PROFILE_HEADER`] and one row per profile row.
pub fn profile_csv(profile: &[ProfileRow]) -> String {
    let rows = profile.iter().map(|p| {
        format!(
            "{},{:.6},{:.8e},{:.8}",
            p.row, p.z_over_l0, p.delta_w_mean, p.t_over_t0
        )
    });
    csv_text(PROFILE_HEADER, rows)
}

/// Header of `rings.csv`: dimples seeded, the relaxed state's label, `E_r`
/// and negative Hessian eigenvalues.
pub const RINGS_HEADER: &str = "seeded,label,energy_r,negative_eigenvalues";

/// `rings.csv`: [`RINGS_HEADER`] and one row per ring state.
pub fn rings_csv(rings: &[RingState]) -> String {
    let rows = rings.iter().map(|r| {
        format!(
            "{},{},{:.8},{}",
            r.seeded, r.state.label.text, r.state.energy_r, r.state.negative
        )
    });
    csv_text(RINGS_HEADER, rows)
}

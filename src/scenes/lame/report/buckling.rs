//! The row of `dsm lame --buckling` (CSV on stdout, one row per run so runs
//! concatenate under one header).

use super::super::buckling::BucklingReport;
use super::super::LameScene;

/// Header of the buckling row. Columns: the scene's `R_in`, `R_out`, `B`,
/// `Y`, `γ_in`, `γ_out`, `K`; mesh nodes; the critical load factor (8
/// decimals, `inf` when none was found) and the critical mode's wrinkle
/// number (0 then); which tensions the factor scales (`both` / `inner`); the
/// critical `γ_in`, `γ_out` (8 decimals, `inf` when none).
pub const BUCKLING_HEADER: &str = "r_in,r_out,bending,stretching,gamma_in,gamma_out,substrate,\
nodes,critical_load_factor,wrinkle_number,scale,critical_gamma_in,critical_gamma_out";

/// One buckling row of `rep`, the analysis of `scene` (columns of
/// [`BUCKLING_HEADER`], no newline).
pub fn buckling_row(scene: &LameScene, rep: &BucklingReport) -> String {
    let s = scene;
    let (lc, m) = match (&rep.critical_load_factor, &rep.critical_mode) {
        (Some(l), Some(m)) => (format!("{l:.8}"), m.wrinkle_number.to_string()),
        _ => ("inf".into(), "0".into()),
    };
    let (gic, goc) = rep
        .critical_tensions
        .map_or(("inf".into(), "inf".into()), |(i, o)| {
            (format!("{i:.8}"), format!("{o:.8}"))
        });
    format!(
        "{},{},{},{},{},{},{},{},{lc},{m},{},{gic},{goc}",
        s.r_in,
        s.r_out,
        s.bending,
        s.stretching,
        s.gamma_in,
        s.gamma_out,
        s.substrate,
        rep.nodes,
        rep.scaling.name()
    )
}

//! CSV text of cap runs ([`super::run`]): the `cap.csv` table (one row per
//! cap), the indentation curve and the relaxed paths of one cap. Each
//! builder returns the text (rows end in `\n`); the caller writes it.
//! Numbers are in the scene's units (thesis: R = 151, E = 71 000).

use super::{Cap, CapReport, Sample};
use crate::error::{DsmError, Result};
use crate::path::pipeline::MethodReport;
use crate::path::PathResult;

pub use crate::io::csv_text;

/// Header of `cap.csv`. Columns: α (radians), λ_d, thickness t (length),
/// mesh nodes, regime (`bistable` / `monostable`), largest indenter force
/// (force), released apex height z (length); for a bistable cap: barrier
/// (lowest converged one, energy), NEB and string barriers (empty when the
/// method did not converge), NEB and string iterations, rollbacks and pushes
/// (summed over both methods), negative eigenvalues at the checked transition
/// state; the run's wall-clock seconds. The bistable-only columns are empty
/// for a monostable cap.
pub const CAP_HEADER: &str =
    "alpha,lambda_d,thickness,nodes,regime,max_indent_force,released_apex_z,barrier,\
     neb_barrier,string_barrier,neb_iterations,string_iterations,rollbacks,pushes,\
     ts_negative_eigenvalues,seconds";

/// One `cap.csv` row of `r` (columns of [`CAP_HEADER`], no newline).
pub fn cap_row(r: &CapReport) -> String {
    let s = &r.scene;
    let mut fields = vec![
        s.alpha.to_string(),
        s.lambda_d.to_string(),
        format!("{:.6}", r.thickness),
        r.nodes.to_string(),
        r.regime().to_string(),
        format!("{:.10e}", r.max_force),
        format!("{:.6}", r.release.apex_z),
    ];
    match &r.transition {
        Some(t) => {
            // a barrier field stays empty when its method did not converge
            let barrier = |m: Option<&MethodReport>| {
                m.filter(|m| m.path.converged)
                    .map(|m| format!("{:.10e}", m.path.barrier))
                    .unwrap_or_default()
            };
            let iterations = |m: Option<&MethodReport>| {
                m.map(|m| m.path.iterations.to_string()).unwrap_or_default()
            };
            let methods = [t.neb.as_ref(), t.string.as_ref()];
            let sum = |f: fn(&MethodReport) -> usize| {
                methods.iter().flatten().map(|m| f(m)).sum::<usize>()
            };
            fields.extend([
                t.barrier().map(|b| format!("{b:.10e}")).unwrap_or_default(),
                barrier(t.neb.as_ref()),
                barrier(t.string.as_ref()),
                iterations(t.neb.as_ref()),
                iterations(t.string.as_ref()),
                sum(|m| m.path.rollbacks).to_string(),
                sum(|m| m.pushes).to_string(),
                t.saddle.negative.to_string(),
            ]);
        }
        None => fields.extend(std::iter::repeat_n(String::new(), 8)),
    }
    fields.push(format!("{:.2}", r.seconds.total));
    fields.join(",")
}

/// The `cap.csv` text: [`CAP_HEADER`] and one [`cap_row`] per report, in order.
pub fn cap_csv(reports: &[CapReport]) -> String {
    let rows = reports.iter().map(cap_row);
    csv_text(CAP_HEADER, rows)
}

/// Header of the indentation curve: travel from first contact (length), apex
/// height z (length), downward indenter force (force), elastic energy
/// (energy), whether the step's Newton run converged (`true` / `false`).
pub const INDENTATION_HEADER: &str = "travel,apex_z,force,elastic_energy,converged";

/// The indentation curve (`indentation_<tag>.csv`): [`INDENTATION_HEADER`]
/// and one row per sample (the natural state first).
pub fn indentation_csv(samples: &[Sample]) -> String {
    let rows = samples.iter().map(|s| {
        format!(
            "{:.10e},{:.10e},{:.10e},{:.10e},{}",
            s.travel, s.apex_z, s.force, s.energy, s.converged
        )
    });
    csv_text(INDENTATION_HEADER, rows)
}

/// Header of a path file: image index (0-based), Euclidean arc length from
/// image 0 (length), the thesis's reaction coordinate `s` (L1 distance from
/// image 0, length), image energy (energy), apex height z (length).
pub const PATH_HEADER: &str = "image,arc_length,s_l1,energy,apex_z";

/// A relaxed path of `cap` (`path_<tag>_{neb,string}.csv`): [`PATH_HEADER`]
/// and one row per image. An error when an image does not fit the cap's free
/// DOFs or the per-image vectors of `p` differ in length from its images.
pub fn path_csv(cap: &Cap, p: &PathResult) -> Result<String> {
    let n = p.images.len();
    if [p.arc_length.len(), p.s_l1.len(), p.energies.len()] != [n; 3] {
        return Err(DsmError::shape(format!(
            "path of {n} images has {} arc lengths, {} s values and {} energies",
            p.arc_length.len(),
            p.s_l1.len(),
            p.energies.len()
        )));
    }
    let rows = p
        .images
        .iter()
        .enumerate()
        .map(|(k, y)| {
            Ok(format!(
                "{k},{:.10e},{:.10e},{:.10e},{:.10e}",
                p.arc_length[k],
                p.s_l1[k],
                p.energies[k],
                cap.apex_z(y)?
            ))
        })
        .collect::<Result<Vec<String>>>()?;
    Ok(csv_text(PATH_HEADER, rows))
}

//! Readers and writers for the thesis's toolchain: ABAQUS `.inp` meshes in,
//! LAMMPS data files in and out, VTK (`.vtu`, `.pvd`) out, and the small text
//! format of the legacy `init` arrays used by the `dsm` CLI.
//!
//! Every reader returns a [`crate::DsmError`] (status `InvalidArgument`) whose
//! message starts with `line N:` (1-based) when a line is at fault; none panics.

pub mod abaqus;
pub mod lammps;
pub mod lammps_shell;
pub mod legacy_text;
pub mod vtk;

use crate::error::{DsmError, Result};

/// Reads a whole file as text, with a message naming the path on failure.
pub fn read_text(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path)
        .map_err(|e| DsmError::invalid(format!("cannot read {}: {e}", path.display())))
}

/// Writes a whole text file, with a message naming the path on failure.
pub fn write_text(path: &std::path::Path, text: &str) -> Result<()> {
    std::fs::write(path, text)
        .map_err(|e| DsmError::invalid(format!("cannot write {}: {e}", path.display())))
}

/// Parses one finite `f64` token (Fortran `D` exponents accepted), or an error
/// `line N: bad number 'tok' (what)`.
pub(crate) fn parse_f64(tok: &str, line: usize, what: &str) -> Result<f64> {
    let t = tok.trim();
    let v: Option<f64> = t.replace(['D', 'd'], "e").parse().ok();
    match v {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err(DsmError::non_finite(format!(
            "line {line}: {what} '{t}' is not finite"
        ))),
        None => Err(DsmError::invalid(format!(
            "line {line}: bad number '{t}' ({what})"
        ))),
    }
}

/// Parses one integer token, or an error `line N: bad integer 'tok' (what)`.
pub(crate) fn parse_i64(tok: &str, line: usize, what: &str) -> Result<i64> {
    let t = tok.trim();
    t.parse()
        .map_err(|_| DsmError::invalid(format!("line {line}: bad integer '{t}' ({what})")))
}

//! Readers and writers for the thesis's toolchain: ABAQUS `.inp` meshes in,
//! LAMMPS data files in and out, VTK (`.vtu`, `.pvd`) out, and the small text
//! format of the legacy `init` arrays used by the `dsm` CLI, node coordinate
//! files ([`read_coords`]), the restart files of long relaxations
//! ([`checkpoint`]) and the `dsm info` report of a mesh ([`inp_info`]).
//!
//! Every reader returns a [`crate::DsmError`] (status `InvalidArgument`) whose
//! message starts with `line N:` (1-based) when a line is at fault; none panics.
//! A failure of the file system itself is [`crate::Status::Io`], naming the
//! path and keeping the `std::io::Error` ([`DsmError::io`]).

pub mod abaqus;
pub mod checkpoint;
pub mod coords;
pub mod inp_info;
pub mod lammps;
pub mod lammps_shell;
pub mod legacy_text;
pub mod vtk;

use crate::error::{DsmError, Result};

pub use coords::{parse_coords, read_coords};

/// Whether `path` exists as anything (a broken symlink counts).
pub fn exists(path: &std::path::Path) -> bool {
    std::fs::symlink_metadata(path).is_ok()
}

/// Checks that `path` is a regular file (not a FIFO, device, socket or
/// directory, any of which could block or flood a reader) and, when `within`
/// is given, that it resolves to a place inside that directory (a symlink
/// pointing out of it is refused). Checked before opening, so a FIFO never
/// blocks the caller.
pub fn check_regular_file(path: &std::path::Path, within: Option<&std::path::Path>) -> Result<()> {
    let bad = |what: &str| DsmError::invalid(format!("{}: {what}", path.display()));
    let meta = std::fs::metadata(path).map_err(|e| DsmError::io("read", path, e))?;
    if !meta.file_type().is_file() {
        return Err(bad(
            "not a regular file (a FIFO, device, socket or directory)",
        ));
    }
    let link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    if let (true, Some(dir)) = (link, within) {
        let inside = match (std::fs::canonicalize(path), std::fs::canonicalize(dir)) {
            (Ok(p), Ok(d)) => p.starts_with(d),
            _ => false,
        };
        if !inside {
            return Err(bad(&format!(
                "a symbolic link pointing out of {}",
                dir.display()
            )));
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` through `path.tmp` + fsync + rename, so an
/// interrupted write (even `kill -9`) leaves either the old file or the new
/// one, never a torn one. A leftover `path.tmp` of any kind (even a FIFO) is
/// removed first, never opened.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    let err = |e: std::io::Error| DsmError::io("write", path, e);
    match std::fs::remove_file(&tmp) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(err(e)),
        _ => {}
    }
    {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(err)?;
        f.write_all(bytes).map_err(err)?;
        f.sync_all().map_err(err)?;
    }
    std::fs::rename(&tmp, path).map_err(err)
}

/// Reads a whole file as text, with a message naming the path on failure.
pub fn read_text(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| DsmError::io("read", path, e))
}

/// Writes a whole text file, with a message naming the path on failure.
pub fn write_text(path: &std::path::Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| DsmError::io("write", path, e))
}

/// CSV text: `header` and `rows`, each line ending in `\n` (the reports of
/// the scenes build their files with it).
pub fn csv_text(header: &str, rows: impl IntoIterator<Item = String>) -> String {
    let mut text = format!("{header}\n");
    for row in rows {
        text += &row;
        text.push('\n');
    }
    text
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

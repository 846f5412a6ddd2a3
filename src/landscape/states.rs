//! Coordinate files of stationary points: `DIR/states/min_<id>.f64` and
//! `DIR/states/ts_<id>.f64`.
//!
//! Format (all little-endian): the 8 ASCII bytes `DSMSTATE`, a `u64` count
//! `n`, then `n` `f64` values; the file is exactly `16 + 8 n` bytes. Files are
//! written to `<name>.tmp` and renamed, so a file is either absent, the old
//! version or the complete new one.

use std::path::Path;

use crate::error::{DsmError, Result};

/// The 8-byte magic that starts every coordinate file.
pub(crate) const MAGIC: &[u8; 8] = b"DSMSTATE";

/// Writes `x` to `path` atomically (temporary file + rename).
pub(crate) fn write(path: &Path, x: &[f64]) -> Result<()> {
    crate::error::check_finite("coordinates", x)?;
    let mut bytes = Vec::with_capacity(16 + 8 * x.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&(x.len() as u64).to_le_bytes());
    for v in x {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    super::table::write_atomic(path, &bytes)
}

/// Reads a coordinate file written by [`write`], checking magic and length.
pub(crate) fn read(path: &Path) -> Result<Vec<f64>> {
    let bytes = std::fs::read(path).map_err(|e| DsmError::io("read", path, e))?;
    let bad = |what: &str| DsmError::invalid(format!("{}: {what}", path.display()));
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(bad("not a dsm state file (missing DSMSTATE header)"));
    }
    let mut n8 = [0u8; 8];
    n8.copy_from_slice(&bytes[8..16]);
    let n = u64::from_le_bytes(n8);
    let expected = n.checked_mul(8).and_then(|b| b.checked_add(16));
    if expected != Some(bytes.len() as u64) {
        return Err(bad(&format!(
            "header says {n} values but the file has {} bytes (expected 16 + 8 n)",
            bytes.len()
        )));
    }
    let x: Vec<f64> = bytes[16..]
        .chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            f64::from_le_bytes(b)
        })
        .collect();
    crate::error::check_finite(&path.display().to_string(), &x)?;
    Ok(x)
}

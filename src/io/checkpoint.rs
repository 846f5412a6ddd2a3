//! The restart file of a long relaxation: the iteration reached and the
//! node coordinates, as text with 18 significant digits (so a resumed run
//! starts from exactly the bits it stopped at), written atomically (an
//! interrupted write leaves the previous file).
//!
//! Format: a `#` comment line, the iteration on its own line, then one
//! `x y z` line per node.

use std::path::Path;

use super::{read_text, write_atomic};
use crate::error::{DsmError, Result};

/// Writes `iteration` and `x` (3 coordinates per node, node-major) to `path`.
pub fn write(path: &Path, iteration: usize, x: &[f64]) -> Result<()> {
    if !x.len().is_multiple_of(3) {
        return Err(DsmError::shape(format!(
            "a checkpoint holds 3 coordinates per node (got {} values)",
            x.len()
        )));
    }
    crate::error::check_finite("checkpoint coordinates", x)?;
    let mut t = format!("# dsm checkpoint: iteration, then x y z per node\n{iteration}\n");
    for p in x.chunks(3) {
        t.push_str(&format!("{:.17e} {:.17e} {:.17e}\n", p[0], p[1], p[2]));
    }
    write_atomic(path, t.as_bytes())
}

/// Reads a checkpoint of `nnode` nodes: `(iteration, x)` with `x` of length
/// `3 nnode`. A file of another node count, with a value that does not parse
/// or is not finite, is an `InvalidArgument` error naming the path; a file
/// that cannot be read is [`crate::Status::Io`].
pub fn read(path: &Path, nnode: usize) -> Result<(usize, Vec<f64>)> {
    let text = read_text(path)?;
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let bad = |why: &str| {
        DsmError::invalid(format!(
            "{}: not a checkpoint of this scene ({why})",
            path.display()
        ))
    };
    let it: usize = lines
        .next()
        .and_then(|l| l.trim().parse().ok())
        .ok_or_else(|| bad("no iteration line"))?;
    let x: Vec<f64> = lines
        .flat_map(|l| l.split_whitespace().map(|v| v.parse::<f64>()))
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad("a value does not parse"))?;
    if x.len() != 3 * nnode {
        return Err(bad(&format!("{} values for {nnode} nodes", x.len())));
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(bad("a value is not finite"));
    }
    Ok((it, x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Status;

    fn tmp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("dsm_ckpt_{}_{name}", std::process::id()))
    }

    /// Values whose shortest decimal needs 17 digits come back bit for bit.
    #[test]
    fn round_trips_bit_for_bit() {
        let p = tmp("rt");
        let x = [1.0 / 3.0, -2.0f64.sqrt(), 1e-300, 0.1 + 0.2, -0.0, 6.02e23];
        write(&p, 1776, &x).unwrap();
        let (it, y) = read(&p, 2).unwrap();
        assert_eq!(it, 1776);
        for (a, b) in x.iter().zip(&y) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a} against {b}");
        }
        let _ = std::fs::remove_file(&p);
    }

    #[test]
    fn wrong_files_are_clear_errors() {
        let p = tmp("bad");
        write(&p, 3, &[1.0, 2.0, 3.0]).unwrap();
        let e = read(&p, 2).unwrap_err();
        assert_eq!(e.status, Status::InvalidArgument);
        assert!(e.message.contains("3 values for 2 nodes"), "{}", e.message);
        for (text, why) in [
            ("", "no iteration line"),
            ("# c\nx\n1 2 3\n", "no iteration line"),
            ("4\n1 2 zz\n", "does not parse"),
            ("4\n1 2 NaN\n", "not finite"),
        ] {
            std::fs::write(&p, text).unwrap();
            let e = read(&p, 1).unwrap_err();
            assert!(e.message.contains(why), "{text:?}: {}", e.message);
        }
        let _ = std::fs::remove_file(&p);
        assert_eq!(read(&p, 1).unwrap_err().status, Status::Io);
        assert_eq!(
            write(&p, 0, &[1.0, 2.0]).unwrap_err().status,
            Status::ShapeMismatch
        );
        assert_eq!(
            write(&p, 0, &[1.0, 2.0, f64::INFINITY]).unwrap_err().status,
            Status::NonFinite
        );
        assert!(!crate::io::exists(&p));
    }
}

//! Coordinate files: one `x y z` row per node (the deformed state given to
//! `dsm vtk --coords`). `#` starts a comment; blank lines are skipped.

use std::path::Path;

use crate::error::{DsmError, Result};

/// Parses `nnode` rows of `x y z` from `text` into a flat vector
/// `[x0, y0, z0, x1, …]` (length `3 nnode`, node order = row order).
///
/// Errors: `line N: expected 'x y z', found K fields` and
/// `line N: bad coordinate 'tok'` (a token that is not a finite number;
/// `N` 1-based, counting blank and comment lines), both
/// [`crate::Status::InvalidArgument`]; a row count other than `nnode` is
/// [`crate::Status::ShapeMismatch`].
pub fn parse_coords(text: &str, nnode: usize) -> Result<Vec<f64>> {
    let mut x = Vec::with_capacity(nnode.min(text.len()).saturating_mul(3));
    for (k, line) in text.lines().enumerate() {
        let body = line.split('#').next().unwrap_or("");
        let f: Vec<&str> = body.split_whitespace().collect();
        if f.is_empty() {
            continue;
        }
        if f.len() != 3 {
            return Err(DsmError::invalid(format!(
                "line {}: expected 'x y z', found {} fields",
                k + 1,
                f.len()
            )));
        }
        for t in f {
            let v = t
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    DsmError::invalid(format!("line {}: bad coordinate '{t}'", k + 1))
                })?;
            x.push(v);
        }
    }
    if x.len() / 3 != nnode {
        return Err(DsmError::shape(format!(
            "{} coordinate rows, the model has {nnode} nodes",
            x.len() / 3
        )));
    }
    Ok(x)
}

/// Reads a coordinate file of `nnode` rows ([`parse_coords`]); a parse error
/// is prefixed with the file name (`path: line N: …`), a file-system failure
/// is [`crate::Status::Io`] naming the path.
pub fn read_coords(path: &Path, nnode: usize) -> Result<Vec<f64>> {
    parse_coords(&super::read_text(path)?, nnode).map_err(|e| e.prefixed(path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Status;

    /// Comments and blank lines are skipped; rows become `[x0, y0, z0, x1, …]`
    /// (oracle: the values written in the text).
    #[test]
    fn rows_comments_and_blank_lines() {
        let text = "# deformed\n\n1 2 3  # node 0\n  -4.5e1 0 6\n";
        assert_eq!(
            parse_coords(text, 2).unwrap(),
            vec![1.0, 2.0, 3.0, -45.0, 0.0, 6.0]
        );
    }

    /// A wrong field count names the 1-based line (blank and comment lines counted).
    #[test]
    fn wrong_field_count_names_the_line() {
        let e = parse_coords("# c\n\n1 2 3\n4 5\n", 2).unwrap_err();
        assert_eq!(e.status, Status::InvalidArgument);
        assert_eq!(e.message, "line 4: expected 'x y z', found 2 fields");
    }

    /// A non-number, `inf` and `NaN` are each a bad coordinate on their line.
    #[test]
    fn non_numbers_and_non_finite_values_are_rejected() {
        for (tok, line) in [("x1", 1), ("inf", 2), ("NaN", 2), ("1e999", 1)] {
            let text = if line == 1 {
                format!("0 {tok} 0\n")
            } else {
                format!("0 0 0\n0 0 {tok}\n")
            };
            let e = parse_coords(&text, 2).unwrap_err();
            assert_eq!(e.status, Status::InvalidArgument, "{tok}");
            assert_eq!(e.message, format!("line {line}: bad coordinate '{tok}'"));
        }
    }

    /// Too few or too many rows is a shape mismatch naming both counts.
    #[test]
    fn row_count_must_match_the_nodes() {
        let e = parse_coords("0 0 0\n1 1 1\n", 3).unwrap_err();
        assert_eq!(e.status, Status::ShapeMismatch);
        assert_eq!(e.message, "2 coordinate rows, the model has 3 nodes");
        let e = parse_coords("0 0 0\n1 1 1\n", 1).unwrap_err();
        assert_eq!(e.message, "2 coordinate rows, the model has 1 nodes");
        assert_eq!(parse_coords("# nothing\n", 0).unwrap(), Vec::<f64>::new());
    }

    /// A file's errors start with its name; a missing file is an I/O error naming it.
    #[test]
    fn file_errors_name_the_file() {
        let dir = std::env::temp_dir().join(format!("dsm_io_coords_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("bad.txt");
        std::fs::write(&f, "1 2 3\n1 2\n").unwrap();
        let e = read_coords(&f, 2).unwrap_err();
        assert_eq!(
            e.message,
            format!("{}: line 2: expected 'x y z', found 2 fields", f.display())
        );
        let missing = dir.join("missing.txt");
        let e = read_coords(&missing, 1).unwrap_err();
        assert_eq!(e.status, Status::Io);
        assert!(e.message.contains(&missing.display().to_string()), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

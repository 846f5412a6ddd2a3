//! The small CSV dialect of the landscape database: comma-separated, one
//! header line, no quoting (labels may not contain `,`, `"` or line breaks),
//! numbers in Rust's shortest round-trip form, empty field = missing value.

use std::path::Path;

use crate::error::{DsmError, Result};

pub(crate) use crate::io::write_atomic;

/// A parsed CSV file: its path (for messages), the header and the data rows
/// with their 1-based line numbers.
pub(crate) struct Table {
    pub path: String,
    pub header: Vec<String>,
    pub rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Parses `text`; the header must start with the columns `fixed`, in order.
    pub fn parse(path: &Path, text: &str, fixed: &[&str]) -> Result<Table> {
        let path = path.display().to_string();
        let mut lines = text.lines().enumerate();
        let header: Vec<String> = match lines.next() {
            Some((_, h)) => h
                .trim_end_matches('\r')
                .split(',')
                .map(str::to_string)
                .collect(),
            None => {
                return Err(DsmError::invalid(format!(
                    "{path} line 1: empty file, expected a header"
                )))
            }
        };
        if header.len() < fixed.len() || header.iter().zip(fixed).any(|(h, f)| h != f) {
            return Err(DsmError::invalid(format!(
                "{path} line 1: header must start with '{}'",
                fixed.join(",")
            )));
        }
        let mut rows = Vec::new();
        for (k, line) in lines {
            let line = line.trim_end_matches('\r');
            if line.is_empty() {
                continue;
            }
            let fields: Vec<String> = line.split(',').map(str::to_string).collect();
            if fields.len() != header.len() {
                return Err(DsmError::invalid(format!(
                    "{path} line {}: {} fields, the header has {}",
                    k + 1,
                    fields.len(),
                    header.len()
                )));
            }
            rows.push((k + 1, fields));
        }
        Ok(Table { path, header, rows })
    }

    /// An error `PATH line N: message`.
    pub fn error(&self, line: usize, msg: &str) -> DsmError {
        DsmError::invalid(format!("{} line {line}: {msg}", self.path))
    }

    /// Field `col` of a row as a finite `f64`.
    pub fn f64(&self, line: usize, row: &[String], col: usize) -> Result<f64> {
        let t = row[col].trim();
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.error(
                line,
                &format!("bad number '{t}' in column {}", self.header[col]),
            )),
        }
    }

    /// Field `col` of a row as a non-negative integer.
    pub fn usize(&self, line: usize, row: &[String], col: usize) -> Result<usize> {
        let t = row[col].trim();
        t.parse::<usize>().map_err(|_| {
            self.error(
                line,
                &format!(
                    "bad non-negative integer '{t}' in column {}",
                    self.header[col]
                ),
            )
        })
    }

    /// The optional extra numeric columns after the `n_fixed` fixed ones:
    /// empty fields are absent values.
    pub fn extra(
        &self,
        line: usize,
        row: &[String],
        n_fixed: usize,
    ) -> Result<std::collections::BTreeMap<String, f64>> {
        let mut m = std::collections::BTreeMap::new();
        for col in n_fixed..self.header.len() {
            if !row[col].trim().is_empty() {
                m.insert(self.header[col].clone(), self.f64(line, row, col)?);
            }
        }
        Ok(m)
    }
}

/// Checks that `s` can stand in a field of this dialect (no `,`, `"`, CR, LF).
pub(crate) fn check_field(what: &str, s: &str) -> Result<()> {
    if s.contains([',', '"', '\n', '\r']) {
        return Err(DsmError::invalid(format!(
            "{what} '{s}' may not contain a comma, a quote or a line break"
        )));
    }
    Ok(())
}

/// Appends the extra columns `names` of `extra` to a CSV line (empty when absent).
pub(crate) fn push_extra(
    line: &mut String,
    names: &[String],
    extra: &std::collections::BTreeMap<String, f64>,
) {
    for n in names {
        line.push(',');
        if let Some(v) = extra.get(n) {
            line.push_str(&v.to_string());
        }
    }
}

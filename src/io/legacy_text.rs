//! A small text format for the legacy `init` arrays (`dsm topology -o model.txt`).
//!
//! ```text
//! # dsm legacy model 1          <- first line (the version tag is required)
//! nnode 4                       <- then sections, each a header and its rows:
//! coordinates                   <- nnode rows "x y z": rest coordinates
//! bond_types 5                  <- rows "S r0": 2-D Young's modulus, rest length
//! dihedral_types 1              <- rows "B phi0": bending parameter, phase (radians)
//! bonds 5                       <- rows "i j type", 1-based
//! dihedrals 1                   <- rows "i1 i2 i3 i4 type", 1-based, kernel order
//! triangles 2                   <- rows "i j k", 1-based (optional; used for VTK output)
//! nset LEFT 2                   <- rows "i", 1-based: a named node set (optional, repeatable)
//! ```
//!
//! `#` starts a comment anywhere; blank lines are ignored; numbers are written
//! in shortest round-trip form, so write → read is exact. Sections may come
//! in any order after `nnode`; each must appear at most once. The reader
//! validates the arrays as `init` would (ids and types in range, finite values).

use std::fmt::Write as _;

use super::{parse_f64, parse_i64};
use crate::error::{DsmError, Result};
use crate::network::LegacyArrays;
use crate::topology::LegacyModel;

/// The required first line.
pub const HEADER: &str = "# dsm legacy model 1";

/// Writes `model` in the text format.
pub fn to_string(model: &LegacyModel) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{HEADER}");
    let _ = writeln!(
        s,
        "# init arrays: E = sum ks (r - r0)^2 + sum kb (1 + cos(phi - phi0)), ks = S sqrt(3)/4, kb = 2 B / sqrt(3)"
    );
    let arrays = &model.arrays;
    let _ = writeln!(s, "nnode {}", model.nnode());
    let _ = writeln!(s, "coordinates");
    for p in model.coordinates.chunks(3) {
        let _ = writeln!(s, "{:e} {:e} {:e}", p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "bond_types {}", arrays.s.len());
    for (a, b) in arrays.s.iter().zip(&arrays.r0) {
        let _ = writeln!(s, "{a:e} {b:e}");
    }
    let _ = writeln!(s, "dihedral_types {}", arrays.b.len());
    for (a, b) in arrays.b.iter().zip(&arrays.phi0) {
        let _ = writeln!(s, "{a:e} {b:e}");
    }
    let _ = writeln!(s, "bonds {}", arrays.blist_rows);
    for r in model.bond_rows() {
        let _ = writeln!(s, "{} {} {}", r[0], r[1], r[2]);
    }
    let _ = writeln!(s, "dihedrals {}", arrays.dlist_rows);
    for r in model.dihedral_rows() {
        let _ = writeln!(s, "{} {} {} {} {}", r[0], r[1], r[2], r[3], r[4]);
    }
    if !model.triangles.is_empty() {
        let _ = writeln!(s, "triangles {}", model.triangles.len());
        for t in &model.triangles {
            let _ = writeln!(s, "{} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
    }
    for (name, ids) in &model.node_sets {
        let _ = writeln!(s, "nset {name} {}", ids.len());
        for i in ids {
            let _ = writeln!(s, "{}", i + 1);
        }
    }
    s
}

/// Meaningful lines: (1-based line number, fields), comments stripped.
fn tokens(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(k, l)| {
        let l = l.split('#').next().unwrap_or("");
        let f: Vec<&str> = l.split_whitespace().collect();
        (!f.is_empty()).then_some((k + 1, f))
    })
}

/// Reads the text format; errors name the 1-based line.
pub fn from_str(text: &str) -> Result<LegacyModel> {
    if text.lines().next().map(str::trim) != Some(HEADER) {
        return Err(DsmError::invalid(format!(
            "line 1: not a dsm legacy model file (expected first line '{HEADER}')"
        )));
    }
    let mut lines = tokens(text).peekable();
    let (l, f) = lines
        .next()
        .ok_or_else(|| DsmError::invalid("the file ends before 'nnode N'"))?;
    if f.len() != 2 || f[0] != "nnode" {
        return Err(DsmError::invalid(format!("line {l}: expected 'nnode N'")));
    }
    let nnode = count(f[1], l, "nnode")?;
    let mut coordinates = Vec::new();
    let (mut blist, mut dlist) = (Vec::new(), Vec::new());
    let mut bond_types: (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut dihedral_types: (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut triangles = Vec::new();
    let mut node_sets: Vec<(String, Vec<usize>)> = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    while let Some((l, f)) = lines.next() {
        let name = f[0];
        if name == "nset" {
            if f.len() != 3 {
                return Err(DsmError::invalid(format!(
                    "line {l}: expected 'nset NAME N'"
                )));
            }
            let set = f[1].to_uppercase();
            if node_sets.iter().any(|(n, _)| *n == set) {
                return Err(DsmError::invalid(format!(
                    "line {l}: node set {set} appears twice"
                )));
            }
            let n = count(f[2], l, "nset size")?;
            let mut ids = Vec::with_capacity(n.min(1 << 20));
            for row in 0..n {
                let (rl, rf) = lines.next().ok_or_else(|| {
                    DsmError::invalid(format!(
                        "the file ends in node set {set} (line {l}) after {row} of {n} rows"
                    ))
                })?;
                let v = parse_i64(rf[0], rl, "node id")?;
                if rf.len() != 1 || v < 1 || v as usize > nnode {
                    return Err(DsmError::invalid(format!(
                        "line {rl}: a node set row is one node id in 1..nnode = {nnode}"
                    )));
                }
                ids.push(v as usize - 1);
            }
            node_sets.push((set, ids));
            continue;
        }
        if seen.contains(&name) {
            return Err(DsmError::invalid(format!(
                "line {l}: section '{name}' appears twice"
            )));
        }
        let (n, width) = match (name, f.len()) {
            ("coordinates", 1) => (nnode, 3),
            ("bond_types" | "dihedral_types", 2) => (count(f[1], l, name)?, 2),
            ("bonds", 2) => (count(f[1], l, name)?, 3),
            ("dihedrals", 2) => (count(f[1], l, name)?, 5),
            ("triangles", 2) => (count(f[1], l, name)?, 3),
            _ => {
                return Err(DsmError::invalid(format!(
                    "line {l}: expected a section header (coordinates, bond_types N, \
                     dihedral_types N, bonds N, dihedrals N, triangles N), found '{}'",
                    f.join(" ")
                )))
            }
        };
        seen.push(name);
        for row in 0..n {
            let (rl, rf) = lines.next().ok_or_else(|| {
                DsmError::invalid(format!(
                    "the file ends in section '{name}' (line {l}) after {row} of {n} rows"
                ))
            })?;
            if rf.len() != width {
                return Err(DsmError::invalid(format!(
                    "line {rl}: a '{name}' row needs {width} fields, found {}",
                    rf.len()
                )));
            }
            match name {
                "coordinates" => {
                    for t in &rf {
                        coordinates.push(parse_f64(t, rl, "coordinate")?);
                    }
                }
                "bond_types" => {
                    bond_types.0.push(parse_f64(rf[0], rl, "S")?);
                    bond_types.1.push(parse_f64(rf[1], rl, "r0")?);
                }
                "dihedral_types" => {
                    dihedral_types.0.push(parse_f64(rf[0], rl, "B")?);
                    dihedral_types.1.push(parse_f64(rf[1], rl, "phi0")?);
                }
                "bonds" => blist.push(ints::<3>(&rf, rl)?),
                "dihedrals" => dlist.push(ints::<5>(&rf, rl)?),
                _ => {
                    let t = ints::<3>(&rf, rl)?;
                    let mut tri = [0usize; 3];
                    for (k, &v) in t.iter().enumerate() {
                        if v < 1 || v as usize > nnode {
                            return Err(DsmError::invalid(format!(
                                "line {rl}: triangle node {v} is outside 1..nnode = {nnode}"
                            )));
                        }
                        tri[k] = v as usize - 1;
                    }
                    if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                        return Err(DsmError::invalid(format!(
                            "line {rl}: triangle ({}, {}, {}) repeats a node",
                            t[0], t[1], t[2]
                        )));
                    }
                    triangles.push(tri);
                }
            }
        }
    }
    if !seen.contains(&"coordinates") {
        return Err(DsmError::invalid("the file has no 'coordinates' section"));
    }
    let arrays = LegacyArrays::from_rows(
        nnode,
        &blist,
        &dlist,
        bond_types.0,
        bond_types.1,
        dihedral_types.0,
        dihedral_types.1,
    );
    let m = LegacyModel {
        triangles,
        node_sets,
        ..LegacyModel::new(arrays, coordinates)
    };
    m.to_model()?; // validates ids and types exactly as init would
    Ok(m)
}

fn count(tok: &str, line: usize, what: &str) -> Result<usize> {
    let v = parse_i64(tok, line, what)?;
    if !(0..=100_000_000).contains(&v) {
        return Err(DsmError::invalid(format!(
            "line {line}: {what} = {v} must be in 0..=1e8"
        )));
    }
    Ok(v as usize)
}

fn ints<const N: usize>(f: &[&str], line: usize) -> Result<[i32; N]> {
    let mut out = [0i32; N];
    for (k, t) in f.iter().enumerate() {
        let v = parse_i64(t, line, "id")?;
        out[k] = i32::try_from(v).map_err(|_| {
            DsmError::invalid(format!(
                "line {line}: id {v} does not fit a Fortran integer"
            ))
        })?;
    }
    Ok(out)
}

//! Reader for the mesh part of ABAQUS input files (`.inp`), as written by
//! ABAQUS/CAE for 3-node shell elements (thesis §2.4.4).
//!
//! Understood: `*Node`, `*Element` with `type=S3`, `S3R` or `STRI3` (any
//! other type is an error naming it), `*Nset` / `*Elset` (lists of labels,
//! names of earlier sets, or `first, last[, step]` with `generate`), and the
//! `nset=` / `elset=` parameters of `*Node` / `*Element`. Keywords are
//! case-insensitive; `**` starts a comment line; blank lines are skipped; a
//! line ending in a comma continues on the next line (keyword and data lines
//! alike); commas may or may not be followed by spaces.
//!
//! Keywords that do not define geometry (`*Heading`, `*Part`, `*Material`,
//! `*Step`, `*Boundary`, … see [`IGNORED_KEYWORDS`]) are skipped with their
//! data. Any other keyword is an error unless
//! [`InpOptions::allow_unknown_keywords`] is set. Node and element labels are
//! kept; indices into [`AbaqusMesh::points`] / [`AbaqusMesh::triangles`] are
//! 0-based. Errors name the 1-based line.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use super::{parse_f64, parse_i64, read_text};
use crate::error::{DsmError, Result};
use crate::mesh::TriMesh;

/// Keywords skipped (with their data lines) because they do not define the mesh.
pub const IGNORED_KEYWORDS: &[&str] = &[
    "HEADING",
    "PREPRINT",
    "PART",
    "END PART",
    "ASSEMBLY",
    "END ASSEMBLY",
    "INSTANCE",
    "END INSTANCE",
    "MATERIAL",
    "ELASTIC",
    "DENSITY",
    "SHELL SECTION",
    "SHELL GENERAL SECTION",
    "SOLID SECTION",
    "STEP",
    "END STEP",
    "STATIC",
    "DYNAMIC",
    "BUCKLE",
    "BOUNDARY",
    "CLOAD",
    "DLOAD",
    "DSLOAD",
    "OUTPUT",
    "NODE OUTPUT",
    "ELEMENT OUTPUT",
    "ENERGY OUTPUT",
    "RESTART",
    "SURFACE",
    "ORIENTATION",
    "AMPLITUDE",
    "INITIAL CONDITIONS",
    "PHYSICAL CONSTANTS",
    "PARAMETER",
    "DISTRIBUTION",
    "TRANSFORM",
    "NODE PRINT",
    "EL PRINT",
    "NODE FILE",
    "EL FILE",
    "IMPERFECTION",
    "CONTROLS",
];

/// Triangle shell element types accepted by `*Element, type=…`.
pub const TRIANGLE_TYPES: &[&str] = &["S3", "S3R", "STRI3"];

/// Options of [`parse_inp`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InpOptions {
    /// Skip unknown keywords (and their data) instead of failing.
    pub allow_unknown_keywords: bool,
}

/// The mesh of an ABAQUS input file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AbaqusMesh {
    /// ABAQUS node label of each point, in file order.
    pub node_labels: Vec<i64>,
    /// Node coordinates (a missing z is 0).
    pub points: Vec<[f64; 3]>,
    /// ABAQUS element label of each triangle, in file order.
    pub element_labels: Vec<i64>,
    /// Triangles as 0-based indices into `points`, in the file's node order.
    pub triangles: Vec<[usize; 3]>,
    /// Node sets by upper-case name: sorted, deduplicated 0-based point indices.
    pub nsets: BTreeMap<String, Vec<usize>>,
    /// Element sets by upper-case name: sorted, deduplicated 0-based triangle indices.
    pub elsets: BTreeMap<String, Vec<usize>>,
}

impl AbaqusMesh {
    /// The geometry as a [`TriMesh`] (0-based).
    pub fn to_trimesh(&self) -> TriMesh {
        TriMesh {
            points: self.points.clone(),
            triangles: self.triangles.clone(),
        }
    }
    /// Node set `name` (case-insensitive), 0-based point indices.
    pub fn nset(&self, name: &str) -> Option<&[usize]> {
        self.nsets.get(&name.to_uppercase()).map(Vec::as_slice)
    }
    /// Element set `name` (case-insensitive), 0-based triangle indices.
    pub fn elset(&self, name: &str) -> Option<&[usize]> {
        self.elsets.get(&name.to_uppercase()).map(Vec::as_slice)
    }
    /// 0-based point index of node `label`.
    pub fn node_index(&self, label: i64) -> Option<usize> {
        self.node_labels.iter().position(|&l| l == label)
    }
}

/// Reads an `.inp` file; errors are prefixed with the path.
pub fn read_inp(path: &Path, options: InpOptions) -> Result<AbaqusMesh> {
    let text = read_text(path)?;
    parse_inp(&text, options)
        .map_err(|e| DsmError::new(e.status, format!("{}: {}", path.display(), e.message)))
}

/// One logical line (continuations joined): its first physical line and text.
struct Record {
    line: usize,
    text: String,
}

/// Joins continuation lines and drops comments and blank lines.
fn records(text: &str) -> Vec<Record> {
    let mut out: Vec<Record> = Vec::new();
    let mut open = false;
    let lines: Vec<&str> = text.lines().collect();
    for (k, raw) in lines.iter().enumerate() {
        let t = raw.trim();
        if t.is_empty() || t.starts_with("**") {
            continue;
        }
        if open {
            let last = out.last_mut().expect("an open record exists");
            last.text.push_str(t);
        } else {
            out.push(Record {
                line: k + 1,
                text: t.to_string(),
            });
        }
        // A keyword line or data line ending in a comma continues (unless the
        // next line is a keyword, checked when it arrives below).
        open = t.ends_with(',');
        if open {
            if let Some(next) = lines.get(k + 1) {
                if next.trim_start().starts_with('*') {
                    open = false;
                }
            }
        }
    }
    out
}

/// What the current keyword's data lines are.
enum Block {
    None,
    Node(Option<String>),
    Element(Option<String>),
    Nset(String, bool),
    Elset(String, bool),
    Skip,
}

/// Parses the text of an `.inp` file.
pub fn parse_inp(text: &str, options: InpOptions) -> Result<AbaqusMesh> {
    let mut mesh = AbaqusMesh::default();
    let mut node_at: HashMap<i64, (usize, usize)> = HashMap::new(); // label -> (index, line)
    let mut elem_seen: HashMap<i64, usize> = HashMap::new(); // label -> line
    let mut raw_elems: Vec<(usize, [i64; 3])> = Vec::new(); // (line, node labels)
    let mut raw_nsets: Vec<(String, usize, Vec<i64>)> = Vec::new(); // resolved at the end
    let mut elset_labels: BTreeMap<String, Vec<i64>> = BTreeMap::new();
    let mut block = Block::None;
    for rec in records(text) {
        let line = rec.line;
        if let Some(kw) = rec.text.strip_prefix('*') {
            block = keyword(kw, line, options)?;
            continue;
        }
        let items: Vec<&str> = rec.text.split(',').map(str::trim).collect();
        let items: Vec<&str> = match items.split_last() {
            Some((&"", rest)) => rest.to_vec(), // one trailing comma
            _ => items,
        };
        if let Some(k) = items.iter().position(|s| s.is_empty()) {
            return Err(DsmError::invalid(format!(
                "line {line}: empty field {} in '{}'",
                k + 1,
                rec.text
            )));
        }
        match &block {
            Block::None => {
                return Err(DsmError::invalid(format!(
                    "line {line}: data line '{}' before any keyword",
                    rec.text
                )))
            }
            Block::Skip => {}
            Block::Node(set) => {
                if !(3..=4).contains(&items.len()) {
                    return Err(DsmError::invalid(format!(
                        "line {line}: a *Node line needs 'label, x, y[, z]', found {} fields",
                        items.len()
                    )));
                }
                let label = parse_i64(items[0], line, "node label")?;
                let mut p = [0.0; 3];
                for (d, tok) in items[1..].iter().enumerate() {
                    p[d] = parse_f64(tok, line, "node coordinate")?;
                }
                if let Some(&(_, first)) = node_at.get(&label) {
                    return Err(DsmError::invalid(format!(
                        "line {line}: node {label} is already defined on line {first}"
                    )));
                }
                node_at.insert(label, (mesh.points.len(), line));
                mesh.node_labels.push(label);
                mesh.points.push(p);
                if let Some(s) = set {
                    raw_nsets.push((s.clone(), line, vec![label]));
                }
            }
            Block::Element(set) => {
                if items.len() != 4 {
                    return Err(DsmError::invalid(format!(
                        "line {line}: a 3-node element line needs 'label, n1, n2, n3', found {} fields",
                        items.len()
                    )));
                }
                let label = parse_i64(items[0], line, "element label")?;
                let mut n = [0i64; 3];
                for (k, tok) in items[1..].iter().enumerate() {
                    n[k] = parse_i64(tok, line, "element node")?;
                }
                if let Some(first) = elem_seen.insert(label, line) {
                    return Err(DsmError::invalid(format!(
                        "line {line}: element {label} is already defined on line {first}"
                    )));
                }
                mesh.element_labels.push(label);
                raw_elems.push((line, n));
                if let Some(s) = set {
                    elset_labels.entry(s.clone()).or_default().push(label);
                }
            }
            Block::Nset(name, generate) => {
                let labels = set_labels(&items, *generate, line, name, |s| {
                    raw_nsets
                        .iter()
                        .filter(|(n, _, _)| n == s)
                        .flat_map(|(_, _, l)| l.clone())
                        .collect::<Vec<_>>()
                })?;
                raw_nsets.push((name.clone(), line, labels));
            }
            Block::Elset(name, generate) => {
                let labels = set_labels(&items, *generate, line, name, |s| {
                    elset_labels.get(s).cloned().unwrap_or_default()
                })?;
                elset_labels.entry(name.clone()).or_default().extend(labels);
            }
        }
    }
    for (line, n) in raw_elems {
        let mut tri = [0usize; 3];
        for (k, label) in n.iter().enumerate() {
            tri[k] = match node_at.get(label) {
                Some(&(i, _)) => i,
                None => {
                    return Err(DsmError::invalid(format!(
                        "line {line}: element {} references node {label}, which is not defined",
                        mesh.element_labels[mesh.triangles.len()]
                    )))
                }
            };
        }
        mesh.triangles.push(tri);
    }
    for (name, line, labels) in raw_nsets {
        let mut idx = Vec::with_capacity(labels.len());
        for l in labels {
            match node_at.get(&l) {
                Some(&(i, _)) => idx.push(i),
                None => {
                    return Err(DsmError::invalid(format!(
                        "line {line}: node set {name} names node {l}, which is not defined"
                    )))
                }
            }
        }
        mesh.nsets.entry(name).or_default().extend(idx);
    }
    let elem_index: HashMap<i64, usize> = mesh
        .element_labels
        .iter()
        .enumerate()
        .map(|(i, &l)| (l, i))
        .collect();
    for (name, labels) in elset_labels {
        let mut idx = Vec::with_capacity(labels.len());
        for l in labels {
            match elem_index.get(&l) {
                Some(&i) => idx.push(i),
                None => {
                    return Err(DsmError::invalid(format!(
                        "element set {name} names element {l}, which is not defined"
                    )))
                }
            }
        }
        mesh.elsets.insert(name, idx);
    }
    for v in mesh.nsets.values_mut().chain(mesh.elsets.values_mut()) {
        v.sort_unstable();
        v.dedup();
    }
    Ok(mesh)
}

/// Labels of one `*Nset`/`*Elset` data line: labels or earlier set names, or
/// `first, last[, step]` under `generate`.
fn set_labels(
    items: &[&str],
    generate: bool,
    line: usize,
    name: &str,
    lookup: impl Fn(&str) -> Vec<i64>,
) -> Result<Vec<i64>> {
    if generate {
        if !(2..=3).contains(&items.len()) {
            return Err(DsmError::invalid(format!(
                "line {line}: set {name} with generate needs 'first, last[, step]', found {} fields",
                items.len()
            )));
        }
        let first = parse_i64(items[0], line, "generate first")?;
        let last = parse_i64(items[1], line, "generate last")?;
        let step = match items.get(2) {
            Some(s) => parse_i64(s, line, "generate step")?,
            None => 1,
        };
        if step <= 0 || last < first || (last as i128 - first as i128) / step as i128 > 10_000_000 {
            return Err(DsmError::invalid(format!(
                "line {line}: set {name}: generate {first}, {last}, {step} needs first <= last, \
                 step > 0 and at most 1e7 labels"
            )));
        }
        return Ok((first..=last).step_by(step as usize).collect());
    }
    let mut out = Vec::new();
    for tok in items {
        match tok.parse::<i64>() {
            Ok(l) => out.push(l),
            Err(_) => {
                let key = tok.to_uppercase();
                let members = lookup(&key);
                if members.is_empty() {
                    return Err(DsmError::invalid(format!(
                        "line {line}: set {name}: '{tok}' is neither a label nor an earlier set"
                    )));
                }
                out.extend(members);
            }
        }
    }
    Ok(out)
}

/// Parses a keyword line (without its `*`): name and `key=value` parameters.
fn keyword(kw: &str, line: usize, options: InpOptions) -> Result<Block> {
    let mut parts = kw.split(',').map(str::trim);
    let name = parts
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_uppercase();
    let mut params: HashMap<String, Option<String>> = HashMap::new();
    for p in parts.filter(|p| !p.is_empty()) {
        match p.split_once('=') {
            Some((k, v)) => params.insert(k.trim().to_uppercase(), Some(v.trim().to_string())),
            None => params.insert(p.to_uppercase(), None),
        };
    }
    let set_param = |key: &str| -> Result<Option<String>> {
        match params.get(key) {
            None => Ok(None),
            Some(Some(v)) if !v.is_empty() => Ok(Some(v.trim_matches('"').to_uppercase())),
            Some(_) => Err(DsmError::invalid(format!(
                "line {line}: *{name} parameter {key} needs a value"
            ))),
        }
    };
    let generate = params.contains_key("GENERATE");
    match name.as_str() {
        "NODE" => Ok(Block::Node(set_param("NSET")?)),
        "ELEMENT" => {
            let ty = match params.get("TYPE") {
                Some(Some(t)) => t.to_uppercase(),
                _ => return Err(DsmError::invalid(format!("line {line}: *Element needs type=S3, S3R or STRI3"))),
            };
            if !TRIANGLE_TYPES.contains(&ty.as_str()) {
                return Err(DsmError::invalid(format!(
                    "line {line}: element type {ty} is not supported: only the 3-node shells S3, S3R, STRI3"
                )));
            }
            Ok(Block::Element(set_param("ELSET")?))
        }
        "NSET" => match set_param("NSET")? {
            Some(n) => Ok(Block::Nset(n, generate)),
            None => Err(DsmError::invalid(format!("line {line}: *Nset needs nset=NAME"))),
        },
        "ELSET" => match set_param("ELSET")? {
            Some(n) => Ok(Block::Elset(n, generate)),
            None => Err(DsmError::invalid(format!("line {line}: *Elset needs elset=NAME"))),
        },
        "" => Err(DsmError::invalid(format!("line {line}: empty keyword '*'"))),
        n if IGNORED_KEYWORDS.contains(&n) || options.allow_unknown_keywords => Ok(Block::Skip),
        n => Err(DsmError::invalid(format!(
            "line {line}: unknown keyword *{n} (pass allow_unknown_keywords / --allow-unknown to skip it)"
        ))),
    }
}

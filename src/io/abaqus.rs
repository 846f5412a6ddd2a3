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

use std::collections::{BTreeMap, BTreeSet, HashMap};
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
    parse_inp(&text, options).map_err(|e| e.prefixed(path.display()))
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

/// Set members (labels, expanded set references and generated labels, counted
/// with repetitions) a file may list per node and element it defines, in
/// addition to [`SET_MEMBER_ALLOWANCE`]. Far above what ABAQUS/CAE writes (a
/// few sets of each entity); it bounds the time and memory a small file can
/// ask for (a set that includes itself on every line doubles per line).
pub const SET_MEMBERS_PER_ENTITY: usize = 16;

/// Set members every file may list regardless of its size (see [`SET_MEMBERS_PER_ENTITY`]).
pub const SET_MEMBER_ALLOWANCE: usize = 1_000_000;

/// A set contribution, resolved after all nodes and elements are read, in file order.
enum SetEvent {
    /// A `*Node, nset=` or `*Element, elset=` line adds its own node / element.
    Own {
        nodes: bool,
        name: String,
        index: usize,
    },
    /// A `*Nset` / `*Elset` data line.
    Line {
        nodes: bool,
        name: String,
        generate: bool,
        line: usize,
        items: Vec<String>,
    },
}

/// Parses the text of an `.inp` file.
///
/// A file without nodes or without triangles is an error (no command can use
/// it). Sets are deduplicated as they are read, and all set lines together may
/// list at most `SET_MEMBERS_PER_ENTITY * (nodes + elements) +
/// SET_MEMBER_ALLOWANCE` members (counted with repetitions).
pub fn parse_inp(text: &str, options: InpOptions) -> Result<AbaqusMesh> {
    let mut mesh = AbaqusMesh::default();
    let mut node_at: HashMap<i64, (usize, usize)> = HashMap::new(); // label -> (index, line)
    let mut elem_seen: HashMap<i64, usize> = HashMap::new(); // label -> line
    let mut raw_elems: Vec<(usize, [i64; 3])> = Vec::new(); // (line, node labels)
    let mut events: Vec<SetEvent> = Vec::new();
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
                let index = mesh.points.len();
                node_at.insert(label, (index, line));
                mesh.node_labels.push(label);
                mesh.points.push(p);
                if let Some(s) = set {
                    events.push(SetEvent::Own {
                        nodes: true,
                        name: s.clone(),
                        index,
                    });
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
                if let Some(s) = set {
                    events.push(SetEvent::Own {
                        nodes: false,
                        name: s.clone(),
                        index: mesh.element_labels.len(),
                    });
                }
                mesh.element_labels.push(label);
                raw_elems.push((line, n));
            }
            Block::Nset(name, generate) | Block::Elset(name, generate) => {
                events.push(SetEvent::Line {
                    nodes: matches!(block, Block::Nset(..)),
                    name: name.clone(),
                    generate: *generate,
                    line,
                    items: items.iter().map(|s| s.to_string()).collect(),
                });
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
    let elem_index: HashMap<i64, usize> = mesh
        .element_labels
        .iter()
        .enumerate()
        .map(|(i, &l)| (l, i))
        .collect();
    let node_index: HashMap<i64, usize> = node_at.iter().map(|(&l, &(i, _))| (l, i)).collect();
    let budget = SET_MEMBERS_PER_ENTITY
        .saturating_mul(mesh.points.len() + mesh.triangles.len())
        .saturating_add(SET_MEMBER_ALLOWANCE);
    let mut sets = SetBuilder {
        nsets: BTreeMap::new(),
        elsets: BTreeMap::new(),
        listed: 0,
        budget,
    };
    for ev in events {
        match ev {
            SetEvent::Own { nodes, name, index } => {
                sets.of(nodes).entry(name).or_default().insert(index);
            }
            SetEvent::Line {
                nodes,
                name,
                generate,
                line,
                items,
            } => {
                let index = if nodes { &node_index } else { &elem_index };
                sets.add_line(nodes, &name, generate, line, &items, index)?;
            }
        }
    }
    mesh.nsets = sets
        .nsets
        .into_iter()
        .map(|(k, v)| (k, v.into_iter().collect()))
        .collect();
    mesh.elsets = sets
        .elsets
        .into_iter()
        .map(|(k, v)| (k, v.into_iter().collect()))
        .collect();
    if mesh.points.is_empty() {
        return Err(DsmError::invalid(
            "the file defines no nodes: a *Node section with 'label, x, y[, z]' lines is missing",
        ));
    }
    if mesh.triangles.is_empty() {
        return Err(DsmError::invalid(
            "the file defines no triangles: an *Element, type=S3 (or S3R, STRI3) section \
             with 'label, n1, n2, n3' lines is missing",
        ));
    }
    Ok(mesh)
}

/// The node and element sets being resolved, and the member budget.
struct SetBuilder {
    nsets: BTreeMap<String, BTreeSet<usize>>,
    elsets: BTreeMap<String, BTreeSet<usize>>,
    /// Members listed so far (with repetitions).
    listed: usize,
    budget: usize,
}

impl SetBuilder {
    fn of(&mut self, nodes: bool) -> &mut BTreeMap<String, BTreeSet<usize>> {
        if nodes {
            &mut self.nsets
        } else {
            &mut self.elsets
        }
    }

    /// Counts `n` more listed members against the budget.
    fn spend(&mut self, n: usize, line: usize, name: &str) -> Result<()> {
        self.listed = self.listed.saturating_add(n);
        if self.listed > self.budget {
            return Err(DsmError::invalid(format!(
                "line {line}: set {name}: the sets of this file list more than {} members \
                 ({SET_MEMBERS_PER_ENTITY} per node and element defined + {SET_MEMBER_ALLOWANCE}); \
                 does a set include itself?",
                self.budget
            )));
        }
        Ok(())
    }

    /// One `*Nset`/`*Elset` data line: labels or earlier set names, or
    /// `first, last[, step]` under `generate`; every label must be defined.
    fn add_line(
        &mut self,
        nodes: bool,
        name: &str,
        generate: bool,
        line: usize,
        items: &[String],
        index: &HashMap<i64, usize>,
    ) -> Result<()> {
        let what = if nodes { "node" } else { "element" };
        let resolve = |l: i64| {
            index.get(&l).copied().ok_or_else(|| {
                DsmError::invalid(format!(
                    "line {line}: {what} set {name} names {what} {l}, which is not defined"
                ))
            })
        };
        let mut found = Vec::new();
        if generate {
            if !(2..=3).contains(&items.len()) {
                return Err(DsmError::invalid(format!(
                    "line {line}: set {name} with generate needs 'first, last[, step]', found {} fields",
                    items.len()
                )));
            }
            let first = parse_i64(&items[0], line, "generate first")?;
            let last = parse_i64(&items[1], line, "generate last")?;
            let step = match items.get(2) {
                Some(s) => parse_i64(s, line, "generate step")?,
                None => 1,
            };
            if step <= 0
                || last < first
                || (last as i128 - first as i128) / step as i128 > 10_000_000
            {
                return Err(DsmError::invalid(format!(
                    "line {line}: set {name}: generate {first}, {last}, {step} needs first <= last, \
                     step > 0 and at most 1e7 labels"
                )));
            }
            let count = ((last as i128 - first as i128) / step as i128 + 1) as usize;
            // more labels than the file defines: one of them is undefined, and
            // the loop below finds it within index.len() + 1 labels
            if count <= index.len() {
                self.spend(count, line, name)?;
            }
            for l in (first..=last).step_by(step as usize) {
                found.push(resolve(l)?);
            }
        } else {
            for tok in items {
                match tok.parse::<i64>() {
                    Ok(l) => {
                        self.spend(1, line, name)?;
                        found.push(resolve(l)?);
                    }
                    Err(_) => {
                        let key = tok.to_uppercase();
                        let members: Vec<usize> = match self.of(nodes).get(&key) {
                            Some(m) if !m.is_empty() => m.iter().copied().collect(),
                            _ => {
                                return Err(DsmError::invalid(format!(
                                    "line {line}: set {name}: '{tok}' is neither a label nor an earlier set"
                                )))
                            }
                        };
                        self.spend(members.len(), line, name)?;
                        found.extend(members);
                    }
                }
            }
        }
        self.of(nodes)
            .entry(name.to_string())
            .or_default()
            .extend(found);
        Ok(())
    }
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

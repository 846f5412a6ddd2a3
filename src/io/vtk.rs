//! VTK output for ParaView: one `.vtu` (XML UnstructuredGrid, ASCII) per
//! configuration, and a `.pvd` collection for a path (one file per image).
//!
//! ```no_run
//! # use dsm::io::vtk::VtuWriter;
//! # let (points, triangles, u, e) = (vec![[0.0; 3]; 3], vec![[0, 1, 2]], vec![0.0; 9], vec![0.0]);
//! VtuWriter::new(&points, &triangles)
//!     .point_vector("displacement", &u) // node-major, length 3 nnode
//!     .cell_scalar("energy", &e)        // one value per triangle
//!     .write("shape.vtu".as_ref())?;
//! # Ok::<(), dsm::DsmError>(())
//! ```
//!
//! Points are written as given (the caller's length unit); triangles are
//! 0-based node triples (VTK cell type 5). Arrays are checked when written: a
//! wrong length is a `ShapeMismatch`, a NaN or infinity a `NonFinite` error
//! naming the array and the 1-based entry; nothing is written on error.
//! [`read_vtu`] reads back what [`VtuWriter`] writes (it is not a general VTK reader).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{check_finite, DsmError, Result};
use crate::model::Model;

/// Values of one data array: `components` values per point or cell, flattened.
#[derive(Clone, Debug, PartialEq)]
pub struct DataArray {
    /// Array name as ParaView shows it.
    pub name: String,
    /// 1 for scalars, 3 for vectors.
    pub components: usize,
    /// Flattened values, entity-major (`values[components * i + c]`).
    pub values: Vec<f64>,
}

/// Builder of one `.vtu` file: a triangle mesh and its point and cell data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VtuWriter {
    points: Vec<[f64; 3]>,
    triangles: Vec<[usize; 3]>,
    point_data: Vec<DataArray>,
    cell_data: Vec<DataArray>,
}

impl VtuWriter {
    /// A mesh with `points` and 0-based `triangles`.
    pub fn new(points: &[[f64; 3]], triangles: &[[usize; 3]]) -> Self {
        Self {
            points: points.to_vec(),
            triangles: triangles.to_vec(),
            ..Default::default()
        }
    }
    /// A mesh from node-major coordinates `x` (length `3 nnode`; a trailing
    /// partial node is a `ShapeMismatch` when written).
    pub fn from_coordinates(x: &[f64], triangles: &[[usize; 3]]) -> Self {
        let mut w = Self::new(
            &x.chunks_exact(3)
                .map(|p| [p[0], p[1], p[2]])
                .collect::<Vec<_>>(),
            triangles,
        );
        if !x.len().is_multiple_of(3) {
            w.point_data.push(DataArray {
                name: "(coordinates)".into(),
                components: 3,
                values: x.to_vec(),
            });
        }
        w
    }
    /// Adds a point scalar (one value per point).
    pub fn point_scalar(mut self, name: &str, values: &[f64]) -> Self {
        self.point_data.push(array(name, 1, values));
        self
    }
    /// Adds a point vector, node-major (`values[3 i + d]`, length `3 nnode`).
    pub fn point_vector(mut self, name: &str, values: &[f64]) -> Self {
        self.point_data.push(array(name, 3, values));
        self
    }
    /// Adds a cell scalar (one value per triangle).
    pub fn cell_scalar(mut self, name: &str, values: &[f64]) -> Self {
        self.cell_data.push(array(name, 1, values));
        self
    }
    /// Adds a cell vector (`values[3 t + d]`, length `3 ntriangle`).
    pub fn cell_vector(mut self, name: &str, values: &[f64]) -> Self {
        self.cell_data.push(array(name, 3, values));
        self
    }

    fn validate(&self) -> Result<()> {
        let n = self.points.len();
        check_finite(
            "points",
            &self.points.iter().flatten().copied().collect::<Vec<_>>(),
        )?;
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&v) = tri.iter().find(|&&v| v >= n) {
                return Err(DsmError::invalid(format!(
                    "triangle {} names node {} but there are {n} points",
                    t + 1,
                    v + 1
                )));
            }
        }
        for (arrays, count, kind) in [
            (&self.point_data, n, "point"),
            (&self.cell_data, self.triangles.len(), "cell"),
        ] {
            for a in arrays.iter() {
                if a.name == "(coordinates)" {
                    return Err(DsmError::shape(format!(
                        "coordinates have {} entries, not a multiple of 3",
                        a.values.len()
                    )));
                }
                if a.values.len() != a.components * count {
                    return Err(DsmError::shape(format!(
                        "{kind} array '{}' has {} values, expected {} x {count}",
                        a.name,
                        a.values.len(),
                        a.components
                    )));
                }
                check_finite(&format!("{kind} array '{}'", a.name), &a.values)?;
            }
        }
        Ok(())
    }

    /// The `.vtu` document.
    pub fn to_xml(&self) -> Result<String> {
        self.validate()?;
        let mut s = String::new();
        let _ = writeln!(s, "<?xml version=\"1.0\"?>");
        let _ = writeln!(
            s,
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
        );
        let _ = writeln!(s, "  <UnstructuredGrid>");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points.len(),
            self.triangles.len()
        );
        for (tag, arrays) in [
            ("PointData", &self.point_data),
            ("CellData", &self.cell_data),
        ] {
            let _ = writeln!(s, "      <{tag}>");
            for a in arrays.iter() {
                write_floats(&mut s, Some(&a.name), a.components, &a.values);
            }
            let _ = writeln!(s, "      </{tag}>");
        }
        let _ = writeln!(s, "      <Points>");
        let flat: Vec<f64> = self.points.iter().flatten().copied().collect();
        write_floats(&mut s, None, 3, &flat);
        let _ = writeln!(s, "      </Points>");
        let _ = writeln!(s, "      <Cells>");
        let conn: Vec<String> = self
            .triangles
            .iter()
            .flatten()
            .map(|v| v.to_string())
            .collect();
        let offs: Vec<String> = (1..=self.triangles.len())
            .map(|k| (3 * k).to_string())
            .collect();
        for (name, ty, body) in [
            ("connectivity", "Int64", conn.join(" ")),
            ("offsets", "Int64", offs.join(" ")),
            ("types", "UInt8", vec!["5"; self.triangles.len()].join(" ")),
        ] {
            let _ = writeln!(s, "        <DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">\n          {body}\n        </DataArray>");
        }
        let _ = writeln!(s, "      </Cells>");
        let _ = writeln!(s, "    </Piece>");
        let _ = writeln!(s, "  </UnstructuredGrid>");
        let _ = writeln!(s, "</VTKFile>");
        Ok(s)
    }

    /// Writes the `.vtu` file (nothing is written if validation fails).
    pub fn write(&self, path: &Path) -> Result<()> {
        super::write_text(path, &self.to_xml()?)
    }
}

fn array(name: &str, components: usize, values: &[f64]) -> DataArray {
    DataArray {
        name: name.to_string(),
        components,
        values: values.to_vec(),
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn xml_unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&")
}

fn write_floats(s: &mut String, name: Option<&str>, components: usize, values: &[f64]) {
    let name = name
        .map(|n| format!(" Name=\"{}\"", xml_escape(n)))
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "        <DataArray type=\"Float64\"{name} NumberOfComponents=\"{components}\" format=\"ascii\">"
    );
    for row in values.chunks(components.max(1) * 4) {
        let line: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        let _ = writeln!(s, "          {}", line.join(" "));
    }
    let _ = writeln!(s, "        </DataArray>");
}

/// A `.vtu` file as [`VtuWriter`] writes it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VtuData {
    /// Point coordinates.
    pub points: Vec<[f64; 3]>,
    /// 0-based triangles.
    pub triangles: Vec<[usize; 3]>,
    /// Point arrays in file order.
    pub point_data: Vec<DataArray>,
    /// Cell arrays in file order.
    pub cell_data: Vec<DataArray>,
}

impl VtuData {
    /// The cell array called `name`.
    pub fn cell(&self, name: &str) -> Option<&DataArray> {
        self.cell_data.iter().find(|a| a.name == name)
    }
    /// The point array called `name`.
    pub fn point(&self, name: &str) -> Option<&DataArray> {
        self.point_data.iter().find(|a| a.name == name)
    }
}

/// Reads back an ASCII `.vtu` of triangles written by [`VtuWriter`].
pub fn read_vtu(text: &str) -> Result<VtuData> {
    let bad = |m: &str| DsmError::invalid(format!("not a dsm triangle .vtu file: {m}"));
    let mut out = VtuData::default();
    let mut rest = text;
    let mut conn: Vec<usize> = Vec::new();
    while let Some(start) = rest.find("<DataArray") {
        let section = {
            let before = &text[..text.len() - rest.len() + start];
            let last = |t: &str| before.rfind(t).map_or(-1, |p| p as i64);
            let tags = [
                ("PointData", last("<PointData"), last("</PointData")),
                ("CellData", last("<CellData"), last("</CellData")),
                ("Points", last("<Points"), last("</Points")),
                ("Cells", last("<Cells"), last("</Cells")),
            ];
            tags.iter()
                .find(|(_, o, c)| o > c)
                .map(|t| t.0)
                .unwrap_or("")
        };
        let tag_end = rest[start..]
            .find('>')
            .ok_or_else(|| bad("unterminated DataArray tag"))?
            + start;
        let tag = &rest[start..tag_end];
        let body_end = rest[tag_end..]
            .find("</DataArray>")
            .ok_or_else(|| bad("unterminated DataArray"))?
            + tag_end;
        let body = &rest[tag_end + 1..body_end];
        let attr = |key: &str| -> Option<String> {
            let k = format!(" {key}=\"");
            let p = tag.find(&k)? + k.len();
            Some(xml_unescape(&tag[p..p + tag[p..].find('"')?]))
        };
        let name = attr("Name").unwrap_or_default();
        let components: usize = attr("NumberOfComponents")
            .and_then(|c| c.parse().ok())
            .unwrap_or(1);
        let values: Vec<f64> = body
            .split_whitespace()
            .map(|t| {
                t.parse::<f64>()
                    .map_err(|_| bad(&format!("bad number '{t}' in array '{name}'")))
            })
            .collect::<Result<_>>()?;
        match section {
            "Points" => {
                if components != 3 || !values.len().is_multiple_of(3) {
                    return Err(bad("points need 3 components"));
                }
                out.points = values.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
            }
            "Cells" if name == "connectivity" => {
                if values
                    .iter()
                    .any(|&v| !(v >= 0.0 && v.fract() == 0.0 && v < 1e15))
                {
                    return Err(bad("connectivity entries must be non-negative integers"));
                }
                conn = values.iter().map(|&v| v as usize).collect();
            }
            "Cells" if name == "types" => {
                if values.iter().any(|&v| v != 5.0) {
                    return Err(bad("only triangles (type 5) are supported"));
                }
            }
            "Cells" => {}
            "PointData" => out.point_data.push(DataArray {
                name,
                components,
                values,
            }),
            "CellData" => out.cell_data.push(DataArray {
                name,
                components,
                values,
            }),
            _ => {
                return Err(bad(
                    "DataArray outside Points, Cells, PointData or CellData",
                ))
            }
        }
        rest = &rest[body_end + "</DataArray>".len()..];
    }
    if !conn.len().is_multiple_of(3) {
        return Err(bad("connectivity is not a list of triangles"));
    }
    if let Some(&v) = conn.iter().find(|&&v| v >= out.points.len()) {
        return Err(bad(&format!(
            "connectivity names point {v} of {}",
            out.points.len()
        )));
    }
    out.triangles = conn.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
    Ok(out)
}

/// Writes a `.pvd` collection: one `(time, file)` per image, file names as given
/// (relative names are resolved by ParaView against the `.pvd`'s directory).
pub fn write_pvd(path: &Path, frames: &[(f64, PathBuf)]) -> Result<()> {
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">"
    );
    let _ = writeln!(s, "  <Collection>");
    for (t, f) in frames {
        check_finite("pvd time", &[*t])?;
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
            xml_escape(&f.to_string_lossy())
        );
    }
    let _ = writeln!(s, "  </Collection>");
    let _ = writeln!(s, "</VTKFile>");
    super::write_text(path, &s)
}

/// Writes a path (e.g. the images of an elastic band) as `dir/stem_0000.vtu`,
/// `dir/stem_0001.vtu`, … and `dir/stem.pvd`, with timestep = image index
/// unless `times` is given (one per frame). Returns the `.pvd` path. All
/// frames are validated before any file is written.
pub fn write_series(
    dir: &Path,
    stem: &str,
    frames: &[VtuWriter],
    times: Option<&[f64]>,
) -> Result<PathBuf> {
    if let Some(t) = times {
        if t.len() != frames.len() {
            return Err(DsmError::shape(format!(
                "{} times for {} frames",
                t.len(),
                frames.len()
            )));
        }
    }
    let docs: Vec<String> = frames
        .iter()
        .map(VtuWriter::to_xml)
        .collect::<Result<_>>()?;
    let mut entries = Vec::with_capacity(frames.len());
    for (k, doc) in docs.iter().enumerate() {
        let name = format!("{stem}_{k:04}.vtu");
        super::write_text(&dir.join(&name), doc)?;
        entries.push((times.map_or(k as f64, |t| t[k]), PathBuf::from(name)));
    }
    let pvd = dir.join(format!("{stem}.pvd"));
    write_pvd(&pvd, &entries)?;
    Ok(pvd)
}

/// Energy per unit rest area of every triangle, one array per term of `model`
/// (named by [`crate::Term::name`], e.g. `"bond"` = membrane, `"dihedral"` =
/// bending). Each element's energy at `x` is split equally among the triangles
/// made of its nodes (a bond: the one or two triangles containing its edge; a
/// hinge: its two triangles) and divided by each triangle's area in `rest`
/// (node-major, like `x`). Elements on no triangle are left out. Sums of
/// `density * area` over triangles reproduce the included energy.
pub fn energy_density_by_term(
    model: &Model,
    triangles: &[[usize; 3]],
    rest: &[f64],
    x: &[f64],
) -> Result<Vec<(&'static str, Vec<f64>)>> {
    model.check_coordinates("x", x)?;
    model.check_coordinates("rest", rest)?;
    let n = model.nnode();
    if let Some((t, _)) = triangles
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&v| v >= n))
    {
        return Err(DsmError::invalid(format!(
            "triangle {} names a node beyond {n}",
            t + 1
        )));
    }
    let area: Vec<f64> = triangles
        .iter()
        .map(|t| {
            let p = t.map(|v| crate::term::node(rest, v));
            0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm()
        })
        .collect();
    let mut node_tris: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (k, t) in triangles.iter().enumerate() {
        for &v in t {
            node_tris[v].push(k);
        }
    }
    let mut out = Vec::new();
    for term in model.terms() {
        let mut e = vec![0.0; triangles.len()];
        for el in 0..term.len() {
            let nodes = term.nodes(el);
            let inside = |t: &[usize; 3]| {
                let shared = t.iter().filter(|v| nodes.contains(v)).count();
                shared == nodes.len().min(3)
            };
            let owners: Vec<usize> = node_tris[nodes[0]]
                .iter()
                .chain(nodes.get(1).map_or(&[][..], |&v| &node_tris[v]))
                .copied()
                .filter(|&k| inside(&triangles[k]))
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            if owners.is_empty() {
                continue;
            }
            let share = term.energy(el, x) / owners.len() as f64;
            for k in owners {
                e[k] += share;
            }
        }
        for (v, a) in e.iter_mut().zip(&area) {
            *v = if *a > 0.0 { *v / a } else { 0.0 };
        }
        out.push((term.name(), e));
    }
    Ok(out)
}

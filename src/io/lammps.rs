//! LAMMPS data files for the legacy spring network, and a matching input script.
//!
//! The legacy energy is reproduced exactly by two standard LAMMPS styles:
//! - `bond_style harmonic`: `E = K (r - r0)^2` (no 1/2) with `K = ks = S sqrt(3)/4`;
//! - `dihedral_style fourier` with one term: `E = K [1 + cos(n phi - d)]` with
//!   `K = kb = 2 B / sqrt(3)`, `n = 1`, `d = phi0` in degrees (LAMMPS's `phi`
//!   is the legacy kernel's; `dihedral_style charmm` would need an integer `d`).
//!
//! Written: header counts, a box 5 % larger than the bounding box, `Masses`
//! (one atom type, mass 1), `Bond Coeffs # harmonic`, `Dihedral Coeffs # fourier`,
//! `Atoms # molecular` (`id mol type x y z`, molecule 1), `Bonds`, `Dihedrals`.
//! Each coefficient line carries the exact legacy value as a trailing comment
//! (`# S = …`, `# B = … phi0 = …` in radians) so that reading our own file back
//! is exact; files from elsewhere are read from the LAMMPS coefficients alone.
//!
//! The reader accepts what the writer writes and common variants: sections in
//! any order, atom styles `molecular`/`bond`/`angle` (`id mol type x y z
//! [ix iy iz]`) or `full` (`id mol type q x y z …`), atoms in any order with ids
//! `1..N`; `Masses`, `Velocities`, `Pair Coeffs` are skipped. Angles or
//! impropers, other bond/dihedral parameter counts, and Fourier terms other than
//! one with `n = 1` are errors (the legacy model has none).

use std::fmt::Write as _;

use super::{parse_f64, parse_i64};
use crate::error::{DsmError, Result};
use crate::kernels::{bond, dihedral};
use crate::network::LegacyArrays;
use crate::topology::LegacyModel;

/// Writes `model` as a LAMMPS data file (`atom_style molecular`).
pub fn to_data_string(model: &LegacyModel) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "LAMMPS data file written by dsm {}: legacy spring network (bond harmonic, dihedral fourier)\n",
        env!("CARGO_PKG_VERSION")
    );
    let a = &model.arrays;
    let _ = writeln!(s, "{} atoms", model.nnode());
    let _ = writeln!(s, "1 atom types");
    let _ = writeln!(s, "{} bonds", a.blist_rows);
    let _ = writeln!(s, "{} bond types", a.s.len());
    let _ = writeln!(s, "{} dihedrals", a.dlist_rows);
    let _ = writeln!(s, "{} dihedral types\n", a.b.len());
    let (lo, hi) = bounding_box(&model.coordinates);
    let extent = (0..3).map(|d| hi[d] - lo[d]).fold(0.0, f64::max);
    let margin = if extent > 0.0 { 0.05 * extent } else { 1.0 };
    for (d, name) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(
            s,
            "{:e} {:e} {name}lo {name}hi",
            lo[d] - margin,
            hi[d] + margin
        );
    }
    let _ = writeln!(s, "\nMasses\n\n1 1\n");
    let _ = writeln!(s, "Bond Coeffs # harmonic\n");
    for (t, (&sv, &r0)) in a.s.iter().zip(&a.r0).enumerate() {
        let _ = writeln!(
            s,
            "{} {:e} {:e} # S = {sv:e}",
            t + 1,
            bond::spring_constant(sv),
            r0
        );
    }
    let _ = writeln!(s, "\nDihedral Coeffs # fourier\n");
    for (t, (&b, &p)) in a.b.iter().zip(&a.phi0).enumerate() {
        let _ = writeln!(
            s,
            "{} 1 {:e} 1 {:e} # B = {b:e} phi0 = {p:e}",
            t + 1,
            dihedral::bending_constant(b),
            p.to_degrees()
        );
    }
    let _ = writeln!(s, "\nAtoms # molecular\n");
    for (i, p) in model.coordinates.chunks(3).enumerate() {
        let _ = writeln!(s, "{} 1 1 {:e} {:e} {:e}", i + 1, p[0], p[1], p[2]);
    }
    if a.blist_rows > 0 {
        let _ = writeln!(s, "\nBonds\n");
        for (k, r) in model.bond_rows().enumerate() {
            let _ = writeln!(s, "{} {} {} {}", k + 1, r[2], r[0], r[1]);
        }
    }
    if a.dlist_rows > 0 {
        let _ = writeln!(s, "\nDihedrals\n");
        for (k, r) in model.dihedral_rows().enumerate() {
            let _ = writeln!(s, "{} {} {} {} {} {}", k + 1, r[4], r[0], r[1], r[2], r[3]);
        }
    }
    s
}

/// Lower and upper corners of the points in `x` (node-major; zeros when empty).
pub fn bounding_box(x: &[f64]) -> ([f64; 3], [f64; 3]) {
    if x.is_empty() {
        return ([0.0; 3], [0.0; 3]);
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in x.chunks(3) {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

/// A LAMMPS input script that reads `data_file` and evaluates the legacy energy
/// (`run 0`); `pe` is the legacy `E`, `-grad E` the per-atom forces.
pub fn input_script(data_file: &str) -> String {
    input_script_with_groups(data_file, &[])
}

/// [`input_script`] plus one `group NAME id …` per node set (0-based ids in
/// `node_sets`, written 1-based), ready for e.g. `fix 1 NAME setforce 0 0 0`.
pub fn input_script_with_groups(data_file: &str, node_sets: &[(String, Vec<usize>)]) -> String {
    let mut s = script_body(data_file);
    for (name, ids) in node_sets {
        let safe: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let list: Vec<String> = ids.iter().map(|i| (i + 1).to_string()).collect();
        let _ = writeln!(s, "group          {safe} id {}", list.join(" "));
    }
    if !node_sets.is_empty() {
        let _ = writeln!(
            s,
            "# e.g. clamp a set: fix clamp <group> setforce 0.0 0.0 0.0"
        );
    }
    s.push_str("run            0\n");
    s
}

fn script_body(data_file: &str) -> String {
    format!(
        "# dsm legacy spring network in LAMMPS: E = sum K (r - r0)^2 + sum K [1 + cos(phi - d)]\n\
         units          lj          # the data file is in the caller's units; lj does no conversion\n\
         dimension      3\n\
         boundary       m m m       # shrink-wrapped: the shell may move out of the initial box\n\
         atom_style     molecular\n\
         bond_style     harmonic\n\
         dihedral_style fourier\n\
         special_bonds  lj/coul 0.0 0.0 0.0\n\
         read_data      {data_file}\n\
         comm_modify    cutoff 4.0  # at least the longest dihedral span when run in parallel\n\
         thermo_style   custom step pe ebond edihed fnorm fmax\n\
         thermo_modify  norm no format float %23.16e\n"
    )
}

/// A section being read.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Section {
    Header,
    Skip,
    Atoms { full: bool },
    Bonds,
    Dihedrals,
    BondCoeffs,
    DihedralCoeffs,
}

/// Reads a LAMMPS data file of the legacy model; errors name the 1-based line.
pub fn from_data_str(text: &str) -> Result<LegacyModel> {
    let mut natoms = None;
    let mut counts = [None::<usize>; 4]; // bonds, bond types, dihedrals, dihedral types
    let mut atoms: Vec<Option<[f64; 3]>> = Vec::new();
    let mut bonds: Vec<Option<[i32; 3]>> = Vec::new();
    let mut dihedrals: Vec<Option<[i32; 5]>> = Vec::new();
    let mut bcoef: Vec<Option<(f64, f64)>> = Vec::new();
    let mut dcoef: Vec<Option<(f64, f64)>> = Vec::new();
    let mut section = Section::Header;
    let nlines = text.lines().count();
    for (k, raw) in text.lines().enumerate().skip(1) {
        let line = k + 1;
        let (body, comment) = match raw.split_once('#') {
            Some((b, c)) => (b.trim(), c.trim()),
            None => (raw.trim(), ""),
        };
        if body.is_empty() {
            continue;
        }
        let f: Vec<&str> = body.split_whitespace().collect();
        if let Some(next) = section_header(body, comment, line, section)? {
            if next != Section::Skip && next != Section::Header {
                check_header(natoms, line)?;
                let n = natoms.unwrap_or(0);
                atoms.resize(n, None);
                bonds.resize(counts[0].unwrap_or(0), None);
                bcoef.resize(counts[1].unwrap_or(0), None);
                dihedrals.resize(counts[2].unwrap_or(0), None);
                dcoef.resize(counts[3].unwrap_or(0), None);
            }
            section = next;
            continue;
        }
        match section {
            Section::Header => header_line(&f, line, nlines, &mut natoms, &mut counts)?,
            Section::Skip => {}
            Section::Atoms { full } => {
                let (want, off) = if full { (7, 4) } else { (6, 3) };
                if f.len() != want && f.len() != want + 3 {
                    return Err(DsmError::invalid(format!(
                        "line {line}: an Atoms line needs {want} (or {}) fields, found {}",
                        want + 3,
                        f.len()
                    )));
                }
                let id = slot(f[0], line, "atom", atoms.len())?;
                let mut p = [0.0; 3];
                for d in 0..3 {
                    p[d] = parse_f64(f[off + d], line, "coordinate")?;
                }
                put(&mut atoms[id], p, line, "atom", id)?;
            }
            Section::Bonds => {
                let row = id_row::<4>(&f, line, "Bonds", "id type atom1 atom2")?;
                let id = slot(f[0], line, "bond", bonds.len())?;
                put(&mut bonds[id], [row[2], row[3], row[1]], line, "bond", id)?;
            }
            Section::Dihedrals => {
                let row = id_row::<6>(&f, line, "Dihedrals", "id type atom1 atom2 atom3 atom4")?;
                let id = slot(f[0], line, "dihedral", dihedrals.len())?;
                let v = [row[2], row[3], row[4], row[5], row[1]];
                put(&mut dihedrals[id], v, line, "dihedral", id)?;
            }
            Section::BondCoeffs => {
                if f.len() != 3 {
                    return Err(DsmError::invalid(format!(
                        "line {line}: bond_style harmonic coefficients are 'type K r0', found {} fields",
                        f.len()
                    )));
                }
                let t = slot(f[0], line, "bond type", bcoef.len())?;
                let k = parse_f64(f[1], line, "K")?;
                let r0 = parse_f64(f[2], line, "r0")?;
                let s = tagged(comment, "S", line)?.unwrap_or(k * 4.0 / 3f64.sqrt());
                put(&mut bcoef[t], (s, r0), line, "bond type", t)?;
            }
            Section::DihedralCoeffs => {
                if f.len() < 2 {
                    return Err(DsmError::invalid(format!(
                        "line {line}: dihedral_style fourier coefficients are 'type m K1 n1 d1 …'"
                    )));
                }
                let t = slot(f[0], line, "dihedral type", dcoef.len())?;
                let m = parse_i64(f[1], line, "m")?;
                if m != 1 || f.len() != 5 {
                    return Err(DsmError::invalid(format!(
                        "line {line}: the legacy model needs one Fourier term 'type 1 K 1 d' (found m = {m}, {} fields)",
                        f.len()
                    )));
                }
                let k = parse_f64(f[2], line, "K")?;
                let n = parse_i64(f[3], line, "n")?;
                if n != 1 {
                    return Err(DsmError::invalid(format!(
                        "line {line}: multiplicity n = {n}; the legacy dihedral has n = 1"
                    )));
                }
                let d = parse_f64(f[4], line, "d")?;
                let b = tagged(comment, "B", line)?.unwrap_or(k * 3f64.sqrt() / 2.0);
                let p = tagged(comment, "phi0", line)?.unwrap_or(d.to_radians());
                put(&mut dcoef[t], (b, p), line, "dihedral type", t)?;
            }
        }
    }
    check_header(natoms, text.lines().count())?;
    let mut coordinates = Vec::with_capacity(3 * atoms.len());
    for (k, a) in atoms.iter().enumerate() {
        coordinates.extend(a.ok_or_else(|| missing("atom", k))?);
    }
    let bcoef: Vec<(f64, f64)> = collect(bcoef, "coefficients of bond type")?;
    let dcoef: Vec<(f64, f64)> = collect(dcoef, "coefficients of dihedral type")?;
    let arrays = LegacyArrays::from_rows(
        atoms.len(),
        &collect(bonds, "bond")?,
        &collect(dihedrals, "dihedral")?,
        bcoef.iter().map(|c| c.0).collect(),
        bcoef.iter().map(|c| c.1).collect(),
        dcoef.iter().map(|c| c.0).collect(),
        dcoef.iter().map(|c| c.1).collect(),
    );
    let m = LegacyModel::new(arrays, coordinates);
    m.to_model()?;
    Ok(m)
}

fn missing(what: &str, k: usize) -> DsmError {
    DsmError::invalid(format!("{what} {} is missing", k + 1))
}

fn collect<T>(v: Vec<Option<T>>, what: &str) -> Result<Vec<T>> {
    v.into_iter()
        .enumerate()
        .map(|(k, x)| x.ok_or_else(|| missing(what, k)))
        .collect()
}

/// Recognises a section keyword line; `None` for data lines.
fn section_header(
    body: &str,
    comment: &str,
    line: usize,
    current: Section,
) -> Result<Option<Section>> {
    let style = comment.split_whitespace().next().unwrap_or("");
    let next = match body {
        "Atoms" => match style {
            "" | "molecular" | "bond" | "angle" => Section::Atoms { full: false },
            "full" => Section::Atoms { full: true },
            s => {
                return Err(DsmError::invalid(format!(
                    "line {line}: atom style '{s}' is not supported (molecular, bond, angle or full)"
                )))
            }
        },
        "Bonds" => Section::Bonds,
        "Dihedrals" => Section::Dihedrals,
        "Bond Coeffs" => {
            if !style.is_empty() && style != "harmonic" {
                return Err(DsmError::invalid(format!(
                    "line {line}: bond style '{style}' is not the legacy harmonic bond"
                )));
            }
            Section::BondCoeffs
        }
        "Dihedral Coeffs" => {
            if !style.is_empty() && style != "fourier" {
                return Err(DsmError::invalid(format!(
                    "line {line}: dihedral style '{style}' is not supported: write the legacy dihedral as fourier"
                )));
            }
            Section::DihedralCoeffs
        }
        "Masses" | "Velocities" | "Pair Coeffs" | "PairIJ Coeffs" => Section::Skip,
        "Angles" | "Impropers" | "Angle Coeffs" | "Improper Coeffs" | "BondBond Coeffs"
        | "BondAngle Coeffs" | "MiddleBondTorsion Coeffs" | "EndBondTorsion Coeffs"
        | "AngleTorsion Coeffs" | "AngleAngleTorsion Coeffs" | "BondBond13 Coeffs"
        | "AngleAngle Coeffs" | "Ellipsoids" | "Lines" | "Triangles" | "Bodies" => {
            return Err(DsmError::invalid(format!(
                "line {line}: section '{body}' is not part of the legacy model (bonds and dihedrals only)"
            )))
        }
        _ if body.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) && current != Section::Header => {
            return Err(DsmError::invalid(format!("line {line}: unknown section '{body}'")))
        }
        _ => return Ok(None),
    };
    Ok(Some(next))
}

fn header_line(
    f: &[&str],
    line: usize,
    nlines: usize,
    natoms: &mut Option<usize>,
    counts: &mut [Option<usize>; 4],
) -> Result<()> {
    let key = f[1..].join(" ");
    let target = match key.as_str() {
        "atoms" => natoms,
        "bonds" => &mut counts[0],
        "bond types" => &mut counts[1],
        "dihedrals" => &mut counts[2],
        "dihedral types" => &mut counts[3],
        "atom types" | "angles" | "angle types" | "impropers" | "improper types" => {
            let n = parse_i64(f[0], line, &key)?;
            if key == "atom types" && n < 1 || key != "atom types" && n != 0 {
                return Err(DsmError::invalid(format!(
                    "line {line}: '{n} {key}' is not supported by the legacy model"
                )));
            }
            return Ok(());
        }
        _ if f.len() == 4 && f[2].ends_with("lo") && f[3].ends_with("hi") => {
            let lo = parse_f64(f[0], line, "box lo")?;
            let hi = parse_f64(f[1], line, "box hi")?;
            if lo > hi {
                return Err(DsmError::invalid(format!("line {line}: box {lo} > {hi}")));
            }
            return Ok(());
        }
        _ if f.len() == 6 && f[3..] == ["xy", "xz", "yz"] => return Ok(()),
        _ => {
            return Err(DsmError::invalid(format!(
                "line {line}: unknown header line '{}'",
                f.join(" ")
            )))
        }
    };
    let v = parse_i64(f[0], line, &key)?;
    if v < 0 || v as usize > nlines {
        // every entry needs a line of its own, so this also bounds what we allocate
        return Err(DsmError::invalid(format!(
            "line {line}: {key} = {v} must be in 0..={nlines} (the file has {nlines} lines)"
        )));
    }
    if target.replace(v as usize).is_some() {
        return Err(DsmError::invalid(format!(
            "line {line}: '{key}' given twice"
        )));
    }
    Ok(())
}

/// The header must give the atom count; omitted bond/dihedral counts mean 0.
fn check_header(natoms: Option<usize>, line: usize) -> Result<()> {
    if natoms.is_none() {
        return Err(DsmError::invalid(format!(
            "line {line}: the header has no 'N atoms' line"
        )));
    }
    Ok(())
}

/// A 1-based id in `1..=n` as a 0-based slot.
fn slot(tok: &str, line: usize, what: &str, n: usize) -> Result<usize> {
    let v = parse_i64(tok, line, what)?;
    if v < 1 || v as usize > n {
        return Err(DsmError::invalid(format!(
            "line {line}: {what} id {v} is outside 1..{n} (the header count)"
        )));
    }
    Ok(v as usize - 1)
}

fn put<T>(slot: &mut Option<T>, v: T, line: usize, what: &str, id: usize) -> Result<()> {
    if slot.replace(v).is_some() {
        return Err(DsmError::invalid(format!(
            "line {line}: {what} {} is given twice",
            id + 1
        )));
    }
    Ok(())
}

fn id_row<const N: usize>(
    f: &[&str],
    line: usize,
    section: &str,
    layout: &str,
) -> Result<[i32; N]> {
    if f.len() != N {
        return Err(DsmError::invalid(format!(
            "line {line}: a {section} line is '{layout}', found {} fields",
            f.len()
        )));
    }
    let mut out = [0i32; N];
    for (k, t) in f.iter().enumerate() {
        let v = parse_i64(t, line, "id")?;
        out[k] = i32::try_from(v)
            .map_err(|_| DsmError::invalid(format!("line {line}: id {v} is too large")))?;
    }
    Ok(out)
}

/// The value of `name = v` in a trailing comment written by [`to_data_string`].
fn tagged(comment: &str, name: &str, line: usize) -> Result<Option<f64>> {
    let f: Vec<&str> = comment.split_whitespace().collect();
    for w in f.windows(3) {
        if w[0] == name && w[1] == "=" {
            return parse_f64(w[2], line, name).map(Some);
        }
    }
    Ok(None)
}

//! LAMMPS data files and the legacy text format: round trips, malformed input,
//! and (optionally) LAMMPS itself as an outside oracle.

use dsm::io::{lammps, legacy_text};
use dsm::mesh::spherical_cap;
use dsm::topology::{build_legacy, BuildOptions, LegacyModel};

/// A curved model with several types (rest: a spherical cap, types merged at 1e-3).
fn cap_model() -> LegacyModel {
    let mesh = spherical_cap(3, 2.0, 0.7);
    let opts = BuildOptions {
        r0_tolerance: Some(1e-3),
        phi0_tolerance: Some(1e-3),
        ..Default::default()
    };
    build_legacy(&mesh.points, &mesh.triangles, 3.5, 0.02, &opts).unwrap()
}

/// The same model with its coordinates moved off the rest shape.
fn displaced(m: &LegacyModel) -> LegacyModel {
    let mut d = m.clone();
    for (k, v) in d.coordinates.iter_mut().enumerate() {
        *v += 0.03 * (1.3 * k as f64).sin();
    }
    d
}

fn energy_gradient(m: &LegacyModel, x: &[f64]) -> (f64, Vec<f64>) {
    let model = m.to_model().unwrap();
    let mut g = vec![0.0; x.len()];
    let e = model.energy_gradient(x, &mut g).unwrap();
    (e, g)
}

#[test]
fn data_file_round_trip_is_exact() {
    let m = displaced(&cap_model());
    assert!(m.arrays.r0.len() > 1 && m.arrays.phi0.len() > 1);
    let text = lammps::to_data_string(&m);
    let back = lammps::from_data_str(&text).unwrap();
    assert_eq!(back.coordinates, m.coordinates);
    assert_eq!(back.arrays.blist, m.arrays.blist);
    assert_eq!(back.arrays.dlist, m.arrays.dlist);
    assert_eq!(
        (back.arrays.s.clone(), back.arrays.r0.clone()),
        (m.arrays.s.clone(), m.arrays.r0.clone())
    );
    assert_eq!(
        (back.arrays.b.clone(), back.arrays.phi0.clone()),
        (m.arrays.b.clone(), m.arrays.phi0.clone())
    );
    // Without our exact comments, the LAMMPS coefficients alone reproduce the
    // energy to rounding (K = S sqrt(3)/4, d in degrees).
    let stripped: String = text
        .lines()
        .map(|l| {
            if l.contains("# S =") || l.contains("# B =") {
                l.split('#').next().unwrap()
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let approx = lammps::from_data_str(&stripped).unwrap();
    let x = &m.coordinates;
    let (e0, g0) = energy_gradient(&m, x);
    let (e1, g1) = energy_gradient(&approx, x);
    assert!(e0 > 1e-3);
    assert!((e0 - e1).abs() < 1e-13 * e0, "{e0} vs {e1}");
    let gmax = g0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (a, b) in g0.iter().zip(&g1) {
        assert!((a - b).abs() < 1e-12 * gmax);
    }
}

#[test]
fn legacy_text_round_trip_is_exact() {
    let m = cap_model();
    let text = legacy_text::to_string(&m);
    let back = legacy_text::from_str(&text).unwrap();
    assert_eq!(back.triangles, m.triangles);
    assert_eq!(
        LegacyModel { flipped: 0, ..back },
        LegacyModel { flipped: 0, ..m }
    );
}

#[test]
fn writer_layout_matches_the_lammps_manual() {
    // Oracle: the LAMMPS manual's data-file layout for bond_style harmonic
    // ("type K r0") and dihedral_style fourier ("type m K1 n1 d1").
    let mesh = dsm::mesh::rectangle_equilateral(1, 1, 1.0);
    let m = build_legacy(
        &mesh.points,
        &mesh.triangles,
        4.0 / 3f64.sqrt(),
        3f64.sqrt() / 2.0,
        &BuildOptions::default(),
    )
    .unwrap();
    let text = lammps::to_data_string(&m);
    assert!(text.contains(
        "\n4 atoms\n1 atom types\n5 bonds\n5 bond types\n1 dihedrals\n1 dihedral types\n"
    ));
    assert!(
        text.contains("Bond Coeffs # harmonic\n\n1 1e0 1e0 # S ="),
        "{text}"
    );
    assert!(
        text.contains("Dihedral Coeffs # fourier\n\n1 1 1e0 1 0e0 # B ="),
        "{text}"
    );
    assert!(text.contains("Atoms # molecular\n\n1 1 1 0e0 0e0 0e0\n"));
    assert!(text.contains("Dihedrals\n\n1 1 "));
    let script = lammps::input_script("shell.data");
    for k in [
        "bond_style     harmonic",
        "dihedral_style fourier",
        "read_data      shell.data",
        "atom_style     molecular",
    ] {
        assert!(script.contains(k), "{k}");
    }
}

/// Replaces the first row after `header` by `f(fields of that row)`.
fn edit_first_row(text: &str, header: &str, f: impl Fn(Vec<&str>) -> String) -> String {
    let pos = text.find(header).unwrap() + header.len();
    let end = pos + text[pos..].find('\n').unwrap();
    let row = f(text[pos..end]
        .split('#')
        .next()
        .unwrap()
        .split_whitespace()
        .collect());
    format!("{}{}{}", &text[..pos], row, &text[end..])
}

#[test]
fn malformed_data_files_give_line_numbers() {
    let m = cap_model();
    let n = m.nnode(); // 37
    let good = lammps::to_data_string(&m);
    let atoms = format!("{n} atoms");
    let cases: Vec<(String, &str)> = vec![
        (
            good.replacen(&atoms, "37 atomz", 1),
            "line 3: unknown header line '37 atomz'",
        ),
        (
            good.replacen("Atoms # molecular", "Atoms # charge", 1),
            "atom style 'charge' is not supported",
        ),
        (
            good.replacen("Dihedral Coeffs # fourier", "Dihedral Coeffs # charmm", 1),
            "dihedral style 'charmm' is not supported",
        ),
        (good.replacen("\n1 1 1 ", "\n1 1 1 x", 1), "bad number 'x"),
        (
            good.replacen("\n2 1 1 ", "\n1 1 1 ", 1),
            "atom 1 is given twice",
        ),
        (
            good.replacen("\n2 1 1 ", "\n99 1 1 ", 1),
            "atom id 99 is outside 1..37",
        ),
        (good.replacen(&atoms, "38 atoms", 1), "atom 38 is missing"),
        (
            good.replacen("Bonds\n\n1 ", "Bonds\n\n1 1 ", 1),
            "a Bonds line is 'id type atom1 atom2', found 5 fields",
        ),
        (
            good.replacen("Masses", "Angles", 1),
            "section 'Angles' is not part of the legacy model",
        ),
        (
            good.replacen("Masses", "Foo Bar", 1),
            "unknown header line 'Foo Bar'",
        ),
        (
            good.replacen("\nBonds\n", "\nBondz\n", 1),
            "unknown section 'Bondz'",
        ),
        (
            good.replacen("0 atom types", "", 1)
                .replacen("1 atom types", "3 angles", 1),
            "'3 angles' is not supported",
        ),
        (
            "LAMMPS\n\nAtoms\n\n1 1 1 0 0 0\n".to_string(),
            "line 3: the header has no 'N atoms' line",
        ),
    ];
    for (text, want) in &cases {
        let msg = lammps::from_data_str(text).unwrap_err().message;
        assert!(msg.contains(want), "got {msg:?}, want {want:?}");
    }
    // a dihedral that names a type beyond the coefficients: caught by init's validation
    let bad = edit_first_row(&good, "Dihedrals\n\n", |f| {
        format!("{} 9999 {}", f[0], f[2..].join(" "))
    });
    let msg = lammps::from_data_str(&bad).unwrap_err().message;
    assert!(msg.contains("dlist(1,5) = 9999 is not a type"), "{msg}");
    // a Fourier term with n = 2
    let two = edit_first_row(&good, "Dihedral Coeffs # fourier\n\n", |f| {
        format!("{} 1 {} 2 {}", f[0], f[2], f[4])
    });
    assert!(lammps::from_data_str(&two)
        .unwrap_err()
        .message
        .contains("multiplicity n = 2"));
    // two Fourier terms
    let m2 = edit_first_row(&good, "Dihedral Coeffs # fourier\n\n", |f| {
        format!("{} 2 {} 1 {} 1.0 1 0.0", f[0], f[2], f[4])
    });
    assert!(lammps::from_data_str(&m2)
        .unwrap_err()
        .message
        .contains("one Fourier term"));
}

#[test]
fn malformed_legacy_text_gives_line_numbers() {
    let m = cap_model();
    assert_eq!((m.nnode(), m.triangles.len()), (37, 54));
    let good = legacy_text::to_string(&m);
    let cases: Vec<(String, &str)> = vec![
        (
            "nnode 3\n".to_string(),
            "line 1: not a dsm legacy model file",
        ),
        (
            good.replacen("nnode 37", "nnode -1", 1),
            "line 3: nnode = -1 must be in 0..=1e8",
        ),
        (
            good.replacen("bonds ", "bondz ", 1),
            "expected a section header",
        ),
        (
            good.replacen("dihedrals ", "coordinates\n#\ndihedrals ", 1),
            "section 'coordinates' appears twice",
        ),
        (
            good.replace("triangles 54", "triangles 55"),
            "the file ends in section 'triangles'",
        ),
        (
            good.replacen("\n1 2 ", "\n1 2 3 ", 1),
            "row needs 3 fields, found 4",
        ),
        (
            good.replacen("\n1 2 ", "\n1 999 ", 1),
            "blist(1,2) = 999 is outside 1..nnode = 37",
        ),
        (
            {
                // the first triangle row becomes "1 1 2" (issue 15)
                let at = good.find("triangles 54\n").unwrap() + "triangles 54\n".len();
                let end = at + good[at..].find('\n').unwrap();
                format!("{}1 1 2{}", &good[..at], &good[end..])
            },
            "triangle (1, 1, 2) repeats a node",
        ),
    ];
    for (text, want) in &cases {
        let msg = legacy_text::from_str(text).unwrap_err().message;
        assert!(msg.contains(want), "got {msg:?}, want {want:?}");
    }
}

/// Outside oracle: LAMMPS (bond harmonic + dihedral fourier) on the written
/// file reproduces dsm's energy and forces to 1e-12. Runs only when
/// `DSM_LAMMPS_PYTHON` names a Python with the `lammps` module.
#[test]
fn lammps_reproduces_energy_and_forces_when_available() {
    let Ok(python) = std::env::var("DSM_LAMMPS_PYTHON") else {
        eprintln!("skipped: set DSM_LAMMPS_PYTHON to a Python with the lammps module");
        return;
    };
    let m = displaced(&cap_model());
    let dir = std::env::temp_dir().join(format!("dsm_lammps_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = dir.join("shell.data");
    let input = dir.join("in.shell");
    std::fs::write(&data, lammps::to_data_string(&m)).unwrap();
    std::fs::write(&input, lammps::input_script(data.to_str().unwrap())).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/lammps_compare.py");
    let out = std::process::Command::new(python)
        .arg(script)
        .arg(&input)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let pe: f64 = lines.next().unwrap().trim().parse().unwrap();
    let (e, g) = energy_gradient(&m, &m.coordinates);
    eprintln!("LAMMPS pe = {pe:.17e}, dsm E = {e:.17e}");
    assert!((pe - e).abs() <= 1e-12 * e.abs().max(1.0), "{pe} vs {e}");
    let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut worst = 0.0f64;
    for (i, l) in lines.enumerate() {
        let f: Vec<f64> = l
            .split_whitespace()
            .skip(1)
            .map(|t| t.parse().unwrap())
            .collect();
        for d in 0..3 {
            worst = worst.max((f[d] + g[3 * i + d]).abs() / gmax);
        }
    }
    eprintln!("max |F_lammps + grad E_dsm| / max|grad E| = {worst:.3e}");
    assert!(worst <= 1e-12);
}

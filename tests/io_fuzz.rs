//! Bounded fuzzing of the readers (proptest, fixed case counts): whatever the
//! input, they return `Ok` or `Err` — never panic or hang — and what they
//! accept is internally consistent. Inputs: token soups of each format's
//! vocabulary, random edits of the fixtures, and arbitrary characters.
//! Regression cases found this way live in `tests/data/fuzz/` and are replayed
//! by `regression_cases_do_not_panic`.

use dsm::io::abaqus::{parse_inp, InpOptions};
use dsm::io::{lammps, legacy_text, vtk};
use dsm::topology::{build_legacy, BuildOptions};
use proptest::prelude::*;

const INP_TOKENS: &[&str] = &[
    "*Node",
    "*NODE, nset=N",
    "*Element, type=S3",
    "*element, TYPE=s3r, elset=E",
    "*Element, type=S4",
    "*Nset, nset=A",
    "*Nset, nset=A, generate",
    "*Elset, elset=E, generate",
    "*Heading",
    "*Foo",
    "**",
    "*",
    "\n",
    "\n",
    "\n",
    ",",
    ", ",
    " ",
    "1",
    "2",
    "3",
    "4",
    "0",
    "-1",
    "99999999999999999999",
    "1.5",
    "1e400",
    "nan",
    "inf",
    "1.D0",
    "A",
    "e",
    "...",
    "=",
    "\"",
];

const DATA_TOKENS: &[&str] = &[
    "LAMMPS\n",
    "\n",
    "\n",
    " ",
    "atoms",
    "bonds",
    "dihedrals",
    "bond types",
    "dihedral types",
    "atom types",
    "xlo xhi",
    "Masses",
    "Atoms # molecular",
    "Atoms # full",
    "Bonds",
    "Dihedrals",
    "Bond Coeffs # harmonic",
    "Dihedral Coeffs # fourier",
    "Angles",
    "#",
    "S =",
    "B =",
    "phi0 =",
    "1",
    "2",
    "3",
    "4",
    "0",
    "-1",
    "0.5",
    "1e300",
    "nan",
    "4294967297",
];

const TEXT_TOKENS: &[&str] = &[
    "# dsm legacy model 1\n",
    "\n",
    "\n",
    " ",
    "nnode",
    "coordinates",
    "bond_types",
    "dihedral_types",
    "bonds",
    "dihedrals",
    "triangles",
    "nset",
    "L",
    "#",
    "1",
    "2",
    "3",
    "4",
    "0",
    "-1",
    "0.5",
    "1e999",
    "100000001",
];

fn soup(tokens: &'static [&'static str], max: usize) -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(tokens), 0..max).prop_map(|v| v.concat())
}

/// Random line-level and byte-level edits of `base`.
fn mutated(base: String) -> impl Strategy<Value = String> {
    let n = base.len().max(1);
    prop::collection::vec((0..n, 0..n, 0u8..4, any::<char>()), 1..6).prop_map(move |edits| {
        let mut s: Vec<char> = base.chars().collect();
        for (a, b, kind, c) in edits {
            let len = s.len().max(1);
            let (a, b) = (a % len, b % len);
            let (lo, hi) = (a.min(b), a.max(b));
            match kind {
                0 if !s.is_empty() => {
                    s.drain(lo..hi.min(s.len()));
                }
                1 => s.insert(lo.min(s.len()), c),
                2 => {
                    let piece: Vec<char> = s[lo..hi.min(s.len())].to_vec();
                    let at = hi.min(s.len());
                    s.splice(at..at, piece);
                }
                _ => {
                    if lo < s.len() {
                        s[lo] = c;
                    }
                }
            }
        }
        s.into_iter().collect()
    })
}

fn fixture(name: &str) -> String {
    std::fs::read_to_string(format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn check_inp(text: &str) {
    for allow in [false, true] {
        if let Ok(m) = parse_inp(
            text,
            InpOptions {
                allow_unknown_keywords: allow,
            },
        ) {
            let n = m.points.len();
            assert!(m.triangles.iter().flatten().all(|&v| v < n));
            assert!(m.nsets.values().flatten().all(|&v| v < n));
            assert!(m.elsets.values().flatten().all(|&v| v < m.triangles.len()));
            let _ = build_legacy(&m.points, &m.triangles, 1.0, 1.0, &BuildOptions::default());
        }
    }
}

fn check_data(text: &str) {
    if let Ok(m) = lammps::from_data_str(text) {
        assert!(m.to_model().is_ok());
        let again = lammps::from_data_str(&lammps::to_data_string(&m)).unwrap();
        assert_eq!(again.blist, m.blist);
    }
}

fn check_text(text: &str) {
    if let Ok(m) = legacy_text::from_str(text) {
        assert!(m.to_model().is_ok());
        assert_eq!(
            legacy_text::from_str(&legacy_text::to_string(&m)).unwrap(),
            m
        );
    }
}

fn check_vtu(text: &str) {
    if let Ok(v) = vtk::read_vtu(text) {
        assert!(v.triangles.iter().flatten().all(|&i| i < v.points.len()));
    }
}

/// Cases per property: 400 by default (the suite stays fast); set
/// `DSM_FUZZ_CASES` for a longer campaign by hand.
fn fuzz_cases() -> u32 {
    std::env::var("DSM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400)
}

fn sample_model() -> dsm::topology::LegacyModel {
    let mesh = dsm::mesh::rectangle_equilateral(2, 2, 1.0);
    build_legacy(
        &mesh.points,
        &mesh.triangles,
        1.0,
        0.1,
        &BuildOptions::default(),
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: fuzz_cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn inp_token_soup(s in soup(INP_TOKENS, 80)) { check_inp(&s); }

    #[test]
    fn inp_mutations(s in mutated(fixture("plate.inp"))) { check_inp(&s); }

    #[test]
    fn data_token_soup(s in soup(DATA_TOKENS, 80)) { check_data(&s); }

    #[test]
    fn data_mutations(s in mutated(lammps::to_data_string(&sample_model()))) { check_data(&s); }

    #[test]
    fn text_token_soup(s in soup(TEXT_TOKENS, 80)) { check_text(&s); }

    #[test]
    fn text_mutations(s in mutated(legacy_text::to_string(&sample_model()))) { check_text(&s); }

    #[test]
    fn vtu_mutations(s in mutated(vtk::VtuWriter::new(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]]).cell_scalar("e", &[1.0]).to_xml().unwrap())) {
        check_vtu(&s);
    }

    #[test]
    fn arbitrary_characters(v in prop::collection::vec(any::<char>(), 0..200)) {
        let s: String = v.into_iter().collect();
        check_inp(&s);
        check_data(&s);
        check_text(&s);
        check_vtu(&s);
    }
}

#[test]
fn regression_cases_do_not_panic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
        match path.extension().and_then(|e| e.to_str()) {
            Some("inp") => check_inp(&text),
            Some("data") => check_data(&text),
            Some("txt") => check_text(&text),
            Some("vtu") => check_vtu(&text),
            _ => continue,
        }
        n += 1;
    }
    assert!(n > 0, "no regression cases in {}", dir.display());
}

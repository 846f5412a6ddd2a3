//! The `dsm` CLI on hostile or careless `.inp` files (issue 15, items 5–8), each
//! run under a 4 GB address-space cap (`ulimit -v`) and a 60 s time limit
//! (`timeout`): the exit must be clean (status 0 with the right report, or 1
//! with the exact message), never an abort, a kill or a hang.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// Runs `dsm ARGS` under `ulimit -v 4000000` (KiB) and `timeout 60`.
fn dsm_capped(args: &[&str]) -> (Output, Duration) {
    let t = Instant::now();
    let o = Command::new("sh")
        .arg("-c")
        .arg(r#"ulimit -v 4000000 && exec timeout 60 "$@""#)
        .arg("sh")
        .arg(env!("CARGO_BIN_EXE_dsm"))
        .args(args)
        .output()
        .unwrap();
    (o, t.elapsed())
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_cli_limits_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn write(name: &str, text: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Asserts exit status 1 and exactly `dsm: error: PATH: MESSAGE` on stderr.
fn assert_error(o: &Output, path: &Path, message: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err, format!("dsm: error: {}: {message}\n", path.display()));
}

const TRIANGLE: &str = "*Node\n1, 0, 0\n2, 1, 0\n3, 0, 1\n*Element, type=S3\n1, 1, 2, 3\n";

/// Item 5: a set that includes itself on every line used to double per line
/// (4 GB in 17 s from 182 bytes). Sets are deduplicated as they are read, so
/// it is the two-member set it means.
#[test]
fn self_including_sets_stay_small() {
    let mut text = format!("{TRIANGLE}*Nset, nset=A\n1, 2\n*Elset, elset=E\n1\n");
    for _ in 0..40 {
        text.push_str("*Nset, nset=A\nA, A\n*Elset, elset=E\nE, E\n");
    }
    let f = write("self.inp", &text);
    let (o, took) = dsm_capped(&["info", s(&f)]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("nset        A: 2 members\n"), "{out}");
    assert!(out.contains("elset       E: 1 members\n"), "{out}");
    assert!(took < Duration::from_secs(10), "{took:?}");
}

/// Item 5: 60 `generate` lines of 10^7 labels (806 bytes) on a 3-node mesh:
/// the first label that is not a node stops the read.
#[test]
fn huge_generate_ranges_are_rejected_at_the_first_undefined_label() {
    let mut text = format!("{TRIANGLE}*Nset, nset=G, generate\n");
    for _ in 0..60 {
        text.push_str("1, 10000000\n");
    }
    let f = write("generate.inp", &text);
    let (o, took) = dsm_capped(&["info", s(&f)]);
    assert_error(
        &o,
        &f,
        "line 8: node set G names node 4, which is not defined",
    );
    assert!(took < Duration::from_secs(10), "{took:?}");
}

/// Item 5: set lines that together list more members than the budget
/// (`SET_MEMBERS_PER_ENTITY` per node and element, plus `SET_MEMBER_ALLOWANCE`)
/// are rejected on the line that crosses it. 3 nodes + 1 element: budget
/// 16 * 4 + 1e6; set A has 3 members, each line "A" lists 3 more.
#[test]
fn too_many_set_members_are_rejected_with_the_line() {
    use dsm::io::abaqus::{SET_MEMBERS_PER_ENTITY, SET_MEMBER_ALLOWANCE};
    let budget = SET_MEMBERS_PER_ENTITY * 4 + SET_MEMBER_ALLOWANCE;
    let mut text = format!("{TRIANGLE}*Nset, nset=A\n1, 2, 3\n");
    let lines = budget / 3 + 1;
    for _ in 0..lines {
        text.push_str("A\n");
    }
    // line 8 holds "1, 2, 3" (3 members); line 8 + k brings the count to 3 + 3k
    let k = (budget - 3) / 3 + 1;
    let f = write("budget.inp", &text);
    let (o, _) = dsm_capped(&["info", s(&f)]);
    assert_error(
        &o,
        &f,
        &format!(
            "line {}: set A: the sets of this file list more than {budget} members \
             ({SET_MEMBERS_PER_ENTITY} per node and element defined + {SET_MEMBER_ALLOWANCE}); \
             does a set include itself?",
            8 + k
        ),
    );
}

/// Item 6: finite coordinates of 1e308 overflow the edge lengths: an error,
/// and nothing with NaN or inf is printed.
#[test]
fn overflowing_geometry_is_an_error_not_nan() {
    let f = write(
        "huge.inp",
        "*Node\n1, 0, 0\n2, 1e308, 0\n3, 0, 1e308\n*Element, type=S3\n1, 1, 2, 3\n",
    );
    let (o, _) = dsm_capped(&["info", s(&f)]);
    assert_error(
        &o,
        &f,
        "edge lengths or triangle areas overflow: the coordinates are too large to measure in \
         double precision (rescale the mesh)",
    );
    let out = String::from_utf8_lossy(&o.stdout).to_lowercase();
    assert!(!out.contains("nan") && !out.contains("inf"), "{out}");
}

/// Item 7: a NaN or negative --degenerate-tol is rejected (a NaN used to turn
/// the degenerate check off), and no model is written.
#[test]
fn non_finite_or_negative_degenerate_tolerance_is_rejected() {
    let f = write(
        "two.inp",
        &format!("{TRIANGLE}*Node\n4, 1, 1\n*Element, type=S3\n2, 2, 4, 3\n"),
    );
    let model = tmp("never.txt");
    for (tol, shown) in [("nan", "NaN"), ("-1", "-1"), ("inf", "inf")] {
        let opt = format!("--degenerate-tol={tol}");
        let (o, _) = dsm_capped(&[
            "topology",
            s(&f),
            "--E",
            "1",
            "--nu",
            "0.3",
            "--t",
            "1",
            &opt,
            "-o",
            s(&model),
        ]);
        assert_error(
            &o,
            &f,
            &format!("degenerate tolerance = {shown} must be finite and non-negative"),
        );
    }
    assert!(!model.exists());
}

/// Item 8 (and issue 10 item 6): a file without nodes or without triangles is
/// rejected by every command that reads it, saying what is missing; no model
/// with 0 nodes is written.
#[test]
fn files_without_nodes_or_elements_are_rejected() {
    let no_nodes =
        "the file defines no nodes: a *Node section with 'label, x, y[, z]' lines is missing";
    let no_tris = "the file defines no triangles: an *Element, type=S3 (or S3R, STRI3) section \
                   with 'label, n1, n2, n3' lines is missing";
    let model = tmp("empty_model.txt");
    let vtu = tmp("empty.vtu");
    for (name, text, want) in [
        ("empty.inp", "", no_nodes),
        ("heading.inp", "*Heading\n** only a comment\n", no_nodes),
        ("nodes.inp", "*Node\n1, 0, 0\n2, 1, 0\n", no_tris),
        ("elements.inp", "*Element, type=S3\n", no_nodes),
    ] {
        let f = write(name, text);
        let topo = [
            "topology",
            s(&f),
            "--E",
            "1",
            "--nu",
            "0.3",
            "--t",
            "1",
            "-o",
            s(&model),
        ];
        for args in [
            &["info", s(&f)][..],
            &topo[..],
            &["vtk", s(&f), "-o", s(&vtu)][..],
        ] {
            let (o, _) = dsm_capped(args);
            assert_error(&o, &f, want);
        }
    }
    assert!(!model.exists() && !vtu.exists());
}

//! ABAQUS `.inp` reader on hand-written files, the thesis's sample (§2.4.4)
//! and malformed input. Expected values are read off the fixtures by hand.

use dsm::io::abaqus::{parse_inp, read_inp, InpOptions};
use std::path::Path;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn parse_err(text: &str) -> String {
    let e = parse_inp(text, InpOptions::default()).unwrap_err();
    e.message
}

#[test]
fn plate_fixture_with_sets_continuations_and_ignored_keywords() {
    let m = read_inp(&data("plate.inp"), InpOptions::default()).unwrap();
    assert_eq!(m.node_labels, vec![1, 2, 3, 4, 5, 6]);
    assert_eq!(m.points[4], [1.0, 1.0, 0.0]); // "1.0E+00,1.D0,0."
    assert_eq!(m.points[5], [2.0, 1.0, 0.25]);
    assert_eq!(m.element_labels, vec![1, 2, 3, 4]);
    assert_eq!(
        m.triangles,
        vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]]
    );
    assert_eq!(m.nset("left").unwrap(), &[0, 3]);
    assert_eq!(m.nset("Bottom").unwrap(), &[0, 1, 2]);
    assert_eq!(m.nset("CORNERS").unwrap(), &[0, 2, 3, 5]);
    assert_eq!(m.nset("edges").unwrap(), &[0, 1, 2, 3]);
    assert_eq!(m.nset("allnodes").unwrap().len(), 6);
    assert_eq!(m.elset("shell").unwrap(), &[0, 1, 2, 3]);
    assert_eq!(m.elset("right").unwrap(), &[2, 3]);
    // the mesh is a valid consistently oriented shell for the builder
    let tri = m.to_trimesh();
    let legacy =
        dsm::topology::build_legacy(&tri.points, &tri.triangles, 1.0, 1.0, &Default::default())
            .unwrap();
    assert_eq!(legacy.arrays.blist_rows, 9);
    assert_eq!(legacy.arrays.dlist_rows, 3);
}

#[test]
fn thesis_sample_reads_its_nodes_and_reports_the_missing_ones() {
    // The sample as printed: "..." marks omitted lines, which is not ABAQUS syntax.
    let e = read_inp(&data("thesis_sample_verbatim.inp"), InpOptions::default()).unwrap_err();
    assert!(
        e.message
            .ends_with("line 1: data line '...' before any keyword"),
        "{}",
        e.message
    );
    // With the omissions as comments, the nodes are read, and the elements name
    // nodes (6904, …) that the excerpt does not contain.
    let text = std::fs::read_to_string(data("thesis_sample.inp")).unwrap();
    let msg = parse_err(&text);
    assert_eq!(
        msg,
        "line 8: element 1 references node 6904, which is not defined"
    );
    // the nodes alone are not a mesh (issue 15 item 8)
    let nodes_only = &text[..text.find("*Element").unwrap()];
    assert_eq!(
        parse_err(nodes_only),
        "the file defines no triangles: an *Element, type=S3 (or S3R, STRI3) section \
         with 'label, n1, n2, n3' lines is missing"
    );
    // completing the excerpt with a triangle of its three nodes gives a mesh
    let closed = format!("{nodes_only}*Element, type=S3\n1, 1, 2, 3\n");
    let m = parse_inp(&closed, InpOptions::default()).unwrap();
    assert_eq!(
        m.points,
        vec![
            [749.317322, 31.9929314, 0.0],
            [749.136047, 35.9891472, 0.0],
            [748.933411, 39.9843369, 0.0],
        ]
    );
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
}

#[test]
fn malformed_files_give_line_numbers() {
    let head = "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n";
    let cases: &[(&str, &str)] = &[
        (
            "*Node\n1, 0, zero, 0\n",
            "line 2: bad number 'zero' (node coordinate)",
        ),
        (
            "*Node\n1, 0, 1e999, 0\n",
            "line 2: node coordinate '1e999' is not finite",
        ),
        (
            "*Node\n1, 0, nan, 0\n",
            "line 2: node coordinate 'nan' is not finite",
        ),
        (
            "*Node\n1.5, 0, 0, 0\n",
            "line 2: bad integer '1.5' (node label)",
        ),
        (
            "*Node\n1, 0\n",
            "line 2: a *Node line needs 'label, x, y[, z]', found 2 fields",
        ),
        (
            "*Node\n1, 0, 0, 0\n1, 1, 0, 0\n",
            "line 3: node 1 is already defined on line 2",
        ),
        ("*Node\n1, 0,, 0\n", "line 2: empty field 3"),
        (
            "1, 0, 0, 0\n",
            "line 1: data line '1, 0, 0, 0' before any keyword",
        ),
        ("*Nodes\n1, 0, 0, 0\n", "line 1: unknown keyword *NODES"),
        ("*\n", "line 1: empty keyword"),
        (
            "*Element, type=S4R\n1, 1, 2, 3, 4\n",
            "line 1: element type S4R is not supported",
        ),
        (
            "*Element\n1, 1, 2, 3\n",
            "line 1: *Element needs type=S3, S3R or STRI3",
        ),
        (
            "*Element, type=S3, elset=\n",
            "line 1: *ELEMENT parameter ELSET needs a value",
        ),
        ("*Nset\n1\n", "line 1: *Nset needs nset=NAME"),
    ];
    for (text, want) in cases {
        let msg = parse_err(text);
        assert!(
            msg.starts_with(want),
            "{text:?}: got {msg:?}, want {want:?}"
        );
    }
    let with_head: &[(&str, &str)] = &[
        (
            "*Element, type=S3\n1, 1, 2, 4\n",
            "line 6: element 1 references node 4, which is not defined",
        ),
        (
            "*Element, type=S3\n1, 1, 2\n",
            "line 6: a 3-node element line needs 'label, n1, n2, n3', found 3 fields",
        ),
        (
            "*Element, type=S3\n1, 1, 2, 3\n1, 3, 2, 1\n",
            "line 7: element 1 is already defined on line 6",
        ),
        (
            "*Nset, nset=A\n1, 9\n",
            "line 6: node set A names node 9, which is not defined",
        ),
        (
            "*Nset, nset=A\n1, top\n",
            "line 6: set A: 'top' is neither a label nor an earlier set",
        ),
        (
            "*Nset, nset=A, generate\n3, 1\n",
            "line 6: set A: generate 3, 1, 1 needs first <= last",
        ),
        (
            "*Nset, nset=A, generate\n1, 3, 0\n",
            "line 6: set A: generate 1, 3, 0 needs",
        ),
        (
            "*Nset, nset=A, generate\n1, 3, 1, 4\n",
            "line 6: set A with generate needs 'first, last[, step]'",
        ),
        (
            "*Element, type=S3\n1, 1, 2, 3\n*Elset, elset=E\n7\n",
            "line 8: element set E names element 7, which is not defined",
        ),
    ];
    for (tail, want) in with_head {
        let msg = parse_err(&format!("{head}{tail}"));
        assert!(
            msg.starts_with(want),
            "{tail:?}: got {msg:?}, want {want:?}"
        );
    }
    // unknown keywords can be skipped on request
    let text =
        format!("{head}*Frobnicate, x=1\nwhatever, data\n*Element, type=STRI3\n1, 1, 2, 3\n");
    assert!(parse_inp(&text, InpOptions::default()).is_err());
    let ok = parse_inp(
        &text,
        InpOptions {
            allow_unknown_keywords: true,
        },
    )
    .unwrap();
    assert_eq!(ok.triangles.len(), 1);
    // a missing file names its path
    let e = read_inp(Path::new("/nonexistent/mesh.inp"), InpOptions::default()).unwrap_err();
    assert!(e.message.contains("/nonexistent/mesh.inp"));
    // empty input, or elements without nodes, is not a mesh (issue 15 item 8)
    assert_eq!(
        parse_err(""),
        "the file defines no nodes: a *Node section with 'label, x, y[, z]' lines is missing"
    );
    assert_eq!(
        parse_err("*Heading\n*Element, type=S3\n"),
        "the file defines no nodes: a *Node section with 'label, x, y[, z]' lines is missing"
    );
}

/// The `dsm info` report (`dsm::io::inp_info::info_text`) of the unit square
/// split along its diagonal, every figure by hand: 5 edges (4 boundary, the
/// diagonal interior), V − E + F = 4 − 5 + 2 = 1, areas 1/2, edges 1 and √2,
/// smallest angle 45°, shape q = 4√3 (1/2) / (1 + 1 + 2) = √3/2 = 0.8660 on
/// both triangles (none above 0.9); overflowing coordinates are an error
/// naming the file, not a NaN.
#[test]
fn info_text_of_the_unit_square() {
    use dsm::io::inp_info::info_text;
    let square = "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n4, 0, 1, 0\n\
                  *Element, type=S3\n1, 1, 2, 3\n2, 1, 3, 4\n*Nset, nset=left\n1, 4\n";
    let m = parse_inp(square, InpOptions::default()).unwrap();
    let text = info_text("square.inp", &m).unwrap();
    for want in [
        "file:       square.inp\n",
        "nodes:      4\n",
        "triangles:  2\n",
        "edges:      5 (1 interior = dihedrals, 4 boundary, 0 non-manifold)\n",
        "euler char: 1 (V - E + F over the 4 nodes used by triangles)\n",
        "bbox min:   0.000000e0 0.000000e0 0.000000e0\n",
        "bbox max:   1.000000e0 1.000000e0 0.000000e0\n",
        "edge:       min 1.000000e0  max 1.414214e0",
        "area:       min 5.000000e-1  max 5.000000e-1  total 1.000000e0\n",
        "min angle:  45.000 deg",
        "quality:    worst 0.8660, mean 0.8660",
        "0.0 % of triangles have q > 0.9\n",
        "nset        LEFT: 2 members\n",
    ] {
        assert!(text.contains(want), "missing {want:?} in\n{text}");
    }
    let huge = square.replace("1, 1, 0\n4", "1e300, 1e300, 0\n4");
    let m = parse_inp(&huge, InpOptions::default()).unwrap();
    let e = info_text("huge.inp", &m).unwrap_err();
    assert!(
        e.message
            .starts_with("huge.inp: edge lengths or triangle areas overflow"),
        "{}",
        e.message
    );
}

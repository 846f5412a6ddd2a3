//! The `dsm` binary end to end: .inp -> model.txt -> LAMMPS data / VTK, and its
//! behaviour on bad input (message on stderr, exit status 1, no panic).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dsm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dsm"))
        .args(args)
        .output()
        .unwrap()
}

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_cli_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn pipeline_from_inp_to_lammps_and_vtk() {
    let model = tmp("plate.txt");
    let o = dsm(&[
        "topology",
        &data("plate.inp"),
        "--E",
        "1000",
        "--nu",
        "0.25",
        "--t",
        "0.1",
        "-o",
        s(&model),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("6 nodes, 4 triangles -> 9 bonds (9 types), 3 dihedrals (3 types)"));
    assert!(stderr(&o).contains("Poisson ratio is 1/3"));
    let legacy = dsm::io::legacy_text::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    // S = E t = 100, B = E t^3 / (12 (1 - nu^2)) = 1 / (12 * 0.9375)
    assert!(legacy.arrays.s.iter().all(|&v| (v - 100.0).abs() < 1e-12));
    assert!(legacy
        .arrays
        .b
        .iter()
        .all(|&v| (v - 1.0 / 11.25).abs() < 1e-15));
    assert_eq!(
        legacy
            .node_sets
            .iter()
            .find(|(n, _)| n == "LEFT")
            .unwrap()
            .1,
        vec![0, 3]
    );
    assert!(
        legacy
            .to_model()
            .unwrap()
            .energy(&legacy.coordinates)
            .unwrap()
            .abs()
            < 1e-14
    );

    let datafile = tmp("plate.data");
    let script = tmp("in.plate");
    let o = dsm(&[
        "lammps-data",
        s(&model),
        "-o",
        s(&datafile),
        "--script",
        s(&script),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let back =
        dsm::io::lammps::from_data_str(&std::fs::read_to_string(&datafile).unwrap()).unwrap();
    assert_eq!(
        (back.arrays.blist.clone(), back.arrays.dlist.clone()),
        (legacy.arrays.blist.clone(), legacy.arrays.dlist.clone())
    );
    assert_eq!(
        (back.arrays.r0.clone(), back.arrays.phi0.clone()),
        (legacy.arrays.r0.clone(), legacy.arrays.phi0.clone())
    );
    let sc = std::fs::read_to_string(&script).unwrap();
    assert!(sc.contains("group          LEFT id 1 4\n"), "{sc}");

    let coords = tmp("deformed.txt");
    let moved: String = legacy
        .coordinates
        .chunks(3)
        .map(|p| format!("{} {} {}\n", p[0], p[1], p[2] + 0.1 * p[0] * p[0]))
        .collect();
    std::fs::write(&coords, moved).unwrap();
    let vtu = tmp("plate.vtu");
    let o = dsm(&["vtk", s(&model), "-o", s(&vtu), "--coords", s(&coords)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = dsm::io::vtk::read_vtu(&std::fs::read_to_string(&vtu).unwrap()).unwrap();
    assert_eq!(v.triangles.len(), 4);
    let u = &v.point("displacement").unwrap().values;
    assert!((u[3 * 2 + 2] - 0.4).abs() < 1e-15); // node 3 at x = 2
    assert!(v
        .cell("bending energy density")
        .unwrap()
        .values
        .iter()
        .any(|&e| e > 0.0));
    assert!(v.cell("membrane energy density").is_some());

    let sets = tmp("sets.vtu");
    assert!(dsm(&["vtk", &data("plate.inp"), "-o", s(&sets)])
        .status
        .success());
    let v = dsm::io::vtk::read_vtu(&std::fs::read_to_string(&sets).unwrap()).unwrap();
    assert_eq!(
        v.point("nset LEFT").unwrap().values,
        vec![1.0, 0.0, 0.0, 1.0, 0.0, 0.0]
    );
}

#[test]
fn info_reports_counts_quality_and_box() {
    let o = dsm(&["info", &data("plate.inp")]);
    assert!(o.status.success());
    let out = String::from_utf8(o.stdout).unwrap();
    // hand counts for the 2 x 1 plate of 4 triangles
    for want in [
        "nodes:      6\n",
        "triangles:  4\n",
        "edges:      9 (3 interior = dihedrals, 6 boundary, 0 non-manifold)",
        "euler char: 1",
        "bbox min:   0.000000e0 0.000000e0 0.000000e0",
        "bbox max:   2.000000e0 1.000000e0 2.500000e-1",
        "edge:       min 1.000000e0",
        "nset        LEFT: 2 members",
        "elset       RIGHT: 2 members",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
}

#[test]
fn bad_input_is_a_message_and_exit_1() {
    let model = tmp("never.txt");
    let garbage = tmp("garbage.inp");
    std::fs::write(&garbage, b"*Node\n1, 0, 0, \xff\xfe\n").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["info".into(), "/nonexistent.inp".into()],
            "cannot read /nonexistent.inp",
        ),
        (vec!["info".into(), s(&garbage).into()], "cannot read"),
        (
            vec![
                "topology",
                &data("thesis_sample.inp"),
                "--E",
                "1",
                "--nu",
                "0.3",
                "--t",
                "1",
                "-o",
                s(&model),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "line 8: element 1 references node 6904, which is not defined",
        ),
        (
            vec![
                "topology",
                &data("plate.inp"),
                "--E",
                "-1",
                "--nu",
                "0.3",
                "--t",
                "1",
                "-o",
                s(&model),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "Young's modulus E = -1 must be positive",
        ),
        (
            vec![
                "lammps-data".into(),
                data("plate.inp"),
                "-o".into(),
                s(&model).into(),
            ],
            "not a dsm legacy model file",
        ),
        (
            vec![
                "vtk".into(),
                data("plate.inp"),
                "-o".into(),
                s(&model).into(),
                "--coords".into(),
                "x".into(),
            ],
            "--coords needs a legacy model",
        ),
    ];
    for (args, want) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = dsm(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.starts_with("dsm: error: ") && err.contains(want),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"));
    }
    assert!(!model.exists(), "no output on error");
    // usage errors: clap's exit status 2
    let o = dsm(&["topology", &data("plate.inp"), "-o", s(&model)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--E <E>"));
    let o = dsm(&["--help"]);
    assert!(o.status.success());
    let help = String::from_utf8(o.stdout).unwrap();
    for sub in ["info", "topology", "lammps-data", "vtk"] {
        assert!(help.contains(sub));
    }
}

/// `dsm lame-table` writes exactly the library's table
/// (`dsm::scenes::lame::report::{read_runs, table_csv}`) of the run
/// directories, and its rows carry the summaries' and `time.txt`'s values
/// (3072 KiB = 3.0 MiB).
#[test]
fn lame_table_is_the_library_table() {
    use dsm::scenes::lame::report::{read_runs, table_csv, RunFilter};
    let dir = tmp("lame_runs");
    let _ = std::fs::remove_dir_all(&dir);
    for (name, regime) in [
        ("tau3.8_t0.0306_n10", "defect-rich"),
        ("tau3.1_t0.1191_n10", "defect-free"),
    ] {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join("summary.csv"),
            format!("nodes,regime,m_min\n12,{regime},3\n"),
        )
        .unwrap();
        std::fs::write(d.join("time.txt"), "5.5 3072\n").unwrap();
    }
    let (csv, png) = (tmp("lame_table.csv"), tmp("lame_table.png"));
    let o = dsm(&[
        "lame-table",
        "--dir",
        s(&dir),
        "--csv",
        s(&csv),
        "--png",
        s(&png),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 runs -> "), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let runs = read_runs(&dir, &RunFilter::default()).unwrap();
    assert_eq!(text, table_csv(&runs));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[1].starts_with("3.1,1.0403,0.1191,0.00129,12,defect-free,10,0.96,"));
    assert!(lines[2].starts_with("3.8,50.0000,0.0306,0.076,12,defect-rich,10,0.02,"));
    assert!(lines[1].ends_with(",5.5,3.0"), "{}", lines[1]);
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `dsm --help` introduces the scenes (cap, cylinder, lame) before the mesh
/// tools, in its text and in its list of commands.
#[test]
fn help_introduces_the_scenes_first() {
    let o = dsm(&["--help"]);
    assert!(o.status.success());
    let help = String::from_utf8(o.stdout).unwrap();
    assert!(
        help.starts_with("Discrete thin-shell mechanics: the thesis's scenes"),
        "{help}"
    );
    let at = |s: &str| help.find(s).unwrap_or_else(|| panic!("no {s:?} in {help}"));
    assert!(at("dsm cap ") < at("Mesh and interop tools"));
    let commands = &help[at("Commands:")..];
    let pos = |s: &str| commands.find(&format!("\n  {s} ")).unwrap();
    for scene in ["cap", "cylinder", "lame", "lame-table", "landscape"] {
        for tool in ["info", "topology", "lammps-data", "vtk"] {
            assert!(pos(scene) < pos(tool), "{scene} after {tool}: {commands}");
        }
    }
}

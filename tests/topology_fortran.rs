//! A legacy Fortran program goes from a triangle mesh to `init`/`compev`
//! without MATLAB (tests/data/fortran/topology_init.f90), through the `dsm`
//! module's `build_topology` and through a model file written by
//! `dsm topology mesh.inp`. Compiled with gfortran against the C ABI's cdylib
//! that this `cargo test` built (`target/<profile>/deps/libdsm_capi.so`, the
//! `dsm-capi` crate's file name for what `make` installs as libdsm.so); skipped, with a
//! message, when gfortran is not installed.
//!
//! Oracles: at the rest state energy and gradient vanish (construction of the
//! builder); at a displaced state the Fortran energy and gradient equal the
//! Rust model's (an independent path: Rust builder + `Model`, no C ABI) to 1e-12.

use std::path::{Path, PathBuf};
use std::process::Command;

use dsm::mesh::rectangle_equilateral;
use dsm::topology::{build_legacy, BuildOptions, LegacyModel, ShellMaterial};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?}\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn perturbed(x: &[f64]) -> Vec<f64> {
    x.iter()
        .enumerate()
        .map(|(k, v)| v + 0.01 * (1.3 * k as f64).sin())
        .collect()
}

fn rust_energy_gradient(m: &LegacyModel, x: &[f64]) -> (f64, Vec<f64>) {
    let model = m.to_model().unwrap();
    let mut g = vec![0.0; x.len()];
    let e = model.energy_gradient(x, &mut g).unwrap();
    (e, g)
}

fn compare(tag: &str, lines: &[&str], m: &LegacyModel) {
    let i = lines
        .iter()
        .position(|l| l.starts_with(&format!("{tag}_rest")))
        .unwrap();
    let rest: Vec<f64> = lines[i]
        .split_whitespace()
        .skip(1)
        .map(|t| t.parse().unwrap())
        .collect();
    assert!(
        rest[0].abs() < 1e-12 && rest[1] < 1e-12,
        "{tag}: rest energy/gradient {rest:?}"
    );
    let e_f: f64 = lines[i + 1]
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let g_f: Vec<f64> = lines[i + 2..]
        .iter()
        .take_while(|l| !l.starts_with(|c: char| c.is_ascii_alphabetic()))
        .flat_map(|l| l.split_whitespace().map(|t| t.parse::<f64>().unwrap()))
        .collect();
    let (e, g) = rust_energy_gradient(m, &perturbed(&m.coordinates));
    assert!(e > 1e-4, "{tag}: the displacement should cost energy");
    assert!(
        (e_f - e).abs() <= 1e-12 * e,
        "{tag}: Fortran {e_f} vs Rust {e}"
    );
    assert_eq!(g_f.len(), g.len());
    let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (a, b) in g_f.iter().zip(&g) {
        assert!((a - b).abs() <= 1e-12 * gmax, "{tag}: gradient {a} vs {b}");
    }
    let dg = g_f
        .iter()
        .zip(&g)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / gmax;
    eprintln!(
        "{tag}: Fortran compev matches the Rust model: E = {e:.6e}, |dE|/E = {:.1e}, max|dg|/max|g| = {dg:.1e}",
        (e_f - e).abs() / e
    );
}

#[test]
fn fortran_program_builds_topology_and_calls_init_compev() {
    if Command::new("gfortran").arg("--version").output().is_err() {
        eprintln!("skipped: gfortran not found");
        return;
    }
    let deps: PathBuf = std::env::current_exe()
        .unwrap()
        .parent()
        .unwrap()
        .to_path_buf();
    assert!(
        deps.join("libdsm_capi.so").exists(),
        "no cdylib in {}",
        deps.display()
    );
    let dir = std::env::temp_dir().join(format!("dsm_topology_fortran_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();

    // the walk-through's first step, with the CLI: mesh.inp -> model.txt
    let model_txt = dir.join("model.txt");
    run(Command::new(env!("CARGO_BIN_EXE_dsm")).args([
        "topology",
        root().join("tests/data/plate.inp").to_str().unwrap(),
        "--E",
        "70",
        "--nu",
        "0.3",
        "--t",
        "0.1",
        "-o",
        model_txt.to_str().unwrap(),
    ]));

    // the glue module first: dsm and dsm_ext use it
    for module in ["dsm_bind", "dsm", "dsm_ext"] {
        run(Command::new("gfortran")
            .current_dir(&dir)
            .args(["-O1", "-Wall", "-c"])
            .arg(root().join(format!("fortran/{module}.f90"))));
    }
    run(Command::new("gfortran")
        .current_dir(&dir)
        .arg(root().join("tests/data/fortran/topology_init.f90"))
        .args([
            "dsm_bind.o",
            "dsm.o",
            "dsm_ext.o",
            "-o",
            "topology_init",
            "-L",
        ])
        .arg(&deps)
        .arg("-ldsm_capi")
        .arg("-Wl,--disable-new-dtags")
        .arg(format!("-Wl,-rpath,{}", deps.display())));
    let out_txt = dir.join("out.txt");
    run(Command::new(dir.join("topology_init"))
        .env_remove("LD_LIBRARY_PATH")
        .arg(&model_txt)
        .arg(&out_txt));
    let text = std::fs::read_to_string(&out_txt).unwrap();
    let lines: Vec<&str> = text.lines().collect();

    // A: the Fortran-built topology equals the Rust builder's on the same mesh
    let mesh = rectangle_equilateral(4, 3, 1.0).map_points(|[x, y, _]| [x, y, 0.1 * x * x]);
    let (s, b) = ShellMaterial::new(70.0, 0.3, 0.1)
        .unwrap()
        .legacy_parameters();
    let a = build_legacy(
        &mesh.points,
        &mesh.triangles,
        s,
        b,
        &BuildOptions {
            degenerate_tolerance: 1e-12,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        lines[0],
        format!(
            "A_sizes {} {} {}",
            a.arrays.blist_rows,
            a.arrays.dlist_rows,
            a.arrays.s.len()
        )
    );
    compare("A", &lines, &a);
    let bad = lines.iter().find(|l| l.starts_with("A_bad")).unwrap();
    assert!(
        bad.starts_with("A_bad 1 F dsm: build_topology: triangle 2 = "),
        "{bad}"
    );
    assert!(bad.contains("duplicates triangle 1"), "{bad}");

    // B: init from the CLI's model file
    let b_model =
        dsm::io::legacy_text::from_str(&std::fs::read_to_string(&model_txt).unwrap()).unwrap();
    compare("B", &lines, &b_model);
}

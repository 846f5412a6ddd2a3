//! VTK output: structure, read-back, errors, energy densities, series, and
//! (optionally) VTK's own reader as an outside check.

use dsm::io::vtk::{energy_density_by_term, read_vtu, write_series, VtuWriter};
use dsm::mesh::spherical_cap;
use dsm::topology::{build_legacy, BuildOptions};
use dsm::Status;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_vtk_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn unit_square() -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    (
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.5],
            [0.0, 1.0, 0.0],
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

#[test]
fn vtu_layout_and_read_back() {
    let (p, t) = unit_square();
    let u = [
        0.1, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 0.3, 1e-300, -2.5e10, 0.0,
    ];
    let xml = VtuWriter::new(&p, &t)
        .point_vector("displacement", &u)
        .point_scalar("id", &[1.0, 2.0, 3.0, 4.0])
        .cell_scalar("energy <density>", &[0.25, 0.75])
        .to_xml()
        .unwrap();
    // Oracle: the VTK XML file-format specification (UnstructuredGrid piece,
    // connectivity/offsets/types, VTK_TRIANGLE = 5).
    assert!(xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\""));
    assert!(xml.contains("<Piece NumberOfPoints=\"4\" NumberOfCells=\"2\">"));
    assert!(xml.contains("Name=\"connectivity\" format=\"ascii\">\n          0 1 2 0 2 3\n"));
    assert!(xml.contains("Name=\"offsets\" format=\"ascii\">\n          3 6\n"));
    assert!(xml.contains("Name=\"types\" format=\"ascii\">\n          5 5\n"));
    assert!(xml.contains("Name=\"energy &lt;density&gt;\" NumberOfComponents=\"1\""));
    let back = read_vtu(&xml).unwrap();
    assert_eq!(back.points, p);
    assert_eq!(back.triangles, t);
    assert_eq!(back.point("displacement").unwrap().values, u);
    assert_eq!(back.point("displacement").unwrap().components, 3);
    assert_eq!(
        back.cell("energy <density>").unwrap().values,
        vec![0.25, 0.75]
    );
}

#[test]
fn bad_arrays_are_errors_and_nothing_is_written() {
    let (p, t) = unit_square();
    let dir = tmp("bad");
    let path = dir.join("bad.vtu");
    let cases = [
        (
            VtuWriter::new(&p, &t).point_vector("u", &[0.0; 11]),
            Status::ShapeMismatch,
            "point array 'u' has 11 values, expected 3 x 4",
        ),
        (
            VtuWriter::new(&p, &t).cell_scalar("e", &[1.0]),
            Status::ShapeMismatch,
            "cell array 'e' has 1 values, expected 1 x 2",
        ),
        (
            VtuWriter::new(&p, &t).cell_scalar("e", &[1.0, f64::NAN]),
            Status::NonFinite,
            "cell array 'e'(2) = NaN is not finite",
        ),
        (
            VtuWriter::new(&p, &[[0, 1, 4]]),
            Status::InvalidArgument,
            "triangle 1 names node 5 but there are 4 points",
        ),
        (
            VtuWriter::from_coordinates(&[0.0; 7], &[]),
            Status::ShapeMismatch,
            "coordinates have 7 entries",
        ),
    ];
    for (w, status, msg) in cases {
        let e = w.write(&path).unwrap_err();
        assert_eq!(e.status, status);
        assert!(e.message.starts_with(msg), "{}", e.message);
        assert!(!path.exists());
    }
    assert!(read_vtu("<DataArray Name=\"x\">1 2 oops</DataArray>").is_err());
}

/// Per-triangle densities times rest areas sum to each term's energy (oracle:
/// the term's own element energies summed independently); zero at rest.
#[test]
fn energy_density_partitions_the_energy() {
    let mesh = spherical_cap(4, 2.0, 0.6);
    let legacy = build_legacy(
        &mesh.points,
        &mesh.triangles,
        3.0,
        0.1,
        &BuildOptions::default(),
    )
    .unwrap();
    let model = legacy.to_model().unwrap();
    let rest = legacy.coordinates.clone();
    let x: Vec<f64> = rest
        .iter()
        .enumerate()
        .map(|(k, v)| v * (1.0 + 0.02 * (k as f64).cos()))
        .collect();
    let dens = energy_density_by_term(&model, &legacy.triangles, &rest, &x).unwrap();
    let area: Vec<f64> = legacy
        .triangles
        .iter()
        .map(|t| {
            let p = t.map(|v| nalgebra::Vector3::from(mesh.points[v]));
            0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm()
        })
        .collect();
    assert_eq!(dens.len(), 2);
    for ((name, d), term) in dens.iter().zip(model.terms()) {
        let total: f64 = (0..term.len()).map(|e| term.energy(e, &x)).sum();
        let from_density: f64 = d.iter().zip(&area).map(|(a, b)| a * b).sum();
        assert!(total > 0.0, "{name}");
        assert!(
            (total - from_density).abs() < 1e-12 * total,
            "{name}: {total} vs {from_density}"
        );
    }
    let at_rest = energy_density_by_term(&model, &legacy.triangles, &rest, &rest).unwrap();
    assert!(at_rest
        .iter()
        .all(|(_, d)| d.iter().all(|v| v.abs() < 1e-12)));
    assert!(energy_density_by_term(&model, &legacy.triangles, &rest, &x[1..]).is_err());
}

#[test]
fn series_writes_frames_and_collection() {
    let (p, t) = unit_square();
    let frames: Vec<VtuWriter> = (0..3)
        .map(|k| {
            let q: Vec<[f64; 3]> = p
                .iter()
                .map(|&[x, y, z]| [x, y, z + 0.1 * k as f64])
                .collect();
            VtuWriter::new(&q, &t).cell_scalar("k", &[k as f64; 2])
        })
        .collect();
    let dir = tmp("series");
    let pvd = write_series(&dir, "path", &frames, None).unwrap();
    let text = std::fs::read_to_string(&pvd).unwrap();
    assert!(text.contains("<VTKFile type=\"Collection\""));
    for k in 0..3 {
        assert!(
            text.contains(&format!(
                "timestep=\"{}e0\" group=\"\" part=\"0\" file=\"path_000{k}.vtu\"",
                k
            )),
            "{text}"
        );
        let f = read_vtu(&std::fs::read_to_string(dir.join(format!("path_000{k}.vtu"))).unwrap())
            .unwrap();
        assert_eq!(f.cell("k").unwrap().values, vec![k as f64; 2]);
    }
    assert!(write_series(&dir, "x", &frames, Some(&[0.0])).is_err());
    maybe_check_with_vtk(&pvd, &frames);
}

/// Outside check: VTK's XML reader (ParaView's) reads the files and sees the
/// same counts and array sums. Runs when `DSM_VTK_PYTHON` names a Python with `vtk`.
fn maybe_check_with_vtk(pvd: &std::path::Path, frames: &[VtuWriter]) {
    let Ok(python) = std::env::var("DSM_VTK_PYTHON") else {
        eprintln!("VTK check skipped: set DSM_VTK_PYTHON to a Python with the vtk module");
        return;
    };
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/vtk_read.py");
    let out = std::process::Command::new(python)
        .arg(script)
        .arg(pvd)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    eprintln!("{text}");
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), frames.len().to_string());
    for (k, _) in frames.iter().enumerate() {
        assert_eq!(lines.next().unwrap(), "4 2 5"); // points, cells, VTK_TRIANGLE
        let pts: f64 = lines
            .next()
            .unwrap()
            .split_whitespace()
            .nth(2)
            .unwrap()
            .parse()
            .unwrap();
        assert!((pts - (0.5 + 4.0 + 0.4 * k as f64)).abs() < 1e-12, "{pts}");
        let arr: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
        assert_eq!(arr[..2], ["k", "1"]);
        assert_eq!(arr[2].parse::<f64>().unwrap(), 2.0 * k as f64);
    }
}

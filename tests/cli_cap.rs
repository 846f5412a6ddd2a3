//! `dsm cap` end to end on a coarse cap: the files it writes, parsed back
//! (CSV columns, PNG headers, `.vtu` with the project's own reader), and
//! scene-file errors reported before any computation.

use std::path::{Path, PathBuf};
use std::process::Command;

use dsm::io::vtk::read_vtu;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_cli_cap_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dsm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dsm"))
        .args(args)
        .output()
        .unwrap()
}

fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    (info.width, info.height)
}

#[test]
fn dsm_cap_writes_csv_png_and_vtu() {
    let out = tmp("run");
    let o = dsm(&[
        "cap",
        "--rings",
        "5",
        "--steps",
        "20",
        "--images",
        "8",
        "--lambda-d",
        "6",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("dsm: indent"),
        "progress on stderr: {stderr}"
    );
    let csv = std::fs::read_to_string(out.join("cap.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "alpha,lambda_d,thickness,nodes,regime,max_indent_force,released_apex_z,barrier,\
         neb_barrier,string_barrier,neb_iterations,string_iterations,rollbacks,pushes,\
         ts_negative_eigenvalues,seconds"
    );
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(row.len(), 16);
    assert_eq!((row[0], row[1], row[4]), ("0.2", "6", "bistable"));
    let nodes: usize = row[3].parse().unwrap();
    let barrier: f64 = row[7].parse().unwrap();
    let (nb, sb): (f64, f64) = (row[8].parse().unwrap(), row[9].parse().unwrap());
    assert!(barrier > 0.0 && barrier == nb.min(sb));
    assert_eq!(row[14], "1", "first-order saddle");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        csv,
        "stdout has the same table"
    );

    let ind = std::fs::read_to_string(out.join("indentation_a0.2_l6.csv")).unwrap();
    assert_eq!(
        ind.lines().next().unwrap(),
        "travel,apex_z,force,elastic_energy,converged"
    );
    assert_eq!(ind.lines().count(), 1 + 21);
    for m in ["neb", "string"] {
        let p = std::fs::read_to_string(out.join(format!("path_a0.2_l6_{m}.csv"))).unwrap();
        assert_eq!(
            p.lines().next().unwrap(),
            "image,arc_length,s_l1,energy,apex_z"
        );
        assert_eq!(p.lines().count(), 1 + 9);
    }
    assert_eq!(png_size(&out.join("fig3_8_energy_a0.2_l6.png")), (800, 560));
    assert_eq!(
        png_size(&out.join("fig3_9_states_a0.2_l6.png")),
        (1200, 700)
    );
    for state in ["natural", "transition", "inverted"] {
        let text = std::fs::read_to_string(out.join(format!("snap_a0.2_l6_{state}.vtu"))).unwrap();
        let v = read_vtu(&text).unwrap();
        assert_eq!(v.points.len(), nodes);
        let radial = v.point("radial_displacement").unwrap();
        assert_eq!(radial.values.len(), nodes);
        assert_eq!(v.point("displacement").unwrap().components, 3);
        if state == "natural" {
            assert!(radial.values.iter().all(|u| u.abs() < 1e-9));
        }
    }
}

#[test]
fn bad_scene_files_are_rejected_before_any_computation() {
    let dir = tmp("bad");
    for (text, want) in [
        ("alpha = 0.2\nthicknes = 1.0\n", "unknown field `thicknes`"),
        (
            "thickness = -1.0\n",
            "scene key `thickness` must be a finite number > 0 (got -1)",
        ),
        (
            "lambda_d = 0.0\n",
            "scene key `lambda_d` must be a finite number > 0 (got 0)",
        ),
    ] {
        let scene = dir.join("cap.toml");
        std::fs::write(&scene, text).unwrap();
        let out = dir.join("out");
        let o = dsm(&[
            "cap",
            "--scene",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(want), "{stderr}");
        assert!(!stderr.contains("dsm: indent"), "nothing ran: {stderr}");
        assert!(!out.exists(), "no output directory for a rejected scene");
    }
    // a flag value is validated the same way
    let o = dsm(&[
        "cap",
        "--images",
        "1",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr)
        .contains("scene key `images` must be in [2, 1000] (got 1)"));
}

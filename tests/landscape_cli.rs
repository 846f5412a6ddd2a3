//! `dsm landscape graph` end to end: a database written through the library,
//! drawn by the binary, the PNG decoded back (signature, size, and that the
//! leaf colours of the default style are present), and its usage errors.

use std::path::PathBuf;
use std::process::Command;

use dsm::landscape::{Database, Minimum, TransitionState};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_landscape_cli_{}_{name}", std::process::id()));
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

fn sample(dir: &std::path::Path) {
    let mut db = Database::open_or_create(dir).unwrap();
    // (energy_r, label, dimples): m0 unbuckled (0 dimples: blue), m1 global minimum (red)
    for (e, label, d) in [
        (10.6, "0x0", 0),
        (10.2, "1x9", 9),
        (10.25, "1x8", 8),
        (10.7, "1x1", 1),
        (10.9, "lonely", 3),
    ] {
        let mut m = Minimum::new(e, e, label);
        m.dimples = d;
        db.add_minimum(m).unwrap();
    }
    for (a, b, e) in [(0, 3, 10.75), (1, 2, 10.5), (3, 2, 10.95)] {
        db.add_transition_state(TransitionState::new(a, b, e, e))
            .unwrap();
    }
    db.save().unwrap();
}

#[test]
fn landscape_graph_writes_a_png_with_the_branch_colours() {
    let dir = tmp("graph");
    let db = dir.join("db");
    sample(&db);
    let out = dir.join("g.png");
    let o = dsm(&[
        "landscape",
        "graph",
        "--db",
        db.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--levels",
        "10",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("5 minima, 3 transition states, 4 leaves, 1 isolated"),
        "{stderr}"
    );
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let decoder = png::Decoder::new(std::fs::File::open(&out).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1000, 700));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let px = |c: [u8; 3]| {
        buf[..info.buffer_size()]
            .chunks(3)
            .filter(|p| *p == c)
            .count()
    };
    assert!(
        px([255, 0, 0]) > 50,
        "the global minimum's branch is drawn red"
    );
    assert!(px([0, 0, 255]) > 50, "the 0-dimple branch is drawn blue");
    // clustering and the other flags are accepted
    let o = dsm(&[
        "landscape",
        "graph",
        "--db",
        db.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--cluster-below",
        "0.3",
        "--cluster-key",
        "any",
        "--include-isolated",
        "--top",
        "11",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn landscape_graph_usage_errors() {
    let dir = tmp("errors");
    let out = dir.join("g.png");
    let o = dsm(&[
        "landscape",
        "graph",
        "--db",
        dir.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no minima.csv"));
    let db = dir.join("db");
    sample(&db);
    let o = dsm(&[
        "landscape",
        "graph",
        "--db",
        db.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--levels",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("levels = 1 must be in [2, 10000]"));
    let o = dsm(&[
        "landscape",
        "graph",
        "--db",
        db.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--cluster-key",
        "rows",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected dimples, label or any"));
    // a corrupt database: the error names the file and line
    std::fs::write(db.join("transition_states.csv"), "id,min_a,min_b,energy_r,negative_eigenvalues,energy,path_length,barrier_from_a,barrier_from_b\n0,0,1,oops,1,1,0,0,0\n").unwrap();
    let o = dsm(&[
        "landscape",
        "graph",
        "--db",
        db.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("transition_states.csv line 2: bad number 'oops' in column energy_r"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `dsm landscape route` on the sample: by hand, 0x0 (10.6) → 1x1 (10.7) via
/// the saddle at 10.75, 1x1 → 1x8 (10.25) via 10.95, 1x8 → 1x9 (10.2) via
/// 10.5; so the lowest route from the unbuckled state to 1x9 tops out at
/// 10.95 (transition state 2), 0.35 above 0x0 and 0.75 above 1x9, through
/// minima 0 3 2 1. Unknown labels and ids, and an unconnected minimum, are
/// refused with a message.
#[test]
fn landscape_route_reads_the_barrier_off_the_graph() {
    let dir = tmp("route");
    let db = dir.join("db");
    sample(&db);
    let d = db.to_str().unwrap();
    let o = dsm(&[
        "landscape",
        "route",
        "--db",
        d,
        "--from",
        "0x0",
        "--to",
        "1x9",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8(o.stdout).unwrap();
    let row: Vec<&str> = out.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[0].parse::<f64>().unwrap(), 10.95);
    assert_eq!(row[1], "2");
    assert_eq!((row[2], row[3]), ("0", "0x0"));
    assert!((row[5].parse::<f64>().unwrap() - 0.35).abs() < 1e-7);
    assert_eq!((row[6], row[7]), ("1", "1x9"));
    assert!((row[9].parse::<f64>().unwrap() - 0.75).abs() < 1e-7);
    assert_eq!((row[10], row[11]), ("0 3 2 1", "0 2 1"));
    // a set of two: the route to the nearer of 1x8 / 1x9 ends at the lower
    // minimum among equally high routes (1x9, through 1x8)
    let o = dsm(&[
        "landscape",
        "route",
        "--db",
        d,
        "--from",
        "#0",
        "--to",
        "1x8,1x9",
    ]);
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(
        out.lines()
            .nth(1)
            .unwrap()
            .starts_with("10.95000000,2,0,0x0"),
        "{out}"
    );
    for (args, msg) in [
        (
            vec!["--from", "0x0", "--to", "2x6"],
            "dsm: error: --to 2x6: no minimum has this label",
        ),
        (
            vec!["--from", "#7", "--to", "1x9"],
            "dsm: error: --from #7: the database has minima 0 to 4",
        ),
        (
            vec!["--from", "#x", "--to", "1x9"],
            "dsm: error: --from #x: not a minimum id",
        ),
    ] {
        let mut a = vec!["landscape", "route", "--db", d];
        a.extend(args);
        let o = dsm(&a);
        assert_eq!(o.status.code(), Some(1));
        assert_eq!(String::from_utf8_lossy(&o.stderr).trim(), msg);
    }
    let o = dsm(&[
        "landscape",
        "route",
        "--db",
        d,
        "--from",
        "lonely",
        "--to",
        "1x9",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not connected"));
    let _ = std::fs::remove_dir_all(&dir);
}

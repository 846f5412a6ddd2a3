//! Issue 23 (reliability, round 3): the scene commands and the landscape
//! database under bad input, kills and concurrency, run as a user runs them
//! (the `dsm` binary, each under a 4 GB address-space cap and a time limit:
//! an abort, a kill by the limit or a hang fails the test).
//!
//! The small survey scene (A0 = 0.8, R0/t = 30, 2 edges per wavelength:
//! 20 x 7 nodes, two rings held at each end, λ = 0.985, where the
//! unbuckled state is still a minimum; at 0.98 it has 6 negative
//! eigenvalues) with two band attempts per connection finds about 19 minima
//! and 16 saddles in ~10 s, which makes kills, resumes and repeated runs
//! affordable.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The small survey's arguments (after `cylinder survey`), into `out`.
fn small_survey(out: &Path) -> Vec<String> {
    [
        "cylinder",
        "survey",
        "--aspect",
        "0.8",
        "--rt",
        "30",
        "--resolution",
        "2",
        "--lambda",
        "0.985",
        "--probe-z",
        "0.5",
        "--chain",
        "2",
        "--modes",
        "1",
        "--random",
        "2",
        "--images",
        "6",
        "--max-attempts",
        "2",
        "--no-vtk",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(std::iter::once(out.display().to_string()))
    .collect()
}

/// `dsm ARGS` under `ulimit -v 4000000` (KiB) and `timeout SECS`, with extra environment.
fn dsm_env(args: &[String], secs: u32, env: &[(&str, &str)]) -> (Output, Duration) {
    let t = Instant::now();
    let mut c = Command::new("sh");
    c.arg("-c")
        .arg(format!(r#"ulimit -v 4000000 && exec timeout {secs} "$@""#))
        .arg("sh")
        .arg(env!("CARGO_BIN_EXE_dsm"))
        .args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    let o = c.output().unwrap();
    (o, t.elapsed())
}

/// `args` with `flag`'s value replaced by `value` (or both appended).
fn with(mut args: Vec<String>, flag: &str, value: &str) -> Vec<String> {
    match args.iter().position(|a| a == flag) {
        Some(k) => args[k + 1] = value.to_string(),
        None => args.extend([flag.to_string(), value.to_string()]),
    }
    args
}

fn dsm(args: &[String], secs: u32) -> (Output, Duration) {
    dsm_env(args, secs, &[])
}

fn strings(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The last line of stderr, which is the error line on a failure.
fn error_line(o: &Output) -> String {
    stderr(o).lines().last().unwrap_or("").to_string()
}

/// Asserts a clean refusal: exit status 1 within `secs` seconds (no work
/// done first), with the error line `expected` (or starting with it when it
/// ends in `…`).
fn assert_refused(o: &Output, took: Duration, secs: f64, expected: &str) {
    let line = error_line(o);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(o));
    match expected.strip_suffix('…') {
        Some(prefix) => assert!(line.starts_with(prefix), "{line}"),
        None => assert_eq!(line, expected),
    }
    assert!(took.as_secs_f64() < secs, "refused only after {took:?}");
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_reliability_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_default()
}

/// Rows (without header) of a CSV file.
fn rows(p: &Path) -> Vec<Vec<String>> {
    read(p)
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// Checks what a survey directory holds against itself: every `paths.csv`
/// row belongs to an attempt on disk, every attempt but `ends-coincide` and
/// the escapes has its band, every probe row belongs to a seed listed as done, and every
/// probe seed listed with a minimum has its profile.
fn assert_consistent(dir: &Path) {
    let attempts = rows(&dir.join("attempts.csv"));
    let paths = rows(&dir.join("paths.csv"));
    let mut tagged = std::collections::BTreeSet::new();
    for r in &paths {
        let k: usize = r[5].parse().expect("attempt column");
        assert!(
            k < attempts.len(),
            "paths.csv row of attempt {k} of {}",
            attempts.len()
        );
        assert_eq!(
            (&r[0], &r[1]),
            (&attempts[k][0], &attempts[k][1]),
            "row {r:?}"
        );
        tagged.insert(k);
    }
    for (k, a) in attempts.iter().enumerate() {
        // an escape out of one minimum (min_a = min_b) has no band
        if a[2] != "ends-coincide" && a[0] != a[1] {
            assert!(
                tagged.contains(&k),
                "attempt {k} {a:?} has no band in paths.csv"
            );
        }
    }
    let seeds = read(&dir.join("seeds_done.txt"));
    let done: Vec<(&str, &str)> = seeds
        .lines()
        .map(|l| l.split_once(' ').expect("name child"))
        .collect();
    let probes = rows(&dir.join("probes.csv"));
    for r in &probes {
        assert!(
            done.iter().any(|(n, _)| *n == r[0]),
            "probe {} not done",
            r[0]
        );
    }
    for (n, c) in &done {
        if n.starts_with("probe") && *c != "-" {
            assert!(
                probes.iter().any(|r| r[0] == *n),
                "probe {n} has no profile"
            );
        }
    }
}

/// Item 1: a survey or escape into the database of another scene (other λ,
/// other ends) is refused, naming the keys that differ, before any work;
/// the database is unchanged.
#[test]
fn another_scenes_database_is_refused() {
    let dir = tmp("scene");
    let (o, _) = dsm(&small_survey(&dir), 120);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = read(&dir.join("minima.csv"));
    let scene = read(&dir.join("scene.toml"));
    assert!(scene.contains("lambda = 0.985"), "{scene}");
    let d = dir.display().to_string();
    let msg = format!(
        "dsm: error: database {d} belongs to another scene ({d}/scene.toml): lambda = 0.985 there, 0.96 here"
    );
    let args = with(small_survey(&dir), "--lambda", "0.96");
    let (o, took) = dsm(&args, 60);
    assert_refused(&o, took, 10.0, &msg);
    let (o, took) = dsm(&with(args.clone(), "--ends", "membrane"), 60);
    assert_refused(
        &o,
        took,
        10.0,
        &format!("{}; lambda = 0.985 there, 0.96 here", {
            format!("dsm: error: database {d} belongs to another scene ({d}/scene.toml): ends = \"clamped\" there, \"membrane\" here")
        }),
    );
    let escape = strings(&[
        "cylinder",
        "escape",
        "--aspect",
        "0.8",
        "--rt",
        "30",
        "--resolution",
        "2",
        "--lambda",
        "0.96",
        "--out",
        &d,
    ]);
    let (o, took) = dsm(&escape, 60);
    assert_refused(&o, took, 10.0, &msg);
    // a database made before scene records (no scene.toml) is adopted only
    // if it holds this scene's unbuckled state
    std::fs::remove_file(dir.join("scene.toml")).unwrap();
    let (o, took) = dsm(&args, 60);
    assert_refused(
        &o,
        took,
        10.0,
        &format!("dsm: error: database {d} has no scene.toml and does not hold this scene's unbuckled state …"),
    );
    assert_eq!(read(&dir.join("minima.csv")), before);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Item 2: a second survey into a directory another one is writing is
/// refused with the holder's pid; the first finishes with all it reported.
#[test]
fn a_second_writer_is_refused_with_the_holders_pid() {
    let dir = tmp("two");
    let first = Command::new(env!("CARGO_BIN_EXE_dsm"))
        .args(small_survey(&dir))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = first.id().to_string();
    let t = Instant::now();
    while read(&dir.join("lock")).trim() != pid {
        assert!(
            t.elapsed() < Duration::from_secs(30),
            "the first survey never took the lock"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let (o, took) = dsm(&small_survey(&dir), 60);
    let d = dir.display();
    assert_refused(
        &o,
        took,
        10.0,
        &format!(
            "dsm: error: database {d} is in use by process {pid} (it holds {d}/lock); wait for it to finish, or give another directory"
        ),
    );
    let out = first.wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    // every minimum and saddle the first run reported is on disk
    let minima = rows(&dir.join("minima.csv"));
    let ts = rows(&dir.join("transition_states.csv"));
    for l in log.lines() {
        if let Some(rest) = l.strip_prefix("dsm: minimum ") {
            let id: usize = rest.split(':').next().unwrap().parse().unwrap();
            assert!(id < minima.len(), "{l}");
        }
        if let Some(rest) = l.strip_prefix("dsm: transition state ") {
            let id: usize = rest.split(':').next().unwrap().parse().unwrap();
            assert!(id < ts.len(), "{l}");
        }
    }
    assert_consistent(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Item 3: a survey killed (`kill -9`) at several points and resumed ends
/// with profile files that match its attempts and seeds (nothing lost,
/// nothing orphaned), and holds at least what was there before the kill.
#[test]
fn a_killed_survey_resumes_without_losing_profiles() {
    let mut rng = dsm::mesh::XorShift::new(0x5eed ^ std::process::id() as u64);
    for round in 0..3 {
        let dir = tmp(&format!("kill{round}"));
        // a first kill early, then at random points of the remaining run
        let mut child = Command::new(env!("CARGO_BIN_EXE_dsm"))
            .args(small_survey(&dir))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let wait = 0.3 + 8.0 * rng.next_f64();
        std::thread::sleep(Duration::from_secs_f64(wait));
        let _ = child.kill();
        let _ = child.wait();
        // what the database says was done before the kill: its profiles must survive
        let attempts_before = rows(&dir.join("attempts.csv")).len();
        let seeds_before = read(&dir.join("seeds_done.txt"));
        let kept = |r: &Vec<String>| r[5].parse::<usize>().is_ok_and(|k| k < attempts_before);
        let paths_before: Vec<Vec<String>> = rows(&dir.join("paths.csv"))
            .into_iter()
            .filter(kept)
            .collect();
        let probes_before: Vec<Vec<String>> = rows(&dir.join("probes.csv"))
            .into_iter()
            .filter(|r| {
                seeds_before
                    .lines()
                    .any(|l| l.starts_with(&format!("{} ", r[0])))
            })
            .collect();
        let (o, _) = dsm(&small_survey(&dir), 120);
        assert_eq!(
            o.status.code(),
            Some(0),
            "after a kill at {wait:.2} s: {}",
            stderr(&o)
        );
        assert_consistent(&dir);
        assert!(rows(&dir.join("attempts.csv")).len() >= attempts_before);
        let paths_after = rows(&dir.join("paths.csv"));
        let probes_after = rows(&dir.join("probes.csv"));
        assert_eq!(&paths_after[..paths_before.len()], &paths_before[..]);
        assert_eq!(&probes_after[..probes_before.len()], &probes_before[..]);
        // a further resume redoes nothing: no seed or probe again, the
        // profiles kept; it may only go on with connections the attempt
        // limit (--max-attempts 2) left unfinished
        let snapshot = read(&dir.join("paths.csv"));
        let seeds = read(&dir.join("seeds_done.txt"));
        let probes = read(&dir.join("probes.csv"));
        let (o, _) = dsm(&small_survey(&dir), 120);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_consistent(&dir);
        assert!(read(&dir.join("paths.csv")).starts_with(&snapshot));
        assert_eq!(read(&dir.join("seeds_done.txt")), seeds);
        assert_eq!(read(&dir.join("probes.csv")), probes);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Item 4: a `seeds_done.txt` naming a minimum the database does not hold
/// is refused with the file and line (it used to panic).
#[test]
fn a_seed_naming_a_missing_minimum_is_refused() {
    let dir = tmp("seeds");
    let (o, _) = dsm(&small_survey(&dir), 120);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let n = rows(&dir.join("minima.csv")).len();
    std::fs::write(dir.join("seeds_done.txt"), format!("probe-z0.5 {n}\n")).unwrap();
    let (o, took) = dsm(&small_survey(&dir), 60);
    assert_refused(
        &o,
        took,
        10.0,
        &format!(
            "dsm: error: {}/seeds_done.txt line 1: seed probe-z0.5 names minimum {n}, but the database has {n} (minima.csv and seeds_done.txt do not belong together)",
            dir.display()
        ),
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Items 5, 9 and 11: sizes and values no survey can use are refused before
/// the seeds run, naming the option; nothing is written.
#[test]
fn survey_options_are_checked_before_any_work() {
    let dir = tmp("options");
    let cases: [(&str, &str, &str); 9] = [
        ("--images", "0", "dsm: error: images = 0: a band needs 2 to 1000 intervals (at least one interior image)"),
        ("--images", "1", "dsm: error: images = 1: a band needs 2 to 1000 intervals (at least one interior image)"),
        ("--images", "100000000", "dsm: error: images = 100000000: a band needs 2 to 1000 intervals (at least one interior image)"),
        ("--modes", "100000", "dsm: error: modes = 100000: at most 64 buckling modes (and fewer than the 180 free DOFs)"),
        ("--patterns", "1x100000000", "dsm: error: pattern 1x100000000 does not fit this mesh (20 x 7 nodes): at most 3 rows of at most 10 dimples"),
        ("--probe-z", "5", "dsm: error: probe_z = 5: probe heights are fractions of L0 in (0, 1)"),
        ("--chain", "1000", "dsm: error: chain = 1000: at most 20 dimple-adding probes (the nodes around the mesh)"),
        ("--pattern-depth", "nan", "dsm: error: pattern_depth = NaN: must be finite and > 0 thicknesses"),
        ("--time-limit", "inf", "dsm: error: time_limit = inf: must be finite and >= 0 seconds"),
    ];
    for (flag, value, msg) in cases {
        let (o, took) = dsm(&with(small_survey(&dir), flag, value), 60);
        assert_refused(&o, took, 5.0, msg);
        assert!(
            !dir.join("minima.csv").exists(),
            "{flag} {value} wrote a database"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Items 6 and 8: scene sizes that would exhaust memory or time are refused
/// at once (they used to abort on allocation or spin for hours).
#[test]
fn scene_sizes_are_refused_up_front() {
    let out = tmp("sizes").display().to_string();
    let cap = |extra: &[&str]| {
        let mut a = strings(&["cap", "--out", &out]);
        a.extend(strings(extra));
        a
    };
    let (o, t) = dsm(&cap(&["--rings", "100000"]), 30);
    assert_refused(
        &o,
        t,
        5.0,
        "dsm: error: scene key `rings` must be in [2, 815] (at most 2e6 nodes) (got 100000)",
    );
    let (o, t) = dsm(&cap(&["--images", "100000000"]), 30);
    assert_refused(
        &o,
        t,
        5.0,
        "dsm: error: scene key `images` must be in [2, 1000] (got 100000000)",
    );
    let scene = tmp("rings.toml");
    std::fs::write(&scene, "rings = 9223372036854775807\n").unwrap();
    let (o, t) = dsm(&cap(&["--scene", &scene.display().to_string()]), 30);
    assert_refused(&o, t, 5.0, "dsm: error: scene key `rings` must be in [2, 815] (at most 2e6 nodes) (got 9223372036854775807)");
    let (o, t) = dsm(&strings(&["cylinder", "buckling", "--rt", "1e20"]), 30);
    assert_refused(
        &o,
        t,
        5.0,
        "dsm: error: scene keys `rt` = 100000000000000000000, `aspect` = 0.8 and `resolution` = 5 need about 2.401e21 nodes; at most 2e6 are supported",
    );
    // under the tests' 4 GB address-space cap, a mesh that fits the machine
    // (24 GB) but not the cap is refused with both sizes
    // (the figures: the library's mesh size and 20 kB per node; the cap as
    // ulimit -v 4000000 KiB gives it)
    let big = dsm::scenes::cylinder::CylinderScene {
        resolution: 40.0,
        ..Default::default()
    };
    let (around, along) = big.mesh_size();
    let need = dsm::scenes::cylinder::BYTES_PER_NODE * (around * along) as f64;
    assert!(need > 4.096e9 && need < 20e9, "{need}");
    let (o, t) = dsm(
        &strings(&["cylinder", "buckling", "--resolution", "40"]),
        30,
    );
    assert_refused(
        &o,
        t,
        5.0,
        &format!(
            "dsm: error: the cylinder's {around} x {along} nodes (its sparse Hessian and Cholesky factor) would need about {} of memory; this machine allows 3.8 GiB",
            dsm::limits::human_bytes(need)
        ),
    );
    let _ = std::fs::remove_file(&scene);
}

/// Item 7: `landscape graph --levels 4000000000` is refused (the level table
/// used to abort on allocation); item 12: energies beyond ±1e15 are refused
/// (a minimum at 1e308 used to hang the plotting library).
#[test]
fn graph_sizes_and_energies_are_refused() {
    let dir = tmp("graph");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("minima.csv"),
        "id,energy_r,label,rows,dimples,negative_eigenvalues,energy\n0,0,a,0,0,0,0\n1,1e308,b,0,1,0,1\n",
    )
    .unwrap();
    let d = dir.display().to_string();
    let png = dir.join("g.png").display().to_string();
    let graph = |extra: &[&str]| {
        let mut a = strings(&["landscape", "graph", "--db", &d, "--out", &png]);
        a.extend(strings(extra));
        a
    };
    let (o, t) = dsm(&graph(&["--levels", "4000000000"]), 30);
    assert_refused(
        &o,
        t,
        5.0,
        "dsm: error: disconnectivity graph: levels = 4000000000 must be in [2, 10000]",
    );
    let (o, t) = dsm(&graph(&["--include-isolated"]), 30);
    assert_refused(
        &o,
        t,
        5.0,
        "dsm: error: disconnectivity graph: minimum 1 has energy_r = 1e308, beyond +-1e15",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Item 13: `--include-isolated` is linear in the isolated minima: 2·10⁵ of
/// them draw well inside the limit (the quadratic count took ~100 s for
/// 2·10⁵; the drawing itself ~12 s here).
#[test]
fn many_isolated_minima_draw_in_linear_time() {
    let dir = tmp("isolated");
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from("id,energy_r,label,rows,dimples,negative_eigenvalues,energy\n");
    for i in 0..200_000 {
        text.push_str(&format!("{i},{},m,0,1,0,0\n", i as f64 * 1e-5));
    }
    std::fs::write(dir.join("minima.csv"), text).unwrap();
    let args = strings(&[
        "landscape",
        "graph",
        "--db",
        &dir.display().to_string(),
        "--out",
        &dir.join("g.png").display().to_string(),
        "--include-isolated",
    ]);
    let (o, _) = dsm(&args, 80);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("200000 leaves, 200000 isolated"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Item 10: more threads than cores are clamped with a warning, before any
/// is spawned (they used to be spawned until the OS refused, 12–24 s).
#[test]
fn thread_counts_above_the_cores_are_clamped() {
    let args = strings(&[
        "cylinder",
        "buckling",
        "--aspect",
        "0.8",
        "--rt",
        "30",
        "--resolution",
        "2",
        "--no-eigenvalues",
        "--threads",
        "100000",
    ]);
    let (o, took) = dsm(&args, 60);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let cores = std::thread::available_parallelism().unwrap().get();
    assert!(stderr(&o).contains(&format!(
        "dsm: warning: solver threads: 100000 threads requested, but this machine has {cores} cores; using {cores}"
    )));
    assert!(took < Duration::from_secs(10), "{took:?}");
}

/// Item 11: a grid point that cannot run is refused before the first point
/// runs; a design with a NaN mass is refused before any barrier.
#[test]
fn late_validation_is_gone() {
    let dir = tmp("late");
    let d = dir.display().to_string();
    let (o, took) = dsm(
        &strings(&[
            "cylinder",
            "phase",
            "--aspects",
            "0.4,inf",
            "--lambdas",
            "0.999",
            "--resolution",
            "3",
            "--out",
            &d,
        ]),
        60,
    );
    assert_refused(
        &o,
        took,
        5.0,
        "dsm: error: scene key `aspect` must be a finite number > 0 (got inf)",
    );
    assert!(!dir.join("a0.4_l0.999").exists(), "the first point ran");
    let (o, took) = dsm(
        &strings(&[
            "cylinder",
            "design",
            "buckling",
            "--resolution",
            "3",
            "--mass",
            "NaN",
            "--out",
            &d,
        ]),
        60,
    );
    assert_refused(
        &o,
        took,
        5.0,
        "dsm: error: `mass_increase` must be in (0, 1] (got NaN)",
    );
    let (o, took) = dsm(
        &strings(&[
            "cylinder",
            "design",
            "stabilise",
            "--resolution",
            "3",
            "--dimples",
            "100000000",
            "--out",
            &d,
        ]),
        60,
    );
    assert_refused(
        &o,
        took,
        5.0,
        "dsm: error: `dimples` must be in [2, 47] on this mesh (got 100000000)",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Item 11: probe seeds are named by their height, so a later run with
/// another height probes it instead of skipping it.
#[test]
fn probes_are_named_by_height() {
    let dir = tmp("probe_names");
    let mut args = small_survey(&dir);
    for flag in ["--chain", "--modes", "--random"] {
        args = with(args, flag, "0");
    }
    let (o, _) = dsm(&args, 120);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (o, _) = dsm(&with(args, "--probe-z", "0.3"), 120);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let seeds = read(&dir.join("seeds_done.txt"));
    assert!(
        seeds.contains("probe-z0.5 ") && seeds.contains("probe-z0.3 "),
        "{seeds}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Item 12: a FIFO in place of a database file is refused, never opened
/// (a resumed survey used to block on it for ever).
#[test]
fn fifos_in_a_database_are_refused() {
    let dir = tmp("fifo");
    let (o, _) = dsm(&small_survey(&dir), 120);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for name in ["states/min_0.f64", "minima.csv"] {
        let p = dir.join(name);
        let saved = std::fs::read(&p).unwrap();
        std::fs::remove_file(&p).unwrap();
        assert!(Command::new("mkfifo").arg(&p).status().unwrap().success());
        let (o, took) = dsm(&small_survey(&dir), 30);
        assert_refused(
            &o,
            took,
            10.0,
            &format!(
                "dsm: error: {}: not a regular file (a FIFO, device, socket or directory)",
                p.display()
            ),
        );
        std::fs::remove_file(&p).unwrap();
        std::fs::write(&p, saved).unwrap();
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Item 14: a 10 MB value in a scene file is echoed as a short prefix.
#[test]
fn long_scene_values_are_not_echoed_whole() {
    let scene = tmp("long.toml");
    std::fs::write(&scene, format!("alpha = \"{}\"\n", "x".repeat(10_000_000))).unwrap();
    let out = tmp("long_out").display().to_string();
    let (o, _) = dsm(
        &strings(&[
            "cap",
            "--scene",
            &scene.display().to_string(),
            "--out",
            &out,
        ]),
        60,
    );
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.len() < 2000, "{} bytes of error message", err.len());
    assert!(err.contains("(9999934 more characters)"), "{err}");
    let _ = std::fs::remove_file(&scene);
}

/// Item 18: the same survey twice gives the same files byte for byte, and
/// the same Lamé relaxation gives the same state whatever the size of
/// rayon's global pool (the sparse factorisations use dsm's own thread
/// count, not the machine's cores).
#[test]
fn same_inputs_give_the_same_bits() {
    let (a, b) = (tmp("same_a"), tmp("same_b"));
    for d in [&a, &b] {
        let (o, _) = dsm(&small_survey(d), 120);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    for f in [
        "minima.csv",
        "transition_states.csv",
        "attempts.csv",
        "paths.csv",
        "probes.csv",
        "seeds_done.txt",
    ] {
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f} differs");
    }
    for e in std::fs::read_dir(a.join("states")).unwrap() {
        let name = e.unwrap().file_name();
        assert_eq!(
            std::fs::read(a.join("states").join(&name)).unwrap(),
            std::fs::read(b.join("states").join(&name)).unwrap(),
            "{name:?} differs"
        );
    }
    let lame = |out: &Path, pool: &str| {
        let args = strings(&[
            "lame",
            "--r-in",
            "10",
            "--r-out",
            "30",
            "--bending",
            "0.05",
            "--gamma-in",
            "4",
            "--substrate",
            "0.1",
            "--h-inner",
            "1.2",
            "--relax",
            "--out",
            &out.display().to_string(),
        ]);
        let (o, _) = dsm_env(&args, 300, &[("RAYON_NUM_THREADS", pool)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        std::fs::read(out.join("state.vtu")).unwrap()
    };
    let (c, d) = (tmp("lame_1"), tmp("lame_2"));
    assert!(lame(&c, "1") == lame(&d, "2"), "the relaxed states differ");
    for dir in [a, b, c, d] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// `dsm cylinder connect` on a survey's database: bad counts and pairs
/// refused before any work, `--time-limit 0` starts nothing, and a real run
/// writes every band's profile with its attempt (the database stays
/// consistent, as after a survey); the unbuckled state's component never
/// loses a minimum.
#[test]
fn connect_runs_on_a_survey_database() {
    let dir = tmp("connect");
    // without escape searches the survey leaves minima apart (measured: 21
    // minima in 3 components; with them, 34 in one)
    let (o, _) = dsm(&with(small_survey(&dir), "--escape-modes", "0"), 120);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let d = dir.display().to_string();
    let connect = |extra: &[&str]| {
        let mut a = strings(&["cylinder", "connect", "--db", &d]);
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let (o, took) = dsm(&connect(&["--max-attempts", "0"]), 60);
    assert_refused(
        &o,
        took,
        10.0,
        "dsm: error: --max-attempts must be at least 1",
    );
    let (o, took) = dsm(&connect(&["--pairs", "0,1,2"]), 60);
    assert_refused(
        &o,
        took,
        10.0,
        "dsm: error: --pairs takes minimum ids two by two; 3 given",
    );
    let n = rows(&dir.join("minima.csv")).len();
    let (o, took) = dsm(&connect(&["--pairs", "0,999"]), 60);
    assert_refused(
        &o,
        took,
        30.0,
        &format!(
            "dsm: error: pair 0,999: the database has minima 0 to {}",
            n - 1
        ),
    );
    let attempts = read(&dir.join("attempts.csv"));
    let (o, _) = dsm(&connect(&["--pairs", "0,1", "--time-limit", "0"]), 60);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(read(&dir.join("attempts.csv")), attempts);
    // minima joined to the unbuckled state (minimum 0) through transition_states.csv
    let rooted = || -> usize {
        let n = rows(&dir.join("minima.csv")).len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], i: usize) -> usize {
            if p[i] != i {
                let r = find(p, p[i]);
                p[i] = r;
            }
            p[i]
        }
        for t in rows(&dir.join("transition_states.csv")) {
            let (a, b) = (t[1].parse().unwrap(), t[2].parse().unwrap());
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            parent[ra] = rb;
        }
        let r0 = find(&mut parent, 0);
        (0..n).filter(|&i| find(&mut parent, i) == r0).count()
    };
    let rooted_before = rooted();
    assert!(rooted_before < rows(&dir.join("minima.csv")).len());
    // with escapes (the default) the connect loop joins them (measured: 30
    // minima, one component, in 3 s); the time limit bounds it
    let run = ["--max-attempts", "3", "--images", "6", "--time-limit", "15"];
    let (o, took) = dsm(&connect(&run), 120);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(took.as_secs_f64() < 60.0, "{took:?}");
    let after_first = rooted();
    assert!(after_first >= rooted_before);
    assert_consistent(&dir);
    assert!(rows(&dir.join("attempts.csv")).len() > attempts.lines().count() - 1);
    let (o, _) = dsm(&connect(&run), 120);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(rooted() >= after_first);
    assert_consistent(&dir);
    check_routes(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `dsm cylinder routes` on a connected survey database: bad input refused;
/// from the unbuckled state (0) to the lowest minimum of its component,
/// `routes.csv` alternates minima and transition states that
/// `transition_states.csv` joins, shares no transition state between
/// routes, and its first route's highest energy is the lowest barrier by an
/// independent oracle (Kruskal: add transition states by height until 0 and
/// the target are joined).
fn check_routes(dir: &Path) {
    let d = dir.display().to_string();
    let (o, took) = dsm(
        &strings(&["cylinder", "routes", "--db", &d, "--count", "0"]),
        60,
    );
    assert_refused(&o, took, 10.0, "dsm: error: --count must be at least 1");
    let none = tmp("routes_none");
    std::fs::create_dir_all(&none).unwrap();
    let (o, took) = dsm(
        &strings(&["cylinder", "routes", "--db", &none.display().to_string()]),
        60,
    );
    assert_refused(
        &o,
        took,
        10.0,
        &format!(
            "dsm: error: {}: no minima.csv (not a landscape database)",
            none.display()
        ),
    );
    let minima = rows(&dir.join("minima.csv"));
    let ts = rows(&dir.join("transition_states.csv"));
    let e = |r: &Vec<String>| -> f64 { r[1].parse().unwrap() };
    let n = minima.len();
    // Kruskal over transition states sorted by their height
    let mut order: Vec<(f64, usize, usize)> = ts
        .iter()
        .map(|t| {
            let (a, b): (usize, usize) = (t[1].parse().unwrap(), t[2].parse().unwrap());
            let h: f64 = t[3]
                .parse::<f64>()
                .unwrap()
                .max(e(&minima[a]))
                .max(e(&minima[b]));
            (h, a, b)
        })
        .collect();
    order.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        if p[i] != i {
            let r = find(p, p[i]);
            p[i] = r;
        }
        p[i]
    }
    let mut joined: Vec<Option<f64>> = vec![None; n];
    joined[0] = Some(e(&minima[0]));
    for &(h, a, b) in &order {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra] = rb;
            let r0 = find(&mut parent, 0);
            for (m, j) in joined.iter_mut().enumerate() {
                if j.is_none() && find(&mut parent, m) == r0 {
                    *j = Some(h);
                }
            }
        }
    }
    let to = (0..n)
        .filter(|&m| joined[m].is_some())
        .min_by(|&x, &y| e(&minima[x]).total_cmp(&e(&minima[y])).then(x.cmp(&y)))
        .unwrap();
    let (o, _) = dsm(
        &strings(&["cylinder", "routes", "--db", &d, "--to", &to.to_string()]),
        60,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let routes = rows(&dir.join("routes.csv"));
    assert!(!routes.is_empty());
    let mut used = std::collections::BTreeSet::new();
    let mut first_top = f64::NEG_INFINITY;
    let mut k = 0;
    while k < routes.len() {
        let route = &routes[k][0];
        let pts: Vec<&Vec<String>> = routes[k..].iter().take_while(|r| &r[0] == route).collect();
        k += pts.len();
        assert_eq!((pts[0][1].as_str(), pts[0][2].as_str()), ("min", "0"));
        assert_eq!(pts.last().unwrap()[2], to.to_string());
        for w in pts.windows(3).step_by(2) {
            assert_eq!(
                (w[0][1].as_str(), w[1][1].as_str(), w[2][1].as_str()),
                ("min", "ts", "min")
            );
            let t = &ts[w[1][2].parse::<usize>().unwrap()];
            let pair = (t[1].as_str(), t[2].as_str());
            let ends = (w[0][2].as_str(), w[2][2].as_str());
            assert!(pair == ends || pair == (ends.1, ends.0), "{w:?} {t:?}");
            assert!(
                used.insert(w[1][2].clone()),
                "transition state {} reused",
                w[1][2]
            );
            let s: Vec<f64> = w.iter().map(|r| r[4].parse().unwrap()).collect();
            assert!(s[0] <= s[1] && s[1] <= s[2], "{w:?}");
        }
        if route == "0" {
            first_top = pts
                .iter()
                .map(|r| r[5].parse::<f64>().unwrap())
                .fold(f64::NEG_INFINITY, f64::max);
        }
    }
    let oracle = joined[to].unwrap();
    assert!((first_top - oracle).abs() < 1e-7, "{first_top} vs {oracle}");
}

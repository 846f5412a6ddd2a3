//! The energy-landscape database (`dsm::landscape::database`): round trips,
//! resumption, torn-file safety and parse errors. Oracles: the records written
//! by hand in each test (exact equality after a save/reopen, since numbers
//! are written in Rust's shortest round-trip form), and hand-written CSV text.

use std::path::PathBuf;

use dsm::landscape::{Database, Minimum, StateKind, TransitionState};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_landscape_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sample(dir: &PathBuf) -> Database {
    let mut db = Database::open_or_create(dir).unwrap();
    let mut m0 = Minimum::new(10.25, 1.0e-3, "0x0");
    m0.extra.insert("lambda".into(), 0.9986);
    let mut m1 = Minimum::new(9.5, 0.1 + 0.2, "1x9");
    m1.rows = 1;
    m1.dimples = 9;
    let mut m2 = Minimum::new(11.0, -2.5e-17, "1x1");
    m2.rows = 1;
    m2.dimples = 1;
    m2.negative_eigenvalues = 0;
    m2.extra.insert("amplitude".into(), 0.125);
    assert_eq!(db.add_minimum(m0).unwrap(), 0);
    assert_eq!(db.add_minimum(m1).unwrap(), 1);
    assert_eq!(db.add_minimum(m2).unwrap(), 2);
    let mut t = TransitionState::new(0, 2, 12.0, 4.0);
    t.path_length = 3.75;
    t.extra.insert("images".into(), 16.0);
    assert_eq!(db.add_transition_state(t).unwrap(), 0);
    assert_eq!(
        db.add_transition_state(TransitionState::new(2, 1, 11.5, 3.0))
            .unwrap(),
        1
    );
    db.record_attempt(0, 1, "failed").unwrap();
    db.save_coordinates(StateKind::Minimum, 1, &[1.0, -0.5, 1e-300, 0.1])
        .unwrap();
    db.save_coordinates(StateKind::TransitionState, 0, &[3.0; 7])
        .unwrap();
    db
}

#[test]
fn save_reopen_gives_identical_records_and_coordinates() {
    let dir = tmp("roundtrip");
    let db = sample(&dir);
    db.save().unwrap();
    let re = Database::open_read_only(&dir).unwrap();
    assert_eq!(re.minima(), db.minima());
    assert_eq!(re.transition_states(), db.transition_states());
    assert_eq!(re.attempts(), db.attempts());
    // barriers are energy_r(TS) - energy_r(min), set by add_transition_state
    assert_eq!(re.transition_states()[0].barrier_from_a, 12.0 - 10.25);
    assert_eq!(re.transition_states()[0].barrier_from_b, 12.0 - 11.0);
    assert_eq!(
        re.load_coordinates(StateKind::Minimum, 1).unwrap(),
        vec![1.0, -0.5, 1e-300, 0.1]
    );
    assert_eq!(
        re.load_coordinates(StateKind::TransitionState, 0).unwrap(),
        vec![3.0; 7]
    );
    // the coordinate file format: "DSMSTATE", u64 count, f64 values (little-endian)
    let bytes = std::fs::read(dir.join("states/min_1.f64")).unwrap();
    assert_eq!(&bytes[..8], b"DSMSTATE");
    assert_eq!(u64::from_le_bytes(bytes[8..16].try_into().unwrap()), 4);
    assert_eq!(bytes.len(), 16 + 8 * 4);
    assert_eq!(f64::from_le_bytes(bytes[24..32].try_into().unwrap()), -0.5);
    // headers as issue 12 specifies them
    let minima = std::fs::read_to_string(dir.join("minima.csv")).unwrap();
    assert!(minima.starts_with("id,energy_r,label,rows,dimples,negative_eigenvalues,"));
    assert_eq!(
        minima.lines().next().unwrap(),
        "id,energy_r,label,rows,dimples,negative_eigenvalues,energy,amplitude,lambda"
    );
    assert_eq!(
        minima.lines().nth(1).unwrap(),
        "0,10.25,0x0,0,0,0,0.001,,0.9986"
    );
    let ts = std::fs::read_to_string(dir.join("transition_states.csv")).unwrap();
    assert!(ts.starts_with("id,min_a,min_b,energy_r,negative_eigenvalues,"));
    let att = std::fs::read_to_string(dir.join("attempts.csv")).unwrap();
    assert_eq!(att, "min_a,min_b,outcome\n0,1,failed\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn resume_appends_with_new_ids_and_remembers_attempts() {
    let dir = tmp("resume");
    sample(&dir).save().unwrap();
    let mut db = Database::open_or_create(&dir).unwrap();
    assert_eq!(db.attempted(1, 0).unwrap().outcome, "failed");
    assert!(db.attempted(0, 2).is_none());
    assert_eq!(db.add_minimum(Minimum::new(9.0, 0.0, "2x9")).unwrap(), 3);
    assert_eq!(
        db.add_transition_state(TransitionState::new(3, 1, 10.0, 0.0))
            .unwrap(),
        2
    );
    db.record_attempt(3, 1, "connected").unwrap();
    db.save().unwrap();
    let re = Database::open_read_only(&dir).unwrap();
    assert_eq!(re.minima().len(), 4);
    assert_eq!(re.minima()[3].label, "2x9");
    assert_eq!(re.transition_states().len(), 3);
    assert_eq!(re.attempts().len(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn connected_follows_chains_of_transition_states() {
    let dir = tmp("connected");
    let mut db = sample(&dir);
    db.add_minimum(Minimum::new(20.0, 0.0, "lonely")).unwrap();
    assert!(db.connected(0, 1)); // 0 - 2 - 1
    assert!(!db.connected(0, 3));
    assert!(!db.connected(0, 99));
    assert_eq!(db.direct_transition_state(1, 2), Some(1));
    assert_eq!(db.direct_transition_state(0, 1), None);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn find_by_uses_energy_window_then_caller_distance() {
    let dir = tmp("find");
    let db = sample(&dir);
    // distance: |dimples - 9| (a stand-in for a symmetry-aware shape distance)
    let dist = |m: &Minimum| Ok((m.dimples as f64 - 9.0).abs());
    assert_eq!(db.find_by(9.6, 0.2, 0.5, dist).unwrap(), Some(1));
    assert_eq!(db.find_by(9.6, 0.05, 0.5, dist).unwrap(), None); // outside the energy window
    assert_eq!(db.find_by(10.5, 0.6, 0.5, dist).unwrap(), None); // 0x0 and 1x1 are too far
    assert_eq!(db.find_minimum(|m| m.label == "1x1"), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn leftover_temporary_files_are_ignored_and_replaced() {
    let dir = tmp("torn");
    sample(&dir).save().unwrap();
    // an interrupted save: half-written temporaries next to the real files
    std::fs::write(dir.join("minima.csv.tmp"), "id,energy_r,la").unwrap();
    std::fs::write(dir.join("states/min_1.f64.tmp"), b"DSMST").unwrap();
    let mut db = Database::open_or_create(&dir).unwrap();
    assert_eq!(db.minima().len(), 3);
    assert_eq!(db.load_coordinates(StateKind::Minimum, 1).unwrap().len(), 4);
    db.add_minimum(Minimum::new(1.0, 1.0, "new")).unwrap();
    db.save().unwrap();
    db.save_coordinates(StateKind::Minimum, 1, &[2.0]).unwrap();
    assert!(!dir.join("minima.csv.tmp").exists());
    assert!(!dir.join("states/min_1.f64.tmp").exists());
    let re = Database::open_read_only(&dir).unwrap();
    assert_eq!(re.minima().len(), 4);
    assert_eq!(
        re.load_coordinates(StateKind::Minimum, 1).unwrap(),
        vec![2.0]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_files_give_errors_with_file_and_line() {
    let cases: [(&str, &str, &str); 6] = [
        (
            "minima.csv",
            "id,energy_r,label,rows,dimples,negative_eigenvalues,energy\n0,1.0,a,0,0,0,1\n1,x,b,0,0,0,1\n",
            "minima.csv line 3: bad number 'x' in column energy_r",
        ),
        (
            "minima.csv",
            "id,energy,label\n",
            "minima.csv line 1: header must start with 'id,energy_r,label,rows,dimples,negative_eigenvalues,energy'",
        ),
        (
            "minima.csv",
            "id,energy_r,label,rows,dimples,negative_eigenvalues,energy\n0,1.0,a,0,0\n",
            "minima.csv line 2: 5 fields, the header has 7",
        ),
        (
            "minima.csv",
            "id,energy_r,label,rows,dimples,negative_eigenvalues,energy\n1,1.0,a,0,0,0,1\n",
            "minima.csv line 2: id 1 out of order, expected 0",
        ),
        (
            "minima.csv",
            "id,energy_r,label,rows,dimples,negative_eigenvalues,energy\n0,1.0,a,-1,0,0,1\n",
            "minima.csv line 2: bad non-negative integer '-1' in column rows",
        ),
        (
            "transition_states.csv",
            "id,min_a,min_b,energy_r,negative_eigenvalues,energy,path_length,barrier_from_a,barrier_from_b\n0,0,5,1,1,1,0,0,0\n",
            "transition_states.csv line 2: minimum 5 does not exist (minima.csv has 1)",
        ),
    ];
    for (k, (file, text, msg)) in cases.iter().enumerate() {
        let dir = tmp(&format!("bad{k}"));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(file), text).unwrap();
        if *file != "minima.csv" {
            std::fs::write(
                dir.join("minima.csv"),
                "id,energy_r,label,rows,dimples,negative_eigenvalues,energy\n0,1,a,0,0,0,1\n",
            )
            .unwrap();
        }
        let e = Database::open_or_create(&dir).unwrap_err();
        assert_eq!(e.status, dsm::Status::InvalidArgument);
        assert!(e.message.contains(msg), "case {k}: {}", e.message);
        std::fs::remove_dir_all(&dir).unwrap();
    }
    // a truncated coordinate file
    let dir = tmp("badstate");
    let db = sample(&dir);
    let p = dir.join("states/min_1.f64");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() - 3]).unwrap();
    let e = db.load_coordinates(StateKind::Minimum, 1).unwrap_err();
    assert!(e.message.contains("header says 4 values"), "{}", e.message);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_records_are_rejected_before_they_reach_disk() {
    let dir = tmp("reject");
    let mut db = sample(&dir);
    assert!(db.add_minimum(Minimum::new(f64::NAN, 0.0, "a")).is_err());
    assert!(db.add_minimum(Minimum::new(1.0, 0.0, "a,b")).is_err());
    let mut m = Minimum::new(1.0, 0.0, "a");
    m.extra.insert("energy_r".into(), 1.0);
    assert!(db.add_minimum(m).is_err());
    assert!(db
        .add_transition_state(TransitionState::new(0, 7, 1.0, 0.0))
        .is_err());
    assert!(db.record_attempt(0, 1, "").is_err());
    assert!(db.save_coordinates(StateKind::Minimum, 9, &[1.0]).is_err());
    assert!(db
        .save_coordinates(StateKind::Minimum, 0, &[f64::INFINITY])
        .is_err());
    assert_eq!(db.minima().len(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

//! A small end-to-end landscape survey (`dsm::scenes::cylinder::survey`) on a
//! coarse short cylinder (A0 = 0.4, 3 edges per classical wavelength, 85 x 13
//! nodes, λ = 0.9984): it must find the unbuckled state, a dimpled minimum
//! and a first-order saddle between them, store them in the landscape
//! database, connect every minimum it stores into one component, and skip
//! everything on a resumed run. The oracles are
//! independent of the survey's own checks: a dense eigen-decomposition of
//! the exact Hessian at the stored coordinates (index 0 at minima, exactly 1
//! at the saddle), the gradient there, and the energy ordering a saddle
//! between two minima must have.

use dsm::landscape::{Database, StateKind};
use dsm::progress::Silent;
use dsm::scenes::cylinder::survey::{escape, survey, EscapeOptions, SurveyOptions};
use dsm::scenes::cylinder::{CylinderScene, EndRings};
use dsm::solve::Objective;

fn dense_negative_count(h: faer::sparse::SparseColMat<usize, f64>) -> (usize, f64) {
    let eigs = h
        .to_dense()
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .unwrap();
    let scale = eigs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (
        eigs.iter().filter(|&&l| l < -1e-10 * scale).count(),
        eigs[0],
    )
}

/// The dimpled end of a transition state whose other end is `unbuckled`.
fn ts_other_dimpled(ts: &dsm::landscape::TransitionState, unbuckled: usize) -> usize {
    if ts.min_a == unbuckled {
        ts.min_b
    } else {
        ts.min_a
    }
}

#[test]
fn small_survey_finds_unbuckled_dimple_and_saddle_and_resumes() {
    // one held ring per end (pinned): the scene this test was sized for;
    // the default two-ring clamp is stiffer and needs a larger end shortening
    let scene = CylinderScene {
        aspect: 0.4,
        resolution: 3.0,
        lambda: 0.9984,
        ends: EndRings::Pinned,
        ..Default::default()
    };
    let mut cyl = scene.build().unwrap();
    let dir = std::env::temp_dir().join(format!("dsm_cyl_survey_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opt = SurveyOptions {
        probe_z: vec![0.5],
        chain: 1,
        modes: 0,
        random: 0,
        images: 8,
        ..Default::default()
    };
    let mut db = Database::open_or_create(&dir).unwrap();
    let report = survey(&mut cyl, &mut db, &opt, &Silent).unwrap();
    assert!(!report.paths.is_empty() && !report.probes.is_empty());
    let minima = db.minima().to_vec();
    let unbuckled = minima
        .iter()
        .find(|m| m.label == "0")
        .expect("unbuckled state");
    assert!(minima.iter().any(|m| m.dimples >= 1), "{minima:?}");
    // the survey connects what it stores: one component, nothing reported
    // unconnected, and every stored transition state of index 1 (dense oracle)
    assert_eq!(db.component_count(), 1, "{:?}", db.transition_states());
    assert!(report.unconnected.is_empty(), "{:?}", report.unconnected);
    let p = cyl.problem();
    for t in db.transition_states() {
        let x = db
            .load_coordinates(StateKind::TransitionState, t.id)
            .unwrap();
        let (neg, _) = dense_negative_count(p.hessian(&x).unwrap());
        assert_eq!(neg, 1, "transition state {} has index {neg}", t.id);
    }
    for m in &minima {
        let x = db.load_coordinates(StateKind::Minimum, m.id).unwrap();
        let (neg, low) = dense_negative_count(p.hessian(&x).unwrap());
        assert_eq!(
            neg, 0,
            "minimum {} ({}) has {neg} negative eigenvalues",
            m.id, m.label
        );
        assert!(low > 0.0);
        assert_eq!(m.negative_eigenvalues, 0);
    }
    // a first-order saddle between the unbuckled state and a dimpled minimum
    let ts = db
        .transition_states()
        .iter()
        .find(|t| {
            let other = if t.min_a == unbuckled.id {
                t.min_b
            } else {
                t.min_a
            };
            (t.min_a == unbuckled.id || t.min_b == unbuckled.id) && minima[other].dimples >= 1
        })
        .expect("a transition state from the unbuckled state to a dimpled one")
        .clone();
    let x = db
        .load_coordinates(StateKind::TransitionState, ts.id)
        .unwrap();
    let (neg, _) = dense_negative_count(p.hessian(&x).unwrap());
    assert_eq!(neg, 1, "saddle index");
    let mut g = vec![0.0; x.len()];
    let e = p.value_gradient(&x, &mut g).unwrap();
    let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // band tolerance 2e-3 kb / t
    assert!(gmax <= 2e-3 * cyl.kb / cyl.thickness, "saddle force {gmax}");
    assert!((cyl.energy_r(e) - ts.energy_r).abs() < 1e-9);
    assert!(ts.energy_r > minima[ts.min_a].energy_r && ts.energy_r > minima[ts.min_b].energy_r);
    assert!((ts.barrier_from_a - (ts.energy_r - minima[ts.min_a].energy_r)).abs() < 1e-12);
    // the route profile (Fig. 3.12B) from the unbuckled state to that
    // saddle's dimpled minimum: s starts at 0 and grows; on each one-step
    // route (one exists: that saddle joins the two), the saddle's s is the stored
    // `s_from_unbuckled` and the route's one-step length the stored
    // `path_length` (both computed when the saddle was stored)
    {
        use dsm::scenes::cylinder::routes::{route_profiles, routes_csv, ROUTES_HEADER};
        let dimpled = ts_other_dimpled(&ts, unbuckled.id);
        let profiles = route_profiles(&cyl, &db, unbuckled.id, dimpled, 3).unwrap();
        assert!(!profiles.is_empty());
        for pr in &profiles {
            assert_eq!((pr[0].id, pr[0].s), (unbuckled.id, 0.0));
            assert_eq!(pr.last().unwrap().id, dimpled);
            assert!(pr.windows(2).all(|w| w[1].s > w[0].s), "{pr:?}");
        }
        let direct: Vec<_> = profiles.iter().filter(|pr| pr.len() == 3).collect();
        assert!(!direct.is_empty(), "{profiles:?}");
        for pr in direct {
            let t = &db.transition_states()[pr[1].id];
            let s0 = t.extra["s_from_unbuckled"];
            assert!((pr[1].s - s0).abs() <= 1e-9 * s0, "{} {s0}", pr[1].s);
            assert!((pr[2].s - t.path_length).abs() <= 1e-9 * t.path_length);
            assert_eq!(pr[1].energy_r, t.energy_r);
        }
        let csv = routes_csv(&profiles);
        assert!(csv.starts_with(ROUTES_HEADER));
        assert_eq!(
            csv.lines().count(),
            1 + profiles.iter().map(Vec::len).sum::<usize>()
        );
        assert!(route_profiles(&cyl, &db, unbuckled.id, 999, 1).is_err());
    }
    // eigenvector following (a second, single-ended method) from the middle
    // of the straight band between the saddle's minima, along the band: it
    // must end on a first-order saddle too (dense oracle as above)
    let xa = db.load_coordinates(StateKind::Minimum, ts.min_a).unwrap();
    let xb = db.load_coordinates(StateKind::Minimum, ts.min_b).unwrap();
    let mid: Vec<f64> = xa.iter().zip(&xb).map(|(a, b)| 0.5 * (a + b)).collect();
    let d: Vec<f64> = xb.iter().zip(&xa).map(|(b, a)| b - a).collect();
    let opt_f = dsm::scenes::cylinder::saddles::follow_options(&cyl, 150);
    let f = dsm::path::follow::follow(p, &mid, &d, &opt_f).unwrap();
    assert!(
        f.converged,
        "follow: {} iterations, gmax {:.1e}, {} negative",
        f.iterations, f.grad_max, f.index
    );
    let (neg, _) = dense_negative_count(p.hessian(&f.x).unwrap());
    assert_eq!(neg, 1, "followed saddle index");
    let mut gf = vec![0.0; f.x.len()];
    p.value_gradient(&f.x, &mut gf).unwrap();
    assert!(gf.iter().all(|v| v.abs() <= opt_f.tol));
    // it lies above both minima (which saddle it finds from so crude a start
    // is not fixed: 3.621245 and 3.628762 in two versions, the band's 3.621271)
    let ef = cyl.energy_r(f.energy);
    assert!(ef > minima[ts.min_a].energy_r && ef > minima[ts.min_b].energy_r);
    // started 0.3 t off the band's saddle (along a fixed pseudo-random
    // direction) it ends on a first-order saddle above both minima (dense
    // oracle). Which one is not fixed: until the factorisations ran with a
    // fixed thread count it came back to the band's saddle (3.62124523 E_r);
    // since, rounding-level differences send it to one 0.0146 E_r higher
    // (3.63585713) after 176 iterations: the start lies between the two.
    let off: Vec<f64> = (0..x.len())
        .map(|i| ((i as f64 + 1.0) * 0.754_877_666).fract() - 0.5)
        .collect();
    let omax = off.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let start: Vec<f64> = x
        .iter()
        .zip(&off)
        .map(|(a, o)| a + 0.3 * cyl.thickness * o / omax)
        .collect();
    let opt_back = dsm::scenes::cylinder::saddles::follow_options(&cyl, 400);
    let back = dsm::path::follow::follow(p, &start, &off, &opt_back).unwrap();
    assert!(back.converged, "{} iterations", back.iterations);
    assert_eq!(dense_negative_count(p.hessian(&back.x).unwrap()).0, 1);
    let eb = cyl.energy_r(back.energy);
    assert!(eb > minima[ts.min_a].energy_r && eb > minima[ts.min_b].energy_r);
    // escape searches out of the dimpled minimum (mode 0, both sides): one
    // record per search; whatever they store is a first-order saddle above
    // a minimum it joins (dense oracle); a rerun skips both searches
    let dimpled = ts_other_dimpled(&ts, unbuckled.id);
    let esc = EscapeOptions {
        minima: vec![dimpled],
        modes: 1,
        max_iterations: 150,
    };
    let before = db.transition_states().len();
    let recs = escape(&mut cyl, &mut db, &opt, &esc, &Silent).unwrap();
    assert_eq!(recs.len(), 2, "{recs:?}");
    let p = cyl.problem();
    for r in &recs {
        assert!(r.energy_r.is_finite() && r.minimum == dimpled && r.mode == 0);
        if let Some(id) = r.ts {
            let t = &db.transition_states()[id];
            let x = db.load_coordinates(StateKind::TransitionState, id).unwrap();
            assert_eq!(dense_negative_count(p.hessian(&x).unwrap()).0, 1);
            let lo = db.minima()[t.min_a]
                .energy_r
                .min(db.minima()[t.min_b].energy_r);
            assert!(t.energy_r > lo);
        } else {
            // a converged first-order saddle is stored or matched unless
            // both its descents end in one minimum (or a descent fails)
            assert!(
                [
                    "not-converged",
                    "descends-to-one-minimum",
                    "descent-not-minimum"
                ]
                .iter()
                .any(|w| r.outcome.starts_with(w)),
                "{r:?}"
            );
        }
    }
    assert!(recs.iter().any(|r| r.ts.is_some()), "{recs:?}");
    assert!(db.transition_states().len() >= before);
    let again = escape(&mut cyl, &mut db, &opt, &esc, &Silent).unwrap();
    assert!(again.is_empty());
    // the connection engine's escape out of the same minimum (the
    // cylinder's `System::escape_search`, one mode) repeats those two
    // searches: each saddle the survey stored is matched, nothing is added
    {
        use dsm::landscape::connect::{ConnectOptions, Connector, SaddleResult};
        use dsm::scenes::cylinder::system::{CylinderSystem, SystemOptions};
        let sys = CylinderSystem::new(&cyl, SystemOptions::default()).unwrap();
        let copt = ConnectOptions {
            escape_modes: 1,
            ..Default::default()
        };
        let nts = db.transition_states().len();
        let mut c = Connector::new(&sys, &mut db, copt, &Silent).unwrap();
        let rep = c.escape(dimpled).unwrap();
        assert_eq!(rep.pair, (dimpled, dimpled));
        assert_eq!(rep.saddles.len(), 2, "{rep:?}");
        for (r, s) in recs.iter().zip(&rep.saddles) {
            match r.ts {
                Some(id) => assert_eq!(s.result, SaddleResult::Known(id), "{r:?} {s:?}"),
                None => assert!(!matches!(s.result, SaddleResult::Stored(_)), "{s:?}"),
            }
        }
        drop(c);
        assert_eq!(db.transition_states().len(), nts);
        let last = db.attempts().last().unwrap();
        assert_eq!((last.min_a, last.min_b), (dimpled, dimpled));
    }
    // resume: the same survey again does no new work and adds nothing
    let (nm, nt) = (db.minima().len(), db.transition_states().len());
    drop(db);
    let mut db = Database::open_or_create(&dir).unwrap();
    assert_eq!((db.minima().len(), db.transition_states().len()), (nm, nt));
    let again = survey(&mut cyl, &mut db, &opt, &Silent).unwrap();
    assert_eq!(again.skipped_seeds, 2);
    assert!(again.paths.is_empty());
    assert_eq!((db.minima().len(), db.transition_states().len()), (nm, nt));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A one-point phase diagram (paths off) with a ring-pattern seed: the point's
/// lowest minimum is the lowest of its database, every stored minimum is a
/// true minimum (an unshifted sparse Cholesky of its exact Hessian succeeds,
/// i.e. the Hessian is positive definite; independent of the survey's
/// Lanczos check), the pattern seed of a
/// ring of dimples relaxes to a dimpled minimum, no transition state is
/// stored, `phase.csv` holds the row beside a row of another grid point that
/// was already there, a resumed run adds nothing and replaces its row in
/// place, and a foreign file named `phase.csv` is refused.
#[test]
fn phase_point_reports_lowest_minimum_without_paths_and_resumes() {
    use dsm::scenes::cylinder::phase::{phase_diagram, point_dir, PHASE_HEADER};
    let base = CylinderScene {
        resolution: 3.0,
        ends: EndRings::Pinned,
        ..Default::default()
    };
    let dir = std::env::temp_dir().join(format!("dsm_cyl_phase_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opt = SurveyOptions {
        probe_z: vec![],
        chain: 0,
        modes: 0,
        random: 0,
        patterns: vec![(1, 8)],
        ..Default::default()
    };
    // a row of another grid point, already in the file, must survive the run
    std::fs::create_dir_all(&dir).unwrap();
    let foreign = "9,0.95,10,1,0,1.000000,1.000000,1.0";
    std::fs::write(
        dir.join("phase.csv"),
        format!("{PHASE_HEADER}\n{foreign}\n"),
    )
    .unwrap();
    let points = phase_diagram(&base, &[0.4], &[0.9984], &opt, &dir, &Silent).unwrap();
    assert_eq!(points.len(), 1);
    let pt = &points[0];
    let db = Database::open_read_only(point_dir(&dir, 0.4, 0.9984)).unwrap();
    assert!(db.transition_states().is_empty(), "paths were off");
    let minima = db.minima().to_vec();
    assert!(minima.iter().any(|m| m.label == "0"));
    assert!(
        minima.iter().any(|m| m.dimples >= 1),
        "the ring seed relaxed to a dimpled minimum: {minima:?}"
    );
    let lowest = minima
        .iter()
        .map(|m| m.energy_r)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(pt.global_energy_r, lowest);
    assert_eq!(pt.minima, minima.len());
    let cyl = CylinderScene {
        aspect: 0.4,
        lambda: 0.9984,
        ..base.clone()
    }
    .build()
    .unwrap();
    for m in &minima {
        let x = db.load_coordinates(StateKind::Minimum, m.id).unwrap();
        let h = cyl.problem().hessian(&x).unwrap();
        assert!(
            dsm::cholesky::factor(&h, 0.0, None).is_some(),
            "minimum {} ({}) is not positive definite",
            m.id,
            m.label
        );
    }
    let csv = std::fs::read_to_string(dir.join("phase.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines, [PHASE_HEADER, foreign, pt.csv_row().as_str()]);
    drop(db);
    let again = phase_diagram(&base, &[0.4], &[0.9984], &opt, &dir, &Silent).unwrap();
    assert_eq!(again[0].minima, pt.minima);
    assert_eq!(again[0].global_label, pt.global_label);
    // the resumed point's row is replaced in place, not appended
    let csv = std::fs::read_to_string(dir.join("phase.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines, [PHASE_HEADER, foreign, again[0].csv_row().as_str()]);
    // a deeper pattern seed is a new seed of the resumed point (its own name
    // in seeds_done.txt); a depth that is not finite and > 0 is refused
    let deeper = SurveyOptions {
        pattern_depth: 6.0,
        ..opt.clone()
    };
    phase_diagram(&base, &[0.4], &[0.9984], &deeper, &dir, &Silent).unwrap();
    let seeds =
        std::fs::read_to_string(point_dir(&dir, 0.4, 0.9984).join("seeds_done.txt")).unwrap();
    let names: Vec<&str> = seeds
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert_eq!(names, ["pattern1x8", "pattern1x8-depth6"], "{seeds}");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let o = SurveyOptions {
            pattern_depth: bad,
            ..opt.clone()
        };
        let e = phase_diagram(&base, &[0.4], &[0.9984], &o, &dir, &Silent).unwrap_err();
        assert!(e.message.contains("depth"), "{}", e.message);
    }
    // a file that is not a phase table is not overwritten
    std::fs::write(dir.join("phase.csv"), "something,else\n").unwrap();
    let e = phase_diagram(&base, &[0.4], &[0.9984], &opt, &dir, &Silent).unwrap_err();
    assert!(e.message.contains("header"), "{}", e.message);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Records the progress notes of a run.
#[derive(Default)]
struct Notes(std::sync::Mutex<Vec<String>>);

impl dsm::progress::Progress for Notes {
    fn note(&self, message: &str) {
        self.0.lock().unwrap().push(message.to_string());
    }
}

/// Writes a state file in the documented format (`DSMSTATE`, a little-endian
/// `u64` count, the `f64` values), independently of the library's writer.
fn write_state_file(path: &std::path::Path, x: &[f64]) {
    let mut b = b"DSMSTATE".to_vec();
    b.extend_from_slice(&(x.len() as u64).to_le_bytes());
    for v in x {
        b.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, b).unwrap();
}

/// A probe killed mid-way resumes at its last accepted step. Oracle: the same
/// survey run without interruption. The probe is stopped after step 3 through
/// `probe_resumable`'s step hook (its samples 0–3 must equal the uninterrupted
/// run's), its checkpoint written in the documented format
/// (`probes_in_progress/<seed>/profile.txt` and `state_3.f64`) into a fresh
/// database, and the survey run there: it must say it resumed, take the
/// checkpoint's rows for the samples before the resumed step (one energy is
/// marked to prove it), give bit for bit the uninterrupted run's later
/// samples and released minimum, and remove the checkpoint.
#[test]
fn a_probe_killed_mid_way_resumes_at_its_last_step() {
    let scene = CylinderScene {
        aspect: 0.4,
        resolution: 3.0,
        lambda: 0.9984,
        ends: EndRings::Pinned,
        ..Default::default()
    };
    let opt = SurveyOptions {
        probe_z: vec![0.5],
        chain: 0,
        modes: 0,
        random: 0,
        patterns: vec![],
        paths: false,
        ..Default::default()
    };
    let base = std::env::temp_dir().join(format!("dsm_probe_resume_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (dir_a, dir_b) = (base.join("a"), base.join("b"));
    // uninterrupted
    let mut cyl = scene.build().unwrap();
    let mut db = Database::open_or_create(&dir_a).unwrap();
    let whole = survey(&mut cyl, &mut db, &opt, &Silent).unwrap();
    assert_eq!(whole.probes.len(), 1, "{:?}", whole.probes);
    let rec_a = whole.probes[0].clone();
    assert!(
        rec_a.s.len() > 5,
        "the probe must run past step 3: {rec_a:?}"
    );
    let unbuckled = db.load_coordinates(StateKind::Minimum, 0).unwrap();
    let minima_a: Vec<f64> = db.minima().iter().map(|m| m.energy_r).collect();
    drop(db);
    // stopped after step 3
    let z = 0.5 * scene.length();
    let mut samples = Vec::new();
    let mut at = None;
    let mut stop = |c: &dsm::scenes::cylinder::Cylinder,
                    step: &dsm::scenes::cylinder::states::ProbeStep,
                    p: &dsm::scenes::cylinder::states::ProbeSample| {
        samples.push((c.path_s(&p.state, &unbuckled)?, p.energy_r, p.force));
        at = Some(step.clone());
        Ok(step.step < 3)
    };
    let cut = dsm::scenes::cylinder::states::probe_resumable(
        &mut cyl, &unbuckled, 0.0, z, None, &mut stop, &Silent,
    )
    .unwrap();
    assert!(cut.is_none(), "a stopped probe returns no result");
    let at = at.unwrap();
    assert_eq!((at.step, samples.len()), (3, 3));
    for (k, (s, e, f)) in samples.iter().enumerate() {
        assert_eq!(
            (*s, *e, *f),
            (rec_a.s[k + 1], rec_a.energy_r[k + 1], rec_a.force[k + 1])
        );
    }
    // its checkpoint, with sample 1's energy marked
    let ck = dir_b.join("probes_in_progress").join("probe-z0.5");
    std::fs::create_dir_all(&ck).unwrap();
    write_state_file(&ck.join("state_3.f64"), &at.y);
    let mut profile = format!("from 0\nstep 3\npushed {}\n", u8::from(at.pushed));
    let mark = 12345.0;
    for k in 0..=3 {
        let e = if k == 1 { mark } else { rec_a.energy_r[k] };
        profile.push_str(&format!(
            "{:.17e} {:.17e} {:.17e}\n",
            rec_a.s[k], e, rec_a.force[k]
        ));
    }
    std::fs::write(ck.join("profile.txt"), profile).unwrap();
    let mut db = Database::open_or_create(&dir_b).unwrap();
    let notes = Notes::default();
    let resumed = survey(&mut cyl, &mut db, &opt, &notes).unwrap();
    let notes = notes.0.into_inner().unwrap();
    assert!(
        notes.iter().any(|n| n.contains("resumed at step 3")),
        "{notes:?}"
    );
    let rec_b = &resumed.probes[0];
    assert_eq!(
        rec_b.energy_r[1], mark,
        "the samples before step 3 come from the checkpoint"
    );
    let mut expected = rec_a.clone();
    expected.energy_r[1] = mark;
    assert_eq!(rec_b, &expected);
    let minima_b: Vec<f64> = db.minima().iter().map(|m| m.energy_r).collect();
    assert_eq!(minima_b, minima_a);
    assert!(
        !ck.exists(),
        "the checkpoint is removed once the seed is done"
    );
    // a checkpoint of another minimum is refused with its folder named
    drop(db);
    let dir_c = base.join("c");
    let ck = dir_c.join("probes_in_progress").join("probe-z0.5");
    std::fs::create_dir_all(&ck).unwrap();
    write_state_file(&ck.join("state_3.f64"), &at.y);
    std::fs::write(
        ck.join("profile.txt"),
        "from 7\nstep 3\npushed 0\n0 0 0\n0 0 0\n0 0 0\n0 0 0\n",
    )
    .unwrap();
    let mut db = Database::open_or_create(&dir_c).unwrap();
    let e = survey(&mut cyl, &mut db, &opt, &Silent)
        .unwrap_err()
        .to_string();
    assert!(e.contains("probe-z0.5") && e.contains("minimum 7"), "{e}");
    let _ = std::fs::remove_dir_all(&base);
}

//! Lowest-route barriers (`dsm::landscape::barriers::{lowest_route,
//! well_escape, escape_barrier}`) against a brute-force oracle: on random
//! small transition-state graphs (multi-edges, self-loops, transition states
//! below their minima), every simple path between the two sets is
//! enumerated and the lowest highest energy taken (a transition state counts
//! at least at its two minima's energies, a self-loop not at all).

use dsm::landscape::barriers::{
    distinct_routes, escape_barrier, lowest_path_energies, lowest_route, well_escape,
};
use dsm::landscape::{Database, Minimum, TransitionState};
use dsm::mesh::XorShift;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_routes_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A random database: `n` minima with energies in [0, 10) (some repeated),
/// `t` transition states between random pairs with energies in [0, 14).
fn random_db(dir: &std::path::Path, rng: &mut XorShift, n: usize, t: usize) -> Database {
    let mut db = Database::open_or_create(dir).unwrap();
    let mut energies: Vec<f64> = Vec::new();
    for _ in 0..n {
        let e = if !energies.is_empty() && rng.next_f64() < 0.15 {
            energies[(rng.next_f64() * energies.len() as f64) as usize]
        } else {
            (10.0 * rng.next_f64() * 8.0).round() / 8.0
        };
        energies.push(e);
        db.add_minimum(Minimum::new(e, e, "m")).unwrap();
    }
    for _ in 0..t {
        let a = (rng.next_f64() * n as f64) as usize;
        let b = (rng.next_f64() * n as f64) as usize;
        let e = (14.0 * rng.next_f64() * 8.0).round() / 8.0;
        db.add_transition_state(TransitionState::new(a, b, e, e))
            .unwrap();
    }
    db
}

/// Effective height of transition state `t`: at least its minima's energies.
fn height(db: &Database, t: usize) -> f64 {
    let ts = &db.transition_states()[t];
    let m = db.minima();
    ts.energy_r
        .max(m[ts.min_a].energy_r)
        .max(m[ts.min_b].energy_r)
}

/// Brute force: the lowest highest energy over all simple paths from any
/// minimum of `from` to any of `to` (a path of one minimum: its energy).
fn oracle(db: &Database, from: &[usize], to: &[usize]) -> Option<f64> {
    oracle_without(db, from, to, &[])
}

/// [`oracle`] on the graph without the transition states `excluded`.
fn oracle_without(db: &Database, from: &[usize], to: &[usize], excluded: &[usize]) -> Option<f64> {
    fn dfs(
        db: &Database,
        excluded: &[usize],
        at: usize,
        top: f64,
        seen: &mut Vec<bool>,
        to: &[usize],
        best: &mut Option<f64>,
    ) {
        if to.contains(&at) && best.is_none_or(|b| top < b) {
            *best = Some(top);
        }
        for t in db.transition_states() {
            if t.min_a == t.min_b || excluded.contains(&t.id) {
                continue;
            }
            let next = if t.min_a == at {
                t.min_b
            } else if t.min_b == at {
                t.min_a
            } else {
                continue;
            };
            if !seen[next] {
                seen[next] = true;
                dfs(
                    db,
                    excluded,
                    next,
                    top.max(height(db, t.id)),
                    seen,
                    to,
                    best,
                );
                seen[next] = false;
            }
        }
    }
    let mut best = None;
    for &s in from {
        let mut seen = vec![false; db.minima().len()];
        seen[s] = true;
        dfs(
            db,
            excluded,
            s,
            db.minima()[s].energy_r,
            &mut seen,
            to,
            &mut best,
        );
    }
    best
}

/// The route is a real path of the graph from `from` to `to` whose highest
/// point is its `energy`, set by its `saddle`.
fn check_route(db: &Database, r: &dsm::landscape::barriers::Route, from: &[usize], to: &[usize]) {
    assert!(from.contains(&r.from()) && to.contains(&r.to()), "{r:?}");
    assert_eq!(r.transition_states.len() + 1, r.minima.len());
    let mut top = db.minima()[r.from()].energy_r;
    for (k, &t) in r.transition_states.iter().enumerate() {
        let ts = &db.transition_states()[t];
        let (p, q) = (r.minima[k], r.minima[k + 1]);
        assert!(
            (ts.min_a, ts.min_b) == (p, q) || (ts.min_a, ts.min_b) == (q, p),
            "{r:?}"
        );
        top = top.max(height(db, t));
    }
    assert_eq!(top, r.energy, "{r:?}");
    match r.saddle {
        Some(s) => {
            assert!(r.transition_states.contains(&s));
            assert_eq!(height(db, s), r.energy);
        }
        None => assert!(r.transition_states.is_empty()),
    }
}

fn random_set(rng: &mut XorShift, n: usize) -> Vec<usize> {
    let mut s: Vec<usize> = (0..n).filter(|_| rng.next_f64() < 0.3).collect();
    if s.is_empty() {
        s.push((rng.next_f64() * n as f64) as usize);
    }
    s
}

#[test]
fn lowest_routes_between_sets_match_brute_force() {
    let mut rng = XorShift::new(2024);
    let dir = tmp("sets");
    let mut routes = 0;
    for case in 0..300 {
        let n = 2 + case % 7;
        let t = (rng.next_f64() * 14.0) as usize;
        let _ = std::fs::remove_dir_all(&dir);
        let db = random_db(&dir, &mut rng, n, t);
        let (from, to) = (random_set(&mut rng, n), random_set(&mut rng, n));
        let got = lowest_route(&db, &from, &to);
        assert_eq!(
            got.as_ref().map(|r| r.energy),
            oracle(&db, &from, &to),
            "case {case}"
        );
        if let Some(r) = got {
            check_route(&db, &r, &from, &to);
            routes += 1;
        }
        // one source: the per-minimum energies agree with the oracle too
        for (j, e) in lowest_path_energies(&db, from[0]).iter().enumerate() {
            assert_eq!(*e, oracle(&db, &from[..1], &[j]), "case {case} minimum {j}");
        }
    }
    assert!(routes > 150, "only {routes} connected cases");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn well_escapes_match_brute_force() {
    let mut rng = XorShift::new(77);
    let dir = tmp("wells");
    let mut escapes = 0;
    for case in 0..300 {
        let n = 2 + case % 7;
        let t = (rng.next_f64() * 14.0) as usize;
        let _ = std::fs::remove_dir_all(&dir);
        let db = random_db(&dir, &mut rng, n, t);
        let well = random_set(&mut rng, n);
        let m = db.minima();
        let bottom = *well
            .iter()
            .min_by(|&&x, &&y| m[x].energy_r.total_cmp(&m[y].energy_r).then(x.cmp(&y)))
            .unwrap();
        let lower: Vec<usize> = (0..n)
            .filter(|j| !well.contains(j) && m[*j].energy_r < m[bottom].energy_r)
            .collect();
        let expected = oracle(&db, &[bottom], &lower);
        let got = well_escape(&db, &well);
        assert_eq!(
            got.as_ref().map(|w| w.route.energy),
            expected,
            "case {case}"
        );
        if let Some(w) = got {
            assert_eq!(w.bottom, bottom);
            assert_eq!(w.barrier, w.route.energy - m[bottom].energy_r);
            assert!(w.barrier >= 0.0);
            check_route(&db, &w.route, &[bottom], &lower);
            escapes += 1;
        }
        // a single minimum: escape_barrier is the well of one
        let e = escape_barrier(&db, well[0]);
        let lower1: Vec<usize> = (0..n)
            .filter(|j| m[*j].energy_r < m[well[0]].energy_r)
            .collect();
        assert_eq!(
            e.map(|e| e.saddle_energy),
            oracle(&db, &well[..1], &lower1),
            "case {case}"
        );
    }
    assert!(escapes > 50, "only {escapes} escapes");
    assert!(well_escape(&Database::open_or_create(&dir).unwrap(), &[]).is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `escape_table` on a hand-made database where the lowest saddle next to
/// a minimum leads to higher ground: A (1.0) has its lowest adjacent saddle
/// at 1.3 towards D (1.2), which only reaches lower ground over 3.0; its
/// way down is the saddle at 2.0 to B (0.5). So `escape_barrier_r` (the
/// adjacent bound) is 0.3 and the graph's escape barrier 1.0; C (0.0) is
/// reached over the same 2.0, and the lowest minimum wins the tie. C is
/// the global minimum: no graph escape. D escapes to A over 1.3. E (4.0) is
/// isolated.
#[test]
fn escape_table_reads_escapes_off_the_graph() {
    let dir = tmp("escape_table");
    let mut db = Database::open_or_create(&dir).unwrap();
    for (e, l) in [(1.0, "A"), (0.5, "B"), (0.0, "C"), (1.2, "D"), (4.0, "E")] {
        db.add_minimum(Minimum::new(e, e, l)).unwrap();
    }
    for (a, b, e) in [(0, 3, 1.3), (3, 2, 3.0), (0, 1, 2.0), (1, 2, 1.5)] {
        db.add_transition_state(TransitionState::new(a, b, e, e))
            .unwrap();
    }
    let text = dsm::landscape::barriers::escape_table(&db);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], dsm::landscape::barriers::ESCAPE_TABLE_HEADER);
    assert_eq!(
        lines[1],
        "0,A,1.00000000,2,0,1.30000000,0.30000000,1.00000000,2"
    );
    // B: adjacent saddles 2.0 (to A) and 1.5 (to C); down to C over 1.5
    assert_eq!(
        lines[2],
        "1,B,0.50000000,2,3,1.50000000,1.00000000,1.00000000,2"
    );
    assert_eq!(lines[3], "2,C,0.00000000,2,3,1.50000000,1.50000000,,");
    // D: lowest adjacent 1.3, to A, which is lower: the graph agrees
    assert_eq!(
        lines[4],
        "3,D,1.20000000,2,0,1.30000000,0.10000000,0.10000000,0"
    );
    assert_eq!(lines[5], "4,E,4.00000000,0,,,,,");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `distinct_routes` against the brute-force oracle: the k-th route's
/// highest energy is the lowest over all simple paths that avoid every
/// transition state of the routes before it; the routes share no
/// transition state; fewer than asked only when no such path is left (or a
/// route has no step).
#[test]
fn distinct_routes_match_brute_force_without_earlier_steps() {
    let mut rng = XorShift::new(77);
    let dir = tmp("distinct");
    let mut second = 0;
    for case in 0..300 {
        let n = 2 + case % 7;
        let t = (rng.next_f64() * 16.0) as usize;
        let _ = std::fs::remove_dir_all(&dir);
        let db = random_db(&dir, &mut rng, n, t);
        let (from, to) = (random_set(&mut rng, n), random_set(&mut rng, n));
        let routes = distinct_routes(&db, &from, &to, 3);
        let mut used: Vec<usize> = Vec::new();
        for r in &routes {
            assert_eq!(
                Some(r.energy),
                oracle_without(&db, &from, &to, &used),
                "case {case}"
            );
            check_route(&db, r, &from, &to);
            assert!(
                r.transition_states.iter().all(|t| !used.contains(t)),
                "case {case}"
            );
            used.extend(&r.transition_states);
        }
        let stepless = routes
            .last()
            .is_some_and(|r| r.transition_states.is_empty());
        if routes.len() < 3 && !stepless {
            assert_eq!(oracle_without(&db, &from, &to, &used), None, "case {case}");
        }
        if routes.len() >= 2 {
            second += 1;
        }
    }
    assert!(second > 50, "only {second} cases with a second route");
    assert!(distinct_routes(&Database::open_or_create(&dir).unwrap(), &[0], &[1], 0).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

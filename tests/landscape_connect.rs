//! The connection engine (`dsm::landscape::connect`) on analytic landscapes
//! whose minima and saddles are known independently: Müller–Brown
//! (literature values), a curved valley with two saddles and an intermediate
//! minimum (closed form, `connect_common::valley`), and 30 rotated double
//! wells with dense clusters of Hessian eigenvalues (closed form,
//! `connect_common::Wells`); every stored transition state is checked to
//! have index 1 by a dense eigen-decomposition (nalgebra). Also the gap
//! choice on a hand-made database and the saddle search's cost counts.

mod connect_common;
mod path_common;
use connect_common::*;

use dsm::landscape::connect::{gap, Analytic, ConnectOptions, Connector, Outcome, Stop};
use dsm::landscape::{Database, Minimum, StateKind, TransitionState};
use dsm::path::dneb::DnebOptions;
use dsm::path::hybrid::{self, HybridOptions};
use dsm::progress::Silent;
use dsm::solve::{Counted, Objective};

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Every stored transition state: its coordinates, and index 1 by a dense
/// eigen-decomposition of `hessian(x)`.
fn check_stored_saddles(
    db: &Database,
    hessian: impl Fn(&[f64]) -> nalgebra::DMatrix<f64>,
) -> Vec<Vec<f64>> {
    db.transition_states()
        .iter()
        .map(|t| {
            let x = db
                .load_coordinates(StateKind::TransitionState, t.id)
                .unwrap();
            let (index, ev) = dense_index(&hessian(&x));
            assert_eq!(
                index,
                1,
                "TS {} has eigenvalues {:?}",
                t.id,
                &ev[..ev.len().min(4)]
            );
            assert_eq!(t.negative_eigenvalues, 1);
            assert_ne!(t.min_a, t.min_b);
            x
        })
        .collect()
}

/// Müller–Brown: minima A (−0.558, 1.442), B (0.623, 0.028), C (−0.050,
/// 0.467) and saddles (−0.822, 0.624) E = −40.66 (A–C) and (0.212, 0.293)
/// E = −72.25 (C–B) (Müller & Brown, Theor. Chim. Acta 53, 75 (1979), given
/// to 3 decimals, hence the tolerances). Connecting A and B must find C and
/// both saddles, each joining the right minima.
#[test]
fn connects_the_muller_brown_minima_through_both_literature_saddles() {
    let f = path_common::muller_brown();
    let mut sys = Analytic::new(&f);
    sys.images = 16;
    let opt = ConnectOptions {
        band: dsm::landscape::connect::BandMethod::Dneb(DnebOptions {
            spring: 100.0,
            max_step: 0.02,
            ..Default::default()
        }),
        saddle: HybridOptions {
            max_uphill: 0.02,
            tangent_max_step: 0.02,
            ..Default::default()
        },
        ..Default::default()
    };
    let dir = tmp_db("mb");
    let mut db = Database::open_or_create(&dir).unwrap();
    let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
    let (a, _) = c.add_minimum(&[-0.5, 1.4]).unwrap().unwrap();
    let (b, _) = c.add_minimum(&[0.6, 0.0]).unwrap().unwrap();
    let rep = c.connect(a, b).unwrap();
    assert_eq!(
        rep.stop,
        Stop::Connected,
        "{:?}",
        rep.attempts.iter().map(|t| t.outcome).collect::<Vec<_>>()
    );
    let near = |x: &[f64], p: [f64; 2]| (x[0] - p[0]).abs() < 2e-3 && (x[1] - p[1]).abs() < 2e-3;
    let find_min = |p: [f64; 2]| {
        (0..db.minima().len())
            .find(|&i| near(&db.load_coordinates(StateKind::Minimum, i).unwrap(), p))
            .unwrap_or_else(|| panic!("no minimum near {p:?}"))
    };
    let (ia, ib, ic) = (
        find_min([-0.558, 1.442]),
        find_min([0.623, 0.028]),
        find_min([-0.050, 0.467]),
    );
    assert_eq!((ia, ib), (a, b));
    assert!((db.minima()[ic].energy_r + 80.77).abs() < 1e-2);
    let xs = check_stored_saddles(&db, |x| fd_hessian(&f, x));
    for (p, e, ends) in [
        ([-0.822, 0.624], -40.66, (ia, ic)),
        ([0.212, 0.293], -72.25, (ic, ib)),
    ] {
        let t = db
            .transition_states()
            .iter()
            .zip(&xs)
            .find(|(_, x)| near(x, p))
            .unwrap_or_else(|| panic!("no saddle near {p:?}"))
            .0;
        assert!((t.energy_r - e).abs() < 1e-2, "{t:?}");
        let m = (t.min_a.min(t.min_b), t.min_a.max(t.min_b));
        assert_eq!(m, (ends.0.min(ends.1), ends.0.max(ends.1)), "{t:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The curved valley (`connect_common::valley`): minima (−2, 2), (0, 0),
/// (3, 4.5), saddles (−1, 1/2) with E = f(−1) and (1.5, 9/8) with E = f(1.5),
/// in closed form. One band from (−2, 2) to (3, 4.5) has two maxima; the
/// highest image is not stationary, and the lower maximum is not the
/// highest. Refining every maximum stores both saddles in the first attempt.
#[test]
fn every_band_maximum_is_refined_on_the_curved_valley() {
    // the closed form is self-consistent: f' in product form equals the
    // expansion, and the gradient vanishes at the five points
    for x in [-2.3, -0.7, 0.4, 2.2] {
        let h = 1e-6;
        let d = (valley_f(x + h) - valley_f(x - h)) / (2.0 * h);
        assert!((d - valley_df(x)).abs() < 1e-6 * (1.0 + d.abs()));
    }
    let f = valley();
    let mut g = [0.0; 2];
    for x0 in [-2.0, -1.0, 0.0, 1.5, 3.0] {
        f.value_gradient(&[x0, 0.5 * x0 * x0], &mut g).unwrap();
        assert!(g[0].abs() < 1e-12 && g[1].abs() < 1e-12);
    }
    let sys = Analytic::new(&f);
    let dir = tmp_db("valley");
    let mut db = Database::open_or_create(&dir).unwrap();
    let opt = ConnectOptions::default();
    let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
    let (a, _) = c.add_minimum(&[-2.1, 2.1]).unwrap().unwrap();
    let (b, _) = c.add_minimum(&[3.1, 4.4]).unwrap().unwrap();
    let rep = c.connect(a, b).unwrap();
    assert_eq!(rep.stop, Stop::Connected);
    let first = &rep.attempts[0];
    assert_eq!(first.pair, (a, b));
    assert_eq!(first.outcome, Outcome::Connected { stored: 2 }, "{first:?}");
    assert_eq!(rep.attempts.len(), 1);
    // the two stored saddles came from the two band maxima, highest first
    assert_eq!(first.saddles.len(), 2);
    let e = &first.band_energies;
    let top = (0..e.len()).max_by(|&i, &j| e[i].total_cmp(&e[j])).unwrap();
    assert_eq!(first.saddles[0].image, top);
    assert!(e[first.saddles[1].image] < e[top]);
    let sp0 = first.saddles[0].point.as_ref().unwrap();
    assert!(sp0.gradient_calls > 0 && sp0.hvps > 0);
    drop(c);
    assert_eq!(db.minima().len(), 3);
    let xs = check_stored_saddles(&db, |x| fd_hessian(&f, x));
    let mut found: Vec<(f64, f64, f64)> = db
        .transition_states()
        .iter()
        .zip(&xs)
        .map(|(t, x)| (x[0], x[1], t.energy_r))
        .collect();
    found.sort_by(|p, q| p.0.total_cmp(&q.0));
    for ((x, y, en), x0) in found.iter().zip([-1.0f64, 1.5]) {
        assert!(
            (x - x0).abs() < 1e-7 && (y - 0.5 * x0 * x0).abs() < 1e-7,
            "{x} {y}"
        );
        assert!((en - valley_f(x0)).abs() < 1e-10);
    }
    // the highest band image is not the saddle (its energy differs)
    assert!((e[top] - valley_f(1.5)).abs() > 1e-6, "{}", e[top]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// When the saddle searches fail (one iteration each), the curved valley's
/// band from (−2, 2) to (3, 4.5) still dips into the basin of the middle
/// minimum (0, 0), E = 0 (closed form, [`valley`]): its ends lie at
/// f(−2) = −26/15 and f(3) = −12.15, the barriers beside it at f(−1) = 103/60
/// and f(1.5); the dip is relaxed and stored as a new minimum, the outcome
/// is `minima-stored-1`. With `band_minima = 0` the same attempt stores
/// nothing (`no-saddle`).
#[test]
fn a_band_that_dips_into_another_basin_stores_its_minimum() {
    let f = valley();
    let sys = Analytic::new(&f);
    for (band_minima, outcome, minima) in [
        (2, Outcome::MinimaStored { stored: 1 }, 3),
        (0, Outcome::NoSaddle, 2),
    ] {
        let dir = tmp_db(&format!("dip{band_minima}"));
        let mut db = Database::open_or_create(&dir).unwrap();
        let opt = ConnectOptions {
            max_attempts: 1,
            band_minima,
            // the dips alone (the failed searches' ends are not relaxed)
            search_minima: 0,
            saddle: HybridOptions {
                max_iterations: 1,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
        let (a, _) = c.add_minimum(&[-2.1, 2.1]).unwrap().unwrap();
        let (b, _) = c.add_minimum(&[3.1, 4.4]).unwrap().unwrap();
        let rep = c.connect(a, b).unwrap();
        let first = &rep.attempts[0];
        assert_eq!(first.outcome, outcome, "{first:?}");
        assert!(first
            .saddles
            .iter()
            .all(|s| s.point.as_ref().is_none_or(|p| !p.converged)));
        drop(c);
        assert_eq!(db.minima().len(), minima);
        if minima == 3 {
            let bm = &first.band_minima;
            assert_eq!(bm.len(), 1, "{bm:?}");
            assert_eq!((bm[0].minimum, bm[0].new), (Some(2), true));
            let x = db.load_coordinates(StateKind::Minimum, 2).unwrap();
            assert!(x[0].abs() < 1e-6 && x[1].abs() < 1e-6, "{x:?}");
            assert!(db.minima()[2].energy_r.abs() < 1e-10);
            assert_eq!(db.attempts()[0].outcome, "minima-stored-1");
        } else {
            assert!(first.band_minima.is_empty());
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// 30 rotated double wells (`connect_common::Wells`): from y = (1, …, 1) to
/// y with six wells flipped, on bands of 8 images: the straight band crosses
/// several wells at once, so its maxima lie where up to six nearly equal
/// unstable modes form a dense cluster. Every stored saddle must be a
/// closed-form one (one y_i = 0, the others ±1; energy s_i) and have index 1
/// by a dense eigen-decomposition of the closed-form Hessian; every stored
/// minimum a closed-form minimum. A rerun on the reopened database adds
/// nothing.
#[test]
fn connects_thirty_rotated_double_wells_through_closed_form_saddles() {
    let n = 30;
    let w = Wells::new(n, 0.05, 1);
    let mut sys = Analytic::new(&w);
    sys.images = 8;
    let dir = tmp_db("wells");
    let mut db = Database::open_or_create(&dir).unwrap();
    let opt = ConnectOptions::default();
    let mut ya = vec![1.0; n];
    let mut yb = ya.clone();
    for i in 0..6 {
        yb[(7 * i) % n] = -1.0;
    }
    ya[1] = 0.9; // relaxation starts off the minimum
    let (a, b);
    {
        let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
        a = c.add_minimum(&w.x(&ya)).unwrap().unwrap().0;
        b = c.add_minimum(&w.x(&yb)).unwrap().unwrap().0;
        let rep = c.connect_unconnected(a).unwrap();
        assert!(rep.unconnected.is_empty(), "{rep:?}");
        assert!(!rep.time_limit_reached);
    }
    assert!(db.connected(a, b));
    let xs = check_stored_saddles(&db, |x| w.hessian_dense(x));
    assert!(xs.len() >= 6);
    for (t, x) in db.transition_states().iter().zip(&xs) {
        let (xc, index, e) = w.nearest_stationary(x);
        assert_eq!(index, 1);
        assert!(
            dist(&xc, x) < 1e-6,
            "TS {} is {} from the closed form",
            t.id,
            dist(&xc, x)
        );
        assert!((t.energy_r - e).abs() < 1e-10);
    }
    for m in db.minima() {
        let x = db.load_coordinates(StateKind::Minimum, m.id).unwrap();
        let (xc, index, e) = w.nearest_stationary(&x);
        assert_eq!(index, 0);
        assert!(dist(&xc, &x) < 1e-6 && (m.energy_r - e).abs() < 1e-10);
    }
    // a rerun on the reopened database does nothing
    let (nm, nt, na) = (
        db.minima().len(),
        db.transition_states().len(),
        db.attempts().len(),
    );
    drop(db); // one writer at a time (the database's lock)
    let mut db2 = Database::open_or_create(&dir).unwrap();
    let mut c2 = Connector::new(&sys, &mut db2, opt, &Silent).unwrap();
    let rep = c2.connect_unconnected(a).unwrap();
    assert!(rep.pairs.is_empty() && rep.unconnected.is_empty());
    drop(c2);
    assert_eq!(
        (
            db2.minima().len(),
            db2.transition_states().len(),
            db2.attempts().len()
        ),
        (nm, nt, na)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The saddle search from a third-order point of the wells (three wells
/// crossed at once, as on a straight band) ends on a closed-form
/// first-order saddle, and the counts it reports equal those of an
/// independent counter around the objective.
#[test]
fn hybrid_search_from_a_third_order_point_and_its_cost() {
    let w = Wells::new(30, 0.05, 3);
    let mut y = vec![1.0; 30];
    let mut t = vec![0.0; 30];
    for (k, i) in [2usize, 7, 11].iter().enumerate() {
        y[*i] = 0.02 * (k as f64 + 1.0);
        t[*i] = 1.0;
    }
    let counter = Counted::new(&w);
    let r = hybrid::search(
        &counter,
        &w.x(&y),
        Some(&w.x(&t)),
        &HybridOptions::default(),
    )
    .unwrap();
    assert!(r.converged);
    let (xs, index, e) = w.nearest_stationary(&r.x);
    assert_eq!(index, 1);
    assert!(dist(&xs, &r.x) < 1e-6 && (r.energy - e).abs() < 1e-10);
    assert_eq!(r.index, 1);
    assert_eq!(dense_index(&w.hessian_dense(&r.x)).0, 1);
    assert_eq!(
        (r.gradient_calls, r.hvps),
        (counter.gradients(), counter.hvps())
    );
    assert!(r.gradient_calls > 0 && r.hvps > 0);
    // the mode is the closed-form unstable direction: y_i of the zero well
    let mode = r.mode.unwrap();
    let ym = w.y(&mode);
    let zero = w.y(&r.x).iter().position(|v| v.abs() < 0.5).unwrap();
    assert!(ym[zero].abs() > 1.0 - 1e-6, "{}", ym[zero]);
}

fn line_db(dir: &std::path::Path, n: usize) -> Database {
    let mut db = Database::open_or_create(dir).unwrap();
    for i in 0..n {
        db.add_minimum(Minimum::new(i as f64, i as f64, "m"))
            .unwrap();
    }
    db
}

/// The gap choice on a hand-made database: minima at positions
/// `p = [0, 1, 2, 3, 4]` on a line (distance |p_i − p_j|), a transition
/// state joining 0 and 1. Path weights by hand: 0–1 is 0, 1–2 and 2–3 are
/// 1 each, 1–3 is 4, so 0 → 3 goes 0, 1, 2, 3 (weight 2) and the first gap
/// is (1, 2). Once (1, 2) has failed `k` times it is ∞ and the best route
/// becomes 0, 1, 3 (weight 4, against 0, 2, 3 at 4 + 1).
#[test]
fn dijkstra_gap_choice_and_exhausted_pairs() {
    let p = [0.0f64, 1.0, 2.0, 3.0, 4.0];
    let d = |i: usize, j: usize| Ok((p[i] - p[j]).abs());
    let dir = tmp_db("gap");
    let mut db = line_db(&dir, 5);
    db.add_transition_state(TransitionState::new(0, 1, 5.0, 5.0))
        .unwrap();
    let path = gap::missing_connection_path(&db, 0, 3, 1, d)
        .unwrap()
        .unwrap();
    assert_eq!(path, vec![0, 1, 2, 3]);
    assert_eq!(gap::next_gap(&db, 0, 3, 1, d).unwrap(), Some((1, 2)));
    // one failure: ∞ with k = 1, still usable with k = 2
    db.record_attempt(1, 2, "no-saddle").unwrap();
    assert_eq!(gap::next_gap(&db, 0, 3, 1, d).unwrap(), Some((1, 3)));
    assert_eq!(gap::next_gap(&db, 0, 3, 2, d).unwrap(), Some((1, 2)));
    db.record_attempt(2, 1, "ts-known-0").unwrap();
    assert_eq!(gap::next_gap(&db, 0, 3, 2, d).unwrap(), Some((1, 3)));
    assert_eq!(
        gap::missing_connection_path(&db, 0, 3, 2, d)
            .unwrap()
            .unwrap(),
        vec![0, 1, 3]
    );
    // a transition state 2–3 makes 2–3 free, but 2 is reached at 4 (from
    // 0; 1–2 is exhausted) and 3 at 4 from 1 first: the route stays 0, 1, 3
    db.add_transition_state(TransitionState::new(2, 3, 5.0, 5.0))
        .unwrap();
    assert_eq!(gap::next_gap(&db, 0, 3, 2, d).unwrap(), Some((1, 3)));
    // connected pairs need no gap; an exhausted graph has none
    assert_eq!(gap::next_gap(&db, 2, 3, 2, d).unwrap(), None);
    for (i, j) in [(0, 2), (0, 3), (0, 4), (1, 3), (1, 4), (2, 4), (3, 4)] {
        db.record_attempt(i, j, "no-saddle").unwrap();
        db.record_attempt(i, j, "no-saddle").unwrap();
    }
    assert_eq!(gap::next_gap(&db, 0, 3, 2, d).unwrap(), None);
    assert!(gap::missing_connection_path(&db, 0, 3, 0, d).is_err());
    assert!(gap::missing_connection_path(&db, 0, 9, 1, d).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A time limit of zero makes `connect_unconnected` stop before any attempt.
#[test]
fn a_zero_time_limit_attempts_nothing() {
    let f = valley();
    let sys = Analytic::new(&f);
    let dir = tmp_db("time");
    let mut db = Database::open_or_create(&dir).unwrap();
    let opt = ConnectOptions {
        time_limit: Some(0.0),
        ..Default::default()
    };
    let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
    let (a, _) = c.add_minimum(&[-2.1, 2.1]).unwrap().unwrap();
    let (b, _) = c.add_minimum(&[3.1, 4.4]).unwrap().unwrap();
    let rep = c.connect_unconnected(a).unwrap();
    assert!(rep.time_limit_reached && rep.pairs.is_empty());
    assert_eq!(rep.unconnected, vec![b]);
    drop(c);
    assert!(db.attempts().is_empty());
    let bad = ConnectOptions {
        time_limit: Some(f64::NAN),
        ..Default::default()
    };
    assert!(Connector::new(&sys, &mut db, bad, &Silent).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The index check at closed-form stationary points of exactly degenerate
/// wells (all scales 1, so the k unstable eigenvalues are exactly −4): it
/// must count k (a short Krylov sequence holds one vector of a degenerate
/// eigenspace, up to rounding, so counting needs the deflated restarts). And the hybrid search started exactly on
/// the index-3 point (zero gradient, Newton–Raphson would stay there) steps
/// off it and ends on a closed-form first-order saddle.
#[test]
fn index_check_and_search_on_exactly_degenerate_unstable_modes() {
    let w = Wells::new(20, 0.0, 9);
    for k in 0..4 {
        let mut y = vec![1.0; 20];
        for i in 0..k {
            y[3 + 5 * i] = 0.0;
        }
        let x = w.x(&y);
        let mut t = vec![0.0; 20];
        t[3] = 1.0;
        let c = hybrid::index_check(&w, &x, Some(&w.x(&t)), &Default::default()).unwrap();
        assert_eq!(c.index, k, "{c:?}");
        assert_eq!(dense_index(&w.hessian_dense(&x)).0, k);
        if k == 3 {
            let r = hybrid::search(&w, &x, Some(&w.x(&t)), &HybridOptions::default()).unwrap();
            assert!(r.converged, "{r:?}");
            let (xs, index, e) = w.nearest_stationary(&r.x);
            assert_eq!(index, 1);
            assert!(dist(&xs, &r.x) < 1e-6 && (r.energy - e).abs() < 1e-10);
            assert_eq!(dense_index(&w.hessian_dense(&r.x)).0, 1);
        }
    }
}

/// Four Gaussian wells `−D exp(−|p − c|² / (2 σ²))`, σ = 0.5: depth 1 at
/// A = (−1, 0) and B = (1, 0), depth 3/2 at C = (0, 1) and C' = (0, −1).
/// The landscape is symmetric under x → −x and y → −y, so the straight band
/// from A to B stays on y = 0 (the y-gradient vanishes there exactly) and its
/// top is the origin, a stationary point of index 2 by symmetry and by the
/// Hessian (`∂²E/∂x² ≈ −1.62`, `∂²E/∂y² ≈ −3.79`: the deeper C and C' pull
/// harder); no band image dips below its ends.
fn four_wells() -> dsm::solve::FnObjective {
    const WELLS: [(f64, f64, f64); 4] = [
        (-1.0, 0.0, 1.0),
        (1.0, 0.0, 1.0),
        (0.0, 1.0, 1.5),
        (0.0, -1.0, 1.5),
    ];
    dsm::solve::FnObjective::new(2, |p, g| {
        let s2 = 0.25;
        let (mut e, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for (cx, cy, d) in WELLS {
            let (dx, dy) = (p[0] - cx, p[1] - cy);
            let w = d * (-(dx * dx + dy * dy) / (2.0 * s2)).exp();
            e -= w;
            gx += w * dx / s2;
            gy += w * dy / s2;
        }
        g[0] = gx;
        g[1] = gy;
        e
    })
}

/// A failed saddle search from an index-2 band top leaves stepping stones:
/// on [`four_wells`], the band from A to B tops out at the origin, and the
/// saddle search there is cut to one iteration, so it fails after its first
/// step has left y = 0 (the symmetry) towards C or C'. Relaxing both sides of
/// where it stopped, along its followed mode, reaches the deeper well on
/// that side, which is stored: outcome `minima-stored-1`. Oracles: the new
/// minimum lies on the side the search moved to, on the mirror line x = 0
/// (symmetry), near (0, ±1) (within the overlap shift of the other wells),
/// with zero closed-form gradient and a positive-definite finite-difference
/// Hessian. With `search_minima = 0` the same attempt stores nothing
/// (`no-saddle`).
#[test]
fn a_failed_search_from_an_index_two_band_top_stores_the_minimum_beside_it() {
    let f = four_wells();
    let sys = Analytic::new(&f);
    for (search_minima, outcome, minima) in [
        (2, Outcome::MinimaStored { stored: 1 }, 3),
        (0, Outcome::NoSaddle, 2),
    ] {
        let dir = tmp_db(&format!("fourwells{search_minima}"));
        let mut db = Database::open_or_create(&dir).unwrap();
        let opt = ConnectOptions {
            max_attempts: 1,
            search_minima,
            saddle: HybridOptions {
                max_iterations: 1,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
        let (a, _) = c.add_minimum(&[-1.1, 0.0]).unwrap().unwrap();
        let (b, _) = c.add_minimum(&[1.1, 0.0]).unwrap().unwrap();
        let rep = c.connect(a, b).unwrap();
        let first = &rep.attempts[0];
        assert_eq!(first.outcome, outcome, "{first:?}");
        assert!(first.band_minima.is_empty(), "{first:?}");
        assert!(
            first.band.iter().all(|x| x[1] == 0.0),
            "the band keeps the symmetry"
        );
        let end = first.saddles[0].point.as_ref().unwrap();
        assert!(!end.converged && end.x[1] != 0.0, "{end:?}");
        drop(c);
        assert_eq!(db.minima().len(), minima);
        if minima == 2 {
            assert!(first.search_minima.is_empty());
            let _ = std::fs::remove_dir_all(&dir);
            continue;
        }
        assert_eq!(first.search_minima.len(), 2, "two descents");
        let new: Vec<usize> = first
            .search_minima
            .iter()
            .filter(|m| m.new)
            .filter_map(|m| m.minimum)
            .collect();
        assert_eq!(new, vec![2], "{:?}", first.search_minima);
        let x = db.load_coordinates(StateKind::Minimum, 2).unwrap();
        assert!(
            x[0].abs() < 1e-6 && (x[1].abs() - 1.0).abs() < 0.05,
            "{x:?}"
        );
        assert!(x[1] * end.x[1] > 0.0, "on the side the search moved to");
        let mut g = [0.0; 2];
        f.value_gradient(&x, &mut g).unwrap();
        assert!(g.iter().all(|v| v.abs() < 1e-8), "{g:?}");
        let h = fd_hessian(&f, &x);
        assert!(h[(0, 0)] > 0.0 && h[(0, 0)] * h[(1, 1)] - h[(0, 1)] * h[(1, 0)] > 0.0);
        assert_eq!(db.attempts()[0].outcome, "minima-stored-1");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `attempt_pair` runs one attempt on exactly the pair asked for, with C
/// stored beside A and B on [`four_wells`] (so the gap search has the route
/// A–C–B, of the same squared length as A–B, to choose instead): one
/// attempt, recorded as (A, B) in the report and in `attempts.csv`. A
/// minimum with itself, or a pair the full loop has since connected, gets no
/// attempt; an unknown id is an error.
#[test]
fn attempt_pair_tries_exactly_the_pair_asked_for() {
    let f = four_wells();
    let sys = Analytic::new(&f);
    let dir = tmp_db("attempt_pair");
    let mut db = Database::open_or_create(&dir).unwrap();
    let mut c = Connector::new(&sys, &mut db, ConnectOptions::default(), &Silent).unwrap();
    let (a, _) = c.add_minimum(&[-1.1, 0.0]).unwrap().unwrap();
    let (b, _) = c.add_minimum(&[1.1, 0.0]).unwrap().unwrap();
    let (m, _) = c.add_minimum(&[0.0, 1.1]).unwrap().unwrap();
    let rep = c.attempt_pair(a, b).unwrap();
    assert_eq!(rep.attempts.len(), 1);
    assert_eq!(rep.attempts[0].pair, (a, b));
    assert_eq!(c.attempt_pair(m, m).unwrap().attempts.len(), 0);
    let e = c.attempt_pair(a, 9).unwrap_err().to_string();
    assert!(e.contains("no minimum 9"), "{e}");
    // once the full loop has joined them, a direct attempt has nothing to do
    assert_eq!(c.connect(a, b).unwrap().stop, Stop::Connected);
    let n = c.database().attempts().len();
    let again = c.attempt_pair(b, a).unwrap();
    assert_eq!((again.attempts.len(), again.stop), (0, Stop::Connected));
    assert_eq!(c.database().attempts().len(), n);
    drop(c);
    assert_eq!((db.attempts()[0].min_a, db.attempts()[0].min_b), (a, b));
    let _ = std::fs::remove_dir_all(&dir);
}

/// [`Analytic`] on [`four_wells`] whose band maxima never refine (every
/// search from a band fails numerically, as on a ridge of many soft modes):
/// only single-ended escape searches out of minima can find saddles.
struct RidgeTops<'a>(Analytic<'a>);

impl dsm::landscape::connect::System for RidgeTops<'_> {
    fn objective(&self) -> &dyn Objective {
        self.0.objective()
    }
    fn relax(&self, x: &[f64]) -> dsm::Result<dsm::landscape::connect::Relaxed> {
        self.0.relax(x)
    }
    fn align(&self, r: &[f64], x: &[f64]) -> dsm::Result<(f64, Vec<f64>)> {
        self.0.align(r, x)
    }
    fn describe(&self, x: &[f64], e: f64) -> dsm::Result<Minimum> {
        self.0.describe(x, e)
    }
    fn energy_r(&self, e: f64) -> f64 {
        self.0.energy_r(e)
    }
    fn tolerances(&self) -> dsm::landscape::connect::Tolerances {
        self.0.tolerances()
    }
    fn band_images(&self) -> usize {
        self.0.band_images()
    }
    fn push_off(&self) -> f64 {
        self.0.push_off()
    }
    fn search_saddle(
        &self,
        _x: &[f64],
        _guess: Option<&[f64]>,
        _opt: &HybridOptions,
    ) -> dsm::Result<dsm::path::StationaryPoint> {
        Err(dsm::DsmError::new(
            dsm::Status::NumericalFailure,
            "a ridge top: no saddle search converges here",
        ))
    }
}

/// When bands cannot find saddles, escapes out of their end minima do: on
/// [`four_wells`] with [`RidgeTops`], A and B are attempted twice (both
/// fail), then B is escaped from (the `b` side first on a tie); the gap
/// search then tries bands from A to the new C and C′ (they fail too), and
/// only then is A escaped from. The escapes' saddles lead to C and C′, and
/// A and B are joined A–C–B.
/// Oracles: every stored transition state has index 1 by a dense
/// finite-difference Hessian and zero gradient; the x → −x and y → −y
/// symmetries of the landscape give the four saddles (A–C, A–C′, B–C,
/// B–C′) one energy; C and C′ lie on x = 0. The run stopped after B's
/// escape resumes with A's and never repeats B's (one `(B, B)` row in
/// `attempts.csv`). With `escape_modes = 0` the pair is left apart
/// (`NoPair`) after the same two attempts.
#[test]
fn escape_searches_join_minima_whose_bands_find_no_saddle() {
    let f = four_wells();
    for escape_modes in [2, 0] {
        let sys = RidgeTops(Analytic::new(&f));
        let dir = tmp_db(&format!("ridge{escape_modes}"));
        let mut db = Database::open_or_create(&dir).unwrap();
        let opt = ConnectOptions {
            escape_modes,
            band_minima: 0,
            search_minima: 0,
            max_attempts: 3,
            ..Default::default()
        };
        let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
        let (a, _) = c.add_minimum(&[-1.1, 0.0]).unwrap().unwrap();
        let (b, _) = c.add_minimum(&[1.1, 0.0]).unwrap().unwrap();
        let rep = c.connect(a, b).unwrap();
        let pairs: Vec<(usize, usize)> = rep.attempts.iter().map(|t| t.pair).collect();
        if escape_modes == 0 {
            assert_eq!(rep.stop, Stop::NoPair, "{pairs:?}");
            assert_eq!(pairs, vec![(a, b), (a, b)]);
            drop(c);
            assert!(db.transition_states().is_empty());
            let _ = std::fs::remove_dir_all(&dir);
            continue;
        }
        // the attempt limit stops the run right after B's escape
        assert_eq!(rep.stop, Stop::AttemptLimit, "{pairs:?}");
        assert_eq!(pairs, vec![(a, b), (a, b), (b, b)]);
        let escape = &rep.attempts[2];
        assert!(escape.band.is_empty() && escape.band_energies.is_empty());
        assert_eq!(escape.saddles.len(), 4, "two modes, both sides");
        assert!(
            matches!(escape.outcome, Outcome::TsStored { stored } if stored >= 2),
            "{escape:?}"
        );
        drop(c);
        // resume: bands from A to the new minima C and C′ first (they
        // fail, max_tries each), then A's escape, never B's again
        let more = ConnectOptions {
            max_attempts: 10,
            ..opt
        };
        let mut c = Connector::new(&sys, &mut db, more, &Silent).unwrap();
        let rep = c.connect(a, b).unwrap();
        let resumed: Vec<(usize, usize)> = rep.attempts.iter().map(|t| t.pair).collect();
        assert_eq!(rep.stop, Stop::Connected, "{resumed:?}");
        assert_eq!(resumed.last(), Some(&(a, a)), "{resumed:?}");
        let bands = &resumed[..resumed.len() - 1];
        assert!(!bands.is_empty(), "{resumed:?}");
        assert!(
            bands
                .iter()
                .all(|&(i, j)| i != j && (i == a || j == a) && i != b && j != b),
            "{resumed:?}"
        );
        drop(c);
        let rows: Vec<(usize, usize)> = db.attempts().iter().map(|t| (t.min_a, t.min_b)).collect();
        assert_eq!(rows.iter().filter(|&&r| r == (b, b)).count(), 1, "{rows:?}");
        assert!(db.connected(a, b));
        let xs = check_stored_saddles(&db, |x| fd_hessian(&f, x));
        let mut g = [0.0; 2];
        for x in &xs {
            f.value_gradient(x, &mut g).unwrap();
            assert!(g.iter().all(|v| v.abs() < 1e-5), "{x:?} {g:?}");
        }
        let energies: Vec<f64> = db.transition_states().iter().map(|t| t.energy).collect();
        assert_eq!(energies.len(), 4, "{energies:?}");
        for e in &energies {
            assert!((e - energies[0]).abs() < 1e-8, "{energies:?}");
        }
        for m in db.minima().iter().filter(|m| m.id != a && m.id != b) {
            let x = db.load_coordinates(StateKind::Minimum, m.id).unwrap();
            assert!(x[0].abs() < 1e-6, "{x:?}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The washboard `E = y² + ε (1 − cos 2πx)`: minima at x = 0 and x = 1
/// (E = 0) and a first-order saddle at (1/2, 0) with E = 2ε (closed form).
fn washboard(eps: f64) -> dsm::solve::FnObjective {
    dsm::solve::FnObjective::new(2, move |p, g| {
        let w = 2.0 * std::f64::consts::PI;
        g[0] = eps * w * (w * p[0]).sin();
        g[1] = 2.0 * p[1];
        p[1] * p[1] + eps * (1.0 - (w * p[0]).cos())
    })
}

/// A band whose profile stays within the energy tolerance (1e-6) joins its
/// pair as a band join, without a saddle search: on [`washboard`] with
/// ε = 1e-7 (barrier 2e-7, closed form) the one attempt is `band-join-0`,
/// the pair is connected, and the stored state is marked (`band_join` = 1,
/// `negative_eigenvalues` 0) with an energy between 1.9ε (every path from
/// x = 0 to x = 1 crosses x = 1/2, and the band is sampled within 1/44 of
/// it: E ≥ ε (1 + cos(2π/44)) > 1.9ε) and the barrier 2ε. With
/// `band_joins = false` the same attempt is no band join; with ε = 1e-2
/// (barrier 2e-2, above the tolerance) it refines the closed-form saddle
/// (1/2, 0) and stores it with index 1 (dense eigen-decomposition).
#[test]
fn a_flat_band_joins_its_pair_and_a_barrier_above_resolution_does_not() {
    for (eps, band_joins) in [(1e-7, true), (1e-7, false), (1e-2, true)] {
        let f = washboard(eps);
        let sys = Analytic::new(&f);
        let dir = tmp_db(&format!("washboard{eps}{band_joins}"));
        let mut db = Database::open_or_create(&dir).unwrap();
        let opt = ConnectOptions {
            band_joins,
            max_attempts: 1,
            escape_modes: 0,
            ..Default::default()
        };
        let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
        let (a, _) = c.add_minimum(&[0.01, 0.01]).unwrap().unwrap();
        let (b, _) = c.add_minimum(&[0.99, -0.01]).unwrap().unwrap();
        assert_ne!(a, b);
        let rep = c.connect(a, b).unwrap();
        let attempt = &rep.attempts[0];
        drop(c);
        let flat = eps < 1e-6;
        if flat && band_joins {
            assert_eq!(attempt.outcome, Outcome::BandJoin(0), "{attempt:?}");
            assert!(attempt.saddles.is_empty());
            assert!(db.connected(a, b));
            let t = &db.transition_states()[0];
            assert!(t.is_band_join() && t.negative_eigenvalues == 0, "{t:?}");
            assert!(
                t.energy_r >= 1.9 * eps && t.energy_r <= 2.0 * eps + 1e-15,
                "{t:?}"
            );
            assert_eq!((t.min_a, t.min_b), (a, b));
        } else if flat {
            assert!(
                !matches!(attempt.outcome, Outcome::BandJoin(_)),
                "{attempt:?}"
            );
            assert!(db.transition_states().iter().all(|t| !t.is_band_join()));
        } else {
            assert_eq!(rep.stop, Stop::Connected, "{attempt:?}");
            assert!(!attempt.saddles.is_empty());
            let xs = check_stored_saddles(&db, |x| fd_hessian(&f, x));
            assert_eq!(xs.len(), 1);
            assert!(dist(&xs[0], &[0.5, 0.0]) < 1e-5, "{:?}", xs[0]);
            assert!((db.transition_states()[0].energy_r - 2.0 * eps).abs() < 1e-9);
            assert!(!db.transition_states()[0].is_band_join());
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `E = 5 y² + f(x)` with `f' = k x (x − s)(x − 1)`, k = 100, s = 0.03: a
/// shallow minimum at the origin, a first-order saddle at (s, 0) with
/// `f(s) = k s³ (1/6 − s/12)` ≈ 4.43e-4 and a deep minimum at (1, 0), f(1)
/// = k (s/6 − 1/12) (closed form). A band of 12 intervals has its first
/// interior image at x ≈ 1/12 > s, already below the origin, so the band's
/// highest image is its end and no image resolves the barrier. The band
/// leaves the origin along its softest mode (curvature k s = 3 in x, 10 in
/// y), as a dimple's band leaves a shallow cylinder minimum.
fn shallow_end() -> dsm::solve::FnObjective {
    dsm::solve::FnObjective::new(2, |p, g| {
        let (k, s, x) = (100.0, 0.03, p[0]);
        g[0] = k * x * (x - s) * (x - 1.0);
        g[1] = 10.0 * p[1];
        let f = k * (x.powi(4) / 4.0 - (1.0 + s) * x.powi(3) / 3.0 + s * x * x / 2.0);
        5.0 * p[1] * p[1] + f
    })
}

/// When the band's highest image is one of its end minima, the saddle is
/// searched for from just beside that end along the band's way out
/// ([`System::end_search`](dsm::landscape::connect::System::end_search)):
/// on [`shallow_end`] with [`RidgeTops`] (every search from a band image
/// fails), the one attempt stores the closed-form saddle (s, 0), energy
/// k s³ (1/6 − s/12), index 1 by a dense eigen-decomposition, from a
/// search recorded at the end image 0, and connects the pair.
#[test]
fn a_barrier_within_the_first_interval_is_found_beside_the_end() {
    let f = shallow_end();
    let sys = RidgeTops(Analytic::new(&f));
    let dir = tmp_db("shallow_end");
    let mut db = Database::open_or_create(&dir).unwrap();
    let opt = ConnectOptions {
        max_attempts: 1,
        escape_modes: 0,
        band_minima: 0,
        search_minima: 0,
        ..Default::default()
    };
    let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
    let (a, _) = c.add_minimum(&[0.001, 0.01]).unwrap().unwrap();
    let (b, _) = c.add_minimum(&[0.9, -0.01]).unwrap().unwrap();
    let rep = c.connect(a, b).unwrap();
    let attempt = &rep.attempts[0];
    drop(c);
    let top = attempt
        .band_energies
        .iter()
        .enumerate()
        .fold(
            0,
            |t, (k, e)| if *e > attempt.band_energies[t] { k } else { t },
        );
    assert_eq!(top, 0, "{:?}", attempt.band_energies);
    assert_eq!(rep.stop, Stop::Connected, "{attempt:?}");
    let stored: Vec<_> = attempt
        .saddles
        .iter()
        .filter(|s| matches!(s.result, dsm::landscape::connect::SaddleResult::Stored(_)))
        .collect();
    assert_eq!(stored.len(), 1, "{:?}", attempt.saddles);
    assert_eq!(stored[0].image, 0);
    let xs = check_stored_saddles(&db, |x| fd_hessian(&f, x));
    let s = 0.03_f64;
    assert!(dist(&xs[0], &[s, 0.0]) < 1e-6, "{:?}", xs[0]);
    let barrier = 100.0 * s.powi(3) * (1.0 / 6.0 - s / 12.0);
    assert!((db.transition_states()[0].energy_r - barrier).abs() < 1e-10);
    let _ = std::fs::remove_dir_all(&dir);
}

/// [`Analytic`] on the curved valley whose distances to states near the
/// middle minimum C = (0, 0) count tenfold, so the gap search never
/// prefers a pair with C, and every saddle search is cut to one iteration
/// (none converges).
struct FarFromMiddle<'a>(Analytic<'a>);

impl dsm::landscape::connect::System for FarFromMiddle<'_> {
    fn objective(&self) -> &dyn Objective {
        self.0.objective()
    }
    fn relax(&self, x: &[f64]) -> dsm::Result<dsm::landscape::connect::Relaxed> {
        self.0.relax(x)
    }
    fn align(&self, r: &[f64], x: &[f64]) -> dsm::Result<(f64, Vec<f64>)> {
        let (d, y) = self.0.align(r, x)?;
        let near = |p: &[f64]| p[0].hypot(p[1]) < 0.5;
        Ok((if near(r) || near(x) { 10.0 * d } else { d }, y))
    }
    fn describe(&self, x: &[f64], e: f64) -> dsm::Result<Minimum> {
        self.0.describe(x, e)
    }
    fn energy_r(&self, e: f64) -> f64 {
        self.0.energy_r(e)
    }
    fn tolerances(&self) -> dsm::landscape::connect::Tolerances {
        self.0.tolerances()
    }
    fn band_images(&self) -> usize {
        self.0.band_images()
    }
    fn push_off(&self) -> f64 {
        self.0.push_off()
    }
}

/// A band that dips into a known minimum of one end's component makes the
/// pair through it the next attempt: on the curved valley, A = (−2, 2) and
/// the middle minimum C = (0, 0) are joined by a hand-made row, B = (3,
/// 4.5) is apart; the band A–B dips into C's basin (closed form: its dip
/// relaxes to C). With `through_known` the second attempt is (C, B); without
/// it, the gap search (which [`FarFromMiddle`] steers away from C) retries
/// (A, B).
#[test]
fn a_band_through_a_known_minimum_pairs_it_with_the_far_end_next() {
    let f = valley();
    for through_known in [true, false] {
        let sys = FarFromMiddle(Analytic::new(&f));
        let dir = tmp_db(&format!("through{through_known}"));
        let mut db = Database::open_or_create(&dir).unwrap();
        let opt = ConnectOptions {
            max_attempts: 2,
            through_known,
            search_minima: 0,
            escape_modes: 0,
            saddle: HybridOptions {
                max_iterations: 1,
                ..Default::default()
            },
            ..Default::default()
        };
        let (a, b, c) = {
            let mut conn = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
            let (a, _) = conn.add_minimum(&[-2.1, 2.1]).unwrap().unwrap();
            let (b, _) = conn.add_minimum(&[3.1, 4.4]).unwrap().unwrap();
            let (c, _) = conn.add_minimum(&[0.1, 0.1]).unwrap().unwrap();
            (a, b, c)
        };
        let e = db.minima()[a].energy_r;
        db.add_transition_state(TransitionState::new(a, c, e + 1.0, e + 1.0))
            .unwrap();
        db.save().unwrap();
        let mut conn = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
        let rep = conn.connect(a, b).unwrap();
        let pairs: Vec<(usize, usize)> = rep.attempts.iter().map(|t| t.pair).collect();
        let dip = &rep.attempts[0].band_minima;
        assert!(
            dip.iter().any(|m| m.minimum == Some(c) && !m.new),
            "{dip:?}"
        );
        let second = if through_known { (c, b) } else { (a, b) };
        assert_eq!(pairs, vec![(a, b), second], "{through_known}");
        drop(conn);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

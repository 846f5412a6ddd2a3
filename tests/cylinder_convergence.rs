//! The mesh-convergence protocol (`dsm::scenes::cylinder::convergence`) end
//! to end on the small survey scene (A0 = 0.4, λ = 0.9984, one held ring
//! per end) at two coarse resolutions. Oracles independent of the
//! protocol's own reading: the barrier in the table against the transition
//! states and minima as written in each database's CSV files (a direct
//! saddle between the unbuckled state and a 1x1 minimum; every other stored
//! saddle on the way lies below it), and a resumed run that adds nothing,
//! to the databases or to the recorded costs.

use std::path::Path;

use dsm::progress::Silent;
use dsm::scenes::cylinder::convergence::{self, ConvergenceOptions};
use dsm::scenes::cylinder::{CylinderScene, EndRings};

/// `(id, energy_r, label)` of every minimum in `dir/minima.csv`, and
/// `(min_a, min_b, energy_r)` of every saddle in `dir/transition_states.csv`.
#[allow(clippy::type_complexity)]
fn read_db(dir: &Path) -> (Vec<(usize, f64, String)>, Vec<(usize, usize, f64)>) {
    let table = |name: &str| -> Vec<std::collections::HashMap<String, String>> {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        let mut lines = text.lines();
        let head: Vec<String> = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_string)
            .collect();
        lines
            .map(|l| {
                head.iter()
                    .cloned()
                    .zip(l.split(',').map(str::to_string))
                    .collect()
            })
            .collect()
    };
    let minima = table("minima.csv")
        .iter()
        .map(|r| {
            (
                r["id"].parse().unwrap(),
                r["energy_r"].parse().unwrap(),
                r["label"].clone(),
            )
        })
        .collect();
    let ts = table("transition_states.csv")
        .iter()
        .map(|r| {
            (
                r["min_a"].parse().unwrap(),
                r["min_b"].parse().unwrap(),
                r["energy_r"].parse().unwrap(),
            )
        })
        .collect();
    (minima, ts)
}

#[test]
fn convergence_tables_read_their_figures_from_each_database() {
    let base = CylinderScene {
        aspect: 0.4,
        lambda: 0.9984,
        ends: EndRings::Pinned,
        ..Default::default()
    };
    let dir = std::env::temp_dir().join(format!("dsm_cyl_convergence_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opt = ConvergenceOptions {
        resolutions: vec![2.5, 3.0],
        rings: vec![1],
        ..Default::default()
    };
    convergence::run(&base, &dir, &opt, &Silent).unwrap();
    let rows = convergence::table(&dir, &opt).unwrap();
    assert_eq!(rows.len(), 2);
    for row in &rows {
        let rdir = convergence::resolution_dir(&dir, row.resolution);
        let (minima, ts) = read_db(&rdir);
        let e0 = minima.iter().find(|m| m.2 == "0").expect("unbuckled").1;
        assert!((row.unbuckled - e0).abs() < 1e-9);
        let singles: Vec<&(usize, f64, String)> = minima.iter().filter(|m| m.2 == "1x1").collect();
        assert!(!singles.is_empty(), "resolution {}: no 1x1", row.resolution);
        let e1 = singles.iter().map(|m| m.1).fold(f64::INFINITY, f64::min);
        assert!((row.rings[0].1.unwrap() - (e1 - e0)).abs() < 1e-9);
        // the barrier: a saddle the table names must exist, lie above both
        // ends, and no saddle directly between 0 and a 1x1 lies lower
        let barrier = row.barrier.expect("0 and 1x1 connected");
        let top = e0 + barrier;
        assert!(
            ts.iter().any(|t| (t.2 - top).abs() < 1e-9),
            "no stored saddle at the route top"
        );
        assert!(barrier > 0.0 && top > e1);
        let root = minima.iter().find(|m| m.2 == "0").unwrap().0;
        for t in &ts {
            let direct = (t.0 == root && singles.iter().any(|m| m.0 == t.1))
                || (t.1 == root && singles.iter().any(|m| m.0 == t.0));
            if direct {
                assert!(t.2 >= top - 1e-9, "a lower direct saddle {} < {top}", t.2);
            }
        }
        assert!(row.cost.nodes > 0 && row.cost.free_dofs > 0 && row.cost.seconds > 0.0);
    }
    // finer mesh: more nodes
    assert!(rows[1].cost.nodes > rows[0].cost.nodes);
    // CSV: header, two rows, limit and order rows (empty: two resolutions)
    let csv = dir.join("convergence.csv");
    convergence::write_csv(&csv, &rows).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "resolution,nodes,free_dofs,seconds,e_unbuckled,barrier_0_1x1,e_1x1"
    );
    assert_eq!(lines.len(), 5);
    assert_eq!(lines[3], "limit,,,,,,");
    // a resumed run adds no minimum and no saddle
    let before: Vec<_> = rows
        .iter()
        .map(|r| read_db(&convergence::resolution_dir(&dir, r.resolution)))
        .collect();
    convergence::run(&base, &dir, &opt, &Silent).unwrap();
    for (r, b) in rows.iter().zip(&before) {
        let after = read_db(&convergence::resolution_dir(&dir, r.resolution));
        assert_eq!((after.0.len(), after.1.len()), (b.0.len(), b.1.len()));
    }
    // ... and no time to the costs
    let again = convergence::table(&dir, &opt).unwrap();
    for (a, r) in again.iter().zip(&rows) {
        assert_eq!(a.cost, r.cost);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

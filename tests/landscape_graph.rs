//! Disconnectivity graphs (`dsm::landscape::disconnectivity`) on hand-made
//! databases whose superbasins, tree and layout were worked out by hand (the
//! expected values below are written from the construction's definition, see
//! the comments), the clustering rule of thesis Fig. 3.13C on a hand-made
//! case, and a geometric no-crossing check of the layout on a larger
//! pseudo-random landscape.

use std::path::PathBuf;

use dsm::landscape::disconnectivity::{build, ClusterKey, Graph, GraphOptions};
use dsm::landscape::{Database, Minimum, TransitionState};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_landscape_graph_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `minima`: (energy_r, dimples); `ts`: (a, b, energy_r).
fn db(name: &str, minima: &[(f64, usize)], ts: &[(usize, usize, f64)]) -> Database {
    let mut db = Database::open_or_create(tmp(name)).unwrap();
    for (k, &(e, d)) in minima.iter().enumerate() {
        let mut m = Minimum::new(e, e, format!("m{k}"));
        m.dimples = d;
        db.add_minimum(m).unwrap();
    }
    for &(a, b, e) in ts {
        db.add_transition_state(TransitionState::new(a, b, e, e))
            .unwrap();
    }
    db
}

/// Five minima, four transition states:
/// E(m0..m4) = 0, 1, 2, 2.5, 0.5; TS m0-m4 at 3, m1-m2 at 4, m2-m3 at 5, m4-m1 at 6.
fn five(name: &str) -> Database {
    db(
        name,
        &[(0.0, 0), (1.0, 0), (2.0, 0), (2.5, 0), (0.5, 0)],
        &[(0, 4, 3.0), (1, 2, 4.0), (2, 3, 5.0), (4, 1, 6.0)],
    )
}

fn node_with(g: &Graph, minima: &[usize]) -> usize {
    g.nodes
        .iter()
        .position(|n| n.minima == minima)
        .unwrap_or_else(|| panic!("no node with minima {minima:?}"))
}

#[test]
fn five_minima_seven_levels_superbasins_tree_and_layout() {
    let d = five("five7");
    let g = build(
        &d,
        &GraphOptions {
            levels: 7,
            ..Default::default()
        },
    )
    .unwrap();
    // levels 0, 1, …, 6 (lowest minimum 0 to highest TS 6); superbasins by hand:
    // minima with E <= level joined by TS with E <= level
    let expect: [&[&[usize]]; 7] = [
        &[&[0]],
        &[&[0], &[1], &[4]],
        &[&[0], &[1], &[2], &[4]],
        &[&[0, 4], &[1], &[2], &[3]],
        &[&[0, 4], &[1, 2], &[3]],
        &[&[0, 4], &[1, 2, 3]],
        &[&[0, 1, 2, 3, 4]],
    ];
    for (k, lv) in g.levels.iter().enumerate() {
        assert_eq!(lv.energy, k as f64);
        let want: Vec<Vec<usize>> = expect[k].iter().map(|b| b.to_vec()).collect();
        assert_eq!(lv.basins, want, "level {k}");
    }
    // compressed tree: root {all} splits at 6 into {0,4} and {1,2,3} (hanging at 5);
    // {0,4} stays one set down to 3, then splits into leaves 0 and 4 (hanging at 2);
    // {1,2,3} splits at 5 into {1,2} and leaf 3 (hanging at 4); {1,2} splits at 4.
    assert_eq!(g.nodes.len(), 9);
    assert_eq!(g.roots.len(), 1);
    let root = &g.nodes[g.roots[0]];
    assert_eq!((root.top, root.bottom, root.parent), (6.0, 6.0, None));
    let a = node_with(&g, &[0, 4]);
    let b = node_with(&g, &[1, 2, 3]);
    let c = node_with(&g, &[1, 2]);
    assert_eq!(root.children, vec![a, b]);
    assert_eq!((g.nodes[a].top, g.nodes[a].bottom), (5.0, 3.0));
    assert_eq!((g.nodes[b].top, g.nodes[b].bottom), (5.0, 5.0));
    assert_eq!((g.nodes[c].top, g.nodes[c].bottom), (4.0, 4.0));
    let leaf = |m: usize| node_with(&g, &[m]);
    assert_eq!(g.nodes[a].children, vec![leaf(0), leaf(4)]);
    assert_eq!(g.nodes[b].children, vec![c, leaf(3)]);
    assert_eq!(g.nodes[c].children, vec![leaf(1), leaf(2)]);
    for (m, top, bottom) in [
        (0, 2.0, 0.0),
        (4, 2.0, 0.5),
        (3, 4.0, 2.5),
        (1, 3.0, 1.0),
        (2, 3.0, 2.0),
    ] {
        let n = &g.nodes[leaf(m)];
        assert_eq!(
            (n.top, n.bottom, n.minimum),
            (top, bottom, Some(m)),
            "leaf {m}"
        );
        assert!(n.children.is_empty());
    }
    // leaves left to right by lowest subtree energy: 0, 4 | 1, 2 | 3;
    // parents at the mean x of their children
    let xs: Vec<f64> = [0, 4, 1, 2, 3]
        .iter()
        .map(|&m| g.nodes[leaf(m)].x)
        .collect();
    assert_eq!(xs, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(g.nodes[a].x, 0.5);
    assert_eq!(g.nodes[c].x, 2.5);
    assert_eq!(g.nodes[b].x, 3.25);
    assert_eq!(root.x, 1.875);
    assert!(g.isolated.is_empty() && g.above_top.is_empty());
    assert_no_crossing(&g);
}

#[test]
fn a_minimum_between_levels_hangs_at_its_own_energy() {
    // levels 0, 3, 6: at 0 only m0 exists, so {0,4} (joined at 3) splits at 3
    // into leaf 0 (hanging at 0) and leaf 4, which first appears at 0.5 > 0
    // and is drawn from the parent's split point straight to (x, 0.5).
    let d = five("five3");
    let g = build(
        &d,
        &GraphOptions {
            levels: 3,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        g.levels.iter().map(|l| l.energy).collect::<Vec<_>>(),
        vec![0.0, 3.0, 6.0]
    );
    let root = &g.nodes[g.roots[0]];
    let a = node_with(&g, &[0, 4]);
    let leaf = |m: usize| node_with(&g, &[m]);
    assert_eq!(root.children, vec![a, leaf(1), leaf(2), leaf(3)]);
    assert_eq!((g.nodes[a].top, g.nodes[a].bottom), (3.0, 3.0));
    assert_eq!(g.nodes[a].children, vec![leaf(0), leaf(4)]);
    assert_eq!((g.nodes[leaf(0)].top, g.nodes[leaf(0)].bottom), (0.0, 0.0));
    assert_eq!((g.nodes[leaf(4)].top, g.nodes[leaf(4)].bottom), (0.5, 0.5));
    assert_eq!((g.nodes[leaf(3)].top, g.nodes[leaf(3)].bottom), (3.0, 2.5));
    assert_no_crossing(&g);
}

#[test]
fn isolated_and_above_top_minima_are_reported() {
    // m5 has no transition state, m6 lies above the top; with top = 5 the TS at 6 is dropped, so
    // {0,4} and {1,2,3} (joined by the TS at 5 <= top) are separate trees.
    let mut d = five("isolated");
    d.add_minimum(Minimum::new(1.5, 1.5, "lonely")).unwrap(); // m5
    d.add_minimum(Minimum::new(7.0, 7.0, "high")).unwrap(); // m6
    d.add_transition_state(TransitionState::new(6, 0, 8.0, 8.0))
        .unwrap();
    let g = build(
        &d,
        &GraphOptions {
            levels: 6,
            top: Some(5.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(g.isolated, vec![5]);
    assert_eq!(g.above_top, vec![6]);
    let roots: Vec<&Vec<usize>> = g.roots.iter().map(|&r| &g.nodes[r].minima).collect();
    assert_eq!(roots, vec![&vec![0, 4], &vec![1, 2, 3]]);
    // drawn on the right when asked for
    let g = build(
        &d,
        &GraphOptions {
            levels: 6,
            top: Some(5.0),
            include_isolated: true,
            ..Default::default()
        },
    )
    .unwrap();
    let last = &g.nodes[*g.roots.last().unwrap()];
    assert_eq!(
        (last.minima.clone(), last.top, last.bottom),
        (vec![5], 5.0, 1.5)
    );
    assert_eq!(g.roots.len(), 3);
    assert_no_crossing(&g);
}

#[test]
fn clustering_joins_same_key_minima_with_both_barriers_below_de() {
    // a=0: E 1.0, 1 dimple; b=1: E 1.0005, 1 dimple; c=2: E 0.0, 2 dimples;
    // d=3: E 1.2, 1 dimple; e=4: E 0.5, 1 dimple; f=5: E 1.0002, 3 dimples.
    // TS a-b 1.0008 (barriers 8e-4, 3e-4: both < 1e-3 -> cluster),
    //    a-e 1.0004 (barriers 4e-4 and 0.5004: one large -> no),
    //    a-f 1.0009 (barriers 9e-4, 7e-4, but 1 vs 3 dimples -> only with ClusterKey::Any),
    //    c-d 1.2005 (barriers 1.2005 and 5e-4 -> no), b-c 3.0 (large).
    let d = db(
        "cluster",
        &[
            (1.0, 1),
            (1.0005, 1),
            (0.0, 2),
            (1.2, 1),
            (0.5, 1),
            (1.0002, 3),
        ],
        &[
            (0, 1, 1.0008),
            (0, 4, 1.0004),
            (0, 5, 1.0009),
            (2, 3, 1.2005),
            (1, 2, 3.0),
        ],
    );
    let leaves = |g: &Graph| -> Vec<(Vec<usize>, Option<usize>)> {
        let mut v: Vec<_> = g
            .leaves()
            .into_iter()
            .map(|i| (g.nodes[i].minima.clone(), g.nodes[i].minimum))
            .collect();
        v.sort();
        v
    };
    let opts = GraphOptions {
        levels: 40,
        cluster_below: Some(1e-3),
        ..Default::default()
    };
    let g = build(&d, &opts).unwrap();
    assert_eq!(
        leaves(&g),
        vec![
            (vec![0, 1], Some(0)),
            (vec![2], Some(2)),
            (vec![3], Some(3)),
            (vec![4], Some(4)),
            (vec![5], Some(5)),
        ]
    );
    let a = g.nodes.iter().find(|n| n.minimum == Some(0)).unwrap();
    assert_eq!(a.bottom, 1.0); // a cluster leaf ends at its lowest member
    let g = build(
        &d,
        &GraphOptions {
            cluster_key: ClusterKey::Any,
            ..opts.clone()
        },
    )
    .unwrap();
    assert_eq!(leaves(&g)[0], (vec![0, 1, 5], Some(0)));
    assert_eq!(leaves(&g).len(), 4);
    // with 7.5e-4 and any key: a-b (8e-4 from a) and a-f (9e-4 from a) fail,
    // b-f (4e-4 from b, 7e-4 from f, first joined at 1.0009) passes; f is the lower
    let g = build(
        &d,
        &GraphOptions {
            cluster_below: Some(7.5e-4),
            cluster_key: ClusterKey::Any,
            ..opts.clone()
        },
    )
    .unwrap();
    assert_eq!(
        leaves(&g),
        vec![
            (vec![0], Some(0)),
            (vec![1, 5], Some(5)),
            (vec![2], Some(2)),
            (vec![3], Some(3)),
            (vec![4], Some(4)),
        ]
    );
    // without clustering every minimum is a leaf
    let g = build(
        &d,
        &GraphOptions {
            levels: 40,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(g.leaves().len(), 6);
    assert_no_crossing(&g);
}

#[test]
fn bad_options_are_errors() {
    let d = five("badopts");
    assert!(build(
        &d,
        &GraphOptions {
            levels: 1,
            ..Default::default()
        }
    )
    .is_err());
    assert!(build(
        &d,
        &GraphOptions {
            top: Some(f64::NAN),
            ..Default::default()
        }
    )
    .is_err());
    assert!(build(
        &d,
        &GraphOptions {
            cluster_below: Some(0.0),
            ..Default::default()
        }
    )
    .is_err());
    // an empty database is an empty graph, not an error
    let e = Database::open_or_create(tmp("empty")).unwrap();
    let g = build(&e, &GraphOptions::default()).unwrap();
    assert!(g.nodes.is_empty() && g.roots.is_empty());
}

/// A deterministic pseudo-random landscape: 40 minima, 70 transition states
/// (two components plus isolated minima), checked for the tree invariants
/// and for crossing lines, with both child orders.
#[test]
fn random_landscape_layout_never_crosses() {
    let mut s = 12345u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let minima: Vec<(f64, usize)> = (0..40).map(|_| (10.0 * rnd(), 0)).collect();
    let mut ts = Vec::new();
    for _ in 0..70 {
        let a = (rnd() * 36.0) as usize;
        let b = (rnd() * 36.0) as usize;
        // two components: ids < 18 and 18..36; 36..40 isolated
        if (a < 18) == (b < 18) {
            let top = minima[a].0.max(minima[b].0);
            ts.push((a, b, top + 3.0 * rnd()));
        }
    }
    let d = db("random", &minima, &ts);
    for centre in [false, true] {
        let g = build(
            &d,
            &GraphOptions {
                levels: 25,
                include_isolated: true,
                centre_lowest: centre,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(g.leaves().len(), 40);
        for n in &g.nodes {
            assert!(n.top >= n.bottom);
            if !n.children.is_empty() {
                let mut m: Vec<usize> = n
                    .children
                    .iter()
                    .flat_map(|&c| g.nodes[c].minima.clone())
                    .collect();
                m.sort_unstable();
                assert_eq!(m, n.minima);
                for &c in &n.children {
                    assert!(g.nodes[c].top <= n.bottom);
                    assert_eq!(
                        g.nodes[c].parent,
                        Some(g.nodes.iter().position(|k| k == n).unwrap())
                    );
                }
            }
        }
        assert_no_crossing(&g);
    }
}

/// No two segments share a point other than a common endpoint.
fn assert_no_crossing(g: &Graph) {
    let s = g.segments();
    for i in 0..s.len() {
        for j in i + 1..s.len() {
            let (p, q) = ((s[i].from, s[i].to), (s[j].from, s[j].to));
            assert!(!cross(p, q), "segments {:?} and {:?} cross", s[i], s[j]);
        }
    }
}

type P = (f64, f64);

fn orient(a: P, b: P, c: P) -> f64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

fn on_segment(a: P, b: P, c: P) -> bool {
    c.0 >= a.0.min(b.0) && c.0 <= a.0.max(b.0) && c.1 >= a.1.min(b.1) && c.1 <= a.1.max(b.1)
}

fn cross((a, b): (P, P), (c, d): (P, P)) -> bool {
    let shared = [a, b].iter().any(|p| *p == c || *p == d);
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true; // proper crossing
    }
    // touching or collinear overlap: allowed only at one shared endpoint
    let touches = [(o1, c, a, b), (o2, d, a, b), (o3, a, c, d), (o4, b, c, d)]
        .iter()
        .filter(|(o, p, x, y)| *o == 0.0 && on_segment(*x, *y, *p))
        .map(|t| t.1)
        .filter(|p| !(shared && (*p == a || *p == b) && (*p == c || *p == d)))
        .count();
    touches > 0
}

/// Independent oracle: the lowest path energy between two minima (the
/// highest point on the best path, Floyd–Warshall on the bottleneck
/// semiring, transition states counted at least at their minima's
/// energies). Two minima share a superbasin at level `E` exactly when this
/// energy is `<= E`, and the lowest common ancestor of their leaves splits at
/// the lowest level `>= ` it.
#[test]
#[allow(clippy::needless_range_loop)] // w[a][b] reads like the matrix it is
fn superbasins_and_splits_match_brute_force_lowest_paths() {
    let mut s = 987u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 25;
    let minima: Vec<(f64, usize)> = (0..n).map(|_| (5.0 * rnd(), 0)).collect();
    let mut ts = Vec::new();
    for _ in 0..40 {
        let (a, b) = ((rnd() * n as f64) as usize, (rnd() * n as f64) as usize);
        ts.push((a, b, minima[a].0.max(minima[b].0) + 2.0 * rnd() - 0.2));
    }
    let d = db("brute", &minima, &ts);
    let mut w = vec![vec![f64::INFINITY; n]; n];
    for (i, row) in w.iter_mut().enumerate() {
        row[i] = minima[i].0;
    }
    for &(a, b, e) in &ts {
        if a != b {
            let e = e.max(minima[a].0).max(minima[b].0);
            w[a][b] = w[a][b].min(e);
            w[b][a] = w[a][b];
        }
    }
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                let via = w[i][k].max(w[k][j]);
                if via < w[i][j] {
                    w[i][j] = via;
                }
            }
        }
    }
    let g = build(
        &d,
        &GraphOptions {
            levels: 12,
            ..Default::default()
        },
    )
    .unwrap();
    for lv in &g.levels {
        for basin in &lv.basins {
            for &a in basin {
                assert!(minima[a].0 <= lv.energy);
                for &b in basin {
                    assert!(
                        w[a][b] <= lv.energy,
                        "{a},{b} joined at {} but path {}",
                        lv.energy,
                        w[a][b]
                    );
                }
            }
        }
        // minima joined by a path below the level are in one basin
        let where_is = |m: usize| lv.basins.iter().position(|b| b.contains(&m));
        for a in 0..n {
            for b in 0..n {
                if w[a][b] <= lv.energy {
                    assert_eq!(where_is(a), where_is(b));
                    assert_eq!(where_is(a).is_some(), !g.isolated.contains(&a));
                }
            }
        }
    }
    let leaf_of = |m: usize| g.nodes.iter().position(|x| x.minimum == Some(m));
    let ancestors = |mut i: usize| {
        let mut v = vec![i];
        while let Some(p) = g.nodes[i].parent {
            v.push(p);
            i = p;
        }
        v
    };
    let mut checked = 0;
    for a in 0..n {
        for b in a + 1..n {
            let (Some(la), Some(lb)) = (leaf_of(a), leaf_of(b)) else {
                continue;
            };
            let (aa, ab) = (ancestors(la), ancestors(lb));
            let lca = aa.iter().find(|x| ab.contains(x));
            let want = g.levels.iter().map(|l| l.energy).find(|&e| e >= w[a][b]);
            match (lca, want) {
                (Some(&l), Some(e)) => {
                    assert_eq!(g.nodes[l].bottom, e, "minima {a}, {b}");
                    checked += 1;
                }
                (None, None) => {} // different trees: no path at or below the top
                (l, e) => panic!("minima {a}, {b}: lca {l:?}, level {e:?}, path {}", w[a][b]),
            }
        }
    }
    assert!(checked > 50, "only {checked} pairs in one tree");
}

/// Lowest path energies and escape barriers on the five-minimum landscape,
/// by hand: E = 0, 1, 2, 2.5, 0.5; TS 0-4 at 3, 1-2 at 4, 2-3 at 5, 4-1 at 6.
#[test]
fn lowest_paths_and_escape_barriers_by_hand() {
    use dsm::landscape::barriers::{escape_barrier, lowest_path_energies};
    let d = five("barriers");
    assert_eq!(
        lowest_path_energies(&d, 3),
        vec![Some(6.0), Some(5.0), Some(5.0), Some(2.5), Some(6.0)]
    );
    // m3 (2.5) escapes over 5 to m1 (lowest below it reachable at 5; m2 also at 5 but higher)
    let e = escape_barrier(&d, 3).unwrap();
    assert_eq!((e.barrier, e.saddle_energy, e.to), (2.5, 5.0, 1));
    // m4 (0.5) escapes over 3 to m0; m1 (1) must climb to 6 to reach m0 or m4
    assert_eq!(escape_barrier(&d, 4).unwrap().barrier, 2.5);
    let e = escape_barrier(&d, 1).unwrap();
    assert_eq!((e.barrier, e.to), (5.0, 0));
    assert_eq!(escape_barrier(&d, 0), None); // global minimum
    assert_eq!(escape_barrier(&d, 9), None);
}

//! Eigenvector following (`dsm::path::follow`) to first-order saddles from
//! minima, from stationary points of higher index, and where it must fail.
//!
//! Reference values:
//! - Müller–Brown: K. Müller and L. D. Brown, Theor. Chim. Acta 53, 75 (1979),
//!   Table 1: minima A (−0.558, 1.442), C (−0.050, 0.467); saddles
//!   S1 (−0.822, 0.624) E = −40.66 and S2 (0.212, 0.293) E = −72.25 (3
//!   decimals, hence the 2e-3 tolerances).
//! - E(x, y) = (x² − 1)² + y⁴ − 2y²(1 − x²) + y²/2 (derived by hand, see
//!   tests/path_saddle_order.rs): (0, 0) is an index-2 stationary point with
//!   E = 1; (0, ±√3/2) are first-order saddles with E = 7/16.
//! - A rotated product of double wells E(x) = Σ_i a_i (y_i² − 1)², y = Q x
//!   with Q orthogonal: its stationary points have every y_i ∈ {−1, 0, 1};
//!   y_i = 0 has curvature −4 a_i, y_i = ±1 has 8 a_i, so the index is the
//!   number of zero coordinates and a first-order saddle with y_k = 0 has
//!   E = a_k exactly.

use dsm::path::follow::{follow, FollowOptions};
use dsm::solve::{FnObjective, Objective};
use dsm::Status;

mod path_common;
use path_common::{index_two_landscape, minimum, muller_brown};

fn options(max_step: f64) -> FollowOptions {
    FollowOptions {
        tol: 1e-9,
        max_step,
        ..Default::default()
    }
}

/// Eigenvector of the (dense, finite-difference) Hessian for its lowest
/// eigenvalue, by the 2×2 closed form.
fn lowest_mode_2d(f: &FnObjective, x: &[f64]) -> [f64; 2] {
    let h = f.hessian(x).unwrap().to_dense();
    let (a, b, d) = (h[(0, 0)], h[(0, 1)], h[(1, 1)]);
    let l = 0.5 * (a + d) - (0.25 * (a - d).powi(2) + b * b).sqrt();
    let v = if b.abs() > 1e-12 {
        [l - d, b]
    } else if a <= d {
        [1.0, 0.0]
    } else {
        [0.0, 1.0]
    };
    let n = (v[0] * v[0] + v[1] * v[1]).sqrt();
    [v[0] / n, v[1] / n]
}

fn near(p: &[f64], q: [f64; 2]) -> bool {
    (p[0] - q[0]).abs() < 2e-3 && (p[1] - q[1]).abs() < 2e-3
}

#[test]
fn from_both_sides_of_minimum_c_to_the_two_muller_brown_saddles() {
    let f = muller_brown();
    let c = minimum(&f, &[-0.05, 0.47]);
    let v = lowest_mode_2d(&f, &c);
    let mut found = Vec::new();
    for sign in [1.0, -1.0] {
        let d = [sign * v[0], sign * v[1]];
        let x0 = [c[0] + 0.01 * d[0], c[1] + 0.01 * d[1]];
        let r = follow(&f, &x0, &d, &options(0.05)).unwrap();
        assert!(
            r.converged,
            "side {sign}: not converged after {} iterations at {:?} (gmax {:.1e}, {} negative)",
            r.iterations, r.x, r.grad_max, r.index
        );
        found.push((r.x.clone(), r.energy));
    }
    // C lies between the two saddles of the A -> B path: one on each side
    let s1 = found.iter().find(|(x, _)| near(x, [-0.822, 0.624]));
    let s2 = found.iter().find(|(x, _)| near(x, [0.212, 0.293]));
    let (Some(s1), Some(s2)) = (s1, s2) else {
        panic!("saddles found: {found:?}");
    };
    assert!((s1.1 + 40.66).abs() < 1e-2, "S1 energy {}", s1.1);
    assert!((s2.1 + 72.25).abs() < 1e-2, "S2 energy {}", s2.1);
}

#[test]
fn from_points_of_straight_bands_along_their_tangents_to_the_saddle_between() {
    // a crude band top: a point of the straight line between two minima,
    // with the line as the direction to follow (as for a band's top image)
    let f = muller_brown();
    let a = minimum(&f, &[-0.56, 1.44]);
    let c = minimum(&f, &[-0.05, 0.47]);
    let b = minimum(&f, &[0.62, 0.03]);
    for (p, q, saddle, energy) in [
        (&a, &c, [-0.822, 0.624], -40.66),
        (&c, &b, [0.212, 0.293], -72.25),
    ] {
        for t in [0.3, 0.5, 0.7] {
            let x0 = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
            let d = [q[0] - p[0], q[1] - p[1]];
            let r = follow(&f, &x0, &d, &options(0.05)).unwrap();
            assert!(r.converged, "from {x0:?}: {r:?}");
            assert!(near(&r.x, saddle), "from {x0:?}: saddle at {:?}", r.x);
            assert!((r.energy - energy).abs() < 1e-2, "E = {}", r.energy);
            assert_eq!(r.index, 1);
            // the returned mode is the unstable one: negative curvature
            let v = r.mode.as_ref().expect("the followed mode");
            let h = f.hessian(&r.x).unwrap().to_dense();
            let curvature: f64 = (0..2)
                .flat_map(|i| (0..2).map(move |j| (i, j)))
                .map(|(i, j)| v[i] * h[(i, j)] * v[j])
                .sum();
            assert!(curvature < 0.0, "curvature {curvature}");
        }
    }
}

#[test]
fn leaves_an_exact_index_two_stationary_point_for_a_first_order_saddle() {
    // at (0, 0) the gradient vanishes: the step must come from the curvature
    let f = index_two_landscape();
    let r = follow(&f, &[0.0, 0.0], &[1.0, 0.0], &options(0.1)).unwrap();
    assert!(r.converged, "{r:?}");
    assert!(r.x[0].abs() < 1e-8, "x = {:?}", r.x);
    assert!(
        (r.x[1].abs() - 0.75f64.sqrt()).abs() < 1e-8,
        "x = {:?}",
        r.x
    );
    assert!((r.energy - 7.0 / 16.0).abs() < 1e-12, "E = {}", r.energy);
}

/// `Q` = product of Givens rotations in planes (i, i+1) by angles 0.3 + 0.1 i.
fn rotate(x: &[f64], transpose: bool) -> Vec<f64> {
    let n = x.len();
    let mut y = x.to_vec();
    let order: Vec<usize> = if transpose {
        (0..n - 1).rev().collect()
    } else {
        (0..n - 1).collect()
    };
    for i in order {
        let t = 0.3 + 0.1 * i as f64;
        let (c, s) = (t.cos(), if transpose { -t.sin() } else { t.sin() });
        let (a, b) = (y[i], y[i + 1]);
        y[i] = c * a - s * b;
        y[i + 1] = s * a + c * b;
    }
    y
}

fn wells(n: usize) -> (FnObjective, Vec<f64>) {
    let a: Vec<f64> = (0..n).map(|i| 1.0 + 0.37 * i as f64).collect();
    let ac = a.clone();
    let f = FnObjective::new(n, move |x, g| {
        let y = rotate(x, false);
        let mut e = 0.0;
        let gy: Vec<f64> = y
            .iter()
            .zip(&ac)
            .map(|(&yi, &ai)| {
                e += ai * (yi * yi - 1.0).powi(2);
                4.0 * ai * yi * (yi * yi - 1.0)
            })
            .collect();
        // ∇_x E = Qᵀ ∇_y E
        g.copy_from_slice(&rotate(&gy, true));
        e
    });
    (f, a)
}

#[test]
fn from_the_all_unstable_maximum_of_rotated_wells_to_a_first_order_saddle() {
    // n = 10 > the 8 modes computed per iteration: at the start every
    // computed mode is unstable and the rest of the space holds more
    for n in [6, 10] {
        let (f, a) = wells(n);
        // start near the index-n stationary point x = 0 (y = 0)
        let x0: Vec<f64> = (0..n).map(|i| 1e-3 * (i as f64 - 2.5)).collect();
        let mut d = vec![0.0; n];
        d[0] = 1.0;
        let r = follow(&f, &x0, &d, &options(0.2)).unwrap();
        assert!(r.converged, "n = {n}: {r:?}");
        let y = rotate(&r.x, false);
        let zeros: Vec<usize> = (0..n).filter(|&i| y[i].abs() < 1e-6).collect();
        assert_eq!(zeros.len(), 1, "n = {n}: y = {y:?}");
        for (i, yi) in y.iter().enumerate() {
            if i != zeros[0] {
                assert!((yi.abs() - 1.0).abs() < 1e-6, "n = {n}: y = {y:?}");
            }
        }
        let k = zeros[0];
        assert!(
            (r.energy - a[k]).abs() < 1e-9,
            "n = {n}: E = {} but a_{k} = {}",
            r.energy,
            a[k]
        );
    }
}

#[test]
fn a_convex_bowl_has_no_saddle_and_the_search_says_so() {
    let f = FnObjective::new(3, |x, g| {
        let w = [1.0, 2.0, 3.0];
        let mut e = 0.0;
        for i in 0..3 {
            e += 0.5 * w[i] * x[i] * x[i];
            g[i] = w[i] * x[i];
        }
        e
    });
    let r = follow(
        &f,
        &[0.0, 0.0, 0.0],
        &[1.0, 0.0, 0.0],
        &FollowOptions {
            max_iterations: 25,
            ..options(0.1)
        },
    )
    .unwrap();
    assert!(!r.converged);
    assert_eq!(r.iterations, 25);
    assert!(r.x.iter().all(|v| v.is_finite()) && r.energy.is_finite());
    assert_eq!(r.index, 0);
}

#[test]
fn bad_inputs_are_errors() {
    let f = index_two_landscape();
    let cases: [(&[f64], &[f64], FollowOptions, Status); 5] = [
        (&[0.0, 0.0], &[1.0], options(0.1), Status::ShapeMismatch),
        (
            &[0.0, 0.0],
            &[0.0, 0.0],
            options(0.1),
            Status::InvalidArgument,
        ),
        (
            &[0.0, 0.0],
            &[f64::NAN, 1.0],
            options(0.1),
            Status::NonFinite,
        ),
        (
            &[f64::NAN, 0.0],
            &[1.0, 0.0],
            options(0.1),
            Status::NonFinite,
        ),
        (
            &[0.0, 0.0],
            &[1.0, 0.0],
            options(-1.0),
            Status::InvalidArgument,
        ),
    ];
    for (x, d, o, status) in cases {
        let e = follow(&f, x, d, &o).unwrap_err();
        assert_eq!(e.status, status, "{e}");
    }
}

/// Newton–Raphson refinement (`dsm::path::refine::refine`) returns the same
/// result type: from beside the index-2 point (0, 0) of the hand-derived
/// landscape it lands there with a zero gradient, index 2 and
/// `converged == false` (not a first-order saddle); from beside the saddle
/// (0, √3/2) it lands on it, index 1, E = 7/16, converged.
#[test]
fn refinement_reports_the_index_it_lands_on() {
    use dsm::path::refine::{refine, RefineOptions};
    let f = index_two_landscape();
    let opt = RefineOptions {
        tol: 1e-10,
        max_step: 0.1,
        max_iterations: 50,
        saddle: Default::default(),
    };
    let top = refine(&f, &[0.02, -0.01], &opt).unwrap();
    assert!(top.grad_max <= 1e-10 && top.x.iter().all(|v| v.abs() < 1e-8));
    assert_eq!((top.index, top.converged), (2, false));
    let s = refine(&f, &[0.03, 0.85], &opt).unwrap();
    assert_eq!((s.index, s.converged), (1, true));
    assert!((s.x[1] - 0.75f64.sqrt()).abs() < 1e-8 && s.x[0].abs() < 1e-8);
    assert!((s.energy - 7.0 / 16.0).abs() < 1e-12);
    assert!(s.mode.is_none() && s.gradient_calls == 0);
}

//! A symmetric band stays on a symmetric index-2 saddle; pushing it along the
//! extra unstable mode finds the first-order saddle. And the divergence guard
//! rescues relaxations that run away.
//!
//! Landscape (derived by hand): E(x, y) = (x² − 1)² + y⁴ − 2 y² (1 − x²) + y²/2.
//! - minima (±1, 0), E = 0 (there ∂²E/∂x² = 8, ∂²E/∂y² = 1);
//! - (0, 0), E = 1: ∂²E/∂x² = −4, ∂²E/∂y² = −3, an index-2 saddle;
//! - (0, ±√3/2), E = 1 + 9/16 − 3/2 + 3/8 = 7/16: ∂E/∂y = y (4y² − 3) = 0,
//!   ∂²E/∂x² = −4 + 4y² = −1, ∂²E/∂y² = 12y² − 3 = 6, ∂²E/∂x∂y = 8xy = 0:
//!   first-order saddles.
//!
//! The energy is even in y, so a band on y = 0 feels no y force and converges
//! to the index-2 saddle (barrier 1); after `displace_band` it reaches a
//! first-order saddle (barrier 7/16).

use dsm::path::order::{displace_band, extra_unstable_modes};
use dsm::path::{linear_path, neb, saddle, string, PathOptimizer, RollbackOptions};
use dsm::solve::FnObjective;
use dsm::Status;

mod path_common;
use path_common::index_two_landscape as landscape;

/// The straight band between the minima, bent off y = 0 by 0.3 at mid-path.
fn bent_band() -> Vec<Vec<f64>> {
    let mut band = linear_path(&[-1.0, 0.0], &[1.0, 0.0], 10).unwrap();
    displace_band(
        &mut band,
        &[saddle::Mode {
            value: -3.0,
            vector: vec![0.0, 1.0],
        }],
        0.3,
    )
    .unwrap();
    band
}

fn neb_options() -> neb::NebOptions {
    neb::NebOptions {
        spring: 5.0,
        tol: 1e-7,
        climb_threshold: 1e-2,
        optimizer: PathOptimizer::Lbfgs {
            memory: 10,
            max_step: 0.02,
        },
        max_iterations: 50_000,
        progress: false,
        ..Default::default()
    }
}

#[test]
fn symmetric_band_stops_on_the_index_two_saddle_and_the_push_fixes_it() {
    let f = landscape();
    let band = linear_path(&[-1.0, 0.0], &[1.0, 0.0], 10).unwrap();
    let r = neb::run(&f, band, &neb_options()).unwrap();
    assert!(r.converged, "{} iterations", r.iterations);
    let top = &r.images[r.ts_index];
    assert!(top[0].abs() < 1e-6 && top[1] == 0.0, "top {top:?}");
    assert!((r.barrier - 1.0).abs() < 1e-10, "barrier {}", r.barrier);
    let check = saddle::check(&f, top, &Default::default()).unwrap();
    assert_eq!(check.negative, 2, "{:?}", check.lowest);

    let extra = extra_unstable_modes(&f, &r.images, r.ts_index, 2, &Default::default()).unwrap();
    assert_eq!(extra.len(), 1);
    // the extra mode is the y direction with eigenvalue −3
    assert!((extra[0].value + 3.0).abs() < 1e-6, "{}", extra[0].value);
    assert!(extra[0].vector[0].abs() < 1e-6);

    let mut band = r.images.clone();
    displace_band(&mut band, &extra, 0.1).unwrap();
    assert_eq!(band[0], r.images[0]);
    assert_eq!(band[10], r.images[10]);
    assert!((band[5][1].abs() - 0.1).abs() < 1e-12);

    let r2 = neb::run(&f, band.clone(), &neb_options()).unwrap();
    assert!(
        r2.converged,
        "it {} rb {} barrier {} top {:?} hist {:?}",
        r2.iterations,
        r2.rollbacks,
        r2.barrier,
        r2.images[r2.ts_index],
        &r2.history[r2.history.len().saturating_sub(3)..]
    );
    let top = &r2.images[r2.ts_index];
    assert!(
        top[0].abs() < 1e-5 && (top[1].abs() - 0.75f64.sqrt()).abs() < 1e-5,
        "top {top:?}"
    );
    assert!((r2.barrier - 7.0 / 16.0).abs() < 1e-9, "{}", r2.barrier);
    assert_eq!(
        saddle::check(&f, top, &Default::default())
            .unwrap()
            .negative,
        1
    );
    assert!(
        extra_unstable_modes(&f, &r2.images, r2.ts_index, 2, &Default::default())
            .unwrap()
            .is_empty()
    );

    // the string method finds the same first-order saddle from the pushed band
    let sopt = string::StringOptions {
        tol: 1e-7,
        optimizer: neb_options().optimizer,
        max_iterations: 50_000,
        progress: false,
        ..Default::default()
    };
    let rs = string::run(&f, band, &sopt).unwrap();
    assert!(rs.converged);
    assert!((rs.barrier - 7.0 / 16.0).abs() < 1e-9, "{}", rs.barrier);
}

#[test]
fn bad_inputs_of_the_push_are_errors() {
    let f = landscape();
    let band = linear_path(&[-1.0, 0.0], &[1.0, 0.0], 4).unwrap();
    assert_eq!(
        extra_unstable_modes(&f, &band, 0, 2, &Default::default())
            .unwrap_err()
            .status,
        Status::InvalidArgument
    );
    let modes = dsm::path::saddle::lowest_modes(&f, &band[2], 2, &Default::default()).unwrap();
    let mut short = vec![vec![0.0; 3]; 4];
    assert_eq!(
        displace_band(&mut short, &modes, 0.1).unwrap_err().status,
        Status::ShapeMismatch
    );
    let mut b = band.clone();
    assert_eq!(
        displace_band(&mut b, &modes, f64::NAN).unwrap_err().status,
        Status::NonFinite
    );
    assert_eq!(b, band, "a failed push leaves the band unchanged");
}

/// NEB with springs much stiffer than the landscape and an L-BFGS stepper
/// with a large step cap runs away (the band's energy grows without bound);
/// the guard rolls it back with smaller steps until it converges. Without the
/// guard the same run does not converge (so the test can fail).
#[test]
fn rollback_guard_rescues_a_runaway_band() {
    let f = landscape();
    let band = bent_band();
    let opt = neb::NebOptions {
        spring: 500.0,
        optimizer: PathOptimizer::Lbfgs {
            memory: 10,
            max_step: 0.5,
        },
        max_iterations: 20_000,
        ..neb_options()
    };
    let unguarded = neb::run(
        &f,
        band.clone(),
        &neb::NebOptions {
            rollback: RollbackOptions::disabled(),
            ..opt
        },
    )
    .unwrap();
    assert!(
        !unguarded.converged,
        "the stiff-spring run should fail unguarded"
    );
    assert!(
        unguarded.barrier > 10.0,
        "it ran away: {}",
        unguarded.barrier
    );
    let guarded = neb::run(&f, band, &opt).unwrap();
    assert!(guarded.converged, "{} rollbacks", guarded.rollbacks);
    assert!(guarded.rollbacks > 0);
    assert!(
        (guarded.barrier - 7.0 / 16.0).abs() < 1e-9,
        "{}",
        guarded.barrier
    );
    let top = &guarded.images[guarded.ts_index];
    assert!((top[1].abs() - 0.75f64.sqrt()).abs() < 1e-5, "top {top:?}");
}

/// The landscape, but NaN (a clear `NonFinite` error from the objective) for
/// |y| > 1.2: a runaway band hits it.
fn landscape_with_a_hole() -> FnObjective {
    let f = landscape();
    FnObjective::new(2, move |p, g| {
        let e = dsm::solve::Objective::value_gradient(&f, p, g).unwrap();
        if p[1].abs() > 1.2 {
            f64::NAN
        } else {
            e
        }
    })
}

/// When the guard gives up (here at the first divergence, `max_rollbacks` 0),
/// or the run ends on a diverged band, the result is the best evaluated band
/// (finite, below the initial energy), flagged not converged, never NaN.
#[test]
fn a_run_that_gives_up_reports_the_best_finite_band() {
    let f = landscape_with_a_hole();
    let band = bent_band();
    let initial_top = band
        .iter()
        .map(|im| dsm::solve::Objective::value(&f, im).unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    let reckless = PathOptimizer::Lbfgs {
        memory: 10,
        max_step: 0.5,
    };
    let no_rollbacks = RollbackOptions {
        max_rollbacks: 0,
        ..Default::default()
    };
    let r = neb::run(
        &f,
        band.clone(),
        &neb::NebOptions {
            spring: 500.0,
            optimizer: reckless,
            rollback: no_rollbacks,
            max_iterations: 20_000,
            ..neb_options()
        },
    )
    .unwrap();
    assert!(!r.converged);
    // it gave up at the first divergence, long before the iteration limit
    assert!(r.iterations < 1_000, "{} iterations", r.iterations);
    assert!(r.images.iter().flatten().all(|v| v.is_finite()));
    assert!(r
        .energies
        .iter()
        .all(|e| e.is_finite() && *e <= initial_top + 1e-12));
    assert!(r.images.iter().all(|im| im[1].abs() <= 1.2));
    // the reported energies belong to the reported images
    for (im, e) in r.images.iter().zip(&r.energies) {
        assert_eq!(dsm::solve::Objective::value(&f, im).unwrap(), *e);
    }
    // the string with a reckless stepper and no rollbacks: same guarantees
    let s = string::run(
        &f,
        band,
        &string::StringOptions {
            tol: 1e-7,
            optimizer: PathOptimizer::Lbfgs {
                memory: 10,
                max_step: 5.0,
            },
            rollback: no_rollbacks,
            max_iterations: 2_000,
            progress: false,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(s.images.iter().flatten().all(|v| v.is_finite()));
    for (im, e) in s.images.iter().zip(&s.energies) {
        assert_eq!(dsm::solve::Objective::value(&f, im).unwrap(), *e);
    }
}

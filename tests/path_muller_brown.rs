//! NEB and the string method on the Müller–Brown surface.
//!
//! Reference values: K. Müller and L. D. Brown, Theor. Chim. Acta 53, 75 (1979),
//! Table 1 (also quoted in e.g. Bonfanti & Kob, J. Chem. Phys. 147, 204104
//! (2017)): minima A (−0.558, 1.442) E = −146.70, B (0.623, 0.028) E = −108.17,
//! C (−0.050, 0.467) E = −80.77; saddles (−0.822, 0.624) E = −40.66 and
//! (0.212, 0.293) E = −72.25. The path A → B passes through C; its highest
//! saddle is the first one. The literature positions are given to 3 decimals,
//! hence the 2e-3 tolerances below; the
//! literature point is checked to be (nearly) stationary.

use dsm::path::{linear_path, neb, saddle, string, PathOptimizer, PathResult, RollbackOptions};
use dsm::solve::fire::FireOptions;
use dsm::solve::{FnObjective, Objective};
use dsm::Status;

mod path_common;
use path_common::{minimum, muller_brown};

fn fire() -> FireOptions {
    FireOptions {
        dt: 1e-4,
        dt_max: 2e-3,
        max_step: 0.01,
        ..Default::default()
    }
}

fn check_ts(f: &FnObjective, r: &PathResult, what: &str) {
    assert!(
        r.converged,
        "{what} did not converge in {} iterations",
        r.iterations
    );
    let ts = &r.images[r.ts_index];
    let e = r.energies[r.ts_index];
    assert!(
        (ts[0] + 0.822).abs() < 2e-3 && (ts[1] - 0.624).abs() < 2e-3,
        "{what}: saddle at {ts:?}"
    );
    assert!((e + 40.66).abs() < 1e-2, "{what}: saddle energy {e}");
    // the barrier from A: -40.66 - (-146.70) = 106.04 (literature, rounding 0.01 each)
    assert!(
        (r.barrier - 106.04).abs() < 2e-2,
        "{what}: barrier {}",
        r.barrier
    );
    // the climbing image is a first-order saddle
    let s = saddle::check(f, ts, &Default::default()).unwrap();
    assert_eq!(s.negative, 1, "{what}: eigenvalues {:?}", s.lowest);
    // the path passes near the intermediate minimum C: some image is within 0.1
    assert!(
        r.images
            .iter()
            .any(|im| (im[0] + 0.050).hypot(im[1] - 0.467) < 0.1),
        "{what}: path misses C"
    );
}

#[test]
fn literature_values_are_consistent() {
    let f = muller_brown();
    let a = minimum(&f, &[-0.5, 1.4]);
    assert!((a[0] + 0.558).abs() < 1e-3 && (a[1] - 1.442).abs() < 1e-3);
    assert!((f.value(&a).unwrap() + 146.70).abs() < 1e-2);
    let b = minimum(&f, &[0.6, 0.0]);
    assert!((b[0] - 0.623).abs() < 1e-3 && (b[1] - 0.028).abs() < 1e-3);
    assert!((f.value(&b).unwrap() + 108.17).abs() < 1e-2);
    // the literature saddle is a stationary point to the printed precision: its
    // gradient is small relative to |∇E| ~ 1e2 a step of 0.05 away
    let mut g = [0.0; 2];
    f.value_gradient(&[-0.822, 0.624], &mut g).unwrap();
    assert!(
        g[0].hypot(g[1]) < 0.5,
        "gradient at literature saddle {g:?}"
    );
}

#[test]
fn neb_finds_the_muller_brown_saddle() {
    let f = muller_brown();
    let (a, b) = (minimum(&f, &[-0.5, 1.4]), minimum(&f, &[0.6, 0.0]));
    let band = linear_path(&a, &b, 24).unwrap();
    let opt = neb::NebOptions {
        spring: 100.0,
        tol: 1e-4,
        climb_threshold: 5.0,
        optimizer: PathOptimizer::Fire(fire()),
        max_iterations: 100_000,
        ..Default::default()
    };
    let r = neb::run(&f, band, &opt).unwrap();
    check_ts(&f, &r, "NEB");
}

#[test]
fn string_finds_the_muller_brown_saddle() {
    let f = muller_brown();
    let (a, b) = (minimum(&f, &[-0.5, 1.4]), minimum(&f, &[0.6, 0.0]));
    let band = linear_path(&a, &b, 24).unwrap();
    let opt = string::StringOptions {
        tol: 1e-4,
        optimizer: PathOptimizer::Fire(fire()),
        max_iterations: 100_000,
        ..Default::default()
    };
    let r = string::run(&f, band, &opt).unwrap();
    check_ts(&f, &r, "string");
    // images are close to equally spaced along the path after reparametrisation
    let d: Vec<f64> = r.arc_length.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = r.arc_length.last().unwrap() / d.len() as f64;
    assert!(d
        .iter()
        .enumerate()
        .filter(|&(i, _)| i + 1 != r.ts_index && i != r.ts_index)
        .all(|(_, v)| (v - mean).abs() < 0.3 * mean));
}

#[test]
fn bad_paths_are_clear_errors() {
    let f = muller_brown();
    let good = vec![vec![0.0, 0.0], vec![0.1, 0.1], vec![0.2, 0.2]];
    let mut ragged = good.clone();
    ragged[1] = vec![0.1, 0.1, 0.1];
    assert_eq!(
        neb::run(&f, ragged.clone(), &Default::default())
            .unwrap_err()
            .status,
        Status::ShapeMismatch
    );
    assert_eq!(
        string::run(&f, ragged, &Default::default())
            .unwrap_err()
            .status,
        Status::ShapeMismatch
    );
    let mut nan = good.clone();
    nan[1][0] = f64::NAN;
    assert_eq!(
        neb::run(&f, nan, &Default::default()).unwrap_err().status,
        Status::NonFinite
    );
    assert_eq!(
        neb::run(&f, vec![], &Default::default())
            .unwrap_err()
            .status,
        Status::InvalidArgument
    );
    assert_eq!(
        string::run(&f, good[..2].to_vec(), &Default::default())
            .unwrap_err()
            .status,
        Status::InvalidArgument
    );
    assert_eq!(
        linear_path(&[0.0, 0.0], &[1.0, 1.0], 0).unwrap_err().status,
        Status::InvalidArgument
    );
    assert_eq!(
        linear_path(&[0.0], &[1.0, 1.0], 4).unwrap_err().status,
        Status::ShapeMismatch
    );
    let bad = neb::NebOptions {
        spring: -1.0,
        ..Default::default()
    };
    assert_eq!(
        neb::run(&f, good.clone(), &bad).unwrap_err().status,
        Status::InvalidArgument
    );
    let dup = vec![vec![0.0, 0.0], vec![0.0, 0.0], vec![0.2, 0.2]];
    assert_eq!(
        string::run(&f, dup, &Default::default())
            .unwrap_err()
            .status,
        Status::InvalidArgument
    );
}

#[test]
fn force_lbfgs_optimizer_finds_the_same_saddle() {
    let f = muller_brown();
    let (a, b) = (minimum(&f, &[-0.5, 1.4]), minimum(&f, &[0.6, 0.0]));
    let band = linear_path(&a, &b, 24).unwrap();
    let optimizer = PathOptimizer::Lbfgs {
        memory: 10,
        max_step: 0.01,
    };
    let opt = neb::NebOptions {
        spring: 100.0,
        tol: 1e-4,
        climb_threshold: 5.0,
        optimizer,
        max_iterations: 100_000,
        ..Default::default()
    };
    check_ts(
        &f,
        &neb::run(&f, band.clone(), &opt).unwrap(),
        "NEB (L-BFGS)",
    );
    let opt = string::StringOptions {
        tol: 1e-4,
        optimizer,
        max_iterations: 100_000,
        ..Default::default()
    };
    check_ts(&f, &string::run(&f, band, &opt).unwrap(), "string (L-BFGS)");
}

/// The Newton optimizer cases' common set-up: Müller–Brown, the straight
/// 24-interval band between minima A and B, and the rollback that breaks
/// Newton NEB's 2-cycle here (the upwind tangent of some images flips every
/// step; the optional force-growth and stagnation rollbacks halve the step).
fn newton_case() -> (FnObjective, Vec<Vec<f64>>, RollbackOptions) {
    let f = muller_brown();
    let (a, b) = (minimum(&f, &[-0.5, 1.4]), minimum(&f, &[0.6, 0.0]));
    let band = linear_path(&a, &b, 24).unwrap();
    let rollback = RollbackOptions {
        growth: 1000.0,
        patience: 3000,
        ..Default::default()
    };
    (f, band, rollback)
}

/// Newton optimizer with `refresh` iterations per kept factor.
fn newton(refresh: usize) -> PathOptimizer {
    PathOptimizer::Newton {
        max_step: 0.05,
        refresh,
    }
}

#[test]
fn newton_path_optimizer_finds_the_same_saddle() {
    // Hessian-preconditioned image steps (the Hessian here is by differences
    // of the analytic gradient, `Objective::hessian`'s default)
    let (f, band, rollback) = newton_case();
    let opt = neb::NebOptions {
        spring: 100.0,
        tol: 1e-4,
        climb_threshold: 5.0,
        optimizer: newton(1),
        max_iterations: 20_000,
        rollback,
        ..Default::default()
    };
    let r = neb::run(&f, band.clone(), &opt).unwrap();
    eprintln!("NEB (Newton): {} iterations", r.iterations);
    check_ts(&f, &r, "NEB (Newton)");
    let opt = string::StringOptions {
        tol: 1e-4,
        optimizer: newton(1),
        max_iterations: 20_000,
        rollback,
        ..Default::default()
    };
    let r = string::run(&f, band, &opt).unwrap();
    eprintln!("string (Newton): {} iterations", r.iterations);
    check_ts(&f, &r, "string (Newton)");
}

/// The Newton string with each image's factorisation kept for three
/// iterations (`refresh: 3`, as the cylinder's connection runs) still ends
/// on Müller–Brown's known saddle; `refresh: 0` is refused before any work.
#[test]
fn newton_string_with_kept_factorisations_finds_the_same_saddle() {
    let (f, band, rollback) = newton_case();
    let opt = string::StringOptions {
        tol: 1e-4,
        optimizer: newton(3),
        max_iterations: 20_000,
        rollback,
        ..Default::default()
    };
    let r = string::run(&f, band.clone(), &opt).unwrap();
    eprintln!("string (Newton, refresh 3): {} iterations", r.iterations);
    check_ts(&f, &r, "string (Newton, refresh 3)");
    let bad = string::StringOptions {
        optimizer: newton(0),
        ..opt
    };
    let err = string::run(&f, band, &bad).unwrap_err();
    assert!(err.to_string().contains("refresh"), "{err}");
}

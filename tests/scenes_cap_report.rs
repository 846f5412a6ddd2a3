//! The CSV text builders of `dsm::scenes::cap::report` and the studies of
//! `dsm::scenes::cap::studies`.
//!
//! Oracles: for the CSV builders, reports built by hand (every field chosen
//! so its printed form is exact) and the column lists the docs give; for the
//! studies, what follows from the inputs and from geometry: the hexagonal
//! ring mesh has `1 + 3 r (r + 1)` nodes, the element size is `R α / rings`,
//! the pipeline tolerance is `20 · 1e-8 E t (R α / 14)` (the formula
//! `transition_options` documents), the thesis's classification (§3.3.4:
//! λ_d = 4 monostable, λ_d = 6 bistable), and the same scene run through
//! `cap::run` (same inputs ⇒ same figures).

use dsm::path::pipeline::{MethodReport, TransitionReport};
use dsm::path::saddle::SaddleCheck;
use dsm::path::PathResult;
use dsm::progress::Silent;
use dsm::scenes::cap::report::{
    cap_csv, cap_row, csv_text, indentation_csv, path_csv, CAP_HEADER, INDENTATION_HEADER,
    PATH_HEADER,
};
use dsm::scenes::cap::studies::{
    self, Convergence, OptimizerComparison, OptimizerRun, ResolutionRow, CONVERGENCE_HEADER,
    OPTIMIZERS_HEADER,
};
use dsm::scenes::cap::{self, CapReport, CapScene, PathOptimizerKind, Release, Sample, Timings};
use dsm::solve::{MinResult, StopReason};
use dsm::Status;

fn coarse(lambda_d: f64) -> CapScene {
    CapScene {
        rings: 5,
        steps: 20,
        images: 8,
        lambda_d,
        ..CapScene::default()
    }
}

fn sample(travel: f64, apex_z: f64, force: f64, energy: f64, converged: bool) -> Sample {
    Sample {
        travel,
        apex_z,
        force,
        energy,
        state: vec![],
        converged,
    }
}

fn path(barrier: f64, iterations: usize, converged: bool, rollbacks: usize) -> PathResult {
    PathResult {
        images: vec![vec![0.0], vec![1.0], vec![2.0]],
        energies: vec![0.0, barrier, 0.5],
        arc_length: vec![0.0, 1.0, 2.0],
        s_l1: vec![0.0, 1.0, 2.0],
        ts_index: 1,
        barrier,
        history: vec![(1.0, barrier); iterations],
        iterations,
        converged,
        rollbacks,
    }
}

/// A report built by hand: α = 0.2, λ_d = 4.5, t = 0.5, 91 nodes, largest
/// force 325.5, released apex z (negative: bistable when `transition` is
/// given), 3.137 s (printed 3.14).
fn report(apex_z: f64, transition: Option<TransitionReport>) -> CapReport {
    CapReport {
        scene: CapScene {
            alpha: 0.2,
            lambda_d: 4.5,
            ..CapScene::default()
        },
        thickness: 0.5,
        height: 3.0,
        nodes: 91,
        samples: vec![],
        max_force: 325.5,
        release: Release {
            state: vec![],
            apex_z,
            bistable: apex_z < 0.0,
            min: MinResult {
                x: vec![],
                energy: 0.0,
                gradient: vec![],
                iterations: 1,
                evaluations: 1,
                reason: StopReason::GradientMaxNorm,
            },
        },
        transition,
        seconds: Timings {
            total: 3.137,
            ..Timings::default()
        },
    }
}

/// NEB converged (barrier 2, 23 iterations, 1 rollback, no push), string not
/// converged (barrier 1.5, 30 000 iterations, 2 rollbacks, 4 pushes), one
/// negative eigenvalue at the transition state.
fn transition() -> TransitionReport {
    TransitionReport {
        neb: Some(MethodReport {
            path: path(2.0, 23, true, 1),
            pushes: 0,
            seconds: 1.0,
        }),
        string: Some(MethodReport {
            path: path(1.5, 30_000, false, 2),
            pushes: 4,
            seconds: 1.0,
        }),
        saddle: SaddleCheck {
            negative: 1,
            lowest: vec![-1.0, 2.0],
            scale: 2.0,
            method: "dense",
        },
        saddle_seconds: 0.0,
    }
}

/// The header has the 16 columns the docs list, in order.
#[test]
fn cap_header_lists_the_documented_columns() {
    let cols: Vec<&str> = CAP_HEADER.split(',').collect();
    assert_eq!(
        cols,
        [
            "alpha",
            "lambda_d",
            "thickness",
            "nodes",
            "regime",
            "max_indent_force",
            "released_apex_z",
            "barrier",
            "neb_barrier",
            "string_barrier",
            "neb_iterations",
            "string_iterations",
            "rollbacks",
            "pushes",
            "ts_negative_eigenvalues",
            "seconds"
        ]
    );
}

/// A monostable row: the scene's α and λ_d, the report's figures in their
/// formats (t 6 decimals, force 10-digit mantissa, apex 6 decimals, seconds
/// 2 decimals) and eight empty transition columns.
#[test]
fn monostable_row_is_the_report_fields_with_empty_transition_columns() {
    let r = report(1.25, None);
    assert_eq!(
        cap_row(&r),
        "0.2,4.5,0.500000,91,monostable,3.2550000000e2,1.250000,,,,,,,,,3.14"
    );
}

/// A bistable row: barrier = the lowest converged one (NEB's 2, not the
/// unconverged string's 1.5), the unconverged string barrier left empty,
/// iterations per method, rollbacks (1 + 2) and pushes (0 + 4) summed.
#[test]
fn bistable_row_sums_and_blanks_as_documented() {
    let r = report(-1.25, Some(transition()));
    let row = cap_row(&r);
    assert_eq!(
        row,
        "0.2,4.5,0.500000,91,bistable,3.2550000000e2,-1.250000,\
         2.0000000000e0,2.0000000000e0,,23,30000,3,4,1,3.14"
    );
    assert_eq!(row.split(',').count(), CAP_HEADER.split(',').count());
    let csv = cap_csv(&[report(1.25, None), r]);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines, [CAP_HEADER, &cap_row(&report(1.25, None)), &row]);
    assert!(csv.ends_with('\n'));
    assert_eq!(cap_csv(&[]), format!("{CAP_HEADER}\n"));
}

/// The indentation curve: one row per sample, in 10-digit scientific notation.
#[test]
fn indentation_csv_is_one_row_per_sample() {
    let text = indentation_csv(&[
        sample(0.0, 3.0, 0.0, 0.0, true),
        sample(0.25, 2.75, 12.5, 1.5, false),
    ]);
    assert_eq!(
        text,
        format!(
            "{INDENTATION_HEADER}\n\
             0.0000000000e0,3.0000000000e0,0.0000000000e0,0.0000000000e0,true\n\
             2.5000000000e-1,2.7500000000e0,1.2500000000e1,1.5000000000e0,false\n"
        )
    );
    assert_eq!(
        INDENTATION_HEADER,
        "travel,apex_z,force,elastic_energy,converged"
    );
}

/// A path through the natural and the mirrored state: the apex column is
/// +h and −h (the mirror z → −z of the apex); bad shapes are errors.
#[test]
fn path_csv_reads_the_apex_of_each_image() {
    let c = cap::CapScene {
        rings: 3,
        ..CapScene::default()
    }
    .build()
    .unwrap();
    let p = PathResult {
        images: vec![c.natural(), c.mirrored()],
        energies: vec![0.0, 10.0],
        arc_length: vec![0.0, 2.0],
        s_l1: vec![0.0, 4.0],
        ts_index: 1,
        barrier: 10.0,
        history: vec![],
        iterations: 0,
        converged: true,
        rollbacks: 0,
    };
    let text = path_csv(&c, &p).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], PATH_HEADER);
    assert_eq!(lines.len(), 3);
    for (k, sign) in [(1, 1.0), (2, -1.0)] {
        let f: Vec<&str> = lines[k].split(',').collect();
        assert_eq!(f[0], (k - 1).to_string());
        let apex: f64 = f[4].parse().unwrap();
        assert!(
            (apex - sign * c.height).abs() <= 1e-9 * c.height,
            "{apex} vs {}",
            c.height
        );
    }
    assert_eq!(lines[2].split(',').nth(2), Some("4.0000000000e0"));
    // an image that does not fit the free DOFs, and a missing energy
    let short = PathResult {
        images: vec![vec![0.0; 3]],
        energies: vec![0.0],
        arc_length: vec![0.0],
        s_l1: vec![0.0],
        ..p.clone()
    };
    assert!(path_csv(&c, &short).is_err());
    let ragged = PathResult {
        energies: vec![0.0],
        ..p
    };
    assert_eq!(
        path_csv(&c, &ragged).unwrap_err().status,
        Status::ShapeMismatch
    );
}

#[test]
fn csv_text_ends_every_line() {
    assert_eq!(
        csv_text("a,b", ["1,2".to_string(), "3,4".to_string()]),
        "a,b\n1,2\n3,4\n"
    );
}

/// `convergence.csv` rows: the struct's fields in their formats.
#[test]
fn convergence_csv_is_the_rows_fields() {
    let c = Convergence {
        rows: vec![ResolutionRow {
            rings: 8,
            nodes: 217,
            element_size: 3.775,
            max_force: 329.66,
            released_apex_z: -2.5,
            seconds: 0.5,
        }],
    };
    assert_eq!(
        c.to_csv(),
        format!("{CONVERGENCE_HEADER}\n8,217,3.7750,3.296600e2,-2.500000,0.50\n")
    );
    assert_eq!(
        CONVERGENCE_HEADER,
        "rings,nodes,element_size,max_indent_force,released_apex_z,seconds"
    );
}

/// `optimizers.csv` rows, the running minimum of the force history (a
/// brute-force minimum over each prefix) and the mean time per iteration.
#[test]
fn optimizer_rows_and_force_summaries() {
    let run = OptimizerRun {
        optimizer: PathOptimizerKind::Lbfgs,
        method: "string",
        converged: false,
        iterations: 4,
        rollbacks: 2,
        barrier: 884.5,
        seconds: 2.0,
        force_history: vec![3.0, 1.0, 2.0, 0.5],
    };
    assert_eq!(run.csv_row(), "lbfgs,string,false,4,2,8.845000000e2,2.00");
    let best = run.best_force();
    for (k, b) in best.iter().enumerate() {
        let brute = run.force_history[..=k]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert_eq!(*b, brute);
    }
    assert_eq!(run.seconds_per_iteration(), 0.5);
    let mut all = OptimizerComparison::default();
    all.append(OptimizerComparison {
        runs: vec![run.clone()],
        tol: 0.25,
    });
    all.append(OptimizerComparison {
        runs: vec![run.clone()],
        tol: 0.5,
    });
    assert_eq!(all.tol, 0.5);
    assert_eq!(
        all.to_csv(),
        format!(
            "{OPTIMIZERS_HEADER}\n{}\n{}\n",
            run.csv_row(),
            run.csv_row()
        )
    );
}

/// Two coarse resolutions: rings as given, `1 + 3 r (r + 1)` nodes, element
/// size `R α / r`, a positive largest force, the released cap inverted
/// (λ_d = 6: bistable), and the same figures as `cap::run` of that scene.
#[test]
fn convergence_rows_follow_from_the_rings() {
    let scene = coarse(6.0);
    let c = studies::convergence(&scene, &[4, 5], &Silent).unwrap();
    assert_eq!(c.rows.iter().map(|r| r.rings).collect::<Vec<_>>(), [4, 5]);
    for r in &c.rows {
        let n = r.rings;
        assert_eq!(r.nodes, 1 + 3 * n * (n + 1));
        assert_eq!(r.element_size, scene.radius * scene.alpha / n as f64);
        assert!(r.max_force > 0.0 && r.released_apex_z < 0.0, "{r:?}");
        assert!(r.seconds >= 0.0);
    }
    let (_, full) = cap::run(&scene, &Silent).unwrap();
    assert_eq!(c.rows[1].max_force, full.max_force);
    assert_eq!(c.rows[1].released_apex_z, full.release.apex_z);
    assert_eq!(c.to_csv().lines().count(), 3);
    // a resolution the scene rejects is an error naming the key
    let e = studies::resolution(&scene, 1, &Silent).unwrap_err();
    assert!(e.message.contains("rings"), "{e}");
}

/// Newton path images on a bistable coarse cap: NEB then string, both
/// converged, the figures of `cap::run` of the same scene, and the
/// tolerance of the documented formula. A monostable cap is an error.
#[test]
fn optimizer_runs_report_both_methods_of_the_pipeline() {
    let scene = coarse(6.0);
    let c = studies::optimizer_runs(&scene, PathOptimizerKind::Newton, &Silent).unwrap();
    let methods: Vec<&str> = c.runs.iter().map(|r| r.method).collect();
    assert_eq!(methods, ["neb", "string"]);
    let (built, full) = cap::run(&scene, &Silent).unwrap();
    let t = full.transition.unwrap();
    for (r, m) in c.runs.iter().zip([&t.neb, &t.string]) {
        let m = m.as_ref().unwrap();
        assert_eq!(r.optimizer, PathOptimizerKind::Newton);
        assert!(r.converged && r.iterations > 0);
        assert_eq!(
            (r.barrier, r.iterations, r.rollbacks),
            (m.path.barrier, m.path.iterations, m.path.rollbacks)
        );
        assert_eq!(r.force_history.len(), m.path.history.len());
        assert!(r.best_force().windows(2).all(|w| w[1] <= w[0]));
    }
    let h = scene.radius * scene.alpha / 14.0;
    let tol = 20.0 * 1e-8 * scene.young * built.thickness * h;
    assert!((c.tol - tol).abs() <= 1e-12 * tol, "{} vs {tol}", c.tol);
    let e = studies::optimizer_runs(&coarse(4.0), PathOptimizerKind::Newton, &Silent).unwrap_err();
    assert!(e.message.contains("not bistable"), "{e}");
    assert_eq!(
        studies::compare_optimizers(&scene, &[], &Silent).unwrap(),
        OptimizerComparison::default()
    );
}

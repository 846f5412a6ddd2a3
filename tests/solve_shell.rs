//! All four minimizers on a small loaded shell reach the gradient tolerance and
//! agree on the energy (the oracle is their mutual agreement plus the gradient
//! norm each reports, recomputed here independently).

mod common;
use common::network_cap;

use dsm::solve::{cg, fire, lbfgs, newton, Objective, StopCriteria};

#[test]
fn four_minimizers_agree_on_a_loaded_cap() {
    let (mut p, apex) = network_cap(4, 2.0);
    p.add_point_force(apex, [0.0, 0.0, -20.0]).unwrap();
    let y0 = p.reference_free();
    let tol = 1e-7;
    let stop = StopCriteria {
        grad_max: tol,
        max_iterations: 100_000,
        max_evaluations: 1_000_000,
        ..Default::default()
    };
    let runs = [
        (
            "L-BFGS",
            lbfgs::minimize(
                &p,
                &y0,
                &lbfgs::LbfgsOptions {
                    stop,
                    ..Default::default()
                },
            )
            .unwrap(),
        ),
        (
            "CG",
            cg::minimize(
                &p,
                &y0,
                &cg::CgOptions {
                    stop,
                    ..Default::default()
                },
            )
            .unwrap(),
        ),
        (
            "Newton",
            newton::minimize(
                &p,
                &y0,
                &newton::NewtonOptions {
                    stop,
                    ..Default::default()
                },
            )
            .unwrap(),
        ),
        (
            "FIRE",
            fire::minimize(
                &p,
                &y0,
                &fire::FireOptions {
                    dt: 0.02,
                    dt_max: 0.2,
                    max_step: 0.1,
                    stop,
                    ..Default::default()
                },
            )
            .unwrap(),
        ),
    ];
    let e_ref = runs[0].1.energy;
    for (name, r) in &runs {
        assert!(
            r.converged(),
            "{name}: {:?} after {} iterations, gmax {}",
            r.reason,
            r.iterations,
            r.grad_max()
        );
        let mut g = vec![0.0; p.dim()];
        let e = p.value_gradient(&r.x, &mut g).unwrap();
        assert!(max_abs(&g) <= tol, "{name}: gradient {}", max_abs(&g));
        assert_eq!(e, r.energy);
        assert!(
            (r.energy - e_ref).abs() <= 1e-9 * e_ref.abs(),
            "{name}: E = {} vs {e_ref}",
            r.energy
        );
        eprintln!(
            "{name}: E = {:.12e}, {} iterations, {} evaluations",
            r.energy, r.iterations, r.evaluations
        );
    }
    assert!(
        e_ref < 0.0,
        "the load does work, so the loaded minimum is below the rest energy 0"
    );
}

/// `max_i |v_i|`.
fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

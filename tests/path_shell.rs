//! NEB and the string method on a small bistable shell: a shallow spherical cap
//! (Koiter membrane + hinge bending, α = 0.2, λ_d = 6: bistable in the thesis,
//! §3.3.4) between its natural state and its mirror-inverted state.
//! Oracles: the two methods are independent (springs vs spline
//! reparametrisation) and must agree on the barrier; the climbing image must
//! have exactly one negative Hessian eigenvalue (dense, on the free DOFs).

use dsm::path::order::{relax_to_first_order, PushOptions};
use dsm::path::{linear_path, neb, saddle, string, PathOptimizer};
use dsm::problem::Problem;
use dsm::scenes::cap::{Cap, CapScene};
use dsm::solve::{newton, Objective, StopCriteria};

/// The α = 0.2, λ_d = 6 cap of R = 151, ν = −0.3 (eq. 3.40 thickness) on a
/// coarse 6-ring mesh, built by the library's cap scene.
fn cap() -> Cap {
    CapScene {
        rings: 6,
        lambda_d: 6.0,
        ..CapScene::default()
    }
    .build()
    .unwrap()
}

fn thickness() -> f64 {
    cap().thickness
}

/// The scene, its natural and relaxed inverted states, the perturbed straight
/// band, the gradient tolerance and the thickness.
struct Scene {
    p: Problem,
    natural: Vec<f64>,
    inv: dsm::solve::MinResult,
    band: Vec<Vec<f64>>,
    gtol: f64,
}

fn scene() -> Scene {
    let cap = cap();
    let t = cap.thickness;
    let natural = cap.natural();
    // mirror image through the base plane, then relax: stays inverted when bistable
    let mirrored = cap.mirrored();
    let gtol = 1e-6 * 71000.0 * t;
    let stop = StopCriteria {
        grad_max: gtol,
        max_iterations: 200,
        ..Default::default()
    };
    let inv = newton::minimize(
        &cap.problem,
        &mirrored,
        &newton::NewtonOptions {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(inv.converged(), "{:?}", inv.reason);
    let apex_z = cap.apex_z(&inv.x).unwrap();
    assert!(
        apex_z < 0.0,
        "λ_d = 6 should be bistable (apex z = {apex_z})"
    );
    assert!(inv.energy > 0.0);
    let mut band = linear_path(&natural, &inv.x, 10).unwrap();
    // break the axial symmetry of the straight path (a symmetric band stays
    // symmetric and may converge to an axisymmetric higher-order saddle): the
    // scene's small cos θ and cos 2θ perturbation of z on the interior images
    cap.break_symmetry(&mut band);
    Scene {
        p: cap.problem,
        natural,
        inv,
        band,
        gtol,
    }
}

#[test]
fn neb_and_string_agree_on_a_bistable_cap() {
    let Scene {
        p,
        natural,
        inv,
        band,
        gtol,
    } = scene();
    let t = thickness();
    let tol = 10.0 * gtol;
    let optimizer = PathOptimizer::Lbfgs {
        memory: 20,
        max_step: 0.2 * t,
    };
    let nopt = neb::NebOptions {
        spring: 1e3,
        tol,
        climb_threshold: 20.0 * tol,
        optimizer,
        max_iterations: 50_000,
        ..Default::default()
    };
    let nr = neb::run(&p, band.clone(), &nopt).unwrap();
    assert!(
        nr.converged,
        "NEB: {} iterations, history tail {:?}",
        nr.iterations,
        nr.history.last()
    );
    let sopt = string::StringOptions {
        tol,
        optimizer,
        max_iterations: 50_000,
        ..Default::default()
    };
    let sr = string::run(&p, band, &sopt).unwrap();
    assert!(
        sr.converged,
        "string: {} iterations, tail {:?}",
        sr.iterations,
        &sr.history[sr.history.len() - 3..]
    );
    eprintln!(
        "barriers: NEB {:.6e}, string {:.6e}; inverted-state energy {:.6e}",
        nr.barrier, sr.barrier, inv.energy
    );
    assert!(nr.barrier > inv.energy && nr.barrier > 0.0);
    assert!(
        (nr.barrier - sr.barrier).abs() <= 1e-2 * nr.barrier,
        "NEB {} vs string {}",
        nr.barrier,
        sr.barrier
    );
    // the climbing images are stationary points ...
    for (what, r) in [("NEB", &nr), ("string", &sr)] {
        let mut g = vec![0.0; p.dim()];
        p.value_gradient(&r.images[r.ts_index], &mut g).unwrap();
        assert!(
            max_abs(&g) <= tol,
            "{what}: |g| at the climbing image {}",
            max_abs(&g)
        );
        // ... with exactly one negative eigenvalue
        let s = saddle::check(&p, &r.images[r.ts_index], &Default::default()).unwrap();
        assert_eq!(s.method, "dense");
        assert_eq!(s.negative, 1, "{what}: lowest eigenvalues {:?}", s.lowest);
        // Lanczos on HVPs (fewer steps than the dimension) finds the same negative eigenvalue
        let lopt = saddle::SaddleOptions {
            dense_limit: 0,
            lanczos_steps: 150,
            ..Default::default()
        };
        let l = saddle::check(&p, &r.images[r.ts_index], &lopt).unwrap();
        assert_eq!(l.method, "lanczos");
        assert!(p.dim() > 300);
        assert_eq!(l.negative, 1, "{what}: Lanczos lowest {:?}", l.lowest);
        assert!(
            (l.lowest[0] - s.lowest[0]).abs() <= 1e-6 * s.scale,
            "{what}: {} vs {}",
            l.lowest[0],
            s.lowest[0]
        );
    }
    // the end states are minima: no negative eigenvalue
    assert_eq!(
        saddle::check(&p, &inv.x, &Default::default())
            .unwrap()
            .negative,
        0
    );
    assert_eq!(
        saddle::check(&p, &natural, &Default::default())
            .unwrap()
            .negative,
        0
    );
}

/// The Hessian-preconditioned path optimizer reaches the same saddle as the
/// force L-BFGS runs above (an independent stepping scheme: exact Newton
/// steps per image instead of quasi-Newton on the whole band) in far fewer
/// iterations; NEB and string agree, and the climbing image is first order.
#[test]
fn newton_path_optimizer_finds_the_same_saddle() {
    let Scene {
        p, inv, band, gtol, ..
    } = scene();
    let t = thickness();
    let tol = 10.0 * gtol;
    let optimizer = PathOptimizer::Newton {
        max_step: t,
        refresh: 1,
    };
    // a path may settle on a higher-order saddle (the band is nearly
    // axisymmetric): push it off along the extra unstable modes and relax again
    let push = PushOptions::new(t);
    let (nr, npush) = relax_to_first_order(&p, band.clone(), &push, |b| {
        neb::run(
            &p,
            b,
            &neb::NebOptions {
                spring: 1e3,
                tol,
                climb_threshold: 20.0 * tol,
                optimizer,
                max_iterations: 2_000,
                ..Default::default()
            },
        )
    })
    .unwrap();
    assert!(nr.converged, "NEB (Newton): {} iterations", nr.iterations);
    let (sr, spush) = relax_to_first_order(&p, band.clone(), &push, |b| {
        string::run(
            &p,
            b,
            &string::StringOptions {
                tol,
                optimizer,
                max_iterations: 2_000,
                ..Default::default()
            },
        )
    })
    .unwrap();
    assert!(
        sr.converged,
        "string (Newton): {} iterations",
        sr.iterations
    );
    // the L-BFGS reference on the same band
    let lr = neb::run(
        &p,
        band,
        &neb::NebOptions {
            spring: 1e3,
            tol,
            climb_threshold: 20.0 * tol,
            optimizer: PathOptimizer::Lbfgs {
                memory: 20,
                max_step: 0.2 * t,
            },
            max_iterations: 50_000,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(lr.converged);
    eprintln!(
        "Newton: NEB {:.6e} ({} it, {npush} pushes), string {:.6e} ({} it, {spush} pushes); L-BFGS NEB {:.6e} ({} it)",
        nr.barrier, nr.iterations, sr.barrier, sr.iterations, lr.barrier, lr.iterations
    );
    for (what, b) in [("NEB", nr.barrier), ("string", sr.barrier)] {
        assert!(
            (b - lr.barrier).abs() <= 1e-3 * lr.barrier,
            "{what} (Newton) {b} vs L-BFGS {}",
            lr.barrier
        );
    }
    assert!(nr.barrier > inv.energy);
    // the lowest mode at the saddle: shift-invert Lanczos Ritz pairs (kept only
    // when their residual is small) equal the dense eigenpair
    let ts = &nr.images[nr.ts_index];
    let dense = saddle::lowest_modes(&p, ts, 2, &Default::default()).unwrap();
    let lanczos = saddle::lowest_modes(
        &p,
        ts,
        2,
        &saddle::SaddleOptions {
            dense_limit: 0,
            lanczos_steps: 150,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!lanczos.is_empty());
    assert!(dense[0].value < 0.0);
    assert!(
        (lanczos[0].value - dense[0].value).abs() <= 1e-6 * dense[0].value.abs().max(1.0),
        "{} vs {}",
        lanczos[0].value,
        dense[0].value
    );
    let overlap: f64 = lanczos[0]
        .vector
        .iter()
        .zip(&dense[0].vector)
        .map(|(a, b)| a * b)
        .sum();
    assert!((overlap.abs() - 1.0).abs() < 1e-6, "overlap {overlap}");
    for r in [&nr, &sr] {
        let s = saddle::check(&p, &r.images[r.ts_index], &Default::default()).unwrap();
        assert_eq!(s.negative, 1, "lowest eigenvalues {:?}", s.lowest);
    }
}

/// `max_i |v_i|`.
fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

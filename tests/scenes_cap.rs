//! The spherical-cap scene and protocol of `dsm::scenes::cap` (thesis §3.3).
//!
//! Oracles: eq. 3.40 and the thicknesses printed in Table 3.1; the thesis's
//! classification (§3.3.4: monostable for λ_d = 4, bistable for λ_d = 6);
//! NEB and the string method are independent (springs vs spline
//! reparametrisation) and must agree on the barrier; the transition state
//! must have exactly one negative Hessian eigenvalue; scene-file errors must
//! name the key.

use dsm::progress::Silent;
use dsm::scenes::cap::{self, table_thickness, CapModel, CapScene};
use dsm::scenes::from_toml_str;
use dsm::solve::Objective;

#[test]
fn default_thickness_is_eq_3_40_and_matches_table_3_1() {
    // eq. 3.40: t = R α² √(12 (1 − ν²)) / λ_d², R = 151, ν = −0.3
    for (alpha, lambda_d) in [(0.2, 4.0), (0.2, 4.5), (0.2, 5.0), (0.2, 6.0)] {
        let s = CapScene {
            alpha,
            lambda_d,
            ..CapScene::default()
        };
        let t = 151.0 * alpha * alpha * (12.0f64 * 0.91).sqrt() / (lambda_d * lambda_d);
        assert!((s.thickness() - t).abs() < 1e-12 * t);
        // Table 3.1 prints 4 decimals for α = 0.2 (its α = 0.6 rows do not follow eq. 3.40)
        let printed = table_thickness(alpha, lambda_d).unwrap();
        assert!((t - printed).abs() < 6e-5, "{t} vs Table 3.1 {printed}");
        let from_table = CapScene {
            table_thickness: true,
            ..s.clone()
        };
        assert_eq!(from_table.thickness(), printed);
    }
    let explicit = CapScene {
        thickness: Some(0.5),
        ..CapScene::default()
    };
    assert_eq!(explicit.thickness(), 0.5);
}

#[test]
fn scene_files_set_keys_and_reject_unknown_keys_and_bad_values() {
    let s: CapScene = from_toml_str(
        "alpha = 0.6\nlambda_d = 6.0\nrings = 9\npath_optimizer = \"lbfgs\"\nmodel = \"network\"\n",
        "cap.toml",
    )
    .unwrap();
    assert_eq!((s.alpha, s.lambda_d, s.rings), (0.6, 6.0, 9));
    assert_eq!(s.model, CapModel::Network);
    assert_eq!(
        s.young,
        CapScene::default().young,
        "unset keys keep defaults"
    );

    let e = from_toml_str::<CapScene>("alpha = 0.2\nthicknes = 1.0\n", "cap.toml").unwrap_err();
    assert!(
        e.message.contains("unknown field `thicknes`"),
        "{}",
        e.message
    );
    assert!(e.message.starts_with("cap.toml: "), "{}", e.message);
    let e = from_toml_str::<CapScene>("rings = \"many\"\n", "cap.toml").unwrap_err();
    assert!(e.message.contains("rings"), "{}", e.message);
    let e = from_toml_str::<CapScene>("path_optimizer = \"bfgs\"\n", "cap.toml").unwrap_err();
    assert!(e.message.contains("bfgs"), "{}", e.message);

    for (text, msg) in [
        (
            "thickness = -1.0",
            "scene key `thickness` must be a finite number > 0 (got -1)",
        ),
        (
            "lambda_d = 0.0",
            "scene key `lambda_d` must be a finite number > 0 (got 0)",
        ),
        (
            "lambda_d = -2.0",
            "scene key `lambda_d` must be a finite number > 0 (got -2)",
        ),
        (
            "poisson = 0.5",
            "scene key `poisson` must be in (-1, 0.5) (got 0.5)",
        ),
        (
            "rings = 1",
            "scene key `rings` must be in [2, 815] (at most 2e6 nodes) (got 1)",
        ),
        (
            "images = 1",
            "scene key `images` must be in [2, 1000] (got 1)",
        ),
        (
            "neb = false\nstring = false",
            "scene key `neb` must be true when string = false (got false)",
        ),
    ] {
        let s: CapScene = from_toml_str(text, "cap.toml").unwrap();
        let e = s.validate().unwrap_err();
        assert_eq!(e.message, msg);
        let e = s.build().unwrap_err();
        assert_eq!(e.message, msg, "build validates first");
    }
}

#[test]
fn scene_constraints_are_the_thesis_boundary_conditions() {
    let c = CapScene {
        rings: 4,
        ..CapScene::default()
    }
    .build()
    .unwrap();
    // edge nodes in their plane, apex fixed in x-y, one edge node's y
    assert_eq!(c.constraints.len(), c.boundary.len() + 3);
    assert_eq!(c.problem.dim(), 3 * c.mesh.nnode() - c.boundary.len() - 3);
    for &n in &c.boundary {
        assert!(c.problem.is_fixed(n, 2) && !c.problem.is_fixed(n, 0));
    }
    assert!(c.problem.is_fixed(0, 0) && c.problem.is_fixed(0, 1) && !c.problem.is_fixed(0, 2));
    assert!(c.problem.is_fixed(c.xaxis, 1));
    assert!(c.mesh.points[c.xaxis][1].abs() < 1e-12 && c.mesh.points[c.xaxis][0] > 0.0);
    // the apex starts at the cap height, and mirrored is its reflection
    assert!((c.apex_z(&c.natural()).unwrap() - c.height).abs() < 1e-12);
    assert!((c.apex_z(&c.mirrored()).unwrap() + c.height).abs() < 1e-12);
}

#[test]
fn coarse_caps_classify_as_the_thesis_and_neb_and_string_agree() {
    let coarse = CapScene {
        rings: 5,
        steps: 20,
        images: 8,
        ..CapScene::default()
    };
    // λ_d = 4: monostable (thesis §3.3.4); no transition is computed
    let (_, mono) = cap::run(
        &CapScene {
            lambda_d: 4.0,
            ..coarse.clone()
        },
        &Silent,
    )
    .unwrap();
    assert_eq!(mono.regime(), "monostable");
    assert!(mono.release.apex_z > 0.0 && mono.transition.is_none());
    assert_eq!(mono.samples.len(), 21);
    assert!(mono.max_force > 0.0);

    // λ_d = 6: bistable; the two methods agree and the saddle is first order
    let (c, bi) = cap::run(
        &CapScene {
            lambda_d: 6.0,
            ..coarse
        },
        &Silent,
    )
    .unwrap();
    assert_eq!(bi.regime(), "bistable");
    assert!(bi.release.apex_z < 0.0 && bi.release.min.converged());
    let t = bi.transition.as_ref().unwrap();
    let (n, s) = (
        &t.neb.as_ref().unwrap().path,
        &t.string.as_ref().unwrap().path,
    );
    assert!(n.converged && s.converged);
    let rel = (n.barrier - s.barrier).abs() / n.barrier;
    assert!(
        rel < 1e-3,
        "NEB {} vs string {}: {rel:e}",
        n.barrier,
        s.barrier
    );
    assert_eq!(t.saddle.negative, 1, "{:?}", t.saddle.lowest);
    assert_eq!(t.barrier(), Some(n.barrier.min(s.barrier)));
    // the barrier sits between the two minima's energies and above both
    let e_inv = c.problem.elastic_energy(&bi.release.state).unwrap();
    assert!(n.barrier > e_inv && e_inv > 0.0);
    assert!(bi.seconds.total >= bi.seconds.indent + bi.seconds.transition);
}

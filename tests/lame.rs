//! The Lamé setup (thesis Chapter 4): substrate term, edge loads, graded
//! annulus, flat state against the exact Lamé solution, wrinkle counter,
//! buckling analysis against the independent 1-D radial eigenproblem, and a
//! small relaxation.
//!
//! References: finite differences and `num-dual` (substrate, loads), the
//! closed-form finite-annulus Lamé solution derived in
//! `dsm::scenes::lame::theory` (flat state), synthetic `cos(mθ)` and
//! two-peak fields with known indices (eqs. 4.34–4.38), and the 1-D
//! Hermite-element eigenproblem of one Fourier mode (`lame::radial`).

use dsm::mesh::{annulus_graded, quality, rectangle_irregular, GradedAnnulus};
use dsm::progress::Silent;
use dsm::scenes::lame::radial::RadialProblem;
use dsm::scenes::lame::spectrum::{amplitudes, dominant, two_peaks};
use dsm::scenes::lame::theory::{thesis_eq_4_8, thesis_eqs_4_5_to_4_7, LameSolution};
use dsm::scenes::lame::{buckling, relax, Lame, LameScene};
use dsm::shell::geom::dual_hessian;
use dsm::shell::substrate::{AreaWeight, SubstrateTerm};
use dsm::solve::Objective;
use dsm::{HessianMethod, Term};

fn small_sheet() -> (Vec<f64>, Vec<[usize; 3]>, Vec<f64>) {
    let mesh = rectangle_irregular(4, 3, 2.0, 1.5, 0.2, 7);
    let rest = mesh.coordinates();
    let mut x = rest.clone();
    for (i, v) in x.iter_mut().enumerate() {
        *v += 0.1 * ((i as f64 * 0.731).sin() + 0.3 * (i as f64 * 1.37).cos());
    }
    (rest, mesh.triangles, x)
}

fn local(term: &SubstrateTerm, e: usize, x: &[f64]) -> Vec<f64> {
    term.nodes(e)
        .iter()
        .flat_map(|&n| x[3 * n..3 * n + 3].to_vec())
        .collect()
}

#[test]
fn substrate_gradient_and_hessian_match_dual_and_differences() {
    let (rest, tris, x) = small_sheet();
    for weight in [AreaWeight::Lumped, AreaWeight::Consistent] {
        let term = SubstrateTerm::new(&rest, &tris, 0.37, 0.05, weight).unwrap();
        let k = 3 * term.nodes_per_element();
        for e in 0..term.len() {
            let xl = local(&term, e, &x);
            let (mut g, mut h) = (vec![0.0; k], vec![0.0; k * k]);
            let en = term.energy_gradient_hessian(e, &x, HessianMethod::Fastest, &mut g, &mut h);
            assert!((en - term.energy(e, &x)).abs() <= 1e-15 * en.abs().max(1e-300));
            // num-dual reference on the generic energy
            let (mut gd, mut hd) = (vec![0.0; k], vec![0.0; k * k]);
            let ed = if k == 3 {
                let a: [f64; 3] = std::array::from_fn(|i| xl[i]);
                dual_hessian(&a, |y| term.energy_generic(e, y), &mut gd, &mut hd)
            } else {
                let a: [f64; 9] = std::array::from_fn(|i| xl[i]);
                dual_hessian(&a, |y| term.energy_generic(e, y), &mut gd, &mut hd)
            };
            assert!((ed - en).abs() <= 1e-14 * en.abs().max(1e-14));
            for a in 0..k {
                assert!(
                    (gd[a] - g[a]).abs() <= 1e-13 * (1.0 + g[a].abs()),
                    "{weight:?} g"
                );
                for b in 0..k {
                    assert!(
                        (hd[a + b * k] - h[a + b * k]).abs() <= 1e-13,
                        "{weight:?} h"
                    );
                }
            }
            // central differences of energy (gradient) and gradient (Hessian), step 1e-6
            let step = 1e-6;
            for a in 0..k {
                let node = term.nodes(e)[a / 3];
                let i = 3 * node + a % 3;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i] += step;
                xm[i] -= step;
                let fd = (term.energy(e, &xp) - term.energy(e, &xm)) / (2.0 * step);
                assert!(
                    (fd - g[a]).abs() <= 1e-8,
                    "{weight:?} FD gradient {fd} vs {}",
                    g[a]
                );
                let (mut gp, mut gm) = (vec![0.0; k], vec![0.0; k]);
                term.energy_gradient(e, &xp, &mut gp);
                term.energy_gradient(e, &xm, &mut gm);
                for b in 0..k {
                    let fdh = (gp[b] - gm[b]) / (2.0 * step);
                    assert!((fdh - h[b + a * k]).abs() <= 1e-7, "{weight:?} FD Hessian");
                }
            }
        }
    }
}

#[test]
fn substrate_integrates_constant_and_linear_fields() {
    let (rest, tris, _) = small_sheet();
    let area = 2.0 * 1.5;
    let total =
        |term: &SubstrateTerm, x: &[f64]| (0..term.len()).map(|e| term.energy(e, x)).sum::<f64>();
    // ζ = c: both weights give ½ K A c² exactly
    for weight in [AreaWeight::Lumped, AreaWeight::Consistent] {
        let term = SubstrateTerm::new(&rest, &tris, 2.0, 0.0, weight).unwrap();
        assert!((term.total_area() - area).abs() < 1e-12);
        let mut x = rest.clone();
        (0..x.len() / 3).for_each(|i| x[3 * i + 2] = 0.3);
        assert!((total(&term, &x) - 0.5 * 2.0 * area * 0.09).abs() < 1e-12);
    }
    // ζ = x + y: the consistent weight is the exact ∫ζ² of the linear field
    let term = SubstrateTerm::new(&rest, &tris, 2.0, 0.0, AreaWeight::Consistent).unwrap();
    let mut x = rest.clone();
    (0..x.len() / 3).for_each(|i| x[3 * i + 2] = x[3 * i] + x[3 * i + 1]);
    // ∫₀^a ∫₀^b (x + y)² dy dx
    let (a, b) = (2.0f64, 1.5f64);
    let exact = a.powi(3) * b / 3.0 + a * a * b * b / 2.0 + a * b.powi(3) / 3.0;
    assert!((total(&term, &x) - 0.5 * 2.0 * exact).abs() < 1e-10 * exact);
    assert!(SubstrateTerm::new(&rest, &tris, -1.0, 0.0, AreaWeight::Lumped).is_err());
    assert!(SubstrateTerm::new(&rest, &tris, f64::NAN, 0.0, AreaWeight::Lumped).is_err());
}

fn coarse_scene() -> LameScene {
    let mut s = LameScene {
        r_in: 10.0,
        r_out: 40.0,
        bending: 0.05,
        gamma_in: 4.0,
        substrate: 0.1,
        ..LameScene::default()
    };
    s.mesh.h_inner = 0.7;
    s
}

#[test]
fn graded_annulus_is_near_equilateral_with_axis_nodes_on_the_outer_ring() {
    let spec = GradedAnnulus {
        r_inner: 10.0,
        r_outer: 60.0,
        h_inner: 0.6,
        r_fine: 20.0,
        growth: 0.15,
        h_max: 4.0,
    };
    let (mesh, rings) = annulus_graded(&spec).unwrap();
    let q = quality(&mesh);
    assert!(q.min_angle > 30.0 && q.max_angle < 110.0, "{q:?}");
    assert_eq!(rings[0].radius, 10.0);
    let outer = rings[rings.len() - 1];
    assert!((outer.radius - 60.0).abs() < 1e-12);
    assert_eq!(outer.count % 4, 0);
    assert_eq!(outer.shift, 0.0);
    for ring in &rings {
        for (i, n) in ring.nodes().enumerate() {
            let p = mesh.points[n];
            assert!((p[0].hypot(p[1]) - ring.radius).abs() < 1e-9);
            let a = ring.azimuth(i);
            assert!((p[0] - ring.radius * a.cos()).abs() < 1e-9);
        }
    }
    // spacing follows the size function: ring gaps ≈ (√3/2) h(r) in the fine zone
    let gap = rings[1].radius - rings[0].radius;
    assert!((gap - 0.5 * 3f64.sqrt() * 0.6).abs() < 1e-9);
    assert!(annulus_graded(&GradedAnnulus {
        h_inner: 0.0,
        ..spec
    })
    .is_err());
}

#[test]
fn edge_loads_are_balanced_and_the_scene_gradient_is_exact() {
    let mut s = coarse_scene();
    s.r_out = 20.0;
    s.mesh.h_inner = 1.5;
    let lame = Lame::build(&s).unwrap();
    let (mut fx, mut fy, mut mz, mut inner) = (0.0, 0.0, 0.0, 0.0);
    for (i, p) in lame.mesh.points.iter().enumerate() {
        let f = &lame.load[3 * i..3 * i + 3];
        fx += f[0];
        fy += f[1];
        mz += p[0] * f[1] - p[1] * f[0];
        if p[0].hypot(p[1]) < s.r_in + 1e-9 {
            inner += (f[0] * p[0] + f[1] * p[1]) / s.r_in;
        }
    }
    assert!(
        fx.abs() < 1e-12 && fy.abs() < 1e-12 && mz.abs() < 1e-10,
        "{fx} {fy} {mz}"
    );
    // total inward force on the inner edge: γ_in × perimeter of the polygon (≈ 2π R_in)
    let n0 = lame.rings[0].count as f64;
    let perimeter = 2.0 * n0 * s.r_in * (std::f64::consts::PI / n0).sin();
    assert!((inner + s.gamma_in * perimeter).abs() < 1e-10);
    // gradient of the whole scene (elastic + dead loads) against central differences
    let p = &lame.problem;
    let mut y = p.reference_free();
    for (k, v) in y.iter_mut().enumerate() {
        *v += 0.01 * ((k as f64) * 0.37).sin();
    }
    let mut g = vec![0.0; y.len()];
    p.value_gradient(&y, &mut g).unwrap();
    let step = 1e-6;
    for k in (0..y.len()).step_by(97) {
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[k] += step;
        ym[k] -= step;
        let fd = (p.value(&yp).unwrap() - p.value(&ym).unwrap()) / (2.0 * step);
        assert!(
            (fd - g[k]).abs() < 1e-6 * (1.0 + g[k].abs()),
            "dof {k}: {fd} vs {}",
            g[k]
        );
    }
    // Hessian columns against differences of the gradient (loads add none)
    let h = p.hessian_free(&y).unwrap().to_dense();
    for k in (0..y.len()).step_by(211) {
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[k] += step;
        ym[k] -= step;
        let (mut gp, mut gm) = (vec![0.0; y.len()], vec![0.0; y.len()]);
        p.value_gradient(&yp, &mut gp).unwrap();
        p.value_gradient(&ym, &mut gm).unwrap();
        let scale = (0..y.len()).map(|i| h[(i, k)].abs()).fold(0.0, f64::max);
        for i in 0..y.len() {
            let fd = (gp[i] - gm[i]) / (2.0 * step);
            assert!((fd - h[(i, k)]).abs() < 1e-6 * scale, "H[{i},{k}]");
        }
    }
}

#[test]
fn flat_state_below_threshold_matches_the_finite_annulus_lame_solution() {
    let mut s = coarse_scene();
    s.gamma_in = 1.5; // τ = 1.5 < 2: no hoop compression
    s.mesh.h_inner = 0.8;
    let lame = Lame::build(&s).unwrap();
    let flat = lame.flat_state(&Silent).unwrap();
    let c = lame.lame_check(&flat);
    assert!(c.u_r_error < 5e-3, "{c:?}");
    assert!(c.sigma_rr_error < 0.05 && c.sigma_tt_error < 0.05, "{c:?}");
    assert!(
        (c.energy - c.energy_exact).abs() < 2e-3 * c.energy_exact.abs(),
        "{c:?}"
    );
    // and it is stable at the actual load (τ < 2)
    let rep = buckling::analyse(
        &lame,
        &flat,
        &buckling::BucklingOptions {
            max_factor: 1.5,
            check_at_critical: false,
            ..Default::default()
        },
        &Silent,
    )
    .unwrap();
    assert!(rep.modes_at_load[0].eigenvalue > 0.0);
}

#[test]
fn finite_annulus_solution_reduces_to_the_thesis_formulas() {
    // R_out → ∞, ν = 0: eqs. 4.5–4.7; eq. 4.8 is the finite-annulus energy to O(R_in²/R_out²)
    let (r_in, g, tau, y) = (50.0, 2.84, 2.84, 1000.0);
    let sol = |r_out: f64, nu: f64| LameSolution {
        r_in,
        r_out,
        gamma_in: g,
        gamma_out: g / tau,
        stretching: y,
        poisson: nu,
    };
    let far = sol(5e5, 0.0);
    for r in [50.0, 60.0, 80.0, 200.0] {
        let (srr, stt, u) = thesis_eqs_4_5_to_4_7(r, r_in, g, tau, y);
        assert!((far.sigma_rr(r) - srr).abs() < 1e-6 * g);
        assert!((far.sigma_tt(r) - stt).abs() < 1e-6 * g);
        assert!((far.u_r(r) - u).abs() < 1e-6 * u.abs());
    }
    for r_out in [500.0, 2000.0] {
        let e = sol(r_out, 0.0).total_energy();
        let e48 = thesis_eq_4_8(r_in, r_out, g, tau, y);
        // relative difference of the R_in²-order part only
        let core = std::f64::consts::PI * r_in * r_in * g * g / y;
        assert!(
            (e - e48).abs() < 3.0 * core * (r_in / r_out).powi(2),
            "{e} vs {e48}"
        );
    }
    // boundary conditions and the compression zone of the finite annulus
    let s = sol(500.0, 0.3);
    assert!((s.sigma_rr(50.0) - g).abs() < 1e-12 && (s.sigma_rr(500.0) - g / tau).abs() < 1e-12);
    let l = s.compression_radius().unwrap();
    // finite annulus: √(b/a) with b, a shifted by O(R_in²/R_out²) from the infinite-annulus √(τ−1) R_in
    assert!(s.sigma_tt(l).abs() < 1e-12, "{}", s.sigma_tt(l));
    assert!((l - (tau - 1.0).sqrt() * r_in).abs() < 0.03 * l, "{l}");
}

#[test]
fn wrinkle_counter_reads_cosines_and_two_peak_fields() {
    let n = 512;
    let th = |j: usize| 2.0 * std::f64::consts::PI * j as f64 / n as f64;
    for m in [3usize, 22, 41, 200] {
        let z: Vec<f64> = (0..n)
            .map(|j| 0.7 * (m as f64 * th(j) + 0.3).cos() + 0.1)
            .collect();
        let a = amplitudes(&z);
        let p = dominant(&a, 1).unwrap();
        assert_eq!(p.k, m);
        assert!((p.amplitude - 0.7).abs() < 1e-12 && (a[0] - 0.1).abs() < 1e-12);
    }
    // eq. 4.34: carrier 2πr/λ = 73.5 (so the peaks are integers), modulation πr/l∥ = 18.5
    let z: Vec<f64> = (0..n)
        .map(|j| (73.5 * th(j)).cos() * (18.5 * th(j)).cos())
        .collect();
    let a = amplitudes(&z);
    let t = two_peaks(&a, 1, 0.5).unwrap();
    assert_eq!((t.k1, t.k2), (55, 92)); // the thesis's Fig. 4.10C peaks
    assert!((t.l_par_over_lambda - 147.0 / 74.0).abs() < 1e-12); // eq. 4.38: ≈ 2.0
    let r = 30.0;
    let lambda = 2.0 * std::f64::consts::PI * r / 73.5;
    let l_par = std::f64::consts::PI * r / 18.5;
    assert!((t.wavelength(r) - lambda).abs() < 1e-12 && (t.l_par(r) - l_par).abs() < 1e-12);
    // a single cosine has no second strong peak
    let z: Vec<f64> = (0..n).map(|j| (40.0 * th(j)).cos()).collect();
    assert!(two_peaks(&amplitudes(&z), 1, 0.5).is_none());
}

#[test]
fn coarse_buckling_matches_the_radial_eigenproblem() {
    let s = coarse_scene();
    let lame = Lame::build(&s).unwrap();
    let flat = lame.flat_state(&Silent).unwrap();
    let rep =
        buckling::analyse(&lame, &flat, &buckling::BucklingOptions::default(), &Silent).unwrap();
    let lc = rep.critical_load_factor.unwrap();
    let m = rep.critical_mode.as_ref().unwrap().wrinkle_number;
    let nu = s.bending_model.effective_poisson(s.poisson);
    let radial = RadialProblem::new(s.bending, nu, s.substrate, s.lame())
        .scan(2, 100, 6)
        .unwrap()
        .unwrap();
    assert!(
        m.abs_diff(radial.wrinkle_number) <= 2,
        "3-D m = {m}, 1-D m = {}",
        radial.wrinkle_number
    );
    assert!(
        (lc - radial.critical_load_factor).abs() < 0.05 * lc,
        "{lc} vs {}",
        radial.critical_load_factor
    );
    // the prestress is linear in the load to O(γ/Y)
    assert!(rep.check_at_critical.unwrap().abs() < 0.02);
    // above threshold the flat state is unstable at the actual load
    assert!(lc < 1.0 && rep.modes_at_load[0].eigenvalue < 0.0);
}

/// `--scale inner` (γ_out held, γ_in scaled) against the independent 1-D
/// reference with the inner-tension state scaled and the outer-tension state
/// as its fixed base (`RadialProblem::for_scaling`, `Scaling::Inner`).
#[test]
fn coarse_inner_scaled_buckling_matches_the_radial_eigenproblem() {
    let s = coarse_scene();
    let lame = Lame::build(&s).unwrap();
    let flat = lame.flat_state(&Silent).unwrap();
    let opt = buckling::BucklingOptions {
        scaling: buckling::Scaling::Inner,
        ..Default::default()
    };
    let rep = buckling::analyse(&lame, &flat, &opt, &Silent).unwrap();
    let lc = rep.critical_load_factor.unwrap();
    let (gi, go) = rep.critical_tensions.unwrap();
    assert!((gi - lc * s.gamma_in).abs() < 1e-12 && go == s.gamma_out);
    let m = rep.critical_mode.as_ref().unwrap().wrinkle_number;
    let nu = s.bending_model.effective_poisson(s.poisson);
    let radial = RadialProblem::for_scaling(
        s.bending,
        nu,
        s.substrate,
        s.lame(),
        buckling::Scaling::Inner,
    )
    .scan(2, 100, 6)
    .unwrap()
    .unwrap();
    assert!(
        m.abs_diff(radial.wrinkle_number) <= 1,
        "3-D m = {m}, 1-D m = {}",
        radial.wrinkle_number
    );
    assert!(
        (lc - radial.critical_load_factor).abs() < 0.03 * lc,
        "{lc} vs {}",
        radial.critical_load_factor
    );
    // threshold of the compressive hoop stress: τ_c > 2, so γ_in,c > 2 γ_out
    assert!(gi > 2.0 * go && gi < s.gamma_in, "{gi}");
    // the re-solved flat state at (γ_in,c, γ_out) is critical to O(γ/Y)
    assert!(rep.check_at_critical.unwrap().abs() < 0.01);
}

#[test]
fn radial_reference_converges_with_its_grid() {
    let s = LameScene::default();
    let p = RadialProblem::new(s.bending, 0.3, s.substrate, s.lame());
    let fine = RadialProblem {
        elements: 320,
        first: 0.5 * p.first,
        ..p
    };
    for m in [35, 40, 45] {
        let (a, b) = (
            p.critical_load_factor(m).unwrap().unwrap(),
            fine.critical_load_factor(m).unwrap().unwrap(),
        );
        assert!((a - b).abs() < 3e-4 * b, "m = {m}: {a} vs {b}");
    }
}

#[test]
fn relaxation_reaches_a_wrinkled_minimum_below_the_flat_energy() {
    let mut s = coarse_scene();
    s.mesh.h_inner = 0.9;
    let lame = Lame::build(&s).unwrap();
    let flat = lame.flat_state(&Silent).unwrap();
    let opt = relax::RelaxOptions {
        checkpoint_every: 0,
        ..Default::default()
    };
    let mut calls = 0;
    let rep = relax::relax(
        &lame,
        &flat.x,
        &relax::perturbed(&flat.x, &opt),
        &opt,
        &Silent,
        &mut |_, _| {
            calls += 1;
            Ok(())
        },
    )
    .unwrap();
    assert!(
        rep.converged && rep.negative_eigenvalues == Some(0),
        "converged {} after {} iterations, max|g| {:.3e}, negative {:?}, lowest {:?}",
        rep.converged,
        rep.iterations,
        rep.grad_max,
        rep.negative_eigenvalues,
        rep.lowest_eigenvalues
    );
    assert!(rep.total_energy < flat.total_energy - 1e-6 * flat.total_energy.abs());
    assert_eq!(calls, 1);
    let pat = dsm::scenes::lame::pattern::analyse(&lame, &rep.x, &Default::default());
    assert!(pat.max_rms > 1e-3 && pat.rings[0].wrinkle_number >= 8);
}

#[test]
fn scene_descriptions_are_validated_by_key() {
    let e = LameScene {
        substrate: 0.0,
        ..LameScene::default()
    }
    .validate()
    .unwrap_err();
    assert!(e.message.contains("`substrate`"), "{}", e.message);
    let e = LameScene {
        r_out: 40.0,
        ..LameScene::default()
    }
    .validate()
    .unwrap_err();
    assert!(e.message.contains("`r_out`"));
    let e =
        dsm::scenes::from_toml_str::<LameScene>("gamma_in = 3\nwrinkles = 4\n", "t").unwrap_err();
    assert!(e.message.contains("wrinkles"));
    let s: LameScene =
        dsm::scenes::from_toml_str("gamma_in = 3.0\n[mesh]\nh_inner = 1.2\n", "t").unwrap();
    assert_eq!((s.gamma_in, s.mesh.h_inner, s.r_in), (3.0, 1.2, 50.0));
    assert!(s.validate().is_ok());
}

/// Synthetic ring fields `(radius, ζ at n(r) equally spaced azimuths)`,
/// `n(r) = round(2πr/0.6)`, over `50 <= r <= 78`, amplitude decaying from 1
/// to 0.2, the wrinkle number given per ring.
fn synthetic_rings(m_of: impl Fn(f64) -> usize) -> Vec<(f64, Vec<f64>)> {
    (0..=40)
        .map(|k| {
            let r = 50.0 + 0.7 * k as f64;
            let n = (2.0 * std::f64::consts::PI * r / 0.6).round() as usize;
            let amp = 1.0 - 0.8 * k as f64 / 40.0;
            let m = m_of(r) as f64;
            let z = (0..n)
                .map(|j| {
                    let th = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
                    amp * (m * th + 0.3).cos() + 0.01
                })
                .collect();
            (r, z)
        })
        .collect()
}

/// The defect classifier on synthetic fields with known content: a clean
/// 40-fold pattern (constant m, no terminations) is defect-free; a pattern
/// whose m follows the substrate law round(2πr/λ̄) ring by ring (each change
/// of m a termination) is defect-rich, with ρ ≈ 1 and T = m(78) − m(50);
/// one dislocation pair in a wide zone stays defect-free.
#[test]
fn defect_classifier_separates_constant_and_substrate_following_patterns() {
    use dsm::scenes::lame::defects::{classify_rings, crossing_count, DefectOptions, Regime};
    let lambda = 2.0 * std::f64::consts::PI * 50.0 / 40.0; // m̄(50) = 40, m̄(78) = 62.4
    let opt = DefectOptions::default();
    let clean = classify_rings(&synthetic_rings(|_| 40), lambda, &opt).unwrap();
    assert_eq!(clean.regime, Regime::DefectFree, "{clean:?}");
    assert_eq!((clean.m_range, clean.terminations), ((40, 40), 0));
    assert!(clean.tracking.abs() < 1e-12 && clean.constant_fraction == 1.0);
    assert!((clean.m_substrate.0 - 40.0).abs() < 1e-9);
    let follow = |r: f64| (2.0 * std::f64::consts::PI * r / lambda).round() as usize;
    let rich = classify_rings(&synthetic_rings(follow), lambda, &opt).unwrap();
    assert_eq!(rich.regime, Regime::DefectRich, "{rich:?}");
    assert_eq!(rich.terminations, follow(78.0) - follow(50.0));
    assert!((rich.tracking - 1.0).abs() < 0.05, "{}", rich.tracking);
    // amplitude zone: rings below 10 % of the largest RMS are left out
    let mut faint = synthetic_rings(|_| 40);
    faint.push((80.0, vec![1e-3; 800]));
    assert_eq!(classify_rings(&faint, lambda, &opt).unwrap().rings, 41);
    // one extra wrinkle between rings 20 and 30 only: a dislocation pair, T = 2
    let pair = |r: f64| if (64.0..71.0).contains(&r) { 41 } else { 40 };
    let d = classify_rings(&synthetic_rings(pair), lambda, &opt).unwrap();
    assert_eq!((d.regime, d.terminations), (Regime::DefectFree, 2), "{d:?}");
    assert!(classify_rings(&[(50.0, vec![0.0; 300])], lambda, &opt).is_none());
    assert_eq!(crossing_count(&[1.0, -1.0, 1.0, -1.0]), 2);
}

/// The same classifier on a mesh (`defects::classify`): ζ = cos(12θ) on
/// every node of a Lamé mesh is defect-free; ζ = cos(m(r)θ) with m stepping
/// from 12 to 18 across the zone (6 terminations, a third of the substrate
/// law's change) is defect-rich.
#[test]
fn defect_classifier_reads_fields_on_the_lame_mesh() {
    use dsm::scenes::lame::defects::{classify, DefectOptions, Regime};
    let mut s = coarse_scene();
    s.mesh.h_inner = 0.6;
    // λ̄ = 2π (B/K)^{1/4} = 3.56: 2πr/λ̄ = 17.7 … 35.3 over the zone 10 ≤ r ≤ 20
    s.bending = 0.1 * (20.0f64 / (2.0 * std::f64::consts::PI)).powi(4) * 1e-3;
    let lame = Lame::build(&s).unwrap();
    let lambda = dsm::scenes::lame::theory::substrate_wavelength(s.bending, s.substrate);
    let field = |m_of: &dyn Fn(f64) -> f64| {
        let mut x = lame.rest();
        for (i, p) in lame.mesh.points.iter().enumerate() {
            let r = p[0].hypot(p[1]);
            x[3 * i + 2] = (m_of(r) * p[1].atan2(p[0])).cos() * (1.0 - 0.02 * (r - 10.0));
        }
        x
    };
    let opt = DefectOptions::default();
    let clean = classify(&lame, &field(&|_| 12.0), None, &opt).unwrap();
    assert_eq!(clean.regime, Regime::DefectFree, "{clean:?}");
    assert_eq!(clean.terminations, 0);
    // zone r ≤ τ R_in / 2 = 20: 2πr/λ̄ changes by ≥ 2 there for this λ̄
    assert!(
        clean.m_substrate.1 - clean.m_substrate.0 >= 2.0,
        "{clean:?} λ̄ = {lambda}"
    );
    let steps = |r: f64| (12.0 + ((r - 10.0) / 10.0 * 6.0).floor()).min(18.0);
    let rich = classify(&lame, &field(&steps), None, &opt).unwrap();
    assert_eq!(rich.regime, Regime::DefectRich, "{rich:?}");
    assert!(rich.terminations >= 6, "{rich:?}");
}

/// Our reading of thesis Table 4.3 (`lame::table4_3`): with E = 800,
/// ν = 0.3, R_in = 50, γ_in = 4 and γ_out = 1, the printed ε⁻¹ column is
/// γ_in R_in²/B (eq. 4.3) and the printed B_o column the inverse of eq. 4.4,
/// on every row, to the digits printed; every scene validates and keeps its
/// thickness, and ids are found.
#[test]
fn table_4_3_reading_reproduces_its_printed_columns() {
    use dsm::scenes::lame::table4_3::{find, ROWS, TAU};
    for r in ROWS {
        let inv_eps = TAU * 2500.0 / r.bending();
        assert!(
            (inv_eps / r.printed_inv_eps - 1.0).abs() < 1e-5,
            "{r:?}: {inv_eps}"
        );
        let b_o_inverse = TAU / (r.rho_g * 2500.0);
        assert!(
            (b_o_inverse / r.printed_b_o - 1.0).abs() < 2e-4,
            "{r:?}: {b_o_inverse}"
        );
        let s = r.scene(10.0);
        assert!(s.validate().is_ok());
        assert!((s.thickness() - r.thickness).abs() < 1e-12);
        assert_eq!(find(r.id), Some(r));
    }
    assert_eq!(find("tau3.1_t0.1191"), None);
}

/// Our reading of thesis Table 4.4 (`lame::table4_4`): from τ, t and ρg
/// (with E = 500, ν = 0.3, R_in = 50, γ_out = 1) the printed ε⁻¹ column is
/// γ_in R_in²/B (eq. 4.3) and the printed "B_o" column is the inverse of
/// eq. 4.4, on every row; and √(KB)/γ_out = 0.01 throughout, as the text says.
#[test]
fn table_4_4_reading_reproduces_its_printed_columns() {
    use dsm::scenes::lame::table4_4::{find, ROWS};
    for r in ROWS {
        let inv_eps = r.tau * 2500.0 / r.bending();
        assert!(
            (inv_eps / r.printed_inv_eps - 1.0).abs() < 5e-3,
            "{r:?}: {inv_eps}"
        );
        assert!(
            (1.0 / r.b_o() / r.printed_b_o - 1.0).abs() < 1.5e-2,
            "{r:?}: {}",
            r.b_o()
        );
        assert!(
            ((r.rho_g * r.bending()).sqrt() / 0.01 - 1.0).abs() < 1e-2,
            "{r:?}"
        );
        let s = r.scene(10.0);
        assert!(s.validate().is_ok());
        assert!((s.thickness() - r.thickness).abs() < 1e-12);
        assert_eq!(find(&r.id()), Some(r));
    }
    assert!(find("tau9_t1").is_none());
}

/// `dsm lame` refuses a run whose estimated peak memory (the measured bytes
/// per node of its method times the scene's estimated node count) exceeds
/// what the process may use, before building the mesh: under a 4 GB
/// address-space cap, a Table 4.4 row at 40 elements per wavelength (about
/// 1.8e5 nodes) is refused for direct Newton (32 KiB per node) and at 100
/// per wavelength (about 1.1e6) for the buckling analysis (16 KiB per node).
#[test]
fn lame_runs_that_cannot_fit_are_refused_up_front() {
    let out = std::env::temp_dir().join(format!("dsm_lame_mem_{}", std::process::id()));
    let run = |extra: &[&str]| {
        let t = std::time::Instant::now();
        let o = std::process::Command::new("sh")
            .arg("-c")
            .arg(r#"ulimit -v 4000000 && exec timeout 60 "$@""#)
            .arg("sh")
            .arg(env!("CARGO_BIN_EXE_dsm"))
            .args(["lame", "--table4-4-row", "tau3.1_t0.1191"])
            .args(extra)
            .output()
            .unwrap();
        (o, t.elapsed())
    };
    let o_dir = out.display().to_string();
    for (extra, what, per_node) in [
        (
            vec![
                "--per-wavelength",
                "40",
                "--relax",
                "--method",
                "newton",
                "--out",
                &o_dir,
            ],
            "by newton",
            relax::DIRECT_BYTES_PER_NODE,
        ),
        (
            vec!["--per-wavelength", "100", "--buckling"],
            "the buckling analysis of about",
            buckling::BYTES_PER_NODE,
        ),
    ] {
        let (o, took) = run(&extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?}: {err}");
        assert!(took.as_secs_f64() < 10.0, "{extra:?}: {took:?}");
        assert!(
            err.contains(what)
                && err.contains("would need about")
                && err.contains("this machine allows"),
            "{extra:?}: {err}"
        );
        // the figure is the estimate's
        let n = dsm::scenes::lame::table4_4::find("tau3.1_t0.1191")
            .unwrap()
            .scene(extra[1].parse().unwrap())
            .estimated_nodes();
        assert!(per_node * n > 4.096e9, "{n}");
        assert!(
            err.contains(&dsm::limits::human_bytes(per_node * n)),
            "{extra:?}: {err}"
        );
    }
    assert!(!out.exists());
}

/// The thesis-row lookups behind `dsm lame --table4-4-row/--table4-3-row`:
/// a known id gives the row's own scene, an unknown id or a mesh density
/// that is not finite and positive a clear InvalidArgument error.
#[test]
fn thesis_rows_are_looked_up_with_clear_errors() {
    use dsm::scenes::lame::{table4_3, table4_4};
    let s = table4_4::scene_of("tau3.1_t0.1191", 14.0).unwrap();
    let r = table4_4::find("tau3.1_t0.1191").unwrap().scene(14.0);
    assert_eq!(s.estimated_nodes(), r.estimated_nodes());
    assert_eq!((s.r_in, s.r_out, s.bending), (r.r_in, r.r_out, r.bending));
    let s = table4_3::scene_of("IH8VZW", 10.0).unwrap();
    assert_eq!(
        s.estimated_nodes(),
        table4_3::find("IH8VZW")
            .unwrap()
            .scene(10.0)
            .estimated_nodes()
    );
    for (e, what) in [
        (
            table4_4::scene_of("tau9_t1", 14.0).unwrap_err(),
            "Table 4.4 has no row tau9_t1",
        ),
        (
            table4_3::scene_of("XXXXXX", 14.0).unwrap_err(),
            "Table 4.3 has no row XXXXXX",
        ),
        (
            table4_4::scene_of("tau3.1_t0.1191", 0.0).unwrap_err(),
            "per_wavelength",
        ),
        (
            table4_3::scene_of("IH8VZW", f64::NAN).unwrap_err(),
            "per_wavelength",
        ),
    ] {
        assert_eq!(e.status, dsm::Status::InvalidArgument);
        assert!(e.message.contains(what), "{}", e.message);
    }
}

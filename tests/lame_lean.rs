//! The memory-lean relaxation of the Lamé scene (`RelaxMethod::Krylov`,
//! `dsm::scenes::lame::krylov`) and its linear pieces (`dsm::linalg::pcg`,
//! `dsm::linalg::pencil`).
//!
//! References: dense solves and eigenvalues of small explicit matrices
//! (PCG, preconditioned Lanczos); the direct shifted Newton relaxation
//! (sparse Cholesky of the full Hessian) and its shift-invert stability
//! check on the same scene (same minimum, same stability verdict); a second
//! run in another process under another rayon pool size (determinism).

use std::process::Command;

use dsm::linalg::pcg::{pcg, PcgEnd, PcgOptions};
use dsm::linalg::pencil::lowest_pencil_pairs;
use dsm::progress::Silent;
use dsm::scenes::lame::{relax, Lame, LameScene};

/// The symmetric tridiagonal test matrix `A = tridiag(−1, d_i, −1)` as a product.
fn tridiag(d: &[f64]) -> impl Fn(&[f64], &mut [f64]) -> dsm::Result<()> + '_ {
    move |v, out| {
        let n = v.len();
        for i in 0..n {
            let mut s = d[i] * v[i];
            if i > 0 {
                s -= v[i - 1];
            }
            if i + 1 < n {
                s -= v[i + 1];
            }
            out[i] = s;
        }
        Ok(())
    }
}

/// PCG on an SPD tridiagonal system against a dense Cholesky solve (nalgebra),
/// with a diagonal preconditioner; and negative-curvature detection on an
/// indefinite one (its iterate is still a descent direction for b = −g).
#[test]
fn pcg_solves_spd_systems_and_reports_negative_curvature() {
    let n = 60;
    // diagonally dominant (d_i >= 2.2 > 2): positive definite
    let d: Vec<f64> = (0..n).map(|i| 3.2 + (i as f64 * 0.37).sin()).collect();
    let b: Vec<f64> = (0..n).map(|i| ((i * 7 % 11) as f64) - 5.0).collect();
    let dense = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            d[i]
        } else if i.abs_diff(j) == 1 {
            -1.0
        } else {
            0.0
        }
    });
    let exact = dense
        .clone()
        .cholesky()
        .unwrap()
        .solve(&nalgebra::DVector::from_vec(b.clone()));
    let jacobi = |r: &[f64], out: &mut [f64]| {
        for i in 0..r.len() {
            out[i] = r[i] / d[i];
        }
        Ok(())
    };
    let opt = PcgOptions {
        rel_tol: 1e-12,
        max_iterations: 200,
    };
    let r = pcg(&b, tridiag(&d), jacobi, &opt).unwrap();
    assert_eq!(r.end, PcgEnd::Converged);
    let err = (0..n).fold(0.0f64, |m, i| m.max((r.x[i] - exact[i]).abs()));
    assert!(err < 1e-9, "max error {err}");
    // indefinite: one diagonal entry far negative
    let mut e = d.clone();
    e[30] = -5.0;
    let r = pcg(&b, tridiag(&e), jacobi_abs(&e), &opt).unwrap();
    assert_eq!(r.end, PcgEnd::NegativeCurvature);
    if r.iterations > 1 {
        let bx: f64 = b.iter().zip(&r.x).map(|(a, c)| a * c).sum();
        assert!(bx > 0.0);
    }
    assert!(pcg(
        &b,
        tridiag(&d),
        jacobi,
        &PcgOptions {
            rel_tol: 0.0,
            ..opt
        }
    )
    .is_err());
}

fn jacobi_abs(d: &[f64]) -> impl Fn(&[f64], &mut [f64]) -> dsm::Result<()> + '_ {
    move |r, out| {
        for i in 0..r.len() {
            out[i] = r[i] / d[i].abs();
        }
        Ok(())
    }
}

/// The pencil `H x = θ P x` with diagonal `H` and `P`: its values are
/// `h_i / p_i` exactly (one of them negative), so the lowest Ritz pairs
/// must reproduce the smallest ratios and their number of negative values.
#[test]
fn preconditioned_lanczos_finds_the_lowest_pencil_values() {
    let n = 400;
    let h: Vec<f64> = (0..n)
        .map(|i| {
            if i == 123 {
                -0.3
            } else {
                1.0 + 0.01 * i as f64
            }
        })
        .collect();
    let p: Vec<f64> = (0..n).map(|i| 0.5 + 0.002 * i as f64).collect();
    let mut ratios: Vec<f64> = h.iter().zip(&p).map(|(a, b)| a / b).collect();
    ratios.sort_by(|a, b| a.total_cmp(b));
    let pairs = lowest_pencil_pairs(
        n,
        400,
        3,
        1e-10,
        |v, out| {
            for i in 0..n {
                out[i] = h[i] * v[i];
            }
            Ok(())
        },
        |r, out| {
            for i in 0..n {
                out[i] = r[i] / p[i];
            }
            Ok(())
        },
    )
    .unwrap();
    assert!(pairs.len() >= 2);
    // the lowest converges (the stopping test watches it) ...
    assert!(
        (pairs[0].value - ratios[0]).abs() < 1e-8,
        "{} vs {}",
        pairs[0].value,
        ratios[0]
    );
    assert!(pairs[0].residual < 1e-6, "{}", pairs[0].residual);
    // ... and every pair lies within its residual of some pencil value
    for q in &pairs {
        let d = ratios
            .iter()
            .fold(f64::INFINITY, |m, r| m.min((q.value - r).abs()));
        assert!(
            d <= q.residual * (1.0 + 1e-9) + 1e-12,
            "{} off by {d} > {}",
            q.value,
            q.residual
        );
    }
    // the lowest Ritz vector is e_123 (P-normalised): Rayleigh quotient h_123
    assert!((pairs[0].rayleigh + 0.3).abs() < 1e-8);
}

fn small_scene() -> LameScene {
    let mut s = LameScene {
        r_in: 10.0,
        r_out: 40.0,
        bending: 0.05,
        gamma_in: 4.0,
        substrate: 0.1,
        ..LameScene::default()
    };
    s.mesh.h_inner = 1.5;
    s
}

fn relaxed(lame: &Lame, method: relax::RelaxMethod) -> relax::RelaxReport {
    let flat = lame.flat_state(&Silent).unwrap();
    let opt = relax::RelaxOptions {
        method,
        checkpoint_every: 0,
        ..Default::default()
    };
    relax::relax(
        lame,
        &flat.x,
        &relax::perturbed(&flat.x, &opt),
        &opt,
        &Silent,
        &mut |_, _| Ok(()),
    )
    .unwrap()
}

/// The lean method (shifted Newton with PCG steps on exact Hessian products)
/// against the direct one (sparse Cholesky of the full Hessian) from the
/// same perturbation: the same minimum to 1e-8 relative in energy (and the
/// same wrinkle number), each a checked minimum; the lean stability check
/// (preconditioned Lanczos) agrees with the direct shift-invert one: its
/// Rayleigh bound lies at or above the direct lowest eigenvalue, and not
/// far (the same soft mode).
#[test]
fn lean_relaxation_reaches_the_direct_minimum() {
    let lame = Lame::build(&small_scene()).unwrap();
    let direct = relaxed(&lame, relax::RelaxMethod::Newton);
    let lean = relaxed(&lame, relax::RelaxMethod::Krylov);
    assert_eq!(direct.method, relax::RelaxMethod::Newton);
    assert_eq!(lean.method, relax::RelaxMethod::Krylov);
    for r in [&direct, &lean] {
        assert!(
            r.converged && r.negative_eigenvalues == Some(0),
            "{:?}: converged {}, negative {:?}, lowest {:?}",
            r.method,
            r.converged,
            r.negative_eigenvalues,
            r.lowest_eigenvalues
        );
    }
    let (ed, el) = (direct.total_energy, lean.total_energy);
    assert!((ed - el).abs() <= 1e-8 * ed.abs(), "{ed} vs {el}");
    let pd = dsm::scenes::lame::pattern::analyse(&lame, &direct.x, &Default::default());
    let pl = dsm::scenes::lame::pattern::analyse(&lame, &lean.x, &Default::default());
    assert_eq!(pd.rings[0].wrinkle_number, pl.rings[0].wrinkle_number);
    assert!(lean.products > 0 && lean.check_method == "pencil-lanczos");
    let (theta, residual) = lean.pencil_lowest.unwrap();
    assert!(
        theta > 0.0 && residual < 0.5 * theta,
        "{theta} ± {residual}"
    );
    let (l_direct, l_lean) = (direct.lowest_eigenvalues[0], lean.lowest_eigenvalues[0]);
    assert!(
        l_lean >= l_direct * (1.0 - 1e-6) && l_lean < 1.5 * l_direct,
        "{l_lean} vs {l_direct}"
    );
}

/// The lean flat state (in-plane Newton with the membrane's in-plane block
/// only) against `Lame::flat_state` (the full free-DOF Hessian): the same
/// equilibrium. At z = 0 bending and substrate have no in-plane second
/// derivatives, so both Newton iterations solve the same equations.
#[test]
fn lean_flat_state_matches_the_direct_one() {
    let lame = Lame::build(&small_scene()).unwrap();
    let a = lame.flat_state(&Silent).unwrap();
    let b = dsm::scenes::lame::krylov::flat_state(&lame, &Silent).unwrap();
    assert!((a.total_energy - b.total_energy).abs() <= 1e-12 * a.total_energy.abs());
    let dx =
        a.x.iter()
            .zip(&b.x)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    assert!(dx < 1e-9, "{dx}");
    assert!(b.x.iter().skip(2).step_by(3).all(|z| *z == 0.0));
}

/// Both lean methods started next to the direct method's minimum (perturbed
/// by 1e-3 in z, seeded) return to it: the same energy to 1e-8 relative and
/// the same state to 1e-4 (the minimum is a point the three methods agree
/// on, whatever path each takes from the far-away flat state). The start
/// also has one crushed patch (nodes within two element sizes of a point
/// pulled to 40% of their distance from it), as a checkpoint taken mid-way
/// can hold: the in-plane block there is
/// indefinite (asserted), which is why the lean methods factor it at the
/// flat state they are given, not at the start.
#[test]
fn lean_methods_return_to_the_direct_minimum_from_nearby() {
    let lame = Lame::build(&small_scene()).unwrap();
    let flat = lame.flat_state(&Silent).unwrap();
    let direct = relaxed(&lame, relax::RelaxMethod::Newton);
    let mut start = direct.x.clone();
    let mut rng = dsm::mesh::XorShift::new(7);
    for z in start.iter_mut().skip(2).step_by(3) {
        *z += 1e-3 * (2.0 * rng.next_f64() - 1.0);
    }
    // crush a patch: nodes within 2 element sizes of a mid-annulus node
    // pulled to 40% of their distance from it
    let h = small_scene().mesh.h_inner;
    let mid = 0.5 * (small_scene().r_in + small_scene().r_out);
    let centre = [mid, 0.0];
    let mut crushed = 0;
    for k in 0..lame.nnode() {
        let d = [flat.x[3 * k] - centre[0], flat.x[3 * k + 1] - centre[1]];
        if d[0].hypot(d[1]) < 2.0 * h {
            for c in 0..2 {
                start[3 * k + c] = centre[c] + 0.4 * d[c] + (start[3 * k + c] - flat.x[3 * k + c]);
            }
            crushed += 1;
        }
    }
    assert!(crushed > 5, "{crushed} nodes crushed");
    let mut projected = start.clone();
    projected
        .iter_mut()
        .skip(2)
        .step_by(3)
        .for_each(|z| *z = 0.0);
    assert!(
        dsm::scenes::lame::krylov::LeanHessian::new(&lame, &projected).is_err(),
        "the crushed start should make the in-plane block indefinite"
    );
    for method in [relax::RelaxMethod::Krylov, relax::RelaxMethod::Lbfgs] {
        let opt = relax::RelaxOptions {
            method,
            checkpoint_every: 0,
            ..Default::default()
        };
        let r = relax::relax(&lame, &flat.x, &start, &opt, &Silent, &mut |_, _| Ok(())).unwrap();
        assert!(
            r.converged && r.negative_eigenvalues == Some(0),
            "{method:?}"
        );
        let (e0, e1) = (direct.total_energy, r.total_energy);
        assert!(
            (e0 - e1).abs() <= 1e-8 * e0.abs(),
            "{method:?}: {e0} vs {e1}"
        );
        let dx = direct
            .x
            .iter()
            .zip(&r.x)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(dx < 1e-4, "{method:?}: {dx}");
    }
    // a flat state with z != 0, or of the wrong length, is refused
    let opt = relax::RelaxOptions::default();
    let quiet = &mut |_: usize, _: &[f64]| Ok(());
    for bad in [start.clone(), flat.x[..3].to_vec()] {
        let e = relax::relax(&lame, &bad, &start, &opt, &Silent, quiet).unwrap_err();
        assert!(e.message.contains("flat"), "{}", e.message);
    }
}

/// `--method lbfgs` (the automatic lean choice) gives the same bits twice,
/// and both lean methods the same bits under rayon pools of 1 and 2 threads
/// (separate processes): the written state and summary agree byte for byte
/// apart from the timing columns; and the state is the scene's converged,
/// checked minimum.
#[test]
fn lean_relaxation_is_deterministic_across_runs_and_pool_sizes() {
    let base = std::env::temp_dir().join(format!("dsm_lame_lean_{}", std::process::id()));
    let run = |tag: &str, method: &str, threads: &str| {
        let dir = base.join(tag);
        let o = Command::new(env!("CARGO_BIN_EXE_dsm"))
            .env("RAYON_NUM_THREADS", threads)
            .args([
                "lame",
                "--r-in",
                "10",
                "--r-out",
                "40",
                "--bending",
                "0.05",
                "--gamma-in",
                "4",
                "--substrate",
                "0.1",
                "--h-inner",
                "1.5",
                "--relax",
                "--method",
                method,
                "--out",
            ])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let vtu = std::fs::read(dir.join("state.vtu")).unwrap();
        let summary = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
        // drop the timing columns
        let mut lines = summary.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let vals: Vec<&str> = lines.next().unwrap().split(',').collect();
        let kept: Vec<String> = head
            .iter()
            .zip(&vals)
            .filter(|(h, _)| !h.starts_with("seconds"))
            .map(|(h, v)| format!("{h}={v}"))
            .collect();
        (vtu, kept)
    };
    for method in ["krylov", "lbfgs"] {
        let a = run(&format!("{method}_a"), method, "1");
        let c = run(&format!("{method}_c"), method, "2");
        assert!(a.0 == c.0, "{method}: one and two rayon threads differ");
        assert_eq!(a.1, c.1);
        if method == "lbfgs" {
            let b = run(&format!("{method}_b"), method, "1");
            assert!(a.0 == b.0, "{method}: two runs on one thread differ");
            assert_eq!(a.1, b.1);
        }
        // a converged, checked minimum of the small scene (the same one as
        // lean_relaxation_reaches_the_direct_minimum), not any repeatable state
        for want in [
            format!("method={method}"),
            "converged=true".to_string(),
            "negative_eigenvalues=0".to_string(),
        ] {
            assert!(a.1.contains(&want), "{method}: {want} not in {:?}", a.1);
        }
        let e: f64 =
            a.1.iter()
                .find_map(|f| f.strip_prefix("total_energy="))
                .unwrap()
                .parse()
                .unwrap();
        assert!((e + 6.49).abs() < 0.01, "{method}: E = {e}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

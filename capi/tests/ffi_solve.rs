//! Scenes, minimizers, NEB/string and the saddle check through the C ABI
//! (`capi/src/{problem,minimize,path}_api.rs`, `capi/src/minimize.rs`), called as a C program would,
//! on legacy networks (bonds + dihedrals from `build_legacy`) of a spherical cap.
//!
//! Oracles:
//! - the Rust API (`Problem` + `dsm::solve::*::minimize`, `neb::run`,
//!   `string::run`) on the same scene built in Rust: same code path, so equal
//!   to rounding (C-ABI plumbing: full <-> free mapping, options, results);
//! - the four minimizers against each other (independent algorithms);
//! - equilibrium recomputed from the *model* gradient (`dsm_model_energy_gradient`,
//!   no scene code): elastic gradient = applied force on the free DOFs;
//! - central finite differences of `dsm_problem_energy_gradient`'s energy;
//! - NEB vs string (springs vs spline reparametrisation: independent methods);
//! - bad input: exact status and message, outputs untouched (sentinels).

// Options are filled field by field, as a C caller does after `*_default`.
#![allow(clippy::field_reassign_with_default, clippy::needless_range_loop)]

use std::ptr;
use std::sync::Arc;

use dsm::path::{neb, string, PathOptimizer};
use dsm::problem::Problem;
use dsm::scenes::cap::{CapModel, CapScene};
use dsm::solve::{cg, fire, lbfgs, newton, StopCriteria};
use dsm::topology::LegacyModel;
use dsm::Status;
use dsm_capi::*;

const SENTINEL: f64 = -12345.678;

/// A cap of `rings` rings as a legacy network (E = 71000, ν = −0.3), built
/// by the library's cap scene: its init arrays, boundary nodes, the +x boundary
/// node and the scene's fixed DOFs (0-based node, component).
struct CapFixture {
    lm: LegacyModel,
    boundary: Vec<usize>,
    xaxis: usize,
    constraints: Vec<(usize, usize)>,
}

fn cap(rings: usize, r: f64, alpha: f64, t: f64) -> CapFixture {
    let c = CapScene {
        radius: r,
        alpha,
        thickness: Some(t),
        rings,
        model: CapModel::Network,
        ..CapScene::default()
    }
    .build()
    .unwrap();
    CapFixture {
        lm: c.legacy.unwrap(),
        boundary: c.boundary,
        xaxis: c.xaxis,
        constraints: c.constraints,
    }
}

fn new_model(lm: &LegacyModel) -> *mut DsmModel {
    let (bl, dl) = (&lm.arrays.blist, &lm.arrays.dlist);
    let mut m = ptr::null_mut();
    // SAFETY: live Vecs of the stated lengths; `m` a local.
    let st = unsafe {
        dsm_model_new_legacy(
            bl.as_ptr(),
            lm.arrays.blist_rows,
            3,
            dl.as_ptr(),
            lm.arrays.dlist_rows,
            5,
            lm.arrays.s.as_ptr(),
            lm.arrays.s.len(),
            lm.arrays.r0.as_ptr(),
            lm.arrays.r0.len(),
            lm.arrays.b.as_ptr(),
            lm.arrays.b.len(),
            lm.arrays.phi0.as_ptr(),
            lm.arrays.phi0.len(),
            lm.arrays.nnode,
            &mut m,
        )
    };
    assert_eq!(st, 0, "{}", last_error_string());
    m
}

fn new_problem(m: *const DsmModel, x: &[f64]) -> *mut DsmProblem {
    let mut p = ptr::null_mut();
    // SAFETY: live handle, `x` of length ndof, `p` a local.
    let st = unsafe { dsm_problem_new(m, x.as_ptr(), x.len(), &mut p) };
    assert_eq!(st, 0, "{}", last_error_string());
    p
}

/// The cap scene's constraints (edge in its plane, apex fixed in x-y, one
/// boundary y against rotation) through the C ABI, 1-based as Fortran would.
fn constrain_c(p: *mut DsmProblem, constraints: &[(usize, usize)]) {
    for &(node, comp) in constraints {
        // SAFETY: live problem, used by this thread only.
        let st = unsafe { dsm_problem_fix_dof(p, node as i64 + 1, comp as i32 + 1, 1) };
        assert_eq!(st, 0);
    }
}

/// The same constraints on a Rust `Problem` (0-based).
fn constrain_rust(p: &mut Problem, constraints: &[(usize, usize)]) {
    for &(node, comp) in constraints {
        p.fix_dof(node, comp).unwrap();
    }
}

fn minimize_c(
    p: *const DsmProblem,
    method: i32,
    opt: &DsmMinOptions,
    x0: &[f64],
) -> (Vec<f64>, DsmMinResult) {
    let mut x = vec![SENTINEL; x0.len()];
    let mut res = DsmMinResult {
        energy: 0.0,
        grad_max: 0.0,
        grad_norm: 0.0,
        iterations: 0,
        evaluations: 0,
        reason: 0,
        converged: 0,
    };
    // SAFETY: live problem; arrays of length ndof; `res` a local.
    let st = unsafe {
        dsm_minimize(
            p,
            method,
            opt,
            x0.as_ptr(),
            x0.len(),
            x.as_mut_ptr(),
            &mut res,
        )
    };
    assert_eq!(st, 0, "method {method}: {}", last_error_string());
    (x, res)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn four_minimizers_through_c_equal_the_rust_api_on_a_loaded_cap() {
    let CapFixture {
        lm,
        boundary,
        xaxis: _,
        constraints,
    } = cap(4, 20.0, 0.3, 0.2);
    let m = new_model(&lm);
    let x_ref = lm.coordinates.clone();
    let p = new_problem(m, &x_ref);
    constrain_c(p, &constraints);
    let fz = -40.0;
    // SAFETY: live problem; `f` three doubles.
    assert_eq!(
        unsafe { dsm_problem_add_point_force(p, 0, [0.0, 0.0, fz].as_ptr(), 0) },
        0
    );
    let mut nfree = 0;
    // SAFETY: live problem, local output.
    assert_eq!(unsafe { dsm_problem_nfree(p, &mut nfree) }, 0);
    assert_eq!(nfree, x_ref.len() - boundary.len() - 3);

    // the same scene in Rust
    let mut rp = Problem::new(Arc::new(lm.to_model().unwrap()), x_ref.clone()).unwrap();
    constrain_rust(&mut rp, &constraints);
    rp.add_point_force(0, [0.0, 0.0, fz]).unwrap();
    let y0 = rp.reference_free();

    let mut opt = DsmMinOptions::default();
    // SAFETY: local output.
    assert_eq!(unsafe { dsm_min_options_default(&mut opt) }, 0);
    assert_eq!(opt, DsmMinOptions::default());
    let tol = 1e-7;
    opt.grad_max = tol;
    opt.max_iterations = 20_000;
    opt.max_evaluations = 200_000;
    let stop = StopCriteria {
        grad_max: tol,
        max_iterations: 20_000,
        max_evaluations: 200_000,
        ..Default::default()
    };
    // x0: the reference, but with garbage at the fixed DOFs (ignored by the C ABI)
    let mut x0 = x_ref.clone();
    for &n in &boundary {
        x0[3 * n + 2] += 0.37;
    }
    let mut energies = Vec::new();
    for method in [MIN_LBFGS, MIN_CG, MIN_FIRE, MIN_NEWTON] {
        let (x, r) = minimize_c(p, method, &opt, &x0);
        let rust = match method {
            MIN_LBFGS => lbfgs::minimize(
                &rp,
                &y0,
                &lbfgs::LbfgsOptions {
                    stop,
                    ..Default::default()
                },
            ),
            MIN_CG => cg::minimize(
                &rp,
                &y0,
                &cg::CgOptions {
                    stop,
                    ..Default::default()
                },
            ),
            MIN_FIRE => fire::minimize(
                &rp,
                &y0,
                &fire::FireOptions {
                    stop,
                    ..Default::default()
                },
            ),
            _ => newton::minimize(
                &rp,
                &y0,
                &newton::NewtonOptions {
                    stop,
                    ..Default::default()
                },
            ),
        }
        .unwrap();
        assert_eq!(r.converged, 1, "method {method}: {r:?}");
        assert_eq!(r.reason, 1, "DSM_STOP_GRAD_MAX");
        assert!(r.grad_max <= tol, "method {method}: {r:?}");
        assert!(
            rel(r.energy, rust.energy) <= 1e-9,
            "method {method}: C {} vs Rust {}",
            r.energy,
            rust.energy
        );
        assert_eq!(r.iterations, rust.iterations);
        // fixed DOFs bit-identical to the reference, free ones = the Rust minimiser
        let xr = rp.expand(&rust.x).unwrap();
        for i in 0..x.len() {
            let fixed = rp.is_fixed(i / 3, i % 3);
            if fixed {
                assert_eq!(x[i].to_bits(), x_ref[i].to_bits(), "fixed DOF {i}");
            } else {
                assert!((x[i] - xr[i]).abs() <= 1e-9 * 20.0, "DOF {i}");
            }
        }
        // equilibrium from the model gradient alone: dE/dx = f on the free DOFs
        let (mut e, mut g) = (0.0, vec![0.0; x.len()]);
        // SAFETY: live handle; arrays of length ndof.
        let st = unsafe {
            dsm_model_energy_gradient(m, x.as_ptr(), x.len(), &mut e, g.as_mut_ptr(), g.len())
        };
        assert_eq!(st, 0);
        let mut worst = 0.0f64;
        for i in 0..x.len() {
            if !rp.is_fixed(i / 3, i % 3) {
                let f = if i == 2 { fz } else { 0.0 };
                worst = worst.max((g[i] - f).abs());
            }
        }
        assert!(
            worst <= tol * (1.0 + 1e-9),
            "method {method}: residual {worst}"
        );
        // total energy = elastic - f . x
        assert!(rel(r.energy, e - fz * x[2]) <= 1e-12);
        energies.push(r.energy);
    }
    // the four independent minimizers agree
    for &e in &energies {
        assert!(rel(e, energies[3]) <= 1e-8, "{energies:?}");
    }
    // below the start energy (elastic 0 at rest, load -f . x = -fz z_apex)
    assert!(energies[0] < -fz * x_ref[2], "{energies:?}");
    // SAFETY: live handles, freed once.
    unsafe {
        dsm_problem_free(p);
        dsm_model_free(m);
    }
}

#[test]
fn problem_outlives_its_model_handle_and_gradients_match_differences() {
    let CapFixture {
        lm,
        boundary,
        xaxis,
        constraints,
    } = cap(3, 20.0, 0.3, 0.2);
    let m = new_model(&lm);
    let x_ref = lm.coordinates.clone();
    let p = new_problem(m, &x_ref);
    constrain_c(p, &constraints);
    let h = 2.0 * x_ref[2]; // cap height: the apex
                            // SAFETY: live problem, three-double arrays.
    unsafe {
        assert_eq!(
            dsm_problem_add_point_force(p, 2, [0.1, 0.2, -0.3].as_ptr(), 0),
            0
        );
        assert_eq!(
            dsm_problem_set_indenter(p, [0.0, 0.0, h * 0.5 + 3.0].as_ptr(), 3.2, 1e3),
            0
        );
    }
    // a perturbed state (the indenter touches the apex region)
    let x: Vec<f64> = x_ref
        .iter()
        .enumerate()
        .map(|(i, v)| v + 0.01 * ((i as f64 * 0.7).sin()))
        .collect();
    let eval = |p: *const DsmProblem, x: &[f64]| {
        let (mut e, mut g) = (SENTINEL, vec![SENTINEL; x.len()]);
        // SAFETY: live problem; arrays of length ndof.
        let st =
            unsafe { dsm_problem_energy_gradient(p, x.as_ptr(), x.len(), &mut e, g.as_mut_ptr()) };
        assert_eq!(st, 0, "{}", last_error_string());
        (e, g)
    };
    let (e0, g0) = eval(p, &x);
    // the model handle goes first: the problem keeps the model alive
    // SAFETY: live handle, freed once; the problem still holds its Arc.
    unsafe { dsm_model_free(m) };
    let (e1, g1) = eval(p, &x);
    assert_eq!(e0.to_bits(), e1.to_bits());
    assert_eq!(g0, g1);
    let mut f = [SENTINEL; 3];
    // SAFETY: live problem, arrays of the stated lengths.
    assert_eq!(
        unsafe { dsm_problem_indenter_force(p, x.as_ptr(), x.len(), f.as_mut_ptr()) },
        0
    );
    assert!(
        f[2] < 0.0,
        "the indenter above the apex pushes it down: {f:?}"
    );
    // gradient: zeros at fixed DOFs, central differences at free ones
    let mut worst = 0.0f64;
    let scale = g0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for i in 0..x.len() {
        let fixed =
            boundary.contains(&(i / 3)) && i % 3 == 2 || i == 0 || i == 1 || i == 3 * xaxis + 1;
        if fixed {
            assert_eq!(g0[i], 0.0, "DOF {i}");
            continue;
        }
        let eps = 1e-6;
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[i] += eps;
        xm[i] -= eps;
        let fd = (eval(p, &xp).0 - eval(p, &xm).0) / (2.0 * eps);
        worst = worst.max((fd - g0[i]).abs());
    }
    assert!(
        worst <= 1e-6 * scale.max(1.0),
        "FD mismatch {worst} (scale {scale})"
    );
    // the indenter force is minus the gradient of the indenter energy: the total
    // z-force on the nodes equals the change of energy when every node moves in z
    // (checked by differences of the whole indenter term)
    // SAFETY: live problem.
    unsafe {
        assert_eq!(dsm_problem_clear_forces(p), 0);
    }
    let (ea, _) = eval(p, &x);
    // SAFETY: live problem.
    unsafe { assert_eq!(dsm_problem_clear_indenter(p), 0) };
    let (eb, _) = eval(p, &x);
    let z = |dz: f64| {
        // SAFETY: live problem.
        unsafe {
            assert_eq!(
                dsm_problem_set_indenter(p, [0.0, 0.0, h * 0.5 + 3.0 - dz].as_ptr(), 3.2, 1e3),
                0
            )
        };
        eval(p, &x).0 - eb
    };
    let (up, dn) = (z(1e-6), z(-1e-6));
    // moving the sphere down by dz = moving every node up by dz: dE/dz = -F_z
    let fz_fd = -(up - dn) / 2e-6;
    assert!(ea > eb, "indenter energy is positive");
    assert!(
        (fz_fd - f[2]).abs() <= 1e-6 * f[2].abs().max(1.0),
        "{fz_fd} vs {}",
        f[2]
    );
    // SAFETY: freed once.
    unsafe { dsm_problem_free(p) };
}

#[test]
fn neb_and_string_through_c_on_a_bistable_cap() {
    let (r, alpha, lambda, nu) = (151.0f64, 0.2f64, 6.0f64, -0.3f64);
    let t = r * alpha * alpha * (12.0 * (1.0 - nu * nu)).sqrt() / (lambda * lambda); // eq. 3.40
    let CapFixture {
        lm,
        boundary,
        xaxis: _,
        constraints,
    } = cap(5, r, alpha, t);
    let m = new_model(&lm);
    let natural = lm.coordinates.clone();
    let ndof = natural.len();
    let p = new_problem(m, &natural);
    constrain_c(p, &constraints);
    // the inverted state: mirror through the base plane and relax (Newton through C)
    let mirrored: Vec<f64> = natural
        .iter()
        .enumerate()
        .map(|(i, &v)| if i % 3 == 2 { -v } else { v })
        .collect();
    let gtol = 1e-6 * 71000.0 * t;
    let mut mo = DsmMinOptions::default();
    mo.grad_max = gtol;
    mo.max_iterations = 200;
    let (inverted, ir) = minimize_c(p, MIN_NEWTON, &mo, &mirrored);
    assert_eq!(ir.converged, 1, "{ir:?}");
    assert!(
        inverted[2] < 0.0,
        "λ_d = 6 is bistable: apex z = {}",
        inverted[2]
    );
    // a straight band with a small non-axisymmetric bump (as tests/path_shell.rs)
    let nim = 9;
    let a = r * alpha.sin();
    let mut band = Vec::with_capacity(nim * ndof);
    for k in 0..nim {
        let s = k as f64 / (nim - 1) as f64;
        let w = (std::f64::consts::PI * s).sin();
        for i in 0..ndof {
            let mut v = (1.0 - s) * natural[i] + s * inverted[i];
            if i % 3 == 2 {
                let (x, y) = (natural[i - 2] / a, natural[i - 1] / a);
                v += 0.2 * t * w * (x + x * x - y * y) * (1.0 - x * x - y * y);
            }
            band.push(v);
        }
    }
    let mut po = DsmPathOptions::default();
    // SAFETY: local output.
    assert_eq!(unsafe { dsm_path_options_default(&mut po) }, 0);
    assert_eq!(po, DsmPathOptions::default());
    let tol = 10.0 * gtol;
    po.tol = tol;
    po.spring = 1e3;
    po.climb_threshold = 20.0 * tol;
    po.optimizer = PATH_LBFGS;
    po.memory = 20;
    po.max_step = 0.2 * t;
    po.max_iterations = 50_000;
    let run = |f: unsafe extern "C" fn(
        *const DsmProblem,
        *const DsmPathOptions,
        *const f64,
        usize,
        usize,
        *mut f64,
        *mut f64,
        *mut DsmPathResult,
    ) -> i32,
               po: &DsmPathOptions| {
        let mut out = vec![SENTINEL; band.len()];
        let mut e = vec![SENTINEL; nim];
        let mut res = DsmPathResult {
            barrier: 0.0,
            max_force: 0.0,
            ts_index: 0,
            iterations: 0,
            converged: 0,
        };
        // SAFETY: live problem; arrays of nim * ndof, nim doubles; locals.
        let st = unsafe {
            f(
                p,
                po,
                band.as_ptr(),
                nim,
                ndof,
                out.as_mut_ptr(),
                e.as_mut_ptr(),
                &mut res,
            )
        };
        assert_eq!(st, 0, "{}", last_error_string());
        (out, e, res)
    };
    let (nimg, ne, nres) = run(dsm_neb, &po);
    let (simg, se, sres) = run(dsm_string, &po);
    assert_eq!(nres.converged, 1, "NEB {nres:?}");
    assert_eq!(sres.converged, 1, "string {sres:?}");
    assert!(nres.max_force <= tol);
    eprintln!(
        "C ABI: NEB barrier {:.9e} ({} it.), string {:.9e} ({} it.), TS image {} / {}",
        nres.barrier, nres.iterations, sres.barrier, sres.iterations, nres.ts_index, sres.ts_index
    );
    // independent methods agree within 1 %
    assert!(rel(nres.barrier, sres.barrier) <= 1e-2, "{nres:?} {sres:?}");
    assert!(nres.barrier > ir.energy && nres.barrier > 0.0);
    // energies_out and the barrier are consistent; end images kept bit for bit
    assert_eq!(nres.barrier, ne[nres.ts_index] - ne[0]);
    assert_eq!(sres.barrier, se[sres.ts_index] - se[0]);
    // (fixed DOFs at their reference values: the bump is ~1e-33 there, ignored)
    for k in [0, nim - 1] {
        for (img, what) in [(&nimg, "NEB"), (&simg, "string")] {
            for i in 0..ndof {
                let want = if boundary.contains(&(i / 3)) && i % 3 == 2 {
                    natural[i]
                } else {
                    band[k * ndof + i]
                };
                assert_eq!(
                    img[k * ndof + i].to_bits(),
                    want.to_bits(),
                    "{what} image {k}, DOF {i}"
                );
            }
        }
    }

    // the Rust API on the same scene and band gives the same result
    let mut rp = Problem::new(Arc::new(lm.to_model().unwrap()), natural.clone()).unwrap();
    constrain_rust(&mut rp, &constraints);
    let rband: Vec<Vec<f64>> = band.chunks(ndof).map(|c| rp.restrict(c).unwrap()).collect();
    let optimizer = PathOptimizer::Lbfgs {
        memory: 20,
        max_step: 0.2 * t,
    };
    let rn = neb::run(
        &rp,
        rband.clone(),
        &neb::NebOptions {
            spring: 1e3,
            tol,
            climb_threshold: 20.0 * tol,
            optimizer,
            max_iterations: 50_000,
            progress: false,
            ..Default::default()
        },
    )
    .unwrap();
    let rs = string::run(
        &rp,
        rband,
        &string::StringOptions {
            tol,
            optimizer,
            max_iterations: 50_000,
            progress: false,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        rel(nres.barrier, rn.barrier) <= 1e-12,
        "{} vs {}",
        nres.barrier,
        rn.barrier
    );
    assert!(
        rel(sres.barrier, rs.barrier) <= 1e-12,
        "{} vs {}",
        sres.barrier,
        rs.barrier
    );
    assert_eq!(
        (nres.ts_index, nres.iterations),
        (rn.ts_index, rn.iterations)
    );
    assert_eq!(
        (sres.ts_index, sres.iterations),
        (rs.ts_index, rs.iterations)
    );

    // the climbing images are first-order saddles, the end states minima
    for (what, img, res) in [("NEB", &nimg, &nres), ("string", &simg, &sres)] {
        let ts = &img[res.ts_index * ndof..(res.ts_index + 1) * ndof];
        let (mut neg, mut low) = (usize::MAX, [SENTINEL; 3]);
        // SAFETY: live problem; arrays of the stated lengths; locals.
        let st = unsafe { dsm_saddle_check(p, ts.as_ptr(), ndof, &mut neg, low.as_mut_ptr(), 3) };
        assert_eq!(st, 0, "{}", last_error_string());
        assert_eq!(neg, 1, "{what}: lowest {low:?}");
        assert!(low[0] < 0.0 && low[1] > low[0], "{what}: {low:?}");
    }
    let mut neg = usize::MAX;
    // SAFETY: as above; NULL `lowest` with nlowest 0.
    let st = unsafe { dsm_saddle_check(p, inverted.as_ptr(), ndof, &mut neg, ptr::null_mut(), 0) };
    assert_eq!((st, neg), (0, 0));

    // DSM_PATH_NEWTON (Hessian-preconditioned steps, an independent stepping
    // scheme) reaches the same saddle in far fewer iterations
    let mut pn = po;
    pn.optimizer = PATH_NEWTON;
    pn.max_step = t;
    pn.max_iterations = 2_000;
    for (what, f) in [
        (
            "NEB",
            dsm_neb as unsafe extern "C" fn(_, _, _, _, _, _, _, _) -> i32,
        ),
        ("string", dsm_string),
    ] {
        let (_, _, res) = run(f, &pn);
        assert_eq!(res.converged, 1, "{what} (Newton) {res:?}");
        eprintln!(
            "C ABI, DSM_PATH_NEWTON: {what} barrier {:.9e} ({} it.)",
            res.barrier, res.iterations
        );
        assert!(
            rel(res.barrier, nres.barrier) <= 1e-3,
            "{what} (Newton) {} vs L-BFGS NEB {}",
            res.barrier,
            nres.barrier
        );
    }
    // SAFETY: freed once each.
    unsafe {
        dsm_problem_free(p);
        dsm_model_free(m);
    }
}

/// Calls `f`, expecting `status` and exactly `message`.
fn expect_err(what: &str, st: i32, status: Status, message: &str) {
    let msg = last_error_string();
    assert_eq!(st, status.code(), "{what}: status {st}, message {msg}");
    assert_eq!(msg, message, "{what}");
}

#[test]
fn bad_input_gets_exact_errors_and_leaves_outputs_untouched() {
    let CapFixture { lm, boundary, .. } = cap(2, 20.0, 0.3, 0.2);
    let m = new_model(&lm);
    let x = lm.coordinates.clone();
    let n = x.len();
    let nnode = n / 3;
    let p = new_problem(m, &x);
    let mut out = vec![SENTINEL; n];
    let sentinel_res = DsmMinResult {
        energy: SENTINEL,
        grad_max: SENTINEL,
        grad_norm: SENTINEL,
        iterations: 7,
        evaluations: 7,
        reason: 7,
        converged: 7,
    };
    let mut res = sentinel_res;
    let opt = DsmMinOptions::default();
    // SAFETY (whole block): every pointer is NULL on purpose or a live local of
    // the stated length; the handles are live.
    unsafe {
        // problem construction
        let mut pp = ptr::null_mut();
        expect_err(
            "new NULL model",
            dsm_problem_new(ptr::null(), x.as_ptr(), n, &mut pp),
            Status::NullPointer,
            "model is NULL",
        );
        expect_err(
            "new ndof",
            dsm_problem_new(m, x.as_ptr(), n - 1, &mut pp),
            Status::ShapeMismatch,
            &format!("ndof = {}, expected ndof = {n} (3 * nnode)", n - 1),
        );
        let mut xn = x.clone();
        xn[4] = f64::NAN;
        expect_err(
            "new NaN",
            dsm_problem_new(m, xn.as_ptr(), n, &mut pp),
            Status::NonFinite,
            "x_ref[4] = NaN is not finite (0-based index)",
        );
        expect_err(
            "new NULL out",
            dsm_problem_new(m, x.as_ptr(), n, ptr::null_mut()),
            Status::NullPointer,
            "out is NULL",
        );
        assert!(pp.is_null());
        // indices: base, node range (names the node and the range), component
        expect_err(
            "fix base",
            dsm_problem_fix_dof(p, 1, 1, 2),
            Status::InvalidArgument,
            "index_base = 2 must be 0 or 1",
        );
        expect_err(
            "fix node range 1-based",
            dsm_problem_fix_dof(p, 0, 1, 1),
            Status::InvalidArgument,
            &format!("node = 0 is outside 1..={nnode} (nnode = {nnode}, index_base = 1)"),
        );
        expect_err(
            "fix node range 0-based",
            dsm_problem_fix_node(p, nnode as i64, 0),
            Status::InvalidArgument,
            &format!(
                "node = {nnode} is outside 0..={} (nnode = {nnode}, index_base = 0)",
                nnode - 1
            ),
        );
        expect_err(
            "fix comp",
            dsm_problem_fix_dof(p, 1, 4, 1),
            Status::InvalidArgument,
            "comp = 4 is outside 1..=3 (x, y, z; index_base = 1)",
        );
        expect_err(
            "prescribe NaN",
            dsm_problem_prescribe(p, 1, 1, f64::NAN, 1),
            Status::NonFinite,
            "value = NaN is not finite",
        );
        expect_err(
            "force NULL",
            dsm_problem_add_point_force(p, 1, ptr::null(), 1),
            Status::NullPointer,
            "f is NULL",
        );
        expect_err(
            "indenter radius",
            dsm_problem_set_indenter(p, [0.0; 3].as_ptr(), -1.0, 1.0),
            Status::InvalidArgument,
            "indenter needs radius > 0 and K > 0 (got r0 = -1, K = 1)",
        );
        expect_err(
            "NULL problem",
            dsm_problem_fix_node(ptr::null_mut(), 1, 1),
            Status::NullPointer,
            "problem is NULL",
        );
        // none of the rejected calls changed the scene
        let mut nfree = 0;
        assert_eq!(dsm_problem_nfree(p, &mut nfree), 0);
        assert_eq!(nfree, n);

        // minimizer
        let check_untouched = |out: &[f64], res: &DsmMinResult| {
            assert!(out.iter().all(|&v| v == SENTINEL));
            assert_eq!(*res, sentinel_res);
        };
        expect_err(
            "method",
            dsm_minimize(p, 7, &opt, x.as_ptr(), n, out.as_mut_ptr(), &mut res),
            Status::InvalidArgument,
            "method = 7 is not a minimizer (0 = DSM_MIN_LBFGS, 1 = DSM_MIN_CG, \
             2 = DSM_MIN_FIRE, 3 = DSM_MIN_NEWTON)",
        );
        let mut bad = opt;
        bad.grad_max = -1.0;
        expect_err(
            "negative tol",
            dsm_minimize(
                p,
                MIN_LBFGS,
                &bad,
                x.as_ptr(),
                n,
                out.as_mut_ptr(),
                &mut res,
            ),
            Status::InvalidArgument,
            "opt->grad_max = -1 must be finite and >= 0",
        );
        let mut bad = opt;
        bad.memory = 0;
        expect_err(
            "memory",
            dsm_minimize(p, MIN_CG, &bad, x.as_ptr(), n, out.as_mut_ptr(), &mut res),
            Status::InvalidArgument,
            "opt->memory = 0 must be >= 1",
        );
        expect_err(
            "ndof",
            dsm_minimize(
                p,
                MIN_LBFGS,
                &opt,
                x.as_ptr(),
                n + 3,
                out.as_mut_ptr(),
                &mut res,
            ),
            Status::ShapeMismatch,
            &format!("ndof = {}, expected ndof = {n} (3 * nnode)", n + 3),
        );
        let mut xn = x.clone();
        xn[n - 1] = f64::INFINITY;
        expect_err(
            "x0 Inf",
            dsm_minimize(
                p,
                MIN_NEWTON,
                ptr::null(),
                xn.as_ptr(),
                n,
                out.as_mut_ptr(),
                &mut res,
            ),
            Status::NonFinite,
            &format!("x0[{}] = inf is not finite (0-based index)", n - 1),
        );
        expect_err(
            "NULL x_out",
            dsm_minimize(p, MIN_LBFGS, &opt, x.as_ptr(), n, ptr::null_mut(), &mut res),
            Status::NullPointer,
            "x_out is NULL",
        );
        expect_err(
            "NULL res",
            dsm_minimize(
                p,
                MIN_LBFGS,
                &opt,
                x.as_ptr(),
                n,
                out.as_mut_ptr(),
                ptr::null_mut(),
            ),
            Status::NullPointer,
            "res is NULL",
        );
        expect_err(
            "model minimize NULL",
            dsm_model_minimize(
                ptr::null(),
                MIN_LBFGS,
                &opt,
                x.as_ptr(),
                n,
                out.as_mut_ptr(),
                &mut res,
            ),
            Status::NullPointer,
            "model is NULL",
        );
        check_untouched(&out, &res);

        // a limit is not an error: status OK, reason says why
        let mut lim = opt;
        lim.max_iterations = 2;
        let mut xs = x.clone();
        xs[2] += 0.5;
        let st = dsm_model_minimize(
            m,
            MIN_LBFGS,
            &lim,
            xs.as_ptr(),
            n,
            out.as_mut_ptr(),
            &mut res,
        );
        assert_eq!(st, 0, "{}", last_error_string());
        assert_eq!((res.converged, res.reason, res.iterations), (0, 4, 2));

        // paths
        let mut pres = DsmPathResult {
            barrier: SENTINEL,
            max_force: SENTINEL,
            ts_index: 7,
            iterations: 7,
            converged: 7,
        };
        let pres0 = pres;
        let band: Vec<f64> = (0..3).flat_map(|_| x.clone()).collect();
        let mut bout = vec![SENTINEL; band.len()];
        let mut eout = vec![SENTINEL; 3];
        expect_err(
            "nimages",
            dsm_neb(
                p,
                ptr::null(),
                band.as_ptr(),
                2,
                n,
                bout.as_mut_ptr(),
                eout.as_mut_ptr(),
                &mut pres,
            ),
            Status::InvalidArgument,
            "nimages = 2: a path needs at least 3 images (two end states and one movable)",
        );
        let mut bn = band.clone();
        bn[n + 5] = f64::NAN;
        expect_err(
            "images NaN",
            dsm_string(
                p,
                ptr::null(),
                bn.as_ptr(),
                3,
                n,
                bout.as_mut_ptr(),
                eout.as_mut_ptr(),
                &mut pres,
            ),
            Status::NonFinite,
            &format!("images[{}] = NaN is not finite (0-based index)", n + 5),
        );
        let mut po = DsmPathOptions::default();
        po.tol = -1.0;
        expect_err(
            "path tol",
            dsm_neb(
                p,
                &po,
                band.as_ptr(),
                3,
                n,
                bout.as_mut_ptr(),
                eout.as_mut_ptr(),
                &mut pres,
            ),
            Status::InvalidArgument,
            "opt->tol = -1 must be finite and > 0",
        );
        let mut po = DsmPathOptions::default();
        po.optimizer = 5;
        expect_err(
            "path optimizer",
            dsm_string(
                p,
                &po,
                band.as_ptr(),
                3,
                n,
                bout.as_mut_ptr(),
                eout.as_mut_ptr(),
                &mut pres,
            ),
            Status::InvalidArgument,
            "opt->optimizer = 5 must be 0 (DSM_PATH_FIRE), 1 (DSM_PATH_LBFGS) or 2 (DSM_PATH_NEWTON)",
        );
        let mut po = DsmPathOptions::default();
        po.climbing = 2;
        expect_err(
            "climbing",
            dsm_neb(
                p,
                &po,
                band.as_ptr(),
                3,
                n,
                bout.as_mut_ptr(),
                eout.as_mut_ptr(),
                &mut pres,
            ),
            Status::InvalidArgument,
            "opt->climbing = 2 must be 0 or 1",
        );
        expect_err(
            "path ndof",
            dsm_neb(
                p,
                ptr::null(),
                band.as_ptr(),
                3,
                n - 3,
                bout.as_mut_ptr(),
                eout.as_mut_ptr(),
                &mut pres,
            ),
            Status::ShapeMismatch,
            &format!("ndof = {}, expected ndof = {n} (3 * nnode)", n - 3),
        );
        expect_err(
            "energies NULL",
            dsm_neb(
                p,
                ptr::null(),
                band.as_ptr(),
                3,
                n,
                bout.as_mut_ptr(),
                ptr::null_mut(),
                &mut pres,
            ),
            Status::NullPointer,
            "energies_out is NULL",
        );
        assert!(bout.iter().chain(&eout).all(|&v| v == SENTINEL));
        assert_eq!(pres, pres0);

        // saddle check
        let mut neg = 99usize;
        let mut low = [SENTINEL; 7];
        expect_err(
            "nlowest",
            dsm_saddle_check(p, x.as_ptr(), n, &mut neg, low.as_mut_ptr(), 7),
            Status::InvalidArgument,
            &format!("nlowest = 7 must be <= 6 (at most 6 and at most nfree = {n})"),
        );
        expect_err(
            "lowest NULL",
            dsm_saddle_check(p, x.as_ptr(), n, &mut neg, ptr::null_mut(), 2),
            Status::NullPointer,
            "lowest is NULL",
        );
        assert_eq!(neg, 99);
        assert!(low.iter().all(|&v| v == SENTINEL));
        let _ = boundary;
        dsm_problem_free(p);
        dsm_model_free(m);
    }
}

#[test]
fn prescribed_dofs_in_place_threads_and_the_legacy_global() {
    let CapFixture {
        lm,
        boundary,
        xaxis: _,
        constraints,
    } = cap(3, 20.0, 0.3, 0.2);
    let m = new_model(&lm);
    let x_ref = lm.coordinates.clone();
    let n = x_ref.len();
    let p = new_problem(m, &x_ref);
    constrain_c(p, &constraints);
    // push the apex down by prescribing its z (rigid loading), 1-based node 1, comp 3
    let z_apex = x_ref[2] - 0.3;
    // SAFETY: live problem, used by this thread only here.
    assert_eq!(unsafe { dsm_problem_prescribe(p, 1, 3, z_apex, 1) }, 0);
    let mut reference = vec![SENTINEL; n];
    // SAFETY: live problem, array of length ndof.
    assert_eq!(
        unsafe { dsm_problem_reference(p, reference.as_mut_ptr(), n) },
        0
    );
    assert_eq!(reference[2], z_apex);
    let mut nfree = 0;
    // SAFETY: live problem, local output.
    assert_eq!(unsafe { dsm_problem_nfree(p, &mut nfree) }, 0);
    assert_eq!(nfree, n - boundary.len() - 4);
    let mut opt = DsmMinOptions::default();
    opt.grad_max = 1e-8;
    // the same scene in Rust
    let mut rp = Problem::new(Arc::new(lm.to_model().unwrap()), x_ref.clone()).unwrap();
    constrain_rust(&mut rp, &constraints);
    rp.prescribe(0, 2, z_apex).unwrap();
    let rust = newton::minimize(
        &rp,
        &rp.reference_free(),
        &newton::NewtonOptions {
            stop: StopCriteria::grad_max(1e-8),
            ..Default::default()
        },
    )
    .unwrap();
    // in place: x_out == x0 (x0 = the unloaded reference; its apex z is ignored)
    let mut x = x_ref.clone();
    let mut res = DsmMinResult::default_for_test();
    // SAFETY: live problem; `x` is both input and output, which dsm_minimize allows.
    let st = unsafe { dsm_minimize(p, MIN_NEWTON, &opt, x.as_ptr(), n, x.as_mut_ptr(), &mut res) };
    assert_eq!(st, 0, "{}", last_error_string());
    assert_eq!(res.converged, 1);
    assert_eq!(x[2], z_apex, "prescribed DOF");
    assert!(rel(res.energy, rust.energy) <= 1e-9);
    assert!(res.energy > 0.0, "a pushed-in cap stores elastic energy");
    // the reaction at the prescribed DOF: minus the model gradient there (the
    // cap pushes back up, i.e. dE/dz_apex > 0 pulls the apex up)
    let (mut e, mut g) = (0.0, vec![0.0; n]);
    // SAFETY: live handle, arrays of length ndof.
    unsafe { dsm_model_energy_gradient(m, x.as_ptr(), n, &mut e, g.as_mut_ptr(), n) };
    assert!(
        g[2] < 0.0,
        "elastic force on the pushed apex points up: dE/dz = {}",
        g[2]
    );
    assert_eq!(e, res.energy, "no loads: total = elastic energy");

    // four threads minimising on the same const problem at once: same result
    let start: Vec<f64> = x_ref
        .iter()
        .enumerate()
        .map(|(i, v)| v + 0.01 * (i as f64).cos())
        .collect();
    let pp = p as usize;
    let serial = {
        let mut out = vec![0.0; n];
        let mut r = DsmMinResult::default_for_test();
        // SAFETY: live problem, arrays of length ndof.
        unsafe {
            dsm_minimize(
                p,
                MIN_LBFGS,
                &opt,
                start.as_ptr(),
                n,
                out.as_mut_ptr(),
                &mut r,
            )
        };
        (out, r)
    };
    let results: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..4)
            .map(|_| {
                let (start, opt) = (&start, &opt);
                s.spawn(move || {
                    let mut out = vec![0.0; n];
                    let mut r = DsmMinResult::default_for_test();
                    // SAFETY: the problem outlives the scope; const calls may run concurrently.
                    let st = unsafe {
                        dsm_minimize(
                            pp as *const DsmProblem,
                            MIN_LBFGS,
                            opt,
                            start.as_ptr(),
                            n,
                            out.as_mut_ptr(),
                            &mut r,
                        )
                    };
                    (st, out, r)
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (st, out, r) in results {
        assert_eq!(st, 0);
        assert_eq!(out, serial.0);
        assert_eq!(r, serial.1);
    }

    // the legacy global (the Fortran `minimize`) equals dsm_model_minimize
    // (Newton: on this stiff free-floating network L-BFGS stops by a failed line
    // search at the rounding limit, max |g| ~ 7e-6)
    let opt = DsmMinOptions {
        grad_max: 1e-6,
        ..opt
    };
    let (bl, dl) = (&lm.arrays.blist, &lm.arrays.dlist);
    let mut out_l = vec![SENTINEL; n];
    let mut res_l = DsmMinResult::default_for_test();
    // SAFETY: arrays of the stated lengths; locals.
    unsafe {
        use dsm_capi::*;
        assert_eq!(
            dsm_legacy_minimize(
                MIN_NEWTON,
                &opt,
                start.as_ptr(),
                n,
                out_l.as_mut_ptr(),
                &mut res_l
            ),
            Status::NotInitialized.code()
        );
        assert!(out_l.iter().all(|&v| v == SENTINEL));
        let st = dsm_legacy_init(
            bl.as_ptr(),
            lm.arrays.blist_rows,
            3,
            dl.as_ptr(),
            lm.arrays.dlist_rows,
            5,
            lm.arrays.s.as_ptr(),
            lm.arrays.s.len(),
            lm.arrays.r0.as_ptr(),
            lm.arrays.r0.len(),
            lm.arrays.b.as_ptr(),
            lm.arrays.b.len(),
            lm.arrays.phi0.as_ptr(),
            lm.arrays.phi0.len(),
            lm.arrays.nnode,
        );
        assert_eq!(st, 0);
        assert_eq!(
            dsm_legacy_minimize(
                MIN_NEWTON,
                &opt,
                start.as_ptr(),
                n,
                out_l.as_mut_ptr(),
                &mut res_l
            ),
            0
        );
        let mut out_m = vec![0.0; n];
        let mut res_m = DsmMinResult::default_for_test();
        let st = dsm_model_minimize(
            m,
            MIN_NEWTON,
            &opt,
            start.as_ptr(),
            n,
            out_m.as_mut_ptr(),
            &mut res_m,
        );
        assert_eq!(st, 0);
        assert_eq!((out_l, res_l), (out_m, res_m));
        assert_eq!(res_m.converged, 1, "{res_m:?}");
        assert!(
            res_m.energy.abs() <= 1e-9,
            "free network relaxes to its rest state"
        );
        assert_eq!(dsm_legacy_free(), 0);
        dsm_problem_free(p);
        dsm_model_free(m);
    }
}

trait ForTest {
    fn default_for_test() -> Self;
}

impl ForTest for DsmMinResult {
    fn default_for_test() -> Self {
        DsmMinResult {
            energy: SENTINEL,
            grad_max: SENTINEL,
            grad_norm: SENTINEL,
            iterations: 0,
            evaluations: 0,
            reason: 0,
            converged: 0,
        }
    }
}

/// This thread's last C-ABI error message, through the public `dsm_last_error_message`.
fn last_error_string() -> String {
    let mut buf = vec![0u8; 4096];
    // SAFETY: `buf` is writable for its length.
    let n = unsafe { dsm_capi::dsm_last_error_message(buf.as_mut_ptr().cast(), buf.len()) };
    String::from_utf8_lossy(&buf[..n.min(buf.len() - 1)]).into_owned()
}

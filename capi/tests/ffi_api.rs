//! The C ABI called from Rust: a real mesh through the legacy arrays against
//! the Rust API built another way, handles shared by threads, and the legacy
//! global re-initialised while other threads evaluate it.
//!
//! (The C and Fortran programs under `tests/c`, `tests/fortran` exercise the
//! same functions from their own languages, in `make test`.)

use std::f64::consts::PI;
use std::ptr;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use dsm::mesh::cylinder;
use dsm::topology::{hinge_angle, network_at_rest, Topology};
use dsm::Status;
use dsm_capi::*;

/// Legacy `init` arrays (1-based, column-major, one type per element) for
/// `mesh`'s rest state, with the kernel constants `ks`, `kb` expressed as the
/// legacy `S = 4 ks / sqrt(3)` and `B = sqrt(3) kb / 2`.
struct Arrays {
    blist: Vec<i32>,
    nb: usize,
    dlist: Vec<i32>,
    nd: usize,
    s: Vec<f64>,
    r0: Vec<f64>,
    b: Vec<f64>,
    phi0: Vec<f64>,
    nnode: i64,
}

fn legacy_arrays(mesh: &dsm::mesh::TriMesh, ks: f64, kb: f64) -> Arrays {
    let topo = Topology::new(mesh.nnode(), &mesh.triangles).unwrap();
    let x = mesh.coordinates();
    let (nb, nd) = (topo.edges.len(), topo.hinges.len());
    let mut blist = vec![0i32; 3 * nb];
    let mut r0 = Vec::with_capacity(nb);
    for (e, &[i, j]) in topo.edges.iter().enumerate() {
        blist[e] = i as i32 + 1;
        blist[e + nb] = j as i32 + 1;
        blist[e + 2 * nb] = e as i32 + 1;
        let d: f64 = (0..3).map(|k| (x[3 * i + k] - x[3 * j + k]).powi(2)).sum();
        r0.push(d.sqrt());
    }
    let mut dlist = vec![0i32; 5 * nd];
    let mut phi0 = Vec::with_capacity(nd);
    for (e, hinge) in topo.hinges.iter().enumerate() {
        for (c, &n) in hinge.iter().enumerate() {
            dlist[e + c * nd] = n as i32 + 1;
        }
        dlist[e + 4 * nd] = e as i32 + 1;
        phi0.push(hinge_angle(&x, hinge) - PI);
    }
    Arrays {
        blist,
        nb,
        dlist,
        nd,
        s: vec![4.0 * ks / 3f64.sqrt(); nb],
        r0,
        b: vec![3f64.sqrt() * kb / 2.0; nd],
        phi0,
        nnode: mesh.nnode() as i64,
    }
}

fn new_handle(a: &Arrays) -> *mut DsmModel {
    let mut m = ptr::null_mut();
    // SAFETY: every array is a live Vec of the stated length; `m` is a local.
    let st = unsafe {
        dsm_model_new_legacy(
            a.blist.as_ptr(),
            a.nb,
            3,
            a.dlist.as_ptr(),
            a.nd,
            5,
            a.s.as_ptr(),
            a.s.len(),
            a.r0.as_ptr(),
            a.r0.len(),
            a.b.as_ptr(),
            a.b.len(),
            a.phi0.as_ptr(),
            a.phi0.len(),
            a.nnode,
            &mut m,
        )
    };
    assert_eq!(st, 0);
    m
}

fn legacy_init(a: &Arrays) -> i32 {
    // SAFETY: every array is a live Vec of the stated length.
    unsafe {
        dsm_legacy_init(
            a.blist.as_ptr(),
            a.nb,
            3,
            a.dlist.as_ptr(),
            a.nd,
            5,
            a.s.as_ptr(),
            a.s.len(),
            a.r0.as_ptr(),
            a.r0.len(),
            a.b.as_ptr(),
            a.b.len(),
            a.phi0.as_ptr(),
            a.phi0.len(),
            a.nnode,
        )
    }
}

fn perturbed(mesh: &dsm::mesh::TriMesh, amp: f64) -> Vec<f64> {
    let mut x = mesh.coordinates();
    for (k, v) in x.iter_mut().enumerate() {
        *v += amp * (k as f64 * 0.91).sin();
    }
    x
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn legacy_arrays_through_the_c_abi_match_the_rust_network() {
    // Reference: the Rust network built from the topology with ks, kb directly
    // (no legacy S/B conversion, no 1-based lists, no C ABI).
    let mesh = cylinder(10, 6, 1.0, 2.0);
    let (ks, kb) = (1.7, 0.3);
    let reference = network_at_rest(&mesh, ks, kb).unwrap();
    let a = legacy_arrays(&mesh, ks, kb);
    let m = new_handle(&a);
    let x = perturbed(&mesh, 0.03);
    let n = reference.ndof();

    let mut g_ref = vec![0.0; n];
    let e_ref = reference.energy_gradient(&x, &mut g_ref).unwrap();
    let (mut e, mut g) = (0.0, vec![0.0; n]);
    // SAFETY: live handle and buffers of the stated lengths.
    assert_eq!(
        unsafe { dsm_model_energy_gradient(m, x.as_ptr(), n, &mut e, g.as_mut_ptr(), n) },
        0
    );
    assert!((e - e_ref).abs() <= 1e-13 * e_ref, "{e} vs {e_ref}");
    assert!(max_rel(&g, &g_ref) <= 1e-13);

    let mut h_ref = vec![0.0; n * n];
    reference.hessian_dense(&x, &mut h_ref).unwrap();
    let mut h = vec![0.0; n * n];
    for method in [0, 1] {
        // SAFETY: as above.
        let st = unsafe { dsm_model_hessian(m, method, x.as_ptr(), n, h.as_mut_ptr(), n * n) };
        assert_eq!(st, 0);
        assert!(
            max_rel(&h, &h_ref) <= 1e-12,
            "method {method}: {}",
            max_rel(&h, &h_ref)
        );
    }

    // Sparse pattern and values against the reference's dense Hessian.
    let mut nnz = 0;
    // SAFETY: as above.
    assert_eq!(unsafe { dsm_model_sparse_nnz(m, &mut nnz) }, 0);
    let (mut cp, mut ri, mut val) = (vec![0i64; n + 1], vec![0i64; nnz], vec![0.0; nnz]);
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            dsm_model_sparse_pattern(m, 0, cp.as_mut_ptr(), n + 1, ri.as_mut_ptr(), nnz),
            0
        );
        assert_eq!(
            dsm_model_sparse_values(m, 0, x.as_ptr(), n, val.as_mut_ptr(), nnz),
            0
        );
    }
    let mut dense = vec![0.0; n * n];
    for c in 0..n {
        for k in cp[c] as usize..cp[c + 1] as usize {
            dense[ri[k] as usize + n * c] = val[k];
        }
    }
    assert!(max_rel(&dense, &h_ref) <= 1e-12);
    // SAFETY: `m` came from dsm_model_new_legacy and is freed once.
    unsafe { dsm_model_free(m) };
}

#[test]
fn one_handle_many_threads_and_a_global_reinit_under_load() {
    let mesh_a = cylinder(8, 5, 1.0, 1.5);
    let mesh_b = cylinder(12, 4, 1.2, 1.0);
    let (a, b) = (
        legacy_arrays(&mesh_a, 1.0, 0.2),
        legacy_arrays(&mesh_b, 2.0, 0.5),
    );
    let (xa, xb) = (perturbed(&mesh_a, 0.02), perturbed(&mesh_b, 0.02));
    let (na, nb) = (xa.len(), xb.len());
    assert_ne!(na, nb);

    // Serial reference values of both meshes (handle API).
    let (ha, hb) = (new_handle(&a), new_handle(&b));
    let eval = |h: *const DsmModel, x: &[f64]| {
        let mut g = vec![0.0; x.len()];
        let mut e = 0.0;
        // SAFETY: live handle, buffers of the stated lengths.
        let st = unsafe {
            dsm_model_energy_gradient(h, x.as_ptr(), x.len(), &mut e, g.as_mut_ptr(), g.len())
        };
        assert_eq!(st, 0);
        (e, g)
    };
    let (ref_a, ref_b) = (eval(ha, &xa), eval(hb, &xb));

    // Many threads on one handle: bitwise the serial result.
    let ha_addr = ha as usize;
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| {
                for _ in 0..50 {
                    assert_eq!(eval(ha_addr as *const DsmModel, &xa), ref_a);
                }
            });
        }
    });

    // The legacy global: one thread re-initialises A/B repeatedly while others call
    // compev with A's and B's coordinates. Each call either succeeds with exactly the
    // matching mesh's values or fails cleanly with ShapeMismatch (the other mesh is in).
    let compev = |x: &[f64]| {
        let mut v = vec![f64::NAN; x.len()];
        let mut e = f64::NAN;
        // SAFETY: buffers of the stated lengths.
        let st = unsafe { dsm_legacy_compev(x.as_ptr(), x.len(), &mut e, v.as_mut_ptr(), v.len()) };
        (st, e, v)
    };
    assert_eq!(legacy_init(&b), 0);
    assert_eq!(compev(&xb).0, 0, "B is in: B's coordinates work");
    assert_eq!(legacy_init(&a), 0);
    let mut counts = [0usize; 2];
    let mut inits = 0usize;
    let done = AtomicBool::new(false);
    let started = &AtomicUsize::new(0);
    std::thread::scope(|s| {
        let writer = s.spawn(|| {
            let mut k = 0usize;
            while !done.load(Ordering::Relaxed) {
                assert_eq!(legacy_init(if k.is_multiple_of(2) { &b } else { &a }), 0);
                k += 1;
                started.store(k, Ordering::Relaxed);
            }
            k
        });
        let readers: Vec<_> = [(&xa, &ref_a), (&xb, &ref_b)]
            .into_iter()
            .map(|(x, r)| {
                s.spawn(move || {
                    let mut ok = 0;
                    // Run while the writer does its first 200 re-inits.
                    while started.load(Ordering::Relaxed) == 0 {
                        std::hint::spin_loop();
                    }
                    let mut calls = 0;
                    while started.load(Ordering::Relaxed) < 200 || calls < 100 {
                        calls += 1;
                        std::thread::yield_now();
                        let (st, e, v) = compev(x);
                        if st == 0 {
                            assert_eq!((e, v), r.clone());
                            ok += 1;
                        } else {
                            assert_eq!(st, Status::ShapeMismatch.code());
                            assert!(
                                e.is_nan() && v.iter().all(|v| v.is_nan()),
                                "outputs touched"
                            );
                        }
                    }
                    ok
                })
            })
            .collect();
        for (k, r) in readers.into_iter().enumerate() {
            counts[k] = r.join().unwrap();
        }
        done.store(true, Ordering::Relaxed);
        inits = writer.join().unwrap();
    });
    println!(
        "{inits} re-inits while compev ran: {} calls succeeded on A, {} on B",
        counts[0], counts[1]
    );
    assert!(counts[0] + counts[1] > 0);
    assert_eq!(legacy_init(&a), 0);
    // A is in: A's coordinates work, B's do not.
    assert_eq!(compev(&xa).0, 0);
    assert_eq!(compev(&xb).0, Status::ShapeMismatch.code());
    let mut ndof = 0;
    // SAFETY: local output.
    assert_eq!(unsafe { dsm_legacy_ndof(&mut ndof) }, 0);
    assert_eq!(ndof, na);
    assert_eq!(dsm_legacy_free(), 0);
    assert_eq!(compev(&xa).0, Status::NotInitialized.code());
    // SAFETY: handles from dsm_model_new_legacy, freed once.
    unsafe {
        dsm_model_free(ha);
        dsm_model_free(hb);
    }
    let _ = nb;
}

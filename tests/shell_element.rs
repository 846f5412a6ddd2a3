//! The C ABI's single-element kernels (`dsm_element_*`, issue 16) against the
//! assembled Koiter models of `dsm::shell`.
//!
//! Oracles: (1) the assembled model (`dsm::shell::shell_model`, whose terms
//! precompute rest data from the whole mesh) — the sum over elements of the
//! per-element calls, each given only its own nodes' rest coordinates, must
//! reproduce its energy and gradient to 1e-12 relative on a perturbed cap;
//! (2) central finite differences of each element call's own energy;
//! (3) the ABI rules (NULL, shapes, non-finite, degenerate rest, outputs
//! untouched on failure).

mod shell_common;

use dsm::mesh::spherical_cap;
use dsm::shell::stencil::stencils;
use dsm::shell::{shell_model, Bending, Koiter};
use dsm::topology::Topology;
use dsm::Status;
use dsm_capi::{
    dsm_element_averaged, dsm_element_hinge, dsm_element_membrane, dsm_element_quadfit,
};
use shell_common::perturb;

const E: f64 = 7.0;
const NU: f64 = 0.3;
const T: f64 = 0.05;

type Kernel = unsafe extern "C" fn(
    *const f64,
    usize,
    *const f64,
    usize,
    f64,
    f64,
    f64,
    *mut f64,
    *mut f64,
    usize,
) -> i32;
type Kernel6 = unsafe extern "C" fn(
    *const f64,
    usize,
    *const f64,
    usize,
    f64,
    f64,
    f64,
    f64,
    *mut f64,
    *mut f64,
    usize,
) -> i32;

fn gather(x: &[f64], nodes: &[usize]) -> Vec<f64> {
    nodes
        .iter()
        .flat_map(|&n| x[3 * n..3 * n + 3].to_vec())
        .collect()
}

/// One element call: energy and gradient (weight used by the 6-node kernels).
fn call(kind: usize, rest: &[f64], x: &[f64], weight: f64) -> (i32, f64, Vec<f64>) {
    let mut e = f64::NAN;
    let mut g = vec![f64::NAN; x.len()];
    let st = unsafe {
        match kind {
            0 | 1 => {
                let f: Kernel = if kind == 0 {
                    dsm_element_membrane
                } else {
                    dsm_element_hinge
                };
                f(
                    rest.as_ptr(),
                    rest.len(),
                    x.as_ptr(),
                    x.len(),
                    E,
                    NU,
                    T,
                    &mut e,
                    g.as_mut_ptr(),
                    g.len(),
                )
            }
            _ => {
                let f: Kernel6 = if kind == 2 {
                    dsm_element_averaged
                } else {
                    dsm_element_quadfit
                };
                f(
                    rest.as_ptr(),
                    rest.len(),
                    x.as_ptr(),
                    x.len(),
                    E,
                    NU,
                    T,
                    weight,
                    &mut e,
                    g.as_mut_ptr(),
                    g.len(),
                )
            }
        }
    };
    (st, e, g)
}

fn accumulate(kind: usize, rest: &[f64], x: &[f64], nodes: &[usize], w: f64, g: &mut [f64]) -> f64 {
    let (st, e, gl) = call(kind, &gather(rest, nodes), &gather(x, nodes), w);
    assert_eq!(st, 0, "{}", last_error_string());
    for (k, &n) in nodes.iter().enumerate() {
        for d in 0..3 {
            g[3 * n + d] += gl[3 * k + d];
        }
    }
    e
}

#[test]
fn element_sums_equal_the_shell_models_on_a_perturbed_cap() {
    let mesh = spherical_cap(6, 1.0, 0.6);
    let rest = mesh.coordinates();
    let x = perturb(&rest, 0.02, 16);
    let mat = Koiter::new(E, NU, T).unwrap();
    let topo = Topology::new(mesh.nnode(), &mesh.triangles).unwrap();
    let st = stencils(&rest, &mesh.triangles).unwrap();
    for (bending, kind) in [
        (Bending::Hinge, 1),
        (Bending::Averaged, 2),
        (Bending::QuadFit, 3),
    ] {
        let model = shell_model(&mesh, mat, bending).unwrap();
        let mut g_ref = vec![0.0; rest.len()];
        let e_ref = model.energy_gradient(&x, &mut g_ref).unwrap();
        let mut g = vec![0.0; rest.len()];
        let mut e = 0.0;
        for tri in &mesh.triangles {
            e += accumulate(0, &rest, &x, tri, 1.0, &mut g);
        }
        if kind == 1 {
            for h in &topo.hinges {
                e += accumulate(1, &rest, &x, h, 1.0, &mut g);
            }
        } else {
            for s in &st {
                e += accumulate(kind, &rest, &x, &s.nodes, s.weight, &mut g);
            }
        }
        let gmax = g_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let gerr = g
            .iter()
            .zip(&g_ref)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            (e - e_ref).abs() <= 1e-12 * e_ref.abs(),
            "{}: energy {e} vs model {e_ref}",
            bending.name()
        );
        assert!(
            gerr <= 1e-12 * gmax,
            "{}: gradient error {gerr} of {gmax}",
            bending.name()
        );
        assert!(e_ref > 0.0 && gmax > 0.0);
    }
}

#[test]
fn element_gradients_match_central_differences() {
    let mesh = spherical_cap(3, 1.0, 0.6);
    let rest = mesh.coordinates();
    let x = perturb(&rest, 0.05, 7);
    let topo = Topology::new(mesh.nnode(), &mesh.triangles).unwrap();
    let st = stencils(&rest, &mesh.triangles).unwrap();
    let cases: Vec<(usize, Vec<usize>, f64)> = vec![
        (0, mesh.triangles[5].to_vec(), 1.0),
        (1, topo.hinges[3].to_vec(), 1.0),
        (2, st[2].nodes.to_vec(), st[2].weight),
        (3, st[2].nodes.to_vec(), st[2].weight),
    ];
    for (kind, nodes, w) in cases {
        let (r, xl) = (gather(&rest, &nodes), gather(&x, &nodes));
        let (s, _, g) = call(kind, &r, &xl, w);
        assert_eq!(s, 0);
        let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut best = f64::INFINITY;
        for k in 3..=6 {
            let h = 10f64.powi(-k);
            let mut worst = 0.0f64;
            for i in 0..xl.len() {
                let (mut xp, mut xm) = (xl.clone(), xl.clone());
                xp[i] += h;
                xm[i] -= h;
                let fd = (call(kind, &r, &xp, w).1 - call(kind, &r, &xm, w).1) / (2.0 * h);
                worst = worst.max((fd - g[i]).abs() / gmax);
            }
            best = best.min(worst);
        }
        assert!(best < 1e-7, "kind {kind}: finite-difference error {best}");
    }
}

#[test]
fn element_calls_follow_the_abi_rules() {
    let mesh = spherical_cap(2, 1.0, 0.6);
    let rest = mesh.coordinates();
    let tri = gather(&rest, &mesh.triangles[0]);
    // energy only: NULL gradient with length 0
    let mut e = -1.0;
    let st = unsafe {
        dsm_element_membrane(
            tri.as_ptr(),
            9,
            tri.as_ptr(),
            9,
            E,
            NU,
            T,
            &mut e,
            std::ptr::null_mut(),
            0,
        )
    };
    assert_eq!((st, e), (0, 0.0), "rest state has zero energy");
    // NULL x, wrong lengths, NaN, degenerate rest, bad material, bad weight
    let mut g = [42.0; 9];
    let mut e = 42.0;
    let st = unsafe {
        dsm_element_membrane(
            tri.as_ptr(),
            9,
            std::ptr::null(),
            9,
            E,
            NU,
            T,
            &mut e,
            g.as_mut_ptr(),
            9,
        )
    };
    assert_eq!(st, Status::NullPointer.code());
    let st = unsafe {
        dsm_element_membrane(
            tri.as_ptr(),
            9,
            tri.as_ptr(),
            12,
            E,
            NU,
            T,
            &mut e,
            g.as_mut_ptr(),
            9,
        )
    };
    assert_eq!(st, Status::ShapeMismatch.code());
    let st = unsafe {
        dsm_element_membrane(
            tri.as_ptr(),
            9,
            tri.as_ptr(),
            9,
            E,
            NU,
            T,
            &mut e,
            g.as_mut_ptr(),
            4,
        )
    };
    assert_eq!(st, Status::ShapeMismatch.code());
    let mut bad = tri.clone();
    bad[4] = f64::NAN;
    assert_eq!(call(0, &tri, &bad, 1.0).0, Status::NonFinite.code());
    let flat = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0];
    assert_eq!(call(0, &flat, &flat, 1.0).0, Status::InvalidArgument.code());
    let msg = last_error_string();
    assert!(msg.contains("zero rest area"), "{msg}");
    let st = unsafe {
        dsm_element_membrane(
            tri.as_ptr(),
            9,
            tri.as_ptr(),
            9,
            E,
            0.7,
            T,
            &mut e,
            g.as_mut_ptr(),
            9,
        )
    };
    assert_eq!(st, Status::InvalidArgument.code());
    let s = &stencils(&rest, &mesh.triangles).unwrap()[0];
    let r6 = gather(&rest, &s.nodes);
    assert_eq!(call(2, &r6, &r6, 0.0).0, Status::InvalidArgument.code());
    assert_eq!(
        call(3, &r6, &r6, f64::INFINITY).0,
        Status::InvalidArgument.code()
    );
    assert_eq!((e, g), (42.0, [42.0; 9]), "outputs untouched on failure");
    // the rest state of every kind has zero energy and zero gradient
    let topo = Topology::new(mesh.nnode(), &mesh.triangles).unwrap();
    let h = gather(&rest, &topo.hinges[0]);
    for (kind, r, w) in [(1, &h, 1.0), (2, &r6, s.weight), (3, &r6, s.weight)] {
        let (st, e, g) = call(kind, r, r, w);
        assert_eq!(st, 0);
        assert!(
            e.abs() < 1e-15 && g.iter().all(|v| v.abs() < 1e-12),
            "kind {kind}: {e} {g:?}"
        );
    }
}

/// This thread's last C-ABI error message, through the public `dsm_last_error_message`.
fn last_error_string() -> String {
    let mut buf = vec![0u8; 4096];
    // SAFETY: `buf` is writable for its length.
    let n = unsafe { dsm_capi::dsm_last_error_message(buf.as_mut_ptr().cast(), buf.len()) };
    String::from_utf8_lossy(&buf[..n.min(buf.len() - 1)]).into_owned()
}

/// Item 16 of issue 23: a rest stencil whose neighbour triangle has zero area
/// (o0 on the line through c1 and c2: the midpoint of that edge, or c1 itself)
/// is a degenerate rest element, refused as the header says (DSM_INVALID_ARGUMENT)
/// by both 6-node kinds with one message, through the C ABI and the Rust API,
/// with the outputs untouched. Oracle: the geometry (the neighbour (c1, c2, o0)
/// has zero area by construction), not a run of the code.
#[test]
fn degenerate_neighbour_triangle_is_refused_by_both_six_node_kinds() {
    use dsm::shell::element::{energy_gradient, ElementKind};
    let mesh = spherical_cap(2, 1.0, 0.6);
    let rest = mesh.coordinates();
    let s = &stencils(&rest, &mesh.triangles).unwrap()[0];
    let r6 = gather(&rest, &s.nodes);
    let expected = "degenerate rest stencil: the neighbour triangle (c1, c2, o0) across edge 0 \
                    has zero rest area";
    for o0 in [
        // the midpoint of c1 c2, and c1 itself
        std::array::from_fn::<f64, 3, _>(|d| 0.5 * (r6[3 + d] + r6[6 + d])),
        std::array::from_fn::<f64, 3, _>(|d| r6[3 + d]),
    ] {
        let mut bad = r6.clone();
        bad[9..12].copy_from_slice(&o0);
        let mat = Koiter::new(E, NU, T).unwrap();
        for (code, kind) in [(2, ElementKind::Averaged), (3, ElementKind::QuadFit)] {
            let (st, e, g) = call(code, &bad, &r6, s.weight);
            let msg = last_error_string();
            assert_eq!(st, Status::InvalidArgument.code(), "{kind:?}: {msg}");
            assert!(msg.contains(expected), "{kind:?}: {msg}");
            assert!(
                e.is_nan() && g.iter().all(|v| v.is_nan()),
                "outputs untouched"
            );
            let mut g = [7.0; 18];
            let err = energy_gradient(kind, &bad, &r6, mat, s.weight, &mut g).unwrap_err();
            assert_eq!(err.status, Status::InvalidArgument, "{kind:?}: {err}");
            assert!(err.to_string().contains(expected), "{kind:?}: {err}");
            assert_eq!(g, [7.0; 18], "gradient untouched");
        }
    }
}

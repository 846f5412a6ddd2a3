//! Bounded fuzzing of the readers (proptest, fixed case counts): whatever the
//! input, they return `Ok` or `Err` — never panic or hang — and what they
//! accept is internally consistent. Inputs: token soups of each format's
//! vocabulary, random edits of the fixtures, and arbitrary characters.
//! Regression cases found this way live in `tests/data/fuzz/` and are replayed
//! by `regression_cases_do_not_panic`.
//!
//! The C ABI's size and shape arguments are fuzzed the same way (issue 15):
//! every array pointer is NULL, so a call that looks at caller memory before
//! it has checked the sizes answers `DSM_NULL_POINTER` where a size error is
//! due — the property is that inconsistent sizes always give a size status,
//! consistent ones `DSM_NULL_POINTER` (or success when nothing is to be read),
//! and nothing panics (`DSM_INTERNAL`) or crashes.

use dsm::io::abaqus::{parse_inp, InpOptions};
use dsm::io::{lammps, legacy_text, vtk};
use dsm::topology::{build_legacy, BuildOptions};
use proptest::prelude::*;

const INP_TOKENS: &[&str] = &[
    "*Node",
    "*NODE, nset=N",
    "*Element, type=S3",
    "*element, TYPE=s3r, elset=E",
    "*Element, type=S4",
    "*Nset, nset=A",
    "*Nset, nset=A, generate",
    "*Elset, elset=E, generate",
    "*Heading",
    "*Foo",
    "**",
    "*",
    "\n",
    "\n",
    "\n",
    ",",
    ", ",
    " ",
    "1",
    "2",
    "3",
    "4",
    "0",
    "-1",
    "99999999999999999999",
    "1.5",
    "1e400",
    "nan",
    "inf",
    "1.D0",
    "A",
    "e",
    "...",
    "=",
    "\"",
];

const DATA_TOKENS: &[&str] = &[
    "LAMMPS\n",
    "\n",
    "\n",
    " ",
    "atoms",
    "bonds",
    "dihedrals",
    "bond types",
    "dihedral types",
    "atom types",
    "xlo xhi",
    "Masses",
    "Atoms # molecular",
    "Atoms # full",
    "Bonds",
    "Dihedrals",
    "Bond Coeffs # harmonic",
    "Dihedral Coeffs # fourier",
    "Angles",
    "#",
    "S =",
    "B =",
    "phi0 =",
    "1",
    "2",
    "3",
    "4",
    "0",
    "-1",
    "0.5",
    "1e300",
    "nan",
    "4294967297",
];

const TEXT_TOKENS: &[&str] = &[
    "# dsm legacy model 1\n",
    "\n",
    "\n",
    " ",
    "nnode",
    "coordinates",
    "bond_types",
    "dihedral_types",
    "bonds",
    "dihedrals",
    "triangles",
    "nset",
    "L",
    "#",
    "1",
    "2",
    "3",
    "4",
    "0",
    "-1",
    "0.5",
    "1e999",
    "100000001",
];

fn soup(tokens: &'static [&'static str], max: usize) -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(tokens), 0..max).prop_map(|v| v.concat())
}

/// Random line-level and byte-level edits of `base`.
fn mutated(base: String) -> impl Strategy<Value = String> {
    let n = base.len().max(1);
    prop::collection::vec((0..n, 0..n, 0u8..4, any::<char>()), 1..6).prop_map(move |edits| {
        let mut s: Vec<char> = base.chars().collect();
        for (a, b, kind, c) in edits {
            let len = s.len().max(1);
            let (a, b) = (a % len, b % len);
            let (lo, hi) = (a.min(b), a.max(b));
            match kind {
                0 if !s.is_empty() => {
                    s.drain(lo..hi.min(s.len()));
                }
                1 => s.insert(lo.min(s.len()), c),
                2 => {
                    let piece: Vec<char> = s[lo..hi.min(s.len())].to_vec();
                    let at = hi.min(s.len());
                    s.splice(at..at, piece);
                }
                _ => {
                    if lo < s.len() {
                        s[lo] = c;
                    }
                }
            }
        }
        s.into_iter().collect()
    })
}

fn fixture(name: &str) -> String {
    std::fs::read_to_string(format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn check_inp(text: &str) {
    for allow in [false, true] {
        if let Ok(m) = parse_inp(
            text,
            InpOptions {
                allow_unknown_keywords: allow,
            },
        ) {
            let n = m.points.len();
            assert!(m.triangles.iter().flatten().all(|&v| v < n));
            assert!(m.nsets.values().flatten().all(|&v| v < n));
            assert!(m.elsets.values().flatten().all(|&v| v < m.triangles.len()));
            let _ = build_legacy(&m.points, &m.triangles, 1.0, 1.0, &BuildOptions::default());
        }
    }
}

fn check_data(text: &str) {
    if let Ok(m) = lammps::from_data_str(text) {
        assert!(m.to_model().is_ok());
        let again = lammps::from_data_str(&lammps::to_data_string(&m)).unwrap();
        assert_eq!(again.arrays.blist, m.arrays.blist);
    }
}

fn check_text(text: &str) {
    if let Ok(m) = legacy_text::from_str(text) {
        assert!(m.to_model().is_ok());
        assert_eq!(
            legacy_text::from_str(&legacy_text::to_string(&m)).unwrap(),
            m
        );
    }
}

fn check_vtu(text: &str) {
    if let Ok(v) = vtk::read_vtu(text) {
        assert!(v.triangles.iter().flatten().all(|&i| i < v.points.len()));
    }
}

/// Cases per property: 400 by default (the suite stays fast); set
/// `DSM_FUZZ_CASES` for a longer campaign by hand.
fn fuzz_cases() -> u32 {
    std::env::var("DSM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400)
}

fn sample_model() -> dsm::topology::LegacyModel {
    let mesh = dsm::mesh::rectangle_equilateral(2, 2, 1.0);
    build_legacy(
        &mesh.points,
        &mesh.triangles,
        1.0,
        0.1,
        &BuildOptions::default(),
    )
    .unwrap()
}

/// Sizes as a hostile caller picks them: small values, the ones that are
/// right, and the extremes where products overflow.
fn size() -> impl Strategy<Value = usize> {
    prop_oneof![
        0usize..8,
        Just(12),
        Just(13),
        Just(144),
        Just(usize::MAX),
        Just(usize::MAX / 3 + 1),
        Just(1usize << 40),
        any::<usize>(),
    ]
}

fn nnode() -> impl Strategy<Value = i64> {
    prop_oneof![
        -2i64..6,
        Just(dsm::network::MAX_NNODE),
        Just(dsm::network::MAX_NNODE + 1),
        Just(6_148_914_691_236_517_206),
        Just(i64::MAX),
        any::<i64>(),
    ]
}

/// The independent statement of what sizes `init` accepts (dsm.h): nnode in
/// 1..=715827882, 3 and 5 columns, row counts whose arrays can exist, one
/// S/r0_ and one B/phi0_ entry per type.
fn init_sizes_ok(sz: &[usize; 8], nnode: i64) -> bool {
    let [br, bc, dr, dc, ns, nr0, nb, nphi0] = *sz;
    (1..=715_827_882).contains(&nnode)
        && bc == 3
        && dc == 5
        && br
            .checked_mul(3 * 4)
            .is_some_and(|b| b <= isize::MAX as usize)
        && dr
            .checked_mul(5 * 4)
            .is_some_and(|b| b <= isize::MAX as usize)
        && ns == nr0
        && nb == nphi0
        && ns <= isize::MAX as usize / 8
        && nb <= isize::MAX as usize / 8
}

/// Status of a call that reads only after its size checks: a size status when
/// `sizes_ok` is false, else NULL_POINTER when something is to be read, else OK.
fn expect_status(st: i32, sizes_ok: bool, reads: bool, what: &str) -> Result<(), TestCaseError> {
    use dsm::Status::{Internal, InvalidArgument, NullPointer, ShapeMismatch};
    let msg = {
        let mut b = vec![0u8; 512];
        // SAFETY: b holds 512 writable bytes.
        let n = unsafe { dsm_capi::dsm_last_error_message(b.as_mut_ptr().cast(), b.len()) };
        String::from_utf8_lossy(&b[..n.min(511)]).into_owned()
    };
    prop_assert_ne!(st, Internal.code(), "{}: {}", what, msg);
    if !sizes_ok {
        prop_assert!(
            st == ShapeMismatch.code() || st == InvalidArgument.code(),
            "{}: status {} for bad sizes: {}",
            what,
            st,
            msg
        );
    } else if reads {
        prop_assert_eq!(st, NullPointer.code(), "{}: {}", what, msg);
    } else {
        prop_assert_eq!(st, dsm::Status::Ok.code(), "{}: {}", what, msg);
    }
    Ok(())
}

/// A valid 4-node model (ndof 12, 2 triangles) for the evaluation-call property.
fn small_model() -> *mut dsm_capi::DsmModel {
    let bl = [1, 2, 3, 2, 4, 2, 3, 1, 4, 3, 1, 1, 1, 1, 1];
    let dl = [1, 2, 3, 4, 1];
    let mut m = std::ptr::null_mut();
    // SAFETY: every array is valid for its stated length; m is writable.
    let st = unsafe {
        dsm_capi::dsm_model_new_legacy(
            bl.as_ptr(),
            5,
            3,
            dl.as_ptr(),
            1,
            5,
            [2.0].as_ptr(),
            1,
            [1.0].as_ptr(),
            1,
            [0.5].as_ptr(),
            1,
            [0.0].as_ptr(),
            1,
            4,
            &mut m,
        )
    };
    assert_eq!(st, 0);
    m
}

proptest! {
    #![proptest_config(ProptestConfig { cases: fuzz_cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn c_init_size_arguments(sz in prop::array::uniform8(size()), n in nnode()) {
        use dsm_capi::{dsm_legacy_init, dsm_model_free, dsm_model_new_legacy};
        let ok = init_sizes_ok(&sz, n);
        let [br, bc, dr, dc, ns, nr0, nb, nphi0] = sz;
        // (evaluated only when the sizes are consistent, so it cannot overflow)
        let reads = ok && br * bc + dr * dc + ns + nr0 + nb + nphi0 > 0;
        let null_i = std::ptr::null::<i32>();
        let null_f = std::ptr::null::<f64>();
        let mut m = std::ptr::null_mut();
        // SAFETY: NULL pointers are never dereferenced (rejected or zero-length).
        let st = unsafe {
            dsm_model_new_legacy(null_i, br, bc, null_i, dr, dc, null_f, ns, null_f, nr0, null_f, nb,
                                 null_f, nphi0, n, &mut m)
        };
        expect_status(st, ok, reads, "dsm_model_new_legacy")?;
        // SAFETY: m is NULL or the handle just made.
        unsafe { dsm_model_free(m) };
        // SAFETY: as above.
        let st = unsafe {
            dsm_legacy_init(null_i, br, bc, null_i, dr, dc, null_f, ns, null_f, nr0, null_f, nb,
                            null_f, nphi0, n)
        };
        expect_status(st, ok, reads, "dsm_legacy_init")?;
    }

    #[test]
    fn c_evaluation_size_arguments(n in prop::array::uniform4(size()), method in 0i32..2) {
        use dsm_capi::*;
        let m = small_model();
        let (nx, ny, nz, nw) = (n[0], n[1], n[2], n[3]);
        let xl = |k: usize| k == 12;
        let nf = std::ptr::null::<f64>();
        let nm = std::ptr::null_mut::<f64>();
        let ni = std::ptr::null_mut::<i64>();
        let mut e = 0.0;
        let mut c = 0usize;
        // SAFETY (every call): m is a live handle; array pointers are NULL and
        // never dereferenced; e, c are writable.
        unsafe {
            expect_status(dsm_model_energy(m, nf, nx, &mut e), xl(nx), true, "energy")?;
            expect_status(dsm_model_energy_gradient(m, nf, nx, &mut e, nm, ny), xl(nx) && xl(ny), true, "energy_gradient")?;
            expect_status(dsm_model_hessian(m, method, nf, nx, nm, ny), xl(nx) && ny == 144, true, "hessian")?;
            expect_status(dsm_model_hessian_fd(m, nf, nx, 1e-5, nm, ny), xl(nx) && ny == 144, true, "hessian_fd")?;
            expect_status(dsm_model_hvp(m, method, nf, nx, nf, ny, nm, nz), xl(nx) && xl(ny) && xl(nz), true, "hvp")?;
            expect_status(dsm_model_degenerate_count(m, nf, nx, &mut c), xl(nx), true, "degenerate_count")?;
            let mut nnz = 0usize;
            prop_assert_eq!(dsm_model_sparse_nnz(m, &mut nnz), 0);
            expect_status(dsm_model_sparse_pattern(m, 1, ni, ny, ni, nz), ny == 13 && nz == nnz, true, "sparse_pattern")?;
            expect_status(dsm_model_sparse_values(m, method, nf, nx, nm, nw), xl(nx) && nw == nnz, true, "sparse_values")?;
            dsm_model_free(m);
        }
    }

    #[test]
    fn c_topology_and_path_size_arguments(n in prop::array::uniform4(size())) {
        use dsm_capi::*;
        let (ntri, nx, nimages, ndof) = (n[0], n[1], n[2], n[3]);
        let mut out = [0usize; 4];
        let [a, b, c, d] = out.each_mut().map(|r| r as *mut usize);
        // SAFETY: tri and x are NULL (never dereferenced); the size pointers are writable.
        let st = unsafe {
            dsm_build_topology_sizes(std::ptr::null(), ntri, std::ptr::null(), nx, -1.0, -1.0, 0, a, b, c, d)
        };
        let fits = |n: usize, bytes: usize| n.checked_mul(bytes).is_some_and(|b| b <= isize::MAX as usize);
        let shapes = ntri % 3 == 0 && nx % 3 == 0 && fits(ntri, 4) && fits(nx, 8);
        // with both empty the mesh has no triangles: a valid, empty topology
        expect_status(st, shapes, ntri + nx > 0, "build_topology_sizes")?;

        let m = small_model();
        let x = [0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0.1];
        let mut p = std::ptr::null_mut();
        let mut r = std::mem::MaybeUninit::<DsmPathResult>::uninit();
        // SAFETY: m is live, x holds 12 doubles, p is writable; the band
        // pointers are NULL and never dereferenced.
        unsafe {
            prop_assert_eq!(dsm_problem_new(m, x.as_ptr(), 12, &mut p), 0);
            let st = dsm_neb(p, std::ptr::null(), std::ptr::null(), nimages, ndof,
                             std::ptr::null_mut(), std::ptr::null_mut(), r.as_mut_ptr());
            let band_fits = nimages.checked_mul(12 * 8).is_some_and(|b| b <= isize::MAX as usize);
            expect_status(st, nimages >= 3 && ndof == 12 && band_fits, true, "neb")?;
            let mut neg = 0usize;
            let st = dsm_saddle_check(p, std::ptr::null(), ndof, &mut neg, std::ptr::null_mut(), nimages);
            expect_status(st, ndof == 12 && nimages <= 6, true, "saddle_check")?;
            dsm_problem_free(p);
            dsm_capi::dsm_model_free(m);
        }
    }

    #[test]
    fn inp_token_soup(s in soup(INP_TOKENS, 80)) { check_inp(&s); }

    #[test]
    fn inp_mutations(s in mutated(fixture("plate.inp"))) { check_inp(&s); }

    #[test]
    fn data_token_soup(s in soup(DATA_TOKENS, 80)) { check_data(&s); }

    #[test]
    fn data_mutations(s in mutated(lammps::to_data_string(&sample_model()))) { check_data(&s); }

    #[test]
    fn text_token_soup(s in soup(TEXT_TOKENS, 80)) { check_text(&s); }

    #[test]
    fn text_mutations(s in mutated(legacy_text::to_string(&sample_model()))) { check_text(&s); }

    #[test]
    fn vtu_mutations(s in mutated(vtk::VtuWriter::new(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]]).cell_scalar("e", &[1.0]).to_xml().unwrap())) {
        check_vtu(&s);
    }

    #[test]
    fn arbitrary_characters(v in prop::collection::vec(any::<char>(), 0..200)) {
        let s: String = v.into_iter().collect();
        check_inp(&s);
        check_data(&s);
        check_text(&s);
        check_vtu(&s);
    }
}

#[test]
fn regression_cases_do_not_panic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
        match path.extension().and_then(|e| e.to_str()) {
            Some("inp") => check_inp(&text),
            Some("data") => check_data(&text),
            Some("txt") => check_text(&text),
            Some("vtu") => check_vtu(&text),
            _ => continue,
        }
        n += 1;
    }
    assert!(n > 0, "no regression cases in {}", dir.display());
}

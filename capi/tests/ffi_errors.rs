//! The two paths of the C ABI to one model, side by side: the global model of
//! the Fortran `init` (`dsm_legacy_*`) and a handle (`dsm_model_*`) built from
//! the same arrays. For each representative bad input (wrong length, NULL,
//! NaN / Inf, out-of-range index or base, a call before `init`) both paths must
//! return the pinned status and the pinned message, so they agree, and must
//! leave their outputs untouched.

use std::ptr;
use std::sync::Mutex;

use dsm::Status;
use dsm_capi::*;

/// The legacy global is one per process: tests that touch it take this lock.
static GLOBAL: Mutex<()> = Mutex::new(());

const NNODE: usize = 4;
const NDOF: usize = 3 * NNODE;
const SENTINEL: f64 = -7.25;

/// A square of two triangles folded along its diagonal 2-3: five bonds and one
/// dihedral, 1-based and column-major as `init` takes them.
struct Arrays {
    blist: Vec<i32>,
    dlist: Vec<i32>,
    s: Vec<f64>,
    r0: Vec<f64>,
    b: Vec<f64>,
    phi0: Vec<f64>,
}

/// Bonds (rows of `blist`).
const NB: usize = 5;

fn arrays() -> Arrays {
    let bonds = [(1, 2), (2, 3), (3, 1), (2, 4), (4, 3)];
    let mut blist = vec![0; 3 * NB];
    for (r, &(i, j)) in bonds.iter().enumerate() {
        blist[r] = i;
        blist[r + NB] = j;
        blist[r + 2 * NB] = 1;
    }
    Arrays {
        blist,
        dlist: vec![1, 2, 3, 4, 1],
        s: vec![1.0],
        r0: vec![1.0],
        b: vec![0.5],
        phi0: vec![0.0],
    }
}

fn coordinates() -> Vec<f64> {
    vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.1]
}

/// Calls `$f` with the `init` arrays of `$a` (row and column counts, the
/// parameter arrays and `nnode`), then the `$extra` arguments.
macro_rules! with_arrays {
    ($f:ident, $a:expr $(, $extra:expr)*) => {{
        let a: &Arrays = $a;
        $f(
            a.blist.as_ptr(),
            a.blist.len() / 3,
            3,
            a.dlist.as_ptr(),
            a.dlist.len() / 5,
            5,
            a.s.as_ptr(),
            a.s.len(),
            a.r0.as_ptr(),
            a.r0.len(),
            a.b.as_ptr(),
            a.b.len(),
            a.phi0.as_ptr(),
            a.phi0.len(),
            NNODE as i64
            $(, $extra)*
        )
    }};
}

fn init(a: &Arrays) -> i32 {
    // SAFETY: every array is a live Vec of the stated length.
    unsafe { with_arrays!(dsm_legacy_init, a) }
}

fn new_model(a: &Arrays, out: &mut *mut DsmModel) -> i32 {
    // SAFETY: every array is a live Vec of the stated length; `out` a local.
    unsafe { with_arrays!(dsm_model_new_legacy, a, out) }
}

fn last_error() -> String {
    let mut buf = vec![0u8; 512];
    // SAFETY: `buf` holds `buf.len()` writable bytes.
    let n = unsafe { dsm_last_error_message(buf.as_mut_ptr().cast(), buf.len()) };
    buf.truncate(n);
    String::from_utf8(buf).unwrap()
}

/// A call's status and the thread's last-error text right after it.
fn outcome(status: i32) -> (i32, String) {
    (status, last_error())
}

/// Runs the global and the handle form of one call and checks that both
/// give `status` and exactly `message`.
fn expect_both(
    what: &str,
    global: impl FnOnce() -> i32,
    handle: impl FnOnce() -> i32,
    status: Status,
    message: &str,
) {
    let want = (status.code(), message.to_string());
    assert_eq!(
        outcome(global()),
        want,
        "{what}: the global (dsm_legacy_*) path"
    );
    assert_eq!(
        outcome(handle()),
        want,
        "{what}: the handle (dsm_model_*) path"
    );
}

/// A call on one path, for the tables of cases below.
type Call = Box<dyn Fn() -> i32>;

/// Every output buffer of the calls below, filled with a sentinel.
struct Outputs {
    e: f64,
    g: Vec<f64>,
    h: Vec<f64>,
    values: Vec<f64>,
    out: Vec<f64>,
    col_ptr: Vec<i64>,
    row_idx: Vec<i64>,
    count: usize,
    x_out: Vec<f64>,
    res: DsmMinResult,
}

impl Outputs {
    fn new(nnz: usize) -> Self {
        Self {
            e: SENTINEL,
            g: vec![SENTINEL; NDOF],
            h: vec![SENTINEL; NDOF * NDOF],
            values: vec![SENTINEL; nnz],
            out: vec![SENTINEL; NDOF],
            col_ptr: vec![-7; NDOF + 1],
            row_idx: vec![-7; nnz],
            count: 7,
            x_out: vec![SENTINEL; NDOF],
            res: result_sentinel(),
        }
    }

    fn assert_untouched(&self, what: &str) {
        let f = |v: &[f64]| v.iter().all(|&a| a == SENTINEL);
        let i = |v: &[i64]| v.iter().all(|&a| a == -7);
        assert!(
            self.e == SENTINEL
                && f(&self.g)
                && f(&self.h)
                && f(&self.values)
                && f(&self.out)
                && i(&self.col_ptr)
                && i(&self.row_idx)
                && self.count == 7
                && f(&self.x_out)
                && self.res == result_sentinel(),
            "{what}: an output was written on failure"
        );
    }
}

fn result_sentinel() -> DsmMinResult {
    DsmMinResult {
        energy: SENTINEL,
        grad_max: SENTINEL,
        grad_norm: SENTINEL,
        iterations: 7,
        evaluations: 7,
        reason: 7,
        converged: 7,
    }
}

/// The text of a call on the global model before `init` (and after `free`).
const NO_MODEL: &str = "no model: call init (C: dsm_legacy_init) first";

/// Before `init` every global call is `DSM_NOT_INITIALIZED`; the handle twin
/// on a NULL handle is `DSM_NULL_POINTER` ("model is NULL"). Nothing is written.
#[test]
fn calls_without_a_model() {
    let _g = GLOBAL.lock().unwrap_or_else(|p| p.into_inner());
    let x = coordinates();
    let mut o = Outputs::new(4);
    let m: *const DsmModel = ptr::null();
    let mut nd = 7usize;
    let mut nnz = 7usize;
    let mut threads = 7usize;
    // SAFETY: every array is a live Vec of its stated length; scalars are locals.
    unsafe {
        assert_eq!(dsm_legacy_free(), 0);
        let calls: Vec<(&str, i32, i32)> = vec![
            ("ndof", dsm_legacy_ndof(&mut nd), dsm_model_ndof(m, &mut nd)),
            (
                "energy",
                dsm_legacy_compe(x.as_ptr(), NDOF, &mut o.e),
                dsm_model_energy(m, x.as_ptr(), NDOF, &mut o.e),
            ),
            (
                "gradient",
                dsm_legacy_compev(x.as_ptr(), NDOF, &mut o.e, o.g.as_mut_ptr(), NDOF),
                dsm_model_energy_gradient(m, x.as_ptr(), NDOF, &mut o.e, o.g.as_mut_ptr(), NDOF),
            ),
            (
                "hessian",
                dsm_legacy_comph(x.as_ptr(), NDOF, o.h.as_mut_ptr(), NDOF * NDOF),
                dsm_model_hessian(m, 0, x.as_ptr(), NDOF, o.h.as_mut_ptr(), NDOF * NDOF),
            ),
            (
                "hessian_fd",
                dsm_legacy_comphdiff(x.as_ptr(), NDOF, o.h.as_mut_ptr(), NDOF * NDOF),
                dsm_model_hessian_fd(m, x.as_ptr(), NDOF, 1e-5, o.h.as_mut_ptr(), NDOF * NDOF),
            ),
            (
                "sparse_nnz",
                dsm_legacy_sparse_nnz(&mut nnz),
                dsm_model_sparse_nnz(m, &mut nnz),
            ),
            (
                "sparse_pattern",
                dsm_legacy_sparse_pattern(
                    1,
                    o.col_ptr.as_mut_ptr(),
                    NDOF + 1,
                    o.row_idx.as_mut_ptr(),
                    4,
                ),
                dsm_model_sparse_pattern(
                    m,
                    1,
                    o.col_ptr.as_mut_ptr(),
                    NDOF + 1,
                    o.row_idx.as_mut_ptr(),
                    4,
                ),
            ),
            (
                "sparse_values",
                dsm_legacy_sparse_values(x.as_ptr(), NDOF, o.values.as_mut_ptr(), 4),
                dsm_model_sparse_values(m, 0, x.as_ptr(), NDOF, o.values.as_mut_ptr(), 4),
            ),
            (
                "hvp",
                dsm_legacy_hvp(x.as_ptr(), NDOF, x.as_ptr(), NDOF, o.out.as_mut_ptr(), NDOF),
                dsm_model_hvp(
                    m,
                    0,
                    x.as_ptr(),
                    NDOF,
                    x.as_ptr(),
                    NDOF,
                    o.out.as_mut_ptr(),
                    NDOF,
                ),
            ),
            (
                "degenerate_count",
                dsm_legacy_degenerate_count(x.as_ptr(), NDOF, &mut o.count),
                dsm_model_degenerate_count(m, x.as_ptr(), NDOF, &mut o.count),
            ),
            (
                "minimize",
                dsm_legacy_minimize(
                    MIN_LBFGS,
                    ptr::null(),
                    x.as_ptr(),
                    NDOF,
                    o.x_out.as_mut_ptr(),
                    &mut o.res,
                ),
                dsm_model_minimize(
                    m,
                    MIN_LBFGS,
                    ptr::null(),
                    x.as_ptr(),
                    NDOF,
                    o.x_out.as_mut_ptr(),
                    &mut o.res,
                ),
            ),
        ];
        // the threads of the global model (no handle twin)
        assert_eq!(
            outcome(dsm_legacy_threads(&mut threads)),
            (4, NO_MODEL.into())
        );
        for (what, global, handle) in calls {
            assert_eq!(global, Status::NotInitialized.code(), "{what}: global");
            assert_eq!(handle, Status::NullPointer.code(), "{what}: handle");
        }
        // the texts, one call each (the message is that of the latest call)
        assert_eq!(outcome(dsm_legacy_ndof(&mut nd)), (4, NO_MODEL.into()));
        assert_eq!(
            outcome(dsm_model_ndof(m, &mut nd)),
            (5, "model is NULL".into())
        );
        let x_out = o.x_out.as_mut_ptr();
        let st = dsm_legacy_minimize(MIN_LBFGS, ptr::null(), x.as_ptr(), NDOF, x_out, &mut o.res);
        assert_eq!(outcome(st), (4, NO_MODEL.into()));
        let st = dsm_model_minimize(
            m,
            MIN_LBFGS,
            ptr::null(),
            x.as_ptr(),
            NDOF,
            x_out,
            &mut o.res,
        );
        assert_eq!(outcome(st), (5, "model is NULL".into()));
    }
    assert_eq!((nd, nnz, threads), (7, 7, 7));
    o.assert_untouched("before init");
}

/// A bad-`init` case: what is wrong, how to spoil the arrays, status, text.
type InitCase = (&'static str, fn(&mut Arrays), Status, &'static str);

/// A bad `init` array gives the same status and text on both constructors,
/// and a failed `init` keeps no model.
#[test]
fn bad_init_arrays_agree() {
    let _g = GLOBAL.lock().unwrap_or_else(|p| p.into_inner());
    assert_eq!(dsm_legacy_free(), 0);
    let cases: [InitCase; 4] = [
        (
            "node id out of range",
            |a| a.blist[NB + 1] = 9,
            Status::InvalidArgument,
            "blist(2,2) = 9 is outside 1..nnode = 4",
        ),
        (
            "type id out of range",
            |a| a.dlist[4] = 2,
            Status::InvalidArgument,
            "dlist(1,5) = 2 is not a type: size(B) = 1",
        ),
        (
            "non-finite parameter",
            |a| a.s[0] = f64::NAN,
            Status::NonFinite,
            "S(1) = NaN is not finite",
        ),
        (
            "parameter arrays of different lengths",
            |a| a.r0.push(1.0),
            Status::ShapeMismatch,
            "size(S) = 1 but size(r0_) = 2; they must match (one entry per type)",
        ),
    ];
    for (what, spoil, status, message) in cases {
        let mut a = arrays();
        spoil(&mut a);
        let mut m: *mut DsmModel = ptr::null_mut();
        expect_both(what, || init(&a), || new_model(&a, &mut m), status, message);
        assert!(m.is_null(), "{what}: *out set on failure");
        let mut nd = 7usize;
        // SAFETY: `nd` a local.
        let st = unsafe { dsm_legacy_ndof(&mut nd) };
        assert_eq!(
            outcome(st),
            (4, NO_MODEL.into()),
            "{what}: a model after a failed init"
        );
    }
}

/// After `init` and `dsm_model_new_legacy` on the same arrays: every shared
/// call, fed the same mistake, gives the same status and text on both paths.
#[test]
fn both_paths_give_the_same_status_and_text() {
    let _g = GLOBAL.lock().unwrap_or_else(|p| p.into_inner());
    let a = arrays();
    assert_eq!(init(&a), 0, "{}", last_error());
    let mut m: *mut DsmModel = ptr::null_mut();
    assert_eq!(new_model(&a, &mut m), 0, "{}", last_error());
    let m = m as *const DsmModel;
    let mut nnz = 0usize;
    // SAFETY: a live handle and a local.
    assert_eq!(unsafe { dsm_model_sparse_nnz(m, &mut nnz) }, 0);
    let x = coordinates();
    let mut nan = x.clone();
    nan[4] = f64::NAN;
    let mut inf = x.clone();
    inf[1] = f64::INFINITY;
    let mut o = Outputs::new(nnz);
    let n1 = NDOF - 1;
    let short = format!("x has {n1} entries, expected ndof = 3 * nnode = {NDOF}");
    let x_nan = "x(5) = NaN is not finite";

    // SAFETY (every call below): each array is a live Vec of at least the
    // stated length (a wrong stated length is the mistake under test, and it
    // is never longer than the Vec), NULL only where the test says so; scalars
    // are locals; `m` a live handle.
    unsafe {
        let (xp, hp, vp) = (x.as_ptr(), o.h.as_mut_ptr(), o.values.as_mut_ptr());
        let (gp, op) = (o.g.as_mut_ptr(), o.out.as_mut_ptr());
        let e = &mut o.e as *mut f64;
        let count = &mut o.count as *mut usize;
        let dense = NDOF * NDOF;

        let (sm, np, nf) = (
            Status::ShapeMismatch,
            Status::NullPointer,
            Status::NonFinite,
        );
        // Every shared call that reads coordinates, at (x, nx) with good
        // outputs, so that the mistake in x is the only one.
        let x_calls = |x: *const f64, nx: usize| -> Vec<(&'static str, Call, Call)> {
            vec![
                (
                    "energy",
                    Box::new(move || dsm_legacy_compe(x, nx, e)),
                    Box::new(move || dsm_model_energy(m, x, nx, e)),
                ),
                (
                    "gradient",
                    Box::new(move || dsm_legacy_compev(x, nx, e, gp, NDOF)),
                    Box::new(move || dsm_model_energy_gradient(m, x, nx, e, gp, NDOF)),
                ),
                (
                    "hessian",
                    Box::new(move || dsm_legacy_comph(x, nx, hp, dense)),
                    Box::new(move || dsm_model_hessian(m, 0, x, nx, hp, dense)),
                ),
                (
                    "hessian_fd",
                    Box::new(move || dsm_legacy_comphdiff(x, nx, hp, dense)),
                    Box::new(move || dsm_model_hessian_fd(m, x, nx, 1e-5, hp, dense)),
                ),
                (
                    "sparse_values",
                    Box::new(move || dsm_legacy_sparse_values(x, nx, vp, nnz)),
                    Box::new(move || dsm_model_sparse_values(m, 0, x, nx, vp, nnz)),
                ),
                (
                    "hvp",
                    Box::new(move || dsm_legacy_hvp(x, nx, xp, NDOF, op, NDOF)),
                    Box::new(move || dsm_model_hvp(m, 0, x, nx, xp, NDOF, op, NDOF)),
                ),
                (
                    "degenerate_count",
                    Box::new(move || dsm_legacy_degenerate_count(x, nx, count)),
                    Box::new(move || dsm_model_degenerate_count(m, x, nx, count)),
                ),
            ]
        };
        // wrong length, NULL, NaN and Inf (1-based, Fortran notation) in x
        let x_mistakes: [(&str, *const f64, usize, Status, &str); 4] = [
            ("short x", xp, n1, sm, &short),
            ("NULL x", ptr::null(), NDOF, np, "x is NULL"),
            ("NaN in x", nan.as_ptr(), NDOF, nf, x_nan),
            (
                "Inf in x",
                inf.as_ptr(),
                NDOF,
                nf,
                "x(2) = inf is not finite",
            ),
        ];
        for (mistake, x, nx, status, message) in x_mistakes {
            for (call, global, handle) in x_calls(x, nx) {
                let what = format!("{call}, {mistake}");
                expect_both(&what, global, handle, status, message);
            }
        }

        // wrong length of an output
        expect_both(
            "gradient, short gradient",
            || dsm_legacy_compev(xp, NDOF, e, gp, n1),
            || dsm_model_energy_gradient(m, xp, NDOF, e, gp, n1),
            sm,
            &format!("gradient has {n1} entries, expected ndof = {NDOF}"),
        );
        expect_both(
            "hessian, short h",
            || dsm_legacy_comph(xp, NDOF, hp, dense - 1),
            || dsm_model_hessian(m, 0, xp, NDOF, hp, dense - 1),
            sm,
            &format!(
                "h has {} entries, expected ndof * ndof = {dense}",
                dense - 1
            ),
        );
        expect_both(
            "sparse_values, short values",
            || dsm_legacy_sparse_values(xp, NDOF, vp, nnz - 1),
            || dsm_model_sparse_values(m, 0, xp, NDOF, vp, nnz - 1),
            sm,
            &format!("values has {} entries, expected nnz = {nnz}", nnz - 1),
        );
        let (cp, ri) = (o.col_ptr.as_mut_ptr(), o.row_idx.as_mut_ptr());
        expect_both(
            "sparse_pattern, short col_ptr",
            || dsm_legacy_sparse_pattern(1, cp, NDOF, ri, nnz),
            || dsm_model_sparse_pattern(m, 1, cp, NDOF, ri, nnz),
            sm,
            &format!(
                "col_ptr has {NDOF} entries, expected ndof + 1 = {}",
                NDOF + 1
            ),
        );
        expect_both(
            "hvp, short out",
            || dsm_legacy_hvp(xp, NDOF, xp, NDOF, op, n1),
            || dsm_model_hvp(m, 0, xp, NDOF, xp, NDOF, op, n1),
            sm,
            &format!("out has {n1} entries, expected ndof = {NDOF}"),
        );

        // NULL pointers
        expect_both(
            "energy, NULL e",
            || dsm_legacy_compe(xp, NDOF, ptr::null_mut()),
            || dsm_model_energy(m, xp, NDOF, ptr::null_mut()),
            np,
            "e is NULL",
        );
        expect_both(
            "hessian, NULL h",
            || dsm_legacy_comph(xp, NDOF, ptr::null_mut(), dense),
            || dsm_model_hessian(m, 0, xp, NDOF, ptr::null_mut(), dense),
            np,
            "h is NULL",
        );
        expect_both(
            "sparse_nnz, NULL nnz",
            || dsm_legacy_sparse_nnz(ptr::null_mut()),
            || dsm_model_sparse_nnz(m, ptr::null_mut()),
            np,
            "nnz is NULL",
        );
        expect_both(
            "degenerate_count, NULL count",
            || dsm_legacy_degenerate_count(xp, NDOF, ptr::null_mut()),
            || dsm_model_degenerate_count(m, xp, NDOF, ptr::null_mut()),
            np,
            "count is NULL",
        );
        expect_both(
            "ndof, NULL ndof",
            || dsm_legacy_ndof(ptr::null_mut()),
            || dsm_model_ndof(m, ptr::null_mut()),
            np,
            "ndof is NULL",
        );
        // the gradient argument is `v` in dsm_legacy_compev and `g` in
        // dsm_model_energy_gradient: each message names its own prototype's
        assert_eq!(
            outcome(dsm_legacy_compev(xp, NDOF, e, ptr::null_mut(), NDOF)),
            (np.code(), "v is NULL".into())
        );
        assert_eq!(
            outcome(dsm_model_energy_gradient(
                m,
                xp,
                NDOF,
                e,
                ptr::null_mut(),
                NDOF
            )),
            (np.code(), "g is NULL".into())
        );

        // a non-finite entry of another input vector
        let ip = inf.as_ptr();
        expect_both(
            "hvp, Inf in v",
            || dsm_legacy_hvp(xp, NDOF, ip, NDOF, op, NDOF),
            || dsm_model_hvp(m, 0, xp, NDOF, ip, NDOF, op, NDOF),
            nf,
            "v(2) = inf is not finite",
        );

        // an index base out of range
        expect_both(
            "sparse_pattern, index_base 2",
            || dsm_legacy_sparse_pattern(2, cp, NDOF + 1, ri, nnz),
            || dsm_model_sparse_pattern(m, 2, cp, NDOF + 1, ri, nnz),
            Status::InvalidArgument,
            "index_base = 2 must be 0 or 1",
        );

        // the minimizer: the drift of issue 25 (`x` / `x0`, 1- / 0-based) is gone
        let xo = o.x_out.as_mut_ptr();
        let res = &mut o.res as *mut DsmMinResult;
        let none: *const DsmMinOptions = ptr::null();
        expect_both(
            "minimize, NaN in x0",
            || dsm_legacy_minimize(MIN_LBFGS, none, nan.as_ptr(), NDOF, xo, res),
            || dsm_model_minimize(m, MIN_LBFGS, none, nan.as_ptr(), NDOF, xo, res),
            nf,
            x_nan,
        );
        expect_both(
            "minimize, Inf in x0",
            || dsm_legacy_minimize(MIN_LBFGS, none, ip, NDOF, xo, res),
            || dsm_model_minimize(m, MIN_LBFGS, none, ip, NDOF, xo, res),
            nf,
            "x(2) = inf is not finite",
        );
        expect_both(
            "minimize, NULL x0",
            || dsm_legacy_minimize(MIN_LBFGS, none, ptr::null(), NDOF, xo, res),
            || dsm_model_minimize(m, MIN_LBFGS, none, ptr::null(), NDOF, xo, res),
            np,
            "x0 is NULL",
        );
        expect_both(
            "minimize, wrong ndof",
            || dsm_legacy_minimize(MIN_LBFGS, none, xp, n1, xo, res),
            || dsm_model_minimize(m, MIN_LBFGS, none, xp, n1, xo, res),
            sm,
            &format!("ndof = {n1}, expected ndof = {NDOF} (3 * nnode)"),
        );
        expect_both(
            "minimize, NULL x_out",
            || dsm_legacy_minimize(MIN_LBFGS, none, xp, NDOF, ptr::null_mut(), res),
            || dsm_model_minimize(m, MIN_LBFGS, none, xp, NDOF, ptr::null_mut(), res),
            np,
            "x_out is NULL",
        );
        expect_both(
            "minimize, NULL res",
            || dsm_legacy_minimize(MIN_LBFGS, none, xp, NDOF, xo, ptr::null_mut()),
            || dsm_model_minimize(m, MIN_LBFGS, none, xp, NDOF, xo, ptr::null_mut()),
            np,
            "res is NULL",
        );
        expect_both(
            "minimize, unknown method",
            || dsm_legacy_minimize(9, none, xp, NDOF, xo, res),
            || dsm_model_minimize(m, 9, none, xp, NDOF, xo, res),
            Status::InvalidArgument,
            "method = 9 is not a minimizer (0 = DSM_MIN_LBFGS, 1 = DSM_MIN_CG, \
             2 = DSM_MIN_FIRE, 3 = DSM_MIN_NEWTON)",
        );
    }
    o.assert_untouched("after the bad calls");

    // and the good calls agree bit for bit
    // SAFETY: live Vecs of the stated lengths, a live handle.
    unsafe {
        let (mut eg, mut em) = (0.0, 0.0);
        let (mut gg, mut gm) = (vec![0.0; NDOF], vec![0.0; NDOF]);
        assert_eq!(
            dsm_legacy_compev(x.as_ptr(), NDOF, &mut eg, gg.as_mut_ptr(), NDOF),
            0
        );
        assert_eq!(
            dsm_model_energy_gradient(m, x.as_ptr(), NDOF, &mut em, gm.as_mut_ptr(), NDOF),
            0
        );
        assert_eq!((eg, gg), (em, gm));
        assert_eq!(last_error(), "");
        assert_eq!(dsm_legacy_free(), 0);
        dsm_model_free(m as *mut DsmModel);
    }
}

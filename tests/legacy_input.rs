//! Validation of the legacy `init` arguments (issue 2, item 5): every bad input
//! gives its status and a message naming the argument and the 1-based entry.

mod legacy_support;

use dsm::network::LegacyArrays;
use dsm::network::LegacyInput;
use dsm::Status;
use legacy_support::arrays_from_mesh;

fn arrays() -> LegacyArrays {
    arrays_from_mesh(&dsm::mesh::rectangle_equilateral(2, 2, 1.0), 2, 2)
}

fn expect_err(input: LegacyInput<'_>, status: Status, message: &str) {
    let err = input.build().expect_err("input must be rejected");
    assert_eq!(err.status, status, "{}", err.message);
    assert_eq!(err.message, message);
}

#[test]
fn node_id_outside_range() {
    let mut a = arrays();
    a.blist[a.blist_rows + 2] = 10; // blist(3,2)
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "blist(3,2) = 10 is outside 1..nnode = 9",
    );
    let mut a = arrays();
    a.dlist[3 * a.dlist_rows] = 0; // dlist(1,4)
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "dlist(1,4) = 0 is outside 1..nnode = 9",
    );
}

#[test]
fn type_id_outside_parameter_arrays() {
    let mut a = arrays();
    a.blist[2 * a.blist_rows + 4] = 3; // blist(5,3)
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "blist(5,3) = 3 is not a type: size(S) = 2",
    );
    let mut a = arrays();
    a.dlist[4 * a.dlist_rows + 1] = -1;
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "dlist(2,5) = -1 is not a type: size(B) = 2",
    );
}

#[test]
fn parameter_arrays_of_different_sizes() {
    let mut a = arrays();
    a.r0.push(1.0);
    expect_err(
        a.input(),
        Status::ShapeMismatch,
        "size(S) = 2 but size(r0_) = 3; they must match (one entry per type)",
    );
    let mut a = arrays();
    a.b.pop();
    expect_err(
        a.input(),
        Status::ShapeMismatch,
        "size(B) = 1 but size(phi0_) = 2; they must match (one entry per type)",
    );
}

#[test]
fn wrong_number_of_columns() {
    let a = arrays();
    let mut input = a.input();
    input.blist_cols = 4;
    expect_err(
        input,
        Status::ShapeMismatch,
        "size(blist, 2) = 4, expected 3",
    );
    let mut input = a.input();
    input.dlist_cols = 4;
    expect_err(
        input,
        Status::ShapeMismatch,
        "size(dlist, 2) = 4, expected 5",
    );
}

#[test]
fn non_positive_nnode() {
    let a = arrays();
    for n in [0, -3] {
        let mut input = a.input();
        input.nnode = n;
        expect_err(
            input,
            Status::InvalidArgument,
            &format!("nnode = {n} must be positive"),
        );
    }
}

#[test]
fn non_finite_parameters() {
    let mut a = arrays();
    a.s[1] = f64::NAN;
    expect_err(a.input(), Status::NonFinite, "S(2) = NaN is not finite");
    let mut a = arrays();
    a.phi0[0] = f64::INFINITY;
    expect_err(a.input(), Status::NonFinite, "phi0_(1) = inf is not finite");
}

#[test]
fn non_finite_or_short_coordinates_leave_outputs_untouched() {
    let model = arrays().input().build().unwrap();
    let mut x = dsm::mesh::rectangle_equilateral(2, 2, 1.0).coordinates();
    x[4] = f64::NAN;
    let mut g = vec![-7.0; x.len()];
    let err = model.energy_gradient(&x, &mut g).unwrap_err();
    assert_eq!(err.status, Status::NonFinite);
    assert_eq!(err.message, "x(5) = NaN is not finite");
    assert!(g.iter().all(|&v| v == -7.0));
    let err = model.energy(&x[..9]).unwrap_err();
    assert_eq!(err.status, Status::ShapeMismatch);
    assert_eq!(
        err.message,
        "x has 9 entries, expected ndof = 3 * nnode = 27"
    );
    // overflow in the energy is reported, not returned as inf
    let huge: Vec<f64> = (0..27).map(|i| 1e200 * i as f64).collect();
    assert_eq!(model.energy(&huge).unwrap_err().status, Status::NonFinite);
}

/// Issue 15: `nnode` is bounded so that `ndof = 3 nnode` fits a 32-bit
/// (Fortran default) integer; `3 nnode` used to wrap for nnode = 6148914691236517206.
#[test]
fn nnode_above_the_bound_is_rejected() {
    use dsm::network::MAX_NNODE;
    assert_eq!(MAX_NNODE, i32::MAX as i64 / 3);
    let empty = LegacyInput {
        blist: &[],
        blist_rows: 0,
        blist_cols: 3,
        dlist: &[],
        dlist_rows: 0,
        dlist_cols: 5,
        s: &[],
        r0: &[],
        b: &[],
        phi0: &[],
        nnode: MAX_NNODE,
    };
    assert_eq!(empty.build().unwrap().ndof(), 2_147_483_646);
    for n in [
        MAX_NNODE + 1,
        800_000_000,
        6_148_914_691_236_517_206,
        i64::MAX,
    ] {
        expect_err(
            LegacyInput { nnode: n, ..empty },
            Status::InvalidArgument,
            &format!(
                "nnode = {n} is too large: at most 715827882, so that ndof = 3 * nnode fits a \
                 32-bit integer"
            ),
        );
    }
}

/// Issue 15: a bond (i, i), a dihedral naming a node twice and negative S, r0
/// or B are meaningless (a constant energy, or the mirror image of a legal
/// one); the thesis's module accepted them silently, we name the entry.
#[test]
fn self_bonds_repeated_nodes_and_negative_parameters() {
    let mut a = arrays();
    a.blist[a.blist_rows + 6] = a.blist[6]; // blist(7,2) = blist(7,1)
    let v = a.blist[6];
    expect_err(
        a.input(),
        Status::InvalidArgument,
        &format!("blist(7,2) = {v} repeats blist(7,1): a bond needs two different nodes"),
    );
    for (col, first) in [(2, 1), (3, 2), (4, 1)] {
        let mut a = arrays();
        let n = a.dlist_rows;
        a.dlist[(col - 1) * n + 1] = a.dlist[(first - 1) * n + 1]; // row 2
        let v = a.dlist[(first - 1) * n + 1];
        // the first repeat found is against the earliest equal column
        let earliest = (1..col).find(|&c| a.dlist[(c - 1) * n + 1] == v).unwrap();
        expect_err(
            a.input(),
            Status::InvalidArgument,
            &format!(
                "dlist(2,{col}) = {v} repeats dlist(2,{earliest}): a dihedral needs four \
                 different nodes"
            ),
        );
    }
    let mut a = arrays();
    a.s[1] = -2.5;
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "S(2) = -2.5 is negative: a 2-D Young's modulus must be >= 0",
    );
    let mut a = arrays();
    a.r0[0] = -1e-3;
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "r0_(1) = -0.001 is negative: a rest length must be >= 0",
    );
    let mut a = arrays();
    a.b[1] = -1.0;
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "B(2) = -1 is negative: a bending rigidity must be >= 0",
    );
    // zero S, r0 and B stay legal (a slack spring, a zero-length spring, no bending)
    let mut a = arrays();
    a.s[0] = 0.0;
    a.r0[0] = 0.0;
    a.b[0] = 0.0;
    a.input().build().unwrap();
}

/// Issue 15: `comphdiff` with a step below the rounding of x (x + eps == x)
/// used to return an all-zero Hessian; it is rejected and h is untouched.
#[test]
fn fd_step_below_rounding_is_rejected() {
    let model = arrays().input().build().unwrap();
    let x = dsm::mesh::rectangle_equilateral(2, 2, 1.0).coordinates();
    let n = x.len();
    let mut h = vec![-7.0; n * n];
    // x[0] = 0 resolves any step; x[3] = 1 is the first entry 5e-324 does not move
    assert_eq!(x[0], 0.0);
    assert_eq!(x[3], 1.0);
    let err = model
        .hessian_central_difference(&x, 5e-324, &mut h)
        .unwrap_err();
    assert_eq!(err.status, Status::InvalidArgument);
    assert_eq!(
        err.message,
        "eps = 5e-324 is below the rounding of x[3] = 1e0: x ± eps == x"
    );
    assert!(h.iter().all(|&v| v == -7.0));
    // a step that moves every x(i) is accepted
    model.hessian_central_difference(&x, 1e-15, &mut h).unwrap();
}

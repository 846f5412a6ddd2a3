//! Validation of the legacy `init` arguments (issue 2, item 5): every bad input
//! gives its status and a message naming the argument and the 1-based entry.

mod legacy_support;

use dsm::network::LegacyInput;
use dsm::Status;
use legacy_support::LegacyArrays;

fn arrays() -> LegacyArrays {
    LegacyArrays::from_mesh(&dsm::mesh::rectangle_equilateral(2, 2, 1.0), 2, 2)
}

fn expect_err(input: LegacyInput<'_>, status: Status, message: &str) {
    let err = input.build().expect_err("input must be rejected");
    assert_eq!(err.status, status, "{}", err.message);
    assert_eq!(err.message, message);
}

#[test]
fn node_id_outside_range() {
    let mut a = arrays();
    a.blist[a.nbond + 2] = 10; // blist(3,2)
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "blist(3,2) = 10 is outside 1..nnode = 9",
    );
    let mut a = arrays();
    a.dlist[3 * a.ndih] = 0; // dlist(1,4)
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "dlist(1,4) = 0 is outside 1..nnode = 9",
    );
}

#[test]
fn type_id_outside_parameter_arrays() {
    let mut a = arrays();
    a.blist[2 * a.nbond + 4] = 3; // blist(5,3)
    expect_err(
        a.input(),
        Status::InvalidArgument,
        "blist(5,3) = 3 is not a type: size(S) = 2",
    );
    let mut a = arrays();
    a.dlist[4 * a.ndih + 1] = -1;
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
    let model = arrays().build();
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

//! "Model no more than a scene needs" on the three mesh types. Expected
//! choices follow the thesis's conclusions (§2.5.1, §2.6), which the measured
//! table `docs/chapter2.csv` reproduces: the hinge model (cheapest) is enough
//! on near-equilateral meshes at a modest target; on regular and irregular
//! meshes only the quadratic fit converges for nonzero Gaussian curvature.

use dsm::mesh::{rectangle_equilateral, rectangle_irregular, rectangle_regular};
use dsm::shell::recommend::{classify, recommend, MeshKind};
use dsm::shell::Bending;
use dsm::Status;

#[test]
fn classifies_the_three_mesh_types() {
    for (mesh, kind) in [
        (rectangle_equilateral(20, 20, 1.0), MeshKind::Equilateral),
        (rectangle_regular(20, 20, 20.0, 20.0), MeshKind::Regular),
        (
            rectangle_irregular(20, 20, 20.0, 20.0, 0.3, 3),
            MeshKind::Irregular,
        ),
    ] {
        let q = dsm::mesh::quality(&mesh);
        assert_eq!(classify(&mesh, &q), kind);
    }
}

#[test]
fn recommends_cheapest_adequate_model() {
    // 50 elements per wavelength, 5 % target
    let eq = rectangle_equilateral(40, 40, 1.0);
    let r = recommend(&eq, 0.05, 50.0 * (3f64.sqrt() / 2.0).sqrt()).unwrap();
    assert_eq!(r.kind, MeshKind::Equilateral);
    assert_eq!(r.model, Bending::Hinge, "{r:?}");
    assert!(r.meets_target && r.expected_error <= 0.05);
    // a cheaper model is never skipped when it meets the target
    let hinge = r
        .candidates
        .iter()
        .find(|c| c.model == Bending::Hinge)
        .unwrap();
    assert!(r
        .candidates
        .iter()
        .all(|c| c.cost_per_dof >= hinge.cost_per_dof));

    let reg = rectangle_regular(40, 40, 40.0, 40.0);
    let r = recommend(&reg, 0.05, 50.0).unwrap();
    assert_eq!(r.kind, MeshKind::Regular);
    assert_ne!(
        r.model,
        Bending::Hinge,
        "hinge does not converge on regular meshes: {r:?}"
    );
    assert!(r.meets_target);

    let irr = rectangle_irregular(40, 40, 40.0, 40.0, 0.3, 9);
    let r = recommend(&irr, 0.05, 50.0).unwrap();
    assert_eq!(r.kind, MeshKind::Irregular);
    assert_eq!(r.model, Bending::QuadFit, "{r:?}");
    assert!(r.meets_target);
}

#[test]
fn unreachable_target_and_bad_input() {
    let irr = rectangle_irregular(10, 10, 10.0, 10.0, 0.3, 9);
    let r = recommend(&irr, 1e-9, 20.0).unwrap();
    assert!(!r.meets_target);
    assert_eq!(
        r.model,
        Bending::QuadFit,
        "most accurate when none meets the target"
    );
    assert_eq!(
        recommend(&irr, -1.0, 20.0).unwrap_err().status,
        Status::InvalidArgument
    );
    assert_eq!(
        recommend(&irr, 0.1, f64::NAN).unwrap_err().status,
        Status::InvalidArgument
    );
}

/// The tables the recommendation is compiled with are the ones the chapter2
/// example last wrote to docs/ (it writes both; see `shell::recommend`). That
/// the committed numbers are still what the code computes is
/// `tests/results_drift.rs`, which recomputes rows rather than compare copies.
#[test]
fn embedded_tables_equal_the_docs_tables() {
    let root = env!("CARGO_MANIFEST_DIR");
    for (name, embedded) in [
        ("chapter2.csv", dsm::shell::recommend::TABLE),
        ("chapter2_cost.csv", dsm::shell::recommend::COSTS),
    ] {
        let docs = std::fs::read_to_string(format!("{root}/docs/{name}")).unwrap();
        assert_eq!(
            docs, embedded,
            "docs/{name} differs from src/shell/data/{name}: copy the regenerated table"
        );
    }
}

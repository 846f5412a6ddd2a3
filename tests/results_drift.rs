//! Documented results stay reproducible (issue 23): the cheapest rows of every
//! committed results table in `docs/` are recomputed with today's code and
//! compared with the numbers committed there, so a change that moves a
//! documented result fails here instead of going unnoticed (Chapter 2's
//! cantilever moved by 2/√3 with nothing failing: the old check only compared
//! two committed copies of the table with each other).
//!
//! The oracle is the committed table itself: each was produced by the
//! documented command (named per test) and checked against theory when it was
//! committed (`docs/README-*.md`). Tolerances follow from how each number is
//! computed, and are stated per test:
//! - direct evaluations (plate energies, closed-form references): rounding only;
//! - direct linear solves (cantilever): rounding amplified by the stiffness's
//!   condition number, measured;
//! - iterative solvers (the cap's Newton, NEB and string): a few times the
//!   spread that converging to the solvers' stopping tolerances allows;
//! - and never below the precision the table prints.
//!
//! Rows: Chapter 2 at the smallest refinements (plates at 10 elements per
//! edge, cantilevers at 50: `docs/chapter2.csv`), the default cap
//! (`docs/snap_scan.csv` row α = 0.2, λ_d = 5, the `dsm cap` default; its
//! barrier also in `docs/snap_path_optimizers.csv`; its indentation and
//! release also in `docs/snap_convergence.csv`, whose coarsest row is checked
//! too), and Table 4.1's first row (`docs/lame_table4_1.csv`: the 1-D radial
//! reference and the buckling wrinkle number on the coarser of its two meshes,
//! h = 1.6). The relaxed Lamé columns and the finer rows take minutes to hours
//! and are left to `scripts/lame_table4_1.sh`. About 30 s in release on the
//! shared 2-core machine, most of it the cap's transition and the Lamé buckling.

use std::collections::HashMap;
use std::sync::Arc;

use dsm::progress::Silent;
use dsm::scenes::cap::{self, CapScene};
use dsm::scenes::chapter2::{plate_case, plate_material, Cantilever, PlateMode, MESH_KINDS};
use dsm::scenes::lame::{buckling, radial::RadialProblem, Lame, LameScene};
use dsm::shell::linear::solve_linear_static;
use dsm::shell::{bending_model, shell_model, Bending};

/// The rows of `docs/<name>` as column → field maps (plain CSV: no quoting).
fn table(name: &str) -> Vec<HashMap<String, String>> {
    let path = format!("{}/docs/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header line").split(',').collect();
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let fields: Vec<&str> = l.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{name}: row {l:?}");
            header
                .iter()
                .zip(fields)
                .map(|(h, f)| (h.to_string(), f.to_string()))
                .collect()
        })
        .collect()
}

/// The one row of `rows` whose columns have the given values.
fn row<'a>(
    rows: &'a [HashMap<String, String>],
    name: &str,
    key: &[(&str, &str)],
) -> &'a HashMap<String, String> {
    let hits: Vec<_> = rows
        .iter()
        .filter(|r| key.iter().all(|(c, v)| r[*c] == *v))
        .collect();
    assert_eq!(hits.len(), 1, "{name}: rows with {key:?}");
    hits[0]
}

/// Asserts `|got − committed| ≤ rel |committed|` for column `col` of `r`.
fn close(what: &str, r: &HashMap<String, String>, col: &str, got: f64, rel: f64) {
    let committed: f64 = r[col]
        .parse()
        .unwrap_or_else(|e| panic!("{what} {col}: {:?}: {e}", r[col]));
    let d = (got - committed).abs() / committed.abs();
    assert!(
        d <= rel,
        "{what}, {col}: recomputed {got:.12e}, committed {committed:.12e} \
         (relative difference {d:.2e} > {rel:.0e}): regenerate the table with its \
         documented command and say in the commit what changed"
    );
}

/// Chapter 2's plates at 10 elements per edge, every mesh, mode and model
/// (18 rows; `cargo run --release --example chapter2`). The value is one
/// energy evaluation of a prescribed field and the reference a quadrature:
/// no solver, so they reproduce to rounding (sums over a few hundred
/// elements, ~1e-15 relative; the table prints 13 digits). 1e-10 leaves room
/// for another summation order or SIMD width and is seven orders below the
/// smallest documented error (5.5e-4).
#[test]
fn chapter2_plate_rows_at_10_elements_per_edge() {
    let t = table("chapter2.csv");
    let mat = plate_material();
    for kind in MESH_KINDS {
        for mode in PlateMode::ALL {
            let case = plate_case(kind, 10, mode).unwrap();
            for b in Bending::ALL {
                let key = [
                    ("test", mode.name()),
                    ("model", b.name()),
                    ("mesh", kind.name()),
                    ("n_long_edge", "10"),
                ];
                let r = row(&t, "chapter2.csv", &key);
                let model = bending_model(&case.mesh, mat, b).unwrap();
                assert_eq!(r["n_dof"], model.ndof().to_string(), "{key:?}");
                let what = format!("chapter2.csv {key:?}");
                close(&what, r, "value", model.energy(&case.x).unwrap(), 1e-10);
                close(&what, r, "reference", case.reference, 1e-10);
            }
        }
    }
}

/// Chapter 2's cantilevers at 50 elements, every mesh and model, bending and
/// twist (18 rows). The value comes from one sparse Cholesky solve of the
/// clamped strip's stiffness, whose condition number (thin plate, 1000 × 100
/// × 5) amplifies rounding: two builds of the code (the committed table and
/// today's) differ by up to 6e-9 relative at n = 50 (1.9e-6 at n = 200, hence
/// the smallest refinement here). 1e-6 is ~100× that, and three orders below
/// both the smallest documented error (1.3e-3) and the 15 % the tip-load
/// lumping once added. The references are closed forms (rounding only).
#[test]
fn chapter2_cantilever_rows_at_50_elements() {
    let t = table("chapter2.csv");
    for kind in MESH_KINDS {
        let c = Cantilever::new(kind, 50).unwrap();
        for b in Bending::ALL {
            let model = Arc::new(shell_model(&c.mesh, c.material, b).unwrap());
            for (bend, test) in [(true, "cantilever_bend"), (false, "cantilever_twist")] {
                let key = [
                    ("test", test),
                    ("model", b.name()),
                    ("mesh", kind.name()),
                    ("n_long_edge", "50"),
                ];
                let r = row(&t, "chapter2.csv", &key);
                assert_eq!(r["n_dof"], model.ndof().to_string(), "{key:?}");
                let u = solve_linear_static(&c.problem(&model, bend).unwrap()).unwrap();
                let (value, reference) = if bend {
                    (c.tip_deflection(&u), c.beam_deflection())
                } else {
                    (c.tip_twist(&u), c.beam_twist())
                };
                let what = format!("chapter2.csv {key:?}");
                close(&what, r, "value", value, 1e-6);
                close(&what, r, "reference", reference, 1e-12);
            }
        }
    }
}

/// The default cap (`dsm cap`, thesis §3.3, α = 0.2, λ_d = 5, 14 rings):
/// indentation, release, NEB and string with Newton image steps, saddle
/// check. Newton stops at max|g| ≤ gtol = 1e-8 E t h (1.2e-3, 4e-6 of the
/// peak indenter force) and the bands at 20 gtol; two path optimisers
/// converged to those tolerances (Newton and L-BFGS NEB,
/// `docs/snap_path_optimizers.csv`) agree on the barrier within 1.0e-6, so a
/// run that converges differently lands within a few times that: 1e-5
/// relative for the force, the released apex and the barriers. The regime,
/// node count and saddle index are exact; the thickness is eq. 3.40 (the
/// table's 6 decimals: 1e-6).
#[test]
fn cap_default_row() {
    let scan = table("snap_scan.csv");
    let r = row(
        &scan,
        "snap_scan.csv",
        &[("alpha", "0.2"), ("lambda_d", "5")],
    );
    let (_, rep) = cap::run(&CapScene::default(), &Silent).unwrap();
    let what = "snap_scan.csv alpha 0.2, lambda_d 5 (the dsm cap default)";
    assert_eq!(r["nodes"], rep.nodes.to_string(), "{what}");
    assert_eq!(r["regime"], rep.regime(), "{what}");
    close(what, r, "thickness", rep.thickness, 1e-6);
    close(what, r, "max_indent_force", rep.max_force, 1e-5);
    close(what, r, "released_apex_z", rep.release.apex_z, 1e-5);
    let t = rep
        .transition
        .as_ref()
        .expect("the default cap is bistable");
    let neb = t.neb.as_ref().expect("NEB ran");
    let string = t.string.as_ref().expect("the string method ran");
    assert!(neb.path.converged && string.path.converged, "{what}");
    close(what, r, "barrier", t.barrier().unwrap(), 1e-5);
    close(what, r, "neb_barrier", neb.path.barrier, 1e-5);
    close(what, r, "string_barrier", string.path.barrier, 1e-5);
    assert_eq!(
        r["ts_negative_eigenvalues"],
        t.saddle.negative.to_string(),
        "{what}"
    );
    // the same run in the other two cap tables
    let opt = table("snap_path_optimizers.csv");
    for (method, m) in [("neb", neb), ("string", string)] {
        let r = row(
            &opt,
            "snap_path_optimizers.csv",
            &[("optimizer", "newton"), ("method", method)],
        );
        let what = format!("snap_path_optimizers.csv newton {method}");
        assert_eq!(r["converged"], "true", "{what}");
        close(&what, r, "barrier", m.path.barrier, 1e-5);
    }
    let conv = table("snap_convergence.csv");
    let r = row(&conv, "snap_convergence.csv", &[("rings", "14")]);
    assert_eq!(r["nodes"], rep.nodes.to_string());
    close(
        "snap_convergence.csv rings 14",
        r,
        "max_indent_force",
        rep.max_force,
        1e-5,
    );
    close(
        "snap_convergence.csv rings 14",
        r,
        "released_apex_z",
        rep.release.apex_z,
        1e-5,
    );
}

/// The coarsest row of the cap's mesh convergence (`dsm cap --convergence`,
/// 8 rings): indentation and release only. Tolerances as in [`cap_default_row`].
#[test]
fn cap_convergence_coarsest_row() {
    let conv = table("snap_convergence.csv");
    let r = row(&conv, "snap_convergence.csv", &[("rings", "8")]);
    let scene = CapScene {
        rings: 8,
        ..CapScene::default()
    };
    let mut c = scene.build().unwrap();
    let samples = cap::indent(&mut c, &Silent).unwrap();
    let max_force = samples.iter().map(|s| s.force).fold(0.0, f64::max);
    let rel = cap::release(&c, &samples).unwrap();
    let what = "snap_convergence.csv rings 8";
    assert_eq!(r["nodes"], c.mesh.nnode().to_string(), "{what}");
    close(what, r, "max_indent_force", max_force, 1e-5);
    close(what, r, "released_apex_z", rel.apex_z, 1e-5);
}

/// Table 4.1's first row (γ_in = 2.84, K = 0.1, the `LameScene` default;
/// `scripts/lame_table4_1.sh`): the 1-D radial reference
/// (`cargo run --release --example lame_radial`, the hinge model's effective
/// Poisson ratio) and the buckling analysis's wrinkle number on the coarser
/// mesh, h = 1.6 (`dsm lame --h-inner 1.6 --buckling`, ~13 000 nodes, a few
/// seconds). The radial load factor is a dense eigen-solve (rounding only):
/// the limit is the table's 6 decimals, so 2e-6 relative (twice the print's
/// half unit at 0.69). Wrinkle numbers are exact.
#[test]
fn lame_table_4_1_first_row() {
    let t = table("lame_table4_1.csv");
    let r = row(
        &t,
        "lame_table4_1.csv",
        &[("gamma_in", "2.84"), ("substrate", "0.1")],
    );
    let what = "lame_table4_1.csv gamma_in 2.84, substrate 0.1";
    let s = LameScene::default();
    assert_eq!((s.gamma_in, s.substrate), (2.84, 0.1));
    let nu = s.bending_model.effective_poisson(s.poisson);
    let radial = RadialProblem::new(s.bending, nu, s.substrate, s.lame())
        .scan(2, 300, 8)
        .unwrap()
        .expect("row 1 buckles");
    assert_eq!(r["radial_m"], radial.wrinkle_number.to_string(), "{what}");
    close(
        what,
        r,
        "radial_load_factor",
        radial.critical_load_factor,
        2e-6,
    );

    let coarse = LameScene {
        mesh: dsm::scenes::lame::MeshSpec {
            h_inner: 1.6,
            ..s.mesh.clone()
        },
        ..s
    };
    let lame = Lame::build(&coarse).unwrap();
    let flat = lame.flat_state(&Silent).unwrap();
    let rep =
        buckling::analyse(&lame, &flat, &buckling::BucklingOptions::default(), &Silent).unwrap();
    let mode = rep.critical_mode.expect("row 1 buckles on the coarse mesh");
    assert_eq!(
        r["buckling_m_h1.6"],
        mode.wrinkle_number.to_string(),
        "{what}"
    );
}

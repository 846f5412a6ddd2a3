//! "Model no more than a scene needs": classify a mesh, and recommend the
//! cheapest bending model expected to meet a target relative accuracy of the
//! bending energy, from the measured Chapter 2 convergence table.
//!
//! The table is `src/shell/data/chapter2.csv` (and `chapter2_cost.csv`),
//! copies of what `cargo run --release --example chapter2` writes to `docs/`
//! (the example writes both), compiled in with `include_str!`.
//! `tests/shell_recommend.rs` fails when the copies and `docs/` disagree, so a
//! new measurement cannot change the recommendation without a commit of the
//! data, and `tests/results_drift.rs` recomputes the table's cheapest rows, so
//! a change of the code that moves them fails too. Only the plate tests (`bend_sin`, zero Gaussian curvature,
//! and `bend_sincos`, nonzero) are used; the expected error of a model on a
//! mesh type at a resolution is the **worse** of the two (a scene's Gaussian
//! curvature is not known in advance), interpolated log-log in the resolution
//! and extrapolated with the end slopes (never extrapolating an error below
//! the finest measured value for a model that stopped converging). Resolution
//! is measured as elements per deformation wavelength, `lambda / h` with
//! `h = sqrt(2 × mean triangle area)` (the table's plates have `lambda = 500`,
//! `h = 1000/n`). Cost is the measured wall time of one energy + gradient
//! evaluation plus one sparse-Hessian assembly (one Newton step's assembly),
//! per degree of freedom, at the finest resolution timed (100 elements per
//! edge, `docs/chapter2_cost.csv`, written by the same example; wall times on a
//! shared machine are noisy, so treat costs as ratios within one run).

use super::Bending;
use crate::error::{DsmError, Result};
use crate::mesh::{quality, MeshQuality, TriMesh};

/// The measured convergence table (see the module docs).
pub const TABLE: &str = include_str!("data/chapter2.csv");
/// The measured cost table (see the module docs).
pub const COSTS: &str = include_str!("data/chapter2_cost.csv");
/// Wavelength / plate side of the table's plate tests.
const TABLE_EPW_PER_N: f64 = 500.0 / 1000.0;

/// Mesh type of thesis Fig. 2.5.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeshKind {
    /// Near-equilateral triangles, valence 6.
    Equilateral,
    /// Structured right triangles (angles 45°, 45°, 90°).
    Regular,
    /// Anything else (unstructured).
    Irregular,
}

impl MeshKind {
    /// Name as in `docs/chapter2.csv`.
    pub fn name(self) -> &'static str {
        match self {
            MeshKind::Equilateral => "equilateral",
            MeshKind::Regular => "regular",
            MeshKind::Irregular => "irregular",
        }
    }
}

/// Classifies a mesh: equilateral when the RMS angle deviation from 60° is
/// below 5° and at least 90 % of interior nodes have valence 6; regular when at
/// least 90 % of all angles are within 3° of 45° or 90°; irregular otherwise.
pub fn classify(mesh: &TriMesh, q: &MeshQuality) -> MeshKind {
    if q.angle_rms_dev < 5.0 && q.valence6_fraction() >= 0.9 {
        return MeshKind::Equilateral;
    }
    let p = |i: usize| nalgebra::Vector3::from(mesh.points[i]);
    let (mut near, mut total) = (0usize, 0usize);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b, c) = (p(t[k]), p(t[(k + 1) % 3]), p(t[(k + 2) % 3]));
            let ang = (b - a).angle(&(c - a)).to_degrees();
            total += 1;
            if (ang - 45.0).abs() < 3.0 || (ang - 90.0).abs() < 3.0 {
                near += 1;
            }
        }
    }
    if total > 0 && near as f64 >= 0.9 * total as f64 {
        MeshKind::Regular
    } else {
        MeshKind::Irregular
    }
}

/// One bending model's expected performance on the given mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// The model.
    pub model: Bending,
    /// Expected |relative error| of the bending energy (dimensionless).
    pub expected_error: f64,
    /// Measured seconds per (energy+gradient evaluation + sparse-Hessian assembly) per degree of freedom.
    pub cost_per_dof: f64,
}

/// The recommendation for a mesh and a target accuracy.
#[derive(Clone, Debug, PartialEq)]
pub struct Recommendation {
    /// Mesh type.
    pub kind: MeshKind,
    /// Mesh-quality metrics.
    pub quality: MeshQuality,
    /// Elements per deformation wavelength, `lambda / h`.
    pub elements_per_wavelength: f64,
    /// The recommended model: the cheapest meeting the target, or the most
    /// accurate when none does.
    pub model: Bending,
    /// Its expected |relative error|.
    pub expected_error: f64,
    /// Its cost (seconds per gradient + Hessian assembly per DOF).
    pub cost_per_dof: f64,
    /// Whether `expected_error <= target`.
    pub meets_target: bool,
    /// Every model, cheapest first.
    pub candidates: Vec<Candidate>,
}

struct Entry {
    test: String,
    model: String,
    mesh: String,
    n: f64,
    err: f64,
}

fn table() -> Vec<Entry> {
    TABLE
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            if f.len() < 9 {
                return None;
            }
            Some(Entry {
                test: f[0].to_string(),
                model: f[1].to_string(),
                mesh: f[2].to_string(),
                n: f[3].parse().ok()?,
                err: f[7].parse::<f64>().ok()?.abs(),
            })
        })
        .collect()
}

/// log-log interpolation of `(x, y)` points sorted by x, end-slope extrapolation.
fn interp(pts: &[(f64, f64)], x: f64) -> f64 {
    let lp: Vec<(f64, f64)> = pts
        .iter()
        .map(|&(a, b)| (a.ln(), b.max(1e-12).ln()))
        .collect();
    let lx = x.ln();
    let seg = |i: usize| {
        let ((x0, y0), (x1, y1)) = (lp[i], lp[i + 1]);
        (y1 - y0) / (x1 - x0)
    };
    if lp.len() == 1 {
        return pts[0].1;
    }
    let last = lp.len() - 1;
    let y = if lx <= lp[0].0 {
        lp[0].1 + seg(0).min(0.0) * (lx - lp[0].0)
    } else if lx >= lp[last].0 {
        lp[last].1 + seg(last - 1).min(0.0) * (lx - lp[last].0)
    } else {
        let i = (0..last).find(|&i| lx <= lp[i + 1].0).unwrap_or(last - 1);
        lp[i].1 + seg(i) * (lx - lp[i].0)
    };
    y.exp()
}

/// Expected error and cost of `model` on mesh type `kind` at `epw` elements per wavelength.
pub fn expected(model: Bending, kind: MeshKind, epw: f64) -> Option<Candidate> {
    let t = table();
    let mut worst: Vec<(f64, f64)> = Vec::new();
    let mut cost = (0.0, f64::NAN);
    for l in COSTS.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        if f.len() < 6 || f[0] != model.name() || f[1] != kind.name() {
            continue;
        }
        let parsed = (
            f[2].parse::<f64>(),
            f[3].parse::<f64>(),
            f[4].parse::<f64>(),
            f[5].parse::<f64>(),
        );
        if let (Ok(n), Ok(ndof), Ok(g), Ok(h)) = parsed {
            if n >= cost.0 {
                cost = (n, (g + h) / ndof);
            }
        }
    }
    for e in t
        .iter()
        .filter(|e| e.model == model.name() && e.mesh == kind.name())
    {
        if e.test != "bend_sin" && e.test != "bend_sincos" {
            continue;
        }
        let x = e.n * TABLE_EPW_PER_N;
        match worst.iter_mut().find(|p| p.0 == x) {
            Some(p) => p.1 = p.1.max(e.err),
            None => worst.push((x, e.err)),
        }
    }
    if worst.is_empty() || cost.1.is_nan() {
        return None;
    }
    worst.sort_by(|a, b| a.0.total_cmp(&b.0));
    Some(Candidate {
        model,
        expected_error: interp(&worst, epw),
        cost_per_dof: cost.1,
    })
}

/// Recommends the cheapest bending model for `mesh` whose expected relative
/// bending-energy error at deformations of wavelength `wavelength` (same length
/// unit as the mesh) is at most `target`. Fails on an empty mesh or a
/// non-positive / non-finite `target` or `wavelength`.
pub fn recommend(mesh: &TriMesh, target: f64, wavelength: f64) -> Result<Recommendation> {
    if !(target.is_finite() && target > 0.0 && wavelength.is_finite() && wavelength > 0.0) {
        return Err(DsmError::invalid(format!(
            "target = {target} and wavelength = {wavelength} must be positive and finite"
        )));
    }
    if mesh.triangles.is_empty() {
        return Err(DsmError::invalid("the mesh has no triangles"));
    }
    let q = quality(mesh);
    let kind = classify(mesh, &q);
    let p = |i: usize| nalgebra::Vector3::from(mesh.points[i]);
    let area: f64 = mesh
        .triangles
        .iter()
        .map(|t| 0.5 * (p(t[1]) - p(t[0])).cross(&(p(t[2]) - p(t[0]))).norm())
        .sum::<f64>()
        / mesh.triangles.len() as f64;
    let epw = wavelength / (2.0 * area).sqrt();
    let mut candidates: Vec<Candidate> = Bending::ALL
        .iter()
        .filter_map(|&b| expected(b, kind, epw))
        .collect();
    if candidates.is_empty() {
        return Err(DsmError::invalid(
            "the convergence table docs/chapter2.csv has no plate rows",
        ));
    }
    candidates.sort_by(|a, b| a.cost_per_dof.total_cmp(&b.cost_per_dof));
    let best = candidates
        .iter()
        .find(|c| c.expected_error <= target)
        .or_else(|| {
            candidates
                .iter()
                .min_by(|a, b| a.expected_error.total_cmp(&b.expected_error))
        })
        .unwrap()
        .clone();
    Ok(Recommendation {
        kind,
        quality: q,
        elements_per_wavelength: epw,
        model: best.model,
        expected_error: best.expected_error,
        cost_per_dof: best.cost_per_dof,
        meets_target: best.expected_error <= target,
        candidates,
    })
}

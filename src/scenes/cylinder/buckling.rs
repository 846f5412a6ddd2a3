//! Linear buckling of the compressed, unbuckled cylinder: the lowest
//! eigenvalue of the exact sparse Hessian on the free DOFs at the relaxed
//! axisymmetric state, as a function of λ, and the λ_c where it crosses zero
//! (bisection on the stability of the unbuckled state: its Hessian is
//! positive definite exactly when the unshifted sparse Cholesky succeeds,
//! i.e. the lowest eigenvalue is > 0). Compared with the
//! classical `1 − λ_c = t / (R0 √(3 (1 − ν²)))`.

#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{classical_lambda, Cylinder, CylinderScene};
use crate::cholesky;
use crate::error::{DsmError, Result, Status};
use crate::path::saddle::{self, SaddleOptions};
use crate::progress::Progress;
use crate::solve::Objective;

/// One sample of the scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BucklingSample {
    /// Shortening ratio λ.
    pub lambda: f64,
    /// True when the Hessian on the free DOFs is positive definite (its
    /// sparse Cholesky without shift succeeds): the unbuckled state is stable.
    pub stable: bool,
    /// Lowest Hessian eigenvalue estimate (energy / length²): exact (dense)
    /// up to 2000 free DOFs, else the lowest shift-invert Lanczos Ritz value
    /// (an upper bound).
    pub eigenvalue: f64,
    /// `E_r` of the unbuckled state.
    pub energy_r: f64,
}

/// Outcome of [`critical_lambda`].
#[derive(Clone, Debug, PartialEq)]
pub struct BucklingReport {
    /// Aspect ratio A0.
    pub aspect: f64,
    /// R0 / t.
    pub rt: f64,
    /// Number of nodes.
    pub nodes: usize,
    /// λ where the lowest eigenvalue crosses zero (midpoint of the last bracket).
    pub critical_lambda: f64,
    /// Half-width of the last bracket.
    pub bracket: f64,
    /// The classical `1 − t / (R0 √(3 (1 − ν²)))`.
    pub classical_lambda: f64,
    /// Every evaluation, in the order made.
    pub samples: Vec<BucklingSample>,
}

/// Header of the `dsm cylinder buckling` row: A0, R0/t, nodes, `λ_c` and
/// the classical `λ` (8 decimals each).
pub const BUCKLING_HEADER: &str = "aspect,rt,nodes,critical_lambda,classical_lambda";

impl BucklingReport {
    /// `(1 − λ_c) / (1 − λ_c,classical)`: the buckling strain relative to the classical one.
    pub fn strain_ratio(&self) -> f64 {
        (1.0 - self.critical_lambda) / (1.0 - self.classical_lambda)
    }
    /// The report's CSV row (columns of [`BUCKLING_HEADER`], no newline).
    pub fn csv_row(&self) -> String {
        format!(
            "{},{},{},{:.8},{:.8}",
            self.aspect, self.rt, self.nodes, self.critical_lambda, self.classical_lambda
        )
    }
}

/// Eigen-solver options: dense up to 2000 free DOFs, shift-invert Lanczos beyond.
fn eig_options() -> SaddleOptions {
    SaddleOptions {
        dense_limit: 2000,
        lanczos_steps: 60,
        ..Default::default()
    }
}

/// Options of [`critical_lambda`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BucklingOptions {
    /// Final bracket width relative to the classical strain (default 1e-4).
    pub rel_tol: f64,
    /// Estimate the lowest eigenvalue at every sample (default true).
    pub eigenvalues: bool,
}

impl Default for BucklingOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-4,
            eigenvalues: true,
        }
    }
}

/// The stability and (when `eigenvalue`) the lowest eigenvalue of the
/// unbuckled state of `cyl` at λ (sets `cyl`'s λ; NaN when not estimated);
/// also returns the state.
pub fn lowest_at(
    cyl: &mut Cylinder,
    lambda: f64,
    eigenvalue: bool,
) -> Result<(BucklingSample, Vec<f64>)> {
    cyl.set_lambda(lambda)?;
    let u = cyl.unbuckled()?;
    if !u.converged() {
        // Newton from the symmetric start left the symmetric branch: the
        // shifted Newton found descent directions off it, which happens only
        // when the unbuckled state is unstable (a stable one is reached
        // quadratically from the affine start).
        return Ok((
            BucklingSample {
                lambda,
                stable: false,
                eigenvalue: f64::NAN,
                energy_r: f64::NAN,
            },
            u.x,
        ));
    }
    let h = cyl.problem().hessian(&u.x)?;
    let stable = cholesky::factor(&h, 0.0, None).is_some();
    let lowest = if eigenvalue {
        let check = saddle::check(cyl.problem(), &u.x, &eig_options())?;
        check.lowest.first().copied().unwrap_or(f64::NAN)
    } else {
        f64::NAN
    };
    Ok((
        BucklingSample {
            lambda,
            stable,
            eigenvalue: lowest,
            energy_r: cyl.energy_r(u.energy),
        },
        u.x,
    ))
}

/// Finds λ_c of `scene` (its own λ is ignored) by bisection on the stability
/// of the unbuckled state, to a bracket of `opt.rel_tol (1 − λ_c,classical)`: the
/// first bracket is `[1 − 1.2 ε_c, 1 − 0.5 ε_c]` (ε_c the classical strain),
/// widened towards more compression while the lower end is stable.
pub fn critical_lambda(
    scene: &CylinderScene,
    opt: &BucklingOptions,
    progress: &dyn Progress,
) -> Result<BucklingReport> {
    if !(opt.rel_tol > 0.0 && opt.rel_tol < 1.0) {
        return Err(DsmError::invalid(format!(
            "buckling rel_tol must be in (0, 1) (got {})",
            opt.rel_tol
        )));
    }
    let mut cyl = scene.build()?;
    let lc = classical_lambda(scene.rt);
    let ec = 1.0 - lc;
    let mut samples = Vec::new();
    let eval = |cyl: &mut Cylinder, lam: f64, samples: &mut Vec<BucklingSample>| {
        let (s, _) = lowest_at(cyl, lam, opt.eigenvalues)?;
        let verdict = if s.stable {
            "stable"
        } else if s.energy_r.is_nan() {
            "unstable (Newton left the unbuckled branch)"
        } else {
            "unstable"
        };
        let eigenvalue = if s.eigenvalue.is_nan() {
            String::new()
        } else {
            format!(", lowest eigenvalue {:.4e}", s.eigenvalue)
        };
        let energy = if s.energy_r.is_nan() {
            String::new()
        } else {
            format!(", E_r = {:.4}", s.energy_r)
        };
        progress.note(&format!("lambda = {lam:.7}: {verdict}{eigenvalue}{energy}"));
        samples.push(s);
        Ok::<_, DsmError>(s.stable)
    };
    progress.start("linear buckling", None);
    let mut hi = 1.0 - 0.5 * ec;
    if !eval(&mut cyl, hi, &mut samples)? {
        return Err(DsmError::new(
            Status::NumericalFailure,
            format!("the unbuckled state is already unstable at lambda = {hi} (half the classical strain)"),
        ));
    }
    let mut grow = 1.2;
    let mut lo = 1.0 - grow * ec;
    while eval(&mut cyl, lo, &mut samples)? {
        hi = lo;
        grow *= 1.4;
        if grow > 4.0 {
            return Err(DsmError::new(
                Status::NumericalFailure,
                "no buckling up to 4x the classical strain",
            ));
        }
        lo = 1.0 - grow * ec;
    }
    let tol = opt.rel_tol * ec;
    while hi - lo > 2.0 * tol {
        let mid = 0.5 * (lo + hi);
        if eval(&mut cyl, mid, &mut samples)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    progress.finish();
    Ok(BucklingReport {
        aspect: scene.aspect,
        rt: scene.rt,
        nodes: cyl.nnode(),
        critical_lambda: 0.5 * (lo + hi),
        bracket: 0.5 * (hi - lo),
        classical_lambda: lc,
        samples,
    })
}

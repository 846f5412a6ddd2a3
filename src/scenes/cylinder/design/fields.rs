//! The thickness fields of the two designs (buckling resistance, Fig. 3.14;
//! stabilising a state, Fig. 3.15), the uniform thickening they are compared
//! with, and a field's biasing amplitude.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::bad;
use super::density::row_average;
use super::thickness::{check_field, triangle_areas};
use crate::error::{DsmError, Result};
use crate::scenes::cylinder::Cylinder;

/// The buckling-resistance field (Fig. 3.14): `t_e = t0 (1 + c Δw̄_e)`
/// with `Δw̄` the row average of `delta_w` (per triangle, energy / length²:
/// density at the transition state minus at the unbuckled state; with
/// `positive_part` only its positive part `max(Δw̄, 0)`, so no row is
/// thinned) and `c` such that the mass is `(1 + mass_increase) M0`,
/// `M0 = t0 Σ A_e`. Errors when `Σ A_e Δw̄_e ≤ 0` (no `c > 0` exists) or a
/// thickness would be ≤ 0.
pub fn buckling_field(
    cyl: &Cylinder,
    delta_w: &[f64],
    mass_increase: f64,
    positive_part: bool,
) -> Result<Vec<f64>> {
    if !(mass_increase > 0.0 && mass_increase.is_finite()) {
        return Err(bad("mass_increase", "a finite number > 0", mass_increase));
    }
    let mut avg = row_average(cyl, delta_w)?;
    if positive_part {
        for v in &mut avg {
            *v = v.max(0.0);
        }
    }
    let area = triangle_areas(cyl);
    let t0 = cyl.thickness;
    let m0 = t0 * area.iter().sum::<f64>();
    let weighted: f64 = area.iter().zip(&avg).map(|(a, d)| a * d).sum();
    if !(weighted > 0.0) {
        return Err(DsmError::invalid(format!(
            "the energy density change has area integral {weighted:e} <= 0: no thickening proportional to it adds mass"
        )));
    }
    let c = mass_increase * m0 / (t0 * weighted);
    let t: Vec<f64> = avg.iter().map(|d| t0 * (1.0 + c * d)).collect();
    if let Some(k) = t.iter().position(|&v| !(v > 0.0)) {
        return Err(DsmError::invalid(format!(
            "the buckling design makes triangle {k} {} thick (<= 0): mass increase {mass_increase} too large",
            t[k]
        )));
    }
    Ok(t)
}

/// The uniform thickening of the same mass increase: `t_e = (1 + m) t0`.
pub fn uniform_field(cyl: &Cylinder, mass_increase: f64) -> Vec<f64> {
    vec![(1.0 + mass_increase) * cyl.thickness; cyl.mesh.triangles.len()]
}

/// The stabilising field (Fig. 3.15): `t_e = c (1 + β (1 − ŵ_e))`,
/// `ŵ = (w − w_min)/(w_max − w_min)` of the state's density `w` (per
/// triangle), `c` such that the mass is the uniform shell's; `β ≥ 0` is
/// `t_max/t_min − 1`. A constant `w` (or β = 0) gives the uniform shell.
pub fn stabilising_field(cyl: &Cylinder, w: &[f64], beta: f64) -> Result<Vec<f64>> {
    check_field(cyl, "energy density", w)?;
    if !(beta >= 0.0 && beta.is_finite()) {
        return Err(bad("beta", "a finite number >= 0", beta));
    }
    let (lo, hi) = w
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = hi - lo;
    let shape: Vec<f64> = w
        .iter()
        .map(|&v| {
            let wh = if span > 0.0 { (v - lo) / span } else { 0.0 };
            1.0 + beta * (1.0 - wh)
        })
        .collect();
    let area = triangle_areas(cyl);
    let m0 = cyl.thickness * area.iter().sum::<f64>();
    let m: f64 = area.iter().zip(&shape).map(|(a, s)| a * s).sum();
    let c = m0 / m;
    Ok(shape.into_iter().map(|s| c * s).collect())
}

/// `t_max / t_min − 1` of a thickness field (length units, one value per
/// triangle); an error for an empty field or one with a value that is not
/// finite and positive.
pub fn biasing_amplitude(thickness: &[f64]) -> Result<f64> {
    if thickness.is_empty() {
        return Err(bad("thickness", "a non-empty field", "an empty one"));
    }
    if let Some(v) = thickness.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(bad("thickness", "finite and > 0 everywhere", v));
    }
    let (lo, hi) = thickness
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    Ok(hi / lo - 1.0)
}

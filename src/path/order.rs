//! Pushing a path off a higher-order saddle.
//!
//! A band that starts symmetric (an axisymmetric cap pressed at its apex)
//! keeps its symmetry under NEB or string forces and relaxes to the
//! symmetric minimum energy path, whose top can be a saddle of index > 1:
//! besides the reaction direction the Hessian has further negative
//! eigenvalues, whose modes break the symmetry (often degenerate pairs
//! `cos nθ`, `sin nθ`). [`extra_unstable_modes`] finds these modes at the top
//! image and [`displace_band`] moves the interior images along them, so that
//! a second relaxation descends to a lower, first-order saddle;
//! [`relax_to_first_order`] repeats the two until the top is first order.

use super::saddle::{lowest_modes, Mode, SaddleOptions};
use super::PathResult;
use crate::error::{DsmError, Result};
use crate::solve::{dot, Objective};

/// The negative-eigenvalue modes at `images[ts]` other than the reaction
/// mode (the one most parallel to the path tangent `images[ts+1] −
/// images[ts−1]`). Eigenvalues count as negative below `−opt.rel_tol · max|λ|`
/// of the `count` lowest found. `ts` is a 0-based interior image index.
pub fn extra_unstable_modes(
    obj: &dyn Objective,
    images: &[Vec<f64>],
    ts: usize,
    count: usize,
    opt: &SaddleOptions,
) -> Result<Vec<Mode>> {
    if ts == 0 || ts + 1 >= images.len() {
        return Err(DsmError::invalid(format!(
            "the top image index {ts} must be interior (1..{})",
            images.len().saturating_sub(1)
        )));
    }
    let modes = lowest_modes(obj, &images[ts], count, opt)?;
    let scale = modes.iter().fold(0.0f64, |m, md| m.max(md.value.abs()));
    let negative: Vec<Mode> = modes
        .into_iter()
        .filter(|md| md.value < -opt.rel_tol * scale)
        .collect();
    if negative.len() <= 1 {
        return Ok(Vec::new());
    }
    let tau: Vec<f64> = images[ts + 1]
        .iter()
        .zip(&images[ts - 1])
        .map(|(a, b)| a - b)
        .collect();
    let reaction = negative
        .iter()
        .enumerate()
        .max_by(|a, b| {
            dot(&a.1.vector, &tau)
                .abs()
                .total_cmp(&dot(&b.1.vector, &tau).abs())
        })
        .map(|(i, _)| i)
        .unwrap_or(0);
    Ok(negative
        .into_iter()
        .enumerate()
        .filter(|&(i, _)| i != reaction)
        .map(|(_, md)| md)
        .collect())
}

/// Moves the interior images along `modes`: image `k` of `m` gets
/// `amplitude · sin(π k / m) · Σ_j v_j / max|Σ_j v_j|`, so the displacement's
/// largest component is `amplitude` (length units) at mid-path and zero at
/// the fixed end states. All modes must have the images' length.
pub fn displace_band(images: &mut [Vec<f64>], modes: &[Mode], amplitude: f64) -> Result<()> {
    if images.len() < 3 || modes.is_empty() {
        return Ok(());
    }
    let n = images[0].len();
    if let Some(md) = modes.iter().find(|md| md.vector.len() != n) {
        return Err(DsmError::shape(format!(
            "a mode has {} entries, the images have {n}",
            md.vector.len()
        )));
    }
    if !amplitude.is_finite() {
        return Err(DsmError::non_finite("displacement amplitude is not finite"));
    }
    let mut d = vec![0.0; n];
    for md in modes {
        d.iter_mut().zip(&md.vector).for_each(|(a, b)| *a += b);
    }
    let dmax = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(dmax > 0.0) {
        return Ok(());
    }
    let m = images.len() - 1;
    for (k, im) in images.iter_mut().enumerate().take(m).skip(1) {
        let w = amplitude * (std::f64::consts::PI * k as f64 / m as f64).sin() / dmax;
        im.iter_mut().zip(&d).for_each(|(a, b)| *a += w * b);
    }
    Ok(())
}

/// Options of [`relax_to_first_order`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushOptions {
    /// Largest component of the push at mid-path (length units; e.g. one
    /// shell thickness).
    pub amplitude: f64,
    /// Relaxations after the first one, at most (default 3).
    pub max_rounds: usize,
    /// Lowest eigenpairs computed at the top image (default 6).
    pub modes: usize,
    /// Eigen-solver options.
    pub saddle: SaddleOptions,
}

impl PushOptions {
    /// Defaults with the given amplitude.
    pub fn new(amplitude: f64) -> Self {
        Self {
            amplitude,
            max_rounds: 3,
            modes: 6,
            saddle: SaddleOptions::default(),
        }
    }
}

/// Relaxes `band` with `relax` (a NEB or string run); while the top image
/// has extra unstable modes ([`extra_unstable_modes`]), pushes the relaxed
/// band along them ([`displace_band`]) and relaxes again, at most
/// `opt.max_rounds` more times. Returns the last result and the number of
/// pushes made.
pub fn relax_to_first_order(
    obj: &dyn Objective,
    band: Vec<Vec<f64>>,
    opt: &PushOptions,
    mut relax: impl FnMut(Vec<Vec<f64>>) -> Result<PathResult>,
) -> Result<(PathResult, usize)> {
    let mut band = band;
    let mut pushes = 0;
    loop {
        let r = relax(band)?;
        let interior = r.ts_index > 0 && r.ts_index + 1 < r.images.len();
        if pushes == opt.max_rounds || !interior {
            return Ok((r, pushes));
        }
        let extra = extra_unstable_modes(obj, &r.images, r.ts_index, opt.modes, &opt.saddle)?;
        if extra.is_empty() {
            return Ok((r, pushes));
        }
        band = r.images;
        displace_band(&mut band, &extra, opt.amplitude)?;
        pushes += 1;
    }
}

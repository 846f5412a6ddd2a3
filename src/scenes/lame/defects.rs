//! Defect classification of a wrinkle pattern (thesis §4.5.1, Fig. 4.11):
//! **defect-free** (a spatially constant wrinkle number `m ≈ m₀`, wavelength
//! `2πr/m₀` growing with `r`) against **defect-rich** (a nearly constant
//! wavelength `λ ≈ λ̄`, so `m(r) ≈ 2πr/λ̄` grows with `r`, the extra wrinkles
//! entering at terminations).
//!
//! **The criterion, measured on the rings of the wrinkled zone** (rings with
//! `r <= r_max`, by default the tension-field extent `τR_in/2`, whose RMS
//! amplitude is at least `zone_fraction` of the largest ring's):
//! - `m(r)`, the dominant DFT index of each ring ([`super::spectrum`]);
//! - the **tracking ratio** `ρ = b / (2π/λ̄)`, `b` the least-squares slope of
//!   `m(r)` against `r`: the slope of the measured wrinkle number relative to
//!   that of the substrate law `m̄(r) = 2πr/λ̄` (eq. 4.24). A defect-free
//!   pattern has `ρ ≈ 0`, a defect-rich one `ρ ≈ 1`;
//! - the **terminations** `T = Σ |n(r_{k+1}) − n(r_k)|` over consecutive zone
//!   rings, `n(r)` the number of wrinkles counted as half the sign changes of
//!   `ζ − ⟨ζ⟩` around the ring: every unit change of `n` between two rings is
//!   at least one wrinkle that ends between them (a `+1` and a `−1` in the
//!   same gap cancel, so `T` is a lower bound).
//!
//! The pattern is **defect-rich when `T >= max(min_terminations,
//! termination_fraction · Δm̄)`** (defaults 2 and ¼), `Δm̄` the change of the
//! substrate law `2πr/λ̄` across the zone: at least a quarter of the
//! wrinkles a pattern at the substrate wavelength would add across the zone
//! end inside it, and at least two. A clean `m`-fold pattern has `T = 0`; a
//! single dislocation pair (`T = 2`) in an otherwise constant pattern stays
//! defect-free when the zone is wide enough for `Δm̄ > 8`. `ρ` is reported
//! beside it: `≈ 0` for defect-free patterns, approaching 1 as the wrinkle
//! number follows the substrate wavelength.

// `!(a < b)` deliberately treats NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::f64::consts::PI;

use super::spectrum::{amplitudes, dominant};
use super::Lame;

/// The two regimes of Fig. 4.11I.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Regime {
    /// Constant wrinkle number.
    DefectFree,
    /// Wrinkle number following `2πr/λ̄`, with terminations.
    DefectRich,
}

impl Regime {
    /// `"defect-free"` or `"defect-rich"`.
    pub fn name(self) -> &'static str {
        match self {
            Regime::DefectFree => "defect-free",
            Regime::DefectRich => "defect-rich",
        }
    }
}

/// Options of [`classify_rings`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefectOptions {
    /// Zone rings need an RMS amplitude of at least this fraction of the largest (default 0.1).
    pub zone_fraction: f64,
    /// Defect-rich needs at least this many terminations (default 2).
    pub min_terminations: usize,
    /// ... and at least this fraction of the change of `2πr/λ̄` across the zone (default 0.25).
    pub termination_fraction: f64,
}

impl Default for DefectOptions {
    fn default() -> Self {
        Self {
            zone_fraction: 0.1,
            min_terminations: 2,
            termination_fraction: 0.25,
        }
    }
}

/// The classification and the measurements behind it.
#[derive(Clone, Debug, PartialEq)]
pub struct DefectReport {
    /// The regime.
    pub regime: Regime,
    /// Radii of the first and last zone rings.
    pub zone: (f64, f64),
    /// Number of zone rings.
    pub rings: usize,
    /// Smallest and largest dominant wrinkle number over the zone.
    pub m_range: (usize, usize),
    /// Dominant wrinkle number at the first and the last zone ring.
    pub m_ends: (usize, usize),
    /// The substrate law `2πr/λ̄` at the first and the last zone ring.
    pub m_substrate: (f64, f64),
    /// Tracking ratio `ρ` (see the module docs; NaN for fewer than 2 rings).
    pub tracking: f64,
    /// Terminations `T` (see the module docs).
    pub terminations: usize,
    /// Fraction of zone rings whose dominant `m` is the zone's most frequent one.
    pub constant_fraction: f64,
    /// Every zone ring: `(radius, dominant m, crossing count n, RMS amplitude)`.
    pub per_ring: Vec<(f64, usize, usize, f64)>,
}

/// Half the number of sign changes of `p − mean(p)` around the closed ring.
pub fn crossing_count(profile: &[f64]) -> usize {
    let n = profile.len();
    if n < 2 {
        return 0;
    }
    let mean = profile.iter().sum::<f64>() / n as f64;
    let signs: Vec<bool> = profile
        .iter()
        .filter(|v| **v != mean)
        .map(|v| *v > mean)
        .collect();
    let changes = (0..signs.len())
        .filter(|&i| signs[i] != signs[(i + 1) % signs.len()])
        .count();
    changes / 2
}

/// Classifies rings `(radius, ζ at equally spaced azimuths)`, in increasing
/// radius, all within the zone's radial range; `lambda_bar` is the substrate
/// wavelength `2π(B/K)^{1/4}` (eq. 4.25). `None` when no ring carries an
/// amplitude.
pub fn classify_rings(
    rings: &[(f64, Vec<f64>)],
    lambda_bar: f64,
    opt: &DefectOptions,
) -> Option<DefectReport> {
    let rms = |p: &[f64]| {
        let mean = p.iter().sum::<f64>() / p.len().max(1) as f64;
        (p.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / p.len().max(1) as f64).sqrt()
    };
    let amps: Vec<f64> = rings.iter().map(|(_, p)| rms(p)).collect();
    let top = amps.iter().copied().fold(0.0f64, f64::max);
    if !(top > 0.0) {
        return None;
    }
    let zone: Vec<usize> = (0..rings.len())
        .filter(|&k| amps[k] >= opt.zone_fraction * top)
        .collect();
    let (first, last) = (zone[0], zone[zone.len() - 1]);
    let m: Vec<usize> = zone
        .iter()
        .map(|&k| {
            let p = &rings[k].1;
            let mean = p.iter().sum::<f64>() / p.len() as f64;
            let c: Vec<f64> = p.iter().map(|v| v - mean).collect();
            dominant(&amplitudes(&c), 1).map_or(0, |q| q.k)
        })
        .collect();
    let r: Vec<f64> = zone.iter().map(|&k| rings[k].0).collect();
    let tracking = if zone.len() >= 2 {
        let nr = r.len() as f64;
        let (rm, mm) = (
            r.iter().sum::<f64>() / nr,
            m.iter().map(|&v| v as f64).sum::<f64>() / nr,
        );
        let sxy: f64 = r
            .iter()
            .zip(&m)
            .map(|(a, &b)| (a - rm) * (b as f64 - mm))
            .sum();
        let sxx: f64 = r.iter().map(|a| (a - rm).powi(2)).sum();
        if sxx > 0.0 {
            (sxy / sxx) / (2.0 * PI / lambda_bar)
        } else {
            f64::NAN
        }
    } else {
        f64::NAN
    };
    // terminations between consecutive zone rings (only rings inside the
    // zone, in radius order; a gap in the zone does not count)
    let counts: Vec<usize> = zone.iter().map(|&k| crossing_count(&rings[k].1)).collect();
    let terminations = counts
        .windows(2)
        .zip(zone.windows(2))
        .filter(|(_, k)| k[1] == k[0] + 1)
        .map(|(c, _)| c[0].abs_diff(c[1]))
        .sum();
    let mut sorted = m.clone();
    sorted.sort_unstable();
    let (mut mode, mut best, mut run) = (sorted[0], 0, 0);
    for i in 0..sorted.len() {
        run = if i > 0 && sorted[i] == sorted[i - 1] {
            run + 1
        } else {
            1
        };
        if run > best {
            (best, mode) = (run, sorted[i]);
        }
    }
    let predicted = (rings[first].0, rings[last].0);
    let m_substrate = (
        2.0 * PI * predicted.0 / lambda_bar,
        2.0 * PI * predicted.1 / lambda_bar,
    );
    let needed = (opt.termination_fraction * (m_substrate.1 - m_substrate.0))
        .max(opt.min_terminations as f64);
    let rich = terminations as f64 >= needed;
    Some(DefectReport {
        regime: if rich {
            Regime::DefectRich
        } else {
            Regime::DefectFree
        },
        zone: predicted,
        rings: zone.len(),
        m_range: (sorted[0], sorted[sorted.len() - 1]),
        m_ends: (m[0], m[m.len() - 1]),
        m_substrate,
        tracking,
        terminations,
        constant_fraction: m.iter().filter(|&&v| v == mode).count() as f64 / m.len() as f64,
        per_ring: zone
            .iter()
            .enumerate()
            .map(|(i, &k)| (rings[k].0, m[i], counts[i], amps[k]))
            .collect(),
    })
}

/// [`classify_rings`] on every mesh ring of `lame` at full coordinates `x`
/// with `r <= r_max` (default the tension-field extent `τR_in/2`).
pub fn classify(
    lame: &Lame,
    x: &[f64],
    r_max: Option<f64>,
    opt: &DefectOptions,
) -> Option<DefectReport> {
    let s = &lame.scene;
    let r_max = r_max.unwrap_or_else(|| super::theory::tension_field_extent(s.r_in, s.tau()));
    let rings: Vec<(f64, Vec<f64>)> = (0..lame.rings.len())
        .filter(|&k| lame.rings[k].radius <= r_max)
        .map(|k| (lame.rings[k].radius, lame.ring_profile(x, k)))
        .collect();
    let lambda = super::theory::substrate_wavelength(s.bending, s.substrate);
    classify_rings(&rings, lambda, opt)
}

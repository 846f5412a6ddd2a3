//! Wrinkle-pattern analysis of a (relaxed) state: `m(r)` from the spectrum of
//! `ζ(θ)` on mesh rings, the wrinkle extent `L`, and `l_∥` from two-peak spectra.
//!
//! `ζ(θ)` at radius `r` is read at the nodes of the ring nearest `r` (equally
//! spaced in rest azimuth: no interpolation; the in-plane displacements are
//! `O(γ/Y)` and do not change the count). The ring mean is removed first.
//!
//! **Wrinkle extent.** Two estimates: `L_amp`, the outermost ring whose RMS
//! wrinkle amplitude is at least `extent_fraction` of the largest; and
//! `L_stress`, the first radius (from `R_in` outwards) where the hoop stress
//! averaged over a ring band turns positive: tension-field theory has
//! `σ_θθ ≈ 0` (slightly negative at finite bendability) inside the wrinkled
//! zone and `σ_θθ > 0` outside, with `L = τR_in/2` (eqs. 4.9–4.10).

use super::spectrum::{amplitudes, dominant, two_peaks, TwoPeaks};
use super::Lame;

/// Options of [`analyse`].
#[derive(Clone, Debug, PartialEq)]
pub struct PatternOptions {
    /// Radii as multiples of `R_in` where `m(r)` is reported (default 1.02 … 2.4).
    pub radii: Vec<f64>,
    /// `L_amp` threshold: fraction of the largest ring RMS amplitude (default 0.1).
    pub extent_fraction: f64,
    /// Weaker/stronger amplitude ratio needed for a two-peak reading (default 0.5).
    pub two_peak_ratio: f64,
}

impl Default for PatternOptions {
    fn default() -> Self {
        Self {
            radii: vec![
                1.02, 1.05, 1.1, 1.15, 1.2, 1.3, 1.4, 1.5, 1.6, 1.8, 2.0, 2.2, 2.4,
            ],
            extent_fraction: 0.1,
            two_peak_ratio: 0.5,
        }
    }
}

/// The spectrum of one ring.
#[derive(Clone, Debug, PartialEq)]
pub struct RingSpectrum {
    /// Ring radius.
    pub radius: f64,
    /// Dominant index (wrinkle number) `k >= 1`.
    pub wrinkle_number: usize,
    /// Its amplitude.
    pub amplitude: f64,
    /// RMS of `ζ − mean` on the ring.
    pub rms: f64,
    /// Two-peak reading, when the spectrum has two strong peaks.
    pub two_peaks: Option<TwoPeaks>,
    /// The amplitude spectrum `A[k]`, `k = 0..=n/2`.
    pub spectrum: Vec<f64>,
    /// The profile `ζ(θ_i) − mean` at the ring's nodes (azimuth `2π(i + shift)/n`).
    pub profile: Vec<f64>,
}

/// The result of [`analyse`].
#[derive(Clone, Debug, PartialEq)]
pub struct WrinklePattern {
    /// Spectra at the requested radii (rings inside the mesh, duplicates removed).
    pub rings: Vec<RingSpectrum>,
    /// Largest ring RMS amplitude.
    pub max_rms: f64,
    /// Radius of that ring.
    pub max_rms_radius: f64,
    /// `L_amp` (see the module docs).
    pub extent_amplitude: f64,
    /// `L_stress` (see the module docs), `None` if the hoop stress never turns positive.
    pub extent_stress: Option<f64>,
    /// Tension-field theory `τ R_in / 2`.
    pub extent_theory: f64,
    /// `(r, mean σ_θθ)` in ring bands (for plots).
    pub hoop_stress: Vec<(f64, f64)>,
}

/// Spectrum of ring `k` of `lame` at full coordinates `x`.
pub fn ring_spectrum(lame: &Lame, x: &[f64], k: usize, two_peak_ratio: f64) -> RingSpectrum {
    let mut prof = lame.ring_profile(x, k);
    let mean = prof.iter().sum::<f64>() / prof.len() as f64;
    prof.iter_mut().for_each(|v| *v -= mean);
    let rms = (prof.iter().map(|v| v * v).sum::<f64>() / prof.len() as f64).sqrt();
    let spectrum = amplitudes(&prof);
    let peak = dominant(&spectrum, 1);
    RingSpectrum {
        radius: lame.rings[k].radius,
        wrinkle_number: peak.map_or(0, |p| p.k),
        amplitude: peak.map_or(0.0, |p| p.amplitude),
        rms,
        two_peaks: two_peaks(&spectrum, 1, two_peak_ratio),
        spectrum,
        profile: prof,
    }
}

/// Analyses the wrinkle pattern of `lame` at full coordinates `x`.
pub fn analyse(lame: &Lame, x: &[f64], opt: &PatternOptions) -> WrinklePattern {
    let r_in = lame.scene.r_in;
    let rms: Vec<f64> = (0..lame.rings.len())
        .map(|k| {
            let p = lame.ring_profile(x, k);
            let mean = p.iter().sum::<f64>() / p.len() as f64;
            (p.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / p.len() as f64).sqrt()
        })
        .collect();
    let (kmax, max_rms) = rms
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or((0, 0.0), |(k, &v)| (k, v));
    let kext = rms
        .iter()
        .rposition(|&v| v >= opt.extent_fraction * max_rms)
        .unwrap_or(0);
    let mut ks: Vec<usize> = opt
        .radii
        .iter()
        .filter(|&&f| f * r_in <= lame.scene.r_out)
        .map(|&f| lame.ring_near(f * r_in))
        .collect();
    ks.dedup();
    let rings = ks
        .iter()
        .map(|&k| ring_spectrum(lame, x, k, opt.two_peak_ratio))
        .collect();

    // hoop stress in bands between consecutive rings
    let stresses = lame.triangle_stresses(x);
    let nb = lame.rings.len() - 1;
    let mut sum = vec![0.0; nb];
    let mut cnt = vec![0usize; nb];
    for s in &stresses {
        let b = lame.rings.partition_point(|ring| ring.radius <= s.r);
        if b >= 1 && b - 1 < nb {
            sum[b - 1] += s.s_tt;
            cnt[b - 1] += 1;
        }
    }
    let hoop: Vec<(f64, f64)> = (0..nb)
        .filter(|&b| cnt[b] > 0)
        .map(|b| {
            (
                0.5 * (lame.rings[b].radius + lame.rings[b + 1].radius),
                sum[b] / cnt[b] as f64,
            )
        })
        .collect();
    let extent_stress = hoop.iter().position(|&(_, s)| s > 0.0).and_then(|i| {
        if i == 0 {
            return None;
        }
        let ((r0, s0), (r1, s1)) = (hoop[i - 1], hoop[i]);
        Some(r0 + (r1 - r0) * (-s0) / (s1 - s0))
    });
    WrinklePattern {
        rings,
        max_rms,
        max_rms_radius: lame.rings[kmax].radius,
        extent_amplitude: lame.rings[kext].radius,
        extent_stress,
        extent_theory: super::theory::tension_field_extent(r_in, lame.scene.tau()),
        hoop_stress: hoop,
    }
}

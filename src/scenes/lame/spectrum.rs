//! Wrinkle counting: the amplitude spectrum of `ζ(θ)` sampled at `n` equally
//! spaced azimuths, by a direct real DFT.
//!
//! Why a direct DFT and not an FFT crate: the samples are the nodes of one
//! mesh ring (a few hundred to a few thousand, any `n`, not a power of two),
//! the spectrum is needed at a handful of radii per state, and `O(n²)` with a
//! twiddle table costs well under a millisecond for `n = 1000` — less than
//! gathering the samples. It keeps the library free of a dependency for it.
//!
//! Amplitudes are normalised so that `a cos(kθ + φ)` has amplitude `a` at
//! index `k` (`0 < k < n/2`); index `k` is the number of wrinkles
//! (wavelengths around the circle).
//!
//! **Two-peak analysis** (thesis eqs. 4.34–4.38). An amplitude-modulated
//! profile `cos(2πrθ/λ) cos(πrθ/l_∥)` (carrier wavelength `λ`, defect-free
//! zones of arc length `l_∥` between amplitude nodes) has two peaks at
//! `k₁,₂ = 2πr/λ ∓ πr/l_∥`, so `l_∥/λ = (k₁ + k₂)/(2(k₂ − k₁))` (eq. 4.38)
//! and `l_∥ = 2πr/(k₂ − k₁)`. Eqs. 4.36–4.37 print the peak positions as
//! `r/λ ∓ r/(2l_∥)`, i.e. divided by 2π (cycles per radian); eq. 4.38, a
//! ratio, is the same either way.

// `!(a < b)` deliberately treats NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::f64::consts::PI;

/// Amplitude spectrum of real samples `ζ(2π j / n)`, `j = 0..n`: `A[k]` for
/// `k = 0..=n/2` (`A[0]` = |mean|; Nyquist bin not doubled).
pub fn amplitudes(samples: &[f64]) -> Vec<f64> {
    let n = samples.len();
    if n == 0 {
        return Vec::new();
    }
    let table: Vec<(f64, f64)> = (0..n)
        .map(|j| (2.0 * PI * j as f64 / n as f64).sin_cos())
        .collect();
    (0..=n / 2)
        .map(|k| {
            let (mut re, mut im) = (0.0, 0.0);
            let mut idx = 0usize;
            for &s in samples {
                let (sn, cs) = table[idx];
                re += s * cs;
                im -= s * sn;
                idx += k;
                if idx >= n {
                    idx -= n;
                }
            }
            let scale = if k == 0 || 2 * k == n { 1.0 } else { 2.0 };
            scale * re.hypot(im) / n as f64
        })
        .collect()
}

/// A peak of an amplitude spectrum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Index `k` (number of wrinkles around the circle).
    pub k: usize,
    /// Amplitude (units of ζ).
    pub amplitude: f64,
}

/// The largest amplitude at index `k >= k_min` (`None` for a spectrum shorter than that).
pub fn dominant(spectrum: &[f64], k_min: usize) -> Option<Peak> {
    spectrum
        .iter()
        .enumerate()
        .skip(k_min)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, &amplitude)| Peak { k, amplitude })
}

/// Local maxima (`A[k−1] < A[k] >= A[k+1]`) at `k >= k_min`, largest first.
pub fn peaks(spectrum: &[f64], k_min: usize) -> Vec<Peak> {
    let mut out: Vec<Peak> = (k_min.max(1)..spectrum.len())
        .filter(|&k| {
            spectrum[k] > spectrum[k - 1] && spectrum.get(k + 1).is_none_or(|&n| spectrum[k] >= n)
        })
        .map(|k| Peak {
            k,
            amplitude: spectrum[k],
        })
        .collect();
    out.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    out
}

/// The two-peak reading of a spectrum (eqs. 4.34–4.38).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoPeaks {
    /// Lower peak index `k₁`.
    pub k1: usize,
    /// Upper peak index `k₂`.
    pub k2: usize,
    /// Amplitude of the weaker peak over the stronger one (≤ 1).
    pub ratio: f64,
    /// `l_∥/λ = (k₁ + k₂)/(2(k₂ − k₁))` (eq. 4.38).
    pub l_par_over_lambda: f64,
}

impl TwoPeaks {
    /// `l_∥ = 2π r / (k₂ − k₁)` at radius `r` (length).
    pub fn l_par(&self, r: f64) -> f64 {
        2.0 * PI * r / (self.k2 - self.k1) as f64
    }
    /// Carrier wavelength `λ = 4π r / (k₁ + k₂)` at radius `r` (length).
    pub fn wavelength(&self, r: f64) -> f64 {
        4.0 * PI * r / (self.k1 + self.k2) as f64
    }
}

/// The two strongest local maxima at `k >= k_min` when the weaker is at least
/// `min_ratio` of the stronger (the thesis reads `l_∥` only from spectra "with
/// two strong peaks"), else `None`.
pub fn two_peaks(spectrum: &[f64], k_min: usize, min_ratio: f64) -> Option<TwoPeaks> {
    let p = peaks(spectrum, k_min);
    let (a, b) = (p.first()?, p.get(1)?);
    let ratio = b.amplitude / a.amplitude;
    if !(ratio >= min_ratio) {
        return None;
    }
    let (k1, k2) = (a.k.min(b.k), a.k.max(b.k));
    Some(TwoPeaks {
        k1,
        k2,
        ratio,
        l_par_over_lambda: (k1 + k2) as f64 / (2.0 * (k2 - k1) as f64),
    })
}

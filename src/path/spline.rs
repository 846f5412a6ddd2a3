//! Natural cubic splines through many coordinates at once, used to
//! redistribute string images at equal arc length.

use crate::error::{DsmError, Result};

/// Redistributes `images` (`n + 1 >= 3` points of equal length) at equal
/// arc-length spacing along the natural cubic spline through them,
/// parametrised by cumulative chord length. The end images are unchanged.
pub fn reparametrise_equal_arc(images: &mut [Vec<f64>]) -> Result<()> {
    let n = images.len() - 1;
    let mut s = vec![0.0; n + 1];
    for i in 1..=n {
        let d: f64 = images[i]
            .iter()
            .zip(&images[i - 1])
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        if !(d > 0.0) {
            return Err(DsmError::invalid(format!(
                "images {} and {i} coincide: cannot reparametrise the string",
                i - 1
            )));
        }
        s[i] = s[i - 1] + d;
    }
    let targets: Vec<f64> = (0..=n).map(|i| s[n] * i as f64 / n as f64).collect();
    let dim = images[0].len();
    // natural spline: M_0 = M_n = 0, for i = 1..n-1:
    // h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (Δ_i − Δ_{i−1})
    let h: Vec<f64> = (0..n).map(|i| s[i + 1] - s[i]).collect();
    let k = n - 1; // unknowns
                   // Thomas factorisation of the tridiagonal matrix (shared by all coordinates)
    let mut cprime = vec![0.0; k];
    let mut denom = vec![0.0; k];
    for j in 0..k {
        let i = j + 1;
        let (a, b, c) = (h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]);
        let d = if j == 0 { b } else { b - a * cprime[j - 1] };
        denom[j] = d;
        cprime[j] = c / d;
    }
    let old: Vec<Vec<f64>> = images.to_vec();
    let mut mvals = vec![0.0; n + 1];
    let mut rhs = vec![0.0; k];
    // locate each target's interval once
    let seg: Vec<usize> = targets
        .iter()
        .map(|&t| (0..n).find(|&i| t <= s[i + 1]).unwrap_or(n - 1))
        .collect();
    for q in 0..dim {
        for j in 0..k {
            let i = j + 1;
            let r =
                6.0 * ((old[i + 1][q] - old[i][q]) / h[i] - (old[i][q] - old[i - 1][q]) / h[i - 1]);
            let a = h[i - 1];
            rhs[j] = if j == 0 {
                r / denom[0]
            } else {
                (r - a * rhs[j - 1]) / denom[j]
            };
        }
        for j in (0..k).rev() {
            let next = if j + 1 < k { rhs[j + 1] } else { 0.0 };
            rhs[j] -= cprime[j] * next;
        }
        mvals[0] = 0.0;
        mvals[n] = 0.0;
        mvals[1..n].copy_from_slice(&rhs);
        for p in 1..n {
            let i = seg[p];
            let (t0, t1) = (targets[p] - s[i], s[i + 1] - targets[p]);
            let hi = h[i];
            let (y0, y1) = (old[i][q], old[i + 1][q]);
            images[p][q] = mvals[i] * t1 * t1 * t1 / (6.0 * hi)
                + mvals[i + 1] * t0 * t0 * t0 / (6.0 * hi)
                + (y0 / hi - mvals[i] * hi / 6.0) * t1
                + (y1 / hi - mvals[i + 1] * hi / 6.0) * t0;
        }
    }
    Ok(())
}

//! Reading a relaxed band: its interior local maxima (every one seeds a
//! saddle search, not only the highest) and its direction at an image.

/// The interior local maxima of an energy profile `e` (images `1..m`, ends
/// excluded): `e[k] > e[k − 1]` and `e[k] >= e[k + 1]` (the first image of
/// a plateau), highest first (ties: lower index first).
pub fn interior_maxima(e: &[f64]) -> Vec<usize> {
    let m = e.len().saturating_sub(1);
    let mut k: Vec<usize> = (1..m)
        .filter(|&k| e[k] > e[k - 1] && e[k] >= e[k + 1])
        .collect();
    k.sort_by(|&a, &b| e[b].total_cmp(&e[a]).then(a.cmp(&b)));
    k
}

/// The band's direction at interior image `k` (0-based): image `k + 1`
/// minus image `k − 1`.
pub fn band_tangent(images: &[Vec<f64>], k: usize) -> Vec<f64> {
    images[k + 1]
        .iter()
        .zip(&images[k - 1])
        .map(|(p, q)| p - q)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maxima_of_hand_made_profiles() {
        assert_eq!(interior_maxima(&[0.0, 1.0, 0.5, 2.0, 1.0, 3.0]), vec![3, 1]);
        // monotonic: none; plateau: its first image
        assert!(interior_maxima(&[0.0, 1.0, 2.0]).is_empty());
        assert_eq!(interior_maxima(&[0.0, 1.0, 1.0, 0.0]), vec![1]);
        assert!(interior_maxima(&[1.0, 0.0]).is_empty());
    }
}

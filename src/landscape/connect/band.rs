//! Reading a relaxed band: its interior local maxima (every prominent one
//! seeds a saddle search, not only the highest), its dips, its direction at
//! an image, and its coinciding images (the generic band helpers the
//! engine and the cylinder's design barriers share).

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

/// The prominence of image `k` in the profile `e`: how far it stands above
/// the higher of the lowest points between it and the nearest higher image
/// (or the profile's end) on each side, as a summit's topographic prominence.
pub fn prominence(e: &[f64], k: usize) -> f64 {
    let lowest_until_higher = |range: &mut dyn Iterator<Item = usize>| {
        let mut low = e[k];
        for j in range {
            if e[j] > e[k] {
                break;
            }
            low = low.min(e[j]);
        }
        low
    };
    let left = lowest_until_higher(&mut (0..k).rev());
    let right = lowest_until_higher(&mut (k + 1..e.len()));
    e[k] - left.max(right)
}

/// The maxima of [`interior_maxima`] worth a saddle search: the highest
/// always, the others only when their [`prominence`] is at least `tol`. A
/// band relaxed to a loose tolerance carries bumps of 1e-5 E_r beside its
/// ends (images bunched where the path meets a minimum); each costs a full
/// failed search (measured: 53 s of a 78 s cylinder attempt) and could only
/// give a saddle that the duplicate tolerance cannot tell from its minimum.
pub fn significant_maxima(e: &[f64], tol: f64) -> Vec<usize> {
    let mut all = interior_maxima(e).into_iter();
    let mut kept: Vec<usize> = all.next().into_iter().collect();
    kept.extend(all.filter(|&k| prominence(e, k) >= tol));
    kept
}

/// The interior local minima of the profile `e` worth relaxing: `e[k] <
/// e[k − 1]` and `e[k] <= e[k + 1]`, at least `tol` deep (the
/// [`prominence`] of the inverted profile), not beside an end (images
/// `2..=m − 2` of `m + 1`), lowest first (ties: lower index first). A band
/// that dips between its ends passes through another basin; its minimum is
/// a stepping stone for the gap search. A dip beside an end is left out:
/// there the relaxed band bunches its images in the end's own basin, and on
/// the cylinder the one such dip relaxed gave a lattice-shifted copy of the
/// end that the survey then could not connect in its time.
pub fn significant_minima(e: &[f64], tol: f64) -> Vec<usize> {
    let inverted: Vec<f64> = e.iter().map(|v| -v).collect();
    let m = e.len().saturating_sub(1);
    interior_maxima(&inverted)
        .into_iter()
        .filter(|&k| k >= 2 && k + 2 <= m && prominence(&inverted, k) >= tol)
        .collect()
}

/// True when the energy profile `e` spans at most `tol` (`max − min ≤
/// tol`; an empty profile is flat, one with a NaN entry never is).
pub fn flat(e: &[f64], tol: f64) -> bool {
    let hi = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = e.iter().copied().fold(f64::INFINITY, f64::min);
    e.is_empty() || (!e.iter().any(|v| v.is_nan()) && hi - lo <= tol)
}

/// The image beside the band's end when that end is the band's highest
/// image (its barrier then lies within the first interval, unresolved):
/// 1 or `m − 1` for a profile of `m + 1 ≥ 3` images, else `None`.
pub fn end_neighbour(e: &[f64]) -> Option<usize> {
    let m = e.len().checked_sub(1).filter(|&m| m >= 2)?;
    let top = (0..=m).fold(0, |b, k| if e[k] > e[b] { k } else { b });
    match top {
        0 => Some(1),
        t if t == m => Some(m - 1),
        _ => None,
    }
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

/// `band` without the states that lie within `tol` (Euclidean distance) of
/// the previous kept one; the last state always ends the band (it replaces a
/// coinciding predecessor), so both ends are kept.
pub fn drop_coincident(band: &[Vec<f64>], tol: f64) -> Vec<Vec<f64>> {
    let mut kept: Vec<Vec<f64>> = Vec::with_capacity(band.len());
    for (k, im) in band.iter().enumerate() {
        let close = kept.last().is_some_and(|p: &Vec<f64>| {
            p.iter()
                .zip(im)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
                < tol
        });
        if !close {
            kept.push(im.clone());
        } else if k == band.len() - 1 {
            *kept.last_mut().expect("kept") = im.clone();
        }
    }
    kept
}

/// The first interior image `k` of an energy profile `e` that is a local
/// minimum lying more than `tol` below the highest energy on each side of it
/// (where a band is split at an intermediate minimum).
pub fn interior_minimum(e: &[f64], tol: f64) -> Option<usize> {
    let m = e.len().checked_sub(1)?;
    (1..m).find(|&k| {
        let left = e[..k].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let right = e[k + 1..].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        e[k] <= e[k - 1] && e[k] <= e[k + 1] && left - e[k] > tol && right - e[k] > tol
    })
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

    /// Prominences computed by hand: the bump at 4 (0.30) has the valley
    /// 0.20 on its left (before the higher image 1) and 0.28 on its right
    /// (before the higher image 6), so it stands 0.02 above the higher
    /// valley; the summit at 1 stands 0.8 over 0.2; with tol 0.1 the bump
    /// goes, and the highest maximum stays even when it is not prominent.
    #[test]
    fn prominent_maxima_of_hand_made_profiles() {
        let e = [0.0, 1.0, 0.2, 0.25, 0.3, 0.28, 2.0, 0.01];
        assert!((prominence(&e, 4) - 0.02).abs() < 1e-12);
        assert!((prominence(&e, 1) - 0.8).abs() < 1e-12);
        assert!((prominence(&e, 6) - 2.0 + 0.01).abs() < 1e-12);
        assert_eq!(interior_maxima(&e), vec![6, 1, 4]);
        assert_eq!(significant_maxima(&e, 0.1), vec![6, 1]);
        assert_eq!(significant_maxima(&e, 0.01), vec![6, 1, 4]);
        // a lone shallow maximum is still searched
        assert_eq!(significant_maxima(&[0.0, 1e-9, 0.0], 1.0), vec![1]);
    }

    /// The dips of a hand-made profile, depths by hand: the one at 2 (0.2)
    /// has 1.0 on its left and 2.0 on its right, so it is 0.8 deep; the one
    /// at 5 (0.27) rises only to 0.3 on its left before a lower image, so
    /// it is 0.03 deep.
    #[test]
    fn significant_minima_of_hand_made_profiles() {
        let e = [0.0, 1.0, 0.2, 0.25, 0.3, 0.27, 2.0, 0.01];
        assert_eq!(significant_minima(&e, 0.01), vec![2, 5]);
        assert_eq!(significant_minima(&e, 0.05), vec![2]);
        // a monotonic band and a band with a single maximum have none
        assert!(significant_minima(&[0.0, 1.0, 2.0], 0.0).is_empty());
        assert!(significant_minima(&[0.0, 1.0, 0.5], 0.0).is_empty());
        // a dip beside an end is left out
        assert!(significant_minima(&[1.0, 0.0, 2.0, 3.0, 4.0], 0.1).is_empty());
        assert!(significant_minima(&[4.0, 3.0, 2.0, 0.0, 1.0], 0.1).is_empty());
        assert_eq!(significant_minima(&[4.0, 3.0, 0.0, 2.0, 1.0], 0.1), vec![2]);
    }

    /// A band falling from its first image is searched beside that end, one
    /// rising to its last beside the last; an interior top or a band of two
    /// images gives none.
    #[test]
    fn end_neighbours_of_hand_made_profiles() {
        assert_eq!(end_neighbour(&[3.0, 2.0, 2.5, 1.0]), Some(1));
        assert_eq!(end_neighbour(&[0.0, 1.0, 0.5, 2.0]), Some(2));
        assert_eq!(end_neighbour(&[0.0, 3.0, 1.0]), None);
        assert_eq!(end_neighbour(&[1.0, 0.0]), None);
    }

    /// Hand-made profiles: a dip of 0.5 between maxima 2 and 3 is found at its
    /// index; a dip shallower than the tolerance, a monotone profile and a
    /// too-short profile give none.
    #[test]
    fn interior_minimum_of_hand_made_profiles() {
        assert_eq!(interior_minimum(&[0.0, 2.0, 1.5, 3.0, 0.0], 0.4), Some(2));
        assert_eq!(interior_minimum(&[0.0, 2.0, 1.5, 3.0, 0.0], 0.6), None);
        assert_eq!(interior_minimum(&[0.0, 1.0, 2.0, 3.0], 0.0), None);
        assert_eq!(interior_minimum(&[1.0], 0.0), None);
        assert_eq!(interior_minimum(&[], 0.0), None);
    }

    /// States within the tolerance of the previous kept one are dropped; the
    /// last state replaces a coinciding predecessor, so both ends survive.
    #[test]
    fn drop_coincident_keeps_both_ends() {
        let band = vec![
            vec![0.0],
            vec![1e-6],
            vec![1.0],
            vec![2.0],
            vec![2.0 + 1e-6],
        ];
        assert_eq!(
            drop_coincident(&band, 1e-3),
            vec![vec![0.0], vec![1.0], vec![2.0 + 1e-6]]
        );
    }

    /// Spans by hand; a NaN entry is never flat.
    #[test]
    fn flat_profiles_by_hand() {
        assert!(flat(&[1.0, 3.0, -0.5, 2.0], 3.5));
        assert!(!flat(&[1.0, 3.0, -0.5, 2.0], 3.4));
        assert!(flat(&[2.0], 0.0) && flat(&[], 0.0));
        assert!(!flat(&[0.0, f64::NAN, 0.0], 1.0));
        assert!(!flat(&[f64::NAN], 1.0));
    }
}

//! [`StationaryPoint`]: the one result type of the saddle searches — the
//! hybrid eigenvector-following search ([`super::hybrid`]), and, by
//! conversion, Newton–Raphson refinement ([`super::refine::Refined`]) and
//! eigenvector following ([`super::follow::Followed`]).

use super::follow::Followed;
use super::refine::Refined;

/// A stationary point found by a saddle search, with how it was checked and
/// what it cost.
#[derive(Clone, Debug, PartialEq)]
pub struct StationaryPoint {
    /// The point (length `dim`).
    pub x: Vec<f64>,
    /// Its energy.
    pub energy: f64,
    /// `max|g_i|` at `x`.
    pub grad_max: f64,
    /// Number of negative Hessian eigenvalues found at `x` (1 for a
    /// first-order saddle).
    pub index: usize,
    /// The lowest Hessian eigenvalues (or Ritz values) found at `x`, ascending.
    pub lowest: Vec<f64>,
    /// Unit eigenvector of the lowest eigenvalue (the saddle's unstable
    /// mode), when known.
    pub mode: Option<Vec<f64>>,
    /// True when the search converged (`grad_max` within its tolerance) on
    /// a first-order saddle confirmed by its index check.
    pub converged: bool,
    /// Outer iterations of the search.
    pub iterations: usize,
    /// Value-and-gradient calls spent (0 for the searches that do not count,
    /// i.e. points converted from [`Refined`] and [`Followed`]).
    pub gradient_calls: usize,
    /// Hessian-vector products spent (0 when not counted, as above).
    pub hvps: usize,
}

impl StationaryPoint {
    /// True for exactly one negative eigenvalue.
    pub fn is_first_order_saddle(&self) -> bool {
        self.index == 1
    }
}

impl From<Refined> for StationaryPoint {
    /// `converged` is the refinement's gradient test and a first-order index.
    fn from(r: Refined) -> Self {
        Self {
            converged: r.converged && r.saddle.is_first_order_saddle(),
            index: r.saddle.negative,
            lowest: r.saddle.lowest,
            x: r.x,
            energy: r.energy,
            grad_max: r.grad_max,
            mode: None,
            iterations: r.iterations,
            gradient_calls: 0,
            hvps: 0,
        }
    }
}

impl From<Followed> for StationaryPoint {
    fn from(f: Followed) -> Self {
        Self {
            converged: f.converged,
            index: f.saddle.negative,
            lowest: f.saddle.lowest,
            x: f.x,
            energy: f.energy,
            grad_max: f.grad_max,
            mode: f.mode.map(|m| m.vector),
            iterations: f.iterations,
            gradient_calls: 0,
            hvps: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::saddle::SaddleCheck;

    fn check(negative: usize) -> SaddleCheck {
        SaddleCheck {
            negative,
            lowest: vec![-1.0, 2.0],
            scale: 2.0,
            method: "dense",
        }
    }

    #[test]
    fn refined_and_followed_convert_field_by_field() {
        let r = Refined {
            x: vec![1.0, 2.0],
            energy: 3.0,
            grad_max: 1e-9,
            iterations: 4,
            converged: true,
            saddle: check(2),
        };
        let p = StationaryPoint::from(r);
        assert_eq!(
            (p.x, p.energy, p.grad_max, p.iterations),
            (vec![1.0, 2.0], 3.0, 1e-9, 4)
        );
        // converged gradient but index 2: not a converged first-order saddle
        assert_eq!((p.index, p.converged, p.mode), (2, false, None));
        assert_eq!(p.lowest, vec![-1.0, 2.0]);
        let f = Followed {
            x: vec![0.5],
            energy: -1.0,
            grad_max: 1e-10,
            iterations: 7,
            converged: true,
            saddle: check(1),
            mode: Some(crate::path::saddle::Mode {
                value: -1.0,
                vector: vec![1.0],
            }),
        };
        let p = StationaryPoint::from(f);
        assert!(p.converged && p.is_first_order_saddle());
        assert_eq!(p.mode, Some(vec![1.0]));
        assert_eq!((p.gradient_calls, p.hvps), (0, 0));
    }
}

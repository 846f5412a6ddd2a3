//! [`StationaryPoint`]: the one result type of the saddle searches — the
//! hybrid eigenvector-following search ([`super::hybrid`]), Newton–Raphson
//! refinement ([`super::refine::refine`]) and eigenvector following on the
//! exact Hessian ([`super::follow::follow`]).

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
    /// Value-and-gradient calls spent (0 for the searches that do not count
    /// them: [`super::refine::refine`] and [`super::follow::follow`]).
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

//! Analytic landscapes of the connection tests, each with its stationary
//! points in closed form (the derivations are in the doc comments).
#![allow(dead_code)]

use dsm::mesh::XorShift;
use dsm::solve::Objective;
use dsm::Result;
use nalgebra::{DMatrix, DVector};

/// `E(x) = Σ_i s_i (y_i² − 1)²` with `y = Q x`, `Q` a random orthogonal
/// matrix and scales `s_i ∈ [1, 1 + spread]`: uncoupled double wells seen
/// in rotated coordinates. `∂E/∂y_i = 4 s_i y_i (y_i² − 1)` vanishes at
/// `y_i ∈ {−1, 0, 1}`, so the stationary points are `x = Qᵀ y` with every
/// `y_i` one of these, of energy `Σ_{y_i = 0} s_i`; the Hessian is
/// `Qᵀ diag(s_i (12 y_i² − 4)) Q`, so the index is the number of zero
/// `y_i`. At a minimum all `n` eigenvalues lie in `[8, 8 (1 + spread)]`: a
/// dense cluster, and at a band top crossing `k` wells at once the `k`
/// unstable ones (≈ −4 s_i) are another.
pub struct Wells {
    pub n: usize,
    pub s: Vec<f64>,
    /// Row-major `n × n` orthogonal matrix.
    pub q: DMatrix<f64>,
}

impl Wells {
    pub fn new(n: usize, spread: f64, seed: u64) -> Self {
        let mut rng = XorShift::new(seed);
        let s = (0..n).map(|_| 1.0 + spread * rng.next_f64()).collect();
        let a = DMatrix::from_fn(n, n, |_, _| rng.next_f64() - 0.5);
        Self {
            n,
            s,
            q: a.qr().q(),
        }
    }
    /// `y = Q x`.
    pub fn y(&self, x: &[f64]) -> Vec<f64> {
        (&self.q * DVector::from_column_slice(x))
            .as_slice()
            .to_vec()
    }
    /// `x = Qᵀ y`.
    pub fn x(&self, y: &[f64]) -> Vec<f64> {
        (self.q.transpose() * DVector::from_column_slice(y))
            .as_slice()
            .to_vec()
    }
    /// The closed-form stationary point nearest `x` (every `y_i` rounded to
    /// −1, 0 or 1), its index and energy.
    pub fn nearest_stationary(&self, x: &[f64]) -> (Vec<f64>, usize, f64) {
        let y: Vec<f64> = self
            .y(x)
            .iter()
            .map(|v| v.round().clamp(-1.0, 1.0))
            .collect();
        let index = y.iter().filter(|v| **v == 0.0).count();
        let e = y
            .iter()
            .zip(&self.s)
            .filter(|(v, _)| **v == 0.0)
            .map(|(_, s)| s)
            .sum();
        (self.x(&y), index, e)
    }
    /// Dense Hessian `Qᵀ D Q`.
    pub fn hessian_dense(&self, x: &[f64]) -> DMatrix<f64> {
        let y = self.y(x);
        let d = DVector::from_iterator(
            self.n,
            y.iter().zip(&self.s).map(|(v, s)| s * (12.0 * v * v - 4.0)),
        );
        self.q.transpose() * DMatrix::from_diagonal(&d) * &self.q
    }
}

impl Objective for Wells {
    fn dim(&self) -> usize {
        self.n
    }
    fn value_gradient(&self, x: &[f64], g: &mut [f64]) -> Result<f64> {
        let y = self.y(x);
        let mut e = 0.0;
        let mut gy = vec![0.0; self.n];
        for i in 0..self.n {
            let t = y[i] * y[i] - 1.0;
            e += self.s[i] * t * t;
            gy[i] = 4.0 * self.s[i] * y[i] * t;
        }
        let gx = self.q.transpose() * DVector::from_vec(gy);
        g.copy_from_slice(gx.as_slice());
        Ok(e)
    }
    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        let y = self.y(x);
        let mut qv = &self.q * DVector::from_column_slice(v);
        for i in 0..self.n {
            qv[i] *= self.s[i] * (12.0 * y[i] * y[i] - 4.0);
        }
        out.copy_from_slice((self.q.transpose() * qv).as_slice());
        Ok(())
    }
}

/// Number of negative eigenvalues of a dense symmetric matrix, and its
/// eigenvalues ascending (nalgebra's symmetric eigen-decomposition).
pub fn dense_index(h: &DMatrix<f64>) -> (usize, Vec<f64>) {
    let mut ev: Vec<f64> = h
        .clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    ev.sort_by(|a, b| a.total_cmp(b));
    let scale = ev.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (ev.iter().filter(|v| **v < -1e-8 * scale).count(), ev)
}

/// Dense Hessian of any objective by central differences of its gradient
/// (step 1e-5; an independent second derivation for the objectives whose
/// Hessian is not written out).
pub fn fd_hessian(f: &dyn Objective, x: &[f64]) -> DMatrix<f64> {
    let n = f.dim();
    let h = 1e-5;
    let mut m = DMatrix::zeros(n, n);
    let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let mut xp = x.to_vec();
        let mut xm = x.to_vec();
        xp[j] += h;
        xm[j] -= h;
        f.value_gradient(&xp, &mut gp).unwrap();
        f.value_gradient(&xm, &mut gm).unwrap();
        for i in 0..n {
            m[(i, j)] = (gp[i] - gm[i]) / (2.0 * h);
        }
    }
    0.5 * (&m + m.transpose())
}

/// `f(x) = x⁶/6 − 0.3 x⁵ − 1.75 x⁴ + 1.5 x³ + 4.5 x²`, whose derivative
/// `f'(x) = x⁵ − 1.5 x⁴ − 7 x³ + 4.5 x² + 9 x = x (x + 1)(x + 2)(x − 1.5)(x − 3)`
/// vanishes at −2, −1, 0, 1.5, 3 (minima at −2, 0, 3; maxima at −1, 1.5).
pub fn valley_f(x: f64) -> f64 {
    x.powi(6) / 6.0 - 0.3 * x.powi(5) - 1.75 * x.powi(4) + 1.5 * x.powi(3) + 4.5 * x * x
}

/// `f'` of [`valley_f`] in product form (a second derivation of the expansion).
pub fn valley_df(x: f64) -> f64 {
    x * (x + 1.0) * (x + 2.0) * (x - 1.5) * (x - 3.0)
}

/// The curved valley `E(x, y) = f(x) + (y − x²/2)²` ([`valley_f`]):
/// `∂E/∂y = 2 (y − x²/2)` vanishes on the valley floor `y = x²/2`, where
/// `∂E/∂x = f'(x) − 2 x (y − x²/2) = f'(x)`. So the stationary points are
/// `(x₀, x₀²/2)` with `f'(x₀) = 0`, of energy `f(x₀)`; the Hessian there,
/// `[[f'' + 2 x₀², −2 x₀], [−2 x₀, 2]]`, has determinant `2 f''(x₀)`, so they
/// are minima at x₀ = −2, 0, 3 and first-order saddles at x₀ = −1 and 1.5.
/// The straight band from (−2, 2) to (3, 4.5) crosses the valley's wall
/// (at x = 0 it runs 3 above the floor), and the relaxed band has two
/// maxima, the lower one (x₀ = −1) not the highest.
pub fn valley() -> dsm::solve::FnObjective {
    dsm::solve::FnObjective::new(2, |p, g| {
        let (x, y) = (p[0], p[1]);
        let u = y - 0.5 * x * x;
        g[0] = x.powi(5) - 1.5 * x.powi(4) - 7.0 * x.powi(3) + 4.5 * x * x + 9.0 * x - 2.0 * x * u;
        g[1] = 2.0 * u;
        valley_f(x) + u * u
    })
}

/// A fresh, empty database directory under the system's temp dir.
pub fn tmp_db(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("dsm_connect_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

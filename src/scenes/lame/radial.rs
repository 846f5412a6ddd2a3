//! Independent reference for the buckling analysis: the 1-D radial
//! eigenproblem of a single Fourier mode `ζ = f(r) cos(mθ)` about the exact
//! Lamé prestress.
//!
//! **Derivation.** For a flat plate the Koiter bending energy is
//! `(D/2)[(1−ν) tr κ² + ν (tr κ)²]` with `κ = ∇∇ζ`; in polar components
//! `κ_rr = ζ_,rr`, `κ_θθ = ζ_,r/r + ζ_,θθ/r²`, `κ_rθ = ∂_r(ζ_,θ/r)` (the thesis's
//! eq. 4.20 prints `2∂²_rθ ζ`, which is neither the tensor component nor
//! dimensionally consistent with eq. 4.19). With `ζ = f cos mθ` (`m ≥ 1`) and
//! `∫cos² = ∫sin² = π`:
//!
//! `U_b = (πD/2) ∫ [(1−ν)(f''² + v² + 2m²w²) + ν(f'' + v)²] r dr`,
//! `v = f'/r − m² f/r²`, `w = f'/r − f/r²`;
//! `U_s = (πK/2) ∫ f² r dr` (substrate, eq. 4.17);
//! `U_g = (π/2) ∫ [σ_rr f'² + σ_θθ m² f²/r²] r dr` (the prestress working
//! through the out-of-plane part `½ζ_,iζ_,j` of the membrane strain).
//!
//! The second variation is `½fᵀ(A + λG)f` with `A` from `U_b + U_s` and `G`
//! from `U_g` at unit load (exact finite-annulus [`LameSolution`] stresses),
//! both edges free (natural boundary conditions, nothing imposed). `f` is
//! discretised by cubic Hermite elements (nodal `f`, `f'`; `C¹`, as the
//! fourth-order energy needs) on a geometrically graded grid, integrated by
//! 5-point Gauss–Legendre per element. `λ_c(m) = −1/μ_min` with `μ_min` the
//! most negative eigenvalue of `L⁻¹GL⁻ᵀ`, `A = LLᵀ` (dense; `A` is positive
//! definite for `K > 0`). The critical wrinkle number minimises `λ_c(m)`.

// `!(a < b)` deliberately treats NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::{DMatrix, DVector};

use super::buckling::Scaling;
use super::theory::LameSolution;
use crate::error::{DsmError, Result, Status};

/// The 1-D problem: geometry, moduli, prestress and grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialProblem {
    /// Bending modulus `D` (energy).
    pub bending: f64,
    /// Poisson ratio of the bending energy.
    pub poisson: f64,
    /// Substrate stiffness `K` (> 0).
    pub substrate: f64,
    /// The prestress at load factor 1 (and the radii).
    pub lame: LameSolution,
    /// Number of Hermite elements (default 160).
    pub elements: usize,
    /// Size of the first (innermost) element; sizes grow geometrically to `r_out`.
    pub first: f64,
    /// A prestress held fixed (not scaled by `λ`): its geometric stiffness is
    /// added to `A`. `None` (the default) scales all loads together; e.g. the
    /// outer-tension-only state with `lame` the inner-tension-only one scales
    /// `γ_in` alone at fixed `γ_out`.
    pub base: Option<LameSolution>,
}

impl RadialProblem {
    /// A problem with 160 elements, the first `0.002 (R_out − R_in)` wide.
    pub fn new(bending: f64, poisson: f64, substrate: f64, lame: LameSolution) -> Self {
        Self {
            bending,
            poisson,
            substrate,
            lame,
            elements: 160,
            first: 0.002 * (lame.r_out - lame.r_in),
            base: None,
        }
    }

    /// [`RadialProblem::new`] for the load scaling `scaling` of the 3-D
    /// analysis ([`Scaling`]): `Both` scales the whole prestress `lame`;
    /// `Inner` scales the inner-tension-only state and holds the
    /// outer-tension-only one as the base. In both, `λ_c` multiplies
    /// `lame.gamma_in` (the critical inner tension is `λ_c γ_in`).
    pub fn for_scaling(
        bending: f64,
        poisson: f64,
        substrate: f64,
        lame: LameSolution,
        scaling: Scaling,
    ) -> Self {
        match scaling {
            Scaling::Both => Self::new(bending, poisson, substrate, lame),
            Scaling::Inner => {
                let inner = LameSolution {
                    gamma_out: 0.0,
                    ..lame
                };
                let outer = LameSolution {
                    gamma_in: 0.0,
                    ..lame
                };
                Self {
                    base: Some(outer),
                    ..Self::new(bending, poisson, substrate, inner)
                }
            }
        }
    }

    /// Node radii of the graded grid.
    pub fn grid(&self) -> Vec<f64> {
        let n = self.elements.max(2);
        let len = self.lame.r_out - self.lame.r_in;
        let h0 = self.first.min(len / n as f64);
        let total = |q: f64| {
            if (q - 1.0).abs() < 1e-12 {
                h0 * n as f64
            } else {
                h0 * (q.powi(n as i32) - 1.0) / (q - 1.0)
            }
        };
        let (mut lo, mut hi) = (1.0, 2.0);
        while total(hi) < len {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if total(mid) < len {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let q = 0.5 * (lo + hi);
        let mut r = vec![self.lame.r_in];
        let mut h = h0;
        for _ in 0..n {
            let next = r[r.len() - 1] + h;
            r.push(next);
            h *= q;
        }
        r[n] = self.lame.r_out;
        r
    }

    /// `(A, G)` for wrinkle number `m` (dimension `2 (elements + 1)`).
    pub fn matrices(&self, m: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        const XG: [f64; 5] = [
            0.046_910_077_030_668,
            0.230_765_344_947_158,
            0.5,
            0.769_234_655_052_842,
            0.953_089_922_969_332,
        ];
        const WG: [f64; 5] = [
            0.118_463_442_528_095,
            0.239_314_335_249_683,
            0.284_444_444_444_444,
            0.239_314_335_249_683,
            0.118_463_442_528_095,
        ];
        let grid = self.grid();
        let nd = 2 * grid.len();
        let mut a = DMatrix::zeros(nd, nd);
        let mut g = DMatrix::zeros(nd, nd);
        let (d, nu, k) = (self.bending, self.poisson, self.substrate);
        let mf = m as f64;
        for e in 0..grid.len() - 1 {
            let (r0, h) = (grid[e], grid[e + 1] - grid[e]);
            let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
            for (&xi, &wq) in XG.iter().zip(&WG) {
                let r = r0 + xi * h;
                let w = wq * h * r;
                let (x2, x3) = (xi * xi, xi * xi * xi);
                let n = [
                    1.0 - 3.0 * x2 + 2.0 * x3,
                    h * (xi - 2.0 * x2 + x3),
                    3.0 * x2 - 2.0 * x3,
                    h * (x3 - x2),
                ];
                let n1 = [
                    (-6.0 * xi + 6.0 * x2) / h,
                    1.0 - 4.0 * xi + 3.0 * x2,
                    (6.0 * xi - 6.0 * x2) / h,
                    3.0 * x2 - 2.0 * xi,
                ];
                let n2 = [
                    (-6.0 + 12.0 * xi) / (h * h),
                    (-4.0 + 6.0 * xi) / h,
                    (6.0 - 12.0 * xi) / (h * h),
                    (6.0 * xi - 2.0) / h,
                ];
                let vrr = n2;
                let vtt: [f64; 4] = std::array::from_fn(|i| n1[i] / r - mf * mf * n[i] / (r * r));
                let vrt: [f64; 4] = std::array::from_fn(|i| mf * (n1[i] / r - n[i] / (r * r)));
                let (srr, stt) = (self.lame.sigma_rr(r), self.lame.sigma_tt(r));
                let (brr, btt) = self
                    .base
                    .map_or((0.0, 0.0), |b| (b.sigma_rr(r), b.sigma_tt(r)));
                for i in 0..4 {
                    for j in 0..4 {
                        let bend = (1.0 - nu)
                            * (vrr[i] * vrr[j] + vtt[i] * vtt[j] + 2.0 * vrt[i] * vrt[j])
                            + nu * (vrr[i] + vtt[i]) * (vrr[j] + vtt[j]);
                        let base = brr * n1[i] * n1[j] + btt * mf * mf * n[i] * n[j] / (r * r);
                        a[(dofs[i], dofs[j])] += w * (d * bend + k * n[i] * n[j] + base);
                        g[(dofs[i], dofs[j])] +=
                            w * (srr * n1[i] * n1[j] + stt * mf * mf * n[i] * n[j] / (r * r));
                    }
                }
            }
        }
        (a, g)
    }

    /// Critical load factor of wrinkle number `m` (`None`: `G` has no
    /// negative direction relative to `A`, the mode never buckles).
    pub fn critical_load_factor(&self, m: usize) -> Result<Option<f64>> {
        Ok(self.critical_mode_shape(m)?.map(|(l, _)| l))
    }

    /// `λ_c(m)` and the mode as nodal `f` values on [`RadialProblem::grid`].
    pub fn critical_mode_shape(&self, m: usize) -> Result<Option<(f64, Vec<f64>)>> {
        let (a, g) = self.matrices(m);
        let chol = a.cholesky().ok_or_else(|| {
            DsmError::new(
                Status::NumericalFailure,
                format!("radial problem: A is not positive definite for m = {m} (substrate > 0?)"),
            )
        })?;
        let l = chol.l();
        let x = l
            .solve_lower_triangular(&g)
            .ok_or_else(|| DsmError::new(Status::NumericalFailure, "radial: singular L"))?;
        let c = l
            .solve_lower_triangular(&x.transpose())
            .ok_or_else(|| DsmError::new(Status::NumericalFailure, "radial: singular L"))?;
        let c = 0.5 * (&c + c.transpose());
        let eig = c.symmetric_eigen();
        let (imin, mu) = eig
            .eigenvalues
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, &v)| (i, v))
            .unwrap_or((0, 0.0));
        if !(mu < 0.0) {
            return Ok(None);
        }
        // φ = L⁻ᵀ ψ
        let psi: DVector<f64> = eig.eigenvectors.column(imin).into_owned();
        let phi = l
            .transpose()
            .solve_upper_triangular(&psi)
            .ok_or_else(|| DsmError::new(Status::NumericalFailure, "radial: singular L"))?;
        let f: Vec<f64> = (0..phi.len() / 2).map(|i| phi[2 * i]).collect();
        Ok(Some((-1.0 / mu, f)))
    }

    /// Scans `m = m_min, m_min + 1, …` and returns `(m_c, λ_c, [(m, λ_c(m))])`
    /// with `m_c` minimising `λ_c(m)`; stops `patience` values of `m` after the
    /// running minimum (`λ_c(m)` is unimodal in practice) or at `m_max`.
    /// `None` when no `m` in range buckles.
    pub fn scan(&self, m_min: usize, m_max: usize, patience: usize) -> Result<Option<RadialScan>> {
        let mut curve = Vec::new();
        let mut best: Option<(usize, f64)> = None;
        for m in m_min.max(1)..=m_max {
            let l = self.critical_load_factor(m)?;
            if let Some(l) = l {
                curve.push((m, l));
                if best.is_none_or(|(_, b)| l < b) {
                    best = Some((m, l));
                }
            }
            if let Some((mb, _)) = best {
                if m >= mb + patience {
                    break;
                }
            }
        }
        Ok(best.map(|(m, l)| RadialScan {
            wrinkle_number: m,
            critical_load_factor: l,
            curve,
        }))
    }
}

/// The result of [`RadialProblem::scan`].
#[derive(Clone, Debug, PartialEq)]
pub struct RadialScan {
    /// The critical wrinkle number.
    pub wrinkle_number: usize,
    /// Its critical load factor.
    pub critical_load_factor: f64,
    /// `(m, λ_c(m))` for every `m` scanned that buckles.
    pub curve: Vec<(usize, f64)>,
}

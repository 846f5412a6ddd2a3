//! The material of a thin shell: the one type behind every model (the Koiter
//! membrane and bending models, and the legacy spring network's `S` and `B`;
//! `dsm::topology::ShellMaterial` is the same type).
//!
//! For an isotropic shell of Young's modulus $E$, Poisson ratio $\nu$ and
//! thickness $t$, Koiter's (Ciarlet's) energy densities per unit rest area are
//!
//! $$W_m = \frac{Y}{2}\left[(1-\nu)\,\mathrm{tr}(\varepsilon^2) + \nu\,(\mathrm{tr}\,\varepsilon)^2\right],\qquad Y = \frac{Et}{1-\nu^2},$$
//! $$W_b = \frac{D}{2}\left[(1-\nu)\,\mathrm{tr}(\kappa^2) + \nu\,(\mathrm{tr}\,\kappa)^2\right],\qquad D = \frac{Et^3}{12(1-\nu^2)},$$
//!
//! with $\varepsilon = (a - a_0)/2$ (eq. 2.10) and $\kappa = b - b_0$ (eq. 2.11),
//! traces taken with the rest metric. Writing $W_b = \alpha(\mathrm{tr}\,\kappa)^2 + \beta\,\mathrm{tr}(\kappa^2)$
//! gives $\alpha = D\nu/2 = Et^3\nu/(24(1-\nu^2))$ and
//! $\beta = D(1-\nu)/2 = Et^3/(24(1+\nu))$: exactly eqs. 2.51–2.52 of the thesis.
//! (Erratum, docs/errata.md: eqs. 2.13/2.14 as printed swap $\nu$ and $1-\nu$; the
//! membrane coefficients of eqs. 2.30–2.36 agree with the standard form above,
//! which `tests/shell_membrane.rs` checks.)

use crate::error::{DsmError, Result};

/// Isotropic Koiter shell material: Young's modulus `young` (force/length²),
/// Poisson ratio `poisson` (dimensionless, in `(-1, 0.5]`) and thickness
/// `thickness` (length). Units are the caller's, used consistently.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Koiter {
    /// Young's modulus `E` (> 0).
    pub young: f64,
    /// Poisson ratio `nu`, `-1 < nu <= 0.5`.
    pub poisson: f64,
    /// Shell thickness `t` (> 0).
    pub thickness: f64,
}

impl Koiter {
    /// A checked material; fails with `InvalidArgument` / `NonFinite` on bad values.
    pub fn new(young: f64, poisson: f64, thickness: f64) -> Result<Self> {
        let m = Self {
            young,
            poisson,
            thickness,
        };
        m.validate()?;
        Ok(m)
    }
    /// Checks `E > 0`, `t > 0`, `-1 < nu <= 0.5` (0.5: the incompressible
    /// limit, finite in every formula here), all finite.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("Young's modulus E", self.young),
            ("Poisson's ratio nu", self.poisson),
            ("thickness t", self.thickness),
        ] {
            if !v.is_finite() {
                return Err(DsmError::non_finite(format!("{name} = {v} is not finite")));
            }
        }
        if self.young <= 0.0 {
            return Err(DsmError::invalid(format!(
                "Young's modulus E = {} must be positive",
                self.young
            )));
        }
        if self.thickness <= 0.0 {
            return Err(DsmError::invalid(format!(
                "thickness t = {} must be positive",
                self.thickness
            )));
        }
        if !(self.poisson > -1.0 && self.poisson <= 0.5) {
            return Err(DsmError::invalid(format!(
                "Poisson's ratio nu = {} must lie in (-1, 0.5]",
                self.poisson
            )));
        }
        Ok(())
    }
    /// 2-D Young's modulus `S = E t` of the legacy network (force / length).
    pub fn stretching_modulus(&self) -> f64 {
        self.young * self.thickness
    }
    /// Flexural rigidity `D = E t³ / (12 (1 - nu²))` (force · length); the
    /// legacy network's `B`. Same as [`Koiter::bending_stiffness`].
    pub fn flexural_rigidity(&self) -> f64 {
        self.bending_stiffness()
    }
    /// The legacy `(S, B) = (E t, D)` of this material.
    pub fn legacy_parameters(&self) -> (f64, f64) {
        (self.stretching_modulus(), self.flexural_rigidity())
    }
    /// Membrane (stretching) stiffness `Y = E t / (1 - nu²)` (force/length).
    pub fn membrane_stiffness(&self) -> f64 {
        self.young * self.thickness / (1.0 - self.poisson * self.poisson)
    }
    /// Bending stiffness `D = E t³ / (12 (1 - nu²))` (force·length).
    pub fn bending_stiffness(&self) -> f64 {
        self.young * self.thickness.powi(3) / (12.0 * (1.0 - self.poisson * self.poisson))
    }
    /// `alpha = E t³ nu / (24 (1 - nu²))` of eq. 2.51 (coefficient of `(tr kappa)²`).
    pub fn alpha(&self) -> f64 {
        0.5 * self.poisson * self.bending_stiffness()
    }
    /// `beta = E t³ / (24 (1 + nu))` of eq. 2.52 (coefficient of `tr(kappa²)`).
    pub fn beta(&self) -> f64 {
        0.5 * (1.0 - self.poisson) * self.bending_stiffness()
    }
    /// Koiter bending energy density `W_b = alpha (tr k)² + beta tr(k²)` of a
    /// symmetric 2x2 curvature change `[k11, k12, k22]` (energy/length²).
    pub fn bending_density(&self, k11: f64, k12: f64, k22: f64) -> f64 {
        let tr = k11 + k22;
        self.alpha() * tr * tr + self.beta() * (k11 * k11 + 2.0 * k12 * k12 + k22 * k22)
    }
    /// Koiter membrane energy density of a symmetric 2x2 strain `[e11, e12, e22]` (energy/length²).
    pub fn membrane_density(&self, e11: f64, e12: f64, e22: f64) -> f64 {
        let nu = self.poisson;
        let tr = e11 + e22;
        0.5 * self.membrane_stiffness()
            * ((1.0 - nu) * (e11 * e11 + 2.0 * e12 * e12 + e22 * e22) + nu * tr * tr)
    }
}

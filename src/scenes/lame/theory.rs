//! Closed-form references for the Lamé setup (thesis §4.3).
//!
//! **Unwrinkled (Lamé) state of a finite annulus** `R_in ≤ r ≤ R_out`, plane
//! stress, radial tractions `σ_rr(R_in) = γ_in`, `σ_rr(R_out) = γ_out`
//! (stresses are forces per length: the sheet's 2-D stresses):
//!
//! `σ_rr = a + b/r²`, `σ_θθ = a − b/r²`, with
//! `b = (γ_in − γ_out)/(R_in⁻² − R_out⁻²)`, `a = γ_out − b/R_out²`, and
//! `u_r = r ε_θθ = [(1 − ν) a r − (1 + ν) b / r] / Y`, `Y = E t`.
//!
//! For `R_out → ∞` (`b → (γ_in − γ_out) R_in²`, `a → γ_out`) and `ν = 0` this
//! is eqs. 4.5–4.7 of the thesis (checked in the tests); the relative error of
//! the printed stresses at `R_in` is `O(R_in²/R_out²)` = 1 % for 50/500.
//! The total energy (strain energy minus the work of the dead edge loads) at
//! equilibrium is `U = −W/2` (Clapeyron), `W = 2π[γ_out R_out u_r(R_out) −
//! γ_in R_in u_r(R_in)]`. For `ν = 0` it is eq. 4.8 up to `O(R_in²/R_out²)`:
//! eq. 4.8 keeps the `−2(1 − 1/τ)R_in²` part of `R_out u_r(R_out)` that the
//! infinite-annulus `u_r` of eq. 4.7 would get wrong by a factor of 2, so it
//! is the finite-annulus energy, not the energy of eqs. 4.5–4.7.
//!
//! The hoop stress is compressive for `R_in < r < L_Lamé`,
//! `L_Lamé = R_in √((γ_in − γ_out)/γ_out) = √(τ − 1) R_in` (infinite annulus),
//! which exists for `τ > 2`.
//!
//! **Tension-field theory** (eqs. 4.9–4.10): in the wrinkled zone
//! `R_in < r < L`, `σ_rr = γ_in R_in / r`, `σ_θθ = 0`; outside, a Lamé state
//! with inner radius `L` and `σ_θθ(L) = 0`, which gives `L = τ R_in / 2`
//! (for `R_out → ∞`).

use std::f64::consts::PI;

/// The exact plane-stress solution of a finite annulus under uniform radial
/// edge tractions (all quantities per unit length of the sheet).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LameSolution {
    /// Inner radius.
    pub r_in: f64,
    /// Outer radius.
    pub r_out: f64,
    /// Inner radial traction `γ_in` (force per length, > 0 = tension, pulling towards the centre).
    pub gamma_in: f64,
    /// Outer radial traction `γ_out` (force per length, > 0 = tension, pulling outwards).
    pub gamma_out: f64,
    /// Stretching modulus `Y = E t` (force per length).
    pub stretching: f64,
    /// Poisson ratio.
    pub poisson: f64,
}

impl LameSolution {
    /// `(a, b)` of `σ_rr = a + b/r²`, `σ_θθ = a − b/r²`.
    pub fn coefficients(&self) -> (f64, f64) {
        let b = (self.gamma_in - self.gamma_out) / (self.r_in.powi(-2) - self.r_out.powi(-2));
        (self.gamma_out - b / (self.r_out * self.r_out), b)
    }
    /// Radial stress `σ_rr(r)` (force per length).
    pub fn sigma_rr(&self, r: f64) -> f64 {
        let (a, b) = self.coefficients();
        a + b / (r * r)
    }
    /// Hoop stress `σ_θθ(r)` (force per length).
    pub fn sigma_tt(&self, r: f64) -> f64 {
        let (a, b) = self.coefficients();
        a - b / (r * r)
    }
    /// Radial displacement `u_r(r)` (length).
    pub fn u_r(&self, r: f64) -> f64 {
        let (a, b) = self.coefficients();
        ((1.0 - self.poisson) * a * r - (1.0 + self.poisson) * b / r) / self.stretching
    }
    /// Total energy at equilibrium, strain energy minus the work of the dead
    /// edge loads: `−π[γ_out R_out u_r(R_out) − γ_in R_in u_r(R_in)]`.
    pub fn total_energy(&self) -> f64 {
        -PI * (self.gamma_out * self.r_out * self.u_r(self.r_out)
            - self.gamma_in * self.r_in * self.u_r(self.r_in))
    }
    /// Outer radius of the hoop-compressed zone (where `σ_θθ = 0`), `None` when
    /// the hoop stress is tensile everywhere.
    pub fn compression_radius(&self) -> Option<f64> {
        let (a, b) = self.coefficients();
        if self.sigma_tt(self.r_in) >= 0.0 || a <= 0.0 {
            return None;
        }
        Some((b / a).sqrt().min(self.r_out))
    }
}

/// Eqs. 4.5–4.7 as printed (infinite annulus, `ν = 0`): `(σ_rr, σ_θθ, u_r)` at `r`.
pub fn thesis_eqs_4_5_to_4_7(
    r: f64,
    r_in: f64,
    gamma_in: f64,
    tau: f64,
    stretching: f64,
) -> (f64, f64, f64) {
    let q = r_in * r_in / (r * r);
    let s_rr = gamma_in * (q * (1.0 - 1.0 / tau) + 1.0 / tau);
    let s_tt = gamma_in * (q * (-1.0 + 1.0 / tau) + 1.0 / tau);
    let u = gamma_in / stretching * ((-1.0 + 1.0 / tau) * r_in * r_in / r + r / tau);
    (s_rr, s_tt, u)
}

/// Eq. 4.8 as printed: total energy of the unwrinkled state.
pub fn thesis_eq_4_8(r_in: f64, r_out: f64, gamma_in: f64, tau: f64, stretching: f64) -> f64 {
    -PI * r_in * r_in * gamma_in * gamma_in / stretching
        * (-1.0 + 2.0 * (1.0 / tau - 1.0).powi(2) + (r_out / r_in).powi(2) / (tau * tau))
}

/// Tension-field wrinkle extent `L = τ R_in / 2` (eqs. 4.9–4.10, `R_out → ∞`).
pub fn tension_field_extent(r_in: f64, tau: f64) -> f64 {
    0.5 * tau * r_in
}

/// Substrate wavelength `λ̄ = 2π (B/K)^{1/4}` (eqs. 4.1, 4.25).
pub fn substrate_wavelength(bending: f64, substrate: f64) -> f64 {
    2.0 * PI * (bending / substrate).powf(0.25)
}

/// Dimensionless groups of eqs. 4.2–4.4: `(τ, ε⁻¹, B_o)`.
pub fn groups(
    r_in: f64,
    bending: f64,
    gamma_in: f64,
    gamma_out: f64,
    substrate: f64,
) -> (f64, f64, f64) {
    (
        gamma_in / gamma_out,
        gamma_in * r_in * r_in / bending,
        substrate * r_in * r_in / gamma_in,
    )
}

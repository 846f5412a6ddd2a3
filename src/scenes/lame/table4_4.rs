//! The 24 rows of thesis Table 4.4 (the regime diagram, Fig. 4.11I) as
//! scenes.
//!
//! **Reading of the table.** Every row has `r_i = 50`, `r_o = 500`,
//! `γ_o = 1`, `E = 500`, `ν = 0.3`, and gives `γ_i = τ`, the thickness `t`
//! and `ρg`. With `Y = Et` and `B = Et³/(12(1−ν²))` its `ε⁻¹` column is
//! `γ_i R_i²/B` (eq. 4.3) to 4 digits on every row, and `√(KB)/γ_o = 0.01`
//! on every row (the text's "√(B_o ε) = 0.01" with `B_o` and `ε` both taken
//! with `γ_o`). Its last column, headed `B_o`, is `γ_i/(K R_i²)`, the
//! *inverse* of eq. 4.4's `B_o = K R_i²/γ_i`, to 3 digits on every row (e.g.
//! `τ = 3.1`, `ρg = 0.16533`: eq. 4.4 gives 133, the column 0.0075 = 1/133).
//! Eq. 4.4's values, 1.04–167, lie inside the text's stated range
//! `B_o ∈ (0.07, 333)`, so we use eq. 4.4 and keep the printed column
//! beside it ([`Row::printed_b_o`]). The `tests/lame.rs` check reproduces
//! both columns.
//!
//! **Mesh.** [`Row::scene`] takes the element size in the fine zone as
//! `λ̄ / per_wavelength`, `λ̄ = 2π(B/K)^{1/4}` the substrate wavelength
//! (eq. 4.25); the fine zone is the scene's default (`1.3 τR_in/2` here).

use super::LameScene;

/// Young's modulus of every row.
pub const YOUNG: f64 = 500.0;
/// Poisson ratio of every row.
pub const POISSON: f64 = 0.3;

/// One row: tension ratio, thickness, substrate stiffness and the table's
/// printed `ε⁻¹` and `B_o` columns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// `τ = γ_i` (with `γ_o = 1`).
    pub tau: f64,
    /// Thickness `t`.
    pub thickness: f64,
    /// `ρg = K`.
    pub rho_g: f64,
    /// The printed `ε⁻¹` column.
    pub printed_inv_eps: f64,
    /// The printed `B_o` column (`= γ_i/(K R_i²)`, see the module docs).
    pub printed_b_o: f64,
}

const fn row(tau: f64, thickness: f64, rho_g: f64, printed_inv_eps: f64, printed_b_o: f64) -> Row {
    Row {
        tau,
        thickness,
        rho_g,
        printed_inv_eps,
        printed_b_o,
    }
}

/// The rows in the table's order.
pub const ROWS: [Row; 24] = [
    row(3.1, 0.0236, 0.16533, 12813333.0, 0.0075),
    row(3.1, 0.0298, 0.08267, 6406667.0, 0.015),
    row(3.1, 0.0375, 0.04133, 3203333.0, 0.03),
    row(3.1, 0.0473, 0.02067, 1601667.0, 0.06),
    row(3.1, 0.0596, 0.01033, 800833.0, 0.12),
    row(3.1, 0.0750, 0.00517, 400417.0, 0.24),
    row(3.1, 0.0946, 0.00258, 200208.0, 0.48),
    row(3.1, 0.1191, 0.00129, 100104.0, 0.96),
    row(3.3, 0.0215, 0.22000, 18150000.0, 0.006),
    row(3.3, 0.0271, 0.11000, 9075000.0, 0.012),
    row(3.3, 0.0341, 0.05500, 4537500.0, 0.024),
    row(3.3, 0.0430, 0.02750, 2268750.0, 0.048),
    row(3.6, 0.0312, 0.07200, 6480000.0, 0.02),
    row(3.6, 0.0393, 0.03600, 3240000.0, 0.04),
    row(3.6, 0.0495, 0.01800, 1620000.0, 0.08),
    row(3.6, 0.0624, 0.00900, 810000.0, 0.16),
    row(3.8, 0.0306, 0.07600, 7220000.0, 0.02),
    row(3.8, 0.0386, 0.03800, 3610000.0, 0.04),
    row(3.8, 0.0486, 0.01900, 1805000.0, 0.08),
    row(3.8, 0.0613, 0.00950, 902500.0, 0.16),
    row(3.8, 0.0772, 0.00475, 451250.0, 0.32),
    row(3.8, 0.0972, 0.00238, 225625.0, 0.64),
    row(4.3, 0.0354, 0.04914, 5282857.0, 0.035),
    row(4.3, 0.0446, 0.02457, 2641429.0, 0.07),
];

impl Row {
    /// Identifier `tau<τ>_t<t>` (e.g. `tau3.1_t0.1191`).
    pub fn id(&self) -> String {
        format!("tau{}_t{}", self.tau, self.thickness)
    }
    /// Bending modulus `B = Et³/(12(1−ν²))`.
    pub fn bending(&self) -> f64 {
        bending(YOUNG, self.thickness)
    }
    /// Stretching modulus `Y = Et`.
    pub fn stretching(&self) -> f64 {
        YOUNG * self.thickness
    }
    /// `B_o = K R_in²/γ_in` (eq. 4.4).
    pub fn b_o(&self) -> f64 {
        self.rho_g * 50.0 * 50.0 / self.tau
    }
    /// Substrate wavelength `λ̄ = 2π(B/K)^{1/4}` (eq. 4.25).
    pub fn lambda_bar(&self) -> f64 {
        super::theory::substrate_wavelength(self.bending(), self.rho_g)
    }
    /// The scene, with fine-zone element size `λ̄ / per_wavelength`.
    pub fn scene(&self, per_wavelength: f64) -> LameScene {
        thesis_annulus(YOUNG, self.tau, self.thickness, self.rho_g, per_wavelength)
    }
}

/// `B = Et³/(12(1−ν²))` of the thesis's sheets (ν = [`POISSON`]).
pub fn bending(young: f64, thickness: f64) -> f64 {
    young * thickness.powi(3) / (12.0 * (1.0 - POISSON * POISSON))
}

/// The annulus of the thesis's Lamé tables (`r_i = 50`, `r_o = 500`,
/// `γ_o = 1`, ν = [`POISSON`]) with Young's modulus `young`, `γ_i = tau`,
/// `thickness` and `ρg = rho_g`, and fine-zone element size
/// `λ̄ / per_wavelength` (`λ̄ = 2π(B/K)^{1/4}`, eq. 4.25).
pub fn thesis_annulus(
    young: f64,
    tau: f64,
    thickness: f64,
    rho_g: f64,
    per_wavelength: f64,
) -> LameScene {
    let b = bending(young, thickness);
    let mut s = LameScene {
        r_in: 50.0,
        r_out: 500.0,
        bending: b,
        stretching: young * thickness,
        gamma_in: tau,
        gamma_out: 1.0,
        substrate: rho_g,
        poisson: POISSON,
        ..LameScene::default()
    };
    s.mesh.h_inner = super::theory::substrate_wavelength(b, rho_g) / per_wavelength;
    s
}

/// The row with identifier `id` ([`Row::id`]).
pub fn find(id: &str) -> Option<Row> {
    ROWS.iter().copied().find(|r| r.id() == id)
}

/// The scene of row `id` at `per_wavelength` elements per substrate
/// wavelength ([`Row::scene`]); an unknown id or a `per_wavelength` that is
/// not finite and positive is an `InvalidArgument` error.
pub fn scene_of(id: &str, per_wavelength: f64) -> crate::error::Result<LameScene> {
    let scene = find(id).map(|r| move |n| r.scene(n));
    super::row_scene(
        "Table 4.4",
        "ids like tau3.1_t0.1191",
        id,
        per_wavelength,
        scene,
    )
}

/// `B_o^c(τ) = c (τ − 2)^{−3.4}` (eq. 4.39, prefactor `c`).
pub fn boundary(c: f64, tau: f64) -> f64 {
    c * (tau - 2.0).powf(-3.4)
}

//! The four scenes of thesis Table 4.3 (the perturbation test of Fig. 4.9:
//! each relaxed from a spatially uniform and from a spatially random initial
//! perturbation, "no significant difference").
//!
//! **Reading of the table.** Every row has `r_i = 50`, `r_o = 500`,
//! `γ_i = 4`, `E = 800`, `ν = 0.3` and gives the thickness `t` and `ρg`.
//! The `γ_o` column is empty in the OCR text, and an unlabelled column
//! holds `4` on two rows: we read it as `τ = γ_i/γ_o = 4`, so `γ_o = 1`, as
//! in Table 4.4. With `B = Et³/(12(1−ν²))` the printed `ε⁻¹` is
//! `γ_i R_i²/B` (eq. 4.3) and the printed `B_o` is `γ_i/(K R_i²)` (the
//! inverse of eq. 4.4, as in Table 4.4, [`super::table4_4`]), both to 4
//! digits on every row (`tests/lame.rs`).
//!
//! **Mesh.** As Table 4.4's: fine-zone element size `λ̄ / per_wavelength`.

use super::table4_4::{bending, thesis_annulus};
use super::LameScene;

/// Young's modulus of every row (ν = 0.3, [`super::table4_4::POISSON`]).
pub const YOUNG: f64 = 800.0;
/// `γ_i` of every row (with `γ_o = 1`).
pub const TAU: f64 = 4.0;

/// One row: the thesis's id, thickness, substrate stiffness and its printed
/// `ε⁻¹` and `B_o` columns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The thesis's identifier (e.g. `4EHJBD`).
    pub id: &'static str,
    /// Thickness `t`.
    pub thickness: f64,
    /// `ρg = K`.
    pub rho_g: f64,
    /// The printed `ε⁻¹` column.
    pub printed_inv_eps: f64,
    /// The printed `B_o` column (`γ_i/(K R_i²)`).
    pub printed_b_o: f64,
}

/// The table's rows, in its order.
pub const ROWS: [Row; 4] = [
    Row {
        id: "4EHJBD",
        thickness: 0.0752768,
        rho_g: 0.08,
        printed_inv_eps: 320000.0,
        printed_b_o: 0.02,
    },
    Row {
        id: "7ZBKYN",
        thickness: 0.0948428,
        rho_g: 0.04,
        printed_inv_eps: 160000.0,
        printed_b_o: 0.04,
    },
    Row {
        id: "DHPGRO",
        thickness: 0.1085679,
        rho_g: 0.02667,
        printed_inv_eps: 106666.667,
        printed_b_o: 0.06,
    },
    Row {
        id: "IH8VZW",
        thickness: 0.1194944,
        rho_g: 0.02,
        printed_inv_eps: 80000.0,
        printed_b_o: 0.08,
    },
];

impl Row {
    /// Bending modulus `B = Et³/(12(1−ν²))`.
    pub fn bending(&self) -> f64 {
        bending(YOUNG, self.thickness)
    }
    /// Stretching modulus `Y = Et`.
    pub fn stretching(&self) -> f64 {
        YOUNG * self.thickness
    }
    /// Substrate wavelength `λ̄ = 2π(B/K)^{1/4}` (eq. 4.25).
    pub fn lambda_bar(&self) -> f64 {
        super::theory::substrate_wavelength(self.bending(), self.rho_g)
    }
    /// The scene, with fine-zone element size `λ̄ / per_wavelength`.
    pub fn scene(&self, per_wavelength: f64) -> LameScene {
        thesis_annulus(YOUNG, TAU, self.thickness, self.rho_g, per_wavelength)
    }
}

/// The row with the thesis's identifier `id`.
pub fn find(id: &str) -> Option<Row> {
    ROWS.iter().copied().find(|r| r.id == id)
}

/// The scene of row `id` at `per_wavelength` elements per substrate
/// wavelength ([`Row::scene`]); an unknown id or a `per_wavelength` that is
/// not finite and positive is an `InvalidArgument` error.
pub fn scene_of(id: &str, per_wavelength: f64) -> crate::error::Result<LameScene> {
    let scene = find(id).map(|r| move |n| r.scene(n));
    super::row_scene(
        "Table 4.3",
        "4EHJBD, 7ZBKYN, DHPGRO or IH8VZW",
        id,
        per_wavelength,
        scene,
    )
}

//! The cylinder as a [`System`] of the generic connection engine
//! ([`crate::landscape::connect`]): Newton relaxations checked by the
//! sparse saddle check ([`states::relax`]), alignment by the lattice's
//! symmetries (rotations by a node spacing, θ → −θ, z → L − z) minimising
//! the RMS radial difference ([`shape_distance`]), dimple labels, and the
//! shifted-Cholesky preconditioner that the hybrid saddle search needs on a
//! stiff shell.

use super::label::shape_distance;
use super::saddles::{escape_along, refine_saddle_along};
use super::states;
use super::Cylinder;
use crate::error::{DsmError, Result};
use crate::landscape::connect::{Relaxed, System, Tolerances};
use crate::landscape::Minimum;
use crate::linalg::precond::{Preconditioner, ShiftedCholesky};
use crate::path::hybrid::HybridOptions;
use crate::path::saddle::lowest_modes;
use crate::path::StationaryPoint;
use crate::solve::Objective;

/// Options of [`CylinderSystem`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SystemOptions {
    /// Largest `|ΔE_r|` of duplicate states (default 1e-4).
    pub energy_tol: f64,
    /// Largest symmetry-reduced RMS radial difference of duplicates, in
    /// thicknesses (default 0.05).
    pub shape_tol: f64,
    /// Band intervals of a first attempt (default 12).
    pub images: usize,
    /// Refine band maxima with the engine's hybrid HVP search instead of
    /// Newton with the exact Hessian (default false; see
    /// [`CylinderSystem`]'s `search_saddle`).
    pub hybrid: bool,
    /// Iteration limit of each single-ended escape search (default 150).
    pub escape_iterations: usize,
}

impl Default for SystemOptions {
    fn default() -> Self {
        Self {
            energy_tol: 1e-4,
            shape_tol: 0.05,
            images: 12,
            hybrid: false,
            escape_iterations: 150,
        }
    }
}

/// A built cylinder seen by the connection engine.
pub struct CylinderSystem<'a> {
    cyl: &'a Cylinder,
    opt: SystemOptions,
    /// The unbuckled state (free DOFs), the origin of eq. 3.4's `s`.
    origin: Option<Vec<f64>>,
}

impl<'a> CylinderSystem<'a> {
    /// The system of `cyl` (at its current λ and thickness field).
    pub fn new(cyl: &'a Cylinder, opt: SystemOptions) -> Result<Self> {
        if !(opt.energy_tol >= 0.0 && opt.energy_tol.is_finite()) {
            return Err(DsmError::invalid(format!(
                "energy_tol = {} must be finite and >= 0",
                opt.energy_tol
            )));
        }
        if !(opt.shape_tol >= 0.0 && opt.shape_tol.is_finite()) {
            return Err(DsmError::invalid(format!(
                "shape_tol = {} must be finite and >= 0",
                opt.shape_tol
            )));
        }
        if opt.escape_iterations == 0 {
            return Err(DsmError::invalid("escape_iterations must be at least 1"));
        }
        crate::path::budget::check_band(cyl.problem().dim(), opt.images, 1)?;
        Ok(Self {
            cyl,
            opt,
            origin: None,
        })
    }

    /// The same system with the unbuckled state `origin` (free DOFs): stored
    /// transition states then carry `s_from_unbuckled`.
    pub fn with_origin(mut self, origin: Vec<f64>) -> Self {
        self.origin = Some(origin);
        self
    }

    /// The cylinder.
    pub fn cylinder(&self) -> &Cylinder {
        self.cyl
    }
}

impl System for CylinderSystem<'_> {
    fn objective(&self) -> &dyn Objective {
        self.cyl.problem()
    }

    fn relax(&self, x: &[f64]) -> Result<Relaxed> {
        let st = states::relax(self.cyl, x)?;
        Ok(Relaxed {
            energy: st.energy_r * self.cyl.kb,
            minimum: st.negative == 0 && st.converged,
            x: st.x,
        })
    }

    fn align(&self, reference: &[f64], x: &[f64]) -> Result<(f64, Vec<f64>)> {
        let lat = self.cyl.lattice();
        let w_ref = self.cyl.radial_displacement(reference)?;
        let w = self.cyl.radial_displacement(x)?;
        // g maps x's field onto the reference's: symmetry_image(x, g) ≈ reference
        let (d, g) = shape_distance(&lat, &w, &w_ref);
        let full = self.cyl.expand(x)?;
        let aligned = self
            .cyl
            .problem()
            .restrict(&self.cyl.symmetry_image(&full, g))?;
        Ok((d, aligned))
    }

    fn describe(&self, x: &[f64], energy: f64) -> Result<Minimum> {
        let w = self.cyl.radial_displacement(x)?;
        let label = super::label::label(&self.cyl.lattice(), &w, &states::label_options(self.cyl));
        let mut m = Minimum::new(self.cyl.energy_r(energy), energy, label.text.clone());
        m.rows = label.rows;
        m.dimples = label.dimples;
        m.extra.insert(
            "max_inward".into(),
            w.iter().fold(0.0f64, |a, &v| a.max(-v)),
        );
        Ok(m)
    }

    fn energy_r(&self, energy: f64) -> f64 {
        self.cyl.energy_r(energy)
    }

    fn tolerances(&self) -> Tolerances {
        Tolerances {
            energy_r: self.opt.energy_tol,
            distance: self.opt.shape_tol * self.cyl.thickness,
        }
    }

    fn band_images(&self) -> usize {
        self.opt.images + 1
    }

    /// `2 t` along the unit (2-norm) mode: a dimple's mode spreads over
    /// tens to hundreds of nodes, so the largest node displacement is a few
    /// tenths of t, as the survey's descents use.
    fn push_off(&self) -> f64 {
        2.0 * self.cyl.thickness
    }

    /// Eq. 3.4's `s` from `a` to the saddle plus from the saddle to `b`,
    /// both minima aligned onto the saddle by the lattice symmetries.
    fn path_length(&self, a: &[f64], x: &[f64], b: &[f64]) -> Result<f64> {
        let (_, a) = self.align(x, a)?;
        let (_, b) = self.align(x, b)?;
        Ok(self.cyl.path_s(x, &a)? + self.cyl.path_s(x, &b)?)
    }

    /// `s_from_unbuckled` (eq. 3.4 from the unbuckled state) when the
    /// system knows its origin ([`CylinderSystem::with_origin`]).
    fn saddle_columns(&self, x: &[f64]) -> Result<Vec<(String, f64)>> {
        Ok(match &self.origin {
            Some(o) => vec![("s_from_unbuckled".into(), self.cyl.path_s(x, o)?)],
            None => Vec::new(),
        })
    }

    /// The `count` softest modes by the sparse shift-invert eigensolver.
    fn escape_directions(&self, x: &[f64], count: usize) -> Result<Vec<Vec<f64>>> {
        Ok(
            lowest_modes(self.cyl.problem(), x, count, &states::eig_options())?
                .into_iter()
                .map(|m| m.vector)
                .collect(),
        )
    }

    /// Eigenvector following on the exact sparse Hessian from `x` moved
    /// t/4 (largest component) along `d`, at most
    /// [`SystemOptions::escape_iterations`] iterations
    /// ([`escape_along`], as `dsm cylinder escape`); the end counts as a
    /// saddle when it has index 1 and `max|g| <= 2e-3 kb/t`, the bands'
    /// tolerance (the first-order saddles out of the A0 = 0.8 1x8 minimum
    /// at resolution 3 stop there, docs/README-cylinder.md).
    fn escape_search(&self, x: &[f64], d: &[f64], _opt: &HybridOptions) -> Result<StationaryPoint> {
        let r = escape_along(self.cyl, x, d, self.opt.escape_iterations)?;
        let tol = 2e-3 * self.cyl.kb / self.cyl.thickness;
        let first = r.is_first_order_saddle() && r.grad_max <= tol;
        let mut sp = r;
        sp.mode = lowest_modes(self.cyl.problem(), &sp.x, 1, &states::eig_options())?
            .into_iter()
            .next()
            .map(|m| m.vector);
        sp.converged = first && sp.mode.is_some();
        Ok(sp)
    }

    fn preconditioner(&self, x: &[f64]) -> Result<Option<Box<dyn Preconditioner + '_>>> {
        Ok(Some(Box::new(ShiftedCholesky::new(self.cyl.problem(), x)?)))
    }

    /// Newton–Raphson on ∇E = 0 with the exact sparse Hessian, pushed off
    /// a soft second unstable mode (a dimple pinned on a lattice site),
    /// then eigenvector following along the band direction
    /// (`saddles::refine_saddle_along`); the hybrid HVP search of the engine when
    /// [`SystemOptions::hybrid`] is set. Measured on the A0 = 0.8 cylinder
    /// at resolution 3 (docs/README-cylinder.md): the lattice's near-zero
    /// sliding modes (|λ| ~ 3e-5) make the HVP search end between lattice
    /// sites, where Newton with the exact Hessian converges.
    fn search_saddle(
        &self,
        x: &[f64],
        guess: Option<&[f64]>,
        opt: &HybridOptions,
    ) -> Result<StationaryPoint> {
        if self.opt.hybrid {
            let pc = self.preconditioner(x)?;
            return crate::path::hybrid::search_with(
                self.objective(),
                x,
                guess,
                opt,
                pc.as_deref(),
            );
        }
        match refine_saddle_along(self.cyl, x, guess)? {
            Ok(r) => {
                let mut sp = r;
                sp.mode = lowest_modes(self.cyl.problem(), &sp.x, 1, &states::eig_options())?
                    .into_iter()
                    .next()
                    .map(|m| m.vector);
                sp.converged = sp.index == 1 && sp.mode.is_some();
                Ok(sp)
            }
            // not a first-order saddle: report where the search stopped
            // (its index, iterations and lowest mode, along which the engine
            // may descend from it), never as converged
            Err(no) => {
                let mut sp = no.reached;
                sp.mode = lowest_modes(self.cyl.problem(), &sp.x, 1, &states::eig_options())?
                    .into_iter()
                    .next()
                    .map(|m| m.vector);
                Ok(sp)
            }
        }
    }
}

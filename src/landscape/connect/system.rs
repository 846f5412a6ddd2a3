//! [`System`]: the few scene-specific hooks the connection engine needs, and
//! [`Analytic`], a plain implementation for analytic test functions (no
//! symmetry, identity alignment, Euclidean distance).

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::error::{DsmError, Result};
use crate::landscape::Minimum;
use crate::linalg::precond::Preconditioner;
use crate::path::hybrid::{self, index_check, HybridOptions, IndexOptions};
use crate::path::linear_path;
use crate::path::saddle::{lowest_modes, SaddleOptions};
use crate::path::StationaryPoint;
use crate::solve::lbfgs::{self, LbfgsOptions};
use crate::solve::{Objective, StopCriteria};

/// A state relaxed to a minimum by [`System::relax`].
#[derive(Clone, Debug, PartialEq)]
pub struct Relaxed {
    /// The relaxed state (free DOFs).
    pub x: Vec<f64>,
    /// Its raw energy (the objective's units).
    pub energy: f64,
    /// True when the relaxation converged and the state was checked to be
    /// a minimum (no negative Hessian eigenvalue).
    pub minimum: bool,
}

/// When two states count as the same.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Largest difference of dimensionless energies (`energy_r`).
    pub energy_r: f64,
    /// Largest distance after alignment ([`System::align`]).
    pub distance: f64,
}

/// What the connection engine needs to know about a scene. All states are
/// vectors of free DOFs of length `objective().dim()`.
pub trait System: Sync {
    /// The energy on the free DOFs.
    fn objective(&self) -> &dyn Objective;

    /// Relaxes `x` to a minimum and checks it.
    fn relax(&self, x: &[f64]) -> Result<Relaxed>;

    /// The distance between `reference` and `x` after aligning `x` to
    /// `reference` by the scene's symmetries, and the aligned copy of `x`
    /// (the symmetry image of `x` nearest `reference`).
    fn align(&self, reference: &[f64], x: &[f64]) -> Result<(f64, Vec<f64>)>;

    /// The database record of the minimum `x` of raw energy `energy`: its
    /// `energy_r`, `label`, `rows`, `dimples` and any `extra` columns (the
    /// engine sets `id`, `energy` and `negative_eigenvalues`).
    fn describe(&self, x: &[f64], energy: f64) -> Result<Minimum>;

    /// The dimensionless energy (`energy_r`) of a raw energy.
    fn energy_r(&self, energy: f64) -> f64;

    /// Duplicate tolerances of minima and transition states.
    fn tolerances(&self) -> Tolerances;

    /// States of a first band, ends included (at least 3).
    fn band_images(&self) -> usize;

    /// The first band of `images` states from `a` to `b` (`b` aligned to
    /// `a`). Default: the straight line.
    fn initial_band(&self, a: &[f64], b: &[f64], images: usize) -> Result<Vec<Vec<f64>>> {
        linear_path(a, b, images.saturating_sub(1))
    }

    /// Displacement (length) along ± a saddle's unit unstable mode where the
    /// two descents start.
    fn push_off(&self) -> f64;

    /// A preconditioner for the saddle search started at `x` (e.g.
    /// [`ShiftedCholesky`] of the Hessian there), for stiff problems such as
    /// shells. Default: none (plain Lanczos and L-BFGS).
    ///
    /// [`ShiftedCholesky`]: crate::linalg::precond::ShiftedCholesky
    fn preconditioner(&self, _x: &[f64]) -> Result<Option<Box<dyn Preconditioner + '_>>> {
        Ok(None)
    }

    /// Refines the band maximum `x` (band direction `guess`, when there is
    /// one) to a stationary point; the result counts as a first-order saddle
    /// when it is `converged` with index 1 and carries its unstable `mode`.
    /// Default: the hybrid eigenvector-following search on Hessian-vector
    /// products ([`hybrid::search_with`]), preconditioned by
    /// [`System::preconditioner`]. A scene with a search of its own that
    /// works better on it (e.g. Newton on the exact sparse Hessian) gives it here.
    fn search_saddle(
        &self,
        x: &[f64],
        guess: Option<&[f64]>,
        opt: &HybridOptions,
    ) -> Result<StationaryPoint> {
        let pc = self.preconditioner(x)?;
        hybrid::search_with(self.objective(), x, guess, opt, pc.as_deref())
    }

    /// Directions of single-ended escape searches out of the minimum `x`:
    /// unit vectors, at most `count` (the engine searches along ± each,
    /// [`System::escape_search`]). Default: the `count` softest Hessian
    /// modes ([`lowest_modes`] on [`Objective::hessian`]).
    fn escape_directions(&self, x: &[f64], count: usize) -> Result<Vec<Vec<f64>>> {
        Ok(
            lowest_modes(self.objective(), x, count, &SaddleOptions::default())?
                .into_iter()
                .map(|m| m.vector)
                .collect(),
        )
    }

    /// A single-ended search for a first-order saddle out of the minimum
    /// `x` along the unit direction `d` (one of
    /// [`System::escape_directions`], with its sign); the result counts as a
    /// saddle when it is `converged` with index 1 and carries its unstable
    /// `mode`. Default: the hybrid search ([`System::search_saddle`]'s
    /// default) from `x + push_off · d`, seeded with `d`.
    fn escape_search(&self, x: &[f64], d: &[f64], opt: &HybridOptions) -> Result<StationaryPoint> {
        let start: Vec<f64> = x
            .iter()
            .zip(d)
            .map(|(a, b)| a + self.push_off() * b)
            .collect();
        let pc = self.preconditioner(&start)?;
        hybrid::search_with(self.objective(), &start, Some(d), opt, pc.as_deref())
    }

    /// A search for the saddle beside the minimum `x` at a band's end, in
    /// the unit direction `d` along which the band leaves it, when that end
    /// is the band's highest image (the barrier then lies within the band's
    /// first interval, nearer `x` than any image); the result counts as a
    /// saddle when it is `converged` with index 1 and carries its unstable
    /// `mode`. Default: the hybrid search on Hessian-vector products
    /// ([`hybrid::search_with`], preconditioned by
    /// [`System::preconditioner`]) from `x + push_off / 20 · d`, seeded with
    /// `d`. Measured on the A0 = 0.8 cylinder at resolution 3: the 1x8–1x9
    /// saddle lies 4e-6 E_r above the 1x8, and this search reaches it in 3
    /// iterations (0.6 s), where searches from the image beside the end
    /// (5e-3 E_r lower) slide into the 1x9.
    fn end_search(&self, x: &[f64], d: &[f64], opt: &HybridOptions) -> Result<StationaryPoint> {
        let start = x
            .iter()
            .zip(d)
            .map(|(a, b)| a + 0.05 * self.push_off() * b)
            .collect::<Vec<f64>>();
        let pc = self.preconditioner(&start)?;
        hybrid::search_with(self.objective(), &start, Some(d), opt, pc.as_deref())
    }

    /// The stored `path_length` of a transition state at `x` between minima
    /// `a` and `b` (the system's own measure). Default: the aligned
    /// distances `a`–`x` plus `x`–`b`.
    fn path_length(&self, a: &[f64], x: &[f64], b: &[f64]) -> Result<f64> {
        Ok(self.align(a, x)?.0 + self.align(x, b)?.0)
    }

    /// Extra numeric columns of a transition state stored at `x` (name,
    /// finite value), beside the engine's own. Default: none.
    fn saddle_columns(&self, _x: &[f64]) -> Result<Vec<(String, f64)>> {
        Ok(Vec::new())
    }
}

type LabelFn<'a> = dyn Fn(&[f64]) -> String + Send + Sync + 'a;

/// A [`System`] for an analytic objective: L-BFGS relaxations checked by
/// [`index_check`], Euclidean distance, identity alignment, `energy_r =
/// energy`, label from an optional closure (default `"min"`).
pub struct Analytic<'a> {
    /// The objective.
    pub objective: &'a dyn Objective,
    /// States of a first band, ends included. Default 12.
    pub images: usize,
    /// Duplicate tolerances. Default `1e-6` in energy, `1e-3` in distance.
    pub tolerances: Tolerances,
    /// Push-off from a saddle (length). Default `1e-2`.
    pub push_off: f64,
    /// Options of the relaxations. Default: `max|g| <= 1e-10`, steps of at most 0.1.
    pub relax: LbfgsOptions,
    /// Index check of relaxed states.
    pub index: IndexOptions,
    label: Option<Box<LabelFn<'a>>>,
}

impl<'a> Analytic<'a> {
    /// The system of `objective` with the defaults above.
    pub fn new(objective: &'a dyn Objective) -> Self {
        Self {
            objective,
            images: 12,
            tolerances: Tolerances {
                energy_r: 1e-6,
                distance: 1e-3,
            },
            push_off: 1e-2,
            relax: LbfgsOptions {
                max_step: 0.1,
                stop: StopCriteria::grad_max(1e-10),
                ..Default::default()
            },
            index: IndexOptions::default(),
            label: None,
        }
    }

    /// Labels minima by `label(x)` (no `,`, `"` or line break).
    pub fn with_label(mut self, label: impl Fn(&[f64]) -> String + Send + Sync + 'a) -> Self {
        self.label = Some(Box::new(label));
        self
    }
}

impl System for Analytic<'_> {
    fn objective(&self) -> &dyn Objective {
        self.objective
    }

    fn relax(&self, x: &[f64]) -> Result<Relaxed> {
        let r = lbfgs::minimize(self.objective, x, &self.relax)?;
        let minimum = r.converged() && {
            let c = index_check(self.objective, &r.x, None, &self.index)?;
            c.index == 0 && c.resolved
        };
        Ok(Relaxed {
            x: r.x,
            energy: r.energy,
            minimum,
        })
    }

    fn align(&self, reference: &[f64], x: &[f64]) -> Result<(f64, Vec<f64>)> {
        if reference.len() != x.len() {
            return Err(DsmError::shape(format!(
                "align: states of {} and {} entries",
                reference.len(),
                x.len()
            )));
        }
        let d = reference
            .iter()
            .zip(x)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        Ok((d, x.to_vec()))
    }

    fn describe(&self, x: &[f64], energy: f64) -> Result<Minimum> {
        let label = match &self.label {
            Some(f) => f(x),
            None => "min".to_string(),
        };
        Ok(Minimum::new(energy, energy, label))
    }

    fn energy_r(&self, energy: f64) -> f64 {
        energy
    }

    fn tolerances(&self) -> Tolerances {
        self.tolerances
    }

    fn band_images(&self) -> usize {
        self.images
    }

    fn push_off(&self) -> f64 {
        self.push_off
    }
}

//! The stabilising study (Fig. 3.15): ring seeds and ring states `1xn`, and
//! the barriers out of `1xn` (and `1x(n+1)`) for each biasing amplitude β.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::collections::HashMap;
use std::f64::consts::PI;

use super::barrier::{barrier, BarrierOptions, DesignRow};
use super::density::energy_density;
use super::fields::{biasing_amplitude, stabilising_field};
use super::thickness::{apply_thickness, mass};
use super::{bad, minimum};
use crate::error::{DsmError, Result};
use crate::landscape::connect::band::drop_coincident;
use crate::progress::Progress;
use crate::scenes::cylinder::states::{self, State};
use crate::scenes::cylinder::{classical_wavelength, Cylinder, CylinderScene};

/// A ring seed: the unbuckled state `unbuckled` (free DOFs) plus `n` inward
/// Gaussian dimples of depth `amplitude` (length) and width `width` (length,
/// standard deviation) at rest height `z`, at azimuths `θ0 + 2πk/n`, tapered
/// to zero at the held end rings (`sin(π z/L0)`).
pub fn ring_seed(
    cyl: &Cylinder,
    unbuckled: &[f64],
    n: usize,
    z: f64,
    theta0: f64,
    amplitude: f64,
    width: f64,
) -> Result<Vec<f64>> {
    if n == 0 {
        return Err(bad("dimples", ">= 1", n));
    }
    if !(width > 0.0 && amplitude.is_finite() && z.is_finite() && theta0.is_finite()) {
        return Err(DsmError::invalid(format!(
            "ring seed: width {width} must be > 0 and amplitude {amplitude}, z {z}, theta0 {theta0} finite"
        )));
    }
    if unbuckled.len() != cyl.problem().free_dofs().len() {
        return Err(DsmError::shape(format!(
            "ring seed: {} coordinates given, the problem has {} free DOFs",
            unbuckled.len(),
            cyl.problem().free_dofs().len()
        )));
    }
    let centres: Vec<(f64, f64, f64)> = (0..n)
        .map(|k| (theta0 + 2.0 * PI * k as f64 / n as f64, z, amplitude))
        .collect();
    Ok(states::with_dimples(cyl, unbuckled, &centres, width))
}

/// Options of [`stabilising_design`].
#[derive(Clone, Debug, PartialEq)]
pub struct StabiliseOptions {
    /// Dimples of the target ring state `1xn` (default 8).
    pub dimples: usize,
    /// Biasing amplitudes β (default 0, 5%, 10%, 20%).
    pub betas: Vec<f64>,
    /// Also the barrier out of `1x(n+1)` towards `1xn` (default true).
    pub neighbour_escape: bool,
    /// Ring seed: depth (thicknesses; default 5) and width (classical
    /// wavelengths, standard deviation; default 0.5) of the Gaussian dimples,
    /// height (fraction of L0; default 0.5).
    pub seed_depth: f64,
    /// See `seed_depth`.
    pub seed_width: f64,
    /// See `seed_depth`.
    pub seed_z: f64,
    /// Band options.
    pub barrier: BarrierOptions,
}

impl Default for StabiliseOptions {
    fn default() -> Self {
        Self {
            dimples: 8,
            betas: vec![0.0, 0.05, 0.10, 0.20],
            neighbour_escape: true,
            seed_depth: 5.0,
            seed_width: 0.5,
            seed_z: 0.5,
            barrier: BarrierOptions::default(),
        }
    }
}

impl StabiliseOptions {
    /// Rejects bad options for `cyl` before any work: `dimples` from 2 to
    /// half the nodes around (a dimple spans at least two), finite
    /// non-negative betas, a finite positive seed depth and width, a seed
    /// height in (0, 1), and the band options ([`BarrierOptions::validate`]).
    pub fn validate(&self, cyl: &Cylinder) -> Result<()> {
        let most = cyl.n_around / 2;
        if !(2..=most).contains(&self.dimples) {
            return Err(bad(
                "dimples",
                &format!("in [2, {most}] on this mesh"),
                self.dimples,
            ));
        }
        if let Some(&b) = self.betas.iter().find(|b| !(**b >= 0.0 && b.is_finite())) {
            return Err(bad("beta", "a finite number >= 0", b));
        }
        for (key, v) in [
            ("seed_depth", self.seed_depth),
            ("seed_width", self.seed_width),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(bad(key, "a finite number > 0", v));
            }
        }
        if !(self.seed_z > 0.0 && self.seed_z < 1.0) {
            return Err(bad("seed_z", "in (0, 1) (a fraction of L0)", self.seed_z));
        }
        self.barrier.validate(cyl)
    }
}

/// A ring state found by [`ring_state`].
#[derive(Clone, Debug, PartialEq)]
pub struct RingState {
    /// Dimples seeded.
    pub seeded: usize,
    /// The relaxed state (label, energy, negative eigenvalues).
    pub state: State,
}

/// Seeds a ring of `n` dimples on the unbuckled state `unbuckled` ([`ring_seed`],
/// first dimple at θ = 0) and relaxes it (Newton, then the stability check).
pub fn ring_state(
    cyl: &Cylinder,
    unbuckled: &[f64],
    n: usize,
    opt: &StabiliseOptions,
) -> Result<RingState> {
    let t = cyl.thickness;
    let y0 = ring_seed(
        cyl,
        unbuckled,
        n,
        opt.seed_z * cyl.scene.length(),
        0.0,
        opt.seed_depth * t,
        opt.seed_width * classical_wavelength(cyl.scene.radius, t),
    )?;
    Ok(RingState {
        seeded: n,
        state: states::relax(cyl, &y0)?,
    })
}

/// Outcome of [`stabilising_design`].
#[derive(Clone, Debug, PartialEq)]
pub struct StabiliseReport {
    /// Nodes per ring and rings.
    pub nodes: (usize, usize),
    /// The ring states `1x(n−1)`, `1xn`, `1x(n+1)` on the uniform shell.
    pub rings: Vec<RingState>,
    /// Per β: the paths `1xn → 1x(n−1)`, `1xn → 1x(n+1)` (the lower one
    /// flagged `lowest`), when asked `1x(n+1) → 1xn`, and a row
    /// `"stabilised-escape"` repeating the lower one with its change against
    /// the first β's escape barrier.
    pub rows: Vec<DesignRow>,
}

/// The stabilising study of Fig. 3.15 (see the module docs): ring states
/// `1x(n−1)`, `1xn`, `1x(n+1)` from ring seeds; for each β the field from the
/// `1xn` state's density, the three minima re-relaxed, and the barriers
/// `1xn → 1x(n∓1)` and (when asked) `1x(n+1) → 1xn` from straight bands.
pub fn stabilising_design(
    scene: &CylinderScene,
    opt: &StabiliseOptions,
    progress: &dyn Progress,
) -> Result<StabiliseReport> {
    let mut cyl = scene.build()?;
    opt.validate(&cyl)?;
    let unb = minimum(&cyl, &cyl.unbuckled()?.x, "unbuckled state")?;
    let mut rings = Vec::new();
    for n in [opt.dimples - 1, opt.dimples, opt.dimples + 1] {
        let r = ring_state(&cyl, &unb.x, n, opt)?;
        progress.note(&format!(
            "ring seed of {n}: {} E_r {:.6}, {} negative eigenvalues",
            r.state.label.text, r.state.energy_r, r.state.negative
        ));
        if r.state.negative != 0 || !r.state.converged {
            return Err(DsmError::invalid(format!(
                "the ring seed of {n} dimples relaxed to {} with {} negative eigenvalues (converged {})",
                r.state.label.text, r.state.negative, r.state.converged
            )));
        }
        rings.push(r);
    }
    let w = energy_density(&cyl, &rings[1].state.x)?;
    let m0 = mass(&cyl, &vec![cyl.thickness; cyl.mesh.triangles.len()])?;
    let mut rows: Vec<DesignRow> = Vec::new();
    let mut base: HashMap<String, f64> = HashMap::new();
    let mut escape0: Option<f64> = None;
    for &beta in &opt.betas {
        let field = stabilising_field(&cyl, &w, beta)?;
        apply_thickness(&mut cyl, Some(&field))?;
        let mins: Vec<State> = rings
            .iter()
            .map(|r| {
                minimum(
                    &cyl,
                    &r.state.x,
                    &format!("beta {beta}: ring of {}", r.seeded),
                )
            })
            .collect::<Result<_>>()?;
        let mut pairs = vec![(1usize, 0usize), (1, 2)];
        if opt.neighbour_escape {
            pairs.push((2, 1));
        }
        // a ring seed that relaxed onto another ring's state (on a fine mesh
        // the 7-dimple ring can fall into 1x8) gives no path
        let tol = 1e-3 * cyl.thickness;
        pairs.retain(|&(a, b)| {
            let same = drop_coincident(&[mins[a].x.clone(), mins[b].x.clone()], tol).len() < 2;
            if same {
                progress.note(&format!(
                    "beta {beta}: rings of {} and {} relaxed to the same state ({}): no path",
                    rings[a].seeded, rings[b].seeded, mins[a].label.text
                ));
            }
            !same
        });
        let mut out_of_n: Vec<usize> = Vec::new();
        let mut last_path: Vec<Vec<f64>> = Vec::new();
        for (a, b) in pairs {
            progress.note(&format!(
                "beta {beta}: path {} -> {}",
                mins[a].label.text, mins[b].label.text
            ));
            // 1x(n+1) -> 1xn starts from the relaxed 1xn -> 1x(n+1) band, reversed
            let band = if (a, b) == (2, 1) && !last_path.is_empty() {
                let mut r: Vec<Vec<f64>> = last_path.iter().rev().cloned().collect();
                r[0] = mins[a].x.clone();
                let l = r.len() - 1;
                r[l] = mins[b].x.clone();
                r
            } else {
                vec![mins[a].x.clone(), mins[b].x.clone()]
            };
            let bar = barrier(&cyl, &band, &opt.barrier, progress)?;
            if (a, b) == (1, 2) {
                last_path = bar.path.clone();
            }
            if a == 1 {
                out_of_n.push(rows.len());
            }
            let key = format!("{a}-{b}");
            let b0 = *base.entry(key).or_insert(bar.barrier_r);
            rows.push(DesignRow {
                design: "stabilised".into(),
                mass_ratio: mass(&cyl, &field)? / m0,
                beta: biasing_amplitude(&field)?,
                from: mins[a].label.text.clone(),
                to: mins[b].label.text.clone(),
                from_energy_r: mins[a].energy_r,
                change_percent: 100.0 * (bar.barrier_r / b0 - 1.0),
                probe_z: None,
                lowest: false,
                barrier: bar,
                thickness: field.clone(),
            });
        }
        // the escape out of 1xn: the lower of its paths, against the first β's
        let Some(low) = out_of_n.iter().copied().min_by(|&i, &j| {
            rows[i]
                .barrier
                .barrier_r
                .total_cmp(&rows[j].barrier.barrier_r)
        }) else {
            continue;
        };
        rows[low].lowest = true;
        let mut esc = rows[low].clone();
        let e0 = *escape0.get_or_insert(esc.barrier.barrier_r);
        esc.design = "stabilised-escape".into();
        esc.change_percent = 100.0 * (esc.barrier.barrier_r / e0 - 1.0);
        rows.push(esc);
    }
    apply_thickness(&mut cyl, None)?;
    Ok(StabiliseReport {
        nodes: (cyl.n_around, cyl.n_along),
        rings,
        rows,
    })
}

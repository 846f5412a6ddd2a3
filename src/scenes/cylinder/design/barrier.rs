//! The barrier between two minima over a band (string method, saddle
//! refinement, descent from the saddle), and the row of the barrier table
//! both design studies report it in.

use std::time::Instant;

use crate::error::{DsmError, Result};
use crate::landscape::connect::band::{band_tangent, drop_coincident, interior_minimum};
use crate::path::pipeline;
use crate::progress::Progress;
use crate::scenes::cylinder::saddles::{refine_saddle_along, transition_options};
use crate::scenes::cylinder::states;
use crate::scenes::cylinder::Cylinder;

/// Options of [`barrier`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarrierOptions {
    /// Band intervals (images − 1).
    pub images: usize,
    /// Iteration limit of each band relaxation round.
    pub path_iterations: usize,
    /// Descend from the saddle along ± its unstable mode (two relaxations)
    /// to report the minima it joins.
    pub descend: bool,
    /// Levels of splitting at intermediate minima (default 1): a relaxed
    /// profile with an interior local minimum deeper than `split_tol` below
    /// the maxima on both sides is cut there, the image relaxed to a minimum
    /// and the barrier taken over the first part only (the escape out of the
    /// band's first end).
    pub split_depth: usize,
    /// Least depth (`E_r`) of an intermediate minimum (default 1e-3).
    pub split_tol: f64,
}

impl BarrierOptions {
    /// Rejects bad band options for `cyl` before any work (sizes within
    /// memory, [`crate::path::budget::check_band`]; a finite
    /// split tolerance >= 0; at most 16 split levels).
    pub fn validate(&self, cyl: &Cylinder) -> Result<()> {
        crate::path::budget::check_band(
            crate::solve::Objective::dim(cyl.problem()),
            self.images,
            self.path_iterations,
        )?;
        if !(self.split_tol >= 0.0 && self.split_tol.is_finite()) {
            return Err(super::bad(
                "split_tol",
                "a finite number >= 0",
                self.split_tol,
            ));
        }
        if self.split_depth > 16 {
            return Err(super::bad("split_depth", "at most 16", self.split_depth));
        }
        Ok(())
    }
}

impl Default for BarrierOptions {
    fn default() -> Self {
        Self {
            images: 10,
            path_iterations: 60,
            descend: true,
            split_depth: 1,
            split_tol: 1e-3,
        }
    }
}

/// Outcome of [`barrier`]. Energies are `E_r` (units of the uniform shell's `kb`).
#[derive(Clone, Debug, PartialEq)]
pub struct Barrier {
    /// `E_r` of the band's first end (the minimum the barrier is counted from).
    pub from_energy_r: f64,
    /// `E_r` of the band's last end.
    pub to_energy_r: f64,
    /// Band maximum minus `from_energy_r`.
    pub string_barrier_r: f64,
    /// Saddle `E_r` minus `from_energy_r` when a first-order saddle was
    /// found, else the string barrier.
    pub barrier_r: f64,
    /// `E_r` of the refined saddle, when found.
    pub saddle_energy_r: Option<f64>,
    /// The refined saddle (free DOFs), when found.
    pub saddle: Option<Vec<f64>>,
    /// True when the saddle met the refinement's own tolerance (else it is
    /// the band's top image, itself a first-order saddle within the band tolerance).
    pub refined: bool,
    /// `E_r` of the minima reached by descending along ± the unstable mode.
    pub descends_to: Option<(f64, f64)>,
    /// The relaxed band (free DOFs) and its `E_r` profile (the whole band,
    /// also when the barrier was taken over a part of it).
    pub path: Vec<Vec<f64>>,
    /// See `path`.
    pub path_energy_r: Vec<f64>,
    /// The intermediate minimum the band was cut at (`E_r`, label), if any;
    /// the barrier is then over the part before it.
    pub intermediate: Option<(f64, String)>,
    /// `"saddle"`, `"no-interior-maximum"` or why no saddle qualified.
    pub outcome: String,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The barrier from `band[0]` over the band to `band[last]` on `cyl`'s
/// current model: the states of `band` (ends: two minima of this model,
/// interior: any guess, e.g. probing states or an earlier path) are resampled
/// to `images + 1` images at equal arc length, relaxed by the string method
/// with the survey's band options, and the top image is refined to a
/// first-order saddle as the survey does.
pub fn barrier(
    cyl: &Cylinder,
    band: &[Vec<f64>],
    opt: &BarrierOptions,
    progress: &dyn Progress,
) -> Result<Barrier> {
    barrier_at(cyl, band, opt, 0, progress)
}

fn barrier_at(
    cyl: &Cylinder,
    band: &[Vec<f64>],
    opt: &BarrierOptions,
    depth: usize,
    progress: &dyn Progress,
) -> Result<Barrier> {
    let start = Instant::now();
    if band.len() < 2 || opt.images < 2 {
        return Err(DsmError::invalid(format!(
            "a barrier needs a band of >= 2 states and >= 2 intervals (got {} states, {} intervals)",
            band.len(),
            opt.images
        )));
    }
    let t = cyl.thickness;
    // drop states that coincide with the previous one (keeping the last end)
    let kept = drop_coincident(band, 1e-3 * t);
    if kept.len() < 2 {
        return Err(DsmError::invalid("the band's ends coincide"));
    }
    let band = pipeline::resample(&kept, opt.images)?;
    let topt = transition_options(cyl, false, opt.path_iterations);
    let rep = pipeline::run(cyl.problem(), band, &topt, progress)?;
    let path = rep.checked().path.clone();
    let e: Vec<f64> = path.energies.iter().map(|&v| cyl.energy_r(v)).collect();
    let m = e.len() - 1;
    let split = interior_minimum(&e, opt.split_tol);
    if let (Some(k), true) = (split, depth < opt.split_depth) {
        let st = states::relax(cyl, &path.images[k])?;
        let distinct = (st.energy_r - e[0]).abs() > 1e-4 && (st.energy_r - e[m]).abs() > 1e-4;
        if st.negative == 0 && st.converged && distinct {
            progress.note(&format!(
                "band cut at an intermediate minimum {} (E_r {:.6}, image {k} of {m})",
                st.label.text, st.energy_r
            ));
            let mut sub = path.images[..=k].to_vec();
            sub[k] = st.x.clone();
            let mut inner = barrier_at(cyl, &sub, opt, depth + 1, progress)?;
            inner.intermediate = Some((st.energy_r, st.label.text.clone()));
            inner.outcome = format!("split;{}", inner.outcome);
            inner.path = path.images.clone();
            inner.path_energy_r = e.clone();
            inner.seconds = start.elapsed().as_secs_f64();
            return Ok(inner);
        }
    }
    let mut out = Barrier {
        from_energy_r: e[0],
        to_energy_r: e[m],
        string_barrier_r: e[path.ts_index] - e[0],
        barrier_r: e[path.ts_index] - e[0],
        saddle_energy_r: None,
        saddle: None,
        refined: false,
        descends_to: None,
        path: path.images.clone(),
        path_energy_r: e.clone(),
        intermediate: None,
        outcome: String::new(),
        seconds: 0.0,
    };
    if path.ts_index == 0 || path.ts_index == m {
        out.outcome = "no-interior-maximum".into();
    } else {
        let k = path.ts_index;
        let tangent = band_tangent(&path.images, k);
        match refine_saddle_along(cyl, &path.images[k], Some(&tangent))? {
            Err(no) => out.outcome = no.why,
            Ok(r) => {
                let es = cyl.energy_r(r.energy);
                out.saddle_energy_r = Some(es);
                out.barrier_r = es - e[0];
                out.refined = r.converged;
                out.outcome = "saddle".into();
                if opt.descend {
                    if let Some([minus, plus]) = states::descents(cyl, &r.x)? {
                        out.descends_to = Some((minus.energy_r, plus.energy_r));
                    }
                }
                out.saddle = Some(r.x);
            }
        }
    }
    out.seconds = start.elapsed().as_secs_f64();
    progress.note(&format!(
        "barrier {:.6} E_r (string {:.6}; {}; {:.1} s)",
        out.barrier_r, out.string_barrier_r, out.outcome, out.seconds
    ));
    Ok(out)
}

/// One design's row of the barrier table.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignRow {
    /// `"original"`, `"designed"`, `"uniform"`, `"stabilised"` (one row per path), `"stabilised-escape"` (the lowest path out of the target state, repeated).
    pub design: String,
    /// Mass over the uniform shell's.
    pub mass_ratio: f64,
    /// `t_max / t_min − 1` of the field.
    pub beta: f64,
    /// Labels of the minima the barrier is counted from and the band goes to.
    pub from: String,
    /// See `from`.
    pub to: String,
    /// `E_r` of the `from` minimum (relaxed on this design).
    pub from_energy_r: f64,
    /// The barrier (`E_r`).
    pub barrier: Barrier,
    /// Relative change of the barrier against the reference row (percent):
    /// the original's lowest barrier (buckling), the β = first row of the same
    /// path (stabilising).
    pub change_percent: f64,
    /// Probe height (fraction of L0) that seeded the single dimple (buckling rows).
    pub probe_z: Option<f64>,
    /// True on the row with the design's lowest barrier (buckling: over the
    /// probe heights; stabilising: over the escape paths of the state).
    pub lowest: bool,
    /// Per-triangle thickness of the design.
    pub thickness: Vec<f64>,
}

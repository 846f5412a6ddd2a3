//! The buckling-resistance study (Fig. 3.14): the 0 → 1 dimple paths out of
//! the unbuckled state, and their barriers on the original cylinder, the
//! designed field and the uniform thickening of the same mass.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::barrier::{barrier, Barrier, BarrierOptions, DesignRow};
use super::density::energy_density;
use super::fields::{biasing_amplitude, buckling_field, uniform_field};
use super::thickness::{apply_thickness, mass};
use super::{bad, minimum};
use crate::error::{DsmError, Result};
use crate::progress::Progress;
use crate::scenes::cylinder::states::{self, State};
use crate::scenes::cylinder::{Cylinder, CylinderScene};

/// Options of [`buckling_design`].
#[derive(Clone, Debug, PartialEq)]
pub struct BucklingDesignOptions {
    /// Relative mass increase m (default 0.01).
    pub mass_increase: f64,
    /// Probe heights (fractions of L0) seeding the single dimple, each giving
    /// one 0 → 1 path; a design's barrier is the lowest (default 0.5, 0.4, 0.3, 0.2).
    pub probe_z: Vec<f64>,
    /// Thicken by the positive part of the θ-averaged change only ([`buckling_field`]).
    pub positive_part: bool,
    /// Band options.
    pub barrier: BarrierOptions,
}

impl Default for BucklingDesignOptions {
    fn default() -> Self {
        Self {
            mass_increase: 0.01,
            probe_z: vec![0.5, 0.4, 0.3, 0.2],
            positive_part: false,
            barrier: BarrierOptions::default(),
        }
    }
}

impl BucklingDesignOptions {
    /// Rejects bad options for `cyl` before any work: a finite mass
    /// increase in (0, 1], at least one probe height, each in (0, 1), and
    /// the band options ([`BarrierOptions::validate`]).
    pub fn validate(&self, cyl: &Cylinder) -> Result<()> {
        if !(self.mass_increase > 0.0 && self.mass_increase <= 1.0) {
            return Err(super::bad("mass_increase", "in (0, 1]", self.mass_increase));
        }
        if self.probe_z.is_empty() {
            return Err(super::bad("probe_z", "at least one height", "none"));
        }
        if let Some(&z) = self.probe_z.iter().find(|z| !(**z > 0.0 && **z < 1.0)) {
            return Err(super::bad(
                "probe_z",
                "heights in (0, 1) (fractions of L0)",
                z,
            ));
        }
        self.barrier.validate(cyl)
    }
}

/// Outcome of [`buckling_design`].
#[derive(Clone, Debug, PartialEq)]
pub struct BucklingDesignReport {
    /// Nodes per ring and rings.
    pub nodes: (usize, usize),
    /// Rows: original, designed (+m mass), uniform (+m mass), one per probe
    /// height that released a single dimple.
    pub rows: Vec<DesignRow>,
    /// Per-triangle energy-density change TS − unbuckled of the original
    /// cylinder (its lowest 0 → 1 saddle).
    pub delta_w: Vec<f64>,
    /// The original's unbuckled state (free DOFs).
    pub unbuckled: Vec<f64>,
    /// The saddle of each row (free DOFs), when found.
    pub saddles: Vec<Option<Vec<f64>>>,
}

/// One buckling path of [`single_dimple_paths`].
#[derive(Clone, Debug, PartialEq)]
pub struct DimplePath {
    /// Probe height (fraction of L0).
    pub probe_z: f64,
    /// The released minimum (label `1x1` on the 0 → 1 path).
    pub dimple: State,
    /// The barrier from the unbuckled state over the band through the probing states.
    pub barrier: Barrier,
}

/// The buckling paths of `cyl`'s current model out of the unbuckled
/// minimum `unbuckled`: a probe at θ = 0 and each height of `probe_z`
/// (fractions of L0); a probe that releases a buckled minimum (usually a
/// single dimple, the 0 → 1 path; a design without a single-dimple minimum
/// at that height may release into more dimples) gives a band (unbuckled,
/// probing states, released minimum) and its barrier; probes that return to
/// the unbuckled state are reported and skipped.
pub fn single_dimple_paths(
    cyl: &mut Cylinder,
    unbuckled: &State,
    probe_z: &[f64],
    opt: &BarrierOptions,
    progress: &dyn Progress,
) -> Result<Vec<DimplePath>> {
    let mut out = Vec::new();
    for &zf in probe_z {
        if !(zf > 0.0 && zf < 1.0) {
            return Err(bad("probe_z", "in (0, 1)", zf));
        }
        let z = zf * cyl.scene.length();
        let probe = states::probe(cyl, &unbuckled.x, 0.0, z, progress)?;
        let d = probe.released;
        if d.negative != 0 || !d.converged || d.label.dimples == 0 {
            progress.note(&format!(
                "probe at z = {zf} L0 released into {} ({} negative eigenvalues, converged {}): no path",
                d.label.text, d.negative, d.converged
            ));
            continue;
        }
        let mut band: Vec<Vec<f64>> = probe.samples.iter().map(|s| s.state.clone()).collect();
        band[0] = unbuckled.x.clone();
        band.push(d.x.clone());
        progress.note(&format!(
            "probe at z = {zf} L0: {} E_r {:.6} (dimple at z = {:.3} L0)",
            d.label.text,
            d.energy_r,
            d.label.found[0].z / cyl.scene.length()
        ));
        let b = barrier(cyl, &band, opt, progress)?;
        out.push(DimplePath {
            probe_z: zf,
            dimple: d,
            barrier: b,
        });
    }
    Ok(out)
}

/// The buckling-resistance study of Fig. 3.14 at the scene's λ: for the
/// original cylinder, then the designed field (from the original's lowest
/// 0 → 1 saddle, [`buckling_field`]) and the uniform field of the same mass,
/// the unbuckled state (re-relaxed on every design) and the 0 → 1 paths of
/// [`single_dimple_paths`]; a design's barrier is its lowest first-order
/// saddle (the lowest band maximum when no path gave one).
pub fn buckling_design(
    scene: &CylinderScene,
    opt: &BucklingDesignOptions,
    progress: &dyn Progress,
) -> Result<BucklingDesignReport> {
    let mut cyl = scene.build()?;
    opt.validate(&cyl)?;
    let unb = minimum(&cyl, &cyl.unbuckled()?.x, "unbuckled state")?;
    let m0 = mass(&cyl, &vec![cyl.thickness; cyl.mesh.triangles.len()])?;
    let mut rows: Vec<DesignRow> = Vec::new();
    let mut saddles = Vec::new();
    let mut delta_w = Vec::new();
    let mut reference = f64::NAN;
    let mut fields: Vec<(&str, Vec<f64>)> =
        vec![("original", vec![cyl.thickness; cyl.mesh.triangles.len()])];
    let mut k = 0;
    while k < fields.len() {
        let (name, field) = fields[k].clone();
        k += 1;
        let u = if name == "original" {
            unb.clone()
        } else {
            apply_thickness(&mut cyl, Some(&field))?;
            minimum(&cyl, &unb.x, &format!("{name}: unbuckled state"))?
        };
        progress.note(&format!("{name}: unbuckled E_r {:.6}", u.energy_r));
        let paths = single_dimple_paths(&mut cyl, &u, &opt.probe_z, &opt.barrier, progress)?;
        // the lowest first-order saddle; band maxima only when no path has one
        let with_saddle: Vec<usize> = (0..paths.len())
            .filter(|&i| paths[i].barrier.saddle.is_some())
            .collect();
        let pool = if with_saddle.is_empty() {
            (0..paths.len()).collect()
        } else {
            with_saddle
        };
        let low = pool.into_iter().min_by(|&a, &b| {
            paths[a]
                .barrier
                .barrier_r
                .total_cmp(&paths[b].barrier.barrier_r)
        });
        let Some(low) = low else {
            if name == "original" {
                return Err(DsmError::invalid(
                    "original: no probe height released a buckled minimum",
                ));
            }
            progress.note(&format!(
                "{name}: no probe height released a buckled minimum (no row)"
            ));
            continue;
        };
        if name == "original" {
            reference = paths[low].barrier.barrier_r;
            let p = &paths[low].barrier;
            let ts = p
                .saddle
                .clone()
                .unwrap_or_else(|| p.path[argmax(&p.path_energy_r)].clone());
            let w_ts = energy_density(&cyl, &ts)?;
            let w_unb = energy_density(&cyl, &unb.x)?;
            delta_w = w_ts.iter().zip(&w_unb).map(|(a, b)| a - b).collect();
            fields.push((
                "designed",
                buckling_field(&cyl, &delta_w, opt.mass_increase, opt.positive_part)?,
            ));
            fields.push(("uniform", uniform_field(&cyl, opt.mass_increase)));
        }
        let mass_ratio = mass(&cyl, &field)? / m0;
        for (i, p) in paths.into_iter().enumerate() {
            saddles.push(p.barrier.saddle.clone());
            rows.push(DesignRow {
                design: name.into(),
                mass_ratio,
                beta: biasing_amplitude(&field)?,
                from: u.label.text.clone(),
                to: p.dimple.label.text.clone(),
                from_energy_r: u.energy_r,
                change_percent: 100.0 * (p.barrier.barrier_r / reference - 1.0),
                probe_z: Some(p.probe_z),
                lowest: i == low,
                barrier: p.barrier,
                thickness: field.clone(),
            });
        }
    }
    apply_thickness(&mut cyl, None)?;
    Ok(BucklingDesignReport {
        nodes: (cyl.n_around, cyl.n_along),
        rows,
        delta_w,
        unbuckled: unb.x,
        saddles,
    })
}

fn argmax(v: &[f64]) -> usize {
    (0..v.len())
        .max_by(|&a, &b| v[a].total_cmp(&v[b]))
        .unwrap_or(0)
}

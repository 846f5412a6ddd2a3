//! Landscape design by thickness (thesis §3.4.5–3.4.6, Figs. 3.14–3.15): a
//! per-triangle thickness field mapped onto the spring network, per-triangle
//! elastic energy densities, the two designs of the thesis and the barrier
//! between two minima of a (re-)modelled cylinder.
//!
//! **Thickness → network** ([`element_parameters`]): triangle `e` has
//! thickness `t_e`; a bond gets `t_bond` = mean of the thicknesses of the
//! (one or two) triangles containing it and `S = Y t_bond`; a dihedral gets
//! `t_hinge` = mean of its two triangles and `B = Y t_hinge³ / (12 (1 − ν²))`;
//! the kernels then use `ks = S √3/4`, `kb = 2B/√3` as for the uniform shell
//! ([`super::Cylinder::set_model`]). Mass ([`mass`]) is `Σ_e A_e t_e` (unit
//! density, rest areas `A_e`). Energies stay in units of the *uniform*
//! shell's `kb` ([`super::Cylinder::energy_r`]), so barriers of different
//! designs compare directly.
//!
//! **Energy density** ([`energy_density`]): each bond's energy at a state is
//! split equally among its triangles, each hinge's half to each of its two
//! triangles ([`crate::io::vtk::energy_density_by_term`]), divided by the
//! rest area: `Σ_e A_e w_e` is the elastic energy.
//!
//! **Buckling resistance** ([`buckling_field`], Fig. 3.14): with `Δw_e` the
//! density change from the unbuckled state to the single-dimple transition
//! state, averaged over θ in every row of triangles (binned by centroid
//! height, [`row_average`]), `t_e = t0 (1 + c Δw̄(z_e))` with `c > 0` fixed
//! by the mass `(1 + m) M0`. "Thickness proportional to the local energy
//! density change" is read as the *added* thickness being proportional to
//! it: a pure proportionality `t ∝ Δw̄` would make near-zero (and negative)
//! thickness where the change vanishes.
//!
//! **Stabilising a state** ([`stabilising_field`], Fig. 3.15): thickness
//! decreasing linearly in the state's energy density, mass unchanged:
//! `t_e = c (1 + β (1 − ŵ_e))`, `ŵ_e = (w_e − w_min)/(w_max − w_min)`, so
//! `t_max / t_min − 1 = β` (eq. 3.5) exactly and `c` fixed by `M = M0`. This
//! is our reading of "inversely proportional" (a literal `t ∝ 1/w` has no
//! bound on `t_max/t_min` where `w → 0` and no free amplitude β).
//!
//! **Barriers** ([`barrier`]): the survey's machinery without its database:
//! a band relaxed by the string method through [`crate::path::pipeline::run`]
//! (options of the survey's paths), its top image refined to a first-order
//! saddle ([`super::survey`]'s refinement), and a descent along ± the
//! unstable mode to see which minima the saddle joins.

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::collections::HashMap;
use std::f64::consts::PI;
use std::time::Instant;

use super::states::{self, eig_options, State};
use super::survey::{drop_coincident, interior_minimum, refine_saddle, transition_options};
use super::{Cylinder, CylinderScene, NU};
use crate::error::{DsmError, Result};
use crate::path::pipeline;
use crate::path::saddle::lowest_modes;
use crate::progress::Progress;

/// An invalid-argument error naming the option.
fn bad(key: &str, rule: &str, value: impl std::fmt::Display) -> DsmError {
    DsmError::invalid(format!("`{key}` must be {rule} (got {value})"))
}

/// Rest area of every triangle of the mesh (length²), in the mesh's order.
pub fn triangle_areas(cyl: &Cylinder) -> Vec<f64> {
    let p = &cyl.mesh.points;
    cyl.mesh
        .triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (p[t[0]], p[t[1]], p[t[2]]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
        })
        .collect()
}

/// Mass `Σ_e A_e t_e` of a per-triangle thickness field (unit density).
pub fn mass(cyl: &Cylinder, thickness: &[f64]) -> Result<f64> {
    check_field(cyl, "thickness", thickness)?;
    Ok(triangle_areas(cyl)
        .iter()
        .zip(thickness)
        .map(|(a, t)| a * t)
        .sum())
}

fn check_field(cyl: &Cylinder, what: &str, v: &[f64]) -> Result<()> {
    let n = cyl.mesh.triangles.len();
    if v.len() != n {
        return Err(DsmError::shape(format!(
            "{what}: {} values given, the mesh has {n} triangles",
            v.len()
        )));
    }
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(DsmError::invalid(format!(
            "{what}: value {} of triangle {k} is not finite",
            v[k]
        )));
    }
    Ok(())
}

/// Triangles (0-based, mesh order) containing each undirected edge.
fn edge_triangles(cyl: &Cylinder) -> HashMap<(usize, usize), Vec<usize>> {
    let mut map: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (k, t) in cyl.mesh.triangles.iter().enumerate() {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            map.entry((a.min(b), a.max(b))).or_default().push(k);
        }
    }
    map
}

/// Per-bond `S` and per-dihedral `B` (indexed by type, one type per element
/// as the scene builds them; [`super::Cylinder::set_model`]'s input) of a
/// per-triangle thickness field: `S = Y t_bond`, `B = Y t_hinge³ / (12 (1 − ν²))`
/// with `t_bond`, `t_hinge` the mean thickness of the element's triangles.
/// Thicknesses must be finite and > 0.
pub fn element_parameters(cyl: &Cylinder, thickness: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    check_field(cyl, "thickness", thickness)?;
    if let Some(k) = thickness.iter().position(|&t| !(t > 0.0)) {
        return Err(DsmError::invalid(format!(
            "thickness of triangle {k} is {} (must be > 0)",
            thickness[k]
        )));
    }
    let lm = &cyl.legacy;
    if lm.s.len() != lm.blist.len() || lm.b.len() != lm.dlist.len() {
        return Err(DsmError::invalid(
            "the cylinder's network shares element types; per-element parameters need one type per element",
        ));
    }
    let edges = edge_triangles(cyl);
    let y = cyl.scene.young;
    let mean_t = |a: i32, b: i32| -> Result<f64> {
        let (a, b) = ((a - 1) as usize, (b - 1) as usize);
        let tris = edges.get(&(a.min(b), a.max(b))).ok_or_else(|| {
            DsmError::invalid(format!("edge ({a}, {b}) of the network is on no triangle"))
        })?;
        Ok(tris.iter().map(|&k| thickness[k]).sum::<f64>() / tris.len() as f64)
    };
    let mut s = vec![0.0; lm.s.len()];
    for row in &lm.blist {
        s[(row[2] - 1) as usize] = y * mean_t(row[0], row[1])?;
    }
    let mut b = vec![0.0; lm.b.len()];
    for row in &lm.dlist {
        let t = mean_t(row[1], row[2])?;
        b[(row[4] - 1) as usize] = y * t.powi(3) / (12.0 * (1.0 - NU * NU));
    }
    Ok((s, b))
}

/// Remodels `cyl` with a per-triangle thickness field (`None`: the uniform
/// shell of the scene). Keeps λ; states of the old model must be re-relaxed.
pub fn apply_thickness(cyl: &mut Cylinder, thickness: Option<&[f64]>) -> Result<()> {
    let params = thickness.map(|t| element_parameters(cyl, t)).transpose()?;
    cyl.set_model(params)
}

/// Elastic energy per unit rest area of every triangle at free-DOF state `y`
/// on the current model (energy / length²; see the module docs).
pub fn energy_density(cyl: &Cylinder, y: &[f64]) -> Result<Vec<f64>> {
    let x = cyl.expand(y)?;
    let terms = crate::io::vtk::energy_density_by_term(
        cyl.problem().model(),
        &cyl.mesh.triangles,
        &cyl.legacy.coordinates,
        &x,
    )?;
    let mut w = vec![0.0; cyl.mesh.triangles.len()];
    for (_, d) in terms {
        for (a, b) in w.iter_mut().zip(d) {
            *a += b;
        }
    }
    Ok(w)
}

/// Row (0-based, from z = 0) of every triangle: its centroid's rest height
/// binned into the `n_along − 1` intervals between rings.
pub fn triangle_rows(cyl: &Cylinder) -> Vec<usize> {
    let rows = cyl.n_along - 1;
    let h = cyl.scene.length() / rows as f64;
    cyl.mesh
        .triangles
        .iter()
        .map(|t| {
            let zc = t.iter().map(|&n| cyl.mesh.points[n][2]).sum::<f64>() / 3.0;
            ((zc / h).floor().max(0.0) as usize).min(rows - 1)
        })
        .collect()
}

/// The area-weighted mean of a per-triangle field over each row of
/// triangles ([`triangle_rows`]), given back per triangle (the θ average).
pub fn row_average(cyl: &Cylinder, v: &[f64]) -> Result<Vec<f64>> {
    check_field(cyl, "field", v)?;
    let rows = triangle_rows(cyl);
    let area = triangle_areas(cyl);
    let mut sum = vec![0.0; cyl.n_along - 1];
    let mut wsum = vec![0.0; cyl.n_along - 1];
    for k in 0..v.len() {
        sum[rows[k]] += area[k] * v[k];
        wsum[rows[k]] += area[k];
    }
    Ok(rows.iter().map(|&r| sum[r] / wsum[r]).collect())
}

/// The buckling-resistance field (Fig. 3.14): `t_e = t0 (1 + c Δw̄_e)`
/// with `Δw̄` the row average of `delta_w` (per triangle, energy / length²:
/// density at the transition state minus at the unbuckled state; with
/// `positive_part` only its positive part `max(Δw̄, 0)`, so no row is
/// thinned) and `c` such that the mass is `(1 + mass_increase) M0`,
/// `M0 = t0 Σ A_e`. Errors when `Σ A_e Δw̄_e ≤ 0` (no `c > 0` exists) or a
/// thickness would be ≤ 0.
pub fn buckling_field(
    cyl: &Cylinder,
    delta_w: &[f64],
    mass_increase: f64,
    positive_part: bool,
) -> Result<Vec<f64>> {
    if !(mass_increase > 0.0 && mass_increase.is_finite()) {
        return Err(bad("mass_increase", "a finite number > 0", mass_increase));
    }
    let mut avg = row_average(cyl, delta_w)?;
    if positive_part {
        for v in &mut avg {
            *v = v.max(0.0);
        }
    }
    let area = triangle_areas(cyl);
    let t0 = cyl.thickness;
    let m0 = t0 * area.iter().sum::<f64>();
    let weighted: f64 = area.iter().zip(&avg).map(|(a, d)| a * d).sum();
    if !(weighted > 0.0) {
        return Err(DsmError::invalid(format!(
            "the energy density change has area integral {weighted:e} <= 0: no thickening proportional to it adds mass"
        )));
    }
    let c = mass_increase * m0 / (t0 * weighted);
    let t: Vec<f64> = avg.iter().map(|d| t0 * (1.0 + c * d)).collect();
    if let Some(k) = t.iter().position(|&v| !(v > 0.0)) {
        return Err(DsmError::invalid(format!(
            "the buckling design makes triangle {k} {} thick (<= 0): mass increase {mass_increase} too large",
            t[k]
        )));
    }
    Ok(t)
}

/// The uniform thickening of the same mass increase: `t_e = (1 + m) t0`.
pub fn uniform_field(cyl: &Cylinder, mass_increase: f64) -> Vec<f64> {
    vec![(1.0 + mass_increase) * cyl.thickness; cyl.mesh.triangles.len()]
}

/// The stabilising field (Fig. 3.15): `t_e = c (1 + β (1 − ŵ_e))`,
/// `ŵ = (w − w_min)/(w_max − w_min)` of the state's density `w` (per
/// triangle), `c` such that the mass is the uniform shell's; `β ≥ 0` is
/// `t_max/t_min − 1`. A constant `w` (or β = 0) gives the uniform shell.
pub fn stabilising_field(cyl: &Cylinder, w: &[f64], beta: f64) -> Result<Vec<f64>> {
    check_field(cyl, "energy density", w)?;
    if !(beta >= 0.0 && beta.is_finite()) {
        return Err(bad("beta", "a finite number >= 0", beta));
    }
    let (lo, hi) = w
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = hi - lo;
    let shape: Vec<f64> = w
        .iter()
        .map(|&v| {
            let wh = if span > 0.0 { (v - lo) / span } else { 0.0 };
            1.0 + beta * (1.0 - wh)
        })
        .collect();
    let area = triangle_areas(cyl);
    let m0 = cyl.thickness * area.iter().sum::<f64>();
    let m: f64 = area.iter().zip(&shape).map(|(a, s)| a * s).sum();
    let c = m0 / m;
    Ok(shape.into_iter().map(|s| c * s).collect())
}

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
    Ok(super::states::with_dimples(cyl, unbuckled, &centres, width))
}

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
        match refine_saddle(cyl, &path.images[path.ts_index])? {
            Err(why) => out.outcome = why,
            Ok(r) => {
                let es = cyl.energy_r(r.energy);
                out.saddle_energy_r = Some(es);
                out.barrier_r = es - e[0];
                out.refined = r.converged;
                out.outcome = "saddle".into();
                if opt.descend {
                    if let Some(v) = lowest_modes(cyl.problem(), &r.x, 1, &eig_options())?.first() {
                        let vmax = v.vector.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                        let mut ends = Vec::new();
                        for sign in [-1.0, 1.0] {
                            let y: Vec<f64> =
                                r.x.iter()
                                    .zip(&v.vector)
                                    .map(|(x, d)| x + sign * 0.5 * t * d / vmax.max(1e-300))
                                    .collect();
                            ends.push(states::relax(cyl, &y)?.energy_r);
                        }
                        out.descends_to = Some((ends[0], ends[1]));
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
    /// `"original"`, `"designed"`, `"uniform"`, `"stabilised"`.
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

/// Relaxes `y0` on the current model and requires a minimum (no negative eigenvalue).
fn minimum(cyl: &Cylinder, y0: &[f64], what: &str) -> Result<State> {
    let st = states::relax(cyl, y0)?;
    if st.negative != 0 || !st.converged {
        return Err(DsmError::invalid(format!(
            "{what}: relaxation ended on a state with {} negative eigenvalues (converged {})",
            st.negative, st.converged
        )));
    }
    Ok(st)
}

/// `t_max / t_min − 1` of a field.
pub fn biasing_amplitude(thickness: &[f64]) -> f64 {
    let (lo, hi) = thickness
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    hi / lo - 1.0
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
                beta: biasing_amplitude(&field),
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
        opt.seed_width * super::classical_wavelength(cyl.scene.radius, t),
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
    if opt.dimples < 2 {
        return Err(bad("dimples", ">= 2", opt.dimples));
    }
    let mut cyl = scene.build()?;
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
            let key = format!("{a}-{b}");
            let b0 = *base.entry(key).or_insert(bar.barrier_r);
            rows.push(DesignRow {
                design: "stabilised".into(),
                mass_ratio: mass(&cyl, &field)? / m0,
                beta: biasing_amplitude(&field),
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
        // the escape out of 1xn: the lower of its two paths, against the first β's
        let n0 = rows.len() - if opt.neighbour_escape { 3 } else { 2 };
        let low = if rows[n0].barrier.barrier_r <= rows[n0 + 1].barrier.barrier_r {
            n0
        } else {
            n0 + 1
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

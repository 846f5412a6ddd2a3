//! The axially compressed cylinder of thesis §3.4: stable states, transition
//! paths and energy landscapes (Figs. 3.10–3.13).
//!
//! Scene ([`CylinderScene`] → [`Cylinder`]): a cylinder of radius R0, length
//! L0 = 2 A0 R0 and thickness t = R0 / (R0/t), as the thesis's legacy spring
//! network (edge springs `ks (r − r0)²`, `ks = S √3 / 4`, and dihedrals
//! `kb (1 + cos(φ − φ0))`, `kb = 2B/√3`) with `S = E t` and
//! `B = E t³ / (12 (1 − ν²))`, ν = 1/3 (the Poisson ratio of a
//! near-equilateral spring network, Seung & Nelson 1988; it enters `B`, the
//! classical buckling strain and `E_r`). The mesh is the staggered
//! near-equilateral tube of [`crate::mesh::cylinder`] with `resolution`
//! element edges per classical buckling wavelength
//! `λ_cl = 2π √(R0 t) / (12 (1 − ν²))^{1/4}` around the circumference and an
//! odd number of rings (so the mirror z → L0 − z maps the lattice onto itself).
//!
//! Loading is rigid ([`Cylinder::lambda`], shortening ratio λ = L / L0): **all
//! three coordinates of every held node are prescribed**, at
//! `(R0 cos θ, R0 sin θ, λ z0)`. Axial: the rigid end displacement. Radial and
//! tangential: the ends cannot expand, ovalise or twist (the thesis's
//! "prescribing the displacements at the top and bottom ends"). Which nodes
//! are held is the scene key `ends` ([`EndRings`]):
//! - `"clamped"` (default): the **two** outermost rings at each end. A single
//!   ring of nodes carries no rotation in the network model; holding the
//!   second ring too holds the end slope (axial), as clamping a discrete
//!   shell needs (thesis §2, the cantilever tests).
//! - `"pinned"`: the outermost ring only, at R0: clamped in displacement,
//!   free in rotation (what this scene called "clamped" before).
//! - `"membrane"`: the outermost ring only, at the free Poisson-expanded
//!   radius, which removes the pre-buckling boundary layer: a check that the
//!   linear buckling strain of the discretisation is the classical one.
//!
//! Holding the end rings removes all six rigid-body modes, so every Hessian
//! on the free DOFs is nonsingular at a strict minimum.
//!
//! Energies are reported as the thesis's dimensionless
//! `E_r = 6√3 (1 − ν²) E / (Y t³)` (Y = Young's modulus, E = energy), which is
//! `E / kb` with `kb = 2B/√3 = Y t³ / (6√3 (1 − ν²))`: the energy in units of
//! the dihedral constant ([`Cylinder::energy_r`]).
//!
//! Submodules: [`buckling`] (linear buckling: lowest Hessian eigenvalue of the
//! unbuckled state against λ), [`label`] (dimple labels and symmetry-aware
//! shape distance), [`states`] (seeding and relaxing stable states),
//! [`saddles`] (band tops refined to first-order saddles, escape searches),
//! [`system`] (the scene as a [`crate::landscape::connect::System`]),
//! [`connect`] (the engine's settings for this scene), [`survey`] (seeds,
//! connections and the landscape database), [`convergence`] (the landscape
//! figures against the resolution), [`phase`] (lowest minima over A0 × λ),
//! [`design`] (landscape design by thickness, §3.4.5–3.4.6).

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod buckling;
pub mod connect;
pub mod convergence;
pub mod design;
pub mod label;
pub mod phase;
pub mod routes;
pub mod saddles;
pub mod states;
pub mod survey;
pub mod system;

use std::f64::consts::PI;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::bad_value;
use crate::cholesky::SymbolicCache;
use crate::error::{DsmError, Result};
use crate::mesh::{cylinder as tube, TriMesh};
use crate::problem::Problem;
use crate::solve::{newton, MinResult, StopCriteria};
use crate::topology::{build_legacy, BuildOptions, LegacyModel, ShellMaterial};

/// Poisson's ratio of the near-equilateral spring network (Seung & Nelson).
pub const NU: f64 = 1.0 / 3.0;

/// Most nodes of a cylinder mesh.
pub const MAX_NODES: usize = 2_000_000;

/// Peak memory per node of the direct-solver protocols (sparse Hessian,
/// Cholesky factor, work vectors): 13–20 kB measured on these meshes.
pub const BYTES_PER_NODE: f64 = 20.0e3;

/// Which end nodes are held, and at what radius (all three coordinates of
/// every held node are prescribed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EndRings {
    /// The two outermost rings at each end, at the rest radius R0: the ends
    /// cannot expand or rotate (a clamped edge of the discrete shell), so the
    /// compressed shell bulges between them (the nonlinear pre-buckling
    /// boundary layer of a clamped cylinder; the thesis's "prescribing the
    /// displacements").
    #[default]
    Clamped,
    /// The outermost ring at each end only, at R0: held in displacement,
    /// free in rotation (a pinned edge).
    Pinned,
    /// At the free Poisson-expanded radius `R0 (1 + ν (1 − λ))`: the ends move
    /// with the membrane solution, the unbuckled state is (nearly) the uniform
    /// membrane state and the classical buckling analysis applies. A check of
    /// the discretisation, not the thesis's loading.
    Membrane,
}

impl EndRings {
    /// The scene-file name: `"clamped"`, `"pinned"` or `"membrane"`.
    pub fn name(self) -> &'static str {
        match self {
            EndRings::Clamped => "clamped",
            EndRings::Pinned => "pinned",
            EndRings::Membrane => "membrane",
        }
    }
}

impl std::str::FromStr for EndRings {
    type Err = DsmError;
    /// Parses [`EndRings::name`]'s names.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "clamped" => Ok(EndRings::Clamped),
            "pinned" => Ok(EndRings::Pinned),
            "membrane" => Ok(EndRings::Membrane),
            _ => Err(DsmError::invalid(format!(
                "expected clamped, pinned or membrane, got {s:?}"
            ))),
        }
    }
}

/// The cylinder scene, as a scene file gives it (TOML keys = field names).
/// `Default` is the thesis's short cylinder A0 = 0.8, R0/t = 247, λ = 0.9986.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CylinderScene {
    /// Radius R0 (length; default 247, so t = 1).
    pub radius: f64,
    /// Relative thickness R0 / t (> 1).
    pub rt: f64,
    /// Aspect ratio A0 = L0 / (2 R0) (> 0).
    pub aspect: f64,
    /// Young's modulus Y (force / length²; default 1). Energies in `E_r` do not depend on it.
    pub young: f64,
    /// Shortening ratio λ = L / L0, in (0.9, 1].
    pub lambda: f64,
    /// Element edges per classical buckling wavelength around the circumference (≥ 2).
    pub resolution: f64,
    /// Threads of the model's assembly (≥ 1).
    pub threads: usize,
    /// Held end rings: `"clamped"` (two rings at R0, default), `"pinned"` (one ring at R0) or `"membrane"` (one ring, Poisson-expanded).
    pub ends: EndRings,
}

impl Default for CylinderScene {
    fn default() -> Self {
        Self {
            radius: 247.0,
            rt: 247.0,
            aspect: 0.8,
            young: 1.0,
            lambda: 0.9986,
            resolution: 5.0,
            threads: 1,
            ends: EndRings::Clamped,
        }
    }
}

/// Classical buckling wavelength `2π √(R t) / (12 (1 − ν²))^{1/4}` (length).
pub fn classical_wavelength(radius: f64, thickness: f64) -> f64 {
    2.0 * PI * (radius * thickness).sqrt() / (12.0 * (1.0 - NU * NU)).powf(0.25)
}

/// Classical critical shortening ratio `λ_c = 1 − t / (R √(3 (1 − ν²)))`.
pub fn classical_lambda(rt: f64) -> f64 {
    1.0 - 1.0 / (rt * (3.0 * (1.0 - NU * NU)).sqrt())
}

impl CylinderScene {
    /// Rejects bad values with a message naming the key (before any computation).
    pub fn validate(&self) -> Result<()> {
        let positive = crate::scenes::require_positive;
        positive("radius", self.radius)?;
        positive("young", self.young)?;
        positive("aspect", self.aspect)?;
        if !(self.rt > 1.0 && self.rt.is_finite()) {
            return Err(bad_value("rt", "a finite number > 1", self.rt));
        }
        if !(self.lambda > 0.9 && self.lambda <= 1.0) {
            return Err(bad_value("lambda", "in (0.9, 1]", self.lambda));
        }
        if !(self.resolution >= 2.0 && self.resolution <= 64.0) {
            return Err(bad_value("resolution", "in [2, 64]", self.resolution));
        }
        if self.threads == 0 {
            return Err(bad_value("threads", ">= 1", self.threads));
        }
        // the node count in closed form first: mesh_size searches over the
        // nodes around, which would take hours for a huge request
        let estimate = self.estimated_nodes();
        if !(estimate <= MAX_NODES as f64) {
            return Err(DsmError::invalid(format!(
                "scene keys `rt` = {}, `aspect` = {} and `resolution` = {} need about {estimate:.3e} \
                 nodes; at most {MAX_NODES:.0e} are supported",
                crate::limits::echo(&self.rt.to_string()),
                crate::limits::echo(&self.aspect.to_string()),
                self.resolution
            )));
        }
        let (n_around, n_along) = self.mesh_size();
        let nodes = n_around * n_along;
        if nodes > MAX_NODES {
            return Err(DsmError::invalid(format!(
                "scene keys `rt`, `aspect` and `resolution` give {n_around} x {n_along} nodes; \
                 at most {MAX_NODES:.0e} are supported"
            )));
        }
        crate::limits::check_memory(
            &format!("the cylinder's {n_around} x {n_along} nodes (its sparse Hessian and Cholesky factor)"),
            BYTES_PER_NODE * nodes as f64,
        )
    }

    /// The node count in closed form (about `mesh_size`'s product): nodes
    /// around `2π R0 / (λ_cl / resolution)`, rings `L0 / ((√3/2) 2π R0 / n_around)`.
    pub fn estimated_nodes(&self) -> f64 {
        let a = classical_wavelength(self.radius, self.thickness()) / self.resolution;
        let around = (2.0 * PI * self.radius / a).max(6.0);
        let h = 2.0 * PI * self.radius / around * 3f64.sqrt() / 2.0;
        around * (self.length() / h + 1.0).max(3.0)
    }

    /// The scene's identity for a landscape database (`DIR/scene.toml`):
    /// every key of the scene file but `threads` (which changes only the
    /// rounding, not the scene).
    pub fn record(&self) -> Result<toml::Table> {
        let mut t = toml::Table::try_from(self)
            .map_err(|e| DsmError::invalid(format!("cannot record the cylinder scene: {e}")))?;
        t.remove("threads");
        Ok(t)
    }

    /// Thickness t = R0 / (R0/t).
    pub fn thickness(&self) -> f64 {
        self.radius / self.rt
    }

    /// Rest length L0 = 2 A0 R0.
    pub fn length(&self) -> f64 {
        2.0 * self.aspect * self.radius
    }

    /// Nodes per ring and number of rings (odd, ≥ 3) of the mesh: among
    /// `n_around` within ±15% of `2π R0 / (λ_cl / resolution)` and an even
    /// number of ring intervals, the pair whose ring spacing `L0 / intervals`
    /// is closest to the equilateral `(√3/2) 2π R0 / n_around` (the spring
    /// network's moduli are those of the continuum only on equilateral triangles).
    pub fn mesh_size(&self) -> (usize, usize) {
        let a = classical_wavelength(self.radius, self.thickness()) / self.resolution;
        let target = (2.0 * PI * self.radius / a).max(6.0);
        let lo = ((0.85 * target).floor() as usize).max(6);
        let hi = ((1.15 * target).ceil() as usize).max(lo);
        let mut best = (f64::INFINITY, 6, 3);
        for n_around in lo..=hi {
            let h = 2.0 * PI * self.radius / n_around as f64 * 3f64.sqrt() / 2.0;
            let mut intervals = ((self.length() / h / 2.0).round() as usize).max(1) * 2;
            intervals = intervals.max(2);
            let mismatch = (self.length() / intervals as f64 / h - 1.0).abs()
                + 0.01 * (n_around as f64 / target - 1.0).abs();
            if mismatch < best.0 {
                best = (mismatch, n_around, intervals + 1);
            }
        }
        (best.1, best.2)
    }

    /// Builds the scene at `self.lambda` (validates first).
    pub fn build(&self) -> Result<Cylinder> {
        self.validate()?;
        let t = self.thickness();
        let (n_around, n_along) = self.mesh_size();
        let mesh = tube(n_around, n_along, self.radius, self.length());
        let (s, b) = ShellMaterial::new(self.young, NU, t)?.legacy_parameters();
        let legacy = build_legacy(
            &mesh.points,
            &mesh.triangles,
            s,
            b,
            &BuildOptions::default(),
        )?;
        let mut cyl = Cylinder {
            scene: self.clone(),
            thickness: t,
            kb: 2.0 * b / 3f64.sqrt(),
            n_around,
            n_along,
            mesh,
            legacy,
            problem: None,
            symbolic: SymbolicCache::default(),
        };
        cyl.set_model(None)?;
        cyl.set_lambda(self.lambda)?;
        Ok(cyl)
    }
}

/// A built cylinder scene.
#[derive(Debug)]
pub struct Cylinder {
    /// The description it was built from (`scene.lambda` is the current λ).
    pub scene: CylinderScene,
    /// Shell thickness t (length).
    pub thickness: f64,
    /// Dihedral constant `kb = 2B/√3` of the uniform shell (the unit of `E_r`).
    pub kb: f64,
    /// Nodes per ring.
    pub n_around: usize,
    /// Rings (odd): node `(i, j)` (i around, j along) has id `j n_around + i`.
    pub n_along: usize,
    /// The rest mesh (unloaded, stress-free), z from 0 to L0.
    pub mesh: TriMesh,
    /// The legacy init arrays (one bond type per bond, one dihedral type per
    /// dihedral: `s[k]` and `b[k]` may be set per element, see [`Cylinder::set_model`]).
    pub legacy: LegacyModel,
    problem: Option<Problem>,
    /// Symbolic Cholesky factorisation of the free-DOF Hessian pattern, shared
    /// by every [`Cylinder::minimise`] (recomputed when the pattern changes).
    symbolic: SymbolicCache,
}

impl Cylinder {
    /// The problem (model + fixed end rings) at the current λ.
    pub fn problem(&self) -> &Problem {
        self.problem.as_ref().expect("built with a problem")
    }

    /// The problem, mutable (e.g. to set an indenter).
    pub fn problem_mut(&mut self) -> &mut Problem {
        self.problem.as_mut().expect("built with a problem")
    }

    /// Current shortening ratio λ.
    pub fn lambda(&self) -> f64 {
        self.scene.lambda
    }

    /// Number of nodes.
    pub fn nnode(&self) -> usize {
        self.mesh.nnode()
    }

    /// Rings held at each end: 2 for [`EndRings::Clamped`], else 1.
    pub fn held_rings(&self) -> usize {
        match self.scene.ends {
            EndRings::Clamped => 2,
            EndRings::Pinned | EndRings::Membrane => 1,
        }
    }

    /// Nodes of the held end rings ([`Cylinder::held_rings`] at each end), in id order.
    pub fn end_nodes(&self) -> Vec<usize> {
        let k = self.held_rings() * self.n_around;
        let last = self.n_along * self.n_around - k;
        (0..k).chain(last..self.n_along * self.n_around).collect()
    }

    /// Replaces the bond `S` and dihedral `B` per element (one entry per
    /// bond / dihedral of [`Cylinder::legacy`], in its order), e.g. from a
    /// thickness field; `None` restores the uniform shell. Keeps λ.
    pub fn set_model(&mut self, params: Option<(Vec<f64>, Vec<f64>)>) -> Result<()> {
        let mut lm = self.legacy.clone();
        if let Some((s, b)) = params {
            if s.len() != lm.arrays.s.len() || b.len() != lm.arrays.b.len() {
                return Err(DsmError::shape(format!(
                    "per-element parameters: {} S and {} B given, the mesh has {} bonds and {} dihedrals",
                    s.len(),
                    b.len(),
                    lm.arrays.s.len(),
                    lm.arrays.b.len()
                )));
            }
            lm.arrays.s = s;
            lm.arrays.b = b;
        }
        let mut model = lm.to_model()?;
        model.set_threads(self.scene.threads)?;
        let x_ref = self.loaded_reference(self.scene.lambda);
        let mut problem = Problem::new(Arc::new(model), x_ref)?;
        for n in self.end_nodes() {
            problem.fix_node(n)?;
        }
        self.problem = Some(problem);
        Ok(())
    }

    /// Rest coordinates with z scaled by λ and, for [`EndRings::Membrane`],
    /// the radius by `1 + ν (1 − λ)` (the end rings' prescribed positions).
    fn loaded_reference(&self, lambda: f64) -> Vec<f64> {
        let f = self.end_radius_factor(lambda);
        self.mesh
            .points
            .iter()
            .flat_map(|p| [f * p[0], f * p[1], lambda * p[2]])
            .collect()
    }

    /// Prescribed end-ring radius over R0 at shortening ratio λ.
    fn end_radius_factor(&self, lambda: f64) -> f64 {
        match self.scene.ends {
            EndRings::Clamped | EndRings::Pinned => 1.0,
            EndRings::Membrane => 1.0 + NU * (1.0 - lambda),
        }
    }

    /// Sets the shortening ratio λ (in (0.9, 1]): the end rings move to `λ z0`.
    pub fn set_lambda(&mut self, lambda: f64) -> Result<()> {
        if !(lambda > 0.9 && lambda <= 1.0) {
            return Err(bad_value("lambda", "in (0.9, 1]", lambda));
        }
        self.scene.lambda = lambda;
        let old = self.problem.take();
        let model = match old {
            Some(p) => p.model().clone(),
            None => {
                let mut m = self.legacy.to_model()?;
                m.set_threads(self.scene.threads)?;
                Arc::new(m)
            }
        };
        let mut problem = Problem::new(model, self.loaded_reference(lambda))?;
        for n in self.end_nodes() {
            problem.fix_node(n)?;
        }
        self.problem = Some(problem);
        Ok(())
    }

    /// The affinely compressed state on the free DOFs: z scaled by λ and the
    /// radius raised by the free Poisson expansion `ν (1 − λ) R0`, tapered to
    /// the prescribed end radius at the end rings (a start for the unbuckled state).
    pub fn affine_state(&self) -> Vec<f64> {
        let lam = self.lambda();
        let l0 = self.scene.length();
        let mut x = self.loaded_reference(lam);
        let expansion = NU * (1.0 - lam);
        let at_ends = self.end_radius_factor(lam) - 1.0;
        for (n, p) in self.mesh.points.iter().enumerate() {
            let f = 1.0 + at_ends + (expansion - at_ends) * (PI * p[2] / l0).sin();
            let f = f / (1.0 + at_ends);
            x[3 * n] *= f;
            x[3 * n + 1] *= f;
        }
        self.problem()
            .restrict(&x)
            .expect("coordinates of the problem's size")
    }

    /// Force tolerance of the relaxations: `1e-9 Y t a` (a membrane force of
    /// strain 1e-9 on one element of edge a).
    pub fn gtol(&self) -> f64 {
        1e-9 * self.scene.young * self.thickness * self.edge()
    }

    /// Mean element edge a (length).
    pub fn edge(&self) -> f64 {
        2.0 * PI * self.scene.radius / self.n_around as f64
    }

    /// Newton minimisation from `y0` (free DOFs) to [`Cylinder::gtol`] (≤ 300
    /// iterations, shifts from 1e-8 max|H_ii| where the Hessian is indefinite:
    /// see [`newton::NewtonOptions::first_shift`]), globalised by a trust
    /// region of at most one thickness ([`newton::Globalisation::TrustRegion`]).
    /// The trust region, not a line search, because a buckled state on a fine
    /// mesh has a near-zero sliding mode: at resolution 8 a probe step from
    /// 1x2 took 300 line-search iterations without converging and 11
    /// trust-region iterations to converge (231 s against 11 s).
    pub fn minimise(&self, y0: &[f64]) -> Result<MinResult> {
        let opt = newton::NewtonOptions {
            first_shift: 1e-8,
            globalisation: newton::Globalisation::TrustRegion,
            max_step: self.thickness,
            stop: StopCriteria {
                grad_max: self.gtol(),
                max_iterations: 300,
                ..Default::default()
            },
            ..Default::default()
        };
        newton::minimize_with_cache(self.problem(), y0, &opt, &self.symbolic)
    }

    /// The relaxed unbuckled (axisymmetric) state at the current λ, from
    /// [`Cylinder::affine_state`]. Below the buckling load it is a saddle; the
    /// symmetric start keeps Newton on the symmetric branch (≤ 60 iterations:
    /// far beyond the buckling load Newton may leave it and not converge).
    pub fn unbuckled(&self) -> Result<MinResult> {
        let opt = newton::NewtonOptions {
            max_step: self.thickness,
            stop: StopCriteria {
                grad_max: self.gtol(),
                max_iterations: 60,
                ..Default::default()
            },
            ..Default::default()
        };
        newton::minimize_with_cache(self.problem(), &self.affine_state(), &opt, &self.symbolic)
    }

    /// `E_r = E / kb` of an energy.
    pub fn energy_r(&self, energy: f64) -> f64 {
        energy / self.kb
    }

    /// Full coordinates of free-DOF state `y`.
    pub fn expand(&self, y: &[f64]) -> Result<Vec<f64>> {
        self.problem().expand(y)
    }

    /// Radial displacement `w = √(x² + y²) − R0` of every node of state `y` (free DOFs).
    pub fn radial_displacement(&self, y: &[f64]) -> Result<Vec<f64>> {
        let x = self.expand(y)?;
        Ok(x.chunks_exact(3)
            .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt() - self.scene.radius)
            .collect())
    }

    /// The thesis's path coordinate (eq. 3.4) `s = Σ_i |a_i − a_i⁰|` between
    /// two free-DOF states (Euclidean node distances summed over nodes).
    pub fn path_s(&self, y: &[f64], y0: &[f64]) -> Result<f64> {
        let (a, b) = (self.expand(y)?, self.expand(y0)?);
        Ok(a.chunks_exact(3)
            .zip(b.chunks_exact(3))
            .map(|(p, q)| {
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
            })
            .sum())
    }

    /// `x` (full coordinates) under lattice symmetry `g`: node `n` moves to
    /// `image(n, g)` with its position rotated by `g.shift` spacings, reflected
    /// y → −y (`flip_theta`) and z → λ L0 − z (`flip_z`).
    pub fn symmetry_image(&self, x: &[f64], g: label::Symmetry) -> Vec<f64> {
        let lat = self.lattice();
        let phi = 2.0 * PI * g.shift as f64 / self.n_around as f64;
        let (c, s) = (phi.cos(), phi.sin());
        let zl = self.lambda() * self.scene.length();
        let mut out = vec![0.0; x.len()];
        for n in 0..self.nnode() {
            let p = &x[3 * n..3 * n + 3];
            let mut q = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
            if g.flip_theta {
                q[1] = -q[1];
            }
            if g.flip_z {
                q[2] = zl - q[2];
            }
            let m = lat.image(n, g);
            out[3 * m..3 * m + 3].copy_from_slice(&q);
        }
        out
    }

    /// The lattice geometry for [`label`]: rings, nodes per ring, the stagger of every ring.
    pub fn lattice(&self) -> label::Lattice {
        label::Lattice {
            n_around: self.n_around,
            n_along: self.n_along,
            length: self.scene.length(),
        }
    }
}

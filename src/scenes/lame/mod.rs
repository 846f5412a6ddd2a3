//! The Lamé setup (thesis Chapter 4): an annular sheet `R_in ≤ r ≤ R_out`
//! floating on a liquid (substrate stiffness `K = ρ g`), pulled by radial dead
//! loads `γ_in` (inner edge, towards the centre) and `γ_out` (outer edge,
//! outwards), force per unit rest length.
//!
//! - [`LameScene`]: the typed description (TOML keys = field names); its
//!   `Default` is the first row of the thesis's Table 4.1;
//! - [`Lame::build`]: graded annulus mesh ([`crate::mesh::annulus_graded`]),
//!   Koiter membrane + bending (hinge or quadratic fit) + substrate
//!   ([`crate::shell::substrate`]), edge loads, constraints;
//! - [`Lame::flat_state`]: the prestressed unwrinkled state (in-plane Newton);
//!   [`Lame::lame_check`] compares it with the exact Lamé solution ([`theory`]);
//! - [`buckling::analyse`]: linear buckling analysis (critical load factor,
//!   wrinkle number of the critical mode, lowest modes at the actual load);
//! - [`relax::relax`]: relaxed wrinkle pattern from a perturbed flat state;
//!   [`pattern::analyse`] extracts `m(r)`, the wrinkle extent `L` and `l_∥`;
//!   [`defects::classify`] tells defect-free from defect-rich patterns;
//!   [`krylov`]: the memory-lean Newton–Krylov pieces for large scenes;
//! - [`report`]: the CSV text of the runs (`wrinkles.csv`, `m_of_r.csv`,
//!   `summary.csv`, the buckling row, the composed Table 4.4);
//! - [`table4_4`]: the rows of the thesis's Table 4.4 as scenes;
//! - [`radial`]: the independent 1-D reference (one Fourier mode, Hermite
//!   finite elements in `r`).
//!
//! **Parameters** are the thesis's: bending modulus `B = E t³/(12(1−ν²))`,
//! stretching modulus `Y = E t` (note: [`Koiter::membrane_stiffness`] is
//! `E t/(1−ν²)`, a different quantity), Poisson ratio `ν`. The shell material
//! is `t = √(12(1−ν²)B/Y)`, `E = Y/t`.
//!
//! **Edge loads** are dead loads: node `i` of an edge ring gets the constant
//! force `γ ℓ_i e_r(X_i)` (outer ring) or `−γ ℓ_i e_r(X_i)` (inner ring), `ℓ_i`
//! the rest chord length per node and `e_r` the radial unit vector at its rest
//! position, through [`Problem::add_point_force`], so their work `−f·x` is in
//! the energy. Equally spaced ring nodes make the loads sum to zero force and
//! zero moment exactly.
//!
//! **Constraints**: the three rigid in-plane motions are removed by fixing
//! the *tangential* component of three outer-ring nodes, at azimuths 0
//! (`y`), π/2 (`x`) and π (`y`). Any axisymmetric displacement field
//! satisfies these, so they carry no reaction in the unwrinkled state and
//! remove translation and rotation (the 3 × 3 rigid-mode matrix has
//! determinant `−2R_out ≠ 0`). No `z` DOF is fixed: the substrate (`K > 0`)
//! removes the out-of-plane rigid modes.

pub mod buckling;
pub mod defects;
pub mod krylov;
pub mod pattern;
pub mod radial;
pub mod relax;
pub mod report;
pub mod spectrum;
pub mod table4_3;
pub mod table4_4;
pub mod theory;

use std::sync::Arc;
use std::time::Instant;

use serde::Deserialize;

use super::bad_value;
use crate::error::{DsmError, Result};
use crate::mesh::{annulus_graded, GradedAnnulus, Ring, TriMesh};
use crate::model::Model;
use crate::problem::Problem;
use crate::progress::Progress;
use crate::shell::membrane::MembraneTerm;
use crate::shell::substrate::{AreaWeight, SubstrateTerm};
use crate::shell::{add_bending, Bending, Koiter};
use crate::solve::newton::{self, NewtonOptions};
use crate::solve::{Objective, StopCriteria};
use theory::LameSolution;

/// The scene of a thesis table's row, `scene(per_wavelength)` of the row
/// found (`None`: no row `id`, an error naming the `table` and the ids it
/// has, `hint`), after checking `per_wavelength` is finite and positive.
fn row_scene(
    table: &str,
    hint: &str,
    id: &str,
    per_wavelength: f64,
    scene: Option<impl FnOnce(f64) -> LameScene>,
) -> Result<LameScene> {
    if !(per_wavelength.is_finite() && per_wavelength > 0.0) {
        return Err(DsmError::invalid(format!(
            "per_wavelength must be finite and > 0 (got {per_wavelength})"
        )));
    }
    let scene =
        scene.ok_or_else(|| DsmError::invalid(format!("{table} has no row {id} ({hint})")))?;
    Ok(scene(per_wavelength))
}

/// Bending discretisation of the sheet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BendingModel {
    /// Hinge model (closed-form Hessian; behaves as `ν = −1/3` in bending).
    #[default]
    Hinge,
    /// Quadratic-fit model (Koiter bending with the material's `ν`).
    Quadfit,
}

impl std::str::FromStr for BendingModel {
    type Err = DsmError;
    /// Parses [`BendingModel::name`]'s names: `hinge`, `quadfit`.
    fn from_str(s: &str) -> Result<Self> {
        crate::error::parse_name(
            &[BendingModel::Hinge, BendingModel::Quadfit],
            BendingModel::name,
            "Lamé bending model",
            s,
        )
    }
}

impl BendingModel {
    fn shell(self) -> Bending {
        match self {
            BendingModel::Hinge => Bending::Hinge,
            BendingModel::Quadfit => Bending::QuadFit,
        }
    }
    /// Short name (`"hinge"`, `"quadfit"`).
    pub fn name(self) -> &'static str {
        match self {
            BendingModel::Hinge => "hinge",
            BendingModel::Quadfit => "quadfit",
        }
    }
    /// Poisson ratio the bending energy effectively has (hinge: −1/3, see
    /// `crate::shell::hinge`; quadratic fit: the material's).
    pub fn effective_poisson(self, material: f64) -> f64 {
        match self {
            BendingModel::Hinge => -1.0 / 3.0,
            BendingModel::Quadfit => material,
        }
    }
}

/// Mesh resolution of the graded annulus ([`crate::mesh::GradedAnnulus`]).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeshSpec {
    /// Element size in the fine zone (length; default 0.8 ≈ λ/10 for Table 4.1 row 1).
    pub h_inner: f64,
    /// The fine zone ends at `fine_factor · max(τR_in/2, √(τ−1) R_in, 1.2 R_in)`
    /// (default 1.3: 30 % beyond the tension-field and Lamé compression radii).
    pub fine_factor: f64,
    /// Size growth per unit radius beyond the fine zone (default 0.15).
    pub growth: f64,
    /// Largest element size (length; default 25).
    pub h_max: f64,
}

impl Default for MeshSpec {
    fn default() -> Self {
        Self {
            h_inner: 0.8,
            fine_factor: 1.3,
            growth: 0.15,
            h_max: 25.0,
        }
    }
}

/// The Lamé scene (thesis §4.2). `Default` = Table 4.1, first row
/// (`γ_i = 2.84`, `ρg = 0.1`), read with the columns of Table 4.4 (see
/// `docs/README-lame.md`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LameScene {
    /// Inner radius `R_in` (length).
    pub r_in: f64,
    /// Outer radius `R_out` (length).
    pub r_out: f64,
    /// Bending modulus `B = E t³/(12(1−ν²))` (energy).
    pub bending: f64,
    /// Stretching modulus `Y = E t` (force per length).
    pub stretching: f64,
    /// Inner edge tension `γ_in` (force per length).
    pub gamma_in: f64,
    /// Outer edge tension `γ_out` (force per length).
    pub gamma_out: f64,
    /// Substrate stiffness `K = ρ g` (force per length³, > 0).
    pub substrate: f64,
    /// Poisson ratio `ν`.
    pub poisson: f64,
    /// Bending discretisation (`"hinge"` or `"quadfit"`).
    pub bending_model: BendingModel,
    /// Substrate area weight (`"lumped"` or `"consistent"`).
    pub area_weight: AreaWeight,
    /// Mesh resolution.
    pub mesh: MeshSpec,
}

impl Default for LameScene {
    fn default() -> Self {
        Self {
            r_in: 50.0,
            r_out: 500.0,
            bending: 0.4,
            stretching: 1000.0,
            gamma_in: 2.84,
            gamma_out: 1.0,
            substrate: 0.1,
            poisson: 0.3,
            bending_model: BendingModel::default(),
            area_weight: AreaWeight::default(),
            mesh: MeshSpec::default(),
        }
    }
}

impl LameScene {
    /// Rejects bad values, naming the key.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("r_in", self.r_in),
            ("bending", self.bending),
            ("stretching", self.stretching),
            ("gamma_in", self.gamma_in),
            ("gamma_out", self.gamma_out),
            ("substrate", self.substrate),
            ("mesh.h_inner", self.mesh.h_inner),
            ("mesh.fine_factor", self.mesh.fine_factor),
            ("mesh.h_max", self.mesh.h_max),
        ];
        for (key, v) in positive {
            crate::scenes::require_positive(key, v)?;
        }
        if !(self.r_out.is_finite() && self.r_out > self.r_in) {
            return Err(bad_value("r_out", "finite and > r_in", self.r_out));
        }
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(bad_value("poisson", "in (-1, 0.5)", self.poisson));
        }
        if !(self.mesh.growth.is_finite() && self.mesh.growth >= 0.0) {
            return Err(bad_value(
                "mesh.growth",
                "finite and >= 0",
                self.mesh.growth,
            ));
        }
        if self.mesh.h_inner > 0.25 * self.r_in {
            return Err(bad_value(
                "mesh.h_inner",
                "at most r_in / 4",
                self.mesh.h_inner,
            ));
        }
        if self.mesh.h_max < self.mesh.h_inner {
            return Err(bad_value("mesh.h_max", ">= mesh.h_inner", self.mesh.h_max));
        }
        let nodes = self.estimated_nodes();
        if nodes > 20e6 {
            return Err(bad_value(
                "mesh.h_inner",
                "large enough for at most 2e7 nodes",
                format!("{} (about {nodes:.3e} nodes)", self.mesh.h_inner),
            ));
        }
        Ok(())
    }

    /// Tension ratio `τ = γ_in/γ_out` (eq. 4.2).
    pub fn tau(&self) -> f64 {
        self.gamma_in / self.gamma_out
    }
    /// Bendability `ε⁻¹ = γ_in R_in²/B` (eq. 4.3).
    pub fn bendability(&self) -> f64 {
        self.gamma_in * self.r_in * self.r_in / self.bending
    }
    /// Substrate stiffness number `B_o = K R_in²/γ_in` (eq. 4.4).
    pub fn bond_number(&self) -> f64 {
        self.substrate * self.r_in * self.r_in / self.gamma_in
    }
    /// Shell thickness `t = √(12(1−ν²)B/Y)`.
    pub fn thickness(&self) -> f64 {
        (12.0 * (1.0 - self.poisson * self.poisson) * self.bending / self.stretching).sqrt()
    }
    /// The Koiter material with this `B`, `Y`, `ν`.
    pub fn material(&self) -> Result<Koiter> {
        let t = self.thickness();
        Koiter::new(self.stretching / t, self.poisson, t)
    }
    /// The exact unwrinkled solution for these loads.
    pub fn lame(&self) -> LameSolution {
        LameSolution {
            r_in: self.r_in,
            r_out: self.r_out,
            gamma_in: self.gamma_in,
            gamma_out: self.gamma_out,
            stretching: self.stretching,
            poisson: self.poisson,
        }
    }
    /// Outer radius of the fine mesh zone (see [`MeshSpec::fine_factor`]).
    pub fn fine_radius(&self) -> f64 {
        let tau = self.tau();
        let l = (0.5 * tau * self.r_in)
            .max((tau - 1.0).max(0.0).sqrt() * self.r_in)
            .max(1.2 * self.r_in);
        (self.mesh.fine_factor * l).min(self.r_out)
    }
    /// The mesh's size function.
    pub fn graded_annulus(&self) -> GradedAnnulus {
        GradedAnnulus {
            r_inner: self.r_in,
            r_outer: self.r_out,
            h_inner: self.mesh.h_inner,
            r_fine: self.fine_radius(),
            growth: self.mesh.growth,
            h_max: self.mesh.h_max,
        }
    }
    /// Node count of the mesh estimated from the size function (area / node
    /// area `(√3/2) h²`), for sizing runs before building them.
    pub fn estimated_nodes(&self) -> f64 {
        let g = self.graded_annulus();
        let n = 2000;
        let dr = (self.r_out - self.r_in) / n as f64;
        (0..n)
            .map(|k| {
                let r = self.r_in + (k as f64 + 0.5) * dr;
                let h = g.size_at(r);
                2.0 * std::f64::consts::PI * r * dr / (0.5 * 3f64.sqrt() * h * h)
            })
            .sum()
    }
}

/// Dead radial edge loads on `rings` (ring 0 inner, last outer) of a mesh of
/// `nnode` nodes: node `i` of a ring gets `±γ ℓ e_r`, `ℓ` the ring's chord.
fn edge_load(rings: &[Ring], nnode: usize, gamma_in: f64, gamma_out: f64) -> Vec<f64> {
    let mut load = vec![0.0; 3 * nnode];
    let edges = [(&rings[0], -gamma_in), (&rings[rings.len() - 1], gamma_out)];
    for (ring, gamma) in edges {
        let chord = 2.0 * ring.radius * (std::f64::consts::PI / ring.count as f64).sin();
        for (i, node) in ring.nodes().enumerate() {
            let (s, c) = ring.azimuth(i).sin_cos();
            load[3 * node] += gamma * chord * c;
            load[3 * node + 1] += gamma * chord * s;
        }
    }
    load
}

/// A built Lamé scene.
#[derive(Debug)]
pub struct Lame {
    /// The description it was built from.
    pub scene: LameScene,
    /// The graded annulus (rest shape, `z = 0`).
    pub mesh: TriMesh,
    /// Its rings (ring 0 = inner edge, last = outer edge).
    pub rings: Vec<Ring>,
    /// The shell material.
    pub material: Koiter,
    /// Membrane + bending + substrate.
    pub model: Arc<Model>,
    /// Membrane only (its out-of-plane Hessian at the flat state is the geometric stiffness).
    pub membrane: Arc<Model>,
    /// Bending + substrate (the out-of-plane stiffness that resists wrinkling).
    pub stabilizing: Arc<Model>,
    /// The scene: full model, edge loads, the three tangential constraints.
    pub problem: Problem,
    /// Edge load per full DOF (length `3 nnode`), at load factor 1.
    pub load: Vec<f64>,
    /// The constrained `(node, component)` pairs (0-based node, 0 = x, 1 = y).
    pub constraints: [(usize, usize); 3],
}

/// The prestressed flat (unwrinkled) state.
#[derive(Clone, Debug)]
pub struct FlatState {
    /// Full coordinates (length `3 nnode`, `z = 0`).
    pub x: Vec<f64>,
    /// Total energy: strain energy minus the work of the edge loads `f·(x − X)`.
    pub total_energy: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Largest free in-plane gradient component at the end.
    pub grad_max: f64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The flat state against the exact Lamé solution ([`Lame::lame_check`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LameCheck {
    /// `max |u_r − u_r^exact| / max |u_r^exact|` over all nodes.
    pub u_r_error: f64,
    /// `max |σ_rr − σ_rr^exact| / γ_in` over triangle centroids.
    pub sigma_rr_error: f64,
    /// `max |σ_θθ − σ_θθ^exact| / γ_in` over triangle centroids.
    pub sigma_tt_error: f64,
    /// Discrete total energy.
    pub energy: f64,
    /// Exact total energy ([`LameSolution::total_energy`]).
    pub energy_exact: f64,
    /// Eq. 4.8 as printed (infinite-annulus limit, `ν = 0`).
    pub energy_eq_4_8: f64,
}

/// In-plane stress of one triangle at its rest centroid, in polar components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleStress {
    /// Rest centroid radius.
    pub r: f64,
    /// Rest centroid azimuth (radians).
    pub theta: f64,
    /// Radial stress (force per length; second Piola–Kirchhoff, rest frame).
    pub s_rr: f64,
    /// Hoop stress.
    pub s_tt: f64,
    /// Shear stress.
    pub s_rt: f64,
}

impl Lame {
    /// Validates `scene` and builds mesh, models, loads and constraints.
    pub fn build(scene: &LameScene) -> Result<Self> {
        scene.validate()?;
        let material = scene.material()?;
        let (mesh, rings) = annulus_graded(&scene.graded_annulus())?;
        let rest = mesh.coordinates();
        let n = mesh.nnode();
        let membrane_term = MembraneTerm::new(&rest, &mesh.triangles, material)?;
        let substrate_term = SubstrateTerm::new(
            &rest,
            &mesh.triangles,
            scene.substrate,
            0.0,
            scene.area_weight,
        )?;
        let bending = scene.bending_model.shell();
        let mut model = Model::new(n);
        model.add_term(Box::new(membrane_term.clone()))?;
        add_bending(&mut model, &mesh, material, bending)?;
        model.add_term(Box::new(substrate_term.clone()))?;
        let mut stabilizing = Model::new(n);
        add_bending(&mut stabilizing, &mesh, material, bending)?;
        stabilizing.add_term(Box::new(substrate_term))?;
        let membrane = Model::new(n).with_term(membrane_term)?;
        let model = Arc::new(model);

        let load = edge_load(&rings, n, scene.gamma_in, scene.gamma_out);
        let outer = rings[rings.len() - 1];
        let q = outer.count / 4;
        let constraints = [
            (outer.start, 1),
            (outer.start + q, 0),
            (outer.start + 2 * q, 1),
        ];
        let mut lame = Self {
            scene: scene.clone(),
            mesh,
            rings,
            material,
            model: model.clone(),
            membrane: Arc::new(membrane),
            stabilizing: Arc::new(stabilizing),
            problem: Problem::new(model.clone(), rest.clone())?,
            load,
            constraints,
        };
        lame.problem = lame.loaded_problem(model, rest, false)?;
        Ok(lame)
    }

    /// A problem on `model` with the edge loads and constraints; reference
    /// `x_ref` (fixed DOFs keep it); all in-plane DOFs fixed too when `z_only`,
    /// else all `z` DOFs free.
    pub fn loaded_problem(
        &self,
        model: Arc<Model>,
        x_ref: Vec<f64>,
        z_only: bool,
    ) -> Result<Problem> {
        self.problem_with_load(model, x_ref, z_only, &self.load)
    }

    /// [`Lame::loaded_problem`] with another edge load `load` (length
    /// `3 nnode`, e.g. [`Lame::edge_load`]) in place of the scene's.
    pub fn problem_with_load(
        &self,
        model: Arc<Model>,
        x_ref: Vec<f64>,
        z_only: bool,
        load: &[f64],
    ) -> Result<Problem> {
        let n = self.mesh.nnode();
        if load.len() != 3 * n {
            return Err(DsmError::shape(format!(
                "edge load has {} entries, expected {}",
                load.len(),
                3 * n
            )));
        }
        let mut p = Problem::new(model, x_ref)?;
        for i in 0..n {
            let f = [load[3 * i], load[3 * i + 1], 0.0];
            if f != [0.0; 3] {
                p.add_point_force(i, f)?;
            }
        }
        if z_only {
            let all: Vec<usize> = (0..n).collect();
            p.fix_components(&all, &[0, 1])?;
        } else {
            for &(node, comp) in &self.constraints {
                p.fix_dof(node, comp)?;
            }
        }
        Ok(p)
    }

    /// Number of nodes.
    pub fn nnode(&self) -> usize {
        self.mesh.nnode()
    }

    /// Rest coordinates (length `3 nnode`).
    pub fn rest(&self) -> Vec<f64> {
        self.mesh.coordinates()
    }

    /// `f·X` of the loads at the rest coordinates: add it to [`Problem`]'s
    /// energy to get the thesis's total energy (work measured from rest).
    pub fn load_offset(&self) -> f64 {
        self.rest().iter().zip(&self.load).map(|(x, f)| x * f).sum()
    }

    /// Total energy at full coordinates `x`: elastic (membrane + bending +
    /// substrate) minus the work `f·(x − X)` of the edge loads.
    pub fn total_energy(&self, x: &[f64]) -> Result<f64> {
        let e = self.model.energy(x)?;
        let rest = self.rest();
        let work: f64 = (0..x.len()).map(|i| self.load[i] * (x[i] - rest[i])).sum();
        Ok(e - work)
    }

    /// The edge load of tensions `gamma_in` (inner edge) and `gamma_out`
    /// (outer edge) on this mesh (length `3 nnode`; the scene's own is
    /// [`Lame::load`]). Either tension may be 0.
    pub fn edge_load(&self, gamma_in: f64, gamma_out: f64) -> Vec<f64> {
        edge_load(&self.rings, self.nnode(), gamma_in, gamma_out)
    }

    /// The unwrinkled prestressed state: in-plane Newton with every `z` fixed
    /// at 0 (the out-of-plane gradient vanishes identically at `z = 0`, so this
    /// is an equilibrium of the full problem, stable or not).
    pub fn flat_state(&self, progress: &dyn Progress) -> Result<FlatState> {
        self.flat_state_under(&self.load, progress)
    }

    /// [`Lame::flat_state`] under another edge load `load` (e.g. one edge's
    /// tension alone, [`Lame::edge_load`]). `total_energy` is still that of
    /// [`Lame::total_energy`] (the scene's loads), evaluated at this state.
    pub fn flat_state_under(&self, load: &[f64], progress: &dyn Progress) -> Result<FlatState> {
        let t0 = Instant::now();
        progress.start("flat state (in-plane Newton)", None);
        let n = self.nnode();
        let mut p = self.problem_with_load(self.model.clone(), self.rest(), false, load)?;
        let all: Vec<usize> = (0..n).collect();
        p.fix_components(&all, &[2])?;
        // the scene's force scale, whatever `load` is (same tolerance for every load)
        let scale = self.scene.gamma_in.max(self.scene.gamma_out) * self.scene.mesh.h_inner;
        let opt = NewtonOptions {
            stop: StopCriteria {
                grad_max: 1e-10 * scale,
                max_iterations: 50,
                ..StopCriteria::default()
            },
            ..NewtonOptions::default()
        };
        let res = newton::minimize(&p, &p.reference_free(), &opt)?;
        progress.finish();
        if !res.converged() && res.grad_max() > 1e-6 * scale {
            return Err(DsmError::new(
                crate::error::Status::NumericalFailure,
                format!(
                    "flat state did not converge: {:?} after {} iterations, max |g| = {:.3e}",
                    res.reason,
                    res.iterations,
                    res.grad_max()
                ),
            ));
        }
        let x = p.expand(&res.x)?;
        Ok(FlatState {
            total_energy: self.total_energy(&x)?,
            x,
            iterations: res.iterations,
            grad_max: res.grad_max(),
            seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// Stresses of every triangle at `x` (Green strain, St Venant–Kirchhoff
    /// with `E t`, `ν`: the Koiter membrane's constitutive law).
    pub fn triangle_stresses(&self, x: &[f64]) -> Vec<TriangleStress> {
        let rest = self.rest();
        let c = self.material.membrane_stiffness();
        let nu = self.material.poisson;
        self.mesh
            .triangles
            .iter()
            .map(|t| {
                let p = |v: &[f64], i: usize| {
                    nalgebra::Vector3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2])
                };
                let (a, b, d) = (p(&rest, t[0]), p(&rest, t[1]), p(&rest, t[2]));
                let dm = nalgebra::Matrix2::new(b.x - a.x, d.x - a.x, b.y - a.y, d.y - a.y);
                let (xa, xb, xd) = (p(x, t[0]), p(x, t[1]), p(x, t[2]));
                let ds = nalgebra::Matrix3x2::from_columns(&[xb - xa, xd - xa]);
                let f = ds * dm.try_inverse().unwrap_or_else(nalgebra::Matrix2::zeros);
                let e = 0.5 * (f.transpose() * f - nalgebra::Matrix2::identity());
                let s = c * ((1.0 - nu) * e + nu * e.trace() * nalgebra::Matrix2::identity());
                let cen = (a + b + d) / 3.0;
                let theta = cen.y.atan2(cen.x);
                let (sn, cs) = theta.sin_cos();
                let er = nalgebra::Vector2::new(cs, sn);
                let et = nalgebra::Vector2::new(-sn, cs);
                TriangleStress {
                    r: cen.x.hypot(cen.y),
                    theta,
                    s_rr: er.dot(&(s * er)),
                    s_tt: et.dot(&(s * et)),
                    s_rt: er.dot(&(s * et)),
                }
            })
            .collect()
    }

    /// Radial displacement `u_r = (x − X)·e_r(X)` of every node.
    pub fn radial_displacement(&self, x: &[f64]) -> Vec<f64> {
        self.mesh
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let r = p[0].hypot(p[1]);
                ((x[3 * i] - p[0]) * p[0] + (x[3 * i + 1] - p[1]) * p[1]) / r
            })
            .collect()
    }

    /// The flat state against the exact finite-annulus Lamé solution.
    pub fn lame_check(&self, flat: &FlatState) -> LameCheck {
        let sol = self.scene.lame();
        let ur = self.radial_displacement(&flat.x);
        let (mut du, mut umax) = (0.0f64, 0.0f64);
        for (p, u) in self.mesh.points.iter().zip(&ur) {
            let ue = sol.u_r(p[0].hypot(p[1]));
            du = du.max((u - ue).abs());
            umax = umax.max(ue.abs());
        }
        let (mut drr, mut dtt) = (0.0f64, 0.0f64);
        for s in self.triangle_stresses(&flat.x) {
            drr = drr.max((s.s_rr - sol.sigma_rr(s.r)).abs());
            dtt = dtt.max((s.s_tt - sol.sigma_tt(s.r)).abs());
        }
        let sc = &self.scene;
        LameCheck {
            u_r_error: du / umax,
            sigma_rr_error: drr / sc.gamma_in,
            sigma_tt_error: dtt / sc.gamma_in,
            energy: flat.total_energy,
            energy_exact: sol.total_energy(),
            energy_eq_4_8: theory::thesis_eq_4_8(
                sc.r_in,
                sc.r_out,
                sc.gamma_in,
                sc.tau(),
                sc.stretching,
            ),
        }
    }

    /// `ζ` (the `z` coordinate) of the nodes of ring `k` at `x`, in azimuthal order.
    pub fn ring_profile(&self, x: &[f64], k: usize) -> Vec<f64> {
        self.rings[k].nodes().map(|i| x[3 * i + 2]).collect()
    }

    /// Index of the ring whose radius is nearest `r`.
    pub fn ring_near(&self, r: f64) -> usize {
        let mut best = 0;
        for (k, ring) in self.rings.iter().enumerate() {
            if (ring.radius - r).abs() < (self.rings[best].radius - r).abs() {
                best = k;
            }
        }
        best
    }

    /// The free-DOF vector of [`Lame::problem`] at full coordinates `x`.
    pub fn free(&self, x: &[f64]) -> Result<Vec<f64>> {
        self.problem.restrict(x)
    }

    /// Dimension of [`Lame::problem`].
    pub fn dim(&self) -> usize {
        self.problem.dim()
    }
}

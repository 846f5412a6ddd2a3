//! The spherical cap of thesis §3.3 (Table 3.1, Figs. 3.6–3.9): snap-through
//! between its natural and inverted states.
//!
//! Scene: a cap of sphere radius R, half-opening angle α and thickness t from
//! λ_d = [12(1 − ν²)]^{1/4} √(R/t) α (eq. 3.40), on the near-equilateral
//! circular-outline mesh [`spherical_cap_circular`], with the Koiter membrane
//! and hinge bending (or another bending model, or the legacy spring network).
//! Edge nodes keep u_z = 0 (free to rotate and slide radially), the apex keeps
//! u_x = u_y = 0, and the edge node on the +x axis keeps u_y = 0, which only
//! removes the rigid rotation about z (no torque about z acts here).
//!
//! Protocol (§3.3.3), one library function each:
//! - [`indent`]: a spherical indenter (LAMMPS `fix indent`, K = 10⁴,
//!   r₀ = 0.1 R sin α) pushes the apex down to twice the cap height in equal
//!   steps, each relaxed by Newton; force, apex position and elastic energy
//!   are recorded;
//! - [`release`]: the indenter is removed and the last state relaxed; the cap
//!   is bistable when it stays inverted (apex below the base plane);
//! - [`transition`]: for a bistable cap, the band through the probing states
//!   (before the snap), with a small symmetry-breaking bump, through the
//!   transition pipeline of [`crate::path::pipeline`] (NEB and string method,
//!   saddle check);
//! - [`run`]: all three, with a typed [`CapReport`].
//!
//! The CSV text of a run (`cap.csv` rows, indentation curves, paths) is built
//! by [`report`]; the mesh-convergence and path-optimizer studies of
//! `dsm cap --convergence` / `--compare-optimizers` are in [`studies`].
//!
//! Units: the thesis's (R = 151, E = 71 000, lengths and moduli in any
//! consistent set).

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod report;
pub mod studies;

use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::bad_value;
use crate::error::{DsmError, Result};
use crate::mesh::{spherical_cap_circular, TriMesh};
use crate::path::pipeline::{self, Methods, TransitionOptions, TransitionReport};
use crate::path::{saddle, PathOptimizer, RollbackOptions};
use crate::problem::{Indenter, Problem};
use crate::progress::Progress;
use crate::shell::{shell_model, Bending, Koiter};
use crate::solve::{newton, MinResult, StopCriteria};
use crate::topology::{build_legacy, BuildOptions, LegacyModel, ShellMaterial};

/// The energy model of the cap.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CapModel {
    /// Koiter membrane + hinge bending (the thesis's choice for §3.3).
    KoiterHinge,
    /// Koiter membrane + triangle-averaged bending.
    KoiterAveraged,
    /// Koiter membrane + quadratic-fit bending.
    KoiterQuadfit,
    /// The legacy spring network (edge springs + dihedrals, `S = E t`,
    /// `B = E t³/(12(1 − ν²))`; in-plane Poisson ratio 1/3).
    Network,
}

impl CapModel {
    /// Every model, in the order of the docs.
    pub const ALL: [CapModel; 4] = [
        CapModel::KoiterHinge,
        CapModel::KoiterAveraged,
        CapModel::KoiterQuadfit,
        CapModel::Network,
    ];
    /// The scene-file and command-line name (`koiter-hinge`, …, `network`).
    pub fn name(self) -> &'static str {
        match self {
            CapModel::KoiterHinge => "koiter-hinge",
            CapModel::KoiterAveraged => "koiter-averaged",
            CapModel::KoiterQuadfit => "koiter-quadfit",
            CapModel::Network => "network",
        }
    }
}

impl std::str::FromStr for CapModel {
    type Err = DsmError;
    /// Parses [`CapModel::name`]'s names.
    fn from_str(s: &str) -> Result<Self> {
        crate::error::parse_name(&CapModel::ALL, CapModel::name, "cap model", s)
    }
}

/// How path images move (see [`PathOptimizer`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathOptimizerKind {
    /// Hessian-preconditioned Newton steps (default; step cap t).
    Newton,
    /// Force L-BFGS (memory 20, step cap 0.05 t).
    Lbfgs,
    /// FIRE (dt 0.002, dt_max 0.02, step cap 0.01 t).
    Fire,
}

impl PathOptimizerKind {
    /// The scene-file and command-line name (`newton`, `lbfgs`, `fire`).
    pub fn name(self) -> &'static str {
        match self {
            PathOptimizerKind::Newton => "newton",
            PathOptimizerKind::Lbfgs => "lbfgs",
            PathOptimizerKind::Fire => "fire",
        }
    }
}

impl std::str::FromStr for PathOptimizerKind {
    type Err = DsmError;
    /// Parses [`PathOptimizerKind::name`]'s names.
    fn from_str(s: &str) -> Result<Self> {
        let all = [
            PathOptimizerKind::Newton,
            PathOptimizerKind::Lbfgs,
            PathOptimizerKind::Fire,
        ];
        crate::error::parse_name(&all, PathOptimizerKind::name, "path optimizer", s)
    }
}

/// Most nodes of a cap mesh (as for the cylinder).
pub const MAX_NODES: usize = crate::scenes::cylinder::MAX_NODES;
/// Most rings of a cap mesh (`1 + 3 r (r + 1) <= MAX_NODES`).
pub const MAX_RINGS: usize = 815;
/// Most indentation steps.
pub const MAX_STEPS: usize = 100_000;
/// Peak memory per node of the direct-solver protocols (as for the cylinder).
const BYTES_PER_NODE: f64 = crate::scenes::cylinder::BYTES_PER_NODE;

/// The cap scene and protocol, as a scene file gives it (TOML keys = field
/// names). `Default` is the thesis's default cap, α = 0.2, λ_d = 5.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CapScene {
    /// Sphere radius R (length).
    pub radius: f64,
    /// Young's modulus E (force / length²).
    pub young: f64,
    /// Poisson's ratio ν, in (−1, 0.5).
    pub poisson: f64,
    /// Half-opening angle α (radians), in (0, π/2].
    pub alpha: f64,
    /// Geometric parameter λ_d of eq. 3.40 (> 0); sets t unless `thickness` is given.
    pub lambda_d: f64,
    /// Shell thickness t (length); `None`: from λ_d by eq. 3.40.
    pub thickness: Option<f64>,
    /// Use the thickness printed in Table 3.1 for (α, λ_d) (it differs from
    /// eq. 3.40 for α = 0.6).
    pub table_thickness: bool,
    /// Rings of nodes around the apex (element size ≈ R α / rings), in `[2, MAX_RINGS]`.
    pub rings: usize,
    /// Energy model.
    pub model: CapModel,
    /// Indenter constant K (energy / length³).
    pub indenter_stiffness: f64,
    /// Indenter radius r₀ as a fraction of the base radius R sin α.
    pub indenter_radius_fraction: f64,
    /// Indentation steps to twice the cap height (≥ 1).
    pub steps: usize,
    /// Intervals of the band (images − 1), ≥ 2.
    pub images: usize,
    /// How path images move.
    pub path_optimizer: PathOptimizerKind,
    /// Run the nudged elastic band.
    pub neb: bool,
    /// Run the string method.
    pub string: bool,
    /// The divergence guard of NEB and string (rollback to the best band).
    pub rollback: bool,
}

impl Default for CapScene {
    fn default() -> Self {
        Self {
            radius: 151.0,
            young: 71000.0,
            poisson: -0.3,
            alpha: 0.2,
            lambda_d: 5.0,
            thickness: None,
            table_thickness: false,
            rings: 14,
            model: CapModel::KoiterHinge,
            indenter_stiffness: 10000.0,
            indenter_radius_fraction: 0.1,
            steps: 40,
            images: 12,
            path_optimizer: PathOptimizerKind::Newton,
            neb: true,
            string: true,
            rollback: true,
        }
    }
}

/// Thickness printed in Table 3.1 (for α = 0.6 it is ≈ 0.35 × eq. 3.40).
pub fn table_thickness(alpha: f64, lambda_d: f64) -> Option<f64> {
    const ROWS: [(f64, f64, f64); 8] = [
        (0.2, 4.0, 1.2475),
        (0.2, 4.5, 0.9857),
        (0.2, 5.0, 0.7984),
        (0.2, 6.0, 0.5544),
        (0.6, 4.0, 3.9504),
        (0.6, 4.5, 3.1213),
        (0.6, 5.0, 2.5283),
        (0.6, 6.0, 1.7557),
    ];
    ROWS.iter()
        .find(|r| r.0 == alpha && r.1 == lambda_d)
        .map(|r| r.2)
}

/// The eight caps of Table 3.1: α ∈ {0.2, 0.6} × λ_d ∈ {4, 4.5, 5, 6}.
pub fn table_3_1_cases() -> Vec<(f64, f64)> {
    [0.2, 0.6]
        .iter()
        .flat_map(|&a| [4.0, 4.5, 5.0, 6.0].map(|l| (a, l)))
        .collect()
}

impl CapScene {
    /// Rejects bad values with a message naming the key (before any computation).
    pub fn validate(&self) -> Result<()> {
        let positive = super::require_positive;
        positive("radius", self.radius)?;
        positive("young", self.young)?;
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(bad_value("poisson", "in (-1, 0.5)", self.poisson));
        }
        if !(self.alpha > 0.0 && self.alpha <= std::f64::consts::FRAC_PI_2) {
            return Err(bad_value("alpha", "in (0, pi/2] (radians)", self.alpha));
        }
        positive("lambda_d", self.lambda_d)?;
        if let Some(t) = self.thickness {
            positive("thickness", t)?;
        }
        if self.table_thickness && table_thickness(self.alpha, self.lambda_d).is_none() {
            return Err(bad_value(
                "table_thickness",
                "used only with an (alpha, lambda_d) of Table 3.1",
                format!("alpha = {}, lambda_d = {}", self.alpha, self.lambda_d),
            ));
        }
        // a hexagonal lattice of `rings` rings has 1 + 3 rings (rings + 1) nodes
        let nodes = 1.0 + 3.0 * self.rings as f64 * (self.rings as f64 + 1.0);
        if !(self.rings >= 2 && nodes <= MAX_NODES as f64) {
            return Err(bad_value(
                "rings",
                &format!("in [2, {MAX_RINGS}] (at most {MAX_NODES:.0e} nodes)"),
                self.rings,
            ));
        }
        crate::limits::check_memory(
            &format!("the cap's {nodes} nodes (its sparse Hessian and Cholesky factor)"),
            BYTES_PER_NODE * nodes,
        )?;
        positive("indenter_stiffness", self.indenter_stiffness)?;
        positive("indenter_radius_fraction", self.indenter_radius_fraction)?;
        if !(1..=MAX_STEPS).contains(&self.steps) {
            return Err(bad_value(
                "steps",
                &format!("in [1, {MAX_STEPS}]"),
                self.steps,
            ));
        }
        let max_images = crate::path::budget::MAX_IMAGES;
        if !(2..=max_images).contains(&self.images) {
            return Err(bad_value(
                "images",
                &format!("in [2, {max_images}]"),
                self.images,
            ));
        }
        crate::limits::check_memory(
            &format!("a band of {} images of the cap", self.images + 1),
            crate::path::budget::band_memory(3 * nodes as usize, self.images),
        )?;
        if !self.neb && !self.string {
            return Err(bad_value("neb", "true when string = false", false));
        }
        Ok(())
    }

    /// Shell thickness t: `thickness`, the Table 3.1 value, or eq. 3.40
    /// `t = R α² √(12 (1 − ν²)) / λ_d²`.
    pub fn thickness(&self) -> f64 {
        if let Some(t) = self.thickness {
            t
        } else if let Some(t) = self
            .table_thickness
            .then(|| table_thickness(self.alpha, self.lambda_d))
            .flatten()
        {
            t
        } else {
            let (r, a, nu, l) = (self.radius, self.alpha, self.poisson, self.lambda_d);
            r * a * a * (12.0 * (1.0 - nu * nu)).sqrt() / (l * l)
        }
    }

    /// Builds the scene (validates first).
    pub fn build(&self) -> Result<Cap> {
        self.validate()?;
        let t = self.thickness();
        let (mesh, boundary) = spherical_cap_circular(self.rings, self.radius, self.alpha);
        let (model, legacy) = match self.model {
            CapModel::Network => {
                let (s, b) = ShellMaterial::new(self.young, self.poisson, t)?.legacy_parameters();
                let lm = build_legacy(
                    &mesh.points,
                    &mesh.triangles,
                    s,
                    b,
                    &BuildOptions::default(),
                )?;
                (lm.to_model()?, Some(lm))
            }
            koiter => {
                let bending = match koiter {
                    CapModel::KoiterAveraged => Bending::Averaged,
                    CapModel::KoiterQuadfit => Bending::QuadFit,
                    _ => Bending::Hinge,
                };
                let material = Koiter::new(self.young, self.poisson, t)?;
                (shell_model(&mesh, material, bending)?, None)
            }
        };
        let apex = 0; // spherical_cap_circular puts the apex first
        let xaxis = *boundary
            .iter()
            .max_by(|&&a, &&b| mesh.points[a][0].total_cmp(&mesh.points[b][0]))
            .expect("a cap has boundary nodes");
        let mut constraints: Vec<(usize, usize)> = boundary.iter().map(|&n| (n, 2)).collect();
        constraints.extend([(apex, 0), (apex, 1), (xaxis, 1)]);
        let mut problem = Problem::new(Arc::new(model), mesh.coordinates())?;
        for &(node, comp) in &constraints {
            problem.fix_dof(node, comp)?;
        }
        Ok(Cap {
            scene: self.clone(),
            thickness: t,
            height: self.radius * (1.0 - self.alpha.cos()),
            mesh,
            boundary,
            apex,
            xaxis,
            constraints,
            legacy,
            problem,
        })
    }
}

/// A built cap scene.
#[derive(Debug)]
pub struct Cap {
    /// The description it was built from.
    pub scene: CapScene,
    /// Shell thickness t (length).
    pub thickness: f64,
    /// Cap height R (1 − cos α) (length).
    pub height: f64,
    /// The rest mesh (natural state).
    pub mesh: TriMesh,
    /// 0-based boundary (outermost ring) nodes, in azimuthal order.
    pub boundary: Vec<usize>,
    /// 0-based apex node (0).
    pub apex: usize,
    /// 0-based boundary node on the +x axis (keeps u_y = 0).
    pub xaxis: usize,
    /// The fixed DOFs as (0-based node, component 0..=2), in the order fixed.
    pub constraints: Vec<(usize, usize)>,
    /// The legacy init arrays, for [`CapModel::Network`] (what a C or Fortran
    /// caller passes to `init`).
    pub legacy: Option<LegacyModel>,
    /// The problem: model + constraints (+ the indenter during [`indent`]).
    pub problem: Problem,
}

impl Cap {
    /// The natural (rest) state on the free DOFs.
    pub fn natural(&self) -> Vec<f64> {
        self.problem.reference_free()
    }

    /// The natural state mirrored through the base plane (z → −z), free DOFs:
    /// a start for the inverted state.
    pub fn mirrored(&self) -> Vec<f64> {
        self.problem
            .free_dofs()
            .iter()
            .zip(self.natural())
            .map(|(&i, v)| if i % 3 == 2 { -v } else { v })
            .collect()
    }

    /// Apex height z of the free-DOF state `y`.
    pub fn apex_z(&self, y: &[f64]) -> Result<f64> {
        Ok(self.problem.expand(y)?[3 * self.apex + 2])
    }

    /// Force scale for stopping: `1e-8 E t h` with h = R α / 14 (a membrane
    /// force of a small strain on one element of the default mesh).
    pub fn gtol(&self) -> f64 {
        let h = self.scene.radius * self.scene.alpha / 14.0;
        1e-8 * self.scene.young * self.thickness * h
    }

    /// Newton minimisation of the problem from `y0` to `gtol` (≤ 400 iterations,
    /// steps capped at a tenth of the cap height).
    pub fn minimise(&self, y0: &[f64]) -> Result<MinResult> {
        let opt = newton::NewtonOptions {
            max_step: self.height / 10.0,
            stop: StopCriteria {
                grad_max: self.gtol(),
                max_iterations: 400,
                ..Default::default()
            },
            ..Default::default()
        };
        newton::minimize(&self.problem, y0, &opt)
    }

    /// Adds to the interior images of `band` a small non-axisymmetric z bump
    /// (cos θ and cos 2θ shapes, amplitude 0.2 t, vanishing at the edge and at
    /// the end images): a symmetric band stays symmetric and can converge to an
    /// axisymmetric higher-order saddle.
    pub fn break_symmetry(&self, band: &mut [Vec<f64>]) {
        let m = band.len() - 1;
        let a = self.scene.radius * self.scene.alpha.sin();
        let free = self.problem.free_dofs().to_vec();
        for (k, im) in band.iter_mut().enumerate().take(m).skip(1) {
            let w = (std::f64::consts::PI * k as f64 / m as f64).sin();
            for (j, &i) in free.iter().enumerate() {
                if i % 3 == 2 {
                    let p = self.mesh.points[i / 3];
                    let (x, y) = (p[0] / a, p[1] / a);
                    im[j] += 0.2 * self.thickness * w * (x + x * x - y * y) * (1.0 - x * x - y * y);
                }
            }
        }
    }

    /// Radial displacement (distance from the sphere centre minus R) of every
    /// node of the free-DOF state `y`.
    pub fn radial_displacement(&self, y: &[f64]) -> Result<Vec<f64>> {
        let x = self.problem.expand(y)?;
        let zc = -self.scene.radius * self.scene.alpha.cos();
        Ok(x.chunks_exact(3)
            .map(|p| (p[0] * p[0] + p[1] * p[1] + (p[2] - zc).powi(2)).sqrt() - self.scene.radius)
            .collect())
    }

    /// The path optimizer of the scene, scaled to the thickness.
    pub fn path_optimizer(&self) -> PathOptimizer {
        let t = self.thickness;
        match self.scene.path_optimizer {
            PathOptimizerKind::Newton => PathOptimizer::Newton {
                max_step: t,
                refresh: 1,
            },
            PathOptimizerKind::Lbfgs => PathOptimizer::Lbfgs {
                memory: 20,
                max_step: 0.05 * t,
            },
            PathOptimizerKind::Fire => PathOptimizer::Fire(crate::solve::fire::FireOptions {
                dt: 0.002,
                dt_max: 0.02,
                max_step: 0.01 * t,
                ..Default::default()
            }),
        }
    }

    /// Eigen-solver options of the cap's saddle checks (dense up to 6000 free DOFs).
    pub fn saddle_options(&self) -> saddle::SaddleOptions {
        saddle::SaddleOptions {
            dense_limit: 6000,
            ..Default::default()
        }
    }
}

/// One indentation step.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Indenter travel from first contact (length).
    pub travel: f64,
    /// Apex height z (length).
    pub apex_z: f64,
    /// Downward force of the indenter on the shell (force).
    pub force: f64,
    /// Elastic energy of the shell (energy).
    pub energy: f64,
    /// The relaxed state (free DOFs).
    pub state: Vec<f64>,
    /// True when the step's Newton run met the tolerance.
    pub converged: bool,
}

/// Indents the apex to twice the cap height in `scene.steps` equal steps
/// (the first sample is the natural state); the indenter is removed afterwards.
pub fn indent(cap: &mut Cap, progress: &dyn Progress) -> Result<Vec<Sample>> {
    let steps = cap.scene.steps;
    let r0 = cap.scene.indenter_radius_fraction * cap.scene.radius * cap.scene.alpha.sin();
    let z0 = cap.height + r0;
    cap.problem.set_indenter(Some(Indenter::new(
        [0.0, 0.0, z0],
        r0,
        cap.scene.indenter_stiffness,
    )?));
    let mut y = cap.natural();
    let mut out = vec![Sample {
        travel: 0.0,
        apex_z: cap.height,
        force: 0.0,
        energy: 0.0,
        state: y.clone(),
        converged: true,
    }];
    progress.start("indent", Some(steps as u64));
    let result = (|| {
        for s in 1..=steps {
            let travel = 2.0 * cap.height * s as f64 / steps as f64;
            if let Some(ind) = cap.problem.indenter_mut() {
                ind.move_to([0.0, 0.0, z0 - travel]);
            }
            let r = cap.minimise(&y)?;
            if !r.converged() {
                progress.note(&format!(
                    "indentation step {s}: {:?} (|g|max {:.2e})",
                    r.reason,
                    r.grad_max()
                ));
            }
            let converged = r.converged();
            y = r.x;
            out.push(Sample {
                travel,
                apex_z: cap.apex_z(&y)?,
                force: -cap.problem.indenter_force(&y)?[2],
                energy: cap.problem.elastic_energy(&y)?,
                state: y.clone(),
                converged,
            });
            progress.update(s as u64, &format!("travel {travel:.4}"));
        }
        Ok(())
    })();
    progress.finish();
    cap.problem.set_indenter(None);
    result.map(|()| out)
}

/// The released state: the last indentation state relaxed without the indenter.
#[derive(Clone, Debug, PartialEq)]
pub struct Release {
    /// The relaxed state (free DOFs).
    pub state: Vec<f64>,
    /// Its apex height z.
    pub apex_z: f64,
    /// True when the cap stays inverted (apex below the base plane).
    pub bistable: bool,
    /// The Newton run.
    pub min: MinResult,
}

/// Removes the indenter and relaxes the last sample; classifies the cap.
pub fn release(cap: &Cap, samples: &[Sample]) -> Result<Release> {
    let last = samples
        .last()
        .ok_or_else(|| DsmError::invalid("release needs the indentation samples"))?;
    let min = cap.minimise(&last.state)?;
    let apex_z = cap.apex_z(&min.x)?;
    Ok(Release {
        state: min.x.clone(),
        apex_z,
        bistable: apex_z < 0.0,
        min,
    })
}

/// The transition pipeline's options for this cap (tolerance 20 gtol, Newton
/// images with 3 000 iterations, force-based ones with 30 000; the rollback
/// guard's stagnation patience 300 for Newton).
pub fn transition_options(cap: &Cap) -> TransitionOptions {
    let newton = cap.scene.path_optimizer == PathOptimizerKind::Newton;
    let rollback = if cap.scene.rollback {
        RollbackOptions {
            patience: if newton { 300 } else { usize::MAX },
            ..Default::default()
        }
    } else {
        RollbackOptions::disabled()
    };
    let tol = 20.0 * cap.gtol();
    TransitionOptions {
        methods: Methods {
            neb: cap.scene.neb,
            string: cap.scene.string,
        },
        optimizer: cap.path_optimizer(),
        tol,
        climb_threshold: Some(20.0 * tol),
        spring: None,
        max_iterations: if newton { 3_000 } else { 30_000 },
        rollback,
        push_amplitude: cap.thickness,
        saddle: cap.saddle_options(),
    }
}

/// The band from the natural state through the probing states (while the
/// indenter still pushes, before the snap) to the inverted state, resampled
/// to `scene.images` intervals, with the symmetry-breaking bump and pushed
/// off the extra unstable modes of its top image.
pub fn initial_band(
    cap: &Cap,
    samples: &[Sample],
    inverted: &[f64],
    progress: &dyn Progress,
) -> Result<Vec<Vec<f64>>> {
    let mut states = vec![cap.natural()];
    states.extend(
        samples
            .iter()
            .skip(1)
            .take_while(|s| s.force > 0.0)
            .map(|s| s.state.clone()),
    );
    states.push(inverted.to_vec());
    let mut band = pipeline::band_from_states(&states, cap.scene.images)?;
    cap.break_symmetry(&mut band);
    let pushed = pipeline::push_off_higher_saddle(
        &cap.problem,
        &mut band,
        cap.thickness,
        &cap.saddle_options(),
    )?;
    if !pushed.is_empty() {
        progress.note(&format!(
            "initial band: {} extra unstable mode(s) (eigenvalues {pushed:?}): displaced the band",
            pushed.len()
        ));
    }
    Ok(band)
}

/// The transition between the natural and the `inverted` state (see [`initial_band`]).
pub fn transition(
    cap: &Cap,
    samples: &[Sample],
    inverted: &[f64],
    progress: &dyn Progress,
) -> Result<TransitionReport> {
    let band = initial_band(cap, samples, inverted, progress)?;
    pipeline::run(&cap.problem, band, &transition_options(cap), progress)
}

/// Everything [`run`] finds about one cap.
#[derive(Clone, Debug, PartialEq)]
pub struct CapReport {
    /// The scene.
    pub scene: CapScene,
    /// Thickness used (length).
    pub thickness: f64,
    /// Cap height (length).
    pub height: f64,
    /// Number of nodes of the mesh.
    pub nodes: usize,
    /// Indentation samples.
    pub samples: Vec<Sample>,
    /// Largest indenter force (force).
    pub max_force: f64,
    /// The released state.
    pub release: Release,
    /// The transition, for a bistable cap.
    pub transition: Option<TransitionReport>,
    /// Wall-clock seconds: indentation, release, transition, total.
    pub seconds: Timings,
}

/// Wall-clock seconds of [`run`]'s stages.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Indentation.
    pub indent: f64,
    /// Release and classification.
    pub release: f64,
    /// Transition pipeline (NEB, string, saddle check).
    pub transition: f64,
    /// Whole run, including the scene build.
    pub total: f64,
}

impl CapReport {
    /// "bistable" or "monostable".
    pub fn regime(&self) -> &'static str {
        if self.release.bistable {
            "bistable"
        } else {
            "monostable"
        }
    }
}

/// Builds the cap and runs indentation, release and (when bistable) the
/// transition pipeline. Returns the built cap too (for output files).
pub fn run(scene: &CapScene, progress: &dyn Progress) -> Result<(Cap, CapReport)> {
    let start = Instant::now();
    let mut cap = scene.build()?;
    let t0 = Instant::now();
    let samples = indent(&mut cap, progress)?;
    let t_indent = t0.elapsed().as_secs_f64();
    let max_force = samples.iter().map(|s| s.force).fold(0.0, f64::max);
    let t1 = Instant::now();
    let rel = release(&cap, &samples)?;
    let t_release = t1.elapsed().as_secs_f64();
    progress.note(&format!(
        "alpha = {}, lambda_d = {}: t = {:.4}, h = {:.3}, max force {:.4e}, released apex z = {:.4} ({}; {:?})",
        scene.alpha,
        scene.lambda_d,
        cap.thickness,
        cap.height,
        max_force,
        rel.apex_z,
        if rel.bistable { "inverted: bistable" } else { "natural: monostable" },
        rel.min.reason
    ));
    let t2 = Instant::now();
    let transition = if rel.bistable {
        Some(transition(&cap, &samples, &rel.state, progress)?)
    } else {
        None
    };
    let t_transition = t2.elapsed().as_secs_f64();
    let report = CapReport {
        scene: scene.clone(),
        thickness: cap.thickness,
        height: cap.height,
        nodes: cap.mesh.nnode(),
        samples,
        max_force,
        release: rel,
        transition,
        seconds: Timings {
            indent: t_indent,
            release: t_release,
            transition: t_transition,
            total: start.elapsed().as_secs_f64(),
        },
    };
    Ok((cap, report))
}

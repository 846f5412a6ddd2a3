//! The benchmarks of thesis Chapter 2 (Figs. 2.6–2.9, `docs/chapter2.csv`):
//! the bending energy of a flat plate under two prescribed modes, and a
//! small-deflection cantilever strip under an end line load and an end
//! twisting couple, on the three mesh types of Fig. 2.5.
//!
//! One definition of every case, used by the `chapter2` example (which
//! writes the committed table and charts) and by `tests/results_drift.rs`
//! (which recomputes the table's cheapest rows and compares them with the
//! committed numbers).
//!
//! - Plate: a `1000 × 1000` square (`n` elements along an edge), `E = 71 000`,
//!   `ν = 0.3`, `t = 5`, displaced to the graph `z = sin kx` (`bend_sin`, zero
//!   Gaussian curvature) or `z = sin kx cos ky` (`bend_sincos`, nonzero),
//!   `k = 2π / 500`. Reference: the exact Koiter energy of the displaced graph
//!   integrated over the mesh's own footprint with a degree-5 rule
//!   ([`crate::shell::continuum::graph_bending_energy`]).
//! - Cantilever: a `1000 × 100` strip, `t = 5`, `ν = 0` (plate and beam
//!   theory coincide), the first two node columns clamped (the thesis's note
//!   on two clamped rows), loaded at the tip column by a line load of total
//!   `P = 1` (`P / W` per unit width `W` of the tip edge) or by a couple
//!   `T = 100` (opposite forces `± T / W` at the tip corners). References:
//!   Euler–Bernoulli `w = P L³ / (3 E I)`, `I = W t³ / 12`, and
//!   Saint-Venant/Kirchhoff `φ = T L / (G J)`, `J = W t³ / 3`, with `L` from
//!   the second clamped column to the tip (mean `x` of each column).
//!
//! The tip column of the equilateral mesh is a zigzag (alternate rows shifted
//! by half an edge): the line load is lumped by the segments' lengths
//! **across the strip** ([`Problem::add_edge_force`]), so the nodes carry
//! `P` in total, not `P × 2/√3` (the zigzag's path length over its width).

use std::sync::Arc;

use crate::error::{DsmError, Result};
use crate::mesh::{rectangle_equilateral, rectangle_irregular, rectangle_regular, TriMesh};
use crate::model::Model;
use crate::problem::Problem;
use crate::shell::continuum::graph_bending_energy;
use crate::shell::recommend::MeshKind;
use crate::shell::Koiter;

/// Side of the square plate (length units).
pub const PLATE_SIDE: f64 = 1000.0;
/// Wavelength of the plate modes (length units).
pub const PLATE_WAVELENGTH: f64 = 500.0;
/// Length, width and thickness of the cantilever strip (length units).
pub const CANTILEVER_SIZE: (f64, f64, f64) = (1000.0, 100.0, 5.0);
/// Total end load `P` (force units) of the bending case.
pub const CANTILEVER_LOAD: f64 = 1.0;
/// End couple `T` (force × length) of the twisting case.
pub const CANTILEVER_TORQUE: f64 = 100.0;
/// The three mesh types, in the table's order.
pub const MESH_KINDS: [MeshKind; 3] = [
    MeshKind::Equilateral,
    MeshKind::Regular,
    MeshKind::Irregular,
];

/// A flat `lx × ly` mesh of `kind` with `n ≥ 2` elements along `lx` and about
/// `lx / n`-sized elements across `ly` (at least 2 rows), and, per lattice
/// column `0..=n`, its node ids in increasing `y` (for clamps and loads).
/// The irregular mesh is jittered by 0.3 with seed `1000 + n`.
pub fn strip_mesh(
    kind: MeshKind,
    n: usize,
    lx: f64,
    ly: f64,
) -> Result<(TriMesh, Vec<Vec<usize>>)> {
    if !(2..=100_000).contains(&n) {
        return Err(DsmError::invalid(format!(
            "chapter 2 mesh: n = {n} elements along the long edge must be in 2..=100000"
        )));
    }
    let a = lx / n as f64;
    let rows = |pitch: f64| ((ly / pitch).round() as usize).max(2);
    let (mesh, ny) = match kind {
        MeshKind::Equilateral => {
            let ny = rows(a * 3f64.sqrt() / 2.0);
            (rectangle_equilateral(n, ny, a), ny)
        }
        MeshKind::Regular => {
            let ny = rows(a);
            (rectangle_regular(n, ny, lx, ly), ny)
        }
        MeshKind::Irregular => {
            let ny = rows(a);
            (rectangle_irregular(n, ny, lx, ly, 0.3, 1000 + n as u64), ny)
        }
    };
    let cols = (0..=n)
        .map(|i| (0..=ny).map(|j| j * (n + 1) + i).collect())
        .collect();
    Ok((mesh, cols))
}

/// The plate's material: `E = 71 000`, `ν = 0.3`, `t = 5`.
pub fn plate_material() -> Koiter {
    Koiter::new(71000.0, 0.3, 5.0).expect("valid constants")
}

/// The two prescribed plate modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PlateMode {
    /// `z = sin kx` (zero Gaussian curvature).
    BendSin,
    /// `z = sin kx cos ky` (nonzero Gaussian curvature).
    BendSinCos,
}

impl PlateMode {
    /// Both modes, in the table's order.
    pub const ALL: [PlateMode; 2] = [PlateMode::BendSin, PlateMode::BendSinCos];
    /// The table's test name (`"bend_sin"`, `"bend_sincos"`).
    pub fn name(self) -> &'static str {
        match self {
            PlateMode::BendSin => "bend_sin",
            PlateMode::BendSinCos => "bend_sincos",
        }
    }
    /// Height of the mode at `(x, y)`.
    fn height(self, x: f64, y: f64, k: f64) -> f64 {
        match self {
            PlateMode::BendSin => (k * x).sin(),
            PlateMode::BendSinCos => (k * x).sin() * (k * y).cos(),
        }
    }
    /// `[z_x, z_y, z_xx, z_xy, z_yy]` of the mode at `(x, y)`.
    fn derivatives(self, x: f64, y: f64, k: f64) -> [f64; 5] {
        let (sx, cx, sy, cy) = ((k * x).sin(), (k * x).cos(), (k * y).sin(), (k * y).cos());
        match self {
            PlateMode::BendSin => [k * cx, 0.0, -k * k * sx, 0.0, 0.0],
            PlateMode::BendSinCos => [
                k * cx * cy,
                -k * sx * sy,
                -k * k * sx * cy,
                -k * k * cx * sy,
                -k * k * sx * cy,
            ],
        }
    }
}

/// One plate case: the rest mesh, the displaced coordinates and the reference energy.
#[derive(Clone, Debug)]
pub struct PlateCase {
    /// The flat rest mesh (`z = 0`).
    pub mesh: TriMesh,
    /// The displaced configuration (node-major, `3 × nnode`).
    pub x: Vec<f64>,
    /// Exact Koiter bending energy of the displaced graph over the mesh's footprint.
    pub reference: f64,
}

/// The plate of `kind` with `n` elements per edge displaced to `mode`
/// (material [`plate_material`]); evaluate a model's energy at `x`.
pub fn plate_case(kind: MeshKind, n: usize, mode: PlateMode) -> Result<PlateCase> {
    let (mesh, _) = strip_mesh(kind, n, PLATE_SIDE, PLATE_SIDE)?;
    let k = 2.0 * std::f64::consts::PI / PLATE_WAVELENGTH;
    let reference =
        graph_bending_energy(&mesh, &plate_material(), |x, y| mode.derivatives(x, y, k));
    let x = mesh
        .clone()
        .map_points(|[x, y, _]| [x, y, mode.height(x, y, k)])
        .coordinates();
    Ok(PlateCase { mesh, x, reference })
}

/// The cantilever strip of one mesh type and resolution (see the module docs).
#[derive(Clone, Debug)]
pub struct Cantilever {
    /// The flat rest mesh.
    pub mesh: TriMesh,
    /// `E = 71 000`, `ν = 0`, `t = 5`.
    pub material: Koiter,
    /// Nodes of the first two columns (clamped).
    pub clamped: Vec<usize>,
    /// Nodes of the tip column, in increasing `y`.
    pub tip: Vec<usize>,
    /// Effective length `L`: mean `x` of the tip column minus that of the second column.
    pub length: f64,
    /// Width `W` of the tip edge: `y` of its last node minus that of its first.
    pub width: f64,
}

impl Cantilever {
    /// The strip of `kind` with `n ≥ 2` elements along its length.
    pub fn new(kind: MeshKind, n: usize) -> Result<Self> {
        let (len, width, t) = CANTILEVER_SIZE;
        let (mesh, cols) = strip_mesh(kind, n, len, width)?;
        let mean_x =
            |c: &[usize]| c.iter().map(|&i| mesh.points[i][0]).sum::<f64>() / c.len() as f64;
        let tip = cols[n].clone();
        let length = mean_x(&tip) - mean_x(&cols[1]);
        let width = mesh.points[tip[tip.len() - 1]][1] - mesh.points[tip[0]][1];
        Ok(Self {
            material: Koiter::new(71000.0, 0.0, t)?,
            clamped: cols[..2].iter().flatten().copied().collect(),
            tip,
            length,
            width,
            mesh,
        })
    }

    /// The clamped strip on `model` (built on [`Self::mesh`]) with its loads:
    /// the line load `P / W` across the tip (`bend`), or the couple `± T / W`
    /// at the tip corners.
    pub fn problem(&self, model: &Arc<Model>, bend: bool) -> Result<Problem> {
        let mut p = Problem::new(Arc::clone(model), self.mesh.coordinates())?;
        for &i in &self.clamped {
            p.fix_node(i)?;
        }
        if bend {
            p.add_edge_force(
                &self.tip,
                [0.0, 1.0, 0.0],
                [0.0, 0.0, CANTILEVER_LOAD / self.width],
            )?;
        } else {
            let (a, b) = self.corners();
            p.add_point_force(a, [0.0, 0.0, CANTILEVER_TORQUE / self.width])?;
            p.add_point_force(b, [0.0, 0.0, -CANTILEVER_TORQUE / self.width])?;
        }
        Ok(p)
    }

    /// The tip corners `(A, B)`: the tip node of largest and of smallest `y`.
    fn corners(&self) -> (usize, usize) {
        (self.tip[self.tip.len() - 1], self.tip[0])
    }

    /// Mean `z` displacement of the tip column for the displacement `u` (length `ndof`).
    pub fn tip_deflection(&self, u: &[f64]) -> f64 {
        self.tip.iter().map(|&i| u[3 * i + 2]).sum::<f64>() / self.tip.len() as f64
    }

    /// Twist of the tip, `(u_z(A) − u_z(B)) / W` (radians, small rotation).
    pub fn tip_twist(&self, u: &[f64]) -> f64 {
        let (a, b) = self.corners();
        (u[3 * a + 2] - u[3 * b + 2]) / self.width
    }

    /// Euler–Bernoulli tip deflection `P L³ / (3 E I)`, `I = W t³ / 12`.
    pub fn beam_deflection(&self) -> f64 {
        let i_beam = self.width * self.material.thickness.powi(3) / 12.0;
        CANTILEVER_LOAD * self.length.powi(3) / (3.0 * self.material.young * i_beam)
    }

    /// Saint-Venant/Kirchhoff tip twist `T L / (G J)`, `J = W t³ / 3`.
    pub fn beam_twist(&self) -> f64 {
        let g = self.material.young / (2.0 * (1.0 + self.material.poisson));
        let j = self.width * self.material.thickness.powi(3) / 3.0;
        CANTILEVER_TORQUE * self.length / (g * j)
    }
}

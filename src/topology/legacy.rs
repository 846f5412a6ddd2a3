//! The legacy spring network on a mesh's connectivity: triangle mesh + material
//! -> the arrays of the Fortran `init` ([`build_legacy`], [`LegacyModel`]), or
//! straight to a [`Model`] at rest ([`network_at_rest`]).

use crate::error::{check_finite, DsmError, Result};
use crate::mesh::TriMesh;
use crate::model::Model;
use crate::network::{BondTerm, DihedralTerm, LegacyArrays};

use super::{check_mesh, Orientation, Topology};

/// The legacy spring network whose rest state (zero energy, a minimum) is
/// `mesh`'s shape: every bond its own type with `r0` its rest length, every
/// hinge its own type with `phi0 = phi_rest - pi`. `ks` and `kb` are the kernel
/// constants (from the legacy `S`, `B` via [`crate::kernels::bond::spring_constant`]
/// and [`crate::kernels::dihedral::bending_constant`]).
pub fn network_at_rest(mesh: &TriMesh, ks: f64, kb: f64) -> Result<Model> {
    let topo = Topology::new(mesh.nnode(), &mesh.triangles)?;
    let x = mesh.coordinates();
    let r0 = topo.edge_lengths(&x);
    let phi0: Vec<f64> = topo
        .hinge_angles(&x)
        .into_iter()
        .map(|phi| phi - std::f64::consts::PI)
        .collect();
    let nb = topo.edges.len();
    let nh = topo.hinges.len();
    Model::new(mesh.nnode())
        .with_term(BondTerm::new(
            topo.edges,
            (0..nb).collect(),
            vec![ks; nb],
            r0,
        ))?
        .with_term(DihedralTerm::new(
            topo.hinges,
            (0..nh).collect(),
            vec![kb; nh],
            phi0,
        ))
}

/// Isotropic thin-shell material and its Seung–Nelson mapping to the legacy
/// parameters `S` (per bond type) and `B` (per dihedral type): the same type
/// as [`crate::material::Koiter`] (one material, one validation, one set of
/// formulas), named here for the network builder.
///
/// Units are the caller's: `young` is a 3-D Young's modulus (force / length²),
/// `thickness` a length; `S` is then force / length and `B` force · length.
///
/// Mapping ([`ShellMaterial::legacy_parameters`], checked by
/// `tests/topology_mapping.rs` on equilateral meshes):
/// - `S = E t`, the 2-D Young's modulus. With `ks = S sqrt(3)/4` a triangular
///   network of equal springs has exactly that 2-D Young's modulus and a
///   Poisson's ratio fixed by the lattice at `1/3`: **a network cannot
///   represent `nu != 1/3`**; `nu` only enters `B`.
/// - `B = D = E t³ / (12 (1 - nu²))`, the flexural rigidity. With
///   `kb = 2 B / sqrt(3)` (the thesis's hinge coefficient, eq. 2.44, on an
///   equilateral mesh) the network's bending rigidity for a mesh inscribed in a
///   cylinder is `sqrt(3) kb / 2 = B` (Seung & Nelson 1988); the test bends
///   equilateral meshes of two lattice orientations and checks `D / (2 R²)`.
pub use crate::material::Koiter as ShellMaterial;

/// Options of [`build_legacy`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildOptions {
    /// Merge bond types whose `r0` differ by at most this (length units).
    /// `None` (default): one type per bond.
    pub r0_tolerance: Option<f64>,
    /// Merge dihedral types whose `phi0` differ by at most this (radians).
    /// `None` (default): one type per dihedral.
    pub phi0_tolerance: Option<f64>,
    /// Orientation policy.
    pub orientation: Orientation,
    /// A triangle is degenerate when its area is at most this times the square
    /// of its longest edge (0 = only exactly zero area). Default 0; the CLI uses 1e-12.
    pub degenerate_tolerance: f64,
}

/// The arguments of the legacy `init` built from a mesh (ids 1-based, as
/// Fortran), with the mesh they came from: the [`LegacyArrays`] (their one
/// owned form) plus rest coordinates, triangles and node sets.
#[derive(Clone, Debug, PartialEq)]
pub struct LegacyModel {
    /// The `init` arrays: column-major `blist` (`nbond x 3`, rows
    /// `(node1, node2, type)`), `dlist` (`ndihedral x 5`, rows
    /// `(wing1, edge1, edge2, wing2, type)`, kernel order), `S` and `r0_` per
    /// bond type, `B` (`kb = 2 B / sqrt(3)`) and `phi0_` (radians in
    /// `(-pi, pi]`, `phi_rest - pi`) per dihedral type, and `nnode`.
    pub arrays: LegacyArrays,
    /// Rest coordinates, node-major `x[3 i + d]` (0-based `i`), length `3 nnode`.
    pub coordinates: Vec<f64>,
    /// The mesh's triangles, 0-based, consistently oriented (after any
    /// re-orientation); empty when the model was read from a file without them.
    pub triangles: Vec<[usize; 3]>,
    /// Named node sets (e.g. ABAQUS `*Nset`s for boundary conditions): upper-case
    /// name and sorted 0-based node ids. Not used by `init`; carried to the
    /// text format and to LAMMPS `group` commands.
    pub node_sets: Vec<(String, Vec<usize>)>,
    /// Number of triangles flipped by [`Orientation::Reorient`] (0 otherwise).
    pub flipped: usize,
}

impl LegacyModel {
    /// A model of `arrays` at rest coordinates `coordinates`, without
    /// triangles or node sets (as read from a file that has none).
    pub fn new(arrays: LegacyArrays, coordinates: Vec<f64>) -> Self {
        LegacyModel {
            arrays,
            coordinates,
            triangles: Vec::new(),
            node_sets: Vec::new(),
            flipped: 0,
        }
    }
    /// Number of nodes (`ndof = 3 nnode`); 0 when `arrays.nnode` was set
    /// negative by hand (such arrays fail [`LegacyModel::to_model`]).
    pub fn nnode(&self) -> usize {
        usize::try_from(self.arrays.nnode).unwrap_or(0)
    }
    /// Bond rows `(node1, node2, type)`, 1-based, in `blist` order.
    pub fn bond_rows(&self) -> impl ExactSizeIterator<Item = [i32; 3]> + '_ {
        rows(&self.arrays.blist, self.arrays.blist_rows)
    }
    /// Dihedral rows `(wing1, edge1, edge2, wing2, type)`, 1-based, kernel
    /// order, in `dlist` order.
    pub fn dihedral_rows(&self) -> impl ExactSizeIterator<Item = [i32; 5]> + '_ {
        rows(&self.arrays.dlist, self.arrays.dlist_rows)
    }
    /// Builds the model exactly as the legacy `init` would (through
    /// [`LegacyInput`](crate::network::LegacyInput)).
    pub fn to_model(&self) -> Result<Model> {
        self.arrays.input().build()
    }
}

/// The rows of the column-major `nrows x N` list `list` (its first `N` columns).
fn rows<const N: usize>(
    list: &[i32],
    nrows: usize,
) -> impl ExactSizeIterator<Item = [i32; N]> + '_ {
    (0..nrows).map(move |r| std::array::from_fn(|c| list[c * nrows + r]))
}

/// Assigns types to `values`: with `tol = None` one type per value; otherwise
/// sorted values are clustered greedily (each cluster spans at most `tol`) and
/// every member gets the cluster's mean. Returns (1-based type per value, value per type).
fn assign_types(values: &[f64], tol: Option<f64>) -> (Vec<i32>, Vec<f64>) {
    let Some(tol) = tol else {
        return ((1..=values.len() as i32).collect(), values.to_vec());
    };
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut types = vec![0i32; values.len()];
    let mut reps: Vec<f64> = Vec::new();
    let mut k = 0;
    while k < order.len() {
        let start = values[order[k]];
        let mut end = k;
        while end < order.len() && values[order[end]] - start <= tol {
            end += 1;
        }
        let members = &order[k..end];
        let mean = members.iter().map(|&m| values[m]).sum::<f64>() / members.len() as f64;
        reps.push(mean);
        for &m in members {
            types[m] = reps.len() as i32;
        }
        k = end;
    }
    (types, reps)
}

/// Wraps an angle into `(-pi, pi]`.
fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = a - two_pi * (a / two_pi).round();
    if w <= -std::f64::consts::PI {
        w + two_pi
    } else {
        w
    }
}

/// Builds the legacy `init` arrays of the spring network whose rest state is
/// the mesh: one bond per edge with `r0` its rest length, one dihedral per
/// interior edge (node order of [`Topology::hinges`], 1-based) with
/// `phi0 = phi_rest - pi` wrapped into `(-pi, pi]`, so the rest shape has zero
/// energy and zero gradient and is a minimum. `s` and `b` are the legacy `S`
/// and `B` given to every type (see [`ShellMaterial`]).
///
/// `points` are the rest coordinates, `triangles` 0-based; the mesh is first
/// checked by [`check_mesh`]. Bonds are sorted by `(node1, node2)`, `node1 < node2`.
pub fn build_legacy(
    points: &[[f64; 3]],
    triangles: &[[usize; 3]],
    s: f64,
    b: f64,
    options: &BuildOptions,
) -> Result<LegacyModel> {
    check_finite("S, B", &[s, b])?;
    for (name, tol) in [
        ("r0", options.r0_tolerance),
        ("phi0", options.phi0_tolerance),
    ] {
        if let Some(t) = tol {
            if !(t >= 0.0 && t.is_finite()) {
                return Err(DsmError::invalid(format!(
                    "{name} tolerance = {t} must be finite and non-negative"
                )));
            }
        }
    }
    let d = options.degenerate_tolerance;
    if !(d >= 0.0 && d.is_finite()) {
        return Err(DsmError::invalid(format!(
            "degenerate tolerance = {d} must be finite and non-negative"
        )));
    }
    if points.len() > i32::MAX as usize {
        return Err(DsmError::invalid(
            "more nodes than a Fortran integer can index",
        ));
    }
    let (tris, flipped) = check_mesh(
        points,
        triangles,
        options.orientation,
        options.degenerate_tolerance,
    )?;
    let topo = Topology::new(points.len(), &tris)?;
    let x: Vec<f64> = points.iter().flatten().copied().collect();
    let r0 = topo.edge_lengths(&x);
    let phi0: Vec<f64> = topo
        .hinge_angles(&x)
        .into_iter()
        .map(|phi| wrap_angle(phi - std::f64::consts::PI))
        .collect();
    let (btype, r0_types) = assign_types(&r0, options.r0_tolerance);
    let (dtype, phi0_types) = assign_types(&phi0, options.phi0_tolerance);
    let id = |n: usize| n as i32 + 1;
    let blist: Vec<[i32; 3]> = topo
        .edges
        .iter()
        .zip(&btype)
        .map(|(&[i, j], &t)| [id(i), id(j), t])
        .collect();
    let dlist: Vec<[i32; 5]> = topo
        .hinges
        .iter()
        .zip(&dtype)
        .map(|(h, &t)| [id(h[0]), id(h[1]), id(h[2]), id(h[3]), t])
        .collect();
    Ok(LegacyModel {
        arrays: LegacyArrays::from_rows(
            points.len(),
            &blist,
            &dlist,
            vec![s; r0_types.len()],
            r0_types,
            vec![b; phi0_types.len()],
            phi0_types,
        ),
        coordinates: x,
        triangles: tris,
        node_sets: Vec::new(),
        flipped,
    })
}

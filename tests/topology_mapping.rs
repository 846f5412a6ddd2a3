//! The Seung–Nelson mapping of `ShellMaterial` checked against continuum values
//! on equilateral meshes.
//!
//! Stretching (oracle: 2-D linear isotropic elasticity). For a homogeneous
//! strain every bond of orientation `theta` stretches by the same amount, so
//! with each boundary bond weighted 1/2 (it is shared with the neighbouring
//! copy of the patch in an infinite lattice) the weighted bond energy equals
//! `W * area` exactly. Equibiaxial strain `eps`: `W = Y eps² / (1 - nu)`;
//! uniaxial strain: `W = Y eps² / (2 (1 - nu²))`. The ratio gives `nu`, then `Y`.
//!
//! Bending (oracle: continuum plate bent onto a cylinder of radius R, energy
//! density `D / (2 R²)`; the network's limit `sqrt(3) kb / 2 = B` is Seung &
//! Nelson's, PRA 38 (1988) 1005). The nodes are placed on the cylinder
//! (inscribed triangles), rest shape flat (`phi0 = 0`). Per hinge
//! `E = kb (1 - cos delta)`; for an inscribed triangle the normal is tilted
//! against the surface normal at its centroid by O(a / R), so the hinge angle is
//! not just the curvature times the centroid distance — the circumferential
//! edges bend too. The energy density is measured as the mean over interior
//! triangles (all three edges are hinges) of half their hinges' energies, per
//! unit triangle area: exact for a homogeneous lattice, no boundary error.

use dsm::mesh::TriMesh;
use dsm::mesh::{cylinder, rectangle_equilateral};
use dsm::topology::{build_legacy, BuildOptions, ShellMaterial};
use std::collections::HashMap;

/// Weighted bond energy (boundary bonds weight 1/2) and mesh area.
fn weighted_bond_energy(
    nx: usize,
    ny: usize,
    s: f64,
    deform: impl Fn([f64; 3]) -> [f64; 3],
) -> (f64, f64) {
    let mesh = rectangle_equilateral(nx, ny, 1.0);
    let legacy = build_legacy(
        &mesh.points,
        &mesh.triangles,
        s,
        1.0,
        &BuildOptions::default(),
    )
    .unwrap();
    let model = legacy.to_model().unwrap();
    let mut uses: HashMap<[usize; 2], usize> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            *uses.entry([i.min(j), i.max(j)]).or_default() += 1;
        }
    }
    let x: Vec<f64> = mesh.points.iter().flat_map(|&p| deform(p)).collect();
    let bonds = &model.terms()[0];
    assert_eq!(bonds.name(), "bond");
    let mut e = 0.0;
    for b in 0..bonds.len() {
        let n = bonds.nodes(b);
        e += bonds.energy(b, &x) * uses[&[n[0], n[1]]] as f64 / 2.0;
    }
    let area = mesh.triangles.len() as f64 * 3f64.sqrt() / 4.0;
    (e, area)
}

#[test]
fn stretching_gives_young_modulus_s_and_poisson_one_third() {
    let mat = ShellMaterial::new(70.0, 0.3, 0.1).unwrap();
    let s = mat.stretching_modulus();
    assert_eq!(s, 7.0);
    let eps = 1e-6;
    let (e_bi, area) =
        weighted_bond_energy(6, 5, s, |[x, y, z]| [(1.0 + eps) * x, (1.0 + eps) * y, z]);
    let (e_uni, _) = weighted_bond_energy(6, 5, s, |[x, y, z]| [(1.0 + eps) * x, y, z]);
    let (w_bi, w_uni) = (e_bi / area, e_uni / area);
    let nu = w_bi / (2.0 * w_uni) - 1.0;
    let young = w_bi * (1.0 - nu) / (eps * eps);
    assert!((nu - 1.0 / 3.0).abs() < 1e-5, "network Poisson ratio {nu}");
    assert!(
        (young / s - 1.0).abs() < 1e-5,
        "network Young modulus {young} vs S = {s}"
    );
    // the same uniaxial test along y (the lattice is isotropic in the linear regime)
    let (e_uni_y, _) = weighted_bond_energy(6, 5, s, |[x, y, z]| [x, (1.0 + eps) * y, z]);
    assert!((e_uni_y / e_uni - 1.0).abs() < 1e-5);
}

/// Network bending energy density of `mesh` (nodes on a cylinder of radius
/// `r`, flat rest) over the continuum `D / (2 R²)`, with legacy `B = d`.
fn bending_ratio(mesh: &TriMesh, r: f64, d: f64) -> f64 {
    let mut legacy = build_legacy(
        &mesh.points,
        &mesh.triangles,
        1.0,
        d,
        &BuildOptions::default(),
    )
    .unwrap();
    for p in &mut legacy.arrays.phi0 {
        *p = 0.0; // flat rest shape: the mesh as given is the bent state
    }
    let model = legacy.to_model().unwrap();
    let hinges = &model.terms()[1];
    assert_eq!(hinges.name(), "dihedral");
    let x = &legacy.coordinates;
    let mut by_edge: HashMap<[usize; 2], f64> = HashMap::new();
    for h in 0..hinges.len() {
        let n = hinges.nodes(h);
        by_edge.insert([n[1].min(n[2]), n[1].max(n[2])], hinges.energy(h, x));
    }
    let (mut e, mut area) = (0.0, 0.0);
    for t in &mesh.triangles {
        let edges: Vec<[usize; 2]> = (0..3)
            .map(|k| [t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3])])
            .collect();
        if edges.iter().all(|k| by_edge.contains_key(k)) {
            e += edges.iter().map(|k| by_edge[k] / 2.0).sum::<f64>();
            let p = t.map(|n| nalgebra::Vector3::from(mesh.points[n]));
            area += 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
        }
    }
    e / area / (d / (2.0 * r * r))
}

/// Generator tube (edges around the circumference) of `n` nodes per ring, R = 1.
fn tube(n: usize) -> TriMesh {
    let a = 2.0 * std::f64::consts::PI / n as f64;
    cylinder(n, 9, 1.0, 8.0 * a * 3f64.sqrt() / 2.0)
}

/// Equilateral sheet (edge 1) rolled about the x axis onto a half tube: edges along the axis.
fn rolled_sheet(ny: usize) -> (TriMesh, f64) {
    let r = ny as f64 * 3f64.sqrt() / 2.0 / std::f64::consts::PI;
    let mesh = rectangle_equilateral(8, ny, 1.0)
        .map_points(|[x, y, _]| [x, r * (y / r).sin(), r * (1.0 - (y / r).cos())]);
    (mesh, r)
}

#[test]
fn cylinder_bending_rigidity_is_b_for_both_lattice_orientations() {
    let mat = ShellMaterial::new(70.0, 0.3, 0.1).unwrap();
    let d = mat.flexural_rigidity();
    assert!((d - 70.0 * 1e-3 / (12.0 * 0.91)).abs() < 1e-15);
    assert_eq!(mat.legacy_parameters(), (7.0, d));
    let around = [
        bending_ratio(&tube(48), 1.0, d),
        bending_ratio(&tube(96), 1.0, d),
    ];
    let (m1, r1) = rolled_sheet(24);
    let (m2, r2) = rolled_sheet(48);
    let along = [bending_ratio(&m1, r1, d), bending_ratio(&m2, r2, d)];
    for (name, [coarse, fine]) in [("edges around", around), ("edges along", along)] {
        let (ec, ef) = (coarse - 1.0, fine - 1.0);
        eprintln!("{name}: relative error coarse {ec:.3e}, fine (a/R halved) {ef:.3e}");
        assert!(ef.abs() < 5e-4, "{name}: ratio off by {ef}");
        // discretisation error O((a/R)²): halving a/R divides it by ~4
        assert!(ef.abs() < 0.35 * ec.abs(), "{name}: {ec} -> {ef}");
    }
}

#[test]
fn material_rejects_bad_values() {
    assert!(ShellMaterial::new(-1.0, 0.3, 0.1).is_err());
    // one material type for the network and the Koiter models: nu in (-1, 0.5],
    // 0.5 being the incompressible limit (finite B = E t^3 / 9)
    assert!(ShellMaterial::new(1.0, 0.5001, 0.1).is_err());
    assert!(ShellMaterial::new(1.0, -1.0, 0.1).is_err());
    let m = ShellMaterial::new(1.0, 0.5, 0.1).unwrap();
    assert!((m.flexural_rigidity() - 1e-3 / 9.0).abs() < 1e-18);
    assert_eq!(m, dsm::shell::Koiter::new(1.0, 0.5, 0.1).unwrap());
    assert!(ShellMaterial::new(1.0, 0.3, 0.0).is_err());
    assert_eq!(
        ShellMaterial::new(f64::NAN, 0.3, 0.1).unwrap_err().status,
        dsm::Status::NonFinite
    );
}

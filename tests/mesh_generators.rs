//! Mesh generators (thesis Fig. 2.5 and mapped shapes) and quality metrics.

use dsm::mesh::*;
use dsm::topology::Topology;
use nalgebra::Vector3;

fn normals(mesh: &TriMesh) -> Vec<Vector3<f64>> {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|n| Vector3::from(mesh.points[n]));
            (b - a).cross(&(c - a))
        })
        .collect()
}

#[test]
fn equilateral_quality_is_perfect() {
    let q = quality(&rectangle_equilateral(8, 6, 1.0));
    assert!((q.min_angle - 60.0).abs() < 1e-9 && (q.max_angle - 60.0).abs() < 1e-9);
    assert!(q.edge_cv < 1e-12);
    assert_eq!(q.valence6_fraction(), 1.0);
    let r = quality(&rectangle_regular(8, 8, 1.0, 1.0));
    assert!((r.min_angle - 45.0).abs() < 1e-9 && (r.max_angle - 90.0).abs() < 1e-9);
}

#[test]
fn irregular_is_deterministic_valid_and_irregular() {
    let a = rectangle_irregular(12, 10, 3.0, 2.5, 0.3, 42);
    assert_eq!(a, rectangle_irregular(12, 10, 3.0, 2.5, 0.3, 42));
    assert_ne!(a, rectangle_irregular(12, 10, 3.0, 2.5, 0.3, 43));
    Topology::new(a.nnode(), &a.triangles).unwrap();
    assert!(normals(&a).iter().all(|n| n.z > 0.0), "inverted triangle");
    let area: f64 = normals(&a).iter().map(|n| 0.5 * n.z).sum();
    assert!(
        (area - 7.5).abs() < 1e-12,
        "outline must stay the rectangle"
    );
    let q = quality(&a);
    // Delaunay after jitter 0.3
    assert!(q.min_angle > 15.0 && q.max_angle < 130.0, "{q:?}"); // measured 19.3°, 122.8°
    assert!(
        q.valence6_fraction() < 0.6,
        "valence spread {:?}",
        q.valence
    );
    assert!(q.edge_cv > 0.1);
}

#[test]
fn circular_spherical_cap() {
    let (r, alpha, rings) = (2.0, 0.6, 8);
    let (cap, boundary) = spherical_cap_circular(rings, r, alpha);
    assert_eq!(cap.nnode(), 1 + 3 * rings * (rings + 1));
    assert_eq!(boundary.len(), 6 * rings);
    // apex at the pole
    let apex = cap.points[0];
    assert!(apex[0].abs() < 1e-15 && apex[1].abs() < 1e-15);
    assert!((apex[2] - r * (1.0 - alpha.cos())).abs() < 1e-12);
    // every node on the sphere centred at (0, 0, -R cos alpha); boundary on a circle in z = 0
    for p in &cap.points {
        let d = (p[0] * p[0] + p[1] * p[1] + (p[2] + r * alpha.cos()).powi(2)).sqrt();
        assert!((d - r).abs() < 1e-12);
    }
    for &b in &boundary {
        let p = cap.points[b];
        assert!(p[2].abs() < 1e-12);
        assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - r * alpha.sin()).abs() < 1e-12);
    }
    // consistently oriented, outward normals, near-equilateral
    let topo = Topology::new(cap.nnode(), &cap.triangles).unwrap();
    assert_eq!(topo.edges.len() - topo.hinges.len(), boundary.len());
    for (t, n) in cap.triangles.iter().zip(normals(&cap)) {
        let c = Vector3::from(cap.points[t[0]]) + Vector3::new(0.0, 0.0, r * alpha.cos());
        assert!(n.dot(&c) > 0.0, "inward triangle {t:?}");
    }
    let q = quality(&cap);
    // measured 46.1° and 86.8° at 8 rings; every interior node has valence 6
    assert!(q.min_angle > 45.0 && q.max_angle < 88.0, "{q:?}");
    assert_eq!(q.valence6_fraction(), 1.0);
}

#[test]
fn annulus_and_wraps() {
    let (mesh, inner, outer) = annulus(1.0, 3.0, 6);
    Topology::new(mesh.nnode(), &mesh.triangles).unwrap();
    assert!(normals(&mesh).iter().all(|n| n.z > 0.0));
    for (ids, rad) in [(&inner, 1.0), (&outer, 3.0)] {
        for &i in ids {
            let p = mesh.points[i];
            assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - rad).abs() < 1e-12);
        }
    }
    let q = quality(&mesh);
    assert!(q.min_angle > 35.0, "{q:?}");
    // isometric cylinder wrap keeps edge lengths of lines along y and arc length along x
    let flat = rectangle_regular(4, 4, 2.0, 2.0);
    let cyl = wrap_cylinder(flat.clone(), 3.0);
    for p in &cyl.points {
        assert!((p[0] * p[0] + (p[2] - 3.0).powi(2)).sqrt() - 3.0 < 1e-12);
    }
    let sph = wrap_sphere(flat, 3.0);
    for p in &sph.points {
        assert!(((p[0] * p[0] + p[1] * p[1] + (p[2] - 3.0).powi(2)).sqrt() - 3.0).abs() < 1e-12);
    }
}

//! The figures of `dsm::mesh::quality` that `dsm info` prints: side lengths,
//! areas, shape quality, edge counts, Euler characteristic, finiteness.
//!
//! Oracles: hand geometry (an equilateral triangle of side a has area
//! √3 a²/4 and q = 1; a right isosceles one has sides 1, 1, √2, area 1/2,
//! q = √3/2, smallest angle 45°), and topology (a closed tetrahedron surface
//! has χ = 2 and no boundary; a square split in two has 5 edges, 4 of them on
//! the boundary; three triangles on one edge make it non-manifold).

use dsm::mesh::{quality, rectangle_equilateral, TriMesh};

fn mesh(points: &[[f64; 3]], triangles: &[[usize; 3]]) -> TriMesh {
    TriMesh {
        points: points.to_vec(),
        triangles: triangles.to_vec(),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn equilateral_triangle() {
    let a = 2.0;
    let h = a * 3f64.sqrt() / 2.0;
    let q = quality(&mesh(
        &[[0.0, 0.0, 0.0], [a, 0.0, 0.0], [a / 2.0, h, 0.0]],
        &[[0, 1, 2]],
    ));
    assert!(close(q.mean_side, a));
    assert!(close(q.min_area, 3f64.sqrt() * a * a / 4.0));
    assert!(close(q.total_area, q.max_area));
    assert!(close(q.worst_shape, 1.0) && close(q.mean_shape, 1.0));
    assert_eq!(q.near_equilateral, 1);
    assert!(close(q.min_angle, 60.0));
    assert_eq!((q.edges, q.boundary_edges, q.interior_edges()), (3, 3, 0));
    assert_eq!((q.used_nodes, q.euler_characteristic(1)), (3, 1));
    assert!(q.is_finite());
}

/// The unit square split along a diagonal: the diagonal is one edge but a
/// side of both triangles, so the mean side counts it twice.
#[test]
fn split_square_counts_sides_per_triangle() {
    let q = quality(&mesh(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [5.0, 5.0, 5.0], // not used by any triangle
        ],
        &[[0, 1, 2], [0, 2, 3]],
    ));
    let d = 2f64.sqrt();
    assert!(close(q.mean_side, (2.0 + d) / 3.0));
    assert!(close(q.min_edge, 1.0) && close(q.max_edge, d));
    assert!(close(q.min_area, 0.5) && close(q.max_area, 0.5) && close(q.total_area, 1.0));
    assert!(close(q.worst_shape, 3f64.sqrt() / 2.0) && close(q.mean_shape, 3f64.sqrt() / 2.0));
    assert_eq!(q.near_equilateral, 0, "q = 0.866 is not > 0.9");
    assert!(close(q.min_angle, 45.0));
    assert_eq!(
        (
            q.edges,
            q.boundary_edges,
            q.interior_edges(),
            q.nonmanifold_edges
        ),
        (5, 4, 1, 0)
    );
    assert_eq!(q.used_nodes, 4);
    assert_eq!(q.euler_characteristic(2), 1);
}

#[test]
fn closed_tetrahedron_and_a_non_manifold_fan() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let tet = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
    let q = quality(&mesh(&p, &tet));
    assert_eq!(
        (q.edges, q.boundary_edges, q.euler_characteristic(4)),
        (6, 0, 2)
    );
    // three triangles on edge 0-1
    let fan = quality(&mesh(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
        ],
        &[[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    ));
    assert_eq!(
        (fan.edges, fan.nonmanifold_edges, fan.boundary_edges),
        (7, 1, 6)
    );
    assert_eq!(fan.interior_edges(), 0);
}

/// A degenerate (collinear) triangle has area 0 and shape 0; an equilateral
/// lattice has every triangle near-equilateral.
#[test]
fn degenerate_and_lattice_shapes() {
    let q = quality(&mesh(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        &[[0, 1, 2]],
    ));
    assert_eq!((q.min_area, q.worst_shape, q.min_angle), (0.0, 0.0, 0.0));
    let lattice = rectangle_equilateral(6, 4, 1.0);
    let q = quality(&lattice);
    assert_eq!(q.near_equilateral, lattice.triangles.len());
    assert!(close(q.mean_side, 1.0));
}

/// Coordinates of 1e308 overflow lengths and areas: not finite. No
/// triangles: the minima are 0, not infinite.
#[test]
fn overflow_is_not_finite_and_empty_is_zero() {
    let q = quality(&mesh(
        &[[0.0, 0.0, 0.0], [1e308, 0.0, 0.0], [0.0, 1e308, 0.0]],
        &[[0, 1, 2]],
    ));
    assert!(!q.is_finite());
    let q = quality(&mesh(&[[0.0, 0.0, 0.0]], &[]));
    assert_eq!(
        (q.min_angle, q.min_area, q.mean_side, q.mean_shape),
        (0.0, 0.0, 0.0, 0.0)
    );
    assert_eq!((q.edges, q.used_nodes), (0, 0));
}

//! Triangle meshes and simple generators (flat sheets, cylinders, spherical caps).
//!
//! Node ids are 0-based; triangles are counter-clockwise seen from the side
//! their normal `(p1 - p0) x (p2 - p0)` points to. Lengths are in the caller's units.

use std::f64::consts::PI;

/// A triangle mesh: node positions and 0-based triangles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Node positions.
    pub points: Vec<[f64; 3]>,
    /// Triangles as 0-based node triples, consistently oriented.
    pub triangles: Vec<[usize; 3]>,
}

impl TriMesh {
    /// Number of nodes.
    pub fn nnode(&self) -> usize {
        self.points.len()
    }
    /// Coordinates as one node-major vector `x[3 i + d]` (length `3 nnode`).
    pub fn coordinates(&self) -> Vec<f64> {
        self.points.iter().flat_map(|p| p.iter().copied()).collect()
    }
    /// Replaces every point by `f(point)`.
    pub fn map_points(mut self, f: impl Fn([f64; 3]) -> [f64; 3]) -> Self {
        for p in &mut self.points {
            *p = f(*p);
        }
        self
    }
}

/// A flat `lx x ly` rectangle in the `z = 0` plane split into `nx x ny` squares,
/// each cut into two right triangles ("regular" mesh, thesis Fig. 2.5b).
pub fn rectangle_regular(nx: usize, ny: usize, lx: f64, ly: f64) -> TriMesh {
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut points = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            points.push([lx * i as f64 / nx as f64, ly * j as f64 / ny as f64, 0.0]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    TriMesh { points, triangles }
}

/// A flat sheet of near-equilateral triangles with edge `a`: `nx` triangles'
/// bases along x and `ny` rows along y, alternate rows shifted by `a/2`
/// ("equilateral" mesh, thesis Fig. 2.5a).
pub fn rectangle_equilateral(nx: usize, ny: usize, a: f64) -> TriMesh {
    let h = a * 3f64.sqrt() / 2.0;
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut points = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        let shift = if j % 2 == 1 { 0.5 * a } else { 0.0 };
        for i in 0..=nx {
            points.push([a * i as f64 + shift, h * j as f64, 0.0]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a0, a1, b0, b1) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
            if j % 2 == 0 {
                triangles.push([a0, a1, b0]);
                triangles.push([a1, b1, b0]);
            } else {
                triangles.push([a0, a1, b1]);
                triangles.push([a0, b1, b0]);
            }
        }
    }
    TriMesh { points, triangles }
}

/// An open tube of radius `radius` and length `length` along z, periodic around
/// its circumference: `n_around` nodes per ring, `n_along` rings, rings
/// staggered by half a spacing so triangles are near-equilateral when
/// `length / (n_along - 1) ≈ (sqrt(3)/2) 2 pi radius / n_around`.
pub fn cylinder(n_around: usize, n_along: usize, radius: f64, length: f64) -> TriMesh {
    assert!(
        n_around >= 3 && n_along >= 2,
        "cylinder needs n_around >= 3, n_along >= 2"
    );
    let id = |i: usize, j: usize| j * n_around + (i % n_around);
    let mut points = Vec::with_capacity(n_around * n_along);
    for j in 0..n_along {
        let shift = if j % 2 == 1 { 0.5 } else { 0.0 };
        for i in 0..n_around {
            let t = 2.0 * PI * (i as f64 + shift) / n_around as f64;
            let z = length * j as f64 / (n_along - 1) as f64;
            points.push([radius * t.cos(), radius * t.sin(), z]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * n_around * (n_along - 1));
    for j in 0..n_along - 1 {
        for i in 0..n_around {
            let (a0, a1, b0, b1) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
            if j % 2 == 0 {
                triangles.push([a0, a1, b0]);
                triangles.push([a1, b1, b0]);
            } else {
                triangles.push([a0, a1, b1]);
                triangles.push([a0, b1, b0]);
            }
        }
    }
    TriMesh { points, triangles }
}

/// A spherical cap of sphere radius `radius` and half-opening angle `alpha`
/// (radians), apex on the +z axis at height `radius (1 - cos alpha)` above the
/// base plane `z = 0`. Built from a hexagonal patch of the triangular lattice
/// with `rings` rings around the apex, mapped radially (polar angle
/// proportional to distance from the apex, so the six lattice corners reach
/// `alpha`; the outline is a curved hexagon, not a circle): near-equilateral
/// triangles.
pub fn spherical_cap(rings: usize, radius: f64, alpha: f64) -> TriMesh {
    let flat = hexagon(rings);
    let n = rings as f64;
    flat.map_points(|[x, y, _]| {
        let rho = (x * x + y * y).sqrt();
        let theta = alpha * rho / n;
        let (st, ct) = theta.sin_cos();
        let (cp, sp) = if rho > 0.0 {
            (x / rho, y / rho)
        } else {
            (1.0, 0.0)
        };
        [
            radius * st * cp,
            radius * st * sp,
            radius * (ct - alpha.cos()),
        ]
    })
}

/// A hexagonal patch of the unit triangular lattice with `rings` rings around
/// the origin (`3 rings (rings + 1) + 1` nodes), in the z = 0 plane.
pub fn hexagon(rings: usize) -> TriMesh {
    let r = rings as i64;
    let mut index = std::collections::HashMap::new();
    let mut points = Vec::new();
    // axial coordinates (q, s) with |q|, |s|, |q + s| <= r
    for s in -r..=r {
        for q in -r..=r {
            if (q + s).abs() <= r {
                index.insert((q, s), points.len());
                let x = q as f64 + 0.5 * s as f64;
                let y = s as f64 * 3f64.sqrt() / 2.0;
                points.push([x, y, 0.0]);
            }
        }
    }
    let mut triangles = Vec::new();
    for (&(q, s), &a) in index.iter() {
        if let (Some(&b), Some(&c)) = (index.get(&(q + 1, s)), index.get(&(q, s + 1))) {
            triangles.push([a, b, c]);
        }
        if let (Some(&b), Some(&c)) = (index.get(&(q + 1, s)), index.get(&(q + 1, s - 1))) {
            triangles.push([a, c, b]);
        }
    }
    triangles.sort_unstable();
    TriMesh { points, triangles }
}

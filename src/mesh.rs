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

/// A tiny seeded xorshift64* generator (deterministic meshes without a `rand` dependency).
#[derive(Clone, Debug)]
pub struct XorShift(u64);

impl XorShift {
    /// A generator from `seed` (any value; 0 is remapped).
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// A generator whose internal state is `state` as given (not mixed as by
    /// [`XorShift::new`]; 0, which xorshift never leaves, becomes 1): for
    /// sequences that must match a generator seeded that way.
    pub fn from_state(state: u64) -> Self {
        Self(if state == 0 { 1 } else { state })
    }
    /// Uniform in `[-1, 1)`: `2 · next_f64() − 1`, exactly.
    pub fn next_signed(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }
    /// Uniform in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (v >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// An unstructured flat `lx x ly` rectangle ("irregular" mesh, thesis Fig. 2.5c):
/// an `nx x ny` lattice whose nodes are jittered by up to `jitter` (fraction of
/// the spacing, clamped to `[0, 0.35]` so no triangle inverts; boundary nodes
/// move only along their edge, corners not at all), each cell cut along its
/// shorter diagonal, then made Delaunay by Lawson edge flips
/// ([`delaunay_flip`]), so angles stay reasonable while valences vary (4–8).
/// Deterministic for a given `seed`. Node ids and orientation
/// as [`rectangle_regular`].
pub fn rectangle_irregular(
    nx: usize,
    ny: usize,
    lx: f64,
    ly: f64,
    jitter: f64,
    seed: u64,
) -> TriMesh {
    let jitter = jitter.clamp(0.0, 0.35);
    let mut rng = XorShift::new(seed);
    let (dx, dy) = (lx / nx as f64, ly / ny as f64);
    let mut mesh = rectangle_regular(nx, ny, lx, ly);
    for j in 0..=ny {
        for i in 0..=nx {
            let (u, v) = (2.0 * rng.next_f64() - 1.0, 2.0 * rng.next_f64() - 1.0);
            let p = &mut mesh.points[j * (nx + 1) + i];
            if i > 0 && i < nx {
                p[0] += jitter * dx * u;
            }
            if j > 0 && j < ny {
                p[1] += jitter * dy * v;
            }
        }
    }
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    mesh.triangles.clear();
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            let d2 = |p: usize, q: usize| {
                let (u, v) = (mesh.points[p], mesh.points[q]);
                (u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2)
            };
            if d2(a, c) <= d2(b, d) {
                mesh.triangles.push([a, b, c]);
                mesh.triangles.push([a, c, d]);
            } else {
                mesh.triangles.push([a, b, d]);
                mesh.triangles.push([b, c, d]);
            }
        }
    }
    delaunay_flip(&mut mesh);
    mesh
}

/// Lawson flips: makes a flat (z = 0), consistently CCW-oriented manifold
/// triangulation Delaunay by flipping every interior edge whose opposite vertex
/// lies inside the neighbouring circumcircle, until none does (at most 1000
/// passes). Keeps nodes, the outline and the orientation. Returns the number of flips.
pub fn delaunay_flip(mesh: &mut TriMesh) -> usize {
    use std::collections::HashMap;
    let p = |m: &TriMesh, i: usize| (m.points[i][0], m.points[i][1]);
    // > 0 when d is strictly inside the circumcircle of CCW (a, b, c)
    let incircle = |a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)| {
        let (ax, ay, bx, by, cx, cy) = (
            a.0 - d.0,
            a.1 - d.1,
            b.0 - d.0,
            b.1 - d.1,
            c.0 - d.0,
            c.1 - d.1,
        );
        (ax * ax + ay * ay) * (bx * cy - cx * by) - (bx * bx + by * by) * (ax * cy - cx * ay)
            + (cx * cx + cy * cy) * (ax * by - bx * ay)
    };
    let orient = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| {
        (b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1)
    };
    let mut flips = 0;
    for _ in 0..1000 {
        let mut owner: HashMap<(usize, usize), usize> = HashMap::new();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                owner.insert((tri[k], tri[(k + 1) % 3]), t);
            }
        }
        let mut touched = vec![false; mesh.triangles.len()];
        let mut changed = 0;
        for t1 in 0..mesh.triangles.len() {
            for k in 0..3 {
                if touched[t1] {
                    break;
                }
                let tri = mesh.triangles[t1];
                let (i, j, w1) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
                let Some(&t2) = owner.get(&(j, i)) else {
                    continue;
                };
                if touched[t2] {
                    continue;
                }
                let w2 = *mesh.triangles[t2]
                    .iter()
                    .find(|&&n| n != i && n != j)
                    .unwrap();
                let (pi, pj, pw1, pw2) = (p(mesh, i), p(mesh, j), p(mesh, w1), p(mesh, w2));
                let scale = (pi.0 - pj.0).powi(2) + (pi.1 - pj.1).powi(2);
                if incircle(pi, pj, pw1, pw2) > 1e-12 * scale * scale
                    && orient(pi, pw2, pw1) > 0.0
                    && orient(pw2, pj, pw1) > 0.0
                {
                    mesh.triangles[t1] = [i, w2, w1];
                    mesh.triangles[t2] = [w2, j, w1];
                    touched[t1] = true;
                    touched[t2] = true;
                    changed += 1;
                }
            }
        }
        flips += changed;
        if changed == 0 {
            break;
        }
    }
    flips
}

/// Bends a flat mesh in the `z = 0` plane isometrically onto a cylinder of
/// radius `radius` whose axis is parallel to y: `(x, y) -> (R sin(x/R), y, R (1 - cos(x/R)))`.
pub fn wrap_cylinder(mesh: TriMesh, radius: f64) -> TriMesh {
    mesh.map_points(|[x, y, _]| {
        let t = x / radius;
        [radius * t.sin(), y, radius * (1.0 - t.cos())]
    })
}

/// Maps a flat mesh around the origin onto a sphere of radius `radius`
/// touching the plane at the origin (azimuthal equidistant map: distances from
/// the origin are kept, the sphere's centre is at `(0, 0, radius)`).
pub fn wrap_sphere(mesh: TriMesh, radius: f64) -> TriMesh {
    mesh.map_points(|[x, y, _]| {
        let rho = (x * x + y * y).sqrt();
        let t = rho / radius;
        let (c, s) = if rho > 0.0 {
            (x / rho, y / rho)
        } else {
            (1.0, 0.0)
        };
        [
            radius * t.sin() * c,
            radius * t.sin() * s,
            radius * (1.0 - t.cos()),
        ]
    })
}

/// Concentric rings joined by near-equilateral triangles: ring `k` has radius
/// `radii[k]` and `counts[k]` nodes at angles `2 pi (i + shift_k) / counts[k]`
/// (`shift_k = 1/2` on odd rings). Returns the points `(r, phi)` in polar form
/// and triangles CCW in the `(r cos phi, r sin phi)` plane.
fn ring_mesh(radii: &[f64], counts: &[usize]) -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
    let shifts: Vec<f64> = (0..radii.len())
        .map(|k| if k % 2 == 1 { 0.5 } else { 0.0 })
        .collect();
    ring_mesh_shifted(radii, counts, &shifts)
}

/// [`ring_mesh`] with ring `k`'s node `i` at azimuth `2π (i + shifts[k]) / counts[k]`.
fn ring_mesh_shifted(
    radii: &[f64],
    counts: &[usize],
    shifts: &[f64],
) -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
    let mut polar = Vec::new();
    let mut start = Vec::new();
    for (k, (&r, &m)) in radii.iter().zip(counts).enumerate() {
        start.push(polar.len());
        let shift = shifts[k];
        for i in 0..m {
            polar.push([r, 2.0 * PI * (i as f64 + shift) / m as f64]);
        }
    }
    let mut tris = Vec::new();
    for k in 0..radii.len() - 1 {
        let (mi, mo) = (counts[k], counts[k + 1]);
        let (si, so) = (start[k], start[k + 1]);
        if mi == 1 {
            for j in 0..mo {
                tris.push([si, so + j, so + (j + 1) % mo]);
            }
            continue;
        }
        // zipper: advance along whichever ring has the smaller next angle
        let ang = |s: usize, m: usize, i: usize| polar[s + i % m][1] + 2.0 * PI * (i / m) as f64;
        let (mut i, mut j) = (0usize, 0usize);
        while i < mi || j < mo {
            let advance_inner = j >= mo || (i < mi && ang(si, mi, i + 1) <= ang(so, mo, j + 1));
            if advance_inner {
                tris.push([si + i % mi, so + j % mo, si + (i + 1) % mi]);
                i += 1;
            } else {
                tris.push([si + i % mi, so + j % mo, so + (j + 1) % mo]);
                j += 1;
            }
        }
    }
    (polar, tris)
}

/// A spherical cap with a **circular** outline: sphere radius `radius`,
/// half-opening angle `alpha` (radians, `0 < alpha <= pi/2` recommended) and
/// `rings` rings of nodes around the apex. It is the hexagonal lattice patch of
/// [`hexagon`] (every interior node has valence 6) with hexagon ring `k`
/// mapped to the circle of polar angle `alpha k / rings`, arc length along the
/// hexagon's perimeter mapped to azimuth: near-equilateral triangles.
/// Node 0 is the apex at `(0, 0, radius (1 - cos alpha))` on the +z axis;
/// nodes are ordered by ring, then azimuth; the base circle lies in `z = 0`;
/// triangles are CCW seen from outside the sphere. Returns the mesh and the
/// 0-based ids of the boundary (outermost ring) nodes, in azimuthal order.
pub fn spherical_cap_circular(rings: usize, radius: f64, alpha: f64) -> (TriMesh, Vec<usize>) {
    let rings = rings.max(1);
    let hex = hexagon(rings);
    // (ring, azimuth) of each lattice node
    let polar: Vec<(usize, f64)> = hex
        .points
        .iter()
        .map(|&[x, y, _]| {
            let ang = y.atan2(x).rem_euclid(2.0 * PI);
            let kf = (x * x + y * y).sqrt();
            if kf < 1e-9 {
                return (0, 0.0);
            }
            // hex distance from the axial coordinates
            let s = (y * 2.0 / 3f64.sqrt()).round();
            let q = (x - 0.5 * s).round();
            let k = q.abs().max(s.abs()).max((q + s).abs()) as usize;
            let j = ((ang / (PI / 3.0)).floor() as usize).min(5);
            let corner = |j: usize| {
                let t = PI / 3.0 * j as f64;
                [k as f64 * t.cos(), k as f64 * t.sin()]
            };
            let (c0, c1) = (corner(j), corner(j + 1));
            let f = ((x - c0[0]).hypot(y - c0[1]) / (c1[0] - c0[0]).hypot(c1[1] - c0[1]))
                .clamp(0.0, 1.0);
            (k, PI / 3.0 * (j as f64 + f))
        })
        .collect();
    let mut order: Vec<usize> = (0..hex.nnode()).collect();
    order.sort_by(|&a, &b| {
        polar[a].0.cmp(&polar[b].0).then(
            polar[a]
                .1
                .partial_cmp(&polar[b].1)
                .unwrap_or(std::cmp::Ordering::Equal),
        )
    });
    let mut new_id = vec![0usize; hex.nnode()];
    for (n, &o) in order.iter().enumerate() {
        new_id[o] = n;
    }
    let points = order
        .iter()
        .map(|&o| {
            let (k, phi) = polar[o];
            let t = alpha * k as f64 / rings as f64;
            let (st, ct) = t.sin_cos();
            [
                radius * st * phi.cos(),
                radius * st * phi.sin(),
                radius * (ct - alpha.cos()),
            ]
        })
        .collect();
    let triangles = hex.triangles.iter().map(|t| t.map(|n| new_id[n])).collect();
    let nb = 6 * rings;
    let n = hex.nnode();
    (TriMesh { points, triangles }, (n - nb..n).collect())
}

/// A flat annulus in `z = 0` with inner radius `r_inner`, outer radius
/// `r_outer` and `n_radial` element layers; each ring gets about
/// `2 pi r / h` nodes (`h = (r_outer - r_inner) / n_radial`), so triangles are
/// near-equilateral. Returns the mesh and the inner and outer boundary node ids.
pub fn annulus(r_inner: f64, r_outer: f64, n_radial: usize) -> (TriMesh, Vec<usize>, Vec<usize>) {
    let n_radial = n_radial.max(1);
    let h = (r_outer - r_inner) / n_radial as f64;
    let radii: Vec<f64> = (0..=n_radial).map(|k| r_inner + h * k as f64).collect();
    let counts: Vec<usize> = radii
        .iter()
        .map(|r| ((2.0 * PI * r / h).round() as usize).max(3))
        .collect();
    let (polar, triangles) = ring_mesh(&radii, &counts);
    let points = polar
        .iter()
        .map(|&[r, p]| [r * p.cos(), r * p.sin(), 0.0])
        .collect();
    let inner = (0..counts[0]).collect();
    let outer = (polar.len() - counts[n_radial]..polar.len()).collect();
    (TriMesh { points, triangles }, inner, outer)
}

/// Quality of a triangle mesh: angles (degrees), edge lengths, areas, shape
/// quality, node valence and edge counts. Lengths and areas in the mesh's units.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshQuality {
    /// Smallest interior angle of any triangle (degrees; 0 without triangles).
    pub min_angle: f64,
    /// Largest interior angle of any triangle (degrees).
    pub max_angle: f64,
    /// Shortest edge length.
    pub min_edge: f64,
    /// Longest edge length.
    pub max_edge: f64,
    /// Standard deviation of edge lengths divided by their mean.
    pub edge_cv: f64,
    /// Mean side length over the triangles' three sides each (an interior
    /// edge counts twice, once per triangle; 0 without triangles).
    pub mean_side: f64,
    /// Root-mean-square deviation of all angles from 60° (degrees).
    pub angle_rms_dev: f64,
    /// Smallest triangle area (0 without triangles).
    pub min_area: f64,
    /// Largest triangle area.
    pub max_area: f64,
    /// Sum of the triangle areas.
    pub total_area: f64,
    /// Smallest shape quality `q = 4 √3 area / (sum of squared sides)` of any
    /// triangle (1 = equilateral, 0 = degenerate; 1 without triangles).
    pub worst_shape: f64,
    /// Mean shape quality `q` over the triangles (0 without triangles).
    pub mean_shape: f64,
    /// Triangles with shape quality `q > 0.9`.
    pub near_equilateral: usize,
    /// `valence[k]` = number of interior nodes with `k` neighbours (boundary nodes excluded).
    pub valence: Vec<usize>,
    /// Distinct edges.
    pub edges: usize,
    /// Edges of exactly one triangle.
    pub boundary_edges: usize,
    /// Edges shared by more than two triangles.
    pub nonmanifold_edges: usize,
    /// Nodes used by at least one triangle.
    pub used_nodes: usize,
}

impl MeshQuality {
    /// Fraction of interior nodes with valence 6 (1 for an equilateral lattice).
    pub fn valence6_fraction(&self) -> f64 {
        let total: usize = self.valence.iter().sum();
        if total == 0 {
            0.0
        } else {
            self.valence.get(6).copied().unwrap_or(0) as f64 / total as f64
        }
    }

    /// Edges of exactly two triangles (the dihedrals of a hinge model).
    pub fn interior_edges(&self) -> usize {
        self.edges - self.boundary_edges - self.nonmanifold_edges
    }

    /// Euler characteristic `V − E + F` over the [`used_nodes`](Self::used_nodes)
    /// (`F` = `triangles`, the mesh's triangle count).
    pub fn euler_characteristic(&self, triangles: usize) -> i64 {
        self.used_nodes as i64 - self.edges as i64 + triangles as i64
    }

    /// True when every length, area, angle and shape figure is finite (false
    /// when the coordinates are too large to measure in double precision).
    pub fn is_finite(&self) -> bool {
        [
            self.min_angle,
            self.max_angle,
            self.min_edge,
            self.max_edge,
            self.mean_side,
            self.min_area,
            self.max_area,
            self.total_area,
            self.worst_shape,
            self.mean_shape,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// Computes [`MeshQuality`] of `mesh` (in its current coordinates).
pub fn quality(mesh: &TriMesh) -> MeshQuality {
    use std::collections::{BTreeSet, HashMap};
    let p = |i: usize| nalgebra::Vector3::from(mesh.points[i]);
    let (mut amin, mut amax, mut dev2, mut na) = (f64::INFINITY, 0.0f64, 0.0, 0usize);
    let mut edge_count: HashMap<(usize, usize), usize> = HashMap::new();
    let mut side_sum = 0.0;
    let (mut area_min, mut area_max, mut area_total) = (f64::INFINITY, 0.0f64, 0.0);
    let (mut worst, mut shape_sum, mut near_equilateral) = (1.0f64, 0.0, 0usize);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let (u, v) = (p(b) - p(a), p(c) - p(a));
            let ang = u.angle(&v).to_degrees();
            amin = amin.min(ang);
            amax = amax.max(ang);
            dev2 += (ang - 60.0).powi(2);
            na += 1;
            *edge_count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
        let q = t.map(p);
        let e = [q[1] - q[0], q[2] - q[1], q[0] - q[2]];
        let sides = e.map(|v| v.norm());
        let area = 0.5 * e[0].cross(&e[2]).norm();
        sides.iter().for_each(|l| side_sum += l);
        area_min = area_min.min(area);
        area_max = area_max.max(area);
        area_total += area;
        let sq: f64 = sides.iter().map(|l| l * l).sum();
        let shape = if sq > 0.0 {
            4.0 * 3f64.sqrt() * area / sq
        } else {
            0.0
        };
        worst = worst.min(shape);
        shape_sum += shape;
        if shape > 0.9 {
            near_equilateral += 1;
        }
    }
    let lengths: Vec<f64> = edge_count
        .keys()
        .map(|&(a, b)| (p(a) - p(b)).norm())
        .collect();
    let n = lengths.len().max(1) as f64;
    let mean = lengths.iter().sum::<f64>() / n;
    let var = lengths.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n;
    let mut boundary = BTreeSet::new();
    let mut nbrs: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); mesh.nnode()];
    for (&(a, b), &c) in &edge_count {
        nbrs[a].insert(b);
        nbrs[b].insert(a);
        if c == 1 {
            boundary.insert(a);
            boundary.insert(b);
        }
    }
    let mut valence = vec![0usize; 1];
    for (i, s) in nbrs.iter().enumerate() {
        if boundary.contains(&i) || s.is_empty() {
            continue;
        }
        if valence.len() <= s.len() {
            valence.resize(s.len() + 1, 0);
        }
        valence[s.len()] += 1;
    }
    let nt = mesh.triangles.len();
    MeshQuality {
        min_angle: if na > 0 { amin } else { 0.0 },
        max_angle: amax,
        min_edge: lengths.iter().copied().fold(f64::INFINITY, f64::min),
        max_edge: lengths.iter().copied().fold(0.0, f64::max),
        edge_cv: if mean > 0.0 { var.sqrt() / mean } else { 0.0 },
        mean_side: if nt > 0 {
            side_sum / (3.0 * nt as f64)
        } else {
            0.0
        },
        angle_rms_dev: if na > 0 {
            (dev2 / na as f64).sqrt()
        } else {
            0.0
        },
        min_area: if nt > 0 { area_min } else { 0.0 },
        max_area: area_max,
        total_area: area_total,
        worst_shape: worst,
        mean_shape: if nt > 0 { shape_sum / nt as f64 } else { 0.0 },
        near_equilateral,
        valence,
        edges: edge_count.len(),
        boundary_edges: edge_count.values().filter(|&&c| c == 1).count(),
        nonmanifold_edges: edge_count.values().filter(|&&c| c > 2).count(),
        used_nodes: nbrs.iter().filter(|s| !s.is_empty()).count(),
    }
}

/// Size function and outline of a graded flat annulus ([`annulus_graded`]).
///
/// The target element size is `h(r) = h_inner` for `r <= r_fine` and
/// `h(r) = min(h_inner + growth (r − r_fine), h_max)` beyond: uniform in the
/// zone that must resolve wrinkles (`r_fine` ≳ the wrinkle extent `L`),
/// then growing linearly (each element about `growth` times its distance from
/// the fine zone larger), capped at `h_max`. Lengths in the caller's units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradedAnnulus {
    /// Inner radius (> 0).
    pub r_inner: f64,
    /// Outer radius (> `r_inner`).
    pub r_outer: f64,
    /// Element size in the fine zone (> 0).
    pub h_inner: f64,
    /// Outer radius of the fine zone (clamped to `[r_inner, r_outer]`).
    pub r_fine: f64,
    /// Size growth per unit radius beyond `r_fine` (≥ 0; 0 = uniform).
    pub growth: f64,
    /// Largest element size (≥ `h_inner`).
    pub h_max: f64,
}

impl GradedAnnulus {
    /// Target element size at radius `r`.
    pub fn size_at(&self, r: f64) -> f64 {
        let excess = (r - self.r_fine).max(0.0);
        (self.h_inner + self.growth * excess).min(self.h_max.max(self.h_inner))
    }

    /// Ring radii from `r_inner` to `r_outer`: spacing `(√3/2) h(r)` (the height
    /// of an equilateral triangle), the spacings beyond the fine zone scaled so
    /// that the last ring lies exactly on `r_outer`.
    pub fn ring_radii(&self) -> Vec<f64> {
        let mut radii = vec![self.r_inner];
        let step = |r: f64| 0.5 * 3f64.sqrt() * self.size_at(r);
        loop {
            let r = *radii.last().unwrap_or(&self.r_inner);
            let dr = step(r);
            if r + 0.5 * dr >= self.r_outer {
                break;
            }
            radii.push(r + dr);
        }
        if radii.len() == 1 {
            radii.push(self.r_outer);
            return radii;
        }
        // scale the gaps beyond the last ring inside the fine zone (or all of them)
        let pivot = radii
            .iter()
            .rposition(|&r| r <= self.r_fine)
            .filter(|&k| k + 1 < radii.len())
            .unwrap_or(0);
        let (r0, rl) = (radii[pivot], *radii.last().unwrap_or(&self.r_outer));
        let s = (self.r_outer - r0) / (rl - r0);
        for r in radii.iter_mut().skip(pivot + 1) {
            *r = r0 + (*r - r0) * s;
        }
        let n = radii.len();
        radii[n - 1] = self.r_outer;
        radii
    }
}

/// One ring of nodes of a ring-structured mesh ([`annulus_graded`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ring {
    /// Radius of the ring.
    pub radius: f64,
    /// 0-based id of its first node; its nodes are `start..start + count`.
    pub start: usize,
    /// Number of nodes, equally spaced in azimuth.
    pub count: usize,
    /// Azimuth of node `start + i` is `2π (i + shift) / count` (radians; `shift` is 0 or ½).
    pub shift: f64,
}

impl Ring {
    /// The ring's node ids.
    pub fn nodes(&self) -> std::ops::Range<usize> {
        self.start..self.start + self.count
    }
    /// Azimuth (radians) of the ring's `i`-th node.
    pub fn azimuth(&self, i: usize) -> f64 {
        2.0 * PI * (i as f64 + self.shift) / self.count as f64
    }
}

/// A flat graded annulus in `z = 0` (see [`GradedAnnulus`] for the size
/// function): rings of nodes at [`GradedAnnulus::ring_radii`], each with
/// `round(2π r / h(r))` equally spaced nodes (at least 4), consecutive rings
/// zipped into near-equilateral triangles (CCW seen from +z). Nodes are
/// ordered by ring, then azimuth; ring 0 is the inner boundary and the last
/// ring the outer one. Ring shifts alternate between ½ and 0 so that the
/// outer ring has shift 0, and its count is a multiple of 4: it has nodes at
/// azimuths 0, π/2, π and 3π/2 (for constraints that respect the axisymmetry).
/// Fails on a non-positive or non-finite size, or `r_outer <= r_inner`.
pub fn annulus_graded(spec: &GradedAnnulus) -> crate::error::Result<(TriMesh, Vec<Ring>)> {
    let s = spec;
    let finite = [s.r_inner, s.r_outer, s.h_inner, s.r_fine, s.growth, s.h_max]
        .iter()
        .all(|v| v.is_finite());
    if !(finite && s.r_inner > 0.0 && s.r_outer > s.r_inner && s.h_inner > 0.0 && s.growth >= 0.0) {
        return Err(crate::error::DsmError::invalid(format!(
            "graded annulus needs 0 < r_inner < r_outer, h_inner > 0, growth >= 0, all finite (got {s:?})"
        )));
    }
    let radii = s.ring_radii();
    let last = radii.len() - 1;
    let counts: Vec<usize> = radii
        .iter()
        .enumerate()
        .map(|(k, &r)| {
            let n = (2.0 * PI * r / s.size_at(r)).round().max(4.0) as usize;
            if k == last {
                4 * n.div_ceil(4)
            } else {
                n
            }
        })
        .collect();
    let shifts: Vec<f64> = (0..radii.len())
        .map(|k| if (last - k) % 2 == 1 { 0.5 } else { 0.0 })
        .collect();
    let (polar, triangles) = ring_mesh_shifted(&radii, &counts, &shifts);
    let points = polar
        .iter()
        .map(|&[r, p]| [r * p.cos(), r * p.sin(), 0.0])
        .collect();
    let mut rings = Vec::with_capacity(radii.len());
    let mut start = 0;
    for k in 0..radii.len() {
        rings.push(Ring {
            radius: radii[k],
            start,
            count: counts[k],
            shift: shifts[k],
        });
        start += counts[k];
    }
    Ok((TriMesh { points, triangles }, rings))
}

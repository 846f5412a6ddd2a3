//! Dimple labels and a symmetry-aware shape distance on the cylinder lattice.
//!
//! The lattice is [`crate::mesh::cylinder`]'s: node `(i, j)` (i = 0..n_around
//! around, j = 0..n_along along) has id `j n_around + i`, azimuth
//! `2π (i + s_j) / n_around` with stagger `s_j = 0` for even j and `1/2` for
//! odd j, and height `j L / (n_along − 1)`.
//!
//! **Labels** ([`label`]): a dimple is a connected set (through the mesh's
//! edges) of nodes whose inward radial displacement `−w` exceeds
//! `max(rel · max(−w), abs)`; dimples are grouped into rows by single
//! linkage of their (depth-weighted) centre heights, with a gap of half the
//! median axial extent of the dimples. A state with no dimple is `"0"`; `r`
//! rows of `n` dimples each are `"rxn"` (`"1x9"`, `"2x6"`); unequal rows list
//! their counts from the bottom (`"4+5"`).
//!
//! **Symmetry** ([`Lattice::image`]): the lattice maps onto itself under a
//! rotation by `k` node spacings, the reflection θ → −θ and (for an odd
//! number of rings, which the scene guarantees) the mirror z → L − z; these
//! generate the symmetry group of the clamped cylinder on this mesh
//! (`4 n_around` elements). [`shape_distance`] is the RMS difference of two
//! radial displacement fields minimised over the group.

/// The cylinder lattice (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// Nodes per ring.
    pub n_around: usize,
    /// Rings (odd for the z mirror to be a lattice symmetry).
    pub n_along: usize,
    /// Length L of the (rest) cylinder.
    pub length: f64,
}

/// One symmetry of the lattice: rotation by `shift` spacings, then optional
/// reflections θ → −θ (`flip_theta`) and z → L − z (`flip_z`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Symmetry {
    /// Rotation in node spacings (0..n_around).
    pub shift: usize,
    /// Reflect θ → −θ.
    pub flip_theta: bool,
    /// Reflect z → L − z.
    pub flip_z: bool,
}

impl Lattice {
    /// Number of nodes.
    pub fn nnode(&self) -> usize {
        self.n_around * self.n_along
    }
    /// Azimuth (radians, in [0, 2π)) of node `id`.
    pub fn theta(&self, id: usize) -> f64 {
        let (i, j) = (id % self.n_around, id / self.n_around);
        let s = if j % 2 == 1 { 0.5 } else { 0.0 };
        2.0 * std::f64::consts::PI * (i as f64 + s) / self.n_around as f64
    }
    /// Rest height of node `id`.
    pub fn z(&self, id: usize) -> f64 {
        self.length * (id / self.n_around) as f64 / (self.n_along - 1) as f64
    }
    /// The node that symmetry `g` maps node `id` to.
    pub fn image(&self, id: usize, g: Symmetry) -> usize {
        let n = self.n_around;
        let (mut i, mut j) = (id % n, id / n);
        i = (i + g.shift) % n;
        if g.flip_theta {
            // θ = (i + s) Δ → −(i + s) Δ = (n − i − 2s + s) Δ
            i = if j % 2 == 1 {
                (2 * n - i - 1) % n
            } else {
                (n - i) % n
            };
        }
        if g.flip_z {
            j = self.n_along - 1 - j;
        }
        j * n + i
    }
    /// Every symmetry of the lattice (the z mirror only when `n_along` is odd).
    pub fn symmetries(&self) -> Vec<Symmetry> {
        let zs: &[bool] = if self.n_along % 2 == 1 {
            &[false, true]
        } else {
            &[false]
        };
        let mut out = Vec::new();
        for &flip_z in zs {
            for flip_theta in [false, true] {
                for shift in 0..self.n_around {
                    out.push(Symmetry {
                        shift,
                        flip_theta,
                        flip_z,
                    });
                }
            }
        }
        out
    }
    /// Lattice neighbours of node `id` (the mesh's edges: two in the ring,
    /// two in each neighbouring ring).
    pub fn neighbours(&self, id: usize) -> Vec<usize> {
        let n = self.n_around;
        let (i, j) = (id % n, id / n);
        let mut out = vec![j * n + (i + 1) % n, j * n + (i + n - 1) % n];
        // ring j has stagger s_j; node (i, j) touches (i, j±1) and (i + 1, j±1)
        // when j is odd, (i − 1, j±1) and (i, j±1) when j is even
        let (lo, hi) = if j % 2 == 1 { (0, 1) } else { (n - 1, 0) };
        for jj in [j.wrapping_sub(1), j + 1] {
            if jj < self.n_along {
                out.push(jj * n + (i + lo) % n);
                out.push(jj * n + (i + hi) % n);
            }
        }
        out
    }
}

/// Options of [`label`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelOptions {
    /// Dimple threshold relative to the deepest inward displacement (default 0.3).
    pub rel: f64,
    /// Absolute threshold and least depth of a buckled state (length; default
    /// 0.5, i.e. half a thickness for the default scene with t = 1).
    pub abs: f64,
    /// Dimples with fewer nodes are ignored (default 3).
    pub min_nodes: usize,
}

impl Default for LabelOptions {
    fn default() -> Self {
        Self {
            rel: 0.3,
            abs: 0.5,
            min_nodes: 3,
        }
    }
}

/// One dimple.
#[derive(Clone, Debug, PartialEq)]
pub struct Dimple {
    /// Nodes of the dimple.
    pub nodes: Vec<usize>,
    /// Depth-weighted centre height (rest z).
    pub z: f64,
    /// Depth-weighted centre azimuth (radians, [0, 2π)).
    pub theta: f64,
    /// Largest inward displacement.
    pub depth: f64,
    /// Axial extent (max z − min z of its nodes).
    pub extent: f64,
}

/// The label of a state.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// `"0"`, `"rxn"` or counts joined by `+` (module docs).
    pub text: String,
    /// Number of rows.
    pub rows: usize,
    /// Number of dimples.
    pub dimples: usize,
    /// Dimples per row, from the bottom.
    pub per_row: Vec<usize>,
    /// The dimples, by row from the bottom.
    pub found: Vec<Dimple>,
}

/// Labels the radial displacement field `w` (one value per node; negative = inward).
pub fn label(lat: &Lattice, w: &[f64], opt: &LabelOptions) -> Label {
    assert_eq!(w.len(), lat.nnode(), "one radial displacement per node");
    let deepest = w.iter().fold(0.0f64, |m, &v| m.max(-v));
    let empty = Label {
        text: "0".into(),
        rows: 0,
        dimples: 0,
        per_row: Vec::new(),
        found: Vec::new(),
    };
    if !(deepest > opt.abs) {
        return empty;
    }
    let thr = (opt.rel * deepest).max(opt.abs);
    let inside: Vec<bool> = w.iter().map(|&v| -v > thr).collect();
    let mut seen = vec![false; w.len()];
    let mut dimples = Vec::new();
    for start in 0..w.len() {
        if !inside[start] || seen[start] {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let mut nodes = Vec::new();
        while let Some(v) = stack.pop() {
            nodes.push(v);
            for u in lat.neighbours(v) {
                if inside[u] && !seen[u] {
                    seen[u] = true;
                    stack.push(u);
                }
            }
        }
        if nodes.len() < opt.min_nodes {
            continue;
        }
        let (mut sw, mut sz, mut sc, mut ss, mut depth) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
        let (mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in &nodes {
            let d = -w[v];
            let (z, t) = (lat.z(v), lat.theta(v));
            sw += d;
            sz += d * z;
            sc += d * t.cos();
            ss += d * t.sin();
            depth = depth.max(d);
            zmin = zmin.min(z);
            zmax = zmax.max(z);
        }
        dimples.push(Dimple {
            nodes,
            z: sz / sw,
            theta: ss.atan2(sc).rem_euclid(2.0 * std::f64::consts::PI),
            depth,
            extent: zmax - zmin,
        });
    }
    if dimples.is_empty() {
        return empty;
    }
    dimples.sort_by(|a, b| a.z.total_cmp(&b.z));
    let mut ext: Vec<f64> = dimples.iter().map(|d| d.extent).collect();
    ext.sort_by(|a, b| a.total_cmp(b));
    let gap = 0.5 * ext[ext.len() / 2].max(lat.length / (lat.n_along - 1) as f64);
    let mut per_row = vec![1usize];
    for k in 1..dimples.len() {
        if dimples[k].z - dimples[k - 1].z > gap {
            per_row.push(1);
        } else {
            *per_row.last_mut().expect("a row") += 1;
        }
    }
    let rows = per_row.len();
    let text = if per_row.iter().all(|&c| c == per_row[0]) {
        format!("{rows}x{}", per_row[0])
    } else {
        per_row
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join("+")
    };
    Label {
        text,
        rows,
        dimples: dimples.len(),
        per_row,
        found: dimples,
    }
}

/// RMS difference of two radial displacement fields, minimised over the
/// lattice's symmetries; returns the distance and the symmetry `g` with
/// `b[image(i, g)] ≈ a[i]`.
pub fn shape_distance(lat: &Lattice, a: &[f64], b: &[f64]) -> (f64, Symmetry) {
    assert!(a.len() == lat.nnode() && b.len() == lat.nnode());
    let mut best = (
        f64::INFINITY,
        Symmetry {
            shift: 0,
            flip_theta: false,
            flip_z: false,
        },
    );
    for g in lat.symmetries() {
        let mut s = 0.0;
        for (i, &ai) in a.iter().enumerate() {
            let d = ai - b[lat.image(i, g)];
            s += d * d;
            if s >= best.0 {
                break;
            }
        }
        if s < best.0 {
            best = (s, g);
        }
    }
    ((best.0 / a.len() as f64).sqrt(), best.1)
}

/// Parses a regular dimple pattern `ROWSxPER_ROW` (`"1x8"`, `"2x9"`; the
/// labels' form) into `(rows, per_row)`, both at least 1.
pub fn parse_pattern(s: &str) -> crate::error::Result<(usize, usize)> {
    let bad =
        || crate::error::DsmError::invalid(format!("expected ROWSxPER_ROW such as 1x8, got {s:?}"));
    let (r, n) = s.split_once('x').ok_or_else(bad)?;
    let rows: usize = r.trim().parse().map_err(|_| bad())?;
    let per_row: usize = n.trim().parse().map_err(|_| bad())?;
    if rows == 0 || per_row == 0 {
        return Err(bad());
    }
    Ok((rows, per_row))
}

//! The scene layer: a [`Problem`] wraps a [`Model`] and declares what a scene
//! uses — fixed degrees of freedom (a node, or single components of it),
//! prescribed positions of fixed DOFs (rigid loading), point and line forces
//! (the linear potential `−f·x`), and a spherical [`Indenter`].
//!
//! The solvers see only the **free** DOFs: a vector `y` of length
//! [`Problem::dim`] holding, in increasing order of full index, the entries
//! `x[3 i + d]` (0-based node `i`, component `d`) that are not fixed.
//! [`Problem::expand`] and [`Problem::restrict`] map `y ↔ x`. Energy, gradient,
//! sparse Hessian (free rows and columns only; reduced CSC pattern built once,
//! values refilled) and Hessian-vector products are all on the free DOFs.

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod indenter;

use std::sync::{Arc, OnceLock};

use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use nalgebra::Vector3;

pub use indenter::Indenter;

use crate::error::{check_finite, DsmError, Result, Status};
use crate::model::Model;
use crate::solve::Objective;
use crate::sparse::{SparseHessian, SparsePattern};

const FIXED: usize = usize::MAX;

/// The reduced (free rows/columns) CSC pattern and its gather map.
#[derive(Debug)]
struct Reduced {
    full: SparsePattern,
    symbolic: SymbolicSparseColMat<usize>,
    /// For every reduced entry, its index in the full value array.
    gather: Vec<usize>,
}

/// A scene: a model plus constraints and loads; an [`Objective`] on its free DOFs.
#[derive(Debug)]
pub struct Problem {
    model: Arc<Model>,
    x_ref: Vec<f64>,
    slot: Vec<usize>,
    free: Vec<usize>,
    force: Vec<f64>,
    has_force: bool,
    indenter: Option<Indenter>,
    reduced: OnceLock<Reduced>,
}

impl Problem {
    /// A problem with every DOF free; `x_ref` (length `ndof`) holds the reference
    /// positions, which fixed DOFs keep.
    pub fn new(model: Arc<Model>, x_ref: Vec<f64>) -> Result<Self> {
        model.check_coordinates("x_ref", &x_ref)?;
        let n = model.ndof();
        let mut slot = Vec::new();
        crate::error::reserve(&mut slot, "the problem's DOF map", n)?;
        slot.extend(0..n);
        Ok(Self {
            model,
            x_ref,
            free: crate::error::try_copy("the problem's DOF map", &slot)?,
            slot,
            force: crate::error::try_vec("the problem's load vector", n, 0.0)?,
            has_force: false,
            indenter: None,
            reduced: OnceLock::new(),
        })
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// Full reference coordinates (length `ndof`); fixed DOFs take their values from here.
    pub fn reference(&self) -> &[f64] {
        &self.x_ref
    }

    /// Full indices (`3 i + d`) of the free DOFs, increasing.
    pub fn free_dofs(&self) -> &[usize] {
        &self.free
    }

    /// True when full DOF `3 node + comp` is fixed.
    pub fn is_fixed(&self, node: usize, comp: usize) -> bool {
        self.slot.get(3 * node + comp).is_some_and(|&s| s == FIXED)
    }

    fn check_dof(&self, node: usize, comp: usize) -> Result<usize> {
        if comp > 2 || node >= self.model.nnode() {
            return Err(DsmError::invalid(format!(
                "DOF (node {node}, component {comp}) out of range: {} nodes, components 0..=2",
                self.model.nnode()
            )));
        }
        Ok(3 * node + comp)
    }

    fn rebuild_free(&mut self) {
        self.free.clear();
        for (i, s) in self.slot.iter_mut().enumerate() {
            if *s != FIXED {
                *s = self.free.len();
                self.free.push(i);
            }
        }
        self.reduced = OnceLock::new();
    }

    /// Fixes component `comp` (0 = x, 1 = y, 2 = z) of 0-based `node` at its reference value.
    pub fn fix_dof(&mut self, node: usize, comp: usize) -> Result<()> {
        let i = self.check_dof(node, comp)?;
        self.slot[i] = FIXED;
        self.rebuild_free();
        Ok(())
    }

    /// Fixes the listed components of every node in `nodes` (e.g. `&[2]` keeps an edge in its plane).
    pub fn fix_components(&mut self, nodes: &[usize], comps: &[usize]) -> Result<()> {
        for &n in nodes {
            for &c in comps {
                let i = self.check_dof(n, c)?;
                self.slot[i] = FIXED;
            }
        }
        self.rebuild_free();
        Ok(())
    }

    /// Fixes all three components of `node`.
    pub fn fix_node(&mut self, node: usize) -> Result<()> {
        self.fix_components(&[node], &[0, 1, 2])
    }

    /// Prescribes the position of a DOF: fixes it and sets its value (rigid loading,
    /// e.g. end shortening). May be called again to move it.
    pub fn prescribe(&mut self, node: usize, comp: usize, value: f64) -> Result<()> {
        let i = self.check_dof(node, comp)?;
        check_finite("prescribed value", &[value])?;
        self.x_ref[i] = value;
        if self.slot[i] != FIXED {
            self.slot[i] = FIXED;
            self.rebuild_free();
        }
        Ok(())
    }

    /// Adds a constant point force `f` (force units) on `node`: energy `−f·x_node`.
    pub fn add_point_force(&mut self, node: usize, f: [f64; 3]) -> Result<()> {
        self.check_dof(node, 0)?;
        check_finite("point force", &f)?;
        for d in 0..3 {
            self.force[3 * node + d] += f[d];
        }
        self.has_force = true;
        Ok(())
    }

    /// Adds a line force of `per_length` (force per length) along the polyline
    /// `nodes`, lumped to the nodes by half the adjacent segment lengths measured
    /// in the reference configuration.
    pub fn add_line_force(&mut self, nodes: &[usize], per_length: [f64; 3]) -> Result<()> {
        self.lump_line_force(nodes, per_length, |d| d.norm())
    }

    /// Adds a line force of `per_length` (force per unit length **of the edge**)
    /// on a straight edge running along `along` (any nonzero length), carried by
    /// the nodes `nodes` (in order along the edge) that discretise it: each
    /// segment is lumped to its two nodes by half its reference length projected
    /// on `along`. The nodes then carry `per_length × W` in total, `W` the edge's
    /// extent along `along`, also when they zigzag about the edge (the staggered
    /// boundary column of an equilateral mesh), where [`Self::add_line_force`]
    /// would count the zigzag's longer path (`2/√3 × W` on that column).
    pub fn add_edge_force(
        &mut self,
        nodes: &[usize],
        along: [f64; 3],
        per_length: [f64; 3],
    ) -> Result<()> {
        check_finite("edge direction", &along)?;
        let dir = Vector3::from(along);
        let norm = dir.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(DsmError::invalid(format!(
                "edge direction {along:?} must be a nonzero finite vector"
            )));
        }
        let dir = dir / norm;
        self.lump_line_force(nodes, per_length, |d| d.dot(&dir).abs())
    }

    /// Lumps `per_length` to `nodes` by half of `seg_len(x_b − x_a)` per segment
    /// `(a, b)` (reference configuration).
    fn lump_line_force(
        &mut self,
        nodes: &[usize],
        per_length: [f64; 3],
        seg_len: impl Fn(Vector3<f64>) -> f64,
    ) -> Result<()> {
        check_finite("line force", &per_length)?;
        for &n in nodes {
            self.check_dof(n, 0)?;
        }
        for w in nodes.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len =
                seg_len(crate::term::node(&self.x_ref, a) - crate::term::node(&self.x_ref, b));
            for d in 0..3 {
                self.force[3 * a + d] += 0.5 * len * per_length[d];
                self.force[3 * b + d] += 0.5 * len * per_length[d];
            }
        }
        self.has_force = true;
        Ok(())
    }

    /// The load vector of the point, line and edge forces (length `ndof`,
    /// node-major, force units): the energy's linear part is `−f·x`.
    pub fn forces(&self) -> &[f64] {
        &self.force
    }

    /// Removes all point and line forces.
    pub fn clear_forces(&mut self) {
        self.force.iter_mut().for_each(|f| *f = 0.0);
        self.has_force = false;
    }

    /// Sets or removes the indenter.
    pub fn set_indenter(&mut self, indenter: Option<Indenter>) {
        self.indenter = indenter;
    }

    /// The indenter, if any.
    pub fn indenter(&self) -> Option<&Indenter> {
        self.indenter.as_ref()
    }

    /// Mutable access to the indenter (e.g. to move its centre).
    pub fn indenter_mut(&mut self) -> Option<&mut Indenter> {
        self.indenter.as_mut()
    }

    /// Full coordinates from free ones: fixed DOFs from the reference.
    pub fn expand(&self, y: &[f64]) -> Result<Vec<f64>> {
        self.check_free("y", y)?;
        let mut x = self.x_ref.clone();
        for (k, &i) in self.free.iter().enumerate() {
            x[i] = y[k];
        }
        Ok(x)
    }

    /// Free coordinates of a full vector `x` (length `ndof`).
    pub fn restrict(&self, x: &[f64]) -> Result<Vec<f64>> {
        if x.len() != self.model.ndof() {
            return Err(DsmError::shape(format!(
                "x has {} entries, expected ndof = {}",
                x.len(),
                self.model.ndof()
            )));
        }
        Ok(self.free.iter().map(|&i| x[i]).collect())
    }

    /// Free coordinates of the reference configuration.
    pub fn reference_free(&self) -> Vec<f64> {
        self.free.iter().map(|&i| self.x_ref[i]).collect()
    }

    fn check_free(&self, what: &str, y: &[f64]) -> Result<()> {
        if y.len() != self.free.len() {
            return Err(DsmError::shape(format!(
                "{what} has {} entries, the problem has {} free DOFs",
                y.len(),
                self.free.len()
            )));
        }
        check_finite(what, y)
    }

    /// Elastic (model) energy at free coordinates `y`, without loads.
    pub fn elastic_energy(&self, y: &[f64]) -> Result<f64> {
        self.model.energy(&self.expand(y)?)
    }

    /// Total force (force units) the indenter exerts on the shell at `y`; zero without one.
    /// Fails with [`Status::NonFinite`] when the force overflows (a huge `K` or radius).
    pub fn indenter_force(&self, y: &[f64]) -> Result<[f64; 3]> {
        let x = self.expand(y)?;
        let f = self
            .indenter
            .as_ref()
            .map_or([0.0; 3], |ind| ind.total_force(&x));
        if f.iter().any(|v| !v.is_finite()) {
            return Err(DsmError::non_finite(format!(
                "indenter force (x, y, z) = ({:?}, {:?}, {:?}) is not finite (overflow: the \
                 indenter's K or radius is too large for these coordinates)",
                f[0], f[1], f[2]
            )));
        }
        Ok(f)
    }

    fn load_energy_gradient(&self, x: &[f64], g: &mut [f64]) -> f64 {
        let mut e = 0.0;
        if self.has_force {
            for i in 0..x.len() {
                e -= self.force[i] * x[i];
                g[i] -= self.force[i];
            }
        }
        if let Some(ind) = &self.indenter {
            for (n, p) in x.chunks_exact(3).enumerate() {
                let (en, gn, _) = ind.node_energy_gradient_hessian(&Vector3::new(p[0], p[1], p[2]));
                if en != 0.0 {
                    e += en;
                    for d in 0..3 {
                        g[3 * n + d] += gn[d];
                    }
                }
            }
        }
        e
    }

    fn reduced(&self) -> Result<&Reduced> {
        if let Some(r) = self.reduced.get() {
            return Ok(r);
        }
        const WHAT: &str = "the free-DOF Hessian pattern";
        let full = self.model.try_sparse_pattern()?;
        let (cp, ri) = (full.col_ptr(), full.row_idx());
        let mut col_ptr = Vec::new();
        crate::error::reserve(&mut col_ptr, WHAT, self.free.len() + 1)?;
        col_ptr.push(0usize);
        let mut row_idx = Vec::new();
        let mut gather = Vec::new();
        crate::error::reserve(&mut row_idx, WHAT, full.nnz())?;
        crate::error::reserve(&mut gather, WHAT, full.nnz())?;
        for &c in &self.free {
            for k in cp[c]..cp[c + 1] {
                let s = self.slot[ri[k]];
                if s != FIXED {
                    row_idx.push(s);
                    gather.push(k);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let n = self.free.len();
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        Ok(self.reduced.get_or_init(|| Reduced {
            full,
            symbolic,
            gather,
        }))
    }

    /// Sparse Hessian on the free DOFs at `y` (both triangles, diagonal stored).
    pub fn hessian_free(&self, y: &[f64]) -> Result<SparseColMat<usize, f64>> {
        let x = self.expand(y)?;
        let red = self.reduced()?;
        let mut full = SparseHessian::try_new(red.full.try_clone()?)?;
        self.model.hessian_sparse(&x, &mut full)?;
        let fv = full.values();
        let mut values: Vec<f64> = red.gather.iter().map(|&k| fv[k]).collect();
        if let Some(ind) = &self.indenter {
            let (cp, ri) = (red.symbolic.col_ptr(), red.symbolic.row_idx());
            for (n, p) in x.chunks_exact(3).enumerate() {
                let (en, _, h) = ind.node_energy_gradient_hessian(&Vector3::new(p[0], p[1], p[2]));
                if en == 0.0 {
                    continue;
                }
                for b in 0..3 {
                    let c = self.slot[3 * n + b];
                    if c == FIXED {
                        continue;
                    }
                    for a in 0..3 {
                        let r = self.slot[3 * n + a];
                        if r == FIXED {
                            continue;
                        }
                        let k = cp[c]
                            + ri[cp[c]..cp[c + 1]].binary_search(&r).map_err(|_| {
                                DsmError::new(
                                    Status::Internal,
                                    "node block missing from the reduced pattern",
                                )
                            })?;
                        values[k] += h[(a, b)];
                    }
                }
            }
        }
        check_finite("free Hessian", &values)?;
        Ok(SparseColMat::new(red.symbolic.clone(), values))
    }
}

impl Objective for Problem {
    fn dim(&self) -> usize {
        self.free.len()
    }

    fn value_gradient(&self, y: &[f64], g: &mut [f64]) -> Result<f64> {
        self.check_free("gradient", g).or_else(|e| {
            if e.status == Status::NonFinite {
                Ok(())
            } else {
                Err(e)
            }
        })?;
        let x = self.expand(y)?;
        let mut gf = vec![0.0; x.len()];
        let mut e = self.model.energy_gradient(&x, &mut gf)?;
        e += self.load_energy_gradient(&x, &mut gf);
        check_finite("energy", &[e])?;
        check_finite("gradient", &gf)?;
        for (k, &i) in self.free.iter().enumerate() {
            g[k] = gf[i];
        }
        Ok(e)
    }

    fn hvp(&self, y: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        self.check_free("v", v)?;
        if out.len() != self.free.len() {
            return Err(DsmError::shape(format!(
                "out has {} entries, the problem has {} free DOFs",
                out.len(),
                self.free.len()
            )));
        }
        let x = self.expand(y)?;
        let mut vf = vec![0.0; x.len()];
        for (k, &i) in self.free.iter().enumerate() {
            vf[i] = v[k];
        }
        let mut hv = vec![0.0; x.len()];
        self.model.hessian_vector_product(&x, &vf, &mut hv)?;
        if let Some(ind) = &self.indenter {
            for (n, p) in x.chunks_exact(3).enumerate() {
                let (en, _, h) = ind.node_energy_gradient_hessian(&Vector3::new(p[0], p[1], p[2]));
                if en != 0.0 {
                    let vn = Vector3::new(vf[3 * n], vf[3 * n + 1], vf[3 * n + 2]);
                    let hvn = h * vn;
                    for d in 0..3 {
                        hv[3 * n + d] += hvn[d];
                    }
                }
            }
        }
        for (k, &i) in self.free.iter().enumerate() {
            out[k] = hv[i];
        }
        Ok(())
    }

    fn hessian(&self, y: &[f64]) -> Result<SparseColMat<usize, f64>> {
        self.hessian_free(y)
    }
}

/// Nodes on the boundary of a triangle mesh (on an edge used by one triangle only),
/// 0-based and sorted.
pub fn boundary_nodes(triangles: &[[usize; 3]]) -> Vec<usize> {
    let mut count = std::collections::HashMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0usize) += 1;
        }
    }
    let mut nodes: Vec<usize> = count
        .iter()
        .filter(|(_, &c)| c == 1)
        .flat_map(|(&(a, b), _)| [a, b])
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

//! `dsm.Problem`: a model with fixed DOFs and loads, evaluated on its free DOFs.

use std::sync::Arc;

use dsm::problem::Problem;
use dsm::scenes::cap::Cap;
use dsm::scenes::cylinder::Cylinder;
use dsm::scenes::lame::Lame;
use dsm::solve::Objective;
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::arrays::{float_vector, index_list, to_numpy};
use crate::csc::Csc;
use crate::errors::{run, value_error};
use crate::model::PyModel;

/// Where a problem lives: made from Python, or inside a built scene.
pub(crate) enum Source {
    Own(Box<Problem>),
    Cap(Arc<Cap>),
    Lame(Arc<Lame>),
    Cylinder(Arc<Cylinder>),
}

impl Source {
    fn get(&self) -> &Problem {
        match self {
            Source::Own(p) => p,
            Source::Cap(c) => &c.problem,
            Source::Lame(l) => &l.problem,
            Source::Cylinder(c) => c.problem(),
        }
    }
}

/// A scene: a model plus fixed degrees of freedom and loads.
///
/// Its methods work on the **free** DOFs: a vector `y` of length `dim`
/// holding, in increasing order, the entries `x[3 i + d]` that are not fixed
/// (`free_dofs()`); `expand(y)` gives the full `x` (fixed entries from the
/// reference), `restrict(x)` the free part. Energies include the loads
/// (`−f·x`).
#[pyclass(name = "Problem", module = "dsm")]
pub struct PyProblem {
    source: Source,
    model: Py<PyModel>,
}

impl PyProblem {
    pub(crate) fn from_source(source: Source, model: Py<PyModel>) -> Self {
        Self { source, model }
    }

    fn problem(&self) -> &Problem {
        self.source.get()
    }
}

fn free<'py>(
    p: &Problem,
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<numpy::PyReadonlyArray1<'py, f64>> {
    float_vector(obj, what, p.dim(), "dim, the number of free DOFs")
}

#[pymethods]
impl PyProblem {
    /// `Problem(model, fixed=None, loads=None, x_ref=None, fixed_nodes=None)`.
    ///
    /// `fixed`: 0-based DOF indices `3 i + d` held at their reference value;
    /// `fixed_nodes`: 0-based nodes whose three components are held;
    /// `loads`: a `(ndof,)` force vector (energy `−f·x`); `x_ref`: the
    /// `(ndof,)` reference coordinates the fixed DOFs keep (default: the
    /// model's rest coordinates).
    #[new]
    #[pyo3(signature = (model, fixed = None, loads = None, x_ref = None, fixed_nodes = None))]
    fn new(
        py: Python<'_>,
        model: Py<PyModel>,
        fixed: Option<&Bound<'_, PyAny>>,
        loads: Option<&Bound<'_, PyAny>>,
        x_ref: Option<&Bound<'_, PyAny>>,
        fixed_nodes: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let m = model.borrow(py);
        let inner = m.inner.clone();
        let n = inner.ndof();
        let x_ref = match x_ref {
            Some(x) => float_vector(x, "x_ref", n, "ndof")?.as_slice()?.to_vec(),
            None => m
                .rest()
                .ok_or_else(|| {
                    value_error("the model has no rest coordinates: pass x_ref= (shape (ndof,))")
                })?
                .to_vec(),
        };
        let mut by_comp: [Vec<usize>; 3] = Default::default();
        if let Some(f) = fixed {
            for (k, v) in index_list(f, "fixed")?.into_iter().enumerate() {
                let i = usize::try_from(v).ok().filter(|&i| i < n).ok_or_else(|| {
                    value_error(format!("fixed[{k}] = {v} is outside 0..ndof = {n}"))
                })?;
                by_comp[i % 3].push(i / 3);
            }
        }
        let mut nodes = Vec::new();
        if let Some(f) = fixed_nodes {
            let nn = inner.nnode();
            for (k, v) in index_list(f, "fixed_nodes")?.into_iter().enumerate() {
                nodes.push(usize::try_from(v).ok().filter(|&i| i < nn).ok_or_else(|| {
                    value_error(format!("fixed_nodes[{k}] = {v} is outside 0..nnode = {nn}"))
                })?);
            }
        }
        let loads = match loads {
            Some(l) => Some(float_vector(l, "loads", n, "ndof")?.as_slice()?.to_vec()),
            None => None,
        };
        drop(m);
        let problem = run(py, move || {
            let mut p = Problem::new(inner, x_ref)?;
            for (c, list) in by_comp.iter().enumerate() {
                if !list.is_empty() {
                    p.fix_components(list, &[c])?;
                }
            }
            if !nodes.is_empty() {
                p.fix_components(&nodes, &[0, 1, 2])?;
            }
            if let Some(f) = loads {
                dsm::error::check_finite("loads", &f)?;
                for (node, fi) in f.chunks_exact(3).enumerate() {
                    if fi.iter().any(|&v| v != 0.0) {
                        p.add_point_force(node, [fi[0], fi[1], fi[2]])?;
                    }
                }
            }
            Ok(p)
        })?;
        Ok(Self::from_source(Source::Own(Box::new(problem)), model))
    }

    /// The model (shared, not a copy).
    #[getter]
    fn model(&self, py: Python<'_>) -> Py<PyModel> {
        self.model.clone_ref(py)
    }

    /// Number of free DOFs (the length of `y`).
    #[getter]
    fn dim(&self) -> usize {
        self.problem().dim()
    }

    /// Number of all DOFs of the model, `3 nnode`.
    #[getter]
    fn ndof(&self) -> usize {
        self.problem().model().ndof()
    }

    /// 0-based full indices `3 i + d` of the free DOFs, increasing (`int64`).
    fn free_dofs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.problem()
                .free_dofs()
                .iter()
                .map(|&i| i as i64)
                .collect(),
        )
    }

    /// 0-based full indices of the fixed DOFs, increasing (`int64`).
    fn fixed_dofs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let p = self.problem();
        let fixed = (0..p.model().ndof())
            .filter(|&i| p.is_fixed(i / 3, i % 3))
            .map(|i| i as i64)
            .collect();
        PyArray1::from_vec(py, fixed)
    }

    /// Full reference coordinates `(ndof,)`; the fixed DOFs keep these values.
    fn reference<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_numpy(py, self.problem().reference().to_vec())
    }

    /// Full coordinates `(ndof,)` from free ones `(dim,)`.
    fn expand<'py>(
        &self,
        py: Python<'py>,
        free_: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = self.problem();
        let y = free(p, free_, "free")?;
        let ys = y.as_slice()?;
        Ok(to_numpy(py, run(py, || p.expand(ys))?))
    }

    /// Free coordinates `(dim,)` of full ones `(ndof,)`.
    fn restrict<'py>(
        &self,
        py: Python<'py>,
        full: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = self.problem();
        let x = float_vector(full, "full", p.model().ndof(), "ndof")?;
        let xs = x.as_slice()?;
        Ok(to_numpy(py, run(py, || p.restrict(xs))?))
    }

    /// Total energy (elastic + loads + indenter) at free coordinates `y`.
    fn energy(&self, py: Python<'_>, y: &Bound<'_, PyAny>) -> PyResult<f64> {
        let p = self.problem();
        let y = free(p, y, "y")?;
        let ys = y.as_slice()?;
        run(py, || p.value(ys))
    }

    /// Elastic (model) energy at `y`, without the loads.
    fn elastic_energy(&self, py: Python<'_>, y: &Bound<'_, PyAny>) -> PyResult<f64> {
        let p = self.problem();
        let y = free(p, y, "y")?;
        let ys = y.as_slice()?;
        run(py, || p.elastic_energy(ys))
    }

    /// `(energy, gradient)` on the free DOFs (gradient shape `(dim,)`).
    fn energy_gradient<'py>(
        &self,
        py: Python<'py>,
        y: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
        let p = self.problem();
        let y = free(p, y, "y")?;
        let ys = y.as_slice()?;
        let (e, g) = run(py, || {
            let mut g = dsm::error::try_vec("the gradient", p.dim(), 0.0)?;
            let e = p.value_gradient(ys, &mut g)?;
            Ok((e, g))
        })?;
        Ok((e, to_numpy(py, g)))
    }

    /// Alias of `energy_gradient` for pele-style callers.
    #[pyo3(name = "getEnergyGradient")]
    fn get_energy_gradient<'py>(
        &self,
        py: Python<'py>,
        y: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
        self.energy_gradient(py, y)
    }

    /// The exact Hessian on the free DOFs, `scipy.sparse.csc_array` `(dim, dim)`.
    fn hessian<'py>(&self, py: Python<'py>, y: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let p = self.problem();
        let y = free(p, y, "y")?;
        let ys = y.as_slice()?;
        let csc = run(py, || {
            let h = p.hessian_free(ys)?;
            let s = h.symbolic();
            Ok(Csc::new(
                p.dim(),
                s.col_ptr(),
                s.row_idx(),
                h.val().to_vec(),
            ))
        })?;
        csc.into_scipy(py)
    }

    /// `H(y) v` on the free DOFs, without forming `H`.
    fn hessp<'py>(
        &self,
        py: Python<'py>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = self.problem();
        let y = free(p, y, "y")?;
        let v = free(p, v, "v")?;
        let (ys, vs) = (y.as_slice()?, v.as_slice()?);
        let out = run(py, || {
            let mut out = dsm::error::try_vec("the Hessian-vector product", p.dim(), 0.0)?;
            p.hvp(ys, vs, &mut out)?;
            Ok(out)
        })?;
        Ok(to_numpy(py, out))
    }

    fn __repr__(&self) -> String {
        let p = self.problem();
        format!(
            "dsm.Problem(ndof={}, dim={} free, {} fixed)",
            p.model().ndof(),
            p.dim(),
            p.model().ndof() - p.dim()
        )
    }
}

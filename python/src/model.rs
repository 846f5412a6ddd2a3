//! `dsm.Model`: energy, gradient, sparse Hessian and Hessian-vector products
//! of a dsm model on all `ndof = 3 nnode` coordinates (node-major `x[3 i + d]`).

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use dsm::io::abaqus::{read_inp, InpOptions};
use dsm::mesh::TriMesh;
use dsm::network::LegacyArrays;
use dsm::shell::{shell_model, Bending, Koiter};
use dsm::sparse::SparseHessian;
use dsm::topology::{build_legacy, BuildOptions};
use dsm::{DsmError, Model};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::arrays::{float_list, float_vector, int_matrix_column_major, to_numpy};
use crate::csc::Csc;
use crate::errors::{run, to_py, value_error};

/// A dsm model: a sum of energy terms over `nnode` nodes.
///
/// Coordinates are node-major `x[3 i + d]` (0-based node `i`, component `d`),
/// shape `(ndof,)`, `ndof = 3 nnode`. Arrays are borrowed without a copy when
/// they are C-contiguous `float64`, converted otherwise; the interpreter is
/// released during every evaluation (do not modify `x` from another thread
/// meanwhile). Results for a given thread count are deterministic.
#[pyclass(name = "Model", module = "dsm")]
pub struct PyModel {
    pub(crate) inner: Arc<Model>,
    /// Rest coordinates, when the constructor knew them.
    rest: Option<Vec<f64>>,
    /// A sparse Hessian kept between calls (its pattern is built once).
    hessian: Mutex<Option<SparseHessian>>,
    /// What it was built from, for `repr`.
    what: String,
}

impl PyModel {
    /// Wraps a model shared with the library (e.g. a scene's).
    pub(crate) fn shared(inner: Arc<Model>, rest: Option<Vec<f64>>, what: String) -> Self {
        Self {
            inner,
            rest,
            hessian: Mutex::new(None),
            what,
        }
    }

    pub(crate) fn rest(&self) -> Option<&[f64]> {
        self.rest.as_deref()
    }

    /// The sparse Hessian at `x`, with the interpreter released.
    fn hessian_csc(&self, py: Python<'_>, x: &[f64]) -> PyResult<Csc> {
        let model = &*self.inner;
        let cache = &self.hessian;
        run(py, move || {
            // concurrent callers each get their own matrix
            let taken = cache.try_lock().ok().and_then(|mut g| g.take());
            let mut h = match taken {
                Some(h) => h,
                None => SparseHessian::try_new(model.try_sparse_pattern()?)?,
            };
            let result = model.hessian_sparse(x, &mut h);
            let out = result.map(|()| {
                let p = h.pattern();
                Csc::new(model.ndof(), p.col_ptr(), p.row_idx(), h.values().to_vec())
            });
            if let Ok(mut g) = cache.try_lock() {
                *g = Some(h);
            }
            out
        })
    }
}

/// The bending model named `shell` (`None` for the spring network).
fn bending(shell: &str) -> PyResult<Option<Bending>> {
    if shell == "network" {
        return Ok(None);
    }
    shell.parse::<Bending>().map(Some).map_err(|_| {
        value_error(format!(
            "shell = {shell:?}: expected \"hinge\", \"averaged\", \"quadfit\", \"network\" or \"none\""
        ))
    })
}

fn in_file(path: &std::path::Path, e: DsmError) -> DsmError {
    if e.message.starts_with(&path.display().to_string()) {
        e
    } else {
        e.prefixed(path.display())
    }
}

#[pymethods]
impl PyModel {
    /// A shell whose rest (zero-energy) shape is the ABAQUS mesh at `path`
    /// (`*Node`, S3/S3R/STRI3 `*Element`), as the CLI reads it.
    ///
    /// `shell`: `"hinge"`, `"averaged"`, `"quadfit"` (Koiter membrane plus
    /// that bending model), `"none"` (membrane only) or `"network"` (the
    /// legacy spring network of `dsm topology`: one bond per edge, one
    /// dihedral per interior edge, `S = E t`, `B = E t³/(12(1 − ν²))`).
    /// `E` Young's modulus (force / length²), `nu` Poisson's ratio, `t` thickness.
    #[staticmethod]
    #[pyo3(signature = (path, shell = "hinge", *, E, nu, t))]
    #[allow(non_snake_case)]
    fn from_inp(
        py: Python<'_>,
        path: PathBuf,
        shell: &str,
        E: f64,
        nu: f64,
        t: f64,
    ) -> PyResult<Self> {
        let kind = bending(shell)?;
        let what = format!("{}, shell={shell:?}", path.display());
        let (model, rest) = run(py, || {
            let material = Koiter::new(E, nu, t)?;
            let m = read_inp(&path, InpOptions::default())?;
            let mesh = TriMesh {
                points: m.points,
                triangles: m.triangles,
            };
            let model = match kind {
                Some(b) => shell_model(&mesh, material, b),
                None => {
                    let (s, b) = material.legacy_parameters();
                    let opts = BuildOptions {
                        degenerate_tolerance: 1e-12, // as `dsm topology`
                        ..Default::default()
                    };
                    build_legacy(&mesh.points, &mesh.triangles, s, b, &opts)
                        .and_then(|lm| lm.to_model())
                }
            }
            .map_err(|e| in_file(&path, e))?;
            Ok((model, mesh.coordinates()))
        })?;
        Ok(Self::shared(Arc::new(model), Some(rest), what))
    }

    /// The thesis's legacy spring network from the arrays of its Fortran
    /// `init(blist, dlist, S, r0_, B, phi0_, nnode)`: `blist` `(nbond, 3)`
    /// rows `(node1, node2, type)` and `dlist` `(ndihedral, 5)` rows
    /// `(n1, n2, n3, n4, type)`, **1-based** as in Fortran; `S`, `r0` per bond
    /// type, `B`, `phi0` (radians) per dihedral type. `coordinates` (optional,
    /// `(ndof,)`) are the rest coordinates that `rest_coordinates()` returns
    /// (the legacy `init` takes none).
    #[staticmethod]
    #[pyo3(signature = (blist, dlist, S, r0, B, phi0, nnode, coordinates = None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn legacy(
        py: Python<'_>,
        blist: &Bound<'_, PyAny>,
        dlist: &Bound<'_, PyAny>,
        S: &Bound<'_, PyAny>,
        r0: &Bound<'_, PyAny>,
        B: &Bound<'_, PyAny>,
        phi0: &Bound<'_, PyAny>,
        nnode: i64,
        coordinates: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (blist, blist_rows) = int_matrix_column_major(blist, "blist", 3)?;
        let (dlist, dlist_rows) = int_matrix_column_major(dlist, "dlist", 5)?;
        let arrays = LegacyArrays {
            blist,
            blist_rows,
            blist_cols: 3,
            dlist,
            dlist_rows,
            dlist_cols: 5,
            s: float_list(S, "S")?,
            r0: float_list(r0, "r0_")?,
            b: float_list(B, "B")?,
            phi0: float_list(phi0, "phi0_")?,
            nnode,
        };
        let model = run(py, move || arrays.input().build())?;
        let rest = match coordinates {
            Some(c) => {
                let c = float_vector(c, "coordinates", model.ndof(), "ndof")?;
                let c = c.as_slice()?.to_vec();
                model.check_coordinates("coordinates", &c).map_err(to_py)?;
                Some(c)
            }
            None => None,
        };
        let what = format!("legacy network, {blist_rows} bonds, {dlist_rows} dihedrals");
        Ok(Self::shared(Arc::new(model), rest, what))
    }

    /// Number of degrees of freedom, `3 nnode`.
    #[getter]
    fn ndof(&self) -> usize {
        self.inner.ndof()
    }

    /// Number of nodes.
    #[getter]
    fn nnode(&self) -> usize {
        self.inner.nnode()
    }

    /// Number of threads evaluation uses (see `set_threads`).
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads()
    }

    /// Names of the energy terms, in order (e.g. `["membrane", "hinge"]`).
    #[getter]
    fn terms(&self) -> Vec<&'static str> {
        self.inner.terms().iter().map(|t| t.name()).collect()
    }

    /// Rest coordinates, shape `(ndof,)`, node-major (a new array).
    fn rest_coordinates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        match &self.rest {
            Some(r) => Ok(to_numpy(py, r.clone())),
            None => Err(value_error(
                "this model has no rest coordinates (the legacy init takes none): pass coordinates= to Model.legacy",
            )),
        }
    }

    /// Total energy at `x` (shape `(ndof,)`).
    fn energy(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x = float_vector(x, "x", self.inner.ndof(), "ndof")?;
        let xs = x.as_slice()?;
        let model = &*self.inner;
        run(py, || model.energy(xs))
    }

    /// `(energy, gradient)` at `x`; the gradient is a new `(ndof,)` array.
    /// Usable as `scipy.optimize.minimize(m.energy_gradient, x0, jac=True)`.
    fn energy_gradient<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
        let x = float_vector(x, "x", self.inner.ndof(), "ndof")?;
        let xs = x.as_slice()?;
        let model = &*self.inner;
        let (e, g) = run(py, || {
            let mut g = dsm::error::try_vec("the gradient", model.ndof(), 0.0)?;
            let e = model.energy_gradient(xs, &mut g)?;
            Ok((e, g))
        })?;
        Ok((e, to_numpy(py, g)))
    }

    /// Alias of `energy_gradient` for pele-style callers.
    #[pyo3(name = "getEnergyGradient")]
    fn get_energy_gradient<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
        self.energy_gradient(py, x)
    }

    /// The exact Hessian at `x` as a `scipy.sparse.csc_array` of shape
    /// `(ndof, ndof)`: both triangles stored, rows sorted, the model's
    /// node-blocked pattern (the same for every `x`).
    fn hessian<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let x = float_vector(x, "x", self.inner.ndof(), "ndof")?;
        self.hessian_csc(py, x.as_slice()?)?.into_scipy(py)
    }

    /// `H(x) p` without forming `H` (a new `(ndof,)` array): scipy's `hessp`.
    fn hessp<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        p: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.inner.ndof();
        let x = float_vector(x, "x", n, "ndof")?;
        let p = float_vector(p, "p", n, "ndof")?;
        let (xs, ps) = (x.as_slice()?, p.as_slice()?);
        let model = &*self.inner;
        let out = run(py, || {
            let mut out = dsm::error::try_vec("the Hessian-vector product", n, 0.0)?;
            model.hessian_vector_product(xs, ps, &mut out)?;
            Ok(out)
        })?;
        Ok(to_numpy(py, out))
    }

    /// Threads of energy and gradient evaluation (`0` = all cores; default 1).
    /// Hessians do not depend on it; energies differ from one thread only by
    /// rounding. Must be called before a `Problem` or scene shares the model.
    fn set_threads(&mut self, py: Python<'_>, n: usize) -> PyResult<()> {
        let Some(model) = Arc::get_mut(&mut self.inner) else {
            return Err(value_error(format!(
                "set_threads: this model is shared ({} other owners: a Problem or a scene); \
                 call set_threads before making a Problem from it",
                Arc::strong_count(&self.inner) - 1
            )));
        };
        run(py, move || model.set_threads(n))
    }

    fn __repr__(&self) -> String {
        format!(
            "dsm.Model({}; nnode={}, terms={:?}, threads={})",
            self.what,
            self.inner.nnode(),
            self.terms(),
            self.inner.threads()
        )
    }
}

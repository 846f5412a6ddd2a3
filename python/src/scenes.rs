//! The thesis's scenes from the keys of their TOML scene files, and the
//! protocols the `dsm` CLI runs over them (`dsm cap`, `dsm lame --buckling`,
//! `dsm cylinder buckling`), returning the CSV columns' fields.
//!
//! Keys go through the library's own scene parser: a Python dict (over the
//! contents of an optional scene file) is written as TOML and read by
//! `dsm::scenes::from_toml_str`, so an unknown key, a value of the wrong type
//! and a value out of range give the same messages as `dsm cap --scene FILE`.

use std::sync::Arc;

use dsm::progress::{Progress, Silent};
use dsm::scenes::cap::{self, Cap, CapScene};
use dsm::scenes::cylinder::{buckling as cyl_buckling, Cylinder, CylinderScene};
use dsm::scenes::lame::{buckling as lame_buckling, Lame, LameScene};
use dsm::solve::Objective;
use dsm::DsmError;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::de::DeserializeOwned;

use crate::arrays::{float_vector, to_numpy};
use crate::errors::{run, to_py, type_error};
use crate::model::PyModel;
use crate::problem::{PyProblem, Source};

/// A Python value as a TOML value (`None` is handled by the caller: key unset).
fn toml_value(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(toml_table(d, key)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<_>> = v.try_iter()?.map(|x| toml_value(&x?, key)).collect();
        return Ok(toml::Value::Array(items?));
    }
    // numpy scalars and the like: as a float, if they are numbers
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    Err(type_error(format!(
        "scene key `{key}`: a {} is not a scene value (bool, int, float, str, dict, list)",
        v.get_type().name()?
    )))
}

fn toml_table(d: &Bound<'_, PyDict>, prefix: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let k: String = k
            .extract()
            .map_err(|_| type_error("scene keys must be strings"))?;
        let full = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        if !v.is_none() {
            t.insert(k, toml_value(&v, &full)?);
        }
    }
    Ok(t)
}

/// Overlays `keys` on `base` (tables merged key by key; `None` removes a key).
fn overlay(base: &mut toml::Table, keys: &Bound<'_, PyDict>, prefix: &str) -> PyResult<()> {
    for (k, v) in keys.iter() {
        let k: String = k
            .extract()
            .map_err(|_| type_error("scene keys must be strings"))?;
        let full = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        if v.is_none() {
            base.remove(&k);
            continue;
        }
        match (base.get_mut(&k), v.cast::<PyDict>()) {
            (Some(toml::Value::Table(sub)), Ok(d)) => overlay(sub, d, &full)?,
            _ => {
                base.insert(k, toml_value(&v, &full)?);
            }
        }
    }
    Ok(())
}

/// The scene description from an optional scene file overlaid with `keys`
/// (validated by the caller's `build`).
fn scene<T: DeserializeOwned>(
    path: Option<std::path::PathBuf>,
    keys: Option<&Bound<'_, PyDict>>,
    what: &str,
) -> PyResult<T> {
    let mut table = match &path {
        Some(p) => {
            let text = dsm::io::read_text(p).map_err(to_py)?;
            toml::from_str::<toml::Table>(&text).map_err(|e| {
                to_py(DsmError::invalid(format!(
                    "{}: {}",
                    p.display(),
                    e.to_string().trim_end()
                )))
            })?
        }
        None => toml::Table::new(),
    };
    if let Some(k) = keys {
        overlay(&mut table, k, "")?;
    }
    let text =
        toml::to_string(&table).map_err(|e| to_py(DsmError::invalid(format!("{what}: {e}"))))?;
    let source = match &path {
        Some(p) => format!("{what} ({} and keyword arguments)", p.display()),
        None => format!("{what} keyword arguments"),
    };
    dsm::scenes::from_toml_str(&text, &source).map_err(to_py)
}

/// A Python `Model` and `Problem` over a scene's problem.
fn wrap(
    py: Python<'_>,
    source: Source,
    rest: Vec<f64>,
    what: &str,
) -> PyResult<(Py<PyModel>, Py<PyProblem>)> {
    let model = match &source {
        Source::Own(p) => p.model().clone(),
        Source::Cap(c) => c.problem.model().clone(),
        Source::Lame(l) => l.problem.model().clone(),
        Source::Cylinder(c) => c.problem().model().clone(),
    };
    let model = Py::new(py, PyModel::shared(model, Some(rest), what.to_string()))?;
    let problem = Py::new(py, PyProblem::from_source(source, model.clone_ref(py)))?;
    Ok((model, problem))
}

/// Progress notes on stderr (`verbose=True`), else nothing.
struct Notes;

impl Progress for Notes {
    fn note(&self, message: &str) {
        eprintln!("dsm: {message}");
    }
}

fn progress(verbose: bool) -> &'static dyn Progress {
    if verbose {
        &Notes
    } else {
        &Silent
    }
}

/// The spherical cap of thesis §3.3 (`dsm.scenes.cap(...)`).
#[pyclass(name = "Cap", module = "dsm.scenes")]
pub struct PyCap {
    cap: Arc<Cap>,
    #[pyo3(get)]
    model: Py<PyModel>,
    #[pyo3(get)]
    problem: Py<PyProblem>,
}

#[pymethods]
impl PyCap {
    /// The natural (rest) state on the free DOFs, `(dim,)`.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let cap = &*self.cap;
        Ok(to_numpy(py, run(py, || Ok(cap.natural()))?))
    }
    /// Shell thickness t (length).
    #[getter]
    fn thickness(&self) -> f64 {
        self.cap.thickness
    }
    /// Cap height R (1 − cos α) (length).
    #[getter]
    fn height(&self) -> f64 {
        self.cap.height
    }
    /// 0-based apex node.
    #[getter]
    fn apex(&self) -> usize {
        self.cap.apex
    }
    /// 0-based boundary nodes, in azimuthal order.
    #[getter]
    fn boundary(&self) -> Vec<usize> {
        self.cap.boundary.clone()
    }
    /// The mesh triangles, 0-based `(ntri, 3)` as a list of triples.
    #[getter]
    fn triangles(&self) -> Vec<[usize; 3]> {
        self.cap.mesh.triangles.clone()
    }
    /// The force scale of the library's stopping tests (`1e-8 E t h`).
    #[getter]
    fn gtol(&self) -> f64 {
        self.cap.gtol()
    }
    /// The natural state mirrored through the base plane (z → −z), free
    /// DOFs: a start for the inverted state.
    fn mirrored<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let cap = &*self.cap;
        Ok(to_numpy(py, run(py, || Ok(cap.mirrored()))?))
    }
    /// Apex height z of the free-DOF state `y`.
    fn apex_z(&self, py: Python<'_>, y: &Bound<'_, PyAny>) -> PyResult<f64> {
        let y = float_vector(y, "y", self.cap.problem.dim(), "dim")?;
        let (cap, ys) = (&*self.cap, y.as_slice()?);
        run(py, || cap.apex_z(ys))
    }
    /// The library's relaxation (Newton to `gtol`, as `dsm cap` relaxes) from
    /// `y0`: a dict `x` (free DOFs), `energy`, `iterations`, `converged`, `grad_max`.
    fn relax<'py>(&self, py: Python<'py>, y0: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let y = float_vector(y0, "y0", self.cap.problem.dim(), "dim")?;
        let ys = y.as_slice()?;
        let cap = &*self.cap;
        let r = run(py, || cap.minimise(ys))?;
        min_dict(py, r)
    }
    fn __repr__(&self) -> String {
        let s = &self.cap.scene;
        format!(
            "dsm.scenes.Cap(alpha={}, lambda_d={}, t={:.6}, nnode={}, dim={})",
            s.alpha,
            s.lambda_d,
            self.cap.thickness,
            self.cap.mesh.nnode(),
            self.cap.problem.dim()
        )
    }
}

fn min_dict(py: Python<'_>, r: dsm::solve::MinResult) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("converged", r.converged())?;
    d.set_item("grad_max", r.grad_max())?;
    d.set_item("energy", r.energy)?;
    d.set_item("iterations", r.iterations)?;
    d.set_item("reason", format!("{:?}", r.reason))?;
    d.set_item("x", to_numpy(py, r.x))?;
    Ok(d)
}

/// `dsm.scenes.cap(path=None, **keys)` (see the Python wrapper).
#[pyfunction]
#[pyo3(signature = (path = None, keys = None))]
pub fn cap_scene(
    py: Python<'_>,
    path: Option<std::path::PathBuf>,
    keys: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyCap> {
    let s: CapScene = scene(path, keys, "dsm.scenes.cap")?;
    let cap = Arc::new(run(py, move || s.build())?);
    let rest = cap.problem.reference().to_vec();
    let (model, problem) = wrap(py, Source::Cap(cap.clone()), rest, "cap scene")?;
    Ok(PyCap {
        cap,
        model,
        problem,
    })
}

/// `dsm cap` on one scene: the fields of a `cap.csv` row, the indentation
/// curve (`indentation_<tag>.csv` columns), the band of each path method
/// (`path_<tag>_<method>.csv` columns) and the natural, transition and
/// inverted states (free DOFs).
#[pyfunction]
#[pyo3(signature = (path = None, keys = None, verbose = false))]
pub fn run_cap<'py>(
    py: Python<'py>,
    path: Option<std::path::PathBuf>,
    keys: Option<&Bound<'py, PyDict>>,
    verbose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s: CapScene = scene(path, keys, "dsm.scenes.run_cap")?;
    // everything that needs the built cap is computed here, the interpreter released
    let (r, natural, apex) = run(py, move || {
        let (cap, r) = cap::run(&s, progress(verbose))?;
        let mut apex = Vec::new();
        if let Some(t) = &r.transition {
            for m in [&t.neb, &t.string].into_iter().flatten() {
                let z: dsm::Result<Vec<f64>> =
                    m.path.images.iter().map(|y| cap.apex_z(y)).collect();
                apex.push(z?);
            }
        }
        Ok((r, cap.natural(), apex))
    })?;
    let mut apex = apex.into_iter();
    let d = PyDict::new(py);
    d.set_item("alpha", r.scene.alpha)?;
    d.set_item("lambda_d", r.scene.lambda_d)?;
    d.set_item("thickness", r.thickness)?;
    d.set_item("nodes", r.nodes)?;
    d.set_item("regime", r.regime())?;
    d.set_item("max_indent_force", r.max_force)?;
    d.set_item("released_apex_z", r.release.apex_z)?;
    let none = py.None();
    let (mut barrier, mut neb_b, mut str_b) =
        (none.clone_ref(py), none.clone_ref(py), none.clone_ref(py));
    let (mut neb_i, mut str_i, mut rollbacks, mut pushes, mut neg) = (
        none.clone_ref(py),
        none.clone_ref(py),
        none.clone_ref(py),
        none.clone_ref(py),
        none.clone_ref(py),
    );
    let paths = PyDict::new(py);
    let mut transition_state = none.clone_ref(py);
    if let Some(t) = &r.transition {
        // a barrier stays None when its method did not converge, as the CSV leaves it empty
        let conv = |m: &Option<dsm::path::pipeline::MethodReport>| {
            m.as_ref()
                .filter(|m| m.path.converged)
                .map(|m| m.path.barrier)
        };
        barrier = t.barrier().into_pyobject(py)?.unbind();
        neb_b = conv(&t.neb).into_pyobject(py)?.unbind();
        str_b = conv(&t.string).into_pyobject(py)?.unbind();
        neb_i = t
            .neb
            .as_ref()
            .map(|m| m.path.iterations)
            .into_pyobject(py)?
            .unbind();
        str_i = t
            .string
            .as_ref()
            .map(|m| m.path.iterations)
            .into_pyobject(py)?
            .unbind();
        let methods = [t.neb.as_ref(), t.string.as_ref()];
        rollbacks = methods
            .iter()
            .flatten()
            .map(|m| m.path.rollbacks)
            .sum::<usize>()
            .into_pyobject(py)?
            .into_any()
            .unbind();
        pushes = methods
            .iter()
            .flatten()
            .map(|m| m.pushes)
            .sum::<usize>()
            .into_pyobject(py)?
            .into_any()
            .unbind();
        neg = t.saddle.negative.into_pyobject(py)?.into_any().unbind();
        for (name, m) in [("neb", &t.neb), ("string", &t.string)] {
            if let Some(m) = m {
                let p = PyDict::new(py);
                p.set_item("image", (0..m.path.images.len()).collect::<Vec<_>>())?;
                p.set_item("arc_length", m.path.arc_length.clone())?;
                p.set_item("s_l1", m.path.s_l1.clone())?;
                p.set_item("energy", m.path.energies.clone())?;
                p.set_item("apex_z", apex.next().unwrap_or_default())?;
                p.set_item("converged", m.path.converged)?;
                p.set_item("ts_index", m.path.ts_index)?;
                paths.set_item(name, p)?;
            }
        }
        let ts = &t.checked().path;
        transition_state = to_numpy(py, ts.images[ts.ts_index].clone())
            .into_any()
            .unbind();
    }
    d.set_item("barrier", barrier)?;
    d.set_item("neb_barrier", neb_b)?;
    d.set_item("string_barrier", str_b)?;
    d.set_item("neb_iterations", neb_i)?;
    d.set_item("string_iterations", str_i)?;
    d.set_item("rollbacks", rollbacks)?;
    d.set_item("pushes", pushes)?;
    d.set_item("ts_negative_eigenvalues", neg)?;
    d.set_item("seconds", r.seconds.total)?;
    let ind = PyDict::new(py);
    ind.set_item(
        "travel",
        r.samples.iter().map(|s| s.travel).collect::<Vec<_>>(),
    )?;
    ind.set_item(
        "apex_z",
        r.samples.iter().map(|s| s.apex_z).collect::<Vec<_>>(),
    )?;
    ind.set_item(
        "force",
        r.samples.iter().map(|s| s.force).collect::<Vec<_>>(),
    )?;
    ind.set_item(
        "elastic_energy",
        r.samples.iter().map(|s| s.energy).collect::<Vec<_>>(),
    )?;
    ind.set_item(
        "converged",
        r.samples.iter().map(|s| s.converged).collect::<Vec<_>>(),
    )?;
    d.set_item("indentation", ind)?;
    d.set_item("paths", paths)?;
    d.set_item("natural", to_numpy(py, natural))?;
    d.set_item("transition_state", transition_state)?;
    d.set_item("inverted", to_numpy(py, r.release.state.clone()))?;
    Ok(d)
}

/// The Lamé setup of thesis Chapter 4 (`dsm.scenes.lame(...)`).
#[pyclass(name = "Lame", module = "dsm.scenes")]
pub struct PyLame {
    lame: Arc<Lame>,
    #[pyo3(get)]
    model: Py<PyModel>,
    #[pyo3(get)]
    problem: Py<PyProblem>,
}

#[pymethods]
impl PyLame {
    /// The rest (flat, unloaded) state on the free DOFs, `(dim,)`.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let lame = &*self.lame;
        Ok(to_numpy(py, run(py, || Ok(lame.problem.reference_free()))?))
    }
    /// The mesh triangles, 0-based.
    #[getter]
    fn triangles(&self) -> Vec<[usize; 3]> {
        self.lame.mesh.triangles.clone()
    }
    /// `f·X` of the edge loads at rest: `problem.energy(y) + load_offset`
    /// is the thesis's total energy (work measured from rest).
    #[getter]
    fn load_offset(&self, py: Python<'_>) -> PyResult<f64> {
        let lame = &*self.lame;
        run(py, || Ok(lame.load_offset()))
    }
    fn __repr__(&self) -> String {
        format!(
            "dsm.scenes.Lame(nnode={}, dim={})",
            self.lame.nnode(),
            self.lame.problem.dim()
        )
    }
}

/// `dsm.scenes.lame(path=None, **keys)`.
#[pyfunction]
#[pyo3(signature = (path = None, keys = None))]
pub fn lame_scene(
    py: Python<'_>,
    path: Option<std::path::PathBuf>,
    keys: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyLame> {
    let s: LameScene = scene(path, keys, "dsm.scenes.lame")?;
    let lame = Arc::new(run(py, move || Lame::build(&s))?);
    let rest = lame.rest();
    let (model, problem) = wrap(py, Source::Lame(lame.clone()), rest, "Lamé scene")?;
    Ok(PyLame {
        lame,
        model,
        problem,
    })
}

/// `dsm lame --buckling`: the fields of its CSV row (critical load factor
/// `None` when the sheet is stable up to the largest factor tried, as the
/// CLI's `inf`), plus the flat state's total energy and Newton iterations.
#[pyfunction]
#[pyo3(signature = (path = None, keys = None, verbose = false))]
pub fn run_lame_buckling<'py>(
    py: Python<'py>,
    path: Option<std::path::PathBuf>,
    keys: Option<&Bound<'py, PyDict>>,
    verbose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s: LameScene = scene(path, keys, "dsm.scenes.run_lame_buckling")?;
    let built = s.clone();
    let (rep, flat) = run(py, move || {
        let lame = Lame::build(&built)?;
        let flat = lame.flat_state(progress(verbose))?;
        let rep = lame_buckling::analyse(&lame, &flat, &Default::default(), progress(verbose))?;
        Ok((rep, flat))
    })?;
    let d = PyDict::new(py);
    d.set_item("r_in", s.r_in)?;
    d.set_item("r_out", s.r_out)?;
    d.set_item("bending", s.bending)?;
    d.set_item("stretching", s.stretching)?;
    d.set_item("gamma_in", s.gamma_in)?;
    d.set_item("gamma_out", s.gamma_out)?;
    d.set_item("substrate", s.substrate)?;
    d.set_item("nodes", rep.nodes)?;
    d.set_item("critical_load_factor", rep.critical_load_factor)?;
    d.set_item(
        "wrinkle_number",
        rep.critical_mode.as_ref().map_or(0, |m| m.wrinkle_number),
    )?;
    d.set_item("flat_total_energy", flat.total_energy)?;
    d.set_item("flat_iterations", flat.iterations)?;
    Ok(d)
}

/// The axially compressed cylinder of thesis §3.4 (`dsm.scenes.cylinder(...)`).
#[pyclass(name = "Cylinder", module = "dsm.scenes")]
pub struct PyCylinder {
    cyl: Arc<Cylinder>,
    #[pyo3(get)]
    model: Py<PyModel>,
    #[pyo3(get)]
    problem: Py<PyProblem>,
}

#[pymethods]
impl PyCylinder {
    /// The affinely compressed state on the free DOFs (the library's start
    /// for the unbuckled state), `(dim,)`.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let cyl = &*self.cyl;
        Ok(to_numpy(py, run(py, || Ok(cyl.affine_state()))?))
    }
    /// Dihedral constant `kb`: energies over it are the thesis's `E_r`.
    #[getter]
    fn kb(&self) -> f64 {
        self.cyl.kb
    }
    /// Nodes per ring and rings.
    #[getter]
    fn mesh_size(&self) -> (usize, usize) {
        (self.cyl.n_around, self.cyl.n_along)
    }
    /// The mesh triangles, 0-based.
    #[getter]
    fn triangles(&self) -> Vec<[usize; 3]> {
        self.cyl.mesh.triangles.clone()
    }
    /// The library's relaxation (Newton to its gtol) from `y0`, as a dict like `Cap.relax`.
    fn relax<'py>(&self, py: Python<'py>, y0: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let y = float_vector(y0, "y0", self.cyl.problem().dim(), "dim")?;
        let ys = y.as_slice()?;
        let cyl = &*self.cyl;
        let r = run(py, || cyl.minimise(ys))?;
        min_dict(py, r)
    }
    fn __repr__(&self) -> String {
        format!(
            "dsm.scenes.Cylinder(lambda={}, {} x {} nodes, dim={})",
            self.cyl.lambda(),
            self.cyl.n_around,
            self.cyl.n_along,
            self.cyl.problem().dim()
        )
    }
}

/// `dsm.scenes.cylinder(path=None, **keys)`.
#[pyfunction]
#[pyo3(signature = (path = None, keys = None))]
pub fn cylinder_scene(
    py: Python<'_>,
    path: Option<std::path::PathBuf>,
    keys: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyCylinder> {
    let s: CylinderScene = scene(path, keys, "dsm.scenes.cylinder")?;
    let cyl = Arc::new(run(py, move || s.build())?);
    let rest = cyl.mesh.coordinates();
    let (model, problem) = wrap(py, Source::Cylinder(cyl.clone()), rest, "cylinder scene")?;
    Ok(PyCylinder {
        cyl,
        model,
        problem,
    })
}

/// `dsm cylinder buckling`: the fields of its CSV row (`aspect, rt, nodes,
/// critical_lambda, classical_lambda`), the bracket and every sample.
#[pyfunction]
#[pyo3(signature = (path = None, keys = None, verbose = false))]
pub fn run_cylinder_buckling<'py>(
    py: Python<'py>,
    path: Option<std::path::PathBuf>,
    keys: Option<&Bound<'py, PyDict>>,
    verbose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s: CylinderScene = scene(path, keys, "dsm.scenes.run_cylinder_buckling")?;
    let r = run(py, move || {
        cyl_buckling::critical_lambda(&s, &Default::default(), progress(verbose))
    })?;
    let d = PyDict::new(py);
    d.set_item("aspect", r.aspect)?;
    d.set_item("rt", r.rt)?;
    d.set_item("nodes", r.nodes)?;
    d.set_item("critical_lambda", r.critical_lambda)?;
    d.set_item("classical_lambda", r.classical_lambda)?;
    d.set_item("bracket", r.bracket)?;
    let samples = PyList::empty(py);
    for x in &r.samples {
        let e = PyDict::new(py);
        e.set_item("lambda", x.lambda)?;
        e.set_item("stable", x.stable)?;
        e.set_item("eigenvalue", x.eigenvalue)?;
        e.set_item("energy_r", x.energy_r)?;
        samples.append(e)?;
    }
    d.set_item("samples", samples)?;
    Ok(d)
}

//! `dsm._dsm`: the compiled part of the Python package `dsm` (PyO3).
//!
//! The public Python names are re-exported by `python/dsm/*.py`; this module
//! holds the classes over the library (`Model`, `Problem`, the scenes, the
//! landscape database) and the protocol runners. Every call into the library
//! releases the interpreter and catches panics ([`errors::run`]).

mod arrays;
mod csc;
mod errors;
mod landscape;
mod model;
mod problem;
mod scenes;

use pyo3::prelude::*;

#[pymodule]
fn _dsm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::PyModel>()?;
    m.add_class::<problem::PyProblem>()?;
    m.add_class::<landscape::PyDatabase>()?;
    m.add_class::<scenes::PyCap>()?;
    m.add_class::<scenes::PyLame>()?;
    m.add_class::<scenes::PyCylinder>()?;
    m.add_function(wrap_pyfunction!(scenes::cap_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scenes::lame_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scenes::cylinder_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scenes::run_cap, m)?)?;
    m.add_function(wrap_pyfunction!(scenes::run_lame_buckling, m)?)?;
    m.add_function(wrap_pyfunction!(scenes::run_cylinder_buckling, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

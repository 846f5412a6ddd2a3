//! `dsm.landscape.Database`: the library's energy-landscape database, read
//! from its directory, and its disconnectivity graph.

use std::collections::BTreeSet;
use std::path::PathBuf;

use dsm::landscape::disconnectivity::{build, ClusterKey, GraphOptions};
use dsm::landscape::{Database, StateKind};
use numpy::PyArray1;
use pyo3::exceptions::PyFileNotFoundError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::to_numpy;
use crate::errors::{run, value_error};

/// An energy-landscape database directory (`minima.csv`,
/// `transition_states.csv`, `attempts.csv`, `states/`).
#[pyclass(name = "_Database", module = "dsm.landscape")]
pub struct PyDatabase {
    db: Database,
}

/// Union of the extra column names, in name order.
fn extra_names<'a>(
    maps: impl Iterator<Item = &'a std::collections::BTreeMap<String, f64>>,
) -> Vec<String> {
    let names: BTreeSet<&String> = maps.flat_map(|m| m.keys()).collect();
    names.into_iter().cloned().collect()
}

#[pymethods]
impl PyDatabase {
    /// Opens the database in the existing directory `path` for reading only
    /// (`Database::open_read_only`): no writer's lock is taken and nothing
    /// is created or written, so this works while a survey writes to it.
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        if !path.is_dir() {
            return Err(PyFileNotFoundError::new_err(format!(
                "{}: no such landscape database directory",
                path.display()
            )));
        }
        let db = run(py, move || Database::open_read_only(&path))?;
        Ok(Self { db })
    }

    /// The directory.
    #[getter]
    fn path(&self) -> PathBuf {
        self.db.dir().to_path_buf()
    }

    /// The minima as columns (`minima.csv`'s: fixed, then the extra ones in
    /// name order; NaN where a minimum has no value for an extra column),
    /// and the extra column names.
    fn minima_columns<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyDict>, Vec<String>)> {
        let m = self.db.minima();
        let d = PyDict::new(py);
        d.set_item("id", m.iter().map(|r| r.id).collect::<Vec<_>>())?;
        d.set_item("energy_r", m.iter().map(|r| r.energy_r).collect::<Vec<_>>())?;
        d.set_item(
            "label",
            m.iter().map(|r| r.label.clone()).collect::<Vec<_>>(),
        )?;
        d.set_item("rows", m.iter().map(|r| r.rows).collect::<Vec<_>>())?;
        d.set_item("dimples", m.iter().map(|r| r.dimples).collect::<Vec<_>>())?;
        d.set_item(
            "negative_eigenvalues",
            m.iter().map(|r| r.negative_eigenvalues).collect::<Vec<_>>(),
        )?;
        d.set_item("energy", m.iter().map(|r| r.energy).collect::<Vec<_>>())?;
        let extra = extra_names(m.iter().map(|r| &r.extra));
        for name in &extra {
            let col: Vec<f64> = m
                .iter()
                .map(|r| r.extra.get(name).copied().unwrap_or(f64::NAN))
                .collect();
            d.set_item(name, col)?;
        }
        Ok((d, extra))
    }

    /// The transition states as columns (`transition_states.csv`'s), and the extra column names.
    fn transition_states_columns<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyDict>, Vec<String>)> {
        let t = self.db.transition_states();
        let d = PyDict::new(py);
        d.set_item("id", t.iter().map(|r| r.id).collect::<Vec<_>>())?;
        d.set_item("min_a", t.iter().map(|r| r.min_a).collect::<Vec<_>>())?;
        d.set_item("min_b", t.iter().map(|r| r.min_b).collect::<Vec<_>>())?;
        d.set_item("energy_r", t.iter().map(|r| r.energy_r).collect::<Vec<_>>())?;
        d.set_item(
            "negative_eigenvalues",
            t.iter().map(|r| r.negative_eigenvalues).collect::<Vec<_>>(),
        )?;
        d.set_item("energy", t.iter().map(|r| r.energy).collect::<Vec<_>>())?;
        d.set_item(
            "path_length",
            t.iter().map(|r| r.path_length).collect::<Vec<_>>(),
        )?;
        d.set_item(
            "barrier_from_a",
            t.iter().map(|r| r.barrier_from_a).collect::<Vec<_>>(),
        )?;
        d.set_item(
            "barrier_from_b",
            t.iter().map(|r| r.barrier_from_b).collect::<Vec<_>>(),
        )?;
        let extra = extra_names(t.iter().map(|r| &r.extra));
        for name in &extra {
            let col: Vec<f64> = t
                .iter()
                .map(|r| r.extra.get(name).copied().unwrap_or(f64::NAN))
                .collect();
            d.set_item(name, col)?;
        }
        Ok((d, extra))
    }

    /// The attempts as columns (`attempts.csv`'s).
    fn attempts_columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = self.db.attempts();
        let d = PyDict::new(py);
        d.set_item("min_a", a.iter().map(|r| r.min_a).collect::<Vec<_>>())?;
        d.set_item("min_b", a.iter().map(|r| r.min_b).collect::<Vec<_>>())?;
        d.set_item(
            "outcome",
            a.iter().map(|r| r.outcome.clone()).collect::<Vec<_>>(),
        )?;
        Ok(d)
    }

    /// The coordinates of minimum (`kind = "minimum"`) or transition state
    /// (`"transition_state"`) `id`, read from `states/` now.
    fn load_state<'py>(
        &self,
        py: Python<'py>,
        kind: &str,
        id: i64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (kind, n) = match kind {
            "minimum" => (StateKind::Minimum, self.db.minima().len()),
            "transition_state" => (
                StateKind::TransitionState,
                self.db.transition_states().len(),
            ),
            other => {
                return Err(value_error(format!(
                    "kind = {other:?}: expected \"minimum\" or \"transition_state\""
                )))
            }
        };
        let id = usize::try_from(id)
            .ok()
            .filter(|&i| i < n)
            .ok_or_else(|| value_error(format!("{kind:?} id {id} is outside 0..{n}")))?;
        let db = &self.db;
        let x = run(py, || db.load_coordinates(kind, id))?;
        Ok(to_numpy(py, x))
    }

    /// Up to `count` lowest routes from minimum `from_` to minimum `to`
    /// that share no transition state
    /// (`dsm::landscape::barriers::distinct_routes`), lowest first, each a
    /// dict of `energy`, `saddle`, `minima` and `transition_states`.
    fn routes<'py>(
        &self,
        py: Python<'py>,
        from_: usize,
        to: usize,
        count: usize,
    ) -> PyResult<Bound<'py, PyList>> {
        let n = self.db.minima().len();
        for (name, id) in [("from_", from_), ("to", to)] {
            if id >= n {
                return Err(value_error(format!(
                    "{name} = {id}: minimum ids are 0..{n}"
                )));
            }
        }
        let out = PyList::empty(py);
        for r in dsm::landscape::barriers::distinct_routes(&self.db, &[from_], &[to], count) {
            let e = PyDict::new(py);
            e.set_item("energy", r.energy)?;
            e.set_item("saddle", r.saddle)?;
            e.set_item("minima", r.minima)?;
            e.set_item("transition_states", r.transition_states)?;
            out.append(e)?;
        }
        Ok(out)
    }

    /// The disconnectivity graph (`dsm::landscape::disconnectivity`) as a dict
    /// of `nodes`, `roots`, `levels`, `isolated`, `above_top` and `segments`.
    #[allow(clippy::too_many_arguments)] // the Python keyword arguments of GraphOptions
    #[pyo3(signature = (levels = 20, top = None, cluster_below = None, cluster_key = "dimples", include_isolated = false, centre_lowest = false))]
    fn graph<'py>(
        &self,
        py: Python<'py>,
        levels: usize,
        top: Option<f64>,
        cluster_below: Option<f64>,
        cluster_key: &str,
        include_isolated: bool,
        centre_lowest: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let key = match cluster_key {
            "dimples" => ClusterKey::Dimples,
            "label" => ClusterKey::Label,
            "any" => ClusterKey::Any,
            other => {
                return Err(value_error(format!(
                    "cluster_key = {other:?}: expected \"dimples\", \"label\" or \"any\""
                )))
            }
        };
        // `..Default::default()`: options the library may add later keep their defaults
        #[allow(clippy::needless_update)]
        let opts = GraphOptions {
            levels,
            top,
            cluster_below,
            cluster_key: key,
            include_isolated,
            centre_lowest,
            ..Default::default()
        };
        let db = &self.db;
        let (g, segments) = run(py, || {
            let g = build(db, &opts)?;
            let segments = g.segments();
            Ok((g, segments))
        })?;
        let d = PyDict::new(py);
        let nodes = PyList::empty(py);
        for n in &g.nodes {
            let e = PyDict::new(py);
            e.set_item("top", n.top)?;
            e.set_item("bottom", n.bottom)?;
            e.set_item("x", n.x)?;
            e.set_item("parent", n.parent)?;
            e.set_item("children", n.children.clone())?;
            e.set_item("minima", n.minima.clone())?;
            e.set_item("minimum", n.minimum)?;
            nodes.append(e)?;
        }
        d.set_item("nodes", nodes)?;
        d.set_item("roots", g.roots.clone())?;
        let lv = PyList::empty(py);
        for l in &g.levels {
            let e = PyDict::new(py);
            e.set_item("energy", l.energy)?;
            e.set_item("basins", l.basins.clone())?;
            lv.append(e)?;
        }
        d.set_item("levels", lv)?;
        d.set_item("isolated", g.isolated.clone())?;
        d.set_item("above_top", g.above_top.clone())?;
        let segs = PyList::empty(py);
        for s in segments {
            segs.append((s.from, s.to, s.minimum))?;
        }
        d.set_item("segments", segs)?;
        Ok(d)
    }
}

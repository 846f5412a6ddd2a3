//! numpy arrays in and out.
//!
//! Inputs: a C-contiguous `float64` array is borrowed as it is (no copy);
//! any other array of real numbers (another float or integer dtype, a
//! non-contiguous view, a list) is converted to a new contiguous `float64`
//! array first; complex, boolean, object and string arrays are refused with
//! `TypeError`, a wrong shape with `ValueError`. Outputs are new arrays that
//! own their data (a Rust `Vec` handed over without a copy).

use numpy::{
    PyArray1, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray1, PyUntypedArray,
    PyUntypedArrayMethods,
};

use crate::errors::{shape_error, type_error, value_error};
use pyo3::prelude::*;

/// `numpy.asarray(obj)`, as an array of any dtype.
fn as_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyUntypedArray>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.getattr("asarray")?.call1((obj,)).map_err(|e| {
        type_error(format!(
            "{what} must be an array of real numbers ({})",
            e.value(py)
        ))
    })?;
    Ok(arr.cast_into::<PyUntypedArray>()?)
}

/// Refuses dtypes that are not real numbers; `ints` says whether integers are acceptable.
fn check_kind(
    arr: &Bound<'_, PyUntypedArray>,
    what: &str,
    ints: bool,
    floats: bool,
) -> PyResult<()> {
    let kind = arr.dtype().kind();
    let ok = match kind {
        b'f' => floats,
        b'i' | b'u' => ints,
        _ => false,
    };
    if ok {
        return Ok(());
    }
    let want = match (ints, floats) {
        (true, true) => "real numbers (a float or integer dtype)",
        (true, false) => "integers",
        _ => "floats",
    };
    Err(type_error(format!(
        "{what} must be an array of {want}, got dtype {}",
        arr.dtype().str()?
    )))
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A 1-D `float64` vector, borrowed when it already is one (C-contiguous),
/// converted otherwise; `len` is the required length (`len_name` names it in
/// the message, e.g. `"ndof"`).
pub fn float_vector<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    len: usize,
    len_name: &str,
) -> PyResult<PyReadonlyArray1<'py, f64>> {
    let arr: Bound<'py, PyArray1<f64>> = match obj.cast::<PyArray1<f64>>() {
        Ok(a) if a.is_c_contiguous() => a.clone(),
        _ => {
            let any = as_array(obj, what)?;
            check_kind(&any, what, true, true)?;
            if any.ndim() != 1 {
                return Err(shape_error(format!(
                    "{what} has shape {}, expected ({len},) = ({len_name},) (node-major x[3 i + d]; use .ravel())",
                    shape_text(any.shape())
                )));
            }
            let np = obj.py().import("numpy")?;
            np.getattr("ascontiguousarray")?
                .call1((any, np.getattr("float64")?))?
                .cast_into::<PyArray1<f64>>()?
        }
    };
    if arr.len() != len {
        return Err(shape_error(format!(
            "{what} has shape ({},), expected ({len},) = ({len_name},)",
            arr.len()
        )));
    }
    arr.try_readonly()
        .map_err(|e| value_error(format!("{what} cannot be read: {e}")))
}

/// A 1-D float vector of any length, copied (small parameter arrays).
pub fn float_list(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let any = as_array(obj, what)?;
    check_kind(&any, what, true, true)?;
    if any.ndim() != 1 {
        return Err(shape_error(format!(
            "{what} has shape {}, expected a 1-D array",
            shape_text(any.shape())
        )));
    }
    let np = obj.py().import("numpy")?;
    let arr = np
        .getattr("ascontiguousarray")?
        .call1((any, np.getattr("float64")?))?
        .cast_into::<PyArray1<f64>>()?;
    Ok(arr.to_vec()?)
}

/// Integers as `i64`, any shape, in C (row-major) order, with the shape.
fn integers(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<i64>, Vec<usize>)> {
    let any = as_array(obj, what)?;
    let shape = any.shape().to_vec();
    let empty = shape.contains(&0);
    // an empty list comes out as float64: accept it as an empty integer array
    if !(empty && any.dtype().kind() == b'f') {
        check_kind(&any, what, true, false)?;
    }
    if any.dtype().kind() == b'u' && any.dtype().itemsize() >= 8 {
        // uint64 above i64::MAX would wrap: reject those entries by value
        let too_big: bool = obj
            .py()
            .import("numpy")?
            .getattr("any")?
            .call1((any.call_method1("__gt__", (i64::MAX as u64,))?,))?
            .extract()?;
        if too_big {
            return Err(value_error(format!(
                "{what} has an entry above {}",
                i64::MAX
            )));
        }
    }
    let np = obj.py().import("numpy")?;
    let flat = np
        .getattr("ascontiguousarray")?
        .call1((any.call_method0("ravel")?, np.getattr("int64")?))?
        .cast_into::<PyArray1<i64>>()?;
    Ok((flat.to_vec()?, shape))
}

/// A 1-D integer index array (e.g. DOF ids), copied.
pub fn index_list(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<i64>> {
    let (v, shape) = integers(obj, what)?;
    if shape.len() > 1 {
        return Err(shape_error(format!(
            "{what} has shape {}, expected a 1-D array of indices",
            shape_text(&shape)
        )));
    }
    Ok(v)
}

/// An integer matrix of `cols` columns (rows as the first axis, as a Fortran
/// `list(nrow, cols)`), returned column-major (Fortran order) with its row count.
pub fn int_matrix_column_major(
    obj: &Bound<'_, PyAny>,
    what: &str,
    cols: usize,
) -> PyResult<(Vec<i32>, usize)> {
    let (v, shape) = integers(obj, what)?;
    let (rows, c) = match shape.as_slice() {
        [r, c] => (*r, *c),
        [0] => (0, cols),
        s => {
            return Err(shape_error(format!(
                "{what} has shape {}, expected (n, {cols})",
                shape_text(s)
            )))
        }
    };
    if c != cols {
        return Err(shape_error(format!(
            "size({what}, 2) = {c}, expected {cols} (shape ({rows}, {c}))"
        )));
    }
    let mut out = Vec::with_capacity(v.len());
    for j in 0..cols {
        for i in 0..rows {
            let val = v[i * cols + j];
            let val = i32::try_from(val).map_err(|_| {
                value_error(format!(
                    "{what}({},{}) = {val} does not fit a Fortran integer (32 bits)",
                    i + 1,
                    j + 1
                ))
            })?;
            out.push(val);
        }
    }
    Ok((out, rows))
}

/// A new `float64` array owning `v`.
pub fn to_numpy(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

//! Sparse Hessians handed to Python as `scipy.sparse.csc_array`.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// CSC index arrays in the narrowest type scipy accepts for them.
enum Indices {
    I32(Vec<i32>, Vec<i32>),
    I64(Vec<i64>, Vec<i64>),
}

/// A square CSC matrix (0-based, sorted rows within each column), built
/// with the interpreter released and turned into scipy with it held.
pub struct Csc {
    n: usize,
    indices: Indices,
    values: Vec<f64>,
}

impl Csc {
    /// Copies the pattern (`n + 1` column pointers, `nnz` row indices) and takes the values.
    pub fn new(n: usize, col_ptr: &[usize], row_idx: &[usize], values: Vec<f64>) -> Self {
        // int32 when every index fits, as scipy itself would choose
        let small = row_idx.len() <= i32::MAX as usize && n <= i32::MAX as usize;
        let indices = if small {
            Indices::I32(
                col_ptr.iter().map(|&v| v as i32).collect(),
                row_idx.iter().map(|&v| v as i32).collect(),
            )
        } else {
            Indices::I64(
                col_ptr.iter().map(|&v| v as i64).collect(),
                row_idx.iter().map(|&v| v as i64).collect(),
            )
        };
        Self { n, indices, values }
    }

    /// `scipy.sparse.csc_array((values, row_idx, col_ptr), shape=(n, n))`; the
    /// arrays are new and owned by the matrix.
    pub fn into_scipy(self, py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
        let (indptr, indices) = match self.indices {
            Indices::I32(p, i) => (
                PyArray1::from_vec(py, p).into_any(),
                PyArray1::from_vec(py, i).into_any(),
            ),
            Indices::I64(p, i) => (
                PyArray1::from_vec(py, p).into_any(),
                PyArray1::from_vec(py, i).into_any(),
            ),
        };
        let data = PyArray1::from_vec(py, self.values);
        let kwargs = PyDict::new(py);
        kwargs.set_item("shape", (self.n, self.n))?;
        py.import("scipy.sparse")?
            .getattr("csc_array")?
            .call(((data, indices, indptr),), Some(&kwargs))
    }
}

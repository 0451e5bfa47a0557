//! numpy arrays in and out.
//!
//! In: a C-contiguous `float64` array is read in place (no copy); any other layout is
//! copied; integer and other float dtypes, and (nested) lists or tuples of numbers, are
//! converted to `float64` (a copy); complex, boolean, object and string dtypes are
//! refused with a `TypeError`. A wrong shape is a `ValueError` naming the argument, the
//! expected and the given shape.
//!
//! Out: new C-contiguous `float64` arrays the caller owns.

use numpy::ndarray::{Array, IxDyn};
use numpy::{PyArray, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// One dimension of an expected shape.
#[derive(Clone, Copy)]
pub(crate) enum Dim {
    /// Exactly this many.
    Is(usize),
    /// Any number, named in messages (`N`, the number of states of a batch).
    Any(&'static str),
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn expected_text(dims: &[Dim]) -> String {
    let parts: Vec<String> = dims
        .iter()
        .map(|d| match d {
            Dim::Is(n) => n.to_string(),
            Dim::Any(name) => name.to_string(),
        })
        .collect();
    match parts.as_slice() {
        [one] => format!("({one},)"),
        _ => format!("({})", parts.join(", ")),
    }
}

/// The values of an input array, row-major, and its shape.
pub(crate) struct Floats<'py> {
    /// Either the caller's own C-contiguous float64 array, read in place...
    array: Option<Bound<'py, PyArrayDyn<f64>>>,
    /// ...or a float64 copy.
    owned: Vec<f64>,
    pub shape: Vec<usize>,
}

impl Floats<'_> {
    pub fn as_slice(&self) -> &[f64] {
        match &self.array {
            // SAFETY: the array is C-contiguous float64 (checked in `floats`) and the GIL
            // is held for as long as `self` lives (`Bound<'py>`); no Python code runs
            // between this read and its use, so nothing writes to or resizes the array
            // meanwhile. Batch calls that release the GIL copy the values first
            // (`to_vec`).
            Some(a) => unsafe { a.as_slice().expect("checked contiguous") },
            None => &self.owned,
        }
    }
    /// Rows of the last dimension, for a 2-D input.
    pub fn rows(&self) -> usize {
        self.shape.first().copied().unwrap_or(0)
    }
}

/// Reads `obj` (argument `name`) as float64 values of shape `dims`.
pub(crate) fn floats<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dims: &[Dim],
) -> PyResult<Floats<'py>> {
    let py = obj.py();
    // The fast path: a float64 array in C order, read where it is.
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        check_shape(name, a.shape(), dims)?;
        let shape = a.shape().to_vec();
        if a.is_c_contiguous() {
            return Ok(Floats {
                array: Some(a.clone()),
                owned: Vec::new(),
                shape,
            });
        }
        let owned = a.readonly().as_array().iter().copied().collect();
        return Ok(Floats {
            array: None,
            owned,
            shape,
        });
    }
    let np = py.import("numpy")?;
    let arr = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => np
            .call_method1("asarray", (obj,))
            .map_err(|e| {
                PyTypeError::new_err(format!(
                    "{name}: expected an array of numbers, got {} ({e})",
                    type_name(obj)
                ))
            })?
            .cast_into::<PyUntypedArray>()
            .map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))?,
    };
    let kind = arr.dtype().getattr("kind")?.extract::<String>()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = arr.dtype().str()?.to_string();
        return Err(PyTypeError::new_err(format!(
            "{name}: expected float64 values (integer and float arrays are converted), \
             got dtype {dtype}"
        )));
    }
    check_shape(name, arr.shape(), dims)?;
    let converted = np
        .call_method1("ascontiguousarray", (&arr, "float64"))?
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))?;
    let shape = converted.shape().to_vec();
    let owned = converted.readonly().as_array().iter().copied().collect();
    Ok(Floats {
        array: None,
        owned,
        shape,
    })
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an object".into())
}

fn check_shape(name: &str, shape: &[usize], dims: &[Dim]) -> PyResult<()> {
    let fits = shape.len() == dims.len()
        && shape.iter().zip(dims).all(|(&s, d)| match d {
            Dim::Is(n) => s == *n,
            Dim::Any(_) => true,
        });
    if fits {
        return Ok(());
    }
    Err(PyValueError::new_err(format!(
        "{name}: expected shape {}, got shape {}",
        expected_text(dims),
        shape_text(shape)
    )))
}

/// A new float64 array of `shape` owning `values` (row-major).
pub(crate) fn array<'py>(
    py: Python<'py>,
    shape: &[usize],
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = Array::from_shape_vec(IxDyn(shape), values)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(PyArray::from_owned_array(py, a).into_any())
}

/// A new 1-D float64 array copied from `values`.
pub(crate) fn vector<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyAny> {
    PyArray::from_slice(py, values).into_any()
}

/// Appends a column-major `r × c` matrix to `out` in row-major order.
pub(crate) fn push_row_major(col_major: &[f64], r: usize, c: usize, out: &mut Vec<f64>) {
    for i in 0..r {
        for j in 0..c {
            out.push(col_major[j * r + i]);
        }
    }
}

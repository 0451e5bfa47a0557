//! `safetrack.sweep`, `sweep_cases`, `run_case` and `sweep_columns`: the sweeps of
//! `crates/sweep` from Python. The sweep file is parsed by `sweep::Spec::from_file`, the
//! cases are `Spec::case`'s, a case runs through `sweep::run::run_one` (validated and
//! run as `safetrack sweep` does it) and its row is the crate's `table::Row`, its columns
//! in `table::columns` order. Nothing of the sweep is re-implemented here.

use std::path::{Path, PathBuf};

use ::sweep::table::{columns, read_parquet, Cell, Row};
use ::sweep::{Options, Spec, SweepError};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PySlice};

use crate::error;

/// A sweep error as the package's exception, with the CLI's line: `MissingSweepFile` (a
/// `FileNotFoundError`) when the sweep file is not there (a FIFO or a folder is there:
/// `SweepError`, saying what it is), `ScenarioError` for the base scenario's own error,
/// `SweepError` (a `ValueError`) otherwise.
fn sweep_error(py: Python<'_>, e: &SweepError, path: &Path) -> PyErr {
    let class = match e {
        SweepError::Spec { .. } if !path.exists() => "MissingSweepFile",
        SweepError::Scenario(_) => "ScenarioError",
        _ => "SweepError",
    };
    error(py, class, e.to_string())
}

fn load(py: Python<'_>, path: &Path) -> PyResult<Spec> {
    py.detach(|| Spec::from_file(path))
        .map_err(|e| sweep_error(py, &e, path))
}

/// A TOML value as the Python value `json.loads` gives for it.
fn py_value<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).expect("a TOML value is JSON");
    py.import("json")?.call_method1("loads", (text,))
}

fn set_cell(d: &Bound<'_, PyDict>, name: &str, cell: &Cell) -> PyResult<()> {
    match cell {
        Cell::Null => d.set_item(name, d.py().None()),
        Cell::Bool(b) => d.set_item(name, *b),
        Cell::Int(i) => d.set_item(name, *i),
        Cell::Float(x) => d.set_item(name, *x),
        Cell::Str(s) => d.set_item(name, s),
    }
}

/// A row as a dict, its keys in the table's column order (`names`); a column the row
/// lacks is None, as a missing cell reads from the table.
fn row_dict<'py>(py: Python<'py>, row: &Row, names: &[String]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for n in names {
        set_cell(&d, n, row.get(n).unwrap_or(&Cell::Null))?;
    }
    Ok(d)
}

/// `safetrack sweep --spec PATH --out OUT [--jobs N] [--keep-logs [--mcap]] [--metric NAME]`: every
/// case on `jobs` worker threads (None: one per core) with the GIL released, journaled
/// (run again, only the unfinished cases run), into `OUT/results.parquet`,
/// `results.csv` and `sweep.md`. Returns the summary `{"cases", "ok", "diverged",
/// "invalid", "done_now", "skipped", "wall_s", "loop_s", "table", "invalid_messages"}`,
/// or with `rows=True` the rows of `results.parquet` (a list of dicts, by `case_id`).
/// `mcap=True` (with `keep_logs=True`) also writes each kept case's `log.mcap`.
#[pyfunction]
#[pyo3(signature = (path, out, jobs=None, keep_logs=false, metric=None, rows=false, mcap=false))]
// The arguments are Python keyword arguments, one per `safetrack sweep` flag.
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: PathBuf,
    jobs: Option<usize>,
    keep_logs: bool,
    metric: Option<String>,
    rows: bool,
    mcap: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if jobs == Some(0) {
        return Err(PyValueError::new_err("jobs=0: give at least one worker"));
    }
    if mcap && !keep_logs {
        return Err(PyValueError::new_err(
            "mcap=True writes each kept case's log.mcap: add keep_logs=True",
        ));
    }
    let mut spec = load(py, &path)?;
    if let Some(m) = metric {
        spec.report.metric = Some(m);
    }
    if out.is_file() {
        return Err(error(
            py,
            "OutputError",
            format!("{}: is a file; out names a folder", out.display()),
        ));
    }
    let opts = Options {
        jobs,
        keep_logs,
        mcap,
        shard: None,
        no_batch: false,
    };
    let outcome = py
        .detach(|| ::sweep::run::run(&spec, &out, &opts, |_, _| {}, |_, _| {}))
        .map_err(|e| sweep_error(py, &e, &path))?;
    if rows {
        let (table, _) = py
            .detach(|| read_parquet(&outcome.table))
            .map_err(|e| sweep_error(py, &e, &path))?;
        let names = columns(&table, &spec.fields());
        let list = PyList::empty(py);
        for r in &table {
            list.append(row_dict(py, r, &names)?)?;
        }
        return Ok(list.into_any());
    }
    let d = PyDict::new(py);
    d.set_item("cases", outcome.cases)?;
    d.set_item("ok", outcome.ok)?;
    d.set_item("diverged", outcome.diverged)?;
    d.set_item("invalid", outcome.invalid)?;
    d.set_item("done_now", outcome.done_now)?;
    d.set_item("skipped", outcome.skipped)?;
    d.set_item("wall_s", outcome.wall_s)?;
    d.set_item("loop_s", outcome.loop_s)?;
    d.set_item("table", outcome.table)?;
    d.set_item("invalid_messages", outcome.invalid_messages)?;
    Ok(d.into_any())
}

/// One case as a dict: `{"case_id": id, "overrides": {field: value}, "sets":
/// ["FIELD=VALUE", ...]}`, the overrides in the sweep file's order (axes, then `[random]`'s
/// draws), the values as Python values.
fn case_dict<'py>(py: Python<'py>, spec: &Spec, id: u64) -> PyResult<Bound<'py, PyDict>> {
    let case = spec.case(id);
    let d = PyDict::new(py);
    d.set_item("case_id", case.id)?;
    let o = PyDict::new(py);
    for (field, value) in &case.values {
        o.set_item(field, py_value(py, value)?)?;
    }
    d.set_item("overrides", o)?;
    d.set_item("sets", case.sets())?;
    Ok(d)
}

/// The cases of a sweep file, a sequence made on demand: `len()` is the case count, and
/// `cases[i]` (negative from the end), `cases[a:b:k]` and iteration make each case's dict
/// from its id when it is read (`Spec::case`), so a sweep of 10⁷ cases takes no time or
/// memory until its cases are read (a list of them was built whole before).
#[pyclass(name = "SweepCases", module = "safetrack", frozen)]
pub struct SweepCases {
    spec: Spec,
    count: u64,
}

#[pymethods]
impl SweepCases {
    fn __len__(&self) -> usize {
        usize::try_from(self.count).unwrap_or(usize::MAX)
    }

    fn __getitem__<'py>(&self, index: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let py = index.py();
        if let Ok(slice) = index.cast::<PySlice>() {
            let s = slice.indices(self.__len__() as isize)?;
            let list = PyList::empty(py);
            let mut i = s.start;
            for _ in 0..s.slicelength {
                list.append(case_dict(py, &self.spec, i as u64)?)?;
                i += s.step;
            }
            return Ok(list.into_any());
        }
        let i: i128 = index.extract().map_err(|_| {
            PyTypeError::new_err("sweep cases are indexed by an integer case id or a slice")
        })?;
        let n = i128::from(self.count);
        let id = if i < 0 { i + n } else { i };
        if !(0..n).contains(&id) {
            return Err(PyIndexError::new_err(format!(
                "case {i} of a sweep of {n} cases: ids run from 0 to {}",
                n - 1
            )));
        }
        Ok(case_dict(py, &self.spec, id as u64)?.into_any())
    }

    fn __iter__(slf: Bound<'_, Self>) -> SweepCasesIter {
        SweepCasesIter {
            cases: slf.unbind(),
            next: 0,
        }
    }

    fn __repr__(&self) -> String {
        format!("<SweepCases: {} cases>", self.count)
    }
}

/// Iteration over [`SweepCases`], one case made per step.
#[pyclass(module = "safetrack")]
pub struct SweepCasesIter {
    cases: Py<SweepCases>,
    next: u64,
}

#[pymethods]
impl SweepCasesIter {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let cases = self.cases.get();
        if self.next >= cases.count {
            return Ok(None);
        }
        let d = case_dict(py, &cases.spec, self.next)?;
        self.next += 1;
        Ok(Some(d))
    }
}

/// The cases of the sweep file `path`, in `case_id` order, as a [`SweepCases`] sequence.
#[pyfunction]
pub fn sweep_cases(py: Python<'_>, path: PathBuf) -> PyResult<SweepCases> {
    let spec = load(py, &path)?;
    let count = spec.case_count();
    Ok(SweepCases { spec, count })
}

/// Case `case_id` of the sweep file `path`, validated and run as `safetrack sweep` runs
/// it (GIL released), with no file written: its row of `results.parquet` as a dict, the
/// same columns in the same order (`case_id`, the swept fields, `status`, `message`, the
/// summary flattened, `min_fs`, `false_slowdown`). An invalid case is a row with status
/// "invalid" and no summary columns (the table holds nulls there), a diverged one
/// "diverged"; only a bad sweep file or case id raises.
#[pyfunction]
pub fn run_case<'py>(py: Python<'py>, path: PathBuf, case_id: i64) -> PyResult<Bound<'py, PyDict>> {
    let spec = load(py, &path)?;
    let id = u64::try_from(case_id).map_err(|_| {
        error(
            py,
            "SweepError",
            format!("{}: no case {case_id}; case ids start at 0", path.display()),
        )
    })?;
    let row = py
        .detach(|| ::sweep::run::run_one(&spec, id))
        .map_err(|e| sweep_error(py, &e, &path))?;
    let names = columns(std::slice::from_ref(&row), &spec.fields());
    row_dict(py, &row, &names)
}

/// The column names `names` (of rows of the sweep file `path`) in the order
/// `results.parquet` has them, each once: to gather rows from `run_case` into the same
/// table.
#[pyfunction]
pub fn sweep_columns(py: Python<'_>, path: PathBuf, names: Vec<String>) -> PyResult<Vec<String>> {
    let spec = load(py, &path)?;
    let row: Row = names.into_iter().map(|n| (n, Cell::Null)).collect();
    Ok(columns(&[row], &spec.fields()))
}

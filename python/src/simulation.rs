//! `safetrack.Scenario`, `safetrack.Simulation` and `safetrack.compare`: the loop the CLI
//! runs, from Python. Scenarios load through `sim::Scenario::load` (the same overrides as
//! `--set`), summaries are `sim::Summary` serialised as `summary.json` is, and `compare`
//! drives `report::compare::Comparison` as `safetrack compare` does.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyImportError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use report::compare::{chosen, Comparison, DEFAULT_STRATEGIES};
use report::{Layout, McapLog, ReportError};
use sim::{EstimatorKind, Scenario, ScenarioError, SimError, Simulation, Summary};

use crate::arrays::{array, vector};
use crate::error;

/// A scenario error as `ScenarioError`, or `MissingScenarioFile` (also a
/// `FileNotFoundError`) when `missing` names a file that is not there.
fn scenario_error(py: Python<'_>, e: &ScenarioError, missing: Option<&Path>) -> PyErr {
    let class = match missing {
        Some(p) if !p.exists() => "MissingScenarioFile",
        _ => "ScenarioError",
    };
    error(py, class, e.to_string())
}

/// A `SimError` of building or steering a simulation.
fn sim_error(py: Python<'_>, e: &SimError, sc: &Scenario) -> PyErr {
    match e {
        SimError::Scenario(s) => {
            // The robot's URDF missing: the scenario error names the field, the class
            // says the file is not there.
            let urdf = sc.urdf_location();
            let missing = (!urdf.starts_with("builtin:")).then(|| PathBuf::from(&urdf));
            scenario_error(py, s, missing.as_deref())
        }
        SimError::Parameter(p) => error(py, "ParameterError", p.to_string()),
        SimError::Diverged(d) => error(py, "SafetrackError", d.to_string()),
    }
}

fn report_error(py: Python<'_>, e: &ReportError) -> PyErr {
    // The whole chain on one line, as the CLI prints it (`{:#}`).
    let mut text = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    error(py, "OutputError", text)
}

/// A Python value as TOML, for `FIELD=VALUE` overrides: bool, int, float, str, lists
/// (or tuples, numpy arrays) and dicts of those.
fn toml_value(v: &Bound<'_, PyAny>, field: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v.extract().map_err(|_| {
            PyValueError::new_err(format!("overrides[{field:?}]: the integer is out of range"))
        })?;
        return Ok(toml::Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, item) in d.iter() {
            let k: String = k.extract()?;
            t.insert(k.clone(), toml_value(&item, &format!("{field}.{k}"))?);
        }
        return Ok(toml::Value::Table(t));
    }
    // numpy arrays and scalars: their Python equivalents.
    if v.hasattr("tolist")? && !v.is_instance_of::<PyList>() {
        return toml_value(&v.call_method0("tolist")?, field);
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<toml::Value>> = v
            .try_iter()?
            .enumerate()
            .map(|(i, item)| toml_value(&item?, &format!("{field}[{i}]")))
            .collect();
        return Ok(toml::Value::Array(items?));
    }
    Err(PyTypeError::new_err(format!(
        "overrides[{field:?}]: {} is not a TOML value (bool, int, float, str, list, dict)",
        v.get_type().name()?
    )))
}

/// A scenario: a TOML file (or the built-in seed) with overrides, validated.
#[pyclass(name = "Scenario", module = "safetrack", from_py_object)]
#[derive(Clone)]
pub struct PyScenario {
    pub(crate) inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// Loads `path` (None: the built-in seed scenario) and applies `overrides`
    /// (`{"scaling.enabled": False, "obstacle.point": [0.8, 0, 0]}`, as `--set`), in order.
    #[staticmethod]
    #[pyo3(signature = (path=None, overrides=None))]
    fn load(
        py: Python<'_>,
        path: Option<PathBuf>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut sets = Vec::new();
        if let Some(o) = overrides {
            for (k, v) in o.iter() {
                let field: String = k.extract().map_err(|_| {
                    PyTypeError::new_err("overrides: every key is a field name (str)")
                })?;
                let value = toml_value(&v, &field)?;
                sets.push(format!("{field}={value}"));
            }
        }
        Scenario::load(path.as_deref(), &sets)
            .map(|inner| Self { inner })
            .map_err(|e| scenario_error(py, &e, path.as_deref()))
    }

    /// The built-in seed scenario (`scenarios/seed.toml`).
    #[staticmethod]
    fn seed() -> Self {
        Self {
            inner: Scenario::seed(),
        }
    }

    /// A copy with one more override, `FIELD=VALUE` as `--set` takes it.
    fn with_set(&self, py: Python<'_>, arg: &str) -> PyResult<Self> {
        let mut inner = self.inner.clone();
        inner
            .apply_set(arg)
            .and_then(|_| inner.validate())
            .map_err(|e| scenario_error(py, &e, None))?;
        Ok(Self { inner })
    }

    /// The file path or `builtin:seed`.
    #[getter]
    fn source_name(&self) -> String {
        self.inner.source_name().to_string()
    }

    /// Every field as TOML text.
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.inner.source_name())
    }
}

/// One simulated run: the loop `safetrack run` drives, tick by tick or to its end.
#[pyclass(name = "Simulation", module = "safetrack")]
pub struct PySimulation {
    /// Locked by each call: a second thread calling while a run holds it gets BusyError
    /// at once (not pyo3's bare "Already borrowed").
    sim: std::sync::Mutex<Simulation>,
    /// The `log.mcap` being written (`start_mcap`), and the path it gets when finished.
    /// Locked only with `sim` held, so never contended.
    mcap: std::sync::Mutex<Option<(McapLog, PathBuf)>>,
}

impl PySimulation {
    /// The `log.mcap` being written, if any (a panic mid-write left the lock poisoned:
    /// the file holds what it reached).
    fn mcap_log(&self) -> std::sync::MutexGuard<'_, Option<(McapLog, PathBuf)>> {
        self.mcap.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn lock(&self, py: Python<'_>) -> PyResult<std::sync::MutexGuard<'_, Simulation>> {
        use std::sync::TryLockError;
        match self.sim.try_lock() {
            Ok(g) => Ok(g),
            // A caught panic left it poisoned: the run's state is whatever it reached.
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(error(
                py,
                "BusyError",
                "this Simulation is in use by another thread (a run() holds it): one \
                 Simulation per thread; make one per thread with Simulation(scenario)",
            )),
        }
    }
}

/// `{name: value}` over the `[[obstacles]]` entries, in their order (m, world; `None` as
/// Python's None).
fn by_obstacle<'py>(
    py: Python<'py>,
    sim: &Simulation,
    values: impl Iterator<Item = Option<[f64; 3]>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (o, v) in sim.scenario().obstacles.iter().zip(values) {
        d.set_item(&o.name, v)?;
    }
    Ok(d)
}

fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyAny>> {
    // Through JSON, so the dict is exactly what summary.json holds.
    let text = serde_json::to_string(s).expect("a summary serialises");
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl PySimulation {
    /// Validates the scenario, loads the robot and preallocates the run.
    #[new]
    fn new(py: Python<'_>, scenario: PyScenario) -> PyResult<Self> {
        let sc = scenario.inner;
        let sim = py
            .detach(|| Simulation::new(&sc))
            .map_err(|e| sim_error(py, &e, &sc))?;
        Ok(Self {
            sim: std::sync::Mutex::new(sim),
            mcap: std::sync::Mutex::new(None),
        })
    }

    /// One control tick; returns its record (t, s, fs, contact, q, u, τ̂ext...).
    fn tick<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        {
            let mut sim = self.lock(py)?;
            let sim = &mut *sim;
            crate::guarded(py, || {
                sim.tick();
            })?;
            if let Some((log, _)) = self.mcap_log().as_mut() {
                log.record(sim).map_err(|e| report_error(py, &e))?;
            }
        }
        self.record(py)
    }

    /// Runs the remaining ticks (or at most `ticks` of them) with the GIL released,
    /// keeping every logged row; returns the summary. A diverged run stops there: the
    /// summary says `"status": "diverged"` and `diverged` why. Ctrl-C stops it within
    /// about a tenth of a second of simulated work (`KeyboardInterrupt`), the simulation
    /// left after its last whole tick: `run()` again goes on from there.
    #[pyo3(signature = (ticks=None))]
    fn run<'py>(&self, py: Python<'py>, ticks: Option<usize>) -> PyResult<Bound<'py, PyAny>> {
        let mut sim = self.lock(py)?;
        let sim = &mut *sim;
        let end = match ticks {
            Some(t) => sim.ticks_done().saturating_add(t),
            None => usize::MAX,
        };
        // Chunks of ticks between looks at Python's signals: a few milliseconds of work.
        const CHUNK: usize = 2000;
        let mut guard = self.mcap_log();
        let mcap = &mut *guard;
        while !sim.finished() && sim.ticks_done() < end {
            let n = CHUNK.min(end - sim.ticks_done());
            let written = py
                .detach(|| {
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match mcap.as_mut() {
                        Some((log, _)) => report::run_recording(sim, n, log),
                        None => {
                            sim.run_for(n);
                            Ok(())
                        }
                    }))
                })
                .map_err(|p| crate::panic_error(py, p.as_ref()))?;
            written.map_err(|e| report_error(py, &e))?;
            py.check_signals()?;
        }
        summary_dict(py, &sim.summary())
    }

    /// The run's summary so far, the dict `summary.json` holds.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let sim = self.lock(py)?;
        summary_dict(py, &sim.summary())
    }

    /// The logged rows, one numpy array per column of `log.csv` (a `pyarrow.Table` with
    /// `as_arrow=True`).
    #[pyo3(signature = (as_arrow=false))]
    fn log<'py>(&self, py: Python<'py>, as_arrow: bool) -> PyResult<Bound<'py, PyAny>> {
        let sim = self.lock(py)?;
        let log = sim.log();
        let d = PyDict::new(py);
        for (i, name) in log.columns().iter().enumerate() {
            let col: Vec<f64> = log.column(i).collect();
            d.set_item(name, array(py, &[col.len()], col)?)?;
        }
        if !as_arrow {
            return Ok(d.into_any());
        }
        let pa = py.import("pyarrow").map_err(|_| {
            PyImportError::new_err("log(as_arrow=True) needs pyarrow: pip install pyarrow")
        })?;
        pa.call_method1("table", (d,))
    }

    /// The units of the log's columns, `{column: unit}` (`log.units.json`).
    fn log_units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.lock(py)?;
        let d = PyDict::new(py);
        for (c, u) in sim.log().column_units() {
            d.set_item(c, u)?;
        }
        Ok(d)
    }

    /// The record of the last tick.
    fn record<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.lock(py)?;
        let r = sim.record();
        let d = PyDict::new(py);
        d.set_item("tick", r.tick)?;
        d.set_item("t", r.t)?;
        d.set_item("s", r.s)?;
        d.set_item("fs", r.fs)?;
        d.set_item("in_contact", r.in_contact)?;
        d.set_item("penetration", r.penetration)?;
        d.set_item("normal_force", r.normal_force)?;
        d.set_item("normal_force_estimate", r.normal_force_estimate)?;
        // Links by name (None when nothing touches), as the summary names them.
        let model = sim.model();
        let name = |b: Option<usize>| b.map(|b| sim::body_name(model, Some(b)));
        d.set_item("contact_link", name(r.contact_link))?;
        d.set_item("contact_link_estimate", name(r.contact_link_estimate))?;
        // Each judged obstacle's contact at this tick: its contact force (the largest
        // patch's normal force, N), the sum of its patches (N) and the link of the largest.
        let obstacles = PyDict::new(py);
        for (o, sample) in sim.log().obstacle_names().iter().zip(&r.obstacles) {
            let e = PyDict::new(py);
            e.set_item("force", sample.force)?;
            e.set_item("force_sum", sample.force_sum)?;
            e.set_item("link", name(sample.body))?;
            e.set_item("approach_speed", sample.approach_speed)?;
            obstacles.set_item(o, e)?;
        }
        d.set_item("obstacles", obstacles)?;
        // Each [[obstacles]] entry's displacement from its pose at t = 0 (m, world).
        let at = r.obstacle_offsets.iter().map(|v| Some([v.x, v.y, v.z]));
        d.set_item("obstacle_offsets", by_obstacle(py, &sim, at)?)?;
        // The approach to each body region ([pfl] on or off): the robot's nearest point's
        // gap (m), approach speed, the speed allowed there and the permissible speed at
        // contact (m/s), the reflected mass (kg) and the link; NaN / None out of reach.
        let approach = PyDict::new(py);
        for (o, p) in sim.approach_names().iter().zip(&r.pfl) {
            let e = PyDict::new(py);
            e.set_item("gap", p.gap)?;
            e.set_item("approach_speed", p.approach_speed)?;
            e.set_item("allowed_speed", p.allowed_speed)?;
            e.set_item("permissible_speed", p.permissible_speed)?;
            e.set_item("reflected_mass", p.reflected_mass)?;
            e.set_item("link", name(p.body))?;
            approach.set_item(o, e)?;
        }
        d.set_item("approach", approach)?;
        d.set_item("pfl_cap", r.pfl_cap)?;
        for (k, v) in [
            ("q", &r.q),
            ("qdot", &r.qdot),
            ("q_desired", &r.q_desired),
            ("qdot_desired", &r.qdot_desired),
            ("qddot_desired", &r.qddot_desired),
            ("u", &r.u),
            ("tau_ext", &r.tau_ext),
            ("tau_ext_seed", &r.tau_ext_seed),
            ("tau_ext_true", &r.tau_ext_true),
        ] {
            d.set_item(k, vector(py, v))?;
        }
        for (k, v) in [
            ("force", &r.force),
            ("force_mean", &r.force_mean),
            ("force_estimate", &r.force_estimate),
            ("contact_point", &r.contact_point),
            ("sphere_centre", &r.sphere_centre),
            ("plane_point", &r.plane_point),
            ("plane_normal", &r.plane_normal),
        ] {
            d.set_item(k, vector(py, v.as_slice()))?;
        }
        Ok(d)
    }

    /// Starts writing the run as `log.mcap` (ROS 2 messages, docs/guide/mcap.md) to
    /// `path`: from the state now, every tick `tick()` and `run()` take is written as it
    /// goes. The file is `path` + `.partial` until `finish_mcap()` gives it its name.
    fn start_mcap(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let sim = self.lock(py)?;
        let mut mcap = self.mcap_log();
        if let Some((_, open)) = mcap.as_ref() {
            return Err(PyValueError::new_err(format!(
                "start_mcap: {} is being written already; finish_mcap() it first",
                open.display()
            )));
        }
        let log = py
            .detach(|| McapLog::create(&path, &sim))
            .map_err(|e| report_error(py, &e))?;
        *mcap = Some((log, path));
        Ok(())
    }

    /// Ends the file `start_mcap` began: the last verdicts, the summary and the index
    /// written, `path.partial` renamed `path`. Returns the path.
    fn finish_mcap(&self, py: Python<'_>) -> PyResult<PathBuf> {
        let sim = self.lock(py)?;
        let Some((log, path)) = self.mcap_log().take() else {
            return Err(PyValueError::new_err(
                "finish_mcap: no log.mcap is being written; start_mcap(path) starts one",
            ));
        };
        let summary = sim.summary();
        py.detach(|| log.finish(&summary))
            .map_err(|e| report_error(py, &e))?;
        Ok(path)
    }

    /// Back to t = 0 (the log cleared); live settings are kept. Refused while a
    /// `log.mcap` is being written (its times would go back): `finish_mcap()` first.
    fn reset(&self, py: Python<'_>) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        if let Some((_, open)) = self.mcap_log().as_ref() {
            return Err(PyValueError::new_err(format!(
                "reset: {} is being written; finish_mcap() first, then reset()",
                open.display()
            )));
        }
        sim.reset();
        Ok(())
    }

    /// What looked wrong in the scenario but runs, one line each.
    #[getter]
    fn warnings(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let sim = self.lock(py)?;
        Ok(sim.warnings().to_vec())
    }

    /// The scenario this simulation was built from.
    #[getter]
    fn scenario(&self, py: Python<'_>) -> PyResult<PyScenario> {
        let sim = self.lock(py)?;
        Ok(PyScenario {
            inner: sim.scenario().clone(),
        })
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self, py: Python<'_>) -> PyResult<f64> {
        let sim = self.lock(py)?;
        Ok(sim.time())
    }

    /// Control period Δt (s).
    #[getter]
    fn period(&self, py: Python<'_>) -> PyResult<f64> {
        let sim = self.lock(py)?;
        Ok(sim.period())
    }

    /// Control ticks run so far.
    #[getter]
    fn ticks_done(&self, py: Python<'_>) -> PyResult<usize> {
        let sim = self.lock(py)?;
        Ok(sim.ticks_done())
    }

    /// Control ticks of the whole run (duration / period).
    #[getter]
    fn total_ticks(&self, py: Python<'_>) -> PyResult<usize> {
        let sim = self.lock(py)?;
        Ok(sim.total_ticks())
    }

    /// No tick will run any more: the duration is reached or the run diverged.
    #[getter]
    fn finished(&self, py: Python<'_>) -> PyResult<bool> {
        let sim = self.lock(py)?;
        Ok(sim.finished())
    }

    /// Why the run stopped early (one line), or None.
    #[getter]
    fn diverged(&self, py: Python<'_>) -> PyResult<Option<String>> {
        let sim = self.lock(py)?;
        Ok(sim.diverged().map(|d| d.to_string()))
    }

    /// The plant's joint positions now (rad).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let sim = self.lock(py)?;
        Ok(vector(py, sim.q()))
    }

    /// The plant's joint velocities now (rad/s).
    #[getter]
    fn qdot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let sim = self.lock(py)?;
        Ok(vector(py, sim.qdot()))
    }

    /// Record into the log (default on).
    fn set_logging(&self, py: Python<'_>, on: bool) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        sim.set_logging(on);
        Ok(())
    }

    /// The live settings now: scaling_enabled, natural_frequency, damping_ratio,
    /// tau_low, tau_stop, estimator, plane_offset.
    fn live_settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.lock(py)?;
        let s = sim.live_settings();
        let d = PyDict::new(py);
        // Every scalar setting by its log column, in the table's form.
        for k in &sim::live::LIVE_KEYS {
            match (k.get)(&s.scalars) {
                sim::live::LiveValue::Switch(b) => d.set_item(k.column, b)?,
                sim::live::LiveValue::Number(x) => d.set_item(k.column, x)?,
                sim::live::LiveValue::Estimator(e) => d.set_item(k.column, estimator_name(e))?,
            }
        }
        d.set_item("plane_offset", s.plane_offset)?;
        // Each [[obstacles]] entry's live offset asked for (m, world), None: its keyframes.
        let asked = s
            .obstacle_offsets
            .iter()
            .map(|o| o.map(|v| [v.x, v.y, v.z]));
        d.set_item("obstacle_offsets", by_obstacle(py, &sim, asked)?)?;
        Ok(d)
    }

    /// Changes one live setting from the next tick on, by the key and value an
    /// `[[events]]` entry takes: "scaling.enabled", "scaling.tau_low", "scaling.tau_stop",
    /// "scaling.estimator", "controller.natural_frequency", "controller.damping_ratio",
    /// "obstacle.offset" (m, or "scripted"), "obstacles.NAME.offset" ([x, y, z] m, or
    /// "scripted"). The same checks as events; a refused value keeps the old one and
    /// raises ParameterError.
    fn set(&self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        let v = toml_value(value, key)?;
        sim.set_live(key, &v)
            .map_err(|m| error(py, "ParameterError", m))
    }

    /// Moves [[obstacles]] entry `name` to its pose at t = 0 displaced by `offset`
    /// ([x, y, z] m, world), overriding its keyframes; `None` hands it back to them.
    #[pyo3(signature = (name, offset))]
    fn set_obstacle_offset(
        &self,
        py: Python<'_>,
        name: &str,
        offset: Option<[f64; 3]>,
    ) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        let key = format!("obstacles.{name}.offset");
        let v = match offset {
            Some(o) => toml::Value::Array(o.iter().map(|x| toml::Value::Float(*x)).collect()),
            None => toml::Value::String(sim::events::SCRIPTED.to_string()),
        };
        sim.set_live(&key, &v)
            .map_err(|m| error(py, "ParameterError", m))
    }

    /// Whether trajectory scaling is on.
    #[getter]
    fn scaling_enabled(&self, py: Python<'_>) -> PyResult<bool> {
        let sim = self.lock(py)?;
        Ok(sim.scaling_enabled())
    }

    /// Trajectory scaling on or off from the next tick on.
    fn set_scaling_enabled(&self, py: Python<'_>, on: bool) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        sim.set_scaling_enabled(on);
        Ok(())
    }

    /// Controller gains ωn (rad/s), ζ from the next tick on; refused (old gains kept)
    /// unless both are positive and finite.
    fn set_gains(
        &self,
        py: Python<'_>,
        natural_frequency: f64,
        damping_ratio: f64,
    ) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        sim.set_gains(natural_frequency, damping_ratio)
            .map_err(|e| sim_error(py, &e, sim.scenario()))
    }

    /// Scaling thresholds (N·m) from the next tick on; refused unless
    /// 0 <= tau_low < tau_stop.
    fn set_scaling_thresholds(&self, py: Python<'_>, tau_low: f64, tau_stop: f64) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        sim.set_scaling_thresholds(tau_low, tau_stop)
            .map_err(|e| sim_error(py, &e, sim.scenario()))
    }

    /// The estimator feeding the scaling from the next tick on: "seed" or "momentum".
    fn set_estimator(&self, py: Python<'_>, estimator: &str) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        let kind: EstimatorKind = serde_json::from_value(serde_json::Value::String(
            estimator.to_string(),
        ))
        .map_err(|_| {
            error(
                py,
                "ParameterError",
                format!(
                    "estimator: unknown estimator \"{}\"; choose from seed, momentum",
                    estimator.escape_default()
                ),
            )
        })?;
        sim.set_estimator(kind);
        Ok(())
    }

    /// Moves the plane to the scenario's point plus `metres` along its normal (positive
    /// towards the robot), overriding the keyframes: before the first tick at once, then at
    /// most `live.max_offset_speed` per second from the next tick on.
    fn set_plane_offset(&self, py: Python<'_>, metres: f64) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        if !metres.is_finite() {
            return Err(error(
                py,
                "ParameterError",
                format!("plane_offset: {metres} is not a finite number"),
            ));
        }
        sim.set_plane_offset(metres);
        Ok(())
    }

    /// Back to the scenario's plane motion (keyframes).
    fn clear_plane_offset(&self, py: Python<'_>) -> PyResult<()> {
        let mut sim = self.lock(py)?;
        sim.clear_plane_offset();
        Ok(())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let sim = self.lock(py)?;
        Ok(format!(
            "Simulation({:?}, t={:.4} s of {} ticks)",
            sim.scenario().source_name(),
            sim.time(),
            sim.total_ticks()
        ))
    }
}

fn estimator_name(k: EstimatorKind) -> String {
    match serde_json::to_value(k) {
        Ok(serde_json::Value::String(s)) => s,
        _ => format!("{k:?}"),
    }
}

/// `safetrack compare` from Python: the scenario under each reaction (default off,
/// scaling, linear), every run's files, overlays and `comparison.md` into `out`. Returns
/// `{"table": markdown, "summaries": {label: summary}, "folders": [...], "warnings": [...],
/// "diverged": [...]}`. A diverged run is written too and listed in "diverged".
#[pyfunction]
#[pyo3(signature = (scenario, out, strategies=None))]
pub fn compare<'py>(
    py: Python<'py>,
    scenario: PyScenario,
    out: PathBuf,
    strategies: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let names = strategies.unwrap_or_else(|| DEFAULT_STRATEGIES.map(String::from).to_vec());
    let reactions =
        chosen(&names).map_err(|e| PyValueError::new_err(format!("strategies: {e}")))?;
    let base = scenario.inner;
    let folders: Vec<&str> = reactions.iter().map(|r| r.folder).collect();
    // The input scenario file is never written over (as `safetrack compare` refuses).
    if !base.source_name().starts_with("builtin:") {
        report::check_input_kept(
            Path::new(base.source_name()),
            &out,
            Layout::Comparison(&folders),
        )
        .map_err(|e| report_error(py, &e))?;
    }
    let mut cmp = py
        .detach(|| Comparison::new(&base, reactions))
        .map_err(|e| sim_error(py, &e, &base))?;
    let table = py
        .detach(|| cmp.write(&out, |dir, sim, _| report::stream_run(dir, sim, |_, _| {})))
        .map_err(|e: ReportError| report_error(py, &e))?;
    let d = PyDict::new(py);
    d.set_item("table", table)?;
    let summaries = PyDict::new(py);
    for (label, s) in cmp.labels().into_iter().zip(cmp.summaries()) {
        summaries.set_item(label, summary_dict(py, &s)?)?;
    }
    d.set_item("summaries", summaries)?;
    d.set_item("folders", cmp.folders())?;
    d.set_item("warnings", cmp.warnings())?;
    d.set_item("diverged", cmp.diverged())?;
    Ok(d)
}

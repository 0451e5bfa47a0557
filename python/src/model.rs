//! `safetrack.Model`: a robot and its dynamics workspace. Every function takes one state
//! (1-D arrays of length `dof`) or, in its `_batch` form, N states (N × dof arrays) in one
//! call whose loop runs in Rust with the GIL released. Conventions are the Rust crate's:
//! SI units, joint order of `joint_names`, spatial vectors (linear; angular) in the world
//! frame, external wrenches about the world origin, Jacobians world-aligned at a point
//! fixed on the frame.

use dynamics::{FrameId, Model, Wrench};
use nalgebra::Vector3;
use numpy::{PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

use crate::arrays::{array, floats, vector, Dim, Floats};
use crate::engine::{alloc_floats, copy_floats, reads, zeros, Algo, Engine, State};
use crate::{error, model_error};

/// The URDF text of `builtin:NAME`, e.g. to load the same robot in another library.
#[pyfunction]
pub fn builtin_urdf(py: Python<'_>, name: &str) -> PyResult<String> {
    dynamics::builtin_urdf(name).map(str::to_string).ok_or_else(|| {
        error(
            py,
            "ModelError",
            format!("builtin:{name}: robot: no built-in robot \"{name}\"; the built-in robots are: sawyer"),
        )
    })
}

/// A robot model (from a URDF or `builtin:sawyer`) with its dynamics.
#[pyclass(name = "Model", module = "safetrack")]
pub struct PyModel {
    engine: Engine,
}

impl PyModel {
    fn n(&self) -> usize {
        self.engine.model.dof()
    }

    fn frame(&self, py: Python<'_>, name: &str) -> PyResult<FrameId> {
        let m = &self.engine.model;
        m.frame_id(name).ok_or_else(|| {
            let near = dynamics::nearest_names(name, m.frames().iter().map(|f| f.name.as_str()));
            let hint = if near.is_empty() {
                String::new()
            } else {
                format!("; did you mean {}?", near.join(", "))
            };
            error(
                py,
                "ModelError",
                format!(
                    "{}: frame \"{}\": the robot has no frame of this name{hint}",
                    m.source_name,
                    name.escape_default()
                ),
            )
        })
    }

    /// Rejects non-finite entries, naming the argument, the state and the joint. The
    /// message is only built for a bad row: this runs over every state of a batch.
    fn check_finite(
        &self,
        py: Python<'_>,
        what: &str,
        values: &[f64],
        row: Option<usize>,
    ) -> PyResult<()> {
        if values.iter().all(|x| x.is_finite()) {
            return Ok(());
        }
        let n = self.n();
        for (k, chunk) in values.chunks(n.max(1)).enumerate() {
            if chunk.iter().all(|x| x.is_finite()) {
                continue;
            }
            let label = match row {
                Some(_) => format!("{what}[{k}]"),
                None => what.to_string(),
            };
            self.engine
                .model
                .check_vector(&label, chunk)
                .map_err(|e| model_error(py, &e))?;
        }
        Ok(())
    }

    fn wrenches(&self, py: Python<'_>, f: &Floats, what: &str) -> PyResult<Vec<Wrench>> {
        let v = f.as_slice();
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(error(
                py,
                "ModelError",
                format!(
                    "{}: {what}: entry {i} (flat index) is {}, not a finite number",
                    self.engine.model.source_name, v[i]
                ),
            ));
        }
        Ok(v.chunks_exact(6)
            .map(|w| Wrench {
                force: Vector3::new(w[0], w[1], w[2]),
                torque: Vector3::new(w[3], w[4], w[5]),
            })
            .collect())
    }

    fn finite_result(py: Python<'_>, algo: Algo, out: &[f64]) -> PyResult<()> {
        // An infinite reflected mass is an answer: no joint moves the point that way.
        let bad = |x: &f64| match algo {
            Algo::ReflectedMass(..) => x.is_nan(),
            _ => !x.is_finite(),
        };
        match out.iter().position(bad) {
            None => Ok(()),
            Some(i) => Err(error(
                py,
                "ModelError",
                format!(
                    "{}: the result is not finite (entry {i} is {}); the state is too large for double precision",
                    algo.name(),
                    out[i]
                ),
            )),
        }
    }

    /// One state.
    fn one<'py>(
        &self,
        py: Python<'py>,
        algo: Algo,
        q: &Bound<'py, PyAny>,
        v: Option<&Bound<'py, PyAny>>,
        x: Option<&Bound<'py, PyAny>>,
        fext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let (reads_v, x_name, reads_fext) = reads(algo);
        let vec_dims = [Dim::Is(n)];
        let qf = floats(q, "q", &vec_dims)?;
        self.check_finite(py, "q", qf.as_slice(), None)?;
        let vf = match (reads_v, v) {
            (true, Some(v)) => Some(floats(v, "v", &vec_dims)?),
            _ => None,
        };
        if let Some(vf) = &vf {
            self.check_finite(py, "v", vf.as_slice(), None)?;
        }
        let xf = match (x_name, x) {
            (Some(name), Some(x)) => Some(floats(x, name, &vec_dims)?),
            _ => None,
        };
        if let (Some(xf), Some(name)) = (&xf, x_name) {
            self.check_finite(py, name, xf.as_slice(), None)?;
        }
        let wrenches = match (reads_fext, fext) {
            (true, Some(f)) if !f.is_none() => {
                let ff = floats(f, "fext", &[Dim::Is(n), Dim::Is(6)])?;
                Some(self.wrenches(py, &ff, "fext")?)
            }
            _ => None,
        };
        let zeros = vec![0.0; n];
        let state = State {
            q: qf.as_slice(),
            v: vf.as_ref().map_or(&zeros[..], |f| f.as_slice()),
            x: xf.as_ref().map_or(&zeros[..], |f| f.as_slice()),
            fext: wrenches.as_deref(),
        };
        let shape = algo.shape(n);
        let mut out = Vec::with_capacity(shape.iter().product());
        let mut ws = self.engine.take();
        let done = crate::guarded(py, || self.engine.eval(&mut ws, algo, &state, &mut out));
        self.engine.give_back(ws);
        done?;
        Self::finite_result(py, algo, &out)?;
        if shape.is_empty() {
            return Ok(pyo3::types::PyFloat::new(py, out[0]).into_any());
        }
        if shape.len() == 1 {
            return Ok(vector(py, &out));
        }
        array(py, &shape, out)
    }

    /// N states, the loop in Rust with the GIL released.
    fn batch<'py>(
        &self,
        py: Python<'py>,
        algo: Algo,
        q: &Bound<'py, PyAny>,
        v: Option<&Bound<'py, PyAny>>,
        x: Option<&Bound<'py, PyAny>>,
        fext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let (reads_v, x_name, reads_fext) = reads(algo);
        let one = algo.shape(n);
        let per = one.iter().product::<usize>();
        // The result's room first, then copies of the inputs (the GIL is released while
        // they are read); each allocation is checked: a batch too large for memory is a
        // MemoryError, not an abort. An array's row count is known before it is read: a
        // strided view of 1e8 states would otherwise be gathered (gigabytes, a minute)
        // before its result is found not to fit.
        let hinted = match q.cast::<PyUntypedArray>() {
            Ok(a) if a.ndim() == 2 => Some(a.shape()[0]),
            _ => None,
        };
        let early = match hinted {
            Some(r) => Some(alloc_floats(py, r.saturating_mul(per), "the result")?),
            None => None,
        };
        let qf = floats(q, "Q", &[Dim::Any("N"), Dim::Is(n)])?;
        let rows = qf.rows();
        let dims = [Dim::Is(rows), Dim::Is(n)];
        let mut out = match early {
            Some(out) if hinted == Some(rows) => out,
            _ => alloc_floats(py, rows.saturating_mul(per), "the result")?,
        };
        let qs = copy_floats(py, qf.as_slice(), "Q")?;
        self.check_finite(py, "Q", &qs, Some(rows))?;
        let vs = match (reads_v, v) {
            (true, Some(v)) => {
                let vs = copy_floats(py, floats(v, "V", &dims)?.as_slice(), "V")?;
                self.check_finite(py, "V", &vs, Some(rows))?;
                vs
            }
            _ => zeros(py, rows * n, "V")?,
        };
        let xs = match (x_name, x) {
            (Some(name), Some(x)) => {
                let upper = if name == "a" { "A" } else { "TAU" };
                let xs = copy_floats(py, floats(x, upper, &dims)?.as_slice(), upper)?;
                self.check_finite(py, upper, &xs, Some(rows))?;
                xs
            }
            _ => zeros(py, rows * n, "the inputs")?,
        };
        let wrenches = match (reads_fext, fext) {
            (true, Some(f)) if !f.is_none() => {
                let ff = floats(f, "FEXT", &[Dim::Is(rows), Dim::Is(n), Dim::Is(6)])?;
                Some(self.wrenches(py, &ff, "FEXT")?)
            }
            _ => None,
        };
        let engine = &self.engine;
        let mut ws = engine.take();
        let done = py.detach(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                for k in 0..rows {
                    let s = State {
                        q: &qs[k * n..(k + 1) * n],
                        v: &vs[k * n..(k + 1) * n],
                        x: &xs[k * n..(k + 1) * n],
                        fext: wrenches.as_ref().map(|w| &w[k * n..(k + 1) * n]),
                    };
                    engine.eval(&mut ws, algo, &s, &mut out);
                }
            }))
        });
        engine.give_back(ws);
        done.map_err(|p| crate::panic_error(py, p.as_ref()))?;
        Self::finite_result(py, algo, &out)?;
        let mut shape = vec![rows];
        shape.extend(one);
        array(py, &shape, out)
    }

    /// The reflected-mass request: the frame by name, the point, a non-zero direction.
    fn reflected(
        &self,
        py: Python<'_>,
        frame: &str,
        direction: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Algo> {
        let f = self.frame(py, frame)?;
        let p = self.point(point)?;
        let d = floats(direction, "direction", &[Dim::Is(3)])?;
        let d = d.as_slice();
        let u = Vector3::new(d[0], d[1], d[2]);
        if !(u.iter().all(|x| x.is_finite()) && u.norm() > 0.0) {
            return Err(PyValueError::new_err(format!(
                "direction: {d:?} is not a finite, non-zero direction"
            )));
        }
        Ok(Algo::ReflectedMass(f, p, u))
    }

    fn point(&self, point: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
        match point {
            Some(p) if !p.is_none() => {
                let f = floats(p, "point", &[Dim::Is(3)])?;
                let s = f.as_slice();
                if s.iter().any(|x| !x.is_finite()) {
                    return Err(PyValueError::new_err(format!(
                        "point: {s:?} is not a finite point"
                    )));
                }
                Ok(Vector3::new(s[0], s[1], s[2]))
            }
            _ => Ok(Vector3::zeros()),
        }
    }
}

#[pymethods]
impl PyModel {
    /// Loads a robot: `"builtin:sawyer"` or the path of a URDF file. `package_dirs`: the
    /// folders `package://` mesh names are looked up in first (then `ROS_PACKAGE_PATH`,
    /// then the folders above the URDF). The dynamics need no mesh: one that cannot be
    /// found or read is a `UserWarning`, and the model loads.
    #[staticmethod]
    #[pyo3(signature = (spec, package_dirs = None))]
    fn load(py: Python<'_>, spec: PathBuf, package_dirs: Option<Vec<PathBuf>>) -> PyResult<Self> {
        let spec = spec.to_string_lossy().into_owned();
        let (model, unread) = py
            .detach(|| {
                let mut model = Model::load(&spec)?;
                model.package_dirs = package_dirs.unwrap_or_default();
                let unread = sim::mesh_file::model_mesh_warnings(&model);
                Ok((model, unread))
            })
            .map_err(|e| model_error(py, &e))?;
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        for w in unread {
            let text = std::ffi::CString::new(w.replace('\0', "")).expect("no NUL left");
            PyErr::warn(py, &category, &text, 1)?;
        }
        Ok(Self {
            engine: Engine::new(model),
        })
    }

    /// Removes link `name` and everything below it (MATLAB's `removeBody`).
    fn remove_body(&mut self, py: Python<'_>, name: &str) -> PyResult<()> {
        let mut model = self.engine.model.clone();
        model.remove_body(name).map_err(|e| model_error(py, &e))?;
        self.engine = Engine::new(model);
        Ok(())
    }

    /// Degrees of freedom (moving joints).
    #[getter]
    fn dof(&self) -> usize {
        self.n()
    }

    /// The robot's name in its URDF.
    #[getter]
    fn name(&self) -> String {
        self.engine.model.name.clone()
    }

    /// Where the model came from (a path or `builtin:NAME`).
    #[getter]
    fn source_name(&self) -> String {
        self.engine.model.source_name.clone()
    }

    /// Moving joints, in the order of every joint vector.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.engine
            .model
            .joint_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    /// Every frame (one per link), the names `frame_transform` and `frame_jacobian` take.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.engine
            .model
            .frames()
            .iter()
            .map(|f| f.name.clone())
            .collect()
    }

    /// Gravity in the world frame (m/s²), shape (3,).
    #[getter]
    fn get_gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        vector(py, self.engine.model.gravity().as_slice())
    }

    #[setter]
    fn set_gravity(&mut self, g: &Bound<'_, PyAny>) -> PyResult<()> {
        let f = floats(g, "gravity", &[Dim::Is(3)])?;
        let s = f.as_slice();
        if s.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "gravity: {s:?} is not a finite vector"
            )));
        }
        self.engine
            .model
            .set_gravity(Vector3::new(s[0], s[1], s[2]));
        Ok(())
    }

    /// Inverse dynamics (RNEA): τ = M(q) a + C(q, v) v + g(q) − Σ Jᵀ fext (N·m, N).
    /// `fext`: (dof, 6), one wrench (force; torque) per moving body, world frame, about
    /// the world origin; body i is the child of joint i.
    #[pyo3(signature = (q, v, a, fext=None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        fext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.one(py, Algo::InverseDynamics, q, Some(v), Some(a), fext)
    }

    /// Joint-space mass matrix M(q) (CRBA), shape (dof, dof).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.one(py, Algo::MassMatrix, q, None, None, None)
    }

    /// Gravity torque g(q) (N·m).
    fn gravity_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.one(py, Algo::GravityTorque, q, None, None, None)
    }

    /// Velocity product C(q, v) v (N·m).
    fn velocity_product<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.one(py, Algo::VelocityProduct, q, Some(v), None, None)
    }

    /// Coriolis matrix C(q, v) with Ṁ − 2C skew-symmetric, shape (dof, dof).
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.one(py, Algo::CoriolisMatrix, q, Some(v), None, None)
    }

    /// Forward dynamics (ABA): the joint accelerations for torques `tau` (rad/s², m/s²).
    #[pyo3(signature = (q, v, tau, fext=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        fext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.one(py, Algo::ForwardDynamics, q, Some(v), Some(tau), fext)
    }

    /// World pose of `frame` as a 4×4 homogeneous matrix (x_world = R x_frame + p).
    fn frame_transform<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame(py, frame)?;
        self.one(py, Algo::FrameTransform(f), q, None, None, None)
    }

    /// Jacobian (6, dof), rows (linear; angular), world-aligned, of the point `point`
    /// (frame coordinates, m; default the frame origin) fixed on `frame`.
    #[pyo3(signature = (q, frame, point=None))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame(py, frame)?;
        let p = self.point(point)?;
        self.one(py, Algo::FrameJacobian(f, p), q, None, None, None)
    }

    /// The robot's reflected mass (kg) at `point` (frame coordinates, m; default the
    /// frame origin) of `frame` along `direction` (world; any length): the mass the arm
    /// presents to an impact there, `(uᵀ J M⁻¹ Jᵀ u)⁻¹` with J the point's translational
    /// Jacobian. `inf` where no joint moves the point along `direction`.
    #[pyo3(signature = (q, frame, direction, point=None))]
    fn reflected_mass<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        direction: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let algo = self.reflected(py, frame, direction, point)?;
        self.one(py, algo, q, None, None, None)
    }

    /// `reflected_mass` for N states: Q (N, dof), one frame, point and direction: (N,).
    #[pyo3(signature = (q, frame, direction, point=None))]
    fn reflected_mass_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        direction: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let algo = self.reflected(py, frame, direction, point)?;
        self.batch(py, algo, q, None, None, None)
    }

    /// `inverse_dynamics` for N states: Q, V, A of shape (N, dof), FEXT (N, dof, 6).
    #[pyo3(signature = (q, v, a, fext=None))]
    fn inverse_dynamics_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        fext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.batch(py, Algo::InverseDynamics, q, Some(v), Some(a), fext)
    }

    /// `mass_matrix` for N states: (N, dof, dof).
    fn mass_matrix_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.batch(py, Algo::MassMatrix, q, None, None, None)
    }

    /// `gravity_torque` for N states: (N, dof).
    fn gravity_torque_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.batch(py, Algo::GravityTorque, q, None, None, None)
    }

    /// `velocity_product` for N states: (N, dof).
    fn velocity_product_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.batch(py, Algo::VelocityProduct, q, Some(v), None, None)
    }

    /// `coriolis_matrix` for N states: (N, dof, dof).
    fn coriolis_matrix_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.batch(py, Algo::CoriolisMatrix, q, Some(v), None, None)
    }

    /// `forward_dynamics` for N states: (N, dof).
    #[pyo3(signature = (q, v, tau, fext=None))]
    fn forward_dynamics_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        fext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.batch(py, Algo::ForwardDynamics, q, Some(v), Some(tau), fext)
    }

    /// `frame_transform` for N states: (N, 4, 4).
    fn frame_transform_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame(py, frame)?;
        self.batch(py, Algo::FrameTransform(f), q, None, None, None)
    }

    /// `frame_jacobian` for N states: (N, 6, dof).
    #[pyo3(signature = (q, frame, point=None))]
    fn frame_jacobian_batch<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame(py, frame)?;
        let p = self.point(point)?;
        self.batch(py, Algo::FrameJacobian(f, p), q, None, None, None)
    }

    fn __repr__(&self) -> String {
        let m = &self.engine.model;
        format!(
            "Model({:?}, dof={}, source={:?})",
            m.name,
            m.dof(),
            m.source_name
        )
    }
}

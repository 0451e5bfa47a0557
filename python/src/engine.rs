//! The evaluation behind the Model's methods: which algorithm, its inputs and outputs'
//! shapes, a pool of workspaces shared by threads, and the checked allocations.

use dynamics::{Data, FrameId, Model, Wrench};
use nalgebra::{Matrix6xX, Vector3};
use pyo3::prelude::*;

use crate::arrays::push_row_major;

/// What one call evaluates.
#[derive(Clone, Copy)]
pub(crate) enum Algo {
    InverseDynamics,
    MassMatrix,
    GravityTorque,
    VelocityProduct,
    CoriolisMatrix,
    ForwardDynamics,
    FrameTransform(FrameId),
    FrameJacobian(FrameId, Vector3<f64>),
    /// Frame, point (m, frame coordinates), direction (world, unit).
    ReflectedMass(FrameId, Vector3<f64>, Vector3<f64>),
}

impl Algo {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Algo::InverseDynamics => "inverse_dynamics",
            Algo::MassMatrix => "mass_matrix",
            Algo::GravityTorque => "gravity_torque",
            Algo::VelocityProduct => "velocity_product",
            Algo::CoriolisMatrix => "coriolis_matrix",
            Algo::ForwardDynamics => "forward_dynamics",
            Algo::FrameTransform(_) => "frame_transform",
            Algo::FrameJacobian(..) => "frame_jacobian",
            Algo::ReflectedMass(..) => "reflected_mass",
        }
    }

    /// Shape of the result for one state.
    pub(crate) fn shape(self, dof: usize) -> Vec<usize> {
        match self {
            Algo::InverseDynamics
            | Algo::GravityTorque
            | Algo::VelocityProduct
            | Algo::ForwardDynamics => vec![dof],
            Algo::MassMatrix | Algo::CoriolisMatrix => vec![dof, dof],
            Algo::FrameTransform(_) => vec![4, 4],
            Algo::FrameJacobian(..) => vec![6, dof],
            Algo::ReflectedMass(..) => vec![],
        }
    }
}

/// One state's inputs: `x` is `a` (inverse dynamics) or `tau` (forward dynamics).
pub(crate) struct State<'a> {
    pub(crate) q: &'a [f64],
    pub(crate) v: &'a [f64],
    pub(crate) x: &'a [f64],
    pub(crate) fext: Option<&'a [Wrench]>,
}

/// The model and a pool of workspaces: a call takes one (or makes one) and gives it back,
/// so calls from several threads run at once, each on a workspace of its own, while the
/// model is only read.
pub(crate) struct Engine {
    pub(crate) model: Model,
    pool: std::sync::Mutex<Vec<Workspace>>,
}

/// What one call writes into: the dynamics' scratch and a Jacobian.
pub(crate) struct Workspace {
    data: Data,
    jac: Matrix6xX<f64>,
}

impl Engine {
    pub(crate) fn new(model: Model) -> Self {
        Self {
            model,
            pool: std::sync::Mutex::new(Vec::new()),
        }
    }

    /// A workspace for one call: one the pool holds, or a new one.
    pub(crate) fn take(&self) -> Workspace {
        let held = self.pool.lock().map(|mut p| p.pop()).unwrap_or(None);
        held.unwrap_or_else(|| Workspace {
            data: Data::new(&self.model),
            jac: Matrix6xX::zeros(self.model.dof()),
        })
    }

    pub(crate) fn give_back(&self, ws: Workspace) {
        if let Ok(mut p) = self.pool.lock() {
            p.push(ws);
        }
    }

    /// Appends the result of `algo` at `s`, row-major, to `out`.
    pub(crate) fn eval(&self, ws: &mut Workspace, algo: Algo, s: &State, out: &mut Vec<f64>) {
        let (m, d) = (&self.model, &mut ws.data);
        let n = m.dof();
        match algo {
            Algo::InverseDynamics => out.extend_from_slice(
                dynamics::inverse_dynamics(m, d, s.q, s.v, s.x, s.fext).as_slice(),
            ),
            Algo::MassMatrix => {
                push_row_major(dynamics::mass_matrix(m, d, s.q).as_slice(), n, n, out)
            }
            Algo::GravityTorque => {
                out.extend_from_slice(dynamics::gravity_torque(m, d, s.q).as_slice())
            }
            Algo::VelocityProduct => {
                out.extend_from_slice(dynamics::velocity_product(m, d, s.q, s.v).as_slice())
            }
            Algo::CoriolisMatrix => push_row_major(
                dynamics::coriolis_matrix(m, d, s.q, s.v).as_slice(),
                n,
                n,
                out,
            ),
            Algo::ForwardDynamics => out.extend_from_slice(
                dynamics::forward_dynamics(m, d, s.q, s.v, s.x, s.fext).as_slice(),
            ),
            Algo::FrameTransform(frame) => {
                let pose = dynamics::frame_pose_at(m, d, s.q, frame);
                for i in 0..3 {
                    for j in 0..3 {
                        out.push(pose.rotation[(i, j)]);
                    }
                    out.push(pose.translation[i]);
                }
                out.extend_from_slice(&[0.0, 0.0, 0.0, 1.0]);
            }
            Algo::FrameJacobian(frame, point) => {
                dynamics::frame_jacobian(m, d, s.q, frame, &point, &mut ws.jac);
                push_row_major(ws.jac.as_slice(), 6, n, out)
            }
            Algo::ReflectedMass(frame, point, direction) => {
                out.push(dynamics::reflected_mass(
                    m, d, s.q, frame, &point, &direction,
                ));
            }
        }
    }
}

/// An empty vector with room for `len` floats, or a MemoryError naming `what`.
pub(crate) fn alloc_floats(py: Python<'_>, len: usize, what: &str) -> PyResult<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| memory_error(py, len, what))?;
    Ok(v)
}

pub(crate) fn copy_floats(py: Python<'_>, from: &[f64], what: &str) -> PyResult<Vec<f64>> {
    let mut v = alloc_floats(py, from.len(), what)?;
    v.extend_from_slice(from);
    Ok(v)
}

pub(crate) fn zeros(py: Python<'_>, len: usize, what: &str) -> PyResult<Vec<f64>> {
    let mut v = alloc_floats(py, len, what)?;
    v.resize(len, 0.0);
    Ok(v)
}

fn memory_error(_py: Python<'_>, len: usize, what: &str) -> PyErr {
    pyo3::exceptions::PyMemoryError::new_err(format!(
        "{what}: {len} floats ({:.2} GB) do not fit in memory; split the batch",
        len as f64 * 8.0 / 1e9
    ))
}

/// Which inputs an algorithm reads besides q.
pub(crate) fn reads(algo: Algo) -> (bool, Option<&'static str>, bool) {
    // (v, the third vector's name, fext)
    match algo {
        Algo::InverseDynamics => (true, Some("a"), true),
        Algo::ForwardDynamics => (true, Some("tau"), true),
        Algo::VelocityProduct | Algo::CoriolisMatrix => (true, None, false),
        _ => (false, None, false),
    }
}

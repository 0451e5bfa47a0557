//! The external-torque estimators and what they need: the seed's estimate, the momentum
//! observer, the one-tick delay both read, and the contact-force estimate F̂. It keeps its
//! own copy of the controller's model (not the plant's: it knows no payload) and workspace.

use control::{MomentumObserver, ParamError};
use dynamics::{Data, Model};
use nalgebra::{Matrix3, Matrix6xX, Vector3};
use serde::{Deserialize, Serialize};

use crate::contact::{Plane, Sphere};
use crate::sensing::Measured;

/// Which estimate feeds the reaction (`scaling.estimator`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// The seed's: `u_{i-1} - ID(desired at i-1)` (mixes in the tracking error).
    Seed,
    /// Generalized-momentum observer (De Luca & Mattone), gain `observer_gain`.
    Momentum,
}

/// z⁻¹: the torque sent at tick i−1 and the free-space torque of the motion desired then
/// (N·m), stored at the end of each tick and read by the estimators at the next. The one
/// backward arrow of the loop.
#[derive(Clone, Debug)]
pub struct Delay {
    u: Vec<f64>,
    tau_hat: Vec<f64>,
}

impl Delay {
    /// Zeros: before tick 0 nothing was sent.
    pub fn new(dof: usize) -> Self {
        Self {
            u: vec![0.0; dof],
            tau_hat: vec![0.0; dof],
        }
    }
    pub fn store(&mut self, u: &[f64], tau_hat: &[f64]) {
        self.u.copy_from_slice(u);
        self.tau_hat.copy_from_slice(tau_hat);
    }
    pub fn reset(&mut self) {
        self.u.fill(0.0);
        self.tau_hat.fill(0.0);
    }
}

#[derive(Clone, Debug)]
pub struct Estimator {
    kind: EstimatorKind,
    observer: MomentumObserver,
    /// The controller's model and a workspace, for F̂.
    model: Model,
    data: Data,
    sphere: Sphere,
    /// The seed's estimate of this tick, always computed (N·m).
    seed: Vec<f64>,
    /// The estimate of this tick that feeds the reaction (N·m).
    tau_ext: Vec<f64>,
    jac: Matrix6xX<f64>,
}

impl Estimator {
    /// Estimators on `model` (the controller's), feeding `kind`; F̂ is taken at `sphere`.
    pub fn new(
        model: Model,
        kind: EstimatorKind,
        observer_gain: f64,
        sphere: Sphere,
    ) -> Result<Self, ParamError> {
        let n = model.dof();
        Ok(Self {
            kind,
            observer: MomentumObserver::new(model.clone(), observer_gain)?,
            data: Data::new(&model),
            model,
            sphere,
            seed: vec![0.0; n],
            tau_ext: vec![0.0; n],
            jac: Matrix6xX::zeros(n),
        })
    }

    pub fn kind(&self) -> EstimatorKind {
        self.kind
    }

    /// Selects the estimate from the next tick on. Switching to the momentum observer
    /// starts it afresh (its residual needs ~1/K to converge).
    pub fn set_kind(&mut self, kind: EstimatorKind) {
        if kind != self.kind && kind == EstimatorKind::Momentum {
            self.observer.reset();
        }
        self.kind = kind;
    }

    pub fn reset(&mut self) {
        self.observer.reset();
    }

    /// τ̂ext of tick i (N·m) from the measured state and the delayed signals of tick i−1;
    /// the period that ended lasted `dt` seconds. The seed's estimate is always computed
    /// (see [`Estimator::seed_estimate`]).
    pub fn estimate(&mut self, meas: &Measured, delay: &Delay, dt: f64) -> &[f64] {
        control::seed_estimate(&delay.u, &delay.tau_hat, &mut self.seed);
        let used = match self.kind {
            EstimatorKind::Seed => &self.seed,
            EstimatorKind::Momentum => self.observer.update(meas.q, meas.qdot, &delay.u, dt),
        };
        self.tau_ext.copy_from_slice(used);
        &self.tau_ext
    }

    /// The estimate of the last [`Estimator::estimate`] (N·m).
    pub fn tau_ext(&self) -> &[f64] {
        &self.tau_ext
    }

    /// The seed's estimate `u_{i-1} - τ̂_{i-1}` of the last [`Estimator::estimate`] (N·m).
    pub fn seed_estimate(&self) -> &[f64] {
        &self.seed
    }

    /// `F̂ = (J Jᵀ)⁻¹ J τ̂ext` (N, world) of the last estimate, J the linear Jacobian at the
    /// sphere's point facing `plane`, at the measured `q`. Zero where J Jᵀ is singular.
    pub fn force(&mut self, q: &[f64], plane: &Plane) -> Vector3<f64> {
        let frame = self.sphere.frame;
        let pose = dynamics::frame_pose_at(&self.model, &mut self.data, q, frame);
        let centre = pose.transform_point(&self.sphere.offset);
        let point = pose
            .inverse()
            .transform_point(&(centre - plane.normal * self.sphere.radius));
        // `frame_pose_at` just placed the bodies at q.
        dynamics::frame_jacobian_from_placements(
            &self.model,
            &self.data,
            frame,
            &point,
            &mut self.jac,
        );
        let mut jjt = Matrix3::zeros();
        let mut jtau = Vector3::zeros();
        for j in 0..self.jac.ncols() {
            let c = self.jac.column(j);
            let col = Vector3::new(c[0], c[1], c[2]);
            jjt += col * col.transpose();
            jtau += col * self.tau_ext[j];
        }
        jjt.try_inverse()
            .map(|inv| inv * jtau)
            .unwrap_or_else(Vector3::zeros)
    }
}

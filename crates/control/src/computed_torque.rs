//! Computed-torque controller (scenario.md §3):
//!
//! `u = M(q) (q̈d - Kd (q̇ - q̇d) - Kp (q - qd)) + C(q, q̇) q̇ + G(q)`, `Kp = ωn²`, `Kd = 2 ζ ωn`.
//!
//! Evaluated as one RNEA with the reference acceleration `a = q̈d - Kd ė - Kp e`, which is
//! exactly `M a + C q̇ + G` in O(n) and without forming `M`. The controller owns its model
//! (which may differ from the plant's) and workspace.

use dynamics::{Data, Model};

use crate::params::{check_gains, ParamError};
use crate::trajectory::Desired;

#[derive(Clone, Debug)]
pub struct ComputedTorque {
    model: Model,
    data: Data,
    natural_frequency: f64,
    damping_ratio: f64,
    kp: f64,
    kd: f64,
    /// Saturation per joint (N·m), `None` = unlimited.
    limits: Option<Vec<f64>>,
    /// Reference acceleration scratch (rad/s²).
    a_ref: Vec<f64>,
    /// Zero joint velocities, for torques at rest.
    zeros: Vec<f64>,
}

impl ComputedTorque {
    /// A controller on `model` (its own copy) with natural frequency ωn (rad/s) and damping
    /// ratio ζ.
    pub fn new(
        model: Model,
        natural_frequency: f64,
        damping_ratio: f64,
    ) -> Result<Self, ParamError> {
        check_gains(natural_frequency, damping_ratio)?;
        let data = Data::new(&model);
        let n = model.dof();
        Ok(Self {
            model,
            data,
            natural_frequency,
            damping_ratio,
            kp: natural_frequency * natural_frequency,
            kd: 2.0 * damping_ratio * natural_frequency,
            limits: None,
            a_ref: vec![0.0; n],
            zeros: vec![0.0; n],
        })
    }

    /// The controller's model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// (ωn rad/s, ζ).
    pub fn gains(&self) -> (f64, f64) {
        (self.natural_frequency, self.damping_ratio)
    }

    /// (Kp 1/s², Kd 1/s).
    pub fn kp_kd(&self) -> (f64, f64) {
        (self.kp, self.kd)
    }

    /// New ωn and ζ; on error the old gains stay.
    pub fn set_gains(
        &mut self,
        natural_frequency: f64,
        damping_ratio: f64,
    ) -> Result<(), ParamError> {
        check_gains(natural_frequency, damping_ratio)?;
        self.natural_frequency = natural_frequency;
        self.damping_ratio = damping_ratio;
        self.kp = natural_frequency * natural_frequency;
        self.kd = 2.0 * damping_ratio * natural_frequency;
        Ok(())
    }

    /// Saturate each joint torque at the model's effort limit (infinite when the URDF has
    /// none) when `enabled`.
    pub fn set_torque_limits(&mut self, enabled: bool) {
        self.limits = enabled.then(|| self.model.joints().map(|j| j.effort.abs()).collect());
    }

    /// Effort limits in force, if any (N·m per joint).
    pub fn torque_limits(&self) -> Option<&[f64]> {
        self.limits.as_deref()
    }

    /// Joint torques `u` (N·m) for measured `q` (rad), `qdot` (rad/s) and the desired
    /// motion; saturated when torque limits are on. Allocation-free.
    pub fn torque(&mut self, q: &[f64], qdot: &[f64], desired: &Desired, u: &mut [f64]) {
        dynamics::place_bodies(&self.model, &mut self.data, q);
        let Self {
            model,
            data,
            a_ref,
            kp,
            kd,
            limits,
            ..
        } = self;
        Self::command(model, data, (*kp, *kd), a_ref, limits, q, qdot, desired, u);
    }

    /// [`ComputedTorque::torque`] on a workspace `placed` that already holds the bodies
    /// placed at the measured `q` on the controller's model ([`dynamics::place_bodies`]),
    /// shared with the other users of that placement in the tick. The same torques to the
    /// last bit. Overwrites the body twists, accelerations and wrenches of `placed`.
    pub fn torque_placed(
        &mut self,
        placed: &mut Data,
        q: &[f64],
        qdot: &[f64],
        desired: &Desired,
        u: &mut [f64],
    ) {
        let Self {
            model,
            a_ref,
            kp,
            kd,
            limits,
            ..
        } = self;
        Self::command(
            model,
            placed,
            (*kp, *kd),
            a_ref,
            limits,
            q,
            qdot,
            desired,
            u,
        );
    }

    /// u = ID(q, q̇, a_ref) on `data` placed at q, saturated at `limits`.
    #[allow(clippy::too_many_arguments)]
    fn command(
        model: &Model,
        data: &mut Data,
        (kp, kd): (f64, f64),
        a_ref: &mut [f64],
        limits: &Option<Vec<f64>>,
        q: &[f64],
        qdot: &[f64],
        desired: &Desired,
        u: &mut [f64],
    ) {
        for j in 0..a_ref.len() {
            let e = q[j] - desired.q[j];
            let ed = qdot[j] - desired.qd[j];
            a_ref[j] = desired.qdd[j] - kd * ed - kp * e;
        }
        let tau = dynamics::inverse_dynamics_placed(model, data, qdot, a_ref, None);
        u.copy_from_slice(tau.as_slice());
        if let Some(limits) = limits {
            for (u, l) in u.iter_mut().zip(limits) {
                *u = u.clamp(-l, *l);
            }
        }
    }

    /// Gravity compensation with damping, `u = G(q) − M(q) D q̇` (N·m), D in 1/s: the arm
    /// yields to what pushes it (the `float` reaction), each joint's motion damped with
    /// time constant 1/D whatever its inertia (a plain `D q̇` in N·m·s/rad would be unstable
    /// under the 1 ms hold on the light wrist joints). Writes G(q) into `gravity` too.
    pub fn float_torque(
        &mut self,
        q: &[f64],
        qdot: &[f64],
        damping: f64,
        gravity: &mut [f64],
        u: &mut [f64],
    ) {
        for j in 0..self.a_ref.len() {
            self.a_ref[j] = -damping * qdot[j];
        }
        // ID at zero velocity is M a + G: no Coriolis term, the damping alone.
        let tau = dynamics::inverse_dynamics(
            &self.model,
            &mut self.data,
            q,
            &self.zeros,
            &self.a_ref,
            None,
        );
        u.copy_from_slice(tau.as_slice());
        let g = dynamics::gravity_torque(&self.model, &mut self.data, q);
        gravity.copy_from_slice(g.as_slice());
    }

    /// `τ̂ = ID(qd, q̇d, q̈d)`: the torque the desired motion needs in free space, per the
    /// controller's model (N·m), written into `out`.
    pub fn desired_torque(&mut self, desired: &Desired, out: &mut [f64]) {
        let tau = dynamics::inverse_dynamics(
            &self.model,
            &mut self.data,
            &desired.q,
            &desired.qd,
            &desired.qdd,
            None,
        );
        out.copy_from_slice(tau.as_slice());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_support::sawyer;

    #[test]
    fn matches_the_formula() {
        let model = sawyer();
        let mut ct = ComputedTorque::new(model.clone(), 10.0, 1.0).unwrap();
        let mut data = Data::new(&model);
        let q = [0.1, -1.0, 0.2, 2.0, -0.1, -1.0, 3.0];
        let qdot = [0.3, -0.2, 0.1, 0.5, 0.0, 0.2, -0.4];
        let mut d = Desired::zeros(7);
        for j in 0..7 {
            d.q[j] = q[j] + 0.01 * j as f64;
            d.qd[j] = qdot[j] - 0.02;
            d.qdd[j] = 0.5 - 0.1 * j as f64;
        }
        let mut u = [0.0; 7];
        ct.torque(&q, &qdot, &d, &mut u);
        let m = dynamics::mass_matrix(&model, &mut data, &q).clone();
        let c = dynamics::velocity_product(&model, &mut data, &q, &qdot).clone();
        let g = dynamics::gravity_torque(&model, &mut data, &q).clone();
        let a: Vec<f64> = (0..7)
            .map(|j| d.qdd[j] - 20.0 * (qdot[j] - d.qd[j]) - 100.0 * (q[j] - d.q[j]))
            .collect();
        let expect = m * nalgebra::DVector::from_column_slice(&a) + c + g;
        for j in 0..7 {
            assert!(
                (u[j] - expect[j]).abs() < 1e-9,
                "joint {j}: {} vs {}",
                u[j],
                expect[j]
            );
        }
    }

    #[test]
    fn saturates_at_efforts() {
        let mut ct = ComputedTorque::new(sawyer(), 1000.0, 1.0).unwrap();
        ct.set_torque_limits(true);
        let limits = ct.torque_limits().unwrap().to_vec();
        assert_eq!(limits[0], 80.0);
        let mut d = Desired::zeros(7);
        d.q.fill(1.0);
        let mut u = [0.0; 7];
        ct.torque(&[0.0; 7], &[0.0; 7], &d, &mut u);
        for j in 0..7 {
            assert!(u[j].abs() <= limits[j] + 1e-12);
        }
    }

    #[test]
    fn gains_are_checked() {
        let mut ct = ComputedTorque::new(sawyer(), 10.0, 1.0).unwrap();
        assert!(ct.set_gains(-1.0, 1.0).is_err());
        assert!(ct.set_gains(1.0, f64::NAN).is_err());
        assert_eq!(ct.gains(), (10.0, 1.0));
        ct.set_gains(5.0, 0.5).unwrap();
        assert_eq!(ct.kp_kd(), (25.0, 5.0));
    }
}

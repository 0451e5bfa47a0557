//! Computed-torque controller (scenario.md §3):
//!
//! `u = M(q) (q̈d - Kd (q̇ - q̇d) - Kp (q - qd)) + C(q, q̇) q̇ + G(q)`, `Kp = ωn²`, `Kd = 2 ζ ωn`.
//!
//! Evaluated as one RNEA with the reference acceleration `a = q̈d - Kd ė - Kp e`, which is
//! exactly `M a + C q̇ + G` in O(n) and without forming `M`. The controller owns its model
//! (which may differ from the plant's) and workspace.

use dynamics::{Data, F64x4, Model};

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
    /// [`ComputedTorque::torque_and_desired`]'s workspace: two states on the lanes of one
    /// batched call, and their (q, v, a) packed.
    lanes: Data<F64x4>,
    packed: [Vec<F64x4>; 3],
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
        let (data, lanes) = (Data::new(&model), Data::new(&model));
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
            lanes,
            packed: std::array::from_fn(|_| vec![F64x4::default(); n]),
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

    /// [`ComputedTorque::torque`] into `u` and [`ComputedTorque::desired_torque`] into
    /// `tau_hat` at once: the two inverse dynamics (at the measured state and at the
    /// desired one) on two lanes of one batched call ([`dynamics::batch`]), each lane its
    /// scalar call to the bit. A tick that needs no placement at the measured q before the
    /// command (no momentum observer, no speed limit) saves a third of its time this way.
    pub fn torque_and_desired(
        &mut self,
        q: &[f64],
        qdot: &[f64],
        desired: &Desired,
        u: &mut [f64],
        tau_hat: &mut [f64],
    ) {
        Self::reference(self.kp_kd(), &mut self.a_ref, q, qdot, desired);
        let [q4, v4, a4] = &mut self.packed;
        // Lane 0 the measured state, lane 1 the desired; lanes 2 and 3 repeat them (their
        // results are not read).
        let two = |a: f64, b: f64| F64x4([a, b, a, b]);
        for j in 0..q.len() {
            q4[j] = two(q[j], desired.q[j]);
            v4[j] = two(qdot[j], desired.qd[j]);
            a4[j] = two(self.a_ref[j], desired.qdd[j]);
        }
        let tau = dynamics::batch::inverse_dynamics_x4(&self.model, &mut self.lanes, q4, v4, a4);
        for j in 0..u.len() {
            u[j] = tau[j].0[0];
            tau_hat[j] = tau[j].0[1];
        }
        Self::saturate(&self.limits, u);
    }

    /// The reference acceleration `a_ref = q̈d − Kd ė − Kp e` (rad/s²).
    fn reference(
        (kp, kd): (f64, f64),
        a_ref: &mut [f64],
        q: &[f64],
        qdot: &[f64],
        desired: &Desired,
    ) {
        for j in 0..a_ref.len() {
            let e = q[j] - desired.q[j];
            let ed = qdot[j] - desired.qd[j];
            a_ref[j] = desired.qdd[j] - kd * ed - kp * e;
        }
    }

    fn saturate(limits: &Option<Vec<f64>>, u: &mut [f64]) {
        if let Some(limits) = limits {
            for (u, l) in u.iter_mut().zip(limits) {
                *u = u.clamp(-l, *l);
            }
        }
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
        Self::reference((kp, kd), a_ref, q, qdot, desired);
        let tau = dynamics::inverse_dynamics_placed(model, data, qdot, a_ref, None);
        u.copy_from_slice(tau.as_slice());
        Self::saturate(limits, u);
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

    /// The command and τ̂ on two lanes of one call are the two scalar calls to the bit,
    /// saturated or not.
    #[test]
    fn torque_and_desired_on_lanes_are_the_scalar_calls() {
        for limited in [false, true] {
            let mut ct = ComputedTorque::new(sawyer(), 40.0, 0.9).unwrap();
            ct.set_torque_limits(limited);
            let q = [0.1, -1.0, 0.2, 2.0, -0.1, -1.0, 3.0];
            let qdot = [0.3, -0.2, 0.1, 0.5, 0.0, 0.2, -0.4];
            let mut d = Desired::zeros(7);
            for j in 0..7 {
                d.q[j] = q[j] + 0.3 * (j as f64 - 3.0);
                d.qd[j] = qdot[j] - 0.2;
                d.qdd[j] = 5.0 - j as f64;
            }
            let (mut u, mut tau_hat) = ([0.0; 7], [0.0; 7]);
            ct.torque(&q, &qdot, &d, &mut u);
            ct.desired_torque(&d, &mut tau_hat);
            let (mut u2, mut tau_hat2) = ([0.0; 7], [0.0; 7]);
            ct.torque_and_desired(&q, &qdot, &d, &mut u2, &mut tau_hat2);
            assert_eq!(
                u.map(f64::to_bits),
                u2.map(f64::to_bits),
                "limited {limited}"
            );
            assert_eq!(tau_hat.map(f64::to_bits), tau_hat2.map(f64::to_bits));
            // The two states differ, and with limits some joint saturates.
            assert!(u.iter().zip(&tau_hat).all(|(a, b)| a != b));
            if limited {
                let l = ct.torque_limits().unwrap();
                assert!(u.iter().zip(l).any(|(u, l)| u.abs() == *l), "{u:?}");
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(100))]
        /// The same on random measured and desired states, gains and limits.
        #[test]
        fn random_torque_and_desired_on_lanes_are_the_scalar_calls(
            (wn, zeta, limited) in (1.0..80.0f64, 0.3..1.5f64, proptest::bool::ANY),
            q in proptest::array::uniform7(-3.0..3.0f64),
            qdot in proptest::array::uniform7(-2.0..2.0f64),
            dq in proptest::array::uniform7(-3.0..3.0f64),
            dqd in proptest::array::uniform7(-2.0..2.0f64),
            dqdd in proptest::array::uniform7(-10.0..10.0f64),
        ) {
            let mut ct = ComputedTorque::new(sawyer(), wn, zeta).unwrap();
            ct.set_torque_limits(limited);
            let mut d = Desired::zeros(7);
            d.q.copy_from_slice(&dq);
            d.qd.copy_from_slice(&dqd);
            d.qdd.copy_from_slice(&dqdd);
            let (mut u, mut tau_hat) = ([0.0; 7], [0.0; 7]);
            ct.torque(&q, &qdot, &d, &mut u);
            ct.desired_torque(&d, &mut tau_hat);
            let (mut u2, mut tau_hat2) = ([0.0; 7], [0.0; 7]);
            ct.torque_and_desired(&q, &qdot, &d, &mut u2, &mut tau_hat2);
            assert_eq!(u.map(f64::to_bits), u2.map(f64::to_bits));
            assert_eq!(tau_hat.map(f64::to_bits), tau_hat2.map(f64::to_bits));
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

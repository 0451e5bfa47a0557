//! The controller's side of a tick: the estimate, the reaction, the scaling (capped by
//! `[pfl]`), the desired motion, τ̂ and the command.

use control::{Command, ReferenceMode, Strategy, TimeStamp};

use super::Simulation;

impl Simulation {
    /// The controller side of tick i at `t` (s), on the last measurement: the
    /// external-torque estimate from it and the delayed signals, the reaction (the scaling
    /// law, or a discrete strategy once a collision is detected) and its time stamp, the
    /// desired motion, its free-space torque τ̂ and the command u (into `signals`). What
    /// `control_tick_ns` times.
    pub(crate) fn control(&mut self, dt: f64, t: f64) -> TimeStamp {
        // One placement of the bodies at the measured q serves the speed limiter, the
        // momentum observer and the controller (all on the controller's model), and one
        // M(q) the limiter and the observer: each computed the same itself before.
        // Without them the command is the only user, and it places its own bodies (with
        // τ̂'s, on two lanes of one call).
        let model = self.controller.model();
        let early = self.estimator.isolates() || self.pfl.is_some();
        if early {
            dynamics::place_bodies(model, &mut self.placed, self.sensing.last().q);
            dynamics::mass_matrix_placed(model, &mut self.placed);
        }
        let cap = self.pfl_cap();
        let meas = self.sensing.last();
        let tau_ext = (self.estimator).estimate(&meas, &self.delay, dt, &mut self.placed);
        let command = self.reaction.update(tau_ext, t);
        let ts = match command {
            Command::Track { .. } if self.reaction.strategy() == Strategy::Scaling => match cap {
                Some(cap) => self.scaling.update_capped(tau_ext, cap, dt),
                None => self.scaling.update(tau_ext, dt),
            },
            Command::Track { fs_target } => match cap {
                Some(cap) => self
                    .scaling
                    .update_towards_capped(fs_target.min(cap), cap, dt),
                None => self.scaling.update_towards(fs_target, dt),
            },
            Command::Float { .. } | Command::Hold => self.scaling.update_towards(0.0, dt),
        };
        let sig = &mut self.signals;
        let (s, sd, sdd) = (ts.s, ts.s_dot, ts.s_ddot);
        self.trajectory
            .desired(s, sd, sdd, self.reference, &mut sig.desired);
        if command == Command::Hold && !sig.holding {
            sig.hold.q.copy_from_slice(meas.q);
            sig.holding = true;
        }
        let desired = if sig.holding { &sig.hold } else { &sig.desired };
        match command {
            // τ̂ is then the model's torque for holding still where the arm is, G(q̃): the
            // seed's estimate u − τ̂ = −D q̃̇ falls once the arm has yielded.
            Command::Float { damping } => self.controller.float_torque(
                meas.q,
                meas.qdot,
                damping,
                &mut sig.tau_hat,
                &mut sig.u,
            ),
            _ if !early => (self.controller).torque_and_desired(
                meas.q,
                meas.qdot,
                desired,
                &mut sig.u,
                &mut sig.tau_hat,
            ),
            _ => {
                self.controller.desired_torque(desired, &mut sig.tau_hat);
                (self.controller).torque_placed(
                    &mut self.placed,
                    meas.q,
                    meas.qdot,
                    desired,
                    &mut sig.u,
                );
            }
        }
        ts
    }

    /// `[pfl]`'s cap on fs for this tick (at the measured state, the path's tangent at the
    /// last s, the obstacles where the plant's world has them); `None` when it does not
    /// limit the speed. The approach to each body region is followed (into the record)
    /// either way.
    fn pfl_cap(&mut self) -> Option<f64> {
        let pfl = self.pfl.as_mut()?;
        let scene = self.plant.world()?;
        let s = self.scaling.s();
        (self.trajectory).desired(s, 1.0, 0.0, ReferenceMode::Scaled, &mut self.path);
        let meas = self.sensing.last();
        let cap = pfl.cap(&mut self.placed, meas.qdot, &self.path.qd, scene);
        self.record.pfl.copy_from_slice(pfl.samples());
        let cap = pfl.limiting().then_some(cap);
        self.record.pfl_cap = cap.unwrap_or(1.0);
        cap
    }
}

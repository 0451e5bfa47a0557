//! The record of one control tick: the loop's output.

use nalgebra::Vector3;

use crate::contact::ContactState;
use crate::plant::Plant;

/// Everything that happened in one control tick `i`, at time `t_i = i Δt`: the loop's
/// output, written once per tick and read by the log, the statistics and the GUI; no
/// block reads it back. Joint vectors are in model joint order; 3-vectors are world frame.
/// States and forces are those at the start of the tick (before the plant moves); `u` is
/// the torque held over the tick.
#[derive(Clone, Debug, PartialEq)]
pub struct TickRecord {
    /// Tick index i.
    pub tick: usize,
    /// Time t_i (s).
    pub t: f64,
    /// Time stamp s_i (s) and its rate fs_i.
    pub s: f64,
    pub fs: f64,
    /// True joint positions (rad) and velocities (rad/s) at t_i.
    pub q: Vec<f64>,
    pub qdot: Vec<f64>,
    /// Desired positions (rad), velocities (rad/s), accelerations (rad/s²) at s_i.
    pub q_desired: Vec<f64>,
    pub qdot_desired: Vec<f64>,
    pub qddot_desired: Vec<f64>,
    /// Commanded torque u_i (N·m).
    pub u: Vec<f64>,
    /// The external-torque estimate the scaling used at this tick (N·m).
    pub tau_ext: Vec<f64>,
    /// The seed's estimate `u_{i-1} - τ̂_{i-1}` (N·m), always computed.
    pub tau_ext_seed: Vec<f64>,
    /// True external joint torque `J(pc)ᵀ F` (N·m), averaged over the period that ended
    /// at t_i (what acted while the sensors' last period ran; the estimators estimate
    /// that same period). The instant sample would alias stick-phase friction that
    /// chatters within an integrator step.
    pub tau_ext_true: Vec<f64>,
    /// Contact-force estimate `F̂ = (Jᵀ)⁺ τ̂ext` at the sphere's plane-facing point (N).
    pub force_estimate: Vector3<f64>,
    /// `n·F̂` (N).
    pub normal_force_estimate: f64,
    /// Normal contact force fn (N) and full contact force F (N).
    pub normal_force: f64,
    pub force: Vector3<f64>,
    /// Contact force averaged over the period that ended at t_i, like `tau_ext_true` (N).
    pub force_mean: Vector3<f64>,
    /// Contact point pc = c - r n (m), also when apart (the sphere point nearest the plane).
    pub contact_point: Vector3<f64>,
    /// Sphere centre c (m).
    pub sphere_centre: Vector3<f64>,
    /// Plane point and unit normal (m) at t_i.
    pub plane_point: Vector3<f64>,
    pub plane_normal: Vector3<f64>,
    pub in_contact: bool,
    /// Penetration δ (m), negative when apart.
    pub penetration: f64,
    /// The link in contact (the index of the joint moving it) at t_i: the one carrying the
    /// largest normal force; `None` when nothing touches a moving link.
    pub contact_link: Option<usize>,
    /// The link the estimator isolates (`Estimator::identify`): the threshold rule's,
    /// refined by the geometry with whole-arm contact.
    pub contact_link_estimate: Option<usize>,
    /// The survey's threshold rule alone: the most distal joint whose momentum-observer
    /// residual exceeds `collision.isolation_threshold`.
    pub contact_link_threshold: Option<usize>,
    /// Force on each obstacle judged (`wall` first when the plane is on) over the period
    /// that ended at t_i (N).
    pub obstacle_force: Vec<f64>,
    /// Whole-arm contact points at t_i (world frame), for viewers.
    pub contacts: Vec<crate::collision::ContactPoint>,
    /// The live settings in force over tick i (after the events due at t_i).
    pub live: LiveRow,
    /// Each `[[obstacles]]` entry's position at t_i minus its position at t = 0 (m, world).
    pub obstacle_offsets: Vec<Vector3<f64>>,
}

/// The live settings of one tick, as the log writes them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveRow {
    pub scaling_enabled: bool,
    /// ωn (rad/s) and ζ.
    pub natural_frequency: f64,
    pub damping_ratio: f64,
    /// Scaling thresholds (N·m).
    pub tau_low: f64,
    pub tau_stop: f64,
    pub estimator: crate::estimator::EstimatorKind,
    /// The plane point's displacement along the normal from `obstacle.point` (m, + towards
    /// the robot), by keyframes or by a live offset.
    pub plane_offset: f64,
}

impl TickRecord {
    /// Zeros, with room for `obstacles` forces and `contacts` contact points.
    /// `movable` is the number of `[[obstacles]]` entries.
    pub(crate) fn with_room(dof: usize, obstacles: usize, contacts: usize, movable: usize) -> Self {
        let z = || vec![0.0; dof];
        Self {
            tick: 0,
            t: 0.0,
            s: 0.0,
            fs: 1.0,
            q: z(),
            qdot: z(),
            q_desired: z(),
            qdot_desired: z(),
            qddot_desired: z(),
            u: z(),
            tau_ext: z(),
            tau_ext_seed: z(),
            tau_ext_true: z(),
            force_estimate: Vector3::zeros(),
            normal_force_estimate: 0.0,
            normal_force: 0.0,
            force: Vector3::zeros(),
            force_mean: Vector3::zeros(),
            contact_point: Vector3::zeros(),
            sphere_centre: Vector3::zeros(),
            plane_point: Vector3::zeros(),
            plane_normal: Vector3::zeros(),
            in_contact: false,
            penetration: f64::NEG_INFINITY,
            contact_link: None,
            contact_link_estimate: None,
            contact_link_threshold: None,
            obstacle_force: vec![0.0; obstacles],
            contacts: Vec::with_capacity(contacts),
            live: LiveRow {
                scaling_enabled: false,
                natural_frequency: 0.0,
                damping_ratio: 0.0,
                tau_low: 0.0,
                tau_stop: 0.0,
                estimator: crate::estimator::EstimatorKind::Seed,
                plane_offset: 0.0,
            },
            obstacle_offsets: vec![Vector3::zeros(); movable],
        }
    }
}

impl TickRecord {
    /// Back to zeros with the same room (allocates: for resets, not for ticks).
    pub(crate) fn clear(&mut self) {
        *self = Self::with_room(
            self.q.len(),
            self.obstacle_force.len(),
            self.contacts.capacity(),
            self.obstacle_offsets.len(),
        );
    }

    /// Adds the whole-arm contacts of the plant's last [`Plant::sense`] to the hand
    /// sphere's figures already in the record (normal force, force, in contact, depth), names
    /// the link in contact, and takes each judged obstacle's force over the period.
    pub(crate) fn take_whole_arm(&mut self, hand: &ContactState, plant: &Plant) {
        let model = plant.model();
        let mut best = 0.0;
        self.contact_link = None;
        if hand.in_contact {
            best = hand.normal_force;
            self.contact_link = model.frame_body(plant.contact().sphere.frame);
        }
        self.contacts.clear();
        let mut k = 0;
        if plant.plane_on() {
            self.obstacle_force[0] = plant.mean_contact_force().norm();
            k = 1;
        }
        let Some(world) = plant.world() else {
            return;
        };
        for c in world.contacts() {
            self.normal_force += c.normal_force;
            self.force += c.force;
            self.in_contact = true;
            if c.depth > self.penetration {
                self.penetration = c.depth;
                self.contact_point = c.point;
            }
            let body = world.links[c.link].body;
            if body.is_some() && c.normal_force > best {
                best = c.normal_force;
                self.contact_link = body;
            }
            if self.contacts.len() < self.contacts.capacity() {
                self.contacts.push(*c);
            }
        }
        for (slot, f) in self.obstacle_force[k..]
            .iter_mut()
            .zip(plant.mean_obstacle_forces())
        {
            *slot = f.norm();
        }
    }
}

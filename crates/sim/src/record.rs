//! The record of one control tick: the loop's output.

use nalgebra::Vector3;

use crate::collision::Other;
use crate::contact::ContactState;
use crate::iso::ObstacleSample;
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
    /// The run's contact force (N): the largest of the obstacles' contact forces
    /// (`obstacles[k].force`, the largest patch's normal force) at t_i; the one figure the
    /// summary's `peak_contact_force`, the closing-window figures and the verdicts take.
    /// For the seed (the hand sphere on the wall) it is the sphere's normal force.
    pub normal_force: f64,
    /// Sum of the contact points' forces, each on the link it is recorded for (N).
    pub force: Vector3<f64>,
    /// Contact force averaged over the period that ended at t_i, like `tau_ext_true` (N):
    /// the hand sphere's and the whole arm's.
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
    /// Each judged obstacle's contact at t_i (`wall` first when the plane is on): its
    /// contact force (the largest patch's), the sum of its patches, the link of the
    /// largest, and the approach speed there.
    pub obstacles: Vec<ObstacleSample>,
    /// Whole-arm contact points at t_i (world frame), for viewers.
    pub contacts: Vec<crate::collision::ContactPoint>,
    /// The live settings in force over tick i (after the events due at t_i).
    pub live: LiveRow,
    /// Each `[[obstacles]]` entry's position at t_i minus its position at t = 0 (m, world).
    pub obstacle_offsets: Vec<Vector3<f64>>,
    /// `[pfl]`: the cap on fs of this tick (1 when off or nothing near), and each
    /// body-region obstacle's figures (empty when off).
    pub pfl_cap: f64,
    pub pfl: Vec<crate::pfl::PflSample>,
    /// Each `[[disturbances]]` entry over tick i: its force (N, world) and its point of
    /// application at t_i (m, world).
    pub pushes: Vec<(Vector3<f64>, Vector3<f64>)>,
}

/// The live settings of one tick, as the log writes them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveRow {
    pub scalars: crate::live::LiveScalars,
    /// The plane point's displacement along the normal from `obstacle.point` (m, + towards
    /// the robot), by keyframes or by a live offset.
    pub plane_offset: f64,
}

impl std::ops::Deref for LiveRow {
    type Target = crate::live::LiveScalars;
    fn deref(&self) -> &crate::live::LiveScalars {
        &self.scalars
    }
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
            obstacles: vec![ObstacleSample::default(); obstacles],
            contacts: Vec::with_capacity(contacts),
            live: LiveRow {
                scalars: crate::live::LiveScalars {
                    scaling_enabled: false,
                    natural_frequency: 0.0,
                    damping_ratio: 0.0,
                    tau_low: 0.0,
                    tau_stop: 0.0,
                    estimator: crate::estimator::EstimatorKind::Seed,
                },
                plane_offset: 0.0,
            },
            obstacle_offsets: vec![Vector3::zeros(); movable],
            pfl_cap: 1.0,
            pfl: Vec::new(),
            pushes: Vec::new(),
        }
    }
}

impl TickRecord {
    /// Back to zeros with the same room (allocates: for resets, not for ticks).
    pub(crate) fn clear(&mut self) {
        let pfl = self.pfl.len();
        *self = Self::with_room(
            self.q.len(),
            self.obstacles.len(),
            self.contacts.capacity(),
            self.obstacle_offsets.len(),
        );
        self.pfl = vec![crate::pfl::PflSample::NONE; pfl];
    }

    /// Adds the whole-arm contacts of the plant's last [`Plant::sense`] to the hand
    /// sphere's figures already in the record (force, in contact, depth), names the link
    /// in contact, and takes each judged obstacle's contact: the run's contact force is
    /// the largest of theirs.
    pub(crate) fn take_whole_arm(&mut self, hand: &ContactState, plant: &Plant) {
        let model = plant.model();
        let mut best = 0.0;
        self.contact_link = None;
        self.obstacles.fill(ObstacleSample::default());
        if hand.in_contact {
            best = hand.normal_force;
            self.contact_link = model.frame_body(plant.hand().sphere.frame);
        }
        self.contacts.clear();
        let mut k = 0;
        if plant.hand().on() {
            if hand.in_contact {
                // The wall's one patch: the hand sphere, closing along −n.
                self.obstacles[0] = ObstacleSample {
                    force: hand.normal_force,
                    force_sum: hand.normal_force,
                    body: self.contact_link,
                    approach_speed: hand.approach_speed,
                    point: hand.point,
                    normal: self.plane_normal,
                    reflected_mass: None,
                };
            }
            k = 1;
        }
        if let Some(world) = plant.world() {
            for c in world.contacts() {
                self.force += c.force;
                self.in_contact = true;
                // The deepest contact (the hand's gap to a plane that is off is NaN).
                if self.penetration.is_nan() || c.depth > self.penetration {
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
            gather_patches(world, &mut self.obstacles[k..]);
        }
        self.normal_force = self.obstacles.iter().map(|o| o.force).fold(0.0, f64::max);
    }
}

/// Each obstacle's patches from the world's contacts: a patch is one body's points on
/// that obstacle (all of the body's shapes), its force the sum of their normal forces.
/// Allocation-free: the few contacts of a tick are scanned once per (obstacle, body) pair
/// seen first.
fn gather_patches(world: &crate::collision::CollisionWorld, out: &mut [ObstacleSample]) {
    let contacts = world.contacts();
    let body_of = |c: &crate::collision::ContactPoint| world.links[c.link].body;
    for (i, c) in contacts.iter().enumerate() {
        let Other::Obstacle(oi) = c.other else {
            continue;
        };
        let body = body_of(c);
        let first = !contacts[..i]
            .iter()
            .any(|d| d.other == c.other && body_of(d) == body);
        if !first {
            continue;
        }
        let (mut force, mut speed_weighted) = (0.0, 0.0);
        let mut deepest = c;
        for d in contacts[i..]
            .iter()
            .filter(|d| d.other == c.other && body_of(d) == body)
        {
            force += d.normal_force;
            speed_weighted += d.normal_force * d.approach_speed;
            if d.depth > deepest.depth {
                deepest = d;
            }
        }
        let o = &mut out[oi];
        o.force_sum += force;
        if force > o.force {
            o.force = force;
            o.body = body;
            o.point = deepest.point;
            o.normal = deepest.normal;
            // The patch's speed, weighted by where it presses.
            o.approach_speed = if force > 0.0 {
                speed_weighted / force
            } else {
                c.approach_speed
            };
        }
    }
}

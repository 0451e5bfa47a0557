//! The simulated robot: forward dynamics `M q̈ + C q̇ + G = u - τf + Σ J(pc)ᵀ F` with the
//! collision world's contacts (the hand sphere against the wall, the link shapes against
//! the obstacles) re-evaluated at every integrator stage, `u` held over the control period
//! (zero-order hold), optional joint friction.

use dynamics::{Data, Model};
use nalgebra::Vector3;

use crate::collision::{CollisionWorld, HandLane, HandWall, LaneOf, Placed};
use crate::contact::ContactState;
use crate::integrator::{Integrator, Stepper};
use crate::scenario;
use crate::scene::Scene;

mod batch;
pub use batch::{PlantBatch, PlantLane, LANES};

/// Joint friction: viscous `b v` plus regularised Coulomb `fc tanh(v / v_c)` (N·m).
#[derive(Clone, Debug, PartialEq)]
pub struct JointFriction {
    /// Viscous coefficients (N·m·s/rad), one per joint (zeros = none).
    pub viscous: Vec<f64>,
    /// Coulomb levels (N·m), one per joint.
    pub coulomb: Vec<f64>,
    /// Regularisation speed v_c (rad/s).
    pub coulomb_velocity: f64,
}

impl JointFriction {
    /// The friction `[plant]` describes for `dof` joints (empty vectors = none).
    pub fn new(spec: &scenario::PlantSpec, dof: usize) -> Self {
        let or_zeros = |v: &Vec<f64>| {
            if v.is_empty() {
                vec![0.0; dof]
            } else {
                v.clone()
            }
        };
        Self {
            viscous: or_zeros(&spec.viscous_friction),
            coulomb: or_zeros(&spec.coulomb_friction),
            coulomb_velocity: spec.coulomb_velocity,
        }
    }

    fn is_none(&self) -> bool {
        self.viscous.iter().chain(&self.coulomb).all(|c| *c == 0.0)
    }
}

/// An external force on a link (`[[disturbances]]`): the body it acts on, the point of
/// application in that body's frame (m), and the force held over the current control
/// period (N, world frame).
#[derive(Clone, Debug, PartialEq)]
pub struct Push {
    pub body: usize,
    pub point: Vector3<f64>,
    pub force: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct Plant {
    model: Model,
    data: Data,
    /// The integrated state: the joint positions (rad) and velocities (rad/s), then for
    /// each `"free"` obstacle its offset (m) and velocity (m/s), three entries each.
    q: Vec<f64>,
    v: Vec<f64>,
    /// Joints of the robot: the first `dof` entries of `q` and `v`.
    dof: usize,
    /// Simulated time (s).
    t: f64,
    q_init: Vec<f64>,
    friction: JointFriction,
    has_friction: bool,
    stepper: Stepper,
    /// Integrator steps per control period.
    substeps: u32,
    /// Scratch: total joint torque of one stage (N·m).
    tau: Vec<f64>,
    /// J(pc)ᵀ F averaged over the last [`Plant::advance`] (stage-weighted) (N·m).
    tau_contact_mean: Vec<f64>,
    /// Contact force averaged the same way (N, world).
    force_mean: Vector3<f64>,
    /// Scratch: J(pc)ᵀ F of one stage (N·m).
    tau_stage: Vec<f64>,
    /// Every contact: the hand sphere against the wall, and the link shapes against the
    /// obstacles when the scenario has whole-arm contact.
    world: CollisionWorld,
    /// The scenario has obstacles or self-collision (the world has more than the hand).
    whole_arm: bool,
    /// External forces on links (empty: none, and nothing is added).
    pushes: Vec<Push>,
}

impl Plant {
    /// A plant starting at rest at `q0` (rad), time 0, its contacts those of `world`
    /// (which holds the hand sphere; `whole_arm`: also link shapes against obstacles).
    pub fn new(
        model: Model,
        q0: &[f64],
        world: CollisionWorld,
        whole_arm: bool,
        friction: JointFriction,
        integrator: Integrator,
        substeps: u32,
    ) -> Self {
        let dof = model.dof();
        assert_eq!(q0.len(), dof, "q0 length checked by the scenario");
        assert!(
            world.hand().is_some(),
            "the plant's world holds the hand sphere"
        );
        // The free obstacles' offsets and velocities ride after the joints.
        let n = dof + 3 * world.obstacles.iter().filter(|o| o.free.is_some()).count();
        let mut q_init = q0.to_vec();
        q_init.resize(n, 0.0);
        Self {
            data: Data::new(&model),
            q: q_init.clone(),
            v: vec![0.0; n],
            dof,
            t: 0.0,
            q_init,
            has_friction: !friction.is_none(),
            friction,
            stepper: Stepper::new(integrator, n),
            substeps: substeps.max(1),
            tau: vec![0.0; dof],
            tau_contact_mean: vec![0.0; dof],
            tau_stage: vec![0.0; dof],
            force_mean: Vector3::zeros(),
            world,
            whole_arm,
            pushes: Vec::new(),
            model,
        }
    }

    /// The whole-arm contact world (its contacts are those of the last [`Plant::sense`]
    /// or integrator stage); `None` when the scenario has no obstacle or self-collision.
    pub fn world(&self) -> Option<&CollisionWorld> {
        self.whole_arm.then_some(&self.world)
    }

    pub fn world_mut(&mut self) -> Option<&mut CollisionWorld> {
        self.whole_arm.then_some(&mut self.world)
    }

    /// Every contact of the plant, the hand sphere's included, whole-arm or not.
    pub fn collision(&self) -> &CollisionWorld {
        &self.world
    }

    /// The hand sphere and its wall, with their last contact.
    pub fn hand(&self) -> &HandWall {
        self.world.hand().expect("checked at construction")
    }

    /// The external forces on links; their `force` is what acts over the next
    /// [`Plant::advance`] (set it before each).
    pub fn set_pushes(&mut self, pushes: Vec<Push>) {
        self.pushes = pushes;
    }

    pub fn pushes(&self) -> &[Push] {
        &self.pushes
    }

    pub fn pushes_mut(&mut self) -> &mut [Push] {
        &mut self.pushes
    }

    /// Back to rest at the initial configuration, time 0.
    pub fn reset(&mut self) {
        self.q.copy_from_slice(&self.q_init);
        self.v.fill(0.0);
        self.t = 0.0;
        self.tau_contact_mean.fill(0.0);
        self.force_mean = Vector3::zeros();
        self.world.forget();
    }

    pub fn model(&self) -> &Model {
        &self.model
    }
    /// Joint positions (rad).
    pub fn q(&self) -> &[f64] {
        &self.q[..self.dof]
    }
    /// Joint velocities (rad/s).
    pub fn v(&self) -> &[f64] {
        &self.v[..self.dof]
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Sets the state directly (tests, benchmarks).
    pub fn set_state(&mut self, q: &[f64], v: &[f64], t: f64) {
        self.q[..self.dof].copy_from_slice(q);
        self.v[..self.dof].copy_from_slice(v);
        self.t = t;
    }

    /// The hand sphere's contact at the current state (time `t`, s) against the wall where
    /// `scene` has it: what a force sensor on the hand would read (for the record; the
    /// controller never sees it). The whole-arm contacts at this state are then in
    /// [`Plant::world`].
    pub fn sense(&mut self, scene: &Scene, t: f64) -> ContactState {
        let Self {
            model,
            data,
            q,
            v,
            dof,
            world,
            ..
        } = self;
        let (q, x) = q.split_at(*dof);
        let (v, xd) = v.split_at(*dof);
        dynamics::body_placements(model, data, q);
        world.set_free_states(x, xd);
        world.evaluate(model, data, v, scene, t, None);
        *self.hand().state()
    }

    /// `J(pc)ᵀ F` averaged over the last [`Plant::advance`] (N·m): the external torque that
    /// actually acted over the period, each step's stages combined with the integrator's
    /// weights. Unlike the sample at one state, it does not alias contact forces that
    /// change within a step (stiff stick-phase friction does).
    pub fn mean_external_torque(&self) -> &[f64] {
        &self.tau_contact_mean
    }

    /// The contact force on the robot from the hand sphere's plane and every obstacle,
    /// averaged over the last [`Plant::advance`] like [`Plant::mean_external_torque`] (N,
    /// world).
    pub fn mean_contact_force(&self) -> Vector3<f64> {
        self.force_mean
    }

    /// Holds `u` (N·m) for `dt` seconds in `substeps` integrator steps; the obstacles move
    /// as `scene` says, evaluated at every stage time.
    pub fn advance(&mut self, u: &[f64], dt: f64, scene: &Scene) {
        let h = dt / f64::from(self.substeps);
        let t0 = self.begin_advance();
        for k in 0..self.substeps {
            self.step_from(t0 + f64::from(k) * h, u, h, scene);
        }
        self.end_advance(t0, dt);
    }

    /// The start of an [`Plant::advance`]: the period's means cleared; returns its start time.
    fn begin_advance(&mut self) -> f64 {
        self.tau_contact_mean.fill(0.0);
        self.force_mean = Vector3::zeros();
        self.t
    }

    /// The end of an [`Plant::advance`] of `dt` from `t0`: the sums of the period's
    /// substeps become means.
    fn end_advance(&mut self, t0: f64, dt: f64) {
        let scale = 1.0 / f64::from(self.substeps);
        for t in &mut self.tau_contact_mean {
            *t *= scale;
        }
        self.force_mean *= scale;
        self.t = t0 + dt;
    }

    /// One integrator step of `h` seconds with torque `u` (what `plant_step_ns` times);
    /// [`Plant::mean_external_torque`] then holds that step's average.
    pub fn step(&mut self, u: &[f64], h: f64, scene: &Scene) {
        let t = self.begin_advance();
        self.step_from(t, u, h, scene);
        self.t = t + h;
    }

    fn step_from(&mut self, t: f64, u: &[f64], h: f64, scene: &Scene) {
        let n = self.dof;
        for s in 0..self.stepper.stages() {
            let c = self.stepper.prepare_stage(s, h, &self.q, &self.v);
            let (qs, _, _) = self.stepper.stage(s);
            dynamics::body_placements(&self.model, &mut self.data, &qs[..n]);
            self.stage_forces(t + c * h, s, u, scene, None);
            let Self {
                model,
                data,
                stepper,
                tau,
                ..
            } = self;
            let (_, vs, acc) = stepper.stage(s);
            // The bodies are placed at the stage's q (above).
            let a = dynamics::forward_dynamics_from_placements(model, data, &vs[..n], tau, None);
            acc[..n].copy_from_slice(a.as_slice());
        }
        self.stepper.finish(h, &mut self.q, &mut self.v);
    }

    /// Everything of stage `s` (at time `ts`, s) but the robot's dynamics, with the bodies
    /// placed at the stage's q in `data` (or in `lane`, a batch's): the joint torque (`u`
    /// less friction plus every contact's and push's `Jᵀ F`) into `tau`, the free
    /// obstacles' accelerations into the stage's, and the stage's share of the period's
    /// means.
    fn stage_forces(
        &mut self,
        ts: f64,
        s: usize,
        u: &[f64],
        scene: &Scene,
        lane: Option<LaneOf<'_>>,
    ) {
        self.begin_stage_forces(s);
        let Self {
            model,
            data,
            dof,
            stepper,
            tau_stage,
            world,
            pushes,
            ..
        } = self;
        let vs = &stepper.stage(s).1[..*dof];
        match lane {
            Some(lane) => contact_torque(model, &lane, world, pushes, vs, scene, ts, tau_stage),
            None => contact_torque(model, &*data, world, pushes, vs, scene, ts, tau_stage),
        }
        self.end_stage_forces(s, u);
    }

    /// The start of [`Plant::stage_forces`]: no contact torque yet, the free obstacles at
    /// the stage's state.
    fn begin_stage_forces(&mut self, s: usize) {
        self.tau_stage.fill(0.0);
        let n = self.dof;
        let (qs_all, vs_all, _) = self.stepper.stage(s);
        self.world.set_free_states(&qs_all[n..], &vs_all[n..]);
    }

    /// The end of [`Plant::stage_forces`], after the contacts' `Jᵀ F` into `tau_stage`
    /// and their forces into the world.
    fn end_stage_forces(&mut self, s: usize, u: &[f64]) {
        let Self {
            dof,
            friction,
            has_friction,
            stepper,
            tau,
            tau_stage,
            tau_contact_mean,
            force_mean,
            world,
            ..
        } = self;
        let w = stepper.stage_weights()[s];
        let n = *dof;
        let (_, vs_all, acc_all) = stepper.stage(s);
        // The robot's joints first; then the free obstacles' accelerations (m/s²).
        let vs = &vs_all[..n];
        let xdds = &mut acc_all[n..];
        *force_mean += world.hand_force() * w;
        for f in world.obstacle_forces() {
            *force_mean += f * w;
        }
        world.free_accelerations(xdds);
        // u less friction, then the contacts: one loop (a copy of u first was a memmove
        // call per stage).
        for j in 0..tau.len() {
            let mut t = u[j];
            if *has_friction {
                t -= friction.viscous[j] * vs[j]
                    + friction.coulomb[j] * (vs[j] / friction.coulomb_velocity).tanh();
            }
            tau[j] = t + tau_stage[j];
            tau_contact_mean[j] += w * tau_stage[j];
        }
    }

    /// Whether this plant's stage forces are its hand sphere's contact alone (no link
    /// shapes or obstacles, so no free obstacle either, and no push): what a batch
    /// evaluates in lanes. The hand's body when so.
    fn hand_only(&self) -> Option<usize> {
        let alone =
            self.world.hand_only() && self.pushes.iter().all(|p| p.force == Vector3::zeros());
        alone.then(|| self.hand().body()).flatten()
    }

    /// Stage `s`'s hand, for the batch: begins the stage's forces and lends the hand with
    /// its wall at `ts` (s) and the contact torque it adds into.
    fn hand_lane(&mut self, s: usize, ts: f64, scene: &Scene) -> HandLane<'_> {
        self.begin_stage_forces(s);
        HandLane {
            hand: self.world.hand_mut().expect("checked at construction"),
            plane: scene.plane_at(ts),
            tau: &mut self.tau_stage,
        }
    }

    /// Kinetic plus potential energy (J) at the current state: the robot's.
    pub fn energy(&mut self) -> f64 {
        let (q, v) = (&self.q[..self.dof], &self.v[..self.dof]);
        dynamics::kinetic_energy(&self.model, &mut self.data, q, v)
            + dynamics::potential_energy(&self.model, &mut self.data, q)
    }
}

/// Every contact's and push's `Jᵀ F` (N·m) into `tau` at the bodies `placed` (at joint
/// velocities `v`, rad/s, obstacles where `scene` has them at `t`, s).
#[allow(clippy::too_many_arguments)]
fn contact_torque<P: Placed + ?Sized>(
    model: &Model,
    placed: &P,
    world: &mut CollisionWorld,
    pushes: &[Push],
    v: &[f64],
    scene: &Scene,
    t: f64,
    tau: &mut [f64],
) {
    world.evaluate(model, placed, v, scene, t, Some(tau));
    for p in pushes.iter().filter(|p| p.force != Vector3::zeros()) {
        let at = placed.body_pose(p.body).transform_point(&p.point);
        crate::collision::add_jt_force(model, placed, Some(p.body), &at, &p.force, tau);
    }
}

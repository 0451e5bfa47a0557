//! The loop. [`Simulation::tick`] wires one control tick in the order of the seed's block
//! diagram (design.md); `docs/architecture.md` draws it. Every block reads the signals it
//! is given and returns or writes its own; the one arrow pointing backwards is the delay
//! `z⁻¹` that carries u and τ̂ of tick i−1 to the estimators of tick i.
//!
//! The CLI ([`Simulation::run_to_end`]) and the GUI (calling [`Simulation::tick`] at its
//! own pace, with [`LiveSettings`]) drive the same function. After [`Simulation::new`] a
//! tick allocates nothing (the log is preallocated for the whole run).

use std::time::Instant;

use control::ReferenceMode;
use control::{
    ComputedTorque, Desired, ParamError, Quintic, Reaction, TimeStamp, TrajectoryScaling,
};
use dynamics::Model;
use nalgebra::Vector3;

use crate::collision::{CollisionWorld, HandWall};
use crate::contact::{ContactLaw, ContactState, Plane, Sphere};
use crate::estimator::{Delay, Estimator};
use crate::events::TimedEvent;
use crate::log::Log;
use crate::plant::{JointFriction, Plant};
use crate::record::TickRecord;
use crate::scenario::{Scenario, ScenarioError};
use crate::scene::Scene;
use crate::sensing::Sensing;
use crate::stability;

mod control_side;
mod live;
mod lockstep;
mod push;

use crate::stats::{Stats, Summary};
pub use lockstep::{run_lockstep, Lockstep};
pub use push::Grab;

/// Errors of building or steering a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A scenario field is wrong (names the file or `--set`, the line and the field).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A live parameter change was refused; the old value stays.
    #[error(transparent)]
    Parameter(#[from] ParamError),
    /// The run stopped on a non-finite or diverging state.
    #[error(transparent)]
    Diverged(#[from] Diverged),
}

/// Why a run stopped before its end: at which tick time, what went wrong, and the likely
/// cause read from the scenario's numbers.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the run diverged at t = {t:.3} s: {what}; {cause}")]
pub struct Diverged {
    /// Time of the tick after which the state was found bad (s).
    pub t: f64,
    pub what: String,
    pub cause: String,
}

/// Where a run is.
#[derive(Clone, Debug, PartialEq)]
pub enum RunState {
    Running,
    /// The scenario's duration is reached.
    Finished,
    Diverged(Diverged),
}

/// Joint speed beyond which the state counts as diverged (rad/s or m/s): no arm moves a
/// joint at 10⁴ rad/s; an integrator that blew up passes it within a few steps.
const DIVERGED_SPEED: f64 = 1e4;

/// Rows of log preallocated at most: 10 s of a 1 ms loop, ~7 MB for a 7-joint arm.
const LOG_ROWS_PREALLOCATED: usize = 10_000;

/// The signals the controller side produces in one tick, passed from block to block.
#[derive(Clone, Debug)]
struct Signals {
    /// Desired motion at the time stamp (rad, rad/s, rad/s²).
    desired: Desired,
    /// Its free-space torque τ̂ = ID(desired) (N·m).
    tau_hat: Vec<f64>,
    /// Commanded torque u (N·m), held over the period.
    u: Vec<f64>,
    /// Where a reaction that ended holds the arm (rad; zero velocity and acceleration),
    /// taken from the measurement when the hold begins.
    hold: Desired,
    holding: bool,
}

/// One simulated run: plant, sensing, estimators, scaling, controller, obstacle and log.
pub struct Simulation {
    scenario: Scenario,
    /// Control period Δt (s): the one copy the loop uses, handed to every block per tick.
    dt: f64,
    total_ticks: usize,
    log_every: usize,
    logging: bool,
    tick: usize,
    state: RunState,

    /// Every obstacle's motion (the plane's and the `[[obstacles]]`'), read by the plant's
    /// world and the estimator.
    scene: Scene,
    plant: Plant,
    sensing: Sensing,
    estimator: Estimator,
    delay: Delay,
    scaling: TrajectoryScaling,
    reaction: Reaction,
    trajectory: Quintic,
    reference: ReferenceMode,
    controller: ComputedTorque,
    signals: Signals,

    record: TickRecord,
    log: Log,
    stats: Stats,
    /// What looked wrong in the scenario but runs (see `stability::warnings`), and a
    /// start in penetration.
    warnings: Vec<String>,
    /// The scenario's `[[events]]`, and the first one not yet applied.
    events: Vec<TimedEvent>,
    /// Events whose gains or thresholds the loop refused when they came due (a live change
    /// since the load made the pair invalid): the event's time (s) and why. Room for one
    /// per event is made at the start, so the tick never grows it.
    refused_events: Vec<(f64, control::ParamError)>,
    next_event: usize,
    /// Longest step of a live obstacle offset per tick (m): `live.max_offset_speed · Δt`.
    max_offset_step: f64,
    /// The reflected mass at a first touch: a workspace on the plant's model, and a frame
    /// on each body (the points are taken in its coordinates).
    reflect: dynamics::Data,
    body_frame: Vec<dynamics::FrameId>,
    /// `[[disturbances]]`: each entry's link frame and point on it (m).
    push_frames: push::PushFrames,
    /// A viewer's spring on one of the entries (the GUI's Ctrl+drag), if held.
    grab: Option<push::Grab>,
    /// `[pfl]`'s speed limiter, and the path tangent q'(s) it reads (a workspace).
    pfl: Option<crate::pfl::Pfl>,
    path: Desired,
    /// The tick's dynamics workspace on the controller's model: the bodies placed at the
    /// measured q (and M(q)), shared by the limiter, the observer and the controller.
    placed: dynamics::Data,
}

/// Loads the robot a scenario names: the URDF, the removed bodies, gravity, the folders
/// its `package://` meshes are looked up in. Errors point at the scenario field.
pub fn load_model(sc: &Scenario) -> Result<Model, ScenarioError> {
    let mut model =
        Model::load(&sc.urdf_location()).map_err(|e| sc.error_at("robot.urdf", e.to_string()))?;
    model.package_dirs = sc.package_dir_paths();
    for (i, body) in sc.robot.removed_bodies().iter().enumerate() {
        model
            .remove_body(body)
            .map_err(|e| sc.error_at(&format!("robot.remove_bodies[{i}]"), e.message))?;
    }
    let g = sc.robot.gravity;
    model.set_gravity(Vector3::new(g[0], g[1], g[2]));
    Ok(model)
}

/// The name of a body (the index of the joint moving it; `None` for the fixed base): its
/// link, the first frame riding on it.
pub fn body_name(model: &Model, body: Option<usize>) -> String {
    model
        .frames()
        .iter()
        .find(|f| f.body == body)
        .map_or_else(|| "base".to_string(), |f| f.name.clone())
}

/// The plant's robot: the model plus the payload of `[plant]`, which the controller and
/// the estimators do not know about (a model error, as a real hand picking something up).
fn plant_model(sc: &Scenario, mut model: Model) -> Result<Model, ScenarioError> {
    let p = &sc.plant;
    if p.payload_mass > 0.0 {
        model
            .add_payload(
                &sc.contact.frame,
                "safetrack_payload",
                p.payload_mass,
                Vector3::from(p.payload_offset),
                nalgebra::Matrix3::zeros(),
            )
            .map_err(|e| sc.error_at("plant.payload_mass", e.message))?;
    }
    Ok(model)
}

impl Simulation {
    /// Validates the scenario, loads the robot and preallocates everything the run needs.
    pub fn new(sc: &Scenario) -> Result<Simulation, SimError> {
        sc.validate()?;
        let events = sc.timed_events()?;
        let model = load_model(sc)?;
        let frame_names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
        sc.validate_for_model(model.dof(), &frame_names)?;
        stability::check_before_run(&model, sc)?;
        let n = model.dof();
        let frame = model
            .frame_id(&sc.contact.frame)
            .expect("validate_for_model checked the frame");
        let sphere = Sphere::new(frame, &sc.contact);
        let (t, s, c) = (&sc.trajectory, &sc.scaling, &sc.controller);

        let trajectory = Quintic::new(&t.q0, &t.q1, t.t_start, t.duration)?;
        let mut scaling = TrajectoryScaling::new(s.law, s.tau_low, s.tau_stop, s.rate, s.enabled)?;
        scaling.set_reaction_dynamics(s.bandwidth, s.damping)?;
        let reaction = Reaction::new(sc.reaction.strategy, sc.reaction.params())?;
        // The controller and the estimators own copies of the model: a scenario could give
        // them a different one than the plant's.
        let mut controller =
            ComputedTorque::new(model.clone(), c.natural_frequency, c.damping_ratio)?;
        controller.set_torque_limits(c.torque_limits);
        let mut estimator = Estimator::new(model.clone(), s.estimator, s.observer_gain, sphere)?;
        let whole_arm = sc.whole_arm_contact();
        let world = match whole_arm {
            true => CollisionWorld::new(&model, sc, &t.q0)?,
            false => CollisionWorld::empty(),
        };
        // The estimator's and the speed limiter's copies: the obstacles' geometry, not the
        // hand sphere's wall (the estimator has the sphere itself).
        estimator.set_isolation(
            sc.collision.isolation_threshold,
            whole_arm.then(|| world.clone()),
        );
        let pfl = whole_arm
            .then(|| crate::pfl::Pfl::new(&sc.pfl, &model, &world))
            .flatten();
        let hand = HandWall::new(
            &model,
            sphere,
            ContactLaw::from(&sc.contact),
            sc.obstacle.enabled,
        );
        let contact_room = world.contacts_capacity();
        let m = &sc.simulation;
        let mut plant = Plant::new(
            plant_model(sc, model)?,
            &t.q0,
            world.with_hand(hand),
            whole_arm,
            JointFriction::new(&sc.plant, n),
            m.integrator,
            m.substeps,
        );
        let (pushes, push_frames) = push::resolve(sc, plant.model())?;
        plant.set_pushes(pushes);
        let judged = crate::stats::judged_obstacles(sc);
        let names = plant.model().joint_names();
        let total_ticks = (m.duration / c.period).round().max(1.0) as usize;
        let log_every = m.log_every as usize;
        // Preallocated for the whole run up to a bound; a longer run is streamed by its
        // driver in chunks of this size (see `run_for`).
        let rows = total_ticks.div_ceil(log_every).min(LOG_ROWS_PREALLOCATED);
        let judged_names: Vec<&str> = judged.iter().map(|j| j.name.as_str()).collect();
        let movable: Vec<&str> = sc.obstacles.iter().map(|o| o.name.as_str()).collect();
        let bodies: Vec<String> = (0..n).map(|b| body_name(plant.model(), Some(b))).collect();
        let mut log = Log::for_run(&names, &judged_names, &movable, rows).with_link_names(&bodies);
        let pfl_names: Vec<String> = pfl
            .iter()
            .flat_map(|p| p.target_names().map(String::from))
            .collect();
        if let Some(p) = &pfl {
            let refs: Vec<&str> = pfl_names.iter().map(String::as_str).collect();
            log = log.with_pfl(&refs, p.limiting());
        }
        let log = log.with_pushes(sc.disturbances.len());

        let body_frame = (0..n)
            .map(|b| {
                let frames = plant.model().frames();
                frames.iter().position(|f| f.body == Some(b)).unwrap_or(0)
            })
            .collect();
        let mut sim = Simulation {
            reflect: dynamics::Data::new(plant.model()),
            body_frame,
            push_frames,
            grab: None,
            pfl,
            path: Desired::zeros(n),
            placed: dynamics::Data::new(controller.model()),
            scenario: sc.clone(),
            dt: c.period,
            total_ticks,
            log_every,
            logging: true,
            tick: 0,
            state: RunState::Running,
            scene: Scene::new(sc),
            sensing: Sensing::new(&sc.sensors, n),
            estimator,
            delay: Delay::new(n),
            scaling,
            reaction,
            trajectory,
            reference: s.reference,
            controller,
            signals: Signals {
                desired: Desired::zeros(n),
                tau_hat: vec![0.0; n],
                u: vec![0.0; n],
                hold: Desired::zeros(n),
                holding: false,
            },
            record: {
                let mut r = TickRecord::with_room(n, judged.len(), contact_room, movable.len());
                r.pfl = vec![crate::pfl::PflSample::NONE; pfl_names.len()];
                r
            },
            log,
            stats: Stats::new(n, (total_ticks - 1) as f64 * c.period)
                .with_obstacles(
                    &judged,
                    (crate::stats::CLOSING_WINDOW_S / c.period).round() as usize,
                )
                .with_path_end(t.t_start + t.duration)
                .with_approach(
                    judged
                        .iter()
                        .map(|j| pfl_names.iter().position(|p| *p == j.name))
                        .collect(),
                ),
            warnings: Vec::new(),
            refused_events: Vec::with_capacity(2 * events.len()),
            events,
            next_event: 0,
            max_offset_step: sc.live.max_offset_speed * c.period,
            plant,
        };
        sim.start();
        Ok(sim)
    }

    /// Before tick 0 the record shows where the sphere and the plane start (what a viewer
    /// draws); every other field is zero.
    fn set_initial_record(&mut self) {
        self.record.clear();
        let plane = self.scene.plane_at(0.0);
        let contact = self.plant.sense(&self.scene, 0.0);
        self.record.sphere_centre = contact.centre;
        self.record.contact_point = contact.point;
        self.record.plane_point = plane.point;
        self.record.plane_normal = plane.normal;
        self.record.penetration = contact.penetration;
        self.record.take_whole_arm(&contact, &self.plant);
    }

    /// One control period at t_i = i Δt. Returns the record of this tick. Does nothing once
    /// the run has finished or diverged ([`Simulation::state`]).
    pub fn tick(&mut self) -> &TickRecord {
        if self.begin_tick() {
            self.plant.advance(&self.signals.u, self.dt, &self.scene);
            self.end_tick();
        }
        &self.record
    }

    /// Tick i up to the plant's advance (sensing, control, the record): false, and nothing
    /// done, once the run has finished or diverged. [`Simulation::tick`] is this, the
    /// plant's advance over the period with `signals.u`, and [`Simulation::end_tick`]; a
    /// batched loop ([`run_lockstep`]) advances several simulations' plants in between.
    fn begin_tick(&mut self) -> bool {
        if self.state != RunState::Running {
            return false;
        }
        let (dt, t) = (self.dt, self.tick as f64 * self.dt);
        self.apply_due_events(t);
        self.step_offsets(t);
        let plane = self.scene.plane_at(t);
        let contact = self.plant.sense(&self.scene, t); // the truth, for the record only
        self.sensing.measure(self.plant.q(), self.plant.v());
        let ts = self.control(dt, t); // estimate (reads z⁻¹) → reaction → desired → τ̂, u
        let plane_on = self.scenario.obstacle.enabled;
        let isolated = (self.estimator).identify(self.sensing.last().q, &self.scene, plane_on, t); // links, F̂
        self.snapshot(t, &ts, &plane, &contact, isolated);
        self.apply_pushes(t);
        true
    }

    /// The rest of tick i once the plant has advanced: the delayed signals, statistics,
    /// the log, and the run's state.
    fn end_tick(&mut self) {
        self.delay.store(&self.signals.u, &self.signals.tau_hat); // z⁻¹: the backward arrow
        self.close_tick();
    }

    /// The record of tick i: every signal of the tick, the state before the plant moved.
    fn snapshot(
        &mut self,
        t: f64,
        ts: &TimeStamp,
        plane: &Plane,
        contact: &ContactState,
        (threshold_link, isolated_link, force_estimate): (
            Option<usize>,
            Option<usize>,
            Vector3<f64>,
        ),
    ) {
        let r = &mut self.record;
        let sig = &self.signals;
        r.tick = self.tick;
        r.t = t;
        r.s = ts.s;
        r.fs = ts.fs;
        r.q.copy_from_slice(self.plant.q());
        r.qdot.copy_from_slice(self.plant.v());
        let desired = if sig.holding { &sig.hold } else { &sig.desired };
        r.q_desired.copy_from_slice(&desired.q);
        r.qdot_desired.copy_from_slice(&desired.qd);
        r.qddot_desired.copy_from_slice(&desired.qdd);
        r.u.copy_from_slice(&sig.u);
        r.tau_ext.copy_from_slice(self.estimator.tau_ext());
        r.tau_ext_seed
            .copy_from_slice(self.estimator.seed_estimate());
        r.tau_ext_true
            .copy_from_slice(self.plant.mean_external_torque());
        r.force_estimate = force_estimate;
        r.normal_force_estimate = force_estimate.dot(&plane.normal);
        r.normal_force = contact.normal_force;
        r.force = contact.force;
        r.force_mean = self.plant.mean_contact_force();
        r.contact_point = contact.point;
        r.sphere_centre = contact.centre;
        r.plane_point = plane.point;
        r.plane_normal = plane.normal;
        r.in_contact = contact.in_contact;
        r.penetration = contact.penetration;
        r.contact_link_threshold = threshold_link;
        r.contact_link_estimate = isolated_link;
        r.take_whole_arm(contact, &self.plant);
        self.reflected_mass_at_first_touch();
        self.record_live(t);
    }

    /// At the first tick an obstacle is touched: the robot's reflected mass at its patch's
    /// deepest point along the contact normal, at the true q (the mass the impact met, for
    /// the permissible speed of ISO/TS 15066's power and force limiting). Once per
    /// obstacle and run: it costs a mass matrix and a 7×7 solve, allocation-free.
    fn reflected_mass_at_first_touch(&mut self) {
        for (k, o) in self.record.obstacles.iter_mut().enumerate() {
            o.reflected_mass = None;
            let Some(body) = o.body.filter(|_| o.force > 0.0) else {
                continue;
            };
            if self.stats.obstacle_touched(k) {
                continue;
            }
            let model = self.plant.model();
            let q = self.plant.q();
            let frame = self.body_frame[body];
            let pose = dynamics::frame_pose_at(model, &mut self.reflect, q, frame);
            let local = pose.inverse().transform_point(&o.point);
            let m = dynamics::reflected_mass(model, &mut self.reflect, q, frame, &local, &o.normal);
            o.reflected_mass = (m.is_finite() && m > 0.0).then_some(m);
        }
    }

    /// Statistics and the log take the record; the plant's new state is checked.
    fn close_tick(&mut self) {
        self.stats.observe(&self.record, self.estimator.isolated());
        if self.logging && self.tick.is_multiple_of(self.log_every) {
            self.log.record(&self.record);
        }
        self.tick += 1;
        if let Some(what) = self.bad_state() {
            self.state = RunState::Diverged(Diverged {
                t: self.record.t,
                what,
                cause: stability::likely_cause(self.plant.model(), &self.scenario),
            });
        } else if self.tick >= self.total_ticks {
            self.state = RunState::Finished;
        }
    }

    /// What is wrong with the plant's state after the last tick, if anything: a
    /// non-finite value, or a joint speed no arm can have.
    fn bad_state(&self) -> Option<String> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let (q, v, r) = (self.plant.q(), self.plant.v(), &self.record);
        if !finite(q) || !finite(v) || !finite(&r.u) || !r.normal_force.is_finite() {
            return Some("the state became NaN or infinite".into());
        }
        v.iter()
            .find(|v| v.abs() > DIVERGED_SPEED)
            .map(|v| format!("the state diverged (a joint speed of {v:.3e})"))
    }

    /// The body-region obstacles whose approach the record's `pfl` figures follow, in
    /// their order.
    pub fn approach_names(&self) -> Vec<&str> {
        self.pfl
            .as_ref()
            .map_or_else(Vec::new, |p| p.target_names().collect())
    }

    pub(crate) fn plant_and_scene(&mut self) -> (&mut Plant, &Scene) {
        (&mut self.plant, &self.scene)
    }

    /// Runs up to `ticks` more ticks (fewer if the run ends or diverges first), timing
    /// them into `wall_time_s`. A driver that streams the log calls this with at most
    /// [`Simulation::log_chunk_ticks`] ticks, then drains [`Simulation::log_mut`].
    pub fn run_for(&mut self, ticks: usize) {
        let start = Instant::now();
        let end = self.tick.saturating_add(ticks).min(self.total_ticks);
        while self.tick < end && self.state == RunState::Running {
            self.tick();
        }
        self.stats.wall_time_s += start.elapsed().as_secs_f64();
    }

    /// Ticks whose log rows fit in the preallocated log: a driver that empties the log at
    /// least this often never makes it grow.
    pub fn log_chunk_ticks(&self) -> usize {
        self.log.capacity_rows() * self.log_every
    }

    /// Runs the remaining ticks, keeping every logged row in memory; `progress(done,
    /// total)` is called every 1 % of the run. Returns the summary, whose `wall_time_s` is
    /// the loop alone, or why the run stopped.
    pub fn run_to_end(
        &mut self,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Summary, Diverged> {
        let chunk = (self.total_ticks / 100).max(1);
        while self.state == RunState::Running {
            self.run_for(chunk);
            progress(self.tick, self.total_ticks);
        }
        match &self.state {
            RunState::Diverged(d) => Err(d.clone()),
            _ => Ok(self.summary()),
        }
    }

    /// Back to t = 0 with the scenario's initial state; the log is cleared. Live settings
    /// are kept (an obstacle moving towards a requested offset is put there), and the
    /// `[[events]]` apply again from the first.
    pub fn reset(&mut self) {
        self.tick = 0;
        self.refused_events.clear();
        self.state = RunState::Running;
        self.plant.reset();
        self.scaling.reset();
        self.estimator.reset();
        self.sensing.reset();
        self.delay.reset();
        self.reaction.reset();
        if let Some(p) = self.pfl.as_mut() {
            p.reset();
        }
        self.signals.holding = false;
        self.grab = None;
        self.log.clear();
        self.stats.reset();
        self.start();
    }

    /// Continues the run `extra` seconds past its duration (at least the closing window of
    /// the sustained-force statistics, 0.5 s, so that window holds only ticks still to
    /// come). The scenario's duration grows with it, so an export of the run reproduces it.
    /// A diverged run stays stopped.
    pub fn extend(&mut self, extra: f64) -> Result<(), String> {
        let window = crate::stats::CLOSING_WINDOW_S;
        if !(extra.is_finite() && extra >= window) {
            return Err(format!(
                "a run is extended by at least {window} s, not {extra} s"
            ));
        }
        if let RunState::Diverged(d) = &self.state {
            return Err(format!(
                "the run diverged at t = {:.3} s and cannot go on; reset it",
                d.t
            ));
        }
        let ticks = (extra / self.dt).round() as usize;
        self.total_ticks += ticks;
        self.scenario.simulation.duration += ticks as f64 * self.dt;
        self.stats
            .extend_to((self.total_ticks - 1) as f64 * self.dt);
        if self.state == RunState::Finished {
            self.state = RunState::Running;
        }
        Ok(())
    }

    /// What looked wrong in the scenario but runs, one line each (joint limits, a start in
    /// penetration).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The scenario this simulation was built from.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    /// Simulated time of the plant (s): `ticks_done() · Δt`.
    pub fn time(&self) -> f64 {
        self.plant.time()
    }
    /// Control period Δt (s).
    pub fn period(&self) -> f64 {
        self.dt
    }
    pub fn state(&self) -> &RunState {
        &self.state
    }
    /// Why the run stopped early, if it did.
    pub fn diverged(&self) -> Option<&Diverged> {
        match &self.state {
            RunState::Diverged(d) => Some(d),
            _ => None,
        }
    }
    /// No tick will run any more: the duration is reached or the run diverged.
    pub fn finished(&self) -> bool {
        self.state != RunState::Running
    }
    pub fn ticks_done(&self) -> usize {
        self.tick
    }
    pub fn total_ticks(&self) -> usize {
        self.total_ticks
    }
    /// The plant's robot model (for drawing it).
    pub fn model(&self) -> &Model {
        self.plant.model()
    }
    /// The contact sphere (frame, offset, radius).
    pub fn sphere(&self) -> &Sphere {
        &self.plant.hand().sphere
    }
    /// The plant's current joint positions (rad) and velocities (rad/s).
    pub fn q(&self) -> &[f64] {
        self.plant.q()
    }
    pub fn qdot(&self) -> &[f64] {
        self.plant.v()
    }
    /// The record of the last tick (zeros before the first).
    pub fn record(&self) -> &TickRecord {
        &self.record
    }
    pub fn log(&self) -> &Log {
        &self.log
    }
    /// The log, to drain rows already written elsewhere (a streaming driver).
    pub fn log_mut(&mut self) -> &mut Log {
        &mut self.log
    }
    /// Record into the log (default on). Off, a tick touches no growing storage at all.
    pub fn set_logging(&mut self, on: bool) {
        self.logging = on;
    }

    /// The plane now (at the plant's time), with the live offset if set.
    pub fn plane(&self) -> Plane {
        self.scene.plane_at(self.plant.time())
    }

    /// The ISO/TS 15066 verdict of every judged obstacle so far, and of the run (cheap:
    /// the figures are running ones), for live displays.
    pub fn verdicts(&self) -> (Vec<crate::iso::Verdict>, &'static str) {
        let model = self.plant.model();
        self.stats
            .verdicts(self.diverged().is_none(), |b| body_name(model, b))
    }
    /// The run's summary so far.
    pub fn summary(&self) -> Summary {
        let q1 = &self.scenario.trajectory.q1;
        let err = self
            .plant
            .q()
            .iter()
            .zip(q1)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let (mean_window, max_window, contact_window) = self.stats.closing_window();
        let diverged_at = self.diverged().map(|d| d.t);
        let (obstacles, iso_verdict) = self.verdicts();
        let (isolation_contact_ticks, isolation_agreement, isolation_agreement_threshold_rule) =
            self.stats.isolation();
        Summary {
            status: if diverged_at.is_some() {
                "diverged"
            } else {
                "ok"
            },
            diverged_at,
            peak_contact_force: self.stats.peak_force,
            final_contact_force: self.record.normal_force,
            mean_contact_force_last_0_5s: mean_window,
            max_contact_force_last_0_5s: max_window,
            contact_fraction_last_0_5s: contact_window,
            contact_onsets: self.stats.contact_onsets(),
            max_tick_torque_jump: self.stats.max_tick_torque_jump(),
            first_reaction_time: self.stats.first_reaction_time(),
            still_from: self.stats.still_from(self.dt),
            first_contact_time: self.stats.first_contact,
            path_end_time: self.stats.path_end_time(),
            final_time_stamp: self.record.s,
            final_fs: self.record.fs,
            peak_abs_torque: self.stats.peak_abs_u.clone(),
            final_joint_error: err,
            sim_duration: self.tick as f64 * self.dt,
            ticks: self.tick,
            wall_time_s: self.stats.wall_time_s,
            scaling_enabled: self.scaling.enabled(),
            joint_names: self
                .model()
                .joint_names()
                .iter()
                .map(|s| s.to_string())
                .collect(),
            obstacles,
            iso_verdict,
            isolation_contact_ticks,
            isolation_agreement,
            isolation_agreement_threshold_rule,
            units: crate::stats::summary_units(),
        }
    }
}

//! The loop. [`Simulation::tick`] wires one control tick in the order of the seed's block
//! diagram (design.md):
//!
//! ```text
//! plant.sense()                    -> q, q̇, τmea
//! scaling.update(τmea - τ̂prev)     -> fs, s
//! desired.at(s, ṡ, s̈)              -> qd, q̇d, q̈d, τ̂
//! controller.torque(q, q̇, desired) -> u
//! plant.advance(u, Δt)
//! log.record(tick)
//! ```
//!
//! The CLI ([`Simulation::run_to_end`]) and the GUI (calling [`Simulation::tick`] at its
//! own pace, with the live setters) drive the same function. After [`Simulation::new`] a
//! tick allocates nothing (the log is preallocated for the whole run).

use std::time::Instant;

use control::{
    ComputedTorque, Desired, MomentumObserver, Quintic, ReferenceMode, TimeStamp, TrajectoryScaling,
};
use dynamics::{FrameId, Model};
use nalgebra::{Matrix3, Matrix6xX, Vector3};
use serde::Serialize;

use crate::contact::{ContactParams, ContactState, Plane, SpherePlaneContact};
use crate::integrator::Integrator;
use crate::log::Log;
use crate::noise::Gaussian;
use crate::obstacle::Obstacle;
use crate::plant::{JointFriction, Plant};
use crate::scenario::{self, EstimatorKind, Scenario, ScenarioError};

/// Errors of building or steering a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A scenario field is wrong (names the file or `--set`, the line and the field).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A live parameter change was refused; the old value stays.
    #[error("{0}")]
    Parameter(#[from] control::ControlError),
    /// Writing outputs failed.
    #[error("{path}: {message}")]
    Output { path: String, message: String },
}

/// Everything that happened in one control tick `i`, at time `t_i = i Δt`. Joint vectors
/// are in model joint order; 3-vectors are world frame. Positions and forces are those at
/// the start of the tick (what the sensors saw); `u` is the torque held over the tick.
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
    /// Plane point and unit normal (m) at t_i.
    pub plane_point: Vector3<f64>,
    pub plane_normal: Vector3<f64>,
    pub in_contact: bool,
    /// Penetration δ (m), negative when apart.
    pub penetration: f64,
}

impl TickRecord {
    fn zeros(dof: usize) -> Self {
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
            plane_point: Vector3::zeros(),
            plane_normal: Vector3::zeros(),
            in_contact: false,
            penetration: f64::NEG_INFINITY,
        }
    }
}

/// What a run reports (scenario.md §8); serialised as `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Largest normal force over all ticks (N).
    pub peak_contact_force: f64,
    /// Normal force at the last tick (N).
    pub final_contact_force: f64,
    /// Time of the first tick in contact (s), `None` if never.
    pub first_contact_time: Option<f64>,
    pub final_time_stamp: f64,
    pub final_fs: f64,
    /// max |u_j| per joint (N·m).
    pub peak_abs_torque: Vec<f64>,
    /// ‖q − q1‖ at the end (rad).
    pub final_joint_error: f64,
    /// Simulated time (s).
    pub sim_duration: f64,
    pub ticks: usize,
    /// Wall-clock time of the loop alone, no I/O (s).
    pub wall_time_s: f64,
    pub scaling_enabled: bool,
    pub joint_names: Vec<String>,
}

/// Running statistics over every tick (not only the logged ones).
#[derive(Clone, Debug)]
struct Stats {
    peak_force: f64,
    first_contact: Option<f64>,
    peak_abs_u: Vec<f64>,
    wall_time_s: f64,
}

/// One simulated run: plant, controller, scaling, estimators, obstacle and log.
pub struct Simulation {
    scenario: Scenario,
    dt: f64,
    total_ticks: usize,
    log_every: usize,
    logging: bool,
    tick: usize,

    plant: Plant,
    obstacle: Obstacle,
    trajectory: Quintic,
    reference: ReferenceMode,
    scaling: TrajectoryScaling,
    controller: ComputedTorque,
    estimator: EstimatorKind,
    observer: MomentumObserver,
    noise: Gaussian,
    position_noise: f64,
    velocity_noise: f64,
    /// Contact frame and sphere (controller side: for F̂).
    frame: FrameId,
    sphere_offset: Vector3<f64>,
    sphere_radius: f64,

    // Signals carried from one tick to the next, and scratch.
    q_meas: Vec<f64>,
    qdot_meas: Vec<f64>,
    u_prev: Vec<f64>,
    tau_hat: Vec<f64>,
    tau_hat_prev: Vec<f64>,
    desired: Desired,
    jac: Matrix6xX<f64>,

    record: TickRecord,
    log: Log,
    stats: Stats,
    q1: Vec<f64>,
}

fn reference_mode(r: scenario::Reference) -> ReferenceMode {
    match r {
        scenario::Reference::Scaled => ReferenceMode::Scaled,
        scenario::Reference::Seed => ReferenceMode::Seed,
    }
}

/// Loads the robot a scenario names: the URDF, the removed bodies, gravity. Errors point
/// at the scenario field.
pub fn load_model(sc: &Scenario) -> Result<Model, ScenarioError> {
    let mut model =
        Model::load(&sc.urdf_location()).map_err(|e| sc.error_at("robot.urdf", e.to_string()))?;
    for (i, body) in sc.robot.remove_bodies.iter().enumerate() {
        model
            .remove_body(body)
            .map_err(|e| sc.error_at(&format!("robot.remove_bodies[{i}]"), e.message))?;
    }
    let g = sc.robot.gravity;
    model.set_gravity(Vector3::new(g[0], g[1], g[2]));
    Ok(model)
}

impl Simulation {
    /// Validates the scenario, loads the robot and preallocates everything the run needs.
    pub fn new(sc: &Scenario) -> Result<Simulation, SimError> {
        sc.validate()?;
        let model = load_model(sc)?;
        let frame_names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
        sc.validate_for_model(model.dof(), &frame_names)?;
        let n = model.dof();
        let frame = model.frame_id(&sc.contact.frame).expect("checked above");
        let err = |field: &str, e: control::ControlError| {
            SimError::Scenario(sc.error_at(field, e.message))
        };

        let c = &sc.contact;
        let sphere_offset = Vector3::from(c.offset);
        let contact = SpherePlaneContact::new(
            frame,
            sphere_offset,
            ContactParams {
                radius: c.radius,
                stiffness: c.stiffness,
                damping: c.damping,
                ramp: c.ramp,
                friction: c.friction,
                slip_velocity: c.slip_velocity,
            },
        );
        let p = &sc.plant;
        let friction = JointFriction {
            viscous: if p.viscous_friction.is_empty() {
                vec![0.0; n]
            } else {
                p.viscous_friction.clone()
            },
            coulomb: if p.coulomb_friction.is_empty() {
                vec![0.0; n]
            } else {
                p.coulomb_friction.clone()
            },
            coulomb_velocity: p.coulomb_velocity,
        };
        let integrator = match sc.simulation.integrator {
            scenario::IntegratorKind::Rk4 => Integrator::Rk4,
            scenario::IntegratorKind::SemiImplicitEuler => Integrator::SemiImplicitEuler,
        };
        let t = &sc.trajectory;
        let dt = sc.controller.period;
        let trajectory =
            Quintic::new(&t.q0, &t.q1, t.t_start, t.duration).map_err(|e| err("trajectory", e))?;
        let s = &sc.scaling;
        let scaling = TrajectoryScaling::new(
            control::ScalingLaw::Linear,
            s.tau_low,
            s.tau_stop,
            s.rate,
            dt,
            s.enabled,
        )
        .map_err(|e| err("scaling", e))?;
        // The controller and the observer own copies of the model: a scenario could give
        // them a different one than the plant's.
        let mut controller = ComputedTorque::new(
            model.clone(),
            sc.controller.natural_frequency,
            sc.controller.damping_ratio,
        )
        .map_err(|e| err("controller", e))?;
        controller.set_torque_limits(sc.controller.torque_limits);
        let observer = MomentumObserver::new(model.clone(), s.observer_gain, dt)
            .map_err(|e| err("scaling.observer_gain", e))?;
        let o = &sc.obstacle;
        let obstacle = Obstacle::new(
            Vector3::from(o.point),
            Vector3::from(o.normal),
            o.keyframes
                .iter()
                .map(|k| (k.t, Vector3::from(k.point)))
                .collect(),
        );

        let total_ticks = (sc.simulation.duration / dt).round().max(1.0) as usize;
        let log_every = sc.simulation.log_every as usize;
        let rows = total_ticks.div_ceil(log_every);
        let names = model.joint_names();
        let log = Log::new(&names, rows);
        // The plant alone carries the payload: the controller and observer keep the model
        // they were given, as a real controller would not know what the hand picked up.
        let mut model = model;
        if sc.plant.payload_mass > 0.0 {
            model
                .add_payload(
                    &sc.contact.frame,
                    "safetrack_payload",
                    sc.plant.payload_mass,
                    Vector3::from(sc.plant.payload_offset),
                    nalgebra::Matrix3::zeros(),
                )
                .map_err(|e| SimError::Scenario(sc.error_at("plant.payload_mass", e.message)))?;
        }
        let plant = Plant::new(
            model,
            &t.q0,
            contact,
            friction,
            integrator,
            sc.simulation.substeps,
        );

        Ok(Simulation {
            scenario: sc.clone(),
            dt,
            total_ticks,
            log_every,
            logging: true,
            tick: 0,
            obstacle,
            trajectory,
            reference: reference_mode(s.reference),
            scaling,
            controller,
            estimator: s.estimator,
            observer,
            noise: Gaussian::new(sc.sensors.seed),
            position_noise: sc.sensors.position_noise,
            velocity_noise: sc.sensors.velocity_noise,
            frame,
            sphere_offset,
            sphere_radius: c.radius,
            q_meas: vec![0.0; n],
            qdot_meas: vec![0.0; n],
            u_prev: vec![0.0; n],
            tau_hat: vec![0.0; n],
            tau_hat_prev: vec![0.0; n],
            desired: Desired::zeros(n),
            jac: Matrix6xX::zeros(n),
            record: TickRecord::zeros(n),
            log,
            stats: Stats {
                peak_force: 0.0,
                first_contact: None,
                peak_abs_u: vec![0.0; n],
                wall_time_s: 0.0,
            },
            q1: t.q1.clone(),
            plant,
        })
    }

    /// One control period: sense → scaling → desired → controller → plant → log.
    /// Returns the record of this tick. Does nothing once [`Simulation::finished`].
    pub fn tick(&mut self) -> &TickRecord {
        if self.finished() {
            return &self.record;
        }
        let t = self.tick as f64 * self.dt;
        let (plane, contact) = self.sense(t);
        let ts = self.update_scaling();
        self.desired_motion(&ts);
        self.control();
        self.snapshot(t, &ts, &plane, &contact);
        self.plant.advance(&self.record.u, self.dt, &self.obstacle);
        self.log_tick(&plane);
        &self.record
    }

    /// Sense: the plane at t_i, the plant's contact at t_i, the sensors' (noisy) view of
    /// the joint state.
    fn sense(&mut self, t: f64) -> (Plane, ContactState) {
        let plane = self.obstacle.plane_at(t);
        let contact = *self.plant.sense(&plane);
        self.measure();
        (plane, contact)
    }

    /// The external-torque estimate of this tick (seed's always; the observer when
    /// selected) and the time stamp it yields.
    fn update_scaling(&mut self) -> TimeStamp {
        let seed_est = &mut self.record.tau_ext_seed;
        if self.tick == 0 {
            seed_est.fill(0.0);
        } else {
            control::seed_estimate(&self.u_prev, &self.tau_hat_prev, seed_est);
        }
        let used: &[f64] = match self.estimator {
            EstimatorKind::Seed => &self.record.tau_ext_seed,
            EstimatorKind::Momentum => {
                self.observer
                    .update(&self.q_meas, &self.qdot_meas, &self.u_prev)
            }
        };
        self.record.tau_ext.copy_from_slice(used);
        self.scaling.update(&self.record.tau_ext)
    }

    /// Desired motion at the time stamp and its free-space torque τ̂ = ID(qd, q̇d, q̈d).
    fn desired_motion(&mut self, ts: &TimeStamp) {
        self.trajectory
            .desired(ts.s, ts.s_dot, ts.s_ddot, self.reference, &mut self.desired);
        self.controller
            .desired_torque(&self.desired, &mut self.tau_hat);
    }

    /// Controller: u from the measured state and the desired motion.
    fn control(&mut self) {
        self.controller.torque(
            &self.q_meas,
            &self.qdot_meas,
            &self.desired,
            &mut self.record.u,
        );
    }

    /// The record of tick i holds the state at t_i: taken before the plant moves.
    fn snapshot(&mut self, t: f64, ts: &TimeStamp, plane: &Plane, contact: &ContactState) {
        let r = &mut self.record;
        r.tick = self.tick;
        r.t = t;
        r.s = ts.s;
        r.fs = ts.fs;
        r.q.copy_from_slice(self.plant.q());
        r.qdot.copy_from_slice(self.plant.v());
        r.q_desired.copy_from_slice(&self.desired.q);
        r.qdot_desired.copy_from_slice(&self.desired.qd);
        r.qddot_desired.copy_from_slice(&self.desired.qdd);
        r.tau_ext_true
            .copy_from_slice(self.plant.mean_external_torque());
        r.normal_force = contact.normal_force;
        r.force = contact.force;
        r.force_mean = self.plant.mean_contact_force();
        r.contact_point = contact.point;
        r.plane_point = plane.point;
        r.plane_normal = plane.normal;
        r.in_contact = contact.in_contact;
        r.penetration = contact.penetration;
    }

    /// Log: the force estimate, statistics over every tick, the row if logged, and the
    /// signals the next tick needs.
    fn log_tick(&mut self, plane: &Plane) {
        self.estimate_force(plane);
        let r = &self.record;
        self.stats.peak_force = self.stats.peak_force.max(r.normal_force);
        if r.in_contact && self.stats.first_contact.is_none() {
            self.stats.first_contact = Some(r.t);
        }
        for (p, u) in self.stats.peak_abs_u.iter_mut().zip(&r.u) {
            *p = p.max(u.abs());
        }
        if self.logging && self.tick.is_multiple_of(self.log_every) {
            self.log.record(r);
        }
        self.u_prev.copy_from_slice(&r.u);
        self.tau_hat_prev.copy_from_slice(&self.tau_hat);
        self.tick += 1;
    }

    /// The control part of a tick alone (estimate, scaling, desired motion, τ̂,
    /// controller) on the current measured state: what `control_tick_ns` times.
    pub(crate) fn control_only(&mut self) {
        let ts = self.update_scaling();
        self.desired_motion(&ts);
        self.control();
    }

    pub(crate) fn plant_and_obstacle(&mut self) -> (&mut Plant, &Obstacle) {
        (&mut self.plant, &self.obstacle)
    }

    /// Measured joint state: the plant's plus seeded Gaussian noise.
    fn measure(&mut self) {
        self.q_meas.copy_from_slice(self.plant.q());
        self.qdot_meas.copy_from_slice(self.plant.v());
        if self.position_noise > 0.0 {
            for q in &mut self.q_meas {
                *q += self.position_noise * self.noise.sample();
            }
        }
        if self.velocity_noise > 0.0 {
            for v in &mut self.qdot_meas {
                *v += self.velocity_noise * self.noise.sample();
            }
        }
    }

    /// `F̂ = (J Jᵀ)⁻¹ J τ̂ext` with the controller's model at the measured q, J the linear
    /// Jacobian at the sphere point facing the plane.
    fn estimate_force(&mut self, plane: &Plane) {
        let (model, data) = self.controller.model_and_data();
        let pose = dynamics::frame_pose_at(model, data, &self.q_meas, self.frame);
        let centre = pose.transform_point(&self.sphere_offset);
        let point = pose
            .inverse()
            .transform_point(&(centre - plane.normal * self.sphere_radius));
        // `frame_pose_at` just placed the bodies at q_meas.
        dynamics::frame_jacobian_from_placements(model, data, self.frame, &point, &mut self.jac);
        let mut jjt = Matrix3::zeros();
        let mut jtau = Vector3::zeros();
        for j in 0..self.jac.ncols() {
            let c = self.jac.column(j);
            let col = Vector3::new(c[0], c[1], c[2]);
            jjt += col * col.transpose();
            jtau += col * self.record.tau_ext[j];
        }
        let f = jjt
            .try_inverse()
            .map(|inv| inv * jtau)
            .unwrap_or_else(Vector3::zeros);
        self.record.force_estimate = f;
        self.record.normal_force_estimate = f.dot(&plane.normal);
    }

    /// Runs the remaining ticks; `progress(done, total)` is called every 1 % of the run.
    /// Returns the summary, whose `wall_time_s` is the loop alone.
    pub fn run_to_end(&mut self, mut progress: impl FnMut(usize, usize)) -> Summary {
        let chunk = (self.total_ticks / 100).max(1);
        let start = Instant::now();
        while !self.finished() {
            let end = (self.tick + chunk).min(self.total_ticks);
            while self.tick < end {
                self.tick();
            }
            progress(self.tick, self.total_ticks);
        }
        self.stats.wall_time_s += start.elapsed().as_secs_f64();
        self.summary()
    }

    /// Back to t = 0 with the scenario's initial state; the log is cleared. Live settings
    /// (scaling switch, gains, thresholds, estimator, plane offset) are kept.
    pub fn reset(&mut self) {
        self.tick = 0;
        self.plant.reset();
        self.scaling.reset();
        self.observer.reset();
        self.noise.reset();
        self.u_prev.fill(0.0);
        self.tau_hat_prev.fill(0.0);
        self.record = TickRecord::zeros(self.plant.model().dof());
        self.log.clear();
        self.stats.peak_force = 0.0;
        self.stats.first_contact = None;
        self.stats.peak_abs_u.fill(0.0);
        self.stats.wall_time_s = 0.0;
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
    pub fn finished(&self) -> bool {
        self.tick >= self.total_ticks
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
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
    /// Record into the log (default on). Off, a tick touches no growing storage at all.
    pub fn set_logging(&mut self, on: bool) {
        self.logging = on;
    }

    /// The plane now (at the plant's time), with the live offset if set.
    pub fn plane(&self) -> Plane {
        self.obstacle.plane_at(self.plant.time())
    }
    /// Moves the plane point to the scenario's point plus `metres` along the normal
    /// (positive = towards the robot) from the next tick on, overriding keyframes.
    pub fn set_plane_offset(&mut self, metres: f64) {
        if metres.is_finite() {
            self.obstacle.set_offset(metres);
        }
    }
    /// Back to the scenario's plane motion (keyframes).
    pub fn clear_plane_offset(&mut self) {
        self.obstacle.clear_offset();
    }
    pub fn plane_offset(&self) -> Option<f64> {
        self.obstacle.offset()
    }

    pub fn scaling_enabled(&self) -> bool {
        self.scaling.enabled()
    }
    /// Switch trajectory scaling on or off from the next tick on.
    pub fn set_scaling_enabled(&mut self, on: bool) {
        self.scaling.set_enabled(on);
    }
    /// (ωn rad/s, ζ).
    pub fn gains(&self) -> (f64, f64) {
        self.controller.gains()
    }
    /// New controller gains from the next tick on; refused (old gains kept) unless both
    /// are positive and finite.
    pub fn set_gains(
        &mut self,
        natural_frequency: f64,
        damping_ratio: f64,
    ) -> Result<(), SimError> {
        Ok(self
            .controller
            .set_gains(natural_frequency, damping_ratio)?)
    }
    /// (tau_low, tau_stop) in N·m.
    pub fn scaling_thresholds(&self) -> (f64, f64) {
        self.scaling.thresholds()
    }
    /// New scaling thresholds (N·m) from the next tick on; refused unless
    /// `0 <= tau_low < tau_stop`.
    pub fn set_scaling_thresholds(&mut self, tau_low: f64, tau_stop: f64) -> Result<(), SimError> {
        Ok(self.scaling.set_thresholds(tau_low, tau_stop)?)
    }
    pub fn estimator(&self) -> EstimatorKind {
        self.estimator
    }
    /// Selects the estimator feeding the scaling from the next tick on. Switching to the
    /// momentum observer starts it afresh (its residual needs ~1/K to converge).
    pub fn set_estimator(&mut self, estimator: EstimatorKind) {
        if estimator != self.estimator && estimator == EstimatorKind::Momentum {
            self.observer.reset();
        }
        self.estimator = estimator;
    }

    /// The run's summary so far.
    pub fn summary(&self) -> Summary {
        let err = self
            .plant
            .q()
            .iter()
            .zip(&self.q1)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        Summary {
            peak_contact_force: self.stats.peak_force,
            final_contact_force: self.record.normal_force,
            first_contact_time: self.stats.first_contact,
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
        }
    }
}

impl Simulation {
    /// Writes this run's outputs (log.csv, summary.json, scenario.toml, PNG and SVG plots)
    /// into `dir`, atomically: see [`crate::report::write_run`].
    pub fn write_outputs(&self, dir: &std::path::Path) -> Result<(), SimError> {
        crate::report::write_run(dir, self)
    }
}

//! The loop's live side: the settings a user (the GUI) or the scenario's `[[events]]`
//! change while a run goes on, the bounded-speed motion of obstacle offsets, and the
//! warnings about the start (an obstacle the arm starts inside).

use nalgebra::Vector3;

use super::{SimError, Simulation};
use crate::collision::{CollisionWorld, Other};
use crate::estimator::EstimatorKind;
use crate::events::Change;
use crate::live::{LiveScalars, LiveSettings, LIVE_KEYS};
use crate::record::LiveRow;
use crate::stability;
use control::params;

impl Simulation {
    /// Before tick 0 (after `new` and `reset`): the events due at t = 0 applied, obstacles
    /// put at the offsets asked for, the record of the start and its warnings.
    pub(super) fn start(&mut self) {
        self.next_event = 0;
        self.apply_due_events(0.0);
        self.scene.step_towards(0.0, f64::INFINITY);
        self.refresh_start();
    }

    /// The record and the warnings of the start, after an obstacle moved before tick 0.
    fn refresh_start(&mut self) {
        self.set_initial_record();
        self.record_live(0.0);
        let mut warnings = stability::warnings(self.model(), &self.scenario);
        warnings.extend(self.penetration_warnings());
        self.warnings = warnings;
    }

    /// One line per obstacle the arm starts inside (at q0, t = 0): the first tick pushes
    /// it out with the spring force of that depth; and one if self-collision is on but
    /// every pair of links is excluded.
    fn penetration_warnings(&self) -> Vec<String> {
        let name = self.scenario.source_name();
        let mut out = Vec::new();
        let plane = self.scene.plane.plane_at(0.0);
        let sphere = &self.plant.hand().sphere;
        if self.plant.hand().on() {
            let depth =
                sphere.radius - (self.record.sphere_centre - plane.point).dot(&plane.normal);
            if depth > 0.0 {
                out.push(format!(
                    "{name}: obstacle: the contact sphere starts {:.1} mm inside the obstacle \
                     (the [obstacle] plane): the first tick pushes with {:.0} N (move the plane or q0)",
                    depth * 1e3,
                    self.scenario.contact.stiffness * depth
                ));
            }
        }
        if let Some(world) = self.plant.world() {
            if let Some(note) = world.self_collision_note() {
                out.push(format!("{name}: {note}"));
            }
            for (i, o) in world.obstacles.iter().enumerate() {
                let deepest = world
                    .contacts()
                    .iter()
                    .filter(|c| c.other == Other::Obstacle(i))
                    .max_by(|a, b| a.depth.total_cmp(&b.depth));
                if let Some(c) = deepest.filter(|c| c.depth > 0.0) {
                    out.push(format!(
                        "{name}: obstacles[{i}] ({}): link {} starts {:.1} mm inside it: the \
                         first tick pushes with {:.0} N (move the obstacle or q0)",
                        o.name,
                        world.links[c.link].link,
                        c.depth * 1e3,
                        o.law.stiffness * c.depth
                    ));
                }
            }
        }
        out
    }

    /// Applies the `[[events]]` due at tick time `t` (s): those at or before it, within
    /// half a period (so t = 2.3 is tick 2300 at Δt = 1 ms whatever the rounding).
    pub(super) fn apply_due_events(&mut self, t: f64) {
        while let Some(e) = self.events.get(self.next_event) {
            if e.t > t + 0.5 * self.dt {
                break;
            }
            // The changes of one event together: the scalars as a whole, so an event that
            // moves both thresholds is checked as a whole (as it was when loaded).
            let mut scalars = self.live_scalars();
            for k in 0..self.events[self.next_event].changes.len() {
                match self.events[self.next_event].changes[k] {
                    Change::Set(i, v) => (LIVE_KEYS[i].set)(&mut scalars, v),
                    c => self.apply_change(c),
                }
            }
            // Checked at load against the scenario's values; a live change in between
            // (the GUI) may make a pair invalid, which then keeps the old one and is
            // reported (`refused_events`).
            let t_event = self.events[self.next_event].t;
            for result in self.apply_scalars(&scalars) {
                if let Err(SimError::Parameter(e)) = result {
                    if self.refused_events.len() < self.refused_events.capacity() {
                        self.refused_events.push((t_event, e));
                    }
                }
            }
            self.next_event += 1;
        }
    }

    /// The `[[events]]` whose gains or thresholds were refused when they came due, with
    /// their time (s), since the start or the last reset.
    pub fn refused_events(&self) -> &[(f64, control::ParamError)] {
        &self.refused_events
    }

    /// Sets one live setting from the next tick on by the key and value an `[[events]]`
    /// entry would give (`"scaling.tau_low"`, `"obstacle.offset"`,
    /// `"obstacles.NAME.offset"` as `[x, y, z]` or `"scripted"`; the list is
    /// [`crate::live::LIVE_KEYS`] and the offsets): the one table of keys, types and rules, so
    /// a caller (Python) can set whatever an event can. A refused value leaves the loop as
    /// it was; the error is one line, naming the key.
    pub fn set_live(&mut self, key: &str, value: &toml::Value) -> Result<(), String> {
        let names: Vec<&str> = (self.scenario.obstacles.iter())
            .map(|o| o.name.as_str())
            .collect();
        let change = crate::events::parse_change(key, value, &names)?;
        if let Change::Set(i, v) = change {
            let mut scalars = self.live_scalars();
            (LIVE_KEYS[i].set)(&mut scalars, v);
            let [gains, thresholds] = self.apply_scalars(&scalars);
            return gains.and(thresholds).map_err(|e| format!("\"{key}\": {e}"));
        }
        self.apply_change(change);
        Ok(())
    }

    /// Applies `changes` from the next tick on as an event applies them: the scalar ones
    /// together (each pair under its rule, a refused pair kept as it was), the offsets one
    /// by one. The error names the first refused pair. What the GUI's controls send.
    pub fn apply_changes(&mut self, changes: &[Change]) -> Result<(), SimError> {
        let mut scalars = self.live_scalars();
        for c in changes {
            match *c {
                Change::Set(i, v) => (LIVE_KEYS[i].set)(&mut scalars, v),
                c => self.apply_change(c),
            }
        }
        let [gains, thresholds] = self.apply_scalars(&scalars);
        gains.and(thresholds)
    }

    /// An offset change (a scalar one goes through [`Simulation::apply_scalars`]).
    fn apply_change(&mut self, c: Change) {
        match c {
            Change::PlaneOffset(Some(o)) => self.set_plane_offset(o),
            Change::PlaneOffset(None) => self.clear_plane_offset(),
            Change::ObstacleOffset(i, o) => self.set_obstacle_offset(i, o),
            Change::Set(i, v) => {
                let mut scalars = self.live_scalars();
                (LIVE_KEYS[i].set)(&mut scalars, v);
                let _ = self.apply_scalars(&scalars);
            }
        }
    }

    /// The scalar live settings in force.
    pub fn live_scalars(&self) -> LiveScalars {
        let (natural_frequency, damping_ratio) = self.controller.gains();
        let (tau_low, tau_stop) = self.scaling.thresholds();
        LiveScalars {
            scaling_enabled: self.scaling.enabled(),
            natural_frequency,
            damping_ratio,
            tau_low,
            tau_stop,
            estimator: self.estimator.kind(),
        }
    }

    /// Puts `s` in force from the next tick on: the switch and the estimator always, the
    /// gains and the thresholds each as a pair if its rule holds (else that pair stays as
    /// it was): the results of the gains' and the thresholds' rules.
    fn apply_scalars(&mut self, s: &LiveScalars) -> [Result<(), SimError>; 2] {
        self.set_scaling_enabled(s.scaling_enabled);
        self.set_estimator(s.estimator);
        [
            self.set_gains(s.natural_frequency, s.damping_ratio),
            self.set_scaling_thresholds(s.tau_low, s.tau_stop),
        ]
    }

    /// Every obstacle one period towards the offset asked for, at `live.max_offset_speed`.
    pub(super) fn step_offsets(&mut self, t: f64) {
        self.scene.step_towards(t, self.max_offset_step);
    }

    /// The live settings in force and the obstacles' displacements, into the record.
    pub(super) fn record_live(&mut self, t: f64) {
        self.record.live = LiveRow {
            scalars: self.live_scalars(),
            plane_offset: self.scene.plane.displacement_at(t),
        };
        if let Some(world) = self.plant.world() {
            for (i, slot) in self.record.obstacle_offsets.iter_mut().enumerate() {
                // A free obstacle's push (the plant's state at this tick, zero for a
                // clamped one) rides on it.
                *slot = self.scene.motion(i).displacement_at(t) + world.free_state(i).offset;
            }
        }
    }

    /// Adds wall-clock time spent ticking (s) to the summary's `wall_time_s`: for a driver
    /// that calls [`Simulation::tick`] itself (the GUI); [`Simulation::run_for`] times its
    /// own ticks.
    pub fn add_wall_time(&mut self, seconds: f64) {
        if seconds.is_finite() && seconds > 0.0 {
            self.stats.wall_time_s += seconds;
        }
    }

    /// The live settings the loop holds now (offsets: the ones asked for).
    pub fn live_settings(&self) -> LiveSettings {
        LiveSettings {
            scalars: self.live_scalars(),
            plane_offset: self.scene.plane.offset(),
            obstacle_offsets: self.scene.offsets().collect(),
        }
    }

    /// Applies every live setting from the next tick on, or none of them: a refused value
    /// (the rules of `control::params`) leaves the loop as it was.
    pub fn apply_live(&mut self, s: &LiveSettings) -> Result<(), SimError> {
        params::check_gains(s.natural_frequency, s.damping_ratio)?;
        params::check_thresholds(s.tau_low, s.tau_stop)?;
        if let Some(offset) = s.plane_offset {
            params::finite("plane_offset", offset)?;
        }
        for o in s.obstacle_offsets.iter().flatten() {
            for x in o.iter() {
                params::finite("obstacle_offset", *x)?;
            }
        }
        let [gains, thresholds] = self.apply_scalars(&s.scalars);
        gains.and(thresholds)?;
        match s.plane_offset {
            Some(offset) => self.set_plane_offset(offset),
            None => self.clear_plane_offset(),
        }
        for (i, o) in s.obstacle_offsets.iter().enumerate() {
            self.set_obstacle_offset(i, *o);
        }
        Ok(())
    }

    /// Moves the plane point to the scenario's point plus `metres` along the normal
    /// (positive = towards the robot), overriding keyframes: before the first tick at
    /// once (the start's warnings redone), then at most `live.max_offset_speed`.
    pub fn set_plane_offset(&mut self, metres: f64) {
        // Beyond the physical range (±1e3 m) is a typo, not a placement: ignored as a
        // non-finite one is (events refuse it with an error before the run).
        if crate::scenario::ranges::coordinate(metres).is_err() {
            return;
        }
        self.scene.plane.request_offset(Some(metres));
        if self.tick == 0 {
            self.scene.plane.set_offset(metres);
            self.refresh_start();
        }
    }

    /// Back to the scenario's plane motion (keyframes), at once.
    pub fn clear_plane_offset(&mut self) {
        self.scene.plane.request_offset(None);
        if self.tick == 0 {
            self.scene.plane.clear_offset();
            self.refresh_start();
        }
    }

    /// The whole-arm contact world, when the scenario has `[[obstacles]]` or
    /// self-collision: its link shapes and obstacles (posed at the last tick) and the
    /// contact points there. `None` for the seed's sphere-plane contact alone.
    pub fn collision_world(&self) -> Option<&CollisionWorld> {
        self.plant.world()
    }

    /// Moves `[[obstacles]]` entry `index` to its pose at t = 0 displaced by `offset` (m,
    /// world), overriding its keyframes (the GUI's slider): before the first tick at once,
    /// then at most `live.max_offset_speed`; `None` returns it to its scripted motion at
    /// once. Ignored for an index out of range or an offset not finite or beyond the
    /// physical range (±1e3 m per entry, `scenario::ranges`).
    pub fn set_obstacle_offset(&mut self, index: usize, offset: Option<Vector3<f64>>) {
        if offset.is_some_and(|o| crate::scenario::ranges::position(o.as_slice()).is_err()) {
            return;
        }
        let at_start = self.tick == 0;
        self.scene.set_offset(index, offset, at_start);
        if at_start {
            self.refresh_start();
        }
    }

    pub fn scaling_enabled(&self) -> bool {
        self.scaling.enabled()
    }
    /// Switch trajectory scaling on or off from the next tick on.
    pub fn set_scaling_enabled(&mut self, on: bool) {
        self.scaling.set_enabled(on);
    }
    /// New controller gains ωn (rad/s), ζ from the next tick on; refused (old gains kept)
    /// unless both are positive and finite.
    pub fn set_gains(
        &mut self,
        natural_frequency: f64,
        damping_ratio: f64,
    ) -> Result<(), SimError> {
        Ok(self
            .controller
            .set_gains(natural_frequency, damping_ratio)?)
    }
    /// New scaling thresholds (N·m) from the next tick on; refused unless
    /// `0 <= tau_low < tau_stop`.
    pub fn set_scaling_thresholds(&mut self, tau_low: f64, tau_stop: f64) -> Result<(), SimError> {
        Ok(self.scaling.set_thresholds(tau_low, tau_stop)?)
    }
    /// Selects the estimator feeding the scaling from the next tick on.
    pub fn set_estimator(&mut self, estimator: EstimatorKind) {
        self.estimator.set_kind(estimator);
    }
}

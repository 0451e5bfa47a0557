//! The settings a user may change while a run goes on (the GUI's switch, fields and
//! sliders; the scenario's timed events, `crate::events`; Python's `Simulation.set`), as
//! one value: read from the loop, applied to it, kept across a reset or a rebuild.
//!
//! [`LIVE_KEYS`] declares each scalar setting once: its key (in `[[events]]`, `--event`,
//! Python's `Simulation.set`, a GUI export; also the scenario field it starts from), its
//! `log.csv` column and unit, its kind, the rule that keeps it valid, and how it is read
//! and written. The events' parser, the GUI's recorded changes, a scenario with settings,
//! the log's live columns, the record and Python's `live_settings` all go through it. The
//! obstacle offsets ([`OFFSET_KEYS`]) have a form of their own (an `Option`, one per
//! obstacle) and are declared beside it.

use std::ops::{Deref, DerefMut};

use nalgebra::Vector3;

use crate::estimator::EstimatorKind;
use crate::scenario::Scenario;

/// The scalar live settings (what [`LIVE_KEYS`] reads and writes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveScalars {
    pub scaling_enabled: bool,
    /// ωn (rad/s) and ζ of the computed-torque controller.
    pub natural_frequency: f64,
    pub damping_ratio: f64,
    /// Scaling thresholds (N·m).
    pub tau_low: f64,
    pub tau_stop: f64,
    pub estimator: EstimatorKind,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LiveSettings {
    pub scalars: LiveScalars,
    /// Plane displacement along its normal from the scenario's point (m, + towards the
    /// robot), overriding the keyframes; `None` follows the scenario.
    pub plane_offset: Option<f64>,
    /// Each `[[obstacles]]` entry's displacement from its position at t = 0 (m, world),
    /// overriding its keyframes; `None` follows the scenario.
    pub obstacle_offsets: Vec<Option<Vector3<f64>>>,
}

impl Deref for LiveSettings {
    type Target = LiveScalars;
    fn deref(&self) -> &LiveScalars {
        &self.scalars
    }
}

impl DerefMut for LiveSettings {
    fn deref_mut(&mut self) -> &mut LiveScalars {
        &mut self.scalars
    }
}

/// A scalar live setting's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LiveValue {
    Switch(bool),
    Number(f64),
    Estimator(EstimatorKind),
}

impl LiveValue {
    /// As `log.csv` writes it: a switch 0 or 1, the estimator 0 for `"seed"`, 1 for
    /// `"momentum"`.
    pub fn logged(self) -> f64 {
        match self {
            LiveValue::Switch(b) => f64::from(u8::from(b)),
            LiveValue::Number(x) => x,
            LiveValue::Estimator(EstimatorKind::Seed) => 0.0,
            LiveValue::Estimator(EstimatorKind::Momentum) => 1.0,
        }
    }

    /// As an `[[events]]` entry writes it.
    pub fn toml(self) -> toml::Value {
        match self {
            LiveValue::Switch(b) => toml::Value::Boolean(b),
            LiveValue::Number(x) => toml::Value::Float(x),
            LiveValue::Estimator(k) => toml::Value::try_from(k).expect("an estimator serialises"),
        }
    }
}

/// How a setting's value is written in an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LiveKind {
    /// `true` or `false`.
    Switch,
    /// A finite number in the unit.
    Number,
    /// `"seed"` or `"momentum"`.
    Estimator,
}

/// One scalar live setting, declared once.
pub struct LiveKey {
    /// The key of `[[events]]`, `--event` and Python's `Simulation.set`, which is also the
    /// scenario field the run starts from.
    pub key: &'static str,
    /// Its `log.csv` column (and Python's `live_settings` key).
    pub column: &'static str,
    pub unit: &'static str,
    pub kind: LiveKind,
    /// What keeps it valid, checked as a whole after every change (`control::params`).
    pub rule: &'static str,
    pub get: fn(&LiveScalars) -> LiveValue,
    pub set: fn(&mut LiveScalars, LiveValue),
    /// The scenario's value, and the scenario with another.
    pub start: fn(&Scenario) -> LiveValue,
    pub put: fn(&mut Scenario, LiveValue),
}

fn switch(v: LiveValue) -> bool {
    matches!(v, LiveValue::Switch(true))
}
fn number(v: LiveValue) -> f64 {
    match v {
        LiveValue::Number(x) => x,
        _ => f64::NAN,
    }
}
fn estimator(v: LiveValue) -> EstimatorKind {
    match v {
        LiveValue::Estimator(k) => k,
        _ => EstimatorKind::Seed,
    }
}

const GAINS: &str = "natural_frequency > 0 and damping_ratio > 0, finite";
const THRESHOLDS: &str = "0 <= tau_low < tau_stop, finite";

/// Every scalar live setting, in `log.csv`'s column order.
pub const LIVE_KEYS: [LiveKey; 6] = [
    LiveKey {
        key: "scaling.enabled",
        column: "scaling_enabled",
        unit: "1",
        kind: LiveKind::Switch,
        rule: "true or false",
        get: |s| LiveValue::Switch(s.scaling_enabled),
        set: |s, v| s.scaling_enabled = switch(v),
        start: |sc| LiveValue::Switch(sc.scaling.enabled),
        put: |sc, v| sc.scaling.enabled = switch(v),
    },
    LiveKey {
        key: "controller.natural_frequency",
        column: "natural_frequency",
        unit: "rad/s",
        kind: LiveKind::Number,
        rule: GAINS,
        get: |s| LiveValue::Number(s.natural_frequency),
        set: |s, v| s.natural_frequency = number(v),
        start: |sc| LiveValue::Number(sc.controller.natural_frequency),
        put: |sc, v| sc.controller.natural_frequency = number(v),
    },
    LiveKey {
        key: "controller.damping_ratio",
        column: "damping_ratio",
        unit: "1",
        kind: LiveKind::Number,
        rule: GAINS,
        get: |s| LiveValue::Number(s.damping_ratio),
        set: |s, v| s.damping_ratio = number(v),
        start: |sc| LiveValue::Number(sc.controller.damping_ratio),
        put: |sc, v| sc.controller.damping_ratio = number(v),
    },
    LiveKey {
        key: "scaling.tau_low",
        column: "tau_low",
        unit: "N·m",
        kind: LiveKind::Number,
        rule: THRESHOLDS,
        get: |s| LiveValue::Number(s.tau_low),
        set: |s, v| s.tau_low = number(v),
        start: |sc| LiveValue::Number(sc.scaling.tau_low),
        put: |sc, v| sc.scaling.tau_low = number(v),
    },
    LiveKey {
        key: "scaling.tau_stop",
        column: "tau_stop",
        unit: "N·m",
        kind: LiveKind::Number,
        rule: THRESHOLDS,
        get: |s| LiveValue::Number(s.tau_stop),
        set: |s, v| s.tau_stop = number(v),
        start: |sc| LiveValue::Number(sc.scaling.tau_stop),
        put: |sc, v| sc.scaling.tau_stop = number(v),
    },
    LiveKey {
        key: "scaling.estimator",
        column: "estimator",
        unit: "1",
        kind: LiveKind::Estimator,
        rule: "\"seed\" or \"momentum\"",
        get: |s| LiveValue::Estimator(s.estimator),
        set: |s, v| s.estimator = estimator(v),
        start: |sc| LiveValue::Estimator(sc.scaling.estimator),
        put: |sc, v| sc.scaling.estimator = estimator(v),
    },
];

/// The offset keys: the `[obstacle]` plane's (m along its normal, + towards the robot)
/// and each `[[obstacles]]` entry's (`NAME` its name; [x, y, z] m, world), each also
/// `"scripted"` (back to the keyframes). Their log columns are the displacements in force
/// (`plane_offset`, `offset_NAME_x/_y/_z`).
pub const OFFSET_KEYS: [&str; 2] = ["obstacle.offset", "obstacles.NAME.offset"];

/// The index in [`LIVE_KEYS`] of `key`.
pub fn live_key(key: &str) -> Option<usize> {
    LIVE_KEYS.iter().position(|k| k.key == key)
}

/// Every key an event may set, for messages.
pub fn all_keys() -> impl Iterator<Item = &'static str> {
    LIVE_KEYS.iter().map(|k| k.key).chain(OFFSET_KEYS)
}

impl LiveScalars {
    /// The values a scenario starts with.
    pub fn of_scenario(sc: &Scenario) -> Self {
        let mut s = LiveScalars {
            scaling_enabled: false,
            natural_frequency: 0.0,
            damping_ratio: 0.0,
            tau_low: 0.0,
            tau_stop: 0.0,
            estimator: EstimatorKind::Seed,
        };
        for k in &LIVE_KEYS {
            (k.set)(&mut s, (k.start)(sc));
        }
        s
    }
}

impl LiveSettings {
    /// The settings a scenario starts with (no offsets).
    pub fn of_scenario(sc: &Scenario) -> Self {
        Self {
            scalars: LiveScalars::of_scenario(sc),
            plane_offset: None,
            obstacle_offsets: vec![None; sc.obstacles.len()],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_reads_back_what_it_writes_and_starts_from_its_scenario_field() {
        let mut sc = Scenario::seed();
        let mut s = LiveScalars::of_scenario(&sc);
        for (i, k) in LIVE_KEYS.iter().enumerate() {
            let v = match k.kind {
                LiveKind::Switch => LiveValue::Switch(!switch((k.get)(&s))),
                LiveKind::Number => LiveValue::Number(100.0 + i as f64),
                LiveKind::Estimator => LiveValue::Estimator(EstimatorKind::Momentum),
            };
            (k.set)(&mut s, v);
            assert_eq!((k.get)(&s), v, "{}", k.key);
            (k.put)(&mut sc, v);
            assert_eq!((k.start)(&sc), v, "{}", k.key);
            // The key is the scenario's own field: `--set KEY=VALUE` reaches the same one.
            let mut by_set = Scenario::seed();
            by_set
                .apply_set(&format!("{}={}", k.key, v.toml()))
                .unwrap();
            assert_eq!((k.start)(&by_set), v, "{}", k.key);
        }
        assert_eq!(LiveScalars::of_scenario(&sc), s);
        // No key, no column twice.
        for (i, a) in LIVE_KEYS.iter().enumerate() {
            for b in &LIVE_KEYS[i + 1..] {
                assert!(a.key != b.key && a.column != b.column);
            }
        }
    }
}

//! Scenario files: the TOML schema of a run (scenario.md gives every default), `--set`
//! overrides and validation.
//!
//! Every field has a default, so an empty file is the seed scenario; unknown keys are
//! errors. Errors are [`ScenarioError`]s: one line naming the source (file or `--set`), the
//! line in the file when known, the field and what is wrong.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::de::{DeTable, DeValue};

/// The seed scenario, every default spelled out (embedded so it works from any folder).
pub const SEED_TOML: &str = include_str!("../../../scenarios/seed.toml");

/// One clear line: `source[:line]: field: message`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ScenarioError {
    /// The file, `builtin:seed`, or `--set FIELD=VALUE` the value came from.
    pub source_name: String,
    /// 1-based line in the source file, when the field is in the file.
    pub line: Option<usize>,
    /// Dotted field path, e.g. `scaling.tau_stop` or `obstacle.keyframes[1].t`.
    pub field: String,
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source_name)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": {}", self.field)?;
        }
        write!(f, ": {}", self.message)
    }
}

/// The complete description of one run. Field names are those of the TOML file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    pub robot: Robot,
    pub trajectory: Trajectory,
    pub controller: Controller,
    pub scaling: Scaling,
    pub contact: Contact,
    pub obstacle: Obstacle,
    pub simulation: Simulation,
    pub plant: Plant,
    pub sensors: Sensors,
    /// Where the values came from, for error messages and relative paths.
    #[serde(skip)]
    origin: Origin,
}

#[derive(Clone, Debug, Default, PartialEq)]
struct Origin {
    /// File path or `builtin:seed`.
    name: String,
    /// Directory that relative paths (the URDF) are resolved against.
    dir: Option<PathBuf>,
    /// Source text, kept to find the line of a field.
    text: Option<String>,
    /// `--set` overrides applied, as (field, full `FIELD=VALUE` argument).
    overrides: Vec<(String, String)>,
}

/// `[robot]`: which robot, edited how.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Robot {
    /// URDF path (relative to the scenario file) or `builtin:NAME`.
    pub urdf: String,
    /// Bodies removed with their subtrees, in order (as MATLAB's `removeBody`).
    pub remove_bodies: Vec<String>,
    /// Gravity in the world frame (m/s²).
    pub gravity: [f64; 3],
}

/// `[trajectory]`: the quintic of scenario.md §2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Trajectory {
    /// Start configuration (rad), also the plant's initial state.
    pub q0: Vec<f64>,
    /// Goal configuration (rad).
    pub q1: Vec<f64>,
    /// Time stamp at which the motion starts (s).
    pub t_start: f64,
    /// Duration of the motion (s).
    pub duration: f64,
}

/// `[controller]`: computed torque (scenario.md §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Controller {
    /// ωn (rad/s): `Kp = ωn²`, `Kd = 2 ζ ωn`.
    pub natural_frequency: f64,
    /// ζ (dimensionless).
    pub damping_ratio: f64,
    /// Control period Δt (s).
    pub period: f64,
    /// Saturate each joint torque at the URDF effort limit.
    pub torque_limits: bool,
}

/// Scaling law (scenario.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    Linear,
}

/// External-torque estimator feeding the scaling law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// The seed's: `u_{i-1} - ID(desired at i-1)` (mixes in the tracking error).
    Seed,
    /// Generalized-momentum observer (De Luca & Mattone), gain `observer_gain`.
    Momentum,
}

/// Reference mode of the desired motion at the time stamp.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    Scaled,
    Seed,
}

/// `[scaling]`: trajectory scaling (scenario.md §4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scaling {
    pub enabled: bool,
    pub law: Law,
    pub estimator: EstimatorKind,
    pub reference: Reference,
    /// Below this estimate magnitude (N·m) the motion runs at nominal speed.
    pub tau_low: f64,
    /// At this magnitude (N·m) the motion stops; above it, it reverses.
    pub tau_stop: f64,
    /// Largest change of fs per second (1/s).
    pub rate: f64,
    /// Momentum observer gain K (1/s), used when `estimator = "momentum"`.
    pub observer_gain: f64,
}

/// `[contact]`: the sphere on the hand (scenario.md §6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    /// Frame the sphere is fixed to.
    pub frame: String,
    /// Sphere centre in that frame (m).
    pub offset: [f64; 3],
    /// Sphere radius (m).
    pub radius: f64,
    /// Spring constant k (N/m).
    pub stiffness: f64,
    /// Damping c_d (N·s/m).
    pub damping: f64,
    /// Penetration over which the damping ramps in (m).
    pub ramp: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Slip velocity regularising friction (m/s).
    pub slip_velocity: f64,
}

/// One scripted position of the plane point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keyframe {
    /// Time (s).
    pub t: f64,
    /// Plane point (m, world).
    pub point: [f64; 3],
}

/// `[obstacle]`: the plane (scenario.md §6, §7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Obstacle {
    /// A point of the plane (m, world) until the first keyframe.
    pub point: [f64; 3],
    /// Normal pointing towards the robot (normalised on use; must not be zero).
    pub normal: [f64; 3],
    /// `(t, point)` keyframes, interpolated linearly, holding the last one.
    pub keyframes: Vec<Keyframe>,
}

/// Plant integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Classic fourth-order Runge-Kutta.
    Rk4,
    /// Symplectic (semi-implicit) Euler: `v += h a(q, v)`, then `q += h v`.
    SemiImplicitEuler,
}

/// `[simulation]`: length and numerics of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Simulation {
    /// Simulated time (s).
    pub duration: f64,
    pub integrator: IntegratorKind,
    /// Integrator steps per control period.
    pub substeps: u32,
    /// Log every k-th control tick.
    pub log_every: u32,
}

/// `[plant]`: properties of the simulated robot the controller does not know about.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Plant {
    /// Viscous joint friction per joint (N·m·s/rad); empty = none.
    pub viscous_friction: Vec<f64>,
    /// Coulomb joint friction per joint (N·m); empty = none.
    pub coulomb_friction: Vec<f64>,
    /// Joint speed (rad/s) over which Coulomb friction is regularised (tanh).
    pub coulomb_velocity: f64,
    /// A point mass (kg) the simulated robot carries on the contact frame (the hand), unknown
    /// to the controller and the observer: a model error. 0 = none.
    pub payload_mass: f64,
    /// Where the payload sits, in the contact frame (m).
    pub payload_offset: [f64; 3],
}

/// `[sensors]`: seeded Gaussian noise on the measured joint state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sensors {
    /// Standard deviation of the position noise (rad).
    pub position_noise: f64,
    /// Standard deviation of the velocity noise (rad/s).
    pub velocity_noise: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

/// The seed's start configuration (rad).
pub const SEED_Q0: [f64; 7] = [0.0, -1.18, 0.0, 2.18, 0.0, -1.0008, 3.3161];

impl Default for Robot {
    fn default() -> Self {
        Self {
            urdf: "builtin:sawyer".into(),
            remove_bodies: vec!["head".into()],
            gravity: [0.0, 0.0, -9.80665],
        }
    }
}
impl Default for Trajectory {
    fn default() -> Self {
        Self {
            q0: SEED_Q0.to_vec(),
            q1: vec![0.0; 7],
            t_start: 0.5,
            duration: 3.0,
        }
    }
}
impl Default for Controller {
    fn default() -> Self {
        Self {
            natural_frequency: 10.0,
            damping_ratio: 1.0,
            period: 0.001,
            torque_limits: false,
        }
    }
}
impl Default for Scaling {
    fn default() -> Self {
        Self {
            enabled: true,
            law: Law::Linear,
            estimator: EstimatorKind::Seed,
            reference: Reference::Scaled,
            tau_low: 2.0,
            tau_stop: 6.0,
            rate: 20.0,
            observer_gain: 50.0,
        }
    }
}
impl Default for Contact {
    fn default() -> Self {
        Self {
            frame: "right_hand".into(),
            offset: [0.0; 3],
            radius: 0.03,
            stiffness: 1e5,
            damping: 1e3,
            ramp: 1e-3,
            friction: 0.5,
            slip_velocity: 1e-3,
        }
    }
}
impl Default for Obstacle {
    fn default() -> Self {
        Self {
            point: [0.75, 0.0, 0.0],
            normal: [-1.0, 0.0, 0.0],
            keyframes: Vec::new(),
        }
    }
}
impl Default for Simulation {
    fn default() -> Self {
        Self {
            duration: 5.0,
            integrator: IntegratorKind::Rk4,
            substeps: 10,
            log_every: 1,
        }
    }
}
impl Default for Plant {
    fn default() -> Self {
        Self {
            viscous_friction: Vec::new(),
            coulomb_friction: Vec::new(),
            coulomb_velocity: 1e-2,
            payload_mass: 0.0,
            payload_offset: [0.0; 3],
        }
    }
}
impl Default for Sensors {
    fn default() -> Self {
        Self {
            position_noise: 0.0,
            velocity_noise: 0.0,
            seed: 1,
        }
    }
}
impl Default for Scenario {
    fn default() -> Self {
        Self {
            robot: Robot::default(),
            trajectory: Trajectory::default(),
            controller: Controller::default(),
            scaling: Scaling::default(),
            contact: Contact::default(),
            obstacle: Obstacle::default(),
            simulation: Simulation::default(),
            plant: Plant::default(),
            sensors: Sensors::default(),
            origin: Origin {
                name: "builtin:seed".into(),
                ..Origin::default()
            },
        }
    }
}

/// Upper bound on control ticks of one run, so a typo cannot ask for terabytes of log.
pub const MAX_TICKS: f64 = 1e8;

impl Scenario {
    /// The built-in seed scenario (`scenarios/seed.toml`, embedded).
    pub fn seed() -> Scenario {
        Self::from_toml_str(SEED_TOML, "builtin:seed").expect("the embedded seed scenario parses")
    }

    /// Reads and parses a scenario file (not yet validated: call [`Scenario::validate`]).
    /// A relative `robot.urdf` is resolved against the file's folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            source_name: name.clone(),
            line: None,
            field: String::new(),
            message: format!("cannot read the scenario file: {e}"),
        })?;
        let mut sc = Self::from_toml_str(&text, &name)?;
        sc.origin.dir = path.parent().map(Path::to_path_buf);
        Ok(sc)
    }

    /// Parses scenario TOML; `source_name` names it in error messages.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Scenario, ScenarioError> {
        match toml::from_str::<Scenario>(text) {
            Ok(mut sc) => {
                sc.origin = Origin {
                    name: source_name.to_string(),
                    dir: None,
                    text: Some(text.to_string()),
                    overrides: Vec::new(),
                };
                Ok(sc)
            }
            Err(e) => {
                let (line, field) = match e.span() {
                    Some(span) => (
                        Some(line_of(text, span.start)),
                        field_at(text, span.start).unwrap_or_default(),
                    ),
                    None => (None, String::new()),
                };
                Err(ScenarioError {
                    source_name: source_name.to_string(),
                    line,
                    field,
                    message: one_line(e.message()),
                })
            }
        }
    }

    /// The scenario as TOML text (every field spelled out).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises")
    }

    /// Name of the source (file path or `builtin:seed`).
    pub fn source_name(&self) -> &str {
        &self.origin.name
    }

    /// Folder relative paths are resolved against (the scenario file's), if any.
    pub fn base_dir(&self) -> Option<&Path> {
        self.origin.dir.as_deref()
    }

    /// Applies one override `FIELD=VALUE`, e.g. `scaling.enabled=false` or
    /// `obstacle.point=[0.8,0,0]`. VALUE is TOML; a bare word is taken as a string
    /// (`scaling.law=linear`), since shells strip quotes.
    pub fn apply_set(&mut self, arg: &str) -> Result<(), ScenarioError> {
        let err = |field: &str, message: String| ScenarioError {
            source_name: format!("--set {arg}"),
            line: None,
            field: field.to_string(),
            message,
        };
        let Some((field, value)) = arg.split_once('=') else {
            return Err(err(
                "",
                "expected FIELD=VALUE, e.g. scaling.enabled=false".into(),
            ));
        };
        let field = field.trim();
        let value = value.trim();
        let parsed: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
            Ok(mut t) => t.remove("v").expect("key v was just parsed"),
            Err(e) => {
                let bare = !value.is_empty()
                    && value
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || "_-:/.".contains(c));
                if bare {
                    toml::Value::String(value.to_string())
                } else {
                    return Err(err(
                        field,
                        format!("VALUE is not TOML: {}", one_line(e.message())),
                    ));
                }
            }
        };
        let mut root = toml::Table::try_from(&*self).expect("a scenario always serialises");
        let parts: Vec<&str> = field.split('.').collect();
        let unknown = |table: &toml::Table, depth: usize| {
            let prefix = parts[..depth].join(".");
            let known = table
                .keys()
                .map(|k| {
                    if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    }
                })
                .collect::<Vec<_>>()
                .join(", ");
            err(field, format!("unknown field; known: {known}"))
        };
        let mut table = &mut root;
        let (last, sections) = parts.split_last().expect("split yields one part");
        for (depth, part) in sections.iter().enumerate() {
            if !matches!(table.get(*part), Some(toml::Value::Table(_))) {
                return Err(unknown(table, depth));
            }
            let Some(toml::Value::Table(t)) = table.get_mut(*part) else {
                unreachable!("checked just above")
            };
            table = t;
        }
        match table.get_mut(*last) {
            Some(slot) if slot.is_table() => {
                return Err(err(field, "is a section; set one of its fields".into()));
            }
            Some(slot) => *slot = parsed,
            None => return Err(unknown(table, sections.len())),
        }
        let origin = std::mem::take(&mut self.origin);
        match toml::Value::Table(root).try_into::<Scenario>() {
            Ok(mut sc) => {
                sc.origin = origin;
                sc.origin
                    .overrides
                    .push((field.to_string(), arg.to_string()));
                *self = sc;
                Ok(())
            }
            Err(e) => {
                self.origin = origin;
                Err(err(field, one_line(e.message())))
            }
        }
    }

    /// An error about `field`, located in the file (line) or in the `--set` that set it.
    pub fn error_at(&self, field: &str, message: impl Into<String>) -> ScenarioError {
        let message = message.into();
        let top = field.split('[').next().unwrap_or(field);
        if let Some((_, arg)) = self
            .origin
            .overrides
            .iter()
            .rev()
            .find(|(f, _)| f == top || top.starts_with(&format!("{f}.")))
        {
            return ScenarioError {
                source_name: format!("--set {arg}"),
                line: None,
                field: field.to_string(),
                message,
            };
        }
        let line = self
            .origin
            .text
            .as_deref()
            .and_then(|text| line_of_field(text, field));
        ScenarioError {
            source_name: self.origin.name.clone(),
            line,
            field: field.to_string(),
            message,
        }
    }

    /// Checks everything that does not need the robot model: finite numbers, positive
    /// durations and periods, `tau_stop > tau_low`, a non-zero normal, consistent lengths.
    /// Model-dependent checks (vector lengths vs the robot's joints, frame names) happen in
    /// [`Scenario::validate_for_model`], which `Simulation::new` calls.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let e = |f: &str, m: String| Err(self.error_at(f, m));
        let finite = |f: &str, v: &[f64]| -> Result<(), ScenarioError> {
            match v.iter().position(|x| !x.is_finite()) {
                Some(i) if v.len() > 1 => e(f, format!("entry {i} is {}, must be finite", v[i])),
                Some(i) => e(f, format!("is {}, must be a finite number", v[i])),
                None => Ok(()),
            }
        };
        let positive = |f: &str, v: f64, unit: &str| -> Result<(), ScenarioError> {
            finite(f, &[v])?;
            if v <= 0.0 {
                return e(f, format!("must be positive ({unit}), got {v}"));
            }
            Ok(())
        };
        let non_negative = |f: &str, v: f64, unit: &str| -> Result<(), ScenarioError> {
            finite(f, &[v])?;
            if v < 0.0 {
                return e(f, format!("must not be negative ({unit}), got {v}"));
            }
            Ok(())
        };

        let r = &self.robot;
        if r.urdf.trim().is_empty() {
            return e(
                "robot.urdf",
                "is empty; give a URDF path or builtin:sawyer".into(),
            );
        }
        finite("robot.gravity", &r.gravity)?;

        let t = &self.trajectory;
        finite("trajectory.q0", &t.q0)?;
        finite("trajectory.q1", &t.q1)?;
        if t.q0.is_empty() {
            return e("trajectory.q0", "is empty; give one angle per joint".into());
        }
        if t.q1.len() != t.q0.len() {
            return e(
                "trajectory.q1",
                format!("has {} entries but q0 has {}", t.q1.len(), t.q0.len()),
            );
        }
        finite("trajectory.t_start", &[t.t_start])?;
        non_negative("trajectory.t_start", t.t_start, "s")?;
        positive("trajectory.duration", t.duration, "s")?;

        let c = &self.controller;
        positive("controller.natural_frequency", c.natural_frequency, "rad/s")?;
        positive("controller.damping_ratio", c.damping_ratio, "dimensionless")?;
        positive("controller.period", c.period, "s")?;

        let s = &self.scaling;
        non_negative("scaling.tau_low", s.tau_low, "N·m")?;
        finite("scaling.tau_stop", &[s.tau_stop])?;
        if s.tau_stop <= s.tau_low {
            return e(
                "scaling.tau_stop",
                format!(
                    "must be greater than scaling.tau_low ({}), got {}",
                    s.tau_low, s.tau_stop
                ),
            );
        }
        positive("scaling.rate", s.rate, "1/s")?;
        positive("scaling.observer_gain", s.observer_gain, "1/s")?;
        if s.observer_gain * c.period >= 1.0 {
            return e(
                "scaling.observer_gain",
                format!(
                    "observer_gain × period must be below 1 for a stable observer, got {}",
                    s.observer_gain * c.period
                ),
            );
        }

        let k = &self.contact;
        if k.frame.trim().is_empty() {
            return e(
                "contact.frame",
                "is empty; name a frame of the robot".into(),
            );
        }
        finite("contact.offset", &k.offset)?;
        positive("contact.radius", k.radius, "m")?;
        non_negative("contact.stiffness", k.stiffness, "N/m")?;
        non_negative("contact.damping", k.damping, "N·s/m")?;
        positive("contact.ramp", k.ramp, "m")?;
        non_negative("contact.friction", k.friction, "dimensionless")?;
        positive("contact.slip_velocity", k.slip_velocity, "m/s")?;

        let o = &self.obstacle;
        finite("obstacle.point", &o.point)?;
        finite("obstacle.normal", &o.normal)?;
        let n2: f64 = o.normal.iter().map(|v| v * v).sum();
        if n2.sqrt() < 1e-12 {
            return e(
                "obstacle.normal",
                "is zero; give a direction pointing towards the robot".into(),
            );
        }
        let mut t_prev = f64::NEG_INFINITY;
        for (i, kf) in o.keyframes.iter().enumerate() {
            let f = format!("obstacle.keyframes[{i}]");
            finite(&format!("{f}.t"), &[kf.t])?;
            finite(&format!("{f}.point"), &kf.point)?;
            if kf.t < t_prev {
                return e(
                    &format!("{f}.t"),
                    format!("keyframe times must not decrease ({} after {t_prev})", kf.t),
                );
            }
            t_prev = kf.t;
        }

        let m = &self.simulation;
        positive("simulation.duration", m.duration, "s")?;
        if m.substeps == 0 {
            return e("simulation.substeps", "must be at least 1".into());
        }
        if m.log_every == 0 {
            return e("simulation.log_every", "must be at least 1".into());
        }
        if m.duration / c.period > MAX_TICKS {
            return e(
                "simulation.duration",
                format!(
                    "asks for {:.0} control ticks (duration / period), more than {MAX_TICKS:.0}",
                    m.duration / c.period
                ),
            );
        }

        let p = &self.plant;
        for (f, v) in [
            ("plant.viscous_friction", &p.viscous_friction),
            ("plant.coulomb_friction", &p.coulomb_friction),
        ] {
            finite(f, v)?;
            if let Some(x) = v.iter().find(|x| **x < 0.0) {
                return e(f, format!("must not be negative, got {x}"));
            }
        }
        positive("plant.coulomb_velocity", p.coulomb_velocity, "rad/s")?;
        non_negative("plant.payload_mass", p.payload_mass, "kg")?;
        finite("plant.payload_offset", &p.payload_offset)?;

        let n = &self.sensors;
        non_negative("sensors.position_noise", n.position_noise, "rad")?;
        non_negative("sensors.velocity_noise", n.velocity_noise, "rad/s")?;
        Ok(())
    }

    /// Checks against the robot: one entry per joint in q0, q1 and the friction vectors,
    /// and a contact frame the robot has. `dof` and `frame_names` come from the model.
    pub fn validate_for_model(
        &self,
        dof: usize,
        frame_names: &[&str],
    ) -> Result<(), ScenarioError> {
        let len = |f: &str, v: &[f64], allow_empty: bool| {
            if v.len() == dof || (allow_empty && v.is_empty()) {
                Ok(())
            } else {
                Err(self.error_at(
                    f,
                    format!("has {} entries but the robot has {dof} joints", v.len()),
                ))
            }
        };
        len("trajectory.q0", &self.trajectory.q0, false)?;
        len("trajectory.q1", &self.trajectory.q1, false)?;
        len("plant.viscous_friction", &self.plant.viscous_friction, true)?;
        len("plant.coulomb_friction", &self.plant.coulomb_friction, true)?;
        let frame = self.contact.frame.as_str();
        if !frame_names.contains(&frame) {
            let near = dynamics::nearest_names(frame, frame_names.iter().copied());
            let hint = if near.is_empty() {
                String::new()
            } else {
                format!("; did you mean {}?", near.join(", "))
            };
            return Err(self.error_at(
                "contact.frame",
                format!("the robot has no frame \"{frame}\"{hint}"),
            ));
        }
        Ok(())
    }

    /// The URDF to load: `builtin:NAME` as is, a relative path joined to the scenario's
    /// folder.
    pub fn urdf_location(&self) -> String {
        let u = &self.robot.urdf;
        if u.starts_with("builtin:") || Path::new(u).is_absolute() {
            return u.clone();
        }
        match &self.origin.dir {
            Some(dir) if !dir.as_os_str().is_empty() => dir.join(u).display().to_string(),
            _ => u.clone(),
        }
    }
}

/// Collapses a multi-line parser message to one line.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// 1-based line of byte offset `pos`.
fn line_of(text: &str, pos: usize) -> usize {
    text[..pos.min(text.len())]
        .bytes()
        .filter(|b| *b == b'\n')
        .count()
        + 1
}

/// Dotted path of the innermost key whose key or value contains byte offset `pos`.
fn field_at(text: &str, pos: usize) -> Option<String> {
    let doc = DeTable::parse(text).ok()?;
    find_in_table(doc.get_ref(), pos)
}

fn find_in_table(table: &DeTable<'_>, pos: usize) -> Option<String> {
    // A table opened by a `[header]` has a value span covering only the header, so every
    // entry is searched, not only the ones whose span contains `pos`.
    for (k, v) in table.iter() {
        let here = k.span().contains(&pos) || v.span().contains(&pos);
        if let Some(inner) = find_in_value(v.get_ref(), pos) {
            return Some(format!("{}{inner}", k.get_ref()));
        }
        if here {
            return Some(k.get_ref().to_string());
        }
    }
    None
}

/// The rest of the path (`.key` or `[i]...`) inside a value, if `pos` is inside it.
fn find_in_value(value: &DeValue<'_>, pos: usize) -> Option<String> {
    match value {
        DeValue::Table(t) => find_in_table(t, pos).map(|p| format!(".{p}")),
        DeValue::Array(a) => {
            a.iter()
                .enumerate()
                .find_map(|(i, e)| match find_in_value(e.get_ref(), pos) {
                    Some(inner) => Some(format!("[{i}]{inner}")),
                    None if e.span().contains(&pos) => Some(format!("[{i}]")),
                    None => None,
                })
        }
        _ => None,
    }
}

/// Line of the key of `field` (dotted, with `[i]` indices) in `text`, if present.
fn line_of_field(text: &str, field: &str) -> Option<usize> {
    let doc = DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let parts: Vec<&str> = field.split('.').collect();
    let mut line = None;
    for (n, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((name, rest)) => (name, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*part, None),
        };
        let (k, v) = table.iter().find(|(k, _)| k.get_ref() == name)?;
        line = Some(line_of(text, k.span().start));
        let mut value = v;
        if let (Some(i), DeValue::Array(a)) = (index, v.get_ref()) {
            value = a.get(i)?;
            line = Some(line_of(text, value.span().start));
        }
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ if n + 1 < parts.len() => return line,
            _ => {}
        }
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_file_is_the_default() {
        let sc = Scenario::seed();
        let d = Scenario {
            origin: sc.origin.clone(),
            ..Scenario::default()
        };
        assert_eq!(sc, d);
        sc.validate().unwrap();
    }

    #[test]
    fn seed_file_spells_out_every_field() {
        let spelled: toml::Table = toml::from_str(SEED_TOML).unwrap();
        let all = toml::Table::try_from(Scenario::default()).unwrap();
        for (section, fields) in &all {
            let got = spelled
                .get(section)
                .and_then(|v| v.as_table())
                .unwrap_or_else(|| panic!("seed.toml lacks [{section}]"));
            for key in fields.as_table().unwrap().keys() {
                assert!(got.contains_key(key), "seed.toml lacks {section}.{key}");
            }
        }
    }

    #[test]
    fn empty_file_is_the_seed() {
        let sc = Scenario::from_toml_str("", "empty.toml").unwrap();
        assert_eq!(sc.scaling, Scaling::default());
        assert_eq!(sc.trajectory.q0, SEED_Q0.to_vec());
    }

    #[test]
    fn integers_are_accepted_as_floats() {
        let sc = Scenario::from_toml_str("[simulation]\nduration = 2\n", "x.toml").unwrap();
        assert_eq!(sc.simulation.duration, 2.0);
    }

    fn parse_err(text: &str) -> ScenarioError {
        Scenario::from_toml_str(text, "bad.toml").unwrap_err()
    }

    #[test]
    fn unknown_key_names_file_line_and_field() {
        let e = parse_err("[scaling]\nenabled = true\ntau_lo = 1.0\n");
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("tau_lo"), "{e}");
        let text = e.to_string();
        assert!(text.starts_with("bad.toml:3: scaling.tau_lo: "), "{text}");
        assert!(!text.contains('\n'));
        let e = parse_err("[scalling]\nenabled = true\n");
        assert!(e.to_string().starts_with("bad.toml:1: "), "{e}");
    }

    #[test]
    fn wrong_type_and_length_are_located() {
        let e = parse_err("[controller]\nperiod = \"fast\"\n");
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(2), "controller.period"),
            "{e}"
        );
        let e = parse_err("[obstacle]\npoint = [0.7, 0.0]\n");
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(2), "obstacle.point"),
            "{e}"
        );
        let e = parse_err("[obstacle]\nkeyframes = [{ t = 1.0, point = [0, 0, 0] }, { t = \"x\", point = [0,0,0] }]\n");
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.field.starts_with("obstacle.keyframes[1]"), "{e}");
        let e = parse_err("[scaling]\nlaw = \"quadratic\"\n");
        assert_eq!(e.field, "scaling.law", "{e}");
    }

    fn invalid(text: &str) -> ScenarioError {
        Scenario::from_toml_str(text, "bad.toml")
            .unwrap()
            .validate()
            .unwrap_err()
    }

    #[test]
    fn semantic_errors_name_field_and_line() {
        let e = invalid("[scaling]\ntau_low = 5.0\ntau_stop = 4.0\n");
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(3), "scaling.tau_stop"),
            "{e}"
        );
        let e = invalid("[simulation]\n\nduration = -1.0\n");
        assert_eq!((e.line, e.field.as_str()), (Some(3), "simulation.duration"));
        assert!(e.to_string().contains("positive"));
        let e = invalid("[controller]\nperiod = -0.001\n");
        assert_eq!(e.field, "controller.period");
        let e = invalid("[obstacle]\nnormal = [0, 0, 0]\n");
        assert_eq!((e.line, e.field.as_str()), (Some(2), "obstacle.normal"));
        let e = invalid("[trajectory]\nq0 = [0, nan, 0, 0, 0, 0, 0]\n");
        assert_eq!(e.field, "trajectory.q0");
        assert!(e.message.contains("finite"), "{e}");
        let e = invalid("[contact]\nradius = inf\n");
        assert_eq!(e.field, "contact.radius");
        let e = invalid("[trajectory]\nq1 = [0, 0]\n");
        assert_eq!(e.field, "trajectory.q1");
        let e = invalid("[obstacle]\nkeyframes = [\n  { t = 2.0, point = [0.7, 0, 0] },\n  { t = 1.0, point = [0.7, 0, 0] },\n]\n");
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(4), "obstacle.keyframes[1].t"),
            "{e}"
        );
    }

    #[test]
    fn model_checks_name_the_field() {
        let sc =
            Scenario::from_toml_str("[trajectory]\nq0 = [0, 0]\nq1 = [0, 0]\n", "f.toml").unwrap();
        let e = sc.validate_for_model(7, &["right_hand"]).unwrap_err();
        assert_eq!((e.line, e.field.as_str()), (Some(2), "trajectory.q0"));
        assert!(e.message.contains("7 joints"));
        let sc = Scenario::from_toml_str("[contact]\nframe = \"right_hnd\"\n", "f.toml").unwrap();
        let e = sc
            .validate_for_model(7, &["right_hand", "base"])
            .unwrap_err();
        assert_eq!((e.line, e.field.as_str()), (Some(2), "contact.frame"));
        assert!(e.message.contains("right_hnd"));
        assert!(e.message.contains("did you mean \"right_hand\""), "{e}");
    }

    #[test]
    fn set_overrides_in_toml_syntax() {
        let mut sc = Scenario::seed();
        sc.apply_set("scaling.enabled=false").unwrap();
        sc.apply_set("obstacle.point=[0.8,0,0]").unwrap();
        sc.apply_set("scaling.law=linear").unwrap();
        sc.apply_set("scaling.estimator=\"momentum\"").unwrap();
        sc.apply_set("simulation.duration = 2").unwrap();
        sc.apply_set("obstacle.keyframes=[{t=1.0, point=[0.7,0,0]}]")
            .unwrap();
        assert!(!sc.scaling.enabled);
        assert_eq!(sc.obstacle.point, [0.8, 0.0, 0.0]);
        assert_eq!(sc.scaling.estimator, EstimatorKind::Momentum);
        assert_eq!(sc.simulation.duration, 2.0);
        assert_eq!(sc.obstacle.keyframes.len(), 1);
        assert_eq!(sc.source_name(), "builtin:seed");
    }

    #[test]
    fn set_errors_name_the_argument() {
        let mut sc = Scenario::seed();
        let before = sc.clone();
        for (arg, needle) in [
            ("scaling.tau_lo=1", "unknown field"),
            ("scalin.tau_low=1", "unknown field"),
            ("scaling.tau_low=[1,", "not TOML"),
            ("scaling.enabled=3", "invalid type"),
            ("obstacle.point=[1,2]", "length"),
            ("scaling", "FIELD=VALUE"),
            ("scaling=1", "section"),
        ] {
            let e = sc.apply_set(arg).unwrap_err();
            assert!(e.to_string().starts_with(&format!("--set {arg}")), "{e}");
            assert!(e.to_string().contains(needle), "{arg}: {e}");
            assert!(!e.to_string().contains('\n'));
        }
        assert_eq!(sc, before);
        sc.apply_set("scaling.tau_stop=1").unwrap();
        let e = sc.validate().unwrap_err();
        assert_eq!(e.source_name, "--set scaling.tau_stop=1");
        assert_eq!(e.field, "scaling.tau_stop");
    }

    #[test]
    fn round_trips_through_toml() {
        let mut sc = Scenario::seed();
        sc.apply_set("obstacle.keyframes=[{t=1.0, point=[0.7,0,0]}]")
            .unwrap();
        let back = Scenario::from_toml_str(&sc.to_toml_string(), "builtin:seed").unwrap();
        assert_eq!(back.obstacle, sc.obstacle);
        assert_eq!(back.trajectory, sc.trajectory);
    }
}

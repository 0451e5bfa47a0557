//! Scenario files: the TOML schema of a run (scenario.md gives every default), `--set`
//! overrides and validation.
//!
//! Every field has a default, so an empty file is the seed scenario; unknown keys are
//! errors. Errors are [`ScenarioError`]s: one line naming the source (file or `--set`), the
//! line in the file when known, the field and what is wrong.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use control::{Detection, ReferenceMode, ScalingLaw, Strategy};

pub use crate::estimator::EstimatorKind;
use crate::integrator::Integrator;

mod collision;
pub mod disturbance;
pub use disturbance::{DisturbanceSpec, ForceKeyframe};
mod output;
mod overrides;
pub mod pfl;
pub mod ranges;
pub use output::OutputSpec;
pub use pfl::PflSpec;
mod validate;

pub use crate::iso::Region;
pub use collision::{
    CollisionSpec, LinkSelection, ObstacleBodySpec, PoseKeyframe, ShapeKind, Support,
    FREE_SUPPORT_HZ, OBSTACLE_FIELDS,
};

/// The name the `[obstacle]` plane goes by in verdicts, tables and the GUI.
pub const LEGACY_WALL_NAME: &str = "wall";

use overrides::{escape_controls, field_at, line_of, one_line};
pub(crate) use overrides::{parse_set_value, shown as shown_arg};

/// The seed scenario, every default spelled out (embedded so it works from any folder).
pub const SEED_TOML: &str = include_str!("../../../../scenarios/seed.toml");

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
    /// One line whatever the parts hold: a user's value quoted in a message (a frame name
    /// with a newline in it, say) has its control characters escaped.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", escape_controls(&self.source_name))?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": {}", escape_controls(&self.field))?;
        }
        write!(f, ": {}", escape_controls(&self.message))
    }
}

/// Largest scenario file read (bytes): 16 MiB. The shipped ones are a few KB; a file of
/// keyframes or events may be long, but not this long.
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;

/// The complete description of one run. Field names are those of the TOML file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    pub robot: Robot,
    pub trajectory: Trajectory,
    pub controller: Controller,
    pub scaling: Scaling,
    pub reaction: ReactionSpec,
    pub contact: Contact,
    pub obstacle: ObstacleSpec,
    pub simulation: SimulationSpec,
    pub plant: PlantSpec,
    pub sensors: Sensors,
    pub collision: CollisionSpec,
    pub live: LiveSpec,
    pub pfl: PflSpec,
    #[serde(skip_serializing_if = "OutputSpec::is_default")]
    pub output: OutputSpec,
    /// `[[obstacles]]`: shaped obstacles every selected link collides with (kept last: a
    /// TOML array of tables follows the plain tables).
    pub obstacles: Vec<ObstacleBodySpec>,
    /// `[[events]]`: live settings changed at given times, in time order.
    pub events: Vec<EventSpec>,
    /// `[[disturbances]]`: external forces on links over time (see [`DisturbanceSpec`]).
    pub disturbances: Vec<DisturbanceSpec>,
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
    /// Bodies removed with their subtrees, in order (as MATLAB's `removeBody`). When left
    /// out: `["head"]` for `builtin:sawyer` (the seed's 7-joint arm), none for any other
    /// robot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub remove_bodies: Option<Vec<String>>,
    /// Folders `package://PKG/...` mesh names are looked up in (relative to the scenario
    /// file), before `ROS_PACKAGE_PATH` and the folders above the URDF: each is package
    /// PKG when it is named PKG, else holds it as PKG/. `--package-dir DIR` adds folders
    /// before these.
    pub package_dirs: Vec<String>,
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

/// `[scaling]`: trajectory scaling (scenario.md §4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scaling {
    /// Trajectory scaling on (with `reaction.strategy = "scaling"`); off, s = t.
    pub enabled: bool,
    /// `"second_order"`: fs follows the linear target through second-order dynamics with
    /// bounded s̈ (docs/reaction_law.md); `"linear"`: fs = target at once, rate limited (the
    /// seed's law).
    pub law: ScalingLaw,
    /// `"seed"`: u_{i−1} − ID(desired at i−1); `"momentum"`: the momentum observer.
    pub estimator: EstimatorKind,
    /// `"scaled"`: q̇d = q'(s) ṡ, q̈d = q''(s) ṡ² + q'(s) s̈; `"seed"`: q̇d = q'(s), q̈d = q''(s).
    pub reference: ReferenceMode,
    /// Below this estimate magnitude (N·m) the motion runs at nominal speed.
    pub tau_low: f64,
    /// At this magnitude (N·m) the motion stops; above it, it reverses.
    pub tau_stop: f64,
    /// Largest change of fs per second (1/s).
    pub rate: f64,
    /// Momentum observer gain K (1/s), used when `estimator = "momentum"`.
    pub observer_gain: f64,
    /// Natural frequency ω (rad/s) of the `second_order` law's time-stamp dynamics.
    pub bandwidth: f64,
    /// Damping ratio ζ (dimensionless) of the `second_order` law's time-stamp dynamics.
    pub damping: f64,
}

/// `[reaction]`: what the arm does once a collision is detected (the survey's reaction
/// strategies; control/src/strategy.rs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReactionSpec {
    /// `"scaling"` (the `[scaling]` law, continuous), `"stop"`, `"reflex"` or `"float"`.
    pub strategy: Strategy,
    /// `"norm"`: detect on ‖τ̂ext‖; `"per_joint"`: on the largest |τ̂ext_j|.
    pub detection: Detection,
    /// Collision detected above this estimate magnitude (N·m).
    pub threshold: f64,
    /// Detection over below this magnitude (N·m); `float` then holds.
    pub release: f64,
    /// How long `reflex` runs the path back (s).
    pub reflex_time: f64,
    /// D of `float`'s u = G(q) − M(q) D q̇ (1/s).
    pub float_damping: f64,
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
pub struct ObstacleSpec {
    /// The plane is there (the hand sphere of `[contact]` touches it); `false` leaves only
    /// the `[[obstacles]]`.
    pub enabled: bool,
    /// The body region of ISO/TS 15066 the plane stands for, or `"object"`.
    pub region: Region,
    /// A point of the plane (m, world) until the first keyframe.
    pub point: [f64; 3],
    /// Normal pointing towards the robot (normalised on use; must not be zero).
    pub normal: [f64; 3],
    /// `(t, point)` keyframes, interpolated linearly, holding the last one.
    pub keyframes: Vec<Keyframe>,
}

/// `[simulation]`: length and numerics of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationSpec {
    /// Simulated time (s).
    pub duration: f64,
    /// `"rk4"` (classic Runge–Kutta, the contact evaluated at all four stages) or
    /// `"semi_implicit_euler"` (symplectic: v first, then q).
    pub integrator: Integrator,
    /// Integrator steps per control period.
    pub substeps: u32,
    /// Log every k-th control tick.
    pub log_every: u32,
    /// Most integrator steps (duration / period × substeps) a run may take: a guard
    /// against a typo that would compute for hours (about 4 µs per step).
    pub max_steps: f64,
}

/// `[plant]`: properties of the simulated robot the controller does not know about.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSpec {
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

/// `[live]`: how the settings a user changes during a run (the GUI's controls, `[[events]]`)
/// take effect.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LiveSpec {
    /// Fastest an obstacle moves towards a new offset (m/s): once the run has started, a
    /// changed `obstacle.offset` or `obstacles.NAME.offset` is approached by at most this
    /// times Δt per tick instead of jumping (a 5 cm jump into the hand is a 5 kN spring step).
    /// Before the first tick an offset applies at once (placing the obstacle).
    pub max_offset_speed: f64,
}

/// One `[[events]]` entry: at the first tick whose time is at or after `t` (within half a
/// period), the loop applies `set` as the GUI's controls would, all keys at once.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventSpec {
    /// Time (s), from 0 to `simulation.duration`; the entries in increasing order.
    pub t: f64,
    /// The settings to change, each a quoted key: `"scaling.enabled"` (true or false),
    /// `"scaling.tau_low"` and `"scaling.tau_stop"` in N·m, `"scaling.estimator"`
    /// (`"seed"` or `"momentum"`), `"controller.natural_frequency"` in rad/s,
    /// `"controller.damping_ratio"`, `"obstacle.offset"` (the `[obstacle]` plane moved along
    /// its normal from `obstacle.point`, in m, + towards the robot) and
    /// `"obstacles.NAME.offset"` (`[[obstacles]]` entry NAME moved from its position at
    /// t = 0, `[x, y, z]` in m, world). An offset overrides the keyframes and is approached at
    /// `live.max_offset_speed`; `"scripted"` returns to the keyframes at once. Also
    /// `safetrack run --event T:KEY=VALUE`; a sweep axis or `--set` may replace the whole
    /// list (`events = [{ t = 2.0, set = { "scaling.enabled" = false } }]`).
    pub set: toml::Table,
}

impl Robot {
    /// The bodies removed: `remove_bodies` as given, else the robot's own default
    /// (`["head"]` for `builtin:sawyer`, nothing for a URDF of the user's).
    pub fn removed_bodies(&self) -> Vec<String> {
        match &self.remove_bodies {
            Some(list) => list.clone(),
            None if self.urdf == "builtin:sawyer" => vec!["head".into()],
            None => Vec::new(),
        }
    }
}

/// The seed's start configuration (rad).
pub const SEED_Q0: [f64; 7] = [0.0, -1.18, 0.0, 2.18, 0.0, -1.0008, 3.3161];

impl Default for Robot {
    fn default() -> Self {
        Self {
            urdf: "builtin:sawyer".into(),
            remove_bodies: None,
            package_dirs: Vec::new(),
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
            law: ScalingLaw::SecondOrder,
            estimator: EstimatorKind::Seed,
            reference: ReferenceMode::Scaled,
            tau_low: 2.0,
            tau_stop: 6.0,
            rate: 20.0,
            observer_gain: 50.0,
            bandwidth: control::reaction_law::DEFAULT_BANDWIDTH,
            damping: control::reaction_law::DEFAULT_DAMPING,
        }
    }
}
impl ReactionSpec {
    /// The parameters of the detection and the discrete strategies.
    pub fn params(&self) -> control::StrategyParams {
        control::StrategyParams {
            detection: self.detection,
            threshold: self.threshold,
            release: self.release,
            reflex_time: self.reflex_time,
            float_damping: self.float_damping,
        }
    }
}

impl Default for ReactionSpec {
    fn default() -> Self {
        Self {
            strategy: Strategy::Scaling,
            detection: Detection::Norm,
            threshold: 6.0,
            release: 2.0,
            reflex_time: 0.3,
            float_damping: 20.0,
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
impl Default for ObstacleSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            region: Region::Object,
            point: [0.75, 0.0, 0.0],
            normal: [-1.0, 0.0, 0.0],
            keyframes: Vec::new(),
        }
    }
}
impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            duration: 5.0,
            integrator: Integrator::Rk4,
            substeps: 10,
            log_every: 1,
            max_steps: 2e7,
        }
    }
}
impl Default for PlantSpec {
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
impl Default for LiveSpec {
    fn default() -> Self {
        Self {
            max_offset_speed: 0.05,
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
            reaction: ReactionSpec::default(),
            contact: Contact::default(),
            obstacle: ObstacleSpec::default(),
            simulation: SimulationSpec::default(),
            plant: PlantSpec::default(),
            sensors: Sensors::default(),
            collision: CollisionSpec::default(),
            live: LiveSpec::default(),
            pfl: PflSpec::default(),
            output: OutputSpec::default(),
            obstacles: Vec::new(),
            events: Vec::new(),
            disturbances: Vec::new(),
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

    /// The scenario a user names: the file (or the built-in seed when `None`) with each
    /// `--set FIELD=VALUE` applied in order, validated. What the CLI, the GUI and the
    /// bindings load.
    pub fn load(path: Option<&Path>, sets: &[String]) -> Result<Scenario, ScenarioError> {
        let mut sc = match path {
            Some(p) => Self::from_file(p)?,
            None => Self::seed(),
        };
        for s in sets {
            sc.apply_set(s)?;
        }
        sc.validate()?;
        Ok(sc)
    }

    /// Reads and parses a scenario file (not yet validated: call [`Scenario::validate`]).
    /// A relative `robot.urdf` is resolved against the file's folder. Only a regular file
    /// of at most [`MAX_SCENARIO_BYTES`] is read (a FIFO or a device is refused unopened).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = dynamics::read_regular_text(path, MAX_SCENARIO_BYTES, "scenario file").map_err(
            |e| ScenarioError {
                source_name: name.clone(),
                line: None,
                field: String::new(),
                message: format!("the scenario file {e}"),
            },
        )?;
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

    /// The folders `package://` mesh names are looked up in first, in order: those added
    /// by [`Scenario::add_package_dirs`] (`--package-dir`), then `robot.package_dirs`, a
    /// relative one joined to the scenario's folder.
    pub fn package_dir_paths(&self) -> Vec<PathBuf> {
        self.robot
            .package_dirs
            .iter()
            .map(|d| match &self.origin.dir {
                Some(dir) if !Path::new(d).is_absolute() => dir.join(d),
                _ => PathBuf::from(d),
            })
            .collect()
    }

    /// Puts `dirs` (`--package-dir`, relative to the working folder) before
    /// `robot.package_dirs`, as absolute paths so that they keep their meaning in the
    /// `scenario.toml` a run writes.
    pub fn add_package_dirs(&mut self, dirs: &[PathBuf]) {
        let given = dirs.iter().map(|d| {
            std::path::absolute(d)
                .unwrap_or_else(|_| d.clone())
                .display()
                .to_string()
        });
        let mut all: Vec<String> = given.collect();
        all.append(&mut self.robot.package_dirs);
        self.robot.package_dirs = all;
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
            let Some(fields) = fields.as_table() else {
                // `obstacles = []`: an array of tables, spelled out as a key.
                assert!(spelled.contains_key(section), "seed.toml lacks {section}");
                continue;
            };
            let got = spelled
                .get(section)
                .and_then(|v| v.as_table())
                .unwrap_or_else(|| panic!("seed.toml lacks [{section}]"));
            for key in fields.keys() {
                assert!(got.contains_key(key), "seed.toml lacks {section}.{key}");
            }
        }
    }

    #[test]
    fn remove_bodies_defaults_to_the_robots_own() {
        // Left out: the built-in Sawyer loses its head (the seed's arm), a URDF of the
        // user's nothing; given, the list as given.
        assert_eq!(Scenario::seed().robot.removed_bodies(), ["head"]);
        let own = Scenario::from_toml_str("[robot]\nurdf = \"my.urdf\"\n", "x.toml").unwrap();
        assert_eq!(own.robot.removed_bodies(), Vec::<String>::new());
        let given = "[robot]\nurdf = \"my.urdf\"\nremove_bodies = [\"gripper\"]\n";
        let given = Scenario::from_toml_str(given, "x.toml").unwrap();
        assert_eq!(given.robot.removed_bodies(), ["gripper"]);
        // A --set of the URDF on the seed keeps the rule (the default is not written out).
        let mut sc = Scenario::seed();
        sc.apply_set("robot.urdf=my.urdf").unwrap();
        assert_eq!(sc.robot.removed_bodies(), Vec::<String>::new());
        let back = Scenario::from_toml_str(&Scenario::seed().to_toml_string(), "x").unwrap();
        assert_eq!(back.robot.removed_bodies(), ["head"]);
    }

    #[test]
    fn package_dirs_are_relative_to_the_scenario_and_the_cli_ones_come_first() {
        let mut sc =
            Scenario::from_toml_str("[robot]\npackage_dirs = [\"pkgs\", \"/abs\"]\n", "x").unwrap();
        sc.origin.dir = Some(PathBuf::from("/scenarios"));
        sc.add_package_dirs(&[PathBuf::from("/cli")]);
        assert_eq!(
            sc.package_dir_paths(),
            [
                PathBuf::from("/cli"),
                PathBuf::from("/scenarios/pkgs"),
                PathBuf::from("/abs")
            ]
        );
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

    /// Issue 22: a scenario path that is a FIFO blocked at the open (also Python's
    /// `Scenario.load`); a folder or a device is refused the same way, unopened.
    #[test]
    fn only_a_regular_scenario_file_is_read() {
        let dir = tempfile::tempdir().unwrap();
        let e = Scenario::from_file(dir.path()).unwrap_err().to_string();
        assert!(
            e.ends_with(": the scenario file is a directory, not a regular file"),
            "{e}"
        );
        #[cfg(unix)]
        {
            let e = Scenario::load(Some(Path::new("/dev/zero")), &[]).unwrap_err();
            assert!(e.to_string().contains("is a character device"), "{e}");
            let fifo = dir.path().join("s.toml");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                let e = Scenario::load(Some(&fifo), &[]).unwrap_err().to_string();
                assert!(
                    e.contains("s.toml: the scenario file is a FIFO (named pipe)"),
                    "{e}"
                );
            }
        }
        let big = dir.path().join("big.toml");
        std::fs::File::create(&big)
            .unwrap()
            .set_len(MAX_SCENARIO_BYTES + 1)
            .unwrap();
        let e = Scenario::from_file(&big).unwrap_err().to_string();
        assert!(e.contains("over the 16 MiB a scenario file may be"), "{e}");
    }
}

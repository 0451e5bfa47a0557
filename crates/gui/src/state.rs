//! The application's state and logic, apart from drawing: what the controls hold, how a
//! typed value is checked before it reaches the loop, and how the published snapshot and
//! samples are taken in. Everything here works without a window (and is tested so).

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::Vector3;
use sim::events::Change;
use sim::live::LiveValue;
use sim::EstimatorKind;

use crate::scene::RobotScene;
use crate::scene::WorldView;
use crate::scopes::ScopeData;
use crate::sim_thread::{Command, Notice, SimHandle, Snapshot, Speed, Status, Waker};
use crate::timeline::{History, Replay};

/// Speeds offered in the speed menu.
pub const SPEEDS: [Speed; 8] = [
    Speed::RealTime(0.1),
    Speed::RealTime(0.25),
    Speed::RealTime(0.5),
    Speed::RealTime(1.0),
    Speed::RealTime(2.0),
    Speed::RealTime(5.0),
    Speed::RealTime(10.0),
    Speed::Max,
];

/// Range of the plane slider (m along the plane's normal, + towards the robot).
pub const PLANE_OFFSET_RANGE: std::ops::RangeInclusive<f64> = -0.30..=0.30;

/// Range of each obstacle slider (m along a world axis from the obstacle's pose at t = 0).
pub const OBSTACLE_OFFSET_RANGE: std::ops::RangeInclusive<f64> = -0.30..=0.30;

/// Ticks the scopes keep (10 min at 1 kHz).
const SCOPE_CAPACITY: usize = 600_000;
/// Notices kept for the message area.
const NOTICES_KEPT: usize = 6;

pub fn speed_label(speed: Speed) -> String {
    match speed {
        Speed::RealTime(f) => format!("{f}×"),
        Speed::Max => "as fast as possible".into(),
    }
}

/// Text fields of the numeric settings; a value reaches the loop only once it parses and
/// passes its check.
#[derive(Clone, Debug, Default)]
pub struct Fields {
    pub wn: String,
    pub zeta: String,
    pub tau_low: String,
    pub tau_stop: String,
    pub gains_error: Option<String>,
    pub thresholds_error: Option<String>,
}

/// Reads a typed number (finite).
pub fn parse_value(name: &str, text: &str) -> Result<f64, String> {
    let trimmed = text.trim();
    let value: f64 = trimmed
        .parse()
        .map_err(|_| format!("{name}: \"{trimmed}\" is not a number"))?;
    if !value.is_finite() {
        return Err(format!("{name}: {trimmed} is not a finite number"));
    }
    Ok(value)
}

/// ωn and ζ, checked by the rules the loop applies (`sim::params`).
pub fn parse_gains(wn: &str, zeta: &str) -> Result<(f64, f64), String> {
    let (wn, zeta) = (parse_value("ωn", wn)?, parse_value("ζ", zeta)?);
    sim::params::check_gains(wn, zeta).map_err(|e| e.to_string())?;
    Ok((wn, zeta))
}

/// tau_low and tau_stop, checked by the rules the loop applies (`sim::params`).
pub fn parse_thresholds(tau_low: &str, tau_stop: &str) -> Result<(f64, f64), String> {
    let low = parse_value("tau_low", tau_low)?;
    let stop = parse_value("tau_stop", tau_stop)?;
    sim::params::check_thresholds(low, stop).map_err(|e| e.to_string())?;
    Ok((low, stop))
}

pub struct AppState {
    pub sim: SimHandle,
    pub snapshot: Snapshot,
    pub scopes: ScopeData,
    pub robot: Option<Arc<RobotScene>>,
    pub fields: Fields,
    /// The slider's value (m).
    pub plane_offset: f64,
    /// What the Object sliders move: the seed's plane (`None`) or an `[[obstacles]]`
    /// entry; and that obstacle's displacement (m, world).
    pub moving: Option<usize>,
    pub obstacle_offset: Vector3<f64>,
    /// Draw the links' collision shapes instead of their visuals.
    pub collision_shapes: bool,
    pub scenario_path: String,
    pub set_text: String,
    pub export_path: String,
    /// Export writes log.mcap too (a replay of the run: it takes what running it at max
    /// speed takes); off by default. The scenario's `[output] mcap` asks for it anyway.
    pub export_mcap: bool,
    pub notices: Vec<Notice>,
    /// The recorded run and the replay cursor on it.
    pub history: History,
    pub replay: Replay,
    /// The mouse push's spring (N/m), set in the panel ([`PUSH_STIFFNESS_RANGE`]).
    pub push_stiffness: f64,
    /// A Ctrl+drag is holding a point (the loop was sent a grab).
    pub grabbing: bool,
    /// The run drawn faintly in the scopes (`--overlay`, a loaded folder or the live run
    /// kept), and the panel's folder field.
    pub overlay: Option<Arc<crate::scopes::OverlayRun>>,
    pub overlay_path: String,
    generation: u64,
}

/// The mouse push's default stiffness (N/m): a 10 cm drag pulls with 30 N, about what a
/// person leaning on the arm does, and the seed's ‖τ̂ext‖ passes its 2 N·m tau_low.
pub const PUSH_STIFFNESS: f64 = 300.0;
/// The panel's range (N/m): 1 cm of drag is 0.1 to 50 N. Above that the spring held over
/// each control period (1 ms) on a light wrist link nears instability.
pub const PUSH_STIFFNESS_RANGE: std::ops::RangeInclusive<f64> = 10.0..=5000.0;

impl AppState {
    pub fn new(scenario: sim::Scenario, waker: Option<Waker>) -> anyhow::Result<Self> {
        let sim = SimHandle::spawn(scenario, waker)?;
        let snapshot = sim.with(|s| s.snapshot.clone());
        let mut state = Self {
            sim,
            generation: snapshot.generation,
            snapshot,
            scopes: ScopeData::new(SCOPE_CAPACITY),
            robot: None,
            fields: Fields::default(),
            plane_offset: 0.0,
            moving: None,
            obstacle_offset: Vector3::zeros(),
            collision_shapes: false,
            scenario_path: String::new(),
            set_text: String::new(),
            export_path: "safetrack-out/gui-run".into(),
            export_mcap: false,
            notices: Vec::new(),
            history: History::default(),
            replay: Replay::default(),
            push_stiffness: PUSH_STIFFNESS,
            grabbing: false,
            overlay: None,
            overlay_path: String::new(),
        };
        state.refresh_fields();
        state.sync();
        Ok(state)
    }

    /// Takes in what the loop published, without waiting. Returns false if the loop was
    /// publishing at that instant (the previous state stays on screen).
    pub fn sync(&mut self) -> bool {
        let taken = self.sim.try_with(|shared| {
            (
                shared.snapshot.clone(),
                std::mem::take(&mut shared.samples),
                shared.robot.take(),
                std::mem::take(&mut shared.notices),
                std::mem::take(&mut shared.frames),
                shared.overlay.take(),
            )
        });
        let Some((snapshot, samples, robot, notices, frames, overlay)) = taken else {
            return false;
        };
        self.take(snapshot, samples, robot, notices, frames);
        if overlay.is_some() {
            self.overlay = overlay;
        }
        true
    }

    /// Like [`Self::sync`] but waits for the lock.
    pub fn sync_blocking(&mut self) {
        let (snapshot, samples, robot, notices, frames, overlay) = self.sim.with(|shared| {
            (
                shared.snapshot.clone(),
                std::mem::take(&mut shared.samples),
                shared.robot.take(),
                std::mem::take(&mut shared.notices),
                std::mem::take(&mut shared.frames),
                shared.overlay.take(),
            )
        });
        self.take(snapshot, samples, robot, notices, frames);
        if overlay.is_some() {
            self.overlay = overlay;
        }
    }

    fn take(
        &mut self,
        snapshot: Snapshot,
        samples: Vec<crate::scopes::Sample>,
        robot: Option<Arc<RobotScene>>,
        notices: Vec<Notice>,
        frames: Vec<(f64, WorldView)>,
    ) {
        if snapshot.generation != self.generation {
            // Reset, load or rebuild: the scopes and the record start over. Samples and
            // frames published after the reset belong to the new run and are kept.
            self.scopes.clear();
            self.history.clear();
            self.replay.go_live();
            self.generation = snapshot.generation;
        }
        self.history.extend(frames);
        let reloaded = robot.is_some();
        for sample in &samples {
            self.scopes.push(sample);
        }
        if let Some(robot) = robot {
            self.robot = Some(robot);
        }
        self.snapshot = snapshot;
        if reloaded {
            // A new scenario: the controls show its settings.
            self.refresh_fields();
        }
        self.notices.extend(notices);
        if self.notices.len() > NOTICES_KEPT {
            let extra = self.notices.len() - NOTICES_KEPT;
            self.notices.drain(..extra);
        }
    }

    /// Sets the text fields and the slider from the loop's settings.
    pub fn refresh_fields(&mut self) {
        let s = &self.snapshot.settings;
        self.fields.wn = format!("{}", s.natural_frequency);
        self.fields.zeta = format!("{}", s.damping_ratio);
        self.fields.tau_low = format!("{}", s.tau_low);
        self.fields.tau_stop = format!("{}", s.tau_stop);
        self.fields.gains_error = None;
        self.fields.thresholds_error = None;
        self.plane_offset = s.plane_offset.unwrap_or(0.0);
        // A loaded scenario without the seed's plane: the sliders move its first obstacle.
        let n = self.snapshot.obstacle_names.len();
        if self.moving.is_some_and(|i| i >= n) || (!self.snapshot.world.wall && n > 0) {
            self.moving = (n > 0).then_some(self.moving.filter(|&i| i < n).unwrap_or(0));
        }
        self.obstacle_offset = self
            .moving
            .and_then(|i| self.snapshot.obstacle_offsets.get(i).copied().flatten())
            .unwrap_or_else(Vector3::zeros);
    }

    /// Chooses what the Object sliders move (`None`: the seed's plane).
    pub fn choose_moving(&mut self, moving: Option<usize>) {
        self.moving = moving.filter(|&i| i < self.snapshot.obstacle_names.len());
        self.obstacle_offset = self
            .moving
            .and_then(|i| self.snapshot.obstacle_offsets.get(i).copied().flatten())
            .unwrap_or_else(Vector3::zeros);
    }

    /// The obstacle sliders: each component clamped to the slider's range, and the chosen
    /// obstacle moved in the loop (held there, its keyframes overridden).
    pub fn set_obstacle_offset(&mut self, offset: Vector3<f64>) {
        let Some(index) = self.moving else { return };
        let r = OBSTACLE_OFFSET_RANGE;
        let clamped = offset.map(|x| x.clamp(*r.start(), *r.end()));
        if clamped != offset {
            self.notices.push(Notice::Error(format!(
                "offset [{:.3}, {:.3}, {:.3}] m is outside the sliders' range {:.2} … {:.2} m: \
                 moved to [{:.3}, {:.3}, {:.3}] m",
                offset.x,
                offset.y,
                offset.z,
                r.start(),
                r.end(),
                clamped.x,
                clamped.y,
                clamped.z
            )));
        }
        let offset = clamped;
        self.obstacle_offset = offset;
        self.sim.send(Command::Live(vec![Change::ObstacleOffset(
            index,
            Some(offset),
        )]));
    }

    /// The chosen obstacle back to the scenario's motion.
    pub fn clear_obstacle_offset(&mut self) {
        let Some(index) = self.moving else { return };
        self.obstacle_offset = Vector3::zeros();
        self.sim
            .send(Command::Live(vec![Change::ObstacleOffset(index, None)]));
    }

    /// The world the 3D view draws: the replay's frame, or the loop's latest state.
    pub fn shown_world(&self) -> &WorldView {
        self.replay
            .cursor
            .and_then(|t| self.history.at(t))
            .map_or(&self.snapshot.world, |(_, w)| w)
    }

    /// Replays the recorded run from `t` (the loop is paused so the record holds still).
    pub fn seek(&mut self, t: f64) {
        if self.running() {
            self.pause();
        }
        self.replay.seek(t, &self.history);
    }

    /// Continues a finished run past its duration.
    pub fn extend(&self, seconds: f64) {
        self.sim.send(Command::Extend(seconds));
    }

    pub fn running(&self) -> bool {
        self.snapshot.status == Status::Running
    }

    pub fn failed(&self) -> Option<&str> {
        match &self.snapshot.status {
            Status::Failed(m) => Some(m),
            _ => None,
        }
    }

    pub fn play(&self) {
        self.sim.send(Command::Play);
    }
    pub fn pause(&self) {
        self.sim.send(Command::Pause);
    }
    pub fn step(&self) {
        self.sim.send(Command::Step);
    }
    pub fn reset(&self) {
        self.sim.send(Command::Reset);
    }
    pub fn set_speed(&self, speed: Speed) {
        self.sim.send(Command::SetSpeed(speed));
    }
    pub fn run_until(&self, t: f64) {
        self.sim.send(Command::RunUntil(t));
    }

    /// The scaling switch.
    pub fn set_scaling(&self, on: bool) {
        self.sim.send(Command::Live(vec![Change::set(
            "scaling.enabled",
            LiveValue::Switch(on),
        )]));
    }

    /// The plane slider: clamps to its range and moves the plane in the loop.
    pub fn set_plane_offset(&mut self, offset: f64) {
        let r = PLANE_OFFSET_RANGE;
        let clamped = offset.clamp(*r.start(), *r.end());
        if clamped != offset {
            self.notices.push(Notice::Error(format!(
                "plane offset {offset:.3} m is outside the slider's range {:.2} … {:.2} m: \
                 moved to {clamped:.3} m",
                r.start(),
                r.end()
            )));
        }
        let offset = clamped;
        self.plane_offset = offset;
        self.sim
            .send(Command::Live(vec![Change::PlaneOffset(Some(offset))]));
    }

    /// Back to the scenario's plane motion (its keyframes).
    pub fn clear_plane_offset(&mut self) {
        self.plane_offset = 0.0;
        self.sim
            .send(Command::Live(vec![Change::PlaneOffset(None)]));
    }

    pub fn set_estimator(&self, kind: EstimatorKind) {
        self.sim.send(Command::Live(vec![Change::set(
            "scaling.estimator",
            LiveValue::Estimator(kind),
        )]));
    }

    /// Applies the typed ωn and ζ, or refuses them with a message (nothing is sent).
    pub fn submit_gains(&mut self) -> Result<(), String> {
        let result = parse_gains(&self.fields.wn, &self.fields.zeta);
        self.fields.gains_error = result.as_ref().err().cloned();
        let (wn, zeta) = result?;
        self.sim.send(Command::Live(vec![
            Change::set("controller.natural_frequency", LiveValue::Number(wn)),
            Change::set("controller.damping_ratio", LiveValue::Number(zeta)),
        ]));
        Ok(())
    }

    /// Applies the typed tau_low and tau_stop, or refuses them with a message.
    pub fn submit_thresholds(&mut self) -> Result<(), String> {
        let result = parse_thresholds(&self.fields.tau_low, &self.fields.tau_stop);
        self.fields.thresholds_error = result.as_ref().err().cloned();
        let (tau_low, tau_stop) = result?;
        self.sim.send(Command::Live(vec![
            Change::set("scaling.tau_low", LiveValue::Number(tau_low)),
            Change::set("scaling.tau_stop", LiveValue::Number(tau_stop)),
        ]));
        Ok(())
    }

    pub fn load_scenario(&mut self) {
        let path = self.scenario_path.trim();
        if path.is_empty() {
            self.notices.push(Notice::Error(
                "type the path of a scenario file first".into(),
            ));
            return;
        }
        self.sim.send(Command::Load(PathBuf::from(path)));
        // A FIELD=VALUE typed for the old scenario does not belong to the new one.
        self.set_text.clear();
    }

    pub fn apply_set(&mut self) {
        let text = self.set_text.trim();
        if !text.contains('=') {
            self.notices
                .push(Notice::Error(format!("\"{text}\" is not FIELD=VALUE")));
            return;
        }
        self.sim.send(Command::ApplySet(text.to_owned()));
    }

    /// Ctrl+drag started on `point` of `link` (m, in the link's frame): pull it towards
    /// `target` (m, world) with the panel's stiffness from the next tick on.
    pub fn grab(&mut self, link: &str, point: [f64; 3], target: Vector3<f64>) {
        self.sim.send(Command::Grab {
            link: link.to_string(),
            point,
            target,
            stiffness: self.push_stiffness,
        });
        self.grabbing = true;
    }

    /// The drag moved: the spring's new target (m, world).
    pub fn move_grab(&mut self, target: Vector3<f64>) {
        if self.grabbing {
            self.sim.send(Command::MoveGrab {
                target,
                stiffness: self.push_stiffness,
            });
        }
    }

    pub fn release(&mut self) {
        if std::mem::take(&mut self.grabbing) {
            self.sim.send(Command::Release);
        }
    }

    /// Loads the run folder typed in the panel (its `log.csv`) as the scopes' overlay; a
    /// bad folder or file says which and why in one line, and the overlay stays as it was.
    pub fn load_overlay(&mut self) {
        let path = self.overlay_path.trim();
        if path.is_empty() {
            self.notices.push(Notice::Error(
                "type the folder of a run (with its log.csv) first".into(),
            ));
            return;
        }
        match crate::scopes::OverlayRun::load(std::path::Path::new(path)) {
            Ok(run) => {
                self.notices.push(Notice::Info(format!(
                    "overlay: {} ({} rows, to t = {:.3} s)",
                    run.name,
                    run.len(),
                    run.t.last().copied().unwrap_or(0.0)
                )));
                self.overlay = Some(Arc::new(run));
            }
            Err(e) => self.notices.push(Notice::Error(format!("overlay: {e}"))),
        }
    }

    /// Keeps the live run so far as the overlay (the loop sends its log back).
    pub fn keep_overlay(&self) {
        self.sim.send(Command::KeepOverlay);
    }

    pub fn export(&mut self) {
        let path = self.export_path.trim();
        if path.is_empty() {
            self.notices
                .push(Notice::Error("type a folder to export the run to".into()));
            return;
        }
        self.sim.send(Command::Export {
            dir: PathBuf::from(path),
            mcap: self.export_mcap,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_values_are_checked() {
        assert_eq!(parse_gains("10", "1"), Ok((10.0, 1.0)));
        assert_eq!(parse_gains(" 12.5 ", "0.7"), Ok((12.5, 0.7)));
        assert!(parse_gains("ten", "1")
            .unwrap_err()
            .contains("not a number"));
        assert!(parse_gains("-1", "1").unwrap_err().contains("positive"));
        assert!(parse_gains("10", "NaN").unwrap_err().contains("finite"));
        assert!(parse_gains("inf", "1").unwrap_err().contains("finite"));
        assert_eq!(parse_thresholds("2", "6"), Ok((2.0, 6.0)));
        assert!(parse_thresholds("6", "2").unwrap_err().contains("greater"));
        assert!(parse_thresholds("-1", "2").is_err());
        assert!(parse_thresholds("", "2").is_err());
    }
}

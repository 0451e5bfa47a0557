//! The one place the application touches the scenario loop: a thread that owns the
//! `sim::Simulation` (the same loop `safetrack run` drives), ticks it at the chosen pace,
//! applies the user's live changes between ticks, and publishes a snapshot plus the new
//! ticks' samples behind a mutex. The UI only ever `try_lock`s that mutex, so it never
//! waits on the simulation.

use std::collections::VecDeque;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender, TryRecvError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nalgebra::Vector3;
use sim::events::Change;
use sim::scenario::EventSpec;
use sim::{EstimatorKind, LiveSettings};

use crate::obstacles::{ContactArrow, ObstaclePose};
use crate::scene::{RobotScene, WorldView};
use crate::scopes::Sample;
use crate::timeline;

mod export;
mod mouse_push;
mod publish;
mod worker;

pub use mouse_push::MAX_GRABS;

use worker::Worker;

/// How fast simulated time runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// A multiple of real time (0.1 .. 10).
    RealTime(f64),
    /// As fast as the machine allows.
    Max,
}

/// What the user asks of the loop. Live changes take effect at the next tick.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Play,
    Pause,
    /// One control period, then pause.
    Step,
    /// Back to t = 0 keeping the live settings.
    Reset,
    SetSpeed(Speed),
    /// Run at the current speed until the shown instant ([`Snapshot::t`]) reaches the
    /// value, then pause.
    RunUntil(f64),
    /// Live settings changed together from the next tick on, as an `[[events]]` entry
    /// changes them (the keys of `sim::live::LIVE_KEYS` and the offsets).
    Live(Vec<Change>),
    /// Load a scenario file (replaces the loop; settings come from the file).
    Load(PathBuf),
    /// Apply one `FIELD=VALUE` to the scenario and rebuild the loop.
    ApplySet(String),
    /// Write the run so far into `dir` as `safetrack run` does (log.csv, summary.json,
    /// scenario.toml, plots); with `mcap` (or the scenario's `[output] mcap`) also
    /// log.mcap, recorded by replaying the exported scenario up to the same tick.
    Export {
        dir: PathBuf,
        mcap: bool,
    },
    /// Keep the run so far as the scopes' overlay (its log, published in
    /// [`Shared::overlay`]).
    KeepOverlay,
    /// Continue the run this many seconds past its duration (at least 0.5 s).
    Extend(f64),
    /// Ctrl+drag: grab `point` of `link` (m, in the link's frame) with a spring of
    /// `stiffness` (N/m) towards `target` (m, world) from the next tick on. Adds a
    /// `[[disturbances]]` entry to the run (its log columns and, on Export, its keyframes).
    Grab {
        link: String,
        point: [f64; 3],
        target: Vector3<f64>,
        stiffness: f64,
    },
    /// The held grab's new target (m, world) and stiffness (N/m); sent every frame of a
    /// drag, it carries no allocation.
    MoveGrab {
        target: Vector3<f64>,
        stiffness: f64,
    },
    /// Lets go of the held grab: no force from the next tick on.
    Release,
    /// Test hook: make the next tick panic inside the loop's thread.
    #[doc(hidden)]
    InjectPanic,
    Shutdown,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Paused,
    Running,
    /// The scenario's duration is reached.
    Finished,
    /// A NaN, a diverging state or a panic: the loop stopped; reset or load to go on.
    Failed(String),
}

/// The estimators the menu offers.
pub const ESTIMATORS: [EstimatorKind; 2] = [EstimatorKind::Seed, EstimatorKind::Momentum];

/// Menu label of an estimator.
pub fn estimator_label(kind: EstimatorKind) -> &'static str {
    match kind {
        EstimatorKind::Seed => "seed (u − ID of desired)",
        EstimatorKind::Momentum => "momentum observer",
    }
}

/// The latest state of the loop, for drawing.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// Bumped at every reset, load or rebuild: the UI then clears its scopes.
    pub generation: u64,
    pub status: Status,
    /// The instant everything shown is of (s): the last control tick's t_i, the log.csv
    /// row whose values (s, fs, fn, the contact forces, the arm) the window shows; 0 before
    /// the first tick. The plant itself has integrated one period further.
    pub t: f64,
    pub s: f64,
    pub fs: f64,
    pub normal_force: f64,
    pub duration: f64,
    /// Control period Δt (s).
    pub period: f64,
    pub ticks: u64,
    /// Simulated seconds per wall second while running, over the last `RTF_SPAN` of wall
    /// time (or since play or the last speed change, once that is `RTF_MIN_SPAN` long);
    /// 0 before the first reading and when not running.
    pub real_time_factor: f64,
    /// Simulated seconds per wall second over the whole last stretch of running (from
    /// play to pause, finish or the end of a run-until).
    pub last_run_factor: Option<f64>,
    pub world: WorldView,
    pub settings: LiveSettings,
    pub speed: Speed,
    pub estimators: Vec<EstimatorKind>,
    pub joint_names: Vec<String>,
    /// What the URDF import found odd but loaded anyway, then the scenario's warnings
    /// (`sim::Simulation::warnings`: joint limits, a start inside an obstacle, redone when
    /// an obstacle is moved before the first tick).
    pub model_warnings: Vec<String>,
    pub scenario_name: String,
    /// The scenario moves the plane by keyframes.
    pub scripted_plane: bool,
    /// The scenario's `[output] mcap`: every export writes log.mcap.
    pub scenario_mcap: bool,
    /// The `[[obstacles]]` by name, and the slider's displacement of each (m, world) when
    /// it holds one (`None`: the scenario's motion).
    pub obstacle_names: Vec<String>,
    pub obstacle_offsets: Vec<Option<Vector3<f64>>>,
    /// ISO/TS 15066 verdict of every judged obstacle so far, and of the run.
    pub verdicts: Vec<sim::iso::Verdict>,
    pub iso_verdict: &'static str,
    /// The link in contact now, and the one the estimator isolates (names).
    pub contact_link: Option<String>,
    pub contact_link_estimate: Option<String>,
    /// The body regions `[pfl]` follows (`sim::Simulation::approach_names`), in the order
    /// of the samples' `pfl_*` values.
    pub approach_names: Vec<String>,
}

/// A reply to a command that can fail or produce something (load, set, export).
#[derive(Clone, Debug, PartialEq)]
pub enum Notice {
    Info(String),
    Error(String),
}

/// What the thread publishes.
pub struct Shared {
    pub snapshot: Snapshot,
    /// Samples of the ticks since the UI last took them.
    pub samples: Vec<Sample>,
    /// A freshly built robot geometry, after start or load.
    pub robot: Option<Arc<RobotScene>>,
    pub notices: Vec<Notice>,
    /// The drawn world at instants since the UI last took them, one every
    /// [`timeline::FRAME_SPACING`] of simulated time, for the replay.
    pub frames: Vec<(f64, WorldView)>,
    /// The run "keep as overlay" asked for, once made.
    pub overlay: Option<Arc<crate::scopes::OverlayRun>>,
}

/// The UI's handle on the simulation thread.
pub struct SimHandle {
    tx: Sender<Command>,
    shared: Arc<Mutex<Shared>>,
    thread: Option<JoinHandle<()>>,
}

/// Called by the thread after it publishes (e.g. to request a repaint).
pub type Waker = Box<dyn Fn() + Send>;

const MAX_PENDING_SAMPLES: usize = 400_000;
/// Longest stretch of ticking between two looks at the command queue.
const BATCH_WALL: Duration = Duration::from_millis(8);
/// Shortest interval between two publications while running.
const PUBLISH_EVERY: Duration = Duration::from_millis(8);
/// The live real-time factor is simulated time over wall time across the last `RTF_SPAN`
/// (a sliding window of samples taken every `RTF_SAMPLE`), first read once `RTF_MIN_SPAN`
/// has passed since play or a speed change: long enough for several batches and sleeps,
/// short enough that a short run at 10× or at max is measured while it runs.
const RTF_SPAN: Duration = Duration::from_millis(500);
const RTF_MIN_SPAN: Duration = Duration::from_millis(100);
const RTF_SAMPLE: Duration = Duration::from_millis(5);

impl SimHandle {
    /// Builds the loop from `scenario` and starts the thread (paused at t = 0).
    pub fn spawn(scenario: sim::Scenario, waker: Option<Waker>) -> anyhow::Result<Self> {
        let mut worker = Worker::new(scenario)?;
        let shared = Arc::new(Mutex::new(Shared {
            snapshot: worker.snapshot(),
            samples: Vec::new(),
            robot: Some(worker.robot.clone()),
            notices: std::mem::take(&mut worker.notices),
            frames: std::mem::take(&mut worker.frames),
            overlay: None,
        }));
        worker.new_robot = false;
        let (tx, rx) = mpsc::channel();
        let thread_shared = shared.clone();
        let thread = std::thread::Builder::new()
            .name("safetrack-sim".into())
            .spawn(move || worker.run(rx, thread_shared, waker))?;
        Ok(Self {
            tx,
            shared,
            thread: Some(thread),
        })
    }

    pub fn send(&self, command: Command) {
        // The thread only stops on Shutdown (sent by drop), so a send cannot fail before.
        let _ = self.tx.send(command);
    }

    /// Runs `f` on the published state if the thread is not publishing right now.
    pub fn try_with<R>(&self, f: impl FnOnce(&mut Shared) -> R) -> Option<R> {
        match self.shared.try_lock() {
            Ok(mut guard) => Some(f(&mut guard)),
            Err(std::sync::TryLockError::WouldBlock) => None,
            Err(std::sync::TryLockError::Poisoned(p)) => Some(f(&mut p.into_inner())),
        }
    }

    /// Like [`Self::try_with`] but waits for the lock (tests and the screenshot mode).
    pub fn with<R>(&self, f: impl FnOnce(&mut Shared) -> R) -> R {
        let mut guard = self.shared.lock().unwrap_or_else(|p| p.into_inner());
        f(&mut guard)
    }
}

impl Drop for SimHandle {
    fn drop(&mut self) {
        let _ = self.tx.send(Command::Shutdown);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

//! The loop's thread: pacing, commands, guarded ticks, the replay's frames (exports are in
//! `export.rs`).

use super::*;

/// Everything the thread owns.
pub(super) struct Worker {
    pub(super) scenario: sim::Scenario,
    /// `None` after a panic inside the loop (its state is unknown); reset rebuilds it.
    pub(super) sim: Option<sim::Simulation>,
    pub(super) data: dynamics::Data,
    pub(super) robot: Arc<RobotScene>,
    pub(super) joint_names: Vec<String>,
    pub(super) model_warnings: Vec<String>,
    pub(super) floor_z: f64,
    pub(super) plane_anchor: Vector3<f64>,
    /// The last settings the loop held (to restore them into a rebuilt loop).
    pub(super) settings: LiveSettings,
    /// The scenario the current run started from: the loaded one, or after a reset the
    /// loaded one with the live settings kept (`sim::events::scenario_with_settings`).
    pub(super) run_base: sim::Scenario,
    /// Every live change since the run started, as `[[events]]` at the tick it took effect
    /// before: with `run_base` what Export writes as `scenario.toml`.
    pub(super) recorded: Vec<EventSpec>,
    pub(super) speed: Speed,
    pub(super) status: Status,
    pub(super) generation: u64,
    pub(super) stop_at: Option<f64>,
    /// Pacing: simulated time and wall clock when the pace was last set.
    pub(super) anchor: (f64, Instant),
    /// (wall clock, simulated time) samples of the window, oldest first.
    pub(super) rtf_samples: VecDeque<(Instant, f64)>,
    pub(super) real_time_factor: f64,
    pub(super) running_since: Option<(f64, Instant)>,
    pub(super) last_run_factor: Option<f64>,
    pub(super) pending: Vec<Sample>,
    pub(super) notices: Vec<Notice>,
    pub(super) new_robot: bool,
    pub(super) panic_next: bool,
    /// Frames for the replay not yet published, and the time the next one is due (s).
    pub(super) frames: Vec<(f64, WorldView)>,
    pub(super) next_frame_t: f64,
    /// Refused `[[events]]` already told to the user (`Simulation::refused_events`).
    pub(super) refused_seen: usize,
    /// The mouse pushes of this run (Ctrl+drag), as Export writes them.
    pub(super) mouse: super::mouse_push::MousePushes,
    /// The run kept as the scopes' overlay ("keep as overlay"), not published yet.
    pub(super) kept: Option<Arc<crate::scopes::OverlayRun>>,
}

impl Worker {
    pub(super) fn new(scenario: sim::Scenario) -> anyhow::Result<Self> {
        let simulation = sim::Simulation::new(&scenario)?;
        let model = simulation.model();
        let robot = robot_scene(&simulation);
        let data = dynamics::Data::new(model);
        let now = Instant::now();
        let settings = simulation.live_settings();
        let mut worker = Self {
            run_base: scenario.clone(),
            recorded: Vec::new(),
            scenario,
            sim: Some(simulation),
            data,
            robot,
            joint_names: Vec::new(),
            model_warnings: Vec::new(),
            floor_z: 0.0,
            plane_anchor: Vector3::zeros(),
            settings,
            speed: Speed::RealTime(1.0),
            status: Status::Paused,
            generation: 0,
            stop_at: None,
            anchor: (0.0, now),
            rtf_samples: VecDeque::new(),
            real_time_factor: 0.0,
            running_since: None,
            last_run_factor: None,
            pending: Vec::new(),
            notices: Vec::new(),
            new_robot: true,
            panic_next: false,
            frames: Vec::new(),
            next_frame_t: 0.0,
            refused_seen: 0,
            mouse: Default::default(),
            kept: None,
        };
        worker.take_model_geometry();
        worker.record_frame();
        Ok(worker)
    }

    /// After a (new) loop is built: the floor under the robot and the anchor of the drawn
    /// plane (the sphere at the initial configuration).
    pub(super) fn take_model_geometry(&mut self) {
        let Some(simulation) = &self.sim else {
            return;
        };
        let model = simulation.model();
        self.joint_names = model.joint_names().iter().map(|n| n.to_string()).collect();
        self.data = dynamics::Data::new(model);
        dynamics::forward_kinematics(model, &mut self.data, simulation.q());
        self.floor_z = self
            .robot
            .lowest_point(&self.data.frame_pose)
            .unwrap_or(0.0)
            .min(0.0);
        self.plane_anchor = simulation.record().sphere_centre;
        for w in &self.robot.warnings {
            self.notices.push(Notice::Error(w.clone()));
        }
        // The status bar's warnings: the model's, then the meshes that could not be drawn.
        self.model_warnings = model.warnings.clone();
        self.model_warnings
            .extend(self.robot.warnings.iter().cloned());
        for w in simulation.warnings() {
            self.notices.push(Notice::Error(format!("warning: {w}")));
        }
    }

    pub(super) fn run(
        mut self,
        rx: Receiver<Command>,
        shared: Arc<Mutex<Shared>>,
        waker: Option<Waker>,
    ) {
        // Something to publish, and when it was last published: while running, at most
        // every PUBLISH_EVERY (the window draws at 60 Hz at best); at once otherwise.
        let mut changed = false;
        let mut published = Instant::now();
        loop {
            // Commands: wait for one while idle, take what is queued while running.
            let first = if self.status == Status::Running {
                match rx.try_recv() {
                    Ok(c) => Some(c),
                    Err(TryRecvError::Empty) => None,
                    Err(TryRecvError::Disconnected) => return,
                }
            } else {
                match rx.recv_timeout(Duration::from_millis(100)) {
                    Ok(c) => Some(c),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            };
            let mut next = first;
            while let Some(command) = next {
                if command == Command::Shutdown {
                    return;
                }
                if let Command::Export { mcap, .. } = &command {
                    if self.export_replays(*mcap) {
                        // The replay takes what running the run at max speed takes (the
                        // window stays responsive, the loop answers after it): say so first.
                        self.notices.push(Notice::Info(format!(
                            "writing log.mcap: replaying the run to t = {:.3} s…",
                            self.shown_time()
                        )));
                        self.publish(&shared);
                        if let Some(w) = &waker {
                            w();
                        }
                    }
                }
                self.apply(command);
                changed = true;
                next = rx.try_recv().ok();
            }
            if self.status == Status::Running {
                if self.running_since.is_none() {
                    self.running_since = Some((self.time(), Instant::now()));
                }
                changed |= self.advance();
            }
            if self.status != Status::Running {
                if let Some((t0, since)) = self.running_since.take() {
                    let wall = since.elapsed().as_secs_f64();
                    if wall > 0.0 && self.time() > t0 {
                        self.last_run_factor = Some((self.time() - t0) / wall);
                    }
                }
                if self.real_time_factor != 0.0 {
                    self.real_time_factor = 0.0;
                    changed = true;
                }
            }
            if changed && (self.status != Status::Running || published.elapsed() >= PUBLISH_EVERY) {
                self.publish(&shared);
                published = Instant::now();
                changed = false;
                if let Some(w) = &waker {
                    w();
                }
            }
        }
    }

    pub(super) fn apply(&mut self, command: Command) {
        let now = Instant::now();
        let live = matches!(command, Command::Live(_));
        let before = match (&self.sim, live) {
            (Some(sim), true) => Some(sim.live_settings()),
            _ => None,
        };
        let warned: Vec<String> = self
            .sim
            .iter()
            .flat_map(|s| s.warnings().to_vec())
            .collect();
        match command {
            Command::Play => {
                if self.status == Status::Paused {
                    self.status = Status::Running;
                    self.stop_at = None;
                    self.reanchor(now);
                }
            }
            Command::Pause => {
                if self.status == Status::Running {
                    self.status = Status::Paused;
                    self.stop_at = None;
                }
            }
            Command::Step => {
                if matches!(self.status, Status::Paused | Status::Running) {
                    self.status = Status::Paused;
                    self.stop_at = None;
                    self.tick_once();
                    if self.status == Status::Paused && self.finished() {
                        self.status = Status::Finished;
                    }
                }
            }
            Command::Reset => self.reset(),
            Command::SetSpeed(speed) => {
                self.speed = speed;
                self.reanchor(now);
            }
            Command::RunUntil(t) => {
                if matches!(self.status, Status::Paused | Status::Running) {
                    // The shown instant is the last tick's t_i, one period behind the
                    // plant: the tick of t_i must run for the window to show t_i.
                    let dt = self.period();
                    self.stop_at = Some(if t < 0.5 * dt { t } else { t + dt });
                    self.status = Status::Running;
                    self.reanchor(now);
                }
            }
            Command::Live(changes) => {
                if let Some(sim) = &mut self.sim {
                    if let Err(e) = sim.apply_changes(&changes) {
                        self.notices.push(Notice::Error(format!("refused: {e}")));
                    }
                }
            }
            Command::Load(path) => match sim::Scenario::load(Some(&path), &[]) {
                Ok(scenario) => {
                    if self.replace_scenario(scenario) {
                        self.notices
                            .push(Notice::Info(format!("loaded {}", path.display())));
                    }
                }
                Err(e) => self.notices.push(Notice::Error(format!("{e}"))),
            },
            Command::ApplySet(assignment) => {
                let mut scenario = self.scenario.clone();
                match scenario.apply_set(&assignment) {
                    Ok(()) => {
                        if self.replace_scenario(scenario) {
                            self.notices.push(Notice::Info(format!("set {assignment}")));
                        }
                    }
                    Err(e) => self.notices.push(Notice::Error(format!("{e}"))),
                }
            }
            Command::Export { dir, mcap } => self.export(dir, mcap),
            Command::KeepOverlay => self.keep_overlay(),
            Command::Extend(extra) => {
                if let Some(sim) = &mut self.sim {
                    match sim.extend(extra) {
                        Ok(()) => {
                            self.scenario.simulation.duration = sim.scenario().simulation.duration;
                            if self.status == Status::Finished {
                                self.status = Status::Paused;
                            }
                            self.notices.push(Notice::Info(format!(
                                "run extended to {:.1} s",
                                self.scenario.simulation.duration
                            )));
                        }
                        Err(e) => self.notices.push(Notice::Error(e)),
                    }
                }
            }
            Command::Grab {
                link,
                point,
                target,
                stiffness,
            } => self.grab(link, point, target, stiffness),
            Command::MoveGrab { target, stiffness } => self.move_grab(target, stiffness),
            Command::Release => self.release(),
            Command::InjectPanic => self.panic_next = true,
            Command::Shutdown => {}
        }
        if let Some(sim) = &self.sim {
            self.settings = sim.live_settings();
        }
        if let Some(before) = before {
            self.record_change(&before);
            // An obstacle moved into the arm before the first tick: say so at once.
            if let Some(sim) = &self.sim {
                for w in sim.warnings().iter().filter(|w| !warned.contains(w)) {
                    self.notices.push(Notice::Error(format!("warning: {w}")));
                }
            }
        }
    }

    /// Records the change from `before` to the loop's settings now as an event at the
    /// time of the next tick (merged into one event per tick). A finished run records
    /// nothing: no tick follows.
    pub(super) fn record_change(&mut self, before: &LiveSettings) {
        let Some(sim) = &self.sim else {
            return;
        };
        if sim.finished() {
            return;
        }
        let names: Vec<String> = self
            .scenario
            .obstacles
            .iter()
            .map(|o| o.name.clone())
            .collect();
        let set = sim::events::changed_keys(before, &self.settings, &names);
        if set.is_empty() {
            return;
        }
        // The time the loop gives tick i, i Δt: the replay applies the event at that tick.
        let t = sim.ticks_done() as f64 * sim.period();
        match self.recorded.last_mut() {
            Some(last) if last.t == t => last.set.extend(set),
            _ => self.recorded.push(EventSpec { t, set }),
        }
    }

    /// A new loop from `scenario`, with its settings and geometry. Keeps the old loop (and
    /// says why) when the new scenario does not build.
    pub(super) fn replace_scenario(&mut self, scenario: sim::Scenario) -> bool {
        match sim::Simulation::new(&scenario) {
            Ok(simulation) => {
                self.robot = robot_scene(&simulation);
                self.run_base = scenario.clone();
                self.recorded.clear();
                self.scenario = scenario;
                self.sim = Some(simulation);
                self.mouse = Default::default();
                self.new_robot = true;
                self.take_model_geometry();
                self.after_reset();
                true
            }
            Err(e) => {
                self.notices.push(Notice::Error(format!("{e}")));
                false
            }
        }
    }

    /// Back to t = 0 keeping the live settings. After a failure the loop is rebuilt from
    /// the scenario (its state may be anything) and the live settings restored. The changes
    /// recorded before are dropped: the run that follows starts from the settings they
    /// left, which become the exported scenario's body (offsets as events at t = 0).
    pub(super) fn reset(&mut self) {
        self.run_base = sim::events::scenario_with_settings(&self.scenario, &self.settings);
        self.recorded.clear();
        let failed = matches!(self.status, Status::Failed(_));
        match (&mut self.sim, failed) {
            (Some(sim), false) => {
                // The same loop: its mouse entries stay, without force (`sim.reset` let
                // go of the grab).
                sim.reset();
                self.mouse.restart();
            }
            _ => match sim::Simulation::new(&self.scenario) {
                Ok(mut simulation) => {
                    self.mouse = Default::default();
                    // The loop accepted these settings before, so they apply.
                    if let Err(e) = simulation.apply_live(&self.settings) {
                        self.notices
                            .push(Notice::Error(format!("settings not restored: {e}")));
                    }
                    self.sim = Some(simulation);
                }
                Err(e) => {
                    self.status = Status::Failed(format!("the scenario does not build: {e}"));
                    return;
                }
            },
        }
        self.after_reset();
    }

    pub(super) fn after_reset(&mut self) {
        self.status = Status::Paused;
        self.stop_at = None;
        self.panic_next = false;
        self.generation += 1;
        self.pending.clear();
        self.frames.clear();
        self.next_frame_t = 0.0;
        self.refused_seen = 0;
        self.record_frame();
    }

    /// Keeps the drawn world for the replay when the next frame is due.
    pub(super) fn record_frame(&mut self) {
        let t = self.shown_time();
        if self.sim.is_some() && t + 1e-9 >= self.next_frame_t {
            let world = self.world();
            self.frames.push((t, world));
            self.next_frame_t = t + timeline::FRAME_SPACING;
        }
    }

    pub(super) fn reanchor(&mut self, now: Instant) {
        let t = self.time();
        self.anchor = (t, now);
        // A new pace: the factor of the old one must not stay on screen (it did, showing
        // 0.10 at 10× after a run at 0.1×, for as long as the first window lasted).
        self.rtf_samples.clear();
        self.rtf_samples.push_back((now, t));
        self.real_time_factor = 0.0;
    }

    pub(super) fn time(&self) -> f64 {
        self.sim.as_ref().map_or(0.0, |s| s.time())
    }

    /// The instant the window shows (s): the last tick's t_i (see [`Snapshot::t`]).
    /// "keep as overlay": the run's log so far (every column the scopes can draw, at full
    /// precision), named after the instant it was kept at.
    fn keep_overlay(&mut self) {
        let Some(sim) = &self.sim else {
            self.notices
                .push(Notice::Error("no run to keep: the loop stopped".into()));
            return;
        };
        let name = format!("kept at {:.2} s", self.shown_time());
        match crate::scopes::OverlayRun::from_log(&name, sim.log()) {
            Ok(run) => {
                self.notices.push(Notice::Info(format!(
                    "overlay: the run to {:.3} s ({} rows) is drawn faintly in the scopes",
                    self.shown_time(),
                    run.len()
                )));
                self.kept = Some(Arc::new(run));
            }
            Err(e) => self
                .notices
                .push(Notice::Error(format!("keep as overlay: {e}"))),
        }
    }

    pub(super) fn shown_time(&self) -> f64 {
        match &self.sim {
            Some(sim) if sim.ticks_done() > 0 => sim.record().t,
            _ => self.time(),
        }
    }

    pub(super) fn period(&self) -> f64 {
        self.sim
            .as_ref()
            .map_or(self.scenario.controller.period, |s| s.period())
    }

    pub(super) fn finished(&self) -> bool {
        self.sim.as_ref().is_none_or(|s| s.finished())
    }

    /// Ticks for up to one batch at the current pace. Returns whether anything changed.
    pub(super) fn advance(&mut self) -> bool {
        let start = Instant::now();
        let dt = self.period();
        let mut ticked = false;
        let mut target = match self.speed {
            Speed::Max => f64::INFINITY,
            Speed::RealTime(factor) => {
                let mut due =
                    self.anchor.0 + factor * start.duration_since(self.anchor.1).as_secs_f64();
                if due - self.time() > (0.1 * factor).max(4.0 * dt) {
                    // Fell behind (a slow machine, a long stall): do not catch up in a
                    // burst; the real-time factor shows the shortfall.
                    self.anchor = (self.time(), start);
                    due = self.time() + dt;
                }
                due
            }
        };
        if let Some(stop) = self.stop_at {
            target = target.min(stop);
        }
        while self.status == Status::Running
            && self.time() + 0.5 * dt <= target
            && start.elapsed() < BATCH_WALL
        {
            self.tick_once();
            ticked = true;
            if self.status == Status::Running && self.finished() {
                self.status = Status::Finished;
            }
        }
        if let Some(stop) = self.stop_at {
            if self.status == Status::Running && self.time() + 0.5 * dt > stop {
                self.status = Status::Paused;
                self.stop_at = None;
            }
        }
        self.measure_rtf();
        if !ticked && self.status == Status::Running {
            // Ahead of the wall clock: sleep until the next tick is due.
            if let Speed::RealTime(factor) = self.speed {
                let ahead = (self.time() + dt - target) / factor.max(1e-3);
                std::thread::sleep(Duration::from_secs_f64(ahead.clamp(1e-4, 2e-3)));
            }
        }
        ticked || self.status != Status::Running
    }

    pub(super) fn measure_rtf(&mut self) {
        let now = Instant::now();
        let t = self.time();
        if self
            .rtf_samples
            .back()
            .is_none_or(|(w, _)| now.duration_since(*w) >= RTF_SAMPLE)
        {
            self.rtf_samples.push_back((now, t));
        }
        // Keep the newest sample at least RTF_SPAN old as the window's start.
        while self
            .rtf_samples
            .get(1)
            .is_some_and(|(w, _)| now.duration_since(*w) >= RTF_SPAN)
        {
            self.rtf_samples.pop_front();
        }
        if let Some(&(w0, t0)) = self.rtf_samples.front() {
            let wall = now.duration_since(w0);
            if wall >= RTF_MIN_SPAN {
                self.real_time_factor = (t - t0) / wall.as_secs_f64();
            }
        }
    }

    /// One control period, guarded: a panic or a non-finite / diverging state stops the loop.
    pub(super) fn tick_once(&mut self) {
        let panic_now = std::mem::take(&mut self.panic_next);
        let Some(simulation) = self.sim.as_mut() else {
            return;
        };
        if simulation.finished() {
            return;
        }
        let started = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            if panic_now {
                panic!("injected by a test");
            }
            simulation.tick();
        }));
        match outcome {
            Ok(()) => {
                // The summary's wall_time_s: the time spent ticking, pauses excluded.
                simulation.add_wall_time(started.elapsed().as_secs_f64());
                self.pending.push(sample_of(simulation.record()));
                let refused = simulation.refused_events();
                for (t, e) in refused.iter().skip(self.refused_seen) {
                    self.notices.push(Notice::Error(format!(
                        "the scenario's event at t = {t} s was refused after the live \
                         changes: {e}; the loop keeps the values it had"
                    )));
                }
                self.refused_seen = refused.len();
                if self.pending.len() > MAX_PENDING_SAMPLES {
                    self.pending.drain(..MAX_PENDING_SAMPLES / 4);
                }
                if let Some(diverged) = simulation.diverged() {
                    let message = diverged.to_string();
                    self.fail(message);
                }
            }
            Err(payload) => {
                let message = panic_message(payload.as_ref());
                let t = simulation.time();
                self.sim = None;
                self.fail(format!(
                    "the simulation panicked at t = {t:.3} s: {message}"
                ));
            }
        }
        self.keep_grab_force();
        self.record_frame();
    }

    pub(super) fn fail(&mut self, message: String) {
        self.status = Status::Failed(message);
        self.stop_at = None;
    }
}

/// The text a panic was raised with.
pub(super) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

pub(super) fn sample_of(r: &sim::TickRecord) -> Sample {
    Sample {
        t: r.t,
        s: r.s,
        fs: r.fs,
        u: r.u.clone(),
        tau_ext: r.tau_ext.clone(),
        q: r.q.clone(),
        qd: r.q_desired.clone(),
        qdot: r.qdot.clone(),
        normal_force: r.normal_force,
        normal_force_estimate: r.normal_force_estimate,
        pfl_speed: r.pfl.iter().map(|p| p.approach_speed).collect(),
        pfl_permissible: r.pfl.iter().map(|p| p.permissible_speed).collect(),
    }
}

/// The drawn robot of a loop; the meshes it could not read are said on stderr too, once
/// per load (the status bar keeps them).
fn robot_scene(simulation: &sim::Simulation) -> Arc<RobotScene> {
    let scene = RobotScene::from_simulation(simulation);
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    Arc::new(scene)
}

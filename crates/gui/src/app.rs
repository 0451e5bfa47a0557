//! The window: panels, controls, the 3D view and the scopes, drawn from [`AppState`].

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use eframe::egui::{self, Color32, RichText};

use crate::camera::OrbitCamera;
use crate::frame_times::FrameTimes;
use crate::overlays3d;
use crate::record_video::RecordJob;
use crate::render3d::{self, Renderer3d};
use crate::scene::{self, FixedMeshes};
use crate::scopes::{self, ScopeView};
use crate::sim_thread::Snapshot;
use crate::sim_thread::{estimator_label, Notice, Speed, Status};
use crate::state::{self, AppState, OBSTACLE_OFFSET_RANGE, PLANE_OFFSET_RANGE, SPEEDS};
use crate::view_controls::ViewControls;
use crate::{overlay, timeline};

/// A frame captured in screenshot mode, with where the scene's objects landed on it.
pub struct Capture {
    pub image: Arc<egui::ColorImage>,
    /// The 3D view's rectangle in pixels (min x, min y, max x, max y).
    pub view_rect: [f32; 4],
    /// Pixel positions of points on the drawn plane square (its centre and four points
    /// halfway to its corners), and of the centres of the robot's visual shapes, projected
    /// with the camera of the captured frame.
    pub plane_pixels: Vec<[f32; 2]>,
    pub robot_pixels: Vec<[f32; 2]>,
    /// Colours of the robot's drawn shapes (visuals, or collision shapes when shown), in
    /// the order of `robot_pixels`.
    pub robot_colors: Vec<[f32; 4]>,
    /// Pixel positions of the centres of the `[[obstacles]]` (planes aside) and of the
    /// drawn contact points, projected the same way.
    pub obstacle_pixels: Vec<[f32; 2]>,
    pub contact_pixels: Vec<[f32; 2]>,
    /// Pixel positions of the centres of the ghost's drawn visuals (desired pose), when on.
    pub ghost_pixels: Vec<[f32; 2]>,
    /// The live verdict and contact links the panel showed.
    pub iso_verdict: &'static str,
    pub contact_link: Option<String>,
    pub contact_link_estimate: Option<String>,
    /// Ticks the scopes held when the frame was taken.
    pub scope_ticks: usize,
    pub sim_time: f64,
    /// Smoothed time between frames and CPU time per frame (ms), as the status bar showed
    /// them, and the loop's real-time factor over the run to `after`.
    pub frame_ms: f32,
    pub cpu_ms: f32,
    /// Median and 95th percentile of the frame intervals while the loop ran (ms).
    pub frame_ms_median: Option<f32>,
    pub frame_ms_p95: Option<f32>,
    pub real_time_factor: f64,
    /// The failure the banner showed, if the loop stopped on one.
    pub failure: Option<String>,
    /// The recorded instant the 3D view showed, when it replayed one (s), and the span of
    /// the record then (s).
    pub replay_shown: Option<f64>,
    pub recorded: Option<(f64, f64)>,
    /// World position of every model frame in the drawn world (m), by frame id.
    pub shown_frame_origins: Vec<[f64; 3]>,
    /// The scopes as drawn: each one's data rectangle and legend rectangle in pixels (min
    /// x, min y, max x, max y), the labels of its time and value axes, and its warnings.
    pub scope_plot_rects: Vec<[f32; 4]>,
    pub scope_legend_rects: Vec<[f32; 4]>,
    pub scope_x_ticks: Vec<Vec<String>>,
    pub scope_y_ticks: Vec<Vec<String>>,
    pub scope_flags: Vec<String>,
    /// Each scope's time range (s) as drawn, whether the scopes hold a zoom instead of
    /// following the newest tick, and which value axes were zoomed.
    pub scope_x_ranges: Vec<[f64; 2]>,
    pub scope_held: bool,
    pub scope_y_zoomed: Vec<bool>,
}

enum ShotStage {
    Running,
    Settling(u32),
    Requested,
    Done,
}

/// Screenshot mode: run to `after`, draw, capture, close.
pub struct ShotJob {
    after: f64,
    speed: Speed,
    stage: ShotStage,
    image: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    pub result: Arc<Mutex<Option<Capture>>>,
    started: Instant,
    timeout: Duration,
    /// Once at `after`, replay the record at this instant (s) for the capture.
    pub replay_at: Option<f64>,
    /// A wheel turn to send over the first scope before the capture (points, Shift).
    scope_wheel: Option<(f32, bool)>,
}

impl ShotJob {
    pub fn new(after: f64, speed: Speed, result: Arc<Mutex<Option<Capture>>>) -> Self {
        Self {
            replay_at: None,
            after,
            speed,
            stage: ShotStage::Running,
            image: Arc::new(Mutex::new(None)),
            result,
            started: Instant::now(),
            timeout: Duration::from_secs(600),
            scope_wheel: None,
        }
    }

    pub fn with_scope_wheel(mut self, wheel: Option<(f32, bool)>) -> Self {
        self.scope_wheel = wheel;
        self
    }
}

/// Smoothed frame timing for the status bar.
#[derive(Default)]
struct FrameStats {
    last: Option<Instant>,
    interval: f32,
    cpu: f32,
}

impl FrameStats {
    fn update(&mut self, cpu: Option<f32>) {
        let now = Instant::now();
        if let Some(last) = self.last {
            let dt = now.duration_since(last).as_secs_f32();
            self.interval = if self.interval == 0.0 {
                dt
            } else {
                0.9 * self.interval + 0.1 * dt
            };
        }
        if let Some(c) = cpu {
            self.cpu = if self.cpu == 0.0 {
                c
            } else {
                0.9 * self.cpu + 0.1 * c
            };
        }
        self.last = Some(now);
    }
}

pub struct GuiApp {
    pub state: AppState,
    camera: OrbitCamera,
    renderer: Option<Arc<Mutex<Renderer3d>>>,
    renderer_error: Option<String>,
    fixed: FixedMeshes,
    scope_view: ScopeView,
    stats: FrameStats,
    shot: Option<ShotJob>,
    /// 3D view rectangle of the last frame (points).
    view_rect: egui::Rect,
    /// Size the window to the screen at the first frame that knows the screen's size.
    pub fit_to_screen: bool,
    pub view: ViewControls,
    pub frame_times: FrameTimes,
    /// `--record`: the loop is driven frame by frame into a PNG sequence.
    pub record: Option<RecordJob>,
}

impl GuiApp {
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        state: AppState,
        shot: Option<ShotJob>,
        initial_speed: Speed,
    ) -> Self {
        let (renderer, renderer_error) = match cc.gl.as_ref() {
            Some(gl) => match Renderer3d::new(gl) {
                Ok(r) => (Some(Arc::new(Mutex::new(r))), None),
                Err(e) => (None, Some(e)),
            },
            None => (
                None,
                Some("the 3D view needs the glow (OpenGL) renderer".into()),
            ),
        };
        match &shot {
            Some(job) => {
                state.set_speed(job.speed);
                state.run_until(job.after);
            }
            None => state.set_speed(initial_speed),
        }
        Self {
            state,
            camera: OrbitCamera::default(),
            renderer,
            renderer_error,
            fixed: FixedMeshes::default(),
            scope_view: ScopeView::default(),
            stats: FrameStats::default(),
            shot,
            view_rect: egui::Rect::NOTHING,
            fit_to_screen: false,
            view: ViewControls::default(),
            frame_times: FrameTimes::default(),
            record: None,
        }
    }

    /// The window at 85 % of the screen (within 640×480 … 1920×1200 points), once.
    fn fit_window(&mut self, ctx: &egui::Context) {
        if !self.fit_to_screen {
            return;
        }
        let Some(screen) = ctx.input(|i| i.viewport().monitor_size) else {
            return;
        };
        self.fit_to_screen = false;
        let size = egui::vec2(
            (screen.x * 0.85).clamp(640.0, 1920.0),
            (screen.y * 0.85).clamp(480.0, 1200.0),
        );
        ctx.send_viewport_cmd(egui::ViewportCommand::InnerSize(size));
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
        let st = &mut self.state;
        let snap = st.snapshot.clone();
        ui.heading("Simulation");
        ui.horizontal(|ui| {
            let can_run = matches!(snap.status, Status::Paused);
            if ui
                .add_enabled(can_run, egui::Button::new("Play"))
                .on_hover_text("run at the chosen speed")
                .clicked()
            {
                st.play();
            }
            if ui
                .add_enabled(snap.status == Status::Running, egui::Button::new("Pause"))
                .clicked()
            {
                st.pause();
            }
            if ui
                .add_enabled(
                    matches!(snap.status, Status::Paused | Status::Running),
                    egui::Button::new("Step"),
                )
                .on_hover_text(format!("one control period ({} ms)", snap.period * 1e3))
                .clicked()
            {
                st.step();
            }
            if ui.button("Reset").clicked() {
                st.reset();
            }
        });
        ui.horizontal(|ui| {
            ui.label("Speed");
            let current = snap.speed;
            egui::ComboBox::from_id_salt("speed")
                .selected_text(state::speed_label(current))
                .show_ui(ui, |ui| {
                    for speed in SPEEDS {
                        if ui
                            .selectable_label(speed == current, state::speed_label(speed))
                            .clicked()
                        {
                            st.set_speed(speed);
                        }
                    }
                });
        });
        ui.label(format!(
            "t = {:.3} s of {:.1} s   ({})",
            snap.t,
            snap.duration,
            status_text(&snap.status)
        ));
        ui.label(format!(
            "s = {:.3} s   fs = {:.3}   fn = {:.1} N",
            snap.s, snap.fs, snap.normal_force
        ));

        ui.separator();
        ui.heading("Trajectory scaling");
        let mut scaling = snap.settings.scaling_enabled;
        if ui
            .checkbox(&mut scaling, "scaling on")
            .on_hover_text("takes effect at the next control tick")
            .changed()
        {
            st.set_scaling(scaling);
        }
        ui.horizontal(|ui| {
            ui.label("estimator");
            egui::ComboBox::from_id_salt("estimator")
                .selected_text(estimator_label(snap.settings.estimator))
                .show_ui(ui, |ui| {
                    for &kind in &snap.estimators {
                        if ui
                            .selectable_label(
                                kind == snap.settings.estimator,
                                estimator_label(kind),
                            )
                            .clicked()
                        {
                            st.set_estimator(kind);
                        }
                    }
                });
        });
        let mut apply_thresholds = false;
        egui::Grid::new("thresholds").num_columns(2).show(ui, |ui| {
            ui.label("tau_low (N·m)");
            apply_thresholds |= number_field(ui, &mut st.fields.tau_low);
            ui.end_row();
            ui.label("tau_stop (N·m)");
            apply_thresholds |= number_field(ui, &mut st.fields.tau_stop);
            ui.end_row();
        });
        if ui.button("Apply thresholds").clicked() || apply_thresholds {
            let _ = st.submit_thresholds();
        }
        // One line either way, so that an error does not push the panel down.
        match &st.fields.thresholds_error {
            Some(e) => ui.colored_label(Color32::from_rgb(255, 110, 100), e),
            None => ui.label(
                RichText::new(format!(
                    "in the loop: {} … {} N·m",
                    snap.settings.tau_low, snap.settings.tau_stop
                ))
                .weak(),
            ),
        };

        ui.separator();
        ui.heading("Controller");
        let mut apply_gains = false;
        egui::Grid::new("gains").num_columns(2).show(ui, |ui| {
            ui.label("ωn (rad/s)");
            apply_gains |= number_field(ui, &mut st.fields.wn);
            ui.end_row();
            ui.label("ζ");
            apply_gains |= number_field(ui, &mut st.fields.zeta);
            ui.end_row();
        });
        if ui.button("Apply gains").clicked() || apply_gains {
            let _ = st.submit_gains();
        }
        match &st.fields.gains_error {
            Some(e) => ui.colored_label(Color32::from_rgb(255, 110, 100), e),
            None => ui.label(
                RichText::new(format!(
                    "in the loop: ωn = {}, ζ = {}",
                    snap.settings.natural_frequency, snap.settings.damping_ratio
                ))
                .weak(),
            ),
        };

        ui.separator();
        ui.heading("Object");
        object_controls(ui, st, &snap);
        contact_status(ui, &snap);

        ui.separator();
        ui.heading("Scenario");
        ui.label(RichText::new(&snap.scenario_name).weak());
        ui.horizontal(|ui| {
            let edit = ui.add(
                egui::TextEdit::singleline(&mut st.scenario_path)
                    .hint_text("scenario.toml")
                    .desired_width(170.0),
            );
            if ui.button("Load").clicked() || entered(ui, &edit) {
                st.load_scenario();
            }
        });
        ui.horizontal(|ui| {
            let edit = ui.add(
                egui::TextEdit::singleline(&mut st.set_text)
                    .hint_text("FIELD=VALUE")
                    .desired_width(170.0),
            );
            if ui.button("Set").clicked() || entered(ui, &edit) {
                st.apply_set();
            }
        });
        ui.horizontal(|ui| {
            let edit = ui.add(
                egui::TextEdit::singleline(&mut st.export_path)
                    .hint_text("output folder")
                    .desired_width(170.0),
            );
            if ui.button("Export").clicked() || entered(ui, &edit) {
                st.export();
            }
        })
        .response
        .on_hover_text("writes log.csv, summary.json and plots, as `safetrack run` does");

        ui.separator();
        ui.horizontal(|ui| {
            ui.label("Scopes");
            let mut count = self.scope_view.slots.len();
            for k in 1..=scopes::MAX_SLOTS {
                ui.selectable_value(&mut count, k, k.to_string());
            }
            self.scope_view.set_count(count);
        });
        ui.horizontal(|ui| {
            ui.label("window");
            for (label, w) in [
                ("2 s", Some(2.0)),
                ("5 s", Some(5.0)),
                ("10 s", Some(10.0)),
                ("all", None),
            ] {
                ui.selectable_value(&mut self.scope_view.window, w, label);
            }
        });
        if let Some(latest) = self.state.notices.last() {
            ui.separator();
            // The newest message stays in view; older ones fold away below.
            match latest {
                Notice::Info(m) => {
                    ui.label(RichText::new(m).color(Color32::from_rgb(150, 210, 150)))
                }
                Notice::Error(m) => {
                    ui.label(RichText::new(m).color(Color32::from_rgb(255, 120, 100)))
                }
            };
            egui::CollapsingHeader::new(format!("All messages ({})", self.state.notices.len()))
                .id_salt("messages")
                .show(ui, |ui| {
                    for notice in self.state.notices.iter().rev() {
                        match notice {
                            Notice::Info(m) => {
                                ui.label(RichText::new(m).color(Color32::from_rgb(150, 210, 150)))
                            }
                            Notice::Error(m) => {
                                ui.label(RichText::new(m).color(Color32::from_rgb(255, 120, 100)))
                            }
                        };
                    }
                    if ui.small_button("clear").clicked() {
                        self.state.notices.clear();
                    }
                });
        }
    }

    fn view3d(&mut self, ui: &mut egui::Ui) {
        let size = ui.available_size();
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        self.view_rect = rect;
        self.draw_view(ui, rect, &response);
        // Over the view, not above it: the layout does not move when the loop fails.
        if let Some(message) = self.state.failed().map(str::to_owned) {
            let strip = egui::Rect::from_min_size(
                rect.min + egui::vec2(0.0, 30.0),
                egui::vec2(rect.width(), 40.0),
            );
            let mut banner = ui.new_child(egui::UiBuilder::new().max_rect(strip));
            egui::Frame::new()
                .fill(Color32::from_rgb(120, 20, 20))
                .inner_margin(8.0)
                .show(&mut banner, |ui| {
                    ui.set_min_width(ui.available_width());
                    ui.horizontal(|ui| {
                        ui.label(
                            RichText::new(format!("Simulation stopped: {message}"))
                                .color(Color32::WHITE)
                                .strong(),
                        );
                        if ui.button("Reset").clicked() {
                            self.state.reset();
                        }
                    });
                });
        }
    }

    /// The 3D picture in `rect`, the camera's pointer handling and the overlay texts.
    fn draw_view(&mut self, ui: &mut egui::Ui, rect: egui::Rect, response: &egui::Response) {
        let robot = self.state.robot.clone();
        self.view.keys(ui.ctx(), &mut self.camera, robot.as_deref());
        let shift = ui.input(|i| i.modifiers.shift);
        if response.dragged_by(egui::PointerButton::Primary) && !shift {
            let d = response.drag_delta();
            self.camera.orbit(d.x, d.y);
        } else if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
            || (response.dragged_by(egui::PointerButton::Primary) && shift)
        {
            let d = response.drag_delta();
            self.camera.pan(d.x, d.y, rect.height());
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom(scroll);
            }
        }
        if response.double_clicked() {
            self.camera = OrbitCamera::default();
        }
        self.view
            .follow(&mut self.camera, &self.state.snapshot.world);
        let aspect = rect.width() / rect.height().max(1.0);
        match &self.renderer {
            Some(renderer) => {
                let frame = scene::build_frame(
                    self.state.robot.as_deref(),
                    &self.fixed,
                    self.state.shown_world(),
                    &self.camera,
                    aspect,
                    self.state.collision_shapes,
                    &self.view.overlays,
                );
                ui.painter().add(render3d::paint_callback(
                    rect,
                    renderer.clone(),
                    Arc::new(frame),
                ));
            }
            None => {
                ui.painter().rect_filled(rect, 0.0, Color32::from_gray(30));
                ui.painter().text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    self.renderer_error.as_deref().unwrap_or("no 3D renderer"),
                    egui::FontId::proportional(16.0),
                    Color32::LIGHT_RED,
                );
            }
        }
        // After the 3D paint callback, so that the buttons are drawn over the scene.
        self.view.toolbar(
            ui,
            rect,
            &mut self.camera,
            robot.as_deref(),
            self.state.snapshot.t,
        );
        let snap = &self.state.snapshot;
        let iso = if snap.verdicts.is_empty() {
            String::new()
        } else {
            format!("   ISO/TS 15066 {}", snap.iso_verdict)
        };
        let overlay = match self.state.replay.cursor {
            Some(c) => format!(
                "REPLAY at t = {c:.2} s (the run is at {:.3} s; \"Live\" returns to it)",
                snap.t
            ),
            None => format!(
                "t = {:.3} s   s = {:.3} s   fs = {:.2}   fn = {:.1} N   scaling {}{iso}",
                snap.t,
                snap.s,
                snap.fs,
                snap.normal_force,
                if snap.settings.scaling_enabled {
                    "ON"
                } else {
                    "OFF"
                }
            ),
        };
        ui.painter().text(
            rect.left_top() + egui::vec2(10.0, 8.0),
            egui::Align2::LEFT_TOP,
            overlay,
            egui::FontId::monospace(14.0),
            Color32::from_gray(235),
        );
        let world = self.state.shown_world();
        overlay::force_labels(ui.painter(), rect, &self.camera, world);
        let mut x = rect.left() + 10.0;
        for (text, colour) in overlay::colour_key(world) {
            let drawn = ui.painter().text(
                egui::pos2(x, rect.bottom() - 26.0),
                egui::Align2::LEFT_BOTTOM,
                text,
                egui::FontId::proportional(12.0),
                colour,
            );
            x = drawn.right() + 14.0;
        }
        ui.painter().text(
            rect.left_bottom() + egui::vec2(10.0, -8.0),
            egui::Align2::LEFT_BOTTOM,
            "drag: orbit   right-drag / shift-drag: pan   wheel: zoom   double-click: reset view   \
             space: play/pause   S: step   R: reset   Left/Right: replay step",
            egui::FontId::proportional(12.0),
            Color32::from_gray(170),
        );
    }

    fn status_bar(&self, ui: &mut egui::Ui) {
        let snap = &self.state.snapshot;
        ui.horizontal(|ui| {
            if snap.status == Status::Running {
                ui.label(format!(
                    "frame {:.1} ms ({:.0} fps, cpu {:.1} ms)",
                    self.stats.interval * 1e3,
                    if self.stats.interval > 0.0 {
                        1.0 / self.stats.interval
                    } else {
                        0.0
                    },
                    self.stats.cpu * 1e3
                ));
            } else {
                // Paused, the window only redraws on input: the interval means nothing.
                ui.label(format!("frame cpu {:.1} ms (idle)", self.stats.cpu * 1e3));
            }
            ui.separator();
            let target = match snap.speed {
                Speed::RealTime(f) => format!("target {f}×"),
                Speed::Max => "target max".into(),
            };
            if snap.status == Status::Running {
                ui.label(format!(
                    "real-time factor {:.2} ({target})",
                    snap.real_time_factor
                ));
            } else {
                match snap.last_run_factor {
                    Some(f) => ui.label(format!(
                        "real-time factor of the last run {f:.2} ({target})"
                    )),
                    None => ui.label(format!("real-time factor – ({target})")),
                };
            }
            ui.separator();
            ui.label(format!(
                "{} ticks · {}",
                snap.ticks,
                status_text(&snap.status)
            ));
            if !snap.model_warnings.is_empty() {
                ui.separator();
                ui.label(
                    RichText::new(format!("{} model warning(s)", snap.model_warnings.len()))
                        .color(Color32::from_rgb(230, 190, 90)),
                )
                .on_hover_text(snap.model_warnings.join("\n"));
            }
            if let Some(robot) = &self.state.robot {
                ui.separator();
                ui.label(format!(
                    "{} visuals, {} triangles",
                    robot.visuals.len(),
                    robot.triangles
                ));
            }
        });
    }

    /// The replay bar; a playing replay advances here, once per frame.
    fn timeline(&mut self, ui: &mut egui::Ui) {
        let st = &mut self.state;
        let speed = match st.snapshot.speed {
            Speed::RealTime(f) => f,
            Speed::Max => 1.0,
        };
        if st.replay.advance(&st.history, speed, Instant::now()) || st.replay.playing {
            ui.ctx().request_repaint();
        }
        let finished = st.snapshot.status == Status::Finished;
        let action = timeline::bar(ui, &mut st.replay, &st.history, st.snapshot.t, finished);
        if action.pause_loop && st.running() {
            st.pause();
        }
        if let Some(extra) = action.extend {
            st.extend(extra);
        }
    }

    /// Space: play / pause, S: one step, R: reset, ← →: the replay cursor by one recorded
    /// frame (unless a text field has the keyboard).
    fn shortcuts(&mut self, ctx: &egui::Context) {
        if ctx.memory(|m| m.focused().is_some()) {
            return;
        }
        if let Some(c) = self.state.replay.cursor {
            let (left, right) = ctx.input(|i| {
                (
                    i.key_pressed(egui::Key::ArrowLeft),
                    i.key_pressed(egui::Key::ArrowRight),
                )
            });
            let step = timeline::FRAME_SPACING;
            if left || right {
                self.state.seek(c + if right { step } else { -step });
            }
        }
        let (space, step, reset) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::S),
                i.key_pressed(egui::Key::R),
            )
        });
        if space {
            match self.state.snapshot.status {
                Status::Running => self.state.pause(),
                Status::Paused => self.state.play(),
                _ => {}
            }
        }
        if step {
            self.state.step();
        }
        if reset {
            self.state.reset();
        }
    }

    /// Screenshot mode: once the run reached `after` and the scopes caught up, capture.
    fn drive_shot(&mut self, ctx: &egui::Context) {
        let Some(job) = &mut self.shot else {
            return;
        };
        let snap = &self.state.snapshot;
        let reached = match &snap.status {
            Status::Paused | Status::Finished | Status::Failed(_) => {
                snap.t + 1e-9 >= job.after.min(snap.duration) || snap.status != Status::Paused
            }
            Status::Running => false,
        };
        if job.started.elapsed() > job.timeout {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            job.stage = ShotStage::Done;
            return;
        }
        match job.stage {
            ShotStage::Running => {
                if reached {
                    if let Some(t) = job.replay_at {
                        self.state.seek(t);
                    }
                    job.stage = ShotStage::Settling(0);
                }
            }
            ShotStage::Settling(n) => {
                // A few frames so the plots' auto bounds and the layout settle (more when
                // a scripted wheel turn's smoothed scroll has to play out).
                let frames = if job.scope_wheel.is_some() { 30 } else { 3 };
                if n >= frames {
                    let slot = job.image.clone();
                    ctx.request_screenshot(move |image| {
                        if let Ok(mut s) = slot.lock() {
                            *s = Some(image);
                        }
                    });
                    job.stage = ShotStage::Requested;
                } else {
                    job.stage = ShotStage::Settling(n + 1);
                }
            }
            ShotStage::Requested => {
                let image = job.image.lock().ok().and_then(|mut s| s.take());
                if let Some(image) = image {
                    let ppp = ctx.pixels_per_point();
                    let r = self.view_rect;
                    let size = [r.width(), r.height()];
                    let to_px = |p: [f32; 2]| [(r.min.x + p[0]) * ppp, (r.min.y + p[1]) * ppp];
                    let world = self.state.shown_world();
                    // The drawn rectangle's centre and four points halfway to its corners.
                    let plane_pixels = scene::plane_patch(world)
                        .map(|patch| {
                            [
                                (0.0, 0.0),
                                (0.5, 0.5),
                                (0.5, -0.5),
                                (-0.5, 0.5),
                                (-0.5, -0.5),
                            ]
                            .iter()
                            .filter_map(|&(a, b)| {
                                let p = patch.centre + patch.u * a + patch.v * b;
                                self.camera.project(p, size)
                            })
                            .map(to_px)
                            .collect()
                        })
                        .unwrap_or_default();
                    let mut robot_pixels = Vec::new();
                    let mut robot_colors = Vec::new();
                    if let Some(robot) = &self.state.robot {
                        let shapes = if self.state.collision_shapes {
                            &robot.collisions
                        } else {
                            &robot.visuals
                        };
                        for v in shapes {
                            if let Some(pose) = world.frame_poses.get(v.frame) {
                                let centre = (scene::pose_matrix(pose) * v.origin)
                                    .fixed_view::<3, 1>(0, 3)
                                    .into_owned();
                                if let Some(p) = self.camera.project(centre, size) {
                                    robot_pixels.push(to_px(p));
                                    robot_colors.push(v.color);
                                }
                            }
                        }
                    }
                    let project = |p: nalgebra::Vector3<f64>| {
                        self.camera.project(p.cast::<f32>(), size).map(to_px)
                    };
                    let obstacle_pixels = self
                        .state
                        .robot
                        .iter()
                        .flat_map(|r| r.obstacles.iter().zip(&world.obstacles))
                        .filter(|(o, _)| !o.plane)
                        .filter_map(|(_, pose)| project(pose.position))
                        .collect();
                    let contact_pixels = world
                        .contacts
                        .iter()
                        .filter_map(|c| project(c.point))
                        .collect();
                    let drawn = &self.scope_view.drawn;
                    let px4 = |r: &[f32; 4]| r.map(|v| v * ppp);
                    let ghost_pixels = (self.view.overlays.ghost)
                        .then_some(self.state.robot.as_deref())
                        .flatten()
                        .map_or_else(Vec::new, |r| overlays3d::ghost_centres(r, world))
                        .into_iter()
                        .filter_map(|p| self.camera.project(p, size).map(to_px))
                        .collect();
                    let capture = Capture {
                        ghost_pixels,
                        iso_verdict: self.state.snapshot.iso_verdict,
                        contact_link: self.state.snapshot.contact_link.clone(),
                        contact_link_estimate: self.state.snapshot.contact_link_estimate.clone(),
                        obstacle_pixels,
                        contact_pixels,
                        image,
                        view_rect: [r.min.x * ppp, r.min.y * ppp, r.max.x * ppp, r.max.y * ppp],
                        plane_pixels,
                        robot_pixels,
                        robot_colors,
                        scope_ticks: self.state.scopes.len(),
                        sim_time: self.state.snapshot.t,
                        frame_ms: self.stats.interval * 1e3,
                        frame_ms_median: self.frame_times.quantile_ms(0.5),
                        frame_ms_p95: self.frame_times.quantile_ms(0.95),
                        cpu_ms: self.stats.cpu * 1e3,
                        real_time_factor: self.state.snapshot.last_run_factor.unwrap_or(0.0),
                        failure: self.state.failed().map(str::to_owned),
                        replay_shown: self
                            .state
                            .replay
                            .cursor
                            .and_then(|c| self.state.history.at(c))
                            .map(|(t, _)| t),
                        recorded: self.state.history.span(),
                        shown_frame_origins: world
                            .frame_poses
                            .iter()
                            .map(|p| p.translation.into())
                            .collect(),
                        scope_plot_rects: drawn.plot_rects.iter().map(px4).collect(),
                        scope_legend_rects: drawn.legend_rects.iter().map(px4).collect(),
                        scope_x_ticks: drawn.x_ticks.clone(),
                        scope_y_ticks: drawn.y_ticks.clone(),
                        scope_flags: drawn.flags.clone(),
                        scope_x_ranges: drawn.x_ranges.clone(),
                        scope_held: self.scope_view.held,
                        scope_y_zoomed: self.scope_view.y_zoomed.clone(),
                    };
                    if let Ok(mut slot) = job.result.lock() {
                        *slot = Some(capture);
                    }
                    job.stage = ShotStage::Done;
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            ShotStage::Done => {}
        }
        ctx.request_repaint();
    }
}

impl eframe::App for GuiApp {
    /// Screenshot mode's scripted input: a wheel turn over the first scope once the run
    /// reached its time (for the window tests of the scopes' zoom).
    fn raw_input_hook(&mut self, _ctx: &egui::Context, raw_input: &mut egui::RawInput) {
        let Some(job) = &mut self.shot else { return };
        let Some((amount, shift)) = job.scope_wheel else {
            return;
        };
        let Some(r) = self.scope_view.drawn.plot_rects.first() else {
            return;
        };
        if let ShotStage::Settling(n @ 1..=3) = job.stage {
            let modifiers = if shift {
                egui::Modifiers::SHIFT
            } else {
                egui::Modifiers::NONE
            };
            raw_input
                .events
                .push(egui::Event::ModifiersChanged(modifiers));
            let centre = egui::pos2((r[0] + r[2]) / 2.0, (r[1] + r[3]) / 2.0);
            raw_input.events.push(egui::Event::PointerMoved(centre));
            if n == 2 {
                raw_input.events.push(egui::Event::MouseWheel {
                    unit: egui::MouseWheelUnit::Point,
                    delta: egui::vec2(0.0, amount),
                    phase: egui::TouchPhase::Move,
                    source: egui::MouseWheelSource::Wheel,
                    modifiers,
                });
            }
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.stats.update(frame.info().cpu_usage);
        self.frame_times.tick(self.state.running());
        if self.shot.is_some() || self.record.is_some() {
            self.state.sync_blocking();
        } else {
            self.state.sync();
        }
        let ctx = ui.ctx().clone();

        self.fit_window(&ctx);
        self.shortcuts(&ctx);
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("controls")
            .default_size(300.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        egui::Panel::bottom("scopes")
            .default_size(270.0)
            .min_size(200.0)
            .resizable(true)
            .show(ui, |ui| {
                let snap = &self.state.snapshot;
                let cx = scopes::Context {
                    joint_names: &snap.joint_names,
                    tau_low: snap.settings.tau_low,
                    tau_stop: snap.settings.tau_stop,
                    cursor: self.state.replay.cursor,
                };
                scopes::show(ui, &self.state.scopes, &mut self.scope_view, &cx);
            });
        egui::Panel::bottom("timeline").show(ui, |ui| self.timeline(ui));
        egui::CentralPanel::no_frame().show(ui, |ui| self.view3d(ui));

        self.drive_shot(&ctx);
        if let Some(job) = &mut self.record {
            let ppp = ctx.pixels_per_point();
            let r = self.view_rect;
            let px = [r.min.x * ppp, r.min.y * ppp, r.max.x * ppp, r.max.y * ppp];
            job.drive(&ctx, &self.state, px, &self.frame_times);
        }
        if self.state.running() {
            // About 60 frames a second: the next frame is due one period after this one
            // began (a desktop's vsync paces the same; Xvfb has none).
            let began = self.stats.last.unwrap_or_else(Instant::now);
            let due = began + Duration::from_micros(16_667);
            ctx.request_repaint_after(due.saturating_duration_since(Instant::now()));
        }
    }

    fn on_exit(&mut self, gl: Option<&eframe::glow::Context>) {
        if let (Some(gl), Some(r)) = (gl, &self.renderer) {
            if let Ok(mut r) = r.lock() {
                r.destroy(gl);
            }
        }
    }
}

/// What the Object sliders move, and the sliders: the seed's plane along its normal, or
/// a chosen `[[obstacles]]` entry along the world axes.
fn object_controls(ui: &mut egui::Ui, st: &mut AppState, snap: &Snapshot) {
    let wall = snap.world.wall;
    if !snap.obstacle_names.is_empty() {
        let label = |m: Option<usize>| match m {
            None => "plane".to_owned(),
            Some(i) => snap.obstacle_names.get(i).cloned().unwrap_or_default(),
        };
        ui.horizontal(|ui| {
            ui.label("move");
            egui::ComboBox::from_id_salt("moving")
                .selected_text(label(st.moving))
                .show_ui(ui, |ui| {
                    let choices = wall
                        .then_some(None)
                        .into_iter()
                        .chain((0..snap.obstacle_names.len()).map(Some));
                    for m in choices {
                        if ui.selectable_label(st.moving == m, label(m)).clicked() {
                            st.choose_moving(m);
                        }
                    }
                });
        });
    }
    match st.moving {
        Some(index) => {
            let mut offset = st.obstacle_offset;
            let mut changed = false;
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                changed |= ui
                    .add(
                        egui::Slider::new(&mut offset[k], OBSTACLE_OFFSET_RANGE)
                            .text(format!("{axis} (m)"))
                            .fixed_decimals(3)
                            .clamping(egui::SliderClamping::Never),
                    )
                    .on_hover_text("moves the obstacle along the world axis from its pose at t = 0")
                    .changed();
            }
            if changed {
                st.set_obstacle_offset(offset);
            }
            ui.label(
                RichText::new(format!(
                    "range {:.2} … {:.2} m on each axis",
                    OBSTACLE_OFFSET_RANGE.start(),
                    OBSTACLE_OFFSET_RANGE.end()
                ))
                .weak(),
            );
            if let Some(p) = snap.world.obstacles.get(index) {
                ui.label(format!(
                    "at [{:.3}, {:.3}, {:.3}] m",
                    p.position.x, p.position.y, p.position.z
                ));
            }
            let held = snap
                .obstacle_offsets
                .get(index)
                .copied()
                .flatten()
                .is_some();
            ui.horizontal(|ui| {
                ui.label(if held {
                    "held by the sliders"
                } else {
                    "moved by the scenario"
                });
                if held && ui.button("Back to the scenario").clicked() {
                    st.clear_obstacle_offset();
                }
            });
        }
        None if wall => {
            let mut offset = st.plane_offset;
            let slider = egui::Slider::new(&mut offset, PLANE_OFFSET_RANGE)
                .text("plane (m)")
                .fixed_decimals(3)
                .clamping(egui::SliderClamping::Never);
            if ui
                .add(slider)
                .on_hover_text("moves the plane along its normal; + is towards the robot")
                .changed()
            {
                st.set_plane_offset(offset);
            }
            ui.label(
                RichText::new(format!(
                    "range {:.2} … {:.2} m along the normal",
                    PLANE_OFFSET_RANGE.start(),
                    PLANE_OFFSET_RANGE.end()
                ))
                .weak(),
            );
            let p = snap.world.plane_point;
            ui.label(format!(
                "plane point [{:.3}, {:.3}, {:.3}] m",
                p.x, p.y, p.z
            ));
            if snap.scripted_plane {
                let scripted = snap.settings.plane_offset.is_none();
                ui.horizontal(|ui| {
                    ui.label(if scripted {
                        "moved by the scenario's keyframes"
                    } else {
                        "held by the slider"
                    });
                    if !scripted && ui.button("Follow keyframes").clicked() {
                        st.clear_plane_offset();
                    }
                });
            }
        }
        None => {
            ui.label(RichText::new("no object in this scenario").weak());
        }
    }
    ui.checkbox(&mut st.collision_shapes, "show collision shapes")
        .on_hover_text("draw the links' collision shapes (what touches) instead of their visuals");
}

/// The link in contact and the one the estimator isolates, and the ISO/TS 15066 verdict
/// of every obstacle so far (peak against the transient limit, largest 0.5 s mean
/// against the quasi-static one).
fn contact_status(ui: &mut egui::Ui, snap: &Snapshot) {
    let none = || "none".to_owned();
    ui.label(format!(
        "contact link: {}   estimated: {}",
        snap.contact_link.clone().unwrap_or_else(none),
        snap.contact_link_estimate.clone().unwrap_or_else(none)
    ));
    if snap.verdicts.is_empty() {
        return;
    }
    let colour = |v: &str| match v {
        "fail" => Color32::from_rgb(255, 110, 100),
        "pass" => Color32::from_rgb(120, 220, 130),
        _ => Color32::from_gray(200),
    };
    ui.colored_label(
        colour(snap.iso_verdict),
        format!("ISO/TS 15066 so far: {}", snap.iso_verdict),
    );
    egui::Grid::new("verdicts").num_columns(4).show(ui, |ui| {
        for v in &snap.verdicts {
            let limit = |l: Option<f64>| l.map_or("–".to_owned(), |l| format!("{l:.0}"));
            ui.label(format!("{} ({})", v.name, v.region));
            ui.label(format!(
                "peak {:.0}/{} N",
                v.peak_force,
                limit(v.transient_limit)
            ));
            ui.label(format!(
                "0.5 s {:.0}/{} N",
                v.max_mean_force_0_5s,
                limit(v.quasi_static_limit)
            ));
            ui.colored_label(colour(v.verdict), v.verdict);
            ui.end_row();
        }
    });
}

fn status_text(status: &Status) -> String {
    match status {
        Status::Paused => "paused".into(),
        Status::Running => "running".into(),
        Status::Finished => "finished".into(),
        Status::Failed(_) => "stopped on an error".into(),
    }
}

/// A single-line numeric field; true when the user pressed Enter in it.
fn number_field(ui: &mut egui::Ui, text: &mut String) -> bool {
    let response = ui.add(egui::TextEdit::singleline(text).desired_width(90.0));
    entered(ui, &response)
}

fn entered(ui: &egui::Ui, response: &egui::Response) -> bool {
    response.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter))
}

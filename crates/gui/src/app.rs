//! The window: lays out the panels (controls in [`crate::panel`], the timeline, the scopes)
//! around the 3D view, handles keys and the camera, and paces the frames; the screenshot
//! mode is in [`crate::shot`].

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use eframe::egui::{self, Color32, RichText};

use crate::camera::OrbitCamera;
use crate::frame_times::FrameTimes;
use crate::panel::{self, status_text};
use crate::record_video::RecordJob;
use crate::render3d::{self, Renderer3d};
use crate::scene::{self, FixedMeshes};
use crate::scopes::{self, ScopeView};
use crate::shot::{ShotJob, ShotStage};
use crate::sim_thread::{Speed, Status};
use crate::state::AppState;
use crate::view_controls::ViewControls;
use crate::{overlay, timeline};

/// Smoothed frame timing for the status bar.
#[derive(Default)]
pub(crate) struct FrameStats {
    pub(crate) last: Option<Instant>,
    pub(crate) interval: f32,
    pub(crate) cpu: f32,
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
    pub(crate) camera: OrbitCamera,
    pub(crate) renderer: Option<Arc<Mutex<Renderer3d>>>,
    pub(crate) renderer_error: Option<String>,
    pub(crate) fixed: FixedMeshes,
    pub(crate) scope_view: ScopeView,
    pub(crate) stats: FrameStats,
    pub(crate) shot: Option<ShotJob>,
    /// 3D view rectangle of the last frame (points).
    pub(crate) view_rect: egui::Rect,
    /// The left panel's last frame: its content's size and the visible area's (points),
    /// [content w, content h, visible w, visible h], the visible area's right edge and the
    /// panel's.
    pub(crate) panel_fit: [f32; 6],
    /// Size the window to the screen at the first frame that knows the screen's size.
    pub fit_to_screen: bool,
    pub view: ViewControls,
    pub frame_times: FrameTimes,
    /// `--record`: the loop is driven frame by frame into a PNG sequence.
    pub record: Option<RecordJob>,
    /// A Ctrl+drag holds a link: the drag plane's point and unit normal (m, world), the
    /// plane through the grabbed point facing the camera at the grab.
    pub(crate) drag_plane: Option<(nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)>,
    /// Screenshot mode's scripted Ctrl+drag: where it pressed (points).
    pub(crate) push_press: Option<egui::Pos2>,
    /// The force labels of the last frame (points), for the window tests.
    pub(crate) force_label_rects: Vec<egui::Rect>,
    /// The scopes' panel of the last frame (points: min x, min y, max x, max y).
    pub(crate) scopes_rect: [f32; 4],
}

impl GuiApp {
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        state: AppState,
        shot: Option<ShotJob>,
        initial_speed: Speed,
    ) -> Self {
        if let Some(gl) = cc.gl.as_ref() {
            // A software rasteriser (Mesa's llvmpipe, as under Xvfb) pays for every pixel:
            // egui's feathered edges double the triangles of each shape and line, for a
            // softness a CPU-drawn frame cannot afford (22 against 25 ms a frame measured at
            // 1280x800, docs/guide/gui-3d-view.md). Text is unaffected.
            if software_gl(gl) {
                cc.egui_ctx
                    .tessellation_options_mut(|o| o.feathering = false);
            }
        }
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
            panel_fit: [0.0; 6],
            fit_to_screen: false,
            view: ViewControls::default(),
            frame_times: FrameTimes::default(),
            record: None,
            drag_plane: None,
            push_press: None,
            force_label_rects: Vec::new(),
            scopes_rect: [0.0; 4],
        }
    }

    /// What the scope slots show (at most [`scopes::MAX_SLOTS`]; none: the default).
    pub fn set_scope_kinds(&mut self, kinds: Vec<scopes::ScopeKind>) {
        if !kinds.is_empty() {
            self.scope_view.slots = kinds.into_iter().take(scopes::MAX_SLOTS).collect();
        }
    }

    /// Ctrl+drag on a link pushes it (issue 23, New): at the press, the link point under
    /// the pointer is grabbed; while the button is held the spring's target follows the
    /// pointer on the plane through that point facing the camera; the release lets go.
    /// Returns whether a push holds the drag (the camera then does not move).
    fn mouse_push(
        &mut self,
        ui: &egui::Ui,
        rect: egui::Rect,
        response: &egui::Response,
        ctrl: bool,
    ) -> bool {
        let size = [rect.width(), rect.height()];
        let ray_at = |p: egui::Pos2, camera: &OrbitCamera| {
            crate::grab::ray(camera, [p.x - rect.min.x, p.y - rect.min.y], size)
        };
        if self.drag_plane.is_none()
            && ctrl
            && response.drag_started_by(egui::PointerButton::Primary)
            && self.state.replay.cursor.is_none()
        {
            let origin = ui.input(|i| i.pointer.press_origin());
            let hit = origin
                .and_then(|p| ray_at(p, &self.camera))
                .zip(self.state.robot.clone())
                .and_then(|(ray, robot)| {
                    let world = &self.state.snapshot.world;
                    crate::grab::pick(&robot, world, self.state.collision_shapes, &ray)
                });
            if let Some(hit) = hit {
                self.state.grab(&hit.link, hit.local, hit.world);
                let normal = crate::grab::view_direction(&self.camera);
                self.drag_plane = Some((hit.world, normal));
            }
        }
        let Some((point, normal)) = self.drag_plane else {
            return false;
        };
        if response.dragged_by(egui::PointerButton::Primary) {
            let pointer = response.interact_pointer_pos();
            if let Some(target) = pointer
                .and_then(|p| ray_at(p, &self.camera))
                .and_then(|ray| crate::grab::drag_target(&ray, &point, &normal))
            {
                self.state.move_grab(target);
            }
        } else {
            self.state.release();
            self.drag_plane = None;
        }
        true
    }

    /// Screenshot mode's scripted Ctrl+drag ([`crate::shot::ScriptedPush`]): the press at
    /// the centre of the link's first drawn shape, the drag over the next frames, then the
    /// pointer held there with Ctrl and the button down until the capture.
    fn scripted_push(&mut self, raw_input: &mut egui::RawInput) {
        let Some(job) = &self.shot else { return };
        let Some(push) = &job.push else { return };
        let n = match job.stage {
            ShotStage::Pushing(n) => n,
            ShotStage::PushRunning | ShotStage::Settling(_) | ShotStage::Requested => {
                crate::shot::PUSH_DRAG_FRAMES
            }
            _ => return,
        };
        let from = match &mut self.push_press {
            Some(p) => *p,
            None => {
                let Some(robot) = self.state.robot.as_deref() else {
                    return;
                };
                let world = &self.state.snapshot.world;
                let r = self.view_rect;
                let centre = robot
                    .visuals
                    .iter()
                    .find(|v| robot.frame_names.get(v.frame) == Some(&push.link))
                    .and_then(|v| {
                        let pose = world.frame_poses.get(v.frame)?;
                        let m = scene::pose_matrix(pose) * v.origin;
                        let c = m.fixed_view::<3, 1>(0, 3).into_owned();
                        self.camera.project(c, [r.width(), r.height()])
                    });
                let Some(c) = centre else { return };
                let p = r.min + egui::vec2(c[0], c[1]);
                self.push_press = Some(p);
                p
            }
        };
        let ctrl = egui::Modifiers {
            ctrl: true,
            command: true,
            ..Default::default()
        };
        let k = n.min(crate::shot::PUSH_DRAG_FRAMES) as f32 / crate::shot::PUSH_DRAG_FRAMES as f32;
        let at = from + egui::vec2(push.drag[0], push.drag[1]) * k;
        raw_input.events.push(egui::Event::ModifiersChanged(ctrl));
        raw_input.events.push(egui::Event::PointerMoved(at));
        if n == 0 {
            raw_input.events.push(egui::Event::PointerButton {
                pos: from,
                button: egui::PointerButton::Primary,
                pressed: true,
                modifiers: ctrl,
            });
        }
    }

    /// Screenshot mode's scripted cursor clicks on the first scope: at each asked time
    /// (s) the pointer moves there, presses, and releases a frame later; the second with
    /// Shift held (cursor B).
    fn scripted_clicks(&mut self, raw_input: &mut egui::RawInput) {
        let Some(job) = &self.shot else { return };
        let ShotStage::Settling(n) = job.stage else {
            return;
        };
        let drawn = &self.scope_view.drawn;
        let (Some(r), Some(x)) = (drawn.plot_rects.first(), drawn.x_ranges.first()) else {
            return;
        };
        let Some(n) = n.checked_sub(crate::shot::CLICK_FIRST_FRAME) else {
            return;
        };
        let (k, phase) = (
            (n / crate::shot::CLICK_FRAMES) as usize,
            n % crate::shot::CLICK_FRAMES,
        );
        let Some(&t) = job.cursor_clicks.get(k) else {
            return;
        };
        let at = egui::pos2(
            r[0] + ((t - x[0]) / (x[1] - x[0])) as f32 * (r[2] - r[0]),
            0.5 * (r[1] + r[3]),
        );
        let modifiers = push_shift(raw_input, k == 1);
        raw_input.events.push(egui::Event::PointerMoved(at));
        if phase < 2 {
            raw_input.events.push(egui::Event::PointerButton {
                pos: at,
                button: egui::PointerButton::Primary,
                pressed: phase == 0,
                modifiers,
            });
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
        let (shift, ctrl) = ui.input(|i| (i.modifiers.shift, i.modifiers.command));
        if self.mouse_push(ui, rect, response, ctrl) {
            // The drag pushes the arm: the camera stays.
        } else if response.dragged_by(egui::PointerButton::Primary) && !shift {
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
            self.view.reset_view(&mut self.camera);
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
        // After the 3D paint callback, so that the buttons are drawn over the scene. A
        // `--record` run draws no buttons and no hint line: its frames are the scene, the
        // top line and the colour key (issue 23, defect 7); the live "rec" keeps its
        // buttons (its stop button is there) and leaves out the hint.
        let batch = self.record.is_some();
        if !batch {
            self.view.toolbar(
                ui,
                rect,
                &mut self.camera,
                robot.as_deref(),
                self.state.snapshot.t,
            );
        }
        let snap = &self.state.snapshot;
        let iso = if snap.verdicts.is_empty() {
            String::new()
        } else {
            format!("   ISO/TS 15066 {}", crate::panel::iso_text(snap))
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
        let room = rect.width() - 20.0;
        let top = fitted_line(
            ui.painter(),
            overlay,
            egui::FontId::monospace(14.0),
            Color32::from_gray(235),
            room,
        );
        ui.painter()
            .galley(rect.left_top() + egui::vec2(10.0, 8.0), top, Color32::WHITE);
        let world = self.state.shown_world();
        overlay::push_arrow(ui.painter(), rect, &self.camera, world);
        self.force_label_rects = overlay::force_labels(ui.painter(), rect, &self.camera, world);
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
        if batch || self.view.recording() {
            return;
        }
        let hint = fitted_line(
            ui.painter(),
            "drag: orbit   right-drag / shift-drag: pan   Ctrl+drag: push a link   wheel: zoom   \
             double-click: reset view   space: play/pause   S: step   R: reset   \
             Left/Right: replay step"
                .into(),
            egui::FontId::proportional(12.0),
            Color32::from_gray(170),
            room,
        );
        let at = rect.left_bottom() + egui::vec2(10.0, -8.0 - hint.size().y);
        ui.painter().galley(at, hint, Color32::WHITE);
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
                    RichText::new(format!("{} warning(s)", snap.model_warnings.len()))
                        .color(Color32::from_rgb(230, 190, 90)),
                )
                .on_hover_text(snap.model_warnings.join("\n"));
            }
            if let Some(robot) = &self.state.robot {
                ui.separator();
                let drawn = if self.view.overlays.full_meshes {
                    robot.full_triangles
                } else {
                    robot.triangles
                };
                let label = if robot.full_triangles > robot.triangles {
                    format!(
                        "{} visuals, {drawn} of {} triangles",
                        robot.visuals.len(),
                        robot.full_triangles
                    )
                } else {
                    format!("{} visuals, {drawn} triangles", robot.visuals.len())
                };
                ui.label(label).on_hover_text(format!(
                    "triangles drawn, of the meshes' own; the meshes are simplified to \
                     within {} mm unless 'full meshes' is on",
                    crate::surface::DRAW_MAX_DEVIATION_M * 1e3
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
}

/// `text` on one line no wider than `room` (points): the font shrinks to fit, not below
/// 9 pt (at 1024 x 640 the view's top line and its hint line are wider than the view).
fn fitted_line(
    painter: &egui::Painter,
    text: String,
    font: egui::FontId,
    colour: Color32,
    room: f32,
) -> std::sync::Arc<egui::Galley> {
    let room = room.max(1.0);
    let galley = painter.layout_no_wrap(text.clone(), font.clone(), colour);
    let width = galley.size().x;
    if width <= room {
        return galley;
    }
    let size = (font.size * room / width).max(9.0);
    painter.layout_no_wrap(text, egui::FontId::new(size, font.family), colour)
}

impl eframe::App for GuiApp {
    /// The panels' colour: they are drawn without a fill (see `ui`), over this.
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    /// Screenshot mode's scripted input: a wheel turn over the first scope once the run
    /// reached its time (for the window tests of the scopes' zoom).
    fn raw_input_hook(&mut self, _ctx: &egui::Context, raw_input: &mut egui::RawInput) {
        self.scripted_push(raw_input);
        self.scripted_clicks(raw_input);
        let Some(job) = &mut self.shot else { return };
        let Some((amount, shift)) = job.scope_wheel else {
            return;
        };
        let Some(r) = self.scope_view.drawn.plot_rects.first() else {
            return;
        };
        if let ShotStage::Settling(n @ 1..=3) = job.stage {
            let modifiers = push_shift(raw_input, shift);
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
        // The panels leave their background to the clear colour (see `clear_color`): on a
        // software GL each filled panel is some 200 000 pixels through egui's textured
        // fragment shader every frame.
        let panel = egui::Frame::side_top_panel(&ctx.global_style()).fill(Color32::TRANSPARENT);
        egui::Panel::bottom("status")
            .frame(panel)
            .show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("controls")
            .frame(panel)
            .default_size(300.0)
            .resizable(true)
            .show(ui, |ui| {
                // A solid bar, shown whenever the panel holds more than fits: egui's
                // floating one appeared only on hover, so rows cut off at the bottom gave
                // no sign of it (issue 23, defect 4).
                ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
                let panel_right = ui.max_rect().max.x;
                let out = egui::ScrollArea::vertical()
                    .scroll_bar_visibility(
                        egui::scroll_area::ScrollBarVisibility::VisibleWhenNeeded,
                    )
                    .show(ui, |ui| {
                        panel::controls(ui, &mut self.state, &mut self.scope_view)
                    });
                let r = out.inner_rect;
                self.panel_fit = [
                    out.content_size.x,
                    out.content_size.y,
                    r.width(),
                    r.height(),
                    r.max.x,
                    panel_right,
                ];
            });
        egui::Panel::bottom("scopes")
            .frame(panel)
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
                    force_limits: scopes::force_limits(&snap.verdicts),
                    regions: &snap.approach_names,
                    overlay: self.state.overlay.as_ref(),
                };
                let r = ui.max_rect();
                self.scopes_rect = [r.min.x, r.min.y, r.max.x, r.max.y];
                scopes::show(ui, &self.state.scopes, &mut self.scope_view, &cx);
            });
        egui::Panel::bottom("timeline")
            .frame(panel)
            .show(ui, |ui| self.timeline(ui));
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

/// The GL renders on the CPU (Mesa's llvmpipe or softpipe, or a software fallback).
fn software_gl(gl: &eframe::glow::Context) -> bool {
    use eframe::glow::HasContext as _;
    // SAFETY: a string query on the context eframe made current for the app's creation.
    let renderer = unsafe { gl.get_parameter_string(eframe::glow::RENDERER) }.to_lowercase();
    ["llvmpipe", "softpipe", "software"]
        .iter()
        .any(|s| renderer.contains(s))
}

/// A scripted input's modifier state: Shift held or not (the window tests' clicks); the
/// state, for the button events that follow.
fn push_shift(raw_input: &mut egui::RawInput, shift: bool) -> egui::Modifiers {
    let modifiers = if shift {
        egui::Modifiers::SHIFT
    } else {
        egui::Modifiers::NONE
    };
    raw_input
        .events
        .push(egui::Event::ModifiersChanged(modifiers));
    modifiers
}

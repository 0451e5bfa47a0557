//! Screenshot mode: run to a time, let the layout settle, capture the window and report
//! where the scene's objects landed on it (the window tests read that).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use eframe::egui;

use crate::app::GuiApp;
use crate::sim_thread::{Speed, Status};
use crate::{overlays3d, scene};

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
    /// The verdict as the window said it ("no contact yet" before any contact).
    pub iso_shown: String,
    pub contact_link: Option<String>,
    pub contact_link_estimate: Option<String>,
    /// Ticks the scopes held when the frame was taken.
    pub scope_ticks: usize,
    /// The instant the window showed (its time label, s) and the values it showed then:
    /// the time stamp s (s) and the contact force fn (N).
    pub sim_time: f64,
    pub shown_s: f64,
    pub shown_normal_force: f64,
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
    /// Each scope's value range, envelope column width (s) and drawn points of the
    /// series that are not per joint (see [`crate::scopes::Drawn`]).
    pub scope_y_ranges: Vec<[f64; 2]>,
    pub scope_column_widths: Vec<f64>,
    pub scope_traces: Vec<Vec<(String, Vec<[f64; 2]>)>>,
    pub scope_fs_ticks: Vec<Vec<String>>,
    /// The left panel in pixels: its content's width and height, the visible area's width
    /// and height, the visible area's right edge and the panel's.
    pub panel_fit: [f32; 6],
    /// The mouse push held in the shown world, the grabbed point's pixel, the time
    /// stamp's rate fs shown, and the notices the window showed (errors and infos).
    pub push: Option<crate::obstacles::PushArrow>,
    pub push_pixel: Option<[f32; 2]>,
    pub shown_fs: f64,
    pub notices: Vec<String>,
    /// The force labels' boxes in pixels (min x, min y, max x, max y).
    pub force_label_rects: Vec<[f32; 4]>,
    /// The limit lines drawn on each scope (label, value).
    pub scope_limits: Vec<Vec<(String, f64)>>,
    /// The overlaid run's points drawn on each scope (see [`crate::scopes::Drawn`]).
    pub scope_overlay_traces: Vec<Vec<(String, Vec<[f64; 2]>)>>,
    /// The cursors (s) and each scope's readout of them and of its peaks.
    pub scope_cursors: [Option<f64>; 2],
    pub scope_readouts: Vec<crate::scopes::CursorReadout>,
    /// The readout under the scopes in pixels, its lines, and whether one was cut.
    pub readout_rect: [f32; 4],
    pub readout_lines: Vec<String>,
    pub readout_elided: bool,
    /// The scopes' panel and the window in pixels, and the 3D view's "rec" button.
    pub scopes_panel_rect: [f32; 4],
    pub window_rect: [f32; 4],
    pub rec_rect: Option<[f32; 4]>,
}

pub(crate) enum ShotStage {
    Running,
    /// The scripted Ctrl+drag: frame n of the press and the drag, then the run on to
    /// `after + hold` with the button held.
    Pushing(u32),
    PushRunning,
    Settling(u32),
    Requested,
    Done,
}

/// Screenshot mode: run to `after`, draw, capture, close.
pub struct ShotJob {
    pub(crate) after: f64,
    pub(crate) speed: Speed,
    pub(crate) stage: ShotStage,
    pub(crate) image: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    pub result: Arc<Mutex<Option<Capture>>>,
    pub(crate) started: Instant,
    pub(crate) timeout: Duration,
    /// Once at `after`, replay the record at this instant (s) for the capture.
    pub replay_at: Option<f64>,
    /// A wheel turn to send over the first scope before the capture (points, Shift).
    pub(crate) scope_wheel: Option<(f32, bool)>,
    /// A Ctrl+drag to script once at `after` (see [`ScriptedPush`]).
    pub push: Option<ScriptedPush>,
    /// Clicks on the first scope before the capture, at these times (s): the first a
    /// plain click (cursor A), the second a Shift+click (cursor B).
    pub cursor_clicks: Vec<f64>,
}

/// Screenshot mode, for the window tests of the mouse push: at `after`, press with Ctrl at
/// the centre of `link`'s first drawn shape, drag by `drag` (points) over six frames, then
/// run `hold` more seconds with the button held, and capture while it still pushes.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptedPush {
    pub link: String,
    pub drag: [f32; 2],
    pub hold: f64,
}

/// The settling frame of the first scripted cursor click's press, and the frames each
/// click takes (press, release, one more).
pub(crate) const CLICK_FIRST_FRAME: u32 = 2;
pub(crate) const CLICK_FRAMES: u32 = 3;

/// Frames of the scripted drag after the press.
pub(crate) const PUSH_DRAG_FRAMES: u32 = 6;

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
            push: None,
            cursor_clicks: Vec::new(),
        }
    }

    pub fn with_scope_wheel(mut self, wheel: Option<(f32, bool)>) -> Self {
        self.scope_wheel = wheel;
        self
    }
}

impl GuiApp {
    /// Screenshot mode: once the run reached `after` and the scopes caught up, capture.
    pub(crate) fn drive_shot(&mut self, ctx: &egui::Context) {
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
                    job.stage = match job.push {
                        Some(_) => ShotStage::Pushing(0),
                        None => ShotStage::Settling(0),
                    };
                }
            }
            ShotStage::Pushing(n) => {
                // The hook sent frame n's events before this frame ran.
                if n > PUSH_DRAG_FRAMES {
                    let hold = job.push.as_ref().map_or(0.0, |p| p.hold);
                    self.state.run_until(job.after + hold);
                    job.stage = ShotStage::PushRunning;
                } else {
                    job.stage = ShotStage::Pushing(n + 1);
                }
            }
            ShotStage::PushRunning => {
                let hold = job.push.as_ref().map_or(0.0, |p| p.hold);
                let done = snap.status != Status::Running
                    && (snap.t + 1e-9 >= (job.after + hold).min(snap.duration)
                        || snap.status != Status::Paused);
                if done {
                    job.stage = ShotStage::Settling(0);
                }
            }
            ShotStage::Settling(n) => {
                // A few frames so the plots' auto bounds and the layout settle (more when
                // a scripted wheel turn's smoothed scroll has to play out).
                let frames = if job.scope_wheel.is_some() {
                    30
                } else if !job.cursor_clicks.is_empty() {
                    // Press and release of each click on frames of their own, then two
                    // more for the readout to show them.
                    CLICK_FIRST_FRAME + CLICK_FRAMES * job.cursor_clicks.len() as u32 + 2
                } else {
                    3
                };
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
                        iso_shown: crate::panel::iso_text(&self.state.snapshot),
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
                        shown_s: self.state.snapshot.s,
                        shown_normal_force: self.state.snapshot.normal_force,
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
                        scope_y_ranges: drawn.y_ranges.clone(),
                        scope_column_widths: drawn.column_widths.clone(),
                        scope_traces: drawn.traces.clone(),
                        scope_fs_ticks: drawn.fs_ticks.clone(),
                        scope_limits: drawn.limits.clone(),
                        scope_overlay_traces: drawn.overlay_traces.clone(),
                        scope_cursors: self.scope_view.cursors,
                        scope_readouts: drawn.readouts.clone(),
                        readout_rect: px4(&drawn.readout_rect),
                        readout_lines: drawn.readout_lines.clone(),
                        readout_elided: drawn.readout_elided,
                        scopes_panel_rect: px4(&self.scopes_rect),
                        window_rect: {
                            let s = ctx.content_rect();
                            [s.min.x, s.min.y, s.max.x, s.max.y].map(|v| v * ppp)
                        },
                        rec_rect: self
                            .view
                            .rec_rect
                            .map(|r| [r.min.x, r.min.y, r.max.x, r.max.y].map(|v| v * ppp)),
                        panel_fit: self.panel_fit.map(|v| v * ppp),
                        push: world.push,
                        push_pixel: world.push.and_then(|p| project(p.point)),
                        shown_fs: self.state.snapshot.fs,
                        force_label_rects: self
                            .force_label_rects
                            .iter()
                            .map(|r| [r.min.x, r.min.y, r.max.x, r.max.y].map(|v| v * ppp))
                            .collect(),
                        notices: self
                            .state
                            .notices
                            .iter()
                            .map(|n| format!("{n:?}"))
                            .collect(),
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

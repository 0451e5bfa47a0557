//! The 3D view's own controls, drawn over its top edge: camera presets (keys 1 to 4),
//! "follow" a frame (key F), and the overlay toggles (ghost of the desired pose, frame
//! triads, joint axes). Orbit, pan and zoom keep working: a preset only turns the eye,
//! and while following, a pan moves the camera's offset from the followed frame.

use eframe::egui;
use nalgebra::Vector3;

use std::path::Path;
use std::sync::{Arc, Mutex};

use crate::camera::{OrbitCamera, Preset};
use crate::overlays3d::Overlays;
use crate::record_video::{Recorder, DEFAULT_FPS};
use crate::scene::{RobotScene, WorldView};

#[derive(Default)]
pub struct ViewControls {
    /// Applied at the first frame (`--camera`).
    pub initial_preset: Option<Preset>,
    /// The live recording, if one runs, and the outcome line of the last one.
    recorder: Option<Recorder>,
    record_message: Arc<Mutex<String>>,
    pub overlays: Overlays,
    /// The frame whose origin the camera's target tracks, if following.
    pub follow: Option<usize>,
    /// Target minus the followed frame's origin (m, world): what a pan changed.
    follow_offset: Vector3<f32>,
    /// The target this module last set, to tell a user's pan from the follow.
    last_target: Option<Vector3<f32>>,
    /// The "rec" button of the last frame (points), for the window tests.
    pub rec_rect: Option<egui::Rect>,
}

impl ViewControls {
    /// One row of buttons at the top of `rect` (below the overlay's status line).
    pub fn toolbar(
        &mut self,
        ui: &mut egui::Ui,
        rect: egui::Rect,
        camera: &mut OrbitCamera,
        robot: Option<&RobotScene>,
        t: f64,
    ) {
        if let Some(p) = self.initial_preset.take() {
            camera.apply(p);
        }
        // Room for two rows: at 1024×640 the buttons are wider than the view and wrap
        // (in one row "rec" was cut at the right edge, issue 23, defect 5).
        let row = egui::Rect::from_min_size(
            rect.left_top() + egui::vec2(8.0, 28.0),
            egui::vec2(rect.width() - 16.0, 52.0),
        );
        ui.scope_builder(
            egui::UiBuilder::new()
                .max_rect(row)
                .layout(egui::Layout::left_to_right(egui::Align::Center).with_main_wrap(true)),
            |ui| {
                ui.label("view");
                for (i, p) in Preset::ALL.iter().enumerate() {
                    if ui
                        .small_button(p.label())
                        .on_hover_text(format!("key {}", i + 1))
                        .clicked()
                    {
                        camera.apply(*p);
                    }
                }
                ui.separator();
                let mut following = self.follow.is_some();
                if ui
                    .toggle_value(&mut following, "follow")
                    .on_hover_text("the camera's target tracks the chosen frame (key F)")
                    .changed()
                {
                    self.set_follow(following, robot);
                }
                if let (Some(robot), Some(current)) = (robot, self.follow) {
                    let name = robot.frame_names.get(current).map_or("?", String::as_str);
                    egui::ComboBox::from_id_salt("follow_frame")
                        .selected_text(name)
                        .width(130.0)
                        .show_ui(ui, |ui| {
                            for &(f, _) in &robot.joint_axes {
                                let label = robot.frame_names.get(f).map_or("?", String::as_str);
                                if ui.selectable_label(current == f, label).clicked() {
                                    self.follow = Some(f);
                                    self.drop_pan();
                                }
                            }
                        });
                }
                ui.separator();
                ui.toggle_value(&mut self.overlays.ghost, "ghost q_d")
                    .on_hover_text(
                        "translucent cyan: the robot at the controller's desired joint \
                         positions now (shapes within 4 mm of the robot are left out)",
                    );
                ui.toggle_value(&mut self.overlays.triads, "frames")
                    .on_hover_text("x red, y green, z blue at every frame (8 cm)");
                ui.toggle_value(&mut self.overlays.joint_axes, "joint axes")
                    .on_hover_text("a pale yellow line along each moving joint's axis");
                ui.toggle_value(&mut self.overlays.full_meshes, "full meshes")
                    .on_hover_text(format!(
                        "draw the meshes as the files have them; by default they are \
                         simplified to within {} mm (faster on a software GL)",
                        crate::surface::DRAW_MAX_DEVIATION_M * 1e3
                    ));
                ui.separator();
                self.record_controls(ui, t);
            },
        );
        if let Some(rec) = &mut self.recorder {
            let ppp = ui.ctx().pixels_per_point();
            let px = [
                rect.min.x * ppp,
                rect.min.y * ppp,
                rect.max.x * ppp,
                rect.max.y * ppp,
            ];
            rec.frame(ui.ctx(), t, px);
        }
    }

    /// The "rec" button's recording is on: the view's hint line is left out of the frames.
    pub fn recording(&self) -> bool {
        self.recorder.is_some()
    }

    /// The record button: a PNG per 1/30 s of simulated time into a new folder
    /// safetrack-out/video(-N), then an MP4 when ffmpeg is on PATH.
    fn record_controls(&mut self, ui: &mut egui::Ui, t: f64) {
        match &self.recorder {
            None => {
                let button = ui.button("rec");
                self.rec_rect = Some(button.rect);
                if button
                    .on_hover_text(format!(
                        "record the 3D view: {DEFAULT_FPS} frames per simulated second as \
                         PNG into a new folder safetrack-out/video…, then out.mp4 if \
                         ffmpeg is installed"
                    ))
                    .clicked()
                {
                    match Recorder::start(Path::new("safetrack-out/video"), DEFAULT_FPS, t) {
                        Ok(r) => self.recorder = Some(r),
                        Err(e) => self.set_message(format!("cannot record: {e:#}")),
                    }
                }
            }
            Some(rec) => {
                let label = format!("stop rec ({} frames)", rec.written());
                let error = rec.error().map(str::to_owned);
                if ui
                    .button(label)
                    .on_hover_text(rec.dir().display().to_string())
                    .clicked()
                    || error.is_some()
                {
                    if let Some(rec) = self.recorder.take() {
                        rec.stop(self.record_message.clone());
                    }
                    if let Some(e) = error {
                        self.set_message(format!("recording stopped: {e}"));
                    }
                }
            }
        }
        let message = self
            .record_message
            .lock()
            .map(|m| m.clone())
            .unwrap_or_default();
        if !message.is_empty() {
            ui.label(egui::RichText::new(message).small());
        }
    }

    fn set_message(&self, m: String) {
        if let Ok(mut slot) = self.record_message.lock() {
            *slot = m;
        }
    }

    fn set_follow(&mut self, on: bool, robot: Option<&RobotScene>) {
        self.follow = if on {
            robot.and_then(|r| r.hand_frame)
        } else {
            None
        };
        self.drop_pan();
    }

    /// Forgets the pan made while following: the target is the followed frame's origin.
    fn drop_pan(&mut self) {
        self.follow_offset = Vector3::zeros();
        self.last_target = None;
    }

    /// Keys 1 to 4: the presets; F: follow on or off (unless a text field has the keyboard).
    pub fn keys(
        &mut self,
        ctx: &egui::Context,
        camera: &mut OrbitCamera,
        robot: Option<&RobotScene>,
    ) {
        if ctx.memory(|m| m.focused().is_some()) {
            return;
        }
        let keys = [
            egui::Key::Num1,
            egui::Key::Num2,
            egui::Key::Num3,
            egui::Key::Num4,
        ];
        for (key, preset) in keys.iter().zip(Preset::ALL) {
            if ctx.input(|i| i.key_pressed(*key)) {
                camera.apply(preset);
            }
        }
        if ctx.input(|i| i.key_pressed(egui::Key::F)) {
            self.set_follow(self.follow.is_none(), robot);
        }
    }

    /// The double-click: the default camera, and while following, centred on the followed
    /// frame again (the pan's offset dropped; taken for a pan, the jump of the target
    /// would otherwise have become the offset).
    pub fn reset_view(&mut self, camera: &mut OrbitCamera) {
        *camera = OrbitCamera::default();
        self.drop_pan();
    }

    /// Moves the camera's target with the followed frame; call after the view's input.
    pub fn follow(&mut self, camera: &mut OrbitCamera, world: &WorldView) {
        let Some(origin) = self
            .follow
            .and_then(|f| world.frame_poses.get(f))
            .map(|p| p.translation.cast::<f32>())
        else {
            return;
        };
        if let Some(last) = self.last_target {
            // A pan since the last frame moved the target: keep it as an offset.
            self.follow_offset += camera.target - last;
        }
        camera.target = origin + self.follow_offset;
        self.last_target = Some(camera.target);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynamics::Pose;

    fn world_with_frame_at(p: Vector3<f64>) -> WorldView {
        let mut pose = Pose::IDENTITY;
        pose.translation = p;
        WorldView {
            frame_poses: vec![Pose::IDENTITY, pose],
            ..WorldView::default()
        }
    }

    #[test]
    fn a_reset_while_following_centres_the_followed_frame() {
        let mut view = ViewControls {
            follow: Some(1),
            ..ViewControls::default()
        };
        let mut cam = OrbitCamera::default();
        let at = Vector3::new(0.5, 0.2, 0.3);
        view.follow(&mut cam, &world_with_frame_at(at));
        cam.target.y += 0.1;
        view.follow(&mut cam, &world_with_frame_at(at));
        view.reset_view(&mut cam);
        view.follow(&mut cam, &world_with_frame_at(at));
        assert!(
            (cam.target - at.cast::<f32>()).norm() < 1e-6,
            "{:?}",
            cam.target
        );
        let default = OrbitCamera::default();
        assert_eq!(
            (cam.distance, cam.yaw, cam.pitch),
            (default.distance, default.yaw, default.pitch)
        );
    }

    #[test]
    fn follow_tracks_the_frame_and_keeps_a_pan() {
        let mut view = ViewControls {
            follow: Some(1),
            ..ViewControls::default()
        };
        let mut cam = OrbitCamera::default();
        view.follow(&mut cam, &world_with_frame_at(Vector3::new(0.5, 0.2, 0.3)));
        assert!((cam.target - Vector3::new(0.5, 0.2, 0.3)).norm() < 1e-6);
        // The user pans 10 cm along y; the frame then moves 20 cm along x.
        cam.target.y += 0.1;
        view.follow(&mut cam, &world_with_frame_at(Vector3::new(0.7, 0.2, 0.3)));
        assert!(
            (cam.target - Vector3::new(0.7, 0.3, 0.3)).norm() < 1e-6,
            "{:?}",
            cam.target
        );
        // A preset turns the eye, and following goes on around the same target.
        cam.apply(Preset::Top);
        view.follow(&mut cam, &world_with_frame_at(Vector3::new(0.7, 0.2, 0.3)));
        assert!((cam.target - Vector3::new(0.7, 0.3, 0.3)).norm() < 1e-6);
        // Not following: the target stays where it is.
        view.follow = None;
        view.follow(&mut cam, &world_with_frame_at(Vector3::zeros()));
        assert!((cam.target - Vector3::new(0.7, 0.3, 0.3)).norm() < 1e-6);
    }
}

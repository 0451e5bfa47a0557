//! The controls panel at the left: simulation, trajectory scaling, controller, the object
//! and its contact, the scenario, the scopes' layout and the messages. Drawn from
//! [`AppState`], which checks every value before it reaches the loop.

use eframe::egui::{self, Color32, RichText};

use crate::scopes::{self, ScopeView};
use crate::sim_thread::{estimator_label, Notice, Snapshot, Status};
use crate::state::{self, AppState, OBSTACLE_OFFSET_RANGE, PLANE_OFFSET_RANGE, SPEEDS};

/// The whole panel.
pub fn controls(ui: &mut egui::Ui, st: &mut AppState, scope_view: &mut ScopeView) {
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
                        .selectable_label(kind == snap.settings.estimator, estimator_label(kind))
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
    // Its own row: beside the folder field and the button it made the row wider than the
    // panel.
    let mcap_hint = "Export writes log.mcap too, the run as ROS 2 messages for Foxglove, \
                     ros2 bag and Python: recorded by replaying the run, which takes as long \
                     as running it at max speed";
    if snap.scenario_mcap {
        ui.add_enabled(false, egui::Checkbox::new(&mut true, "with log.mcap"))
            .on_disabled_hover_text(format!(
                "{mcap_hint}; the scenario's [output] mcap = true asks for it"
            ));
    } else {
        ui.checkbox(&mut st.export_mcap, "with log.mcap")
            .on_hover_text(mcap_hint);
    }

    ui.separator();
    ui.horizontal(|ui| {
        ui.label("Scopes");
        let mut count = scope_view.slots.len();
        for k in 1..=scopes::MAX_SLOTS {
            ui.selectable_value(&mut count, k, k.to_string());
        }
        scope_view.set_count(count);
    });
    ui.horizontal(|ui| {
        ui.label("window");
        for (label, w) in [
            ("2 s", Some(2.0)),
            ("5 s", Some(5.0)),
            ("10 s", Some(10.0)),
            ("all", None),
        ] {
            ui.selectable_value(&mut scope_view.window, w, label);
        }
    });
    overlay_controls(ui, st);
    if let Some(latest) = st.notices.last() {
        ui.separator();
        // The newest message stays in view; older ones fold away below.
        match latest {
            Notice::Info(m) => ui.label(RichText::new(m).color(Color32::from_rgb(150, 210, 150))),
            Notice::Error(m) => ui.label(RichText::new(m).color(Color32::from_rgb(255, 120, 100))),
        };
        egui::CollapsingHeader::new(format!("All messages ({})", st.notices.len()))
            .id_salt("messages")
            .show(ui, |ui| {
                for notice in st.notices.iter().rev() {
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
                    st.notices.clear();
                }
            });
    }
}

/// The run drawn faintly in the scopes: a run folder by path (egui has no file dialog),
/// or the live run kept as it is now, and which one is drawn.
fn overlay_controls(ui: &mut egui::Ui, st: &mut AppState) {
    ui.horizontal(|ui| {
        let edit = ui.add(
            egui::TextEdit::singleline(&mut st.overlay_path)
                .hint_text("run folder (log.csv)")
                .desired_width(170.0),
        );
        if ui
            .button("Overlay")
            .on_hover_text(
                "draws that run (a folder `safetrack run` or Export wrote) faintly beside \
                 the live one in the scopes, its columns matched by name",
            )
            .clicked()
            || entered(ui, &edit)
        {
            st.load_overlay();
        }
    });
    ui.horizontal(|ui| {
        if ui
            .button("keep as overlay")
            .on_hover_text(
                "keeps the live run so far as the overlay: change a setting, Reset, and \
                 compare the new run with it",
            )
            .clicked()
        {
            st.keep_overlay();
        }
        if st.overlay.is_some() && ui.button("no overlay").clicked() {
            st.overlay = None;
        }
    });
    if let Some(run) = &st.overlay {
        ui.label(RichText::new(format!("overlay: {}", run.name)).weak())
            .on_hover_text(format!(
                "{} rows to t = {:.3} s",
                run.len(),
                run.t.last().copied().unwrap_or(0.0)
            ));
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
    ui.horizontal(|ui| {
        ui.label("Ctrl+drag push");
        let r = crate::state::PUSH_STIFFNESS_RANGE;
        ui.add(
            egui::DragValue::new(&mut st.push_stiffness)
                .range(r)
                .speed(5.0)
                .suffix(" N/m"),
        )
        .on_hover_text(
            "the spring of a Ctrl+drag on a link: the force on the grabbed point is this \
             times its distance to the pointer's point (on the plane facing the camera); \
             logged as push{k}_* and exported as [[disturbances]]",
        );
    });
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
        "fail" | "invalid" => Color32::from_rgb(255, 110, 100),
        "pass" => Color32::from_rgb(120, 220, 130),
        _ => Color32::from_gray(200),
    };
    let overall = iso_text(snap);
    ui.colored_label(colour(&overall), format!("ISO/TS 15066 so far: {overall}"));
    // Two lines an obstacle (name and verdict, then the figures), so a row fits the
    // panel's default width: on one line the verdict was cut ("no_limi").
    for v in &snap.verdicts {
        let limit = |l: Option<f64>| l.map_or("–".to_owned(), |l| format!("{l:.0}"));
        let text = verdict_text(v.verdict, v.peak_time.is_some(), finished(snap));
        ui.horizontal_wrapped(|ui| {
            ui.label(format!("{} ({}):", v.name, v.region));
            ui.colored_label(colour(&text), text);
        });
        ui.label(
            RichText::new(format!(
                "    peak {:.0}/{} N   0.5 s {:.0}/{} N",
                v.peak_contact_force,
                limit(v.transient_limit),
                v.max_mean_contact_force_0_5s,
                limit(v.quasi_static_limit)
            ))
            .size(12.0),
        );
    }
}

/// What a verdict cell says: before the first contact there is no verdict yet (a "pass"
/// at t = 0, with no tick run, claimed what nothing had shown); once the run is over
/// without a contact, the run's verdict, said to be without one.
pub fn verdict_text(verdict: &str, touched: bool, finished: bool) -> String {
    match (touched, finished) {
        (true, _) => verdict.to_owned(),
        (false, false) => NO_CONTACT_YET.to_owned(),
        (false, true) => format!("{verdict} (no contact)"),
    }
}

/// The words of a verdict before any contact.
pub const NO_CONTACT_YET: &str = "no contact yet";

fn finished(snap: &Snapshot) -> bool {
    matches!(snap.status, Status::Finished)
}

/// The run's ISO/TS 15066 verdict so far as the window says it ([`verdict_text`]):
/// touched once any obstacle was.
pub fn iso_text(snap: &Snapshot) -> String {
    let touched = snap.verdicts.iter().any(|v| v.peak_time.is_some());
    verdict_text(snap.iso_verdict, touched, finished(snap))
}

pub fn status_text(status: &Status) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_verdict_before_a_contact() {
        assert_eq!(verdict_text("pass", false, false), NO_CONTACT_YET);
        assert_eq!(verdict_text("pass", true, false), "pass");
        assert_eq!(verdict_text("fail", true, true), "fail");
        assert_eq!(verdict_text("pass", false, true), "pass (no contact)");
    }
}

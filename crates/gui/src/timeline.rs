//! The recorded run and its replay: the loop's thread keeps the drawn world every
//! [`FRAME_SPACING`] of simulated time; the UI gathers those frames in a [`History`], and a
//! replay cursor picks the one to draw while the scopes mark the same instant. Live, the
//! cursor is `None` and the view shows the loop's latest state.

use std::time::Instant;

use eframe::egui::{self, RichText};

use crate::scene::WorldView;

/// Simulated time between two recorded frames of the 3D view (s): 100 frames per
/// simulated second, finer than a replay at 1× shows.
pub const FRAME_SPACING: f64 = 0.01;

/// Frames kept (a 10 min run at [`FRAME_SPACING`]); the oldest go first beyond it.
const FRAMES_KEPT: usize = 60_000;

/// Simulated seconds one "+" press adds to a finished run.
pub const EXTEND_BY: f64 = 5.0;

/// The drawn world at recorded instants, in time order.
#[derive(Default)]
pub struct History {
    times: Vec<f64>,
    worlds: Vec<WorldView>,
}

impl History {
    pub fn clear(&mut self) {
        self.times.clear();
        self.worlds.clear();
    }

    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Appends frames recorded after the last one (a frame at or before it is a stale
    /// duplicate and is dropped).
    pub fn extend(&mut self, frames: impl IntoIterator<Item = (f64, WorldView)>) {
        for (t, world) in frames {
            if self.times.last().is_some_and(|&last| t <= last) {
                continue;
            }
            self.times.push(t);
            self.worlds.push(world);
        }
        if self.times.len() > FRAMES_KEPT {
            let extra = self.times.len() - FRAMES_KEPT;
            self.times.drain(..extra);
            self.worlds.drain(..extra);
        }
    }

    /// First and last recorded instants (s).
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((*self.times.first()?, *self.times.last()?))
    }

    /// The last frame recorded at or before `t` (the first one for an earlier `t`), and its
    /// time.
    pub fn at(&self, t: f64) -> Option<(f64, &WorldView)> {
        let after = self.times.partition_point(|&x| x <= t);
        let i = after
            .saturating_sub(1)
            .min(self.times.len().checked_sub(1)?);
        Some((self.times[i], &self.worlds[i]))
    }
}

/// The replay cursor and its own play state (apart from the loop's).
#[derive(Default)]
pub struct Replay {
    /// Simulated time shown (s); `None`: live.
    pub cursor: Option<f64>,
    /// The cursor advances with the wall clock at the loop's chosen speed.
    pub playing: bool,
    last_wall: Option<Instant>,
}

impl Replay {
    pub fn live(&self) -> bool {
        self.cursor.is_none()
    }

    /// Shows the instant `t` (clamped to what was recorded) and stops the replay's play.
    pub fn seek(&mut self, t: f64, history: &History) {
        if let Some((t0, t1)) = history.span() {
            self.cursor = Some(t.clamp(t0, t1));
        }
        self.playing = false;
    }

    pub fn go_live(&mut self) {
        *self = Self::default();
    }

    pub fn play(&mut self) {
        self.playing = true;
        self.last_wall = None;
    }

    /// Advances a playing cursor by the wall time since the last call times `speed`
    /// (simulated seconds per wall second); it stops at the end of the record. Returns
    /// whether the cursor moved.
    pub fn advance(&mut self, history: &History, speed: f64, now: Instant) -> bool {
        let (Some(t), true) = (self.cursor, self.playing) else {
            return false;
        };
        let Some((_, end)) = history.span() else {
            return false;
        };
        let dt = self
            .last_wall
            .map_or(0.0, |last| now.duration_since(last).as_secs_f64());
        self.last_wall = Some(now);
        let next = (t + speed * dt).min(end);
        if next >= end {
            self.playing = false;
        }
        self.cursor = Some(next);
        next != t
    }
}

/// What the user did on the timeline bar this frame.
#[derive(Debug, Default, PartialEq)]
pub struct TimelineAction {
    /// Pause the loop: the user took the cursor.
    pub pause_loop: bool,
    /// Continue the finished run by this many seconds.
    pub extend: Option<f64>,
}

/// The bar under the 3D view: the replay's play button, the slider over the recorded
/// span, "Live", and "+5 s" once the run is finished.
pub fn bar(
    ui: &mut egui::Ui,
    replay: &mut Replay,
    history: &History,
    now_t: f64,
    finished: bool,
) -> TimelineAction {
    let mut action = TimelineAction::default();
    ui.horizontal(|ui| {
        let Some((t0, t1)) = history.span() else {
            ui.label(RichText::new("timeline: nothing recorded yet").weak());
            return;
        };
        let label = if replay.playing {
            "Pause replay"
        } else {
            "Replay"
        };
        if ui
            .button(label)
            .on_hover_text("replay the recorded run from the cursor (at the chosen speed)")
            .clicked()
        {
            if replay.playing {
                replay.playing = false;
            } else {
                if replay.cursor.is_none_or(|c| c >= t1) {
                    replay.seek(t0, history);
                }
                replay.play();
                action.pause_loop = true;
            }
        }
        let mut t = replay.cursor.unwrap_or(now_t).clamp(t0, t1);
        let width = (ui.available_width() - 330.0).max(120.0);
        ui.spacing_mut().slider_width = width;
        let slider = egui::Slider::new(&mut t, t0..=t1.max(t0 + 1e-9))
            .fixed_decimals(2)
            .suffix(" s")
            .clamping(egui::SliderClamping::Always);
        let response = ui.add(slider).on_hover_text(
            "drag to replay the recorded run: the 3D view and the scopes follow the cursor \
             (the Left and Right keys step 10 ms while replaying)",
        );
        // Only the user's hand moves the cursor: the slider also reports a change when
        // the growing record re-rounds the live value it shows.
        let by_user = response.dragged()
            || response.drag_stopped()
            || response.clicked()
            || response.has_focus()
            || response.lost_focus();
        if response.changed() && by_user {
            replay.seek(t, history);
            action.pause_loop = true;
        }
        if replay.live() {
            ui.label(RichText::new("live").strong());
        } else {
            ui.label(RichText::new("replay").color(crate::scopes::CURSOR_COLOR));
            if ui
                .button("Live")
                .on_hover_text("back to the loop's latest state")
                .clicked()
            {
                replay.go_live();
            }
        }
        if finished
            && ui
                .button(format!("+{EXTEND_BY:.0} s"))
                .on_hover_text("continue the run past its duration")
                .clicked()
        {
            action.extend = Some(EXTEND_BY);
        }
    });
    action
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history(times: &[f64]) -> History {
        let mut h = History::default();
        h.extend(times.iter().map(|&t| {
            let world = WorldView {
                floor_z: -t,
                ..WorldView::default()
            };
            (t, world)
        }));
        h
    }

    #[test]
    fn the_frame_at_a_time_is_the_last_one_recorded_before_it() {
        let h = history(&[0.0, 0.01, 0.02, 0.03]);
        assert_eq!(h.at(0.015).map(|(t, _)| t), Some(0.01));
        assert_eq!(h.at(0.02).map(|(t, w)| (t, w.floor_z)), Some((0.02, -0.02)));
        assert_eq!(h.at(-1.0).map(|(t, _)| t), Some(0.0));
        assert_eq!(h.at(9.0).map(|(t, _)| t), Some(0.03));
        assert!(History::default().at(0.0).is_none());
    }

    #[test]
    fn stale_frames_are_dropped() {
        let mut h = history(&[0.0, 0.01]);
        h.extend([(0.005, WorldView::default()), (0.02, WorldView::default())]);
        assert_eq!(h.len(), 3);
        assert_eq!(h.span(), Some((0.0, 0.02)));
    }

    #[test]
    fn a_playing_replay_follows_the_wall_clock_and_stops_at_the_end() {
        let h = history(&[0.0, 0.5, 1.0]);
        let mut r = Replay::default();
        r.seek(0.2, &h);
        r.play();
        let start = Instant::now();
        assert!(!r.advance(&h, 2.0, start), "the first call only anchors");
        r.advance(&h, 2.0, start + std::time::Duration::from_millis(100));
        assert!((r.cursor.unwrap() - 0.4).abs() < 1e-9);
        r.advance(&h, 2.0, start + std::time::Duration::from_secs(5));
        assert_eq!(r.cursor, Some(1.0));
        assert!(!r.playing);
        r.seek(7.0, &h);
        assert_eq!(r.cursor, Some(1.0), "a seek is clamped to the record");
        r.go_live();
        assert!(r.live());
    }
}

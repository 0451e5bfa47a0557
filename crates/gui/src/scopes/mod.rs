//! The scopes: signals kept per control tick (joint torques and estimates, joint states,
//! the time stamp, the contact force) and drawn as live scrolling plots the user picks.

mod draw;
mod kinds;
mod limits;
pub mod overlay_run;
mod readout;
mod readout_ui;
pub mod reduce;

pub use draw::{show, Context, CURSOR_COLOR};
pub use kinds::{normal_force_color, ScopeKind};
pub use limits::{force_limits, limit_color, ForceLimit};
pub use overlay_run::OverlayRun;
pub use readout::{CursorReadout, SeriesReadout, CURSOR_COLORS};

/// What one control tick contributes to the scopes (from `sim::TickRecord`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub s: f64,
    pub fs: f64,
    /// Commanded joint torques u (N·m).
    pub u: Vec<f64>,
    /// Estimated external joint torques τ̂ext, the ones the scaling used (N·m).
    pub tau_ext: Vec<f64>,
    /// Joint positions q and desired positions qd at s (rad), velocities q̇ (rad/s).
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdot: Vec<f64>,
    /// Normal contact force fn and the estimate n·F̂ from τ̂ext (N).
    pub normal_force: f64,
    pub normal_force_estimate: f64,
    /// `[pfl]`: per body region followed, the approach speed of its nearest robot point
    /// and the permissible speed at contact (m/s; NaN while no link is within reach).
    pub pfl_speed: Vec<f64>,
    pub pfl_permissible: Vec<f64>,
}

/// Column store of the run so far (up to `capacity` ticks; older ones are dropped). Joint
/// columns are f32: the scopes draw them at pixel resolution, and a 10 min run at 1 kHz
/// keeps 5 joint signals of 7 joints in ~100 MB instead of ~200 MB.
#[derive(Clone, Debug)]
pub struct ScopeData {
    pub t: Vec<f64>,
    pub s: Vec<f64>,
    pub fs: Vec<f64>,
    pub normal_force: Vec<f64>,
    pub normal_force_estimate: Vec<f64>,
    /// `[joint][tick]`.
    pub u: Vec<Vec<f32>>,
    pub tau_ext: Vec<Vec<f32>>,
    pub q: Vec<Vec<f32>>,
    pub qd: Vec<Vec<f32>>,
    pub qdot: Vec<Vec<f32>>,
    /// `[region][tick]`: [`Sample::pfl_speed`] and [`Sample::pfl_permissible`] (m/s).
    pub pfl_speed: Vec<Vec<f64>>,
    pub pfl_permissible: Vec<Vec<f64>>,
    capacity: usize,
}

/// Index of the value of the sorted `t` nearest to `at`, if `t` holds any.
pub(crate) fn nearest(t: &[f64], at: f64) -> Option<usize> {
    if t.is_empty() || !at.is_finite() {
        return None;
    }
    let i = t.partition_point(|&x| x < at);
    if i == 0 {
        return Some(0);
    }
    if i >= t.len() {
        return Some(t.len() - 1);
    }
    Some(if at - t[i - 1] <= t[i] - at { i - 1 } else { i })
}

impl ScopeData {
    pub fn new(capacity: usize) -> Self {
        Self {
            t: Vec::new(),
            s: Vec::new(),
            fs: Vec::new(),
            normal_force: Vec::new(),
            normal_force_estimate: Vec::new(),
            u: Vec::new(),
            tau_ext: Vec::new(),
            q: Vec::new(),
            qd: Vec::new(),
            qdot: Vec::new(),
            pfl_speed: Vec::new(),
            pfl_permissible: Vec::new(),
            capacity: capacity.max(2),
        }
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Number of joints the joint columns hold.
    pub fn joints(&self) -> usize {
        self.u.len()
    }

    fn scalars_mut(&mut self) -> [&mut Vec<f64>; 5] {
        [
            &mut self.t,
            &mut self.s,
            &mut self.fs,
            &mut self.normal_force,
            &mut self.normal_force_estimate,
        ]
    }

    fn groups_mut(&mut self) -> [&mut Vec<Vec<f32>>; 5] {
        [
            &mut self.u,
            &mut self.tau_ext,
            &mut self.q,
            &mut self.qd,
            &mut self.qdot,
        ]
    }

    pub fn clear(&mut self) {
        for c in self.scalars_mut() {
            c.clear();
        }
        for g in self.groups_mut() {
            g.iter_mut().for_each(Vec::clear);
        }
        self.pfl_speed.clear();
        self.pfl_permissible.clear();
    }

    pub fn push(&mut self, sample: &Sample) {
        let dof = sample.u.len();
        if self.u.len() != dof {
            // A new model (different joint count): start over.
            self.clear();
            for g in self.groups_mut() {
                *g = vec![Vec::new(); dof];
            }
        }
        let scalars = [
            sample.t,
            sample.s,
            sample.fs,
            sample.normal_force,
            sample.normal_force_estimate,
        ];
        for (c, v) in self.scalars_mut().into_iter().zip(scalars) {
            c.push(v);
        }
        let sources = [
            &sample.u,
            &sample.tau_ext,
            &sample.q,
            &sample.qd,
            &sample.qdot,
        ];
        for (g, src) in self.groups_mut().into_iter().zip(sources) {
            for (k, column) in g.iter_mut().enumerate() {
                // A series the record does not fill is NaN, which the scopes leave out.
                column.push(src.get(k).map_or(f32::NAN, |&v| v as f32));
            }
        }
        let held = self.t.len() - 1;
        for (g, src) in [
            (&mut self.pfl_speed, &sample.pfl_speed),
            (&mut self.pfl_permissible, &sample.pfl_permissible),
        ] {
            // Regions are those of the run: a new scenario starts over (above), so a
            // region first seen now is NaN for the ticks already held.
            while g.len() < src.len() {
                g.push(vec![f64::NAN; held]);
            }
            for (k, column) in g.iter_mut().enumerate() {
                column.push(src.get(k).copied().unwrap_or(f64::NAN));
            }
        }
        if self.t.len() > self.capacity {
            // Drop a quarter at once so the cost of shifting is amortized.
            let drop = (self.t.len() - self.capacity + self.capacity / 4).min(self.t.len());
            for c in self.scalars_mut() {
                c.drain(..drop);
            }
            for g in self.groups_mut() {
                for c in g.iter_mut() {
                    c.drain(..drop);
                }
            }
            for c in self.pfl_speed.iter_mut().chain(&mut self.pfl_permissible) {
                c.drain(..drop);
            }
        }
    }

    /// Index of the tick nearest to time `t`, if any tick is held.
    pub fn index_at(&self, t: f64) -> Option<usize> {
        nearest(&self.t, t)
    }

    /// Ticks with time in `[t0, t1]`.
    pub fn range(&self, t0: f64, t1: f64) -> std::ops::Range<usize> {
        let start = self.t.partition_point(|&t| t < t0);
        let end = self.t.partition_point(|&t| t <= t1);
        start..end.max(start)
    }

    pub fn last_time(&self) -> Option<f64> {
        self.t.last().copied()
    }
}

/// View settings of the scopes, and what the last frame drew (for the window tests).
#[derive(Clone, Debug)]
pub struct ScopeView {
    /// Seconds of history shown while following; `None`: the whole run.
    pub window: Option<f64>,
    /// What each scope slot shows, left to right.
    pub slots: Vec<ScopeKind>,
    /// The user zoomed or panned: the scopes keep those bounds instead of following the
    /// newest tick, until a double-click.
    pub held: bool,
    /// The value axis was zoomed (Shift+wheel): it no longer fits the data.
    pub y_zoomed: Vec<bool>,
    /// The two time cursors A and B (s): a click on a scope sets A, a Shift+click B.
    pub cursors: [Option<f64>; 2],
    /// The cursors before the last click and when it came (egui's clock, s): a
    /// double-click (back to following) gives back what its first click moved.
    pub(crate) before_click: ([Option<f64>; 2], f64),
    /// Each slot's overlaid traces, kept while its view holds still.
    pub(crate) overlay_cache: Vec<overlay_run::OverlayCache>,
    pub drawn: Drawn,
}

/// What the last frame drew, in points (the capture turns them into pixels).
#[derive(Clone, Debug, Default)]
pub struct Drawn {
    /// Each scope's data rectangle and its legend's rectangle (min x, min y, max x, max y).
    pub plot_rects: Vec<[f32; 4]>,
    pub legend_rects: Vec<[f32; 4]>,
    /// The labelled ticks of each scope's time axis and value axis, as drawn.
    pub x_ticks: Vec<Vec<String>>,
    pub y_ticks: Vec<Vec<String>>,
    /// The labels of the time stamp scope's right axis (fs), empty where fs shares the
    /// left one (s at most 1).
    pub fs_ticks: Vec<Vec<String>>,
    /// The warnings shown on the scopes (e.g. "right_j3 alternates every tick").
    pub flags: Vec<String>,
    /// Each scope's time range as drawn (s), and its value range.
    pub x_ranges: Vec<[f64; 2]>,
    pub y_ranges: Vec<[f64; 2]>,
    /// Each scope's envelope column width (s): columns are `[k w, (k + 1) w)`.
    pub column_widths: Vec<f64>,
    /// The points drawn of each series (name, (s, value)), for the scopes that are not
    /// per joint.
    pub traces: Vec<Vec<(String, Vec<[f64; 2]>)>>,
    /// The limit lines drawn on each scope (label, value).
    pub limits: Vec<Vec<(String, f64)>>,
    /// The overlaid run's points drawn on each scope (legend name, (s, value)), for the
    /// scopes that are not per joint.
    pub overlay_traces: Vec<Vec<(String, Vec<[f64; 2]>)>>,
    /// The cursors' and peaks' readout of each scope.
    pub readouts: Vec<CursorReadout>,
    /// The readout area under the scopes (points) and the text lines it held, whether
    /// a line was cut short anywhere (it must not be: it wraps).
    pub readout_rect: [f32; 4],
    pub readout_lines: Vec<String>,
    pub readout_elided: bool,
}

/// Most scope slots the panel holds.
pub const MAX_SLOTS: usize = 4;

impl Default for ScopeView {
    fn default() -> Self {
        Self {
            window: Some(5.0),
            // The seed's three scopes.
            slots: vec![
                ScopeKind::Torques,
                ScopeKind::NormalForce,
                ScopeKind::TimeStamp,
            ],
            held: false,
            y_zoomed: vec![false; MAX_SLOTS],
            cursors: [None; 2],
            before_click: ([None; 2], f64::NEG_INFINITY),
            overlay_cache: Vec::new(),
            drawn: Drawn::default(),
        }
    }
}

impl ScopeView {
    /// Shows `n` scopes (1 to [`MAX_SLOTS`]); new slots take the kinds not shown yet.
    pub fn set_count(&mut self, n: usize) {
        let n = n.clamp(1, MAX_SLOTS);
        self.slots.truncate(n);
        while self.slots.len() < n {
            let next = ScopeKind::ALL
                .into_iter()
                .find(|k| !self.slots.contains(k))
                .unwrap_or(ScopeKind::Torques);
            self.slots.push(next);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, f: f64) -> Sample {
        Sample {
            t,
            s: t,
            fs: 1.0,
            u: vec![t, -t],
            tau_ext: vec![0.0, 0.0],
            q: vec![0.1, 0.2],
            qd: vec![0.15, 0.2],
            qdot: vec![0.0, 0.0],
            normal_force: f,
            normal_force_estimate: f,
            pfl_speed: vec![0.5 * t],
            pfl_permissible: vec![0.3],
        }
    }

    #[test]
    fn index_and_range() {
        let mut data = ScopeData::new(100_000);
        for i in 0..10_000 {
            data.push(&sample(i as f64 * 1e-3, 1.0));
        }
        assert_eq!(data.range(2.0, 3.0).len(), 1001);
        assert_eq!(data.index_at(4.3212), Some(4321));
        assert_eq!(data.index_at(-1.0), Some(0));
        assert_eq!(data.index_at(99.0), Some(9999));
        assert_eq!(ScopeData::new(10).index_at(1.0), None);
        assert_eq!(data.q[0].len(), 10_000);
    }

    #[test]
    fn capacity_drops_oldest() {
        let mut data = ScopeData::new(1000);
        for i in 0..5000 {
            data.push(&sample(i as f64, 0.0));
        }
        assert!(data.len() <= 1000);
        assert_eq!(data.last_time(), Some(4999.0));
        assert_eq!(data.u.len(), 2);
        for g in [&data.u, &data.tau_ext, &data.q, &data.qd, &data.qdot] {
            assert_eq!(g[1].len(), data.len());
        }
        assert_eq!(data.normal_force_estimate.len(), data.len());
        assert_eq!(data.u[0].last().copied(), Some(4999.0));
        assert_eq!(data.pfl_speed[0].len(), data.len());
        assert_eq!(data.pfl_speed[0].last().copied(), Some(0.5 * 4999.0));
    }

    #[test]
    fn slot_count_adds_unshown_kinds() {
        let mut view = ScopeView::default();
        view.set_count(4);
        assert_eq!(view.slots.len(), 4);
        assert!(!view.slots[..3].contains(&view.slots[3]));
        view.set_count(9);
        assert_eq!(view.slots.len(), MAX_SLOTS);
        view.set_count(0);
        assert_eq!(view.slots, vec![ScopeKind::Torques]);
    }
}

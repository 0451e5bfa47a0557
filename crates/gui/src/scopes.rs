//! The scopes: the seed's signals (joint torques, normal contact force, time stamp and fs)
//! kept per control tick, and drawn as live scrolling plots.

use eframe::egui;
use egui_plot::{Legend, Line, Plot, PlotPoints};

/// What one control tick contributes to the scopes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub s: f64,
    pub fs: f64,
    /// Commanded joint torques u (N·m).
    pub u: Vec<f64>,
    /// Estimated external joint torques (N·m).
    pub tau_ext: Vec<f64>,
    /// Normal contact force (N).
    pub normal_force: f64,
}

/// Which torque the torque scope shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TorqueSignal {
    Commanded,
    External,
}

/// Column store of the run so far (up to `capacity` ticks; older ones are dropped).
#[derive(Clone, Debug)]
pub struct ScopeData {
    pub t: Vec<f64>,
    pub s: Vec<f64>,
    pub fs: Vec<f64>,
    pub normal_force: Vec<f64>,
    pub u: Vec<Vec<f64>>,
    pub tau_ext: Vec<Vec<f64>>,
    capacity: usize,
}

impl ScopeData {
    pub fn new(capacity: usize) -> Self {
        Self {
            t: Vec::new(),
            s: Vec::new(),
            fs: Vec::new(),
            normal_force: Vec::new(),
            u: Vec::new(),
            tau_ext: Vec::new(),
            capacity: capacity.max(2),
        }
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    pub fn clear(&mut self) {
        self.t.clear();
        self.s.clear();
        self.fs.clear();
        self.normal_force.clear();
        self.u.clear();
        self.tau_ext.clear();
    }

    pub fn push(&mut self, sample: &Sample) {
        if self.u.len() != sample.u.len() {
            // A new model (different joint count): start over.
            self.clear();
            self.u = vec![Vec::new(); sample.u.len()];
            self.tau_ext = vec![Vec::new(); sample.u.len()];
        }
        self.t.push(sample.t);
        self.s.push(sample.s);
        self.fs.push(sample.fs);
        self.normal_force.push(sample.normal_force);
        for (column, v) in self.u.iter_mut().zip(&sample.u) {
            column.push(*v);
        }
        for (k, column) in self.tau_ext.iter_mut().enumerate() {
            column.push(sample.tau_ext.get(k).copied().unwrap_or(f64::NAN));
        }
        if self.t.len() > self.capacity {
            // Drop a quarter at once so the cost of shifting is amortized.
            let drop = (self.t.len() - self.capacity + self.capacity / 4).min(self.t.len());
            self.t.drain(..drop);
            self.s.drain(..drop);
            self.fs.drain(..drop);
            self.normal_force.drain(..drop);
            for c in self.u.iter_mut().chain(self.tau_ext.iter_mut()) {
                c.drain(..drop);
            }
        }
    }

    /// Index of the tick nearest to time `t`, if any tick is held.
    pub fn index_at(&self, t: f64) -> Option<usize> {
        if self.t.is_empty() || !t.is_finite() {
            return None;
        }
        let i = self.t.partition_point(|&x| x < t);
        if i == 0 {
            return Some(0);
        }
        if i >= self.t.len() {
            return Some(self.t.len() - 1);
        }
        Some(if t - self.t[i - 1] <= self.t[i] - t {
            i - 1
        } else {
            i
        })
    }

    pub fn last_time(&self) -> Option<f64> {
        self.t.last().copied()
    }

    /// Points of `values` against time for t in [t0, t1], reduced to at most about
    /// `2 * buckets` points by keeping each bucket's minimum and maximum (peaks survive).
    pub fn decimated(&self, values: &[f64], t0: f64, t1: f64, buckets: usize) -> Vec<[f64; 2]> {
        let start = self.t.partition_point(|&t| t < t0);
        let end = self.t.partition_point(|&t| t <= t1);
        let end = end.min(values.len());
        if start >= end {
            return Vec::new();
        }
        let n = end - start;
        let buckets = buckets.max(1);
        if n <= 2 * buckets {
            return (start..end).map(|i| [self.t[i], values[i]]).collect();
        }
        let per = n.div_ceil(buckets);
        let mut out = Vec::with_capacity(2 * buckets + 2);
        let mut i = start;
        while i < end {
            let j = (i + per).min(end);
            let (mut lo, mut hi) = (i, i);
            for k in i..j {
                if values[k] < values[lo] {
                    lo = k;
                }
                if values[k] > values[hi] {
                    hi = k;
                }
            }
            let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
            out.push([self.t[a], values[a]]);
            if b != a {
                out.push([self.t[b], values[b]]);
            }
            i = j;
        }
        out
    }
}

/// View settings of the scopes.
#[derive(Clone, Debug)]
pub struct ScopeView {
    /// Seconds of history shown while following; `None`: the whole run.
    pub window: Option<f64>,
    pub torque: TorqueSignal,
}

impl Default for ScopeView {
    fn default() -> Self {
        Self {
            window: Some(5.0),
            torque: TorqueSignal::Commanded,
        }
    }
}

const JOINT_COLORS: [egui::Color32; 8] = [
    egui::Color32::from_rgb(230, 80, 70),
    egui::Color32::from_rgb(240, 160, 50),
    egui::Color32::from_rgb(220, 220, 70),
    egui::Color32::from_rgb(90, 200, 90),
    egui::Color32::from_rgb(70, 190, 220),
    egui::Color32::from_rgb(110, 120, 240),
    egui::Color32::from_rgb(210, 110, 220),
    egui::Color32::from_rgb(200, 200, 200),
];

/// Draws the three scopes side by side in `ui`. While `follow` is set the time axis
/// scrolls with the newest tick; otherwise the plots keep what the user zoomed or panned to.
pub fn show(ui: &mut egui::Ui, data: &ScopeData, view: &ScopeView, follow: bool) {
    let t_end = data.last_time().unwrap_or(0.0);
    let t_start = data.t.first().copied().unwrap_or(0.0);
    let (x0, x1) = match view.window {
        Some(w) => (
            (t_end - w).max(t_start.min(t_end)),
            t_end.max(w.min(t_end + w)),
        ),
        None => (t_start, t_end.max(t_start + 1e-3)),
    };
    let x1 = if x1 <= x0 { x0 + 1.0 } else { x1 };
    let width = ui.available_width();
    let height = ui.available_height();
    let spacing = ui.spacing().item_spacing.x;
    let each = ((width - 2.0 * spacing) / 3.0).max(120.0);
    let buckets = (each as usize).clamp(100, 1500);
    let link = egui::Id::unique("scope-time-axis");

    let plot = |id: &str, title: &str| {
        Plot::new(id)
            .width(each)
            .height((height - 20.0 - READOUT_HEIGHT).max(80.0))
            .legend(
                Legend::default()
                    .position(egui_plot::Corner::RightTop)
                    .background_alpha(0.6),
            )
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .x_axis_label(title.to_owned())
            .allow_scroll(false)
    };

    let hovered = ui.horizontal(|ui| {
        // Visible range: while following, the window; when holding, whatever the plot has.
        let range = (x0, x1);
        let (torques, label) = match view.torque {
            TorqueSignal::Commanded => (&data.u, "u"),
            TorqueSignal::External => (&data.tau_ext, "τext"),
        };
        let torque = plot("scope-torque", "t (s)  ·  joint torques (N·m)").show(ui, |p| {
            let (a, b) = visible_x(p, range, follow);
            for (j, column) in torques.iter().enumerate() {
                let points = data.decimated(column, a, b, buckets);
                p.line(
                    Line::new(format!("{label}{}", j + 1), PlotPoints::from(points))
                        .color(JOINT_COLORS[j % JOINT_COLORS.len()]),
                );
            }
            hovered_time(p)
        });
        let force = plot("scope-force", "t (s)  ·  normal contact force (N)").show(ui, |p| {
            let (a, b) = visible_x(p, range, follow);
            p.line(
                Line::new(
                    "fn",
                    PlotPoints::from(data.decimated(&data.normal_force, a, b, buckets)),
                )
                .color(egui::Color32::from_rgb(255, 140, 40)),
            );
            hovered_time(p)
        });
        let time = plot("scope-time", "t (s)  ·  time stamp s (s) and fs").show(ui, |p| {
            let (a, b) = visible_x(p, range, follow);
            p.line(
                Line::new(
                    "s",
                    PlotPoints::from(data.decimated(&data.s, a, b, buckets)),
                )
                .color(egui::Color32::from_rgb(90, 170, 255)),
            );
            p.line(
                Line::new(
                    "fs",
                    PlotPoints::from(data.decimated(&data.fs, a, b, buckets)),
                )
                .color(egui::Color32::from_rgb(120, 230, 120)),
            );
            hovered_time(p)
        });
        [torque.inner, force.inner, time.inner]
            .into_iter()
            .flatten()
            .next()
    });
    // Hover readout: every signal at the time under the pointer (the cursors are linked).
    let readout = hovered
        .inner
        .and_then(|t| data.index_at(t))
        .map(|i| {
            let (torques, label) = match view.torque {
                TorqueSignal::Commanded => (&data.u, "u"),
                TorqueSignal::External => (&data.tau_ext, "τext"),
            };
            let joint: Vec<String> = torques.iter().map(|c| format!("{:.2}", c[i])).collect();
            format!(
                "t = {:.3} s   {label} = [{}] N·m   fn = {:.2} N   s = {:.3} s   fs = {:.3}",
                data.t[i],
                joint.join(", "),
                data.normal_force[i],
                data.s[i],
                data.fs[i]
            )
        })
        .unwrap_or_else(|| "hover a scope to read its values; pause to zoom and pan".into());
    ui.label(egui::RichText::new(readout).monospace().size(12.0));
}

/// Height kept under the plots for the hover readout (points).
const READOUT_HEIGHT: f32 = 18.0;

fn hovered_time(p: &egui_plot::PlotUi<'_>) -> Option<f64> {
    if p.response().hovered() {
        p.pointer_coordinate().map(|c| c.x)
    } else {
        None
    }
}

/// The time window a scope shows: while following, the scrolling `range` (pinned, with the
/// y axis fitted to the data); paused, whatever the user zoomed or panned to.
fn visible_x(p: &mut egui_plot::PlotUi<'_>, range: (f64, f64), follow: bool) -> (f64, f64) {
    if follow {
        p.set_plot_bounds_x(range.0..=range.1);
        p.set_auto_bounds([false, true]);
        range
    } else {
        let b = p.plot_bounds();
        (b.min()[0], b.max()[0])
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
            normal_force: f,
        }
    }

    #[test]
    fn decimation_keeps_peaks() {
        let mut data = ScopeData::new(100_000);
        for i in 0..10_000 {
            let t = i as f64 * 1e-3;
            data.push(&sample(t, if i == 4321 { 200.0 } else { 1.0 }));
        }
        let pts = data.decimated(&data.normal_force, 0.0, 10.0, 100);
        assert!(pts.len() <= 202);
        assert!(pts.iter().any(|p| p[1] == 200.0), "the impact peak is kept");
        assert!(
            pts.windows(2).all(|w| w[0][0] <= w[1][0]),
            "time stays ordered"
        );
        let window = data.decimated(&data.normal_force, 2.0, 3.0, 2000);
        assert_eq!(window.len(), 1001);
        assert_eq!(data.index_at(4.3212), Some(4321));
        assert_eq!(data.index_at(-1.0), Some(0));
        assert_eq!(data.index_at(99.0), Some(9999));
        assert_eq!(ScopeData::new(10).index_at(1.0), None);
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
        assert_eq!(data.u[0].len(), data.len());
    }
}

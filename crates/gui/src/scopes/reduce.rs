//! What a scope draws of its ticks: per-pixel envelopes (min, max and mean of the ticks in
//! each pixel column), the "alternates every tick" test, and the axis ticks. Pure functions
//! on slices, so they are tested without a window.

use std::ops::Range;

/// A signal reduced to pixel columns. With at most one tick per column (`banded` false)
/// `mean` holds the ticks themselves and `min == max == mean`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Envelope {
    /// Time of each column: the mean time of its ticks (s).
    pub t: Vec<f64>,
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    pub mean: Vec<f64>,
    /// Several ticks share a column somewhere: draw `min..max` as a band.
    pub banded: bool,
    /// The columns' width (s) when the ticks were reduced to columns `[k w, (k + 1) w)`;
    /// `None` when the envelope holds the ticks themselves (at most one per column).
    pub width: Option<f64>,
}

/// Reduces ticks `range` of `value(i)` at times `t[i]` to columns `(t1 - t0) / columns`
/// wide. Columns sit on a grid fixed in time (multiples of the width), so a scrolling
/// window does not reshuffle which ticks share a column from frame to frame. NaN ticks
/// (a series the model did not report) are left out.
pub fn envelope(
    t: &[f64],
    value: impl Fn(usize) -> f64,
    range: Range<usize>,
    t0: f64,
    t1: f64,
    columns: usize,
) -> Envelope {
    let columns = columns.max(1);
    let n = range.len();
    let mut out = Envelope::default();
    if n == 0 {
        return out;
    }
    if n <= columns {
        for i in range {
            let v = value(i);
            if v.is_finite() {
                out.t.push(t[i]);
                out.min.push(v);
                out.max.push(v);
                out.mean.push(v);
            }
        }
        return out;
    }
    let width = ((t1 - t0) / columns as f64).max(f64::MIN_POSITIVE);
    out.width = Some(width);
    let mut column = None;
    let (mut lo, mut hi, mut sum, mut t_sum, mut count) = (0.0, 0.0, 0.0, 0.0, 0usize);
    let flush = |out: &mut Envelope, lo: f64, hi: f64, sum: f64, t_sum: f64, count: usize| {
        if count > 0 {
            out.t.push(t_sum / count as f64);
            out.min.push(lo);
            out.max.push(hi);
            out.mean.push(sum / count as f64);
            out.banded |= count > 1;
        }
    };
    for i in range {
        let v = value(i);
        if !v.is_finite() {
            continue;
        }
        let c = (t[i] / width).floor() as i64;
        if column != Some(c) {
            flush(&mut out, lo, hi, sum, t_sum, count);
            column = Some(c);
            (lo, hi, sum, t_sum, count) = (v, v, 0.0, 0.0, 0);
        }
        lo = lo.min(v);
        hi = hi.max(v);
        sum += v;
        t_sum += t[i];
        count += 1;
    }
    flush(&mut out, lo, hi, sum, t_sum, count);
    out
}

/// The line a scope draws of an envelope: where a column holds one tick, that tick; where
/// it holds several, a vertical stroke from its min to its max (or max to min, whichever
/// starts nearer where the line already is). So every column's drawn extent is exactly
/// the min..max of the ticks it covers: an impact peak one tick wide is drawn to its top,
/// not averaged away with its neighbours (issue 23, defect 1).
pub fn trace(e: &Envelope) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(2 * e.t.len());
    for k in 0..e.t.len() {
        let (t, lo, hi) = (e.t[k], e.min[k], e.max[k]);
        if lo == hi {
            out.push([t, lo]);
            continue;
        }
        let rising = out.last().is_none_or(|p| p[1] <= 0.5 * (lo + hi));
        let (a, b) = if rising { (lo, hi) } else { (hi, lo) };
        out.push([t, a]);
        out.push([t, b]);
    }
    out
}

/// Where a scope's time axis lands on the screen: time `t` (s) is drawn at
/// `left + (t - t0) * points_per_second` (points), and a physical pixel is
/// `1 / pixels_per_point` points wide, its centre at `(i + 0.5) / pixels_per_point`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelGrid {
    pub t0: f64,
    pub left: f64,
    pub points_per_second: f64,
    pub pixels_per_point: f64,
}

impl PixelGrid {
    /// The grid of a data rectangle from `left` to `right` (points) showing `t0..t1` (s).
    pub fn new(t0: f64, t1: f64, left: f64, right: f64, pixels_per_point: f64) -> Option<Self> {
        let points_per_second = (right - left) / (t1 - t0);
        (points_per_second.is_finite()
            && points_per_second > 0.0
            && pixels_per_point.is_finite()
            && pixels_per_point > 0.0)
            .then_some(Self {
                t0,
                left,
                points_per_second,
                pixels_per_point,
            })
    }

    /// The screen position of time `t` (points).
    pub fn x_of(&self, t: f64) -> f64 {
        self.left + (t - self.t0) * self.points_per_second
    }

    /// The time drawn at screen position `x` (points).
    pub fn time_of(&self, x: f64) -> f64 {
        self.t0 + (x - self.left) / self.points_per_second
    }

    /// The time of the first physical pixel centre in the time span `[lo, hi)`, if the
    /// span holds one (a span at least a pixel wide always does).
    pub fn centre_in(&self, lo: f64, hi: f64) -> Option<f64> {
        let ppp = self.pixels_per_point;
        let first = (self.x_of(lo) * ppp - 0.5).ceil() + 0.5;
        // The round trip through the screen may land a hair outside the span: try the
        // next centre before giving up.
        [first, first + 1.0]
            .into_iter()
            .map(|c| self.time_of(c / ppp))
            .find(|t| (lo..hi).contains(t))
    }
}

/// Draws each column of a reduced envelope at the centre of a physical pixel inside it
/// (its mean time otherwise), so the vertical stroke over its min..max falls on one pixel
/// column instead of straddling two at a fraction of its colour each. Where the ticks were
/// kept as they are (`width` `None`) nothing moves.
pub fn place_on_pixels(e: &mut Envelope, grid: &PixelGrid) {
    let Some(width) = e.width else {
        return;
    };
    for t in &mut e.t {
        // Every tick of column k lies in [k w, (k + 1) w), so does their mean.
        let k = (*t / width).floor();
        let (lo, hi) = (k * width, (k + 1.0) * width);
        if let Some(c) = grid.centre_in(lo, hi) {
            if (c / width).floor() == k {
                *t = c;
            }
        }
    }
}

/// Ticks [`alternates`] looks back over.
pub const ALTERNATION_WINDOW: usize = 64;

/// Whether the signal alternates every tick over the `window` ticks ending at `end`: the
/// successive differences flip sign on at least 90 % of the pairs, each difference larger
/// than a tolerance (1e-3 of the largest magnitude in the window, at least 1e-9). White
/// noise flips on about 2/3 of the pairs, a smooth signal or a settled step on almost none.
pub fn alternates(value: impl Fn(usize) -> f64, end: usize, window: usize) -> bool {
    if window < 8 || end < window {
        return false;
    }
    let start = end - window;
    let mut scale: f64 = 0.0;
    for i in start..end {
        let v = value(i);
        if !v.is_finite() {
            return false;
        }
        scale = scale.max(v.abs());
    }
    let tol = (1e-3 * scale).max(1e-9);
    let mut flips = 0;
    let mut previous = value(start + 1) - value(start);
    for i in start + 2..end {
        let d = value(i) - value(i - 1);
        if d.abs() > tol && previous.abs() > tol && d.signum() != previous.signum() {
            flips += 1;
        }
        previous = d;
    }
    let pairs = window - 2;
    flips * 10 >= pairs * 9
}

/// The smallest step of the 1–2–5 sequence at least `min_step` long.
pub fn nice_step(min_step: f64) -> f64 {
    if !(min_step.is_finite() && min_step > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(min_step.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&s| s >= min_step * (1.0 - 1e-9))
        .unwrap_or(10.0 * decade)
}

/// Grid marks on `[lo, hi]`: labelled ones `major` apart and unlabelled ones a fifth (a
/// quarter for a step of 2) of that. Each value is emitted once, with the step size of its
/// coarsest grid, as egui_plot expects.
pub fn marks(lo: f64, hi: f64, major: f64) -> Vec<(f64, f64)> {
    if !(lo.is_finite() && hi.is_finite() && major > 0.0 && hi > lo) {
        return Vec::new();
    }
    let mantissa = major / 10f64.powf(major.log10().floor());
    let parts = if (mantissa - 2.0).abs() < 1e-6 { 4 } else { 5 };
    let minor = major / parts as f64;
    let first = (lo / minor).ceil() as i64;
    let last = (hi / minor).floor() as i64;
    if last - first > 10_000 {
        return Vec::new();
    }
    (first..=last)
        .map(|k| {
            let step = if k.rem_euclid(parts) == 0 {
                major
            } else {
                minor
            };
            (k as f64 * minor, step)
        })
        .collect()
}

/// A tick label for `value` on a grid `step` apart: as many decimals as the step needs.
pub fn tick_label(value: f64, step: f64) -> String {
    let decimals = if step > 0.0 {
        (-(step.log10() + 1e-9).floor()).max(0.0) as usize
    } else {
        0
    };
    let v = if value.abs() < step * 1e-6 {
        0.0
    } else {
        value
    };
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn times(n: usize) -> Vec<f64> {
        (0..n).map(|i| i as f64 * 1e-3).collect()
    }

    #[test]
    fn band_holds_every_tick_and_the_line_is_the_mean() {
        let t = times(5000);
        let v: Vec<f64> = (0..5000)
            .map(|i: usize| {
                (i as f64 * 0.01).sin() * 3.0 + if i.is_multiple_of(2) { 1.0 } else { -1.0 }
            })
            .collect();
        let e = envelope(&t, |i| v[i], 0..5000, 0.0, 5.0, 200);
        assert!(e.banded);
        assert!(
            e.t.len() <= 201,
            "no more columns than pixels: {}",
            e.t.len()
        );
        let width = 5.0 / 200.0;
        // Every tick lies in its column's band; the line is the column's mean.
        let mut k = 0;
        let mut i = 0;
        while i < 5000 {
            let c = (t[i] / width).floor();
            let mut members = Vec::new();
            while i < 5000 && (t[i] / width).floor() == c {
                members.push(v[i]);
                i += 1;
            }
            for &x in &members {
                assert!(
                    e.min[k] <= x && x <= e.max[k],
                    "tick {x} outside column {k}"
                );
            }
            let mean = members.iter().sum::<f64>() / members.len() as f64;
            assert!((e.mean[k] - mean).abs() < 1e-12);
            k += 1;
        }
        assert_eq!(k, e.t.len());
        // The ±1 alternation makes a band about 2 wide around the sine.
        assert!(e.max[50] - e.min[50] > 1.9);
    }

    #[test]
    fn the_trace_reaches_every_columns_min_and_max() {
        // A one-tick impact peak among a slow ramp: averaged with its column's neighbours
        // the line stayed far below it (the seed's 215.8 N drawn at ~130 N).
        let t = times(5000);
        let v: Vec<f64> = (0..5000)
            .map(|i| match i {
                1453 => 215.8,
                1454 => 150.0,
                _ => (i as f64 * 1e-3).min(2.0) * 40.0,
            })
            .collect();
        let columns = 300;
        let e = envelope(&t, |i| v[i], 0..5000, 0.0, 5.0, columns);
        let line = trace(&e);
        let width = 5.0 / columns as f64;
        let column = |x: f64| (x / width).floor() as i64;
        // Per column: the ticks' min and max, and the drawn points' min and max.
        let mut ticks = std::collections::BTreeMap::<i64, (f64, f64)>::new();
        for i in 0..5000 {
            let m = ticks
                .entry(column(t[i]))
                .or_insert((f64::INFINITY, f64::NEG_INFINITY));
            *m = (m.0.min(v[i]), m.1.max(v[i]));
        }
        let mut drawn = std::collections::BTreeMap::<i64, (f64, f64)>::new();
        for p in &line {
            let m = drawn
                .entry(column(p[0]))
                .or_insert((f64::INFINITY, f64::NEG_INFINITY));
            *m = (m.0.min(p[1]), m.1.max(p[1]));
        }
        assert_eq!(ticks, drawn);
        let top = line.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(top, 215.8);
        // The line is continuous in time order and no longer than two points a column.
        assert!(line.windows(2).all(|w| w[0][0] <= w[1][0]));
        assert!(line.len() <= 2 * e.t.len());
    }

    #[test]
    fn reduced_columns_sit_on_pixel_centres() {
        // The seed's force scope (0..5 s on 286 px) and scrolled windows whose column grid
        // (fixed in time) is out of phase with the pixels, at 1 and 1.5 pixels per point.
        let t = times(9000);
        let v = |i: usize| (i as f64 * 0.37).sin();
        for &(t0, left, width_pt, ppp) in &[
            (0.0, 662.0, 286.0, 1.0),
            (1.2345, 661.5, 286.0, 1.0),
            (3.7, 300.25, 400.5, 1.5),
            (0.01, 0.0, 97.0, 2.0),
        ] {
            let t1 = t0 + 5.0;
            let columns = (width_pt * ppp) as usize;
            let range = 0..t.partition_point(|&x| x <= t1);
            let range = t.partition_point(|&x| x < t0)..range.end;
            let mut e = envelope(&t, v, range, t0, t1, columns);
            let before = e.clone();
            let grid = PixelGrid::new(t0, t1, left, left + width_pt, ppp).unwrap();
            place_on_pixels(&mut e, &grid);
            let w = e.width.unwrap();
            assert_eq!((e.min.clone(), e.max.clone()), (before.min, before.max));
            for (k, (&placed, &mean)) in e.t.iter().zip(&before.t).enumerate() {
                assert_eq!(
                    (placed / w).floor(),
                    (mean / w).floor(),
                    "column {k} left its column"
                );
                let px = grid.x_of(placed) * ppp - 0.5;
                assert!(
                    (px - px.round()).abs() < 1e-6,
                    "column {k} at pixel {px} (t0 {t0}, ppp {ppp}), not a centre"
                );
            }
        }
        // Ticks kept as they are do not move.
        let mut sparse = envelope(&t, v, 10..60, 0.01, 0.06, 400);
        let kept = sparse.clone();
        place_on_pixels(
            &mut sparse,
            &PixelGrid::new(0.01, 0.06, 3.3, 403.3, 1.0).unwrap(),
        );
        assert_eq!(sparse, kept);
        assert!(PixelGrid::new(1.0, 1.0, 0.0, 10.0, 1.0).is_none());
    }

    #[test]
    fn sparse_ticks_are_drawn_as_they_are() {
        let t = times(100);
        let e = envelope(&t, |i| i as f64, 10..60, 0.01, 0.06, 400);
        assert!(!e.banded);
        assert_eq!(e.t.len(), 50);
        assert_eq!(e.mean[0], 10.0);
        assert_eq!(e.min, e.max);
        let skip = envelope(
            &t,
            |i| if i == 3 { f64::NAN } else { 1.0 },
            0..10,
            0.0,
            0.01,
            400,
        );
        assert_eq!(skip.t.len(), 9, "the NaN tick is left out");
    }

    #[test]
    fn two_tick_cycle_is_flagged_smooth_and_step_are_not() {
        let cycle = |i: usize| 10.0 + if i.is_multiple_of(2) { 0.5 } else { -0.5 };
        assert!(alternates(cycle, 500, ALTERNATION_WINDOW));
        // A cycle riding on a ramp still alternates.
        let ramp = |i: usize| i as f64 * 0.1 + if i.is_multiple_of(2) { 0.3 } else { -0.3 };
        assert!(alternates(ramp, 500, ALTERNATION_WINDOW));
        let smooth = |i: usize| (i as f64 * 0.05).sin() * 20.0;
        assert!(!alternates(smooth, 500, ALTERNATION_WINDOW));
        let step = |i: usize| if i < 470 { 0.0 } else { 5.0 };
        assert!(!alternates(step, 500, ALTERNATION_WINDOW));
        // Below the tolerance (1e-3 of the magnitude) a flicker is not a cycle.
        let tiny = |i: usize| 100.0 + if i.is_multiple_of(2) { 1e-5 } else { -1e-5 };
        assert!(!alternates(tiny, 500, ALTERNATION_WINDOW));
        // Noise from a fixed linear congruential sequence: flips on about 2/3 of the pairs.
        let mut x: u64 = 12345;
        let noise: Vec<f64> = (0..500)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        assert!(!alternates(|i| noise[i], 500, ALTERNATION_WINDOW));
        assert!(!alternates(cycle, 10, ALTERNATION_WINDOW), "too few ticks");
    }

    #[test]
    fn ticks_follow_one_two_five() {
        assert_eq!(nice_step(0.7), 1.0);
        assert_eq!(nice_step(1.2), 2.0);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(6.0), 10.0);
        assert!((nice_step(0.013) - 0.02).abs() < 1e-12);
        assert_eq!(nice_step(2.0), 2.0);
        let m = marks(-0.1, 5.0, 1.0);
        let majors: Vec<f64> = m.iter().filter(|p| p.1 == 1.0).map(|p| p.0).collect();
        assert_eq!(majors, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(m.len(), 26, "majors and four minors between each");
        assert_eq!(tick_label(2.5, 0.5), "2.5");
        assert_eq!(tick_label(20.0, 10.0), "20");
        assert_eq!(tick_label(0.04, 0.02), "0.04");
        assert_eq!(tick_label(-1e-17, 0.2), "0.0");
    }
}

//! The two time cursors' readout (each drawn signal at cursor A and B, and Δt) and the
//! peak of each signal in the visible window. Pure functions on the column store, so they
//! are tested without a window.

use eframe::egui::Color32;

use super::kinds::Source;

/// Cursor A and B's lines: pale cyan and pink, apart from the replay cursor's amber and
/// from the limit lines' red and orange.
pub const CURSOR_COLORS: [Color32; 2] = [
    Color32::from_rgb(120, 220, 240),
    Color32::from_rgb(240, 140, 220),
];

/// One signal's readout: its value at the tick nearest each cursor, and its peak in the
/// visible window (the value of largest magnitude, with its time, s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SeriesReadout {
    pub name: String,
    pub at: [Option<f64>; 2],
    pub peak: Option<(f64, f64)>,
}

/// One scope's readout: the times of the ticks the values are of (s; the live run's
/// ticks nearest each cursor), and each drawn signal's values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CursorReadout {
    pub scope: String,
    pub times: [Option<f64>; 2],
    pub series: Vec<SeriesReadout>,
}

impl CursorReadout {
    /// B − A (s), once both are set.
    pub fn delta_t(&self) -> Option<f64> {
        Some(self.times[1]? - self.times[0]?)
    }
}

/// The readout of one signal: `value` at the rows of `t` (s, sorted) nearest each
/// cursor, and its `peak` (see [`peak_from_trace`]).
pub fn series_readout(
    name: String,
    t: &[f64],
    value: &Source<'_>,
    cursors: [Option<f64>; 2],
    peak: Option<(f64, f64)>,
) -> SeriesReadout {
    let at = cursors.map(|c| {
        let i = super::nearest(t, c?)?;
        let v = value.at(i);
        v.is_finite().then_some(v)
    });
    SeriesReadout { name, at, peak }
}

/// The first tick of `rows` with the value of largest magnitude (NaN left out): (t, value).
pub fn peak_of(t: &[f64], value: &Source<'_>, rows: std::ops::Range<usize>) -> Option<(f64, f64)> {
    let mut peak: Option<(f64, f64)> = None;
    for i in rows {
        let v = value.at(i);
        if v.is_finite() && peak.is_none_or(|(_, p)| v.abs() > p.abs()) {
            peak = Some((t[i], v));
        }
    }
    peak
}

/// [`peak_of`] over `visible` found from the signal's drawn trace (points (s, scale ×
/// value), reduced to columns `width` s wide, or the ticks themselves when `None`): every
/// column's min and max are drawn, so the first point of largest magnitude is in the
/// column of the peak, and only that column's ticks are read. A frame reads the pixels'
/// points, not every tick of the window again (600 000 for a 10 min run shown whole).
pub fn peak_from_trace(
    trace: &[[f64; 2]],
    width: Option<f64>,
    t: &[f64],
    value: &Source<'_>,
    visible: std::ops::Range<usize>,
) -> Option<(f64, f64)> {
    let mut best: Option<[f64; 2]> = None;
    for p in trace {
        if p[1].is_finite() && best.is_none_or(|b| p[1].abs() > b[1].abs()) {
            best = Some(*p);
        }
    }
    let at = best?[0];
    let window = &t[visible.clone()];
    let (lo, hi) = match width {
        // The envelope's column membership, floor(t / w), is monotone in t.
        Some(w) => {
            let k = (at / w).floor();
            (
                window.partition_point(|&x| (x / w).floor() < k),
                window.partition_point(|&x| (x / w).floor() <= k),
            )
        }
        None => (
            window.partition_point(|&x| x < at),
            window.partition_point(|&x| x <= at),
        ),
    };
    peak_of(t, value, visible.start + lo..visible.start + hi)
}

/// A value as the readout prints it: four significant digits or so, "–" for none.
pub fn number(v: Option<f64>) -> String {
    match v {
        None => "–".into(),
        Some(v) if v.abs() >= 1000.0 => format!("{v:.0}"),
        Some(v) if v.abs() >= 100.0 => format!("{v:.1}"),
        Some(v) if v.abs() >= 10.0 => format!("{v:.2}"),
        Some(v) => format!("{v:.3}"),
    }
}

/// The readout's text: a line of the cursors' times and Δt (when one is set), then a line
/// per scope: each signal at A and at B, and its peak in the window with its time.
pub fn lines(readouts: &[CursorReadout], cursors: [Option<f64>; 2]) -> Vec<String> {
    let mut out = Vec::new();
    let times = readouts.first().map_or([None; 2], |r| r.times);
    if cursors.iter().any(Option::is_some) {
        let mut head = Vec::new();
        for (k, label) in ["A", "B"].iter().enumerate() {
            if let Some(t) = times[k] {
                head.push(format!("{label} t = {t:.3} s"));
            }
        }
        if let Some(d) = readouts.first().and_then(CursorReadout::delta_t) {
            head.push(format!("Δt = B − A = {d:.3} s"));
        }
        out.push(head.join("   "));
    }
    for r in readouts {
        let mut parts = Vec::new();
        for (k, label) in ["A", "B"].iter().enumerate() {
            if r.times[k].is_some() {
                let values: Vec<String> = r.series.iter().map(|s| number(s.at[k])).collect();
                parts.push(format!("{label} [{}]", values.join(" ")));
            }
        }
        let peaks: Vec<String> = (r.series.iter())
            .map(|s| match s.peak {
                Some((t, v)) => format!("{} {} at {t:.3} s", s.name, number(Some(v))),
                None => format!("{} –", s.name),
            })
            .collect();
        parts.push(format!("peak in view: {}", peaks.join(", ")));
        out.push(format!("{}: {}", r.scope, parts.join("   ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_at_the_nearest_ticks_and_the_largest_magnitude() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 1e-3).collect();
        let v: Vec<f64> = (0..100)
            .map(|i| match i {
                40 => -9.0,
                70 => f64::NAN,
                _ => i as f64 * 0.01,
            })
            .collect();
        let source = Source::Scalar(&v);
        let peak = peak_of(&t, &source, 0..100);
        let r = series_readout("x".into(), &t, &source, [Some(0.0104), Some(0.07)], peak);
        assert_eq!(r.at, [Some(0.1), None], "row 10, and row 70 is NaN");
        assert_eq!(r.peak, Some((0.04, -9.0)));
        let peak = peak_of(&t, &source, 50..100);
        let r = series_readout("x".into(), &t, &source, [None, Some(0.0301)], peak);
        assert_eq!(r.at, [None, Some(0.3)]);
        assert_eq!(r.peak, Some((0.099, 0.99)), "in the window only");
        let scope = CursorReadout {
            scope: "fn".into(),
            times: [Some(1.0), Some(1.25)],
            series: vec![r],
        };
        assert_eq!(scope.delta_t(), Some(0.25));
        let text = lines(&[scope], [Some(1.0), Some(1.25)]);
        assert_eq!(
            text[0],
            "A t = 1.000 s   B t = 1.250 s   Δt = B − A = 0.250 s"
        );
        assert_eq!(
            text[1],
            "fn: A [–]   B [0.300]   peak in view: x 0.990 at 0.099 s"
        );
        assert_eq!(number(Some(215.84)), "215.8");
    }

    #[test]
    fn the_peak_from_the_trace_is_the_peak_of_every_tick() {
        use crate::scopes::reduce;
        let t: Vec<f64> = (0..9000).map(|i| i as f64 * 1e-3).collect();
        // A chattering signal with ties of equal magnitude and opposite sign, and a
        // one-tick spike; several windows and column counts.
        let v: Vec<f64> = (0..9000)
            .map(|i| match i {
                4321 => -30.0,
                7000 | 7001 => 30.0,
                _ => (i as f64 * 0.013).sin() * 10.0 + if i % 2 == 0 { 1.0 } else { -1.0 },
            })
            .collect();
        let source = Source::Scalar(&v);
        for &(a, b, columns, scale) in &[
            (0.0, 9.0, 300, 1.0),
            (1.2345, 6.2345, 286, 1.0),
            (4.0, 4.05, 400, 2.0),
            (6.9, 8.0, 97, 1.0),
        ] {
            let visible = t.partition_point(|&x| x < a)..t.partition_point(|&x| x <= b);
            let e = reduce::envelope(&t, |i| scale * v[i], visible.clone(), a, b, columns);
            let trace = reduce::trace(&e);
            assert_eq!(
                peak_from_trace(&trace, e.width, &t, &source, visible.clone()),
                peak_of(&t, &source, visible),
                "{a} .. {b} s on {columns} columns"
            );
        }
    }
}

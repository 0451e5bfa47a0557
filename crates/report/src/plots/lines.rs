//! Lines in pixels: clipped to a panel's data area, dashed, and drawn wide on a bitmap as
//! side-by-side one-pixel lines.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::Series;

/// What a plot is drawn for: a bitmap (thick lines drawn as offset one-pixel lines, which
/// have no miter joins to spike out of a steep peak) or SVG (the viewer strokes them).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Target {
    Bitmap,
    Vector,
}

/// An overlay run's line width: the first run widest, drawn first.
pub(super) fn overlay_width(run: usize) -> u32 {
    match run {
        0 => 3,
        1 | 2 => 2,
        _ => 1,
    }
}

/// A dash pattern in pixels: drawn, left blank, and the phase the line starts at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Dash {
    pub on: f64,
    pub off: f64,
    pub phase: f64,
}

/// The dashes of overlay runs 1, 3, 5, ...: each unlike the others, so two dashed runs
/// that coincide still show both (dots in a long dash's gaps).
pub(super) const DASHES: [Dash; 3] = [
    Dash {
        on: 7.0,
        off: 4.0,
        phase: 0.0,
    },
    Dash {
        on: 2.0,
        off: 3.0,
        phase: 0.0,
    },
    Dash {
        on: 10.0,
        off: 6.0,
        phase: 5.0,
    },
];

/// An overlay run's dashes: every other run, from the second, is dashed.
pub(super) fn overlay_dash(run: usize) -> Option<Dash> {
    (run % 2 == 1).then(|| DASHES[(run / 2) % DASHES.len()])
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Rect {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Rect {
    fn contains(self, p: (f64, f64)) -> bool {
        p.0 >= self.x0 && p.0 <= self.x1 && p.1 >= self.y0 && p.1 <= self.y1
    }
}

/// The part of segment `a`–`b` inside `r` (Liang–Barsky), if any.
fn clip_segment(a: (f64, f64), b: (f64, f64), r: Rect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - r.x0),
        (dx, r.x1 - a.0),
        (-dy, a.1 - r.y0),
        (dy, r.y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some({
        (
            (a.0 + t0 * dx, a.1 + t0 * dy),
            (a.0 + t1 * dx, a.1 + t1 * dy),
        )
    })
}

/// A polyline split into its dashes, by length along it.
fn dashes(line: &[(f64, f64)], dash: Dash) -> Vec<Vec<(f64, f64)>> {
    let period = dash.on + dash.off;
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut s = dash.phase.rem_euclid(period); // position within the period
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut done = 0.0;
        while done < len {
            let on = s < dash.on;
            let left = if on { dash.on - s } else { period - s };
            let step = left.min(len - done);
            let p = |d: f64| (a.0 + (b.0 - a.0) * d / len, a.1 + (b.1 - a.1) * d / len);
            if on {
                if cur.is_empty() {
                    cur.push(p(done));
                }
                cur.push(p(done + step));
            }
            done += step;
            s += step;
            if s >= dash.on && on && !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            if s >= period {
                s -= period;
            }
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// The parts of `line` inside `r`, each a polyline in whole pixels without repeats.
fn clipped(line: &[(f64, f64)], r: Rect) -> Vec<Vec<(i32, i32)>> {
    let round = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    let mut out: Vec<Vec<(i32, i32)>> = Vec::new();
    let mut open = false;
    if line.len() == 1 && clip_segment(line[0], line[0], r).is_some() {
        return vec![vec![round(line[0]), round(line[0])]];
    }
    for w in line.windows(2) {
        let Some((a, b)) = clip_segment(w[0], w[1], r) else {
            open = false;
            continue;
        };
        let (a, b) = (round(a), round(b));
        match out.last_mut() {
            Some(cur) if open && cur.last() == Some(&a) => {
                if cur.last() != Some(&b) {
                    cur.push(b);
                }
            }
            _ => out.push(vec![a, b]),
        }
        // The segment left the rectangle: the next one starts a new piece.
        open = r.contains(w[1]);
    }
    out
}

/// Draws one piece of a series' line (pixel coordinates relative to `area`) clipped to
/// `r`: one line through every point, dashed if the series is, `s.width` pixels wide.
pub(super) fn stroke<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    line: &[(f64, f64)],
    s: &Series,
    r: Rect,
    target: Target,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB::ErrorType: 'static,
{
    let lines = match s.dashed {
        // A piece of one point (a value between two gaps) has no length to dash.
        Some(dash) if line.len() > 1 => dashes(line, dash),
        _ => vec![line.to_vec()],
    };
    let w = s.width.max(1) as i32;
    // A bitmap's thick line: one-pixel lines side by side (a w×w square of offsets).
    let offsets: Vec<(f64, f64)> = match target {
        Target::Bitmap => {
            let lo = -(w - 1) / 2;
            (lo..lo + w)
                .flat_map(|dx| (lo..lo + w).map(move |dy| (dx as f64, dy as f64)))
                .collect()
        }
        Target::Vector => vec![(0.0, 0.0)],
    };
    let style = ShapeStyle::from(&s.color).stroke_width(match target {
        Target::Bitmap => 1,
        Target::Vector => s.width,
    });
    for l in &lines {
        for &(dx, dy) in &offsets {
            let moved: Vec<(f64, f64)> = l.iter().map(|p| (p.0 + dx, p.1 + dy)).collect();
            for piece in clipped(&moved, r) {
                area.draw(&PathElement::new(piece, style))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_clipped_to_the_data_area() {
        let r = Rect {
            x0: 0.0,
            x1: 10.0,
            y0: 0.0,
            y1: 10.0,
        };
        let line = [(1.0, 1.0), (5.0, 20.0), (9.0, 1.0)];
        let pieces = clipped(&line, r);
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        for p in pieces.iter().flatten() {
            assert!((0..=10).contains(&p.0) && (0..=10).contains(&p.1), "{p:?}");
        }
        assert!(clip_segment((-1.0, -1.0), (-5.0, 3.0), r).is_none());
    }

    #[test]
    fn dashes_alternate_along_the_line() {
        let dash = DASHES[0];
        let d = dashes(&[(0.0, 0.0), (100.0, 0.0)], dash);
        let period = dash.on + dash.off;
        assert_eq!(d.len(), (100.0 / period).ceil() as usize);
        for piece in &d {
            let len = piece.last().unwrap().0 - piece[0].0;
            assert!(len <= dash.on + 1e-9, "{len}");
        }
        // Overlay runs get different patterns.
        let patterns: Vec<Option<Dash>> = (0..6).map(overlay_dash).collect();
        assert_eq!(patterns.iter().filter(|p| p.is_some()).count(), 3);
        assert!(patterns[1] != patterns[3] && patterns[3] != patterns[5]);
    }
}

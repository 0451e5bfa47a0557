//! Plots in PNG and SVG: joint torques, contact force, time stamp and fs, desired vs
//! actual joints; overlays of several runs.

use std::fs;
use std::path::Path;
use std::sync::OnceLock;

use crate::{ReportError, Trace};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One run's decimated log with the label it gets in a legend (empty for a single run).
pub(crate) struct Run<'a> {
    pub label: &'a str,
    pub trace: &'a Trace,
}

struct Series {
    label: String,
    color: RGBColor,
    width: u32,
    /// Drawn in dashes (an overlay's alternate runs, a reference line on top of another):
    /// pixels on, pixels off, and how far into that period the line starts.
    dashed: Option<Dash>,
    points: Vec<(f64, f64)>,
}

pub(crate) struct Panel {
    title: String,
    y_label: String,
    series: Vec<Series>,
}

#[derive(Clone, Copy)]
pub(crate) enum Plot {
    JointTorques,
    ContactForce,
    TimeStamp,
    Joints,
}

/// The colour of series `k`, from the palette the GUI's scopes share.
fn palette(k: usize) -> RGBColor {
    let [r, g, b] = crate::palette::series_rgb(k);
    RGBColor(r, g, b)
}

/// Points of column `name` against time: the min–max envelope, drawn as one line.
fn xy(trace: &Trace, name: &str) -> Vec<(f64, f64)> {
    trace.points(name)
}

impl Plot {
    pub fn file_name(self) -> &'static str {
        match self {
            Plot::JointTorques => "joint_torques",
            Plot::ContactForce => "contact_force",
            Plot::TimeStamp => "time_stamp",
            Plot::Joints => "joints",
        }
    }

    pub fn panels(self, runs: &[Run]) -> Vec<Panel> {
        let joints = runs[0].trace.joint_names();
        let single = runs.len() == 1;
        // In a comparison the run picks the colour; alone, the joint does.
        let colour = |run: usize, joint: usize| {
            if single {
                palette(joint)
            } else {
                palette(run)
            }
        };
        // Alone, a run is a solid line; in a comparison the first run is the widest and is
        // drawn first, later ones narrower and every other one dashed, so a run that
        // coincides with an earlier one leaves that one visible around and between it.
        let width = |run: usize, alone: u32| if single { alone } else { overlay_width(run) };
        let dashed = |run: usize| (!single).then(|| overlay_dash(run)).flatten();
        let label = |run: &Run, what: &str| {
            if run.label.is_empty() {
                what.to_string()
            } else if what.is_empty() {
                run.label.to_string()
            } else {
                format!("{what}, {}", run.label)
            }
        };
        match self {
            Plot::ContactForce => vec![Panel {
                title: "Contact force".into(),
                y_label: "normal force (N)".into(),
                series: runs
                    .iter()
                    .enumerate()
                    .map(|(k, r)| Series {
                        label: label(r, if single { "fn" } else { "" }),
                        color: palette(k),
                        width: width(k, 2),
                        dashed: dashed(k),
                        points: xy(r.trace, "normal_force"),
                    })
                    .collect(),
            }],
            Plot::TimeStamp => vec![
                Panel {
                    title: "Time stamp".into(),
                    y_label: "s (s)".into(),
                    series: runs
                        .iter()
                        .enumerate()
                        .map(|(k, r)| Series {
                            label: label(r, "s"),
                            color: palette(k),
                            width: width(k, 3),
                            dashed: dashed(k),
                            points: xy(r.trace, "s"),
                        })
                        .chain(single.then(|| Series {
                            label: "t".into(),
                            color: RGBColor(40, 40, 40),
                            width: 1,
                            dashed: Some(DASHES[0]),
                            points: xy(runs[0].trace, "t"),
                        }))
                        .collect(),
                },
                Panel {
                    title: "Time-stamp rate".into(),
                    y_label: "fs".into(),
                    series: runs
                        .iter()
                        .enumerate()
                        .map(|(k, r)| Series {
                            label: label(r, "fs"),
                            color: palette(k),
                            width: width(k, 2),
                            dashed: dashed(k),
                            points: xy(r.trace, "fs"),
                        })
                        .collect(),
                },
            ],
            Plot::JointTorques if single => vec![Panel {
                title: "Joint torques".into(),
                y_label: "u (N·m)".into(),
                series: joints
                    .iter()
                    .enumerate()
                    .map(|(j, name)| Series {
                        label: name.clone(),
                        color: colour(0, j),
                        width: 1,
                        dashed: None,
                        points: xy(runs[0].trace, &format!("u_{name}")),
                    })
                    .collect(),
            }],
            Plot::JointTorques => joints
                .iter()
                .map(|name| Panel {
                    title: format!("Torque {name}"),
                    y_label: "u (N·m)".into(),
                    series: runs
                        .iter()
                        .enumerate()
                        .map(|(k, r)| Series {
                            label: label(r, ""),
                            color: colour(k, 0),
                            width: width(k, 1),
                            dashed: dashed(k),
                            points: xy(r.trace, &format!("u_{name}")),
                        })
                        .collect(),
                })
                .collect(),
            Plot::Joints => joints
                .iter()
                .enumerate()
                .map(|(j, name)| Panel {
                    title: format!("{name}: desired vs actual"),
                    y_label: "rad".into(),
                    series: vec![
                        Series {
                            label: "q_des (desired)".into(),
                            color: palette(7),
                            width: 3,
                            dashed: None,
                            points: xy(runs[0].trace, &format!("q_des_{name}")),
                        },
                        Series {
                            label: "q (actual)".into(),
                            color: colour(0, j),
                            width: 1,
                            dashed: None,
                            points: xy(runs[0].trace, &format!("q_{name}")),
                        },
                    ],
                })
                .collect(),
        }
    }
}

/// Registers the plot font once: Ubuntu Light shipped in `epaint_default_fonts`, so text
/// renders without any system font.
fn ensure_font() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            let _ = plotters::style::register_font(
                "sans-serif",
                style,
                epaint_default_fonts::UBUNTU_LIGHT,
            );
        }
    });
}

/// Writes `name.png` and `name.svg` into `dir`.
pub(crate) fn save_plot(dir: &Path, name: &str, panels: &[Panel]) -> Result<(), ReportError> {
    ensure_font();
    let cols = if panels.len() > 2 { 2 } else { 1 };
    let rows = panels.len().div_ceil(cols);
    let (w, h) = (
        if cols == 1 { 1000 } else { 1400 },
        (rows as u32 * 330).max(420),
    );

    let png_path = dir.join(format!("{name}.png"));
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root, panels, cols, Target::Bitmap).map_err(|e| ReportError::plot(&png_path, e))?;
        root.present()
            .map_err(|e| ReportError::plot(&png_path, e))?;
    }
    encode_png(&png_path, &buf, w, h)?;

    let svg_path = dir.join(format!("{name}.svg"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        draw(&root, panels, cols, Target::Vector).map_err(|e| ReportError::plot(&svg_path, e))?;
        root.present()
            .map_err(|e| ReportError::plot(&svg_path, e))?;
    }
    fs::write(&svg_path, svg).map_err(|e| ReportError::io(&svg_path, e))
}

fn encode_png(path: &Path, rgb: &[u8], w: u32, h: u32) -> Result<(), ReportError> {
    let file = fs::File::create(path).map_err(|e| ReportError::io(path, e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| ReportError::png(path, e))?;
    writer
        .write_image_data(rgb)
        .map_err(|e| ReportError::png(path, e))?;
    writer.finish().map_err(|e| ReportError::png(path, e))
}

/// What a plot is drawn for: a bitmap (thick lines drawn as offset one-pixel lines, which
/// have no miter joins to spike out of a steep peak) or SVG (the viewer strokes them).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Target {
    Bitmap,
    Vector,
}

/// An overlay run's line width: the first run widest, drawn first.
fn overlay_width(run: usize) -> u32 {
    match run {
        0 => 3,
        1 | 2 => 2,
        _ => 1,
    }
}

const TITLE_SIZE: u32 = 20;
const LABEL_SIZE: u32 = 13;
/// Pixels of the legend's line sample, and the gap before its text.
const SAMPLE: i32 = 24;
/// A dash pattern in pixels: drawn, left blank, and the phase the line starts at.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dash {
    on: f64,
    off: f64,
    phase: f64,
}

/// The dashes of overlay runs 1, 3, 5, ...: each unlike the others, so two dashed runs
/// that coincide still show both (dots in a long dash's gaps).
const DASHES: [Dash; 3] = [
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
fn overlay_dash(run: usize) -> Option<Dash> {
    (run % 2 == 1).then(|| DASHES[(run / 2) % DASHES.len()])
}
/// Ticks per axis, about.
const TICKS: usize = 8;

/// The range a panel's y axis spans for data from `lo` to `hi`: 5 % of room either side,
/// and around a flat signal ±max(5 % of its value, 0.05), so its ticks read distinct
/// values (a constant fs of 1 spans 0.95 to 1.05, not 1.0 to 1.0).
pub(crate) fn y_range(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || hi < lo {
        return (0.0, 1.0);
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= 1e-9 * scale.max(1.0) {
        let v = 0.5 * (lo + hi);
        let pad = (0.05 * v.abs()).max(0.05);
        return (v - pad, v + pad);
    }
    let margin = (hi - lo) * 0.05;
    (lo - margin, hi + margin)
}

/// A tick label for `v` on an axis spanning `span`: as many decimals as the tick step
/// needs (more if the value needs them), and zero written `0` (never `-0.0` or `0.00`).
pub(crate) fn fmt_tick(v: f64, span: f64) -> String {
    let step = (span / TICKS as f64).abs();
    let decimals = if step >= 1.0 || !step.is_finite() || step == 0.0 {
        0
    } else {
        ((-step.log10()).ceil() as usize).min(9)
    };
    // A tick between the step's decimals (2.5 on an axis of whole steps) gets more.
    let tolerance = 1e-6 * span.abs().max(f64::MIN_POSITIVE);
    let mut s = format!("{v:.decimals$}");
    for d in decimals + 1..=9 {
        if s.parse::<f64>().is_ok_and(|p| (p - v).abs() <= tolerance) {
            break;
        }
        s = format!("{v:.d$}");
    }
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".to_string()
    } else {
        s
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
    cols: usize,
    target: Target,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let rows = panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in panels.iter().zip(areas) {
        draw_panel(&area, panel, target).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Glyphs a title draws on their own: plotters' ab_glyph text drops each glyph's side
/// bearing, which runs an underscore into the glyph after it ("right_j0") and leaves gaps
/// around those with a large one.
const SPACED: [char; 4] = ['_', 'j', 'f', 'J'];

/// Draws `text` centred at the top of `area`: the text is split around the [`SPACED`]
/// glyphs and each part placed so its ink stays two pixels clear of the previous part's
/// (measured by drawing it into a scratch bitmap).
fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    top: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB::ErrorType: 'static,
{
    let font: TextStyle = ("sans-serif", TITLE_SIZE).into_text_style(area);
    // Glyphs whose bearing matters stand alone; the text between them is one part.
    let mut parts: Vec<&str> = Vec::new();
    let mut from = 0;
    for (i, c) in text.char_indices() {
        if SPACED.contains(&c) {
            if from < i {
                parts.push(&text[from..i]);
            }
            parts.push(&text[i..i + c.len_utf8()]);
            from = i + c.len_utf8();
        }
    }
    if from < text.len() {
        parts.push(&text[from..]);
    }
    // Left edge of every part, from 0, and the whole width: a part after a space keeps
    // its advance; otherwise its ink starts two pixels after the previous part's ink.
    let mut lefts = Vec::with_capacity(parts.len());
    let (mut x, mut prev_ink): (i32, Option<i32>) = (0, None);
    let mut after_space = true;
    let mut right = 0;
    for p in &parts {
        let (w, _) = area.estimate_text_size(p, &font)?;
        let ink = ink_span(p, TITLE_SIZE);
        let left = match (prev_ink, ink) {
            (Some(prev), Some((l, _))) if !after_space => prev + 2 - l,
            _ => x,
        };
        if let Some((_, r)) = ink {
            prev_ink = Some(left + r);
        }
        after_space = p.ends_with(' ');
        lefts.push(left);
        x = left + w as i32;
        right = right.max(x).max(prev_ink.unwrap_or(0));
    }
    let (aw, _) = area.dim_in_pixel();
    let start = (aw as i32 - right) / 2;
    for (p, left) in parts.iter().zip(lefts) {
        area.draw_text(p, &font, (start + left, top))?;
    }
    Ok(())
}

/// The columns `text` inks when drawn at x = 0 in the plot font at `size`.
fn ink_span(text: &str, size: u32) -> Option<(i32, i32)> {
    let pad = 2 * size;
    let w = pad * 2 + size * text.chars().count() as u32;
    let h = size * 2;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let font: TextStyle = ("sans-serif", size).into_text_style(&root);
        root.draw_text(text, &font, (pad as i32, size as i32 / 2))
            .ok()?;
        root.present().ok()?;
    }
    let inked = |x: u32| (0..h).any(|y| buf[((y * w + x) * 3) as usize] < 200);
    let first = (0..w).find(|&x| inked(x))?;
    let last = (0..w).rev().find(|&x| inked(x))?;
    Some((first as i32 - pad as i32, last as i32 - pad as i32))
}

/// A legend's width in pixels: the line sample, the longest label, a margin.
fn legend_width<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> i32 {
    let font: TextStyle = ("sans-serif", LABEL_SIZE).into_text_style(area);
    let widest = panel
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| {
            area.estimate_text_size(&s.label, &font)
                .map_or(0, |(w, _)| w as i32)
        })
        .max();
    widest.map_or(0, |w| SAMPLE + 6 + w + 12)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    target: Target,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB::ErrorType: 'static,
{
    let pts = panel.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut lo, mut hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let (y0, y1) = y_range(lo, hi);
    let legend = legend_width(area, panel);
    draw_title(area, &panel.title, 6)?;
    // The legend sits right of the data area, outside it: it never hides a trace.
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_top(TITLE_SIZE as i32 + 16)
        .margin_right(8 + legend)
        .x_label_area_size(36)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (xs, ys) = (x1 - x0, y1 - y0);
    let fx = move |v: &f64| fmt_tick(*v, xs);
    let fy = move |v: &f64| fmt_tick(*v, ys);
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(panel.y_label.as_str())
        .x_labels(TICKS + 2)
        .y_labels(TICKS)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", LABEL_SIZE))
        .axis_desc_style(("sans-serif", 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;

    // Lines in pixels, relative to the panel: the data area's corners map the data
    // range, and every line is clipped to that rectangle.
    let plot = chart.plotting_area();
    let base = area.get_base_pixel();
    let (ax, ay) = plot.map_coordinate(&(x0, y0));
    let (bx, by) = plot.map_coordinate(&(x1, y1));
    let (ax, ay, bx, by) = (
        (ax - base.0) as f64,
        (ay - base.1) as f64,
        (bx - base.0) as f64,
        (by - base.1) as f64,
    );
    let clip = Rect {
        x0: ax.min(bx),
        x1: ax.max(bx),
        y0: ay.min(by),
        y1: ay.max(by),
    };
    let to_px = |&(x, y): &(f64, f64)| {
        (
            ax + (x - x0) / (x1 - x0) * (bx - ax),
            ay + (y - y0) / (y1 - y0) * (by - ay),
        )
    };
    // Widest first, dashed after solid: a narrower or dashed line lies on top of any it
    // coincides with, which shows around it or between its dashes.
    let mut order: Vec<&Series> = panel.series.iter().collect();
    order.sort_by_key(|s| (std::cmp::Reverse(s.width), s.dashed.is_some()));
    for s in order {
        let px: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(to_px)
            .collect();
        stroke(area, &px, s, clip, target)?;
    }

    if legend > 0 {
        let font: TextStyle = ("sans-serif", LABEL_SIZE).into_text_style(area);
        let left = clip.x1 + 12.0;
        let mut y = clip.y0 + 4.0;
        for s in panel.series.iter().filter(|s| !s.label.is_empty()) {
            let mid = y + LABEL_SIZE as f64 / 2.0;
            let sample = [(left, mid), (left + SAMPLE as f64, mid)];
            let whole = Rect {
                x0: 0.0,
                x1: f64::MAX,
                y0: 0.0,
                y1: f64::MAX,
            };
            stroke(area, &sample, s, whole, target)?;
            area.draw_text(&s.label, &font, ((left as i32) + SAMPLE + 6, y as i32 - 1))?;
            y += LABEL_SIZE as f64 + 7.0;
        }
    }
    Ok(())
}

#[derive(Clone, Copy, Debug)]
struct Rect {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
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

/// Draws one series' line (pixel coordinates relative to `area`) clipped to `r`: one
/// line through every point, dashed if the series is, `s.width` pixels wide.
fn stroke<DB: DrawingBackend>(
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
        Some(dash) => dashes(line, dash),
        None => vec![line.to_vec()],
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
    fn zero_reads_0_and_ticks_get_the_decimals_their_step_needs() {
        assert_eq!(fmt_tick(0.0, 10.0), "0");
        assert_eq!(fmt_tick(-0.0, 1.0), "0");
        assert_eq!(fmt_tick(-1e-17, 1.0), "0");
        assert_eq!(fmt_tick(-1e-9, 0.1), "0");
        assert_eq!(fmt_tick(0.5, 5.0), "0.5");
        assert_eq!(fmt_tick(-2.5, 8.0), "-2.5");
        assert_eq!(fmt_tick(200.0, 220.0), "200");
        assert_eq!(fmt_tick(3.0, 8.0), "3");
        assert_eq!(fmt_tick(0.98, 0.1), "0.98");
        assert_eq!(fmt_tick(-0.02, 0.12), "-0.02");
    }

    #[test]
    fn a_flat_signal_gets_a_range_of_distinct_ticks() {
        let (a, b) = y_range(1.0, 1.0);
        assert!(
            (a - 0.95).abs() < 1e-12 && (b - 1.05).abs() < 1e-12,
            "{a}..{b}"
        );
        let (a, b) = y_range(0.0, 0.0);
        assert!(
            (a + 0.05).abs() < 1e-12 && (b - 0.05).abs() < 1e-12,
            "{a}..{b}"
        );
        let (a, b) = y_range(-200.0, -200.0);
        assert!(
            (a + 210.0).abs() < 1e-9 && (b + 190.0).abs() < 1e-9,
            "{a}..{b}"
        );
        // Rounding noise on a constant is flat too.
        let (a, b) = y_range(1.0, 1.0 + 1e-15);
        assert!(b - a > 0.09);
        // Labels across the flat range differ.
        let span = b - a;
        let labels: Vec<String> = (0..=4)
            .map(|i| fmt_tick(a + span * i as f64 / 4.0, span))
            .collect();
        let mut unique = labels.clone();
        unique.dedup();
        assert_eq!(unique.len(), labels.len(), "{labels:?}");
        // A varying signal gets 5 % either side.
        assert_eq!(y_range(0.0, 100.0), (-5.0, 105.0));
        assert_eq!(y_range(f64::INFINITY, f64::NEG_INFINITY), (0.0, 1.0));
    }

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

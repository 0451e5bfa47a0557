//! Plots in PNG and SVG: joint torques, contact force, time stamp and fs, desired vs
//! actual joints, the approach speed towards each body region against its limits (when the
//! log has the `[pfl]` columns); overlays of several runs.

use std::fs;
use std::path::Path;
use std::sync::OnceLock;

use crate::{ReportError, Trace};
use plotters::coord::Shift;
use plotters::prelude::*;

mod approach;
mod lines;

use lines::{overlay_dash, overlay_width, stroke, Dash, Rect, Target, DASHES};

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
    /// The pieces of the line: it breaks where the log has no value (`NaN`).
    points: Vec<Vec<(f64, f64)>>,
}

pub(crate) struct Panel {
    title: String,
    y_label: String,
    series: Vec<Series>,
    /// Times (s) the x axis spans at least: the whole run, where the series may have
    /// values over only part of it.
    t_span: Option<(f64, f64)>,
}

#[derive(Clone, Copy)]
pub(crate) enum Plot {
    JointTorques,
    ContactForce,
    TimeStamp,
    Joints,
    /// Drawn only from logs with `pfl_speed_OBSTACLE` columns: no panel otherwise.
    ApproachSpeed,
}

/// The colour of series `k`, from the palette the GUI's scopes share.
fn palette(k: usize) -> RGBColor {
    let [r, g, b] = crate::palette::series_rgb(k);
    RGBColor(r, g, b)
}

/// Column `name` against time: the min–max envelope, one line but where it has no value.
fn xy(trace: &Trace, name: &str) -> Vec<Vec<(f64, f64)>> {
    trace.segments(name)
}

impl Plot {
    pub fn file_name(self) -> &'static str {
        match self {
            Plot::JointTorques => "joint_torques",
            Plot::ContactForce => "contact_force",
            Plot::TimeStamp => "time_stamp",
            Plot::Joints => "joints",
            Plot::ApproachSpeed => "approach_speed",
        }
    }

    /// Written only when [`Plot::panels`] has any: a plot of columns not every log has.
    pub fn optional(self) -> bool {
        matches!(self, Plot::ApproachSpeed)
    }

    /// The plot's panels for `runs` (one run, or the runs overlaid); none if the logs lack
    /// its columns.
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
                t_span: None,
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
                    t_span: None,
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
                    t_span: None,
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
                t_span: None,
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
                    t_span: None,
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
            Plot::ApproachSpeed => approach::panels(runs),
            Plot::Joints => joints
                .iter()
                .enumerate()
                .map(|(j, name)| Panel {
                    title: format!("{name}: desired vs actual"),
                    y_label: "rad".into(),
                    t_span: None,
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

const TITLE_SIZE: u32 = 20;
const LABEL_SIZE: u32 = 13;
/// Pixels of the legend's line sample, and the gap before its text.
const SAMPLE: i32 = 24;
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
    let pts = panel.series.iter().flat_map(|s| s.points.iter().flatten());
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
    if let Some((a, b)) = panel.t_span.filter(|(a, b)| a.is_finite() && b.is_finite()) {
        (x0, x1) = (x0.min(a), x1.max(b));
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
        for piece in &s.points {
            let px: Vec<(f64, f64)> = piece
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(to_px)
                .collect();
            stroke(area, &px, s, clip, target)?;
        }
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
}

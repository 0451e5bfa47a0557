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

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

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
                PALETTE[joint % 8]
            } else {
                PALETTE[run % 8]
            }
        };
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
                        color: PALETTE[k % 8],
                        width: 2,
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
                            color: PALETTE[k % 8],
                            width: 2,
                            points: xy(r.trace, "s"),
                        })
                        .chain(single.then(|| Series {
                            label: "t".into(),
                            color: PALETTE[7],
                            width: 1,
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
                            color: PALETTE[k % 8],
                            width: 2,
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
                            width: 1,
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
                            label: "qd (desired)".into(),
                            color: PALETTE[7],
                            width: 1,
                            points: xy(runs[0].trace, &format!("qd_{name}")),
                        },
                        Series {
                            label: "q (actual)".into(),
                            color: colour(0, j),
                            width: 2,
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
        draw(&root, panels, cols).map_err(|e| ReportError::plot(&png_path, e))?;
        root.present()
            .map_err(|e| ReportError::plot(&png_path, e))?;
    }
    encode_png(&png_path, &buf, w, h)?;

    let svg_path = dir.join(format!("{name}.svg"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        draw(&root, panels, cols).map_err(|e| ReportError::plot(&svg_path, e))?;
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

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
    cols: usize,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let rows = panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in panels.iter().zip(areas) {
        draw_panel(&area, panel).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB::ErrorType: 'static,
{
    let pts = panel.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let margin = ((y1 - y0) * 0.05).max(1e-6 * y1.abs().max(1.0));
    let (y0, y1) = (y0 - margin, y1 + margin);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let mut any_label = false;
    for s in &panel.series {
        let style = ShapeStyle::from(&s.color).stroke_width(s.width);
        let drawn = chart.draw_series(LineSeries::new(s.points.iter().copied(), style))?;
        if !s.label.is_empty() {
            any_label = true;
            let c = s.color;
            drawn.label(s.label.as_str()).legend(move |(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 18, y)],
                    ShapeStyle::from(&c).stroke_width(2),
                )
            });
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}

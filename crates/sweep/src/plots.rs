//! The page's plots, in SVG: a metric against one axis, a heatmap over two, and the
//! trade-off scatter. Axes of the sweep are categorical (their values in file order, a
//! vector shown as `[x, y, z]`), so any field sweeps the same way.

use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;

use crate::SweepError;

/// A metric against one axis: the mean at each value, and every case.
pub struct Line {
    pub x_labels: Vec<String>,
    pub mean: Vec<Option<f64>>,
    /// (value index, metric).
    pub points: Vec<(usize, f64)>,
}

/// A metric over two axes: `values[j][i]` at x value i, y value j (None: no case).
pub struct Heat {
    pub x_labels: Vec<String>,
    pub y_labels: Vec<String>,
    pub values: Vec<Vec<Option<f64>>>,
}

pub struct Point {
    pub label: String,
    pub x: f64,
    pub y: f64,
}

const BLUE: RGBColor = RGBColor(31, 119, 180);

/// The viridis colour scale (dark blue at 0 to yellow at 1), linear between five of its
/// published stops: perceptually even and readable in grey.
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Registers the plot font once (Ubuntu Light shipped in a crate, as the run plots do), so
/// text is laid out without any system font.
fn ensure_font() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Other(format!("{}: cannot draw the plot: {e}", path.display()))
}

fn save(path: &Path, svg: String) -> Result<(), SweepError> {
    std::fs::write(path, svg)
        .map_err(|e| SweepError::Other(format!("cannot write {}: {e}", path.display())))
}

/// Range of `ys` with a margin; a flat series gets ±1.
fn y_range(ys: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 1.0, hi + 1.0);
    }
    let m = 0.08 * (hi - lo);
    (lo - m, hi + m)
}

fn category(labels: &[String], x: f64) -> String {
    let i = x.round();
    if (x - i).abs() > 1e-6 || i < 0.0 {
        return String::new();
    }
    labels.get(i as usize).cloned().unwrap_or_default()
}

pub fn line_plot(path: &Path, title: &str, axis: &str, line: &Line) -> Result<(), SweepError> {
    ensure_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        let n = line.x_labels.len();
        let (lo, hi) = y_range(line.points.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..(n as f64 - 0.5), lo..hi)
            .map_err(|e| plot_err(path, e))?;
        chart
            .configure_mesh()
            .x_desc(axis)
            .x_labels(n.min(20) * 2 + 1)
            .x_label_formatter(&|x| category(&line.x_labels, *x))
            .disable_x_mesh()
            .draw()
            .map_err(|e| plot_err(path, e))?;
        chart
            .draw_series(
                line.points
                    .iter()
                    .map(|(i, y)| Circle::new((*i as f64, *y), 3, BLUE.mix(0.35).filled())),
            )
            .map_err(|e| plot_err(path, e))?;
        let mean: Vec<(f64, f64)> = line
            .mean
            .iter()
            .enumerate()
            .filter_map(|(i, m)| m.map(|m| (i as f64, m)))
            .collect();
        chart
            .draw_series(LineSeries::new(mean.clone(), BLUE.stroke_width(2)))
            .map_err(|e| plot_err(path, e))?;
        chart
            .draw_series(mean.iter().map(|p| Circle::new(*p, 5, BLUE.filled())))
            .map_err(|e| plot_err(path, e))?;
        root.present().map_err(|e| plot_err(path, e))?;
    }
    save(path, svg)
}

pub fn heatmap(
    path: &Path,
    title: &str,
    x_axis: &str,
    y_axis: &str,
    heat: &Heat,
) -> Result<(), SweepError> {
    ensure_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 620)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        let (nx, ny) = (heat.x_labels.len(), heat.y_labels.len());
        let all: Vec<f64> = heat.values.iter().flatten().flatten().copied().collect();
        let lo = all.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let caption = if all.is_empty() {
            title.to_string()
        } else {
            format!("{title}: dark {lo:.3} … light {hi:.3}")
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(110)
            .build_cartesian_2d(-0.5..(nx as f64 - 0.5), -0.5..(ny as f64 - 0.5))
            .map_err(|e| plot_err(path, e))?;
        chart
            .configure_mesh()
            .x_desc(x_axis)
            .y_desc(y_axis)
            .x_labels(nx.min(20) * 2 + 1)
            .y_labels(ny.min(20) * 2 + 1)
            .x_label_formatter(&|x| category(&heat.x_labels, *x))
            .y_label_formatter(&|y| category(&heat.y_labels, *y))
            .disable_mesh()
            .draw()
            .map_err(|e| plot_err(path, e))?;
        let mut cells = Vec::new();
        for (j, row) in heat.values.iter().enumerate() {
            for (i, v) in row.iter().enumerate() {
                let Some(v) = v else { continue };
                let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                let color = viridis(t);
                let (x, y) = (i as f64, j as f64);
                cells.push(Rectangle::new(
                    [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                    color.filled(),
                ));
            }
        }
        chart.draw_series(cells).map_err(|e| plot_err(path, e))?;
        // The value in each cell, for reading it without the colour scale.
        let texts: Vec<Text<'_, (f64, f64), String>> = heat
            .values
            .iter()
            .enumerate()
            .flat_map(|(j, row)| {
                row.iter().enumerate().filter_map(move |(i, v)| {
                    v.map(|v| {
                        Text::new(
                            format!("{v:.3}"),
                            (i as f64 - 0.2, j as f64),
                            ("sans-serif", 13).into_font().color(&RED),
                        )
                    })
                })
            })
            .collect();
        chart.draw_series(texts).map_err(|e| plot_err(path, e))?;
        root.present().map_err(|e| plot_err(path, e))?;
    }
    save(path, svg)
}

pub fn scatter(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    points: &[Point],
) -> Result<(), SweepError> {
    ensure_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        let (xlo, xhi) = y_range(points.iter().map(|p| p.x));
        let (ylo, yhi) = y_range(points.iter().map(|p| p.y));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(xlo.min(0.0)..xhi.max(1.0), ylo.min(0.0)..yhi)
            .map_err(|e| plot_err(path, e))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(|e| plot_err(path, e))?;
        chart
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new((p.x, p.y), 5, BLUE.filled())),
            )
            .map_err(|e| plot_err(path, e))?;
        chart
            .draw_series(
                points.iter().map(|p| {
                    Text::new(p.label.clone(), (p.x, p.y), ("sans-serif", 14).into_font())
                }),
            )
            .map_err(|e| plot_err(path, e))?;
        root.present().map_err(|e| plot_err(path, e))?;
    }
    save(path, svg)
}

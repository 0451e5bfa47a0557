//! A run's outputs: `log.csv`, `summary.json`, the effective `scenario.toml`, and plots in
//! PNG and SVG (joint torques, contact force, time stamp and fs, desired vs actual joints);
//! for a comparison of two runs, overlay plots and a Markdown table.
//!
//! Everything is written into a staging folder beside the output folder and moved into
//! place only when complete, so a failure never leaves half-written files behind.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::log::Log;
use crate::runner::{SimError, Simulation, Summary};
use crate::scenario::Scenario;

fn io_err(path: &Path, e: impl std::fmt::Display) -> SimError {
    SimError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes into a fresh staging folder with `fill`, then moves every entry into `out`
/// (created if missing; existing entries of the same name are replaced). On error the
/// staging folder is removed and `out` is untouched.
pub fn write_atomically(
    out: &Path,
    fill: impl FnOnce(&Path) -> Result<(), SimError>,
) -> Result<(), SimError> {
    if out.exists() && !out.is_dir() {
        return Err(io_err(out, "exists and is not a folder"));
    }
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent).map_err(|e| io_err(&parent, e))?;
    let stamp = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let staging = parent.join(format!(".{name}.partial-{}-{stamp}", std::process::id()));
    fs::create_dir(&staging).map_err(|e| io_err(&staging, e))?;
    let result = fill(&staging).and_then(|()| move_into(&staging, out));
    let _ = fs::remove_dir_all(&staging);
    result
}

fn move_into(staging: &Path, out: &Path) -> Result<(), SimError> {
    if !out.exists() {
        return fs::rename(staging, out).map_err(|e| io_err(out, e));
    }
    let entries = fs::read_dir(staging).map_err(|e| io_err(staging, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| io_err(staging, e))?;
        let target = out.join(entry.file_name());
        if target.is_dir() {
            fs::remove_dir_all(&target).map_err(|e| io_err(&target, e))?;
        }
        fs::rename(entry.path(), &target).map_err(|e| io_err(&target, e))?;
    }
    Ok(())
}

/// Writes one run's outputs into `dir` (atomically, see [`write_atomically`]).
pub fn write_run(dir: &Path, sim: &Simulation) -> Result<(), SimError> {
    let summary = sim.summary();
    write_atomically(dir, |stage| {
        write_run_files(stage, sim.scenario(), sim.log(), &summary)
    })
}

/// The files of one run, written directly into `dir` (which must exist).
pub fn write_run_files(
    dir: &Path,
    scenario: &Scenario,
    log: &Log,
    summary: &Summary,
) -> Result<(), SimError> {
    write_csv(&dir.join("log.csv"), log)?;
    let json = serde_json::to_string_pretty(summary).expect("a summary serialises");
    let path = dir.join("summary.json");
    fs::write(&path, json + "\n").map_err(|e| io_err(&path, e))?;
    let path = dir.join("scenario.toml");
    let text = format!(
        "# The effective scenario of this run (from {}, with overrides applied).\n{}",
        scenario.source_name(),
        scenario.to_toml_string()
    );
    fs::write(&path, text).map_err(|e| io_err(&path, e))?;
    let runs = [Run { label: "", log }];
    for plot in [
        Plot::JointTorques,
        Plot::ContactForce,
        Plot::TimeStamp,
        Plot::Joints,
    ] {
        save_plot(dir, plot.file_name(), &plot.panels(&runs))?;
    }
    Ok(())
}

/// `log.csv`: a header of column names, one row per logged tick.
pub fn write_csv(path: &Path, log: &Log) -> Result<(), SimError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| io_err(path, e))?;
    w.write_record(log.columns()).map_err(|e| io_err(path, e))?;
    for i in 0..log.rows() {
        w.serialize(log.row(i)).map_err(|e| io_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

/// Markdown table comparing two summaries (scaling off vs on).
pub fn comparison_table(off: &Summary, on: &Summary) -> String {
    let opt = |v: Option<f64>| v.map_or("none".to_string(), |t| format!("{t:.3}"));
    let peak = |s: &Summary| s.peak_abs_torque.iter().cloned().fold(0.0, f64::max);
    let rows: Vec<(&str, String, String)> = vec![
        (
            "peak contact force (N)",
            format!("{:.1}", off.peak_contact_force),
            format!("{:.1}", on.peak_contact_force),
        ),
        (
            "final contact force (N)",
            format!("{:.1}", off.final_contact_force),
            format!("{:.1}", on.final_contact_force),
        ),
        (
            "first contact time (s)",
            opt(off.first_contact_time),
            opt(on.first_contact_time),
        ),
        (
            "final time stamp (s)",
            format!("{:.3}", off.final_time_stamp),
            format!("{:.3}", on.final_time_stamp),
        ),
        (
            "final fs",
            format!("{:.3}", off.final_fs),
            format!("{:.3}", on.final_fs),
        ),
        (
            "largest peak abs torque (N·m)",
            format!("{:.2}", peak(off)),
            format!("{:.2}", peak(on)),
        ),
        (
            "final joint error ‖q − q1‖ (rad)",
            format!("{:.4}", off.final_joint_error),
            format!("{:.4}", on.final_joint_error),
        ),
        (
            "simulated time (s)",
            format!("{:.3}", off.sim_duration),
            format!("{:.3}", on.sim_duration),
        ),
        (
            "wall time of the loop (s)",
            format!("{:.3}", off.wall_time_s),
            format!("{:.3}", on.wall_time_s),
        ),
    ];
    let w0 = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let w1 = rows
        .iter()
        .map(|r| r.1.len())
        .max()
        .unwrap_or(0)
        .max("scaling off".len());
    let w2 = rows
        .iter()
        .map(|r| r.2.len())
        .max()
        .unwrap_or(0)
        .max("scaling on".len());
    let pad = |s: &str, w: usize| format!("{s}{}", " ".repeat(w.saturating_sub(s.chars().count())));
    let mut t = format!(
        "| {} | {} | {} |\n|{}|{}|{}|\n",
        pad("", w0),
        pad("scaling off", w1),
        pad("scaling on", w2),
        "-".repeat(w0 + 2),
        "-".repeat(w1 + 2),
        "-".repeat(w2 + 2)
    );
    for (name, a, b) in rows {
        t.push_str(&format!(
            "| {} | {} | {} |\n",
            pad(name, w0),
            pad(&a, w1),
            pad(&b, w2)
        ));
    }
    t
}

/// Writes a comparison into `dir` (atomically): `scaling_off/` and `scaling_on/` with each
/// run's outputs, overlay plots and `comparison.md`. Returns the table.
pub fn write_comparison(dir: &Path, off: &Simulation, on: &Simulation) -> Result<String, SimError> {
    let (s_off, s_on) = (off.summary(), on.summary());
    let table = comparison_table(&s_off, &s_on);
    write_atomically(dir, |stage| {
        for (name, sim, summary) in [("scaling_off", off, &s_off), ("scaling_on", on, &s_on)] {
            let sub = stage.join(name);
            fs::create_dir(&sub).map_err(|e| io_err(&sub, e))?;
            write_run_files(&sub, sim.scenario(), sim.log(), summary)?;
        }
        let runs = [
            Run {
                label: "scaling off",
                log: off.log(),
            },
            Run {
                label: "scaling on",
                log: on.log(),
            },
        ];
        for plot in [Plot::ContactForce, Plot::TimeStamp, Plot::JointTorques] {
            save_plot(
                stage,
                &format!("compare_{}", plot.file_name()),
                &plot.panels(&runs),
            )?;
        }
        let md = format!(
            "# Scaling off vs on\n\nScenario: `{}`. Overlay plots: `compare_contact_force`, \
             `compare_time_stamp`, `compare_joint_torques` (PNG and SVG); each run's log, \
             summary and plots are in `scaling_off/` and `scaling_on/`.\n\n{table}",
            on.scenario().source_name()
        );
        let path = stage.join("comparison.md");
        fs::write(&path, md).map_err(|e| io_err(&path, e))
    })?;
    Ok(table)
}

// ---------------------------------------------------------------------------------------
// Plots

/// One run's log with the label it gets in a legend (empty for a single run).
struct Run<'a> {
    label: &'a str,
    log: &'a Log,
}

struct Series {
    label: String,
    color: RGBColor,
    width: u32,
    points: Vec<(f64, f64)>,
}

struct Panel {
    title: String,
    y_label: String,
    series: Vec<Series>,
}

#[derive(Clone, Copy)]
enum Plot {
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

/// Points of column `name` against time.
fn xy(log: &Log, name: &str) -> Vec<(f64, f64)> {
    match (log.column_index("t"), log.column_index(name)) {
        (Some(t), Some(c)) => log.column(t).zip(log.column(c)).collect(),
        _ => Vec::new(),
    }
}

impl Plot {
    fn file_name(self) -> &'static str {
        match self {
            Plot::JointTorques => "joint_torques",
            Plot::ContactForce => "contact_force",
            Plot::TimeStamp => "time_stamp",
            Plot::Joints => "joints",
        }
    }

    fn panels(self, runs: &[Run]) -> Vec<Panel> {
        let joints = runs[0].log.joint_names();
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
                        points: xy(r.log, "normal_force"),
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
                            points: xy(r.log, "s"),
                        })
                        .chain(single.then(|| Series {
                            label: "t".into(),
                            color: PALETTE[7],
                            width: 1,
                            points: xy(runs[0].log, "t"),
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
                            points: xy(r.log, "fs"),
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
                        points: xy(runs[0].log, &format!("u_{name}")),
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
                            points: xy(r.log, &format!("u_{name}")),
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
                            points: xy(runs[0].log, &format!("qd_{name}")),
                        },
                        Series {
                            label: "q (actual)".into(),
                            color: colour(0, j),
                            width: 2,
                            points: xy(runs[0].log, &format!("q_{name}")),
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
fn save_plot(dir: &Path, name: &str, panels: &[Panel]) -> Result<(), SimError> {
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
        draw(&root, panels, cols).map_err(|e| io_err(&png_path, e))?;
        root.present().map_err(|e| io_err(&png_path, e))?;
    }
    encode_png(&png_path, &buf, w, h)?;

    let svg_path = dir.join(format!("{name}.svg"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        draw(&root, panels, cols).map_err(|e| io_err(&svg_path, e))?;
        root.present().map_err(|e| io_err(&svg_path, e))?;
    }
    fs::write(&svg_path, svg).map_err(|e| io_err(&svg_path, e))
}

fn encode_png(path: &Path, rgb: &[u8], w: u32, h: u32) -> Result<(), SimError> {
    let file = fs::File::create(path).map_err(|e| io_err(path, e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| io_err(path, e))?;
    writer.write_image_data(rgb).map_err(|e| io_err(path, e))?;
    writer.finish().map_err(|e| io_err(path, e))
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

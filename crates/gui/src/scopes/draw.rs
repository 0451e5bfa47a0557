//! Drawing the scope slots: a header (the slot's chooser and its warnings), a legend row
//! above the data (so nothing covers the newest ticks at the right), and the plot with
//! 1–2–5 ticks, per-pixel envelopes and wheel zoom.

use std::cell::{Cell, RefCell};

use eframe::egui::{self, Color32, RichText, Vec2};
use egui_plot::{AxisHints, GridInput, GridMark, HLine, Line, LineStyle, Plot, PlotPoints};

use super::kinds::{self, ScopeKind, Series, Source};
use super::limits::{limit_color, threshold_color, ForceLimit};
use super::overlay_run::{self, OverlayRun};
use super::readout;
use super::reduce::{self, ALTERNATION_WINDOW};
use super::{ScopeData, ScopeView, MAX_SLOTS};

/// The replay cursor's line, the colour of the timeline's "replay" label.
pub const CURSOR_COLOR: Color32 = Color32::from_rgb(240, 200, 90);

/// Height of a slot's header: its chooser and warning (points).
const HEADER_HEIGHT: f32 = 22.0;
/// Height kept under the plots for the readout (points): two lines of `ui`'s monospace
/// text (the hover line and the first scope's peaks), three once a cursor is set (their
/// times and Δt, on the row of the "clear cursors" button). It wraps and scrolls when it
/// holds more: a single 18 point line was cut at 1024×640.
pub(super) fn readout_height(ui: &egui::Ui, cursors: [Option<f64>; 2]) -> f32 {
    let row = ui.text_style_height(&egui::TextStyle::Monospace) + READOUT_SPACING;
    if cursors.iter().any(Option::is_some) {
        let button = ui.spacing().interact_size.y + READOUT_SPACING;
        2.0 * row + button.max(row) + 1.0
    } else {
        2.0 * row + 1.0
    }
}

/// Space between the readout's lines (points).
pub(super) const READOUT_SPACING: f32 = 1.0;
/// Labelled ticks at least this far apart (points): time labels are wider than values.
const X_TICK_SPACING: f64 = 50.0;
const Y_TICK_SPACING: f64 = 22.0;
/// egui_plot's default `grid_spacing.min`: `GridInput::base_step_size` spans this (points).
const GRID_MIN_SPACING: f64 = 8.0;

/// What the slot's live settings add: joint names and the scaling's thresholds (N·m).
pub struct Context<'a> {
    pub joint_names: &'a [String],
    pub tau_low: f64,
    pub tau_stop: f64,
    /// The timeline's replay cursor (s): marked on every scope, which then shows the window
    /// around it instead of the newest ticks.
    pub cursor: Option<f64>,
    /// The ISO/TS 15066 limits of the body-region obstacles (from their verdicts), drawn
    /// on the force scope: fn is the largest normal force of the obstacles the verdicts
    /// judge, so it is read against them.
    pub force_limits: Vec<ForceLimit>,
    /// The body regions `[pfl]` follows (the approach scope's series), in order.
    pub regions: &'a [String],
    /// The run drawn faintly beside the live one, if any.
    pub overlay: Option<&'a std::sync::Arc<OverlayRun>>,
}

/// The zoom a wheel turn asks for: plain wheel zooms time, Shift+wheel the value axis
/// (egui turns a Shift+wheel into a horizontal scroll, so both components count). The
/// factor divides the visible range: scrolling up (positive) zooms in.
pub fn wheel_zoom(scroll: Vec2, shift: bool) -> Option<Vec2> {
    let amount = scroll.x + scroll.y;
    if amount == 0.0 || !amount.is_finite() {
        return None;
    }
    let f = (amount / 200.0).exp();
    Some(if shift {
        Vec2::new(1.0, f)
    } else {
        Vec2::new(f, 1.0)
    })
}

/// Draws the chosen scopes side by side in `ui`, then the hover readout. Unless the user
/// zoomed or panned the time axis, it shows the chosen window ending at the newest tick.
pub fn show(ui: &mut egui::Ui, data: &ScopeData, view: &mut ScopeView, cx: &Context<'_>) {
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
    let (x0, x1) = match cx.cursor {
        // The same span, slid to hold the cursor in its middle, within the record.
        Some(c) if c < x0 || c > x1 || view.window.is_some() => {
            let half = 0.5 * (x1 - x0);
            let lo = (c - half).max(t_start.min(x0));
            (lo, lo + 2.0 * half)
        }
        _ => (x0, x1),
    };

    // A wheel turn over a scope is seen before any scope is drawn, so no scope of this
    // frame pins the (linked) time axis back to the window the zoom just left.
    let (scroll, shift, pointer) = ui.input(|i| {
        (
            i.smooth_scroll_delta,
            i.modifiers.shift,
            i.pointer.hover_pos(),
        )
    });
    let over = pointer.and_then(|p| {
        view.drawn.plot_rects.iter().position(|r| {
            egui::Rect::from_min_max(egui::pos2(r[0], r[1]), egui::pos2(r[2], r[3])).contains(p)
        })
    });
    let zoom = over.and_then(|_| wheel_zoom(scroll, shift));
    if let (Some(k), Some(z)) = (over, zoom) {
        if z.x != 1.0 {
            view.held = true;
        } else if let Some(y) = view.y_zoomed.get_mut(k) {
            *y = true;
        }
    }

    // A scenario without body regions has no approach to show (one was loaded after the
    // slot was chosen): the slot goes back to the torques.
    if cx.regions.is_empty() {
        for k in view.slots.iter_mut().filter(|k| **k == ScopeKind::Approach) {
            *k = ScopeKind::Torques;
        }
    }
    let n = view.slots.len().clamp(1, MAX_SLOTS);
    let spacing = ui.spacing().item_spacing.x;
    let width = ui.available_width();
    let each = ((width - (n as f32 - 1.0) * spacing) / n as f32).max(120.0);
    let panel_height = ui.available_height();
    let ppp = ui.ctx().pixels_per_point();
    let link = egui::Id::unique("scope-time-axis");
    let (prefix, short) = kinds::short_names(cx.joint_names);

    let mut drawn = super::Drawn::default();
    let mut reset = false;
    let mut panned = false;
    let mut hovered = None;
    let mut clicked = None;
    // Each slot's peaks in view (t, value) of its live series and of the overlaid ones.
    let mut slot_peaks = Vec::with_capacity(n);
    let mut caches = std::mem::take(&mut view.overlay_cache);
    caches.resize_with(n, Default::default);
    let cursors = view.cursors;
    ui.horizontal_top(|ui| {
        for (slot, cache) in caches.iter_mut().enumerate() {
            let kind = view.slots[slot];
            let series = kinds::series(kind, data, cx.joint_names, cx.regions);
            let overlaid = cx
                .overlay
                .map_or_else(Vec::new, |run| overlay_run::matched(run, &series));
            // s (s) grows with the run while fs stays in 0..1: fs is drawn times a 1–2–5
            // factor reaching s's largest value, and read on its own axis at the right.
            let fs_scale = if kind == ScopeKind::TimeStamp {
                fs_scale(data)
            } else {
                1.0
            };
            let range = data.range(
                if view.held { f64::NEG_INFINITY } else { x0 },
                if view.held { f64::INFINITY } else { x1 },
            );
            let flagged: Vec<String> = series
                .iter()
                .enumerate()
                .filter(|(_, s)| !s.reference)
                .filter(|(_, s)| {
                    reduce::alternates(|i| s.source.at(i), data.len(), ALTERNATION_WINDOW)
                })
                .map(|(j, s)| legend_name(kind, j, s, &short))
                .collect();
            let joint_kind = is_joint_kind(kind);
            let flag = (!flagged.is_empty()).then(|| {
                format!(
                    "{}{} {} every tick (2-tick cycle)",
                    if flagged.len() > 1 || !joint_kind {
                        ""
                    } else {
                        &prefix
                    },
                    flagged.join(", "),
                    if flagged.len() > 1 {
                        "alternate"
                    } else {
                        "alternates"
                    }
                )
            });
            ui.vertical(|ui| {
                ui.set_width(each);
                ui.set_max_width(each);
                ui.allocate_ui(egui::vec2(each, HEADER_HEIGHT), |ui| {
                    ui.horizontal(|ui| {
                        let mut chosen = kind;
                        egui::ComboBox::from_id_salt(("scope-kind", slot))
                            .selected_text(kind.title())
                            .width((each * 0.45).min(170.0))
                            .show_ui(ui, |ui| {
                                for k in ScopeKind::offered(cx.regions.len()) {
                                    ui.selectable_value(&mut chosen, k, k.title());
                                }
                            });
                        if chosen != kind {
                            view.slots[slot] = chosen;
                            if let Some(y) = view.y_zoomed.get_mut(slot) {
                                *y = false;
                            }
                        }
                        if let Some(f) = &flag {
                            ui.add(
                                egui::Label::new(
                                    RichText::new(format!("2-tick cycle: {}", flagged.join(" ")))
                                        .color(Color32::from_rgb(240, 190, 80))
                                        .size(12.0),
                                )
                                .truncate(),
                            )
                            .on_hover_text(format!(
                                "{f}: the signal flips direction at (almost) every control \
                                 tick; each pixel column is drawn from its min to its max"
                            ));
                        }
                    });
                });
                if let Some(f) = flag {
                    drawn.flags.push(f);
                }
                let legend = ui
                    .horizontal_wrapped(|ui| {
                        ui.spacing_mut().item_spacing.x = 6.0;
                        if kind == ScopeKind::TauExtNorm {
                            legend_entry(ui, "tau_low", threshold_color(false), true);
                            legend_entry(ui, "tau_stop", threshold_color(true), true);
                        }
                        if kind == ScopeKind::NormalForce {
                            for l in &cx.force_limits {
                                legend_entry(ui, &l.label, limit_color(l.transient), true);
                            }
                        }
                        for (j, s) in series.iter().enumerate() {
                            if s.reference && kind == ScopeKind::Positions {
                                continue;
                            }
                            legend_entry(
                                ui,
                                &legend_name(kind, j, s, &short),
                                s.color,
                                s.reference,
                            );
                        }
                        if let (Some(run), false) = (cx.overlay, overlaid.is_empty()) {
                            if joint_kind {
                                // One entry for the joints' faint lines, not seven more.
                                legend_entry(
                                    ui,
                                    &format!("joints (overlay: {})", run.name),
                                    overlay_run::faint(Color32::from_gray(220)),
                                    false,
                                );
                            } else {
                                for &(j, _) in &overlaid {
                                    let s = &series[j];
                                    legend_entry(
                                        ui,
                                        &overlay_name(kind, j, s, &short, &run.name),
                                        overlay_run::faint(s.color),
                                        s.reference,
                                    );
                                }
                            }
                        }
                    })
                    .response
                    .rect;
                drawn.legend_rects.push(rect4(legend));

                // What the header and legend left of the panel, less the axis labels'
                // and the readout's room.
                let used = ui.min_rect().height();
                let plot_height =
                    (panel_height - used - readout_height(ui, cursors) - 8.0).max(60.0);
                let y_zoomed = view.y_zoomed.get(slot).copied().unwrap_or(false);
                let x_ticks = RefCell::new(Vec::new());
                let y_ticks = RefCell::new(Vec::new());
                let fs_ticks = RefCell::new(Vec::new());
                let x_major = Cell::new(0.0);
                let y_major = Cell::new(0.0);
                let held = view.held;
                let response = Plot::new(("scope", slot))
                    .width(each)
                    .height(plot_height)
                    .link_axis(link, [true, false])
                    .link_cursor(link, [true, false])
                    .allow_zoom(false)
                    .allow_scroll(false)
                    .allow_double_click_reset(false)
                    .x_grid_spacer(|g| grid(g, X_TICK_SPACING, &x_major))
                    .y_grid_spacer(|g| grid(g, Y_TICK_SPACING, &y_major))
                    // Labels at full strength from the tick spacing on (egui_plot fades
                    // them in between its label_spacing bounds, which made them dim).
                    .custom_x_axes(vec![AxisHints::new_x()
                        .label("t (s)")
                        .label_spacing(30.0..=X_TICK_SPACING as f32 - 5.0)
                        .formatter(|m, _| label(m, &x_major, &x_ticks))])
                    .custom_y_axes(y_axes(fs_scale, &y_major, &y_ticks, &fs_ticks))
                    .show(ui, |p| {
                        let bounds = p.plot_bounds();
                        if p.response().hovered() {
                            if let Some(z) = zoom {
                                p.zoom_bounds_around_hovered(z);
                            }
                        }
                        let (a, b) = if held {
                            (bounds.min()[0], bounds.max()[0])
                        } else {
                            p.set_plot_bounds_x(x0..=x1);
                            (x0, x1)
                        };
                        p.set_auto_bounds([false, !y_zoomed]);
                        let visible = data.range(a, b);
                        // One envelope column per physical pixel of this frame's data
                        // rectangle (egui_plot lays it out before calling us), so a
                        // column never spans two pixels' worth of ticks, and the pixel
                        // grid the columns are drawn on.
                        let frame = p.response().rect;
                        let columns = ((frame.width() * ppp) as usize).clamp(50, 4000);
                        let grid = reduce::PixelGrid::new(
                            a,
                            b,
                            frame.min.x as f64,
                            frame.max.x as f64,
                            ppp as f64,
                        );
                        if kind == ScopeKind::TauExtNorm {
                            for (stop, y) in [(false, cx.tau_low), (true, cx.tau_stop)] {
                                p.hline(
                                    HLine::new(if stop { "tau_stop" } else { "tau_low" }, y)
                                        .color(threshold_color(stop))
                                        .style(LineStyle::dashed_dense())
                                        .allow_hover(false),
                                );
                            }
                        }
                        if kind == ScopeKind::NormalForce {
                            for l in &cx.force_limits {
                                p.hline(
                                    HLine::new(l.label.clone(), l.newtons)
                                        .color(limit_color(l.transient))
                                        .style(LineStyle::dashed_loose())
                                        .width(1.5)
                                        .allow_hover(false),
                                );
                                // Its label on the line, at the left end (the newest
                                // ticks are at the right).
                                p.text(
                                    egui_plot::Text::new(
                                        l.label.clone(),
                                        egui_plot::PlotPoint::new(a, l.newtons),
                                        RichText::new(&l.label)
                                            .size(11.0)
                                            .color(limit_color(l.transient)),
                                    )
                                    .anchor(egui::Align2::LEFT_BOTTOM)
                                    .allow_hover(false),
                                );
                            }
                        }
                        let mut overlay_traces = Vec::new();
                        let mut overlay_peaks = Vec::new();
                        if let (Some(run), false) = (cx.overlay, overlaid.is_empty()) {
                            let key = overlay_run::CacheKey {
                                run: run.id,
                                kind,
                                span: [a, b],
                                columns,
                                grid,
                                fs_scale,
                            };
                            let sources: Vec<(Source<'_>, f64)> = (overlaid.iter())
                                .map(|&(j, src)| {
                                    let fs = series[j].name == "fs";
                                    (src, if fs { fs_scale } else { 1.0 })
                                })
                                .collect();
                            let (rows, reduced) = cache.traces(run, key, &sources);
                            for (&(j, src), (points, width)) in overlaid.iter().zip(reduced) {
                                overlay_peaks.push(readout::peak_from_trace(
                                    points,
                                    *width,
                                    &run.t,
                                    &src,
                                    rows.clone(),
                                ));
                                let s = &series[j];
                                let name = overlay_name(kind, j, s, &short, &run.name);
                                draw_points(
                                    p,
                                    &name,
                                    points.clone(),
                                    overlay_run::faint(s.color),
                                    s.reference,
                                );
                                if !joint_kind {
                                    overlay_traces.push((name, points.clone()));
                                }
                            }
                        }
                        let mut traces = Vec::new();
                        let mut peaks = Vec::with_capacity(series.len());
                        for s in &series {
                            let scale = if s.name == "fs" { fs_scale } else { 1.0 };
                            let (points, width) = draw_series(
                                p,
                                data,
                                s,
                                visible.clone(),
                                (a, b),
                                (columns, grid),
                                scale,
                            );
                            peaks.push(readout::peak_from_trace(
                                &points,
                                width,
                                &data.t,
                                &s.source,
                                visible.clone(),
                            ));
                            // Kept for the window tests; the joint scopes' are not (seven
                            // series of thousands of points copied every frame).
                            if !joint_kind {
                                traces.push((s.name.clone(), points));
                            }
                        }
                        if let Some(c) = cx.cursor {
                            p.vline(
                                egui_plot::VLine::new("replay cursor", c)
                                    .color(CURSOR_COLOR)
                                    .width(1.5)
                                    .allow_hover(false),
                            );
                        }
                        super::readout_ui::draw_cursors(p, cursors);
                        let r = p.response();
                        let pointer = p.pointer_coordinate().map(|c| c.x);
                        (
                            (traces, overlay_traces, (peaks, overlay_peaks)),
                            (b - a) / columns as f64,
                            r.hovered().then_some(pointer).flatten(),
                            r.double_clicked(),
                            r.dragged(),
                            r.clicked().then_some(pointer).flatten(),
                        )
                    });
                let _ = range;
                let ((traces, overlay_traces, peaks), width, hover, double, drag, click) =
                    response.inner;
                slot_peaks.push(peaks);
                drawn.traces.push(traces);
                drawn.overlay_traces.push(overlay_traces);
                clicked = clicked.or(click);
                drawn.limits.push(match kind {
                    ScopeKind::NormalForce => (cx.force_limits.iter())
                        .map(|l| (l.label.clone(), l.newtons))
                        .collect(),
                    ScopeKind::TauExtNorm => vec![
                        ("tau_low".to_string(), cx.tau_low),
                        ("tau_stop".to_string(), cx.tau_stop),
                    ],
                    _ => Vec::new(),
                });
                drawn.column_widths.push(width);
                hovered = hovered.or(hover);
                reset |= double;
                panned |= drag;
                drawn
                    .plot_rects
                    .push(rect4(response.transform.frame().to_owned()));
                let b = response.transform.bounds();
                drawn.x_ranges.push([b.min()[0], b.max()[0]]);
                drawn.y_ranges.push([b.min()[1], b.max()[1]]);
                drawn.x_ticks.push(distinct(x_ticks.into_inner()));
                drawn.y_ticks.push(distinct(y_ticks.into_inner()));
                drawn.fs_ticks.push(distinct(fs_ticks.into_inner()));
            });
        }
    });
    view.overlay_cache = caches;
    if panned {
        view.held = true;
    }
    let now = ui.input(|i| i.time);
    if let Some(t) = clicked {
        // A click sets cursor A, a Shift+click cursor B. The cursors before a click are
        // kept unless it is the second of a double-click, which gives them back.
        if now - view.before_click.1 > super::readout_ui::DOUBLE_CLICK_S {
            view.before_click.0 = view.cursors;
        }
        view.before_click.1 = now;
        view.cursors[usize::from(shift)] = Some(t);
    }
    if reset {
        view.held = false;
        view.y_zoomed.iter_mut().for_each(|y| *y = false);
        view.cursors = view.before_click.0;
    }
    drawn.readouts = super::readout_ui::readouts(data, view, cx, &slot_peaks);
    view.drawn = drawn;

    super::readout_ui::readout_area(ui, data, view, cx, hovered);
    // The scopes fill the panel to its bottom: the panel takes its content's height as
    // its size, so content a few points short of it shrank the panel by as much every
    // frame (2 points a frame down to its minimum), and the plots moved under a capture.
    // Not by allocating: that adds the item spacing, and the panel grew as much instead.
    ui.expand_to_include_y(ui.max_rect().bottom());
}

/// The legend's name of the overlaid run's series `j`: "fn (overlay: scaling_off)".
pub(super) fn overlay_name(
    kind: ScopeKind,
    j: usize,
    s: &Series<'_>,
    short: &[String],
    run: &str,
) -> String {
    format!("{} (overlay: {run})", legend_name(kind, j, s, short))
}

/// Scopes whose series are the joints (named by the model's joint names).
pub(super) fn is_joint_kind(kind: ScopeKind) -> bool {
    !matches!(
        kind,
        ScopeKind::TimeStamp | ScopeKind::NormalForce | ScopeKind::TauExtNorm | ScopeKind::Approach
    )
}

/// The legend's name of series `j`: joints by their short names, others as they are.
pub(super) fn legend_name(kind: ScopeKind, j: usize, s: &Series<'_>, short: &[String]) -> String {
    match short.get(j) {
        Some(name) if is_joint_kind(kind) => name.clone(),
        _ => s.name.clone(),
    }
}

/// A legend entry: a short stroke in the series' colour (broken for a reference or
/// threshold line), then its name. One widget of its full size, so the legend's wrapping
/// row knows its width before placing it: as a child row of its own it was placed
/// first and measured after, so an entry at the scope's right edge ran on past it
/// (issue 23, defect 5: the torques' into the next scope's legend at 1024×640; with the
/// overlay's longer entries it widened the scopes past the window at 1280×800).
fn legend_entry(ui: &mut egui::Ui, name: &str, color: Color32, dashed: bool) {
    const STROKE: f32 = 14.0;
    const GAP: f32 = 3.0;
    let galley =
        ui.painter()
            .layout_no_wrap(name.to_owned(), egui::FontId::proportional(12.0), color);
    let text = galley.size();
    let (rect, _) = ui.allocate_exact_size(
        egui::vec2(STROKE + GAP + text.x, text.y.max(12.0)),
        egui::Sense::hover(),
    );
    let y = rect.center().y;
    let stroke = egui::Stroke::new(2.0, color);
    if dashed {
        for k in 0..3 {
            let x = rect.min.x + k as f32 * 5.0;
            ui.painter()
                .line_segment([egui::pos2(x, y), egui::pos2(x + 3.0, y)], stroke);
        }
    } else {
        ui.painter().line_segment(
            [
                egui::pos2(rect.min.x, y),
                egui::pos2(rect.min.x + STROKE, y),
            ],
            stroke,
        );
    }
    let at = egui::pos2(rect.min.x + STROKE + GAP, y - 0.5 * text.y);
    ui.painter().galley(at, galley, color);
}

/// One series: the raw ticks where there is at most one per pixel column, otherwise a
/// stroke over each column's min–max ([`reduce::trace`]) on a pixel centre inside the
/// column ([`reduce::place_on_pixels`]), so no peak is drawn short. Returns the points
/// drawn (s, value).
///
/// Drawn as a stroked polyline, never as egui_plot's band: egui_plot 0.38 turns a line
/// with several points per pixel into a filled band whose outline joins each bucket's
/// extreme to its neighbours' with straight edges, so a one-column peak became a triangle
/// narrowing to nothing at its top. Above the height where it is under a pixel wide and
/// between two pixel centres it covered no pixel: the seed's 215.8 N impact was drawn to
/// 120.3 N (issue 23, defect 1). A 1.5 point stroke on a pixel centre covers that pixel
/// at full colour up to the peak whatever the plot's width and position.
fn draw_series(
    p: &mut egui_plot::PlotUi<'_>,
    data: &ScopeData,
    s: &Series<'_>,
    visible: std::ops::Range<usize>,
    (a, b): (f64, f64),
    (columns, grid): (usize, Option<reduce::PixelGrid>),
    scale: f64,
) -> (Vec<[f64; 2]>, Option<f64>) {
    let mut e = reduce::envelope(&data.t, |i| scale * s.source.at(i), visible, a, b, columns);
    if let Some(grid) = &grid {
        reduce::place_on_pixels(&mut e, grid);
    }
    let points = reduce::trace(&e);
    draw_points(p, &s.name, points.clone(), s.color, s.reference);
    (points, e.width)
}

/// A trace as a stroked polyline (see [`draw_series`] for why never a band): dashed and
/// thinner for a reference line.
fn draw_points(
    p: &mut egui_plot::PlotUi<'_>,
    name: &str,
    points: Vec<[f64; 2]>,
    color: Color32,
    reference: bool,
) {
    if points.is_empty() {
        return;
    }
    let mut line = Line::new(name.to_owned(), PlotPoints::from(points))
        .color(color)
        .allow_band(false);
    if reference {
        line = line.style(LineStyle::dashed_dense()).width(1.0);
    } else {
        line = line.width(1.5);
    }
    p.line(line);
}

/// The factor fs is drawn times in the time-stamp scope: the 1–2–5 value at or above the
/// largest s held (at least 1), so fs's 0..1 spans as much of the plot as s does.
fn fs_scale(data: &ScopeData) -> f64 {
    let s_max = data.s.iter().copied().fold(0.0, f64::max);
    reduce::nice_step(s_max.max(1.0))
}

/// The value axes: the left one, and for the time stamp's fs (drawn `fs_scale` times) a
/// right one labelled in fs.
fn y_axes<'a>(
    fs_scale: f64,
    major: &'a Cell<f64>,
    seen: &'a RefCell<Vec<String>>,
    fs_seen: &'a RefCell<Vec<String>>,
) -> Vec<AxisHints<'a>> {
    let mut axes = vec![AxisHints::new_y()
        .label_spacing(14.0..=Y_TICK_SPACING as f32 - 2.0)
        .formatter(move |m, _| label(m, major, seen))];
    if fs_scale != 1.0 {
        axes.push(
            AxisHints::new_y()
                .label("fs")
                .placement(egui_plot::HPlacement::Right)
                .label_spacing(14.0..=Y_TICK_SPACING as f32 - 2.0)
                .formatter(move |m, _| {
                    let step = major.get();
                    if step <= 0.0 || (m.step_size - step).abs() > 1e-9 * step {
                        return String::new();
                    }
                    let text = reduce::tick_label(m.value / fs_scale, step / fs_scale);
                    fs_seen.borrow_mut().push(text.clone());
                    text
                }),
        );
    }
    axes
}

/// 1–2–5 grid marks at least `spacing` points apart; remembers the labelled step so the
/// formatter labels only those marks.
fn grid(input: GridInput, spacing: f64, major: &Cell<f64>) -> Vec<GridMark> {
    let per_point = input.base_step_size / GRID_MIN_SPACING;
    let step = reduce::nice_step(per_point * spacing);
    major.set(step);
    reduce::marks(input.bounds.0, input.bounds.1, step)
        .into_iter()
        .map(|(value, step_size)| GridMark { value, step_size })
        .collect()
}

fn label(mark: GridMark, major: &Cell<f64>, seen: &RefCell<Vec<String>>) -> String {
    let step = major.get();
    if step <= 0.0 || (mark.step_size - step).abs() > 1e-9 * step {
        return String::new();
    }
    let text = reduce::tick_label(mark.value, step);
    seen.borrow_mut().push(text.clone());
    text
}

fn distinct(mut v: Vec<String>) -> Vec<String> {
    let mut seen = std::collections::HashSet::new();
    v.retain(|s| seen.insert(s.clone()));
    v
}

pub(super) fn rect4(r: egui::Rect) -> [f32; 4] {
    [r.min.x, r.min.y, r.max.x, r.max.y]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheel_zooms_time_shift_wheel_zooms_values() {
        let up = wheel_zoom(Vec2::new(0.0, 50.0), false).unwrap();
        assert!(up.x > 1.0 && up.y == 1.0, "wheel up zooms time in: {up:?}");
        let down = wheel_zoom(Vec2::new(0.0, -50.0), false).unwrap();
        assert!(down.x < 1.0 && down.y == 1.0);
        // egui delivers Shift+wheel as a horizontal scroll.
        let shifted = wheel_zoom(Vec2::new(50.0, 0.0), true).unwrap();
        assert!(shifted.x == 1.0 && shifted.y > 1.0);
        assert!(
            (up.x * down.x - 1.0).abs() < 1e-6,
            "up then down is no zoom"
        );
        assert_eq!(wheel_zoom(Vec2::ZERO, true), None);
    }
}

//! The readout under the scopes (what the pointer hovers, then the cursors' values and
//! each signal's peak in view) and the cursors' lines on the plots.

use eframe::egui::{self, Color32, RichText};

use super::draw::{
    is_joint_kind, legend_name, overlay_name, readout_height, rect4, Context, READOUT_SPACING,
};
use super::kinds::{self, ScopeKind};
use super::overlay_run;
use super::readout::{self, CursorReadout, CURSOR_COLORS};
use super::{ScopeData, ScopeView};

/// Two clicks this close (s) are a double-click, egui's bound.
pub(super) const DOUBLE_CLICK_S: f64 = 0.3;

/// Each slot's peaks in view (t, value): of its live series, then of its overlaid ones.
pub(super) type SlotPeaks = (Vec<Option<(f64, f64)>>, Vec<Option<(f64, f64)>>);

/// The cursors' and peaks' readout of every slot: each drawn signal (and the overlaid
/// run's, for the scopes that are not per joint) at the ticks nearest cursor A and B, and
/// its peak in the slot's view (`peaks`, found as the slot was drawn).
pub(super) fn readouts(
    data: &ScopeData,
    view: &ScopeView,
    cx: &Context<'_>,
    peaks: &[SlotPeaks],
) -> Vec<CursorReadout> {
    let (_, short) = kinds::short_names(cx.joint_names);
    let times = view
        .cursors
        .map(|c| c.and_then(|c| data.index_at(c)).map(|i| data.t[i]));
    let mut out = Vec::new();
    for (&kind, (live, overlaid)) in view.slots.iter().zip(peaks) {
        let series = kinds::series(kind, data, cx.joint_names, cx.regions);
        let mut r = CursorReadout {
            scope: kind.short().to_owned(),
            times,
            series: Vec::new(),
        };
        for (j, s) in series.iter().enumerate() {
            if s.reference && kind == ScopeKind::Positions {
                continue;
            }
            let name = legend_name(kind, j, s, &short);
            let peak = live.get(j).copied().flatten();
            let one = readout::series_readout(name, &data.t, &s.source, times, peak);
            r.series.push(one);
        }
        if let (Some(run), false) = (cx.overlay, is_joint_kind(kind)) {
            let matched = overlay_run::matched(run, &series);
            for (k, (j, src)) in matched.into_iter().enumerate() {
                let name = overlay_name(kind, j, &series[j], &short, &run.name);
                let peak = overlaid.get(k).copied().flatten();
                // At the live cursors' times: the overlaid run's rows nearest them.
                let one = readout::series_readout(name, &run.t, &src, times, peak);
                r.series.push(one);
            }
        }
        out.push(r);
    }
    out
}

/// Under the scopes: the hover readout (every shown signal at the time under the
/// pointer) or the scopes' key, then the cursors' and peaks' readout, wrapped to the
/// scopes' width in a strip of fixed height that scrolls when it holds more.
pub(super) fn readout_area(
    ui: &mut egui::Ui,
    data: &ScopeData,
    view: &mut ScopeView,
    cx: &Context<'_>,
    hovered: Option<f64>,
) {
    let hover = hovered.and_then(|t| data.index_at(t)).map(|i| {
        let mut parts = vec![format!("t = {:.3} s", data.t[i])];
        for &kind in &view.slots {
            let values: Vec<String> = kinds::series(kind, data, cx.joint_names, cx.regions)
                .iter()
                .filter(|s| !(s.reference && kind == ScopeKind::Positions))
                .map(|s| format!("{:.3}", s.source.at(i)))
                .collect();
            parts.push(format!("{} [{}]", kind.short(), values.join(" ")));
        }
        parts.join("   ")
    });
    let first = hover.unwrap_or_else(|| {
        let state = if view.held {
            "held where you zoomed: double-click to follow the newest tick again"
        } else {
            "double-click: reset"
        };
        format!(
            "click: cursor A   Shift+click: cursor B   wheel: zoom time   Shift+wheel: zoom \
             values   drag: pan   {state}"
        )
    });
    let mut lines = vec![first];
    lines.extend(readout::lines(&view.drawn.readouts, view.cursors));
    let mut clear = false;
    let mut rects = Vec::new();
    let width = ui.available_width();
    // A solid bar whenever it holds more than shows (egui's floating one appears only on
    // hover), as the controls panel has.
    ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
    let height = readout_height(ui, view.cursors);
    // The hover line in a smaller font where it is wider than the scopes (not below
    // 9 pt), so it stays one line at 1024×640; past that it wraps.
    let first_size = {
        let galley = ui.painter().layout_no_wrap(
            lines[0].clone(),
            egui::FontId::monospace(12.0),
            Color32::WHITE,
        );
        // Less the solid scroll bar's room.
        let room = (width - 2.0 * ui.spacing().scroll.allocated_width()).max(1.0);
        (12.0 * room / galley.size().x.max(1.0)).clamp(9.0, 12.0)
    };
    let area = egui::ScrollArea::vertical()
        .id_salt("scope-readout")
        .scroll_bar_visibility(egui::scroll_area::ScrollBarVisibility::VisibleWhenNeeded)
        .max_height(height)
        .min_scrolled_height(height)
        // Always its full height, from the first frame on: shrunk to its content it was
        // shorter on the first frames, and the scopes above moved as it grew.
        .auto_shrink([false, false])
        .show(ui, |ui| {
            ui.spacing_mut().item_spacing.y = READOUT_SPACING;
            let cursors = view.cursors.iter().any(Option::is_some);
            for (k, line) in lines.iter().enumerate() {
                let colour = match k {
                    0 => ui.visuals().text_color(),
                    _ => Color32::from_gray(200),
                };
                let size = if k == 0 { first_size } else { 12.0 };
                let label =
                    egui::Label::new(RichText::new(line).monospace().size(size).color(colour))
                        .wrap();
                if k == 1 && cursors {
                    ui.horizontal_wrapped(|ui| {
                        clear = ui
                            .small_button("clear cursors")
                            .on_hover_text("removes cursors A and B")
                            .clicked();
                        let rect = ui.add(label).rect;
                        rects.push((rect, full_width(ui, line, size)));
                    });
                } else {
                    // A plain label: a wrapping row would be a button's height tall.
                    let rect = ui.add(label).rect;
                    rects.push((rect, full_width(ui, line, size)));
                }
            }
        });
    if clear {
        view.cursors = [None; 2];
    }
    let inner = area.inner_rect;
    view.drawn.readout_rect = rect4(inner);
    // Cut: past the strip's right edge, or on one row narrower than the line's own width
    // (a truncated line; a wrapped one is taller than a row).
    let row = ui.text_style_height(&egui::TextStyle::Monospace);
    view.drawn.readout_elided = rects.iter().any(|(r, full)| {
        r.max.x > inner.max.x + 0.5 || (r.height() < 1.5 * row && *full > r.width() + 0.5)
    });
    view.drawn.readout_lines = lines;
}

/// The width of `line` on one row in monospace of `size` points.
fn full_width(ui: &egui::Ui, line: &str, size: f32) -> f32 {
    let galley = ui.painter().layout_no_wrap(
        line.to_owned(),
        egui::FontId::monospace(size),
        Color32::WHITE,
    );
    galley.size().x
}

/// Cursor A and B as vertical lines labelled at their top.
pub(super) fn draw_cursors(p: &mut egui_plot::PlotUi<'_>, cursors: [Option<f64>; 2]) {
    let top = p.plot_bounds().max()[1];
    for (k, c) in cursors.iter().enumerate() {
        let Some(c) = *c else { continue };
        let label = ["A", "B"][k];
        p.vline(
            egui_plot::VLine::new(format!("cursor {label}"), c)
                .color(CURSOR_COLORS[k])
                .width(1.0)
                .allow_hover(false),
        );
        p.text(
            egui_plot::Text::new(
                format!("cursor {label} label"),
                egui_plot::PlotPoint::new(c, top),
                RichText::new(label).size(11.0).color(CURSOR_COLORS[k]),
            )
            .anchor(egui::Align2::LEFT_TOP)
            .allow_hover(false),
        );
    }
}

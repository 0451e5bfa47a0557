//! What the 3D view writes over the picture: the value of each contact force beside its
//! arrow (an arrow's length alone cannot be read, and a small force has a minimum-length
//! arrow), and a key to the colours of the contact sphere and the arrows.

use eframe::egui::{self, Color32};
use nalgebra::Vector3;

use crate::camera::OrbitCamera;
use crate::obstacles::CONTACT_ARROW_COLOR;
use crate::scene::{self, WorldView};

/// Forces under this are not labelled (N), as their arrows are not drawn.
const LABELLED_FROM: f64 = 0.5;
/// At most this many whole-arm contact labels, the largest forces first (a face contact
/// has many points carrying parts of one load).
const MAX_LABELS: usize = 4;

fn colour32(c: [f32; 4]) -> Color32 {
    let b = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgb(b(c[0]), b(c[1]), b(c[2]))
}

/// Writes "N newtons" beside each drawn force arrow, at the contact point.
pub fn force_labels(
    painter: &egui::Painter,
    rect: egui::Rect,
    camera: &OrbitCamera,
    world: &WorldView,
) {
    let size = [rect.width(), rect.height()];
    let label = |point: Vector3<f64>, force: f64, colour: Color32| {
        let Some(p) = camera.project(point.cast::<f32>(), size) else {
            return;
        };
        let at = rect.min + egui::vec2(p[0], p[1]) + egui::vec2(10.0, -10.0);
        if !rect.contains(at) {
            return;
        }
        let text = format!("{force:.0} N");
        let font = egui::FontId::monospace(13.0);
        let galley = painter.layout_no_wrap(text, font, colour);
        let back = egui::Rect::from_min_size(at, galley.size()).expand(2.0);
        painter.rect_filled(back, 3.0, Color32::from_black_alpha(170));
        painter.galley(at, galley, colour);
    };
    if world.wall && world.in_contact && world.force.norm() >= LABELLED_FROM {
        label(
            world.contact_point,
            world.force.norm(),
            colour32(scene::ARROW_COLOR),
        );
    }
    let mut contacts: Vec<(f64, Vector3<f64>)> = world
        .contacts
        .iter()
        .map(|c| (c.force.norm(), c.point))
        .filter(|(f, _)| *f >= LABELLED_FROM)
        .collect();
    contacts.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (force, point) in contacts.into_iter().take(MAX_LABELS) {
        label(point, force, colour32(CONTACT_ARROW_COLOR));
    }
}

/// The mouse push's colour: the arrow, the spring line and the label.
pub const PUSH_COLOR: Color32 = Color32::from_rgb(120, 230, 255);
/// The arrow's length on the screen per newton (points), within its bounds.
const PUSH_POINTS_PER_NEWTON: f32 = 3.0;
const PUSH_ARROW_POINTS: std::ops::RangeInclusive<f32> = 24.0..=160.0;

/// The held mouse push: a thin line from the grabbed point to the pointer's target (the
/// spring), an arrow of the force from the point, and its value in N on a dark box at the
/// arrow's tip side (not over the arrow).
pub fn push_arrow(
    painter: &egui::Painter,
    rect: egui::Rect,
    camera: &OrbitCamera,
    world: &WorldView,
) {
    let Some(push) = world.push else {
        return;
    };
    let size = [rect.width(), rect.height()];
    let on_screen = |p: Vector3<f64>| {
        camera
            .project(p.cast::<f32>(), size)
            .map(|q| rect.min + egui::vec2(q[0], q[1]))
    };
    let (Some(from), Some(target)) = (on_screen(push.point), on_screen(push.target)) else {
        return;
    };
    let painter = painter.with_clip_rect(rect);
    painter.line_segment(
        [from, target],
        egui::Stroke::new(1.0, PUSH_COLOR.gamma_multiply(0.6)),
    );
    let newtons = push.force.norm();
    // The arrow's direction on the screen: the force's, projected from 10 cm along it.
    let dir = push
        .force
        .try_normalize(1e-9)
        .and_then(|d| on_screen(push.point + 0.1 * d))
        .map(|tip| tip - from)
        .and_then(|v| (v.length() > 1e-3).then(|| v.normalized()));
    let tip = match dir {
        Some(d) => {
            let len = (newtons as f32 * PUSH_POINTS_PER_NEWTON)
                .clamp(*PUSH_ARROW_POINTS.start(), *PUSH_ARROW_POINTS.end());
            painter.arrow(from, d * len, egui::Stroke::new(2.5, PUSH_COLOR));
            from + d * len
        }
        None => from,
    };
    painter.circle_filled(from, 3.0, PUSH_COLOR);
    let galley = painter.layout_no_wrap(
        format!("push {newtons:.0} N"),
        egui::FontId::monospace(13.0),
        PUSH_COLOR,
    );
    // Beyond the tip along the arrow, so the box covers neither the arrow nor the point.
    let d = dir.unwrap_or(egui::vec2(1.0, -1.0).normalized());
    let half = galley.size() / 2.0 + egui::vec2(4.0, 4.0);
    let reach = (half.x * d.x.abs() + half.y * d.y.abs()).max(8.0);
    let centre = tip + d * (reach + 4.0);
    // Kept inside the view (below its top line): a long pull points off the screen.
    let inside = rect.shrink2(egui::vec2(4.0, 4.0));
    let size = galley.size();
    let at = centre - size / 2.0;
    let at = egui::pos2(
        at.x.clamp(inside.left(), (inside.right() - size.x).max(inside.left())),
        at.y.clamp(
            inside.top() + 26.0,
            (inside.bottom() - size.y).max(inside.top()),
        ),
    );
    let back = egui::Rect::from_min_size(at, galley.size()).expand(2.0);
    painter.rect_filled(back, 3.0, Color32::from_black_alpha(190));
    painter.galley(at, galley, PUSH_COLOR);
}

/// The key to the colours, for the hint line: only what this scene draws.
pub fn colour_key(world: &WorldView) -> Vec<(String, Color32)> {
    let mut key = Vec::new();
    if world.wall {
        key.push((
            "sphere: free".to_owned(),
            colour32(scene::SPHERE_FREE_COLOR),
        ));
        key.push((
            "in contact".to_owned(),
            colour32(scene::SPHERE_CONTACT_COLOR),
        ));
        key.push((
            "arrow: force on the hand".to_owned(),
            colour32(scene::ARROW_COLOR),
        ));
    }
    if !world.obstacles.is_empty() {
        key.push((
            "arrow: force on a link".to_owned(),
            colour32(CONTACT_ARROW_COLOR),
        ));
    }
    if world.push.is_some() {
        key.push(("push: the mouse's spring".to_owned(), PUSH_COLOR));
    }
    key
}

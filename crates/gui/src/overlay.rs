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
    key
}

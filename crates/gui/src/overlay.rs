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

/// What a force label must not cover on the screen (points): the arrows (shaft from its
/// tail to the contact point) and the contact sphere.
#[derive(Clone, Debug, Default)]
pub struct Keepout {
    pub segments: Vec<[egui::Pos2; 2]>,
    pub discs: Vec<(egui::Pos2, f32)>,
}

impl Keepout {
    fn hits(&self, r: egui::Rect) -> bool {
        let r = r.expand(2.0);
        self.discs
            .iter()
            .any(|&(c, radius)| r.distance_to_pos(c) < radius)
            || self
                .segments
                .iter()
                .any(|&[a, b]| segment_hits_rect(a, b, r))
    }
}

/// Whether segment `a b` passes through `r` (sampled every 2 points: labels are tens of
/// points large).
fn segment_hits_rect(a: egui::Pos2, b: egui::Pos2, r: egui::Rect) -> bool {
    let n = ((b - a).length() / 2.0).ceil().max(1.0) as usize;
    (0..=n).any(|k| r.contains(a + (b - a) * (k as f32 / n as f32)))
}

/// Places labels of `sizes` at their `anchors` (points), in order: each at the first of a
/// ring of candidate positions around its anchor, nearest first, that stays inside `view`
/// and covers no label placed before and nothing of `keepout`; the nearest candidate
/// inside the view when none is free. Returns each label's rectangle.
pub fn place_labels(
    anchors: &[egui::Pos2],
    sizes: &[egui::Vec2],
    keepout: &Keepout,
    view: egui::Rect,
) -> Vec<egui::Rect> {
    let mut placed: Vec<egui::Rect> = Vec::new();
    for (&anchor, &size) in anchors.iter().zip(sizes) {
        let candidates = (1..=6).flat_map(|ring| {
            let reach = 8.0 + 14.0 * ring as f32;
            (0..8).map(move |k| {
                // Up-right first (the old place), then round the anchor.
                let angle = -std::f32::consts::FRAC_PI_4 + k as f32 * std::f32::consts::FRAC_PI_4;
                let d = egui::vec2(angle.cos(), angle.sin());
                // The rectangle's nearest corner or edge at `reach` from the anchor.
                let centre = anchor + d * reach + egui::vec2(d.x * size.x, d.y * size.y) * 0.5;
                egui::Rect::from_center_size(centre, size)
            })
        });
        let inside = |r: &egui::Rect| view.contains_rect(*r);
        let mut first_inside = None;
        let mut chosen = None;
        for r in candidates {
            if !inside(&r) {
                continue;
            }
            first_inside.get_or_insert(r);
            if !keepout.hits(r) && !placed.iter().any(|p| p.expand(2.0).intersects(r)) {
                chosen = Some(r);
                break;
            }
        }
        let r = chosen
            .or(first_inside)
            .unwrap_or_else(|| egui::Rect::from_min_size(anchor + egui::vec2(10.0, -10.0), size));
        placed.push(r);
    }
    placed
}

/// Writes "N newtons" beside each drawn force arrow: off the arrows, the contact sphere
/// and the other labels ([`place_labels`]), on a nearly opaque box, with a thin leader
/// to the contact point when it had to move away. Returns the labels' rectangles.
pub fn force_labels(
    painter: &egui::Painter,
    rect: egui::Rect,
    camera: &OrbitCamera,
    world: &WorldView,
) -> Vec<egui::Rect> {
    let size = [rect.width(), rect.height()];
    let on_screen = |p: Vector3<f64>| {
        camera
            .project(p.cast::<f32>(), size)
            .map(|q| rect.min + egui::vec2(q[0], q[1]))
    };
    // What to label, largest forces of the links first: (point, force, colour).
    let mut labels: Vec<(Vector3<f64>, Vector3<f64>, Color32)> = Vec::new();
    if world.wall && world.in_contact && world.force.norm() >= LABELLED_FROM {
        labels.push((
            world.contact_point,
            world.force,
            colour32(scene::ARROW_COLOR),
        ));
    }
    let mut contacts: Vec<(f64, Vector3<f64>, Vector3<f64>)> = world
        .contacts
        .iter()
        .map(|c| (c.force.norm(), c.point, c.force))
        .filter(|(f, _, _)| *f >= LABELLED_FROM)
        .collect();
    contacts.sort_by(|a, b| b.0.total_cmp(&a.0));
    labels.extend(
        contacts
            .into_iter()
            .take(MAX_LABELS)
            .map(|(_, p, f)| (p, f, colour32(CONTACT_ARROW_COLOR))),
    );
    // Every drawn arrow (labelled or not) and the sphere are kept clear.
    let mut keepout = Keepout::default();
    let arrows = world
        .contacts
        .iter()
        .map(|c| (c.point, c.force))
        .chain((world.wall && world.in_contact).then_some((world.contact_point, world.force)));
    for (point, force) in arrows {
        let magnitude = force.norm();
        if magnitude.is_nan() || magnitude <= 0.5 {
            continue;
        }
        let length = (magnitude as f32 * scene::ARROW_METRES_PER_NEWTON)
            .clamp(scene::ARROW_MIN_LENGTH, scene::ARROW_MAX_LENGTH) as f64;
        let tail = point - force / magnitude * length;
        if let (Some(a), Some(b)) = (on_screen(tail), on_screen(point)) {
            keepout.segments.push([a, b]);
        }
    }
    if world.wall {
        let c = world.sphere_centre;
        let rim = c + camera_right(camera) * world.sphere_radius;
        if let (Some(a), Some(b)) = (on_screen(c), on_screen(rim)) {
            keepout.discs.push((a, (b - a).length() + 2.0));
        }
    }
    let font = egui::FontId::monospace(13.0);
    let mut anchors = Vec::new();
    let mut galleys = Vec::new();
    for (point, force, colour) in labels {
        let Some(anchor) = on_screen(point) else {
            continue;
        };
        if !rect.contains(anchor) {
            continue;
        }
        keepout.discs.push((anchor, 4.0));
        anchors.push((anchor, colour));
        galleys.push(painter.layout_no_wrap(
            format!("{:.0} N", force.norm()),
            font.clone(),
            colour,
        ));
    }
    let sizes: Vec<egui::Vec2> = galleys
        .iter()
        .map(|g| g.size() + egui::vec2(6.0, 4.0))
        .collect();
    let points: Vec<egui::Pos2> = anchors.iter().map(|a| a.0).collect();
    let rects = place_labels(&points, &sizes, &keepout, rect.shrink(2.0));
    for ((r, galley), (anchor, colour)) in rects.iter().zip(galleys).zip(anchors) {
        if r.distance_to_pos(anchor) > 12.0 {
            let edge = egui::pos2(
                anchor.x.clamp(r.left(), r.right()),
                anchor.y.clamp(r.top(), r.bottom()),
            );
            painter.line_segment(
                [anchor, edge],
                egui::Stroke::new(1.0, colour.gamma_multiply(0.7)),
            );
        }
        painter.rect_filled(*r, 3.0, Color32::from_black_alpha(235));
        painter.galley(r.min + egui::vec2(3.0, 2.0), galley, colour);
    }
    rects
}

/// The camera's right direction in the world (unit): a sphere's rim on the screen.
fn camera_right(camera: &OrbitCamera) -> Vector3<f64> {
    let forward: Vector3<f64> = (camera.target - camera.eye()).cast();
    forward
        .cross(&Vector3::z())
        .try_normalize(1e-9)
        .unwrap_or_else(Vector3::x)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_of_a_face_contact_do_not_overlap_or_cover_the_arrows() {
        // Three contact points of one face a few points apart, their arrows coming in from
        // the upper right (where the first label used to go), and the sphere at the first.
        let view = egui::Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(800.0, 500.0));
        let anchors = [
            egui::pos2(400.0, 250.0),
            egui::pos2(404.0, 253.0),
            egui::pos2(398.0, 256.0),
        ];
        let keepout = Keepout {
            segments: anchors
                .iter()
                .map(|&a| [a + egui::vec2(60.0, -60.0), a])
                .collect(),
            discs: vec![(anchors[0], 18.0)],
        };
        let sizes = [egui::vec2(40.0, 18.0); 3];
        let rects = place_labels(&anchors, &sizes, &keepout, view);
        for (i, a) in rects.iter().enumerate() {
            assert!(view.contains_rect(*a));
            assert!(
                !keepout.hits(*a),
                "label {i} covers an arrow or the sphere: {a:?}"
            );
            for b in &rects[i + 1..] {
                assert!(!a.intersects(*b), "labels overlap: {a:?} {b:?}");
            }
            // Still beside its point: within about 100 points.
            assert!(a.distance_to_pos(anchors[i]) < 100.0);
        }
        // With nothing in the way the label goes up-right of its point, as before.
        let free = place_labels(&anchors[..1], &sizes[..1], &Keepout::default(), view);
        assert!(free[0].min.x > anchors[0].x && free[0].max.y < anchors[0].y);
    }
}

//! Which pairs of links self-collision leaves out, and the warning when it leaves out
//! every one.

use dynamics::{Data, Model};

use super::{pair_points, parry_of, CollisionWorld, ExcludedPair, PairPoint, POINTS_PER_PAIR};

impl CollisionWorld {
    /// Pairs of links left out of self-collision: those on one body or on a parent and
    /// child body (adjacent), and those whose shapes overlap at `q` (rad) (as MuJoCo and
    /// MoveIt do: contacts the model has by construction are not collisions).
    pub fn excluded_pairs(&mut self, model: &Model, q: &[f64]) -> Vec<ExcludedPair> {
        let mut data = Data::new(model);
        dynamics::frame_pose_at(model, &mut data, q, 0);
        self.place_links(&data);
        let mut out: Vec<ExcludedPair> = Vec::new();
        let adjacent = |a: Option<usize>, b: Option<usize>| {
            a == b
                || a.is_some_and(|a| model.parent(a) == b)
                || b.is_some_and(|b| model.parent(b) == a)
        };
        for a in 0..self.links.len() {
            for b in a + 1..self.links.len() {
                let (sa, sb) = (&self.links[a], &self.links[b]);
                if sa.link == sb.link {
                    continue;
                }
                let reason = if adjacent(sa.body, sb.body) {
                    "adjacent"
                } else {
                    let mut pts = [PairPoint::default(); POINTS_PER_PAIR];
                    let (pa, pb) = (parry_of(&self.link_poses[a]), parry_of(&self.link_poses[b]));
                    let n = pair_points(&sa.geom, &pa, &sb.geom, &pb, 0.0, &mut pts);
                    if pts[..n].iter().any(|p| p.depth > 0.0) {
                        "overlapping at q0"
                    } else {
                        continue;
                    }
                };
                let (x, y) = (sa.link.clone(), sb.link.clone());
                if !out
                    .iter()
                    .any(|e| (e.a == x && e.b == y) || (e.a == y && e.b == x))
                {
                    out.push(ExcludedPair { a: x, b: y, reason });
                }
            }
        }
        out
    }
}

/// `collision.self_collision: ...` when every pair of links is excluded: the pairs that
/// overlap at q0 by name (the first few and the count), and how many are adjacent.
pub(super) fn no_self_pairs_note(excluded: &[ExcludedPair]) -> String {
    const SHOWN: usize = 5;
    let overlapping: Vec<String> = excluded
        .iter()
        .filter(|e| e.reason != "adjacent")
        .map(|e| format!("{}–{}", e.a, e.b))
        .collect();
    let adjacent = excluded.len() - overlapping.len();
    let mut named = overlapping[..overlapping.len().min(SHOWN)].join(", ");
    if overlapping.len() > SHOWN {
        named.push_str(&format!(", … ({} more)", overlapping.len() - SHOWN));
    }
    let why = if overlapping.is_empty() {
        format!("all {adjacent} pairs of links are adjacent")
    } else {
        format!(
            "{} pairs overlap at q0 ({named}) and {adjacent} are adjacent",
            overlapping.len()
        )
    };
    format!(
        "collision.self_collision: no pair of links is checked, {why}; self-collision \
         cannot find anything in this run (shrink the collision shapes or start from \
         another trajectory.q0)"
    )
}

//! Distance queries on a world's data, for the speed limiter (`[pfl]`) and the
//! estimator's identification: bounds and nearest pairs at the last link placements.

use nalgebra::Vector3;

use super::{
    box_distance_sq, pair_points, parry_of, plane_height, shape, within, CollisionWorld, PairPoint,
    POINTS_PER_PAIR,
};

impl CollisionWorld {
    /// For each body's shapes against obstacle `obstacle`, at the last link placements: a
    /// lower bound of the gap (m) from each shape's bounding sphere, into `lower` (one per
    /// body; `INFINITY` for a body with no shape). Cheap: no support-map query, one pass
    /// over the shapes.
    pub fn gap_bounds(&self, obstacle: usize, lower: &mut [f64]) {
        let (o, pl) = (&self.obstacles[obstacle], &self.placed[obstacle]);
        lower.fill(f64::INFINITY);
        for (l, lp) in self.links.iter().zip(&self.link_poses) {
            let Some(b) = l.body else {
                continue;
            };
            let c = shape::to_p(&lp.translation);
            let d = if o.geom.plane {
                plane_height(c, pl)
            } else {
                box_distance_sq(c, pl).sqrt()
            };
            lower[b] = lower[b].min(d - l.geom.bound);
        }
    }

    /// Body `body`'s shapes' bounding spheres at the last link placements: each centre
    /// (m, world) and radius (m), those [`CollisionWorld::gap_bounds`] takes.
    pub fn bounding_spheres(&self, body: usize) -> impl Iterator<Item = (&Vector3<f64>, f64)> {
        self.links
            .iter()
            .zip(&self.link_poses)
            .filter(move |(l, _)| l.body == Some(body))
            .map(|(l, lp)| (&lp.translation, l.geom.bound))
    }

    /// The nearest pair between body `body`'s shapes and obstacle `obstacle` within a gap
    /// of `reach` (m), at the link placements of the last [`CollisionWorld::place_links`]:
    /// the point on the link (m, world), the unit normal pushing the link away from the
    /// obstacle, and the gap (m, negative in penetration). `None` if farther. A shape
    /// whose bounding sphere is farther than `reach` from the obstacle's box is not
    /// queried; the others start GJK from their last separating axis (this world's warm
    /// starts: call it on a world of its own, as the speed limiter does).
    pub fn nearest_pair(
        &mut self,
        body: usize,
        obstacle: usize,
        reach: f64,
    ) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
        let Self {
            model,
            link_poses,
            placed,
            warm,
            ..
        } = self;
        let (o, pl) = (&model.obstacles[obstacle], &placed[obstacle]);
        let no = model.obstacles.len();
        let mut best: Option<(Vector3<f64>, Vector3<f64>, f64)> = None;
        let mut pts = [PairPoint::default(); POINTS_PER_PAIR];
        for (li, l) in model.links.iter().enumerate() {
            let lp = &link_poses[li];
            if l.body != Some(body) || !within(l, lp, o, pl, reach) {
                continue;
            }
            let n = shape::pair_points_warm(
                &l.geom,
                &parry_of(lp),
                &o.geom,
                &pl.pose,
                reach,
                &mut pts,
                &mut warm[li * no + obstacle],
            );
            for p in &pts[..n] {
                if best.is_none_or(|(_, _, gap)| -p.depth < gap) {
                    best = Some((p.point, p.normal, -p.depth));
                }
            }
        }
        best
    }

    /// The point of body `body`'s shapes nearest to any obstacle, within `reach` (m), at
    /// the placements of the last evaluation or [`CollisionWorld::place_links`]; `None` if
    /// every obstacle is farther. Used to point the force estimate (identification).
    pub fn nearest_point(&self, body: usize, reach: f64) -> Option<Vector3<f64>> {
        let mut best: Option<(f64, Vector3<f64>)> = None;
        let mut pts = [PairPoint::default(); POINTS_PER_PAIR];
        for (l, lp) in self.links.iter().zip(&self.link_poses) {
            if l.body != Some(body) {
                continue;
            }
            for (o, pl) in self.obstacles.iter().zip(&self.placed) {
                let n = pair_points(&l.geom, &parry_of(lp), &o.geom, &pl.pose, reach, &mut pts);
                for p in &pts[..n] {
                    if best.is_none_or(|(d, _)| p.depth > d) {
                        best = Some((p.depth, p.point));
                    }
                }
            }
        }
        best.map(|(_, p)| p)
    }
}

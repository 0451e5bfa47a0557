//! The plane's motion (scenario.md §7): keyframes interpolated linearly, or a live offset
//! along the normal (the interactive slider) that overrides them.

use nalgebra::Vector3;

use crate::collision::Motion;
use crate::contact::Plane;
use crate::scenario::ObstacleSpec;

/// The `[obstacle]` plane: a normal and the motion of its point, the same [`Motion`] (its
/// keyframes, its live offset and its rate limit) as every `[[obstacles]]` entry's, the
/// live offset along the normal.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Unit normal towards the robot.
    normal: Vector3<f64>,
    /// The plane point's motion: the scenario's point at t = 0, then the keyframes.
    motion: Motion,
}

impl Obstacle {
    /// `normal` need not be unit but must not be zero (checked by scenario validation).
    pub fn new(
        point: Vector3<f64>,
        normal: Vector3<f64>,
        keyframes: Vec<(f64, Vector3<f64>)>,
    ) -> Self {
        Self {
            normal: normal.normalize(),
            motion: Motion::translating(point, &keyframes),
        }
    }

    /// The plane `[obstacle]` describes.
    pub fn from_spec(spec: &ObstacleSpec) -> Self {
        Self::new(
            Vector3::from(spec.point),
            Vector3::from(spec.normal),
            spec.keyframes
                .iter()
                .map(|k| (k.t, Vector3::from(k.point)))
                .collect(),
        )
    }

    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }

    /// Moves the plane to `point + offset·normal` (m; positive = towards the robot) at
    /// once, from now on, ignoring the keyframes.
    pub fn set_offset(&mut self, offset: f64) {
        self.motion.set_offset(self.normal * offset);
    }

    /// Back to the scripted motion at once.
    pub fn clear_offset(&mut self) {
        self.motion.clear_offset();
    }

    /// Asks for an offset along the normal (m; `None`: the keyframes) that
    /// [`Obstacle::step_towards`] reaches.
    pub fn request_offset(&mut self, target: Option<f64>) {
        self.motion.request_offset(target.map(|o| self.normal * o));
    }

    /// One control period towards the requested offset at time `t` (s): a straight step
    /// of at most `max_step` (m), as for any obstacle ([`Motion::step_towards`]).
    pub fn step_towards(&mut self, t: f64, max_step: f64) {
        self.motion.step_towards(t, max_step);
    }

    /// The offset asked for along the normal (what the controls hold).
    pub fn offset(&self) -> Option<f64> {
        self.motion.offset().map(|o| o.dot(&self.normal))
    }

    /// Where the plane point is at `t` (s) along the normal from the scenario's point (m).
    pub fn displacement_at(&self, t: f64) -> f64 {
        self.motion.displacement_at(t).dot(&self.normal)
    }

    /// The plane at time `t` (s). The scenario point is the position at t = 0 and the first
    /// keyframe is reached linearly from it (a keyframe at t = 0 replaces it); between
    /// keyframes the point moves linearly; after the last one it holds.
    pub fn plane_at(&self, t: f64) -> Plane {
        Plane {
            point: self.motion.pose_at(t).1,
            normal: self.normal,
            velocity: self.motion.velocity_at(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall() -> Obstacle {
        Obstacle::new(
            Vector3::new(0.75, 0.0, 0.0),
            Vector3::new(-2.0, 0.0, 0.0),
            vec![
                (2.0, Vector3::new(0.75, 0.0, 0.0)),
                (2.5, Vector3::new(0.70, 0.0, 0.0)),
                (3.0, Vector3::new(0.70, 0.1, 0.0)),
            ],
        )
    }

    #[test]
    fn interpolates_and_holds() {
        let o = wall();
        assert_eq!(o.normal(), Vector3::new(-1.0, 0.0, 0.0));
        assert_eq!(o.plane_at(0.0).point.x, 0.75);
        assert_eq!(o.plane_at(1.9).point.x, 0.75);
        assert!((o.plane_at(2.25).point.x - 0.725).abs() < 1e-12);
        assert!((o.plane_at(2.75).point.y - 0.05).abs() < 1e-12);
        assert_eq!(o.plane_at(10.0).point, Vector3::new(0.70, 0.1, 0.0));
    }

    #[test]
    fn ramps_from_the_scenario_point_to_the_first_keyframe() {
        let o = Obstacle::new(
            Vector3::new(0.8, 0.0, 0.0),
            Vector3::new(-1.0, 0.0, 0.0),
            vec![(2.0, Vector3::new(0.7, 0.0, 0.0))],
        );
        assert!((o.plane_at(1.0).point.x - 0.75).abs() < 1e-12);
        let step = Obstacle::new(
            Vector3::new(0.8, 0.0, 0.0),
            Vector3::new(-1.0, 0.0, 0.0),
            vec![(0.0, Vector3::new(0.7, 0.0, 0.0))],
        );
        assert_eq!(step.plane_at(0.0).point.x, 0.7);
    }

    #[test]
    fn a_requested_offset_is_approached_at_the_bounded_step() {
        let mut o = wall();
        o.request_offset(Some(0.05));
        assert_eq!(o.offset(), Some(0.05));
        for k in 1..=4 {
            o.step_towards(0.0, 0.02);
            let expected = (0.02 * k as f64).min(0.05);
            assert!(
                (o.displacement_at(0.0) - expected).abs() < 1e-12,
                "step {k}"
            );
        }
        o.request_offset(None);
        o.step_towards(10.0, 0.02);
        assert_eq!(o.plane_at(10.0).point, Vector3::new(0.70, 0.1, 0.0));
    }

    #[test]
    fn live_offset_overrides_keyframes() {
        let mut o = wall();
        o.set_offset(0.02);
        assert!((o.plane_at(2.75).point - Vector3::new(0.73, 0.0, 0.0)).norm() < 1e-12);
        o.clear_offset();
        assert_eq!(o.plane_at(10.0).point, Vector3::new(0.70, 0.1, 0.0));
    }
}

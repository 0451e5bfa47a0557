//! The plane's motion (scenario.md §7): keyframes interpolated linearly, or a live offset
//! along the normal (the interactive slider) that overrides them.

use nalgebra::Vector3;

use crate::contact::Plane;
use crate::scenario::ObstacleSpec;

#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// The scenario's plane point (m, world): the position at t = 0.
    base_point: Vector3<f64>,
    /// Unit normal towards the robot.
    normal: Vector3<f64>,
    /// (t s, point m), times non-decreasing.
    keyframes: Vec<(f64, Vector3<f64>)>,
    /// Live offset along the normal from `base_point` (m) the plane is at now, overriding
    /// the keyframes.
    now: Option<f64>,
    /// The offset asked for, which [`Obstacle::step_towards`] approaches.
    target: Option<f64>,
}

impl Obstacle {
    /// `normal` need not be unit but must not be zero (checked by scenario validation).
    pub fn new(
        point: Vector3<f64>,
        normal: Vector3<f64>,
        keyframes: Vec<(f64, Vector3<f64>)>,
    ) -> Self {
        Self {
            base_point: point,
            normal: normal.normalize(),
            keyframes,
            now: None,
            target: None,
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

    /// Moves the plane to `base_point + offset·normal` (m; positive = towards the robot)
    /// at once, from now on, ignoring the keyframes.
    pub fn set_offset(&mut self, offset: f64) {
        self.now = Some(offset);
        self.target = Some(offset);
    }

    /// Back to the scripted motion at once.
    pub fn clear_offset(&mut self) {
        self.now = None;
        self.target = None;
    }

    /// Asks for an offset (`None`: the keyframes) that [`Obstacle::step_towards`] reaches.
    pub fn request_offset(&mut self, target: Option<f64>) {
        self.target = target;
    }

    /// One control period towards the requested offset at time `t` (s): at most
    /// `max_step` (m) along the normal; from the keyframes' point when it held none (a
    /// return to the keyframes is at once).
    pub fn step_towards(&mut self, t: f64, max_step: f64) {
        let Some(goal) = self.target else {
            self.now = None;
            return;
        };
        let from = self.now.unwrap_or_else(|| self.displacement_at(t));
        self.now = Some(from + (goal - from).clamp(-max_step, max_step));
    }

    /// The offset asked for (what the controls hold).
    pub fn offset(&self) -> Option<f64> {
        self.target
    }

    /// Where the plane point is at `t` (s) along the normal from the scenario's point (m).
    pub fn displacement_at(&self, t: f64) -> f64 {
        (self.point_at(t) - self.base_point).dot(&self.normal)
    }

    /// The plane at time `t` (s). The scenario point is the position at t = 0 and the first
    /// keyframe is reached linearly from it (a keyframe at t = 0 replaces it); between
    /// keyframes the point moves linearly; after the last one it holds.
    pub fn plane_at(&self, t: f64) -> Plane {
        Plane {
            point: self.point_at(t),
            normal: self.normal,
        }
    }

    fn point_at(&self, t: f64) -> Vector3<f64> {
        if let Some(off) = self.now {
            return self.base_point + self.normal * off;
        }
        let mut prev = (0.0, self.base_point);
        for &(tk, pk) in &self.keyframes {
            if t < tk {
                let span = tk - prev.0;
                if span <= 0.0 || t <= prev.0 {
                    return prev.1;
                }
                let w = (t - prev.0) / span;
                return prev.1 + (pk - prev.1) * w;
            }
            prev = (tk, pk);
        }
        prev.1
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

//! Where every obstacle is: the one home of the obstacles' motion (the `[obstacle]`
//! plane's and each `[[obstacles]]` entry's keyframes, live offsets and the rate limit
//! they are approached at). The simulation steps it once per control period; the plant's
//! collision world (at each integrator stage), the estimator's identification and the
//! speed limiter read it. Nothing else moves an obstacle (a `"free"` obstacle's push is
//! the plant's state, added on top by the plant's world).

use nalgebra::{Matrix3, Vector3};

use crate::collision::Motion;
use crate::contact::Plane;
use crate::obstacle::Obstacle;
use crate::scenario::Scenario;

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The `[obstacle]` plane's motion (whether or not the plane is on).
    pub plane: Obstacle,
    /// Each `[[obstacles]]` entry's, in the scenario's order.
    motions: Vec<Motion>,
}

impl Scene {
    /// The obstacles' scripted motions as the scenario gives them, no live offset.
    pub fn new(sc: &Scenario) -> Self {
        Self {
            plane: Obstacle::from_spec(&sc.obstacle),
            motions: sc.obstacles.iter().map(Motion::from_spec).collect(),
        }
    }

    /// The plane at time `t` (s).
    pub fn plane_at(&self, t: f64) -> Plane {
        self.plane.plane_at(t)
    }

    /// `[[obstacles]]` entry `i`'s motion.
    pub fn motion(&self, i: usize) -> &Motion {
        &self.motions[i]
    }

    /// Number of `[[obstacles]]` entries.
    pub fn len(&self) -> usize {
        self.motions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.motions.is_empty()
    }

    /// Entry `i`'s pose (rotation, position m) and velocity (m/s) at `t` (s).
    pub fn pose_at(&self, i: usize, t: f64) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let m = &self.motions[i];
        let (r, p) = m.pose_at(t);
        (r, p, m.velocity_at(t))
    }

    /// Every obstacle one control period towards the offset asked for at time `t` (s), a
    /// straight step of at most `max_step` (m).
    pub fn step_towards(&mut self, t: f64, max_step: f64) {
        self.plane.step_towards(t, max_step);
        for m in &mut self.motions {
            m.step_towards(t, max_step);
        }
    }

    /// Asks entry `i` for a displacement from its pose at t = 0 (m, world; `None`: its
    /// keyframes); `at_once` puts it there now (before the first tick). Out of range:
    /// nothing.
    pub fn set_offset(&mut self, i: usize, offset: Option<Vector3<f64>>, at_once: bool) {
        let Some(m) = self.motions.get_mut(i) else {
            return;
        };
        m.request_offset(offset);
        if at_once {
            match offset {
                Some(off) => m.set_offset(off),
                None => m.clear_offset(),
            }
        }
    }

    /// The displacement each entry is asked for (what the controls hold).
    pub fn offsets(&self) -> impl Iterator<Item = Option<Vector3<f64>>> + '_ {
        self.motions.iter().map(Motion::offset)
    }
}

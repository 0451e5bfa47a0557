//! How an `[[obstacles]]` entry moves: linear keyframes on position and on roll-pitch-yaw,
//! or a live offset (the GUI's slider) that overrides them.

use nalgebra::{Matrix3, Vector3};

use crate::scenario::ObstacleBodySpec;

/// Position and orientation over time (world frame, m and rad).
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// (t s, position m, rpy rad): the pose at t = 0 first, keyframes' gaps filled with
    /// the previous value.
    keys: Vec<(f64, Vector3<f64>, Vector3<f64>)>,
    /// Live displacement from the pose at t = 0 (m) the obstacle is at now, overriding the
    /// keyframes.
    now: Option<Vector3<f64>>,
    /// The displacement asked for, which [`Motion::step_towards`] approaches.
    target: Option<Vector3<f64>>,
    /// A plane's normal given directly, in place of its rpy.
    normal_rotation: Option<Matrix3<f64>>,
    /// The rotation at each key, made once: most stages fall where the orientation is a
    /// key's (a still obstacle, or one that only translates), with no sines to take.
    key_rotations: Vec<Matrix3<f64>>,
}

impl Motion {
    pub fn from_spec(spec: &ObstacleBodySpec) -> Self {
        let mut keys = vec![(0.0, Vector3::from(spec.position), Vector3::from(spec.rpy))];
        for k in &spec.keyframes {
            let (_, p, r) = *keys.last().expect("starts with the t = 0 pose");
            keys.push((
                k.t,
                k.position.map(Vector3::from).unwrap_or(p),
                k.rpy.map(Vector3::from).unwrap_or(r),
            ));
        }
        let mut motion = Self {
            keys,
            now: None,
            target: None,
            normal_rotation: spec.normal.map(|n| rotation_to_z(&Vector3::from(n))),
            key_rotations: Vec::new(),
        };
        motion.key_rotations = motion.keys.iter().map(|k| motion.rotation(&k.2)).collect();
        motion
    }

    /// A motion that only translates: from `position` (m, world) at t = 0 through the
    /// keyframes (t s, position m), the orientation the identity (the `[obstacle]`
    /// plane's, whose normal is its own).
    pub fn translating(position: Vector3<f64>, keyframes: &[(f64, Vector3<f64>)]) -> Self {
        let zero = Vector3::zeros();
        let mut keys = vec![(0.0, position, zero)];
        keys.extend(keyframes.iter().map(|&(t, p)| (t, p, zero)));
        let mut motion = Self {
            keys,
            now: None,
            target: None,
            normal_rotation: Some(Matrix3::identity()),
            key_rotations: Vec::new(),
        };
        motion.key_rotations = motion.keys.iter().map(|k| motion.rotation(&k.2)).collect();
        motion
    }

    /// Displaces the obstacle by `offset` (m, world) from its pose at t = 0, at once.
    pub fn set_offset(&mut self, offset: Vector3<f64>) {
        self.now = Some(offset);
        self.target = Some(offset);
    }

    /// Back to the keyframes at once.
    pub fn clear_offset(&mut self) {
        self.now = None;
        self.target = None;
    }

    /// Asks for a displacement (`None`: the keyframes) that [`Motion::step_towards`]
    /// reaches.
    pub fn request_offset(&mut self, target: Option<Vector3<f64>>) {
        self.target = target;
    }

    /// One control period towards the requested displacement at time `t` (s): a straight
    /// step of at most `max_step` (m); from the keyframes' position when it held none (a
    /// return to the keyframes is at once).
    pub fn step_towards(&mut self, t: f64, max_step: f64) {
        let Some(goal) = self.target else {
            self.now = None;
            return;
        };
        let from = self.now.unwrap_or_else(|| self.displacement_at(t));
        let d = goal - from;
        let n = d.norm();
        self.now = Some(if n <= max_step {
            goal
        } else {
            from + d * (max_step / n)
        });
    }

    /// The displacement asked for (what the controls hold).
    pub fn offset(&self) -> Option<Vector3<f64>> {
        self.target
    }

    /// Position at `t` (s) minus the position at t = 0 (m, world).
    pub fn displacement_at(&self, t: f64) -> Vector3<f64> {
        self.pose_at(t).1 - self.keys[0].1
    }

    /// The keyframe segment `t` falls in and the weight along it; the last key holds.
    fn segment(&self, t: f64) -> (usize, f64) {
        for i in 1..self.keys.len() {
            let (t0, t1) = (self.keys[i - 1].0, self.keys[i].0);
            if t < t1 {
                let span = t1 - t0;
                if span <= 0.0 || t <= t0 {
                    return (i - 1, 0.0);
                }
                return (i - 1, (t - t0) / span);
            }
        }
        (self.keys.len() - 1, 0.0)
    }

    /// Pose at time `t` (s): rotation and position.
    pub fn pose_at(&self, t: f64) -> (Matrix3<f64>, Vector3<f64>) {
        if let Some(off) = self.now {
            return (self.key_rotations[0], self.keys[0].1 + off);
        }
        let (i, w) = self.segment(t);
        let (_, p0, r0) = self.keys[i];
        if w == 0.0 {
            return (self.key_rotations[i], p0);
        }
        let (_, p1, r1) = self.keys[i + 1];
        let rotation = if r1 == r0 {
            self.key_rotations[i]
        } else {
            self.rotation(&(r0 + (r1 - r0) * w))
        };
        (rotation, p0 + (p1 - p0) * w)
    }

    /// Velocity of the position at time `t` (m/s): the slope of its keyframe segment.
    pub fn velocity_at(&self, t: f64) -> Vector3<f64> {
        if self.now.is_some() {
            return Vector3::zeros();
        }
        let (i, w) = self.segment(t);
        if i + 1 >= self.keys.len() || (w == 0.0 && t < self.keys[i].0) {
            return Vector3::zeros();
        }
        let (t0, p0, _) = self.keys[i];
        let (t1, p1, _) = self.keys[i + 1];
        if t1 > t0 {
            (p1 - p0) / (t1 - t0)
        } else {
            Vector3::zeros()
        }
    }

    fn rotation(&self, rpy: &Vector3<f64>) -> Matrix3<f64> {
        self.normal_rotation
            .unwrap_or_else(|| dynamics::spatial::rpy_to_matrix([rpy.x, rpy.y, rpy.z]))
    }
}

/// A rotation taking local +z to the unit vector along `n` (non-zero).
fn rotation_to_z(n: &Vector3<f64>) -> Matrix3<f64> {
    let z = n.normalize();
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = helper.cross(&z).normalize();
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, z])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> ObstacleBodySpec {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn keyframes_interpolate_position_and_orientation() {
        let m = Motion::from_spec(&spec(
            "name = \"h\"\nshape = \"sphere\"\nradius = 0.05\nposition = [1, 0, 0]\n\
             keyframes = [{ t = 1.0, position = [2, 0, 0] }, { t = 2.0, rpy = [0, 0, 1.0] }]",
        ));
        let (r, p) = m.pose_at(0.5);
        assert!((p - Vector3::new(1.5, 0.0, 0.0)).norm() < 1e-12);
        assert!((r - Matrix3::identity()).norm() < 1e-12);
        assert!((m.velocity_at(0.5) - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
        let (r, p) = m.pose_at(1.5);
        assert!((p - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
        let expect = dynamics::spatial::rpy_to_matrix([0.0, 0.0, 0.5]);
        assert!((r - expect).norm() < 1e-12);
        assert_eq!(m.velocity_at(1.5), Vector3::zeros());
        assert_eq!(m.velocity_at(5.0), Vector3::zeros());
        let (_, p) = m.pose_at(9.0);
        assert_eq!(p, Vector3::new(2.0, 0.0, 0.0));
    }

    #[test]
    fn a_plane_normal_is_its_z_axis() {
        let m = Motion::from_spec(&spec(
            "name = \"w\"\nshape = \"plane\"\nnormal = [-2, 0, 0]\nposition = [0.7, 0, 0]",
        ));
        let (r, _) = m.pose_at(0.0);
        assert!((r * Vector3::z() - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
    }
}

//! The contact law (scenario.md §6): a linear spring-damper normal force with the damping
//! ramped in over the first `ramp` metres of penetration, never pulling, and regularised
//! Coulomb friction; the hand sphere and the plane it was written for. The collision world
//! applies it (the hand sphere against the plane in [`crate::collision::HandWall`]).

use dynamics::{FrameId, Lane};
use nalgebra::Vector3;

use crate::scenario;

/// A plane through `point` with unit `normal` pointing towards the robot (world frame, m),
/// moving at `velocity` (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub point: Vector3<f64>,
    pub normal: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

/// The contact sphere: fixed to a frame of the robot (the hand), the one place its
/// geometry is kept. The plant collides it; the estimator points its force estimate at it;
/// the record reports its centre, which is what the GUI draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub frame: FrameId,
    /// Centre in the frame (m).
    pub offset: Vector3<f64>,
    /// Radius r (m).
    pub radius: f64,
}

impl Sphere {
    /// The sphere `[contact]` describes, on the frame the model resolved its name to.
    pub fn new(frame: FrameId, spec: &scenario::Contact) -> Self {
        Self {
            frame,
            offset: Vector3::from(spec.offset),
            radius: spec.radius,
        }
    }
}

/// Parameters of the contact law (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw<T: Lane = f64> {
    /// Spring constant k (N/m).
    pub stiffness: T,
    /// Damping c_d (N·s/m).
    pub damping: T,
    /// Penetration over which the damping ramps in (m).
    pub ramp: T,
    /// Coulomb coefficient μ.
    pub friction: T,
    /// Slip velocity v_slip (m/s).
    pub slip_velocity: T,
}

/// The contact at one state: all vectors world frame, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactState {
    /// Penetration δ > 0.
    pub in_contact: bool,
    /// δ = r - n·(c - p) (m); negative when apart.
    pub penetration: f64,
    /// Sphere centre c (m).
    pub centre: Vector3<f64>,
    /// Contact point pc = c - r n (m), the sphere point nearest the plane (also when apart).
    pub point: Vector3<f64>,
    /// Speed at which the hand's point at pc closes on the plane along −n, relative to
    /// the plane (m/s, positive approaching); zero when apart.
    pub approach_speed: f64,
    /// Normal force fn ≥ 0 (N).
    pub normal_force: f64,
    /// F = fn n + ft (N), applied to the hand at pc.
    pub force: Vector3<f64>,
}

impl ContactState {
    /// No plane to touch (the `[obstacle]` plane is off): no gap and no nearest point
    /// (`NaN`, empty in `log.csv`); the caller fills in the sphere's centre.
    pub const NONE: ContactState = ContactState {
        in_contact: false,
        penetration: f64::NAN,
        centre: Vector3::new(0.0, 0.0, 0.0),
        point: Vector3::new(f64::NAN, f64::NAN, f64::NAN),
        approach_speed: 0.0,
        normal_force: 0.0,
        force: Vector3::new(0.0, 0.0, 0.0),
    };
}

impl From<&scenario::Contact> for ContactLaw {
    fn from(c: &scenario::Contact) -> Self {
        Self {
            stiffness: c.stiffness,
            damping: c.damping,
            ramp: c.ramp,
            friction: c.friction,
            slip_velocity: c.slip_velocity,
        }
    }
}

impl ContactLaw {
    /// The contact force law for penetration `delta` (m) and contact-point velocity `vc`
    /// (m/s): returns (fn, F).
    pub fn force(&self, delta: f64, n: &Vector3<f64>, vc: &Vector3<f64>) -> (f64, Vector3<f64>) {
        if delta <= 0.0 {
            return (0.0, Vector3::zeros());
        }
        self.force_touching(delta, n, vc)
    }
}

impl<T: Lane> ContactLaw<T> {
    /// [`ContactLaw::force`] for `delta > 0`, for one contact or four side by side (lanes
    /// where `delta ≤ 0` get a value the caller drops): the same operations either way, so
    /// a lane is its scalar contact to the bit.
    #[inline(always)]
    pub(crate) fn force_touching(
        &self,
        delta: T,
        n: &Vector3<T>,
        vc: &Vector3<T>,
    ) -> (T, Vector3<T>) {
        let vn = n.dot(vc);
        let ramp = (delta / self.ramp).lane_min(T::one());
        let f_n = (self.stiffness * delta + ramp * self.damping * (-vn)).lane_max(T::zero());
        let vt = vc - n * vn;
        // |vt| as nalgebra's norm computes it (its square summed from zero, then the root).
        let speed = (T::zero() + vt.dot(&vt)).lane_sqrt();
        let ft = vt * (-self.friction * f_n / speed.lane_max(self.slip_velocity));
        (f_n, n * f_n + ft)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_support::law as params;

    #[test]
    fn law_is_spring_plus_ramped_damper() {
        let p = params();
        let n = Vector3::new(-1.0, 0.0, 0.0);
        assert_eq!(p.force(-1e-3, &n, &Vector3::new(1.0, 0.0, 0.0)).0, 0.0);
        assert_eq!(p.force(0.0, &n, &Vector3::new(1.0, 0.0, 0.0)).0, 0.0);
        // Half-way up the ramp, moving into the plane at 0.1 m/s.
        let (f, v) = p.force(0.5e-3, &n, &Vector3::new(0.1, 0.0, 0.0));
        assert!((f - (50.0 + 0.5 * 100.0)).abs() < 1e-9);
        assert_eq!(v, n * f);
        // Past the ramp, the full damper; pulling away fast never pulls.
        let (f, _) = p.force(2e-3, &n, &Vector3::new(0.1, 0.0, 0.0));
        assert!((f - 300.0).abs() < 1e-9);
        let (f, _) = p.force(2e-3, &n, &Vector3::new(-1.0, 0.0, 0.0));
        assert_eq!(f, 0.0);
    }

    #[test]
    fn friction_opposes_sliding_and_is_regularised() {
        let p = params();
        let n = Vector3::new(-1.0, 0.0, 0.0);
        let (f, v) = p.force(1e-3, &n, &Vector3::new(0.0, 0.2, 0.0));
        assert!((f - 100.0).abs() < 1e-9);
        assert!((v.y + 0.5 * 100.0).abs() < 1e-9);
        // Below v_slip friction is proportional to the slip speed.
        let (_, v) = p.force(1e-3, &n, &Vector3::new(0.0, 0.5e-3, 0.0));
        assert!((v.y + 0.5 * 100.0 * 0.5).abs() < 1e-9);
    }
}

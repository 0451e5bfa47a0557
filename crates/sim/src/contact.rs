//! Sphere-on-the-hand against a plane (scenario.md §6): a linear spring-damper normal force
//! with the damping ramped in over the first `ramp` metres of penetration, never pulling,
//! and regularised Coulomb friction.

use dynamics::{Data, FrameId, Model};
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
pub struct ContactLaw {
    /// Spring constant k (N/m).
    pub stiffness: f64,
    /// Damping c_d (N·s/m).
    pub damping: f64,
    /// Penetration over which the damping ramps in (m).
    pub ramp: f64,
    /// Coulomb coefficient μ.
    pub friction: f64,
    /// Slip velocity v_slip (m/s).
    pub slip_velocity: f64,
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
    /// Velocity of the hand's body point at pc (m/s); zero when apart.
    pub point_velocity: Vector3<f64>,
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
        point_velocity: Vector3::new(0.0, 0.0, 0.0),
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
        let vn = n.dot(vc);
        let ramp = (delta / self.ramp).min(1.0);
        let f_n = (self.stiffness * delta + ramp * self.damping * (-vn)).max(0.0);
        let vt = vc - n * vn;
        let ft = vt * (-self.friction * f_n / vt.norm().max(self.slip_velocity));
        (f_n, n * f_n + ft)
    }
}

/// The sphere against a plane, with the law of the force between them.
#[derive(Clone, Debug)]
pub struct SpherePlaneContact {
    pub sphere: Sphere,
    pub law: ContactLaw,
}

impl SpherePlaneContact {
    pub fn new(sphere: Sphere, law: ContactLaw) -> Self {
        Self { sphere, law }
    }

    /// Evaluates the contact at state (`q` rad, `v` rad/s) against `plane`; when in contact
    /// and `tau_ext` is given, also adds the generalized force `J(pc)ᵀ F` (N·m) into it.
    /// Allocation-free.
    pub fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        v: &[f64],
        plane: &Plane,
        tau_ext: Option<&mut [f64]>,
    ) -> ContactState {
        let frame = self.sphere.frame;
        let pose = dynamics::frame_pose_at(model, data, q, frame);
        let n = plane.normal;
        let r = self.sphere.radius;
        let centre = pose.transform_point(&self.sphere.offset);
        let point = centre - n * r;
        let penetration = r - n.dot(&(centre - plane.point));
        if penetration <= 0.0 || model.frame_body(frame).is_none() {
            return ContactState {
                in_contact: penetration > 0.0,
                penetration,
                centre,
                point,
                ..ContactState::NONE
            };
        }
        // The hand's body point at pc: its velocity and Jᵀ F by the world's walk along the
        // joint twists `frame_pose_at` just left in `data.joint_motion` (one implementation
        // of a force at a point, the collision world's), and the law on the velocity
        // relative to the plane, as every obstacle's (a wall moving into a still hand is
        // damped as the hand moving into it).
        let body = model.frame_body(frame);
        let vc = crate::collision::point_velocity(model, data, v, body, &point);
        let (normal_force, force) = self.law.force(penetration, &n, &(vc - plane.velocity));
        if let Some(tau_ext) = tau_ext {
            crate::collision::add_jt_force(model, data, body, &point, &force, tau_ext);
        }
        ContactState {
            in_contact: true,
            penetration,
            centre,
            point,
            point_velocity: vc,
            normal_force,
            force,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ContactLaw {
        ContactLaw {
            stiffness: 1e5,
            damping: 1e3,
            ramp: 1e-3,
            friction: 0.5,
            slip_velocity: 1e-3,
        }
    }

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

    #[test]
    fn generalized_force_matches_jacobian_transpose() {
        let model = crate::test_support::sawyer();
        let mut data = Data::new(&model);
        let hand = model.frame_id("right_hand").unwrap();
        let sphere = Sphere {
            frame: hand,
            offset: Vector3::zeros(),
            radius: 0.03,
        };
        let c = SpherePlaneContact::new(sphere, params());
        let q = crate::test_support::SEED_Q0;
        let v = [0.1, 0.2, -0.1, 0.3, 0.0, 0.1, 0.2];
        let hand_pos = dynamics::frame_pose_at(&model, &mut data, &q, hand).translation;
        let n = Vector3::new(-1.0, 0.0, 0.0);
        let plane = Plane {
            point: hand_pos - n * 0.029,
            normal: n,
            velocity: Vector3::zeros(),
        };
        let mut tau = [0.0; 7];
        let s = c.evaluate(&model, &mut data, &q, &v, &plane, Some(&mut tau));
        assert!(s.in_contact);
        assert!((s.penetration - 1e-3).abs() < 1e-12);
        // Compare with the Jacobian at pc and a finite-difference point velocity.
        let local = dynamics::frame_pose_at(&model, &mut data, &q, hand)
            .inverse()
            .transform_point(&s.point);
        let mut jac = nalgebra::Matrix6xX::zeros(7);
        dynamics::frame_jacobian(&model, &mut data, &q, hand, &local, &mut jac);
        let f6 = nalgebra::Vector6::new(s.force.x, s.force.y, s.force.z, 0.0, 0.0, 0.0);
        let expect = jac.transpose() * f6;
        for j in 0..7 {
            assert!((tau[j] - expect[j]).abs() < 1e-9);
        }
        let h = 1e-7;
        let qp: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + h * b).collect();
        let moved = dynamics::frame_pose_at(&model, &mut data, &qp, hand).transform_point(&local);
        let fd = (moved - s.point) / h;
        assert!((fd - s.point_velocity).norm() < 1e-5);
    }
}

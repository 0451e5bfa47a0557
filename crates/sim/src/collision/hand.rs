//! The seed's contact as a member of the collision world: the hand sphere (`[contact]`, a
//! shape on its frame) against the `[obstacle]` plane, the obstacle the summary calls
//! `wall`, which touches only that sphere (as in the seed: the arm's other links pass
//! through it). The world evaluates it first at every stage, through the force at a point
//! every other contact uses ([`super::press`]).
//!
//! Sphere against plane is exact in closed form, so this pair keeps it rather than asking
//! parry: the depth r − n·(c − p) and the point c − r n are the scenario's own numbers
//! (the plane's normal as given, not turned into a quaternion and back), which is what
//! keeps every still-wall run bit-identical to the seed's earlier single-pair code.

use dynamics::{Model, Pose};
use nalgebra::Vector3;

use super::press::{press, Touch};
use super::Placed;
use crate::contact::{ContactLaw, ContactState, Plane, Sphere};

#[derive(Clone, Debug)]
pub struct HandWall {
    pub sphere: Sphere,
    /// The moving body the sphere's frame rides on (`None`: the fixed base, which the wall
    /// cannot push).
    body: Option<usize>,
    /// The sphere's frame in its body's frame (m).
    placement: Pose,
    pub law: ContactLaw,
    /// Whether the wall is there (`[obstacle] enabled`).
    on: bool,
    /// The contact at the last evaluation.
    state: ContactState,
}

impl HandWall {
    /// The hand sphere on `model`'s frame `sphere.frame`, pressed by the wall with `law`
    /// when `on`.
    pub fn new(model: &Model, sphere: Sphere, law: ContactLaw, on: bool) -> Self {
        let frame = &model.frames()[sphere.frame];
        Self {
            sphere,
            body: frame.body,
            placement: frame.placement,
            law,
            on,
            state: ContactState::NONE,
        }
    }

    /// Whether the wall is there.
    pub fn on(&self) -> bool {
        self.on
    }

    /// The contact at the last evaluation: with the wall off, only the sphere's centre.
    pub fn state(&self) -> &ContactState {
        &self.state
    }

    /// The sphere against `plane` at the bodies placed in `data` (with their world joint
    /// twists) and joint velocities `v` (rad/s); adds `J(pc)ᵀ F` (N·m) into `tau` when
    /// in contact and given. Returns the force on the hand (N, world).
    pub(super) fn evaluate<P: Placed + ?Sized>(
        &mut self,
        model: &Model,
        data: &P,
        v: &[f64],
        plane: &Plane,
        tau: Option<&mut [f64]>,
    ) -> Vector3<f64> {
        let pose = match self.body {
            Some(b) => data.body_pose(b).compose(&self.placement),
            None => self.placement,
        };
        let centre = pose.transform_point(&self.sphere.offset);
        if !self.on {
            self.state = ContactState {
                centre,
                ..ContactState::NONE
            };
            return Vector3::zeros();
        }
        let n = plane.normal;
        let r = self.sphere.radius;
        let point = centre - n * r;
        let penetration = r - n.dot(&(centre - plane.point));
        self.state = ContactState {
            in_contact: penetration > 0.0,
            penetration,
            centre,
            point,
            ..ContactState::NONE
        };
        if penetration <= 0.0 || self.body.is_none() {
            return Vector3::zeros();
        }
        let touch = Touch {
            bodies: (self.body, None),
            point,
            normal: n,
            depth: penetration,
            share: 1.0,
        };
        let (normal_force, force, rel) =
            press(model, data, v, &touch, &self.law, &plane.velocity, tau);
        self.state.approach_speed = -n.dot(&rel);
        self.state.normal_force = normal_force;
        self.state.force = force;
        force
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynamics::Data;

    use crate::test_support::law;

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
        let mut c = HandWall::new(&model, sphere, law(), true);
        let q = crate::test_support::SEED_Q0;
        let v = [0.1, 0.2, -0.1, 0.3, 0.0, 0.1, 0.2];
        let hand_pos = dynamics::frame_pose_at(&model, &mut data, &q, hand).translation;
        let n = Vector3::new(-1.0, 0.0, 0.0);
        // The wall moving towards the hand at 0.05 m/s: the law sees the relative speed.
        let plane = Plane {
            point: hand_pos - n * 0.029,
            normal: n,
            velocity: n * 0.05,
        };
        let mut tau = [0.0; 7];
        let force = c.evaluate(&model, &data, &v, &plane, Some(&mut tau));
        let s = *c.state();
        assert!(s.in_contact);
        assert_eq!(force, s.force);
        assert!((s.penetration - 1e-3).abs() < 1e-12);
        assert!((s.point - (hand_pos - n * 0.03)).norm() < 1e-12);
        // Against the frame Jacobian at pc and a finite-difference point velocity.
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
        let vc = (moved - s.point) / h;
        let rel = vc - plane.velocity;
        assert!((s.approach_speed + n.dot(&rel)).abs() < 1e-5);
        // The law itself, on that relative velocity (one damping rule with the world's).
        let (fn_, f) = law().force(1e-3, &n, &rel);
        assert!((s.normal_force - fn_).abs() < 1e-3 && (s.force - f).norm() < 1e-3);
    }

    #[test]
    fn off_or_apart_gives_no_force_but_the_centre() {
        let model = crate::test_support::sawyer();
        let mut data = Data::new(&model);
        let hand = model.frame_id("right_hand").unwrap();
        let sphere = Sphere {
            frame: hand,
            offset: Vector3::new(0.0, 0.0, 0.01),
            radius: 0.03,
        };
        let q = crate::test_support::SEED_Q0;
        let pose = dynamics::frame_pose_at(&model, &mut data, &q, hand);
        let centre = pose.transform_point(&sphere.offset);
        let n = Vector3::new(-1.0, 0.0, 0.0);
        // The plane 1 mm into the sphere: on, it presses; off, nothing but the centre.
        let plane = Plane {
            point: centre - n * 0.029,
            normal: n,
            velocity: Vector3::zeros(),
        };
        let mut off = HandWall::new(&model, sphere, law(), false);
        let mut tau = [0.0; 7];
        assert_eq!(
            off.evaluate(&model, &data, &[0.0; 7], &plane, Some(&mut tau)),
            Vector3::zeros()
        );
        assert_eq!(tau, [0.0; 7]);
        assert_eq!(off.state().centre, centre);
        assert!(off.state().penetration.is_nan() && !off.state().in_contact);
        // On but 1 cm apart: the gap (negative) and the nearest point, no force.
        let apart = Plane {
            point: centre - n * 0.04,
            ..plane
        };
        let mut on = HandWall::new(&model, sphere, law(), true);
        on.evaluate(&model, &data, &[0.0; 7], &apart, Some(&mut tau));
        assert_eq!(tau, [0.0; 7]);
        assert!((on.state().penetration + 0.01).abs() < 1e-12);
        assert!((on.state().point - (centre - n * 0.03)).norm() < 1e-12);
        assert_eq!(on.state().normal_force, 0.0);
    }
}

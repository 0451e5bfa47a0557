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

use dynamics::{Data, F64x4, Lane, Model, Pose};
use nalgebra::{Matrix3, Vector3};

use super::press::{chain_jt_force, chain_point_velocity, press, Touch};
use super::Placed;
use crate::contact::{ContactLaw, ContactState, Plane, Sphere};
use crate::plant::LANES;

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

/// One lane of [`HandWall::evaluate_lanes`]: a plant's hand, its wall now, and the joint
/// torque (N·m) its `Jᵀ F` adds into.
pub(crate) struct HandLane<'a> {
    pub hand: &'a mut HandWall,
    pub plane: Plane,
    pub tau: &'a mut [f64],
}

impl HandWall {
    /// The moving body the sphere rides on.
    pub(crate) fn body(&self) -> Option<usize> {
        self.body
    }

    /// [`HandWall::evaluate`] of up to four hands at once (the `Some` lanes, lane 0 among
    /// them, every one's sphere on the same moving body), at the four states placed side
    /// by side in `placed` with joint velocities `v`: the pose, the depth, the point's
    /// velocity, the law and `Jᵀ F` computed in lanes with [`HandWall::evaluate`]'s and
    /// [`super::press`]'s operations, so each lane's state, force and torque are its
    /// scalar evaluation's to the bit. Returns each lane's force on the hand (N, world).
    pub(crate) fn evaluate_lanes(
        model: &Model,
        placed: &Data<F64x4>,
        v: &[F64x4],
        lanes: &mut [Option<HandLane<'_>>; LANES],
    ) -> [Vector3<f64>; LANES] {
        let first = lanes[0].as_ref().expect("lane 0 is a hand");
        let b = first
            .hand
            .body
            .expect("the caller checks the hands ride a body");
        // Each lane's sphere, law and wall (a missing lane repeats lane 0), each lane
        // vector built whole (four scalar stores read back as one stalled on forwarding).
        let hs: [&HandLane; LANES] = std::array::from_fn(|k| lanes[k].as_ref().unwrap_or(first));
        let placement = Pose::new(
            Matrix3::from_fn(|r, c| gather(&hs, |l| l.hand.placement.rotation[(r, c)])),
            Vector3::from_fn(|r, _| gather(&hs, |l| l.hand.placement.translation[r])),
        );
        let offset = Vector3::from_fn(|r, _| gather(&hs, |l| l.hand.sphere.offset[r]));
        let radius = gather(&hs, |l| l.hand.sphere.radius);
        let normal = Vector3::from_fn(|r, _| gather(&hs, |l| l.plane.normal[r]));
        let on_plane = Vector3::from_fn(|r, _| gather(&hs, |l| l.plane.point[r]));
        let wall_velocity = Vector3::from_fn(|r, _| gather(&hs, |l| l.plane.velocity[r]));
        let law = ContactLaw {
            stiffness: gather(&hs, |l| l.hand.law.stiffness),
            damping: gather(&hs, |l| l.hand.law.damping),
            ramp: gather(&hs, |l| l.hand.law.ramp),
            friction: gather(&hs, |l| l.hand.law.friction),
            slip_velocity: gather(&hs, |l| l.hand.law.slip_velocity),
        };

        let pose = placed.body_pose[b].compose(&placement);
        let centre = pose.transform_point(&offset);
        let point = centre - normal * radius;
        let penetration = radius - normal.dot(&(centre - on_plane));
        let twist = |j: usize| placed.joint_motion[j];
        let pv = chain_point_velocity(model, twist, v, b, &point);
        // The other side of the touch is the wall (no second body: zero velocity).
        let rel = pv - Vector3::zeros() - wall_velocity;
        let (normal_force, force) = law.force_touching(penetration, &normal, &rel);
        // A patch of one point: its share is 1.
        let one = F64x4::splat(1.0);
        let (normal_force, force) = (normal_force * one, force * one);
        let approach = -normal.dot(&rel);

        let lane_vec = |x: &Vector3<F64x4>, k: usize| Vector3::from_fn(|r, _| x[r].lane(k));
        let mut forces = [Vector3::zeros(); LANES];
        let mut pressed = [false; LANES];
        for (k, l) in lanes.iter_mut().enumerate() {
            let Some(l) = l else { continue };
            let h = &mut *l.hand;
            let centre = lane_vec(&centre, k);
            if !h.on {
                h.state = ContactState {
                    centre,
                    ..ContactState::NONE
                };
                continue;
            }
            let depth = penetration.lane(k);
            h.state = ContactState {
                in_contact: depth > 0.0,
                penetration: depth,
                centre,
                point: lane_vec(&point, k),
                ..ContactState::NONE
            };
            if depth <= 0.0 {
                continue;
            }
            h.state.approach_speed = approach.lane(k);
            h.state.normal_force = normal_force.lane(k);
            h.state.force = lane_vec(&force, k);
            forces[k] = h.state.force;
            pressed[k] = true;
        }
        if pressed.contains(&true) {
            chain_jt_force(model, twist, b, &point, &force, |j, t| {
                for (k, l) in lanes.iter_mut().enumerate() {
                    if let (Some(l), true) = (l, pressed[k]) {
                        l.tau[j] += t.lane(k);
                    }
                }
            });
        }
        forces
    }
}

/// One value of each lane's hand into a lane vector.
#[inline(always)]
fn gather(hs: &[&HandLane; LANES], f: impl Fn(&HandLane) -> f64) -> F64x4 {
    F64x4([f(hs[0]), f(hs[1]), f(hs[2]), f(hs[3])])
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

    /// One lane of `lanes_against_alone`: its law, sphere radius, whether the wall is
    /// on, how deep the wall reaches into the sphere (m), the wall's normal and speed along
    /// it (m/s), and the state (rad, rad/s).
    #[derive(Debug, Clone)]
    struct Case {
        law: ContactLaw,
        radius: f64,
        on: bool,
        depth: f64,
        normal: Vector3<f64>,
        speed: f64,
        q: Vec<f64>,
        v: Vec<f64>,
    }

    /// Each case's hand evaluated alone and the four in lanes: every state field, force
    /// and torque the same to the bit. Returns the cases' states alone.
    fn lanes_against_alone(model: &Model, cases: &[Case; 4]) -> Vec<(ContactState, Vector3<f64>)> {
        let hand = model.frame_id("right_hand").unwrap();
        let mut data = Data::new(model);
        let mut alone = Vec::new();
        let mut hands = Vec::new();
        for c in cases {
            let sphere = Sphere {
                frame: hand,
                offset: Vector3::new(0.0, 0.01, 0.02),
                radius: c.radius,
            };
            let centre = dynamics::frame_pose_at(model, &mut data, &c.q, hand)
                .transform_point(&sphere.offset);
            let plane = Plane {
                point: centre - c.normal * (c.radius - c.depth),
                normal: c.normal,
                velocity: c.normal * c.speed,
            };
            let mut h = HandWall::new(model, sphere, c.law, c.on);
            let mut tau = [0.1; 7];
            let f = h.evaluate(model, &data, &c.v, &plane, Some(&mut tau));
            alone.push((*h.state(), f, tau));
            hands.push((HandWall::new(model, sphere, c.law, c.on), plane, [0.1; 7]));
        }
        let mut placed = Data::<F64x4>::new(model);
        let lanes_of = |x: &dyn Fn(&Case) -> &[f64]| -> Vec<F64x4> {
            (0..7)
                .map(|j| F64x4::from_fn(|k| x(&cases[k])[j]))
                .collect()
        };
        dynamics::batch::body_placements_x4(model, &mut placed, &lanes_of(&|c| &c.q));
        let mut it = hands.iter_mut();
        let mut lanes: [Option<HandLane<'_>>; LANES] = std::array::from_fn(|_| {
            it.next().map(|(hand, plane, tau)| HandLane {
                hand,
                plane: *plane,
                tau,
            })
        });
        let v = lanes_of(&|c| &c.v);
        let forces = HandWall::evaluate_lanes(model, &placed, &v, &mut lanes);
        let bits = |v: &Vector3<f64>| v.map(f64::to_bits);
        for (k, ((h, _, tau), (state, f, tau_alone))) in hands.iter().zip(&alone).enumerate() {
            let (a, b) = (h.state(), state);
            assert_eq!(bits(&forces[k]), bits(f), "lane {k}: force");
            assert_eq!(
                tau.map(f64::to_bits),
                tau_alone.map(f64::to_bits),
                "lane {k}"
            );
            assert_eq!(a.in_contact, b.in_contact, "lane {k}");
            for (x, y) in [
                (a.penetration, b.penetration),
                (a.approach_speed, b.approach_speed),
                (a.normal_force, b.normal_force),
            ] {
                assert_eq!(x.to_bits(), y.to_bits(), "lane {k}: {a:?} vs {b:?}");
            }
            for (x, y) in [(a.centre, b.centre), (a.point, b.point), (a.force, b.force)] {
                assert_eq!(bits(&x), bits(&y), "lane {k}: {a:?} vs {b:?}");
            }
        }
        alone.into_iter().map(|(s, f, _)| (s, f)).collect()
    }

    /// Four hands in lanes, each as it would be alone, to the bit: pressing into a moving
    /// wall, apart, the wall off, and pressing with another law and sphere.
    #[test]
    fn hands_in_lanes_are_each_hand_alone() {
        let model = crate::test_support::sawyer();
        let q0 = crate::test_support::SEED_Q0;
        let mut other = law();
        other.stiffness *= 3.0;
        other.friction = 0.9;
        let n = Vector3::new(-1.0, 0.0, 0.0);
        let case = |k: usize, law: ContactLaw, radius: f64, on: bool, depth: f64| Case {
            law,
            radius,
            on,
            depth,
            normal: n,
            speed: 0.05 * k as f64,
            q: q0.iter().map(|x| x + 0.05 * k as f64).collect(),
            v: (0..7)
                .map(|j| 0.1 * (j as f64 - 3.0) + 0.2 * k as f64)
                .collect(),
        };
        let alone = lanes_against_alone(
            &model,
            &[
                case(0, law(), 0.03, true, 1e-3),
                case(1, law(), 0.03, true, -1e-2),
                case(2, law(), 0.03, false, 1e-3),
                case(3, other, 0.05, true, 2e-3),
            ],
        );
        // The cases are what they say: two press, one is apart, one has no wall.
        let pressing: Vec<bool> = alone.iter().map(|(s, _)| s.in_contact).collect();
        assert_eq!(pressing, [true, false, false, true]);
        assert!(alone[0].1.norm() > 1.0 && alone[3].1.norm() > alone[0].1.norm());
        assert!(alone[2].0.penetration.is_nan());
    }

    /// A random lane: a state, a wall tilted any way and moving, a law, a sphere, a depth
    /// from apart to deep, the wall now and then off.
    fn random_case() -> impl proptest::strategy::Strategy<Value = Case> {
        use proptest::prelude::*;
        let unit = -1.0..1.0f64;
        (
            (unit.clone(), unit.clone(), unit),
            (0.1..10.0f64, 0.0..3.0f64, 0.0..1.2f64),
            (0.01..0.08f64, proptest::bool::weighted(0.9), -3e-3..5e-3f64),
            -0.3..0.3f64,
            proptest::array::uniform7(-3.0..3.0f64),
            proptest::array::uniform7(-2.0..2.0f64),
        )
            .prop_map(
                |((x, y, z), (k, d, mu), (radius, on, depth), speed, q, v)| {
                    let mut law = law();
                    law.stiffness *= k;
                    law.damping *= d;
                    law.friction = mu;
                    Case {
                        law,
                        radius,
                        on,
                        depth,
                        normal: Vector3::new(x, y, z).normalize(),
                        speed,
                        q: q.to_vec(),
                        v: v.to_vec(),
                    }
                },
            )
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(1))]
        /// The same on 200 random sets of four lanes.
        #[test]
        fn random_hands_in_lanes_are_each_hand_alone(
            sets in proptest::collection::vec(proptest::array::uniform4(random_case()), 200)
        ) {
            let model = crate::test_support::sawyer();
            let mut pressed = 0;
            for cases in &sets {
                let alone = lanes_against_alone(&model, cases);
                pressed += alone.iter().filter(|(s, _)| s.in_contact).count();
            }
            // Both branches taken many times over.
            assert!((200..600).contains(&pressed), "{pressed} of 800 pressed");
        }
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

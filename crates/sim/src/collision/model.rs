//! The collision world split Pinocchio's way: a [`CollisionModel`] (the link shapes, the
//! obstacles' shapes and laws, the pairs to test; fixed for a run, shared by every holder
//! through an `Arc`) and each holder's data (poses, contacts, warm starts, a free
//! obstacle's state; [`super::CollisionWorld`] pairs the two). The plant's world, the
//! estimator's and the speed limiter's are three data over one model.

use dynamics::FrameId;
use nalgebra::{Matrix3, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Pose as PPose;

use super::shape::{self, Geom};
use crate::contact::ContactLaw;
use crate::iso::{BodyModel, Region};
use crate::scenario::FREE_SUPPORT_HZ;

/// A collision shape fixed to a link.
#[derive(Clone, Debug)]
pub struct LinkShape {
    pub link: String,
    pub frame: FrameId,
    /// The moving body it rides on, `None` for the fixed base.
    pub body: Option<usize>,
    /// Shape frame in the body frame (world frame for the base) (m).
    pub local: dynamics::Pose,
    pub geom: Geom,
}

/// One `[[obstacles]]` entry, ready to collide.
#[derive(Clone, Debug)]
pub struct ObstacleBody {
    pub name: String,
    pub region: Region,
    pub geom: Geom,
    pub law: ContactLaw,
    /// The body model of ISO/TS 15066 Annex A it stands for, overrides applied; `None`
    /// for an object.
    pub body_model: Option<BodyModel>,
    /// A `"free"` obstacle's moving mass and support; `None` when clamped.
    pub free: Option<FreeBody>,
}

/// A `"free"` obstacle: a mass that translates under the contact force, held to its pose
/// (its keyframes') by a critically damped spring of [`FREE_SUPPORT_HZ`]. Its state
/// ([`FreeState`]) is integrated by the plant with the robot's; each world's data holds
/// the stage's copy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeBody {
    /// m_H (kg).
    pub mass: f64,
    /// The support's spring k_s (N/m) and damper c_s (N·s/m).
    pub support_stiffness: f64,
    pub support_damping: f64,
}

/// A free obstacle's displacement from its keyframes' pose (m, world) and its rate (m/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FreeState {
    pub offset: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

impl FreeBody {
    pub(super) fn new(mass: f64) -> Self {
        let w = 2.0 * std::f64::consts::PI * FREE_SUPPORT_HZ;
        Self {
            mass,
            support_stiffness: mass * w * w,
            support_damping: 2.0 * mass * w,
        }
    }

    /// The body's acceleration (m/s², world) under `force` (N, on the body) and its
    /// support, at the state `x`.
    pub fn acceleration(&self, x: &FreeState, force: &Vector3<f64>) -> Vector3<f64> {
        (force - x.offset * self.support_stiffness - x.velocity * self.support_damping) / self.mass
    }
}

/// Where an obstacle is now (a world's data).
#[derive(Clone, Copy, Debug)]
pub(super) struct Placement {
    pub pose: PPose,
    /// The (rotation, position) `pose` and `aabb` were made from.
    pub from: Option<(Matrix3<f64>, Vector3<f64>)>,
    pub velocity: Vector3<f64>,
    /// World bounding box now (m); unused for a plane.
    pub aabb: Aabb,
}

impl Placement {
    /// Not placed yet.
    pub fn none() -> Placement {
        Placement {
            pose: PPose::IDENTITY,
            from: None,
            velocity: Vector3::zeros(),
            aabb: Aabb::new_invalid(),
        }
    }

    /// World pose: rotation and position (m).
    pub fn rotation_position(&self) -> (Matrix3<f64>, Vector3<f64>) {
        let m = parry3d_f64::math::Mat3::from_quat(self.pose.rotation);
        let c = |i: usize| shape::from_p(m.col(i));
        (
            Matrix3::from_columns(&[c(0), c(1), c(2)]),
            shape::from_p(self.pose.translation),
        )
    }
}

/// What does not change during a run.
#[derive(Debug)]
pub struct CollisionModel {
    pub links: Vec<LinkShape>,
    pub obstacles: Vec<ObstacleBody>,
    /// Link-shape pairs that collide with each other (self-collision).
    pub(super) self_pairs: Vec<(usize, usize)>,
    /// With self-collision on and no pair left to check: why, one line for the run's
    /// warnings (else the option would do nothing without a word).
    pub(super) self_note: Option<String>,
    pub(super) self_law: ContactLaw,
}

/// What the other side of a contact is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Other {
    Obstacle(usize),
    Link(usize),
}

/// One contact point of the last evaluation, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// Index of the link shape in [`CollisionModel::links`].
    pub link: usize,
    pub other: Other,
    /// On the link's surface (m).
    pub point: Vector3<f64>,
    /// Unit normal pushing the link out (from the other side into the link).
    pub normal: Vector3<f64>,
    /// Penetration (m).
    pub depth: f64,
    /// Force on the link (N) and its normal part (N).
    pub force: Vector3<f64>,
    pub normal_force: f64,
    /// Speed at which the link's surface closes on the other side's along the normal
    /// (m/s, −n·v_rel; positive approaching).
    pub approach_speed: f64,
}

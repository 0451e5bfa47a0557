//! Where a contact reads the bodies' placement from: one state's [`Data`], or one lane of
//! the batched kernels' four-state data ([`LaneOf`]). A batch of plants evaluates each
//! plant's contacts straight from the lanes: copying every body's pose and joint twist out
//! of them into each plant's own `Data` was a sixth of the batched step.

use dynamics::{Data, F64x4, Motion, Pose};

/// The bodies placed at one state: each body's world pose and its joint's world twist
/// (about the world origin, per unit joint rate), as [`dynamics::body_placements`] leaves
/// them.
pub trait Placed {
    /// Body `b`'s pose in the world (m).
    fn body_pose(&self, b: usize) -> Pose;
    /// Joint `b`'s world twist per unit rate (m/s and rad/s per rad/s).
    fn joint_motion(&self, b: usize) -> Motion;
}

impl Placed for Data {
    #[inline(always)]
    fn body_pose(&self, b: usize) -> Pose {
        self.body_pose[b]
    }
    #[inline(always)]
    fn joint_motion(&self, b: usize) -> Motion {
        self.joint_motion[b]
    }
}

/// Lane `k` of four states placed side by side: its values are bit for bit those of the
/// state placed alone.
#[derive(Clone, Copy)]
pub struct LaneOf<'a> {
    pub data: &'a Data<F64x4>,
    pub k: usize,
}

impl Placed for LaneOf<'_> {
    #[inline(always)]
    fn body_pose(&self, b: usize) -> Pose {
        self.data.body_pose[b].lane(self.k)
    }
    #[inline(always)]
    fn joint_motion(&self, b: usize) -> Motion {
        self.data.joint_motion[b].lane(self.k)
    }
}

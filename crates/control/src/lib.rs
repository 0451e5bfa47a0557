//! Control side of the safe trajectory tracking loop: the quintic desired motion,
//! the computed-torque controller, trajectory scaling and external-torque estimators.
//!
//! Everything here is allocation-free once constructed: each type owns the buffers
//! (and, for model-based parts, its own [`dynamics::Model`] and [`dynamics::Data`]) it needs.

// Joint-indexed loops (`for j in 0..n`) read like the formulas they implement, over
// several vectors at once; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod computed_torque;
pub mod observer;
pub mod scaling;
pub mod trajectory;

pub use computed_torque::ComputedTorque;
pub use observer::{seed_estimate, MomentumObserver};
pub use scaling::{ScalingLaw, TimeStamp, TrajectoryScaling};
pub use trajectory::{Desired, Quintic, ReferenceMode};

/// An invalid controller, trajectory or scaling parameter; the message says which and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ControlError {
    pub message: String,
}

impl ControlError {
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }
}

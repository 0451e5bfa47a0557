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
pub mod params;
pub mod reaction_law;
pub mod scaling;
pub mod strategy;
pub mod trajectory;

pub use computed_torque::ComputedTorque;
pub use observer::{seed_estimate, MomentumObserver};
pub use params::ParamError;
pub use reaction_law::ReactionLaw;
pub use scaling::{ScalingLaw, TimeStamp, TrajectoryScaling};
pub use strategy::{Command, Detection, Reaction, Strategy, StrategyParams};
pub use trajectory::{Desired, Quintic, ReferenceMode};

#[cfg(test)]
pub(crate) mod test_support {
    /// The seed's arm: the built-in Sawyer without its head.
    pub fn sawyer() -> dynamics::Model {
        let mut m = dynamics::Model::load("builtin:sawyer").unwrap();
        m.remove_body("head").unwrap();
        m
    }

    /// The seed's start configuration (rad).
    pub const SEED_Q0: [f64; 7] = [0.0, -1.18, 0.0, 2.18, 0.0, -1.0008, 3.3161];
}

//! Simulation side of the safe trajectory tracking loop: scenarios, the plant with
//! sphere-plane contact, the moving obstacle, and the loop that wires one control tick.
//!
//! ```no_run
//! let scenario = sim::Scenario::seed();
//! let mut sim = sim::Simulation::new(&scenario)?;
//! while !sim.finished() {
//!     let r = sim.tick();
//!     println!("{:.3} s  s = {:.3}  fn = {:.1} N", r.t, r.s, r.normal_force);
//! }
//! # Ok::<(), sim::SimError>(())
//! ```

// Joint-indexed loops (`for j in 0..n`) read like the formulas they implement, over
// several vectors at once; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod contact;
pub mod integrator;
pub mod log;
pub mod noise;
pub mod obstacle;
pub mod plant;
pub mod report;
pub mod runner;
pub mod scenario;

pub use contact::{ContactParams, ContactState, Plane, SpherePlaneContact};
pub use integrator::{Integrator, Stepper};
pub use log::Log;
pub use obstacle::Obstacle;
pub use plant::{JointFriction, Plant};
pub use runner::{load_model, SimError, Simulation, Summary, TickRecord};
pub use scenario::{EstimatorKind, Scenario, ScenarioError};

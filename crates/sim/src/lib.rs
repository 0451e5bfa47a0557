//! Simulation side of the safe trajectory tracking loop: scenarios, the plant with
//! sphere-plane contact, the moving obstacle, and the loop that wires one control tick.
//!
//! # Driving the loop
//!
//! ```no_run
//! let scenario = sim::Scenario::seed();
//! let mut sim = sim::Simulation::new(&scenario)?;
//! while !sim.finished() {
//!     let r = sim.tick();
//!     println!("{:.3} s  s = {:.3}  fn = {:.1} N", r.t, r.s, r.normal_force);
//! }
//! sim.write_outputs(std::path::Path::new("out"))?; // log.csv, summary.json, plots
//! # Ok::<(), sim::SimError>(())
//! ```
//!
//! - Scenarios: [`Scenario::seed`], [`Scenario::from_file`], [`Scenario::from_toml_str`],
//!   [`Scenario::apply_set`] (`"scaling.enabled=false"`, values in TOML syntax),
//!   [`Scenario::validate`]. Errors are [`ScenarioError`]s, one line each.
//! - [`Simulation::new`] validates, loads the robot and preallocates everything;
//!   [`Simulation::tick`] runs one control period (allocation-free) and returns its
//!   [`TickRecord`]; [`Simulation::run_to_end`] runs the rest and returns the [`Summary`];
//!   [`Simulation::reset`] goes back to t = 0 keeping the live settings.
//! - Live settings, effective at the next tick: [`Simulation::set_scaling_enabled`],
//!   [`Simulation::set_gains`], [`Simulation::set_scaling_thresholds`],
//!   [`Simulation::set_estimator`], [`Simulation::set_plane_offset`] /
//!   [`Simulation::clear_plane_offset`]; [`Simulation::plane`] is the plane now.
//! - State: [`Simulation::time`], [`Simulation::finished`], [`Simulation::model`] (the
//!   plant's robot), [`Simulation::q`], [`Simulation::qdot`], [`Simulation::record`],
//!   [`Simulation::log`], [`Simulation::summary`].
//! - Outputs: [`Simulation::write_outputs`], [`report::write_comparison`], both written
//!   through a staging folder so nothing half-written is ever left behind.
//! - Timings for `safetrack bench`: [`bench::plant_step_ns`], [`bench::control_tick_ns`].
//!
//! Units are SI; vectors are world frame; joint vectors follow the model's joint order.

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

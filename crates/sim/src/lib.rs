//! Simulation side of the safe trajectory tracking loop: scenarios, the plant with
//! sphere-plane contact, the moving obstacle, sensing, estimators, and the loop that wires
//! one control tick. Writing the results (CSV, plots, tables) is the `report` crate's.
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
//! if let Some(d) = sim.diverged() {
//!     eprintln!("{d}");
//! }
//! # Ok::<(), sim::SimError>(())
//! ```
//!
//! - Scenarios: [`Scenario::load`] (file or seed, `--set`s, validated), [`Scenario::seed`],
//!   [`Scenario::from_file`], [`Scenario::from_toml_str`], [`Scenario::apply_set`]
//!   (`"scaling.enabled=false"`, values in TOML syntax), [`Scenario::validate`]. Errors are
//!   [`ScenarioError`]s, one line each.
//! - [`Simulation::new`] validates, loads the robot and preallocates everything;
//!   [`Simulation::tick`] runs one control period (allocation-free) and returns its
//!   [`TickRecord`]; [`Simulation::run_to_end`] runs the rest and returns the [`Summary`]
//!   or the [`Diverged`] that stopped it; [`Simulation::reset`] goes back to t = 0 keeping
//!   the live settings.
//! - Live settings, effective at the next tick: [`Simulation::live_settings`] /
//!   [`Simulation::apply_live`] ([`LiveSettings`]), or one at a time
//!   ([`Simulation::set_scaling_enabled`], [`Simulation::set_gains`], …);
//!   [`Simulation::plane`] is the plane now.
//! - State: [`Simulation::time`], [`Simulation::state`], [`Simulation::finished`],
//!   [`Simulation::model`] (the plant's robot), [`Simulation::q`], [`Simulation::record`],
//!   [`Simulation::log`], [`Simulation::summary`].
//! - Timings for `safetrack bench`: [`bench::plant_step_ns`], [`bench::control_tick_ns`].
//!
//! Units are SI; vectors are world frame; joint vectors follow the model's joint order.

// Joint-indexed loops (`for j in 0..n`) read like the formulas they implement, over
// several vectors at once; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod collision;
pub mod contact;
pub mod estimator;
pub mod events;
pub mod integrator;
pub mod iso;
pub mod live;
pub mod log;
pub mod mesh_file;
pub mod noise;
pub mod obstacle;
pub mod pfl;
pub mod plant;
pub mod record;
pub mod scenario;
pub mod scene;
pub mod sensing;
pub mod simulation;
pub mod stability;
pub mod stats;

pub use contact::{ContactLaw, ContactState, Plane, Sphere};
/// The rules of the control parameters, shared by every caller that checks one.
pub use control::params;
pub use estimator::EstimatorKind;
pub use integrator::{Integrator, Stepper};
pub use live::LiveSettings;
pub use log::Log;
pub use obstacle::Obstacle;
pub use plant::{JointFriction, Plant};
pub use record::TickRecord;
pub use scenario::{Scenario, ScenarioError, MAX_SCENARIO_BYTES};
pub use scene::Scene;
pub use simulation::{
    body_name, load_model, run_lockstep, Diverged, Grab, Lockstep, RunState, SimError, Simulation,
};
pub use stats::Summary;

#[cfg(test)]
pub(crate) mod test_support {
    /// The seed's arm: the built-in Sawyer without its head.
    pub fn sawyer() -> dynamics::Model {
        let mut m = dynamics::Model::load("builtin:sawyer").unwrap();
        m.remove_body("head").unwrap();
        m
    }

    /// The seed's start configuration (rad).
    pub const SEED_Q0: [f64; 7] = crate::scenario::SEED_Q0;

    /// A contact law for unit tests: 100 N/mm, 1000 N·s/m ramped in over 1 mm, μ 0.5.
    pub fn law() -> crate::contact::ContactLaw {
        crate::contact::ContactLaw {
            stiffness: 1e5,
            damping: 1e3,
            ramp: 1e-3,
            friction: 0.5,
            slip_velocity: 1e-3,
        }
    }
}

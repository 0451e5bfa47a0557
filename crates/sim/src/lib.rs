//! Simulation side of the safe trajectory tracking loop: scenarios, the plant with contact,
//! and the loop that wires one control tick.

pub mod scenario;

pub use scenario::{Scenario, ScenarioError};

//! What a run reports (scenario.md §8): statistics gathered over every tick (not only the
//! logged ones) and the summary written as `summary.json`.

use serde::Serialize;

use crate::record::TickRecord;

/// Serialised as `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Largest normal force over all ticks (N).
    pub peak_contact_force: f64,
    /// Normal force at the last tick (N).
    pub final_contact_force: f64,
    /// Time of the first tick in contact (s), `None` if never.
    pub first_contact_time: Option<f64>,
    pub final_time_stamp: f64,
    pub final_fs: f64,
    /// max |u_j| per joint (N·m).
    pub peak_abs_torque: Vec<f64>,
    /// ‖q − q1‖ at the end (rad).
    pub final_joint_error: f64,
    /// Simulated time (s).
    pub sim_duration: f64,
    pub ticks: usize,
    /// Wall-clock time of the loop alone, no I/O (s).
    pub wall_time_s: f64,
    pub scaling_enabled: bool,
    pub joint_names: Vec<String>,
}

/// Running statistics over the ticks so far.
#[derive(Clone, Debug)]
pub struct Stats {
    pub peak_force: f64,
    pub first_contact: Option<f64>,
    pub peak_abs_u: Vec<f64>,
    /// Wall-clock time spent in the loop (s).
    pub wall_time_s: f64,
}

impl Stats {
    pub fn new(dof: usize) -> Self {
        Self {
            peak_force: 0.0,
            first_contact: None,
            peak_abs_u: vec![0.0; dof],
            wall_time_s: 0.0,
        }
    }

    pub fn reset(&mut self) {
        self.peak_force = 0.0;
        self.first_contact = None;
        self.peak_abs_u.fill(0.0);
        self.wall_time_s = 0.0;
    }

    /// Takes in one tick's record.
    pub fn observe(&mut self, r: &TickRecord) {
        self.peak_force = self.peak_force.max(r.normal_force);
        if r.in_contact && self.first_contact.is_none() {
            self.first_contact = Some(r.t);
        }
        for (p, u) in self.peak_abs_u.iter_mut().zip(&r.u) {
            *p = p.max(u.abs());
        }
    }
}

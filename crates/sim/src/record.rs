//! The record of one control tick: the loop's output.

use nalgebra::Vector3;

/// Everything that happened in one control tick `i`, at time `t_i = i Δt`: the loop's
/// output, written once per tick and read by the log, the statistics and the GUI; no
/// block reads it back. Joint vectors are in model joint order; 3-vectors are world frame.
/// States and forces are those at the start of the tick (before the plant moves); `u` is
/// the torque held over the tick.
#[derive(Clone, Debug, PartialEq)]
pub struct TickRecord {
    /// Tick index i.
    pub tick: usize,
    /// Time t_i (s).
    pub t: f64,
    /// Time stamp s_i (s) and its rate fs_i.
    pub s: f64,
    pub fs: f64,
    /// True joint positions (rad) and velocities (rad/s) at t_i.
    pub q: Vec<f64>,
    pub qdot: Vec<f64>,
    /// Desired positions (rad), velocities (rad/s), accelerations (rad/s²) at s_i.
    pub q_desired: Vec<f64>,
    pub qdot_desired: Vec<f64>,
    pub qddot_desired: Vec<f64>,
    /// Commanded torque u_i (N·m).
    pub u: Vec<f64>,
    /// The external-torque estimate the scaling used at this tick (N·m).
    pub tau_ext: Vec<f64>,
    /// The seed's estimate `u_{i-1} - τ̂_{i-1}` (N·m), always computed.
    pub tau_ext_seed: Vec<f64>,
    /// True external joint torque `J(pc)ᵀ F` (N·m), averaged over the period that ended
    /// at t_i (what acted while the sensors' last period ran; the estimators estimate
    /// that same period). The instant sample would alias stick-phase friction that
    /// chatters within an integrator step.
    pub tau_ext_true: Vec<f64>,
    /// Contact-force estimate `F̂ = (Jᵀ)⁺ τ̂ext` at the sphere's plane-facing point (N).
    pub force_estimate: Vector3<f64>,
    /// `n·F̂` (N).
    pub normal_force_estimate: f64,
    /// Normal contact force fn (N) and full contact force F (N).
    pub normal_force: f64,
    pub force: Vector3<f64>,
    /// Contact force averaged over the period that ended at t_i, like `tau_ext_true` (N).
    pub force_mean: Vector3<f64>,
    /// Contact point pc = c - r n (m), also when apart (the sphere point nearest the plane).
    pub contact_point: Vector3<f64>,
    /// Sphere centre c (m).
    pub sphere_centre: Vector3<f64>,
    /// Plane point and unit normal (m) at t_i.
    pub plane_point: Vector3<f64>,
    pub plane_normal: Vector3<f64>,
    pub in_contact: bool,
    /// Penetration δ (m), negative when apart.
    pub penetration: f64,
}

impl TickRecord {
    pub(crate) fn zeros(dof: usize) -> Self {
        let z = || vec![0.0; dof];
        Self {
            tick: 0,
            t: 0.0,
            s: 0.0,
            fs: 1.0,
            q: z(),
            qdot: z(),
            q_desired: z(),
            qdot_desired: z(),
            qddot_desired: z(),
            u: z(),
            tau_ext: z(),
            tau_ext_seed: z(),
            tau_ext_true: z(),
            force_estimate: Vector3::zeros(),
            normal_force_estimate: 0.0,
            normal_force: 0.0,
            force: Vector3::zeros(),
            force_mean: Vector3::zeros(),
            contact_point: Vector3::zeros(),
            sphere_centre: Vector3::zeros(),
            plane_point: Vector3::zeros(),
            plane_normal: Vector3::zeros(),
            in_contact: false,
            penetration: f64::NEG_INFINITY,
        }
    }
}

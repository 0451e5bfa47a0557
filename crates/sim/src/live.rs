//! The settings a user may change while a run goes on (the GUI's switch, fields and
//! sliders; the scenario's timed events, `crate::events`), as one value: read from the loop, applied to
//! it, kept across a reset or a rebuild.

use nalgebra::Vector3;

use crate::estimator::EstimatorKind;

#[derive(Clone, Debug, PartialEq)]
pub struct LiveSettings {
    pub scaling_enabled: bool,
    /// ωn (rad/s) and ζ of the computed-torque controller.
    pub natural_frequency: f64,
    pub damping_ratio: f64,
    /// Scaling thresholds (N·m).
    pub tau_low: f64,
    pub tau_stop: f64,
    pub estimator: EstimatorKind,
    /// Plane displacement along its normal from the scenario's point (m, + towards the
    /// robot), overriding the keyframes; `None` follows the scenario.
    pub plane_offset: Option<f64>,
    /// Each `[[obstacles]]` entry's displacement from its position at t = 0 (m, world),
    /// overriding its keyframes; `None` follows the scenario.
    pub obstacle_offsets: Vec<Option<Vector3<f64>>>,
}

//! `[pfl]`: power and force limiting before the touch (ISO/TS 15066, Haddadin's Safe
//! Motion Unit): trajectory scaling that keeps every robot point approaching a body region
//! at a speed from which it arrives no faster than the permissible speed there.

use serde::{Deserialize, Serialize};

/// `[pfl]`: speed limiting towards the `[[obstacles]]` that stand for a body region.
///
/// The controller is taken to know where the body regions are, as a safety layer with a
/// workspace model or a person tracker would: `margin` covers such a tracker's error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PflSpec {
    /// Caps fs so that, towards each body-region obstacle, the robot's nearest point
    /// arrives no faster than the permissible speed there (needs `collision.links`).
    pub enabled: bool,
    /// Distance (m) taken off every measured gap: the error of the tracker that tells
    /// where the person is. Within it the speed allowed is the permissible speed.
    pub margin: f64,
    /// Deceleration (m/s²) the braking curve assumes once braking has begun.
    pub deceleration: f64,
    /// Time (s) from a lower cap to the arm slowing: the scaling law's response and the
    /// controller's lag (the second_order law at the seed's 10 rad/s and ζ = 1 lags by
    /// about 2ζ/ω = 0.2 s). At a gap d (less the margin) the approach speed allowed is the v
    /// from which the arm, running on for this time and then braking, arrives at v_max:
    /// v T + (v² − v_max²) / (2 a) = d.
    pub latency: f64,
    /// Gap (m) beyond which an obstacle sets no limit (its pairs are not queried).
    pub reach: f64,
}

impl Default for PflSpec {
    fn default() -> Self {
        Self {
            enabled: false,
            margin: 0.0,
            deceleration: 2.0,
            latency: 0.25,
            reach: 1.0,
        }
    }
}

//! Reaction strategies once a collision is detected (Haddadin, De Luca, Albu-Schäffer,
//! *Robot Collisions: A Survey on Detection, Isolation, and Identification*, T-RO 2017,
//! §VIII): besides trajectory scaling (`scaling.rs`), which reacts continuously,
//!
//! - `stop`: bring the time stamp to rest as fast as the rate allows, and hold;
//! - `reflex`: run the path backwards (fs = −1) for a set time, then hold;
//! - `float`: switch the controller to gravity compensation with damping,
//!   `u = G(q) − D q̇`, so the arm yields to the contact; once the estimate has fallen
//!   below the release threshold, hold where the arm came to.
//!
//! Detection is a threshold with hysteresis on the estimate: on when the magnitude passes
//! `threshold`, off when it falls below `release`. The magnitude is the 2-norm of τ̂ext, or
//! its largest joint entry (the survey's per-joint thresholds, one level for all joints).

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};

/// Which reaction the loop runs (`reaction.strategy`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// Trajectory scaling by `scaling.law` (or nothing with `scaling.enabled = false`).
    Scaling,
    Stop,
    Reflex,
    Float,
}

/// What the magnitude of τ̂ext is for detection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Detection {
    /// ‖τ̂ext‖₂ (N·m).
    Norm,
    /// max_j |τ̂ext_j| (N·m).
    PerJoint,
}

/// Parameters of the detection and of the discrete strategies (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrategyParams {
    pub detection: Detection,
    /// Detection on above this magnitude (N·m).
    pub threshold: f64,
    /// Detection off below this magnitude (N·m), `release < threshold`.
    pub release: f64,
    /// How long `reflex` runs the path back (s).
    pub reflex_time: f64,
    /// D of `float` (1/s): each joint's motion decays with time constant 1/D.
    pub float_damping: f64,
}

impl StrategyParams {
    pub fn check(&self) -> Result<(), ParamError> {
        params::non_negative("release", self.release, "N·m")?;
        params::positive("threshold", self.threshold, "N·m")?;
        if self.release >= self.threshold {
            return Err(ParamError::ReleaseOrder {
                threshold: self.threshold,
                release: self.release,
            });
        }
        params::positive("reflex_time", self.reflex_time, "s")?;
        params::non_negative("float_damping", self.float_damping, "1/s")
    }
}

/// What the controller does this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Track the path, the time-stamp rate moving towards `fs_target` at the rate limit.
    Track { fs_target: f64 },
    /// `u = G(q) − M(q) D q̇` (D in 1/s): the arm yields.
    Float { damping: f64 },
    /// Hold the configuration the arm had when the float ended.
    Hold,
}

/// The detection state and the phase of a discrete strategy.
#[derive(Clone, Debug)]
pub struct Reaction {
    strategy: Strategy,
    params: StrategyParams,
    /// Detection with hysteresis, on at this tick.
    detected: bool,
    /// Time of the first detection (s), when the strategy latched.
    triggered_at: Option<f64>,
    /// `float` has released: the arm holds.
    released: bool,
}

impl Reaction {
    pub fn new(strategy: Strategy, params: StrategyParams) -> Result<Self, ParamError> {
        params.check()?;
        Ok(Self {
            strategy,
            params,
            detected: false,
            triggered_at: None,
            released: false,
        })
    }

    pub fn strategy(&self) -> Strategy {
        self.strategy
    }

    pub fn reset(&mut self) {
        self.detected = false;
        self.triggered_at = None;
        self.released = false;
    }

    /// When the strategy first reacted (s), if it has.
    pub fn triggered_at(&self) -> Option<f64> {
        self.triggered_at
    }

    fn magnitude(&self, tau_ext: &[f64]) -> f64 {
        match self.params.detection {
            Detection::Norm => tau_ext.iter().map(|v| v * v).sum::<f64>().sqrt(),
            Detection::PerJoint => tau_ext.iter().fold(0.0, |m, v| m.max(v.abs())),
        }
    }

    /// One tick at time `t` (s) with this tick's estimate (N·m). `Scaling` never latches:
    /// it always returns `Track { fs_target: 1 }` and the scaling law does the rest.
    pub fn update(&mut self, tau_ext: &[f64], t: f64) -> Command {
        let m = self.magnitude(tau_ext);
        let p = &self.params;
        self.detected = if self.detected {
            m >= p.release
        } else {
            m > p.threshold
        };
        if self.strategy == Strategy::Scaling {
            return Command::Track { fs_target: 1.0 };
        }
        if self.detected && self.triggered_at.is_none() {
            self.triggered_at = Some(t);
        }
        let Some(t0) = self.triggered_at else {
            return Command::Track { fs_target: 1.0 };
        };
        match self.strategy {
            Strategy::Scaling => unreachable!("returned above"),
            Strategy::Stop => Command::Track { fs_target: 0.0 },
            Strategy::Reflex if t - t0 < p.reflex_time => Command::Track { fs_target: -1.0 },
            Strategy::Reflex => Command::Track { fs_target: 0.0 },
            Strategy::Float => {
                self.released |= !self.detected;
                if self.released {
                    Command::Hold
                } else {
                    Command::Float {
                        damping: p.float_damping,
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> StrategyParams {
        StrategyParams {
            detection: Detection::Norm,
            threshold: 6.0,
            release: 2.0,
            reflex_time: 0.3,
            float_damping: 2.0,
        }
    }

    #[test]
    fn detection_has_hysteresis_and_the_strategies_latch() {
        let mut stop = Reaction::new(Strategy::Stop, params()).unwrap();
        assert_eq!(stop.update(&[5.0], 0.0), Command::Track { fs_target: 1.0 });
        assert_eq!(
            stop.update(&[3.0, 5.3], 0.1),
            Command::Track { fs_target: 0.0 }
        );
        assert_eq!(stop.triggered_at(), Some(0.1));
        // Latched: a falling estimate does not restart the motion.
        assert_eq!(stop.update(&[0.0], 0.2), Command::Track { fs_target: 0.0 });

        let mut reflex = Reaction::new(Strategy::Reflex, params()).unwrap();
        reflex.update(&[7.0], 1.0);
        assert_eq!(
            reflex.update(&[0.0], 1.29),
            Command::Track { fs_target: -1.0 }
        );
        assert_eq!(
            reflex.update(&[0.0], 1.31),
            Command::Track { fs_target: 0.0 }
        );

        let mut float = Reaction::new(Strategy::Float, params()).unwrap();
        assert!(matches!(float.update(&[7.0], 0.0), Command::Float { .. }));
        // Between release and threshold it keeps floating (hysteresis) ...
        assert!(matches!(float.update(&[3.0], 0.1), Command::Float { .. }));
        // ... below the release it holds, and stays holding.
        assert_eq!(float.update(&[1.0], 0.2), Command::Hold);
        assert_eq!(float.update(&[9.0], 0.3), Command::Hold);
        float.reset();
        assert_eq!(float.update(&[1.0], 0.0), Command::Track { fs_target: 1.0 });
    }

    #[test]
    fn per_joint_detection_takes_the_largest_entry() {
        let p = StrategyParams {
            detection: Detection::PerJoint,
            ..params()
        };
        let mut stop = Reaction::new(Strategy::Stop, p).unwrap();
        // ‖(5, 5)‖ = 7.07 > 6 but no joint passes 6.
        assert_eq!(
            stop.update(&[5.0, 5.0], 0.0),
            Command::Track { fs_target: 1.0 }
        );
        assert_eq!(
            stop.update(&[0.0, -6.5], 0.0),
            Command::Track { fs_target: 0.0 }
        );
    }

    #[test]
    fn bad_parameters_are_refused() {
        let bad = |f: fn(&mut StrategyParams)| {
            let mut p = params();
            f(&mut p);
            Reaction::new(Strategy::Stop, p).unwrap_err().param()
        };
        assert_eq!(bad(|p| p.release = 7.0), "release");
        // The message gives the value the user wrote, not its distance to the threshold.
        let mut p = params();
        p.release = 50.0;
        let e = Reaction::new(Strategy::Stop, p).unwrap_err();
        assert_eq!(
            e.problem(),
            format!("must be below the threshold ({} N·m), got 50", p.threshold)
        );
        assert_eq!(bad(|p| p.threshold = f64::NAN), "threshold");
        assert_eq!(bad(|p| p.reflex_time = 0.0), "reflex_time");
        assert_eq!(bad(|p| p.float_damping = -1.0), "float_damping");
    }
}

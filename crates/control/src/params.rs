//! The rules every control parameter must obey, in one place. The scenario loader, `--set`,
//! the live setters of the simulation (and so the GUI) and the constructors here all call
//! these functions, so a value is accepted or refused the same way wherever it comes from.

/// A refused parameter. `param` is the parameter's own name (`tau_stop`, `rate`, …);
/// [`ParamError::problem`] says what is wrong without repeating it, for callers that put
/// the name of the field first (`scaling.tau_stop: must be …`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("{param} {}", self.problem())]
    NotFinite { param: &'static str, value: f64 },
    #[error("{param} {}", self.problem())]
    NotPositive {
        param: &'static str,
        unit: &'static str,
        value: f64,
    },
    #[error("{param} {}", self.problem())]
    Negative {
        param: &'static str,
        unit: &'static str,
        value: f64,
    },
    /// `tau_stop <= tau_low` (N·m): the linear law would divide by zero or invert.
    #[error("tau_stop {}", self.problem())]
    ThresholdOrder { tau_low: f64, tau_stop: f64 },
    /// `release >= threshold` (N·m): detection would never switch off.
    #[error("release {}", self.problem())]
    ReleaseOrder { threshold: f64, release: f64 },
    /// `K Δt >= 1`: the discrete observer overshoots and oscillates.
    #[error("observer_gain {}", self.problem())]
    UnstableObserver { product: f64 },
    /// Two vectors that must have one entry per joint do not.
    #[error("{param} {}", self.problem())]
    Length {
        param: &'static str,
        len: usize,
        other: &'static str,
        other_len: usize,
    },
}

impl ParamError {
    /// The parameter refused (`tau_stop` for a threshold order, `observer_gain` for an
    /// unstable observer).
    pub fn param(&self) -> &'static str {
        match self {
            Self::NotFinite { param, .. }
            | Self::NotPositive { param, .. }
            | Self::Negative { param, .. }
            | Self::Length { param, .. } => param,
            Self::ThresholdOrder { .. } => "tau_stop",
            Self::ReleaseOrder { .. } => "release",
            Self::UnstableObserver { .. } => "observer_gain",
        }
    }

    /// What is wrong, without the parameter's name.
    pub fn problem(&self) -> String {
        match self {
            Self::NotFinite { value, .. } => format!("is {value}, must be a finite number"),
            Self::NotPositive { unit, value, .. } => {
                format!("must be positive ({unit}), got {value}")
            }
            Self::Negative { unit, value, .. } => {
                format!("must not be negative ({unit}), got {value}")
            }
            Self::ThresholdOrder { tau_low, tau_stop } => {
                format!("must be greater than tau_low ({tau_low}), got {tau_stop}")
            }
            Self::ReleaseOrder { threshold, release } => {
                format!("must be below the threshold ({threshold} N·m), got {release}")
            }
            Self::UnstableObserver { product } => {
                format!("× period must be below 1 for a stable observer, got {product}")
            }
            Self::Length {
                len,
                other,
                other_len,
                ..
            } => format!("has {len} entries but {other} has {other_len}"),
        }
    }
}

/// `value` finite.
pub fn finite(param: &'static str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParamError::NotFinite { param, value })
    }
}

/// `value` finite and `> 0`, in `unit`.
pub fn positive(param: &'static str, value: f64, unit: &'static str) -> Result<(), ParamError> {
    finite(param, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::NotPositive { param, unit, value })
    }
}

/// `value` finite and `>= 0`, in `unit`.
pub fn non_negative(param: &'static str, value: f64, unit: &'static str) -> Result<(), ParamError> {
    finite(param, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::Negative { param, unit, value })
    }
}

/// The computed-torque gains: ωn (rad/s) and ζ, both positive.
pub fn check_gains(natural_frequency: f64, damping_ratio: f64) -> Result<(), ParamError> {
    positive("natural_frequency", natural_frequency, "rad/s")?;
    positive("damping_ratio", damping_ratio, "dimensionless")
}

/// The scaling thresholds (N·m): `0 <= tau_low < tau_stop`, both finite.
pub fn check_thresholds(tau_low: f64, tau_stop: f64) -> Result<(), ParamError> {
    non_negative("tau_low", tau_low, "N·m")?;
    finite("tau_stop", tau_stop)?;
    if tau_stop <= tau_low {
        return Err(ParamError::ThresholdOrder { tau_low, tau_stop });
    }
    Ok(())
}

/// The largest change of fs per second (1/s), positive.
pub fn check_rate(rate: f64) -> Result<(), ParamError> {
    positive("rate", rate, "1/s")
}

/// The control period Δt (s), positive.
pub fn check_period(period: f64) -> Result<(), ParamError> {
    positive("period", period, "s")
}

/// The momentum observer's gain K (1/s) at period Δt (s): positive, and `K Δt < 1` so the
/// discrete first-order filter it forms is monotone.
pub fn check_observer_gain(gain: f64, period: f64) -> Result<(), ParamError> {
    positive("observer_gain", gain, "1/s")?;
    check_period(period)?;
    if gain * period >= 1.0 {
        return Err(ParamError::UnstableObserver {
            product: gain * period,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_and_messages() {
        assert!(check_gains(10.0, 1.0).is_ok());
        let e = check_gains(-1.0, 1.0).unwrap_err();
        assert_eq!(e.param(), "natural_frequency");
        assert!(e.to_string().contains("positive"), "{e}");
        let e = check_gains(1.0, f64::NAN).unwrap_err();
        assert_eq!(e.param(), "damping_ratio");
        assert!(e.to_string().contains("finite"), "{e}");
        assert!(check_thresholds(0.0, 1e-9).is_ok());
        let e = check_thresholds(5.0, 4.0).unwrap_err();
        assert_eq!(e.param(), "tau_stop");
        assert_eq!(e.problem(), "must be greater than tau_low (5), got 4");
        assert_eq!(check_thresholds(-1.0, 4.0).unwrap_err().param(), "tau_low");
        assert!(check_observer_gain(999.0, 1e-3).is_ok());
        let e = check_observer_gain(1000.0, 1e-3).unwrap_err();
        assert_eq!(e.param(), "observer_gain");
        assert!(!e.to_string().contains('\n'));
        assert!(check_rate(0.0).is_err());
        assert!(check_period(f64::INFINITY).is_err());
    }
}

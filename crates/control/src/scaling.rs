//! Trajectory scaling (scenario.md §4): the time stamp `s` that replaces time when the
//! desired motion is evaluated, slowed, stopped or reversed when the external torque
//! estimate grows.

use crate::params::{self, ParamError};
use crate::reaction_law::{self, ReactionLaw};

/// The law mapping the external-torque magnitude to a target time-stamp rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScalingLaw {
    /// `target = clamp((tau_stop - m) / (tau_stop - tau_low), -1, 1)`, rate limited
    /// (scenario.md §4, the reference for comparisons).
    Linear,
    /// fs follows the linear target through damped second-order dynamics with bounded s̈
    /// (reaction_law.rs, docs/reaction_law.md): no two-tick cycle in contact.
    SecondOrder,
}

/// The time stamp after one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStamp {
    /// Time stamp `s_i` (s of nominal time).
    pub s: f64,
    /// Rate `fs_i` (dimensionless; 1 = nominal speed, 0 = stopped, < 0 = backwards).
    pub fs: f64,
    /// `ṡ` used by the scaled reference: `fs_i`.
    pub s_dot: f64,
    /// `s̈` used by the scaled reference: `(fs_i - fs_{i-1}) / Δt` (1/s); 0 while disabled.
    pub s_ddot: f64,
}

/// `target_i` of the linear law for an estimate magnitude `m` (N·m).
pub fn linear_target(m: f64, tau_low: f64, tau_stop: f64) -> f64 {
    ((tau_stop - m) / (tau_stop - tau_low)).clamp(-1.0, 1.0)
}

/// Trajectory scaling state machine. Call [`TrajectoryScaling::update`] exactly once per
/// control tick; the first call after construction or [`TrajectoryScaling::reset`] is
/// tick 0, which has no estimate: `s_0 = 0`, `fs_0 = 1`.
#[derive(Clone, Debug)]
pub struct TrajectoryScaling {
    law: ScalingLaw,
    tau_low: f64,
    tau_stop: f64,
    /// Maximum change of `fs` per second (1/s).
    rate: f64,
    enabled: bool,
    /// Index of the next tick.
    tick: u64,
    s: f64,
    fs: f64,
    /// Time t_{i} of the last update (s), where a switch-off continues from.
    t_last: f64,
    /// While disabled `s_i = t_i + offset`: 0 when disabled from the start (so `s_i = t_i`
    /// exactly, as the seed does), otherwise the lag accumulated while enabled.
    offset: f64,
    /// State of `ScalingLaw::SecondOrder`.
    reaction: ReactionLaw,
}

impl TrajectoryScaling {
    /// A scaling with thresholds `tau_low < tau_stop` (N·m) and `rate` (1/s, > 0); the
    /// `second_order` law starts with its default ω and ζ
    /// ([`TrajectoryScaling::set_reaction_dynamics`]).
    pub fn new(
        law: ScalingLaw,
        tau_low: f64,
        tau_stop: f64,
        rate: f64,
        enabled: bool,
    ) -> Result<Self, ParamError> {
        params::check_thresholds(tau_low, tau_stop)?;
        params::check_rate(rate)?;
        let reaction = ReactionLaw::new(
            reaction_law::DEFAULT_BANDWIDTH,
            reaction_law::DEFAULT_DAMPING,
        )?;
        Ok(Self {
            law,
            tau_low,
            tau_stop,
            rate,
            enabled,
            tick: 0,
            s: 0.0,
            fs: 1.0,
            t_last: 0.0,
            offset: 0.0,
            reaction,
        })
    }

    /// ω (rad/s) and ζ of the `second_order` law from the next tick on (checked against
    /// the period by `reaction_law::check_dynamics` where the period is known); on error
    /// the old ones stay.
    pub fn set_reaction_dynamics(
        &mut self,
        bandwidth: f64,
        damping: f64,
    ) -> Result<(), ParamError> {
        self.reaction.set_dynamics(bandwidth, damping)
    }

    /// (ω rad/s, ζ) of the `second_order` law.
    pub fn reaction_dynamics(&self) -> (f64, f64) {
        self.reaction.dynamics()
    }

    /// Back to tick 0 (`s = 0`, `fs = 1`), keeping the parameters and the enabled flag.
    pub fn reset(&mut self) {
        self.tick = 0;
        self.s = 0.0;
        self.fs = 1.0;
        self.t_last = 0.0;
        self.offset = 0.0;
        self.reaction.reset();
    }

    pub fn enabled(&self) -> bool {
        self.enabled
    }
    pub fn thresholds(&self) -> (f64, f64) {
        (self.tau_low, self.tau_stop)
    }
    /// Current time stamp `s` (s) and rate `fs`.
    pub fn s(&self) -> f64 {
        self.s
    }
    pub fn fs(&self) -> f64 {
        self.fs
    }

    /// Switch scaling on or off; takes effect at the next tick. Switching off continues the
    /// time stamp at nominal speed from where it is (no jump back to `t`).
    pub fn set_enabled(&mut self, enabled: bool) {
        if self.enabled && !enabled {
            self.offset = self.s - self.t_last;
        }
        self.enabled = enabled;
    }

    /// New thresholds (N·m), taking effect at the next tick.
    pub fn set_thresholds(&mut self, tau_low: f64, tau_stop: f64) -> Result<(), ParamError> {
        params::check_thresholds(tau_low, tau_stop)?;
        self.tau_low = tau_low;
        self.tau_stop = tau_stop;
        Ok(())
    }

    /// Starts tick i: its time, and tick 0's fixed stamp (no estimate yet: `s_0 = 0`,
    /// `fs_0 = 1`).
    fn begin_tick(&mut self, dt: f64) -> Option<TimeStamp> {
        let i = self.tick;
        self.tick += 1;
        self.t_last = i as f64 * dt;
        (i == 0).then(|| {
            self.s = 0.0;
            self.fs = 1.0;
            TimeStamp {
                s: 0.0,
                fs: 1.0,
                s_dot: 1.0,
                s_ddot: 0.0,
            }
        })
    }

    /// fs one rate-limited step towards `target`.
    fn step_towards(&mut self, target: f64, dt: f64) -> TimeStamp {
        let fs = self.rate_limited(target, dt);
        self.advance_to(fs, dt)
    }

    /// The fs one step of at most `rate · Δt` from the current one towards `target`.
    fn rate_limited(&self, target: f64, dt: f64) -> f64 {
        let step = self.rate * dt;
        self.fs + (target - self.fs).clamp(-step, step)
    }

    /// The fs the scenario's law gives towards `target` this tick (not yet taken).
    fn law_step(&mut self, target: f64, dt: f64) -> f64 {
        match self.law {
            ScalingLaw::Linear => self.rate_limited(target, dt),
            ScalingLaw::SecondOrder => self.reaction.update(target, self.fs, self.rate, dt),
        }
    }

    /// The new rate `fs` for this tick: s integrated (never below 0), s̈ its change.
    fn advance_to(&mut self, fs: f64, dt: f64) -> TimeStamp {
        let fs_prev = self.fs;
        self.fs = fs;
        self.s = (self.s + self.fs * dt).max(0.0);
        TimeStamp {
            s: self.s,
            fs: self.fs,
            s_dot: self.fs,
            s_ddot: (self.fs - fs_prev) / dt,
        }
    }

    /// Advances one tick of `dt` seconds moving fs towards `fs_target` at the rate limit,
    /// whatever the law and the enabled flag: the time stamp of the discrete reaction
    /// strategies (stop, reflex, float).
    pub fn update_towards(&mut self, fs_target: f64, dt: f64) -> TimeStamp {
        self.begin_tick(dt)
            .unwrap_or_else(|| self.step_towards(fs_target, dt))
    }

    /// [`TrajectoryScaling::update_towards`] with fs never above `cap` (power and force
    /// limiting under the discrete strategies).
    pub fn update_towards_capped(&mut self, fs_target: f64, cap: f64, dt: f64) -> TimeStamp {
        if let Some(ts) = self.begin_tick(dt) {
            return ts;
        }
        let fs = self.rate_limited(fs_target.min(cap), dt);
        self.advance_to(fs.min(cap), dt)
    }

    /// [`TrajectoryScaling::update`] with the target capped at `cap` (power and force
    /// limiting: the fastest rate at which the path keeps to the permissible speeds). The
    /// cap acts whether or not the torque-driven scaling is enabled; it goes through the
    /// scenario's law (the second-order one smooths it). Once this has run, s is
    /// integrated (never `t` plus an offset again).
    pub fn update_capped(&mut self, tau_ext: &[f64], cap: f64, dt: f64) -> TimeStamp {
        if let Some(ts) = self.begin_tick(dt) {
            return ts;
        }
        let m = tau_ext.iter().map(|v| v * v).sum::<f64>().sqrt();
        let target = if self.enabled {
            linear_target(m, self.tau_low, self.tau_stop).min(cap)
        } else {
            cap
        };
        // The law moves fs towards the capped target; the cap is also a ceiling, since the
        // law's lag (about 2ζ/ω) would arrive late where the path speeds up towards the
        // body. The cap is a continuous function of the state, so the ceiling does not
        // chatter.
        let fs = self.law_step(target, dt);
        self.advance_to(fs.min(cap), dt)
    }

    /// Advances one tick of `dt` seconds given the external-torque estimate `tau_ext` (N·m,
    /// per joint) of this tick; the estimate is ignored at tick 0.
    pub fn update(&mut self, tau_ext: &[f64], dt: f64) -> TimeStamp {
        if let Some(ts) = self.begin_tick(dt) {
            return ts;
        }
        if !self.enabled {
            self.fs = 1.0;
            self.s = self.t_last + self.offset;
            return TimeStamp {
                s: self.s,
                fs: 1.0,
                s_dot: 1.0,
                s_ddot: 0.0,
            };
        }
        let m = tau_ext.iter().map(|v| v * v).sum::<f64>().sqrt();
        let target = linear_target(m, self.tau_low, self.tau_stop);
        let fs = self.law_step(target, dt);
        self.advance_to(fs, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-3;

    fn seed(enabled: bool) -> TrajectoryScaling {
        TrajectoryScaling::new(ScalingLaw::Linear, 2.0, 6.0, 20.0, enabled).unwrap()
    }

    #[test]
    fn target_is_the_linear_law() {
        assert_eq!(linear_target(0.0, 2.0, 6.0), 1.0);
        assert_eq!(linear_target(2.0, 2.0, 6.0), 1.0);
        assert_eq!(linear_target(4.0, 2.0, 6.0), 0.5);
        assert_eq!(linear_target(6.0, 2.0, 6.0), 0.0);
        assert_eq!(linear_target(8.0, 2.0, 6.0), -0.5);
        assert_eq!(linear_target(100.0, 2.0, 6.0), -1.0);
    }

    #[test]
    fn tick_zero_ignores_the_estimate() {
        let mut sc = seed(true);
        let ts = sc.update(&[100.0], DT);
        assert_eq!((ts.s, ts.fs), (0.0, 1.0));
        let ts = sc.update(&[0.0], DT);
        assert_eq!((ts.s, ts.fs), (1e-3, 1.0));
    }

    #[test]
    fn rate_limits_fs_and_stops_at_tau_stop() {
        let mut sc = seed(true);
        sc.update(&[], DT);
        let ts = sc.update(&[6.0], DT);
        // One tick may change fs by rate·Δt = 0.02.
        assert!((ts.fs - 0.98).abs() < 1e-15);
        assert!((ts.s_ddot - (-20.0)).abs() < 1e-9);
        assert!((ts.s - 0.98e-3).abs() < 1e-15);
        for _ in 0..100 {
            sc.update(&[6.0], DT);
        }
        assert!(sc.fs().abs() < 1e-12);
        let s = sc.s();
        let ts = sc.update(&[6.0], DT);
        assert!((ts.s - s).abs() < 1e-15);
    }

    #[test]
    fn time_stamp_never_goes_below_zero() {
        let mut sc = seed(true);
        sc.update(&[], DT);
        for _ in 0..1000 {
            let ts = sc.update(&[50.0], DT);
            assert!(ts.s >= 0.0);
        }
        assert_eq!(sc.s(), 0.0);
        assert!((sc.fs() + 1.0).abs() < 1e-12);
    }

    #[test]
    fn disabled_follows_time_exactly() {
        let mut sc = seed(false);
        for i in 0..5000u32 {
            let ts = sc.update(&[1e3], DT);
            assert_eq!(ts.s, i as f64 * 1e-3);
            assert_eq!(ts.fs, 1.0);
        }
    }

    #[test]
    fn disabling_live_keeps_the_lag() {
        let mut sc = seed(true);
        sc.update(&[], DT);
        for _ in 0..200 {
            sc.update(&[6.0], DT);
        }
        let s = sc.s();
        sc.set_enabled(false);
        let ts = sc.update(&[6.0], DT);
        assert!((ts.s - (s + 1e-3)).abs() < 1e-12);
        assert_eq!(ts.s_ddot, 0.0);
        sc.set_enabled(true);
        let ts = sc.update(&[0.0], DT);
        assert_eq!(ts.fs, 1.0);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(TrajectoryScaling::new(ScalingLaw::Linear, 3.0, 3.0, 20.0, true).is_err());
        assert!(TrajectoryScaling::new(ScalingLaw::Linear, 3.0, 2.0, 20.0, true).is_err());
        assert!(TrajectoryScaling::new(ScalingLaw::Linear, 1.0, 2.0, 0.0, true).is_err());
        let mut sc = seed(true);
        assert!(sc.set_thresholds(5.0, 1.0).is_err());
        assert_eq!(sc.thresholds(), (2.0, 6.0));
    }
}

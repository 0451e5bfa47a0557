//! The `second_order` reaction law: the time-stamp rate `fs` follows the linear law's target
//! through critically damped second-order dynamics with a bounded `s̈` (docs/reaction_law.md).
//!
//! ```text
//! target_i = clamp((tau_stop − ‖τ̂ext_i‖) / (tau_stop − tau_low), −1, 1)      (the linear law's)
//! s̈_i      = clamp(s̈_{i−1} + Δt (ω² (target_i − fs_{i−1}) − 2 ζ ω s̈_{i−1}), −rate, rate)
//! fs_i     = clamp(fs_{i−1} + Δt s̈_i, −1, 1)
//! ```
//!
//! Why: the seed's estimate `τ̂ext_{i+1} = u_i − ID(desired_i)` carries this tick's choice
//! straight back, `∂‖τ̂ext_{i+1}‖ = g_v ∂fs_i + g_a ∂s̈_i`, through `Kd M(q) q'(s) ṡ` (g_v) and
//! the acceleration feed-forward `M(q) q'(s) s̈` that `ID` cancels only with `M(qd)` (g_a). The
//! linear law sets `fs` from the estimate at once, so its one-tick loop gain is
//! `(g_v + g_a / Δt) / (tau_stop − tau_low)`: 12 to 33 on the Sawyer in contact, the two-tick
//! cycle. Here the estimate only bends the *rate of change* of `s̈`: the same loop has gain
//! `ω² Δt (g_a + g_v Δt) / (tau_stop − tau_low)`, about 1e-3, and the smooth `s̈` no longer
//! kicks the arm against the stiff wall at the contact's resonance. The fixed points are the
//! linear law's (`fs = target`, `s̈ = 0`), so at rest in contact `‖τ̂ext‖ = tau_stop` exactly.
//!
//! Needs nothing but the linear law's target (from the estimate): no model, no path
//! derivative. The thresholds, the bound on s̈ (`rate`) and the period stay the scaling's;
//! this type holds only ω, ζ and its state. Allocation-free.

use crate::params::{self, ParamError};

/// Default ω (rad/s): the middle of the band (5 to 12 rad/s) where every measured case
/// settles without cycles; 25 rad/s and up bring contact-retreat cycles back.
pub const DEFAULT_BANDWIDTH: f64 = 10.0;
/// Default ζ: critical damping, fs never overshoots its target.
pub const DEFAULT_DAMPING: f64 = 1.0;
/// Largest ω Δt accepted: the semi-implicit Euler step stays within about 1 % of the
/// continuous dynamics' poles.
pub const MAX_BANDWIDTH_PERIOD: f64 = 0.1;

/// ω (rad/s) and ζ of the law at control period Δt (s): positive, `ω Δt <= 0.1`.
pub fn check_dynamics(bandwidth: f64, damping: f64, period: f64) -> Result<(), ParamError> {
    params::positive("bandwidth", bandwidth, "rad/s")?;
    params::positive("damping", damping, "dimensionless")?;
    params::check_period(period)?;
    if bandwidth * period > MAX_BANDWIDTH_PERIOD {
        return Err(ParamError::NotPositive {
            param: "bandwidth",
            unit: "rad/s, with bandwidth × period at most 0.1",
            value: bandwidth,
        });
    }
    Ok(())
}

/// State of the second-order reaction law.
#[derive(Clone, Debug)]
pub struct ReactionLaw {
    /// ω (rad/s) and ζ.
    bandwidth: f64,
    damping: f64,
    /// s̈ after the last update (1/s).
    sddot: f64,
    /// fs returned by the last update, to notice when someone else moved fs.
    fs_last: f64,
}

impl ReactionLaw {
    /// A law at nominal speed and rest (`fs = 1`, `s̈ = 0`) with ω (rad/s) and ζ positive
    /// (the bound on ω Δt is checked by [`check_dynamics`] where the period is known).
    pub fn new(bandwidth: f64, damping: f64) -> Result<Self, ParamError> {
        params::positive("bandwidth", bandwidth, "rad/s")?;
        params::positive("damping", damping, "dimensionless")?;
        Ok(Self {
            bandwidth,
            damping,
            sddot: 0.0,
            fs_last: 1.0,
        })
    }

    /// Back to nominal speed at rest, keeping ω and ζ.
    pub fn reset(&mut self) {
        self.sddot = 0.0;
        self.fs_last = 1.0;
    }

    /// (ω rad/s, ζ).
    pub fn dynamics(&self) -> (f64, f64) {
        (self.bandwidth, self.damping)
    }

    /// New ω (rad/s) and ζ, effective at the next update with the current fs and s̈; on
    /// error the old ones stay.
    pub fn set_dynamics(&mut self, bandwidth: f64, damping: f64) -> Result<(), ParamError> {
        params::positive("bandwidth", bandwidth, "rad/s")?;
        params::positive("damping", damping, "dimensionless")?;
        self.bandwidth = bandwidth;
        self.damping = damping;
        Ok(())
    }

    /// s̈ after the last update (1/s).
    pub fn sddot(&self) -> f64 {
        self.sddot
    }

    /// One control tick of `dt` seconds: the linear law's `target` of this tick, the rate
    /// `fs_prev` in force over the last period and the bound `max_sddot` on |s̈| (1/s).
    /// Returns `fs_i`; [`ReactionLaw::sddot`] is then `(fs_i − fs_prev) / Δt`.
    pub fn update(&mut self, target: f64, fs_prev: f64, max_sddot: f64, dt: f64) -> f64 {
        // If fs was moved by someone else (scaling switched off and on), the s̈ we hold is
        // not the one that got it there: start from rest.
        if fs_prev != self.fs_last {
            self.sddot = 0.0;
        }
        let w = self.bandwidth;
        let jerk = w * w * (target - fs_prev) - 2.0 * self.damping * w * self.sddot;
        self.sddot = (self.sddot + dt * jerk).clamp(-max_sddot, max_sddot);
        let mut fs = fs_prev + dt * self.sddot;
        if fs.abs() > 1.0 {
            // Full speed either way is the end of the range: arrive there and rest.
            fs = fs.clamp(-1.0, 1.0);
            self.sddot = (fs - fs_prev) / dt;
        }
        self.fs_last = fs;
        fs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scaling::linear_target;

    const DT: f64 = 1e-3;

    /// The law with the thresholds and the s̈ bound the scaling would hand it.
    #[derive(Clone, Copy, Debug)]
    struct ReactionParams {
        tau_low: f64,
        tau_stop: f64,
        bandwidth: f64,
        damping: f64,
        max_sddot: f64,
    }

    struct Harness {
        p: ReactionParams,
        law: ReactionLaw,
    }

    impl Harness {
        fn new(p: ReactionParams) -> Result<Self, ParamError> {
            params::check_thresholds(p.tau_low, p.tau_stop)?;
            params::check_rate(p.max_sddot)?;
            check_dynamics(p.bandwidth, p.damping, DT)?;
            Ok(Self {
                p,
                law: ReactionLaw::new(p.bandwidth, p.damping)?,
            })
        }
        fn update(&mut self, tau_ext: &[f64], fs_prev: f64) -> f64 {
            let m = tau_ext.iter().map(|v| v * v).sum::<f64>().sqrt();
            let target = linear_target(m, self.p.tau_low, self.p.tau_stop);
            self.law.update(target, fs_prev, self.p.max_sddot, DT)
        }
        fn sddot(&self) -> f64 {
            self.law.sddot()
        }
        fn reset(&mut self) {
            self.law.reset();
        }
    }

    fn params(tau_low: f64, tau_stop: f64) -> ReactionParams {
        ReactionParams {
            tau_low,
            tau_stop,
            bandwidth: DEFAULT_BANDWIDTH,
            damping: DEFAULT_DAMPING,
            max_sddot: 20.0,
        }
    }

    /// A one-joint estimate of magnitude `m` (N·m).
    fn est(m: f64) -> [f64; 1] {
        [m]
    }

    #[test]
    fn below_tau_low_fs_stays_exactly_nominal() {
        let mut law = Harness::new(params(2.0, 6.0)).unwrap();
        let mut fs = 1.0;
        for i in 0..10_000 {
            // Noise-like estimates up to tau_low.
            let m = 2.0 * ((i as f64) * 0.37).sin().abs();
            fs = law.update(&[m * 0.6, -m * 0.8], fs);
            assert_eq!(fs, 1.0);
            assert_eq!(law.sddot(), 0.0);
        }
    }

    /// A step of the estimate to tau_stop (target 0): fs follows the critically damped
    /// response (1 + ω t) e^{−ω t}, never below 0, never rising, s̈ far inside its bound.
    #[test]
    fn step_follows_the_critically_damped_response() {
        let mut law = Harness::new(params(2.0, 6.0)).unwrap();
        let w = DEFAULT_BANDWIDTH;
        let mut fs = 1.0;
        for i in 1..=2000 {
            let prev = fs;
            fs = law.update(&est(6.0), fs);
            assert!(fs <= prev, "fs rose at tick {i}");
            assert!(fs >= 0.0, "fs overshot to {fs} at tick {i}");
            assert!(((fs - prev) / DT - law.sddot()).abs() < 1e-9);
            let t = i as f64 * DT;
            let exact = (1.0 + w * t) * (-w * t).exp();
            assert!((fs - exact).abs() < 0.01, "t {t}: {fs} vs {exact}");
        }
        // Peak |s̈| of that response is ω/e = 3.7 1/s, below the 20 1/s bound.
        assert!(fs < 1e-6);
    }

    #[test]
    fn sddot_and_jerk_are_bounded() {
        let mut p = params(0.5, 2.0);
        p.bandwidth = 100.0;
        p.max_sddot = 2.0;
        let mut law = Harness::new(p).unwrap();
        let mut fs = 1.0;
        let mut sdd = 0.0;
        let mut saturated = false;
        for i in 0..3000 {
            // A square wave of the estimate between 0 and 50 N·m every 0.4 s.
            let m = if (i / 400) % 2 == 0 { 50.0 } else { 0.0 };
            let prev = fs;
            fs = law.update(&est(m), fs);
            assert!((fs - prev).abs() <= p.max_sddot * DT + 1e-15, "tick {i}");
            saturated |= law.sddot().abs() == p.max_sddot;
            // Jerk per tick: at most ω² |target − fs| + 2 ζ ω |s̈| with |target − fs| <= 2.
            let jerk = (law.sddot() - sdd).abs() / DT;
            assert!(jerk <= p.bandwidth * p.bandwidth * 2.0 + 2.0 * p.bandwidth * p.max_sddot);
            sdd = law.sddot();
            assert!((-1.0..=1.0).contains(&fs));
        }
        assert!(
            saturated,
            "the bound was never reached: the test tests nothing"
        );
    }

    #[test]
    fn settles_on_the_linear_laws_target() {
        let mut law = Harness::new(params(2.0, 6.0)).unwrap();
        let mut fs = 1.0;
        for _ in 0..3000 {
            fs = law.update(&est(4.0), fs);
        }
        assert!((fs - 0.5).abs() < 1e-9, "{fs}");
        assert!(law.sddot().abs() < 1e-6);
        for _ in 0..3000 {
            fs = law.update(&est(10.0), fs);
        }
        assert!((fs + 1.0).abs() < 1e-9, "{fs}");
    }

    /// The closed loop of issue 9 in miniature: the next estimate depends on this tick's fs
    /// and s̈ with the Sawyer's measured feed-through (g_v = 5 N·m, g_a = 0.044 N·m·s) and
    /// on s (25 N·m per s of time stamp, the arm leaning on the wall). With thresholds
    /// (0.5, 2) the linear law's one-tick gain (g_v + g_a/Δt)/Δτ is 33: it ends in a two-tick
    /// cycle. This law settles with fs = 0 and ‖τ̂ext‖ = tau_stop.
    #[test]
    fn feed_through_loop_settles_where_the_linear_law_cycles() {
        let (tau_low, tau_stop) = (0.5, 2.0);
        let (gv, ga, ks, s_wall) = (5.0, 0.044, 25.0, 1.5);
        // Apart from the wall (s < s_wall) the arm tracks: no estimate at all.
        let estimate = |s: f64, fs: f64, sdd: f64| {
            if s > s_wall {
                (ks * (s - s_wall) + gv * fs + ga * sdd).abs()
            } else {
                0.0
            }
        };
        let run = |linear: bool| {
            let mut law = Harness::new(params(tau_low, tau_stop)).unwrap();
            let (mut s, mut fs, mut sdd) = (1.4, 1.0, 0.0);
            let mut tail_jump: f64 = 0.0;
            let mut m = 0.0;
            for i in 0..5000 {
                m = estimate(s, fs, sdd);
                let prev = fs;
                fs = if linear {
                    let step = 20.0 * DT;
                    prev + (linear_target(m, tau_low, tau_stop) - prev).clamp(-step, step)
                } else {
                    law.update(&est(m), prev)
                };
                sdd = (fs - prev) / DT;
                s += fs * DT;
                if i >= 4000 {
                    tail_jump = tail_jump.max((fs - prev).abs());
                }
            }
            (tail_jump, fs, m)
        };
        let (jump_linear, _, _) = run(true);
        assert!(
            jump_linear > 0.01,
            "linear law did not cycle: {jump_linear}"
        );
        let (jump, fs, m) = run(false);
        assert!(jump < 1e-9, "fs still moves by {jump} per tick");
        assert!(fs.abs() < 1e-6, "fs {fs}");
        assert!((m - tau_stop).abs() < 1e-3, "estimate {m}");
    }

    #[test]
    fn external_change_of_fs_restarts_from_rest() {
        let mut law = Harness::new(params(2.0, 6.0)).unwrap();
        let mut fs = 1.0;
        for _ in 0..50 {
            fs = law.update(&est(6.0), fs);
        }
        assert!(law.sddot() < -1.0);
        // fs reset to 1 by the scaling (switched off and on): no leftover deceleration.
        let fs = law.update(&est(0.0), 1.0);
        assert_eq!(fs, 1.0);
        assert_eq!(law.sddot(), 0.0);
        law.reset();
        assert_eq!(law.sddot(), 0.0);
    }

    #[test]
    fn thresholds_change_live_and_bad_parameters_are_rejected() {
        let mut h = Harness::new(params(2.0, 6.0)).unwrap();
        h.p.tau_low = 1.0;
        h.p.tau_stop = 3.0;
        let mut fs = 1.0;
        for _ in 0..3000 {
            fs = h.update(&est(2.0), fs);
        }
        assert!((fs - 0.5).abs() < 1e-9);
        let bad = |f: fn(&mut ReactionParams)| {
            let mut p = params(2.0, 6.0);
            f(&mut p);
            Harness::new(p).is_err()
        };
        assert!(bad(|p| p.bandwidth = 0.0));
        assert!(bad(|p| p.bandwidth = 200.0)); // ω Δt = 0.2
        assert!(bad(|p| p.damping = -1.0));
        assert!(bad(|p| p.max_sddot = f64::NAN));
        assert!(bad(|p| p.tau_stop = 1.0));
        assert!(!bad(|_| ()));
        assert!(h.law.set_dynamics(f64::INFINITY, 1.0).is_err());
        assert_eq!(h.law.dynamics().0, DEFAULT_BANDWIDTH);
        // A live change keeps the motion: s̈ carries on from where it was.
        for _ in 0..20 {
            fs = h.update(&est(3.0), fs);
        }
        let sdd = h.sddot();
        assert!(sdd < -0.1);
        h.law.set_dynamics(5.0, 2.0).unwrap();
        let prev = fs;
        fs = h.update(&est(3.0), fs);
        assert!((h.sddot() - sdd).abs() < 0.05, "{sdd} -> {}", h.sddot());
        assert!(fs < prev);
    }
}

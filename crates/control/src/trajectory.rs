//! Quintic point-to-point joint trajectory (scenario.md §2) and the desired motion the
//! controller tracks at a time stamp `s` (scenario.md §4, reference modes).
//!
//! The path is parameterised by the time stamp `s` (seconds of nominal time), not by wall
//! time: trajectory scaling advances `s` at rate `fs` instead of 1.

use crate::params::{self, ParamError};

/// How the desired velocity and acceleration follow from the time law `s(t)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceMode {
    /// Consistent with the time law: `q̇d = q'(s) ṡ`, `q̈d = q''(s) ṡ² + q'(s) s̈`.
    Scaled,
    /// As the seed's Desired Motion block: `q̇d = q'(s)`, `q̈d = q''(s)` (ignores `ṡ`, `s̈`).
    Seed,
}

/// Desired joint motion at one tick: positions (rad), velocities (rad/s), accelerations
/// (rad/s²), in model joint order. Preallocated; [`Quintic::desired`] writes into it.
#[derive(Clone, Debug, PartialEq)]
pub struct Desired {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

impl Desired {
    /// Zero motion for `dof` joints.
    pub fn zeros(dof: usize) -> Self {
        Self {
            q: vec![0.0; dof],
            qd: vec![0.0; dof],
            qdd: vec![0.0; dof],
        }
    }
}

/// Quintic blend from `q0` to `q1`: holds `q0` before `t_start`, moves during `duration`
/// seconds with zero velocity and acceleration at both ends, then holds `q1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Quintic {
    q0: Vec<f64>,
    /// `q1 - q0`, kept so evaluation is one multiply-add per joint.
    delta: Vec<f64>,
    t_start: f64,
    duration: f64,
}

/// Blend value and its first two derivatives with respect to the *normalised* time `τ`,
/// already divided by `duration` and `duration²` (so they are per second of time stamp).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blend {
    pub h: f64,
    pub dh: f64,
    pub ddh: f64,
}

impl Quintic {
    /// A quintic from `q0` to `q1` (same length) starting at `t_start` (s) and lasting
    /// `duration` (s, > 0). All values must be finite.
    pub fn new(q0: &[f64], q1: &[f64], t_start: f64, duration: f64) -> Result<Self, ParamError> {
        if q0.len() != q1.len() {
            return Err(ParamError::Length {
                param: "q1",
                len: q1.len(),
                other: "q0",
                other_len: q0.len(),
            });
        }
        for (param, v) in [("q0", q0), ("q1", q1)] {
            for x in v {
                params::finite(param, *x)?;
            }
        }
        params::finite("t_start", t_start)?;
        params::positive("duration", duration, "s")?;
        Ok(Self {
            q0: q0.to_vec(),
            delta: q1.iter().zip(q0).map(|(b, a)| b - a).collect(),
            t_start,
            duration,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.q0.len()
    }

    /// Start configuration (rad).
    pub fn q0(&self) -> &[f64] {
        &self.q0
    }

    /// `h(τ)`, `h'(s)`, `h''(s)` at time stamp `s` (§2). Outside the motion the derivatives
    /// are exactly zero and `h` is 0 or 1.
    pub fn blend(&self, s: f64) -> Blend {
        let tau = ((s - self.t_start) / self.duration).clamp(0.0, 1.0);
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let h = 10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2;
        if tau <= 0.0 || tau >= 1.0 {
            return Blend {
                h,
                dh: 0.0,
                ddh: 0.0,
            };
        }
        let dh = (30.0 * t2 - 60.0 * t3 + 30.0 * t3 * tau) / self.duration;
        let ddh = (60.0 * tau - 180.0 * t2 + 120.0 * t3) / (self.duration * self.duration);
        Blend { h, dh, ddh }
    }

    /// Path position `q(s)` and its derivatives `q'(s)`, `q''(s)` with respect to the time
    /// stamp, written into `out` (no allocation).
    pub fn path(&self, s: f64, out: &mut Desired) {
        let b = self.blend(s);
        for j in 0..self.q0.len() {
            let d = self.delta[j];
            out.q[j] = self.q0[j] + d * b.h;
            out.qd[j] = d * b.dh;
            out.qdd[j] = d * b.ddh;
        }
    }

    /// Desired motion at time stamp `s` with time-stamp rate `s_dot` (= fs) and
    /// acceleration `s_ddot` (1/s), per `mode` (scenario.md §4). Writes into `out`.
    pub fn desired(&self, s: f64, s_dot: f64, s_ddot: f64, mode: ReferenceMode, out: &mut Desired) {
        let b = self.blend(s);
        let (v, a) = match mode {
            ReferenceMode::Scaled => (b.dh * s_dot, b.ddh * s_dot * s_dot + b.dh * s_ddot),
            ReferenceMode::Seed => (b.dh, b.ddh),
        };
        for j in 0..self.q0.len() {
            let d = self.delta[j];
            out.q[j] = self.q0[j] + d * b.h;
            out.qd[j] = d * v;
            out.qdd[j] = d * a;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed() -> Quintic {
        let q0 = crate::test_support::SEED_Q0;
        Quintic::new(&q0, &[0.0; 7], 0.5, 3.0).unwrap()
    }

    #[test]
    fn holds_the_end_points() {
        let t = seed();
        let mut d = Desired::zeros(7);
        t.path(0.0, &mut d);
        assert_eq!(d.q, t.q0());
        assert!(d.qd.iter().chain(&d.qdd).all(|v| *v == 0.0));
        t.path(3.5, &mut d);
        assert!(d.q.iter().all(|v| v.abs() < 1e-15));
        t.path(10.0, &mut d);
        assert!(d.q.iter().all(|v| v.abs() < 1e-15));
        assert!(d.qd.iter().chain(&d.qdd).all(|v| *v == 0.0));
    }

    #[test]
    fn midpoint_is_halfway_with_peak_velocity() {
        let t = seed();
        let b = t.blend(2.0);
        assert!((b.h - 0.5).abs() < 1e-15);
        // h'(τ=1/2) = 30/16 per unit τ, divided by the duration.
        assert!((b.dh - 1.875 / 3.0).abs() < 1e-15);
        assert!(b.ddh.abs() < 1e-15);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let t = seed();
        let e = 1e-6;
        for k in 1..60 {
            let s = 0.45 + k as f64 * 0.05;
            let (a, b, c) = (t.blend(s - e), t.blend(s), t.blend(s + e));
            assert!(((c.h - a.h) / (2.0 * e) - b.dh).abs() < 1e-7, "h' at {s}");
            assert!(
                ((c.dh - a.dh) / (2.0 * e) - b.ddh).abs() < 1e-6,
                "h'' at {s}"
            );
        }
    }

    #[test]
    fn scaled_reference_applies_chain_rule() {
        let t = seed();
        let (mut p, mut d) = (Desired::zeros(7), Desired::zeros(7));
        t.path(1.7, &mut p);
        t.desired(1.7, 0.5, -3.0, ReferenceMode::Scaled, &mut d);
        for j in 0..7 {
            assert_eq!(d.q[j], p.q[j]);
            assert!((d.qd[j] - 0.5 * p.qd[j]).abs() < 1e-15);
            assert!((d.qdd[j] - (0.25 * p.qdd[j] - 3.0 * p.qd[j])).abs() < 1e-14);
        }
        t.desired(1.7, 0.5, -3.0, ReferenceMode::Seed, &mut d);
        assert_eq!(d, p);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(Quintic::new(&[0.0], &[0.0, 1.0], 0.0, 1.0).is_err());
        assert!(Quintic::new(&[0.0], &[1.0], 0.0, 0.0).is_err());
        assert!(Quintic::new(&[0.0], &[1.0], 0.0, -1.0).is_err());
        assert!(Quintic::new(&[f64::NAN], &[1.0], 0.0, 1.0).is_err());
        assert!(Quintic::new(&[0.0], &[1.0], f64::INFINITY, 1.0).is_err());
    }
}

//! External joint-torque estimators.
//!
//! - The seed's: `τ̂ext_i = u_{i-1} - τ̂_{i-1}`, the last torque sent minus the inverse
//!   dynamics of the desired motion commanded then. Cheap, but it also contains the
//!   feedback part of `u` (the tracking error), so it is not the torque the environment
//!   applies.
//! - The generalized-momentum observer of De Luca & Mattone (ICRA 2005):
//!   with `p = M(q) q̇` and `ṗ = u + τext + C(q, q̇)ᵀ q̇ - G(q)`, the residual
//!   `r = K (p - p(0) - ∫ (u + Cᵀ q̇ - G + r) dt)` obeys `ṙ = K (τext - r)`: a first-order
//!   filter of the true external torque with time constant 1/K, needing no acceleration.

use dynamics::{Data, Model};
use nalgebra::DVector;

use crate::params::{self, ParamError};

/// The seed's estimate `u_prev - tau_hat_prev` (N·m) into `out`.
pub fn seed_estimate(u_prev: &[f64], tau_hat_prev: &[f64], out: &mut [f64]) {
    for ((o, u), t) in out.iter_mut().zip(u_prev).zip(tau_hat_prev) {
        *o = u - t;
    }
}

/// Discrete generalized-momentum observer, one update per control tick.
#[derive(Clone, Debug)]
pub struct MomentumObserver {
    model: Model,
    data: Data,
    residual: Residual,
}

/// The observer's state and workspaces (apart from the dynamics workspace it reads).
#[derive(Clone, Debug)]
struct Residual {
    /// Gain K (1/s).
    gain: f64,
    started: bool,
    /// p(0) = M(q0) q̇0 (N·m·s).
    p0: DVector<f64>,
    /// ∫ (u + Cᵀ q̇ - G + r) dt so far (N·m·s).
    integral: DVector<f64>,
    /// β = Cᵀ q̇ - G at the previous tick (N·m).
    beta_prev: DVector<f64>,
    /// Residual r ≈ τext (N·m).
    r: DVector<f64>,
    scratch: DVector<f64>,
}

impl MomentumObserver {
    /// An observer on `model` with gain `gain` (1/s). Updated every Δt, it needs `K Δt < 1`
    /// ([`params::check_observer_gain`]) to stay a monotone filter.
    pub fn new(model: Model, gain: f64) -> Result<Self, ParamError> {
        params::positive("observer_gain", gain, "1/s")?;
        let n = model.dof();
        Ok(Self {
            data: Data::new(&model),
            model,
            residual: Residual {
                gain,
                started: false,
                p0: DVector::zeros(n),
                integral: DVector::zeros(n),
                beta_prev: DVector::zeros(n),
                r: DVector::zeros(n),
                scratch: DVector::zeros(n),
            },
        })
    }

    /// Forget the history: the next update restarts from p(0) with r = 0.
    pub fn reset(&mut self) {
        self.residual.started = false;
        self.residual.r.fill(0.0);
    }

    /// The current estimate r (N·m).
    pub fn estimate(&self) -> &[f64] {
        self.residual.r.as_slice()
    }

    /// One tick: `q`, `qdot` measured now, `u_prev` the torque applied over the period of
    /// `dt` seconds that just ended (ignored at the first update). Returns r ≈ τext (N·m).
    pub fn update(&mut self, q: &[f64], qdot: &[f64], u_prev: &[f64], dt: f64) -> &[f64] {
        dynamics::place_bodies(&self.model, &mut self.data, q);
        dynamics::mass_matrix_placed(&self.model, &mut self.data);
        (self.residual).update(&self.model, &mut self.data, qdot, u_prev, dt)
    }

    /// [`MomentumObserver::update`] on a workspace `placed` that already holds, on this
    /// observer's model at the measured q, the bodies placed ([`dynamics::place_bodies`])
    /// and M(q) ([`dynamics::mass_matrix_placed`]): a control tick shares one placement
    /// and one mass matrix between the observer, the speed limiter and the controller.
    /// The same residual to the last bit. Overwrites the body twists, wrenches and
    /// torques of `placed` (not its placements, inertias or M).
    pub fn update_placed(
        &mut self,
        placed: &mut Data,
        qdot: &[f64],
        u_prev: &[f64],
        dt: f64,
    ) -> &[f64] {
        (self.residual).update(&self.model, placed, qdot, u_prev, dt)
    }
}

impl Residual {
    /// One tick of the observer on `data`, placed at q with M(q) in it.
    fn update(
        &mut self,
        model: &Model,
        data: &mut Data,
        qdot: &[f64],
        u_prev: &[f64],
        dt: f64,
    ) -> &[f64] {
        let n = self.r.len();
        // β_i = Cᵀ q̇ - G at the current state.
        // Cᵀ q̇ without forming C (O(n), the subtree momenta; equal to the matrix's Cᵀ q̇
        // up to rounding).
        self.scratch
            .copy_from(dynamics::coriolis_transpose_product_placed(
                model, data, qdot,
            ));
        let g = dynamics::gravity_torque_placed(model, data);
        self.scratch -= g;
        let m = &data.mass_matrix;
        if !self.started {
            self.started = true;
            for i in 0..n {
                self.p0[i] = (0..n).map(|k| m[(i, k)] * qdot[k]).sum();
            }
            self.integral.fill(0.0);
            self.r.fill(0.0);
            self.beta_prev.copy_from(&self.scratch);
            return self.r.as_slice();
        }
        for i in 0..n {
            // u is held over the period (exact); β by the trapezoid; r from the last tick.
            self.integral[i] +=
                (u_prev[i] + 0.5 * (self.beta_prev[i] + self.scratch[i]) + self.r[i]) * dt;
        }
        for i in 0..n {
            let mut p = 0.0;
            for k in 0..n {
                p += m[(i, k)] * qdot[k];
            }
            self.r[i] = self.gain * (p - self.p0[i] - self.integral[i]);
        }
        self.beta_prev.copy_from(&self.scratch);
        self.r.as_slice()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_support::{sawyer, SEED_Q0};

    /// Integrates the arm under a constant external joint torque with a fine explicit
    /// scheme and checks the residual converges to it (K = 50 1/s, 0.5 s ≫ 1/K).
    #[test]
    fn residual_converges_to_a_constant_external_torque() {
        let model = sawyer();
        let mut data = Data::new(&model);
        let mut obs = MomentumObserver::new(model.clone(), 50.0).unwrap();
        let tau_ext = [1.0, -2.0, 0.5, 1.5, -0.3, 0.2, 0.1];
        let mut q = SEED_Q0.to_vec();
        let mut v = vec![0.0; 7];
        // u: a computed-torque hold of q0 that also cancels τext, so the arm stays near
        // q0 while the environment pushes; held over each 1 ms period.
        let q0 = q.clone();
        let mut u = vec![0.0; 7];
        obs.update(&q, &v, &u, 1e-3);
        for _ in 0..500 {
            let a_ref: Vec<f64> = (0..7)
                .map(|j| -100.0 * (q[j] - q0[j]) - 20.0 * v[j])
                .collect();
            let id = dynamics::inverse_dynamics(&model, &mut data, &q, &v, &a_ref, None);
            for j in 0..7 {
                u[j] = id[j] - tau_ext[j];
            }
            for _ in 0..20 {
                let tau: Vec<f64> = (0..7).map(|j| u[j] + tau_ext[j]).collect();
                let a = dynamics::forward_dynamics(&model, &mut data, &q, &v, &tau, None).clone();
                for j in 0..7 {
                    v[j] += 5e-5 * a[j];
                    q[j] += 5e-5 * v[j];
                }
            }
            obs.update(&q, &v, &u, 1e-3);
        }
        for j in 0..7 {
            let r = obs.estimate()[j];
            assert!(
                (r - tau_ext[j]).abs() < 0.05,
                "joint {j}: {r} vs {}",
                tau_ext[j]
            );
        }
    }

    #[test]
    fn gain_is_checked() {
        assert!(MomentumObserver::new(sawyer(), 0.0).is_err());
        assert!(MomentumObserver::new(sawyer(), -1.0).is_err());
    }

    #[test]
    fn seed_estimate_subtracts() {
        let mut out = [0.0; 2];
        seed_estimate(&[3.0, 1.0], &[1.0, 1.5], &mut out);
        assert_eq!(out, [2.0, -0.5]);
    }
}

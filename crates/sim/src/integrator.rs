//! Fixed-step integrators for the joint state (q, v) of a fixed-base arm (every joint
//! coordinate is a plain real, so q ∈ Rⁿ and no manifold update is needed).

use dynamics::Lane;

/// Which scheme [`Stepper::step`] uses (`simulation.integrator` in a scenario).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classic fourth-order Runge-Kutta: four acceleration evaluations per step.
    Rk4,
    /// Semi-implicit (symplectic) Euler: `v += h a(t, q, v)`, then `q += h v`.
    SemiImplicitEuler,
}

/// An integrator with its stage buffers preallocated; [`Stepper::step`] allocates nothing.
/// `T` is `f64`, or [`dynamics::F64x4`] for four states stepped side by side with the
/// same arithmetic lane by lane (a batch of plants).
#[derive(Clone, Debug)]
pub struct Stepper<T: Lane = f64> {
    kind: Integrator,
    q_stage: Vec<T>,
    v_stage: Vec<T>,
    /// Stage accelerations k1..k4 of v (rad/s²); the stage derivatives of q are the stage
    /// velocities, kept in `vk`.
    ak: [Vec<T>; 4],
    vk: [Vec<T>; 4],
}

impl Stepper {
    /// Advances `(q, v)` from time `t` by `h` seconds. `accel(t, q, v, a)` writes the joint
    /// accelerations at that state into `a`; RK4 calls it at t, t + h/2 (twice) and t + h.
    pub fn step<F>(&mut self, t: f64, h: f64, q: &mut [f64], v: &mut [f64], mut accel: F)
    where
        F: FnMut(f64, &[f64], &[f64], &mut [f64]),
    {
        for s in 0..self.stages() {
            let c = self.prepare_stage(s, h, q, v);
            let (qs, vs, a) = self.stage(s);
            accel(t + c * h, qs, vs, a);
        }
        self.finish(h, q, v);
    }

    /// Sets the velocity of the stage last prepared to lane `k` of `v` (rad/s): a batch
    /// that steps in lanes, for what reads the stage from this stepper.
    pub fn set_stage_velocity(&mut self, v: &[dynamics::F64x4], k: usize) {
        for (o, x) in self.v_stage.iter_mut().zip(v) {
            *o = x.lane(k);
        }
    }
}

impl<T: Lane> Stepper<T> {
    pub fn new(kind: Integrator, dof: usize) -> Self {
        let z = || vec![T::zero(); dof];
        Self {
            kind,
            q_stage: z(),
            v_stage: z(),
            ak: [z(), z(), z(), z()],
            vk: [z(), z(), z(), z()],
        }
    }

    /// The scheme.
    pub fn kind(&self) -> Integrator {
        self.kind
    }

    /// Switches the scheme (the stage buffers serve either).
    pub fn set_kind(&mut self, kind: Integrator) {
        self.kind = kind;
    }

    /// Weight of each acceleration evaluation, in call order, in the step's average
    /// (RK4: 1/6, 1/3, 1/3, 1/6; Euler: 1). A quantity evaluated at every stage and
    /// combined with these weights is what acted on average over the step.
    pub fn stage_weights(&self) -> &'static [f64] {
        match self.kind {
            Integrator::Rk4 => &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
            Integrator::SemiImplicitEuler => &[1.0],
        }
    }

    /// Acceleration evaluations per step (RK4 4, Euler 1). [`Stepper::step`] is, for each
    /// stage, [`Stepper::prepare_stage`], the acceleration at [`Stepper::stage`]'s state
    /// into its third slice, then [`Stepper::finish`]: a batched loop runs these in
    /// lockstep for several states, with the same arithmetic.
    pub fn stages(&self) -> usize {
        match self.kind {
            Integrator::Rk4 => 4,
            Integrator::SemiImplicitEuler => 1,
        }
    }

    /// Stage `s`'s state from the step's start `(q, v)` and the earlier stages' rates;
    /// returns the stage's time within the step as a fraction `c` of `h` (its time is
    /// `t + c h`).
    pub fn prepare_stage(&mut self, s: usize, h: f64, q: &[T], v: &[T]) -> f64 {
        const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        // One loop writing every stage vector: separate copies became a libc memmove call
        // each, a few percent of a batched step on seven joints.
        let n = q.len();
        let (qs, vs) = (&mut self.q_stage[..n], &mut self.v_stage[..n]);
        let rk4 = self.kind == Integrator::Rk4;
        let (before, rest) = self.vk.split_at_mut(s);
        let vk = &mut rest[0][..n];
        if s == 0 {
            for i in 0..n {
                qs[i] = q[i];
                vs[i] = v[i];
                if rk4 {
                    vk[i] = v[i];
                }
            }
        } else {
            let ch = T::splat(C[s] * h);
            let (vk_prev, ak_prev) = (&before[s - 1][..n], &self.ak[s - 1][..n]);
            for i in 0..n {
                qs[i] = q[i] + ch * vk_prev[i];
                vs[i] = v[i] + ch * ak_prev[i];
                if rk4 {
                    vk[i] = vs[i];
                }
            }
        }
        C[s]
    }

    /// Stage `s`'s state `(q, v)` (after [`Stepper::prepare_stage`]) and the slice its
    /// accelerations go into.
    pub fn stage(&mut self, s: usize) -> (&[T], &[T], &mut [T]) {
        (&self.q_stage, &self.v_stage, &mut self.ak[s])
    }

    /// The state `(q, v)` of the stage last prepared ([`Stepper::prepare_stage`]), read
    /// only.
    pub fn stage_state(&self) -> (&[T], &[T]) {
        (&self.q_stage, &self.v_stage)
    }

    /// The step's end state from its start `(q, v)` (overwritten) and every stage's rates.
    pub fn finish(&mut self, h: f64, q: &mut [T], v: &mut [T]) {
        let n = q.len();
        match self.kind {
            Integrator::SemiImplicitEuler => {
                let h = T::splat(h);
                for i in 0..n {
                    v[i] += h * self.ak[0][i];
                    q[i] += h * v[i];
                }
            }
            Integrator::Rk4 => {
                let (w, two) = (T::splat(h / 6.0), T::splat(2.0));
                for i in 0..n {
                    q[i] += w
                        * (self.vk[0][i]
                            + two * self.vk[1][i]
                            + two * self.vk[2][i]
                            + self.vk[3][i]);
                    v[i] += w
                        * (self.ak[0][i]
                            + two * self.ak[1][i]
                            + two * self.ak[2][i]
                            + self.ak[3][i]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator q̈ = -q: RK4 is fourth order, semi-implicit Euler first order
    /// but with bounded energy error.
    #[test]
    fn orders_of_accuracy() {
        let run = |kind, h: f64| {
            let mut s = Stepper::new(kind, 1);
            let (mut q, mut v) = ([1.0], [0.0]);
            let steps = (1.0 / h).round() as usize;
            for k in 0..steps {
                s.step(k as f64 * h, h, &mut q, &mut v, |_, q, _, a| a[0] = -q[0]);
            }
            (q[0] - 1f64.cos()).abs()
        };
        let (e1, e2) = (run(Integrator::Rk4, 0.01), run(Integrator::Rk4, 0.005));
        assert!((e1 / e2 - 16.0).abs() < 1.0, "rk4 ratio {}", e1 / e2);
        let (e1, e2) = (
            run(Integrator::SemiImplicitEuler, 0.01),
            run(Integrator::SemiImplicitEuler, 0.005),
        );
        assert!((e1 / e2 - 2.0).abs() < 0.2, "euler ratio {}", e1 / e2);
    }

    #[test]
    fn rk4_passes_stage_times() {
        let mut s = Stepper::new(Integrator::Rk4, 1);
        let (mut q, mut v) = ([0.0], [0.0]);
        let mut times = Vec::new();
        s.step(1.0, 0.1, &mut q, &mut v, |t, _, _, a| {
            times.push(t);
            a[0] = 1.0;
        });
        assert_eq!(times, vec![1.0, 1.05, 1.05, 1.1]);
        assert!((q[0] - 0.005).abs() < 1e-15 && (v[0] - 0.1).abs() < 1e-15);
    }
}

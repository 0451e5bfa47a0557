//! Four states of one robot at once: the placement and ABA kernels on [`F64x4`] lanes, for
//! a loop that advances several runs in lockstep (a sweep's cases). Each lane's result is
//! the bits of the `f64` call for that state (see [`crate::Lane`]); what the lanes buy is
//! throughput: four independent chains through the backward pass instead of one, and
//! packed arithmetic. On x86-64 with AVX (checked at run time) the kernels are compiled
//! for 256-bit registers, else for SSE2's 128-bit ones; both give the same bits (no FMA).

use nalgebra::DVector;

use crate::aba::aba_placed;
use crate::data::Data;
use crate::kinematics::place;
use crate::lane::F64x4;
use crate::model::Model;

/// [`crate::body_placements`] for four configurations (`q[i]` holds joint i of each).
pub fn body_placements_x4(model: &Model, data: &mut Data<F64x4>, q: &[F64x4]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        unsafe { avx::placements(model, data, q) };
        return;
    }
    place(model, data, q)
}

/// [`crate::forward_dynamics_from_placements`] for four states whose bodies
/// [`body_placements_x4`] placed; no external wrenches (a caller adds contact forces as
/// joint torques `Jᵀ F`, as the plant does).
pub fn forward_dynamics_from_placements_x4<'d>(
    model: &Model,
    data: &'d mut Data<F64x4>,
    v: &[F64x4],
    tau: &[F64x4],
) -> &'d DVector<F64x4> {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        unsafe { avx::aba(model, data, v, tau) };
        return &data.ddq;
    }
    aba_placed(model, data, v, tau, None)
}

/// [`crate::forward_dynamics`] for four states: placements, then ABA.
pub fn forward_dynamics_x4<'d>(
    model: &Model,
    data: &'d mut Data<F64x4>,
    q: &[F64x4],
    v: &[F64x4],
    tau: &[F64x4],
) -> &'d DVector<F64x4> {
    body_placements_x4(model, data, q);
    forward_dynamics_from_placements_x4(model, data, v, tau)
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::*;

    #[target_feature(enable = "avx")]
    pub(super) unsafe fn placements(model: &Model, data: &mut Data<F64x4>, q: &[F64x4]) {
        place(model, data, q)
    }

    #[target_feature(enable = "avx")]
    pub(super) unsafe fn aba(model: &Model, data: &mut Data<F64x4>, v: &[F64x4], tau: &[F64x4]) {
        aba_placed(model, data, v, tau, None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{forward_dynamics, Lane};

    /// Each lane of the batched ABA is the scalar call's result to the bit, for states far
    /// apart (different poses, speeds and torques in each lane).
    #[test]
    fn each_lane_is_its_scalar_call_to_the_bit() {
        let urdf = crate::builtin_urdf("sawyer").unwrap();
        let model = Model::from_urdf_str(urdf, "builtin:sawyer", None).unwrap();
        let n = model.dof();
        let state = |k: usize, i: usize, scale: f64| {
            let x = (k * 7 + i) as f64;
            scale * (0.37 * x).sin() + 0.1 * k as f64
        };
        let lanes = |scale: f64| -> Vec<F64x4> {
            (0..n)
                .map(|i| F64x4(std::array::from_fn(|k| state(k, i, scale))))
                .collect()
        };
        let (q, v, tau) = (lanes(1.3), lanes(2.0), lanes(40.0));
        let mut d4 = Data::<F64x4>::new(&model);
        let a4 = forward_dynamics_x4(&model, &mut d4, &q, &v, &tau).clone();
        // The kernels compiled for the baseline (SSE2) give the AVX ones' bits.
        let mut base = Data::<F64x4>::new(&model);
        place(&model, &mut base, &q);
        let a_base = aba_placed(&model, &mut base, &v, &tau, None);
        assert_eq!(a_base, &a4);
        let mut d = Data::new(&model);
        for k in 0..4 {
            let pick = |x: &[F64x4]| x.iter().map(|l| l.lane(k)).collect::<Vec<f64>>();
            let a =
                forward_dynamics(&model, &mut d, &pick(&q), &pick(&v), &pick(&tau), None).clone();
            for i in 0..n {
                assert_eq!(
                    a4[i].lane(k).to_bits(),
                    a[i].to_bits(),
                    "lane {k}, joint {i}"
                );
                let (p4, p) = (d4.body_pose[i].lane(k), d.body_pose[i]);
                assert_eq!(p4, p, "lane {k}, body {i}'s pose");
            }
        }
    }
}

//! Four states of one robot at once: the placement, ABA, RNEA, CRBA and Jacobian kernels on
//! [`F64x4`] lanes, for a loop that advances several runs in lockstep (a sweep's cases).
//! Each lane's result is the bits of the `f64` call for that state (see [`crate::Lane`]);
//! what the lanes buy is throughput: four independent chains through the backward pass
//! instead of one, and packed arithmetic (AVX when built for it, SSE2 pairs otherwise:
//! `F64x4`'s operations are `wide`'s, chosen when the crate is compiled).

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};

use crate::aba::aba_placed;
use crate::crba::composite;
use crate::data::Data;
use crate::jacobian::jacobian_columns;
use crate::kinematics::{place, world_inertias};
use crate::lane::F64x4;
use crate::model::{FrameId, Model};
use crate::rnea::rnea;

/// [`crate::body_placements`] for four configurations (`q[i]` holds joint i of each).
pub fn body_placements_x4(model: &Model, data: &mut Data<F64x4>, q: &[F64x4]) {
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

/// [`crate::place_bodies`] for four configurations: placements and world inertias, what
/// the `*_placed_x4` kernels start from.
pub fn place_bodies_x4(model: &Model, data: &mut Data<F64x4>, q: &[F64x4]) {
    place(model, data, q);
    world_inertias(model, data);
}

/// [`crate::inverse_dynamics`] for four states (no external wrenches): the joint torques
/// of each lane's (q, v, a), gravity included.
pub fn inverse_dynamics_x4<'d>(
    model: &Model,
    data: &'d mut Data<F64x4>,
    q: &[F64x4],
    v: &[F64x4],
    a: &[F64x4],
) -> &'d DVector<F64x4> {
    place_bodies_x4(model, data, q);
    inverse_dynamics_placed_x4(model, data, v, a)
}

/// [`crate::inverse_dynamics_placed`] for four states [`place_bodies_x4`] placed.
pub fn inverse_dynamics_placed_x4<'d>(
    model: &Model,
    data: &'d mut Data<F64x4>,
    v: &[F64x4],
    a: &[F64x4],
) -> &'d DVector<F64x4> {
    rnea(model, data, v, Some(a), true, None);
    &data.tau
}

/// [`crate::mass_matrix`] for four configurations.
pub fn mass_matrix_x4<'d>(
    model: &Model,
    data: &'d mut Data<F64x4>,
    q: &[F64x4],
) -> &'d DMatrix<F64x4> {
    place_bodies_x4(model, data, q);
    mass_matrix_placed_x4(model, data)
}

/// [`crate::mass_matrix_placed`] for four configurations [`place_bodies_x4`] placed.
pub fn mass_matrix_placed_x4<'d>(model: &Model, data: &'d mut Data<F64x4>) -> &'d DMatrix<F64x4> {
    composite(model, data);
    &data.mass_matrix
}

/// [`crate::frame_jacobian_from_placements`] for four configurations whose bodies
/// [`body_placements_x4`] (or [`place_bodies_x4`]) placed: each lane's 6×n Jacobian of
/// `point` (in the frame's coordinates, the same in every lane), linear rows first.
pub fn frame_jacobian_from_placements_x4(
    model: &Model,
    data: &Data<F64x4>,
    frame: FrameId,
    point: &Vector3<f64>,
    jac: &mut Matrix6xX<F64x4>,
) {
    jacobian_columns(model, data, frame, point, jac)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{forward_dynamics, Lane};

    /// The built-in Sawyer (with its head: eight joints, a branch) and three sets of
    /// lanes (q, v, τ or a), four states far apart (different poses, speeds and torques).
    fn sawyer_lanes() -> (Model, [Vec<F64x4>; 3]) {
        let urdf = crate::builtin_urdf("sawyer").unwrap();
        let model = Model::from_urdf_str(urdf, "builtin:sawyer", None).unwrap();
        let n = model.dof();
        let state = |k: usize, i: usize, scale: f64| {
            let x = (k * 7 + i) as f64;
            scale * (0.37 * x).sin() + 0.1 * k as f64
        };
        let lanes = |scale: f64| -> Vec<F64x4> {
            (0..n)
                .map(|i| F64x4::from_fn(|k| state(k, i, scale)))
                .collect()
        };
        (model, [lanes(1.3), lanes(2.0), lanes(40.0)])
    }

    /// Lane `k` of each entry.
    fn pick(x: &[F64x4], k: usize) -> Vec<f64> {
        x.iter().map(|l| l.lane(k)).collect()
    }

    /// Each lane of the batched ABA is the scalar call's result to the bit.
    #[test]
    fn each_lane_is_its_scalar_call_to_the_bit() {
        let (model, [q, v, tau]) = sawyer_lanes();
        let n = model.dof();
        let mut d4 = Data::<F64x4>::new(&model);
        let a4 = forward_dynamics_x4(&model, &mut d4, &q, &v, &tau).clone();
        // The entry point is the generic kernel run step by step.
        let mut base = Data::<F64x4>::new(&model);
        place(&model, &mut base, &q);
        let a_base = aba_placed(&model, &mut base, &v, &tau, None);
        assert_eq!(a_base, &a4);
        let mut d = Data::new(&model);
        for k in 0..4 {
            let a = forward_dynamics(
                &model,
                &mut d,
                &pick(&q, k),
                &pick(&v, k),
                &pick(&tau, k),
                None,
            )
            .clone();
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

    /// RNEA, CRBA and the frame Jacobian in lanes: each lane the scalar call's bits, and
    /// the entry points the generic kernels run step by step.
    #[test]
    fn rnea_crba_and_jacobian_lanes_are_their_scalar_calls_to_the_bit() {
        let (model, [q, v, a]) = sawyer_lanes();
        let n = model.dof();
        let tip = model.frames().len() - 1;
        let point = Vector3::new(0.02, -0.01, 0.05);
        let mut d4 = Data::<F64x4>::new(&model);
        let tau4 = inverse_dynamics_x4(&model, &mut d4, &q, &v, &a).clone();
        let m4 = mass_matrix_x4(&model, &mut d4, &q).clone();
        let mut j4 = Matrix6xX::from_element(n, F64x4::splat(f64::NAN));
        frame_jacobian_from_placements_x4(&model, &d4, tip, &point, &mut j4);

        let mut base = Data::<F64x4>::new(&model);
        place(&model, &mut base, &q);
        world_inertias(&model, &mut base);
        rnea(&model, &mut base, &v, Some(&a), true, None);
        assert_eq!(base.tau, tau4);
        composite(&model, &mut base);
        assert_eq!(base.mass_matrix, m4);
        let mut j_base = Matrix6xX::zeros(n);
        jacobian_columns(&model, &base, tip, &point, &mut j_base);
        assert_eq!(j_base, j4);

        let mut d = Data::new(&model);
        let mut jac = Matrix6xX::zeros(n);
        for k in 0..4 {
            let qk = pick(&q, k);
            let tau =
                crate::inverse_dynamics(&model, &mut d, &qk, &pick(&v, k), &pick(&a, k), None)
                    .clone();
            let m = crate::mass_matrix(&model, &mut d, &qk).clone();
            crate::frame_jacobian(&model, &mut d, &qk, tip, &point, &mut jac);
            let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let lane_bits = |x: &[F64x4]| x.iter().map(|x| x.lane(k).to_bits()).collect::<Vec<_>>();
            assert_eq!(
                lane_bits(tau4.as_slice()),
                bits(tau.as_slice()),
                "lane {k}'s τ"
            );
            assert_eq!(lane_bits(m4.as_slice()), bits(m.as_slice()), "lane {k}'s M");
            assert_eq!(
                lane_bits(j4.as_slice()),
                bits(jac.as_slice()),
                "lane {k}'s J"
            );
        }
        // The branch's entries (the head against the arm) stay the zeros of Data::new.
        assert!(m4.iter().any(|x| *x == F64x4::splat(0.0)));
    }
}

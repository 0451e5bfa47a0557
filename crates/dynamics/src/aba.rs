//! Articulated-body algorithm: forward dynamics q̈ = FD(q, v, τ, fext) in O(n).
//!
//! Written in the world frame, like Pinocchio 3's ABA: the articulated inertias of children
//! add into their parent without a coordinate change, so the backward pass is a sequence
//! of symmetric rank-one updates.

use nalgebra::{DVector, Vector3};

use crate::data::Data;
use crate::kinematics::{body_placements, world_inertias};
use crate::lane::Lane;
use crate::model::{Model, NO_PARENT};
use crate::spatial::{Motion, Wrench};
use crate::sym6::{dot6, Sym6, Vec6};

#[inline(always)]
fn to6_motion<T: Lane>(m: &Motion<T>) -> Vec6<T> {
    [m.lin.x, m.lin.y, m.lin.z, m.ang.x, m.ang.y, m.ang.z]
}

#[inline(always)]
fn to6_wrench<T: Lane>(f: &Wrench<T>) -> Vec6<T> {
    [
        f.force.x, f.force.y, f.force.z, f.torque.x, f.torque.y, f.torque.z,
    ]
}

/// Joint accelerations for torques `tau` and optional external body wrenches (world frame,
/// about the world origin, one per body). The result is also left in `data.ddq`. For four
/// states at once, [`crate::batch::forward_dynamics_x4`].
pub fn forward_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    fext: Option<&[Wrench]>,
) -> &'d DVector<f64> {
    body_placements(model, data, q);
    forward_dynamics_from_placements(model, data, v, tau, fext)
}

/// [`forward_dynamics`] for the configuration whose body placements `data` already holds
/// (left by [`crate::frame_pose_at`], [`crate::forward_kinematics`] or
/// [`crate::frame_jacobian`] with the same `q`): a simulator that evaluates a contact
/// before the dynamics saves one kinematics pass per stage.
pub fn forward_dynamics_from_placements<'d>(
    model: &Model,
    data: &'d mut Data,
    v: &[f64],
    tau: &[f64],
    fext: Option<&[Wrench]>,
) -> &'d DVector<f64> {
    aba_placed(model, data, v, tau, fext)
}

/// [`forward_dynamics_from_placements`] for `f64` or [`crate::F64x4`] lanes, always inlined
/// (see [`crate::kinematics::place`]).
#[inline(always)]
pub(crate) fn aba_placed<'d, T: Lane>(
    model: &Model,
    data: &'d mut Data<T>,
    v: &[T],
    tau: &[T],
    fext: Option<&[Wrench<T>]>,
) -> &'d DVector<T> {
    let n = model.dof();
    assert_eq!(
        v.len(),
        n,
        "v has {} entries, the model has {n} joints",
        v.len()
    );
    assert_eq!(
        tau.len(),
        n,
        "tau has {} entries, the model has {n} joints",
        tau.len()
    );
    if let Some(f) = fext {
        assert_eq!(
            f.len(),
            n,
            "fext has {} wrenches, the model has {n} bodies",
            f.len()
        );
    }
    world_inertias(model, data);

    // Pass 1: twists, velocity-product accelerations and bias forces.
    for i in 0..n {
        let s = data.joint_motion[i];
        let p = model.parents[i];
        let vp = if p == NO_PARENT {
            Motion::zero()
        } else {
            data.velocity[p]
        };
        let sv = s.scale(v[i]);
        let vi = vp + sv;
        data.velocity[i] = vi;
        data.bias_acc[i] = vi.cross(&sv);
        let inertia = &data.world_inertia[i];
        let mut pa = vi.cross_force(&inertia.mul(&vi));
        if let Some(fext) = fext {
            pa = pa - fext[i];
        }
        data.art_inertia[i] = Sym6::from_inertia(inertia);
        data.art_bias[i] = to6_wrench(&pa);
    }

    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (0..n).rev() {
        let s = to6_motion(&data.joint_motion[i]);
        let ia = data.art_inertia[i];
        let u = ia.mul(&s);
        let d_inv = T::one() / dot6(&s, &u);
        let u_tau = tau[i] - dot6(&s, &data.art_bias[i]);
        data.u_force[i] = u;
        data.d_inv[i] = d_inv;
        data.u_tau[i] = u_tau;
        let p = model.parents[i];
        if p != NO_PARENT {
            let w = u.map(|x| x * d_inv);
            let ia_reduced = ia.downdate(&u, &w);
            let ic = ia_reduced.mul(&to6_motion(&data.bias_acc[i]));
            let gain = u_tau * d_inv;
            let bias = &data.art_bias[i];
            let pa: Vec6<T> = std::array::from_fn(|k| bias[k] + ic[k] + u[k] * gain);
            data.art_inertia[p].add_assign(&ia_reduced);
            for (b, x) in data.art_bias[p].iter_mut().zip(pa) {
                *b += x;
            }
        }
    }

    // Pass 3: accelerations, root to leaves. Gravity is an upward base acceleration.
    let g = model.gravity();
    let base = [-g.x, -g.y, -g.z, 0.0, 0.0, 0.0].map(T::splat);
    for i in 0..n {
        let p = model.parents[i];
        let ap = if p == NO_PARENT {
            base
        } else {
            to6_motion(&data.acceleration[p])
        };
        let c = to6_motion(&data.bias_acc[i]);
        let a: Vec6<T> = std::array::from_fn(|k| ap[k] + c[k]);
        let qdd = (data.u_tau[i] - dot6(&data.u_force[i], &a)) * data.d_inv[i];
        data.ddq[i] = qdd;
        let s = &data.joint_motion[i];
        data.acceleration[i] = Motion::new(
            Vector3::new(a[0], a[1], a[2]) + s.lin * qdd,
            Vector3::new(a[3], a[4], a[5]) + s.ang * qdd,
        );
    }
    &data.ddq
}

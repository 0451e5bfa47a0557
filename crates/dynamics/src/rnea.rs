//! Recursive Newton-Euler: inverse dynamics, gravity torque and velocity product.
//!
//! Written over world-frame quantities (Featherstone, "Rigid Body Dynamics Algorithms",
//! §5.3, in the ground frame): twists and accelerations add along the tree without any
//! coordinate change, and the backward pass is a plain sum of body wrenches.

use nalgebra::DVector;

use crate::data::Data;
use crate::kinematics::{body_placements, body_placements_and_inertias};
use crate::lane::Lane;
use crate::model::{Model, NO_PARENT};
use crate::spatial::{Motion, Wrench};

/// τ = M(q) a + C(q, v) v + G(q) − Σ Jᵢᵀ fextᵢ.
///
/// `fext`, when given, holds one wrench per body (world frame, about the world origin) that
/// the environment applies to that body (see [`Wrench::at_point`]).
pub fn inverse_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    fext: Option<&[Wrench]>,
) -> &'d DVector<f64> {
    body_placements_and_inertias(model, data, q);
    inverse_dynamics_placed(model, data, v, a, fext)
}

/// [`inverse_dynamics`] at the bodies [`crate::place_bodies`] placed (poses, joint twists
/// and world inertias in `data`).
pub fn inverse_dynamics_placed<'d>(
    model: &Model,
    data: &'d mut Data,
    v: &[f64],
    a: &[f64],
    fext: Option<&[Wrench]>,
) -> &'d DVector<f64> {
    rnea_passes(model, data, v, Some(a), true, fext);
    &data.tau
}

/// G(q): the torque that holds the robot still against gravity.
pub fn gravity_torque<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d DVector<f64> {
    body_placements(model, data, q);
    gravity_torque_placed(model, data)
}

/// [`gravity_torque`] at the bodies placed in `data` (by [`crate::place_bodies`] or any
/// algorithm that places them; the world inertias are not needed).
pub fn gravity_torque_placed<'d>(model: &Model, data: &'d mut Data) -> &'d DVector<f64> {
    // With v = a = 0 each body only carries its weight, a force −m g through its centre of
    // mass: only the world first moment h = m c is needed, not the rotational inertia.
    let g = model.gravity();
    for i in 0..model.dof() {
        let pose = &data.body_pose[i];
        let inertia = &model.inertias[i];
        let h = pose.rotation * inertia.h + pose.translation * inertia.mass;
        data.force[i] = Wrench::new(-g * inertia.mass, -h.cross(&g));
    }
    backward_pass(model, data);
    data.gravity.copy_from(&data.tau);
    &data.gravity
}

/// C(q, v) v: Coriolis and centrifugal torques, without gravity.
pub fn velocity_product<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
) -> &'d DVector<f64> {
    body_placements_and_inertias(model, data, q);
    rnea_passes(model, data, v, None, false, None);
    data.velocity_product.copy_from(&data.tau);
    &data.velocity_product
}

/// Forward and backward passes over placements already in `data`; the result is in
/// `data.tau`. `a = None` means zero joint accelerations.
pub(crate) fn rnea_passes(
    model: &Model,
    data: &mut Data,
    v: &[f64],
    a: Option<&[f64]>,
    with_gravity: bool,
    fext: Option<&[Wrench]>,
) {
    rnea(model, data, v, a, with_gravity, fext)
}

/// [`rnea_passes`] for `f64` or four states side by side ([`crate::F64x4`]), always
/// inlined: the scalar entry point above stays a plain `f64` function, and
/// [`crate::batch`] runs it on lanes.
#[inline(always)]
pub(crate) fn rnea<T: Lane>(
    model: &Model,
    data: &mut Data<T>,
    v: &[T],
    a: Option<&[T]>,
    with_gravity: bool,
    fext: Option<&[Wrench<T>]>,
) {
    let n = model.dof();
    assert_eq!(
        v.len(),
        n,
        "v has {} entries, the model has {n} joints",
        v.len()
    );
    if let Some(a) = a {
        assert_eq!(
            a.len(),
            n,
            "a has {} entries, the model has {n} joints",
            a.len()
        );
    }
    if let Some(f) = fext {
        assert_eq!(
            f.len(),
            n,
            "fext has {} wrenches, the model has {n} bodies",
            f.len()
        );
    }
    // Gravity enters as an upward acceleration of the base.
    let base_acc = if with_gravity {
        Motion::new(
            -T::splat_vector(&model.gravity()),
            nalgebra::Vector3::zeros(),
        )
    } else {
        Motion::zero()
    };
    for i in 0..n {
        let s = data.joint_motion[i];
        let p = model.parents[i];
        let (vp, ap) = if p == NO_PARENT {
            (Motion::zero(), base_acc)
        } else {
            (data.velocity[p], data.acceleration[p])
        };
        let sv = s.scale(v[i]);
        let vi = vp + sv;
        // d/dt of a body-fixed twist S is v × S.
        let mut ai = ap + vi.cross(&sv);
        if let Some(a) = a {
            ai += s.scale(a[i]);
        }
        let inertia = &data.world_inertia[i];
        let mut f = inertia.mul(&ai) + vi.cross_force(&inertia.mul(&vi));
        if let Some(fext) = fext {
            f = f - fext[i];
        }
        data.velocity[i] = vi;
        data.acceleration[i] = ai;
        data.force[i] = f;
    }
    backward(model, data);
}

/// τᵢ = Sᵢ · fᵢ with fᵢ the wrench of body i's whole subtree.
#[inline]
fn backward_pass(model: &Model, data: &mut Data) {
    backward(model, data)
}

#[inline(always)]
fn backward<T: Lane>(model: &Model, data: &mut Data<T>) {
    for i in (0..model.dof()).rev() {
        let f = data.force[i];
        data.tau[i] = data.joint_motion[i].dot(&f);
        let p = model.parents[i];
        if p != NO_PARENT {
            data.force[p] += f;
        }
    }
}

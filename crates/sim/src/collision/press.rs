//! A contact force at a point, the one implementation every contact uses (the link
//! shapes' against the obstacles and each other, the hand sphere's against the wall): the
//! law on the relative velocity there, `Jᵀ F` by a walk along the joint twists.

use dynamics::{Lane, Model, Motion};
use nalgebra::Vector3;

use super::{PairPoint, Placed};
use crate::contact::ContactLaw;

/// One point of a contact patch, ready for the law: body `bodies.0` (the robot's body it
/// is on, `None` for the fixed base) pressed at `point` (m, world) along the unit `normal`
/// (pushing it out) by `bodies.1` (another body of the robot, or `None`: an obstacle).
pub(crate) struct Touch {
    pub bodies: (Option<usize>, Option<usize>),
    pub point: Vector3<f64>,
    pub normal: Vector3<f64>,
    /// The depth (m) the patch's law is evaluated at (its deepest point's).
    pub depth: f64,
    /// This point's part of the patch's force (its depth over the patch's total; 1 for a
    /// patch of one point, which leaves the law's force exactly as it is).
    pub share: f64,
}

/// The law's force at `touch` at the bodies placed in `data` (with their world joint
/// twists) and joint velocities `v` (rad/s), the other side moving at `other_velocity`
/// (m/s, world; an obstacle's). Adds `Jᵀ f` (N·m) on the first body, and its opposite on
/// the second, into `tau` when given. Returns the normal force (N), the force on the first
/// body (N, world) and the velocity of the point relative to the other side (m/s).
pub(crate) fn press<P: Placed + ?Sized>(
    model: &Model,
    data: &P,
    v: &[f64],
    touch: &Touch,
    law: &ContactLaw,
    other_velocity: &Vector3<f64>,
    tau: Option<&mut [f64]>,
) -> (f64, Vector3<f64>, Vector3<f64>) {
    let (a, b) = touch.bodies;
    let p = &touch.point;
    let rel = point_velocity(model, data, v, a, p)
        - point_velocity(model, data, v, b, p)
        - other_velocity;
    let (fn_, f) = law.force(touch.depth, &touch.normal, &rel);
    let (fn_, f) = (fn_ * touch.share, f * touch.share);
    if let Some(tau) = tau {
        add_jt_force(model, data, a, p, &f, tau);
        add_jt_force(model, data, b, p, &(-f), tau);
    }
    (fn_, f, rel)
}

/// The deepest of the pair's penetrating points' depths and the sum of them (m): the law
/// is evaluated at the first, and each point takes its depth over the second as its share.
pub(crate) fn deepest_and_total(pts: &[PairPoint]) -> (f64, f64) {
    pts.iter()
        .filter(|p| p.depth > 0.0)
        .fold((0.0_f64, 0.0), |(m, s), p| (m.max(p.depth), s + p.depth))
}

/// Total normal force (N) of one pair's contact patch at zero relative velocity: what
/// [`super::CollisionWorld::evaluate`] applies to the pair's points `pts` (from [`super::pair_points`],
/// world frame, depths in m) summed over them, each point's share of `law` evaluated at the
/// deepest depth. So it is `law.stiffness` × the deepest depth however many points the
/// patch has (the damper needs a relative velocity), 0 when no point penetrates. Lets a
/// test check the law on a patch without a model. Allocation-free.
pub fn patch_normal_force(law: &ContactLaw, pts: &[PairPoint]) -> f64 {
    let (deepest, total) = deepest_and_total(pts);
    if total <= 0.0 {
        return 0.0;
    }
    pts.iter()
        .filter(|p| p.depth > 0.0)
        .map(|p| law.force(deepest, &p.normal, &Vector3::zeros()).0 * (p.depth / total))
        .sum()
}

/// Velocity (m/s) of body `body`'s point at `p` (world): Σ over the joints on the path to
/// the root of S_j × v_j; zero for the fixed base. The linear Jacobian at p has column
/// j = S_j.lin + S_j.ang × p for those joints (S_j the world-frame joint twist in
/// `data.joint_motion`), zero elsewhere: walking the path gives J v without forming J.
pub(crate) fn point_velocity<P: Placed + ?Sized>(
    model: &Model,
    data: &P,
    v: &[f64],
    body: Option<usize>,
    p: &Vector3<f64>,
) -> Vector3<f64> {
    match body {
        Some(b) => chain_point_velocity(model, |j| data.joint_motion(j), v, b, p),
        None => Vector3::zeros(),
    }
}

/// `tau += J(p)ᵀ f` for a force `f` (N) on body `body` at `p` (m, world).
pub(crate) fn add_jt_force<P: Placed + ?Sized>(
    model: &Model,
    data: &P,
    body: Option<usize>,
    p: &Vector3<f64>,
    f: &Vector3<f64>,
    tau: &mut [f64],
) {
    if let Some(b) = body {
        chain_jt_force(model, |j| data.joint_motion(j), b, p, f, |j, t| tau[j] += t);
    }
}

/// [`point_velocity`] of a moving body, for one state or four side by side (`T` a
/// [`Lane`]), the joint twists from `twist`: the same operations either way.
#[inline(always)]
pub(crate) fn chain_point_velocity<T: Lane>(
    model: &Model,
    twist: impl Fn(usize) -> Motion<T>,
    v: &[T],
    body: usize,
    p: &Vector3<T>,
) -> Vector3<T> {
    let mut out = Vector3::zeros();
    let mut j = Some(body);
    while let Some(b) = j {
        out += twist(b).point_velocity(p) * v[b];
        j = model.parent(b);
    }
    out
}

/// `J(p)ᵀ f` of a moving body, joint by joint along its path to the root into `add(j,
/// torque)`, for one state or four side by side (as [`chain_point_velocity`]).
#[inline(always)]
pub(crate) fn chain_jt_force<T: Lane>(
    model: &Model,
    twist: impl Fn(usize) -> Motion<T>,
    body: usize,
    p: &Vector3<T>,
    f: &Vector3<T>,
    mut add: impl FnMut(usize, T),
) {
    let mut j = Some(body);
    while let Some(b) = j {
        add(b, twist(b).point_velocity(p).dot(f));
        j = model.parent(b);
    }
}

//! The external-torque estimators and what they need: the seed's estimate, the momentum
//! observer, the one-tick delay both read, and the contact-force estimate F̂. It keeps its
//! own copy of the controller's model (not the plant's: it knows no payload) and workspace.

use control::{MomentumObserver, ParamError};
use dynamics::{Data, Model};
use nalgebra::{Matrix3, Matrix6xX, Vector3};
use serde::{Deserialize, Serialize};

use crate::collision::CollisionWorld;
use crate::contact::{Plane, Sphere};
use crate::scene::Scene;
use crate::sensing::Measured;

/// Which estimate feeds the reaction (`scaling.estimator`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// The seed's: `u_{i-1} - ID(desired at i-1)` (mixes in the tracking error).
    Seed,
    /// Generalized-momentum observer (De Luca & Mattone), gain `observer_gain`.
    Momentum,
}

/// z⁻¹: the torque sent at tick i−1 and the free-space torque of the motion desired then
/// (N·m), stored at the end of each tick and read by the estimators at the next. The one
/// backward arrow of the loop.
#[derive(Clone, Debug)]
pub struct Delay {
    u: Vec<f64>,
    tau_hat: Vec<f64>,
}

impl Delay {
    /// Zeros: before tick 0 nothing was sent.
    pub fn new(dof: usize) -> Self {
        Self {
            u: vec![0.0; dof],
            tau_hat: vec![0.0; dof],
        }
    }
    pub fn store(&mut self, u: &[f64], tau_hat: &[f64]) {
        self.u.copy_from_slice(u);
        self.tau_hat.copy_from_slice(tau_hat);
    }
    pub fn reset(&mut self) {
        self.u.fill(0.0);
        self.tau_hat.fill(0.0);
    }
}

#[derive(Clone, Debug)]
pub struct Estimator {
    kind: EstimatorKind,
    observer: MomentumObserver,
    /// The controller's model and a workspace, for F̂.
    model: Model,
    data: Data,
    sphere: Sphere,
    /// The seed's estimate of this tick, always computed (N·m).
    seed: Vec<f64>,
    /// The estimate of this tick that feeds the reaction (N·m).
    tau_ext: Vec<f64>,
    jac: Matrix6xX<f64>,
    /// The geometry the identification points F̂ with (whole-arm contact), and the
    /// isolation threshold (N·m).
    world: Option<CollisionWorld>,
    isolation_threshold: f64,
    /// Per body, its point nearest an obstacle within reach (m, world) this tick.
    near: Vec<Option<Vector3<f64>>>,
    isolated: bool,
}

/// How far from an obstacle (m) the isolated link's nearest point is still looked for.
const IDENTIFICATION_REACH: f64 = 0.5;

impl Estimator {
    /// Estimators on `model` (the controller's), feeding `kind`; F̂ is taken at `sphere`.
    pub fn new(
        model: Model,
        kind: EstimatorKind,
        observer_gain: f64,
        sphere: Sphere,
    ) -> Result<Self, ParamError> {
        let n = model.dof();
        Ok(Self {
            kind,
            observer: MomentumObserver::new(model.clone(), observer_gain)?,
            data: Data::new(&model),
            model,
            sphere,
            seed: vec![0.0; n],
            tau_ext: vec![0.0; n],
            jac: Matrix6xX::zeros(n),
            world: None,
            isolation_threshold: f64::INFINITY,
            near: vec![None; n],
            isolated: false,
        })
    }

    /// Isolation above `threshold` (N·m); F̂ pointed through `world`'s geometry when given.
    pub fn set_isolation(&mut self, threshold: f64, world: Option<CollisionWorld>) {
        self.isolation_threshold = threshold;
        self.world = world;
    }

    /// The estimator's copy of the whole-arm geometry (moved with the plant's obstacles).
    pub fn world_mut(&mut self) -> Option<&mut CollisionWorld> {
        self.world.as_mut()
    }

    /// The survey's isolation rule: the most distal joint whose momentum-observer residual
    /// exceeds the threshold, since a force on link k gives no residual beyond joint k. The
    /// observer, not the seed's estimate, because the seed's mixes in the tracking error of
    /// every joint. `None` below the threshold everywhere. Joints are in depth-first order,
    /// so on a chain the most distal is the largest index.
    pub fn threshold_link(&self) -> Option<usize> {
        self.observer
            .estimate()
            .iter()
            .rposition(|t| t.abs() > self.isolation_threshold)
    }

    /// Isolation and identification of this tick at the measured `q`, time `t` (s):
    /// (the threshold rule's link, the isolated link, F̂ there (N, world)).
    ///
    /// The seed's rule, and the one wherever no link near an obstacle can be the link: the
    /// link is the threshold rule's and F̂ is taken at the hand sphere facing `plane`.
    /// With whole-arm contact the threshold rule gives the most proximal link the residual
    /// allows; a force on a more distal link whose line passes through the axes of the
    /// joints between (a push across the forearm, through its roll axis) leaves the same
    /// residual pattern. So each candidate, that link and every link beyond it with a
    /// shape within reach of an obstacle (or, when `plane_on`, the hand sphere within reach
    /// of the plane), is tried with its point nearest the obstacle: F̂ by least squares
    /// through its Jacobian there, and the candidate whose `Jᵀ F̂` best reproduces the
    /// residual on every joint is the one isolated. The plane alone is no reason to leave
    /// the seed's rule, so an obstacle out of reach changes nothing: the seed with a
    /// sphere 3 m away identifies as the seed does, bit for bit.
    pub fn identify(
        &mut self,
        q: &[f64],
        scene: &Scene,
        plane_on: bool,
        t: f64,
    ) -> (Option<usize>, Option<usize>, Vector3<f64>) {
        let plane = &scene.plane_at(t);
        let first = self.threshold_link();
        let hand = self.model.frames()[self.sphere.frame].body;
        // Each body's point nearest an obstacle within reach, at the measured q; one
        // placement of the bodies serves the shapes and the hand sphere's point. Without
        // whole-arm contact nothing is placed here (the seed's F̂ places its own).
        self.near.fill(None);
        let mut hand_point = Vector3::zeros();
        if let Some(world) = self.world.as_mut() {
            hand_point = dynamics::frame_pose_at(&self.model, &mut self.data, q, self.sphere.frame)
                .transform_point(&self.sphere.offset)
                - plane.normal * self.sphere.radius;
            world.place_obstacles(scene, t);
            world.place_links(&self.data);
            for (b, near) in self.near.iter_mut().enumerate() {
                *near = world.nearest_point(b, IDENTIFICATION_REACH);
            }
        }
        let near_any_obstacle = self.near.iter().any(Option::is_some);
        self.isolated = self.kind == EstimatorKind::Momentum || near_any_obstacle;
        let (Some(k), true) = (first, near_any_obstacle) else {
            let link = if self.isolated { first } else { None };
            return (first, link, self.force(q, plane));
        };
        let mut best = (k, Vector3::zeros(), f64::INFINITY);
        for b in k..self.model.dof() {
            if !self.descends_from(b, k) {
                continue;
            }
            let near_plane = plane_on
                && hand == Some(b)
                && (hand_point - plane.point).dot(&plane.normal) < IDENTIFICATION_REACH;
            for point in self.near[b]
                .into_iter()
                .chain(near_plane.then_some(hand_point))
            {
                let (f, err) = self.fit(b, &point);
                if err < best.2 {
                    best = (b, f, err);
                }
            }
        }
        if best.2.is_infinite() {
            // No shape of those links is near an obstacle: F̂ at the rule's link's origin.
            let origin = self.data.body_pose[k].translation;
            best = (k, self.fit(k, &origin).0, 0.0);
        }
        (first, Some(best.0), best.1)
    }

    /// Whether the last [`Estimator::identify`] isolated a link: the momentum observer
    /// feeds the reaction, or a link was within reach of an obstacle. The run's isolation
    /// share judges these ticks only.
    pub fn isolated(&self) -> bool {
        self.isolated
    }

    /// Whether body `b` is `k` or beyond it in the tree.
    fn descends_from(&self, b: usize, k: usize) -> bool {
        let mut j = Some(b);
        while let Some(x) = j {
            if x == k {
                return true;
            }
            j = self.model.parent(x);
        }
        false
    }

    /// `F̂ = (J Jᵀ)⁺ J r` (N, world) for a force on body `body` at `point` (m, world), J the
    /// linear Jacobian there at the bodies placed in `data`, r the observer's residual; and
    /// how far `Jᵀ F̂` is from r over every joint (N·m).
    fn fit(&self, body: usize, point: &Vector3<f64>) -> (Vector3<f64>, f64) {
        let r = self.observer.estimate();
        let mut jjt = Matrix3::zeros();
        let mut jr = Vector3::zeros();
        let mut j = Some(body);
        while let Some(b) = j {
            let col = self.data.joint_motion[b].point_velocity(point);
            jjt += col * col.transpose();
            jr += col * r[b];
            j = self.model.parent(b);
        }
        // Near the base J has rank < 3: the pseudo-inverse gives the least-norm force.
        let f = nalgebra::SVD::new(jjt, true, true)
            .pseudo_inverse(1e-9)
            .map(|p| p * jr)
            .unwrap_or_else(|_| Vector3::zeros());
        let mut err2: f64 = r.iter().map(|x| x * x).sum();
        let mut j = Some(body);
        while let Some(b) = j {
            let fitted = self.data.joint_motion[b].point_velocity(point).dot(&f);
            err2 += (fitted - r[b]).powi(2) - r[b] * r[b];
            j = self.model.parent(b);
        }
        (f, err2.max(0.0).sqrt())
    }

    pub fn kind(&self) -> EstimatorKind {
        self.kind
    }

    /// Selects the estimate from the next tick on. Switching to the momentum observer
    /// starts it afresh (its residual needs ~1/K to converge).
    pub fn set_kind(&mut self, kind: EstimatorKind) {
        if kind != self.kind && kind == EstimatorKind::Momentum {
            self.observer.reset();
        }
        self.kind = kind;
    }

    pub fn reset(&mut self) {
        self.observer.reset();
    }

    /// The momentum observer runs, so isolation has a residual to read: when it feeds the
    /// reaction, and always with whole-arm contact (isolation reads it whatever feeds the
    /// reaction). Without it no link is isolated and a run's isolation share is not given.
    pub fn isolates(&self) -> bool {
        self.kind == EstimatorKind::Momentum || self.world.is_some()
    }

    /// τ̂ext of tick i (N·m) from the measured state and the delayed signals of tick i−1;
    /// the period that ended lasted `dt` seconds. `placed` is the tick's dynamics
    /// workspace on the controller's model, the bodies placed at the measured q with M(q)
    /// when [`Estimator::isolates`] (the momentum observer reads both). The seed's
    /// estimate is always computed (see [`Estimator::seed_estimate`]).
    pub fn estimate(
        &mut self,
        meas: &Measured,
        delay: &Delay,
        dt: f64,
        placed: &mut Data,
    ) -> &[f64] {
        control::seed_estimate(&delay.u, &delay.tau_hat, &mut self.seed);
        if self.isolates() {
            (self.observer).update_placed(placed, meas.qdot, &delay.u, dt);
        }
        let used = match self.kind {
            EstimatorKind::Seed => &self.seed,
            EstimatorKind::Momentum => self.observer.estimate(),
        };
        self.tau_ext.copy_from_slice(used);
        &self.tau_ext
    }

    /// The estimate of the last [`Estimator::estimate`] (N·m).
    pub fn tau_ext(&self) -> &[f64] {
        &self.tau_ext
    }

    /// The seed's estimate `u_{i-1} - τ̂_{i-1}` of the last [`Estimator::estimate`] (N·m).
    pub fn seed_estimate(&self) -> &[f64] {
        &self.seed
    }

    /// `F̂ = (J Jᵀ)⁻¹ J τ̂ext` (N, world) of the last estimate, J the linear Jacobian at the
    /// sphere's point facing `plane`, at the measured `q`. Zero where J Jᵀ is singular.
    pub fn force(&mut self, q: &[f64], plane: &Plane) -> Vector3<f64> {
        let frame = self.sphere.frame;
        let pose = dynamics::frame_pose_at(&self.model, &mut self.data, q, frame);
        let centre = pose.transform_point(&self.sphere.offset);
        let point = pose
            .inverse()
            .transform_point(&(centre - plane.normal * self.sphere.radius));
        // `frame_pose_at` just placed the bodies at q.
        dynamics::frame_jacobian_from_placements(
            &self.model,
            &self.data,
            frame,
            &point,
            &mut self.jac,
        );
        let mut jjt = Matrix3::zeros();
        let mut jtau = Vector3::zeros();
        for j in 0..self.jac.ncols() {
            let c = self.jac.column(j);
            let col = Vector3::new(c[0], c[1], c[2]);
            jjt += col * col.transpose();
            jtau += col * self.tau_ext[j];
        }
        jjt.try_inverse()
            .map(|inv| inv * jtau)
            .unwrap_or_else(Vector3::zeros)
    }
}

//! Contact anywhere on the arm: every selected link's URDF `<collision>` shapes against the
//! `[[obstacles]]` (and, with `self_collision`, against each other), with the seed's
//! contact law applied at every contact point.
//!
//! Per integrator stage: the obstacles are posed at the stage time, the link shapes at the
//! stage's body placements; a broad phase (a link shape's bounding sphere against an
//! obstacle's bounding box, or its reach below a plane) drops far pairs; the narrow phase ([`shape::pair_points`]) gives the
//! points, normals and depths; the law gives each point's force, applied to the link's
//! body at the point (`Jᵀ F` into the joint torques).
//!
//! **Sharing the load.** A pair touching along a face or an edge has several points (a box
//! face on a plane: its four corners). The pair's spring-damper is evaluated once at the
//! deepest point's depth, as for a single point, and split between the points in
//! proportion to their depths. A box resting flat on a plane is therefore exactly as stiff
//! as a sphere at the same depth (not four times), and as the face tips onto an edge the
//! force and its centre of pressure move continuously (a point leaving carries no share).

mod hand;
pub mod motion;
mod press;
mod self_pairs;
pub mod shape;
#[cfg(test)]
mod tests;

use dynamics::{Data, FrameId, Model};
use nalgebra::Vector3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Pose as PPose;

use crate::contact::ContactLaw;
use crate::iso::BodyModel;
use crate::iso::Region;
use crate::scenario::{ObstacleBodySpec, Scenario, ScenarioError, ShapeKind, FREE_SUPPORT_HZ};
use crate::scene::Scene;
pub use hand::HandWall;
pub use motion::Motion;
pub use press::patch_normal_force;
use press::{deepest_and_total, press, Touch};
pub use shape::{pair_points, Geom, PairPoint, ShapeDesc};

/// A collision shape fixed to a link.
#[derive(Clone, Debug)]
pub struct LinkShape {
    pub link: String,
    pub frame: FrameId,
    /// The moving body it rides on, `None` for the fixed base.
    pub body: Option<usize>,
    /// Shape frame in the body frame (world frame for the base) (m).
    pub local: dynamics::Pose,
    pub geom: Geom,
    /// World pose now of the URDF-style shape frame (m). Kept in nalgebra's form: the
    /// broad phase needs only its translation, and parry's form (a quaternion) is made
    /// only for the few pairs that pass it.
    world: dynamics::Pose,
}

impl LinkShape {
    /// Parry's pose of the shape frame now.
    fn pose(&self) -> PPose {
        shape::parry_pose(&self.world.rotation, &self.world.translation)
    }
}

/// One `[[obstacles]]` entry, ready to collide.
#[derive(Clone, Debug)]
pub struct ObstacleBody {
    pub name: String,
    pub region: Region,
    pub geom: Geom,
    pub law: ContactLaw,
    /// The body model of ISO/TS 15066 Annex A it stands for, overrides applied; `None`
    /// for an object.
    pub body_model: Option<BodyModel>,
    /// A `"free"` obstacle's moving mass and its state; `None` when clamped.
    pub free: Option<FreeBody>,
    pose: PPose,
    /// The (rotation, position) `pose` and `aabb` were made from.
    placed: Option<(nalgebra::Matrix3<f64>, Vector3<f64>)>,
    velocity: Vector3<f64>,
    /// World bounding box now (m); unused for a plane.
    aabb: Aabb,
}

/// A `"free"` obstacle: a mass that translates under the contact force, held to its pose
/// (its keyframes') by a critically damped spring of [`FREE_SUPPORT_HZ`]. Its state is
/// integrated by the plant with the robot's; the world holds the stage's copy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeBody {
    /// m_H (kg).
    pub mass: f64,
    /// The support's spring k_s (N/m) and damper c_s (N·s/m).
    pub support_stiffness: f64,
    pub support_damping: f64,
    /// Displacement from the keyframes' pose (m, world) and its rate (m/s).
    pub offset: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

impl FreeBody {
    fn new(mass: f64) -> Self {
        let w = 2.0 * std::f64::consts::PI * FREE_SUPPORT_HZ;
        Self {
            mass,
            support_stiffness: mass * w * w,
            support_damping: 2.0 * mass * w,
            offset: Vector3::zeros(),
            velocity: Vector3::zeros(),
        }
    }

    /// The body's acceleration (m/s², world) under `force` (N, on the body) and its
    /// support, at its current offset and velocity.
    pub fn acceleration(&self, force: &Vector3<f64>) -> Vector3<f64> {
        (force - self.offset * self.support_stiffness - self.velocity * self.support_damping)
            / self.mass
    }
}

impl ObstacleBody {
    /// World pose now: rotation and position (m).
    pub fn pose(&self) -> (nalgebra::Matrix3<f64>, Vector3<f64>) {
        let q = self.pose.rotation;
        let m = parry3d_f64::math::Mat3::from_quat(q);
        let c = |i: usize| shape::from_p(m.col(i));
        (
            nalgebra::Matrix3::from_columns(&[c(0), c(1), c(2)]),
            shape::from_p(self.pose.translation),
        )
    }
}

/// What the other side of a contact is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Other {
    Obstacle(usize),
    Link(usize),
}

/// One contact point of the last evaluation, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// Index of the link shape in [`CollisionWorld::links`].
    pub link: usize,
    pub other: Other,
    /// On the link's surface (m).
    pub point: Vector3<f64>,
    /// Unit normal pushing the link out (from the other side into the link).
    pub normal: Vector3<f64>,
    /// Penetration (m).
    pub depth: f64,
    /// Force on the link (N) and its normal part (N).
    pub force: Vector3<f64>,
    pub normal_force: f64,
    /// Speed at which the link's surface closes on the other side's along the normal
    /// (m/s, −n·v_rel; positive approaching).
    pub approach_speed: f64,
}

/// The link shapes, the obstacles and the pairs to test, with room for every contact
/// point preallocated.
#[derive(Clone, Debug)]
pub struct CollisionWorld {
    pub links: Vec<LinkShape>,
    pub obstacles: Vec<ObstacleBody>,
    /// Link-shape pairs that collide with each other (self-collision).
    self_pairs: Vec<(usize, usize)>,
    /// With self-collision on and no pair left to check: why, one line for the run's
    /// warnings (else the option would do nothing without a word).
    self_note: Option<String>,
    self_law: ContactLaw,
    contacts: Vec<ContactPoint>,
    /// Each link-obstacle pair's last separating axis (GJK's warm start), link-major.
    warm: Vec<Option<parry3d_f64::math::Vector>>,
    /// Force on each obstacle's side of the contacts, as the force on the links (N).
    obstacle_force: Vec<Vector3<f64>>,
    /// The hand sphere and the wall (the plant's and the simulation's world has it; the
    /// estimator's and the speed limiter's copies, and `dynamics --info`'s, do not).
    hand: Option<HandWall>,
    /// The wall's force on the hand in the last evaluation (N, world).
    hand_force: Vector3<f64>,
}

/// A pair of links left out of self-collision, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ExcludedPair {
    pub a: String,
    pub b: String,
    pub reason: &'static str,
}

/// Most contact points one pair gives.
const POINTS_PER_PAIR: usize = 4;

impl CollisionWorld {
    /// The world a scenario describes on `model` (its collision shapes, as selected), at
    /// the configuration `q0` for the exclusion of pairs overlapping there.
    pub fn new(model: &Model, sc: &Scenario, q0: &[f64]) -> Result<Self, ScenarioError> {
        let law = ContactLaw::from(&sc.contact);
        let links = link_shapes(model, |name| sc.collision.selects(name), None)
            .map_err(|m| sc.error_at("collision.links", m))?;
        let mut obstacles = Vec::new();
        for (i, o) in sc.obstacles.iter().enumerate() {
            let desc = obstacle_shape(sc, o)
                .map_err(|(f, m)| sc.error_at(&format!("obstacles[{i}].{f}"), m))?;
            let geom =
                Geom::new(desc).map_err(|m| sc.error_at(&format!("obstacles[{i}].mesh"), m))?;
            let c = &sc.contact;
            obstacles.push(ObstacleBody {
                name: o.name.clone(),
                region: o.region,
                geom,
                body_model: o.body_model(),
                free: o.free_mass().map(FreeBody::new),
                law: ContactLaw {
                    // A body region is, by default, its body model's spring (ISO/TS
                    // 15066 Annex A): a forearm is not a wall.
                    stiffness: o
                        .body_model()
                        .map_or(o.stiffness.unwrap_or(c.stiffness), |b| b.stiffness),
                    // The body model is an undamped spring: a body region's contact is
                    // undamped unless the obstacle says otherwise.
                    damping: o.damping.unwrap_or(if o.region.body_model().is_some() {
                        0.0
                    } else {
                        c.damping
                    }),
                    ramp: o.ramp.unwrap_or(c.ramp),
                    friction: o.friction.unwrap_or(c.friction),
                    slip_velocity: o.slip_velocity.unwrap_or(c.slip_velocity),
                },
                pose: PPose::IDENTITY,
                placed: None,
                velocity: Vector3::zeros(),
                aabb: Aabb::new_invalid(),
            });
        }
        let mut world = CollisionWorld {
            warm: vec![None; links.len() * obstacles.len()],
            contacts: Vec::new(),
            obstacle_force: vec![Vector3::zeros(); obstacles.len()],
            links,
            obstacles,
            self_pairs: Vec::new(),
            self_note: None,
            self_law: law,
            hand: None,
            hand_force: Vector3::zeros(),
        };
        if sc.collision.self_collision {
            let excluded = world.excluded_pairs(model, q0);
            for a in 0..world.links.len() {
                for b in a + 1..world.links.len() {
                    let (la, lb) = (&world.links[a].link, &world.links[b].link);
                    let out = la == lb
                        || excluded
                            .iter()
                            .any(|e| (&e.a == la && &e.b == lb) || (&e.a == lb && &e.b == la));
                    if !out {
                        world.self_pairs.push((a, b));
                    }
                }
            }
            if world.self_pairs.is_empty() {
                world.self_note = Some(self_pairs::no_self_pairs_note(&excluded));
            }
        }
        let pairs = world.links.len() * world.obstacles.len() + world.self_pairs.len();
        world.contacts = Vec::with_capacity(pairs * POINTS_PER_PAIR);
        Ok(world)
    }

    /// Every link's collision shapes and no obstacle: what `safetrack dynamics --info`
    /// lists the self-collision exclusions of. A shape that cannot be made (a mesh that
    /// cannot be read) is left out, its reason (naming the link and the shape) in the list
    /// beside the world: the dynamics never need a mesh.
    pub fn of_links(model: &Model) -> (Self, Vec<String>) {
        let mut unread = Vec::new();
        let links = link_shapes(model, |_| true, Some(&mut unread))
            .expect("with a list for them, unreadable shapes are not errors");
        (Self::bare(links), unread)
    }

    /// No link shape and no obstacle: the world of a run without whole-arm contact, which
    /// holds only the hand sphere and its wall ([`CollisionWorld::with_hand`]).
    pub fn empty() -> Self {
        Self::bare(Vec::new())
    }

    fn bare(links: Vec<LinkShape>) -> Self {
        CollisionWorld {
            warm: Vec::new(),
            contacts: Vec::new(),
            obstacle_force: Vec::new(),
            links,
            obstacles: Vec::new(),
            self_pairs: Vec::new(),
            self_note: None,
            self_law: ContactLaw {
                stiffness: 0.0,
                damping: 0.0,
                ramp: 1.0,
                friction: 0.0,
                slip_velocity: 1.0,
            },
            hand: None,
            hand_force: Vector3::zeros(),
        }
    }

    /// This world with the hand sphere and its wall in it, evaluated first at every
    /// stage.
    pub fn with_hand(mut self, hand: HandWall) -> Self {
        self.hand = Some(hand);
        self
    }

    /// The hand sphere and its wall, with their last contact.
    pub fn hand(&self) -> Option<&HandWall> {
        self.hand.as_ref()
    }

    /// The wall's force on the hand in the last evaluation (N, world; zero apart).
    pub fn hand_force(&self) -> Vector3<f64> {
        self.hand_force
    }

    /// Why self-collision checks no pair, when it is on and none is left (see
    /// [`CollisionWorld::excluded_pairs`]).
    pub fn self_collision_note(&self) -> Option<&str> {
        self.self_note.as_deref()
    }

    /// Forgets the pairs' remembered separating axes, so that a run started over repeats
    /// the first one to the last bit.
    pub fn forget(&mut self) {
        self.warm.fill(None);
    }

    /// Most contact points one evaluation can give (room reserved at construction).
    pub fn contacts_capacity(&self) -> usize {
        self.contacts.capacity()
    }

    /// The contact points of the last [`CollisionWorld::evaluate`].
    pub fn contacts(&self) -> &[ContactPoint] {
        &self.contacts
    }

    /// The force on each obstacle's contacts in the last evaluation, as it acts on the
    /// links (N, world); the obstacle feels its opposite.
    pub fn obstacle_forces(&self) -> &[Vector3<f64>] {
        &self.obstacle_force
    }

    /// Links with no shape and no obstacle: nothing can touch.
    pub fn is_empty(&self) -> bool {
        self.links.is_empty() || (self.obstacles.is_empty() && self.self_pairs.is_empty())
    }

    /// Whether some obstacle is `"free"` (its state then rides with the plant's).
    pub fn has_free(&self) -> bool {
        self.obstacles.iter().any(|o| o.free.is_some())
    }

    /// The free obstacles' states from the plant's state vectors: `x` and `xd` hold, for
    /// each free obstacle in order, its offset (m) and velocity (m/s), three entries each.
    pub fn set_free_states(&mut self, x: &[f64], xd: &[f64]) {
        let mut k = 0;
        for f in self.obstacles.iter_mut().filter_map(|o| o.free.as_mut()) {
            f.offset = Vector3::new(x[k], x[k + 1], x[k + 2]);
            f.velocity = Vector3::new(xd[k], xd[k + 1], xd[k + 2]);
            k += 3;
        }
    }

    /// Each free obstacle's acceleration (m/s²) under the opposite of the last
    /// evaluation's contact force on the links, into `a` (three entries each, in order).
    pub fn free_accelerations(&self, a: &mut [f64]) {
        let mut k = 0;
        for (o, f) in self.obstacles.iter().zip(&self.obstacle_force) {
            if let Some(b) = &o.free {
                let acc = b.acceleration(&(-f));
                a[k..k + 3].copy_from_slice(acc.as_slice());
                k += 3;
            }
        }
    }

    /// Poses the obstacles where `scene` has them at time `t` (s), a free obstacle's
    /// push added.
    pub fn place_obstacles(&mut self, scene: &Scene, t: f64) {
        for (i, o) in self.obstacles.iter_mut().enumerate() {
            let (r, mut p, velocity) = scene.pose_at(i, t);
            o.velocity = velocity;
            if let Some(f) = &o.free {
                p += f.offset;
                o.velocity += f.velocity;
            }
            // A still obstacle (most are) keeps its parry pose and box from the last stage.
            if o.placed.is_some_and(|(r0, p0)| r0 == r && p0 == p) {
                continue;
            }
            o.placed = Some((r, p));
            o.pose = shape::parry_pose(&r, &p);
            if !o.geom.plane {
                o.aabb = o.geom.full.compute_aabb(&o.geom.parry_pose(&o.pose));
            }
        }
    }

    /// Takes the obstacles where `from` (a world of the same scenario) has them now:
    /// keyframes and live offsets as the plant's world placed them.
    pub fn copy_obstacle_poses(&mut self, from: &CollisionWorld) {
        for (o, f) in self.obstacles.iter_mut().zip(&from.obstacles) {
            o.pose = f.pose;
            o.placed = f.placed;
            o.velocity = f.velocity;
            o.aabb = f.aabb;
        }
    }

    /// For each body's shapes against obstacle `obstacle`, at the last link placements: a
    /// lower bound of the gap (m) from each shape's bounding sphere, into `lower` (one per
    /// body; `INFINITY` for a body with no shape). Cheap: no support-map query, one pass
    /// over the shapes.
    pub fn gap_bounds(&self, obstacle: usize, lower: &mut [f64]) {
        let o = &self.obstacles[obstacle];
        lower.fill(f64::INFINITY);
        for l in &self.links {
            let Some(b) = l.body else {
                continue;
            };
            let c = shape::to_p(&l.world.translation);
            let d = if o.geom.plane {
                plane_height(c, o)
            } else {
                box_distance_sq(c, o).sqrt()
            };
            lower[b] = lower[b].min(d - l.geom.bound);
        }
    }

    /// Body `body`'s shapes' bounding spheres at the last link placements: each centre
    /// (m, world) and radius (m), those [`CollisionWorld::gap_bounds`] takes.
    pub fn bounding_spheres(&self, body: usize) -> impl Iterator<Item = (&Vector3<f64>, f64)> {
        self.links
            .iter()
            .filter(move |l| l.body == Some(body))
            .map(|l| (&l.world.translation, l.geom.bound))
    }

    /// The nearest pair between body `body`'s shapes and obstacle `obstacle` within a gap
    /// of `reach` (m), at the link placements of the last [`CollisionWorld::place_links`]:
    /// the point on the link (m, world), the unit normal pushing the link away from the
    /// obstacle, and the gap (m, negative in penetration). `None` if farther. A shape
    /// whose bounding sphere is farther than `reach` from the obstacle's box is not
    /// queried; the others start GJK from their last separating axis (this world's warm
    /// starts: call it on a world of its own, as the speed limiter does).
    pub fn nearest_pair(
        &mut self,
        body: usize,
        obstacle: usize,
        reach: f64,
    ) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
        let o = &self.obstacles[obstacle];
        let no = self.obstacles.len();
        let mut best: Option<(Vector3<f64>, Vector3<f64>, f64)> = None;
        let mut pts = [PairPoint::default(); POINTS_PER_PAIR];
        for (li, l) in self.links.iter().enumerate() {
            if l.body != Some(body) || !within(l, o, reach) {
                continue;
            }
            let warm = &mut self.warm[li * no + obstacle];
            let n = shape::pair_points_warm(
                &l.geom,
                &l.pose(),
                &o.geom,
                &o.pose,
                reach,
                &mut pts,
                warm,
            );
            for p in &pts[..n] {
                if best.is_none_or(|(_, _, gap)| -p.depth < gap) {
                    best = Some((p.point, p.normal, -p.depth));
                }
            }
        }
        best
    }

    /// Poses the link shapes at the body placements in `data` (after
    /// `dynamics::frame_pose_at` or any algorithm that places the bodies).
    pub fn place_links(&mut self, data: &Data) {
        for l in &mut self.links {
            let world = match l.body {
                Some(b) => data.body_pose[b].compose(&l.local),
                None => l.local,
            };
            l.world = world;
        }
    }

    /// Contacts at the state whose bodies `data` holds placed (with `data.joint_motion`
    /// the world joint twists), joint velocities `v` (rad/s), obstacles where `scene` has
    /// them at time `t` (s): the hand sphere against the wall first, then every link
    /// shape against the obstacles and each other. Adds each point's `Jᵀ F` (N·m) into
    /// `tau` when given. Allocation-free.
    pub fn evaluate(
        &mut self,
        model: &Model,
        data: &Data,
        v: &[f64],
        scene: &Scene,
        t: f64,
        mut tau: Option<&mut [f64]>,
    ) {
        if let Some(h) = self.hand.as_mut() {
            self.hand_force = h.evaluate(model, data, v, &scene.plane_at(t), tau.as_deref_mut());
        }
        self.place_obstacles(scene, t);
        self.place_links(data);
        self.contacts.clear();
        self.obstacle_force.fill(Vector3::zeros());
        let mut pts = [PairPoint::default(); POINTS_PER_PAIR];
        for li in 0..self.links.len() {
            for oi in 0..self.obstacles.len() {
                let (l, o) = (&self.links[li], &self.obstacles[oi]);
                if !near_obstacle(l, o) {
                    continue;
                }
                let warm = &mut self.warm[li * self.obstacles.len() + oi];
                let n = shape::pair_points_warm(
                    &l.geom,
                    &l.pose(),
                    &o.geom,
                    &o.pose,
                    0.0,
                    &mut pts,
                    warm,
                );
                let (law, vel) = (o.law, o.velocity);
                let f = self.apply(
                    model,
                    data,
                    v,
                    (li, None),
                    Other::Obstacle(oi),
                    &pts[..n],
                    &law,
                    &vel,
                    tau.as_deref_mut(),
                );
                self.obstacle_force[oi] += f;
            }
        }
        for k in 0..self.self_pairs.len() {
            let (a, b) = self.self_pairs[k];
            let (la, lb) = (&self.links[a], &self.links[b]);
            if !spheres_meet(&la.world, la.geom.bound, &lb.world, lb.geom.bound) {
                continue;
            }
            let n = pair_points(&la.geom, &la.pose(), &lb.geom, &lb.pose(), 0.0, &mut pts);
            let law = self.self_law;
            self.apply(
                model,
                data,
                v,
                (a, lb.body),
                Other::Link(b),
                &pts[..n],
                &law,
                &Vector3::zeros(),
                tau.as_deref_mut(),
            );
        }
    }

    /// Forces of one pair's points on link shape `link.0` (and their opposite on body
    /// `link.1`, for self-collision); returns the pair's total force on the link (N).
    #[allow(clippy::too_many_arguments)]
    fn apply(
        &mut self,
        model: &Model,
        data: &Data,
        v: &[f64],
        link: (usize, Option<usize>),
        other: Other,
        pts: &[PairPoint],
        law: &ContactLaw,
        other_velocity: &Vector3<f64>,
        mut tau: Option<&mut [f64]>,
    ) -> Vector3<f64> {
        let (deepest, total) = deepest_and_total(pts);
        if total <= 0.0 {
            return Vector3::zeros();
        }
        let body = self.links[link.0].body;
        let mut sum = Vector3::zeros();
        for p in pts.iter().filter(|p| p.depth > 0.0) {
            let touch = Touch {
                bodies: (body, link.1),
                point: p.point,
                normal: p.normal,
                depth: deepest,
                share: p.depth / total,
            };
            let (fn_, f, rel) = press(
                model,
                data,
                v,
                &touch,
                law,
                other_velocity,
                tau.as_deref_mut(),
            );
            sum += f;
            // Room for every pair's points was reserved at construction.
            if self.contacts.len() < self.contacts.capacity() {
                self.contacts.push(ContactPoint {
                    link: link.0,
                    other,
                    point: p.point,
                    normal: p.normal,
                    depth: p.depth,
                    force: f,
                    normal_force: fn_,
                    approach_speed: -p.normal.dot(&rel),
                });
            }
        }
        sum
    }

    /// The point of body `body`'s shapes nearest to any obstacle, within `reach` (m), at
    /// the placements of the last evaluation or [`CollisionWorld::place_links`]; `None` if
    /// every obstacle is farther. Used to point the force estimate (identification).
    pub fn nearest_point(&self, body: usize, reach: f64) -> Option<Vector3<f64>> {
        let mut best: Option<(f64, Vector3<f64>)> = None;
        let mut pts = [PairPoint::default(); POINTS_PER_PAIR];
        for l in self.links.iter().filter(|l| l.body == Some(body)) {
            for o in &self.obstacles {
                let n = pair_points(&l.geom, &l.pose(), &o.geom, &o.pose, reach, &mut pts);
                for p in &pts[..n] {
                    if best.is_none_or(|(d, _)| p.depth > d) {
                        best = Some((p.depth, p.point));
                    }
                }
            }
        }
        best.map(|(_, p)| p)
    }
}

/// Broad phase against an obstacle: the link's bounding sphere (about its shape frame)
/// meets the obstacle's bounding box, or for a plane, reaches below it. A sphere for the
/// link: it follows a turning shape with no support-map queries. A box for the obstacle:
/// it is computed once per stage, and a flat table's box is tight where its sphere is not.
fn near_obstacle(l: &LinkShape, o: &ObstacleBody) -> bool {
    within(l, o, 0.0)
}

/// [`near_obstacle`] with a gap of `reach` (m) allowed: the link's bounding sphere grown
/// by it meets the obstacle's box (or reaches below the plane).
fn within(l: &LinkShape, o: &ObstacleBody, reach: f64) -> bool {
    let c = shape::to_p(&l.world.translation);
    let r = l.geom.bound + reach;
    if o.geom.plane {
        return plane_height(c, o) <= r;
    }
    box_distance_sq(c, o) <= r * r
}

/// Height (m) of the point `c` above the plane obstacle `o`, along its normal.
fn plane_height(c: parry3d_f64::math::Vector, o: &ObstacleBody) -> f64 {
    let n = o.pose.rotation * parry3d_f64::math::Vector::Z;
    n.dot(c - o.pose.translation)
}

/// Squared distance (m²) from the point `c` to the obstacle's world bounding box.
fn box_distance_sq(c: parry3d_f64::math::Vector, o: &ObstacleBody) -> f64 {
    let (lo, hi) = (o.aabb.mins, o.aabb.maxs);
    let d = (lo - c).max(c - hi).max(parry3d_f64::math::Vector::ZERO);
    d.length_squared()
}

fn spheres_meet(a: &dynamics::Pose, ra: f64, b: &dynamics::Pose, rb: f64) -> bool {
    (a.translation - b.translation).norm_squared() <= (ra + rb) * (ra + rb)
}

/// The collision shapes of the links `selected` names; an error names the link and shape.
/// With `unread`, a shape that cannot be made (an unreadable mesh) is left out and its
/// error pushed there instead.
fn link_shapes(
    model: &Model,
    selected: impl Fn(&str) -> bool,
    mut unread: Option<&mut Vec<String>>,
) -> Result<Vec<LinkShape>, String> {
    let mut links = Vec::new();
    for (k, g) in model.collisions().iter().enumerate() {
        let frame = &model.frames()[g.frame];
        if !selected(&frame.name) {
            continue;
        }
        let geom = match link_shape(model, g).and_then(Geom::new) {
            Ok(geom) => geom,
            Err(m) => {
                let m = format!("link \"{}\" collision shape {k}: {m}", frame.name);
                match unread.as_deref_mut() {
                    Some(unread) => {
                        unread.push(m);
                        continue;
                    }
                    None => return Err(m),
                }
            }
        };
        links.push(LinkShape {
            link: frame.name.clone(),
            frame: g.frame,
            body: frame.body,
            local: frame.placement.compose(&g.origin),
            geom,
            world: dynamics::Pose::IDENTITY,
        });
    }
    Ok(links)
}

/// What to do about a link mesh that cannot be used, after the reason.
pub const MESH_FIX: &str = "convert it to one of those, give the link a primitive \
    <collision> (box, cylinder, sphere), or leave the link out of collision.links";

/// A URDF collision shape as a collision shape; meshes are read as their convex hull.
fn link_shape(model: &Model, g: &dynamics::Geometry) -> Result<ShapeDesc, String> {
    use dynamics::Shape as S;
    Ok(match &g.shape {
        S::Box { size } => ShapeDesc::Box([size.x, size.y, size.z]),
        S::Cylinder { radius, length } => ShapeDesc::Cylinder(*radius, *length),
        S::Capsule { radius, length } => ShapeDesc::Capsule(*radius, *length),
        S::Sphere { radius } => ShapeDesc::Sphere(*radius),
        S::Mesh { filename, scale } => {
            let path = model.resolve_mesh(filename)?;
            Geom::mesh_hull(&path, [scale.x, scale.y, scale.z]).map_err(|m| {
                format!(
                    "mesh {}: {m}; the formats read are {}: {MESH_FIX}",
                    path.display(),
                    crate::mesh_file::MESH_FORMATS
                )
            })?
        }
    })
}

/// An obstacle's shape; an error names the field (after `obstacles[i].`) and the problem.
fn obstacle_shape(sc: &Scenario, o: &ObstacleBodySpec) -> Result<ShapeDesc, (String, String)> {
    Ok(match o.shape {
        ShapeKind::Plane => ShapeDesc::Plane,
        ShapeKind::Box => ShapeDesc::Box(o.size.unwrap_or([0.0; 3])),
        ShapeKind::Sphere => ShapeDesc::Sphere(o.radius),
        ShapeKind::Capsule => ShapeDesc::Capsule(o.radius, o.length),
        ShapeKind::Cylinder => ShapeDesc::Cylinder(o.radius, o.length),
        ShapeKind::Mesh => {
            let path = match sc.base_dir() {
                Some(d) if !std::path::Path::new(&o.mesh).is_absolute() => d.join(&o.mesh),
                _ => std::path::PathBuf::from(&o.mesh),
            };
            Geom::mesh_hull(&path, o.scale.unwrap_or([1.0; 3])).map_err(|m| {
                (
                    "mesh".to_string(),
                    format!(
                        "{}: {m} (the formats read are {})",
                        path.display(),
                        crate::mesh_file::MESH_FORMATS
                    ),
                )
            })?
        }
    })
}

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
mod model;
pub mod motion;
mod placed;
mod press;
mod queries;
mod self_pairs;
pub mod shape;
#[cfg(test)]
mod tests;

use std::ops::Deref;
use std::sync::Arc;

use dynamics::Model;
use nalgebra::Vector3;

use crate::contact::ContactLaw;
use crate::scenario::{ObstacleBodySpec, Scenario, ScenarioError, ShapeKind};
use crate::scene::Scene;
pub(crate) use hand::HandLane;
pub use hand::HandWall;
use model::Placement;
pub use model::{
    CollisionModel, ContactPoint, FreeBody, FreeState, LinkShape, ObstacleBody, Other,
};
pub use motion::Motion;
use parry3d_f64::math::Pose as PPose;
pub use placed::{LaneOf, Placed};
pub(crate) use press::add_jt_force;
pub use press::patch_normal_force;
use press::{deepest_and_total, press, Touch};
pub use shape::{pair_points, Geom, PairPoint, ShapeDesc};

/// A collision model and one holder's data over it: the link shapes and obstacles
/// (shared, [`CollisionModel`], reached through `Deref`), where they are now, the contacts
/// of the last evaluation with room for every contact point preallocated.
#[derive(Clone, Debug)]
pub struct CollisionWorld {
    model: Arc<CollisionModel>,
    /// World pose now of each link shape's URDF-style frame (m). Kept in nalgebra's form:
    /// the broad phase needs only its translation, and parry's form (a quaternion) is made
    /// only for the few pairs that pass it.
    link_poses: Vec<dynamics::Pose>,
    /// Each obstacle's placement now.
    placed: Vec<Placement>,
    /// Each obstacle's free state (zero for a clamped one).
    free: Vec<FreeState>,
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

impl Deref for CollisionWorld {
    type Target = CollisionModel;
    fn deref(&self) -> &CollisionModel {
        &self.model
    }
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
            });
        }
        let mut world = Self::bare(CollisionModel {
            links,
            obstacles,
            self_pairs: Vec::new(),
            self_note: None,
            self_law: law,
        });
        if sc.collision.self_collision {
            let excluded = world.excluded_pairs(model, q0);
            let (mut pairs, links) = (Vec::new(), &world.links);
            for a in 0..links.len() {
                for b in a + 1..links.len() {
                    let (la, lb) = (&links[a].link, &links[b].link);
                    let out = la == lb
                        || excluded
                            .iter()
                            .any(|e| (&e.a == la && &e.b == lb) || (&e.a == lb && &e.b == la));
                    if !out {
                        pairs.push((a, b));
                    }
                }
            }
            let m = Arc::get_mut(&mut world.model).expect("no copy made yet");
            if pairs.is_empty() {
                m.self_note = Some(self_pairs::no_self_pairs_note(&excluded));
            }
            m.self_pairs = pairs;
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
        (Self::bare(Self::links_only(links)), unread)
    }

    /// No link shape and no obstacle: the world of a run without whole-arm contact, which
    /// holds only the hand sphere and its wall ([`CollisionWorld::with_hand`]).
    pub fn empty() -> Self {
        Self::bare(Self::links_only(Vec::new()))
    }

    /// Data for `model`, placed nowhere yet, with no room for contacts.
    fn bare(model: CollisionModel) -> Self {
        let (nl, no) = (model.links.len(), model.obstacles.len());
        CollisionWorld {
            link_poses: vec![dynamics::Pose::IDENTITY; nl],
            placed: vec![Placement::none(); no],
            free: vec![FreeState::default(); no],
            warm: vec![None; nl * no],
            contacts: Vec::new(),
            obstacle_force: vec![Vector3::zeros(); no],
            hand: None,
            hand_force: Vector3::zeros(),
            model: Arc::new(model),
        }
    }

    /// A model with `links` and nothing else, contact-free.
    fn links_only(links: Vec<LinkShape>) -> CollisionModel {
        CollisionModel {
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
        }
    }

    /// The model this world's data is of (shared with every copy of the world).
    pub fn model(&self) -> &Arc<CollisionModel> {
        &self.model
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

    /// Whether the hand sphere's wall is all this world evaluates (no link shape, no
    /// obstacle): its evaluation is then [`HandWall::evaluate`]'s alone.
    pub(crate) fn hand_only(&self) -> bool {
        self.model.links.is_empty()
            && self.model.obstacles.is_empty()
            && self.model.self_pairs.is_empty()
    }

    /// The hand and where its force goes, for an evaluation of the hand made outside
    /// ([`HandWall::evaluate_lanes`]) in a world that is [`CollisionWorld::hand_only`].
    pub(crate) fn hand_mut(&mut self) -> Option<&mut HandWall> {
        self.hand.as_mut()
    }

    /// Sets the wall's force on the hand of an evaluation made outside (N, world).
    pub(crate) fn set_hand_force(&mut self, force: Vector3<f64>) {
        self.hand_force = force;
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
        for (o, f) in self.model.obstacles.iter().zip(&mut self.free) {
            if o.free.is_some() {
                f.offset = Vector3::new(x[k], x[k + 1], x[k + 2]);
                f.velocity = Vector3::new(xd[k], xd[k + 1], xd[k + 2]);
                k += 3;
            }
        }
    }

    /// Obstacle `i`'s free state (zero for a clamped one).
    pub fn free_state(&self, i: usize) -> &FreeState {
        &self.free[i]
    }

    /// Each free obstacle's acceleration (m/s²) under the opposite of the last
    /// evaluation's contact force on the links, into `a` (three entries each, in order).
    pub fn free_accelerations(&self, a: &mut [f64]) {
        let mut k = 0;
        for (i, o) in self.obstacles.iter().enumerate() {
            if let Some(b) = &o.free {
                let acc = b.acceleration(&self.free[i], &(-self.obstacle_force[i]));
                a[k..k + 3].copy_from_slice(acc.as_slice());
                k += 3;
            }
        }
    }

    /// Poses the obstacles where `scene` has them at time `t` (s), a free obstacle's
    /// push added.
    pub fn place_obstacles(&mut self, scene: &Scene, t: f64) {
        for (i, o) in self.model.obstacles.iter().enumerate() {
            let (r, mut p, velocity) = scene.pose_at(i, t);
            let pl = &mut self.placed[i];
            pl.velocity = velocity;
            if o.free.is_some() {
                p += self.free[i].offset;
                pl.velocity += self.free[i].velocity;
            }
            // A still obstacle (most are) keeps its parry pose and box from the last stage.
            if pl.from.is_some_and(|(r0, p0)| r0 == r && p0 == p) {
                continue;
            }
            pl.from = Some((r, p));
            pl.pose = shape::parry_pose(&r, &p);
            if !o.geom.plane {
                pl.aabb = o.geom.full.compute_aabb(&o.geom.parry_pose(&pl.pose));
            }
        }
    }

    /// Obstacle `i`'s world pose now: rotation and position (m).
    pub fn obstacle_pose(&self, i: usize) -> (nalgebra::Matrix3<f64>, Vector3<f64>) {
        self.placed[i].rotation_position()
    }

    /// Takes the obstacles where `from` (a world of the same scenario) has them now:
    /// keyframes and live offsets as the plant's world placed them.
    pub fn copy_obstacle_poses(&mut self, from: &CollisionWorld) {
        self.placed.copy_from_slice(&from.placed);
    }

    /// Poses the link shapes at the body placements in `data` (after
    /// `dynamics::body_placements` or any algorithm that places the bodies).
    pub fn place_links<P: Placed + ?Sized>(&mut self, data: &P) {
        for (l, pose) in self.model.links.iter().zip(&mut self.link_poses) {
            *pose = match l.body {
                Some(b) => data.body_pose(b).compose(&l.local),
                None => l.local,
            };
        }
    }

    /// Contacts at the state whose bodies `data` holds placed (with `data.joint_motion`
    /// the world joint twists), joint velocities `v` (rad/s), obstacles where `scene` has
    /// them at time `t` (s): the hand sphere against the wall first, then every link
    /// shape against the obstacles and each other. Adds each point's `Jᵀ F` (N·m) into
    /// `tau` when given. Allocation-free.
    pub fn evaluate<P: Placed + ?Sized>(
        &mut self,
        model: &Model,
        data: &P,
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
        let Self {
            model: cm,
            link_poses,
            placed,
            warm,
            contacts,
            obstacle_force,
            ..
        } = self;
        contacts.clear();
        obstacle_force.fill(Vector3::zeros());
        let no = cm.obstacles.len();
        let mut pts = [PairPoint::default(); POINTS_PER_PAIR];
        for (li, l) in cm.links.iter().enumerate() {
            for (oi, o) in cm.obstacles.iter().enumerate() {
                let pl = &placed[oi];
                if !within(l, &link_poses[li], o, pl, 0.0) {
                    continue;
                }
                let n = shape::pair_points_warm(
                    &l.geom,
                    &parry_of(&link_poses[li]),
                    &o.geom,
                    &pl.pose,
                    0.0,
                    &mut pts,
                    &mut warm[li * no + oi],
                );
                let pair = Pair {
                    link: li,
                    bodies: (l.body, None),
                    other: Other::Obstacle(oi),
                    law: &o.law,
                    other_velocity: pl.velocity,
                };
                obstacle_force[oi] += apply(
                    contacts,
                    model,
                    data,
                    v,
                    &pair,
                    &pts[..n],
                    tau.as_deref_mut(),
                );
            }
        }
        for &(a, b) in &cm.self_pairs {
            let (la, lb) = (&cm.links[a], &cm.links[b]);
            let (pa, pb) = (&link_poses[a], &link_poses[b]);
            if !spheres_meet(pa, la.geom.bound, pb, lb.geom.bound) {
                continue;
            }
            let n = pair_points(
                &la.geom,
                &parry_of(pa),
                &lb.geom,
                &parry_of(pb),
                0.0,
                &mut pts,
            );
            let pair = Pair {
                link: a,
                bodies: (la.body, lb.body),
                other: Other::Link(b),
                law: &cm.self_law,
                other_velocity: Vector3::zeros(),
            };
            apply(
                contacts,
                model,
                data,
                v,
                &pair,
                &pts[..n],
                tau.as_deref_mut(),
            );
        }
    }
}

/// One pair of an evaluation: link shape `link` on body `bodies.0`, pressed by `other`
/// (on body `bodies.1` for self-collision; an obstacle moving at `other_velocity` m/s).
struct Pair<'a> {
    link: usize,
    bodies: (Option<usize>, Option<usize>),
    other: Other,
    law: &'a ContactLaw,
    other_velocity: Vector3<f64>,
}

/// Forces of one pair's points `pts` on its link shape (and their opposite on the other
/// body, for self-collision), each point's recorded in `contacts`; returns the pair's total
/// force on the link (N).
fn apply<P: Placed + ?Sized>(
    contacts: &mut Vec<ContactPoint>,
    model: &Model,
    data: &P,
    v: &[f64],
    pair: &Pair,
    pts: &[PairPoint],
    mut tau: Option<&mut [f64]>,
) -> Vector3<f64> {
    let (deepest, total) = deepest_and_total(pts);
    if total <= 0.0 {
        return Vector3::zeros();
    }
    let mut sum = Vector3::zeros();
    for p in pts.iter().filter(|p| p.depth > 0.0) {
        let touch = Touch {
            bodies: pair.bodies,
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
            pair.law,
            &pair.other_velocity,
            tau.as_deref_mut(),
        );
        sum += f;
        // Room for every pair's points was reserved at construction.
        if contacts.len() < contacts.capacity() {
            contacts.push(ContactPoint {
                link: pair.link,
                other: pair.other,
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

/// Parry's form of a shape frame's world pose.
fn parry_of(w: &dynamics::Pose) -> PPose {
    shape::parry_pose(&w.rotation, &w.translation)
}

/// Broad phase against an obstacle, with a gap of `reach` (m) allowed: the link's bounding
/// sphere (about its shape frame, placed at `lp`) grown by `reach` meets the obstacle's
/// bounding box, or for a plane, reaches below it. A sphere for the link: it follows a
/// turning shape with no support-map queries. A box for the obstacle: it is computed once
/// per stage, and a flat table's box is tight where its sphere is not.
fn within(
    l: &LinkShape,
    lp: &dynamics::Pose,
    o: &ObstacleBody,
    pl: &Placement,
    reach: f64,
) -> bool {
    let c = shape::to_p(&lp.translation);
    let r = l.geom.bound + reach;
    if o.geom.plane {
        return plane_height(c, pl) <= r;
    }
    box_distance_sq(c, pl) <= r * r
}

/// Height (m) of the point `c` above a plane obstacle placed at `pl`, along its normal.
fn plane_height(c: parry3d_f64::math::Vector, pl: &Placement) -> f64 {
    let n = pl.pose.rotation * parry3d_f64::math::Vector::Z;
    n.dot(c - pl.pose.translation)
}

/// Squared distance (m²) from the point `c` to an obstacle's world bounding box.
fn box_distance_sq(c: parry3d_f64::math::Vector, pl: &Placement) -> f64 {
    let (lo, hi) = (pl.aabb.mins, pl.aabb.maxs);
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

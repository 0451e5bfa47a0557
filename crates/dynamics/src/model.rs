//! The immutable robot description every algorithm reads, built once from a URDF.
//!
//! A `Model` keeps two views of the robot: the link/joint tree as described (so that tree
//! edits such as [`Model::remove_body`] stay exact), and a compiled view with one *body* per
//! moving joint. Links behind fixed joints become frames on the body they ride on, and their
//! masses are merged into that body, so fixed joints cost nothing at run time.

use std::collections::HashMap;
use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};

use crate::error::{clip, name_list, ErrorKind, ModelError};
use crate::spatial::{Inertia, Pose};

/// Index of a frame in [`Model::frames`].
pub type FrameId = usize;

/// Most moving joints a model may have. [`crate::Data`] holds two dof × dof matrices and
/// the Coriolis matrix costs O(dof³): at 1024 joints that is 16 MB and about a second, while
/// the 2 MB of URDF that describe 25 000 joints would otherwise ask for 10 GB.
pub const MAX_DOF: usize = 1024;

/// Marks "no parent" (the body hangs from the fixed base) in [`Model::parents`].
pub const NO_PARENT: usize = usize::MAX;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

impl JointKind {
    pub fn is_moving(self) -> bool {
        self != JointKind::Fixed
    }

    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }
}

/// A joint as described in the URDF, with its limits and dynamics tags.
#[derive(Clone, Debug, PartialEq)]
pub struct JointInfo {
    pub name: String,
    pub kind: JointKind,
    /// Position limits (rad or m); infinite when absent or for continuous joints.
    pub lower: f64,
    pub upper: f64,
    /// Velocity limit (rad/s or m/s) and effort limit (N·m or N); infinite when absent.
    pub velocity: f64,
    pub effort: f64,
    /// `<dynamics damping friction>`: viscous (N·m·s/rad) and Coulomb (N·m) friction.
    pub damping: f64,
    pub friction: f64,
    /// Unit axis in the joint (child link) frame.
    pub axis: Vector3<f64>,
    /// Joint frame in the parent link frame at zero position.
    pub origin: Pose,
    pub parent_link: String,
    pub child_link: String,
}

/// The inertial element of a link, in the link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    pub mass: f64,
    /// Inertial frame (centre of mass, principal or not) in the link frame.
    pub origin: Pose,
    /// Rotational inertia about the centre of mass, in the inertial frame (kg·m²).
    pub inertia: Matrix3<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Box {
        size: Vector3<f64>,
    },
    Cylinder {
        radius: f64,
        length: f64,
    },
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    /// A mesh file as the URDF names it (`package://`, relative or absolute); resolve it
    /// against [`Model::base_dir`]. The dynamics never read it.
    Mesh {
        filename: String,
        scale: Vector3<f64>,
    },
}

/// A visual or collision shape fixed to a link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    pub frame: FrameId,
    /// Shape frame in the link frame.
    pub origin: Pose,
    pub shape: Shape,
    /// Material colour, RGBA in [0, 1], when the URDF gives one (inline or by name).
    pub rgba: Option<[f64; 4]>,
}

/// A link as described, before compilation.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkInfo {
    pub name: String,
    pub inertial: Option<Inertial>,
    pub visuals: Vec<(Pose, Shape, Option<[f64; 4]>)>,
    pub collisions: Vec<(Pose, Shape)>,
}

/// A named frame: every link is one.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub name: String,
    /// The moving body the frame rides on, `None` for the fixed base.
    pub body: Option<usize>,
    /// Frame in the body frame (or in the world frame when `body` is `None`).
    pub placement: Pose,
}

#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    /// Where the model came from (a path or `builtin:NAME`), for messages.
    pub source_name: String,
    /// Folder of the URDF file, to resolve relative and `package://` mesh names.
    pub base_dir: Option<PathBuf>,
    /// Folders `package://` mesh names are looked up in first (see [`Model::resolve_mesh`]):
    /// `--package-dir`, then a scenario's `robot.package_dirs`.
    pub package_dirs: Vec<PathBuf>,
    /// Load-time warnings (physically odd but harmless input, ignored tags).
    pub warnings: Vec<String>,

    // The tree as described. `links[0]` is the root.
    links: Vec<LinkInfo>,
    joints: Vec<JointInfo>,

    // Compiled view, one entry per moving body (= per degree of freedom), in depth-first
    // order so that `parents[i] < i`.
    gravity: Vector3<f64>,
    pub(crate) parents: Vec<usize>,
    /// Joint frame at zero position in the parent body's frame (world for root bodies).
    pub(crate) placements: Vec<Pose>,
    /// Unit joint axis in the body frame.
    pub(crate) axes: Vec<Vector3<f64>>,
    pub(crate) revolute: Vec<bool>,
    /// Body inertia (own link plus merged fixed links) in the body frame.
    pub(crate) inertias: Vec<Inertia>,
    /// The same, four bodies to a lane vector as [`crate::kinematics`]'s world inertias
    /// take them (group g: bodies from min(4g, n − 4); none below four bodies).
    pub(crate) inertia_groups: Vec<Inertia<crate::F64x4>>,
    /// `placements` on padded columns, as one state's placements take them
    /// ([`crate::padded`]).
    pub(crate) padded_placements: Vec<crate::padded::PaddedPose>,
    /// Index into `joints` of each body's joint.
    body_joints: Vec<usize>,
    frames: Vec<Frame>,
    visuals: Vec<Geometry>,
    collisions: Vec<Geometry>,
}

impl Model {
    /// Builds a model from a described tree; checks names and the tree shape.
    pub(crate) fn from_tree(
        name: String,
        source_name: String,
        base_dir: Option<PathBuf>,
        links: Vec<LinkInfo>,
        joints: Vec<JointInfo>,
        warnings: Vec<String>,
    ) -> Result<Model, ModelError> {
        let mut model = Model {
            name,
            source_name,
            base_dir,
            package_dirs: Vec::new(),
            warnings,
            links,
            joints,
            gravity: Vector3::new(0.0, 0.0, -9.80665),
            parents: Vec::new(),
            placements: Vec::new(),
            axes: Vec::new(),
            revolute: Vec::new(),
            inertias: Vec::new(),
            inertia_groups: Vec::new(),
            padded_placements: Vec::new(),
            body_joints: Vec::new(),
            frames: Vec::new(),
            visuals: Vec::new(),
            collisions: Vec::new(),
        };
        model.compile()?;
        Ok(model)
    }

    /// The file a URDF mesh name refers to: [`crate::mesh_path`]'s order, through
    /// [`Model::package_dirs`], `ROS_PACKAGE_PATH`, then upward from [`Model::base_dir`].
    /// The error is one line listing where it looked.
    pub fn resolve_mesh(&self, filename: &str) -> Result<PathBuf, String> {
        crate::mesh_path::resolve_mesh_path(
            filename,
            self.base_dir.as_deref(),
            &crate::mesh_path::PackageSearch::from_env(&self.package_dirs),
        )
    }

    fn err(&self, kind: ErrorKind, element: String, message: String) -> ModelError {
        ModelError::new(kind, self.source_name.clone(), element, message)
    }

    /// Orders the described tree (root first, depth-first, children in file order) and
    /// rebuilds the compiled view.
    fn compile(&mut self) -> Result<(), ModelError> {
        let dof = self.joints.iter().filter(|j| j.kind.is_moving()).count();
        if dof > MAX_DOF {
            return Err(self.err(
                ErrorKind::TooLarge,
                "robot".into(),
                format!("has {dof} moving joints; safetrack handles up to {MAX_DOF}"),
            ));
        }
        // Names must be unique: a frame lookup by name would otherwise be ambiguous. Hash
        // maps keep loading linear in the size of the tree (files of 10^5 links exist only
        // as attacks, but must not take minutes).
        let mut by_name: HashMap<&str, usize> = HashMap::with_capacity(self.links.len());
        for (i, l) in self.links.iter().enumerate() {
            if by_name.insert(l.name.as_str(), i).is_some() {
                return Err(self.err(
                    ErrorKind::Duplicate,
                    format!("link \"{}\"", clip(&l.name)),
                    "two links have this name".into(),
                ));
            }
        }
        let link_index = |name: &str| by_name.get(name).copied();
        let mut joint_names: HashMap<&str, ()> = HashMap::with_capacity(self.joints.len());
        for j in &self.joints {
            if joint_names.insert(j.name.as_str(), ()).is_some() {
                return Err(self.err(
                    ErrorKind::Duplicate,
                    format!("joint \"{}\"", clip(&j.name)),
                    "two joints have this name".into(),
                ));
            }
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; self.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); self.links.len()];
        for (ji, j) in self.joints.iter().enumerate() {
            let element = format!("joint \"{}\"", clip(&j.name));
            let p = link_index(&j.parent_link).ok_or_else(|| {
                self.err(
                    ErrorKind::MissingLink,
                    element.clone(),
                    format!("parent link \"{}\" does not exist", clip(&j.parent_link)),
                )
            })?;
            let c = link_index(&j.child_link).ok_or_else(|| {
                self.err(
                    ErrorKind::MissingLink,
                    element.clone(),
                    format!("child link \"{}\" does not exist", clip(&j.child_link)),
                )
            })?;
            if let Some(other) = parent_joint[c] {
                return Err(self.err(
                    ErrorKind::Cycle,
                    element,
                    format!(
                        "link \"{}\" is already the child of joint \"{}\"; a link has one parent",
                        clip(&j.child_link),
                        clip(&self.joints[other].name)
                    ),
                ));
            }
            parent_joint[c] = Some(ji);
            children[p].push(ji);
        }
        let roots: Vec<usize> = (0..self.links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        match roots.len() {
            0 if self.links.is_empty() => {
                return Err(self.err(ErrorKind::NoRobot, "robot".into(), "has no links".into()))
            }
            0 => {
                return Err(self.err(
                    ErrorKind::Cycle,
                    "robot".into(),
                    "the joints form a cycle: no link is free of a parent joint".into(),
                ))
            }
            1 => {}
            _ => {
                let names = name_list(roots.iter().map(|&l| self.links[l].name.as_str()));
                return Err(self.err(
                    ErrorKind::TwoRoots,
                    "robot".into(),
                    format!("more than one root link ({names}); connect them with joints"),
                ));
            }
        }

        // Depth-first walk from the root. Links never reached hang in a cycle.
        self.parents.clear();
        self.placements.clear();
        self.axes.clear();
        self.revolute.clear();
        self.inertias.clear();
        self.body_joints.clear();
        self.frames.clear();
        let mut frame_of_link = vec![usize::MAX; self.links.len()];
        // Stack of (link, the moving joint that leads to it if any, the body its parent rides
        // on, the link frame in that body's frame). Bodies are numbered when visited, so
        // the numbering is depth-first pre-order and parents come first.
        let mut stack = vec![(roots[0], None::<usize>, None::<usize>, Pose::IDENTITY)];
        while let Some((link, via, parent_body, pose)) = stack.pop() {
            let (body, in_body) = match via {
                Some(ji) => {
                    let j = &self.joints[ji];
                    let b = self.parents.len();
                    self.parents.push(parent_body.unwrap_or(NO_PARENT));
                    self.placements.push(pose);
                    self.axes.push(j.axis);
                    self.revolute.push(j.kind != JointKind::Prismatic);
                    self.inertias.push(Inertia::ZERO);
                    self.body_joints.push(ji);
                    (Some(b), Pose::IDENTITY)
                }
                None => (parent_body, pose),
            };
            frame_of_link[link] = self.frames.len();
            self.frames.push(Frame {
                name: self.links[link].name.clone(),
                body,
                placement: in_body,
            });
            // Masses on the fixed base never move and do not enter the dynamics.
            if let (Some(b), Some(inertial)) = (body, &self.links[link].inertial) {
                let local = Inertia::from_com(
                    inertial.mass,
                    inertial.origin.translation,
                    inertial.origin.rotation
                        * inertial.inertia
                        * inertial.origin.rotation.transpose(),
                );
                self.inertias[b] += local.transform(&in_body);
            }
            // Children pushed in reverse so that they pop in file order.
            for &ji in children[link].iter().rev() {
                let j = &self.joints[ji];
                let child = link_index(&j.child_link).expect("checked above");
                let to_child = in_body.compose(&j.origin);
                let via = j.kind.is_moving().then_some(ji);
                stack.push((child, via, body, to_child));
            }
        }
        if frame_of_link.contains(&usize::MAX) {
            let lost = name_list(
                (0..self.links.len())
                    .filter(|&l| frame_of_link[l] == usize::MAX)
                    .map(|l| self.links[l].name.as_str()),
            );
            return Err(self.err(
                ErrorKind::Cycle,
                "robot".into(),
                format!("links {lost} form a cycle"),
            ));
        }

        self.inertia_groups = crate::kinematics::inertia_groups(&self.inertias);
        self.padded_placements = self
            .placements
            .iter()
            .map(crate::padded::pad_pose)
            .collect();
        self.visuals.clear();
        self.collisions.clear();
        for (li, link) in self.links.iter().enumerate() {
            let frame = frame_of_link[li];
            for (origin, shape, rgba) in &link.visuals {
                self.visuals.push(Geometry {
                    frame,
                    origin: *origin,
                    shape: shape.clone(),
                    rgba: *rgba,
                });
            }
            for (origin, shape) in &link.collisions {
                self.collisions.push(Geometry {
                    frame,
                    origin: *origin,
                    shape: shape.clone(),
                    rgba: None,
                });
            }
        }
        Ok(())
    }

    pub fn dof(&self) -> usize {
        self.parents.len()
    }

    /// Whether `other` has the same dynamics to the bit: tree, joint placements and axes,
    /// body inertias and gravity (names, frames and shapes aside). States of such models
    /// can share one batched kernel call ([`crate::batch`]).
    pub fn same_dynamics(&self, other: &Model) -> bool {
        self.gravity == other.gravity
            && self.parents == other.parents
            && self.placements == other.placements
            && self.axes == other.axes
            && self.revolute == other.revolute
            && self.inertias == other.inertias
    }

    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    pub fn set_gravity(&mut self, gravity: Vector3<f64>) {
        self.gravity = gravity;
    }

    /// The moving joints, in joint (= body) order.
    pub fn joints(&self) -> impl ExactSizeIterator<Item = &JointInfo> + '_ {
        self.body_joints.iter().map(|&j| &self.joints[j])
    }

    pub fn joint(&self, i: usize) -> &JointInfo {
        &self.joints[self.body_joints[i]]
    }

    pub fn joint_names(&self) -> Vec<&str> {
        self.joints().map(|j| j.name.as_str()).collect()
    }

    /// All joints as described, fixed ones included.
    pub fn all_joints(&self) -> &[JointInfo] {
        &self.joints
    }

    pub fn links(&self) -> &[LinkInfo] {
        &self.links
    }

    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name)
    }

    pub fn frame_body(&self, frame: FrameId) -> Option<usize> {
        self.frames[frame].body
    }

    pub fn visuals(&self) -> &[Geometry] {
        &self.visuals
    }

    pub fn collisions(&self) -> &[Geometry] {
        &self.collisions
    }

    /// Parent body of body `i`, `None` when it hangs from the base.
    pub fn parent(&self, i: usize) -> Option<usize> {
        (self.parents[i] != NO_PARENT).then_some(self.parents[i])
    }

    /// Inertia of body `i` (its link plus links merged through fixed joints), body frame.
    pub fn body_inertia(&self, i: usize) -> Inertia {
        self.inertias[i]
    }

    /// Total mass of the moving bodies (kg).
    pub fn moving_mass(&self) -> f64 {
        self.inertias.iter().map(|i| i.mass).sum()
    }

    /// Removes link `name` and everything below it, like MATLAB's `removeBody`.
    pub fn remove_body(&mut self, name: &str) -> Result<(), ModelError> {
        let Some(start) = self.links.iter().position(|l| l.name == name) else {
            let near = crate::nearest_names(name, self.links.iter().map(|l| l.name.as_str()));
            let hint = if near.is_empty() {
                String::new()
            } else {
                format!("; did you mean {}?", near.join(", "))
            };
            return Err(self.err(
                ErrorKind::UnknownBody,
                format!("remove_body(\"{}\")", clip(name)),
                format!("the robot has no link of this name{hint}"),
            ));
        };
        if start == self.root_link() {
            return Err(self.err(
                ErrorKind::UnknownBody,
                format!("remove_body(\"{}\")", clip(name)),
                "this is the root link; removing it would leave no robot".into(),
            ));
        }
        // The subtree, walked through a parent -> children map (linear in the tree size;
        // the tree is valid, compile() checked it, so the walk ends).
        let mut children: HashMap<&str, Vec<&str>> = HashMap::new();
        for j in &self.joints {
            children
                .entry(j.parent_link.as_str())
                .or_default()
                .push(j.child_link.as_str());
        }
        let mut gone: std::collections::HashSet<String> = std::collections::HashSet::new();
        let mut todo = vec![self.links[start].name.as_str()];
        while let Some(link) = todo.pop() {
            if gone.insert(link.to_string()) {
                todo.extend(children.get(link).into_iter().flatten());
            }
        }
        self.links.retain(|l| !gone.contains(&l.name));
        self.joints.retain(|j| !gone.contains(&j.child_link));
        self.compile()
    }

    fn root_link(&self) -> usize {
        self.links
            .iter()
            .position(|l| !self.joints.iter().any(|j| j.child_link == l.name))
            .unwrap_or(0)
    }

    /// Fixes a rigid payload to link `link` as a new link `name` (a frame too): mass (kg),
    /// centre of mass `com` in the link frame (m), rotational inertia about the centre of
    /// mass in the link frame (kg·m²; zero for a point mass). Like any fixed link it is
    /// merged into the body it rides on, and it stays through later tree edits.
    pub fn add_payload(
        &mut self,
        link: &str,
        name: &str,
        mass: f64,
        com: Vector3<f64>,
        inertia: Matrix3<f64>,
    ) -> Result<FrameId, ModelError> {
        let element = format!("payload \"{}\"", clip(name));
        if !self.links.iter().any(|l| l.name == link) {
            let near = crate::nearest_names(link, self.links.iter().map(|l| l.name.as_str()));
            return Err(self.err(
                ErrorKind::UnknownBody,
                element,
                format!(
                    "the robot has no link \"{}\" to carry it (nearest: {})",
                    clip(link),
                    near.join(", ")
                ),
            ));
        }
        if self.links.iter().any(|l| l.name == name) {
            return Err(self.err(
                ErrorKind::Duplicate,
                element,
                "a link of this name exists already".into(),
            ));
        }
        let finite = com.iter().chain(inertia.iter()).all(|v| v.is_finite());
        if !mass.is_finite() || mass < 0.0 || !finite {
            return Err(self.err(
                ErrorKind::BadInertial,
                element,
                format!("mass {mass} kg, centre of mass and inertia must be finite, mass >= 0"),
            ));
        }
        self.links.push(LinkInfo {
            name: name.to_string(),
            inertial: Some(Inertial {
                mass,
                origin: Pose::new(Matrix3::identity(), com),
                inertia,
            }),
            visuals: Vec::new(),
            collisions: Vec::new(),
        });
        self.joints.push(JointInfo {
            name: format!("{name}_fixed"),
            kind: JointKind::Fixed,
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
            damping: 0.0,
            friction: 0.0,
            axis: Vector3::z(),
            origin: Pose::IDENTITY,
            parent_link: link.to_string(),
            child_link: name.to_string(),
        });
        self.compile()?;
        Ok(self.frame_id(name).expect("just added"))
    }

    /// Checks a user-supplied joint-space vector: length `dof` and finite entries.
    pub fn check_vector(&self, what: &str, values: &[f64]) -> Result<(), ModelError> {
        if values.len() != self.dof() {
            return Err(self.err(
                ErrorKind::BadVector,
                what.to_string(),
                format!(
                    "has {} entries, the robot has {} joints ({})",
                    values.len(),
                    self.dof(),
                    name_list(self.joints().map(|j| j.name.as_str()))
                ),
            ));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(self.err(
                ErrorKind::BadVector,
                what.to_string(),
                format!(
                    "entry {i} (joint \"{}\") is {}, not a finite number",
                    clip(&self.joint(i).name),
                    values[i]
                ),
            ));
        }
        Ok(())
    }
}

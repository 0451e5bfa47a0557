//! URDF import on top of `urdf-rs`: turns the parsed description into a [`Model`], checking
//! everything the dynamics rely on and naming the element at fault when something is wrong.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::error::{ErrorKind, ModelError};
use crate::model::{Inertial, JointInfo, JointKind, LinkInfo, Model, Shape};
use crate::spatial::Pose;

/// The project's own Sawyer description (primitive shapes), embedded in the binary.
const BUILTIN_SAWYER: &str = include_str!("../../../models/sawyer.urdf");

impl Model {
    /// Loads `builtin:sawyer` or a URDF file path.
    pub fn load(spec: &str) -> Result<Model, ModelError> {
        match spec.strip_prefix("builtin:") {
            Some("sawyer") => Model::from_urdf_str(BUILTIN_SAWYER, "builtin:sawyer", None),
            Some(other) => Err(ModelError::new(
                ErrorKind::Io,
                spec,
                "robot",
                format!("no built-in robot \"{other}\"; the built-in robots are: sawyer"),
            )),
            None => Model::from_urdf_file(spec),
        }
    }

    /// MATLAB-style name for [`Model::load`].
    pub fn import_urdf(spec: &str) -> Result<Model, ModelError> {
        Model::load(spec)
    }

    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            ModelError::new(
                ErrorKind::Io,
                &source,
                "file",
                format!("cannot read it: {e}"),
            )
        })?;
        let base_dir = path.parent().map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".").to_path_buf()
            } else {
                p.to_path_buf()
            }
        });
        Model::from_urdf_str(&text, &source, base_dir)
    }

    /// Parses URDF text; `source_name` names it in messages.
    pub fn from_urdf_str(
        text: &str,
        source_name: &str,
        base_dir: Option<std::path::PathBuf>,
    ) -> Result<Model, ModelError> {
        let err = |kind, element: &str, message: String| {
            ModelError::new(kind, source_name, element, message)
        };
        let trimmed = text.trim_start_matches('\u{feff}').trim_start();
        if !trimmed.starts_with('<') {
            return Err(err(
                ErrorKind::Xml,
                "file",
                "is not XML (a URDF starts with '<?xml' or '<robot')".into(),
            ));
        }
        if !has_robot_element(trimmed) {
            return Err(err(
                ErrorKind::NoRobot,
                "file",
                "has no <robot> element; a URDF describes one robot in <robot name=\"...\">".into(),
            ));
        }
        let robot = urdf_rs::read_from_string(text).map_err(|e| {
            let msg = e.to_string();
            if let Some(kind) = unknown_joint_type(&msg) {
                err(
                    ErrorKind::UnsupportedJoint,
                    "joint",
                    format!(
                        "unknown joint type \"{kind}\" (known: revolute, continuous, prismatic, fixed)"
                    ),
                )
            } else {
                err(
                    ErrorKind::Xml,
                    "file",
                    format!("is not a valid URDF: {}", msg.lines().next().unwrap_or("")),
                )
            }
        })?;

        let mut warnings = Vec::new();
        let materials: HashMap<&str, [f64; 4]> = robot
            .materials
            .iter()
            .filter_map(|m| m.color.as_ref().map(|c| (m.name.as_str(), c.rgba.0)))
            .collect();

        // Physically impossible inertias, reported together in one warning.
        let mut odd_inertia = Vec::new();
        let mut links = Vec::with_capacity(robot.links.len());
        for l in &robot.links {
            let element = format!("link \"{}\"", l.name);
            let inertial = convert_inertial(&l.inertial, &element, source_name, &mut odd_inertia)?;
            let visuals = l
                .visual
                .iter()
                .map(|v| {
                    let rgba = v.material.as_ref().and_then(|m| {
                        m.color
                            .as_ref()
                            .map(|c| c.rgba.0)
                            .or_else(|| materials.get(m.name.as_str()).copied())
                    });
                    (pose(&v.origin), shape(&v.geometry), rgba)
                })
                .collect();
            let collisions = l
                .collision
                .iter()
                .map(|c| (pose(&c.origin), shape(&c.geometry)))
                .collect();
            links.push(LinkInfo {
                name: l.name.clone(),
                inertial,
                visuals,
                collisions,
            });
        }

        match odd_inertia.len() {
            0 => {}
            1 => warnings.push(format!("{source_name}: {}; loaded as given", odd_inertia[0])),
            n => warnings.push(format!(
                "{source_name}: {n} links have an inertia no rigid body can have ({}; first: {}); loaded as given (harmless when tiny, like helper links of 1e-8 kg)",
                odd_inertia.iter().map(|o| o.split(':').next().unwrap_or("")).collect::<Vec<_>>().join(", "),
                odd_inertia[0].split_once(": ").map_or("", |(_, d)| d)
            )),
        }

        let mut joints = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let element = format!("joint \"{}\"", j.name);
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                ref other => {
                    return Err(err(
                        ErrorKind::UnsupportedJoint,
                        &element,
                        format!(
                            "joint type {} is unsupported (safetrack handles revolute, continuous, prismatic and fixed joints of fixed-base robots)",
                            format!("{other:?}").to_lowercase()
                        ),
                    ))
                }
            };
            let raw_axis = Vector3::from(j.axis.xyz.0);
            if !raw_axis.iter().all(|v| v.is_finite()) {
                return Err(err(
                    ErrorKind::ZeroAxis,
                    &element,
                    "axis is not finite".into(),
                ));
            }
            let axis = if kind.is_moving() {
                let n = raw_axis.norm();
                if n < 1e-12 {
                    return Err(err(
                        ErrorKind::ZeroAxis,
                        &element,
                        "axis is the zero vector; a moving joint needs a direction".into(),
                    ));
                }
                raw_axis / n
            } else {
                raw_axis
            };
            if j.mimic.is_some() {
                warnings.push(format!(
                    "{source_name}: {element}: <mimic> is ignored; the joint stays independent"
                ));
            }
            let origin = pose(&j.origin);
            if !origin
                .translation
                .iter()
                .chain(origin.rotation.iter())
                .all(|v| v.is_finite())
            {
                return Err(err(
                    ErrorKind::BadInertial,
                    &element,
                    "origin is not finite".into(),
                ));
            }
            let continuous = kind == JointKind::Continuous;
            let (lower, upper) =
                if continuous || j.limit.lower >= j.limit.upper && j.limit.lower == 0.0 {
                    // URDF writes absent limits as 0 0 for revolute joints of old files; treat an
                    // empty range as "no position limit" rather than locking the joint.
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else {
                    (j.limit.lower, j.limit.upper)
                };
            let positive_or_inf = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
            joints.push(JointInfo {
                name: j.name.clone(),
                kind,
                lower,
                upper,
                velocity: positive_or_inf(j.limit.velocity),
                effort: positive_or_inf(j.limit.effort),
                damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
                friction: j.dynamics.as_ref().map_or(0.0, |d| d.friction),
                axis,
                origin,
                parent_link: j.parent.link.clone(),
                child_link: j.child.link.clone(),
            });
        }

        Model::from_tree(
            robot.name,
            source_name.to_string(),
            base_dir,
            links,
            joints,
            warnings,
        )
    }
}

fn has_robot_element(text: &str) -> bool {
    // Skip comments so that "<!-- <robot> -->" does not count.
    let mut rest = text;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        if let Some(after) = rest.strip_prefix("<!--") {
            match after.find("-->") {
                Some(e) => rest = &after[e + 3..],
                None => return false,
            }
            continue;
        }
        if let Some(after) = rest.strip_prefix("<robot") {
            let next = after.chars().next();
            return matches!(next, Some(c) if c.is_whitespace() || c == '>' || c == '/');
        }
        rest = &rest[1..];
    }
    false
}

fn unknown_joint_type(msg: &str) -> Option<String> {
    // serde reports e.g. "unknown variant `ball`, expected one of `revolute`, ...".
    let i = msg.find("unknown variant `")?;
    if !msg.contains("revolute") {
        return None;
    }
    let rest = &msg[i + 17..];
    Some(rest[..rest.find('`')?].to_string())
}

fn pose(p: &urdf_rs::Pose) -> Pose {
    Pose::from_xyz_rpy(p.xyz.0, p.rpy.0)
}

fn shape(g: &urdf_rs::Geometry) -> Shape {
    match g {
        urdf_rs::Geometry::Box { size } => Shape::Box {
            size: Vector3::from(size.0),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => Shape::Mesh {
            filename: filename.clone(),
            scale: scale.map_or(Vector3::new(1.0, 1.0, 1.0), |s| Vector3::from(s.0)),
        },
    }
}

/// Checks an inertial element. Negative or non-finite numbers are errors; a tensor that no
/// real body can have (not positive semi-definite, or principal moments that break the
/// triangle inequality) loads with a warning: such helper links (the Sawyer's 1e-8 ones)
/// are common and harmless when tiny.
fn convert_inertial(
    inertial: &urdf_rs::Inertial,
    element: &str,
    source: &str,
    odd: &mut Vec<String>,
) -> Result<Option<Inertial>, ModelError> {
    let bad = |message: String| ModelError::new(ErrorKind::BadInertial, source, element, message);
    let m = inertial.mass.value;
    let i = &inertial.inertia;
    if !m.is_finite() || m < 0.0 {
        return Err(bad(format!(
            "mass is {m}; it must be a finite number >= 0 kg"
        )));
    }
    let entries = [
        ("ixx", i.ixx),
        ("ixy", i.ixy),
        ("ixz", i.ixz),
        ("iyy", i.iyy),
        ("iyz", i.iyz),
        ("izz", i.izz),
    ];
    for (name, v) in entries {
        if !v.is_finite() {
            return Err(bad(format!("inertia {name} is {v}; it must be finite")));
        }
    }
    for (name, v) in [("ixx", i.ixx), ("iyy", i.iyy), ("izz", i.izz)] {
        if v < 0.0 {
            return Err(bad(format!(
                "inertia {name} is {v}; a moment of inertia cannot be negative"
            )));
        }
    }
    let o = pose(&inertial.origin);
    if !o
        .translation
        .iter()
        .chain(o.rotation.iter())
        .all(|v| v.is_finite())
    {
        return Err(bad("inertial origin is not finite".into()));
    }
    if m == 0.0 && entries.iter().all(|(_, v)| *v == 0.0) {
        return Ok(None);
    }
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let eig = SymmetricEigen::new(tensor).eigenvalues;
    let scale = eig
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let tol = 1e-9 * scale;
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    if eig.iter().any(|&e| e < -tol) {
        odd.push(format!(
            "{element}: inertia not positive semi-definite (eigenvalues {a:.1e}, {b:.1e}, {c:.1e})"
        ));
    } else if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        odd.push(format!(
            "{element}: principal moments {a:.1e}, {b:.1e}, {c:.1e} break the triangle inequality"
        ));
    }
    Ok(Some(Inertial {
        mass: m,
        origin: o,
        inertia: tensor,
    }))
}

//! URDF import on top of `urdf-rs`: turns the parsed description into a [`Model`], checking
//! everything the dynamics rely on and naming the element at fault when something is wrong.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::error::{clip, clip_quotes, name_list, ErrorKind, ModelError};
use crate::model::{Inertial, JointInfo, JointKind, LinkInfo, Model, Shape};
use crate::regular_file::FileError;
use crate::spatial::Pose;
use crate::urdf_scan;

/// Largest URDF accepted, in bytes (64 MiB; the Sawyer is 19 KB).
pub const MAX_URDF_BYTES: u64 = urdf_scan::MAX_BYTES;

/// The project's own Sawyer description (primitive shapes), embedded in the binary.
const BUILTIN_SAWYER: &str = include_str!("../../../models/sawyer.urdf");

/// The URDF text of `builtin:NAME` (`"sawyer"`), for tools that load the same robot
/// elsewhere (the Python bindings' tests hand it to Pinocchio).
pub fn builtin_urdf(name: &str) -> Option<&'static str> {
    match name {
        "sawyer" => Some(BUILTIN_SAWYER),
        _ => None,
    }
}

impl Model {
    /// Loads `builtin:sawyer` or a URDF file path.
    pub fn load(spec: &str) -> Result<Model, ModelError> {
        match spec.strip_prefix("builtin:") {
            Some("sawyer") => Model::from_urdf_str(BUILTIN_SAWYER, "builtin:sawyer", None),
            Some(other) => Err(ModelError::new(
                ErrorKind::NoBuiltin,
                clip(spec),
                "robot",
                format!(
                    "no built-in robot \"{}\"; the built-in robots are: sawyer",
                    clip(other)
                ),
            )),
            None => Model::from_urdf_file(spec),
        }
    }

    /// MATLAB-style name for [`Model::load`].
    pub fn import_urdf(spec: &str) -> Result<Model, ModelError> {
        Model::load(spec)
    }

    /// Reads a URDF file. Only regular files are opened (the type is checked before
    /// opening, so a FIFO or `/dev/zero` neither blocks nor streams forever), and at most
    /// [`MAX_URDF_BYTES`] of them.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, ModelError> {
        let path = path.as_ref();
        // Paths are shown whole (the OS caps them at 4 KB): a cut one would not say which.
        let source = path.display().to_string();
        let bytes = crate::regular_file::read_regular_file(path, MAX_URDF_BYTES, "URDF file")
            .map_err(|e| match e {
                FileError::Io(e) => ModelError::io(&source, "cannot read it", e),
                FileError::NotRegular(_) => ModelError::new(
                    ErrorKind::NotAFile,
                    &source,
                    "file",
                    format!("{e}; give the path of a .urdf file"),
                ),
                FileError::TooLarge { len, .. } => too_large(&source, len),
            })?;
        let base_dir = path.parent().map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".").to_path_buf()
            } else {
                p.to_path_buf()
            }
        });
        Model::from_urdf_bytes(bytes, &source, base_dir)
    }

    /// Parses URDF bytes (UTF-8 text); `source_name` names them in messages. The checks and
    /// caps are those of [`Model::from_urdf_str`].
    pub fn from_urdf_bytes(
        bytes: Vec<u8>,
        source_name: &str,
        base_dir: Option<std::path::PathBuf>,
    ) -> Result<Model, ModelError> {
        if bytes.len() as u64 > MAX_URDF_BYTES {
            return Err(too_large(source_name, bytes.len() as u64));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let line = 1 + e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count();
            ModelError::new(
                ErrorKind::Xml,
                source_name,
                "file",
                format!("is not UTF-8 text (invalid byte at offset {at}, line {line})"),
            )
        })?;
        Model::from_urdf_str(&text, source_name, base_dir)
    }

    /// Parses URDF text; `source_name` names it in messages. Refuses text over
    /// [`MAX_URDF_BYTES`], nested deeper than 256 elements or with more than 100 000
    /// elements (see `urdf_scan` for why), before urdf-rs reads it.
    pub fn from_urdf_str(
        text: &str,
        source_name: &str,
        base_dir: Option<std::path::PathBuf>,
    ) -> Result<Model, ModelError> {
        let err = |kind, element: &str, message: String| {
            ModelError::new(kind, source_name, element, message)
        };
        if text.len() as u64 > MAX_URDF_BYTES {
            return Err(too_large(source_name, text.len() as u64));
        }
        let trimmed = text.trim_start_matches('\u{feff}').trim_start();
        if !trimmed.starts_with('<') {
            return Err(err(
                ErrorKind::Xml,
                "file",
                "is not XML (a URDF starts with '<?xml' or '<robot')".into(),
            ));
        }
        urdf_scan::scan(trimmed, source_name)?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| {
            let msg = e.to_string();
            if let Some(kind) = unknown_joint_type(&msg) {
                err(
                    ErrorKind::UnsupportedJoint,
                    "joint",
                    format!(
                        "unknown joint type \"{}\" (known: revolute, continuous, prismatic, fixed)",
                        clip(&kind)
                    ),
                )
            } else {
                err(
                    ErrorKind::Xml,
                    "file",
                    format!("is not a valid URDF: {}", clip_quotes(&msg)),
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
            let element = format!("link \"{}\"", clip(&l.name));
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
                name_list(odd_inertia.iter().map(|o| o.split(':').next().unwrap_or(""))),
                odd_inertia[0].split_once(": ").map_or("", |(_, d)| d)
            )),
        }

        let mut joints = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let element = format!("joint \"{}\"", clip(&j.name));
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
            let limits = convert_limits(j, kind, &element, source_name)?;
            joints.push(JointInfo {
                name: j.name.clone(),
                kind,
                lower: limits[0],
                upper: limits[1],
                velocity: limits[2],
                effort: limits[3],
                damping: limits[4],
                friction: limits[5],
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

/// `[lower, upper, velocity, effort, damping, friction]` of a joint. The scan before
/// urdf-rs refused non-finite numbers written in the file; infinities here are URDF 1.2's
/// "no limit" for an omitted attribute.
fn convert_limits(
    j: &urdf_rs::Joint,
    kind: JointKind,
    element: &str,
    source: &str,
) -> Result<[f64; 6], ModelError> {
    let bad = |message: String| ModelError::new(ErrorKind::BadLimit, source, element, message);
    let l = &j.limit;
    // NaN cannot come from the file (the scan refuses it), but the checks below must not
    // let one through whatever its origin: every comparison is written to fail on NaN.
    let (lower, upper) = if kind == JointKind::Continuous || (l.lower == 0.0 && l.upper == 0.0) {
        // Continuous joints have no position limit, and old files write an absent limit
        // as lower = upper = 0: treat that as "no limit" rather than locking the joint.
        (f64::NEG_INFINITY, f64::INFINITY)
    } else if l.lower <= l.upper {
        (l.lower, l.upper)
    } else {
        return Err(bad(format!(
            "<limit> lower {} is above upper {}; the range must be lower <= upper",
            l.lower, l.upper
        )));
    };
    // A joint without <limit> reads as all zeros (urdf-rs' default); 0 means "no limit"
    // here, as before.
    let rate = |name: &str, v: f64, unit: &str| {
        if v >= 0.0 {
            Ok(if v > 0.0 { v } else { f64::INFINITY })
        } else {
            Err(bad(format!(
                "<limit> {name} is {v} {unit}; it cannot be negative"
            )))
        }
    };
    let linear = kind == JointKind::Prismatic;
    let velocity = rate("velocity", l.velocity, if linear { "m/s" } else { "rad/s" })?;
    let effort = rate("effort", l.effort, if linear { "N" } else { "N·m" })?;
    let (damping, friction) = j
        .dynamics
        .as_ref()
        .map_or((0.0, 0.0), |d| (d.damping, d.friction));
    for (name, v) in [("damping", damping), ("friction", friction)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(format!(
                "<dynamics> {name} is {v}; it must be a finite number >= 0 (a negative one would feed energy in)"
            )));
        }
    }
    Ok([lower, upper, velocity, effort, damping, friction])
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

fn too_large(source: &str, bytes: u64) -> ModelError {
    ModelError::new(
        ErrorKind::TooLarge,
        source,
        "file",
        format!(
            "is {:.1} MB; the loader reads URDF files of up to {} MB",
            bytes as f64 / 1e6,
            MAX_URDF_BYTES >> 20
        ),
    )
}

//! The whole-arm contact schema: `[collision]` (which links collide, isolation) and
//! `[[obstacles]]` (shaped, posed, moving obstacles, each standing for a body region of
//! ISO/TS 15066 or an object). The seed's `[contact]` and `[obstacle]` keep their meaning
//! (the hand sphere against one plane); `[contact]` also gives every obstacle's default
//! contact parameters.

use serde::{Deserialize, Serialize};

use super::{ranges, Scenario, ScenarioError};
use crate::iso::Region;

/// Which links of the robot carry their URDF `<collision>` shapes into the simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LinkSelection {
    /// `"all"` or `"none"`.
    Keyword(String),
    /// Link names.
    Names(Vec<String>),
}

/// `[collision]`: the robot's collision shapes and the isolation of the contact link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollisionSpec {
    /// `"all"`, `"none"` or a list of link names whose `<collision>` shapes touch the
    /// `[[obstacles]]`.
    pub links: LinkSelection,
    /// Links also collide with each other (pairs adjacent in the tree or overlapping at
    /// q0 excluded, as `safetrack dynamics --info` lists them).
    pub self_collision: bool,
    /// Isolation: the most distal joint whose momentum-observer residual exceeds this
    /// (N·m) bounds the link in contact (the geometry decides among it and the links
    /// beyond).
    pub isolation_threshold: f64,
}

impl Default for CollisionSpec {
    fn default() -> Self {
        Self {
            links: LinkSelection::Keyword("all".into()),
            self_collision: false,
            isolation_threshold: 0.3,
        }
    }
}

impl CollisionSpec {
    /// Whether link `name` collides.
    pub fn selects(&self, name: &str) -> bool {
        match &self.links {
            LinkSelection::Keyword(k) => k == "all",
            LinkSelection::Names(names) => names.iter().any(|n| n == name),
        }
    }
}

/// The shape of an obstacle. Capsules and cylinders lie along their local z axis, as URDF
/// cylinders do; a plane's normal is its local z axis (or `normal`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    Plane,
    Box,
    Sphere,
    Capsule,
    Cylinder,
    /// A mesh file (STL, OBJ or COLLADA), collided as its convex hull.
    Mesh,
}

/// One scripted pose of an obstacle: the position, the orientation or both.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseKeyframe {
    /// Time (s).
    pub t: f64,
    /// Position (m, world); the previous one when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// Orientation, roll-pitch-yaw (rad) as in URDF; the previous one when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[f64; 3]>,
}

/// `[[obstacles]]`: one obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleBodySpec {
    /// Name in the summary, the tables and the GUI (required).
    pub name: String,
    /// The shape (required).
    pub shape: ShapeKind,
    /// Radius (m) of a sphere, capsule or cylinder.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub radius: f64,
    /// Length (m) of a capsule's or cylinder's axis (a capsule's without its caps).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub length: f64,
    /// Full edge lengths (m) of a box, as URDF's `size`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 3]>,
    /// Mesh file, STL, OBJ or COLLADA (relative to the scenario file), collided as its
    /// convex hull.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub mesh: String,
    /// Scale of the mesh along its x, y, z.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<[f64; 3]>,
    /// Position (m, world) until the first keyframe.
    #[serde(default)]
    pub position: [f64; 3],
    /// Orientation, roll-pitch-yaw (rad), until the first keyframe.
    #[serde(default)]
    pub rpy: [f64; 3],
    /// A plane's normal (world, towards the robot) instead of its rpy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    /// Linear keyframes on position and orientation, holding the last.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub keyframes: Vec<PoseKeyframe>,
    /// The body region of ISO/TS 15066 the obstacle stands for, or `"object"`.
    #[serde(default)]
    pub region: Region,
    /// Spring constant k (N/m). Left out: for a body region its body model's effective
    /// spring constant (ISO/TS 15066 Annex A, e.g. lower arm 40 000, chest 25 000), for an
    /// object `[contact]`'s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Damping c_d (N·s/m). Left out: 0 for a body region (its body model is an undamped
    /// spring), `[contact]`'s for an object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Penetration over which the damping ramps in (m); `[contact]`'s when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp: Option<f64>,
    /// Coulomb friction coefficient μ; `[contact]`'s when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Slip velocity regularising friction (m/s); `[contact]`'s when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_velocity: Option<f64>,
    /// Effective mass m_H (kg) of the body part. Left out: its region's (ISO/TS 15066
    /// Annex A, e.g. lower arm 2, chest 40); required for a `"free"` object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// How the obstacle is held: `"clamped"` (the default) or `"free"`.
    #[serde(default, skip_serializing_if = "Support::is_clamped")]
    pub support: Support,
}

/// How an obstacle is held when the robot presses it: ISO/TS 15066's two kinds of contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Support {
    /// Backed by something fixed: the obstacle does not yield (quasi-static contact, a
    /// body part clamped against a table or a wall). The conservative case.
    #[default]
    Clamped,
    /// Free to be pushed away (transient contact): a body of mass m_H that translates
    /// under the contact force, held near its pose by a soft support
    /// ([`FREE_SUPPORT_HZ`]). It does not rotate, and its weight is carried by the support.
    Free,
}

/// The natural frequency (Hz) of a free obstacle's support, a critically damped spring
/// to its pose (the keyframes'): k_s = m_H (2π f)², c_s = 2 m_H (2π f). At 1 Hz the
/// support is slow against an impact (the contact's half-period π √(μ/K) is 4 to 30 ms
/// for the regions of Annex A), so the peak is the two-body model's, and a body part that
/// was pushed comes back to where it stood within about a second.
pub const FREE_SUPPORT_HZ: f64 = 1.0;

impl Support {
    fn is_clamped(&self) -> bool {
        *self == Support::Clamped
    }
}

impl ObstacleBodySpec {
    /// The obstacle's body model (ISO/TS 15066 Annex A): its region's effective spring
    /// constant and mass, each overridden by `stiffness` and `mass` when given. `None` for
    /// an object. The one home of K and m_H for the contact, the verdict and `[pfl]`.
    pub fn body_model(&self) -> Option<crate::iso::BodyModel> {
        let b = self.region.body_model()?;
        Some(crate::iso::BodyModel {
            stiffness: self.stiffness.unwrap_or(b.stiffness),
            mass: self.mass.unwrap_or(b.mass),
        })
    }

    /// The mass (kg) that moves when the obstacle is `"free"`; `None` when clamped (or
    /// for a free object without a mass, which validation refuses).
    pub fn free_mass(&self) -> Option<f64> {
        match self.support {
            Support::Clamped => None,
            Support::Free => self.mass.or_else(|| self.body_model().map(|b| b.mass)),
        }
    }
}

/// The fields of an `[[obstacles]]` entry, in the struct's order: what
/// `--set obstacles.NAME.FIELD` and a sweep axis of that name may set (an optional field
/// left out of the file is not serialised, so the list is kept here; a test checks it
/// against the struct).
pub const OBSTACLE_FIELDS: [&str; 19] = [
    "name",
    "shape",
    "radius",
    "length",
    "size",
    "mesh",
    "scale",
    "position",
    "rpy",
    "normal",
    "keyframes",
    "region",
    "stiffness",
    "damping",
    "ramp",
    "friction",
    "slip_velocity",
    "mass",
    "support",
];

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Scenario {
    /// Whole-arm contact runs: some obstacle is listed, or links collide with each other.
    pub fn whole_arm_contact(&self) -> bool {
        !self.obstacles.is_empty() || self.collision.self_collision
    }

    /// The model-free rules of `[collision]` and `[[obstacles]]`.
    pub(super) fn validate_collision(&self) -> Result<(), ScenarioError> {
        let e = |f: String, m: String| Err(self.error_at(&f, m));
        if let LinkSelection::Keyword(k) = &self.collision.links {
            if k != "all" && k != "none" {
                return e(
                    "collision.links".into(),
                    format!("is \"{k}\"; give \"all\", \"none\" or a list of link names"),
                );
            }
        }
        let th = self.collision.isolation_threshold;
        if !(th.is_finite() && th > 0.0) {
            return e(
                "collision.isolation_threshold".into(),
                format!("is {th} N·m, must be positive"),
            );
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let f = |k: &str| format!("obstacles[{i}].{k}");
            if o.name.trim().is_empty() {
                return e(f("name"), "is empty; name the obstacle".into());
            }
            if let Some(j) = self.obstacles[..i].iter().position(|p| p.name == o.name) {
                return e(
                    f("name"),
                    format!("\"{}\" is also obstacles[{j}]'s name", o.name),
                );
            }
            if o.name == super::LEGACY_WALL_NAME && self.obstacle.enabled {
                return e(
                    f("name"),
                    format!(
                        "\"{}\" is the name of the [obstacle] plane; choose another",
                        o.name
                    ),
                );
            }
            // A physical range of `ranges`, located at `obstacles[i].k`.
            let range = |k: &str, r: Result<(), String>| r.map_err(|m| self.error_at(&f(k), m));
            let positive = |k: &str, v: f64| {
                if v.is_finite() && v > 0.0 {
                    range(k, ranges::length(v))
                } else {
                    e(
                        f(k),
                        format!("is {v} m, must be positive for a {}", o.shape.word()),
                    )
                }
            };
            match o.shape {
                ShapeKind::Sphere => positive("radius", o.radius)?,
                ShapeKind::Capsule | ShapeKind::Cylinder => {
                    positive("radius", o.radius)?;
                    positive("length", o.length)?;
                }
                ShapeKind::Box => match o.size {
                    None => {
                        return e(
                            f("size"),
                            "is missing; a box needs size = [x, y, z] (m)".into(),
                        )
                    }
                    Some(s) => {
                        if let Some(k) = s.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
                            return e(
                                f("size"),
                                format!("entry {k} is {} m, must be positive", s[k]),
                            );
                        }
                        range("size", ranges::lengths(&s))?;
                    }
                },
                ShapeKind::Mesh => {
                    if o.mesh.trim().is_empty() {
                        return e(
                            f("mesh"),
                            "is missing; a mesh obstacle needs a mesh file (STL, OBJ or COLLADA)"
                                .into(),
                        );
                    }
                    if let Some(s) = o.scale {
                        if let Some(k) = s.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
                            return e(
                                f("scale"),
                                format!("entry {k} is {}, must be positive", s[k]),
                            );
                        }
                        range("scale", ranges::scale(&s))?;
                    }
                }
                ShapeKind::Plane => {
                    if let Some(n) = o.normal {
                        if n.iter().any(|v| !v.is_finite()) || n.iter().all(|v| *v == 0.0) {
                            return e(f("normal"), "must be a finite non-zero vector".into());
                        }
                        range("normal", ranges::direction(&n))?;
                    }
                }
            }
            if o.normal.is_some() && o.shape != ShapeKind::Plane {
                return e(
                    f("normal"),
                    "is for planes only; orient other shapes with rpy".into(),
                );
            }
            // A size field of another shape would be read by nothing: refuse it rather than
            // run a shape the user did not describe. `radius` and `length` are 0 when unset.
            let given = [
                ("radius", o.radius != 0.0),
                ("length", o.length != 0.0),
                ("size", o.size.is_some()),
                ("mesh", !o.mesh.is_empty()),
                ("scale", o.scale.is_some()),
            ];
            let own = o.shape.size_fields();
            if let Some((k, _)) = given.iter().find(|(k, set)| *set && !own.contains(k)) {
                let a = o.shape.word();
                return e(
                    f(k),
                    format!(
                        "does not apply to a {a}; a {a}'s shape fields: {}",
                        own.join(", ")
                    ),
                );
            }
            for (k, v) in [("position", &o.position), ("rpy", &o.rpy)] {
                if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                    return e(f(k), format!("entry {j} is {}, must be finite", v[j]));
                }
            }
            range("position", ranges::position(&o.position))?;
            let mut prev_t = 0.0;
            // The previous key's position (the pose at t = 0 first): Motion::from_spec
            // moves linearly from it.
            let mut prev_p = o.position;
            for (k, kf) in o.keyframes.iter().enumerate() {
                let kf_field = |x: &str| f(&format!("keyframes[{k}].{x}"));
                if !(kf.t.is_finite() && kf.t >= prev_t) {
                    return e(
                        kf_field("t"),
                        format!(
                            "is {} s; keyframe times must be finite, ≥ 0 and non-decreasing",
                            kf.t
                        ),
                    );
                }
                let dt = kf.t - prev_t;
                prev_t = kf.t;
                for (x, v) in [("position", kf.position), ("rpy", kf.rpy)] {
                    if let Some(v) = v {
                        if let Some(j) = v.iter().position(|a| !a.is_finite()) {
                            return e(
                                kf_field(x),
                                format!("entry {j} is {}, must be finite", v[j]),
                            );
                        }
                    }
                }
                if let Some(p) = kf.position {
                    range(&format!("keyframes[{k}].position"), ranges::position(&p))?;
                    range(
                        &format!("keyframes[{k}].t"),
                        ranges::segment_speed(&prev_p, &p, dt),
                    )?;
                    prev_p = p;
                }
                if kf.position.is_none() && kf.rpy.is_none() {
                    return e(
                        kf_field("t"),
                        "the keyframe gives neither position nor rpy".into(),
                    );
                }
            }
            for (k, v) in [
                ("stiffness", o.stiffness),
                ("damping", o.damping),
                ("ramp", o.ramp),
                ("slip_velocity", o.slip_velocity),
            ] {
                if let Some(v) = v {
                    if !(v.is_finite() && v > 0.0) {
                        return e(f(k), format!("is {v}, must be positive"));
                    }
                }
            }
            if let Some(ramp) = o.ramp {
                range("ramp", ranges::length(ramp))?;
            }
            if let Some(slip) = o.slip_velocity {
                range("slip_velocity", ranges::speed(slip))?;
            }
            if let Some(mu) = o.friction {
                if !(mu.is_finite() && mu >= 0.0) {
                    return e(f("friction"), format!("is {mu}, must be zero or positive"));
                }
            }
            if let Some(m) = o.mass {
                range("mass", ranges::mass(m))?;
            }
            if o.support == Support::Free {
                if o.shape == ShapeKind::Plane {
                    return e(
                        f("support"),
                        "a plane cannot be \"free\" (it has no mass); use a box".into(),
                    );
                }
                if o.free_mass().is_none() {
                    return e(
                        f("mass"),
                        "is missing; a \"free\" object needs its mass (kg), a body region \
                         has its own"
                            .into(),
                    );
                }
            }
        }
        Ok(())
    }

    /// The rules that need the robot: the links `[collision] links` names exist.
    pub(super) fn validate_collision_for_model(
        &self,
        link_names: &[&str],
    ) -> Result<(), ScenarioError> {
        if let LinkSelection::Names(names) = &self.collision.links {
            for (i, n) in names.iter().enumerate() {
                if !link_names.contains(&n.as_str()) {
                    let near = dynamics::nearest_names(n, link_names.iter().copied());
                    let hint = if near.is_empty() {
                        String::new()
                    } else {
                        format!("; did you mean {}?", near.join(", "))
                    };
                    return Err(self.error_at(
                        &format!("collision.links[{i}]"),
                        format!("the robot has no link \"{n}\"{hint}"),
                    ));
                }
            }
        }
        Ok(())
    }
}

impl ShapeKind {
    /// The fields that give the shape its size (a plane its normal); the rest (position,
    /// rpy, keyframes, region and the contact law) apply to every shape.
    pub fn size_fields(self) -> &'static [&'static str] {
        match self {
            ShapeKind::Plane => &["normal"],
            ShapeKind::Box => &["size"],
            ShapeKind::Sphere => &["radius"],
            ShapeKind::Capsule | ShapeKind::Cylinder => &["radius", "length"],
            ShapeKind::Mesh => &["mesh", "scale"],
        }
    }

    /// The schema's word for the shape.
    pub fn word(self) -> &'static str {
        match self {
            ShapeKind::Plane => "plane",
            ShapeKind::Box => "box",
            ShapeKind::Sphere => "sphere",
            ShapeKind::Capsule => "capsule",
            ShapeKind::Cylinder => "cylinder",
            ShapeKind::Mesh => "mesh",
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;

    fn invalid(text: &str) -> String {
        Scenario::from_toml_str(text, "bad.toml")
            .and_then(|s| s.validate())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn bad_obstacles_get_one_located_line() {
        let cases = [
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"capsule\"\nradius = 0.0\nlength = 0.3\n",
                "bad.toml:4: obstacles[0].radius: is 0 m, must be positive for a capsule",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"box\"\n",
                "bad.toml: obstacles[0].size: is missing",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\n[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\n",
                "bad.toml:6: obstacles[1].name: \"a\" is also obstacles[0]'s name",
            ),
            (
                "[[obstacles]]\nname = \"wall\"\nshape = \"plane\"\n",
                "obstacles[0].name: \"wall\" is the name of the [obstacle] plane",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nnormal = [1, 0, 0]\n",
                "obstacles[0].normal: is for planes only",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nkeyframes = [{ t = 2.0, position = [0, 0, 0] }, { t = 1.0, rpy = [0, 0, 0] }]\n",
                "obstacles[0].keyframes[1].t: is 1 s",
            ),
            // Issue 22: a field of another shape was ignored.
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"box\"\nsize = [0.1, 0.1, 0.1]\nradius = 0.2\n",
                "bad.toml:5: obstacles[0].radius: does not apply to a box; a box's shape fields: size",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nmesh = \"a.stl\"\n",
                "bad.toml:5: obstacles[0].mesh: does not apply to a sphere; a sphere's shape fields: radius",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nsize = [1, 1, 1]\n",
                "bad.toml:5: obstacles[0].size: does not apply to a sphere",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nlength = 0.3\nradius = 0.1\n",
                "bad.toml:4: obstacles[0].length: does not apply to a sphere",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"capsule\"\nradius = 0.1\nlength = 0.3\nscale = [1, 1, 1]\n",
                "bad.toml:6: obstacles[0].scale: does not apply to a capsule; a capsule's shape fields: radius, length",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"plane\"\nradius = 0.1\n",
                "bad.toml:4: obstacles[0].radius: does not apply to a plane; a plane's shape fields: normal",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"cone\"\n",
                "bad.toml:3: obstacles[0].shape",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 1e200\n",
                "bad.toml:4: obstacles[0].radius: is 1e200 m, must be from 1e-6 to 1e3 m",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"box\"\nsize = [0.1, 1e-7, 0.1]\n",
                "bad.toml:4: obstacles[0].size: entry 1 is 1e-7 m, must be from 1e-6",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nposition = [0, 2e3, 0]\n",
                "bad.toml:5: obstacles[0].position: entry 1 is 2000.0 m, must be finite and within ±1e3 m",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nkeyframes = [{ t = 1.0, position = [0, 0, 5e3] }]\n",
                "obstacles[0].keyframes[0].position: entry 2 is 5000.0 m",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nkeyframes = [{ t = 1e-4, position = [1, 0, 0] }]\n",
                "obstacles[0].keyframes[0].t: moves 1.0 m in 0.0001 s since the previous pose, 1.000e4 m/s; at most 1e3 m/s",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nslip_velocity = 1e9\n",
                "bad.toml:5: obstacles[0].slip_velocity: is 1000000000.0 m/s, must be positive and at most 1e3 m/s",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nsupport = \"free\"\n",
                "bad.toml: obstacles[0].mass: is missing; a \"free\" object needs its mass (kg)",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"plane\"\nregion = \"chest\"\nsupport = \"free\"\n",
                "obstacles[0].support: a plane cannot be \"free\"",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"sphere\"\nradius = 0.1\nmass = -1\n",
                "bad.toml:5: obstacles[0].mass: is -1.0 kg, must be from 1e-3 to 1e4 kg",
            ),
            (
                "[[obstacles]]\nname = \"a\"\nshape = \"plane\"\nnormal = [1e-200, 0, 0]\n",
                "bad.toml:4: obstacles[0].normal: must be a finite non-zero vector",
            ),
            ("[collision]\nlinks = \"some\"\n", "bad.toml:2: collision.links: is \"some\""),
            (
                "[collision]\nisolation_threshold = -1.0\n",
                "bad.toml:2: collision.isolation_threshold: is -1 N·m",
            ),
        ];
        for (text, expect) in cases {
            let e = invalid(text);
            assert!(
                e.contains(expect),
                "{text:?}\n gave {e}\n expected {expect}"
            );
            assert!(!e.contains('\n'));
        }
    }

    /// Every field serialised (all set) is listed, and nothing else: a field added to the
    /// struct and not to the list could not be `--set` by name.
    #[test]
    fn the_obstacle_field_list_is_the_struct() {
        let text = "[[obstacles]]\nname = \"a\"\nshape = \"mesh\"\nradius = 0.1\nlength = 0.2\n\
                    size = [1, 1, 1]\nmesh = \"m.stl\"\nscale = [1, 1, 1]\nnormal = [0, 0, 1]\n\
                    keyframes = [{ t = 1, position = [0, 0, 0] }]\nstiffness = 1\ndamping = 1\n\
                    ramp = 1\nfriction = 1\nslip_velocity = 1\nmass = 2\nsupport = \"free\"\n";
        let sc = Scenario::from_toml_str(text, "all.toml").unwrap();
        let t = toml::Table::try_from(&sc.obstacles[0]).unwrap();
        let mut serialised: Vec<&str> = t.keys().map(String::as_str).collect();
        let mut listed = super::OBSTACLE_FIELDS.to_vec();
        serialised.sort_unstable();
        listed.sort_unstable();
        assert_eq!(serialised, listed);
    }

    #[test]
    fn a_link_list_names_existing_links() {
        let sc = Scenario::from_toml_str(
            "[collision]\nlinks = [\"right_l3\", \"right_l9\"]\n",
            "f.toml",
        )
        .unwrap();
        let e = sc
            .validate_for_model(7, &["right_hand", "right_l3"])
            .unwrap_err();
        assert_eq!(e.field, "collision.links[1]");
        assert!(e.message.contains("no link \"right_l9\""), "{e}");
    }
}

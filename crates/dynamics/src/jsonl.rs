//! One line of the JSON-lines interface (`safetrack dynamics`): a state in, every quantity
//! out. It lives here rather than in the binary so that the fuzz target (`fuzz/`) drives
//! exactly what the command runs.
//!
//! Input: `{"q": [...], "v": [...], "a": [...], "tau": [...]}`, joint order, SI units (rad,
//! m, rad/s, N·m...); all but `q` optional (zero). Output: `joint_names`,
//! `inverse_dynamics`, `mass_matrix`, `gravity_torque`, `velocity_product`,
//! `coriolis_matrix`, `forward_dynamics` and the world pose of every frame.
//!
//! `"reflected_mass": [{"frame": "right_hand", "point": [x, y, z], "direction": [x, y, z]},
//! ...]` asks for the robot's reflected mass at `point` (m, the frame's coordinates; zero
//! when left out) along `direction` (world, any length) at `q`, for each entry: the
//! answer's `reflected_mass` is the list of masses (kg), `null` where no joint can move
//! the point along the direction (the mass is infinite).

use nalgebra::{DMatrix, DVector};
use serde_json::{json, Map, Value};

use crate::error::{clip, clip_quotes};
use crate::{Data, Model};

/// Why a line has no answer; `Display` is the message (one line, no line number).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LineError {
    /// A vector (`q`, `v`, `a` or `tau`) of the wrong length; callers may add a hint.
    WrongLength { key: &'static str, message: String },
    /// Anything else: not UTF-8, not JSON, unknown key, not a number, result not finite.
    Other(String),
}

impl std::fmt::Display for LineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LineError::WrongLength { message, .. } | LineError::Other(message) => {
                f.write_str(message)
            }
        }
    }
}

impl std::error::Error for LineError {}

const KEYS: [&str; 5] = ["q", "v", "a", "tau", "reflected_mass"];

/// Answers one input line (without its line ending). `Ok(None)` for a blank line, which
/// has no answer.
pub fn evaluate_line(
    model: &Model,
    data: &mut Data,
    line: &[u8],
) -> Result<Option<Value>, LineError> {
    let text = std::str::from_utf8(line).map_err(|e| {
        LineError::Other(format!(
            "is not UTF-8 text (invalid byte at column {})",
            e.valid_up_to() + 1
        ))
    })?;
    if text.trim().is_empty() {
        return Ok(None);
    }
    evaluate(model, data, text).map(Some)
}

fn other(message: String) -> LineError {
    LineError::Other(message)
}

fn vector(
    model: &Model,
    obj: &Map<String, Value>,
    key: &'static str,
) -> Result<Vec<f64>, LineError> {
    let Some(value) = obj.get(key) else {
        if key == "q" {
            return Err(other("missing \"q\"".into()));
        }
        return Ok(vec![0.0; model.dof()]);
    };
    let items = value
        .as_array()
        .ok_or_else(|| other(format!("\"{key}\" must be an array of numbers")))?;
    let mut out = Vec::with_capacity(items.len());
    for (j, item) in items.iter().enumerate() {
        // JSON has no NaN or infinity, so every number here is finite.
        match item.as_f64() {
            Some(x) => out.push(x),
            None => {
                return Err(other(format!(
                    "\"{key}\"[{j}] is {}, not a number",
                    clip(&item.to_string())
                )))
            }
        }
    }
    model.check_vector(key, &out).map_err(|e| {
        let message = format!("\"{key}\" {}", e.message);
        if out.len() == model.dof() {
            other(message)
        } else {
            LineError::WrongLength { key, message }
        }
    })?;
    Ok(out)
}

/// Fails on the first non-finite entry of a result, naming it: JSON has no NaN or
/// infinity (serde_json would write `null`), and such a result means the state overflowed.
/// `cols`: the matrix's column count (1 for a vector, 0 to name no entry).
fn finite<'a>(
    what: &str,
    values: impl Iterator<Item = &'a f64>,
    cols: usize,
) -> Result<(), LineError> {
    for (i, v) in values.enumerate() {
        if !v.is_finite() {
            let at = if cols == 0 {
                String::new()
            } else if cols > 1 {
                format!("[{}][{}]", i / cols, i % cols)
            } else {
                format!("[{i}]")
            };
            return Err(other(format!(
                "result is not finite ({what}{at} is {v}); the state is too large for double precision"
            )));
        }
    }
    Ok(())
}

fn list(what: &str, d: &DVector<f64>) -> Result<Value, LineError> {
    finite(what, d.iter(), 1)?;
    Ok(json!(d.as_slice()))
}

fn rows(what: &str, m: &DMatrix<f64>) -> Result<Value, LineError> {
    // Row-major order, as written.
    finite(what, m.transpose().iter(), m.ncols())?;
    Ok(Value::Array(
        m.row_iter()
            .map(|r| Value::Array(r.iter().map(|&x| json!(x)).collect()))
            .collect(),
    ))
}

/// A 3-vector `key` of request `at` (`"reflected_mass"[i]`), or `default` when left out.
fn three(
    entry: &Map<String, Value>,
    key: &str,
    at: usize,
    default: Option<[f64; 3]>,
) -> Result<nalgebra::Vector3<f64>, LineError> {
    let place = format!("\"reflected_mass\"[{at}].{key}");
    let Some(value) = entry.get(key) else {
        return default
            .map(nalgebra::Vector3::from)
            .ok_or_else(|| other(format!("{place} is missing: give 3 numbers")));
    };
    let items: Option<Vec<f64>> = value
        .as_array()
        .filter(|a| a.len() == 3)
        .map(|a| a.iter().filter_map(Value::as_f64).collect());
    match items {
        Some(v) if v.len() == 3 => Ok(nalgebra::Vector3::new(v[0], v[1], v[2])),
        _ => Err(other(format!(
            "{place} is {}, not 3 numbers",
            clip(&value.to_string())
        ))),
    }
}

/// The answers to `"reflected_mass"`: one mass (kg) per request, `null` for an infinite
/// one. See the module's documentation.
fn reflected_masses(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    requests: &Value,
) -> Result<Value, LineError> {
    let list = requests.as_array().ok_or_else(|| {
        other(
            "\"reflected_mass\" must be a list of {\"frame\", \"point\", \"direction\"} objects"
                .into(),
        )
    })?;
    let mut out = Vec::with_capacity(list.len());
    for (i, entry) in list.iter().enumerate() {
        let entry = entry.as_object().ok_or_else(|| {
            other(format!(
                "\"reflected_mass\"[{i}] must be an object with \"frame\" and \"direction\""
            ))
        })?;
        if let Some(k) = entry
            .keys()
            .find(|k| !["frame", "point", "direction"].contains(&k.as_str()))
        {
            return Err(other(format!(
                "\"reflected_mass\"[{i}]: unknown key \"{}\" (known: frame, point, direction)",
                clip(k)
            )));
        }
        let name = entry.get("frame").and_then(Value::as_str).ok_or_else(|| {
            other(format!(
                "\"reflected_mass\"[{i}].frame is missing: give a frame name"
            ))
        })?;
        let frame = model.frame_id(name).ok_or_else(|| {
            let near = crate::nearest_names(name, model.frames().iter().map(|f| f.name.as_str()));
            other(format!(
                "\"reflected_mass\"[{i}].frame \"{}\" is not a frame of the model (nearest: {})",
                clip(name),
                near.join(", ")
            ))
        })?;
        let point = three(entry, "point", i, Some([0.0; 3]))?;
        let direction = three(entry, "direction", i, None)?;
        if direction.norm() == 0.0 {
            return Err(other(format!(
                "\"reflected_mass\"[{i}].direction is zero: give a direction"
            )));
        }
        let m = crate::reflected_mass(model, data, q, frame, &point, &direction);
        if m.is_nan() {
            return Err(other(format!(
                "result is not finite (reflected_mass[{i}] is NaN); the state is too large for double precision"
            )));
        }
        out.push(if m.is_finite() { json!(m) } else { Value::Null });
    }
    Ok(Value::Array(out))
}

fn evaluate(model: &Model, data: &mut Data, line: &str) -> Result<Value, LineError> {
    let value: Value = serde_json::from_str(line)
        .map_err(|e| other(format!("not JSON: {}", clip_quotes(&e.to_string()))))?;
    let obj = value
        .as_object()
        .ok_or_else(|| other("expected a JSON object".into()))?;
    for key in obj.keys() {
        if !KEYS.contains(&key.as_str()) {
            return Err(other(format!(
                "unknown key \"{}\" (known: q, v, a, tau, reflected_mass)",
                clip(key)
            )));
        }
    }
    let q = vector(model, obj, "q")?;
    let v = vector(model, obj, "v")?;
    let a = vector(model, obj, "a")?;
    let tau = vector(model, obj, "tau")?;
    let id = list(
        "inverse_dynamics",
        crate::inverse_dynamics(model, data, &q, &v, &a, None),
    )?;
    let m = rows("mass_matrix", crate::mass_matrix(model, data, &q))?;
    let g = list("gravity_torque", crate::gravity_torque(model, data, &q))?;
    let vp = list(
        "velocity_product",
        crate::velocity_product(model, data, &q, &v),
    )?;
    let c = rows(
        "coriolis_matrix",
        crate::coriolis_matrix(model, data, &q, &v),
    )?;
    let fd = list(
        "forward_dynamics",
        crate::forward_dynamics(model, data, &q, &v, &tau, None),
    )?;
    let reflected = match obj.get("reflected_mass") {
        None => None,
        Some(requests) => Some(reflected_masses(model, data, &q, requests)?),
    };
    crate::forward_kinematics(model, data, &q);
    let mut frames = Map::new();
    for (f, frame) in model.frames().iter().enumerate() {
        let pose = crate::frame_transform(model, data, f);
        let t = pose.translation;
        let r = pose.rotation;
        let what = format!("frame \"{}\" pose", clip(&frame.name));
        finite(&what, t.iter().chain(r.iter()), 0)?;
        frames.insert(
            frame.name.clone(),
            json!({
                "translation": [t.x, t.y, t.z],
                "rotation": [[r[(0,0)], r[(0,1)], r[(0,2)]], [r[(1,0)], r[(1,1)], r[(1,2)]], [r[(2,0)], r[(2,1)], r[(2,2)]]],
            }),
        );
    }
    let mut answer = json!({
        "joint_names": model.joint_names(),
        "inverse_dynamics": id,
        "mass_matrix": m,
        "gravity_torque": g,
        "velocity_product": vp,
        "coriolis_matrix": c,
        "forward_dynamics": fd,
        "frames": frames,
    });
    if let Some(masses) = reflected {
        answer["reflected_mass"] = masses;
    }
    Ok(answer)
}

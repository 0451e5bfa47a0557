//! `safetrack dynamics`: JSON lines in, JSON lines out, for scripting and cross-checking
//! against other libraries.

use std::io::{BufRead, Write};

use anyhow::Result;
use dynamics::{Data, Model};
use serde_json::{json, Map, Value};

use super::model_args::ModelArgs;

#[derive(clap::Args, Debug)]
#[command(
    about = "Evaluate rigid-body dynamics for JSON-lines states read on stdin",
    long_about = "Reads one JSON object per line on stdin, {\"q\": [...], \"v\": [...], \"a\": [...], \"tau\": [...]} \
(all but q optional, default zero), and writes one JSON line per input line with joint_names, \
inverse_dynamics, mass_matrix, gravity_torque, velocity_product, coriolis_matrix, forward_dynamics \
and the world pose of every frame. A bad line is answered by {\"error\": \"line N: ...\"}; the exit \
status is 1 if any line failed."
)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print {"dof", "joint_names", "frames"} and exit.
    #[arg(long)]
    pub info: bool,
}

pub fn run(args: Args) -> Result<i32> {
    let model = args.model.load()?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.info {
        let frames: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
        let info =
            json!({"dof": model.dof(), "joint_names": model.joint_names(), "frames": frames});
        writeln!(out, "{info}")?;
        return Ok(0);
    }
    let mut data = Data::new(&model);
    let mut failed = false;
    let stdin = std::io::stdin();
    for (i, line) in stdin.lock().lines().enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let answer = match evaluate(&model, &mut data, &line) {
            Ok(v) => v,
            Err(msg) => {
                failed = true;
                json!({"error": format!("line {}: {msg}", i + 1)})
            }
        };
        writeln!(out, "{answer}")?;
    }
    out.flush()?;
    Ok(if failed { 1 } else { 0 })
}

fn vector(model: &Model, obj: &Map<String, Value>, key: &str) -> Result<Vec<f64>, String> {
    let Some(value) = obj.get(key) else {
        if key == "q" {
            return Err("missing \"q\"".into());
        }
        return Ok(vec![0.0; model.dof()]);
    };
    let items = value
        .as_array()
        .ok_or_else(|| format!("\"{key}\" must be an array of numbers"))?;
    let mut out = Vec::with_capacity(items.len());
    for (j, item) in items.iter().enumerate() {
        // JSON has no NaN; accept the strings "NaN"/"inf" only to reject them clearly.
        match item.as_f64() {
            Some(x) => out.push(x),
            None => return Err(format!("\"{key}\"[{j}] is {item}, not a number")),
        }
    }
    model
        .check_vector(key, &out)
        .map_err(|e| format!("\"{key}\" {}", e.message))?;
    Ok(out)
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Value {
    Value::Array(
        m.row_iter()
            .map(|r| Value::Array(r.iter().map(|&x| json!(x)).collect()))
            .collect(),
    )
}

fn evaluate(model: &Model, data: &mut Data, line: &str) -> Result<Value, String> {
    let value: Value = serde_json::from_str(line).map_err(|e| format!("not JSON: {e}"))?;
    let obj = value.as_object().ok_or("expected a JSON object")?;
    for key in obj.keys() {
        if !["q", "v", "a", "tau"].contains(&key.as_str()) {
            return Err(format!("unknown key \"{key}\" (known: q, v, a, tau)"));
        }
    }
    let q = vector(model, obj, "q")?;
    let v = vector(model, obj, "v")?;
    let a = vector(model, obj, "a")?;
    let tau = vector(model, obj, "tau")?;
    let as_list = |d: &nalgebra::DVector<f64>| d.iter().copied().collect::<Vec<f64>>();
    let id = as_list(dynamics::inverse_dynamics(model, data, &q, &v, &a, None));
    let m = rows(dynamics::mass_matrix(model, data, &q));
    let g = as_list(dynamics::gravity_torque(model, data, &q));
    let vp = as_list(dynamics::velocity_product(model, data, &q, &v));
    let c = rows(dynamics::coriolis_matrix(model, data, &q, &v));
    let fd = as_list(dynamics::forward_dynamics(model, data, &q, &v, &tau, None));
    dynamics::forward_kinematics(model, data, &q);
    let mut frames = Map::new();
    for (f, frame) in model.frames().iter().enumerate() {
        let pose = dynamics::frame_transform(model, data, f);
        let r = pose.rotation;
        frames.insert(
            frame.name.clone(),
            json!({
                "translation": [pose.translation.x, pose.translation.y, pose.translation.z],
                "rotation": [[r[(0,0)], r[(0,1)], r[(0,2)]], [r[(1,0)], r[(1,1)], r[(1,2)]], [r[(2,0)], r[(2,1)], r[(2,2)]]],
            }),
        );
    }
    Ok(json!({
        "joint_names": model.joint_names(),
        "inverse_dynamics": id,
        "mass_matrix": m,
        "gravity_torque": g,
        "velocity_product": vp,
        "coriolis_matrix": c,
        "forward_dynamics": fd,
        "frames": frames,
    }))
}

//! `safetrack dynamics`: JSON lines in, JSON lines out, for scripting and cross-checking
//! against other libraries. The per-line work is `dynamics::jsonl::evaluate_line` (shared
//! with the fuzz target); this file reads the lines and numbers the errors.

use std::io::{BufRead, Write};

use anyhow::Result;
use dynamics::jsonl::{evaluate_line, LineError};
use dynamics::{Data, Model};
use serde_json::json;

use super::model_args::ModelArgs;

/// Longest input line answered (bytes); a state of a 7-joint arm is ~200 bytes.
const MAX_LINE_BYTES: usize = 1 << 20;

// The subcommand's doc comment in main.rs sets `about` and (being one paragraph) clears
// `long_about`, after this struct's attributes are applied; `after_long_help` survives.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Input: one JSON object {\"q\": [...], ...} per line on stdin; --help shows the format and an example.",
    after_long_help = "\
Input, one JSON object per line on stdin (joint order, SI units: rad or m, rad/s or m/s, \
rad/s² or m/s², N·m or N; all but q optional, default zero):
  {\"q\": [...], \"v\": [...], \"a\": [...], \"tau\": [...]}
Output, one JSON line per input line: joint_names, inverse_dynamics, mass_matrix, \
gravity_torque, velocity_product, coriolis_matrix, forward_dynamics, and frames (the world \
pose, translation and rotation matrix, of every frame).

A bad line (not UTF-8, not JSON, wrong vector length, or a result that is not finite) is \
answered in place by {\"error\": \"line N: ...\"} and the lines after it are still answered; \
blank lines are skipped (no answer); the exit status is 1 if any line failed.

Example (builtin:sawyer has 8 joints, head_pan second; --remove-body head leaves the \
7-joint arm right_j0..right_j6):
  echo '{\"q\": [0, -1.18, 0, 2.18, 0, -1.0008, 3.3161]}' | safetrack dynamics --remove-body head"
)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print {"dof", "joint_names", "frames", "collision_shapes", "self_collision_excluded"}
    /// (link pairs adjacent in the tree or overlapping at q = 0, left out of
    /// self-collision) and exit.
    #[arg(long)]
    pub info: bool,
}

pub fn run(args: Args) -> Result<i32> {
    let model = args.model.load()?;
    // The dynamics need no mesh: one that cannot be read is said, and the work goes on.
    for w in sim::mesh_file::model_mesh_warnings(&model) {
        eprintln!("warning: {w}");
    }
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.info {
        let frames: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
        // Self-collision leaves out the pairs the model touches by construction, judged at
        // q = 0 here (a scenario judges them at its q0).
        // Shapes that cannot be made (their meshes, warned about above) are left out.
        let (mut world, _unread) = sim::collision::CollisionWorld::of_links(&model);
        let excluded: Vec<_> = world
            .excluded_pairs(&model, &vec![0.0; model.dof()])
            .into_iter()
            .map(|e| json!({"links": [e.a, e.b], "reason": e.reason}))
            .collect();
        let info = json!({
            "dof": model.dof(),
            "joint_names": model.joint_names(),
            "frames": frames,
            "collision_shapes": world.links.len(),
            "self_collision_excluded": excluded,
        });
        writeln!(out, "{info}")?;
        return Ok(0);
    }
    let mut data = Data::new(&model);
    let mut failed = false;
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut line = Vec::new();
    let mut number = 0usize;
    while let Some(complete) = read_line(&mut input, &mut line, MAX_LINE_BYTES)? {
        number += 1;
        let answer = if complete {
            evaluate_line(&model, &mut data, &line).map_err(|e| with_hint(&model, e))
        } else {
            Err(format!(
                "is longer than {} MiB; skipped",
                MAX_LINE_BYTES >> 20
            ))
        };
        let answer = match answer {
            Ok(Some(v)) => v,
            Ok(None) => continue,
            Err(msg) => {
                failed = true;
                json!({"error": format!("line {number}: {msg}")})
            }
        };
        writeln!(out, "{answer}")?;
    }
    out.flush()?;
    Ok(if failed { 1 } else { 0 })
}

/// The message, plus for the built-in Sawyer with its head how to get the 7-joint arm.
fn with_hint(model: &Model, e: LineError) -> String {
    let head_on =
        model.source_name == "builtin:sawyer" && model.joint_names().contains(&"head_pan");
    match e {
        LineError::WrongLength { message, .. } if head_on => format!(
            "{message}; builtin:sawyer has the head joint head_pan second: add --remove-body head for the seed's 7-joint arm right_j0..right_j6"
        ),
        e => e.to_string(),
    }
}

/// Reads one line into `line` (without "\n" or "\r\n"). `None` at the end of input;
/// `Some(false)` if the line is longer than `max` bytes, in which case the rest of it is
/// read and dropped, so memory stays bounded whatever the input.
fn read_line(input: &mut impl BufRead, line: &mut Vec<u8>, max: usize) -> Result<Option<bool>> {
    line.clear();
    let mut any = false;
    let mut complete = true;
    loop {
        let buf = match input.fill_buf() {
            Ok(buf) => buf,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e.into()),
        };
        if buf.is_empty() {
            break;
        }
        any = true;
        let (chunk, done) = match buf.iter().position(|&b| b == b'\n') {
            Some(i) => (&buf[..i], i + 1),
            None => (buf, buf.len()),
        };
        if complete && line.len() + chunk.len() <= max {
            line.extend_from_slice(chunk);
        } else {
            complete = false;
            line.clear();
        }
        let newline = done > chunk.len();
        input.consume(done);
        if newline {
            break;
        }
    }
    if !any {
        return Ok(None);
    }
    if line.last() == Some(&b'\r') {
        line.pop();
    }
    Ok(Some(complete))
}

#[cfg(test)]
mod tests {
    use super::read_line;

    #[test]
    fn lines_split_on_newlines_and_long_ones_are_dropped() {
        let mut input = std::io::BufReader::with_capacity(4, &b"ab\r\n\ncdefghij\nk"[..]);
        let mut line = Vec::new();
        let mut got = Vec::new();
        while let Some(complete) = read_line(&mut input, &mut line, 5).unwrap() {
            got.push((String::from_utf8(line.clone()).unwrap(), complete));
        }
        assert_eq!(
            got,
            [
                ("ab".to_string(), true),
                (String::new(), true),
                (String::new(), false),
                ("k".to_string(), true)
            ]
        );
    }
}

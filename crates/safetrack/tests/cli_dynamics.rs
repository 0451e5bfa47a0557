//! `safetrack dynamics` and `safetrack bench` as a user drives them: JSON lines in and out,
//! bad lines answered in place, bad models refused with one line and a non-zero exit.

use std::io::Write;
use std::process::{Command, Stdio};

fn safetrack(args: &[&str], stdin: impl AsRef<[u8]>) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start safetrack");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_ref())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

const Q0: &str = "[0, -1.18, 0, 2.18, 0, -1.0008, 3.3161]";

#[test]
fn answers_every_line_and_flags_bad_ones() {
    let input = format!(
        "{{\"q\": {Q0}}}\n{{\"q\": [1, 2]}}\nnot json\n{{\"q\": {Q0}, \"v\": [1,1,1,1,1,1,1], \"tau\": [0,0,0,0,0,0,0]}}\n{{\"q\": {Q0}, \"speed\": 1}}\n"
    );
    let (code, out, err) = safetrack(&["dynamics", "--remove-body", "head"], &input);
    assert_eq!(
        code, 1,
        "a failed line makes the exit status 1; stderr: {err}"
    );
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("each answer is JSON"))
        .collect();
    assert_eq!(lines.len(), 5);
    assert!(lines[1]["error"]
        .as_str()
        .unwrap()
        .starts_with("line 2: \"q\" has 2 entries"));
    assert!(lines[2]["error"]
        .as_str()
        .unwrap()
        .starts_with("line 3: not JSON"));
    assert!(lines[4]["error"]
        .as_str()
        .unwrap()
        .contains("unknown key \"speed\""));
    for good in [&lines[0], &lines[3]] {
        assert_eq!(good["joint_names"].as_array().unwrap().len(), 7);
        assert_eq!(good["mass_matrix"].as_array().unwrap().len(), 7);
        assert!(good["frames"]["right_hand"]["translation"].is_array());
        assert!(good["frames"].get("head").is_none(), "head was removed");
    }
    // At rest with zero acceleration, inverse dynamics is the gravity torque, and with
    // zero torque the arm falls: forward dynamics is nonzero.
    let id = lines[0]["inverse_dynamics"].as_array().unwrap();
    let g = lines[0]["gravity_torque"].as_array().unwrap();
    for (a, b) in id.iter().zip(g) {
        assert!((a.as_f64().unwrap() - b.as_f64().unwrap()).abs() < 1e-12);
    }
    assert!(g.iter().any(|x| x.as_f64().unwrap().abs() > 1.0));
}

#[test]
fn info_lists_dof_joints_and_frames() {
    let (code, out, _) = safetrack(&["dynamics", "--remove-body", "head", "--info"], "");
    assert_eq!(code, 0);
    let info: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(info["dof"], 7);
    assert_eq!(info["joint_names"][0], "right_j0");
    assert!(info["frames"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f == "right_hand"));
}

#[test]
fn gravity_flag_changes_the_gravity_torque() {
    let line = format!("{{\"q\": {Q0}}}\n");
    let (code, out, _) = safetrack(
        &["dynamics", "--remove-body", "head", "--gravity", "0,0,0"],
        &line,
    );
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for x in v["gravity_torque"].as_array().unwrap() {
        assert_eq!(x.as_f64().unwrap(), 0.0);
    }
}

#[test]
fn bad_models_get_one_line_and_a_nonzero_exit() {
    let dir = std::env::temp_dir().join(format!("safetrack-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let not_xml = dir.join("not_xml.urdf");
    std::fs::write(&not_xml, "hello").unwrap();
    let deep = dir.join("deep.urdf");
    let nested = format!("{}{}", "<x>".repeat(12_000), "</x>".repeat(12_000));
    std::fs::write(
        &deep,
        format!("<robot name=\"r\"><link name=\"a\"/>{nested}</robot>"),
    )
    .unwrap();
    let fifo = dir.join("fifo.urdf");
    let made = Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--urdf".into(), "/no/such.urdf".into()],
            "/no/such.urdf: file: cannot read it",
        ),
        (
            vec!["--urdf".into(), not_xml.display().to_string()],
            "not XML",
        ),
        (
            vec!["--remove-body".into(), "hed".into()],
            "did you mean \"head\"",
        ),
        (
            vec!["--urdf".into(), "/dev/zero".into()],
            "/dev/zero: file: is a character device, not a regular file",
        ),
        (
            vec!["--urdf".into(), fifo.display().to_string()],
            "is a FIFO (named pipe), not a regular file",
        ),
        (
            vec!["--urdf".into(), deep.display().to_string()],
            "nest more than 256 levels",
        ),
        (
            vec!["--urdf".into(), "builtin:pr2".into()],
            "no built-in robot \"pr2\"",
        ),
        (
            vec!["--gravity".into(), "1,2".into()],
            "three comma-separated numbers",
        ),
    ];
    for (args, needle) in cases {
        let mut all = vec!["dynamics".to_string()];
        all.extend(args);
        let refs: Vec<&str> = all.iter().map(String::as_str).collect();
        let (code, out, err) = safetrack(&refs, "");
        assert_ne!(code, 0, "{refs:?}");
        assert!(out.is_empty());
        let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
        assert_eq!(errors.len(), 1, "{err}");
        assert!(errors[0].contains(needle), "{err}");
        // One reason, said once (an I/O error's text is not repeated from its source).
        assert!(errors[0].matches("No such file").count() <= 1, "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bench_prints_every_timing() {
    let (code, out, err) = safetrack(
        &[
            "bench",
            "--remove-body",
            "head",
            "--states",
            "20",
            "--passes",
            "2",
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for key in [
        "rnea_ns",
        "crba_ns",
        "aba_ns",
        "aba_batched_per_state_ns",
        "rnea_batched_per_state_ns",
        "crba_batched_per_state_ns",
        "jacobian_batched_per_state_ns",
        "gravity_ns",
        "velocity_product_ns",
        "fk_ns",
        "jacobian_ns",
        "reflected_mass_ns",
        "plant_step_ns",
        "plant_step_all_links_ns",
        "control_tick_ns",
        "control_tick_pfl_ns",
    ] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key} in {out}");
    }
}

#[test]
fn help_shows_the_input_format_with_an_example() {
    let (code, out, _) = safetrack(&["dynamics", "--help"], "");
    assert_eq!(code, 0);
    for needle in [
        "{\"q\": [...], \"v\": [...], \"a\": [...], \"tau\": [...]}",
        "echo '{\"q\": [0, -1.18, 0, 2.18, 0, -1.0008, 3.3161]}' | safetrack dynamics --remove-body head",
        "blank lines are skipped",
        "not UTF-8",
        "not finite",
    ] {
        assert!(out.contains(needle), "--help lacks {needle:?}:\n{out}");
    }
    let (code, out, _) = safetrack(&["dynamics", "-h"], "");
    assert_eq!(code, 0);
    assert!(
        out.contains("--help shows the format and an example"),
        "{out}"
    );
}

#[test]
fn bad_bytes_overflow_and_blank_lines_are_answered_line_by_line() {
    let big = "[1e308, 1e308, 1e308, 1e308, 1e308, 1e308, 1e308]";
    let mut input = Vec::new();
    input.extend_from_slice(format!("{{\"q\": {Q0}}}\n\n   \n").as_bytes());
    input.extend_from_slice(format!("{{\"q\": {Q0}, \"v\": {big}}}\n").as_bytes());
    input.extend_from_slice(b"{\"q\": [\xff\xfe]}\n");
    input.extend_from_slice(format!("{{\"q\": {Q0}}}\r\n").as_bytes());
    let (code, out, err) = safetrack(&["dynamics", "--remove-body", "head"], &input);
    assert_eq!(code, 1, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("each answer is JSON"))
        .collect();
    // Lines 2 and 3 are blank: no answer, but they count.
    assert_eq!(lines.len(), 4, "{out}");
    assert!(lines[0]["error"].is_null());
    let e = lines[1]["error"].as_str().unwrap();
    assert!(e.starts_with("line 4: result is not finite ("), "{e}");
    assert!(!out.contains("null"), "no null in place of a number: {out}");
    let e = lines[2]["error"].as_str().unwrap();
    assert_eq!(e, "line 5: is not UTF-8 text (invalid byte at column 8)");
    assert_eq!(
        lines[3]["joint_names"].as_array().unwrap().len(),
        7,
        "after the bad lines"
    );
}

#[test]
fn wrong_length_names_the_joints_and_how_to_drop_the_head() {
    let (code, out, _) = safetrack(&["dynamics"], format!("{{\"q\": {Q0}}}\n"));
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let e = v["error"].as_str().unwrap();
    assert!(
        e.starts_with(
            "line 1: \"q\" has 7 entries, the robot has 8 joints (right_j0, head_pan, right_j1,"
        ),
        "{e}"
    );
    assert!(
        e.contains("--remove-body head for the seed's 7-joint arm"),
        "{e}"
    );
    // Without the head the same mistake gets no hint about it.
    let (_, out, _) = safetrack(&["dynamics", "--remove-body", "head"], "{\"q\": [0, 0]}\n");
    assert!(!out.contains("--remove-body"), "{out}");
}

/// The reflected mass of the first joint's link, pushed along the tangent of its
/// rotation at a point r from the axis: only joint 0 moves the point, so J = (ω × r) e₀ᵀ
/// and m_R = 1 / (r² (M⁻¹)₀₀), with (M⁻¹)₀₀ taken from forward dynamics (ABA, another
/// algorithm than the CRBA and Cholesky solve of the request): q̈ with τ = e₀ minus q̈
/// with τ = 0, at rest. A frame on the base has no finite mass (`null`); bad requests
/// are one located line each.
#[test]
fn reflected_mass_requests_are_answered_and_checked() {
    let probe = format!("{{\"q\": {Q0}}}\n{{\"q\": {Q0}, \"tau\": [1, 0, 0, 0, 0, 0, 0]}}\n");
    let (_, out, _) = safetrack(&["dynamics", "--remove-body", "head"], &probe);
    let probes: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let first = &probes[0];
    let qdd0 = |k: usize| probes[k]["forward_dynamics"][0].as_f64().unwrap();
    let minv00 = qdd0(1) - qdd0(0);
    // right_l0 turns about the world z axis through the base; a point 0.5 m out along
    // the l0 frame's x, pushed along the direction it moves (ω × r).
    let pose = &first["frames"]["right_l0"];
    let rot: Vec<Vec<f64>> = serde_json::from_value(pose["rotation"].clone()).unwrap();
    let t: Vec<f64> = serde_json::from_value(pose["translation"].clone()).unwrap();
    let r = [rot[0][0] * 0.5 + t[0], rot[1][0] * 0.5 + t[1]];
    let radius = (r[0] * r[0] + r[1] * r[1]).sqrt();
    let tangent = [-r[1] / radius, r[0] / radius, 0.0];
    let input = format!(
        "{{\"q\": {Q0}, \"reflected_mass\": [{{\"frame\": \"right_l0\", \"point\": [0.5, 0, 0], \
         \"direction\": {tangent:?}}}, {{\"frame\": \"base\", \"direction\": [1, 0, 0]}}]}}\n\
         {{\"q\": {Q0}, \"reflected_mass\": [{{\"frame\": \"right_hnd\", \"direction\": [1, 0, 0]}}]}}\n\
         {{\"q\": {Q0}, \"reflected_mass\": [{{\"frame\": \"right_l0\", \"direction\": [0, 0, 0]}}]}}\n\
         {{\"q\": {Q0}, \"reflected_mass\": [{{\"frame\": \"right_l0\", \"direction\": [1, 0]}}]}}\n"
    );
    let (code, out, _) = safetrack(&["dynamics", "--remove-body", "head"], &input);
    assert_eq!(code, 1);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let masses = lines[0]["reflected_mass"].as_array().unwrap();
    let m = masses[0].as_f64().unwrap();
    let expected = 1.0 / (radius * radius * minv00);
    assert!(
        (m - expected).abs() < 1e-9 * expected,
        "{m} against {expected}"
    );
    assert!(masses[1].is_null(), "the base presents no finite mass");
    let error = |k: usize| lines[k]["error"].as_str().unwrap().to_string();
    assert!(
        error(1).contains("\"reflected_mass\"[0].frame \"right_hnd\" is not a frame")
            && error(1).contains("right_hand"),
        "{}",
        error(1)
    );
    assert!(error(2).contains("direction is zero"), "{}", error(2));
    assert!(error(3).contains("not 3 numbers"), "{}", error(3));
}

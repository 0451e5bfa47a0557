//! Robots with COLLADA and OBJ meshes from the command line (`sim::mesh_file::samples`
//! writes one): `dynamics --info` reads them, `package://` is looked up through
//! `--package-dir` before `ROS_PACKAGE_PATH`, the dynamics work on (and warn) when a mesh
//! cannot be read, and a run whose colliding link has such a mesh stops with one line.

use std::path::Path;
use std::process::{Command, Stdio};

use sim::mesh_file::samples::{box_collada, write_mesh_arm};

/// Exit code, stdout, stderr; `env` set in the child only.
fn safetrack(args: &[&str], env: &[(&str, &Path)]) -> (i32, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_safetrack"));
    cmd.args(args)
        .env_remove("ROS_PACKAGE_PATH")
        .stdin(Stdio::null());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().expect("start safetrack");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

fn info(out: &str) -> serde_json::Value {
    serde_json::from_str(out.trim()).expect("--info prints one JSON line")
}

#[test]
fn dynamics_info_reads_collada_and_obj_meshes_through_package_dirs() {
    let dir = tempfile::tempdir().unwrap();
    let arm = write_mesh_arm(dir.path()).unwrap();
    let urdf = arm.urdf.to_str().unwrap();
    let pkgs = arm.packages.to_str().unwrap();
    let (code, out, err) = safetrack(
        &["dynamics", "--urdf", urdf, "--package-dir", pkgs, "--info"],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "no warning: {err}");
    let i = info(&out);
    assert_eq!(
        (i["dof"].as_u64(), i["collision_shapes"].as_u64()),
        (Some(2), Some(2))
    );
    // Through ROS_PACKAGE_PATH alone (an empty and a missing entry are skipped).
    let ros = format!(":{}:{}", dir.path().join("nowhere").display(), pkgs);
    let (code, out, err) = safetrack(
        &["dynamics", "--urdf", urdf, "--info"],
        &[("ROS_PACKAGE_PATH", Path::new(&ros))],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "{err}");
    assert_eq!(info(&out)["collision_shapes"], 2);
}

#[test]
fn package_dir_comes_before_ros_package_path() {
    let dir = tempfile::tempdir().unwrap();
    let arm = write_mesh_arm(dir.path()).unwrap();
    // A second copy of the package holding only a broken upper.dae: named with
    // --package-dir it is searched first, so upper's mesh is that one and cannot be read;
    // fore.obj is not there, so it comes from ROS_PACKAGE_PATH's copy.
    let first = dir.path().join("first");
    let broken = first.join("arm_description/meshes/upper.dae");
    std::fs::create_dir_all(broken.parent().unwrap()).unwrap();
    std::fs::write(
        &broken,
        box_collada([0.1; 3], 1.0).replace("</COLLADA>", ""),
    )
    .unwrap();
    let (code, out, err) = safetrack(
        &[
            "dynamics",
            "--urdf",
            arm.urdf.to_str().unwrap(),
            "--package-dir",
            first.to_str().unwrap(),
            "--info",
        ],
        &[("ROS_PACKAGE_PATH", &arm.packages)],
    );
    assert_eq!(code, 0, "the dynamics need no mesh: {err}");
    assert_eq!(info(&out)["collision_shapes"], 1, "fore only");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line for the one broken file: {err}");
    for part in [
        "warning: ",
        "link \"upper\" visual, link \"upper\" collision",
        &broken.display().to_string(),
        "not a readable COLLADA file",
        "STL, OBJ and COLLADA",
    ] {
        assert!(lines[0].contains(part), "lacks {part:?}: {err}");
    }
}

#[test]
fn the_dynamics_answer_without_the_meshes_and_say_where_they_looked() {
    let dir = tempfile::tempdir().unwrap();
    let arm = write_mesh_arm(dir.path()).unwrap();
    std::fs::remove_dir_all(&arm.packages).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(["dynamics", "--urdf", arm.urdf.to_str().unwrap()])
        .env_remove("ROS_PACKAGE_PATH")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write as _;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"{\"q\": [0.1, 0.2]}\n")
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    );
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let answer: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(answer["mass_matrix"].as_array().unwrap().len(), 2);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 2, "one line per mesh file: {stderr}");
    assert!(lines[0].contains("package://arm_description/meshes/upper.dae\" not found"));
    assert!(
        lines[0].contains("a folder arm_description at or above"),
        "{stderr}"
    );
    assert!(lines[1].contains("fore.obj"), "{stderr}");
}

#[test]
fn a_run_with_an_unreadable_collision_mesh_stops_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let arm = write_mesh_arm(dir.path()).unwrap();
    let fore = arm.packages.join("arm_description/meshes/fore.obj");
    std::fs::write(&fore, "f 1 2 3\n").unwrap();
    let scenario = dir.path().join("arm.toml");
    std::fs::write(
        &scenario,
        format!(
            "[robot]\nurdf = \"{}\"\n[trajectory]\nq0 = [0.0, 0.0]\nq1 = [0.1, 0.0]\n\
             [contact]\nframe = \"tip\"\n[obstacle]\nenabled = false\n[simulation]\nduration = 0.1\n\
             [[obstacles]]\nname = \"ball\"\nshape = \"sphere\"\nradius = 0.05\nposition = [5.0, 0.0, 0.0]\n",
            arm.urdf.display()
        ),
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let (code, _, err) = safetrack(
        &[
            "run",
            "--scenario",
            scenario.to_str().unwrap(),
            "--package-dir",
            arm.packages.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(code, 2, "bad input: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "arm.toml",
        "collision.links: link \"fore\"",
        &fore.display().to_string(),
        "STL, OBJ and COLLADA",
        "leave the link out of collision.links",
    ] {
        assert!(err.contains(part), "lacks {part:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

//! The dynamics crate against Pinocchio, an independent implementation.
//!
//! `tools/oracle/make_fixtures.py` wrote `tests/fixtures/*.json` with Pinocchio: for each
//! model (the head-less reference Sawyer and the test trees in `tests/models/`) ~20 random
//! states and Pinocchio's rnea, crba, gravity, C(q,v)v, aba, Coriolis matrix, energies,
//! every link frame's pose and one world-aligned frame Jacobian. Pinocchio orders joints
//! its own way (children by name), so everything is mapped by joint name. The reference
//! Sawyer's file is not in the repository (`urdf` is null): its fixture is checked through
//! the equivalent `builtin:sawyer` (`same_as`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use dynamics::*;
use nalgebra::{DMatrix, Matrix6xX, Vector3};
use serde_json::Value;

/// Agreement asked for, relative to the magnitude of each quantity (absolute below 1).
const TOL: f64 = 1e-9;

/// Fixtures that must be there (more may be added).
const EXPECTED: [&str; 4] = [
    "sawyer_no_head",
    "two_arm",
    "prismatic_axes",
    "fixed_masses",
];

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fixture_files() -> Vec<PathBuf> {
    let dir = crate_dir().join("tests/fixtures");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(
        !files.is_empty(),
        "no Pinocchio fixtures in {}: run `python3 tools/oracle/make_fixtures.py`",
        dir.display()
    );
    files
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(vector).collect()
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_str().expect("a string").to_string())
        .collect()
}

/// Collects the largest error of every quantity and every disagreement.
#[derive(Default)]
struct Report {
    worst: BTreeMap<String, f64>,
    failures: Vec<String>,
}

impl Report {
    /// Compares `ours` with Pinocchio's `theirs`, element by element, relative to the
    /// largest magnitude of the quantity.
    fn check(&mut self, model: &str, state: usize, what: &str, ours: &[f64], theirs: &[f64]) {
        assert_eq!(ours.len(), theirs.len(), "{what} of {model}: lengths");
        let scale = theirs.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let mut worst = 0.0f64;
        let mut at = 0;
        for (i, (a, b)) in ours.iter().zip(theirs).enumerate() {
            let e = (a - b).abs() / scale;
            if e > worst || e.is_nan() {
                worst = if e.is_nan() { f64::INFINITY } else { e };
                at = i;
            }
        }
        let entry = self
            .worst
            .entry(format!("{model:<36} {what}"))
            .or_insert(0.0);
        *entry = entry.max(worst);
        if worst > TOL {
            self.failures.push(format!(
                "{what} of {model}, state {state}, element {at}: ours {} vs Pinocchio {} (relative error {worst:.3e}, scale {scale:.3e})",
                ours[at], theirs[at]
            ));
        }
    }
}

/// One fixture against one model description.
fn check_fixture(fixture: &Value, spec: &str, report: &mut Report) -> usize {
    let name = fixture["model"].as_str().unwrap();
    let mut model = Model::load(spec).unwrap_or_else(|e| panic!("{name}: loading {spec}: {e}"));
    for body in strings(&fixture["remove_bodies"]) {
        model.remove_body(&body).unwrap();
    }
    let g = vector(&fixture["gravity"]);
    model.set_gravity(Vector3::new(g[0], g[1], g[2]));
    let n = model.dof();

    // perm[k] = our index of Pinocchio's joint k.
    let pin_joints = strings(&fixture["joint_names"]);
    let ours: Vec<&str> = model.joint_names();
    let mut sorted_pin = pin_joints.clone();
    sorted_pin.sort();
    let mut sorted_ours: Vec<String> = ours.iter().map(|s| s.to_string()).collect();
    sorted_ours.sort();
    assert_eq!(sorted_ours, sorted_pin, "{name} ({spec}): joint names");
    let perm: Vec<usize> = pin_joints
        .iter()
        .map(|j| ours.iter().position(|o| o == j).unwrap())
        .collect();
    let to_ours = |x: &[f64]| -> Vec<f64> {
        let mut y = vec![0.0; n];
        for (k, &p) in perm.iter().enumerate() {
            y[p] = x[k];
        }
        y
    };
    let to_pin = |x: &[f64]| -> Vec<f64> { perm.iter().map(|&p| x[p]).collect() };
    let mat_to_pin = |m: &DMatrix<f64>| -> Vec<f64> {
        let mut out = Vec::with_capacity(n * n);
        for &pi in &perm {
            for &pj in &perm {
                out.push(m[(pi, pj)]);
            }
        }
        out
    };
    let flat = |m: Vec<Vec<f64>>| -> Vec<f64> { m.into_iter().flatten().collect() };

    let frames = strings(&fixture["frame_names"]);
    let frame_ids: Vec<FrameId> = frames
        .iter()
        .map(|f| {
            model
                .frame_id(f)
                .unwrap_or_else(|| panic!("{name} ({spec}): no frame {f}"))
        })
        .collect();
    let jac_name = fixture["jacobian_frame"].as_str().unwrap();
    let jac_frame = model.frame_id(jac_name).unwrap();

    let mut data = Data::new(&model);
    let mut jac = Matrix6xX::zeros(n);
    let states = fixture["states"].as_array().unwrap();
    assert!(!states.is_empty(), "{name}: no states");
    for (s, state) in states.iter().enumerate() {
        let label = format!("{name} ({})", spec.rsplit('/').next().unwrap());
        let q = to_ours(&vector(&state["q"]));
        let v = to_ours(&vector(&state["v"]));
        let a = to_ours(&vector(&state["a"]));
        let tau = to_ours(&vector(&state["tau"]));

        let id = inverse_dynamics(&model, &mut data, &q, &v, &a, None);
        report.check(
            &label,
            s,
            "inverse_dynamics",
            &to_pin(id.as_slice()),
            &vector(&state["inverse_dynamics"]),
        );
        let m = mass_matrix(&model, &mut data, &q).clone();
        report.check(
            &label,
            s,
            "mass_matrix",
            &mat_to_pin(&m),
            &flat(matrix(&state["mass_matrix"])),
        );
        let gt = gravity_torque(&model, &mut data, &q);
        report.check(
            &label,
            s,
            "gravity_torque",
            &to_pin(gt.as_slice()),
            &vector(&state["gravity_torque"]),
        );
        let vp = velocity_product(&model, &mut data, &q, &v);
        report.check(
            &label,
            s,
            "velocity_product",
            &to_pin(vp.as_slice()),
            &vector(&state["velocity_product"]),
        );
        let fd = forward_dynamics(&model, &mut data, &q, &v, &tau, None);
        report.check(
            &label,
            s,
            "forward_dynamics",
            &to_pin(fd.as_slice()),
            &vector(&state["forward_dynamics"]),
        );
        let c = coriolis_matrix(&model, &mut data, &q, &v).clone();
        report.check(
            &label,
            s,
            "coriolis_matrix",
            &mat_to_pin(&c),
            &flat(matrix(&state["coriolis_matrix"])),
        );
        let ke = kinetic_energy(&model, &mut data, &q, &v);
        report.check(
            &label,
            s,
            "kinetic_energy",
            &[ke],
            &[state["kinetic_energy"].as_f64().unwrap()],
        );
        let pe = potential_energy(&model, &mut data, &q);
        report.check(
            &label,
            s,
            "potential_energy",
            &[pe],
            &[state["potential_energy"].as_f64().unwrap()],
        );

        forward_kinematics(&model, &mut data, &q);
        for (frame, &id) in frames.iter().zip(&frame_ids) {
            let pose = frame_transform(&model, &data, id);
            let expected = &state["frames"][frame.as_str()];
            report.check(
                &label,
                s,
                "frame translation",
                pose.translation.as_slice(),
                &vector(&expected["translation"]),
            );
            let rotation: Vec<f64> = (0..3)
                .flat_map(|i| (0..3).map(move |j| (i, j)))
                .map(|(i, j)| pose.rotation[(i, j)])
                .collect();
            report.check(
                &label,
                s,
                "frame rotation",
                &rotation,
                &flat(matrix(&expected["rotation"])),
            );
        }

        frame_jacobian(
            &model,
            &mut data,
            &q,
            jac_frame,
            &Vector3::zeros(),
            &mut jac,
        );
        let expected = matrix(&state["jacobian"]);
        let mut ours_j = Vec::new();
        let mut theirs_j = Vec::new();
        for (r, row) in expected.iter().enumerate() {
            for (k, &p) in perm.iter().enumerate() {
                ours_j.push(jac[(r, p)]);
                theirs_j.push(row[k]);
            }
        }
        report.check(&label, s, "frame_jacobian", &ours_j, &theirs_j);
    }
    states.len()
}

fn run(specs_of: impl Fn(&Value) -> Vec<String>) {
    let mut report = Report::default();
    let mut seen = Vec::new();
    let mut checked = 0;
    for path in fixture_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        let fixture: Value = serde_json::from_str(&text)
            .unwrap_or_else(|e| panic!("{}: not JSON: {e}", path.display()));
        seen.push(fixture["model"].as_str().unwrap().to_string());
        for spec in specs_of(&fixture) {
            checked += check_fixture(&fixture, &spec, &mut report);
        }
    }
    for name in EXPECTED {
        assert!(
            seen.iter().any(|s| s == name),
            "fixture {name}.json is missing: run `python3 tools/oracle/make_fixtures.py`"
        );
    }
    assert!(checked > 0, "no state was checked");
    eprintln!("{checked} states checked; largest relative errors:");
    for (what, e) in &report.worst {
        eprintln!("  {what:<56} {e:.2e}");
    }
    assert!(
        report.failures.is_empty(),
        "{} disagreements with Pinocchio (tolerance {TOL:e}):\n{}",
        report.failures.len(),
        report.failures.join("\n")
    );
}

/// The fixture's URDF when it is in the repository (paths relative to its root).
fn urdf_path(fixture: &Value) -> Option<String> {
    let repo = crate_dir().join("../..");
    let path = Path::new(fixture["urdf"].as_str()?);
    Some(repo.join(path).display().to_string())
}

#[test]
fn dynamics_agree_with_pinocchio_on_every_fixture() {
    // Every fixture is checked against its own URDF, or an equivalent one.
    run(|f| urdf_path(f).map_or_else(|| strings(&f["same_as"]), |p| vec![p]));
}

#[test]
fn equivalent_descriptions_agree_with_pinocchio_too() {
    // builtin:sawyer must give the reference Sawyer's answers.
    run(|f| strings(&f["same_as"]));
}

#[test]
fn every_fixture_has_a_model_in_the_repository() {
    for path in fixture_files() {
        let fixture: Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let specs = urdf_path(&fixture)
            .into_iter()
            .chain(strings(&fixture["same_as"]));
        assert!(
            specs.count() > 0,
            "{}: nothing to check it against",
            path.display()
        );
    }
}

#[test]
fn the_check_would_catch_a_wrong_model() {
    // The comparison is not vacuous: a 1 % heavier link breaks it.
    let path = crate_dir().join("tests/fixtures/two_arm.json");
    let fixture: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let text = std::fs::read_to_string(urdf_path(&fixture).unwrap()).unwrap();
    let heavier = text.replacen(r#"<mass value="1.4"/>"#, r#"<mass value="1.414"/>"#, 1);
    assert_ne!(text, heavier);
    let dir = std::env::temp_dir().join(format!("safetrack-oracle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("two_arm_heavier.urdf");
    std::fs::write(&file, heavier).unwrap();
    let mut report = Report::default();
    check_fixture(&fixture, &file.display().to_string(), &mut report);
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        report
            .failures
            .iter()
            .any(|f| f.starts_with("mass_matrix of")),
        "a heavier forearm went unnoticed"
    );
}

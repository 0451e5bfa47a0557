//! Shared helpers for the dynamics tests: random robots written as URDF text, so that every
//! test also goes through the importer.
#![allow(dead_code)]

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

pub struct TreeSpec {
    pub urdf: String,
    pub dof: usize,
}

fn r3(rng: &mut StdRng, s: f64) -> String {
    format!(
        "{:.6} {:.6} {:.6}",
        rng.random_range(-s..s),
        rng.random_range(-s..s),
        rng.random_range(-s..s)
    )
}

fn inertial(rng: &mut StdRng) -> String {
    // A physically valid tensor: principal moments from a random box, rotated by rpy.
    let m: f64 = rng.random_range(0.2..5.0);
    let (a, b, c): (f64, f64, f64) = (
        rng.random_range(0.05..0.4),
        rng.random_range(0.05..0.4),
        rng.random_range(0.05..0.4),
    );
    let ixx = m * (b * b + c * c) / 12.0;
    let iyy = m * (a * a + c * c) / 12.0;
    let izz = m * (a * a + b * b) / 12.0;
    // Small off-diagonal terms keep it positive definite.
    let ixy = 0.1 * ixx.min(iyy) * rng.random_range(-1.0..1.0);
    let ixz = 0.1 * ixx.min(izz) * rng.random_range(-1.0..1.0);
    let iyz = 0.1 * iyy.min(izz) * rng.random_range(-1.0..1.0);
    format!(
        r#"<inertial><origin xyz="{}" rpy="{}"/><mass value="{m:.6}"/><inertia ixx="{ixx:.8}" ixy="{ixy:.8}" ixz="{ixz:.8}" iyy="{iyy:.8}" iyz="{iyz:.8}" izz="{izz:.8}"/></inertial>"#,
        r3(rng, 0.2),
        r3(rng, 3.0)
    )
}

/// A random fixed-base tree: `n` moving joints (revolute, continuous, prismatic about
/// arbitrary axes), branching when `branching`, with extra fixed links carrying mass.
pub fn random_tree(seed: u64, n: usize, branching: bool) -> TreeSpec {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut links = vec![r#"<link name="base"/>"#.to_string()];
    let mut joints = Vec::new();
    let mut names = vec!["base".to_string()];
    for i in 0..n {
        let parent = if i == 0 || !branching {
            names.last().unwrap().clone()
        } else {
            // Any earlier moving link.
            format!("l{}", rng.random_range(0..i))
        };
        let name = format!("l{i}");
        links.push(format!(
            r#"<link name="{name}">{}</link>"#,
            inertial(&mut rng)
        ));
        let kind = match rng.random_range(0..5) {
            0 => "prismatic",
            1 => "continuous",
            _ => "revolute",
        };
        let mut axis = r3(&mut rng, 1.0);
        if rng.random_bool(0.3) {
            axis = ["1 0 0", "0 1 0", "0 0 1", "0 0 -1"][rng.random_range(0..4)].to_string();
        }
        joints.push(format!(
            r#"<joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="{name}"/><origin xyz="{}" rpy="{}"/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>"#,
            r3(&mut rng, 0.4),
            r3(&mut rng, 3.0)
        ));
        names.push(name.clone());
        if rng.random_bool(0.4) {
            let fixed = format!("f{i}");
            links.push(format!(
                r#"<link name="{fixed}">{}</link>"#,
                inertial(&mut rng)
            ));
            joints.push(format!(
                r#"<joint name="fj{i}" type="fixed"><parent link="{name}"/><child link="{fixed}"/><origin xyz="{}" rpy="{}"/></joint>"#,
                r3(&mut rng, 0.3),
                r3(&mut rng, 3.0)
            ));
        }
    }
    let urdf = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"random{seed}\">\n{}\n{}\n</robot>\n",
        links.join("\n"),
        joints.join("\n")
    );
    TreeSpec { urdf, dof: n }
}

pub fn random_state(rng: &mut StdRng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-scale..scale)).collect()
}

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Largest absolute difference, relative to max(1, magnitude).
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = a.iter().chain(b).fold(1.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

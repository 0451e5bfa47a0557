//! Rigid-body dynamics for fixed-base robot manipulators.
//!
//! An immutable [`Model`] built once from a URDF, a preallocated [`Data`] workspace, and one
//! function per algorithm: [`forward_kinematics`], [`frame_jacobian`], [`inverse_dynamics`]
//! (RNEA), [`mass_matrix`] (CRBA), [`gravity_torque`], [`velocity_product`],
//! [`coriolis_matrix`], [`forward_dynamics`] (ABA), and the energies. After `Data::new` no
//! algorithm allocates.
//!
//! Conventions: SI units; spatial vectors (linear, angular) in the world frame about the
//! world origin; joint order is the URDF's depth-first order.

// The algorithms walk the tree by body index, reading several per-body arrays at once.
#![allow(clippy::needless_range_loop)]

mod aba;
pub mod batch;
mod coriolis;
mod crba;
mod data;
mod energy;
mod error;
mod jacobian;
pub mod jsonl;
mod kinematics;
mod lane;
mod mesh_path;
mod model;
mod padded;
mod reflected;
mod regular_file;
mod rnea;
pub mod spatial;
mod sym6;
mod urdf;
mod urdf_scan;

pub use aba::{forward_dynamics, forward_dynamics_from_placements};
pub use coriolis::{coriolis_matrix, coriolis_matrix_placed, coriolis_transpose_product_placed};
pub use crba::{mass_matrix, mass_matrix_placed};
pub use data::Data;
pub use energy::{kinetic_energy, potential_energy};
pub use error::{ErrorKind, ModelError};
pub use jacobian::{frame_jacobian, frame_jacobian_from_placements};
pub use kinematics::{
    body_placements, forward_kinematics, frame_pose_at, frame_transform, place_bodies,
    update_frames,
};
pub use lane::{sin_cos4, F64x4, Lane};
pub use mesh_path::{resolve_mesh_path, PackageSearch};
pub use model::{
    Frame, FrameId, Geometry, Inertial, JointInfo, JointKind, LinkInfo, Model, Shape, MAX_DOF,
    NO_PARENT,
};
pub use reflected::{
    factor_mass_matrix, factor_mass_matrix_from_placements, factor_placed_mass_matrix,
    reflected_mass, reflected_mass_factored, reflected_masses_factored,
};
pub use regular_file::{
    open_regular_file, read_regular_file, read_regular_text, regular_file_kind, size as file_size,
    FileError,
};
pub use rnea::{
    gravity_torque, gravity_torque_placed, inverse_dynamics, inverse_dynamics_placed,
    velocity_product,
};
pub use spatial::{Inertia, Motion, Pose, Wrench};
pub use urdf::{builtin_urdf, MAX_URDF_BYTES};

/// Up to three names closest to `name` (edit distance), for "did you mean" hints.
pub fn nearest_names<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Vec<String> {
    let len = name.chars().count();
    // Typos of long names are not worth a quadratic edit distance.
    if len > 256 {
        return Vec::new();
    }
    let limit = (len / 2).max(2);
    // The distance is at least the difference in length: skip hopeless candidates cheaply.
    let mut scored: Vec<(usize, &str)> = candidates
        .filter(|c| c.len() <= 4 * (len + limit) && c.chars().count().abs_diff(len) <= limit)
        .map(|c| (edit_distance(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .collect();
    scored.sort();
    scored
        .into_iter()
        .take(3)
        .map(|(_, c)| format!("\"{}\"", error::clip(c)))
        .collect()
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = if ca == cb {
                prev
            } else {
                1 + prev.min(row[j]).min(row[j + 1])
            };
            prev = cur;
        }
    }
    row[b.len()]
}

//! Kinetic and potential energy (J).

use crate::data::Data;
use crate::kinematics::body_placements_and_inertias;
use crate::model::{Model, NO_PARENT};
use crate::spatial::Motion;

/// ½ q̇ᵀ M(q) q̇, summed body by body.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> f64 {
    body_placements_and_inertias(model, data, q);
    let mut e = 0.0;
    for i in 0..model.dof() {
        let p = model.parents[i];
        let vp = if p == NO_PARENT {
            Motion::ZERO
        } else {
            data.velocity[p]
        };
        let vi = vp + data.joint_motion[i].scale(v[i]);
        data.velocity[i] = vi;
        e += data.world_inertia[i].kinetic_energy(&vi);
    }
    e
}

/// −Σ mᵢ g · cᵢ, zero with every body's centre of mass at the world origin.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> f64 {
    body_placements_and_inertias(model, data, q);
    let g = model.gravity();
    -data.world_inertia.iter().map(|i| g.dot(&i.h)).sum::<f64>()
}

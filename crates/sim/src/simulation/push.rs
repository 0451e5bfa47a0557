//! The `[[disturbances]]` of a run: resolved against the model once, applied per tick.

use nalgebra::Vector3;

use super::Simulation;
use crate::plant::Push;
use crate::scenario::{Scenario, ScenarioError};

/// Each entry's link frame and point in it (m), for its world point in the record.
pub(super) type PushFrames = Vec<(dynamics::FrameId, Vector3<f64>)>;

/// The plant's pushes (the point moved into the body's frame once) and their link frames,
/// after checking each link is a frame a joint moves.
pub(super) fn resolve(
    sc: &Scenario,
    model: &dynamics::Model,
) -> Result<(Vec<Push>, PushFrames), ScenarioError> {
    let names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
    sc.validate_disturbance_links(&names, |name| {
        model
            .frame_id(name)
            .and_then(|f| model.frame_body(f))
            .is_some()
    })?;
    let mut pushes = Vec::new();
    let mut frames = Vec::new();
    for d in &sc.disturbances {
        let id = model.frame_id(&d.link).expect("checked above");
        let frame = &model.frames()[id];
        let local = Vector3::from(d.point);
        pushes.push(Push {
            body: frame.body.expect("checked above"),
            point: frame.placement.transform_point(&local),
            force: Vector3::zeros(),
        });
        frames.push((id, local));
    }
    Ok((pushes, frames))
}

impl Simulation {
    /// Sets the force each entry holds over the tick of t_i = `t` and records it with its
    /// world point at the state of t_i. Allocation-free; nothing without disturbances.
    pub(super) fn apply_pushes(&mut self, t: f64) {
        let n = self.scenario.disturbances.len();
        if self.record.pushes.len() != n {
            // Once per run (a reset rebuilds the record): the ticks after allocate nothing.
            self.record.pushes = vec![(Vector3::zeros(), Vector3::zeros()); n];
        }
        for (k, d) in self.scenario.disturbances.iter().enumerate() {
            let force = Vector3::from(d.force_at(t));
            self.plant.pushes_mut()[k].force = force;
            let (frame, local) = self.push_frames[k];
            let model = self.plant.model();
            let pose = dynamics::frame_pose_at(model, &mut self.reflect, self.plant.q(), frame);
            self.record.pushes[k] = (force, pose.transform_point(&local));
        }
    }
}

//! The `[[disturbances]]` of a run: resolved against the model once, applied per tick; and
//! the live push of a viewer (a spring from a grabbed point of a link to a target, as the
//! GUI's Ctrl+drag), which acts through the same entries.

use nalgebra::Vector3;

use super::Simulation;
use crate::plant::Push;
use crate::scenario::{DisturbanceSpec, ForceKeyframe, Scenario, ScenarioError};

/// Each entry's link frame and point in it (m), for its world point in the record.
pub(super) type PushFrames = Vec<(dynamics::FrameId, Vector3<f64>)>;

/// A spring from entry `entry`'s point to `target` (m, world): over each tick the entry's
/// force is `stiffness · (target − p(q_i))` (N, world), with `p(q_i)` the point's world
/// position at the tick's state, instead of its keyframes. What MuJoCo's `simulate` does
/// when a body is dragged with the mouse, without its damping: the controller holds the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grab {
    pub entry: usize,
    pub target: Vector3<f64>,
    /// N/m, ≥ 0.
    pub stiffness: f64,
}

/// The plant's pushes (the point moved into the body's frame once) and their link frames,
/// after checking each link is a frame a joint moves.
pub(super) fn resolve(
    sc: &Scenario,
    model: &dynamics::Model,
) -> Result<(Vec<Push>, PushFrames), ScenarioError> {
    check_links(sc, model)?;
    let mut pushes = Vec::new();
    let mut frames = Vec::new();
    for d in &sc.disturbances {
        let (push, frame) = resolve_one(d, model);
        pushes.push(push);
        frames.push(frame);
    }
    Ok((pushes, frames))
}

/// Every entry's link is a frame of `model` that a joint moves (the scenario's check,
/// with the model's frames).
fn check_links(sc: &Scenario, model: &dynamics::Model) -> Result<(), ScenarioError> {
    let names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
    sc.validate_disturbance_links(&names, |name| {
        model
            .frame_id(name)
            .and_then(|f| model.frame_body(f))
            .is_some()
    })
}

/// One checked entry: its plant push (no force yet) and its link frame and local point.
fn resolve_one(
    d: &DisturbanceSpec,
    model: &dynamics::Model,
) -> (Push, (dynamics::FrameId, Vector3<f64>)) {
    let id = model.frame_id(&d.link).expect("checked by the caller");
    let frame = &model.frames()[id];
    let local = Vector3::from(d.point);
    let push = Push {
        body: frame.body.expect("checked by the caller"),
        point: frame.placement.transform_point(&local),
        force: Vector3::zeros(),
    };
    (push, (id, local))
}

impl Simulation {
    /// Sets the force each entry holds over the tick of t_i = `t` and records it with its
    /// world point at the state of t_i: its keyframes' force, or for the grabbed entry the
    /// spring's. Allocation-free; nothing without disturbances.
    pub(super) fn apply_pushes(&mut self, t: f64) {
        let n = self.scenario.disturbances.len();
        if self.record.pushes.len() != n {
            // Once per run (a reset rebuilds the record): the ticks after allocate nothing.
            self.record.pushes = vec![(Vector3::zeros(), Vector3::zeros()); n];
        }
        for k in 0..n {
            let (frame, local) = self.push_frames[k];
            let at = self.point_at(frame, &local, None);
            let force = match self.grab {
                Some(g) if g.entry == k => g.stiffness * (g.target - at),
                _ => Vector3::from(self.scenario.disturbances[k].force_at(t)),
            };
            self.plant.pushes_mut()[k].force = force;
            self.record.pushes[k] = (force, at);
        }
    }

    /// Adds a `[[disturbances]]` entry at a point of `link` (m, in the link's frame) to the
    /// run, without force (one zero keyframe at t = 0), for a viewer to push it with
    /// [`Simulation::set_grab`]; returns its index. Its `push{k}_*` columns are added to
    /// the log, the rows held so far filled with no force and the point where the logged q
    /// of each row put it, as a run with the entry from the start logs them. For a run whose
    /// log is held whole (the GUI's); allocates (once per entry, not per tick).
    pub fn add_disturbance(&mut self, link: &str, point: [f64; 3]) -> Result<usize, ScenarioError> {
        let spec = DisturbanceSpec {
            link: link.to_string(),
            point,
            keyframes: vec![ForceKeyframe {
                t: 0.0,
                force: [0.0; 3],
            }],
        };
        let model = self.plant.model();
        // The scenario's own checks, on the new entry alone.
        let mut probe = self.scenario.clone();
        probe.disturbances = vec![spec.clone()];
        probe.validate_disturbances()?;
        check_links(&probe, model)?;
        let (push, (frame, local)) = resolve_one(&spec, model);
        let mut pushes = self.plant.pushes().to_vec();
        pushes.push(push);
        self.plant.set_pushes(pushes);
        self.push_frames.push((frame, local));
        self.scenario.disturbances.push(spec);
        let k = self.scenario.disturbances.len() - 1;
        if self.record.pushes.len() == k {
            let at = self.point_at(frame, &local, None);
            self.record.pushes.push((Vector3::zeros(), at));
        }
        // The rows held: the point at each row's q (the true q the tick placed it at).
        let joints: Vec<usize> = (self.log.joint_names().iter())
            .map(|j| self.log.column_index(&format!("q_{j}")).expect("q columns"))
            .collect();
        let mut q = vec![0.0; joints.len()];
        let mut log = std::mem::replace(&mut self.log, crate::Log::new(&[], 0));
        log.add_push(|row| {
            for (v, &c) in q.iter_mut().zip(&joints) {
                *v = row[c];
            }
            let at = self.point_at(frame, &local, Some(&q));
            [0.0, 0.0, 0.0, at.x, at.y, at.z]
        });
        self.log = log;
        Ok(k)
    }

    /// The world position (m) of `local` on `frame` at `q` (the plant's q when `None`).
    fn point_at(
        &mut self,
        frame: dynamics::FrameId,
        local: &Vector3<f64>,
        q: Option<&[f64]>,
    ) -> Vector3<f64> {
        let model = self.plant.model();
        let q = q.unwrap_or(self.plant.q());
        dynamics::frame_pose_at(model, &mut self.reflect, q, frame).transform_point(local)
    }

    /// Grabs an entry with a spring (or lets go with `None`) from the next tick on.
    /// Allocation-free, so a viewer may move the target every frame.
    pub fn set_grab(&mut self, grab: Option<Grab>) -> Result<(), String> {
        if let Some(g) = &grab {
            let n = self.scenario.disturbances.len();
            if g.entry >= n {
                return Err(format!(
                    "no disturbance {} to grab: the run has {n}",
                    g.entry
                ));
            }
            if !(g.stiffness.is_finite() && g.stiffness >= 0.0) {
                return Err(format!(
                    "a grab's stiffness is {} N/m, must be finite and >= 0",
                    g.stiffness
                ));
            }
            if !g.target.iter().all(|x| x.is_finite()) {
                return Err("a grab's target must be finite (m)".into());
            }
        }
        self.grab = grab;
        Ok(())
    }

    /// The spring a viewer holds, if any.
    pub fn grab(&self) -> Option<Grab> {
        self.grab
    }
}

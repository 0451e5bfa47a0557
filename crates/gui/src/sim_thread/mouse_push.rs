//! The loop's side of the mouse push (issue 23, New): a Ctrl+drag grabs a point of a link
//! and pulls it with a spring towards the pointer. Each grab becomes a `[[disturbances]]`
//! entry of the running loop (`sim::Simulation::add_disturbance`, so the log has its
//! `push{k}_*` columns); while held, the spring's force of every tick is kept as a keyframe
//! at the tick's time, so Export writes the entry with the force each tick had and
//! `safetrack run` replays it exactly.

use sim::scenario::{DisturbanceSpec, ForceKeyframe};

use super::worker::Worker;
use super::{Notice, Vector3};

/// Most grabs one run takes (each adds six log columns); a reset starts over.
pub const MAX_GRABS: usize = 16;

/// The grabs of the current run: their entries as Export writes them.
#[derive(Clone, Debug, Default)]
pub(super) struct MousePushes {
    /// Per grab: the loop's entry index and the entry (link, point, keyframes so far).
    pub entries: Vec<(usize, DisturbanceSpec)>,
    /// The grab held now (an index into `entries`).
    pub held: Option<usize>,
}

impl MousePushes {
    /// After a reset of the same loop: the entries stay (the log keeps their columns), with
    /// no force yet.
    pub fn restart(&mut self) {
        for (_, d) in &mut self.entries {
            d.keyframes.clear();
        }
        self.held = None;
    }

    /// Appends the force (N, world) of the tick at `t` (s) to the held grab's keyframes.
    /// Three equal forces in a row keep only the outer two: between equal keyframes the
    /// interpolation gives that force exactly, so the replay is unchanged.
    pub fn keep(&mut self, t: f64, force: Vector3<f64>) {
        let Some((_, d)) = self.held.and_then(|i| self.entries.get_mut(i)) else {
            return;
        };
        let force = [force.x, force.y, force.z];
        let k = &mut d.keyframes;
        if k.last().is_some_and(|last| last.t >= t) {
            // A tick that did not run (a stopped loop) repeats the last record.
            return;
        }
        if k.len() >= 2 && k[k.len() - 1].force == force && k[k.len() - 2].force == force {
            k.last_mut().expect("two keyframes").t = t;
        } else {
            k.push(ForceKeyframe { t, force });
        }
    }

    /// The entries for the exported scenario: one without force yet (grabbed after a reset
    /// of its run) gets a zero keyframe at t = 0, which acts as none.
    pub fn exported(&self) -> impl Iterator<Item = DisturbanceSpec> + '_ {
        self.entries.iter().map(|(_, d)| {
            let mut d = d.clone();
            if d.keyframes.is_empty() {
                d.keyframes.push(ForceKeyframe {
                    t: 0.0,
                    force: [0.0; 3],
                });
            }
            d
        })
    }
}

impl Worker {
    /// Starts a grab at `point` of `link` (m, the link's frame) pulled towards `target`
    /// (m, world) with `stiffness` (N/m). One clear notice when refused.
    pub(super) fn grab(
        &mut self,
        link: String,
        point: [f64; 3],
        target: Vector3<f64>,
        stiffness: f64,
    ) {
        self.release();
        let Some(sim) = self.sim.as_mut() else {
            return;
        };
        if sim.finished() {
            self.notices.push(Notice::Error(
                "the run has finished: extend or reset it to push the arm".into(),
            ));
            return;
        }
        if self.mouse.entries.len() >= MAX_GRABS {
            self.notices.push(Notice::Error(format!(
                "{MAX_GRABS} pushes in one run is the most: reset to push again"
            )));
            return;
        }
        let entry = match sim.add_disturbance(&link, point) {
            Ok(k) => k,
            Err(e) => {
                self.notices
                    .push(Notice::Error(format!("push refused: {e}")));
                return;
            }
        };
        let spec = DisturbanceSpec {
            link,
            point,
            keyframes: Vec::new(),
        };
        self.mouse.entries.push((entry, spec));
        self.mouse.held = Some(self.mouse.entries.len() - 1);
        self.move_grab(target, stiffness);
    }

    /// Moves the held grab's target (m, world) and stiffness (N/m).
    pub(super) fn move_grab(&mut self, target: Vector3<f64>, stiffness: f64) {
        let (Some(i), Some(sim)) = (self.mouse.held, self.sim.as_mut()) else {
            return;
        };
        let entry = self.mouse.entries[i].0;
        let grab = sim::Grab {
            entry,
            target,
            stiffness,
        };
        if let Err(e) = sim.set_grab(Some(grab)) {
            self.notices
                .push(Notice::Error(format!("push refused: {e}")));
            self.release();
        }
    }

    pub(super) fn release(&mut self) {
        self.mouse.held = None;
        if let Some(sim) = self.sim.as_mut() {
            let _ = sim.set_grab(None);
        }
    }

    /// After a tick: the held grab's force of that tick, for the export.
    pub(super) fn keep_grab_force(&mut self) {
        let (Some(i), Some(sim)) = (self.mouse.held, self.sim.as_ref()) else {
            return;
        };
        let r = sim.record();
        if let Some(&(force, _)) = r.pushes.get(self.mouse.entries[i].0) {
            self.mouse.keep(r.t, force);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_forces_keep_their_outer_keyframes_only() {
        let mut m = MousePushes {
            entries: vec![(
                0,
                DisturbanceSpec {
                    link: "right_l4".into(),
                    point: [0.0; 3],
                    keyframes: Vec::new(),
                },
            )],
            held: Some(0),
        };
        let f = |x| Vector3::new(x, 0.0, 0.0);
        for (i, x) in [1.0, 2.0, 2.0, 2.0, 2.0, 3.0].into_iter().enumerate() {
            m.keep(i as f64 * 1e-3, f(x));
        }
        let t: Vec<f64> = m.entries[0].1.keyframes.iter().map(|k| k.t).collect();
        assert_eq!(t, vec![0.0, 1e-3, 4e-3, 5e-3]);
        let d = &m.entries[0].1;
        // The ticks in between get exactly the held force.
        for i in 1..5 {
            assert_eq!(d.force_at(i as f64 * 1e-3)[0], 2.0);
        }
        m.held = None;
        m.keep(6e-3, f(9.0));
        assert_eq!(
            m.entries[0].1.keyframes.len(),
            4,
            "nothing kept when not held"
        );
        m.restart();
        let exported: Vec<_> = m.exported().collect();
        assert_eq!(exported[0].keyframes.len(), 1);
        assert_eq!(exported[0].force_at(0.0), [0.0; 3]);
    }
}

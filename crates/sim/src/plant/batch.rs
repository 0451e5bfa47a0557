//! Up to four plants of one robot advanced in lockstep (a sweep's cases, see
//! [`crate::simulation::run_lockstep`]): each integrator stage places the bodies and runs
//! ABA for every lane in one batched kernel call ([`dynamics::batch`]). The contacts,
//! pushes, friction and free obstacles stay each plant's own scalar code, reading its lane
//! of the placements in place; where every lane's only contact is its hand sphere's (the
//! seed's case), the four hands' contacts and the integrator run in lanes too. The stage
//! arithmetic is [`Plant::advance`]'s, lane by lane, so each plant ends where it would have
//! alone, to the bit.

use dynamics::{Data, F64x4, Lane, Model};

use super::Plant;
use crate::collision::{HandLane, HandWall, LaneOf};
use crate::integrator::Stepper;
use crate::scene::Scene;

/// States per batched kernel call.
pub const LANES: usize = 4;

/// One plant of a batch, with what acts on it over the period.
pub struct PlantLane<'a> {
    pub plant: &'a mut Plant,
    pub scene: &'a Scene,
    /// The command held over the period (N·m).
    pub u: &'a [f64],
}

/// The batched kernels' workspace for one robot: its model and the lanes' packed state.
#[derive(Clone, Debug)]
pub struct PlantBatch {
    model: Model,
    data: Data<F64x4>,
    /// The lanes' joint state: each step's start in the hand-only path
    /// ([`PlantBatch::advance_hands`]), each stage's otherwise.
    q: Vec<F64x4>,
    v: Vec<F64x4>,
    tau: Vec<F64x4>,
    /// The integrator in lanes (the hand-only path).
    stepper: Stepper<F64x4>,
}

impl PlantBatch {
    /// A batch for plants of `plant`'s robot.
    pub fn new(plant: &Plant) -> Self {
        let model = plant.model.clone();
        let n = model.dof();
        Self {
            data: Data::new(&model),
            q: vec![F64x4::default(); n],
            v: vec![F64x4::default(); n],
            tau: vec![F64x4::default(); n],
            stepper: Stepper::new(plant.stepper.kind(), n),
            model,
        }
    }

    /// Whether `plant` can be a lane of this batch: the same robot dynamics, integrator
    /// and steps per period.
    pub fn fits(&self, plant: &Plant, first: &Plant) -> bool {
        self.model.same_dynamics(&plant.model)
            && plant.stepper.kind() == first.stepper.kind()
            && plant.substeps == first.substeps
    }

    /// [`Plant::advance`] for each lane (the `Some` entries, a prefix of 1 to [`LANES`],
    /// each one that [`PlantBatch::fits`] the first), over the same period `dt` (s).
    /// Allocates nothing.
    pub fn advance(&mut self, lanes: &mut [Option<PlantLane<'_>>; LANES], dt: f64) {
        let m = lanes.iter().take_while(|l| l.is_some()).count();
        assert!(
            m > 0 && lanes[m..].iter().all(Option::is_none),
            "the lanes are a prefix of 1 to {LANES} plants"
        );
        let substeps = lanes[0].as_ref().expect("checked").plant.substeps;
        let h = dt / f64::from(substeps);
        // Whether every lane's stage forces are its hand sphere's alone, on one body.
        let body = lanes[0].as_ref().and_then(|l| l.plant.hand_only());
        let hand_only =
            body.is_some() && (lanes.iter().flatten()).all(|l| l.plant.hand_only() == body);
        let mut t0 = [0.0; LANES];
        for (k, l) in lanes.iter_mut().flatten().enumerate() {
            t0[k] = l.plant.begin_advance();
        }
        if hand_only {
            self.advance_hands(lanes, substeps, h, &t0);
        } else {
            self.advance_each(lanes, substeps, h, &t0);
        }
        for (k, l) in lanes.iter_mut().flatten().enumerate() {
            l.plant.end_advance(t0[k], dt);
        }
    }

    /// The substeps of [`PlantBatch::advance`] when every lane's only contact is its hand
    /// sphere's (no free obstacle either): the integrator, the hands' contacts and the
    /// dynamics all in lanes, each plant's joint state packed once per period; per plant
    /// only the friction and the period's means.
    fn advance_hands(
        &mut self,
        lanes: &mut [Option<PlantLane<'_>>; LANES],
        substeps: u32,
        h: f64,
        t0: &[f64; LANES],
    ) {
        let kind = lanes[0].as_ref().expect("checked").plant.stepper.kind();
        self.stepper.set_kind(kind);
        let Self {
            model,
            data,
            q,
            v,
            tau,
            stepper,
        } = self;
        pack(q, lanes, |p| &p.q);
        pack(v, lanes, |p| &p.v);
        for step in 0..substeps {
            for s in 0..stepper.stages() {
                let c = stepper.prepare_stage(s, h, q, v);
                let (qs, vs, _) = stepper.stage(s);
                dynamics::batch::body_placements_x4(model, data, qs);
                let ts = |k: usize| t0[k] + f64::from(step) * h + c * h;
                let mut it = lanes.iter_mut().flatten().enumerate();
                let mut hands: [Option<HandLane<'_>>; LANES] = std::array::from_fn(|_| {
                    it.next().map(|(k, l)| {
                        // The friction reads the stage velocity from the plant's stepper.
                        if l.plant.has_friction {
                            l.plant.stepper.set_stage_velocity(vs, k);
                        }
                        l.plant.hand_lane(s, ts(k), l.scene)
                    })
                });
                let forces = HandWall::evaluate_lanes(model, data, vs, &mut hands);
                for (k, l) in lanes.iter_mut().flatten().enumerate() {
                    l.plant.world.set_hand_force(forces[k]);
                    l.plant.end_stage_forces(s, l.u);
                }
                pack(tau, lanes, |p| &p.tau);
                let (_, vs, acc) = stepper.stage(s);
                let a = dynamics::batch::forward_dynamics_from_placements_x4(model, data, vs, tau);
                acc.copy_from_slice(a.as_slice());
            }
            stepper.finish(h, q, v);
        }
        for (k, l) in lanes.iter_mut().flatten().enumerate() {
            let p = &mut *l.plant;
            for i in 0..q.len() {
                p.q[i] = q[i].lane(k);
                p.v[i] = v[i].lane(k);
            }
        }
    }

    /// The substeps of [`PlantBatch::advance`] in general: each plant's integrator, its
    /// contacts (reading its lane of the placements) and the dynamics in lanes.
    fn advance_each(
        &mut self,
        lanes: &mut [Option<PlantLane<'_>>; LANES],
        substeps: u32,
        h: f64,
        t0: &[f64; LANES],
    ) {
        let n = self.model.dof();
        let stages = lanes[0].as_ref().expect("checked").plant.stepper.stages();
        for step in 0..substeps {
            for s in 0..stages {
                let mut c = 0.0;
                for l in lanes.iter_mut().flatten() {
                    let p = &mut *l.plant;
                    c = p.stepper.prepare_stage(s, h, &p.q, &p.v);
                }
                pack(&mut self.q, lanes, |p| p.stepper.stage_state().0);
                dynamics::batch::body_placements_x4(&self.model, &mut self.data, &self.q);
                pack(&mut self.v, lanes, |p| p.stepper.stage_state().1);
                let ts = |k: usize| t0[k] + f64::from(step) * h + c * h;
                for (k, l) in lanes.iter_mut().flatten().enumerate() {
                    // The contacts read the lane in place (see `collision::Placed`).
                    let lane = LaneOf {
                        data: &self.data,
                        k,
                    };
                    (l.plant).stage_forces(ts(k), s, l.u, l.scene, Some(lane));
                }
                pack(&mut self.tau, lanes, |p| &p.tau);
                let a = dynamics::batch::forward_dynamics_from_placements_x4(
                    &self.model,
                    &mut self.data,
                    &self.v,
                    &self.tau,
                );
                for (k, l) in lanes.iter_mut().flatten().enumerate() {
                    let acc = l.plant.stepper.stage(s).2;
                    for i in 0..n {
                        acc[i] = a[i].lane(k);
                    }
                }
            }
            for l in lanes.iter_mut().flatten() {
                let p = &mut *l.plant;
                p.stepper.finish(h, &mut p.q, &mut p.v);
            }
        }
    }
}

/// Joint i of lane k into `out[i]`'s lane k, from `get`'s slice of each plant (its first
/// `out.len()` entries: the robot's joints); a lane with no plant repeats lane 0 (its result
/// is not read). Each lane vector is built whole and stored once: four scalar stores into
/// it, read back as one vector, stalled on store forwarding.
fn pack(out: &mut [F64x4], lanes: &[Option<PlantLane<'_>>; LANES], get: impl Fn(&Plant) -> &[f64]) {
    let first = &*lanes[0].as_ref().expect("lane 0 is a plant").plant;
    let from: [&[f64]; LANES] =
        std::array::from_fn(|k| get(lanes[k].as_ref().map_or(first, |l| &*l.plant)));
    for (i, o) in out.iter_mut().enumerate() {
        *o = F64x4([from[0][i], from[1][i], from[2][i], from[3][i]]);
    }
}

//! Several simulations run tick by tick in lockstep, their plants advanced together by
//! [`PlantBatch`]: a sweep's cases that share a robot cost the batched kernels' time
//! instead of each its own. Every tick of each simulation is the one [`Simulation::tick`]
//! makes (the control, the record and the log are each simulation's own code; the plant's
//! stage arithmetic is the same lane by lane), so each run ends as it would alone, to the
//! bit.

use std::time::Instant;

use super::{RunState, Simulation};
use crate::plant::{PlantBatch, PlantLane, LANES};

/// Runs each of `sims` (at most [`LANES`]) to its end or divergence; `after_tick(k, sim)`
/// sees simulation k after each of its ticks. Those whose plant fits the first's batch
/// (the same robot dynamics, integrator, steps and control period) advance in lockstep;
/// any other runs alone after them. Each simulation's `wall_time_s` is its share of the
/// lockstep loop's time (a tick's time over the simulations it advanced).
pub fn run_lockstep(
    sims: &mut [Simulation],
    mut after_tick: impl FnMut(usize, &Simulation),
) -> Lockstep {
    assert!(
        sims.len() <= LANES,
        "at most {LANES} simulations in lockstep"
    );
    let mut done = Lockstep::default();
    let Some(first) = sims.first() else {
        return done;
    };
    let mut batch = PlantBatch::new(&first.plant);
    let mut fits = [false; LANES];
    for (k, sim) in sims.iter().enumerate() {
        fits[k] = batch.fits(&sim.plant, &first.plant) && sim.dt == first.dt;
    }
    let dt = first.dt;
    loop {
        let start = Instant::now();
        let mut ran = [false; LANES];
        for (k, sim) in sims.iter_mut().enumerate() {
            ran[k] = fits[k] && sim.begin_tick();
        }
        let count = ran.iter().filter(|r| **r).count();
        if count == 0 {
            break;
        }
        {
            let mut it = sims
                .iter_mut()
                .zip(ran)
                .filter(|(_, r)| *r)
                .map(|(sim, _)| PlantLane {
                    plant: &mut sim.plant,
                    scene: &sim.scene,
                    u: &sim.signals.u,
                });
            let mut lanes: [Option<PlantLane<'_>>; LANES] = std::array::from_fn(|_| it.next());
            if count == 1 {
                let l = lanes[0].take().expect("one lane");
                l.plant.advance(l.u, dt, l.scene);
                done.alone += 1;
            } else {
                batch.advance(&mut lanes, dt);
                done.batched += count;
            }
        }
        for (k, sim) in sims.iter_mut().enumerate().filter(|(k, _)| ran[*k]) {
            sim.end_tick();
            after_tick(k, sim);
        }
        let share = start.elapsed().as_secs_f64() / count as f64;
        for (sim, _) in sims.iter_mut().zip(ran).filter(|(_, r)| *r) {
            sim.stats.wall_time_s += share;
        }
    }
    for (k, sim) in sims.iter_mut().enumerate().filter(|(k, _)| !fits[*k]) {
        while sim.state == RunState::Running {
            sim.run_for(1);
            after_tick(k, sim);
            done.alone += 1;
        }
    }
    done
}

/// What [`run_lockstep`] did: ticks whose plant advanced in a batch of two or more, and
/// ticks advanced alone (a lane left on its own, or one that did not fit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Lockstep {
    pub batched: usize,
    pub alone: usize,
}

//! Timings for `safetrack bench`: `plant_step_ns` (one RK4 step of 0.1 ms of the seed arm
//! pressing on the wall) and `control_tick_ns` (estimate, scaling, desired motion, τ̂ and
//! the computed-torque controller). Best of several passes, to shrink the noise of a
//! shared machine.

use std::hint::black_box;
use std::time::Instant;

use crate::plant::{PlantBatch, PlantLane, LANES};
use crate::scenario::Scenario;
use crate::simulation::{SimError, Simulation};

/// Nanoseconds per call: the best of `passes` passes of `calls` calls each.
pub fn best_of(passes: usize, calls: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..passes {
        let start = Instant::now();
        for _ in 0..calls {
            f();
        }
        best = best.min(start.elapsed().as_nanos() as f64 / calls as f64);
    }
    best
}

/// A seed simulation (scaling off) run to t = 2 s, where the hand presses on the wall.
fn pressing() -> Result<Simulation, SimError> {
    pressing_with(&["scaling.enabled=false"])
}

/// The seed with `sets` applied, run to t = 2 s (in contact, the reaction engaged).
fn pressing_with(sets: &[&str]) -> Result<Simulation, SimError> {
    let mut sc = Scenario::seed();
    for set in sets {
        sc.apply_set(set)?;
    }
    let mut sim = Simulation::new(&sc)?;
    sim.set_logging(false);
    while sim.time() < 2.0 {
        sim.tick();
    }
    Ok(sim)
}

/// One plant step (RK4, h = 0.1 ms, contact evaluated at all four stages), in ns.
pub fn plant_step_ns(passes: usize, calls: usize) -> Result<f64, SimError> {
    let mut sim = pressing()?;
    let u = sim.record().u.clone();
    let (plant, scene) = sim.plant_and_scene();
    let (q, v, t) = (plant.q().to_vec(), plant.v().to_vec(), plant.time());
    assert!(
        plant.sense(scene, t).in_contact,
        "the benchmark state is in contact"
    );
    let h = 1e-4;
    Ok(best_of(passes, calls, || {
        // Same contact state every call, so every call costs the same.
        plant.set_state(&q, &v, t);
        plant.step(black_box(&u), h, scene);
    }))
}

/// Whole-arm contact for `plant_step_all_links_ns`: the seed arm's every collision shape
/// against three obstacles: a person's forearm the elbow presses on (as
/// `scenarios/forearm.toml`), a table under the wrist's path, a sphere out of reach.
const ALL_LINKS: &str = r#"
[scaling]
enabled = false
[obstacle]
enabled = false
[[obstacles]]
name = "forearm"
shape = "capsule"
radius = 0.04
length = 0.3
position = [0.45, 0.15, 0.55]
rpy = [1.5707963267948966, 0.0, 0.0]
region = "lower_arm"
[[obstacles]]
name = "table"
shape = "box"
size = [0.8, 1.0, 0.1]
position = [0.8, 0.0, 0.0]
[[obstacles]]
name = "far"
shape = "sphere"
radius = 0.1
position = [0.0, 1.5, 1.0]
"#;

/// One plant step as [`plant_step_ns`] with every link's collision shapes against three
/// obstacles, one pressed on (in ns).
pub fn plant_step_all_links_ns(passes: usize, calls: usize) -> Result<f64, SimError> {
    let sc = Scenario::from_toml_str(ALL_LINKS, "bench:all_links")?;
    let mut sim = Simulation::new(&sc)?;
    sim.set_logging(false);
    while sim.time() < 2.0 {
        sim.tick();
    }
    let u = sim.record().u.clone();
    let (plant, scene) = sim.plant_and_scene();
    let (q, v, t) = (plant.q().to_vec(), plant.v().to_vec(), plant.time());
    plant.sense(scene, t);
    assert!(
        !plant
            .world()
            .expect("whole-arm contact")
            .contacts()
            .is_empty(),
        "the benchmark state is in contact"
    );
    let h = 1e-4;
    Ok(best_of(passes, calls, || {
        plant.set_state(&q, &v, t);
        plant.step(black_box(&u), h, scene);
    }))
}

/// The control part of one tick (seed estimator, linear scaling, quintic, τ̂, computed
/// torque), in ns.
pub fn control_tick_ns(passes: usize, calls: usize) -> Result<f64, SimError> {
    let mut sim = pressing()?;
    let (dt, t) = (sim.period(), sim.time());
    Ok(best_of(passes, calls, || {
        sim.control(dt, t);
    }))
}

/// Three body regions near the seed's path for [`control_tick_pfl_ns`].
const PFL_REGIONS: &str = r#"
[obstacle]
enabled = false
[pfl]
enabled = true
[[obstacles]]
name = "chest"
shape = "sphere"
radius = 0.15
position = [0.90, 0.16, 0.35]
region = "chest"
[[obstacles]]
name = "forearm"
shape = "capsule"
radius = 0.04
length = 0.3
position = [0.45, 0.15, 0.55]
rpy = [1.5707963267948966, 0.0, 0.0]
region = "lower_arm"
[[obstacles]]
name = "hand"
shape = "sphere"
radius = 0.05
position = [0.6, -0.3, 0.5]
region = "hands_fingers"
"#;

/// The control part of one tick with `[pfl]` on and three body-region obstacles near
/// the arm (every link within reach of each: the distance queries, one mass-matrix
/// factorisation and a reflected mass per pair), in ns, before the touch (t = 1 s).
pub fn control_tick_pfl_ns(passes: usize, calls: usize) -> Result<f64, SimError> {
    let sc = Scenario::from_toml_str(PFL_REGIONS, "bench:pfl")?;
    let mut sim = Simulation::new(&sc)?;
    sim.set_logging(false);
    while sim.time() < 1.0 {
        sim.tick();
    }
    let (dt, t) = (sim.period(), sim.time());
    Ok(best_of(passes, calls, || {
        sim.control(dt, t);
    }))
}

/// The control part of one tick with each reaction, in ns: the laws `linear` and
/// `second_order`, and the strategies `stop`, `reflex`, `float` once they have engaged.
pub fn control_tick_by_reaction_ns(
    passes: usize,
    calls: usize,
) -> Result<Vec<(&'static str, f64)>, SimError> {
    let cases: [(&str, &[&str]); 5] = [
        ("linear", &["scaling.law=linear"]),
        ("second_order", &["scaling.law=second_order"]),
        ("stop", &["reaction.strategy=stop"]),
        ("reflex", &["reaction.strategy=reflex"]),
        ("float", &["reaction.strategy=float"]),
    ];
    let mut out = Vec::with_capacity(cases.len());
    for (name, sets) in cases {
        let mut sim = pressing_with(sets)?;
        let (dt, t) = (sim.period(), sim.time());
        out.push((
            name,
            best_of(passes, calls, || {
                sim.control(dt, t);
            }),
        ));
    }
    Ok(out)
}

/// One plant step as [`plant_step_ns`] for four plants in lockstep ([`PlantBatch`]: the
/// placements and ABA of the four in one batched call per stage), per plant, in ns. Each
/// call advances one control period (its substeps), from the same states every time.
pub fn plant_step_batched_ns(passes: usize, calls: usize) -> Result<f64, SimError> {
    let mut sims = Vec::with_capacity(LANES);
    for law in ["second_order", "linear", "second_order", "linear"] {
        sims.push(pressing_with(&[
            "scaling.enabled=false",
            &format!("scaling.law={law}"),
        ])?);
    }
    let dt = sims[0].period();
    let substeps = sims[0].scenario().simulation.substeps;
    let us: Vec<Vec<f64>> = sims.iter().map(|s| s.record().u.clone()).collect();
    let states: Vec<_> = (sims.iter_mut())
        .map(|s| {
            let p = s.plant_and_scene().0;
            (p.q().to_vec(), p.v().to_vec(), p.time())
        })
        .collect();
    let mut batch = PlantBatch::new(sims[0].plant_and_scene().0);
    let mut parts: Vec<(&mut crate::plant::Plant, &crate::scene::Scene)> =
        sims.iter_mut().map(|s| s.plant_and_scene()).collect();
    let ns = best_of(passes, calls.div_ceil(substeps as usize), || {
        let mut it = parts
            .iter_mut()
            .zip(&us)
            .zip(&states)
            .map(|(((p, scene), u), st)| {
                p.set_state(&st.0, &st.1, st.2);
                PlantLane {
                    plant: p,
                    scene,
                    u: black_box(u.as_slice()),
                }
            });
        let mut lanes: [Option<PlantLane<'_>>; LANES] = std::array::from_fn(|_| it.next());
        batch.advance(&mut lanes, dt);
    });
    Ok(ns / (LANES as f64 * f64::from(substeps)))
}

/// Seed runs (5 s, scaling on, no logging) per second of one core: four runs one after
/// the other, and four in lockstep ([`crate::run_lockstep`]); `(alone, lockstep)`.
pub fn seed_runs_per_core_s() -> Result<(f64, f64), SimError> {
    let make = || -> Result<Simulation, SimError> {
        let mut sim = Simulation::new(&Scenario::seed())?;
        sim.set_logging(false);
        Ok(sim)
    };
    let start = Instant::now();
    for _ in 0..LANES {
        make()?.run_to_end(|_, _| {})?;
    }
    let alone = LANES as f64 / start.elapsed().as_secs_f64();
    let mut sims = (0..LANES).map(|_| make()).collect::<Result<Vec<_>, _>>()?;
    let start = Instant::now();
    crate::run_lockstep(&mut sims, |_, _| {});
    let lockstep = LANES as f64 / start.elapsed().as_secs_f64();
    Ok((alone, lockstep))
}

/// Four seed runs (5 s, scaling on, no logging) in lockstep ([`crate::run_lockstep`]):
/// seconds per run.
pub fn seed_lockstep_run_s() -> Result<f64, SimError> {
    let mut sims = (0..LANES)
        .map(|_| {
            let mut sim = Simulation::new(&Scenario::seed())?;
            sim.set_logging(false);
            Ok(sim)
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let start = Instant::now();
    crate::run_lockstep(&mut sims, |_, _| {});
    Ok(start.elapsed().as_secs_f64() / LANES as f64)
}

/// The whole seed run (5 s, scaling on) without logging: `wall_time_s` of the loop.
pub fn seed_run_s() -> Result<f64, SimError> {
    let mut sim = Simulation::new(&Scenario::seed())?;
    sim.set_logging(false);
    Ok(sim.run_to_end(|_, _| {})?.wall_time_s)
}

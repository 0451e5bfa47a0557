//! "A control tick and a plant step allocate nothing": a counting global allocator that
//! counts only on the thread under test, around ticks through the impact and the contact.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use sim::{EstimatorKind, Scenario, Simulation};

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    // Per thread as well: the tests run in parallel, and one test's allocations must not
    // land in another's count.
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    COUNT.with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(Cell::get) {
            count_one();
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(Cell::get) {
            count_one();
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    let before = COUNT.with(Cell::get);
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    COUNT.with(Cell::get) - before
}

#[test]
fn the_counter_counts() {
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 10]))) >= 1);
}

#[test]
fn ticks_allocate_nothing_with_logging_into_preallocated_storage() {
    for estimator in [EstimatorKind::Seed, EstimatorKind::Momentum] {
        let mut sc = Scenario::seed();
        sc.scaling.estimator = estimator;
        sc.simulation.duration = 2.0; // through the impact at 1.45 s and into contact
        let mut sim = Simulation::new(&sc).unwrap();
        let n = allocations(|| {
            while !sim.finished() {
                sim.tick();
            }
        });
        assert_eq!(
            n,
            0,
            "{estimator:?}: {n} allocations in {} ticks",
            sim.ticks_done()
        );
        assert_eq!(sim.log().rows(), 2000);
        assert!(sim.summary().first_contact_time.is_some());
    }
}

#[test]
fn whole_arm_contact_ticks_without_allocating() {
    // Every shipped whole-arm scenario: capsule, boxes on a table, a moving sphere, each
    // against every link's collision shapes, and self-collision on top.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    // The chest with power and force limiting on: the speed cap's distance queries and
    // reflected masses every tick.
    for (name, sets) in [
        ("forearm.toml", &[][..]),
        ("box_on_table.toml", &[][..]),
        ("hand_into_wrist.toml", &[][..]),
        ("chest.toml", &["pfl.enabled=true".to_string()][..]),
    ] {
        let mut sc = Scenario::load(Some(&root.join(name)), sets).unwrap();
        sc.collision.self_collision = true;
        sc.simulation.duration = 3.0;
        let mut sim = Simulation::new(&sc).unwrap();
        let n = allocations(|| {
            while !sim.finished() {
                sim.tick();
            }
        });
        assert_eq!(n, 0, "{name}: {n} allocations");
        assert!(
            sim.summary().first_contact_time.is_some(),
            "{name}: no contact"
        );
    }
}

#[test]
fn every_reaction_ticks_without_allocating() {
    for sets in [
        &["scaling.law=linear"][..],
        &["scaling.law=second_order"][..],
        &["reaction.strategy=stop"][..],
        &["reaction.strategy=reflex"][..],
        &["reaction.strategy=float", "scaling.estimator=momentum"][..],
        &["reaction.strategy=float", "reaction.detection=per_joint"][..],
    ] {
        let mut sc = Scenario::seed();
        for s in sets {
            sc.apply_set(s).unwrap();
        }
        sc.simulation.duration = 2.5; // through the impact, the reaction and the hold
        let mut sim = Simulation::new(&sc).unwrap();
        let n = allocations(|| {
            while !sim.finished() {
                sim.tick();
            }
        });
        assert_eq!(n, 0, "{sets:?}: {n} allocations");
        assert!(sim.summary().first_reaction_time.is_some(), "{sets:?}");
    }
}

#[test]
fn ticks_allocate_nothing_with_logging_off_and_live_changes() {
    let mut sc = Scenario::seed();
    sc.simulation.duration = 2.0;
    sc.simulation.substeps = 4;
    sc.simulation.integrator = sim::Integrator::SemiImplicitEuler;
    sc.sensors.position_noise = 1e-5;
    sc.plant.viscous_friction = vec![0.1; 7];
    let mut sim = Simulation::new(&sc).unwrap();
    sim.set_logging(false);
    let n = allocations(|| {
        for k in 0..2000 {
            if k == 700 {
                sim.set_plane_offset(0.01);
                sim.set_scaling_enabled(false);
                sim.set_gains(12.0, 0.9).unwrap();
                sim.set_estimator(EstimatorKind::Momentum);
            }
            sim.tick();
        }
        let _ = sim.plane();
    });
    assert_eq!(n, 0);
    assert!(sim.log().is_empty());
}

/// Timed events are applied by value in the tick, and an offset approached at bounded
/// speed moves the obstacles without allocating (the whole-arm world included).
#[test]
fn ticks_allocate_nothing_while_events_apply_and_obstacles_move() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut sc = Scenario::from_file(root.join("scenarios/forearm.toml")).unwrap();
    sc.simulation.duration = 1.0;
    let name = sc.obstacles[0].name.clone();
    for (t, key, value) in [
        ("0.2", "scaling.enabled", "false"),
        ("0.3", "controller.natural_frequency", "12"),
        ("0.4", "scaling.tau_stop", "8"),
        ("0.5", "obstacle.offset", "-0.01"),
        (
            "0.6",
            &format!("obstacles.{name}.offset"),
            "[0.0, 0.0, 0.01]",
        ),
        ("0.7", "scaling.estimator", "momentum"),
    ] {
        sc.add_event_arg(&format!("{t}:{key}={value}")).unwrap();
    }
    let mut sim = Simulation::new(&sc).unwrap();
    let n = allocations(|| {
        for _ in 0..1000 {
            sim.tick();
        }
    });
    assert_eq!(n, 0);
    let s = sim.live_settings();
    assert!(!s.scaling_enabled && s.natural_frequency == 12.0 && s.tau_stop == 8.0);
    assert_eq!(s.estimator, EstimatorKind::Momentum);
    assert_eq!(
        s.obstacle_offsets[0],
        Some(nalgebra::Vector3::new(0.0, 0.0, 0.01))
    );
}

/// A viewer's spring (the GUI's Ctrl+drag): adding the entry allocates, once; grabbing,
/// moving the target every tick and letting go do not, and neither do the ticks.
#[test]
fn ticks_allocate_nothing_while_a_grab_moves() {
    let mut sc = Scenario::seed();
    sc.simulation.duration = 1.0;
    let mut sim = Simulation::new(&sc).unwrap();
    for _ in 0..200 {
        sim.tick();
    }
    let k = sim.add_disturbance("right_l4", [0.05, 0.0, 0.0]).unwrap();
    let start = sim.record().pushes[k].1;
    let n = allocations(|| {
        for i in 0..600 {
            let target = start + nalgebra::Vector3::new(0.0, 1e-4 * i as f64, 0.0);
            let grab = (i < 500).then_some(sim::Grab {
                entry: k,
                target,
                stiffness: 300.0,
            });
            sim.set_grab(grab).unwrap();
            sim.tick();
        }
    });
    assert_eq!(n, 0, "{n} allocations");
    assert_eq!(sim.log().rows(), 800);
    assert!(sim.log().series("push0_fy")[600] > 0.0);
}

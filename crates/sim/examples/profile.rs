//! One of the loop's benchmarks run long enough to profile (docs/guide/commands.md,
//! "Where the plant step's and the tick's time goes"):
//!
//! ```text
//! cargo build --release -p safetrack-sim --example profile
//! perf record -e cpu-clock -F 20000 --call-graph dwarf,16384 \
//!     target/release/examples/profile plant_step 100
//! ```
//!
//! Kinds: `plant_step`, `plant_step_batched`, `plant_step_all_links`, `control_tick`,
//! `control_tick_pfl`, `seed`, `seed_lockstep` (four seed runs in lockstep, per run), and the kernels alone on the seed's arm over 1000 fixed
//! configurations: `crba`, `rnea`, `aba`, `place` (placements and world inertias), and
//! four configurations at once on SIMD lanes: `place_x4`, `crba_x4` (ns per call of four).
//! The second argument is the number of passes (2000 calls each; a seed run per pass).

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = args.first().map_or("plant_step", String::as_str);
    let passes = match args.get(1).map(|p| p.parse::<usize>()) {
        None => 100,
        Some(Ok(p)) if p > 0 => p,
        Some(_) => {
            eprintln!(
                "profile: passes must be a positive integer, got {:?}",
                args[1]
            );
            return ExitCode::FAILURE;
        }
    };
    let calls = 2000;
    let result = match kind {
        "plant_step" => sim::bench::plant_step_ns(passes, calls),
        "plant_step_batched" => sim::bench::plant_step_batched_ns(passes, calls),
        "plant_step_all_links" => sim::bench::plant_step_all_links_ns(passes, calls),
        "control_tick" => sim::bench::control_tick_ns(passes, calls),
        "control_tick_pfl" => sim::bench::control_tick_pfl_ns(passes, calls),
        "seed" => (0..passes)
            .map(|_| sim::bench::seed_run_s().map(|s| s * 1e9))
            .try_fold(f64::INFINITY, |best, s| s.map(|s| best.min(s))),
        "seed_lockstep" => (0..passes)
            .map(|_| sim::bench::seed_lockstep_run_s().map(|s| s * 1e9))
            .try_fold(f64::INFINITY, |best, s| s.map(|s| best.min(s))),
        "crba" | "rnea" | "aba" | "place" | "place_x4" | "crba_x4" => {
            Ok(kernel(kind, passes, calls))
        }
        other => {
            eprintln!(
                "profile: unknown kind {other:?}; one of plant_step, plant_step_batched, plant_step_all_links, \
                 control_tick, control_tick_pfl, seed, seed_lockstep, crba, rnea, aba, place"
            );
            return ExitCode::FAILURE;
        }
    };
    match result {
        Ok(ns) => {
            println!("{kind}: best {ns:.1} ns");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("profile: {e}");
            ExitCode::FAILURE
        }
    }
}

/// ns per call of one dynamics kernel on the seed's arm (the built-in Sawyer without its
/// head), cycling through 1000 configurations spread over ±3 rad.
fn kernel(kind: &str, passes: usize, calls: usize) -> f64 {
    let mut model = dynamics::Model::load("builtin:sawyer").expect("built-in Sawyer");
    model.remove_body("head").expect("the Sawyer has a head");
    let n = model.dof();
    // A fixed low-discrepancy spread: no random crate in this example.
    let states: Vec<Vec<f64>> = (0..1000)
        .map(|k| {
            (0..n)
                .map(|i| 3.0 * (((k * (2 * i + 3) + 7 * i) as f64 * 0.618_034).fract() * 2.0 - 1.0))
                .collect()
        })
        .collect();
    let mut data = dynamics::Data::new(&model);
    let mut data4 = dynamics::Data::<dynamics::F64x4>::new(&model);
    let lanes: Vec<Vec<dynamics::F64x4>> = (0..states.len())
        .map(|k| {
            (0..n)
                .map(|i| dynamics::F64x4::from_fn(|l| states[(k + 97 * l) % states.len()][i]))
                .collect()
        })
        .collect();
    let mut k = 0;
    sim::bench::best_of(passes, calls, || {
        let (q, v) = (&states[k], &states[(k + 1) % states.len()]);
        match kind {
            "crba" => {
                std::hint::black_box(dynamics::mass_matrix(&model, &mut data, q));
            }
            "rnea" => {
                std::hint::black_box(dynamics::inverse_dynamics(&model, &mut data, q, v, v, None));
            }
            "aba" => {
                std::hint::black_box(dynamics::forward_dynamics(&model, &mut data, q, v, v, None));
            }
            "place_x4" => {
                dynamics::batch::place_bodies_x4(&model, &mut data4, &lanes[k]);
                std::hint::black_box(&data4);
            }
            "crba_x4" => {
                std::hint::black_box(dynamics::batch::mass_matrix_x4(
                    &model, &mut data4, &lanes[k],
                ));
            }
            _ => {
                dynamics::place_bodies(&model, &mut data, q);
                std::hint::black_box(&data);
            }
        }
        k = (k + 1) % states.len();
    })
}

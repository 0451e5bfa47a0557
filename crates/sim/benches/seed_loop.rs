//! Criterion benchmarks of the seed loop: one plant step (RK4, 0.1 ms, in contact), the
//! control part of a tick, and a whole tick. Targets (issue 3): plant step ≤ 6 µs,
//! control tick < 2.5 µs, the 5 s seed run < 0.3 s.

use criterion::{criterion_group, criterion_main, Criterion};

fn loop_parts(c: &mut Criterion) {
    c.bench_function("plant_step (RK4 0.1 ms, contact)", |b| {
        b.iter_custom(|iters| {
            let ns = sim::bench::plant_step_ns(1, iters.max(1) as usize).unwrap();
            std::time::Duration::from_nanos((ns * iters as f64) as u64)
        })
    });
    // Issue 10's target: at most twice the seed's sphere-plane step.
    c.bench_function(
        "plant_step_all_links (every link vs 3 obstacles, one pressed)",
        |b| {
            b.iter_custom(|iters| {
                let ns = sim::bench::plant_step_all_links_ns(1, iters.max(1) as usize).unwrap();
                std::time::Duration::from_nanos((ns * iters as f64) as u64)
            })
        },
    );
    c.bench_function("control_tick", |b| {
        b.iter_custom(|iters| {
            let ns = sim::bench::control_tick_ns(1, iters.max(1) as usize).unwrap();
            std::time::Duration::from_nanos((ns * iters as f64) as u64)
        })
    });
    let mut g = c.benchmark_group("seed_run");
    g.sample_size(10);
    g.bench_function("5 s, scaling on, no log", |b| {
        b.iter_custom(|iters| {
            let s: f64 = (0..iters).map(|_| sim::bench::seed_run_s().unwrap()).sum();
            std::time::Duration::from_secs_f64(s)
        })
    });
    g.finish();
}

criterion_group!(benches, loop_parts);
criterion_main!(benches);

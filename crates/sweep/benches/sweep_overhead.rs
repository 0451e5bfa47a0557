//! The sweep's speed figures (issue 11) on the shipped 36-case example
//! (`sweeps/seed_grid.toml`: 3 × 3 × 4 cases of the seed, 5 s each):
//!
//! - overhead: a whole sweep with one worker (validation, runs, journal, tables, page)
//!   over the sum of its cases' loop times (`wall_time_s`); target ≤ 5 %;
//! - two workers against one: target ≥ 1.8×;
//! - the example's wall time with two workers: target < 4 s on a 2-core machine;
//! - seed runs per core-second, the cases over the wall time times the workers (issue 25:
//!   goal >= 10), with the batched loop (the default: four cases in lockstep) and without
//!   (`--no-batch`).
//!
//! `cargo bench -p safetrack-sweep --bench sweep_overhead` prints them (best of
//! `SWEEP_BENCH_PASSES` passes, default 3). Under `cargo test --benches` (no `--bench`
//! argument) it runs a 4-case sweep once, as a smoke test.

use std::path::Path;
use std::time::Instant;

use sweep::{Options, Spec};

struct Pass {
    /// Whole `sweep::run::run` call (s).
    total_s: f64,
    /// Sum of the cases' loop times (s).
    loop_s: f64,
}

fn sweep_once(spec: &Spec, jobs: usize, no_batch: bool) -> Pass {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let opts = Options {
        jobs: Some(jobs),
        no_batch,
        ..Options::default()
    };
    let start = Instant::now();
    let out =
        sweep::run::run(spec, dir.path(), &opts, |_, _| {}, |_, _| {}).expect("the sweep runs");
    let total_s = start.elapsed().as_secs_f64();
    assert_eq!(out.ok, spec.case_count());
    Pass {
        total_s,
        loop_s: out.loop_s,
    }
}

fn best(spec: &Spec, jobs: usize, passes: usize, no_batch: bool) -> Pass {
    (0..passes)
        .map(|_| sweep_once(spec, jobs, no_batch))
        .min_by(|a, b| a.total_s.total_cmp(&b.total_s))
        .expect("at least one pass")
}

fn main() {
    let benching = std::env::args().any(|a| a == "--bench");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let file = root.join("sweeps/seed_grid.toml");
    let mut spec = Spec::from_file(&file).expect("the shipped example parses");
    if !benching {
        // Smoke test: 4 short cases, both worker counts, no figures.
        spec.axes.truncate(2);
        for a in &mut spec.axes {
            let n = a.values.len().min(2);
            a.values = sweep::spec::Values::List {
                values: a.values.iter().take(n as usize).collect(),
                lines: (0..n).map(|i| a.values.line(i)).collect(),
            };
        }
        spec.base.apply_set("simulation.duration=0.2").unwrap();
        spec.report.tune.clear();
        sweep_once(&spec, 1, false);
        sweep_once(&spec, 2, false);
        sweep_once(&spec, 2, true);
        println!("sweep_overhead: smoke run done (cargo bench for the figures)");
        return;
    }
    let passes: usize = std::env::var("SWEEP_BENCH_PASSES")
        .ok()
        .and_then(|p| p.parse().ok())
        .unwrap_or(3);
    let n = spec.case_count();
    let one = best(&spec, 1, passes, false);
    let two = best(&spec, 2, passes, false);
    let one_alone = best(&spec, 1, passes, true);
    let two_alone = best(&spec, 2, passes, true);
    let overhead = one.total_s / one.loop_s - 1.0;
    let speedup = one.total_s / two.total_s;
    println!("sweeps/seed_grid.toml: {n} cases, best of {passes} passes");
    println!(
        "  1 worker : {:.3} s for {:.3} s of loops: overhead {:+.1} % (target <= 5 %)",
        one.total_s,
        one.loop_s,
        100.0 * overhead
    );
    println!(
        "  2 workers: {:.3} s (target < 4 s); speed-up {:.2}x over 1 worker (target >= 1.8x)",
        two.total_s, speedup
    );
    println!(
        "  seed runs per core-second: {:.2} with 1 worker, {:.2} with 2 (goal >= 10)",
        n as f64 / one.total_s,
        n as f64 / (2.0 * two.total_s)
    );
    println!(
        "  --no-batch: {:.2} with 1 worker, {:.2} with 2; the batched loop {:.2}x faster",
        n as f64 / one_alone.total_s,
        n as f64 / (2.0 * two_alone.total_s),
        one_alone.total_s / one.total_s
    );
}

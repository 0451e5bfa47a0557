//! What `--mcap` costs: the seed run streamed as `safetrack run` streams it (log.csv, plots),
//! without and with `log.mcap`, alternated N times, best of each (docs/guide/commands.md):
//!
//! ```text
//! cargo run --release -p safetrack-report --example mcap_cost -- 5
//! ```
//!
//! It prints the wall time and, on Linux, the thread's time on a CPU
//! (`/proc/thread-self/schedstat`): on a machine shared with other work the wall time
//! also counts the time the run waited for a core, the CPU time does not.

use std::time::Instant;

use report::{stream_run_with, Outputs};
use sim::{Scenario, Simulation};

/// This thread's time on a CPU so far (s), if the kernel says.
fn cpu_time() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let tmp = std::env::temp_dir().join(format!("safetrack-mcap-cost-{}", std::process::id()));
    let mut wall = [f64::INFINITY; 2];
    let mut cpu = [f64::INFINITY; 2];
    for _ in 0..n {
        for (i, mcap) in [false, true].into_iter().enumerate() {
            let _ = std::fs::remove_dir_all(&tmp);
            std::fs::create_dir_all(&tmp).unwrap();
            let mut sim = Simulation::new(&Scenario::seed()).unwrap();
            let (start, cpu_start) = (Instant::now(), cpu_time());
            stream_run_with(&tmp, &mut sim, Outputs { mcap }, |_, _| {}).unwrap();
            wall[i] = wall[i].min(start.elapsed().as_secs_f64());
            if let (Some(a), Some(b)) = (cpu_start, cpu_time()) {
                cpu[i] = cpu[i].min(b - a);
            }
        }
    }
    let size = std::fs::metadata(tmp.join("log.mcap")).map_or(0, |m| m.len());
    let _ = std::fs::remove_dir_all(&tmp);
    let pct = |t: [f64; 2]| 100.0 * (t[1] / t[0] - 1.0);
    println!(
        "seed run, best of {n}: wall without --mcap {:.3} s, with {:.3} s (+{:.1} %); \
         CPU {:.3} s, {:.3} s (+{:.1} %); log.mcap {:.1} MB",
        wall[0],
        wall[1],
        pct(wall),
        cpu[0],
        cpu[1],
        pct(cpu),
        size as f64 / 1e6
    );
}

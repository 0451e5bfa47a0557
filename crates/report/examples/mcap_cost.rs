//! What `--mcap` costs: the seed run streamed as `safetrack run` streams it (log.csv, plots),
//! without and with `log.mcap`, best wall time of N runs each (docs/guide/commands.md):
//!
//! ```text
//! cargo run --release -p safetrack-report --example mcap_cost -- 5
//! ```

use std::time::Instant;

use report::{stream_run_with, Outputs};
use sim::{Scenario, Simulation};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let tmp = std::env::temp_dir().join(format!("safetrack-mcap-cost-{}", std::process::id()));
    let mut best = [f64::INFINITY; 2];
    for _ in 0..n {
        for (i, mcap) in [false, true].into_iter().enumerate() {
            let _ = std::fs::remove_dir_all(&tmp);
            std::fs::create_dir_all(&tmp).unwrap();
            let mut sim = Simulation::new(&Scenario::seed()).unwrap();
            let start = Instant::now();
            stream_run_with(&tmp, &mut sim, Outputs { mcap }, |_, _| {}).unwrap();
            best[i] = best[i].min(start.elapsed().as_secs_f64());
        }
    }
    let size = std::fs::metadata(tmp.join("log.mcap")).map_or(0, |m| m.len());
    let _ = std::fs::remove_dir_all(&tmp);
    println!(
        "seed run, best of {n}: without --mcap {:.3} s, with {:.3} s (+{:.1} %), log.mcap {:.1} MB",
        best[0],
        best[1],
        100.0 * (best[1] / best[0] - 1.0),
        size as f64 / 1e6
    );
}

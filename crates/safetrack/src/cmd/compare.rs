//! `safetrack compare`: the same scenario with trajectory scaling off and on; both runs
//! written, overlay plots and a table (terminal and comparison.md). With no subcommand at
//! all, `safetrack` compares the built-in seed scenario into `./safetrack-out`.

use anyhow::Result;
use sim::{Scenario, Simulation};

use super::run::{out, outln, run_with_progress};

/// The same flags as `safetrack run`; `scaling.enabled` is then set by the comparison
/// itself, once off and once on.
pub use super::run::Args;

pub fn run(args: Args) -> Result<i32> {
    let base = Scenario::load(args.scenario.as_deref(), &args.set)?;
    let mut sims = Vec::with_capacity(2);
    for (enabled, label) in [(false, "scaling off"), (true, "scaling on")] {
        let mut sc = base.clone();
        sc.apply_set(&format!("scaling.enabled={enabled}"))?;
        let mut sim = Simulation::new(&sc)?;
        run_with_progress(&mut sim, label, args.quiet)?;
        sims.push(sim);
    }
    let table = report::write_comparison(&args.out, &sims[0], &sims[1])?;
    outln!("Scenario: {}\n", base.source_name());
    out!("{table}");
    outln!(
        "\nwrote {} (comparison.md, compare_*.png/svg, scaling_off/, scaling_on/)",
        args.out.display()
    );
    Ok(0)
}

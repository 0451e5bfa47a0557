//! `safetrack compare`: the same scenario with trajectory scaling off and on; both runs
//! written, overlay plots and a table (terminal and comparison.md). With no subcommand at
//! all, `safetrack` compares the built-in seed scenario into `./safetrack-out`.

use std::path::PathBuf;

use anyhow::Result;
use sim::Simulation;

use super::run::{load_scenario, out, outln, run_with_progress};

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Scenario file (TOML). Without it, the built-in seed scenario.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Override one field, VALUE in TOML syntax (repeatable); `scaling.enabled` is set by
    /// the comparison itself.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "safetrack-out")]
    pub out: PathBuf,
    /// No progress bar, even on a terminal.
    #[arg(long)]
    pub quiet: bool,
}

impl Default for Args {
    fn default() -> Self {
        Self {
            scenario: None,
            set: Vec::new(),
            out: PathBuf::from("safetrack-out"),
            quiet: false,
        }
    }
}

pub fn run(args: Args) -> Result<i32> {
    let base = load_scenario(args.scenario.as_deref(), &args.set)?;
    let mut sims = Vec::with_capacity(2);
    for (enabled, label) in [(false, "scaling off"), (true, "scaling on")] {
        let mut sc = base.clone();
        sc.apply_set(&format!("scaling.enabled={enabled}"))?;
        let mut sim = Simulation::new(&sc)?;
        run_with_progress(&mut sim, label, args.quiet);
        sims.push(sim);
    }
    let table = sim::report::write_comparison(&args.out, &sims[0], &sims[1])?;
    outln!("Scenario: {}\n", base.source_name());
    out!("{table}");
    outln!(
        "\nwrote {} (comparison.md, compare_*.png/svg, scaling_off/, scaling_on/)",
        args.out.display()
    );
    Ok(0)
}

//! `safetrack compare`: the same scenario with trajectory scaling off and on; both runs
//! written (a diverged one too, then exit code 1 naming it), overlay plots and a table
//! (terminal and comparison.md). With no subcommand at all, `safetrack` compares the
//! built-in seed scenario into `./safetrack-out`.

use std::path::PathBuf;

use anyhow::Result;
use report::{Layout, Staging, COMPARISON_RUNS};
use sim::Simulation;

use super::run::{out, outln, stream_with_progress, Input, EXIT_DIVERGED};

/// The flags of `safetrack run`, with the comparison's own default output folder;
/// `scaling.enabled` is set by the comparison itself, once off and once on.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    #[command(flatten)]
    pub input: Input,
    /// Output folder (created). Files the comparison writes replace those of the same
    /// name; anything else in it, in `scaling_off/` and `scaling_on/` too, is kept.
    #[arg(long, value_name = "DIR", default_value = "safetrack-out")]
    pub out: PathBuf,
}

impl Default for Args {
    /// The bare `safetrack`: the built-in seed scenario into `./safetrack-out`.
    fn default() -> Self {
        Self {
            input: Input::default(),
            out: PathBuf::from("safetrack-out"),
        }
    }
}

const LABELS: [&str; 2] = ["scaling off", "scaling on"];

pub fn run(args: Args) -> Result<i32> {
    let base = args.input.load(&args.out, Layout::Comparison)?;
    // Both built before anything is written: a scenario refused writes nothing.
    let mut sims = Vec::with_capacity(2);
    for enabled in [false, true] {
        let mut sc = base.clone();
        sc.apply_set(&format!("scaling.enabled={enabled}"))?;
        sims.push(Simulation::new(&sc)?);
    }
    let staging = Staging::new(&args.out)?;
    let mut traces = Vec::with_capacity(2);
    for ((sim, name), label) in sims.iter_mut().zip(COMPARISON_RUNS).zip(LABELS) {
        let dir = staging.subfolder(name)?;
        traces.push(stream_with_progress(&dir, sim, label, args.input.quiet)?);
    }
    let (off, on) = (sims[0].summary(), sims[1].summary());
    let table = report::write_comparison_files(
        staging.path(),
        base.source_name(),
        (&off, &traces[0]),
        (&on, &traces[1]),
    )?;
    staging.commit()?;
    outln!("Scenario: {}\n", base.source_name());
    out!("{table}");
    outln!(
        "\nwrote {} (comparison.md, compare_*.png/svg, scaling_off/, scaling_on/)",
        args.out.display()
    );
    let diverged: Vec<String> = sims
        .iter()
        .zip(LABELS)
        .filter_map(|(sim, label)| sim.diverged().map(|d| format!("{label}: {d}")))
        .collect();
    if !diverged.is_empty() {
        eprintln!(
            "error: {} (both runs written to {} with their status)",
            diverged.join("; "),
            args.out.display()
        );
        return Ok(EXIT_DIVERGED);
    }
    Ok(0)
}

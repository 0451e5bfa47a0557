//! `safetrack compare`: the same scenario under several reactions, side by side. By default
//! trajectory scaling off, on (the scenario's law, `second_order` by default) and on with
//! the seed's `linear` law; `--strategies` picks any of off, scaling, linear, stop, reflex,
//! float. Every run is written (a diverged one too, then exit code 1 naming it), with
//! overlay plots and a table (terminal and comparison.md). With no subcommand at all,
//! `safetrack` compares the built-in seed scenario into `./safetrack-out`.

use std::path::PathBuf;

use anyhow::Result;
use report::compare::{self, Comparison, DEFAULT_STRATEGIES};
use report::Layout;

use super::run::{out, outln, stream_with_progress, Input, EXIT_DIVERGED};

/// The flags of `safetrack run`, with the comparison's own default output folder;
/// `scaling.enabled` is set by the comparison itself, once off and once on.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    #[command(flatten)]
    pub input: Input,
    /// Output folder (created). Files the comparison writes replace those of the same
    /// name; anything else in it, in the runs' folders too, is kept.
    #[arg(long, value_name = "DIR", default_value = "safetrack-out")]
    pub out: PathBuf,
    /// The reactions to compare, comma-separated: off (no scaling), scaling (the
    /// scenario's law), linear (the seed's law), stop, reflex, float.
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = DEFAULT_STRATEGIES.map(String::from))]
    pub strategies: Vec<String>,
}

impl Default for Args {
    /// The bare `safetrack`: the built-in seed scenario into `./safetrack-out`.
    fn default() -> Self {
        Self {
            input: Input::default(),
            out: PathBuf::from("safetrack-out"),
            strategies: DEFAULT_STRATEGIES.map(String::from).to_vec(),
        }
    }
}

pub fn run(args: Args) -> Result<i32> {
    let reactions =
        compare::chosen(&args.strategies).map_err(|e| anyhow::anyhow!("--strategies: {e}"))?;
    let folders: Vec<&str> = reactions.iter().map(|r| r.folder).collect();
    let base = args.input.load(&args.out, Layout::Comparison(&folders))?;
    let mut cmp = Comparison::new(&base, reactions)?;
    for w in cmp.warnings() {
        eprintln!("warning: {w}");
    }
    let (quiet, outputs) = (args.input.quiet, args.input.outputs());
    let table = cmp.write(&args.out, |dir, sim, label| {
        stream_with_progress(dir, sim, label, quiet, outputs)
    })?;
    outln!("Scenario: {}\n", base.source_name());
    out!("{table}");
    outln!(
        "\nwrote {} (comparison.md, compare_*.png/svg, {}/)",
        args.out.display(),
        folders.join("/, ")
    );
    let diverged = cmp.diverged();
    if !diverged.is_empty() {
        eprintln!(
            "error: {} (every run written to {} with its status)",
            diverged.join("; "),
            args.out.display()
        );
        return Ok(EXIT_DIVERGED);
    }
    Ok(0)
}

//! `safetrack`: the command-line face of the project. Each subcommand lives in `cmd/`.

mod cmd;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "safetrack",
    version,
    about = "Safe trajectory tracking for robot manipulators"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// No progress bar, even on a terminal (also after a subcommand).
    #[arg(long, global = true)]
    quiet: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate rigid-body dynamics for JSON-lines states read on stdin.
    Dynamics(cmd::dynamics::Args),
    /// Time the dynamics algorithms (nanoseconds per call, best of 20 passes).
    Bench(cmd::bench::Args),
    /// Run one scenario headless: log.csv, summary.json and plots into --out.
    Run(cmd::run::Args),
    /// Run a scenario with trajectory scaling off and on; overlay plots and a table.
    Compare(cmd::compare::Args),
    /// Open the interactive simulator (or, with --screenshot, save one frame of a run).
    Gui(cmd::gui::Args),
    /// Run every case of a sweep file on all cores into one table (or one shard of it);
    /// `sweep merge DIR` joins a cluster's shards.
    Sweep(cmd::sweep::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Dynamics(args)) => cmd::dynamics::run(args),
        Some(Command::Bench(args)) => cmd::bench::run(args),
        Some(Command::Run(mut args)) => {
            args.input.quiet = cli.quiet;
            cmd::run::run(args)
        }
        Some(Command::Compare(mut args)) => {
            args.input.quiet = cli.quiet;
            cmd::compare::run(args)
        }
        Some(Command::Gui(args)) => cmd::gui::run(args),
        Some(Command::Sweep(mut args)) => {
            args.quiet = cli.quiet;
            cmd::sweep::run(args)
        }
        // No subcommand: the seed's whole demonstration, scaling off vs on.
        None => {
            let mut args = cmd::compare::Args::default();
            args.input.quiet = cli.quiet;
            cmd::compare::run(args)
        }
    };
    match result {
        Ok(code) => std::process::exit(code),
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::exit(2);
        }
    }
}

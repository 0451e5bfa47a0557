//! `safetrack compare`: the same scenario under several reactions, side by side. By default
//! trajectory scaling off, on (the scenario's law, `second_order` by default) and on with
//! the seed's `linear` law; `--strategies` picks any of off, scaling, linear, stop, reflex,
//! float. Every run is written (a diverged one too, then exit code 1 naming it), with
//! overlay plots and a table (terminal and comparison.md). With no subcommand at all,
//! `safetrack` compares the built-in seed scenario into `./safetrack-out`.

use std::path::PathBuf;

use anyhow::Result;
use report::{ComparedRun, Layout, Staging};
use sim::Simulation;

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

/// What the bare `safetrack` and a plain `compare` show.
const DEFAULT_STRATEGIES: [&str; 3] = ["off", "scaling", "linear"];

/// One reaction of the comparison: its name on the command line, its column label, its
/// run folder and the fields it sets.
struct Reaction {
    name: &'static str,
    label: &'static str,
    folder: &'static str,
    sets: &'static [&'static str],
}

const REACTIONS: [Reaction; 6] = [
    Reaction {
        name: "off",
        label: "scaling off",
        folder: "scaling_off",
        sets: &["reaction.strategy=scaling", "scaling.enabled=false"],
    },
    Reaction {
        name: "scaling",
        label: "scaling on",
        folder: "scaling_on",
        sets: &["reaction.strategy=scaling", "scaling.enabled=true"],
    },
    Reaction {
        name: "linear",
        label: "scaling on, linear",
        folder: "scaling_linear",
        sets: &[
            "reaction.strategy=scaling",
            "scaling.enabled=true",
            "scaling.law=linear",
        ],
    },
    Reaction {
        name: "stop",
        label: "stop",
        folder: "stop",
        sets: &["reaction.strategy=stop"],
    },
    Reaction {
        name: "reflex",
        label: "reflex",
        folder: "reflex",
        sets: &["reaction.strategy=reflex"],
    },
    Reaction {
        name: "float",
        label: "float",
        folder: "float",
        sets: &["reaction.strategy=float"],
    },
];

/// The reactions `--strategies` names, in its order; an unknown or repeated name is one
/// clear line.
fn chosen(names: &[String]) -> Result<Vec<&'static Reaction>> {
    let mut out: Vec<&'static Reaction> = Vec::new();
    for name in names {
        let name = name.trim();
        let Some(r) = REACTIONS.iter().find(|r| r.name == name) else {
            let known: Vec<&str> = REACTIONS.iter().map(|r| r.name).collect();
            anyhow::bail!(
                "--strategies: unknown reaction \"{name}\"; choose from {}",
                known.join(", ")
            );
        };
        if out.iter().any(|o| o.name == r.name) {
            anyhow::bail!("--strategies: \"{name}\" is named twice");
        }
        out.push(r);
    }
    if out.is_empty() {
        anyhow::bail!("--strategies: name at least one reaction");
    }
    Ok(out)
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
    let reactions = chosen(&args.strategies)?;
    let folders: Vec<&str> = reactions.iter().map(|r| r.folder).collect();
    let base = args.input.load(&args.out, Layout::Comparison(&folders))?;
    // All built before anything is written: a scenario refused writes nothing.
    let mut sims = Vec::with_capacity(reactions.len());
    for r in &reactions {
        let mut sc = base.clone();
        for set in r.sets {
            sc.apply_set(set)?;
        }
        sims.push(Simulation::new(&sc)?);
    }
    // The reactions share the robot, the path and the obstacle: say each warning once.
    let mut warned: Vec<&String> = Vec::new();
    for w in sims.iter().flat_map(Simulation::warnings) {
        if !warned.contains(&w) {
            eprintln!("warning: {w}");
            warned.push(w);
        }
    }
    let staging = Staging::new(&args.out)?;
    let mut traces = Vec::with_capacity(sims.len());
    for (sim, r) in sims.iter_mut().zip(&reactions) {
        let dir = staging.subfolder(r.folder)?;
        traces.push(stream_with_progress(&dir, sim, r.label, args.input.quiet)?);
    }
    let summaries: Vec<sim::Summary> = sims.iter().map(Simulation::summary).collect();
    let runs: Vec<ComparedRun> = reactions
        .iter()
        .zip(&summaries)
        .zip(&traces)
        .map(|((r, summary), trace)| ComparedRun {
            label: r.label,
            summary,
            trace,
        })
        .collect();
    let labels: Vec<&str> = reactions.iter().map(|r| r.label).collect();
    let title = format!("Reactions compared: {}", labels.join(" · "));
    let table = report::write_comparison_files(
        staging.path(),
        base.source_name(),
        &title,
        &runs,
        &folders,
    )?;
    staging.commit()?;
    outln!("Scenario: {}\n", base.source_name());
    out!("{table}");
    outln!(
        "\nwrote {} (comparison.md, compare_*.png/svg, {}/)",
        args.out.display(),
        folders.join("/, ")
    );
    let diverged: Vec<String> = sims
        .iter()
        .zip(&labels)
        .filter_map(|(sim, label)| sim.diverged().map(|d| format!("{label}: {d}")))
        .collect();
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

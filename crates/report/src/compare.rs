//! A comparison of reactions on one scenario: the reactions there are (off, scaling,
//! linear, stop, reflex, float, pfl, pfl+scaling), their runs built from the base scenario, and the
//! comparison's files written atomically. What `safetrack compare` and the Python
//! bindings' `compare` both drive; each brings its own way of streaming a run (the CLI
//! draws a progress bar).

use std::path::Path;

use sim::{Scenario, SimError, Simulation, Summary};

use crate::{write_comparison_files, ComparedRun, ReportError, Staging, Trace};

/// One reaction of the comparison: its name (as `--strategies` takes it), its column
/// label, its run folder and the fields it sets.
#[derive(Debug, PartialEq, Eq)]
pub struct Reaction {
    pub name: &'static str,
    pub label: &'static str,
    pub folder: &'static str,
    pub sets: &'static [&'static str],
}

pub const REACTIONS: [Reaction; 8] = [
    Reaction {
        name: "off",
        label: "scaling off",
        folder: "scaling_off",
        sets: &[
            "reaction.strategy=scaling",
            "scaling.enabled=false",
            "pfl.enabled=false",
        ],
    },
    Reaction {
        name: "scaling",
        label: "scaling on",
        folder: "scaling_on",
        sets: &[
            "reaction.strategy=scaling",
            "scaling.enabled=true",
            "pfl.enabled=false",
        ],
    },
    Reaction {
        name: "linear",
        label: "scaling on, linear",
        folder: "scaling_linear",
        sets: &[
            "reaction.strategy=scaling",
            "scaling.enabled=true",
            "scaling.law=linear",
            "pfl.enabled=false",
        ],
    },
    Reaction {
        name: "stop",
        label: "stop",
        folder: "stop",
        sets: &["reaction.strategy=stop", "pfl.enabled=false"],
    },
    Reaction {
        name: "reflex",
        label: "reflex",
        folder: "reflex",
        sets: &["reaction.strategy=reflex", "pfl.enabled=false"],
    },
    Reaction {
        name: "float",
        label: "float",
        folder: "float",
        sets: &["reaction.strategy=float", "pfl.enabled=false"],
    },
    // Power and force limiting before the touch ([pfl]), alone and with the scaling
    // reaction after it.
    Reaction {
        name: "pfl",
        label: "pfl",
        folder: "pfl",
        sets: &[
            "reaction.strategy=scaling",
            "scaling.enabled=false",
            "pfl.enabled=true",
        ],
    },
    Reaction {
        name: "pfl+scaling",
        label: "pfl + scaling",
        folder: "pfl_scaling",
        sets: &[
            "reaction.strategy=scaling",
            "scaling.enabled=true",
            "pfl.enabled=true",
        ],
    },
];

/// What the bare `safetrack` and a plain `compare` show.
pub const DEFAULT_STRATEGIES: [&str; 3] = ["off", "scaling", "linear"];

/// The reactions `names` names, in its order; an unknown or repeated name, or none, is
/// one line (the caller prefixes the option's name).
pub fn chosen<S: AsRef<str>>(names: &[S]) -> Result<Vec<&'static Reaction>, String> {
    let mut out: Vec<&'static Reaction> = Vec::new();
    for name in names {
        let name = name.as_ref().trim();
        let Some(r) = REACTIONS.iter().find(|r| r.name == name) else {
            let known: Vec<&str> = REACTIONS.iter().map(|r| r.name).collect();
            return Err(format!(
                "unknown reaction \"{name}\"; choose from {}",
                known.join(", ")
            ));
        };
        if out.iter().any(|o| o.name == r.name) {
            return Err(format!("\"{name}\" is named twice"));
        }
        out.push(r);
    }
    if out.is_empty() {
        return Err("name at least one reaction".into());
    }
    Ok(out)
}

/// The runs of a comparison, all built (validated, preallocated) before anything runs or
/// is written: a scenario refused writes nothing.
pub struct Comparison {
    base: Scenario,
    reactions: Vec<&'static Reaction>,
    sims: Vec<Simulation>,
}

impl Comparison {
    pub fn new(base: &Scenario, reactions: Vec<&'static Reaction>) -> Result<Self, SimError> {
        let mut sims = Vec::with_capacity(reactions.len());
        for r in &reactions {
            let mut sc = base.clone();
            for set in r.sets {
                sc.apply_set(set)?;
            }
            sims.push(Simulation::new(&sc)?);
        }
        Ok(Self {
            base: base.clone(),
            reactions,
            sims,
        })
    }

    /// The run folders, in order.
    pub fn folders(&self) -> Vec<&'static str> {
        self.reactions.iter().map(|r| r.folder).collect()
    }

    pub fn labels(&self) -> Vec<&'static str> {
        self.reactions.iter().map(|r| r.label).collect()
    }

    /// The scenario's warnings, each once (the reactions share the robot, the path and
    /// the obstacle).
    pub fn warnings(&self) -> Vec<&String> {
        let mut warned: Vec<&String> = Vec::new();
        for w in self.sims.iter().flat_map(Simulation::warnings) {
            if !warned.contains(&w) {
                warned.push(w);
            }
        }
        warned
    }

    /// Runs every reaction into its folder of `out` through `stream(dir, sim, label)`
    /// (e.g. [`crate::stream_run`]), writes the overlays and `comparison.md`, and moves
    /// it all into place. Returns the comparison table.
    pub fn write<E: From<ReportError>>(
        &mut self,
        out: &Path,
        mut stream: impl FnMut(&Path, &mut Simulation, &str) -> Result<Trace, E>,
    ) -> Result<String, E> {
        let staging = Staging::new(out)?;
        let mut traces = Vec::with_capacity(self.sims.len());
        for (sim, r) in self.sims.iter_mut().zip(&self.reactions) {
            let dir = staging.subfolder(r.folder)?;
            traces.push(stream(&dir, sim, r.label)?);
        }
        let summaries = self.summaries();
        let runs: Vec<ComparedRun> = self
            .reactions
            .iter()
            .zip(&summaries)
            .zip(&traces)
            .map(|((r, summary), trace)| ComparedRun {
                label: r.label,
                summary,
                trace,
            })
            .collect();
        let title = format!("Reactions compared: {}", self.labels().join(" · "));
        let table = write_comparison_files(
            staging.path(),
            self.base.source_name(),
            &title,
            &runs,
            &self.folders(),
        )?;
        staging.commit()?;
        Ok(table)
    }

    /// Every run's summary, in order.
    pub fn summaries(&self) -> Vec<Summary> {
        self.sims.iter().map(Simulation::summary).collect()
    }

    /// `label: why` for each run that diverged.
    pub fn diverged(&self) -> Vec<String> {
        self.sims
            .iter()
            .zip(self.labels())
            .filter_map(|(sim, label)| sim.diverged().map(|d| format!("{label}: {d}")))
            .collect()
    }
}

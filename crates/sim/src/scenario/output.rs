//! `[output]`: what a run writes besides its log, summary, effective scenario and plots.
//! Read by the writers (the CLI's `run`, `compare` and `sweep --keep-logs`), not by the
//! simulation: a run's results are the same whatever it holds.

use serde::{Deserialize, Serialize};

/// `[output]`: the files a run writes besides its log, summary, effective scenario and
/// plots.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Also write `log.mcap` (the run as ROS 2 messages, docs/guide/mcap.md), as the
    /// command line's `--mcap` does; either one asks for it.
    pub mcap: bool,
}

impl OutputSpec {
    /// Left out of a written scenario when it is the default, so the effective scenario
    /// of a run that sets nothing here reads as before the section existed.
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

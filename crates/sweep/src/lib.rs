//! Sweeps: thousands of scenarios from one sweep file, on all cores, into one table.
//!
//! - [`Spec::from_file`] parses a sweep file (a base scenario, `[axes]`, `[random]`,
//!   `[report]`; see `spec.rs` and `docs/guide/sweeps.md`); [`Spec::case`] gives case `id` from
//!   the id alone, in a deterministic order; [`Spec::prepare`] validates cases before
//!   anything runs (every one of a small sweep, [`Spec::sample_ids`] of a large one).
//! - [`run::run`] runs the cases (rayon, `--jobs`), journals each finished one durably
//!   (`journal.rs`), skips those already journaled, and writes `results.parquet`,
//!   `results.csv` and `sweep.md` (or, for a shard, `shards/K-of-N.parquet`).
//! - [`merge::merge`] joins the shards of a cluster's job array.
//!
//! A row is the case id, the swept values, `status` (`ok`, `diverged`, `invalid`, or
//! `error` for a run that panicked) and `message`, then every field of `sim::Summary`
//! flattened generically (objects `a.b`, arrays `a[0]`), so a field added to the summary
//! is a column with no change here (a key that is also a scenario section, `obstacles`,
//! under `summary.`: see [`table::summary_column`]); and
//! two columns of the sweep's own: `min_fs` (the lowest fs over every tick) and
//! `false_slowdown` (fs fell below 0.95 in a run that touched nothing).

pub mod cases;
#[cfg(feature = "runner")]
pub mod journal;
#[cfg(feature = "runner")]
pub mod merge;
#[cfg(feature = "runner")]
pub mod page;
#[cfg(feature = "runner")]
mod panics;
#[cfg(feature = "runner")]
mod plots;
#[cfg(feature = "runner")]
pub mod run;
pub mod spec;
#[cfg(feature = "runner")]
pub mod table;

pub use cases::{Case, Shard};
#[cfg(feature = "runner")]
pub use run::{Options, Outcome};
pub use spec::Spec;

/// A sweep's errors, each one line.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A field of the sweep file: `file[:line]: field: message`.
    #[error("{file}{}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default(), if field.is_empty() { String::new() } else { format!(": {field}") })]
    Spec {
        file: String,
        line: Option<usize>,
        field: String,
        message: String,
    },
    /// The base scenario's own error (its file, line and field).
    #[error("{0}")]
    Scenario(String),
    #[error("{0}")]
    Other(String),
}

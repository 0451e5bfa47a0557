//! A run's outputs: `log.csv`, `summary.json`, the effective `scenario.toml`, and plots in
//! PNG and SVG (joint torques, contact force, time stamp and fs, desired vs actual joints);
//! for a comparison of two runs, overlay plots and a Markdown table. The CLI's `run` and
//! `compare` and the GUI's export all write through [`write_run`] / [`write_comparison`].
//!
//! Everything is written into a staging folder beside the output folder and moved into
//! place only when complete, so a failure never leaves half-written files behind.

use std::fs;
use std::path::{Path, PathBuf};

use sim::{Log, Scenario, Simulation, Summary};

mod plots;
mod table;

use plots::{save_plot, Plot, Run};
pub use table::comparison_table;

/// Writing an output failed; the path says which file or folder, the source why (print
/// the chain, `{:#}` with anyhow, for both on one line).
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("cannot write {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write {}", path.display())]
    Csv {
        path: PathBuf,
        #[source]
        source: csv::Error,
    },
    #[error("cannot encode {}", path.display())]
    Png {
        path: PathBuf,
        #[source]
        source: png::EncodingError,
    },
    /// plotters reports its drawing errors as text only.
    #[error("{}: cannot draw the plot: {message}", path.display())]
    Plot { path: PathBuf, message: String },
    #[error("{}: exists and is not a folder", path.display())]
    NotAFolder { path: PathBuf },
}

impl ReportError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
    pub(crate) fn csv(path: &Path, source: csv::Error) -> Self {
        Self::Csv {
            path: path.to_path_buf(),
            source,
        }
    }
    pub(crate) fn png(path: &Path, source: png::EncodingError) -> Self {
        Self::Png {
            path: path.to_path_buf(),
            source,
        }
    }
    pub(crate) fn plot(path: &Path, message: impl std::fmt::Display) -> Self {
        Self::Plot {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}

/// Writes into a fresh staging folder with `fill`, then moves every entry into `out`
/// (created if missing; existing entries of the same name are replaced). On error the
/// staging folder is removed and `out` is untouched.
pub fn write_atomically(
    out: &Path,
    fill: impl FnOnce(&Path) -> Result<(), ReportError>,
) -> Result<(), ReportError> {
    if out.exists() && !out.is_dir() {
        return Err(ReportError::NotAFolder {
            path: out.to_path_buf(),
        });
    }
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent).map_err(|e| ReportError::io(&parent, e))?;
    let stamp = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let staging = parent.join(format!(".{name}.partial-{}-{stamp}", std::process::id()));
    fs::create_dir(&staging).map_err(|e| ReportError::io(&staging, e))?;
    let result = fill(&staging).and_then(|()| move_into(&staging, out));
    let _ = fs::remove_dir_all(&staging);
    result
}

fn move_into(staging: &Path, out: &Path) -> Result<(), ReportError> {
    if !out.exists() {
        return fs::rename(staging, out).map_err(|e| ReportError::io(out, e));
    }
    let entries = fs::read_dir(staging).map_err(|e| ReportError::io(staging, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| ReportError::io(staging, e))?;
        let target = out.join(entry.file_name());
        if target.is_dir() {
            fs::remove_dir_all(&target).map_err(|e| ReportError::io(&target, e))?;
        }
        fs::rename(entry.path(), &target).map_err(|e| ReportError::io(&target, e))?;
    }
    Ok(())
}

/// Writes one run's outputs into `dir` (atomically, see [`write_atomically`]).
pub fn write_run(dir: &Path, sim: &Simulation) -> Result<(), ReportError> {
    let summary = sim.summary();
    write_atomically(dir, |stage| {
        write_run_files(stage, sim.scenario(), sim.log(), &summary)
    })
}

/// The files of one run, written directly into `dir` (which must exist).
pub fn write_run_files(
    dir: &Path,
    scenario: &Scenario,
    log: &Log,
    summary: &Summary,
) -> Result<(), ReportError> {
    write_csv(&dir.join("log.csv"), log)?;
    let json = serde_json::to_string_pretty(summary).expect("a summary serialises");
    let path = dir.join("summary.json");
    fs::write(&path, json + "\n").map_err(|e| ReportError::io(&path, e))?;
    let path = dir.join("scenario.toml");
    let text = format!(
        "# The effective scenario of this run (from {}, with overrides applied).\n{}",
        scenario.source_name(),
        scenario.to_toml_string()
    );
    fs::write(&path, text).map_err(|e| ReportError::io(&path, e))?;
    let runs = [Run { label: "", log }];
    for plot in [
        Plot::JointTorques,
        Plot::ContactForce,
        Plot::TimeStamp,
        Plot::Joints,
    ] {
        save_plot(dir, plot.file_name(), &plot.panels(&runs))?;
    }
    Ok(())
}

/// `log.csv`: a header of column names, one row per logged tick.
pub fn write_csv(path: &Path, log: &Log) -> Result<(), ReportError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| ReportError::csv(path, e))?;
    w.write_record(log.columns())
        .map_err(|e| ReportError::csv(path, e))?;
    for i in 0..log.rows() {
        w.serialize(log.row(i))
            .map_err(|e| ReportError::csv(path, e))?;
    }
    w.flush().map_err(|e| ReportError::io(path, e))
}

/// Writes a comparison into `dir` (atomically): `scaling_off/` and `scaling_on/` with each
/// run's outputs, overlay plots and `comparison.md`. Returns the table.
pub fn write_comparison(
    dir: &Path,
    off: &Simulation,
    on: &Simulation,
) -> Result<String, ReportError> {
    let (s_off, s_on) = (off.summary(), on.summary());
    let table = comparison_table(&s_off, &s_on);
    write_atomically(dir, |stage| {
        for (name, sim, summary) in [("scaling_off", off, &s_off), ("scaling_on", on, &s_on)] {
            let sub = stage.join(name);
            fs::create_dir(&sub).map_err(|e| ReportError::io(&sub, e))?;
            write_run_files(&sub, sim.scenario(), sim.log(), summary)?;
        }
        let runs = [
            Run {
                label: "scaling off",
                log: off.log(),
            },
            Run {
                label: "scaling on",
                log: on.log(),
            },
        ];
        for plot in [Plot::ContactForce, Plot::TimeStamp, Plot::JointTorques] {
            save_plot(
                stage,
                &format!("compare_{}", plot.file_name()),
                &plot.panels(&runs),
            )?;
        }
        let md = format!(
            "# Scaling off vs on\n\nScenario: `{}`. Overlay plots: `compare_contact_force`, \
             `compare_time_stamp`, `compare_joint_torques` (PNG and SVG); each run's log, \
             summary and plots are in `scaling_off/` and `scaling_on/`.\n\n{table}",
            on.scenario().source_name()
        );
        let path = stage.join("comparison.md");
        fs::write(&path, md).map_err(|e| ReportError::io(&path, e))
    })?;
    Ok(table)
}

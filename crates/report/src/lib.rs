//! A run's outputs: `log.csv`, `summary.json`, the effective `scenario.toml`, and plots in
//! PNG and SVG (joint torques, contact force, time stamp and fs, desired vs actual joints,
//! and with the `[pfl]` columns in the log the approach speed towards each body region);
//! for a comparison of two runs, overlay plots and a Markdown table.
//!
//! - The CLI streams: [`stream_run`] drives a [`Simulation`] to its end writing `log.csv`
//!   row by row, so memory stays the same whatever the duration; the plots are drawn from
//!   a bounded min–max decimated [`Trace`] (every sample's envelope, no peak dropped).
//! - The GUI exports the log it holds in memory with [`write_run`], and with `log.mcap`
//!   by replaying the run ([`write_run_exported`]).
//! - With [`Outputs::mcap`], the stream also writes `log.mcap` ([`McapLog`]): every tick
//!   as ROS 2 messages (joint states, tf, contacts, obstacles, the loop's signals).
//!
//! - A comparison of reactions (`safetrack compare`, the Python `compare`):
//!   [`compare::Comparison`].
//!
//! Everything is written into a [`Staging`] folder on the output's filesystem and moved
//! into place only when complete (see `staging.rs`); a diverged run is written too, its
//! summary saying `"status": "diverged"`.

use std::fs;
use std::path::{Path, PathBuf};

use sim::{Log, Scenario, Simulation, Summary};

mod cdr;
pub mod compare;
mod decimate;
pub mod mcap_log;
pub mod palette;
mod plots;
mod replay;
mod robot_description;
mod ros2msg;
mod staging;
mod table;

pub use decimate::{Trace, MAX_BUCKETS};
pub use mcap_log::McapLog;
use plots::{save_plot, Plot, Run};
pub use replay::{write_run_exported, McapExport};
pub use staging::{write_atomically, Staging};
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
    #[error("cannot write {}", path.display())]
    Mcap {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    /// An input an output is made from (the URDF text of `/robot_description`).
    #[error("{}: {problem}", path.display())]
    Read { path: PathBuf, problem: String },
    #[error("cannot encode {}", path.display())]
    Png {
        path: PathBuf,
        #[source]
        source: png::EncodingError,
    },
    /// plotters reports its drawing errors as text only.
    #[error("{}: cannot draw the plot: {message}", path.display())]
    Plot { path: PathBuf, message: String },
    #[error("{}: exists and is not a folder; nothing was moved into the output", path.display())]
    NotAFolder { path: PathBuf },
    #[error("{}: is a folder where the run writes a file; nothing was moved into the output", path.display())]
    NotAFile { path: PathBuf },
    #[error(
        "cannot move {} to {}{}",
        from.display(),
        to.display(),
        if *copying { " (copying it across filesystems)" } else { "" }
    )]
    Move {
        from: PathBuf,
        to: PathBuf,
        copying: bool,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "{}: is the input scenario and the run would write {} over it; refused, nothing \
         was run or written (the input is never overwritten): choose another --out",
        input.display(),
        output.display()
    )]
    WouldOverwriteInput { input: PathBuf, output: PathBuf },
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
    pub(crate) fn mcap(path: &Path, source: mcap::McapError) -> Self {
        Self::Mcap {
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
    pub(crate) fn moving(from: &Path, to: &Path, copying: bool, source: std::io::Error) -> Self {
        Self::Move {
            from: from.to_path_buf(),
            to: to.to_path_buf(),
            copying,
            source,
        }
    }
}

/// The plots of one run, and the overlays of a comparison; a [`Plot::optional`] one is
/// written only when the logs have its columns.
const RUN_PLOTS: [Plot; 5] = [
    Plot::JointTorques,
    Plot::ContactForce,
    Plot::TimeStamp,
    Plot::Joints,
    Plot::ApproachSpeed,
];
const OVERLAY_PLOTS: [Plot; 4] = [
    Plot::ContactForce,
    Plot::TimeStamp,
    Plot::JointTorques,
    Plot::ApproachSpeed,
];

/// What an output folder holds: one run, or a comparison of runs in these subfolders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout<'a> {
    Run,
    Comparison(&'a [&'a str]),
}

impl Layout<'_> {
    /// Every file always written, relative to the output folder.
    pub fn files(self) -> Vec<PathBuf> {
        self.listed(false)
    }

    /// Every file that may be written: [`Layout::files`] and the plots written only when
    /// the log has their columns (`approach_speed`).
    pub fn possible_files(self) -> Vec<PathBuf> {
        self.listed(true)
    }

    fn listed(self, optional: bool) -> Vec<PathBuf> {
        let plots = |list: &'static [Plot]| {
            list.iter()
                .filter(move |p| optional || !p.optional())
                .map(|p| p.file_name())
        };
        let run: Vec<String> = ["log.csv", "log.units.json", "summary.json", "scenario.toml"]
            .into_iter()
            .map(String::from)
            .chain(plots(&RUN_PLOTS).flat_map(plot_files))
            .collect();
        match self {
            Layout::Run => run.into_iter().map(PathBuf::from).collect(),
            Layout::Comparison(folders) => folders
                .iter()
                .flat_map(|d| run.iter().map(move |f| Path::new(d).join(f)))
                .chain(
                    plots(&OVERLAY_PLOTS)
                        .flat_map(|p| plot_files(&format!("compare_{p}")))
                        .chain(["comparison.md".to_string()])
                        .map(PathBuf::from),
                )
                .collect(),
        }
    }
}

fn plot_files(name: &str) -> [String; 2] {
    [format!("{name}.png"), format!("{name}.svg")]
}

/// Refuses an output folder where the run would write over its own input file (say
/// `--scenario D/scenario.toml --out D`): checked before running, so nothing is written.
pub fn check_input_kept(input: &Path, out: &Path, layout: Layout) -> Result<(), ReportError> {
    for file in layout.possible_files() {
        let output = out.join(file);
        if same_file(input, &output) {
            return Err(ReportError::WouldOverwriteInput {
                input: input.to_path_buf(),
                output,
            });
        }
    }
    Ok(())
}

/// Both paths name one existing file (through links, `..` or another spelling).
fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (fs::metadata(a), fs::metadata(b)) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        ma.dev() == mb.dev() && ma.ino() == mb.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (ma, mb);
        fs::canonicalize(a).ok() == fs::canonicalize(b).ok()
    }
}

/// Writes one run held in memory (the GUI's) into `dir`, atomically.
pub fn write_run(dir: &Path, sim: &Simulation) -> Result<(), ReportError> {
    write_run_as(dir, sim, sim.scenario())
}

/// [`write_run`] with `scenario` as the run's `scenario.toml`: for a driver that changed
/// the loop live (the GUI), the scenario that reproduces the run (its changes as
/// `[[events]]`).
pub fn write_run_as(dir: &Path, sim: &Simulation, scenario: &Scenario) -> Result<(), ReportError> {
    write_atomically(dir, |stage| {
        write_held_log(stage, sim)?;
        let trace = Trace::from_log(sim.log());
        write_run_rest(stage, scenario, &sim.summary(), &trace)
    })
}

/// `log.csv` (and `log.units.json`) of the log `sim` holds, into `dir`.
fn write_held_log(dir: &Path, sim: &Simulation) -> Result<(), ReportError> {
    let mut csv = CsvLog::create(&dir.join("log.csv"), sim.log())?;
    csv.append(sim.log())?;
    csv.finish()
}

/// The optional files of a streamed run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Outputs {
    /// `log.mcap` beside `log.csv` (see [`mcap_log`]); the scenario's `[output] mcap`
    /// asks for it too.
    pub mcap: bool,
}

/// Whether a run of `scenario` writes `log.mcap`: when its driver asks (`--mcap`, the GUI's
/// box, `keep_logs` with `mcap`) or its `[output] mcap` does. The one rule every writer of
/// a run follows.
pub fn mcap_asked(asked: bool, scenario: &Scenario) -> bool {
    asked || scenario.output.mcap
}

/// Runs `sim` to its end, or until it diverges, writing its outputs into `dir` (a
/// folder that exists, usually a [`Staging`] one): `log.csv` row by row as the run goes,
/// the log drained after every chunk of ticks so it never grows; then the summary, the
/// effective scenario and the plots. `progress(done, total)` is called about every 1 %.
/// Returns the decimated trace, for overlays.
pub fn stream_run(
    dir: &Path,
    sim: &mut Simulation,
    progress: impl FnMut(usize, usize),
) -> Result<Trace, ReportError> {
    stream_run_with(dir, sim, Outputs::default(), progress)
}

/// [`stream_run`] with the optional `outputs` too.
pub fn stream_run_with(
    dir: &Path,
    sim: &mut Simulation,
    outputs: Outputs,
    mut progress: impl FnMut(usize, usize),
) -> Result<Trace, ReportError> {
    let path = dir.join("log.csv");
    let mut csv = CsvLog::create(&path, sim.log())?;
    let mut trace = Trace::like(sim.log());
    let mut mcap = match mcap_asked(outputs.mcap, sim.scenario()) {
        true => Some(McapLog::create(&dir.join("log.mcap"), sim)?),
        false => None,
    };
    // At most the ticks whose rows fit in the preallocated log, so it never reallocates.
    let step = sim
        .log_chunk_ticks()
        .min(sim.total_ticks().div_ceil(100))
        .max(1);
    loop {
        csv.append(sim.log())?;
        trace.extend(sim.log());
        sim.log_mut().clear();
        if sim.finished() {
            break;
        }
        match mcap.as_mut() {
            Some(m) => run_recording(sim, step, m)?,
            None => sim.run_for(step),
        }
        progress(sim.ticks_done(), sim.total_ticks());
    }
    csv.finish()?;
    let summary = sim.summary();
    if let Some(m) = mcap {
        m.finish(&summary)?;
    }
    write_run_rest(dir, sim.scenario(), &summary, &trace)?;
    Ok(trace)
}

/// Up to `ticks` ticks one at a time, each written to `mcap` after it ran; the summary's
/// wall time counts the ticks alone, as [`Simulation::run_for`]'s does.
pub fn run_recording(
    sim: &mut Simulation,
    ticks: usize,
    mcap: &mut McapLog,
) -> Result<(), ReportError> {
    for _ in 0..ticks {
        if sim.finished() {
            break;
        }
        let start = std::time::Instant::now();
        sim.tick();
        sim.add_wall_time(start.elapsed().as_secs_f64());
        mcap.record(sim)?;
    }
    Ok(())
}

/// Everything of one run but its log: summary, effective scenario, plots.
fn write_run_rest(
    dir: &Path,
    scenario: &Scenario,
    summary: &Summary,
    trace: &Trace,
) -> Result<(), ReportError> {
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
    let runs = [Run { label: "", trace }];
    for plot in RUN_PLOTS {
        let panels = plot.panels(&runs);
        // An optional plot whose columns the log lacks: no file.
        if !panels.is_empty() {
            save_plot(dir, plot.file_name(), &panels)?;
        }
    }
    Ok(())
}

/// One run of a comparison: its label (a table column, a legend entry), its summary and
/// the decimated signals its plots are drawn from.
pub struct ComparedRun<'a> {
    pub label: &'a str,
    pub summary: &'a Summary,
    pub trace: &'a Trace,
}

/// The comparison's own files beside the runs' subfolders (`folders`, in the order of
/// `runs`): overlay plots and `comparison.md` titled `title`. Returns the table.
pub fn write_comparison_files(
    dir: &Path,
    scenario_name: &str,
    title: &str,
    runs: &[ComparedRun],
    folders: &[&str],
) -> Result<String, ReportError> {
    let columns: Vec<(&str, &Summary)> = runs.iter().map(|r| (r.label, r.summary)).collect();
    let table = comparison_table(&columns);
    let plotted: Vec<Run> = runs
        .iter()
        .map(|r| Run {
            label: r.label,
            trace: r.trace,
        })
        .collect();
    let mut written = Vec::new();
    for plot in OVERLAY_PLOTS {
        let panels = plot.panels(&plotted);
        if !panels.is_empty() {
            let name = format!("compare_{}", plot.file_name());
            save_plot(dir, &name, &panels)?;
            written.push(format!("`{name}`"));
        }
    }
    let listed: Vec<String> = folders.iter().map(|f| format!("`{f}/`")).collect();
    let md = format!(
        "# {title}\n\nScenario: `{scenario_name}`. Overlay plots: {} (PNG and SVG); each \
         run's log, summary and plots are in {}. Detection delay is first contact \
         to the first tick that slowed the motion; \"still from\" the time after which every \
         joint stayed below 1e-3 rad/s; the task is completed when the arm ends within \
         0.01 rad of its goal.\n\n{table}",
        written.join(", "),
        listed.join(", ")
    );
    let path = dir.join("comparison.md");
    fs::write(&path, md).map_err(|e| ReportError::io(&path, e))?;
    Ok(table)
}

/// `log.csv` written as it goes: a header of column names, then one row per logged tick.
struct CsvLog {
    writer: csv::Writer<fs::File>,
    path: PathBuf,
}

impl CsvLog {
    /// Also writes `log.units.json` beside it, `{column: unit}` for every column, so the
    /// CSV itself stays a plain header plus rows.
    fn create(path: &Path, log: &Log) -> Result<Self, ReportError> {
        let units: serde_json::Map<String, serde_json::Value> = log
            .column_units()
            .into_iter()
            .map(|(c, u)| (c.to_string(), serde_json::Value::from(u)))
            .collect();
        let units_path = path.with_file_name("log.units.json");
        let json = serde_json::to_string_pretty(&units).expect("a map serialises") + "\n";
        fs::write(&units_path, json).map_err(|e| ReportError::io(&units_path, e))?;
        let mut writer = csv::WriterBuilder::new()
            .buffer_capacity(1 << 16)
            .from_path(path)
            .map_err(|e| ReportError::csv(path, e))?;
        writer
            .write_record(log.columns())
            .map_err(|e| ReportError::csv(path, e))?;
        Ok(Self {
            writer,
            path: path.to_path_buf(),
        })
    }

    fn append(&mut self, log: &Log) -> Result<(), ReportError> {
        for i in 0..log.rows() {
            self.writer
                .serialize(log.row(i))
                .map_err(|e| ReportError::csv(&self.path, e))?;
        }
        Ok(())
    }

    fn finish(mut self) -> Result<(), ReportError> {
        self.writer
            .flush()
            .map_err(|e| ReportError::io(&self.path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn short_run(duration: f64) -> Simulation {
        let mut sc = Scenario::seed();
        sc.apply_set(&format!("simulation.duration={duration}"))
            .unwrap();
        sc.apply_set("simulation.substeps=1").unwrap();
        Simulation::new(&sc).unwrap()
    }

    #[test]
    fn streaming_writes_every_row_without_growing_the_log() {
        let tmp = tempfile::tempdir().unwrap();
        let mut sim = short_run(25.0); // 25 000 rows, 2.5 times the preallocated log
        let capacity = sim.log().capacity_rows();
        assert!(capacity * 2 < sim.total_ticks());
        let mut calls = 0;
        let trace = stream_run(tmp.path(), &mut sim, |_, _| calls += 1).unwrap();
        assert_eq!(sim.log().capacity_rows(), capacity, "the log grew");
        assert!(sim.log().is_empty());
        assert!((50..=101).contains(&calls), "{calls} progress calls");
        assert_eq!(trace.rows(), 25_000);
        let csv = fs::read_to_string(tmp.path().join("log.csv")).unwrap();
        assert_eq!(csv.lines().count(), 25_001);
        let last = csv.lines().last().unwrap();
        let t: f64 = last.split(',').next().unwrap().parse().unwrap();
        assert!((t - 24.999).abs() < 1e-9, "last row at t = {t}");
        let summary = fs::read_to_string(tmp.path().join("summary.json")).unwrap();
        assert!(summary.contains("\"status\": \"ok\""), "{summary}");
        for f in Layout::Run.files() {
            assert!(tmp.path().join(&f).is_file(), "{} missing", f.display());
        }
    }

    #[test]
    fn the_streamed_log_matches_the_in_memory_one() {
        let tmp = tempfile::tempdir().unwrap();
        let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
        fs::create_dir(&a).unwrap();
        let mut streamed = short_run(0.7);
        stream_run(&a, &mut streamed, |_, _| {}).unwrap();
        let mut held = short_run(0.7);
        held.run_to_end(|_, _| {}).unwrap();
        write_run(&b, &held).unwrap();
        let read = |d: &Path| fs::read_to_string(d.join("log.csv")).unwrap();
        assert_eq!(read(&a), read(&b));
    }

    #[test]
    fn the_input_is_recognised_under_another_spelling() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path().join("d");
        fs::create_dir_all(d.join("scaling_on")).unwrap();
        fs::write(d.join("scenario.toml"), "").unwrap();
        fs::write(d.join("scaling_on/scenario.toml"), "").unwrap();
        fs::write(d.join("other.toml"), "").unwrap();
        let input = d.join("scaling_on/../scenario.toml");
        let err = check_input_kept(&input, &d, Layout::Run).unwrap_err();
        assert!(err.to_string().contains("never overwritten"), "{err}");
        assert!(check_input_kept(
            &input,
            &d,
            Layout::Comparison(&["scaling_off", "scaling_on"])
        )
        .is_ok());
        let input = d.join("scaling_on/scenario.toml");
        assert!(check_input_kept(
            &input,
            &d,
            Layout::Comparison(&["scaling_off", "scaling_on"])
        )
        .is_err());
        assert!(check_input_kept(&d.join("other.toml"), &d, Layout::Run).is_ok());
        assert!(check_input_kept(&input, &tmp.path().join("new"), Layout::Run).is_ok());
    }
}

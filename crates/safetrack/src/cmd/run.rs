//! `safetrack run`: one scenario, headless; writes log.csv, summary.json, scenario.toml and
//! plots (and with `--mcap` log.mcap) into the output folder (`./safetrack-run` by default). The log is streamed to
//! disk as the run goes, so memory does not grow with the duration. A diverging run is
//! written too (its summary says so), then reported on stderr with exit code 1.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Result;

/// `println!` that ignores a closed stdout (`safetrack run | head -1`) instead of
/// panicking: the results are on disk either way.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}
use report::{Layout, Staging, Trace};
use sim::{Scenario, Simulation, Summary};
pub(crate) use {out, outln};

/// Exit code of a run that diverged (its outputs are written); 2 is for bad input.
pub const EXIT_DIVERGED: i32 = 1;

/// The flags `run` and `compare` share: which scenario, and how to show progress.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Input {
    /// Scenario file (TOML). Without it, the built-in seed scenario.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Override one field, VALUE in TOML syntax (repeatable), e.g.
    /// `--set scaling.enabled=false` or `--set obstacle.point=[0.8,0,0]`.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// Change a live setting at a time (repeatable): `T:KEY=VALUE`, T in s, KEY one of an
    /// `[[events]]` entry's (docs/guide/scenario-reference.md), e.g.
    /// `--event 2.3:scaling.enabled=false` or `--event 1.5:obstacle.offset=-0.02`; added to
    /// the scenario's `[[events]]` in time order, after the `--set`s.
    #[arg(long = "event", value_name = "T:KEY=VALUE")]
    pub event: Vec<String>,
    /// A folder `package://PKG/...` mesh names are looked up in (repeatable): the folder of
    /// package PKG, or one holding PKG/. Searched first, then the scenario's
    /// `robot.package_dirs`, `ROS_PACKAGE_PATH`, and the folders above the URDF.
    #[arg(long = "package-dir", value_name = "DIR")]
    pub package_dir: Vec<PathBuf>,
    /// Also write `log.mcap` beside `log.csv`: every control tick as ROS 2 messages
    /// (joint states, tf, contacts, obstacles, the loop's signals) for Foxglove, `ros2 bag`
    /// and Python's `mcap` readers (docs/guide/mcap.md).
    #[arg(long)]
    pub mcap: bool,
    /// No progress bar, even on a terminal (`--quiet`, a global flag: set by `main`).
    #[arg(skip)]
    pub quiet: bool,
}

impl Input {
    /// The optional files each run writes.
    pub fn outputs(&self) -> report::Outputs {
        report::Outputs { mcap: self.mcap }
    }

    /// The scenario with the overrides applied; refused if the output folder `out` would
    /// receive a file over the scenario file itself.
    pub fn load(&self, out: &Path, layout: Layout) -> Result<Scenario> {
        let mut sc = Scenario::load(self.scenario.as_deref(), &self.set)?;
        sc.add_package_dirs(&self.package_dir);
        for e in &self.event {
            sc.add_event_arg(e)?;
        }
        if let Some(input) = &self.scenario {
            report::check_input_kept(input, out, layout)?;
        }
        Ok(sc)
    }
}

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    #[command(flatten)]
    pub input: Input,
    /// Output folder (created). Files the run writes replace those of the same name;
    /// anything else in it is kept.
    #[arg(long, value_name = "DIR", default_value = "safetrack-run")]
    pub out: PathBuf,
}

/// Streams a simulation to its end (or its divergence) into `dir` with a progress bar
/// on a terminal (none otherwise); returns the decimated trace for overlays.
pub fn stream_with_progress(
    dir: &Path,
    sim: &mut Simulation,
    label: &str,
    quiet: bool,
    outputs: report::Outputs,
) -> Result<Trace> {
    if quiet || !std::io::stderr().is_terminal() {
        return Ok(report::stream_run_with(dir, sim, outputs, |_, _| {})?);
    }
    let bar = indicatif::ProgressBar::new(sim.total_ticks() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix:>12} [{bar:40}] {percent:>3}% {elapsed}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    let trace = report::stream_run_with(dir, sim, outputs, |done, _| bar.set_position(done as u64));
    bar.finish_and_clear();
    Ok(trace?)
}

pub fn print_summary(s: &Summary) {
    let first = s
        .first_contact_time
        .map_or("none".to_string(), |t| format!("{t:.3} s"));
    outln!(
        "peak contact force {:.1} N, final {:.1} N (mean {:.1} N over the last 0.5 s), \
         first contact {first}, {} contact onsets, max tick torque jump {:.2} N·m, \
         final time stamp {:.3} s (fs {:.3}), final joint error {:.4} rad, {} ticks in {:.3} s; \
         ISO/TS 15066: {}",
        s.peak_contact_force,
        s.final_contact_force,
        s.mean_contact_force_last_0_5s,
        s.contact_onsets,
        s.max_tick_torque_jump,
        s.final_time_stamp,
        s.final_fs,
        s.final_joint_error,
        s.ticks,
        s.wall_time_s,
        iso_line(s)
    );
}

/// The run's verdict with each obstacle's: `fail (forearm fail, wall no_limit)`.
fn iso_line(s: &Summary) -> String {
    if s.obstacles.is_empty() {
        return s.iso_verdict.to_string();
    }
    let each: Vec<String> = s
        .obstacles
        .iter()
        .map(|o| format!("{} {}", o.name, o.verdict))
        .collect();
    format!("{} ({})", s.iso_verdict, each.join(", "))
}

pub fn run(args: Args) -> Result<i32> {
    let sc = args.input.load(&args.out, Layout::Run)?;
    let mut sim = Simulation::new(&sc)?;
    for w in sim.warnings() {
        eprintln!("warning: {w}");
    }
    let label = if sc.scaling.enabled {
        "scaling on"
    } else {
        "scaling off"
    };
    let staging = Staging::new(&args.out)?;
    let outputs = args.input.outputs();
    stream_with_progress(staging.path(), &mut sim, label, args.input.quiet, outputs)?;
    staging.commit()?;
    print_summary(&sim.summary());
    outln!("wrote {}", args.out.display());
    if let Some(d) = sim.diverged() {
        eprintln!(
            "error: {d} (written to {} with \"status\": \"diverged\")",
            args.out.display()
        );
        return Ok(EXIT_DIVERGED);
    }
    Ok(0)
}

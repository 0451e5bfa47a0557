//! `safetrack run`: one scenario, headless; writes log.csv, summary.json, scenario.toml and
//! plots into the output folder.

use std::io::IsTerminal;
use std::path::PathBuf;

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
use sim::{Scenario, Simulation, Summary};
pub(crate) use {out, outln};

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Scenario file (TOML). Without it, the built-in seed scenario.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Override one field, VALUE in TOML syntax (repeatable), e.g.
    /// `--set scaling.enabled=false` or `--set obstacle.point=[0.8,0,0]`.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// Output folder (created; files of the same name are replaced).
    #[arg(long, value_name = "DIR", default_value = "safetrack-out")]
    pub out: PathBuf,
    /// No progress bar, even on a terminal.
    #[arg(long)]
    pub quiet: bool,
}

impl Default for Args {
    /// The bare `safetrack`: the built-in seed scenario into `./safetrack-out`.
    fn default() -> Self {
        Self {
            scenario: None,
            set: Vec::new(),
            out: PathBuf::from("safetrack-out"),
            quiet: false,
        }
    }
}

/// Runs a simulation to its end with a progress bar on a terminal (none otherwise); a
/// diverging run is an error naming the time and the quantity.
pub fn run_with_progress(sim: &mut Simulation, label: &str, quiet: bool) -> Result<Summary> {
    if quiet || !std::io::stderr().is_terminal() {
        return Ok(sim.run_to_end(|_, _| {})?);
    }
    let bar = indicatif::ProgressBar::new(sim.total_ticks() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix:>12} [{bar:40}] {percent:>3}% {elapsed}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    let summary = sim.run_to_end(|done, _| bar.set_position(done as u64));
    bar.finish_and_clear();
    Ok(summary?)
}

pub fn print_summary(s: &Summary) {
    let first = s
        .first_contact_time
        .map_or("none".to_string(), |t| format!("{t:.3} s"));
    outln!(
        "peak contact force {:.1} N, final {:.1} N, first contact {first}, final time stamp {:.3} s (fs {:.3}), \
         final joint error {:.4} rad, {} ticks in {:.3} s",
        s.peak_contact_force,
        s.final_contact_force,
        s.final_time_stamp,
        s.final_fs,
        s.final_joint_error,
        s.ticks,
        s.wall_time_s
    );
}

pub fn run(args: Args) -> Result<i32> {
    let sc = Scenario::load(args.scenario.as_deref(), &args.set)?;
    let mut sim = Simulation::new(&sc)?;
    let label = if sc.scaling.enabled {
        "scaling on"
    } else {
        "scaling off"
    };
    let summary = run_with_progress(&mut sim, label, args.quiet)?;
    report::write_run(&args.out, &sim)?;
    print_summary(&summary);
    outln!("wrote {}", args.out.display());
    Ok(0)
}

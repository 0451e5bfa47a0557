//! `safetrack sweep`: every case of a sweep file on all cores into one table
//! (`results.parquet`, `results.csv`) and a page (`sweep.md`); resumable; one shard of a
//! cluster's job array with `--shard`; `safetrack sweep merge DIR` joins the shards.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{bail, Result};
use sweep::{Options, Shard, Spec};

use super::run::outln;

#[derive(clap::Args, Debug, Clone)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep file (TOML): a base scenario, [axes], optionally [random] and [report].
    #[arg(long, value_name = "FILE", required = true)]
    pub spec: Option<PathBuf>,
    /// Output folder: results.parquet, results.csv, sweep.md, plots/, journal.jsonl. Run
    /// again with the same folder, a sweep does only the cases not yet finished.
    #[arg(long, value_name = "DIR", required = true)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Keep each case's log, summary and plots in DIR/cases/ID/ (off: a worker holds only
    /// one run's statistics).
    #[arg(long)]
    pub keep_logs: bool,
    /// With --keep-logs, also each case's log.mcap (the run as ROS 2 messages,
    /// docs/guide/mcap.md), as a base scenario's `[output] mcap = true` asks too.
    #[arg(long)]
    pub mcap: bool,
    /// Run every case alone. By default cases that share a robot and its integrator step
    /// run four at a time in lockstep (one SIMD kernel call per integrator stage for the
    /// four), each with the results it has alone to the bit; this flag is to compare the
    /// time. Cases with --keep-logs always run alone.
    #[arg(long)]
    pub no_batch: bool,
    /// Run only shard K of N (K from 1 to N) into DIR/shards/K-of-N.parquet; `auto`: from a
    /// Slurm job array (SLURM_ARRAY_TASK_ID, _MIN, _COUNT) or a Kubernetes indexed job
    /// (JOB_COMPLETION_INDEX, with --shards N).
    #[arg(long, value_name = "K/N|auto")]
    pub shard: Option<String>,
    /// The number of shards, for --shard auto under Kubernetes (checked under Slurm).
    #[arg(long, value_name = "N")]
    pub shards: Option<u64>,
    /// The column the page ranks the best cases by, lowest first (default: the sweep
    /// file's [report] metric, else mean_contact_force_last_0_5s).
    #[arg(long, value_name = "NAME")]
    pub metric: Option<String>,
    /// A folder `package://PKG/...` mesh names are looked up in (repeatable), before the
    /// base scenario's `robot.package_dirs`; see `safetrack run --help`.
    #[arg(long = "package-dir", value_name = "DIR")]
    pub package_dir: Vec<PathBuf>,
    /// No progress bar (`--quiet`, a global flag: set by `main`).
    #[arg(skip)]
    pub quiet: bool,
}

#[derive(clap::Subcommand, Debug, Clone)]
pub enum SweepCommand {
    /// Join the shards in DIR/shards/ into DIR/results.parquet, results.csv and sweep.md,
    /// checking that every case is there exactly once.
    Merge {
        /// The --out folder the shards wrote into.
        dir: PathBuf,
    },
}

pub fn run(args: Args) -> Result<i32> {
    if let Some(SweepCommand::Merge { dir }) = &args.command {
        let m = sweep::merge::merge(dir)?;
        outln!(
            "merged {} shards, {} cases, into {} (and results.csv, sweep.md)",
            m.shards,
            m.cases,
            m.table.display()
        );
        return Ok(0);
    }
    let (Some(spec_path), Some(out)) = (&args.spec, &args.out) else {
        bail!("sweep: --spec FILE and --out DIR are required");
    };
    if args.jobs == Some(0) {
        bail!("--jobs 0: give at least one worker");
    }
    let shard = match args.shard.as_deref() {
        None => {
            if args.shards.is_some() {
                bail!("--shards N is for --shard auto");
            }
            None
        }
        Some("auto") => Some(
            Shard::from_env(|k| std::env::var(k).ok(), args.shards).map_err(anyhow::Error::msg)?,
        ),
        Some(s) => {
            if args.shards.is_some() {
                bail!("--shards N is for --shard auto; --shard {s} already says N");
            }
            Some(Shard::parse(s).map_err(anyhow::Error::msg)?)
        }
    };
    let mut spec = Spec::from_file(spec_path)?;
    spec.base.add_package_dirs(&args.package_dir);
    if let Some(m) = &args.metric {
        spec.report.metric = Some(m.clone());
    }
    if out.is_file() {
        bail!("{}: is a file; --out names a folder", out.display());
    }
    if args.mcap && !args.keep_logs {
        bail!("--mcap writes each kept case's log.mcap: add --keep-logs (no case log is kept without it)");
    }
    if spec.base.output.mcap && !args.keep_logs {
        eprintln!(
            "note: {}: the base scenario's [output] mcap = true writes a log.mcap only for \
             the cases whose logs are kept (--keep-logs); none are",
            spec.file()
        );
    }
    let opts = Options {
        jobs: args.jobs,
        keep_logs: args.keep_logs,
        mcap: args.mcap,
        shard,
        no_batch: args.no_batch,
    };
    let show_bar = !args.quiet && std::io::stderr().is_terminal();
    let bar = indicatif::ProgressBar::hidden();
    // A large sweep starts at once: a sample is checked first, the other cases as they
    // run. Say so, and show the bar from the start.
    let cases = sweep::cases::shard_len(spec.case_count(), shard);
    if !args.quiet && cases > sweep::cases::CHECK_ALL_UP_TO {
        eprintln!(
            "sweep: {cases} cases{}: checking {} of them now (the first, the last and some \
             between), each of the others as it runs",
            shard
                .map(|s| format!(" in shard {}/{}", s.k, s.n))
                .unwrap_or_default(),
            spec.sample_ids(shard).len()
        );
    }
    // A journal row is some 2.5 kB: a resume reads at most MAX_JOURNAL_BYTES of them.
    let resumable = sweep::journal::MAX_JOURNAL_BYTES / 2500;
    if !args.quiet && cases > resumable {
        eprintln!(
            "note: {cases} cases in one journal: past some {resumable} finished cases the \
             journal outgrows the {} a resume reads back; run this sweep as shards \
             (--shard K/N, each under {resumable} cases) to keep it resumable",
            dynamics::file_size(sweep::journal::MAX_JOURNAL_BYTES)
        );
    }
    if show_bar {
        bar.set_style(
            indicatif::ProgressStyle::with_template("{prefix:>8} {spinner} {msg}, {elapsed}")
                .expect("a valid template"),
        );
        bar.set_prefix("sweep");
        bar.set_message("checking the cases");
        bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
    }
    let what = shard
        .map(|s| format!(" (shard {}/{})", s.k, s.n))
        .unwrap_or_default();
    let outcome = sweep::run::run(
        &spec,
        out,
        &opts,
        |invalid, pending| {
            bar.suspend(|| {
                for m in invalid.iter().take(10) {
                    eprintln!("invalid: {m}");
                }
                if invalid.len() > 10 {
                    eprintln!(
                        "invalid: … and {} more (every one is a row with status invalid)",
                        invalid.len() - 10
                    );
                }
            });
            if show_bar {
                bar.set_length(pending);
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{prefix:>8} [{bar:40}] {pos}/{len} cases, {elapsed} elapsed, ETA {eta}",
                    )
                    .expect("a valid template")
                    .progress_chars("=> "),
                );
                bar.set_message("");
            }
        },
        |done, _| bar.set_position(done),
    )?;
    bar.finish_and_clear();
    outln!(
        "{} cases{what}: {} ok, {} diverged, {} invalid; {} run now in {:.2} s ({:.2} s of loops), {} already done",
        outcome.cases,
        outcome.ok,
        outcome.diverged,
        outcome.invalid,
        outcome.done_now,
        outcome.wall_s,
        outcome.loop_s,
        outcome.skipped
    );
    if shard.is_some() {
        outln!(
            "wrote {}; when every shard is done: safetrack sweep merge {}",
            outcome.table.display(),
            out.display()
        );
    } else {
        outln!(
            "wrote {} (and results.csv, sweep.md)",
            outcome.table.display()
        );
    }
    Ok(0)
}

//! Running a sweep: the cases of this shard validated first (all of a small sweep, a
//! sample of a large one, whose other cases are validated as they run), then run on a
//! rayon pool, enumerated lazily from their ids,
//! each finished case journaled at once; the tables and the page are rebuilt from the
//! journal at the end.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use sim::{Scenario, Simulation};

use crate::cases::{Case, Shard};
use crate::journal::{Header, Journal};
use crate::spec::Spec;
use crate::table::{flatten_into, Cell, Row, TableMeta};
use crate::SweepError;

/// fs below which a run counts as slowed down (a "false slowdown" when nothing was hit).
pub const SLOWDOWN_FS: f64 = 0.95;

#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Worker threads; `None`: one per core.
    pub jobs: Option<usize>,
    /// Keep each case's log and plots in `DIR/cases/ID/` (memory per worker: that run's
    /// log).
    pub keep_logs: bool,
    /// With `keep_logs`, also each case's `log.mcap` (as the base scenario's `[output]
    /// mcap` asks too).
    pub mcap: bool,
    pub shard: Option<Shard>,
    /// Run every case alone: no batched loop (`--no-batch`, to compare; each case's row
    /// is the same either way, `wall_time_s` aside).
    pub no_batch: bool,
}

/// Where a case's log goes, when kept: `DIR/ID/`, and whether with its `log.mcap`.
#[derive(Clone, Debug)]
pub struct KeptLogs {
    pub dir: PathBuf,
    pub mcap: bool,
}

/// What a sweep did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    /// Cases of this shard (all of them unsharded).
    pub cases: u64,
    /// Already in the journal when the sweep started (resumed).
    pub skipped: u64,
    /// Run (or found invalid) now.
    pub done_now: u64,
    pub ok: u64,
    pub diverged: u64,
    pub invalid: u64,
    /// Cases whose run panicked (a bug of safetrack): each a row with status `error` and
    /// the panic's message; done, so a resume does not run them again.
    pub error: u64,
    /// Wall time of the run phase (s), and the sum of the cases' loop times in it (s).
    pub wall_s: f64,
    pub loop_s: f64,
    /// The table written (results.parquet, or shards/K-of-N.parquet).
    pub table: PathBuf,
    /// The first invalid cases' messages (at most 10), for the report before running.
    pub invalid_messages: Vec<String>,
}

/// Where a sweep (or one shard of it) keeps its journal and writes its table.
pub fn paths(out: &Path, shard: Option<Shard>) -> (PathBuf, PathBuf) {
    match shard {
        None => (out.join("journal.jsonl"), out.join("results.parquet")),
        Some(s) => (
            out.join("shards").join(format!("{}.jsonl", s.stem())),
            out.join("shards").join(format!("{}.parquet", s.stem())),
        ),
    }
}

/// Runs the sweep `spec` into `out`. `before_run(invalid messages, pending count)` is
/// called once validation is done and before any case runs; `progress(done, pending)`
/// after each case.
pub fn run(
    spec: &Spec,
    out: &Path,
    opts: &Options,
    before_run: impl FnOnce(&[String], u64) + Send,
    progress: impl Fn(u64, u64) + Sync + Send,
) -> Result<Outcome, SweepError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.unwrap_or(0))
        .build()
        .map_err(|e| SweepError::Other(format!("cannot start the workers: {e}")))?;
    pool.install(|| run_in_pool(spec, out, opts, before_run, progress))
}

fn run_in_pool(
    spec: &Spec,
    out: &Path,
    opts: &Options,
    before_run: impl FnOnce(&[String], u64) + Send,
    progress: impl Fn(u64, u64) + Sync + Send,
) -> Result<Outcome, SweepError> {
    let total = spec.case_count();
    let in_shard = |id: u64| opts.shard.is_none_or(|s| s.holds(id));
    let shard_cases = crate::cases::shard_len(total, opts.shard);
    // Checked before anything runs: every case of a small sweep, a sample of a large one
    // (the others are checked each as it runs, by the same checks).
    let sample = spec.sample_ids(opts.shard);
    let prepared: HashMap<u64, Result<(), String>> =
        sample.iter().copied().zip(spec.prepare(&sample)?).collect();
    let invalid: Vec<String> = sample
        .iter()
        .filter_map(|id| {
            prepared[id]
                .as_ref()
                .err()
                .map(|e| format!("case {id}: {e}"))
        })
        .collect();
    // A shard of only invalid cases still writes its table (the merge needs it).
    let all_checked = sample.len() as u64 == shard_cases;
    if opts.shard.is_none() && all_checked && !sample.is_empty() && invalid.len() == sample.len() {
        return Err(SweepError::Other(format!(
            "{}: every case is invalid, nothing was run; the first: {}",
            spec.file(),
            invalid[0]
        )));
    }
    let first_valid = sample.iter().find(|id| prepared[id].is_ok());
    check_metric(spec, first_valid.copied())?;
    std::fs::create_dir_all(out).map_err(|e| {
        SweepError::Other(format!(
            "{}: cannot create the output folder: {e}",
            out.display()
        ))
    })?;
    let (journal_path, table_path) = paths(out, opts.shard);
    if let Some(parent) = journal_path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| {
            SweepError::Other(format!(
                "{}: cannot create the folder: {e}",
                parent.display()
            ))
        })?;
    }
    let header = Header {
        fingerprint: spec.fingerprint(),
        cases: total,
        shard: opts.shard.map(|s| format!("{}/{}", s.k, s.n)),
    };
    let (journal, done) = Journal::open(&journal_path, &header)?;
    let done_here = done.keys().filter(|id| in_shard(**id)).count() as u64;
    let n_pending = shard_cases - done_here;
    before_run(&invalid, n_pending);

    // The pending cases, enumerated lazily from their ids: nothing is built for a case
    // until a worker takes it.
    let checker = crate::cases::Checker::new(spec);
    let start = Instant::now();
    let finished = AtomicU64::new(0);
    // Cases that share a robot run LANES at a time in lockstep (sim::run_lockstep): the
    // pending ids in groups of consecutive ids, one group per task.
    let group = if opts.no_batch || opts.keep_logs {
        1
    } else {
        sim::plant::LANES
    };
    let pending: Vec<u64> = (0..total)
        .filter(|id| in_shard(*id) && !done.contains_key(id))
        .collect();
    // Groups of `group` or one fewer, their count a multiple of the workers: 36 cases on 2
    // workers in 9 groups of 4 left one worker 5 groups to the other's 4 (1.7x, not 2x).
    let workers = rayon::current_num_threads().max(1);
    let n_groups = pending
        .len()
        .div_ceil(group)
        .next_multiple_of(workers)
        .min(pending.len());
    let groups: Vec<&[u64]> = (0..n_groups)
        .map(|g| &pending[g * pending.len() / n_groups..(g + 1) * pending.len() / n_groups])
        .collect();
    let new_rows: Vec<Result<Row, SweepError>> = groups
        .into_par_iter()
        .flat_map_iter(|ids| {
            let logs = opts.keep_logs.then(|| KeptLogs {
                dir: out.join("cases"),
                mcap: opts.mcap,
            });
            let checked = |id: u64| match prepared.get(&id) {
                Some(p) => p.clone(),
                None => checker.check(id),
            };
            let rows = match ids {
                [id] => vec![prepared_row(spec, &spec.case(*id), &checked(*id), logs)],
                _ => group_rows(spec, ids, checked),
            };
            rows.into_iter().map(|row| {
                let row = row?;
                journal.append(&row)?;
                progress(finished.fetch_add(1, Ordering::Relaxed) + 1, n_pending);
                Ok(row)
            })
        })
        .collect();
    let wall_s = start.elapsed().as_secs_f64();
    let mut rows: BTreeMap<u64, Row> = done;
    let skipped = rows.len() as u64;
    let mut loop_s = 0.0;
    for r in new_rows {
        let r = r?;
        loop_s += r.get("wall_time_s").and_then(Cell::as_f64).unwrap_or(0.0);
        let id = match r.get("case_id") {
            Some(Cell::Int(i)) => *i as u64,
            _ => unreachable!("every row has its case id"),
        };
        rows.insert(id, r);
    }
    let rows: Vec<Row> = rows.into_values().collect();
    let count = |s: &str| {
        rows.iter()
            .filter(|r| r.get("status") == Some(&Cell::Str(s.into())))
            .count() as u64
    };
    let meta = table_meta(spec, &header);
    crate::table::write_parquet(&table_path, &rows, &meta)?;
    if opts.shard.is_none() {
        crate::table::write_csv(&out.join("results.csv"), &rows, &meta)?;
        crate::page::write_page(out, &rows, &crate::page::PageSpec::of(spec))?;
    }
    Ok(Outcome {
        cases: shard_cases,
        skipped,
        done_now: n_pending,
        ok: count("ok"),
        diverged: count("diverged"),
        invalid: count("invalid"),
        error: count("error"),
        wall_s,
        loop_s,
        table: table_path,
        invalid_messages: invalid.into_iter().take(10).collect(),
    })
}

/// The row of a case [`Spec::prepare`] has checked: run if it is valid, else a row with
/// status `invalid` and the reason. A run that panics (a bug: bad input is an error
/// before the run, never a panic) is a row with status `error` and the panic's message,
/// and the sweep goes on.
fn prepared_row(
    spec: &Spec,
    case: &Case,
    prepared: &Result<(), String>,
    logs: Option<KeptLogs>,
) -> Result<Row, SweepError> {
    match case_scenario(spec, case, prepared) {
        Ok(sc) => match crate::panics::catch(|| run_case(case, &sc, logs)) {
            Ok(row) => row,
            Err(panic) => Ok(case_row(case, "error", &panic)),
        },
        Err(invalid) => Ok(invalid),
    }
}

/// The scenario of a case [`Spec::prepare`] has checked, or its `invalid` row.
fn case_scenario(spec: &Spec, case: &Case, prepared: &Result<(), String>) -> Result<Scenario, Row> {
    match prepared.as_ref().map(|()| case.scenario(&spec.base)) {
        Ok(Ok(sc)) => Ok(sc),
        Ok(Err(e)) => Err(case_row(case, "invalid", &e.to_string())),
        Err(message) => Err(case_row(case, "invalid", message)),
    }
}

/// The rows of the cases `ids` (checked by `checked`), those valid run in lockstep
/// ([`sim::run_lockstep`]; those whose robot or step differs from the first run alone
/// inside it), no logs kept. Each row is the one [`prepared_row`] gives (its `wall_time_s`
/// the case's share of the group's loop). Should the group's run panic (a bug), each case
/// is run again alone, so that the panic is the one case's `error` row.
fn group_rows(
    spec: &Spec,
    ids: &[u64],
    checked: impl Fn(u64) -> Result<(), String>,
) -> Vec<Result<Row, SweepError>> {
    let cases: Vec<Case> = ids.iter().map(|id| spec.case(*id)).collect();
    let checks: Vec<Result<(), String>> = ids.iter().map(|id| checked(*id)).collect();
    let mut rows: Vec<Option<Result<Row, SweepError>>> = (0..ids.len()).map(|_| None).collect();
    // The simulations that run, and each one's index in `ids`.
    let (mut sims, mut index) = (Vec::with_capacity(ids.len()), Vec::with_capacity(ids.len()));
    for (k, case) in cases.iter().enumerate() {
        let sc = match case_scenario(spec, case, &checks[k]) {
            Ok(sc) => sc,
            Err(invalid) => {
                rows[k] = Some(Ok(invalid));
                continue;
            }
        };
        #[cfg(test)]
        if sc.sensors.seed == tests::PANIC_SEED {
            // The test hook of run_case: let the case run alone below and panic there.
            rows[k] = Some(prepared_row(spec, case, &checks[k], None));
            continue;
        }
        match Simulation::new(&sc) {
            Ok(mut sim) => {
                sim.set_logging(false);
                sims.push(sim);
                index.push(k);
            }
            Err(e) => rows[k] = Some(Ok(case_row(case, "invalid", &e.to_string()))),
        }
    }
    // fs starts at 1 (full speed); each tick's record has the fs it ran with.
    let mut min_fs = vec![1.0f64; sims.len()];
    let ran = crate::panics::catch(std::panic::AssertUnwindSafe(|| {
        sim::run_lockstep(&mut sims, |j, sim| {
            min_fs[j] = min_fs[j].min(sim.record().fs);
        });
    }));
    for (j, k) in index.into_iter().enumerate() {
        rows[k] = Some(match &ran {
            Ok(()) => Ok(summary_row(&cases[k], &sims[j], min_fs[j])),
            Err(_) => prepared_row(spec, &cases[k], &checks[k], None),
        });
    }
    rows.into_iter()
        .map(|r| r.expect("every case has its row"))
        .collect()
}

/// Case `id` alone, validated and run as [`run`] does it, with no journal or table: the
/// row `results.parquet` holds for it (its `wall_time_s` aside). For a runner that
/// schedules the cases itself (one Ray task per case, from Python).
pub fn run_one(spec: &Spec, id: u64) -> Result<Row, SweepError> {
    let total = spec.case_count();
    if id >= total {
        return Err(SweepError::Other(format!(
            "{}: no case {id}; the sweep has {total} (0 to {})",
            spec.file(),
            total.saturating_sub(1)
        )));
    }
    let prepared = spec.prepare(&[id])?;
    prepared_row(spec, &spec.case(id), &prepared[0], None)
}

/// Schema metadata of a sweep's table: what the merge checks and the page needs.
pub fn table_meta(spec: &Spec, header: &Header) -> TableMeta {
    let page = crate::page::PageSpec::of(spec);
    let mut metadata = HashMap::new();
    metadata.insert(
        "safetrack.sweep.fingerprint".into(),
        header.fingerprint.clone(),
    );
    metadata.insert("safetrack.sweep.cases".into(), header.cases.to_string());
    metadata.insert(
        "safetrack.sweep.page".into(),
        serde_json::to_string(&page).expect("serialises"),
    );
    if let Some(s) = &header.shard {
        metadata.insert("safetrack.sweep.shard".into(), s.clone());
    }
    TableMeta {
        fields: spec.fields(),
        units: units(),
        metadata,
    }
}

/// The unit of each summary key, and of the sweep's own columns.
pub fn units() -> BTreeMap<String, String> {
    let mut u: BTreeMap<String, String> = sim::stats::summary_units()
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    u.insert("min_fs".into(), "1".into());
    u.insert("false_slowdown".into(), "-".into());
    u
}

/// A row with the case's id and swept values, and a status.
fn case_row(case: &Case, status: &str, message: &str) -> Row {
    let mut row = Row::new();
    row.insert("case_id".into(), Cell::Int(case.id as i64));
    for (field, value) in &case.values {
        let json = serde_json::to_value(value).expect("a TOML value is JSON");
        flatten_into(&mut row, field, &json);
    }
    row.insert("status".into(), Cell::Str(status.into()));
    row.insert("message".into(), Cell::Str(message.into()));
    row
}

/// Runs one case to its end (or divergence) and returns its row: the swept values, every
/// field of its summary flattened (`units` is the table's metadata, not a column), and
/// the two columns the trade-off needs that the summary has no field for: the lowest fs
/// over every tick, and whether fs fell below 0.95 in a run that never touched anything.
pub fn run_case(case: &Case, sc: &Scenario, logs: Option<KeptLogs>) -> Result<Row, SweepError> {
    // Test hook: no valid input is known to panic any more (sizes, positions and speeds
    // are range-checked), so the unit tests of the panic path ask for one by this seed.
    #[cfg(test)]
    if sc.sensors.seed == tests::PANIC_SEED {
        panic!("test hook: sensors.seed = {}", tests::PANIC_SEED);
    }
    let mut sim = match Simulation::new(sc) {
        Ok(s) => s,
        Err(e) => return Ok(case_row(case, "invalid", &e.to_string())),
    };
    sim.set_logging(logs.is_some());
    let other = |e: report::ReportError| SweepError::Other(format!("{e:#}"));
    // The case's folder, and its log.mcap written tick by tick when asked.
    let (dir, mut mcap) = match &logs {
        Some(l) => {
            let dir = l.dir.join(case.id.to_string());
            std::fs::create_dir_all(&dir).map_err(|e| {
                SweepError::Other(format!("{}: cannot create the folder: {e}", dir.display()))
            })?;
            let mcap = report::mcap_asked(l.mcap, sc)
                .then(|| report::McapLog::create(&dir.join("log.mcap"), &sim))
                .transpose()
                .map_err(other)?;
            (Some(dir), mcap)
        }
        None => (None, None),
    };
    // fs starts at 1 (full speed); each tick's record has the fs it ran with.
    let mut min_fs: f64 = 1.0;
    while !sim.finished() {
        match mcap.as_mut() {
            Some(m) => report::run_recording(&mut sim, 1, m).map_err(other)?,
            None => sim.run_for(1),
        }
        min_fs = min_fs.min(sim.record().fs);
    }
    let row = summary_row(case, &sim, min_fs);
    if let Some(dir) = dir {
        if let Some(m) = mcap {
            m.finish(&sim.summary()).map_err(other)?;
        }
        report::write_run(&dir, &sim).map_err(other)?;
    }
    Ok(row)
}

/// The row of `sim` as it stands: the case's swept values, its summary flattened, and
/// `min_fs` (the lowest fs over the ticks run) with `false_slowdown`.
fn summary_row(case: &Case, sim: &Simulation, min_fs: f64) -> Row {
    let summary = sim.summary();
    let message = sim.diverged().map(|d| d.to_string()).unwrap_or_default();
    let mut row = case_row(case, summary.status, &message);
    let mut json = serde_json::to_value(&summary).expect("a summary serialises");
    if let Some(o) = json.as_object_mut() {
        o.remove("units");
        // The summary's status is the row's (ok or diverged).
        o.remove("status");
        for (key, value) in std::mem::take(o) {
            o.insert(crate::table::summary_column(&key), value);
        }
    }
    flatten_into(&mut row, "", &json);
    row.insert("min_fs".into(), Cell::Float(min_fs));
    let untouched = summary.contact_onsets == 0;
    row.insert(
        "false_slowdown".into(),
        Cell::Bool(untouched && min_fs < SLOWDOWN_FS),
    );
    row
}

/// Refuses a page metric that is not a numeric column, before any case runs (the page,
/// written last, found it only once every case had run). The columns are those of the
/// first valid case's row at tick 0: its simulation built, not run. A cell still empty
/// then (a first contact time) is taken as numeric; the page checks again at the end.
fn check_metric(spec: &Spec, first_valid: Option<u64>) -> Result<(), SweepError> {
    let metric = crate::page::PageSpec::of(spec).metric;
    let Some(case) = first_valid.map(|id| spec.case(id)) else {
        return Ok(());
    };
    let Ok(sc) = case.scenario(&spec.base) else {
        return Ok(());
    };
    // A case that fails to build is an `invalid` row when it runs; nothing to check on.
    let Ok(sim) = Simulation::new(&sc) else {
        return Ok(());
    };
    let row = summary_row(&case, &sim, 1.0);
    let numeric = |c: &Cell| !matches!(c, Cell::Str(_));
    if row.get(&metric).is_some_and(numeric) {
        return Ok(());
    }
    let names: Vec<&str> = row
        .iter()
        .filter(|(_, c)| numeric(c))
        .map(|(k, _)| k.as_str())
        .take(40)
        .collect();
    let problem = format!(
        "not a numeric column of the results, nothing was run; numeric columns: {}",
        names.join(", ")
    );
    Err(match &spec.report.file_metric {
        Some((m, line)) if *m == metric => SweepError::Spec {
            file: spec.file(),
            line: Some(*line),
            field: "report.metric".into(),
            message: format!("\"{metric}\" is {problem}"),
        },
        _ => SweepError::Other(format!("--metric {metric}: {problem}")),
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// `sensors.seed` that makes [`run_case`] panic (the test hook).
    pub const PANIC_SEED: u64 = 0x5afe_7ac4;

    fn status(rows: &[Row], id: i64) -> (String, String) {
        let r = rows
            .iter()
            .find(|r| r.get("case_id") == Some(&Cell::Int(id)))
            .expect("a row per case");
        (r["status"].text(), r["message"].text())
    }

    /// One case panics: its row is `error` with the panic's message, the others run, and
    /// a resume takes the errored case as done (it is not run again, nor is the sweep
    /// ended by it).
    #[test]
    fn a_panicking_case_is_an_error_row_and_the_sweep_goes_on_also_on_resume() {
        let dir = tempfile::tempdir().unwrap();
        let text = format!(
            "[axes]\n\"simulation.duration\" = [0.02]\n\"sensors.seed\" = [1, {PANIC_SEED}, 3]\n"
        );
        let spec = Spec::from_str_at(&text, &dir.path().join("s.toml")).unwrap();
        let out = dir.path().join("out");
        let opts = Options {
            jobs: Some(2),
            ..Options::default()
        };
        let first = run(&spec, &out, &opts, |_, _| {}, |_, _| {}).unwrap();
        assert_eq!((first.ok, first.error, first.done_now), (2, 1, 3));
        let (rows, _) = crate::table::read_parquet(&first.table).unwrap();
        assert_eq!(status(&rows, 0).0, "ok");
        assert_eq!(status(&rows, 2).0, "ok");
        let (st, message) = status(&rows, 1);
        assert_eq!(st, "error");
        assert!(
            message.starts_with("panicked: test hook: sensors.seed = ")
                && message.contains("run.rs:"),
            "{message}"
        );
        // The errored case's swept values are in its row, as for any other.
        let seed = rows[1].get("sensors.seed").cloned();
        assert_eq!(seed, Some(Cell::Int(PANIC_SEED as i64)));

        // Interrupted after the errored case alone: the resume runs the other two only.
        let journal = out.join("journal.jsonl");
        let lines: Vec<String> = std::fs::read_to_string(&journal)
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        let header_and_error: Vec<&String> = lines
            .iter()
            .filter(|l| !l.contains("\"case_id\"") || l.contains("\"error\""))
            .collect();
        assert_eq!(header_and_error.len(), 2, "{lines:?}");
        let kept: String = header_and_error.iter().map(|l| format!("{l}\n")).collect();
        std::fs::write(&journal, kept).unwrap();
        let resumed = run(&spec, &out, &opts, |_, _| {}, |_, _| {}).unwrap();
        assert_eq!(
            (resumed.skipped, resumed.done_now, resumed.ok, resumed.error),
            (1, 2, 2, 1)
        );
        // Once more: everything is done, nothing runs.
        let again = run(&spec, &out, &opts, |_, _| {}, |_, _| {}).unwrap();
        assert_eq!((again.skipped, again.done_now, again.error), (3, 0, 1));
    }

    fn cell(row: &Row, column: &str) -> String {
        row.get(column)
            .unwrap_or_else(|| panic!("no column {column} in {:?}", row.keys()))
            .text()
    }

    /// Sweeping the whole `obstacles` list wrote the swept `obstacles[0].name` and the
    /// summary's verdict list `obstacles[0].name` under one name, the summary's winning
    /// (`wall`, the plane, comes first in it): the swept value was lost.
    #[test]
    fn swept_obstacles_and_the_summary_verdicts_never_share_a_column() {
        let dir = tempfile::tempdir().unwrap();
        let text = "[axes]\n\"simulation.duration\" = [0.02]\n\"obstacles\" = [[{ name = \"ball\", \
                    shape = \"sphere\", radius = 0.05, position = [2.0, 0.0, 0.0], region = \"chest\" }]]\n";
        let spec = Spec::from_str_at(text, &dir.path().join("s.toml")).unwrap();
        let row = run_one(&spec, 0).unwrap();
        assert_eq!(cell(&row, "status"), "ok");
        assert_eq!(cell(&row, "obstacles[0].name"), "ball");
        assert_eq!(cell(&row, "obstacles[0].radius"), "0.05");
        assert_eq!(cell(&row, "summary.obstacles[0].name"), "wall");
        assert_eq!(cell(&row, "summary.obstacles[1].name"), "ball");
        // The summary's other keys keep their names.
        assert!(row.contains_key("peak_contact_force"));
        let cols = crate::table::columns(&[row], &spec.fields());
        let swept: Vec<&String> = cols
            .iter()
            .filter(|c| c.starts_with("obstacles["))
            .collect();
        assert!(swept.iter().all(|c| !c.contains("verdict")), "{swept:?}");
    }

    /// The mechanism: no summary key's column, and no column of the sweep's own, starts
    /// with a scenario section, the first part of every swept field.
    #[test]
    fn summary_columns_never_start_with_a_scenario_section() {
        let sections: Vec<String> = toml::Table::try_from(Scenario::default())
            .unwrap()
            .keys()
            .cloned()
            .collect();
        assert!(sections.iter().any(|s| s == "obstacles"));
        assert!(!sections.iter().any(|s| s == "summary"));
        let own = ["case_id", "status", "message", "min_fs", "false_slowdown"];
        let summary = sim::stats::SUMMARY_UNITS.iter().map(|(k, _)| *k);
        for key in summary.chain(own) {
            let column = crate::table::summary_column(key);
            let first = column.split(['.', '[']).next().unwrap();
            assert!(!sections.iter().any(|s| s == first), "{key} as {column}");
        }
        assert_eq!(
            crate::table::summary_column("obstacles"),
            "summary.obstacles"
        );
    }

    /// An axis over one obstacle's position by name: each case runs with its own, and the
    /// forearm in the elbow's path is touched where the one moved away is not.
    #[test]
    fn an_axis_over_an_obstacle_position_by_name_gives_each_case_its_own() {
        let dir = tempfile::tempdir().unwrap();
        let base = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/forearm.toml");
        let text = format!(
            "scenario = \"{base}\"\n[axes]\n\"simulation.duration\" = [1.2]\n\
             \"obstacles.forearm.position\" = [[0.45, 0.15, 0.55], [0.45, 1.5, 0.55]]\n"
        );
        let spec = Spec::from_str_at(&text, &dir.path().join("s.toml")).unwrap();
        let near = run_one(&spec, 0).unwrap();
        let far = run_one(&spec, 1).unwrap();
        assert_eq!(cell(&near, "obstacles.forearm.position[1]"), "0.15");
        assert_eq!(cell(&far, "obstacles.forearm.position[1]"), "1.5");
        let peak = |r: &Row| {
            r["summary.obstacles[0].peak_contact_force"]
                .as_f64()
                .unwrap()
        };
        assert!(peak(&near) > 1.0, "{}", peak(&near));
        assert_eq!(peak(&far), 0.0);
        assert_eq!(cell(&far, "contact_onsets"), "0");
    }

    /// Issue 22: a metric that is no column was refused by the page, after every case
    /// had run. Now before the first, located in the file when the file gave it.
    #[test]
    fn a_bad_metric_is_refused_before_any_case_runs() {
        let dir = tempfile::tempdir().unwrap();
        let text = "[axes]\n\"simulation.duration\" = [0.02]\n[report]\nmetric = \"peak_force\"\n";
        let mut spec = Spec::from_str_at(text, &dir.path().join("s.toml")).unwrap();
        let out = dir.path().join("out");
        let ran = AtomicU64::new(0);
        let go = |spec: &Spec| {
            run(
                spec,
                &out,
                &Options::default(),
                |_, _| {
                    ran.fetch_add(1, Ordering::Relaxed);
                },
                |_, _| {},
            )
            .unwrap_err()
            .to_string()
        };
        let e = go(&spec);
        assert!(
            e.contains("s.toml:4: report.metric: \"peak_force\" is not a numeric column"),
            "{e}"
        );
        assert!(e.contains("peak_contact_force") && !e.contains('\n'), "{e}");
        spec.report.metric = Some("status".into());
        let e = go(&spec);
        assert!(
            e.starts_with("--metric status: not a numeric column"),
            "{e}"
        );
        assert_eq!(ran.load(Ordering::Relaxed), 0);
        assert!(!out.exists());
        // A column of a summary key that is empty at tick 0 is accepted.
        spec.report.metric = Some("first_contact_time".into());
        assert!(check_metric(&spec, Some(0)).is_ok());
    }

    /// A diverged case is a `diverged` row whose verdicts are `invalid`: a filter on
    /// `iso_verdict == "pass"` never counts it as safe.
    #[test]
    fn a_diverged_case_is_never_a_pass_row() {
        let dir = tempfile::tempdir().unwrap();
        let text = "[axes]\n\"simulation.duration\" = [0.2]\n\"controller.natural_frequency\" = [10.0, 1e4]\n";
        let spec = Spec::from_str_at(text, &dir.path().join("s.toml")).unwrap();
        let calm = run_one(&spec, 0).unwrap();
        let wild = run_one(&spec, 1).unwrap();
        assert_eq!(cell(&calm, "status"), "ok");
        assert_eq!(
            cell(&calm, "iso_verdict"),
            "no_limit",
            "the seed's wall is an object"
        );
        assert_eq!(cell(&wild, "status"), "diverged");
        assert_eq!(cell(&wild, "iso_verdict"), "invalid");
        assert_eq!(cell(&wild, "summary.obstacles[0].verdict"), "invalid");
    }
}

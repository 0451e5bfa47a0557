//! The export of a run held in memory (the GUI's) with its `log.mcap`.
//!
//! [`McapLog`] records from the live simulation state after each tick (every link's pose,
//! the contacts, the obstacles), which the log does not hold, so `log.mcap` cannot be
//! written from the log after the fact. Instead the run's reproducing scenario (the one
//! written as `scenario.toml`) is replayed in a fresh [`Simulation`] up to the same tick
//! with the writer on. The replay is deterministic, so its log is the live one bit for
//! bit; it is checked to be, and a replay that disagrees writes no `log.mcap` at all
//! (never a file that contradicts `log.csv` beside it).

use std::path::Path;

use sim::{Log, Scenario, Simulation};

use crate::{
    run_recording, write_atomically, write_held_log, write_run_rest, McapLog, ReportError, Trace,
};

/// What became of the `log.mcap` of an export.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum McapExport {
    /// Neither the caller nor the scenario's `[output] mcap` asked for it.
    NotAsked,
    Written,
    /// Not written, and why (one line): the replay did not reproduce the run, or the
    /// scenario did not build again. The rest of the run was written.
    Refused(String),
}

/// [`crate::write_run_as`], and with `mcap` (or the scenario's `[output] mcap`) also
/// `log.mcap` from a replay of `scenario` up to `live`'s tick, all in one staging folder:
/// the output gets every file or, on an error, none. The replay costs what running the
/// scenario that far costs (in this thread).
pub fn write_run_exported(
    dir: &Path,
    live: &Simulation,
    scenario: &Scenario,
    mcap: bool,
) -> Result<McapExport, ReportError> {
    let mut outcome = McapExport::NotAsked;
    write_atomically(dir, |stage| {
        let summary = live.summary();
        write_held_log(stage, live)?;
        if crate::mcap_asked(mcap, scenario) {
            outcome = replay_mcap(&stage.join("log.mcap"), live, scenario, &summary)?;
        }
        write_run_rest(stage, scenario, &summary, &Trace::from_log(live.log()))
    })?;
    Ok(outcome)
}

/// Replays `scenario` for `live`'s ticks writing `path`; keeps the file only when the
/// replay's log is `live`'s. `summary` (the live run's) goes into the file's metadata, as
/// it goes into `summary.json`.
fn replay_mcap(
    path: &Path,
    live: &Simulation,
    scenario: &Scenario,
    summary: &sim::Summary,
) -> Result<McapExport, ReportError> {
    let mut replay = match Simulation::new(scenario) {
        Ok(s) => s,
        Err(e) => {
            return Ok(McapExport::Refused(format!(
                "the exported scenario does not build again: {e}"
            )))
        }
    };
    let mut mcap = McapLog::create(path, &replay)?;
    run_recording(&mut replay, live.ticks_done(), &mut mcap)?;
    match first_difference(live, &replay) {
        None => {
            mcap.finish(summary)?;
            Ok(McapExport::Written)
        }
        Some(why) => {
            mcap.discard()?;
            Ok(McapExport::Refused(format!(
                "its replay does not reproduce the live run ({why}), and a log.mcap of it \
                 would disagree with log.csv"
            )))
        }
    }
}

/// Where the replay's log first differs from the live one's (every value compared to
/// the bit, NaN included), or `None` when they are the same.
fn first_difference(live: &Simulation, replay: &Simulation) -> Option<String> {
    if live.ticks_done() != replay.ticks_done() {
        return Some(format!(
            "{} ticks replayed of {}",
            replay.ticks_done(),
            live.ticks_done()
        ));
    }
    let (a, b) = (live.log(), replay.log());
    if a.columns() != b.columns() {
        return Some("other log columns".into());
    }
    if a.rows() != b.rows() {
        return Some(format!("{} log rows for {}", b.rows(), a.rows()));
    }
    let same = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
    (0..a.rows())
        .find(|&i| !same(a.row(i), b.row(i)))
        .map(|i| describe(a, b, i))
}

/// The first differing column of row `i`, with both values.
fn describe(a: &Log, b: &Log, i: usize) -> String {
    let (x, y) = (a.row(i), b.row(i));
    let k = (0..x.len())
        .find(|&k| x[k].to_bits() != y[k].to_bits())
        .unwrap_or(0);
    format!(
        "row at t = {} s, column {}: {} live, {} replayed",
        x[0],
        a.columns()[k],
        x[k],
        y[k]
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    fn seed(duration: f64) -> Scenario {
        let mut sc = Scenario::seed();
        sc.apply_set(&format!("simulation.duration={duration}"))
            .unwrap();
        sc
    }

    #[test]
    fn a_replay_that_reproduces_the_run_writes_log_mcap() {
        let tmp = tempfile::tempdir().unwrap();
        let sc = seed(1.0);
        let mut live = Simulation::new(&sc).unwrap();
        live.run_for(300);
        let out = tmp.path().join("out");
        let outcome = write_run_exported(&out, &live, &sc, true).unwrap();
        assert_eq!(outcome, McapExport::Written);
        let bytes = fs::read(out.join("log.mcap")).unwrap();
        let joint_states = mcap::MessageStream::new(&bytes)
            .unwrap()
            .filter(|m| m.as_ref().unwrap().channel.topic == "/joint_states")
            .count();
        assert_eq!(joint_states, 300, "one per tick run, none past the export");
        assert!(!out.join("log.mcap.partial").exists());
        let csv = fs::read_to_string(out.join("log.csv")).unwrap();
        assert_eq!(csv.lines().count(), 301);
    }

    #[test]
    fn a_replay_that_differs_writes_no_log_mcap_and_says_where() {
        let tmp = tempfile::tempdir().unwrap();
        let sc = seed(1.0);
        let mut live = Simulation::new(&sc).unwrap();
        live.run_for(200);
        // A scenario that is not the live run's: another start differs from the first row.
        let mut other = sc.clone();
        other.trajectory.q0[0] += 0.01;
        let out = tmp.path().join("out");
        let outcome = write_run_exported(&out, &live, &other, true).unwrap();
        let McapExport::Refused(why) = outcome else {
            panic!("{outcome:?}");
        };
        assert!(why.contains("row at t = 0 s, column "), "{why}");
        assert!(!out.join("log.mcap").exists());
        assert!(!out.join("log.mcap.partial").exists());
        assert!(out.join("log.csv").is_file(), "the rest is written");
    }

    #[test]
    fn without_asking_there_is_no_replay() {
        let tmp = tempfile::tempdir().unwrap();
        let sc = seed(1.0);
        let mut live = Simulation::new(&sc).unwrap();
        live.run_for(50);
        let out = tmp.path().join("out");
        let outcome = write_run_exported(&out, &live, &sc, false).unwrap();
        assert_eq!(outcome, McapExport::NotAsked);
        assert!(!out.join("log.mcap").exists());
        let mut asked = sc.clone();
        asked.output.mcap = true;
        let out = tmp.path().join("asked");
        let outcome = write_run_exported(&out, &live, &asked, false).unwrap();
        assert_eq!(outcome, McapExport::Written, "[output] mcap = true asks");
    }
}

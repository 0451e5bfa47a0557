//! Export: the run so far written as `safetrack run` writes one, with the scenario that
//! reproduces it and, when asked, its log.mcap from a replay of that scenario.

use super::worker::{panic_message, Worker};
use super::*;
use report::McapExport;

impl Worker {
    /// The scenario that reproduces the run so far: the run's base with the recorded
    /// changes merged into its `[[events]]` in the order the loop applied them. Both are
    /// ordered by the tick they apply at: an event at `t` applies at the first tick whose
    /// time is at least `t` less half a period (`Simulation`'s rule), a change at the tick
    /// the loop was about to run. Within one tick a change made between ticks came before
    /// the scenario's own events, except at t = 0, where the scenario's events apply when
    /// the loop is built. A scenario event that the order puts after a change of its tick
    /// but whose `t` is earlier gets the change's `t`: the same tick, and the list stays in
    /// time order.
    pub(super) fn exported_scenario(&self) -> sim::Scenario {
        let mut sc = self.run_base.clone();
        let dt = self.period();
        let tick_of = |t: f64| (t / dt - 0.5).ceil().max(0.0) as u64;
        let mut keyed: Vec<(u64, u8, EventSpec)> =
            sc.events.drain(..).map(|e| (tick_of(e.t), 1, e)).collect();
        keyed.extend(self.recorded.iter().map(|e| {
            let tick = tick_of(e.t);
            (tick, if tick == 0 { 2 } else { 0 }, e.clone())
        }));
        // Stable: the scenario's events of one tick keep their order.
        keyed.sort_by_key(|(tick, rank, _)| (*tick, *rank));
        let mut t_prev = f64::NEG_INFINITY;
        sc.events = keyed
            .into_iter()
            .map(|(_, _, mut e)| {
                e.t = e.t.max(t_prev);
                t_prev = e.t;
                e
            })
            .collect();
        // The mouse pushes after the scenario's own entries, in the order the loop added
        // them (the order of their push{k} columns).
        sc.disturbances.extend(self.mouse.exported());
        // A run continued past its end (Extend) lasts longer than the scenario it started
        // from: its events after the old end are within the duration, and a replay
        // reaches the exported tick.
        if let Some(sim) = &self.sim {
            sc.simulation.duration = sim.scenario().simulation.duration;
        }
        sc
    }

    /// An export with `mcap` asked writes log.mcap, by a replay: so does every export of
    /// a scenario with `[output] mcap = true` (what the exported one has).
    pub(super) fn export_replays(&self, mcap: bool) -> bool {
        self.sim.is_some() && report::mcap_asked(mcap, &self.run_base)
    }

    /// Writes the run so far into `dir` (all of it, or nothing on an error); with log.mcap
    /// when asked ([`Self::export_replays`]), recorded by replaying
    /// [`Self::exported_scenario`] in a fresh loop up to this tick and kept only when the
    /// replay's log is this run's, bit for bit (`report::write_run_exported`).
    pub(super) fn export(&mut self, dir: PathBuf, mcap: bool) {
        let Some(simulation) = &self.sim else {
            self.notices.push(Notice::Error(
                "nothing to export: the loop stopped on an error; reset first".into(),
            ));
            return;
        };
        let scenario = self.exported_scenario();
        // The live loop survived these ticks, so the replay should too; if it panics, the
        // staging folder removes itself as the panic leaves it: nothing is written.
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            report::write_run_exported(&dir, simulation, &scenario, mcap)
        }));
        let shown = dir.display();
        let notice = match outcome {
            Ok(Ok(McapExport::NotAsked)) => Notice::Info(format!("run written to {shown}")),
            Ok(Ok(McapExport::Written)) => {
                Notice::Info(format!("run written to {shown} (with log.mcap)"))
            }
            Ok(Ok(McapExport::Refused(why))) => {
                Notice::Error(format!("run written to {shown} without log.mcap: {why}"))
            }
            Ok(Err(e)) => Notice::Error(format!("export failed: {:#}", anyhow::Error::from(e))),
            Err(payload) => Notice::Error(format!(
                "export failed: the replay for log.mcap panicked: {}; nothing was written",
                panic_message(payload.as_ref())
            )),
        };
        self.notices.push(notice);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn worker_after(ticks: usize) -> Worker {
        let mut sc = sim::Scenario::seed();
        sc.simulation.duration = 0.5;
        let mut worker = Worker::new(sc).unwrap();
        for _ in 0..ticks {
            worker.tick_once();
        }
        worker.notices.clear();
        worker
    }

    fn dir(tag: &str) -> PathBuf {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos();
        std::env::temp_dir().join(format!(
            "safetrack-gui-export-{tag}-{}-{nanos}",
            std::process::id()
        ))
    }

    #[test]
    fn a_replay_that_differs_from_the_run_writes_the_run_without_log_mcap() {
        let mut worker = worker_after(100);
        // A base the live run did not start from: its replay cannot reproduce it.
        worker.run_base.trajectory.q0[1] += 0.01;
        let out = dir("differs");
        worker.export(out.clone(), true);
        let said = format!("{:?}", worker.notices);
        let kept = (out.join("log.csv").is_file(), out.join("log.mcap").exists());
        let _ = std::fs::remove_dir_all(&out);
        assert!(
            matches!(&worker.notices[..], [Notice::Error(m)]
                if m.contains("without log.mcap: its replay does not reproduce the live run \
                               (row at t = 0 s, column ")),
            "{said}"
        );
        assert_eq!(kept, (true, false), "the rest written, no log.mcap");
    }

    #[test]
    fn the_scenario_asks_for_log_mcap_without_the_box() {
        let mut worker = worker_after(50);
        assert!(!worker.export_replays(false));
        worker.run_base.output.mcap = true;
        assert!(worker.export_replays(false));
        let out = dir("asked");
        worker.export(out.clone(), false);
        let written = out.join("log.mcap").is_file();
        let _ = std::fs::remove_dir_all(&out);
        assert_eq!(
            worker.notices,
            [Notice::Info(format!(
                "run written to {} (with log.mcap)",
                out.display()
            ))]
        );
        assert!(written);
    }
}

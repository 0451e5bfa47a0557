//! The GUI's export with log.mcap (issue 24), headless: a run changed live and pushed with
//! the mouse, exported mid-run with "with log.mcap", gets a log.mcap recorded by replaying
//! the exported scenario, whose /joint_states are log.csv's rows: one message per row, the
//! same times, q, and u to the bit. An extended run with a change past its old end exports
//! one too (the exported scenario lasts as long as the run did).

use std::path::Path;

use gui::sim_thread::{Notice, Speed, Status};
use gui::state::AppState;
use nalgebra::Vector3;

mod common;
use common::{wait_for, world_point, TempDir};

fn run_to(state: &mut AppState, t: f64) {
    common::run_to(state, t);
    assert!(state.failed().is_none(), "{:?}", state.failed());
}

/// Exports with log.mcap into `dir`; returns the notice that says it was written.
fn export_with_mcap(state: &mut AppState, dir: &Path) -> String {
    state.export_path = dir.display().to_string();
    state.export_mcap = true;
    state.export();
    let mut done = String::new();
    wait_for(state, "the export", |s| {
        s.notices.iter().any(|n| match n {
            Notice::Info(m) => m.contains("run written"),
            Notice::Error(m) => panic!("{m}"),
        })
    });
    for n in state.notices.drain(..) {
        if let Notice::Info(m) = n {
            if m.contains("run written") {
                done = m;
            }
        }
    }
    done
}

/// log.csv's header and rows.
fn read_csv(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// A little-endian CDR reader over one message (after its 4-byte encapsulation header;
/// alignment counts from there).
struct Cdr<'a> {
    body: &'a [u8],
    at: usize,
}

impl Cdr<'_> {
    fn align(&mut self, n: usize) {
        self.at = self.at.div_ceil(n) * n;
    }
    fn u32(&mut self) -> u32 {
        self.align(4);
        let v = u32::from_le_bytes(self.body[self.at..self.at + 4].try_into().unwrap());
        self.at += 4;
        v
    }
    fn string(&mut self) -> String {
        let n = self.u32() as usize; // with its NUL
        let s = std::str::from_utf8(&self.body[self.at..self.at + n - 1]).unwrap();
        self.at += n;
        s.to_owned()
    }
    fn f64_seq(&mut self) -> Vec<f64> {
        let n = self.u32() as usize;
        self.align(8);
        let v = (0..n)
            .map(|i| {
                let b = &self.body[self.at + 8 * i..self.at + 8 * i + 8];
                f64::from_le_bytes(b.try_into().unwrap())
            })
            .collect();
        self.at += 8 * n;
        v
    }
}

/// One `sensor_msgs/msg/JointState` of /joint_states.
struct JointState {
    log_time: u64,
    names: Vec<String>,
    position: Vec<f64>,
    effort: Vec<f64>,
}

fn joint_states(dir: &Path) -> Vec<JointState> {
    let bytes = std::fs::read(dir.join("log.mcap")).unwrap();
    // The summary section is there: a reader that seeks the footer first reads the file.
    assert!(mcap::Summary::read(&bytes).unwrap().is_some());
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic != "/joint_states" {
            continue;
        }
        assert_eq!(&m.data[..4], &[0, 1, 0, 0], "CDR little endian");
        let mut c = Cdr {
            body: &m.data[4..],
            at: 0,
        };
        let (_sec, _nanosec) = (c.u32(), c.u32());
        let _frame = c.string();
        let n = c.u32() as usize;
        let names = (0..n).map(|_| c.string()).collect();
        let position = c.f64_seq();
        let _velocity = c.f64_seq();
        let effort = c.f64_seq();
        out.push(JointState {
            log_time: m.log_time,
            names,
            position,
            effort,
        });
    }
    out
}

/// Every row of log.csv is a /joint_states message: the same count, times, q and u.
fn assert_joint_states_are_the_log(dir: &Path) -> usize {
    let (header, rows) = read_csv(dir);
    let messages = joint_states(dir);
    assert_eq!(
        messages.len(),
        rows.len(),
        "one /joint_states message per log.csv row"
    );
    let names = &messages[0].names;
    let col = |name: &str| header.iter().position(|c| c == name).expect(name);
    let q: Vec<usize> = names.iter().map(|n| col(&format!("q_{n}"))).collect();
    let u: Vec<usize> = names.iter().map(|n| col(&format!("u_{n}"))).collect();
    for (row, m) in rows.iter().zip(&messages) {
        assert_eq!(m.log_time, (row[0] * 1e9).round() as u64, "t = {}", row[0]);
        let pick = |cols: &[usize]| cols.iter().map(|&k| row[k]).collect::<Vec<f64>>();
        assert_eq!(m.position, pick(&q), "q at t = {}", row[0]);
        assert_eq!(m.effort, pick(&u), "u at t = {}", row[0]);
    }
    let (last, m) = (rows.last().unwrap(), messages.last().unwrap());
    eprintln!(
        "{} messages, the last at t = {} s: q {:?}",
        messages.len(),
        last[0],
        m.position
    );
    rows.len()
}

#[test]
fn an_export_with_log_mcap_replays_the_run_and_matches_log_csv() {
    let mut sc = sim::Scenario::seed();
    sc.simulation.duration = 3.0;
    let mut state = AppState::new(sc, None).unwrap();
    state.set_speed(Speed::Max);
    run_to(&mut state, 0.6);
    let local = [0.05, 0.0, 0.02];
    let p = world_point(&state, "right_l4", local);
    state.grab("right_l4", local, p + Vector3::new(0.0, 0.12, 0.0));
    run_to(&mut state, 0.9);
    state.set_scaling(false);
    run_to(&mut state, 1.2);
    state.release();
    state.fields.wn = "12".into();
    state.submit_gains().unwrap();
    // Exported mid-run: the replay stops at the shown tick, not at the duration.
    run_to(&mut state, 2.0);
    assert_eq!(state.snapshot.status, Status::Paused);

    let tmp = TempDir::new("mcap");
    let dir = tmp.0.join("exported");
    let said = export_with_mcap(&mut state, &dir);
    assert!(said.ends_with("(with log.mcap)"), "{said}");
    let rows = assert_joint_states_are_the_log(&dir);
    assert_eq!(rows, 2001, "rows 0 to 2.000 s");
    let (header, csv) = read_csv(&dir);
    let fy = header.iter().position(|c| c == "push0_fy").unwrap();
    assert!(csv.iter().any(|r| r[fy] != 0.0), "the push is in the run");
    assert!(!dir.join("log.mcap.partial").exists());
    let scenario = sim::Scenario::from_file(dir.join("scenario.toml")).unwrap();
    assert!(!scenario.events.is_empty() && !scenario.disturbances.is_empty());

    // Without the box, no log.mcap and no replay.
    state.export_mcap = false;
    let plain = tmp.0.join("plain");
    state.export_path = plain.display().to_string();
    state.export();
    wait_for(&mut state, "the plain export", |s| {
        s.notices
            .iter()
            .any(|n| matches!(n, Notice::Info(m) if m.contains("run written")))
    });
    assert!(plain.join("log.csv").is_file());
    assert!(!plain.join("log.mcap").exists());
    let said: Vec<&Notice> = state.notices.iter().collect();
    assert!(
        !said
            .iter()
            .any(|n| matches!(n, Notice::Info(m) if m.contains("log.mcap"))),
        "{said:?}"
    );
}

#[test]
fn an_extended_run_changed_past_its_old_end_exports_log_mcap() {
    let mut sc = sim::Scenario::seed();
    sc.simulation.duration = 1.0;
    let mut state = AppState::new(sc, None).unwrap();
    state.set_speed(Speed::Max);
    state.play();
    wait_for(&mut state, "the end", |s| {
        s.snapshot.status == Status::Finished
    });
    state.extend(0.5);
    wait_for(&mut state, "the extension", |s| s.snapshot.duration > 1.0);
    run_to(&mut state, 1.2);
    state.set_scaling(false);
    run_to(&mut state, 1.5);
    assert_eq!(state.snapshot.status, Status::Finished);

    let tmp = TempDir::new("mcap-extended");
    let dir = tmp.0.join("exported");
    let said = export_with_mcap(&mut state, &dir);
    assert!(said.ends_with("(with log.mcap)"), "{said}");
    assert_eq!(assert_joint_states_are_the_log(&dir), 1500);
    // The exported scenario lasts the extended 1.5 s and holds the change at 1.201 s.
    let scenario = sim::Scenario::from_file(dir.join("scenario.toml")).unwrap();
    assert!((scenario.simulation.duration - 1.5).abs() < 1e-9);
    assert!(
        scenario.events.iter().any(|e| e.t > 1.0),
        "{:?}",
        scenario.events
    );
}

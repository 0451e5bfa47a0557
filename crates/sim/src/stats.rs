//! What a run reports (scenario.md §8): statistics gathered over every tick (not only the
//! logged ones) and the summary written as `summary.json`.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::iso::{self, ObstacleForces, Region, Verdict};
use crate::record::TickRecord;
use crate::scenario::{Scenario, LEGACY_WALL_NAME};

/// The obstacles a run is judged on, in the order of the record's `obstacles`: the
/// `[obstacle]` plane (`wall`) when it is on, then the `[[obstacles]]`.
pub fn judged_obstacles(sc: &Scenario) -> Vec<Judged> {
    let wall = sc.obstacle.enabled.then(|| Judged {
        name: LEGACY_WALL_NAME.to_string(),
        region: sc.obstacle.region,
        body_model: sc.obstacle.region.body_model(),
    });
    wall.into_iter()
        .chain(sc.obstacles.iter().map(|o| Judged {
            name: o.name.clone(),
            region: o.region,
            body_model: o.body_model(),
        }))
        .collect()
}

/// An obstacle the verdict judges: its name, region and body model (overrides applied).
#[derive(Clone, Debug, PartialEq)]
pub struct Judged {
    pub name: String,
    pub region: Region,
    pub body_model: Option<crate::iso::BodyModel>,
}

/// Length of the closing window the sustained-force figures are taken over (s): ISO/TS
/// 15066 judges quasi-static contact over 0.5 s.
pub const CLOSING_WINDOW_S: f64 = 0.5;

/// Serialised as `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// `"ok"` for a run that reached its end (or is still going), `"diverged"` for one
    /// stopped on a non-finite or diverging state.
    pub status: &'static str,
    /// Time of the tick after which the run was found diverged (s).
    pub diverged_at: Option<f64>,
    /// Largest contact force over all ticks (N): the largest of the obstacles'
    /// `peak_contact_force` (an obstacle's contact force is its largest patch's normal
    /// force, sampled at each control tick).
    pub peak_contact_force: f64,
    /// Contact force at the last tick (N): one sample of a signal that may oscillate; see
    /// the closing-window figures below.
    pub final_contact_force: f64,
    /// Mean, largest contact force (N) and share of ticks in contact over the last 0.5 s
    /// of the run (the sustained contact).
    pub mean_contact_force_last_0_5s: f64,
    pub max_contact_force_last_0_5s: f64,
    pub contact_fraction_last_0_5s: f64,
    /// Separate touches: ticks in contact that follow a tick apart.
    pub contact_onsets: usize,
    /// Largest tick-to-tick change of any joint torque, max_j |u_i − u_{i−1}|, after the
    /// first contact (N·m): chatter shows here.
    pub max_tick_torque_jump: f64,
    /// First tick at which the reaction slowed the motion (fs < 1) (s), `None` if never.
    pub first_reaction_time: Option<f64>,
    /// From this time on (s) every joint speed stayed below 10⁻³ rad/s to the end of the
    /// run; `None` if the arm still moves at the end.
    pub still_from: Option<f64>,
    /// Time of the first tick in contact (s), `None` if never.
    pub first_contact_time: Option<f64>,
    /// Time of the first tick whose time stamp s reached the path's end
    /// (`trajectory.t_start + trajectory.duration`) (s): when the motion was done, later
    /// than its nominal end by what slowing it cost (the cycle time `[pfl]` or a reaction
    /// takes); `None` if the path never ended.
    pub path_end_time: Option<f64>,
    pub final_time_stamp: f64,
    pub final_fs: f64,
    /// max |u_j| per joint (N·m).
    pub peak_abs_torque: Vec<f64>,
    /// ‖q − q1‖ at the end (rad).
    pub final_joint_error: f64,
    /// Simulated time (s).
    pub sim_duration: f64,
    pub ticks: usize,
    /// Wall-clock time of the loop alone, no I/O (s).
    pub wall_time_s: f64,
    pub scaling_enabled: bool,
    pub joint_names: Vec<String>,
    /// ISO/TS 15066 verdict of each obstacle (`wall` first when the plane is on): the
    /// link that touched, the peak (transient) contact force and its time, the largest
    /// 0.5 s mean (quasi-static), the approach speed at first contact, both limits (N),
    /// the margins (N) and `pass` / `fail` / `no_limit` / `invalid`. Pressure limits are
    /// not judged (a contact point has no area).
    pub obstacles: Vec<Verdict>,
    /// `invalid` if the run diverged, else `fail` if any obstacle fails, `pass` if any
    /// body region was judged, else `no_limit`.
    pub iso_verdict: &'static str,
    /// Ticks a moving link was in contact while isolation ran (the momentum observer on:
    /// see `Estimator::isolates`), and the share of them where the isolated link was the
    /// true one (`None` without such ticks).
    pub isolation_contact_ticks: usize,
    pub isolation_agreement: Option<f64>,
    /// The same share for the survey's threshold rule alone (no geometry).
    pub isolation_agreement_threshold_rule: Option<f64>,
    /// The unit of every other key (`"1"` for a count or a ratio, `"-"` for text and flags).
    pub units: BTreeMap<&'static str, &'static str>,
}

/// The unit of each key of `summary.json`.
pub const SUMMARY_UNITS: [(&str, &str); 27] = [
    ("status", "-"),
    ("diverged_at", "s"),
    ("peak_contact_force", "N"),
    ("final_contact_force", "N"),
    ("mean_contact_force_last_0_5s", "N"),
    ("max_contact_force_last_0_5s", "N"),
    ("contact_fraction_last_0_5s", "1"),
    ("contact_onsets", "1"),
    ("max_tick_torque_jump", "N·m"),
    ("first_reaction_time", "s"),
    ("still_from", "s"),
    ("first_contact_time", "s"),
    ("path_end_time", "s"),
    ("final_time_stamp", "s"),
    ("final_fs", "1"),
    ("peak_abs_torque", "N·m"),
    ("final_joint_error", "rad"),
    ("sim_duration", "s"),
    ("ticks", "1"),
    ("wall_time_s", "s"),
    ("scaling_enabled", "-"),
    ("joint_names", "-"),
    ("obstacles", "N"),
    ("iso_verdict", "-"),
    ("isolation_contact_ticks", "1"),
    ("isolation_agreement", "1"),
    ("isolation_agreement_threshold_rule", "1"),
];

/// [`SUMMARY_UNITS`] as the map a summary carries.
pub fn summary_units() -> BTreeMap<&'static str, &'static str> {
    SUMMARY_UNITS.into_iter().collect()
}

/// Running statistics over the ticks so far, each updated in O(1) per tick with no
/// allocation, so memory does not grow with the length of the run.
#[derive(Clone, Debug)]
pub struct Stats {
    pub peak_force: f64,
    pub first_contact: Option<f64>,
    pub peak_abs_u: Vec<f64>,
    /// Wall-clock time spent in the loop (s).
    pub wall_time_s: f64,
    /// The closing window starts at this tick time (s): the run's end minus 0.5 s.
    window_start: f64,
    window_ticks: usize,
    window_contact_ticks: usize,
    window_force_sum: f64,
    window_force_max: f64,
    onsets: usize,
    was_in_contact: bool,
    /// u of the previous tick (N·m), for the tick-to-tick jump.
    u_prev: Vec<f64>,
    max_jump: f64,
    first_reaction: Option<f64>,
    /// Time of the last tick with a joint speed above [`STILL_SPEED`] (s), and of the last
    /// tick seen.
    last_moving: Option<f64>,
    last_t: f64,
    /// At least one tick was taken in.
    observed: bool,
    /// One per judged obstacle, in the record's order.
    obstacles: Vec<ObstacleForces>,
    /// Per judged obstacle, its index in the record's approach figures (`pfl`).
    approach: Vec<Option<usize>>,
    /// The time stamp at which the path ends (s) and the first tick that reached it.
    path_end: f64,
    path_done: Option<f64>,
    isolation_ticks: usize,
    isolation_agree: usize,
    isolation_agree_threshold: usize,
}

/// Joint speed below which the arm counts as standing still (rad/s).
pub const STILL_SPEED: f64 = 1e-3;

impl Stats {
    /// Statistics of a run of `dof` joints whose last tick is at `t_end` (s).
    pub fn new(dof: usize, t_end: f64) -> Self {
        Self {
            peak_force: 0.0,
            first_contact: None,
            peak_abs_u: vec![0.0; dof],
            wall_time_s: 0.0,
            window_start: t_end - CLOSING_WINDOW_S,
            window_ticks: 0,
            window_contact_ticks: 0,
            window_force_sum: 0.0,
            window_force_max: 0.0,
            onsets: 0,
            was_in_contact: false,
            u_prev: vec![0.0; dof],
            max_jump: 0.0,
            first_reaction: None,
            last_moving: None,
            last_t: 0.0,
            observed: false,
            obstacles: Vec::new(),
            approach: Vec::new(),
            path_end: f64::INFINITY,
            path_done: None,
            isolation_ticks: 0,
            isolation_agree: 0,
            isolation_agree_threshold: 0,
        }
    }

    /// Whether judged obstacle `k` has been touched in an earlier tick.
    pub fn obstacle_touched(&self, k: usize) -> bool {
        self.obstacles.get(k).is_some_and(ObstacleForces::touched)
    }

    /// Judges these obstacles, over sliding windows of `window_ticks` periods (0.5 s).
    pub fn with_obstacles(mut self, judged: &[Judged], window_ticks: usize) -> Self {
        self.obstacles = judged
            .iter()
            .map(|j| {
                ObstacleForces::new(&j.name, j.region, window_ticks).with_body_model(j.body_model)
            })
            .collect();
        self
    }

    /// The path ends at time stamp `s_end` (s).
    pub fn with_path_end(mut self, s_end: f64) -> Self {
        self.path_end = s_end;
        self
    }

    /// The first tick time (s) whose time stamp reached the path's end.
    pub fn path_end_time(&self) -> Option<f64> {
        self.path_done
    }

    /// Judged obstacle `k`'s approach is the record's `pfl[approach[k]]`.
    pub fn with_approach(mut self, approach: Vec<Option<usize>>) -> Self {
        self.approach = approach;
        self
    }

    pub fn reset(&mut self) {
        let (dof, t_end) = (self.u_prev.len(), self.window_start + CLOSING_WINDOW_S);
        let mut obstacles = std::mem::take(&mut self.obstacles);
        obstacles.iter_mut().for_each(ObstacleForces::reset);
        let approach = std::mem::take(&mut self.approach);
        let path_end = self.path_end;
        *self = Self::new(dof, t_end);
        self.obstacles = obstacles;
        self.approach = approach;
        self.path_end = path_end;
    }

    /// The run now ends at `t_end` (s), at least one closing window after the old end (the
    /// caller checks), so no tick seen so far falls in the new closing window: its sums
    /// start over.
    pub fn extend_to(&mut self, t_end: f64) {
        self.window_start = t_end - CLOSING_WINDOW_S;
        self.window_ticks = 0;
        self.window_contact_ticks = 0;
        self.window_force_sum = 0.0;
        self.window_force_max = 0.0;
    }

    /// The verdict of every judged obstacle, and of the run; `valid` is false for a run
    /// that diverged. `link_name` names a body (the index of the joint moving it).
    pub fn verdicts(
        &self,
        valid: bool,
        link_name: impl Fn(Option<usize>) -> String,
    ) -> (Vec<Verdict>, &'static str) {
        let v: Vec<Verdict> = self
            .obstacles
            .iter()
            .map(|o| o.verdict(valid, &link_name))
            .collect();
        let overall = iso::overall(&v, valid);
        (v, overall)
    }

    /// (contact ticks of a moving link, share where isolation named it, share where the
    /// threshold rule alone did).
    pub fn isolation(&self) -> (usize, Option<f64>, Option<f64>) {
        let share =
            |n: usize| (self.isolation_ticks > 0).then(|| n as f64 / self.isolation_ticks as f64);
        (
            self.isolation_ticks,
            share(self.isolation_agree),
            share(self.isolation_agree_threshold),
        )
    }

    /// Takes in one tick's record.
    /// Takes in tick `r`; `isolating` says whether the estimator's isolation ran on it
    /// (only those ticks count towards the isolation shares).
    pub fn observe(&mut self, r: &TickRecord, isolating: bool) {
        self.peak_force = self.peak_force.max(r.normal_force);
        for (k, (o, sample)) in self.obstacles.iter_mut().zip(&r.obstacles).enumerate() {
            o.observe(r.t, sample);
            if let Some(a) = self
                .approach
                .get(k)
                .copied()
                .flatten()
                .and_then(|i| r.pfl.get(i))
            {
                o.observe_approach(r.t, a);
            }
        }
        if isolating && r.contact_link.is_some() {
            self.isolation_ticks += 1;
            self.isolation_agree += usize::from(r.contact_link == r.contact_link_estimate);
            self.isolation_agree_threshold +=
                usize::from(r.contact_link == r.contact_link_threshold);
        }
        if r.in_contact && self.first_contact.is_none() {
            self.first_contact = Some(r.t);
        }
        if self.path_done.is_none() && r.s >= self.path_end {
            self.path_done = Some(r.t);
        }
        for (p, u) in self.peak_abs_u.iter_mut().zip(&r.u) {
            *p = p.max(u.abs());
        }
        if r.in_contact && !self.was_in_contact {
            self.onsets += 1;
        }
        self.was_in_contact = r.in_contact;
        if self.first_contact.is_some() && r.tick > 0 {
            for (u, prev) in r.u.iter().zip(&self.u_prev) {
                self.max_jump = self.max_jump.max((u - prev).abs());
            }
        }
        self.u_prev.copy_from_slice(&r.u);
        if r.fs < 1.0 && self.first_reaction.is_none() {
            self.first_reaction = Some(r.t);
        }
        if r.qdot.iter().any(|v| v.abs() > STILL_SPEED) {
            self.last_moving = Some(r.t);
        }
        self.last_t = r.t;
        self.observed = true;
        if r.t >= self.window_start {
            self.window_ticks += 1;
            self.window_contact_ticks += usize::from(r.in_contact);
            self.window_force_sum += r.normal_force;
            self.window_force_max = self.window_force_max.max(r.normal_force);
        }
    }

    /// (mean force N, max force N, contact fraction) over the closing window; zeros
    /// before the window is reached.
    pub fn closing_window(&self) -> (f64, f64, f64) {
        if self.window_ticks == 0 {
            return (0.0, 0.0, 0.0);
        }
        let n = self.window_ticks as f64;
        (
            self.window_force_sum / n,
            self.window_force_max,
            self.window_contact_ticks as f64 / n,
        )
    }

    pub fn contact_onsets(&self) -> usize {
        self.onsets
    }

    pub fn max_tick_torque_jump(&self) -> f64 {
        self.max_jump
    }

    pub fn first_reaction_time(&self) -> Option<f64> {
        self.first_reaction
    }

    /// The first tick after the last one that moved, if the arm was still at the end.
    pub fn still_from(&self, dt: f64) -> Option<f64> {
        match self.last_moving {
            None if self.observed => Some(0.0),
            None => None,
            Some(t) if t < self.last_t => Some(t + dt),
            Some(_) => None,
        }
    }
}

//! The run's time series: one row per logged control tick, columns fixed at construction,
//! stored row-major in one preallocated buffer so recording a row allocates nothing.

use crate::live::LIVE_KEYS;
use crate::record::TickRecord;

#[derive(Clone, Debug)]
pub struct Log {
    columns: Vec<String>,
    joint_names: Vec<String>,
    obstacle_names: Vec<String>,
    /// The `[[obstacles]]` entries, in the order of their `offset_*` columns.
    movable_names: Vec<String>,
    /// The unit of the link columns: which link each index names.
    link_unit: String,
    /// The body-region obstacles whose approach the log follows (`pfl_*_O`).
    pfl_names: Vec<String>,
    /// `[pfl]` limits the speed: the `pfl_cap` column.
    pfl_on: bool,
    /// `[[disturbances]]` entries: the `push{k}_*` columns.
    pushes: usize,
    data: Vec<f64>,
}

/// Columns after the per-joint ones: the true and the estimated (isolated) contact link,
/// as the index of the joint that moves it (−1 for none; `log.units.json` names each
/// index), then for each obstacle judged (the `[obstacle]` plane, `wall`, first when there
/// is one) `force_OBSTACLE`, its contact force at `t` (the largest patch's normal force,
/// N), then `force_sum_OBSTACLE`, the sum of its patches (N), then `link_OBSTACLE`, the
/// link of its largest patch (an index as above).
pub const CONTACT_LINK_COLUMNS: [&str; 2] = ["contact_link", "contact_link_estimate"];

/// Per body-region obstacle with `[pfl]` on, each followed by `_OBSTACLE` (see
/// [`Log::with_pfl`]), and their units.
pub const PFL_COLUMNS: [&str; 5] = [
    "pfl_gap",
    "pfl_speed",
    "pfl_allowed",
    "pfl_permissible",
    "pfl_mass",
];
const PFL_UNITS: [&str; 5] = ["m", "m/s", "m/s", "m/s", "kg"];

/// Columns after the `force_OBSTACLE` ones: the live settings in force over the tick
/// (`estimator` 0 for `"seed"`, 1 for `"momentum"`; `plane_offset` the plane point's
/// displacement along its normal from `obstacle.point`, m), then `offset_OBSTACLE_x/_y/_z`
/// for each `[[obstacles]]` entry: its position minus its position at t = 0 (m, world).
pub const LIVE_COLUMNS: [&str; 7] = live_columns();

/// [`crate::live::LIVE_KEYS`]' columns, then the plane's displacement.
const fn live_columns() -> [&'static str; 7] {
    let mut out = ["plane_offset"; 7];
    let mut i = 0;
    while i < LIVE_KEYS.len() {
        out[i] = LIVE_KEYS[i].column;
        i += 1;
    }
    out
}

/// The unit of each [`LIVE_COLUMNS`] column.
const LIVE_UNITS: [&str; 7] = {
    let mut out = ["m"; 7];
    let mut i = 0;
    while i < LIVE_KEYS.len() {
        out[i] = LIVE_KEYS[i].unit;
        i += 1;
    }
    out
};

/// The unit of each scalar column, in [`SCALAR_COLUMNS`] order (`"1"` for a ratio or a
/// flag).
const SCALAR_UNITS: [&str; 24] = [
    "s", "s", "1", "1", "m", "N", "N", "N", "N", "N", "N", "N", "m", "m", "m", "m", "m", "m", "N",
    "N", "N", "N", "N·m", "N·m",
];

/// The unit of each per-joint group, in [`JOINT_GROUPS`] order (revolute joints; a
/// prismatic joint's are m and N).
const GROUP_UNITS: [&str; 8] = ["rad", "rad", "rad/s", "rad/s²", "N·m", "N·m", "N·m", "N·m"];

/// Columns before the per-joint ones, in order.
pub const SCALAR_COLUMNS: [&str; 24] = [
    "t",
    "s",
    "fs",
    "in_contact",
    "penetration",
    "normal_force",
    "force_x",
    "force_y",
    "force_z",
    "mean_force_x",
    "mean_force_y",
    "mean_force_z",
    "contact_point_x",
    "contact_point_y",
    "contact_point_z",
    "plane_point_x",
    "plane_point_y",
    "plane_point_z",
    "force_estimate_x",
    "force_estimate_y",
    "force_estimate_z",
    "normal_force_estimate",
    "tau_ext_norm",
    "tau_true_norm",
];

/// Per-joint column groups, each followed by `_JOINTNAME`: true position `q` (rad), the
/// desired position, velocity and acceleration `q_des` (rad), `qdot_des` (rad/s),
/// `qddot_des` (rad/s²), torque `u` (N·m), the estimate `tau_ext` the scaling used
/// (N·m), the seed's estimate `tau_seed = u_{i-1} - τ̂_{i-1}` (N·m, equal to `tau_ext` with
/// `estimator = "seed"`), and the true external torque `tau_true = J(pc)ᵀ F` (N·m) averaged
/// over the period that ended at `t` (the period the estimators saw).
///
/// Scalar columns: `force_*` is the contact force sampled at `t`; `mean_force_*` is its
/// average over the period that ended at `t` (stick-phase friction can change within one
/// integrator step, so the sample alone may alias it).
pub const JOINT_GROUPS: [&str; 8] = [
    "q",
    "q_des",
    "qdot_des",
    "qddot_des",
    "u",
    "tau_ext",
    "tau_seed",
    "tau_true",
];

impl Log {
    /// An empty log for these joints with room for `rows` rows, no obstacle judged.
    pub fn new(joint_names: &[&str], rows: usize) -> Self {
        Self::with_obstacles(joint_names, &[], rows)
    }

    /// An empty log for these joints and the obstacles judged, with room for `rows` rows.
    pub fn with_obstacles(joint_names: &[&str], obstacle_names: &[&str], rows: usize) -> Self {
        Self::for_run(joint_names, obstacle_names, &[], rows)
    }

    /// An empty log for these joints, the obstacles judged and the `[[obstacles]]` entries
    /// (`movable`, whose offsets it logs), with room for `rows` rows.
    pub fn for_run(
        joint_names: &[&str],
        obstacle_names: &[&str],
        movable: &[&str],
        rows: usize,
    ) -> Self {
        let mut columns: Vec<String> = SCALAR_COLUMNS.iter().map(|c| c.to_string()).collect();
        for g in JOINT_GROUPS {
            for j in joint_names {
                columns.push(format!("{g}_{j}"));
            }
        }
        columns.extend(CONTACT_LINK_COLUMNS.iter().map(|c| c.to_string()));
        columns.extend(obstacle_names.iter().map(|o| format!("force_{o}")));
        columns.extend(obstacle_names.iter().map(|o| format!("force_sum_{o}")));
        columns.extend(obstacle_names.iter().map(|o| format!("link_{o}")));
        columns.extend(LIVE_COLUMNS.iter().map(|c| c.to_string()));
        for o in movable {
            columns.extend(["x", "y", "z"].map(|a| format!("offset_{o}_{a}")));
        }
        let width = columns.len();
        Self {
            columns,
            joint_names: joint_names.iter().map(|j| j.to_string()).collect(),
            obstacle_names: obstacle_names.iter().map(|o| o.to_string()).collect(),
            movable_names: movable.iter().map(|o| o.to_string()).collect(),
            link_unit: "index: -1 none".to_string(),
            pfl_names: Vec::new(),
            pfl_on: false,
            pushes: 0,
            data: Vec::with_capacity(rows * width),
        }
    }

    /// For each body-region obstacle `pfl_gap_O` (m), `pfl_speed_O` (the nearest point's
    /// approach speed, m/s), `pfl_allowed_O` (the braking curve's speed at that gap, m/s),
    /// `pfl_permissible_O` (the permissible speed at contact, m/s) and `pfl_mass_O` (the
    /// reflected mass, kg), `NaN` while no link is within `pfl.reach`; before them, when
    /// `[pfl]` limits the speed (`limiting`), `pfl_cap` (the cap on fs, 1).
    pub fn with_pfl(mut self, names: &[&str], limiting: bool) -> Self {
        // The room made for the rows, kept for the wider rows.
        let rows = self.data.capacity() / self.columns.len();
        if limiting {
            self.columns.push("pfl_cap".into());
        }
        for o in names {
            for c in PFL_COLUMNS {
                self.columns.push(format!("{c}_{o}"));
            }
        }
        self.pfl_names = names.iter().map(|o| o.to_string()).collect();
        self.pfl_on = limiting;
        self.data = Vec::with_capacity(rows * self.columns.len());
        self
    }

    /// For each of `n` `[[disturbances]]` entries k, last: `push{k}_fx/_fy/_fz`, its force
    /// over the tick (N, world), and `push{k}_px/_py/_pz`, its point of application at `t`
    /// (m, world). A log without disturbances has none of these columns.
    pub fn with_pushes(mut self, n: usize) -> Self {
        let rows = self.data.capacity() / self.columns.len();
        for k in 0..n {
            for c in ["fx", "fy", "fz", "px", "py", "pz"] {
                self.columns.push(format!("push{k}_{c}"));
            }
        }
        self.pushes = n;
        self.data = Vec::with_capacity(rows * self.columns.len());
        self
    }

    /// Adds one more `[[disturbances]]` entry's `push{k}_*` columns (see
    /// [`Log::with_pushes`]), giving each row already held the values `fill(row)` returns
    /// for them (fx, fy, fz, px, py, pz). Re-lays the buffer out with room for as many
    /// rows as before: it allocates, once per entry added to a running run.
    pub fn add_push(&mut self, mut fill: impl FnMut(&[f64]) -> [f64; 6]) {
        let (w, rows, held) = (self.width(), self.capacity_rows(), self.rows());
        let k = self.pushes;
        for c in ["fx", "fy", "fz", "px", "py", "pz"] {
            self.columns.push(format!("push{k}_{c}"));
        }
        self.pushes += 1;
        let mut data = Vec::with_capacity(rows.max(held) * self.width());
        for row in self.data.chunks_exact(w) {
            data.extend_from_slice(row);
            data.extend_from_slice(&fill(row));
        }
        self.data = data;
    }

    /// Names the links the link columns' indices stand for: their unit in `log.units.json`
    /// is `index` with its legend after a colon (`index: -1 none, 0 right_l0, ...`), body
    /// `i` being `names[i]`.
    pub fn with_link_names(mut self, names: &[String]) -> Self {
        let list: Vec<String> = names
            .iter()
            .enumerate()
            .map(|(i, n)| format!("{i} {n}"))
            .collect();
        self.link_unit = format!("index: -1 none, {}", list.join(", "));
        self
    }

    /// The obstacles judged, in the order of their `force_*` columns.
    pub fn obstacle_names(&self) -> &[String] {
        &self.obstacle_names
    }

    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// (column, unit) for every column, in order: what `log.units.json` holds.
    pub fn column_units(&self) -> Vec<(&str, &str)> {
        let per_joint = GROUP_UNITS
            .iter()
            .flat_map(|u| std::iter::repeat_n(*u, self.joint_names.len()));
        let link = self.link_unit.as_str();
        let n = self.obstacle_names.len();
        let tail = [link, link]
            .into_iter()
            .chain(std::iter::repeat_n("N", 2 * n))
            .chain(std::iter::repeat_n(link, n))
            .chain(LIVE_UNITS)
            .chain(std::iter::repeat_n("m", 3 * self.movable_names.len()))
            .chain(self.pfl_on.then_some("1"))
            .chain(self.pfl_names.iter().flat_map(|_| PFL_UNITS))
            .chain((0..self.pushes).flat_map(|_| ["N", "N", "N", "m", "m", "m"]));
        self.columns
            .iter()
            .map(String::as_str)
            .zip(SCALAR_UNITS.iter().copied().chain(per_joint).chain(tail))
            .collect()
    }

    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    pub fn width(&self) -> usize {
        self.columns.len()
    }

    pub fn rows(&self) -> usize {
        self.data.len() / self.width()
    }

    /// Rows preallocated: recording more makes the log grow (allocate).
    pub fn capacity_rows(&self) -> usize {
        self.data.capacity() / self.width()
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    pub fn clear(&mut self) {
        self.data.clear();
    }

    /// Row `i` as a slice in column order.
    pub fn row(&self, i: usize) -> &[f64] {
        let w = self.width();
        &self.data[i * w..(i + 1) * w]
    }

    /// Index of a column by name.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// Values of column `index` over all rows.
    pub fn column(&self, index: usize) -> impl Iterator<Item = f64> + '_ {
        self.data.chunks_exact(self.width()).map(move |r| r[index])
    }

    /// Values of a column by name (empty if there is no such column).
    pub fn series(&self, name: &str) -> Vec<f64> {
        match self.column_index(name) {
            Some(i) => self.column(i).collect(),
            None => Vec::new(),
        }
    }

    /// Appends one row; allocation-free while within [`Log::capacity_rows`].
    pub fn record(&mut self, r: &TickRecord) {
        let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        self.data.extend_from_slice(&[
            r.t,
            r.s,
            r.fs,
            f64::from(u8::from(r.in_contact)),
            r.penetration,
            r.normal_force,
        ]);
        self.data.extend_from_slice(&v3(&r.force));
        self.data.extend_from_slice(&v3(&r.force_mean));
        self.data.extend_from_slice(&v3(&r.contact_point));
        self.data.extend_from_slice(&v3(&r.plane_point));
        self.data.extend_from_slice(&v3(&r.force_estimate));
        self.data.extend_from_slice(&[
            r.normal_force_estimate,
            norm(&r.tau_ext),
            norm(&r.tau_ext_true),
        ]);
        for group in [
            &r.q,
            &r.q_desired,
            &r.qdot_desired,
            &r.qddot_desired,
            &r.u,
            &r.tau_ext,
            &r.tau_ext_seed,
            &r.tau_ext_true,
        ] {
            self.data.extend_from_slice(group);
        }
        let link = |l: Option<usize>| l.map_or(-1.0, |b| b as f64);
        self.data
            .extend_from_slice(&[link(r.contact_link), link(r.contact_link_estimate)]);
        // Values for each obstacle this log was made for, whatever the record holds.
        let n = self.obstacle_names.len();
        let sample = |i: usize| r.obstacles.get(i).copied().unwrap_or_default();
        for i in 0..n {
            self.data.push(sample(i).force);
        }
        for i in 0..n {
            self.data.push(sample(i).force_sum);
        }
        for i in 0..n {
            self.data.push(link(sample(i).body));
        }
        for k in &LIVE_KEYS {
            self.data.push((k.get)(&r.live.scalars).logged());
        }
        self.data.push(r.live.plane_offset);
        for i in 0..self.movable_names.len() {
            let o = r.obstacle_offsets.get(i).copied().unwrap_or_default();
            self.data.extend_from_slice(&v3(&o));
        }
        if self.pfl_on {
            self.data.push(r.pfl_cap);
        }
        {
            for i in 0..self.pfl_names.len() {
                let p = r.pfl.get(i).copied().unwrap_or(crate::pfl::PflSample::NONE);
                self.data.extend_from_slice(&[
                    p.gap,
                    p.approach_speed,
                    p.allowed_speed,
                    p.permissible_speed,
                    p.reflected_mass,
                ]);
            }
        }
        for k in 0..self.pushes {
            let (f, p) = r.pushes.get(k).copied().unwrap_or_default();
            self.data.extend_from_slice(&v3(&f));
            self.data.extend_from_slice(&v3(&p));
        }
    }
}

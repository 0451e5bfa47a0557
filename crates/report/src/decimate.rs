//! A bounded copy of a log for the plots: min–max decimation per column. Each bucket of k
//! consecutive rows keeps, for every column, its smallest and its largest value at their
//! times; when the buckets reach a bound, neighbours merge in pairs and k doubles. A line
//! through every bucket's min and max, in time order, is the envelope of every sample: an
//! impact peak one tick long is never dropped, whatever the length of the run.

use sim::Log;

/// Buckets kept at most per column: two points each, 4096 points across a plot a
/// thousand-odd pixels wide, so the envelope is resolved at every pixel.
pub const MAX_BUCKETS: usize = 2048;

/// Extremes of one column over one bucket, each with the time it was reached.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Extremes {
    t_min: f64,
    min: f64,
    t_max: f64,
    max: f64,
}

impl Extremes {
    /// No finite sample yet.
    const EMPTY: Extremes = Extremes {
        t_min: f64::NAN,
        min: f64::INFINITY,
        t_max: f64::NAN,
        max: f64::NEG_INFINITY,
    };

    fn take(&mut self, t: f64, v: f64) {
        // A diverged run ends on NaN or infinite values: they have no place on a plot.
        if !v.is_finite() {
            return;
        }
        if v < self.min {
            (self.t_min, self.min) = (t, v);
        }
        if v > self.max {
            (self.t_max, self.max) = (t, v);
        }
    }

    fn merge(a: Extremes, b: Extremes) -> Extremes {
        let mut m = a;
        if b.min < m.min {
            (m.t_min, m.min) = (b.t_min, b.min);
        }
        if b.max > m.max {
            (m.t_max, m.max) = (b.t_max, b.max);
        }
        m
    }

    /// The bucket's points in time order: one if min and max are the same sample.
    fn push_points(&self, out: &mut Vec<(f64, f64)>) {
        if self.min > self.max {
            return;
        }
        let (a, b) = ((self.t_min, self.min), (self.t_max, self.max));
        if a == b {
            out.push(a);
        } else if a.0 <= b.0 {
            out.extend([a, b]);
        } else {
            out.extend([b, a]);
        }
    }
}

/// A log reduced to at most [`MAX_BUCKETS`] min–max buckets per column; memory is fixed
/// at construction.
#[derive(Clone, Debug)]
pub struct Trace {
    columns: Vec<String>,
    joint_names: Vec<String>,
    time_column: Option<usize>,
    /// Rows per bucket.
    k: usize,
    /// Complete buckets, bucket-major: `buckets[b * width + c]`.
    buckets: Vec<Extremes>,
    /// The bucket being filled, one entry per column.
    open: Vec<Extremes>,
    open_rows: usize,
    rows: usize,
    bound: usize,
    /// The first and the last row, with their times: a bucket's extremes need not be at
    /// its ends, and the line should span the whole run.
    first: Vec<f64>,
    last: Vec<f64>,
    t_first: f64,
    t_last: f64,
}

impl Trace {
    /// An empty trace with the columns and joints of `log`.
    pub fn like(log: &Log) -> Self {
        Self::with_bound(log, MAX_BUCKETS)
    }

    /// As [`Trace::like`] with another bound on the buckets (even, at least 2).
    pub fn with_bound(log: &Log, bound: usize) -> Self {
        let bound = bound.max(2).next_multiple_of(2);
        let width = log.width();
        Self {
            columns: log.columns().to_vec(),
            joint_names: log.joint_names().to_vec(),
            time_column: log.column_index("t"),
            k: 1,
            buckets: Vec::with_capacity(bound * width),
            open: vec![Extremes::EMPTY; width],
            open_rows: 0,
            rows: 0,
            bound,
            first: Vec::with_capacity(width),
            last: Vec::with_capacity(width),
            t_first: f64::NAN,
            t_last: f64::NAN,
        }
    }

    /// The whole of an in-memory log.
    pub fn from_log(log: &Log) -> Self {
        let mut trace = Self::like(log);
        trace.extend(log);
        trace
    }

    /// Takes in every row of `log` (same columns as the trace was made for).
    pub fn extend(&mut self, log: &Log) {
        for i in 0..log.rows() {
            self.push_row(log.row(i));
        }
    }

    /// Takes in one row in column order.
    pub fn push_row(&mut self, row: &[f64]) {
        let width = self.open.len();
        debug_assert_eq!(row.len(), width);
        let t = self.time_column.map_or(self.rows as f64, |c| row[c]);
        if self.rows == 0 {
            self.first.extend_from_slice(row);
            self.t_first = t;
        }
        self.last.clear();
        self.last.extend_from_slice(row);
        self.t_last = t;
        for (e, &v) in self.open.iter_mut().zip(row) {
            e.take(t, v);
        }
        self.rows += 1;
        self.open_rows += 1;
        if self.open_rows < self.k {
            return;
        }
        self.buckets.extend_from_slice(&self.open);
        self.open.fill(Extremes::EMPTY);
        self.open_rows = 0;
        if self.buckets.len() / width.max(1) >= self.bound {
            self.halve();
        }
    }

    /// Merges neighbouring buckets in pairs, in place: the bucket count halves, k doubles.
    fn halve(&mut self) {
        let width = self.open.len();
        let n = self.buckets.len() / width.max(1);
        for b in 0..n / 2 {
            for c in 0..width {
                let merged = Extremes::merge(
                    self.buckets[2 * b * width + c],
                    self.buckets[(2 * b + 1) * width + c],
                );
                self.buckets[b * width + c] = merged;
            }
        }
        self.buckets.truncate(n / 2 * width);
        self.k *= 2;
    }

    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Rows taken in.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Rows per bucket now.
    pub fn rows_per_bucket(&self) -> usize {
        self.k
    }

    /// Column `name` against time: the first row, each bucket's min and max in time
    /// order, the last row (every row itself while the run fits in the bound). Empty if
    /// there is no such column.
    pub fn points(&self, name: &str) -> Vec<(f64, f64)> {
        let Some(c) = self.columns.iter().position(|n| n == name) else {
            return Vec::new();
        };
        let width = self.open.len();
        let mut out = Vec::with_capacity(2 * (self.buckets.len() / width + 1) + 2);
        if self.rows > 0 && self.first[c].is_finite() {
            out.push((self.t_first, self.first[c]));
        }
        let mut extremes = Vec::with_capacity(2);
        let open = (self.open_rows > 0).then_some(&self.open[c]);
        for e in self.buckets.chunks_exact(width).map(|b| &b[c]).chain(open) {
            extremes.clear();
            e.push_points(&mut extremes);
            for &p in &extremes {
                // The first or last row may be a bucket's extreme too: once is enough.
                if out.last() != Some(&p) {
                    out.push(p);
                }
            }
        }
        let last = (self.t_last, self.last.get(c).copied().unwrap_or(f64::NAN));
        if last.1.is_finite() && out.last() != Some(&last) {
            out.push(last);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record to fill in: the seed's, whose first joint is `right_j0`.
    fn record() -> sim::TickRecord {
        let sim = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
        sim.record().clone()
    }

    /// A log of `n` rows: t = i ms, normal_force a flat 10 N with one spike of 500 N at
    /// row `spike` and a dip to -3 N right after it, u of the first joint a sine.
    fn log_with_spike(n: usize, spike: usize) -> Log {
        let mut r = record();
        let names: Vec<String> = (0..r.u.len()).map(|j| format!("j{j}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut log = Log::new(&names, n);
        for i in 0..n {
            r.t = i as f64 * 1e-3;
            r.normal_force = match i {
                _ if i == spike => 500.0,
                _ if i == spike + 1 => -3.0,
                _ => 10.0,
            };
            r.u[0] = (i as f64 * 0.01).sin();
            log.record(&r);
        }
        log
    }

    #[test]
    fn a_short_log_is_kept_sample_for_sample() {
        let log = log_with_spike(100, 40);
        let trace = Trace::from_log(&log);
        assert_eq!(trace.rows_per_bucket(), 1);
        let t = log.series("t");
        let f = log.series("normal_force");
        let want: Vec<(f64, f64)> = t.into_iter().zip(f).collect();
        assert_eq!(trace.points("normal_force"), want);
    }

    #[test]
    fn a_long_log_stays_bounded_and_keeps_its_one_tick_peak() {
        let n = 1_000_003; // not a multiple of any bucket size: an open bucket is left
        let spike = 777_777;
        let log = log_with_spike(n, spike);
        let trace = Trace::from_log(&log);
        assert_eq!(trace.rows(), n);
        let pts = trace.points("normal_force");
        assert!(pts.len() <= 2 * MAX_BUCKETS + 2, "{} points", pts.len());
        assert!(trace.rows_per_bucket() >= n / MAX_BUCKETS);
        let peak = pts
            .iter()
            .cloned()
            .fold((0.0, f64::MIN), |a, p| if p.1 > a.1 { p } else { a });
        assert_eq!(peak, (spike as f64 * 1e-3, 500.0));
        assert!(pts.contains(&((spike + 1) as f64 * 1e-3, -3.0)));
        // One line in time order, from the first sample to the last.
        assert!(pts.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(pts[0].0, 0.0);
        assert_eq!(pts.last().unwrap().0, (n - 1) as f64 * 1e-3);
    }

    #[test]
    fn every_sample_lies_within_its_buckets_envelope() {
        let log = log_with_spike(50_000, 123);
        let mut trace = Trace::with_bound(&log, 16);
        trace.extend(&log);
        let k = trace.rows_per_bucket();
        let pts = trace.points("u_j0");
        let u = log.series("u_j0");
        // Buckets are k consecutive rows; each gave its min and max (two points, or one).
        let (lo, hi) = (
            u.iter().cloned().fold(f64::MAX, f64::min),
            u.iter().cloned().fold(f64::MIN, f64::max),
        );
        let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
        assert!(ys.contains(&lo) && ys.contains(&hi));
        for (b, chunk) in u.chunks(k).enumerate() {
            let min = chunk.iter().cloned().fold(f64::MAX, f64::min);
            let max = chunk.iter().cloned().fold(f64::MIN, f64::max);
            let t0 = (b * k) as f64 * 1e-3;
            let t1 = ((b * k + chunk.len()) as f64 - 0.5) * 1e-3;
            let inside: Vec<f64> = pts
                .iter()
                .filter(|p| p.0 >= t0 && p.0 < t1)
                .map(|p| p.1)
                .collect();
            assert!(inside.contains(&min) && inside.contains(&max), "bucket {b}");
        }
    }

    #[test]
    fn non_finite_values_are_left_out() {
        let mut log = log_with_spike(10, 3);
        let mut r = record();
        r.t = 0.01;
        r.normal_force = f64::NAN;
        r.u[0] = f64::INFINITY;
        log.record(&r);
        let trace = Trace::from_log(&log);
        assert_eq!(trace.points("normal_force").len(), 10);
        assert!(trace
            .points("u_j0")
            .iter()
            .all(|p| p.0.is_finite() && p.1.is_finite()));
        assert!(trace.points("no_such_column").is_empty());
    }
}

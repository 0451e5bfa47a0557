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

    /// The log's columns, in order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The times (s) of the first and the last row taken in; `None` before any.
    pub fn time_span(&self) -> Option<(f64, f64)> {
        (self.rows > 0).then_some((self.t_first, self.t_last))
    }

    /// Column `name` against time: the first row, each bucket's min and max in time
    /// order, the last row (every row itself while the run fits in the bound); non-finite
    /// samples left out. Empty if there is no such column. [`Trace::segments`] joined.
    pub fn points(&self, name: &str) -> Vec<(f64, f64)> {
        self.segments(name).concat()
    }

    /// [`Trace::points`] as the pieces of its line: a bucket without a finite sample
    /// (rows with no value, `NaN`, such as a `pfl_*` column's while no link is within
    /// reach, or a diverged run's last) ends a piece, so no line bridges them. A bucket
    /// holding both keeps the envelope of its finite samples: a gap shorter than a bucket
    /// (k rows, under a pixel of the plot) does not show.
    pub fn segments(&self, name: &str) -> Vec<Vec<(f64, f64)>> {
        let Some(c) = self.columns.iter().position(|n| n == name) else {
            return Vec::new();
        };
        let width = self.open.len();
        let mut out = Vec::new();
        let mut cur = Vec::with_capacity(2 * (self.buckets.len() / width + 1) + 2);
        if self.rows > 0 && self.first[c].is_finite() {
            cur.push((self.t_first, self.first[c]));
        }
        let mut extremes = Vec::with_capacity(2);
        let open = (self.open_rows > 0).then_some(&self.open[c]);
        for e in self.buckets.chunks_exact(width).map(|b| &b[c]).chain(open) {
            extremes.clear();
            e.push_points(&mut extremes);
            if extremes.is_empty() && !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            for &p in &extremes {
                // The first or last row may be a bucket's extreme too: once is enough.
                if cur.last() != Some(&p) {
                    cur.push(p);
                }
            }
        }
        // The last row is in the last bucket: finite, it continues that bucket's piece.
        let last = (self.t_last, self.last.get(c).copied().unwrap_or(f64::NAN));
        if last.1.is_finite() && cur.last() != Some(&last) {
            cur.push(last);
        }
        if !cur.is_empty() {
            out.push(cur);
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
        log_of(n, |i, r| {
            r.normal_force = match i {
                _ if i == spike => 500.0,
                _ if i == spike + 1 => -3.0,
                _ => 10.0,
            };
            r.u[0] = (i as f64 * 0.01).sin();
        })
    }

    /// A log of `n` rows at t = i ms, row i's record filled in by `fill(i, record)`.
    fn log_of(n: usize, mut fill: impl FnMut(usize, &mut sim::TickRecord)) -> Log {
        let mut r = record();
        let names: Vec<String> = (0..r.u.len()).map(|j| format!("j{j}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut log = Log::new(&names, n);
        for i in 0..n {
            r.t = i as f64 * 1e-3;
            fill(i, &mut r);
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

    /// A log of `n` rows whose normal_force is `NaN` on `gap` and i as f64 elsewhere, as a
    /// `pfl_*` column is while no link is within reach.
    fn log_with_gap(n: usize, gap: std::ops::Range<usize>) -> Log {
        log_of(n, |i, r| {
            r.normal_force = if gap.contains(&i) { f64::NAN } else { i as f64 };
        })
    }

    #[test]
    fn rows_without_a_value_leave_a_gap_sample_for_sample() {
        let log = log_with_gap(100, 20..30);
        let segments = Trace::from_log(&log).segments("normal_force");
        assert_eq!(segments.len(), 2, "{segments:?}");
        assert_eq!(segments[0].len(), 20);
        assert_eq!(segments[0].last().unwrap().1, 19.0);
        assert_eq!(segments[1][0], (30.0 * 1e-3, 30.0));
        assert_eq!(segments[1].last().unwrap().1, 99.0);
        // Leading and trailing gaps: no piece before the first value or after the last.
        let log = log_with_gap(50, 0..10);
        let segments = Trace::from_log(&log).segments("normal_force");
        assert_eq!(segments.len(), 1);
        assert_eq!(segments[0][0].1, 10.0);
        let log = log_with_gap(50, 40..50);
        let segments = Trace::from_log(&log).segments("normal_force");
        assert_eq!(segments.len(), 1);
        assert_eq!(segments[0].last().unwrap().1, 39.0);
        // A column with no value at all has no piece.
        let log = log_with_gap(50, 0..50);
        assert!(Trace::from_log(&log).segments("normal_force").is_empty());
    }

    #[test]
    fn a_decimated_gap_stays_open_and_a_bucket_half_in_it_keeps_its_finite_envelope() {
        // 16 buckets at most: k = 64 for 1000 rows. Rows 300 to 699 have no value: the
        // buckets wholly inside are empty, the two it starts and ends in are half in it.
        let n = 1000;
        let log = log_with_gap(n, 300..700);
        let mut trace = Trace::with_bound(&log, 16);
        trace.extend(&log);
        let k = trace.rows_per_bucket();
        assert!(k > 1 && 300 % k != 0 && 700 % k != 0, "k = {k}");
        let segments = trace.segments("normal_force");
        assert_eq!(segments.len(), 2, "{segments:?}");
        let ts = |i: usize| i as f64 * 1e-3;
        // Nothing drawn inside the gap; each side reaches to its last (first) value,
        // which is its bucket's max (min): the NaN rows did not reset that envelope.
        for s in &segments {
            assert!(s.iter().all(|p| p.0 < ts(300) || p.0 >= ts(700)), "{s:?}");
        }
        assert_eq!(*segments[0].last().unwrap(), (ts(299), 299.0));
        assert_eq!(segments[1][0], (ts(700), 700.0));
        assert_eq!(*segments[1].last().unwrap(), (ts(n - 1), (n - 1) as f64));
        let flat: Vec<f64> = trace.points("normal_force").iter().map(|p| p.1).collect();
        assert_eq!(flat.iter().cloned().fold(f64::MIN, f64::max), 999.0);
        assert!(flat.iter().all(|v| v.is_finite()));
    }
}

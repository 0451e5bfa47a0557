//! The distribution of frame times over a run: the time between the starts of consecutive
//! frames while the loop runs (a paused window redraws only on input, so those gaps are
//! left out), for the median and 95th percentile that `--screenshot` and `--record` print.

use std::time::Instant;

/// Frame intervals (s) of the current run, at most [`FrameTimes::CAPACITY`] of them (the
/// oldest are dropped: at 60 frames a second, the last 4.6 minutes).
#[derive(Debug, Default)]
pub struct FrameTimes {
    last: Option<Instant>,
    intervals: std::collections::VecDeque<f32>,
}

impl FrameTimes {
    pub const CAPACITY: usize = 16_384;

    /// Call once at the start of every frame; `running`: the loop ran during the interval.
    pub fn tick(&mut self, running: bool) {
        let now = Instant::now();
        if let (Some(last), true) = (self.last, running) {
            if self.intervals.len() == Self::CAPACITY {
                self.intervals.pop_front();
            }
            self.intervals
                .push_back(now.duration_since(last).as_secs_f32());
        }
        self.last = Some(now);
    }

    pub fn count(&self) -> usize {
        self.intervals.len()
    }

    /// The `q`-quantile (0..1) of the intervals, in ms (nearest rank); `None` before two
    /// frames of a run.
    pub fn quantile_ms(&self, q: f64) -> Option<f32> {
        quantile(self.intervals.iter().copied().collect(), q).map(|s| s * 1e3)
    }
}

/// Nearest-rank quantile of `values` (NaNs excluded).
pub fn quantile(mut values: Vec<f32>, q: f64) -> Option<f32> {
    values.retain(|v| !v.is_nan());
    if values.is_empty() {
        return None;
    }
    values.sort_by(f32::total_cmp);
    let rank = (q.clamp(0.0, 1.0) * values.len() as f64).ceil() as usize;
    Some(values[rank.clamp(1, values.len()) - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_quantiles() {
        let v: Vec<f32> = (1..=20).rev().map(|i| i as f32).collect();
        // Nearest rank: the median of 1..=20 is the 10th value, the 95th percentile the 19th.
        assert_eq!(quantile(v.clone(), 0.5), Some(10.0));
        assert_eq!(quantile(v.clone(), 0.95), Some(19.0));
        assert_eq!(quantile(v, 1.0), Some(20.0));
        assert_eq!(quantile(vec![f32::NAN], 0.5), None);
    }

    #[test]
    fn paused_gaps_are_left_out() {
        let mut t = FrameTimes::default();
        t.tick(true);
        t.tick(false);
        t.tick(true);
        assert_eq!(t.count(), 1);
    }
}

//! A time column logged on arrival rather than at sampling. Some loggers stamp samples as they arrive in
//! bunches: gdins walk 40's intervals are 0, 6 and 12 ms around a 5 ms sample clock (a mean of exactly 5.000 ms
//! over 106 s). Integrating each sample over its logged interval turns the foot by the wrong angle on every
//! bunch. When the stamps stay within a bound of one straight line t_k = t₀ + k T, the samples were taken on
//! that regular clock and the line gives their times; a true gap (lost samples) leaves the line for good, and
//! truly irregular but accurate stamps do not bunch, so both keep their times.

/// The regular clock found under jittered stamps.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RegularClock {
    /// Sample interval, s: the least-squares slope of time against sample number.
    pub period_s: f64,
    /// Time of sample 0 on the line, s.
    pub start_s: f64,
    /// Largest distance of a stamp from the line, s.
    pub max_deviation_s: f64,
    /// Median logged interval, s (far from `period_s`: that is the bunching).
    pub median_interval_s: f64,
}

/// Stamps within this many periods of the line are jitter (gdins 40: 1.8; a true gap leaves the line by more).
const MAX_DEVIATION_PERIODS: f64 = 4.0;
/// The median interval is bunched when it is further than this fraction from the mean interval.
const BUNCHED_FRACTION: f64 = 0.1;

/// `n` stamps from `first_s` to `last_s` whose median interval is `median_s` may hide a regular clock: there are
/// enough of them, and the median interval is more than `BUNCHED_FRACTION` from the mean.
pub fn may_be_bunched(n: usize, median_s: f64, first_s: f64, last_s: f64) -> bool {
    if n < 16 {
        return false;
    }
    let mean = (last_s - first_s) / (n - 1) as f64;
    !(mean.is_nan() || mean <= 0.0 || (median_s - mean).abs() <= BUNCHED_FRACTION * mean)
}

/// The regular clock under `time_s` when its stamps are bunched around one, else `None`.
pub fn regular_clock(time_s: &[f64]) -> Option<RegularClock> {
    let n = time_s.len();
    if n < 16 {
        return None;
    }
    let median = super::median_dt_s(time_s);
    if !may_be_bunched(n, median, time_s[0], time_s[n - 1]) {
        return None;
    }
    // Least squares t_k = a + b k: b = Σ (k − k̄)(t_k − t̄) / Σ (k − k̄)²
    let k_mean = (n - 1) as f64 / 2.0;
    let t_mean = time_s.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, t) in time_s.iter().enumerate() {
        let dk = k as f64 - k_mean;
        sxy += dk * (t - t_mean);
        sxx += dk * dk;
    }
    let period_s = sxy / sxx;
    let start_s = t_mean - period_s * k_mean;
    let max_deviation_s = time_s
        .iter()
        .enumerate()
        .map(|(k, t)| (t - (start_s + period_s * k as f64)).abs())
        .fold(0.0, f64::max);
    (period_s > 0.0 && max_deviation_s <= MAX_DEVIATION_PERIODS * period_s).then_some(
        RegularClock {
            period_s,
            start_s,
            max_deviation_s,
            median_interval_s: median,
        },
    )
}

impl RegularClock {
    /// The time of sample `k` on the clock, s.
    pub fn time_s(&self, k: usize) -> f64 {
        self.start_s + self.period_s * k as f64
    }
}

/// The median sample interval of a stream of times, exact (the same value as [`super::median_dt_s`] over all of
/// them) while the intervals take at most `EXACT_DISTINCT` distinct values, which a sampled clock's do; past that
/// the intervals are counted on a 1 µs grid (the median within 0.5 µs). Memory is bounded by the distinct values,
/// not by the length of the recording.
#[derive(Debug, Clone, Default)]
pub struct IntervalMedian {
    /// Count per interval, keyed so that the key order is `f64::total_cmp`'s (or µs on the grid).
    counts: std::collections::BTreeMap<i64, u64>,
    intervals: u64,
    on_grid: bool,
    previous_s: Option<f64>,
}

/// Distinct intervals kept exactly.
const EXACT_DISTINCT: usize = 1 << 16;

impl IntervalMedian {
    /// Add the next time, s.
    pub fn push(&mut self, time_s: f64) {
        if let Some(p) = self.previous_s.replace(time_s) {
            self.add(time_s - p);
        }
    }

    fn key(&self, dt: f64) -> i64 {
        if self.on_grid {
            (dt * 1e6).round() as i64
        } else {
            // The bits of an f64, reordered so that integer order is total_cmp's.
            let b = dt.to_bits() as i64;
            b ^ ((((b >> 63) as u64) >> 1) as i64)
        }
    }

    fn value(&self, key: i64) -> f64 {
        if self.on_grid {
            key as f64 * 1e-6
        } else {
            Self::value_exact(key)
        }
    }

    fn add(&mut self, dt: f64) {
        *self.counts.entry(self.key(dt)).or_insert(0) += 1;
        self.intervals += 1;
        if !self.on_grid && self.counts.len() > EXACT_DISTINCT {
            let exact = std::mem::take(&mut self.counts);
            self.on_grid = true;
            for (k, c) in exact {
                let v = Self::value_exact(k);
                *self.counts.entry(self.key(v)).or_insert(0) += c;
            }
        }
    }

    fn value_exact(key: i64) -> f64 {
        f64::from_bits((key ^ ((((key >> 63) as u64) >> 1) as i64)) as u64)
    }

    /// The median interval, s: the middle one in sorted order (the upper of the two middle ones for an even
    /// count), 0 before two times.
    pub fn median_s(&self) -> f64 {
        if self.intervals == 0 {
            return 0.0;
        }
        let mid = self.intervals / 2;
        let mut seen = 0;
        for (&k, &c) in &self.counts {
            seen += c;
            if seen > mid {
                return self.value(k);
            }
        }
        0.0
    }

    /// True once the intervals were too many distinct values to keep exactly.
    pub fn on_grid(&self) -> bool {
        self.on_grid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bunched_stamps_give_their_clock_and_gaps_or_true_irregularity_do_not() {
        // Samples every 5 ms, stamped in bunches of three: 0, +0.1 ms, +0.1 ms, then the next bunch at +14.8 ms.
        let bunched: Vec<f64> = (0..3000)
            .map(|k| (k / 3) as f64 * 0.015 + (k % 3) as f64 * 1e-4)
            .collect();
        let c = regular_clock(&bunched).expect("a clock under the bunches");
        assert!((c.period_s - 0.005).abs() < 1e-6, "{c:?}");
        assert!(c.max_deviation_s < 0.011 && c.median_interval_s < 0.001);
        // A regular clock with one lost stretch: the median is the period, nothing to do.
        let mut gap: Vec<f64> = (0..3000).map(|k| k as f64 * 0.005).collect();
        gap.iter_mut().skip(1500).for_each(|t| *t += 0.5);
        assert_eq!(regular_clock(&gap), None);
        // Bunched stamps with a true 0.5 s hole in the middle leave the line: kept as they are.
        let mut holed = bunched.clone();
        holed.iter_mut().skip(1500).for_each(|t| *t += 0.5);
        assert_eq!(regular_clock(&holed), None);
        // A rate that changes half way (irregular and accurate): not a bunched clock.
        let varying: Vec<f64> = (0..3000)
            .map(|k| {
                if k < 1500 {
                    k as f64 * 0.005
                } else {
                    7.5 + (k - 1500) as f64 * 0.01
                }
            })
            .collect();
        assert_eq!(regular_clock(&varying), None);
    }

    #[test]
    fn the_streamed_median_interval_is_the_batch_one() {
        let jittered: Vec<f64> = (0..5001)
            .map(|k| {
                k as f64 * 0.005 + if k % 7 == 3 { 0.0013 } else { 0.0 } + (k % 3) as f64 * 1e-9
            })
            .collect();
        for times in [&jittered[..], &jittered[..2], &jittered[..1001]] {
            let mut m = IntervalMedian::default();
            for &t in times {
                m.push(t);
            }
            assert_eq!(m.median_s(), crate::recording::median_dt_s(times));
            assert!(!m.on_grid());
        }
        // Negative intervals order like total_cmp's.
        let mut m = IntervalMedian::default();
        for t in [0.0, -1.0, -0.5, 0.5] {
            m.push(t);
        }
        assert_eq!(
            m.median_s(),
            crate::recording::median_dt_s(&[0.0, -1.0, -0.5, 0.5])
        );
        // Every interval distinct: counted on the µs grid, within 0.5 µs.
        let many: Vec<f64> = (0..200_000u64)
            .scan(0.0, |t, k| {
                *t += 0.004 + (k % 100_003) as f64 * 1e-8;
                Some(*t)
            })
            .collect();
        let mut m = IntervalMedian::default();
        for &t in &many {
            m.push(t);
        }
        assert!(m.on_grid());
        assert!((m.median_s() - crate::recording::median_dt_s(&many)).abs() <= 0.5e-6);
    }
}

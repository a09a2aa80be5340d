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

/// The regular clock under `time_s` when its stamps are bunched around one, else `None`.
pub fn regular_clock(time_s: &[f64]) -> Option<RegularClock> {
    let n = time_s.len();
    if n < 16 {
        return None;
    }
    let median = super::median_dt_s(time_s);
    let mean = (time_s[n - 1] - time_s[0]) / (n - 1) as f64;
    if mean.is_nan() || mean <= 0.0 || (median - mean).abs() <= BUNCHED_FRACTION * mean {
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
}

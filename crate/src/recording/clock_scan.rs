//! The passes over a CSV's time column that come before its first sample is tracked: the median interval the
//! tracker runs at, and the regular clock under bunched stamps; then each sample's time, and the gaps, as the
//! whole-file import gives them. For streaming readers (the CLI's `track` and `convert`, the page's worker),
//! which read the file again instead of holding it.
use super::csv_import::{is_gap, CsvRows, CsvSample, Gap};
use super::timing::{regular_clock, IntervalMedian, RegularClock};
use crate::error::{Error, Result};

/// The sample clock: the median interval the tracker runs at, and the regular clock under bunched stamps.
pub struct Clock {
    /// The median sample interval, s (on the regular clock when there is one).
    pub median_dt_s: f64,
    /// The regular clock under bunched stamps, if the stamps are bunched and one fits.
    pub regular: Option<RegularClock>,
    /// Samples in the file.
    pub samples: usize,
    /// Rows with an ultrasound frame.
    pub ultrasound_rows: usize,
    /// A warning about the clock, if any.
    pub note: Option<String>,
}

/// The first passes over the time column of `file`, each over rows from `open`: the median interval, and, when
/// the stamps are bunched (the median far from the mean), the regular clock under them. Only then are the times
/// held, 8 bytes a sample, for the fit. An error is the one the whole-file import gives.
pub fn scan_clock<R: std::io::Read>(
    file: &str,
    open: &mut dyn FnMut() -> Result<CsvRows<R>>,
) -> Result<Clock> {
    match scan_times(file, open) {
        Ok(clock) => Ok(clock),
        // The time pass does not parse the IMU values, so an earlier bad value may hide behind its error: the
        // full reader finds the first one, as the whole-file import does.
        Err(e) => {
            let mut rows = open()?;
            let mut sample = CsvSample::default();
            while rows.next_sample(&mut sample)? {}
            Err(e)
        }
    }
}

fn scan_times<R: std::io::Read>(
    file: &str,
    open: &mut dyn FnMut() -> Result<CsvRows<R>>,
) -> Result<Clock> {
    let mut rows = open()?.times_only();
    let mut median = IntervalMedian::default();
    let mut sample = CsvSample::default();
    let (mut n, mut first, mut last) = (0usize, 0.0, 0.0);
    while rows.next_sample(&mut sample)? {
        if n == 0 {
            first = sample.time_s;
        }
        last = sample.time_s;
        median.push(sample.time_s);
        n += 1;
    }
    if n < 2 {
        return Err(Error::File {
            file: file.to_string(),
            message: format!("needs at least 2 IMU samples, found {n}"),
        });
    }
    let mut clock = Clock {
        median_dt_s: median.median_s(),
        regular: None,
        samples: n,
        ultrasound_rows: rows.ultrasound_rows(),
        note: None,
    };
    if super::timing::may_be_bunched(n, clock.median_dt_s, first, last) {
        let mut rows = open()?.times_only();
        let mut times = Vec::with_capacity(n);
        while rows.next_sample(&mut sample)? {
            times.push(sample.time_s);
        }
        if let Some(c) = regular_clock(&times) {
            let mut m = IntervalMedian::default();
            for k in 0..n {
                m.push(c.time_s(k));
            }
            clock.median_dt_s = m.median_s();
            clock.regular = Some(c);
        }
    }
    Ok(clock)
}

/// Each sample's time as the whole-file import gives it (on the regular clock when there is one), and the gaps
/// found on those times.
pub struct SampleTimes {
    regular: Option<RegularClock>,
    median_dt_s: f64,
    /// Samples timed so far.
    k: usize,
    previous_s: Option<f64>,
    /// Intervals over three median intervals, with the line after each.
    pub gaps: Vec<Gap>,
}

impl SampleTimes {
    /// Times from the file's stamps, or from `regular`; gaps judged against `median_dt_s`.
    pub fn new(regular: Option<RegularClock>, median_dt_s: f64) -> Self {
        Self {
            regular,
            median_dt_s,
            k: 0,
            previous_s: None,
            gaps: Vec::new(),
        }
    }

    /// The next sample's time, s.
    pub fn next(&mut self, sample: &CsvSample) -> f64 {
        let t = self.regular.map_or(sample.time_s, |c| c.time_s(self.k));
        self.k += 1;
        if let Some(p) = self.previous_s {
            if is_gap(t - p, self.median_dt_s) {
                self.gaps.push(Gap {
                    line: sample.line,
                    from_s: p,
                    to_s: t,
                });
            }
        }
        self.previous_s = Some(t);
        t
    }
}

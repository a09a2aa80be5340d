//! The input's rows and its time column: opening a file or standard input, the passes over the time column that
//! give the sample clock before the first sample is tracked (the median interval, the regular clock under
//! bunched stamps), and each sample's time and the gaps on the way. Shared by the streaming `track` and
//! `convert`.
use crate::inputs::*;
use footpath::recording::csv_import::{is_gap, CsvRows, CsvSample, Gap};
use footpath::recording::timing::{regular_clock, IntervalMedian, RegularClock};
use footpath::recording::ColumnMap;
use footpath::Error;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

/// The rows of `file` (`-`: standard input).
pub fn open_rows(file: &Path, columns: Option<&ColumnMap>) -> Result<Rows, Error> {
    let f: Box<dyn Read + Send> = if is_stdin(file) {
        Box::new(std::io::stdin())
    } else {
        Box::new(File::open(file).map_err(|e| file_error(file, e))?)
    };
    CsvRows::open(
        &file.display().to_string(),
        BufReader::with_capacity(1 << 16, f),
        columns,
    )
}

/// The head of a file read for its `# key: value` metadata lines.
const HEAD: u64 = 1 << 20;

/// `file`'s metadata lines, from its head.
pub fn read_head_metadata(
    file: &Path,
) -> Result<std::collections::BTreeMap<String, String>, Error> {
    let mut head = Vec::new();
    File::open(file)
        .and_then(|f| f.take(HEAD).read_to_end(&mut head))
        .map_err(|e| file_error(file, e))?;
    Ok(footpath::recording::csv_import::read_metadata(&head))
}

/// A Footpath recording of another format version is an error, as in the whole-file import.
pub fn check_version(file: &Path) -> Result<(), Error> {
    footpath::recording::footpath_format::check_version(
        &file.display().to_string(),
        &read_head_metadata(file)?,
    )
}

/// Rows of a file or of standard input.
pub type Rows = CsvRows<BufReader<Box<dyn Read + Send>>>;

/// `-` names standard input.
pub fn is_stdin(file: &Path) -> bool {
    file.as_os_str() == "-"
}

/// Samples of standard input read ahead for its sample interval (20 s at 200 Hz).
const STDIN_PREFIX: usize = 4096;

/// Standard input is read once: its sample interval is the median of the first `STDIN_PREFIX` samples' (a
/// file given by name uses every sample's), and a bunched time column keeps its times. Returns the clock, the
/// rows and the samples read ahead.
pub fn stdin_clock(columns: Option<&ColumnMap>) -> Result<(Clock, Rows, Vec<CsvSample>), Error> {
    let file = Path::new("-");
    let mut rows = open_rows(file, columns)?;
    let mut prefix = Vec::new();
    let mut median = IntervalMedian::default();
    let mut sample = CsvSample::default();
    while prefix.len() < STDIN_PREFIX && rows.next_sample(&mut sample)? {
        median.push(sample.time_s);
        prefix.push(sample.clone());
    }
    let n = prefix.len();
    if n < 2 {
        return Err(Error::File {
            file: "-".into(),
            message: format!("needs at least 2 IMU samples, found {n}"),
        });
    }
    let median_dt_s = median.median_s();
    let bunched = footpath::recording::timing::may_be_bunched(
        n,
        median_dt_s,
        prefix[0].time_s,
        prefix[n - 1].time_s,
    );
    let clock = Clock {
        median_dt_s,
        regular: None,
        ultrasound_rows: 0,
        note: bunched.then(|| {
            "-: the time column looks stamped in bunches; read from standard input it keeps its times \
             (give the file by name for its regular clock)"
                .to_string()
        }),
    };
    Ok((clock, rows, prefix))
}

/// The sample clock: the median interval the tracker runs at, and the regular clock under bunched stamps.
pub struct Clock {
    pub median_dt_s: f64,
    pub regular: Option<RegularClock>,
    /// Rows with an ultrasound frame.
    pub ultrasound_rows: usize,
    /// A warning about the clock, if any.
    pub note: Option<String>,
}

/// The first passes over the time column: the median interval, and, when the stamps are bunched (the median far
/// from the mean), the regular clock under them. Only then are the times held, 8 bytes a sample, for the fit.
/// An error is the one the batch import gives.
pub fn scan_clock(file: &Path, columns: Option<&ColumnMap>) -> Result<Clock, Error> {
    match scan_times(file, columns) {
        Ok(clock) => Ok(clock),
        // The time pass does not parse the IMU values, so an earlier bad value may hide behind its error: the
        // full reader finds the first one, as the batch import does.
        Err(e) => {
            let mut rows = open_rows(file, columns)?;
            let mut sample = CsvSample::default();
            while rows.next_sample(&mut sample)? {}
            Err(e)
        }
    }
}

fn scan_times(file: &Path, columns: Option<&ColumnMap>) -> Result<Clock, Error> {
    let mut rows = open_rows(file, columns)?.times_only();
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
            file: file.display().to_string(),
            message: format!("needs at least 2 IMU samples, found {n}"),
        });
    }
    let mut clock = Clock {
        median_dt_s: median.median_s(),
        regular: None,
        ultrasound_rows: rows.ultrasound_rows(),
        note: None,
    };
    if footpath::recording::timing::may_be_bunched(n, clock.median_dt_s, first, last) {
        let mut rows = open_rows(file, columns)?.times_only();
        let mut times = Vec::with_capacity(n);
        while rows.next_sample(&mut sample)? {
            times.push(sample.time_s);
        }
        if let Some(c) = regular_clock(&times) {
            let mut m = IntervalMedian::default();
            for k in 0..n {
                m.push(c.time_s(k));
            }
            clock = Clock {
                median_dt_s: m.median_s(),
                regular: Some(c),
                ultrasound_rows: clock.ultrasound_rows,
                note: None,
            };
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

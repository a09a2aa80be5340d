//! The input's rows and its time column: opening a file or standard input, the passes over the time column that
//! give the sample clock before the first sample is tracked (the median interval, the regular clock under
//! bunched stamps), and each sample's time and the gaps on the way. Shared by the streaming `track` and
//! `convert`.
use crate::inputs::*;
pub use footpath::recording::clock_scan::{Clock, SampleTimes};
use footpath::recording::csv_import::{CsvRows, CsvSample};
use footpath::recording::timing::IntervalMedian;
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
        samples: n,
        ultrasound_rows: 0,
        note: bunched.then(|| {
            "-: the time column looks stamped in bunches; read from standard input it keeps its times \
             (give the file by name for its regular clock)"
                .to_string()
        }),
    };
    Ok((clock, rows, prefix))
}

/// The first passes over the time column of `file` ([`footpath::recording::clock_scan::scan_clock`]).
pub fn scan_clock(file: &Path, columns: Option<&ColumnMap>) -> Result<Clock, Error> {
    footpath::recording::clock_scan::scan_clock(&file.display().to_string(), &mut || {
        open_rows(file, columns)
    })
}

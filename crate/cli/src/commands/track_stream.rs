//! `footpath track` in one streaming pass: the file is read, filtered and written row by row, so memory stays
//! flat on a recording of any length. Two quick passes over the time column come first: the tracker needs the
//! median sample interval before the first sample, and a bunched time column needs its regular clock
//! ([`footpath::recording::timing`]). The figures are the batch run's, to the bit.
use super::track::{print_summary, Summary};
use crate::args::TrackArgs;
use crate::inputs::*;
use footpath::calibration::{CalibrationFile, Calibrator};
use footpath::estimator::Diagnostics;
use footpath::estimator::{Step, TrackSample, Tracker, TrackerSettings, UpdateRecord};
use footpath::export::{self, Formatter, TrajectoryColumns};
use footpath::recording::csv_import::{
    is_gap, summary_warnings, CsvRows, CsvSample, Gap, ImportReport,
};
use footpath::recording::timing::{regular_clock, IntervalMedian, RegularClock};
use footpath::recording::ColumnMap;
use footpath::Error;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

/// Output text is written in blocks of about this many bytes.
const WRITE_BLOCK: usize = 1 << 20;
/// Samples pushed between drains of the tracker.
const DRAIN_EVERY: usize = 4096;

/// Track `args.input` with `--mode imu`, streaming, and print the summary.
pub fn run(args: &TrackArgs, settings: &TrackerSettings) -> Result<(), Error> {
    let columns = load_columns(&args.input.columns)?;
    let calibration = load_calibration(&args.input.calibration)?;
    let outputs = Outputs {
        out: args.out.clone(),
        columns: out_columns(args)?,
        steps: args.steps.clone(),
        diagnostics: args.diagnostics.clone(),
    };
    let file = &args.input.file;
    let tracked = track_file(
        file,
        columns.as_ref(),
        calibration.as_ref(),
        settings,
        &outputs,
        true,
    )?;
    for w in &tracked.warnings {
        eprintln!("warning: {w}");
    }
    // With the trajectory written to standard output (`--out /dev/stdout`), the summary goes to standard error.
    if args.out.as_deref().is_some_and(is_stream) {
        print_summary(&tracked.summary(), settings, file, &mut std::io::stderr());
    } else {
        print_summary(&tracked.summary(), settings, file, &mut std::io::stdout());
    }
    Ok(())
}

/// The trajectory's columns from `--columns-out` (all without it).
pub fn out_columns(args: &TrackArgs) -> Result<TrajectoryColumns, Error> {
    args.columns_out
        .as_deref()
        .map_or(Ok(TrajectoryColumns::default()), |k| {
            TrajectoryColumns::parse("--columns-out", k)
        })
}

/// The calibration file, if one was given.
pub fn load_calibration(path: &Option<PathBuf>) -> Result<Option<CalibrationFile>, Error> {
    match path {
        Some(p) => Ok(Some(CalibrationFile::from_json(
            &p.display().to_string(),
            &String::from_utf8_lossy(&read(p)?),
        )?)),
        None => Ok(None),
    }
}

/// Where a tracked file's outputs go (each optional).
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    pub out: Option<PathBuf>,
    /// The trajectory's columns.
    pub columns: TrajectoryColumns,
    pub steps: Option<PathBuf>,
    pub diagnostics: Option<PathBuf>,
}

/// What tracking one file gave, for its summary.
pub struct Tracked {
    pub samples: usize,
    pub duration_s: f64,
    pub median_dt_s: f64,
    pub steps: usize,
    pub path_m: f64,
    pub first_m: Option<[f64; 3]>,
    pub last_m: [f64; 3],
    pub diagnostics: Diagnostics,
    /// The import's warnings (repeated rows, blank lines, gaps, a regular clock).
    pub warnings: Vec<String>,
}

impl Tracked {
    pub fn summary(&self) -> Summary<'_> {
        Summary {
            samples: self.samples,
            duration_s: self.duration_s,
            median_dt_s: self.median_dt_s,
            step_count: self.steps.saturating_sub(1),
            path_m: self.path_m,
            first_m: self.first_m,
            last_m: self.last_m,
            diagnostics: &self.diagnostics,
        }
    }
}

/// Track one file, streaming. With `threads`, the reading and the writing run on threads of their own beside
/// the filter; without, everything runs on the caller's thread (one job of a batch over many files).
pub fn track_file(
    file: &Path,
    columns: Option<&ColumnMap>,
    calibration: Option<&CalibrationFile>,
    settings: &TrackerSettings,
    outputs: &Outputs,
    threads: bool,
) -> Result<Tracked, Error> {
    let (clock, rows, prefix) = if is_stdin(file) {
        stdin_clock(columns)?
    } else {
        check_version(file)?;
        let clock = scan_clock(file, columns)?;
        (clock, open_rows(file, columns)?, Vec::new())
    };
    let dt = clock.median_dt_s;
    if dt.is_nan() || dt <= 0.0 {
        return Err(Error::Setting {
            name: "samples.time_s".into(),
            message: "times do not increase".into(),
        });
    }
    let mut tracker = Tracker::new(settings, 1.0 / dt)?;
    if outputs.diagnostics.is_some() {
        tracker = tracker.with_update_log();
    }
    let calibrator = Calibrator::new(calibration, rows.imu_count())?;
    let mut writer = Writer::start(outputs, threads)?;
    let mut walk = Walk::default();
    let mut k = 0;
    let mut failed = None;
    let mut filter = |batch: Vec<Reading>| -> bool {
        let pushed = batch
            .iter()
            .try_for_each(|r| tracker.push(r.time_s, r.accel, r.gyro, r.toe_heel_m))
            .and_then(|()| walk.drain(&mut tracker, &mut writer));
        k += batch.len();
        match pushed {
            Ok(()) => true,
            Err(e) => {
                failed = Some(e);
                false
            }
        }
    };
    // The trajectory's formatting takes a core of its own (a quarter of the run's time); the reading then shares
    // this thread with the filter, which is faster on two cores than three busy threads.
    let read = if threads && outputs.out.is_none() {
        // The reader parses and calibrates on its own thread while this one filters.
        let reader = Reader::start(rows, prefix, calibrator, clock.regular, dt);
        for batch in &reader.batches {
            if !filter(batch) {
                break;
            }
        }
        reader.finish()
    } else {
        read_batches(rows, prefix, &calibrator, clock.regular, dt, &mut filter)
    };
    if let Some(e) = failed {
        return Err(e);
    }
    let mut report = read?;
    tracker.finish();
    walk.drain(&mut tracker, &mut writer)?;
    report.regular_clock = clock.regular;
    summary_warnings(&file.display().to_string(), &mut report, dt);
    report.warnings.extend(clock.note);
    writer.finish()?;
    Ok(Tracked {
        samples: k,
        duration_s: walk.last_time_s - walk.first_time_s,
        median_dt_s: dt,
        steps: walk.steps,
        path_m: walk.path_m,
        first_m: walk.first_m,
        last_m: walk.last_m,
        diagnostics: tracker.diagnostics(),
        warnings: report.warnings,
    })
}

/// One calibrated sample on its way to the tracker.
struct Reading {
    time_s: f64,
    accel: [f64; 3],
    gyro: [f64; 3],
    toe_heel_m: Option<[f64; 2]>,
}

/// The file read, on its own thread, in batches of `DRAIN_EVERY` calibrated samples; the times on the regular
/// clock when there is one, and the gaps found on them.
struct Reader {
    batches: std::sync::mpsc::Receiver<Vec<Reading>>,
    thread: std::thread::JoinHandle<Result<ImportReport, Error>>,
}

impl Reader {
    fn start(
        rows: Rows,
        prefix: Vec<CsvSample>,
        calibrator: Calibrator,
        regular: Option<RegularClock>,
        dt: f64,
    ) -> Self {
        let (sender, batches) = std::sync::mpsc::sync_channel(BATCHES_IN_FLIGHT);
        let thread = std::thread::spawn(move || {
            // A failed send: the filter stopped (an error of its own), nothing more to read.
            read_batches(rows, prefix, &calibrator, regular, dt, &mut |b| {
                sender.send(b).is_ok()
            })
        });
        Self { batches, thread }
    }

    /// The import report once every batch was taken, or the error that stopped the reading.
    fn finish(self) -> Result<ImportReport, Error> {
        drop(self.batches);
        self.thread.join().unwrap_or_else(|_| {
            Err(Error::File {
                file: "input".into(),
                message: "the reader thread panicked".into(),
            })
        })
    }
}

/// Read every sample of `rows`, after the ones already read in `prefix`, calibrated, in batches of
/// `DRAIN_EVERY` to `take` (which says whether to go on); the times on the regular clock when there is one.
/// Returns the import report with the gaps.
fn read_batches(
    mut rows: Rows,
    prefix: Vec<CsvSample>,
    calibrator: &Calibrator,
    regular: Option<RegularClock>,
    dt: f64,
    take: &mut dyn FnMut(Vec<Reading>) -> bool,
) -> Result<ImportReport, Error> {
    let mut sample = CsvSample::default();
    let mut gaps = Vec::new();
    let mut previous_s: Option<f64> = None;
    let mut batch = Vec::with_capacity(DRAIN_EVERY);
    let mut k = 0;
    let mut prefix = prefix.into_iter();
    loop {
        match prefix.next() {
            Some(s) => sample = s,
            None => {
                if !rows.next_sample(&mut sample)? {
                    break;
                }
            }
        }
        let time_s = regular.map_or(sample.time_s, |c| c.time_s(k));
        if let Some(p) = previous_s {
            if is_gap(time_s - p, dt) {
                gaps.push(Gap {
                    line: sample.line,
                    from_s: p,
                    to_s: time_s,
                });
            }
        }
        previous_s = Some(time_s);
        let (accel, gyro) = calibrator.apply(&sample.imus);
        batch.push(Reading {
            time_s,
            accel,
            gyro,
            toe_heel_m: sample.toe_heel_m,
        });
        k += 1;
        if batch.len() == DRAIN_EVERY {
            let full = std::mem::replace(&mut batch, Vec::with_capacity(DRAIN_EVERY));
            if !take(full) {
                break;
            }
        }
    }
    if !batch.is_empty() {
        take(batch);
    }
    let mut report = rows.into_report();
    report.gaps = gaps;
    Ok(report)
}

/// What the summary needs of what the tracker gave so far (the rest goes to the writer).
#[derive(Default)]
struct Walk {
    /// Steps so far, and their lengths' sum, m (in order, as `Trajectory::path_length_m` sums them).
    steps: usize,
    path_m: f64,
    first_m: Option<[f64; 3]>,
    last_m: [f64; 3],
    first_time_s: f64,
    last_time_s: f64,
}

impl Walk {
    /// Take what the tracker has finalised, check it and hand it to the writer.
    fn drain(&mut self, tracker: &mut Tracker, writer: &mut Writer) -> Result<(), Error> {
        let samples = tracker.drain_samples();
        for s in &samples {
            if !s.pos_in_nav_m.iter().all(|v| v.is_finite()) {
                return Err(Error::Diverged {
                    index: s.index,
                    time_s: s.time_s,
                });
            }
        }
        if let (Some(first), Some(last)) = (samples.first(), samples.last()) {
            if self.first_m.is_none() {
                self.first_m = Some(first.pos_in_nav_m);
                self.first_time_s = first.time_s;
            }
            self.last_m = last.pos_in_nav_m;
            self.last_time_s = last.time_s;
        }
        writer.send(Batch::Samples(samples))?;
        writer.send(Batch::Updates(tracker.drain_updates()))?;
        let steps = tracker.drain_steps();
        for s in &steps {
            self.path_m += s.length_m;
        }
        self.steps += steps.len();
        writer.send(Batch::Steps(steps))
    }
}

/// Work for the writer thread.
enum Batch {
    Samples(Vec<TrackSample>),
    Updates(Vec<UpdateRecord>),
    Steps(Vec<Step>),
    /// Everything was sent and checked: give the files their names.
    Commit,
}

/// Batches in flight between the filter and the writer (each at most `DRAIN_EVERY` samples or so): this bounds
/// the memory while the two run on their own cores.
const BATCHES_IN_FLIGHT: usize = 4;

/// The trajectory, step and update CSVs, formatted and written as the batches come.
struct Sink {
    out: Output,
    columns: TrajectoryColumns,
    updates: Output,
    steps: Output,
    f: Formatter,
}

impl Sink {
    /// Handle one batch; `true` once committed.
    fn take(&mut self, batch: Batch) -> Result<bool, Error> {
        match batch {
            Batch::Samples(samples) => {
                if let Some(text) = self.out.text() {
                    for s in &samples {
                        self.columns.push_row(text, &mut self.f, s);
                    }
                }
                self.out.flush_block()?;
            }
            Batch::Updates(records) => {
                if let Some(text) = self.updates.text() {
                    export::push_update_rows(text, &mut self.f, &records);
                }
                self.updates.flush_block()?;
            }
            Batch::Steps(records) => {
                if let Some(text) = self.steps.text() {
                    export::push_step_rows(text, &mut self.f, &records);
                }
                self.steps.flush_block()?;
            }
            Batch::Commit => {
                self.out.commit()?;
                self.steps.commit()?;
                self.updates.commit()?;
                return Ok(true);
            }
        }
        Ok(false)
    }
}

/// The outputs, written on a thread of their own while the filter runs, or inline. Dropped without `finish`
/// (an error on the way), it leaves no output.
enum Writer {
    Thread {
        sender: Option<std::sync::mpsc::SyncSender<Batch>>,
        thread: Option<std::thread::JoinHandle<Result<(), Error>>>,
    },
    Inline(Box<Sink>),
}

impl Writer {
    fn start(outputs: &Outputs, thread: bool) -> Result<Self, Error> {
        let mut sink = Sink {
            out: Output::create(&outputs.out, &outputs.columns.header())?,
            columns: outputs.columns.clone(),
            updates: Output::create(&outputs.diagnostics, export::UPDATES_CSV_HEADER)?,
            steps: Output::create(&outputs.steps, export::STEPS_CSV_HEADER)?,
            f: Formatter::default(),
        };
        if !thread {
            return Ok(Writer::Inline(Box::new(sink)));
        }
        let (sender, receiver) = std::sync::mpsc::sync_channel::<Batch>(BATCHES_IN_FLIGHT);
        let thread = std::thread::spawn(move || -> Result<(), Error> {
            for batch in receiver {
                if sink.take(batch)? {
                    break;
                }
            }
            // Without a commit the partial files are removed as the sink drops.
            Ok(())
        });
        Ok(Writer::Thread {
            sender: Some(sender),
            thread: Some(thread),
        })
    }

    /// Hand a batch over. A writer thread that failed has stopped listening; its error comes from `finish`.
    fn send(&mut self, batch: Batch) -> Result<(), Error> {
        match self {
            Writer::Thread { sender, .. } => {
                if let Some(s) = sender {
                    let _ = s.send(batch);
                }
                Ok(())
            }
            Writer::Inline(sink) => sink.take(batch).map(|_| ()),
        }
    }

    /// Commit the files (and wait for the writer thread); the first error writing them.
    fn finish(mut self) -> Result<(), Error> {
        self.send(Batch::Commit)?;
        self.join()
    }

    fn join(&mut self) -> Result<(), Error> {
        let Writer::Thread { sender, thread } = self else {
            return Ok(());
        };
        *sender = None;
        match thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(Error::File {
                file: "output".into(),
                message: "the writer thread panicked".into(),
            }),
            None => Ok(()),
        }
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        let _ = self.join();
    }
}

/// An output CSV written in blocks, whole or absent ([`PartialFile`]).
struct Output {
    file: Option<PartialFile>,
    text: String,
}

impl Output {
    fn create(path: &Option<PathBuf>, header: &str) -> Result<Self, Error> {
        let Some(p) = path else {
            return Ok(Self {
                file: None,
                text: String::new(),
            });
        };
        let mut text = String::with_capacity(WRITE_BLOCK + (1 << 16));
        text.push_str(header);
        Ok(Self {
            file: Some(PartialFile::create(p)?),
            text,
        })
    }

    fn text(&mut self) -> Option<&mut String> {
        self.file.as_ref().map(|_| &mut self.text)
    }

    fn flush_block(&mut self) -> Result<(), Error> {
        if self.text.len() >= WRITE_BLOCK {
            self.write_out()?;
        }
        Ok(())
    }

    fn write_out(&mut self) -> Result<(), Error> {
        if let Some(f) = self.file.as_mut() {
            f.write_all(self.text.as_bytes())?;
        }
        self.text.clear();
        Ok(())
    }

    /// Write the rest and give the file its name.
    fn commit(&mut self) -> Result<(), Error> {
        self.write_out()?;
        match self.file.take() {
            Some(f) => f.commit(),
            None => Ok(()),
        }
    }
}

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
fn check_version(file: &Path) -> Result<(), Error> {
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
fn stdin_clock(columns: Option<&ColumnMap>) -> Result<(Clock, Rows, Vec<CsvSample>), Error> {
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

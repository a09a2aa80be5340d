//! `footpath track` in one streaming pass: the file is read, filtered and written row by row, so memory stays
//! flat on a recording of any length. Two quick passes over the time column come first: the tracker needs the
//! median sample interval before the first sample, and a bunched time column needs its regular clock
//! ([`footpath::recording::timing`]). The figures are the batch run's, to the bit.
use super::time_column::{check_version, is_stdin, open_rows, scan_clock, stdin_clock, Rows};
use super::track::{print_summary, Summary};
use crate::args::TrackArgs;
use crate::arrow_out::{is_arrow, ArrowTrajectory};
use crate::inputs::*;
use footpath::calibration::{CalibrationFile, Calibrator};
use footpath::estimator::{Step, TrackSample, Tracker, TrackerSettings, UpdateRecord};
use footpath::export::{self, Formatter, TrajectoryColumns};
use footpath::recording::csv_import::{CsvSample, ImportReport};
use footpath::recording::timing::RegularClock;
use footpath::recording::ColumnMap;
use footpath::systems::imu_stream::{
    finish_report, push_readings, read_batches, tracker_for, Drained, Reading, Walk,
};
use footpath::Error;
use std::path::{Path, PathBuf};

/// Output text is written in blocks of about this many bytes.
const WRITE_BLOCK: usize = 1 << 20;

/// Track `args.input` with `--mode imu`, streaming, and print the summary.
pub fn run(args: &TrackArgs, settings: &TrackerSettings) -> Result<(), Error> {
    let columns = load_columns(&args.input.columns, args.input.sample_rate_hz)?;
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
    print_import_notes(&tracked.notes, &tracked.warnings);
    if args.json {
        super::track::print_summary_json(&tracked.summary, file, &tracked.notes, &tracked.warnings);
        return Ok(());
    }
    // With the trajectory written to standard output (`--out /dev/stdout`), the summary goes to standard error.
    if args.out.as_deref().is_some_and(is_stream) {
        print_summary(&tracked.summary, settings, file, &mut std::io::stderr());
    } else {
        print_summary(&tracked.summary, settings, file, &mut std::io::stdout());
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

/// What tracking one file gave: its summary, and the import's warnings (repeated rows, blank lines, gaps, a
/// regular clock).
pub struct Tracked {
    pub summary: Summary,
    pub warnings: Vec<String>,
    /// What the import inferred where the header did not say (units, the foot tracked).
    pub notes: Vec<String>,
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
    let mut tracker = tracker_for(&clock, settings, outputs.diagnostics.is_some())?;
    let calibrator = Calibrator::new(calibration, rows.imu_count(), rows.raw_counts())?;
    let mut writer = Writer::start(outputs, threads)?;
    let mut walk = Walk::default();
    let mut failed = None;
    let mut filter = |batch: Vec<Reading>| -> bool {
        let pushed = push_readings(&mut tracker, &batch)
            .and_then(|()| writer.drain(&mut walk, &mut tracker));
        match pushed {
            Ok(()) => true,
            Err(e) => {
                failed = Some(e);
                false
            }
        }
    };
    // The trajectory CSV's formatting takes a core of its own (a third of the run's time); the reading then
    // shares this thread with the filter, which is faster on two cores than three busy threads. Without a CSV
    // to format (no `--out`, or Arrow), the reading has the second core.
    let read = if threads && outputs.out.as_deref().is_none_or(is_arrow) {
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
    writer.drain(&mut walk, &mut tracker)?;
    writer.finish()?;
    let diagnostics = tracker.diagnostics();
    finish_report(&file.display().to_string(), &mut report, &clock);
    report.warnings.extend(walk.warnings(&diagnostics));
    let summary = Summary {
        samples: walk.samples,
        duration_s: walk.duration_s(),
        median_dt_s: dt,
        step_count: walk.step_count(),
        path_m: walk.path_m,
        first_m: walk.first_m,
        last_m: walk.last_m,
        diagnostics,
    };
    Ok(Tracked {
        summary,
        warnings: report.warnings,
        notes: report.notes,
    })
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

impl Writer {
    /// Take what the tracker has finalised into `walk` and hand it to the writer.
    fn drain(&mut self, walk: &mut Walk, tracker: &mut Tracker) -> Result<(), Error> {
        let Drained {
            samples,
            updates,
            steps,
        } = walk.drain(tracker)?;
        self.send(Batch::Samples(samples))?;
        self.send(Batch::Updates(updates))?;
        self.send(Batch::Steps(steps))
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
    /// The trajectory as Arrow IPC instead (`--out FILE.arrow`).
    arrow: Option<ArrowTrajectory>,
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
                if let Some(a) = self.arrow.as_mut() {
                    a.push(&samples)?;
                }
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
                if let Some(a) = self.arrow.take() {
                    a.commit()?;
                }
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
        let arrow = outputs.out.as_deref().filter(|p| is_arrow(p));
        let mut sink = Sink {
            out: Output::create(
                if arrow.is_some() { &None } else { &outputs.out },
                &outputs.columns.header(),
            )?,
            arrow: arrow
                .map(|p| ArrowTrajectory::create(p, &outputs.columns))
                .transpose()?,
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

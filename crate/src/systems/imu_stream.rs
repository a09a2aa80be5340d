//! The IMU system (§2.2–2.4) over a CSV read once, row by row: memory stays flat on a recording of any length.
//! The rows come calibrated in batches to the tracker, and what it has finalised is handed on as it comes. The
//! figures are the whole-file run's, to the bit, given the clock of [`crate::recording::clock_scan`]'s first
//! pass. The CLI's `track` runs the reading, filtering and writing on threads of their own; the page's worker
//! calls [`track_rows`] on one.
use crate::calibration::{CalibrationFile, Calibrator};
use crate::error::{Error, Result};
use crate::estimator::{
    misclosure, Diagnostics, Misclosure, Step, TrackSample, Tracker, TrackerSettings, UpdateRecord,
};
use crate::recording::clock_scan::{Clock, SampleTimes};
use crate::recording::csv_import::{summary_warnings, CsvRows, CsvSample, ImportReport};
use crate::recording::timing::RegularClock;

/// Samples pushed between drains of the tracker.
pub const DRAIN_EVERY: usize = 4096;

/// One calibrated sample on its way to the tracker.
pub struct Reading {
    /// Time, s (on the regular clock when there is one).
    pub time_s: f64,
    /// Specific force, m/s², body frame, calibrated and averaged over the IMUs.
    pub accel_in_body_mps2: [f64; 3],
    /// Angular rate, rad/s, body frame, calibrated and averaged over the IMUs.
    pub gyro_in_body_radps: [f64; 3],
    /// Toe and heel ranges to the floor, m, when the file has them.
    pub toe_heel_m: Option<[f64; 2]>,
}

/// Read every sample of `rows`, after the ones already read in `prefix`, calibrated, in batches of
/// `DRAIN_EVERY` to `take` (which says whether to go on); the times on the regular clock when there is one.
/// Returns the import report with the gaps.
pub fn read_batches<R: std::io::Read>(
    mut rows: CsvRows<R>,
    prefix: Vec<CsvSample>,
    calibrator: &Calibrator,
    regular: Option<RegularClock>,
    dt_s: f64,
    take: &mut dyn FnMut(Vec<Reading>) -> bool,
) -> Result<ImportReport> {
    let mut sample = CsvSample::default();
    let mut times = SampleTimes::new(regular, dt_s);
    let mut batch = Vec::with_capacity(DRAIN_EVERY);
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
        let time_s = times.next(&sample);
        let (accel, gyro) = calibrator.apply(&sample.imus);
        batch.push(Reading {
            time_s,
            accel_in_body_mps2: accel,
            gyro_in_body_radps: gyro,
            toe_heel_m: sample.toe_heel_m,
        });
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
    report.gaps = times.gaps;
    Ok(report)
}

/// Push a batch of readings into `tracker`, in order.
pub fn push_readings(tracker: &mut Tracker, batch: &[Reading]) -> Result<()> {
    batch.iter().try_for_each(|r| {
        tracker.push(
            r.time_s,
            r.accel_in_body_mps2,
            r.gyro_in_body_radps,
            r.toe_heel_m,
        )
    })
}

/// What the tracker finalised since the last drain.
pub struct Drained {
    /// Samples, in order.
    pub samples: Vec<TrackSample>,
    /// Updates, in order (empty unless the tracker keeps its update log).
    pub updates: Vec<UpdateRecord>,
    /// Steps, in order.
    pub steps: Vec<Step>,
}

/// What the summary needs of what the tracker gave so far (the rest goes on to the outputs).
#[derive(Debug, Clone, Default)]
pub struct Walk {
    /// Samples so far.
    pub samples: usize,
    /// Steps so far (the first footfall included), and their lengths' sum, m (in order, as
    /// `Trajectory::path_length_m` sums them).
    pub steps: usize,
    /// Distance along the steps, m.
    pub path_m: f64,
    /// The first position, m, nav frame.
    pub first_m: Option<[f64; 3]>,
    /// The last position so far, m, nav frame.
    pub last_m: [f64; 3],
    /// The first and last sample's time, s.
    pub first_time_s: f64,
    /// The last sample's time so far, s.
    pub last_time_s: f64,
}

impl Walk {
    /// Take what `tracker` has finalised, checked (a non-finite position is [`Error::Diverged`]).
    pub fn drain(&mut self, tracker: &mut Tracker) -> Result<Drained> {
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
        self.samples += samples.len();
        let updates = tracker.drain_updates();
        let steps = tracker.drain_steps();
        for s in &steps {
            self.path_m += s.length_m;
        }
        self.steps += steps.len();
        Ok(Drained {
            samples,
            updates,
            steps,
        })
    }

    /// Steps walked (footfalls after the first).
    pub fn step_count(&self) -> usize {
        self.steps.saturating_sub(1)
    }

    /// The recording's duration, s.
    pub fn duration_s(&self) -> f64 {
        self.last_time_s - self.first_time_s
    }

    /// How far the walk is from its start: the loop misclosure of its first and last positions.
    pub fn misclosure(&self) -> Misclosure {
        misclosure(self.first_m.unwrap_or_default(), self.last_m, self.path_m)
    }

    /// The result's warnings: a path no person walks, samples lost in gaps.
    pub fn warnings(&self, diagnostics: &Diagnostics) -> Vec<String> {
        crate::estimator::trajectory::implausible_result(
            self.path_m,
            self.step_count(),
            self.duration_s(),
            self.misclosure().full_m,
        )
        .into_iter()
        .chain(diagnostics.warnings())
        .collect()
    }
}

/// The tracker for a file whose first pass gave `clock`, keeping every update's record when `log_updates`.
pub fn tracker_for(
    clock: &Clock,
    settings: &TrackerSettings,
    log_updates: bool,
) -> Result<Tracker> {
    let dt_s = clock.median_dt_s;
    if dt_s.is_nan() || dt_s <= 0.0 {
        return Err(Error::Setting {
            name: "samples.time_s".into(),
            message: "times do not increase".into(),
        });
    }
    let tracker = Tracker::new(settings, 1.0 / dt_s)?;
    Ok(if log_updates {
        tracker.with_update_log()
    } else {
        tracker
    })
}

/// The import report's warnings once the file was read: the clock's (a bunched time column, a rate no IMU
/// has, its note).
pub fn finish_report(file: &str, report: &mut ImportReport, clock: &Clock) {
    report.regular_clock = clock.regular;
    summary_warnings(file, report, clock.median_dt_s);
    report.warnings.extend(clock.note.clone());
}

/// A file tracked in one pass.
pub struct Streamed {
    /// The summary's figures.
    pub walk: Walk,
    /// The tracker's diagnostics at the end.
    pub diagnostics: Diagnostics,
    /// The import report, its warnings finished ([`finish_report`]); the result's are [`Walk::warnings`].
    pub report: ImportReport,
}

/// Track `rows` of `file` (after the first pass gave its `clock`) on this thread, handing each batch of readings
/// and what the tracker finalised after it to `take` as they come (the last call has no readings);
/// `log_updates` keeps every update's record.
pub fn track_rows<R: std::io::Read>(
    file: &str,
    rows: CsvRows<R>,
    clock: &Clock,
    calibration: Option<&CalibrationFile>,
    settings: &TrackerSettings,
    log_updates: bool,
    take: &mut dyn FnMut(&[Reading], Drained) -> Result<()>,
) -> Result<Streamed> {
    let mut tracker = tracker_for(clock, settings, log_updates)?;
    let calibrator = Calibrator::new(calibration, rows.imu_count(), rows.raw_counts())?;
    let mut walk = Walk::default();
    let mut failed = None;
    let mut filter = |batch: Vec<Reading>| -> bool {
        let pushed = push_readings(&mut tracker, &batch)
            .and_then(|()| walk.drain(&mut tracker))
            .and_then(|d| take(&batch, d));
        match pushed {
            Ok(()) => true,
            Err(e) => {
                failed = Some(e);
                false
            }
        }
    };
    let read = read_batches(
        rows,
        Vec::new(),
        &calibrator,
        clock.regular,
        clock.median_dt_s,
        &mut filter,
    );
    if let Some(e) = failed {
        return Err(e);
    }
    let mut report = read?;
    tracker.finish();
    take(&[], walk.drain(&mut tracker)?)?;
    let diagnostics = tracker.diagnostics();
    finish_report(file, &mut report, clock);
    Ok(Streamed {
        walk,
        diagnostics,
        report,
    })
}

//! Generic CSV import: columns recognised from `Name (unit)` headers, or set by an explicit [`ColumnMap`]
//! ([`super::column_map`]).
//!
//! Also reads the Footpath format, which is this CSV with canonical headers and `# key: value` metadata.
//! Every problem is either handled and reported in [`ImportReport`] (duplicate rows, blank lines, a truncated
//! last line, gaps) or returned as an error naming the file, line and column (bad numbers, NaN, time going
//! backwards, missing columns). Nothing here panics on input.
use super::column_map::ColumnMap;
use super::csv_rows::{header_names, reader};
pub use super::csv_rows::{CsvRows, CsvSample, Gap, ImportReport, Source};
use super::{median_dt_s, ImuStream, Proximity, Recording};
use crate::error::{Error, Result};
use std::collections::BTreeMap;

/// Read the header rows of a CSV and return the column names (for a column-map dialog).
pub fn read_header(file: &str, bytes: &[u8], header_rows: Option<usize>) -> Result<Vec<String>> {
    // Line-limited: a file without line breaks is not read whole for its header.
    let mut reader = reader(super::line_limit::LineLimit::new(bytes));
    let mut records = reader.byte_records();
    header_names(file, &mut records, header_rows).map(|(names, ..)| names)
}

/// The column map a file is read with when none is given: recognised from its header, with the units the
/// header lacks inferred from its first rows (the page's column dialog starts from it).
pub fn detect_column_map(file: &str, bytes: &[u8]) -> Result<ColumnMap> {
    let rows = CsvRows::open(file, Box::new(bytes) as Source, None)?;
    Ok(rows
        .into_report()
        .column_map
        .expect("an opened file has its column map"))
}

/// Parse `# key: value` lines at the top of the file (the head of a file is enough: it stops at the first line
/// that is neither a comment nor blank).
pub fn read_metadata(bytes: &[u8]) -> BTreeMap<String, String> {
    let mut metadata = BTreeMap::new();
    for line in bytes.split(|&b| b == b'\n') {
        let text = String::from_utf8_lossy(line);
        let text = text.trim();
        let Some(rest) = text.strip_prefix('#') else {
            if text.is_empty() {
                continue;
            }
            break;
        };
        if let Some((k, v)) = rest.split_once(':') {
            metadata.insert(k.trim().to_string(), v.trim().to_string());
        }
    }
    metadata
}

/// Import a CSV file. `map = None` detects the columns from `Name (unit)` headers.
pub fn import_csv(
    file: &str,
    bytes: &[u8],
    map: Option<&ColumnMap>,
) -> Result<(Recording, ImportReport)> {
    let metadata = read_metadata(bytes);
    super::footpath_format::check_version(file, &metadata)?;
    let mut rows = CsvRows::open(file, Box::new(bytes) as Source, map)?;
    let mut rec = Recording {
        metadata,
        ..Default::default()
    };
    rec.imus = vec![ImuStream::default(); rows.imu_count()];
    rows.raw_counts().write_metadata(&mut rec.metadata);
    let mut proximity = rows.has_proximity().then(Proximity::default);
    let mut lines = Vec::new();
    let mut sample = CsvSample::default();
    while rows.next_sample(&mut sample)? {
        if let Some(p) = proximity.as_mut() {
            let [toe, heel] = sample.toe_heel_m.unwrap_or_default();
            p.toe_m.push(toe);
            p.heel_m.push(heel);
        }
        for (stream, (a, g)) in rec.imus.iter_mut().zip(&sample.imus) {
            stream.accel_in_body_mps2.push(*a);
            stream.gyro_in_body_radps.push(*g);
        }
        rec.time_s.push(sample.time_s);
        lines.push(sample.line);
    }
    rec.ultrasound = rows.take_ultrasound();
    rec.proximity = proximity;
    let mut report = rows.into_report();
    finish_report(file, &mut rec, &lines, &mut report)?;
    Ok((rec, report))
}

/// After the last row: at least two samples, the sample clock, the gaps, and the warnings that sum up what was
/// dropped or changed.
fn finish_report(
    file: &str,
    rec: &mut Recording,
    lines: &[u64],
    report: &mut ImportReport,
) -> Result<()> {
    report.samples = rec.time_s.len();
    if rec.time_s.len() < 2 {
        return Err(Error::File {
            file: file.into(),
            message: format!("needs at least 2 IMU samples, found {}", rec.time_s.len()),
        });
    }
    if let Some(clock) = super::timing::regular_clock(&rec.time_s) {
        for (k, t) in rec.time_s.iter_mut().enumerate() {
            *t = clock.time_s(k);
        }
        report.regular_clock = Some(clock);
    }
    let dt = median_dt_s(&rec.time_s);
    report.gaps = gaps(&rec.time_s, lines, dt);
    summary_warnings(file, report, dt);
    Ok(())
}

/// A duration for a message: `12.5 ms` under a second, `3.20 s` above.
fn seconds(s: f64) -> String {
    if s < 1.0 {
        format!("{:.1} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

/// The gaps of `time_s` (sample `k` read from line `lines[k]`) at the median interval `median_dt_s`.
pub fn gaps(time_s: &[f64], lines: &[u64], median_dt_s: f64) -> Vec<Gap> {
    time_s
        .windows(2)
        .enumerate()
        .filter(|(_, w)| is_gap(w[1] - w[0], median_dt_s))
        .map(|(k, w)| Gap {
            line: lines[k + 1],
            from_s: w[0],
            to_s: w[1],
        })
        .collect()
}

/// An interval longer than three median intervals is a gap.
pub fn is_gap(interval_s: f64, median_dt_s: f64) -> bool {
    interval_s > 3.0 * median_dt_s
}

/// Add the warnings that sum up what the import changed or dropped, once the regular clock and the gaps are in
/// `report`.
pub fn summary_warnings(file: &str, report: &mut ImportReport, median_dt_s: f64) {
    if let Some(clock) = &report.regular_clock {
        report.warnings.push(format!(
            "{file}: the time column is stamped in bunches (median interval {:.2} ms, mean {:.3} ms): the samples are \
             taken as regular at {:.2} Hz, each stamp moved by at most {:.2} ms",
            clock.median_interval_s * 1e3,
            clock.period_s * 1e3,
            1.0 / clock.period_s,
            clock.max_deviation_s * 1e3
        ));
    }
    // No IMU samples slower than 2 Hz or faster than 10 kHz: a wrong time unit.
    let rate_hz = 1.0 / median_dt_s;
    if median_dt_s > 0.0 && !(2.0..=10_000.0).contains(&rate_hz) {
        let column = report
            .time_column
            .as_ref()
            .map_or("the sample rate".to_string(), |c| format!("`{c}`"));
        report.warnings.push(format!(
            "{file}: the samples are {median_dt_s:.3e} s apart ({rate_hz:.4} Hz), beyond any IMU's rate: is the unit \
             of {column} right?"
        ));
    }
    if report.duplicate_rows_dropped > 0 {
        report.warnings.push(format!(
            "{file}: {} rows repeated the previous timestamp and were dropped",
            report.duplicate_rows_dropped
        ));
    }
    if report.blank_lines > 0 {
        report.warnings.push(format!(
            "{file}: {} blank lines skipped",
            report.blank_lines
        ));
    }
    if let Some(longest) = report
        .gaps
        .iter()
        .max_by(|a, b| (a.to_s - a.from_s).total_cmp(&(b.to_s - b.from_s)))
    {
        let total_s: f64 = report.gaps.iter().map(|g| g.to_s - g.from_s).sum();
        let n = report.gaps.len();
        report.warnings.push(format!(
            "{file}:{}: {n} {} of more than three sample intervals (median interval {:.2} ms), {} in all; the \
             longest {} from {} s to {} s. The tracker bridges a gap of up to ekf.max_dt_s by interpolating \
             the lost samples; across a longer one it takes a single capped step, and past ekf.gap_restart_s it \
             restarts the velocity at rest: the motion during such gaps is lost",
            longest.line,
            if n == 1 { "gap" } else { "gaps" },
            median_dt_s * 1e3,
            seconds(total_s),
            seconds(longest.to_s - longest.from_s),
            longest.from_s,
            longest.to_s
        ));
    }
}

//! Recordings whose accelerometer and gyroscope were saved to separate files, as phone sensor apps save them:
//! Sensor Logger (`TotalAcceleration.csv` and `Gyroscope.csv`, columns `time, seconds_elapsed, z, y, x`) and
//! phyphox (`Accelerometer.csv` with `"Time (s)","Acceleration x (m/s^2)",…` and `Gyroscope.csv`). The two are
//! merged onto the accelerometer's clock, the gyroscope interpolated linearly at each accelerometer time within
//! the span both cover. Units come from the header where it gives them, from the data otherwise
//! ([`super::unit_inference`]); notes say what was read and merged.
use super::csv_import::{gaps, summary_warnings, ImportReport};
use super::unit_inference::{accel_unit, gyro_unit, norm3};
use super::units::{parse_unit, split_unit, Quantity};
use super::{median_dt_s, ImuStream, Recording};
use crate::error::{Error, Location, Result};

/// One sensor's samples as read: time, s, and x, y, z in SI units (m/s² or rad/s).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SensorSeries {
    /// Sample times, s, strictly increasing.
    pub time_s: Vec<f64>,
    /// Per sample: x, y, z, SI.
    pub xyz: Vec<[f64; 3]>,
    /// Per sample: its line in the file.
    pub line: Vec<u64>,
}

/// A file error.
fn file_error(file: &str, message: impl Into<String>) -> Error {
    Error::File {
        file: file.to_string(),
        message: message.into(),
    }
}

/// The column of `names` that holds axis `axis` (`x`, `y`, `z`): `x` alone, or a name whose last word is the
/// axis (`Acceleration x`, `Gyroscope x`).
fn axis_column(names: &[String], axis: &str) -> Option<usize> {
    names.iter().position(|h| {
        let name = split_unit(h).0.to_ascii_lowercase();
        name == axis || name.rsplit(' ').next() == Some(axis) && !name.starts_with("absolute")
    })
}

/// The time column (its factor to s) and the x, y, z columns of one sensor's header; what the header says that
/// the tracker cannot use is an error naming it.
fn columns(file: &str, names: &[String], quantity: Quantity) -> Result<(usize, f64, Vec<usize>)> {
    let lower: Vec<String> = names
        .iter()
        .map(|n| split_unit(n).0.to_ascii_lowercase())
        .collect();
    if lower.iter().any(|n| n.starts_with("linear acceleration")) {
        return Err(file_error(
            file,
            "linear acceleration has gravity taken out, and the tracker needs it in: export phyphox's \
             \"Acceleration with g\" (or the raw accelerometer)",
        ));
    }
    // Sensor Logger's Accelerometer.csv is the acceleration with gravity taken out (TotalAcceleration.csv has
    // it in); its columns are the same, so the file name tells them apart.
    let base = file
        .rsplit(['/', '\\'])
        .next()
        .unwrap_or(file)
        .to_ascii_lowercase();
    if quantity == Quantity::Acceleration
        && lower.iter().any(|n| n == "seconds_elapsed")
        && base.starts_with("accelerometer")
    {
        return Err(file_error(
            file,
            "Sensor Logger's Accelerometer.csv has gravity taken out, and the tracker needs it in: use \
             TotalAcceleration.csv (on iOS, turn on Standardise Units & Frames first)",
        ));
    }
    let (time, time_to_s) = match lower.iter().position(|n| n == "seconds_elapsed") {
        Some(i) => (i, 1.0),
        None => match lower.iter().position(|n| n == "time" || n == "t") {
            Some(i) => {
                let unit = split_unit(&names[i]).1;
                // Sensor Logger's `time` is nanoseconds since the epoch.
                let to_s = match unit {
                    Some(u) => parse_unit(Quantity::Time, u)
                        .map(|u| u.to_si)
                        .ok_or_else(|| {
                            file_error(file, format!("`{}`: unknown time unit `{u}`", names[i]))
                        })?,
                    None => 1e-9,
                };
                (i, to_s)
            }
            None => {
                return Err(file_error(
                    file,
                    format!(
                    "no time column (`seconds_elapsed`, `time` or `Time (s)`); the columns are: {}",
                    names.join(", ")
                ),
                ))
            }
        },
    };
    let axes: Vec<usize> = ["x", "y", "z"]
        .iter()
        .map(|a| {
            axis_column(names, a).ok_or_else(|| {
                file_error(
                    file,
                    format!("no `{a}` column; the columns are: {}", names.join(", ")),
                )
            })
        })
        .collect::<Result<_>>()?;
    Ok((time, time_to_s, axes))
}

/// Read one sensor's file: a time column (`seconds_elapsed` or `Time (s)` preferred to Sensor Logger's
/// nanosecond `time`) and its three axes. `quantity` says which sensor it is.
pub fn read_series(file: &str, bytes: &[u8], quantity: Quantity) -> Result<(SensorSeries, String)> {
    if let Some(kind) = super::sniff::not_text(&bytes[..bytes.len().min(super::sniff::HEAD_BYTES)])
    {
        return Err(file_error(file, format!("this is {kind}")));
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(bytes);
    let names: Vec<String> = reader
        .headers()
        .map_err(|e| file_error(file, e.to_string()))?
        .iter()
        .map(|h| h.trim().to_string())
        .collect();
    let (time, time_to_s, axes) = columns(file, &names, quantity)?;
    let mut series = SensorSeries::default();
    let mut record = csv::StringRecord::new();
    let (mut repeated, mut backwards) = (0usize, 0usize);
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(file_error(file, e.to_string())),
        }
        let line = record.position().map_or(0, |p| p.line());
        let number = |i: usize| -> Result<f64> {
            let text = record.get(i).unwrap_or("").trim();
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| Error::Parse {
                    at: Location {
                        file: file.to_string(),
                        line,
                        column: Some(i + 1),
                    },
                    message: format!("`{}`: expected a number, found `{text}`", names[i]),
                })
        };
        let t = number(time)? * time_to_s;
        let v = [number(axes[0])?, number(axes[1])?, number(axes[2])?];
        match series.time_s.last() {
            Some(&last) if t == last => repeated += 1,
            Some(&last) if t < last => backwards += 1,
            _ => {
                series.time_s.push(t);
                series.xyz.push(v);
                series.line.push(line);
            }
        }
    }
    if series.time_s.len() < 2 {
        return Err(file_error(
            file,
            format!("needs at least 2 samples, found {}", series.time_s.len()),
        ));
    }
    let mut note = to_si(file, &names[axes[0]], quantity, &mut series)?;
    if repeated + backwards > 0 {
        note.push_str(&format!(
            "; {repeated} rows repeating the previous time and {backwards} going back in time dropped"
        ));
    }
    Ok((series, format!("{file}: {note}")))
}

fn sensor_name(q: Quantity) -> &'static str {
    if q == Quantity::Acceleration {
        "accelerometer"
    } else {
        "gyroscope"
    }
}

/// Convert `series` to SI in the header's unit for `column`, or the unit read off the data; the note says which.
fn to_si(
    file: &str,
    column: &str,
    quantity: Quantity,
    series: &mut SensorSeries,
) -> Result<String> {
    // Units: the header's, else read off the data.
    let header_unit = split_unit(column).1.map(str::to_string);
    let norms: Vec<f64> = series.xyz.iter().map(norm3).collect();
    let (unit, note) = match (header_unit, quantity) {
        (Some(u), _) => (
            u.clone(),
            format!("{} in {u} (header)", sensor_name(quantity)),
        ),
        (None, Quantity::Acceleration) => {
            let (u, n) = accel_unit(file, column, &norms)?;
            (u, format!("accelerometer {n}"))
        }
        (None, _) => {
            let (u, n) = gyro_unit(&norms);
            (u, format!("gyroscope {n}"))
        }
    };
    let to_si = parse_unit(quantity, &unit)
        .ok_or_else(|| file_error(file, format!("`{}`: unknown unit `{unit}`", column)))?
        .to_si;
    for v in &mut series.xyz {
        *v = v.map(|c| c * to_si);
    }
    Ok(note)
}

/// The gyroscope at time `t`, s, linearly between its samples; `k` is a cursor that only moves forward.
fn gyro_at(gyro: &SensorSeries, t: f64, k: &mut usize) -> [f64; 3] {
    while *k + 2 < gyro.time_s.len() && gyro.time_s[*k + 1] < t {
        *k += 1;
    }
    let (t0, t1) = (gyro.time_s[*k], gyro.time_s[*k + 1]);
    let w = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let (a, b) = (gyro.xyz[*k], gyro.xyz[*k + 1]);
    [0, 1, 2].map(|i| a[i] + w * (b[i] - a[i]))
}

/// One recording from an accelerometer file and a gyroscope file: the accelerometer's samples within the span
/// the gyroscope covers, each with the gyroscope interpolated at its time.
pub fn import_separate(
    accel_file: &str,
    accel_bytes: &[u8],
    gyro_file: &str,
    gyro_bytes: &[u8],
) -> Result<(Recording, ImportReport)> {
    let (accel, accel_note) = read_series(accel_file, accel_bytes, Quantity::Acceleration)?;
    let (gyro, gyro_note) = read_series(gyro_file, gyro_bytes, Quantity::AngularRate)?;
    let (g0, g1) = (gyro.time_s[0], *gyro.time_s.last().expect("2 samples"));
    let mut rec = Recording::default();
    let mut stream = ImuStream::default();
    let mut lines = Vec::new();
    let mut k = 0;
    for ((t, a), line) in accel.time_s.iter().zip(&accel.xyz).zip(&accel.line) {
        if *t < g0 || *t > g1 {
            continue;
        }
        rec.time_s.push(*t);
        lines.push(*line);
        stream.accel_in_body_mps2.push(*a);
        stream.gyro_in_body_radps.push(gyro_at(&gyro, *t, &mut k));
    }
    if rec.time_s.len() < 2 {
        return Err(file_error(
            gyro_file,
            format!(
                "its samples ({g0:.3}–{g1:.3} s) do not overlap the accelerometer's ({:.3}–{:.3} s): are the \
                 two files from one recording?",
                accel.time_s[0],
                accel.time_s.last().expect("2 samples")
            ),
        ));
    }
    rec.imus = vec![stream];
    let file = accel_file.to_string();
    let dt = median_dt_s(&rec.time_s);
    let mut report = ImportReport {
        file: file.clone(),
        samples: rec.time_s.len(),
        rows: accel.time_s.len(),
        notes: vec![
            accel_note,
            gyro_note,
            format!(
                "the gyroscope ({:.1} Hz) interpolated onto the accelerometer's clock ({:.1} Hz); {} of {} \
                 accelerometer samples lie within the span both cover",
                1.0 / median_dt_s(&gyro.time_s),
                1.0 / dt,
                rec.time_s.len(),
                accel.time_s.len()
            ),
        ],
        ..Default::default()
    };
    report.gaps = gaps(&rec.time_s, &lines, dt);
    summary_warnings(&file, &mut report, dt);
    Ok((rec, report))
}

//! Units a header does not give, read off the first rows of data, and the column map completed with them.
//!
//! - Accelerometer: the median |a| is about 1 g on any walk (stance reads gravity, swing averages to it), so
//!   it reads near 1 in g, 9.81 in m/s² and 1000 in mg.
//! - Gyroscope: a foot's swing turns at 5–15 rad/s, 300–900 °/s. A 99th percentile |ω| above 40 cannot be
//!   rad/s (no common gyroscope measures past ±2000 °/s = 35 rad/s); one of 2–40 is a swing in rad/s, a sensor
//!   that barely turns in deg/s. Below 2 the sensor hardly moved: the still reading decides, and the note says
//!   the guess is weak.
//! - Time: the median step between rows gives an IMU rate of 10 Hz–5 kHz in exactly one of s, ms, µs, ns.
//!
//! Each guess is a note in the import report that gives its evidence, so a wrong one is seen and changed.
use super::column_map::{ColumnMap, ColumnRef, ImuColumns, TimeSource};
use super::header_detect::{DetectedColumns, DetectedImu, DetectedTime};
use super::units::STANDARD_GRAVITY_MPS2;
use crate::error::{Error, Result};

/// Data rows read ahead to infer units (about 80 s at 200 Hz).
pub(super) const LOOKAHEAD_ROWS: usize = 16_384;
/// Above this 99th-percentile |ω| the gyroscope cannot be in rad/s.
const GYRO_DEG_ABOVE: f64 = 40.0;
/// Below this 99th-percentile |ω| the sensor barely turned in either unit.
const GYRO_STILL_BELOW: f64 = 2.0;
/// IMU rates a time unit must give, Hz.
const RATE_RANGE_HZ: (f64, f64) = (10.0, 5000.0);

/// True when the header leaves something for the data to tell: a unit, or a column map that only fills part.
pub(super) fn needs_data(d: &DetectedColumns, partial: Option<&ColumnMap>) -> bool {
    let time_open = partial.and_then(|m| m.time.as_ref()).is_none()
        && matches!(d.time, DetectedTime::Column { unit: None, .. });
    let imus_open = partial.is_none_or(|m| m.imus.is_empty())
        && d.imus
            .iter()
            .any(|i| i.accel_unit.is_none() || i.gyro_unit.is_none());
    time_open || imus_open
}

/// The column map for a file: the partial map's parts where it gives them, the header's otherwise, and the
/// units neither gives inferred from `rows` (each row's fields as numbers, NaN where not one). Notes say what was
/// inferred and chosen.
pub(super) fn complete(
    file: &str,
    names: &[String],
    detected: DetectedColumns,
    partial: Option<&ColumnMap>,
    rows: &[Vec<f64>],
) -> Result<(ColumnMap, Vec<String>)> {
    let mut notes = detected.notes;
    let name = |i: usize| ColumnRef::Name(names[i].clone());
    let time = match (partial.and_then(|m| m.time.clone()), detected.time) {
        (Some(t), _) => t,
        (
            None,
            DetectedTime::Column {
                index,
                unit: Some(unit),
            },
        ) => TimeSource::Column {
            column: name(index),
            unit,
        },
        (None, DetectedTime::Column { index, unit: None }) => {
            let (unit, note) = time_unit(file, &names[index], &column(rows, index))?;
            notes.push(note);
            TimeSource::Column {
                column: name(index),
                unit,
            }
        }
        (None, DetectedTime::Missing { counter }) => {
            let counted = counter.map_or(String::new(), |c| format!(" (`{c}` counts samples)"));
            return Err(Error::File {
                file: file.to_string(),
                message: format!(
                    "no time column{counted}: give the sample rate (--sample-rate-hz, or \
                     `{{\"time\": {{\"sample_rate_hz\": …}}}}` as the column map; the other columns are still \
                     recognised), or a header `Time (s)`, `Time (ms)` or `Time (us)`"
                ),
            });
        }
    };
    let imus = match partial.filter(|m| !m.imus.is_empty()) {
        Some(m) => m.imus.clone(),
        None => {
            if detected.imus.is_empty() {
                return Err(Error::File {
                    file: file.to_string(),
                    message: "no accelerometer and gyroscope columns recognised (headers like \
                              `Accelerometer X (g)`, `Gyroscope X (deg/s)`, `acc_x`, `gyr_x`): pass a column map"
                        .into(),
                });
            }
            let mut imus = Vec::new();
            for imu in &detected.imus {
                imus.push(imu_units(file, names, imu, rows, &mut notes)?);
            }
            imus
        }
    };
    // The partial map's toe, heel and ultrasound where it gives them, the header's otherwise.
    let map = ColumnMap {
        time: Some(time),
        imus,
        toe: partial.and_then(|m| m.toe.clone()).or(detected.toe),
        heel: partial.and_then(|m| m.heel.clone()).or(detected.heel),
        ultrasound: partial
            .and_then(|m| m.ultrasound.clone())
            .or(detected.ultrasound),
        header_rows: partial.and_then(|m| m.header_rows),
    };
    Ok((map, notes))
}

/// One IMU's column map entry, its missing units inferred.
fn imu_units(
    file: &str,
    names: &[String],
    imu: &DetectedImu,
    rows: &[Vec<f64>],
    notes: &mut Vec<String>,
) -> Result<ImuColumns> {
    let label = |c: [usize; 3]| format!(" `{}`…", names[c[0]]);
    let accel_unit = match &imu.accel_unit {
        Some(u) => u.clone(),
        None => {
            let (u, note) = accel_unit(file, &names[imu.accel[0]], &norms(rows, imu.accel))?;
            notes.push(format!("accelerometer{} {note}", label(imu.accel)));
            u
        }
    };
    let gyro_unit = match &imu.gyro_unit {
        Some(u) => u.clone(),
        None => {
            let (u, note) = gyro_unit(&norms(rows, imu.gyro));
            notes.push(format!("gyroscope{} {note}", label(imu.gyro)));
            u
        }
    };
    let refs = |c: [usize; 3]| c.map(|i| ColumnRef::Name(names[i].clone()));
    Ok(ImuColumns {
        accel: refs(imu.accel),
        accel_unit,
        gyro: refs(imu.gyro),
        gyro_unit,
    })
}

/// Column `i` of every row where it is a number.
fn column(rows: &[Vec<f64>], i: usize) -> Vec<f64> {
    rows.iter()
        .filter_map(|r| r.get(i).copied().filter(|v| v.is_finite()))
        .collect()
}

/// |v|.
pub(super) fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// |v| of three columns, on the rows where all three are numbers.
fn norms(rows: &[Vec<f64>], c: [usize; 3]) -> Vec<f64> {
    rows.iter()
        .filter_map(|r| {
            let v = c.map(|i| r.get(i).copied().unwrap_or(f64::NAN));
            v.iter().all(|x| x.is_finite()).then(|| norm3(&v))
        })
        .collect()
}

/// `x` rounded to `digits` significant digits, for notes (0.004999935 -> 0.005).
fn significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

/// The `q` quantile of `v` (sorted copy), NaN when empty.
fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q).round() as usize]
}

/// The accelerometer's unit from its |a| values: the one that puts the median nearest 1 g, within a factor 1.6.
pub(super) fn accel_unit(file: &str, column: &str, norms: &[f64]) -> Result<(String, String)> {
    let median = quantile(norms, 0.5);
    let g = STANDARD_GRAVITY_MPS2;
    let candidates = [("g", g), ("m/s^2", 1.0), ("mg", g * 1e-3)];
    let (unit, to_si) = candidates
        .into_iter()
        .min_by(|a, b| {
            let off = |s: f64| (median * s / g).ln().abs();
            off(a.1).total_cmp(&off(b.1))
        })
        .expect("candidates");
    let ratio = median * to_si / g;
    if !(median.is_finite() && (1.0 / 1.6..=1.6).contains(&ratio)) {
        return Err(Error::File {
            file: file.to_string(),
            message: format!(
                "cannot tell the accelerometer's unit: `{column}` has no unit in its header, and |a| has a \
                 median of {median:.4} over the first {} rows, where 1 g reads 1 in g, 9.81 in m/s² and 1000 in mg \
                 (raw counts?): give the unit in a column map (--columns) or the header, e.g. `{column} (g)`, or \
                 `{column} (counts)` for raw counts with a calibration solved from a session in counts \
                 (docs/CALIBRATION.md)",
                norms.len()
            ),
        });
    }
    Ok((
        unit.to_string(),
        format!(
            "read as {unit}: the median |a| is {median:.3}, that is {:.2} g",
            ratio
        ),
    ))
}

/// The gyroscope's unit from its |ω| values (see the module notes).
pub(super) fn gyro_unit(norms: &[f64]) -> (String, String) {
    let peak = quantile(norms, 0.99);
    if peak > GYRO_DEG_ABOVE {
        return (
            "deg/s".into(),
            format!(
                "read as deg/s: |ω| reaches {peak:.0} (99th percentile), past any gyroscope's range \
                 (35 rad/s) if it were rad/s"
            ),
        );
    }
    if peak >= GYRO_STILL_BELOW {
        return (
            "rad/s".into(),
            format!(
                "read as rad/s: |ω| reaches {peak:.1} (99th percentile), a foot's swing; in deg/s the sensor \
                 would barely turn"
            ),
        );
    }
    // Hardly moved: a still gyro reads bias and noise, typically 0.1–3 °/s, or 0.002–0.05 rad/s.
    let still = quantile(norms, 0.5);
    let unit = if still > 0.1 { "deg/s" } else { "rad/s" };
    (
        unit.into(),
        format!(
            "read as {unit}, a weak guess: the sensor barely turns in the rows read (|ω| up to {peak:.3}, median \
             {still:.3}); set the unit if it is wrong"
        ),
    )
}

/// The time column's unit from the median step between rows: the one of s, ms, µs, ns that gives an IMU rate.
pub(super) fn time_unit(file: &str, column: &str, times: &[f64]) -> Result<(String, String)> {
    let steps: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    let step = quantile(&steps, 0.5);
    let found = [("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)]
        .into_iter()
        .find(|(_, to_s)| {
            let rate = 1.0 / (step * to_s);
            (RATE_RANGE_HZ.0..=RATE_RANGE_HZ.1).contains(&rate)
        });
    match found {
        Some((unit, to_s)) => Ok((
            unit.to_string(),
            format!(
                "time `{column}` read as {unit}: rows are {} {unit} apart, {:.1} Hz",
                significant(step, 4),
                1.0 / (step * to_s)
            ),
        )),
        None => Err(Error::File {
            file: file.to_string(),
            message: format!(
                "cannot tell the unit of the time column `{column}`: rows are a median {step} apart, which is no \
                 IMU rate (10 Hz–5 kHz) in s, ms, us or ns; give the unit in the header, e.g. `{column} (s)`, or \
                 the sample rate"
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accelerometer_units_from_gravity() {
        for (scale, unit) in [(1.0, "g"), (9.81, "m/s^2"), (1000.0, "mg")] {
            let norms: Vec<f64> = (0..100)
                .map(|k| scale * (1.0 + 0.3 * ((k as f64) * 0.7).sin()))
                .collect();
            assert_eq!(accel_unit("f", "ax", &norms).unwrap().0, unit);
        }
        let e = accel_unit("f", "ax", &[256.0; 50]).unwrap_err().to_string();
        assert!(e.contains("raw counts?") && e.contains("`ax`"), "{e}");
    }

    #[test]
    fn gyroscope_units_from_the_swing() {
        let walk = |peak: f64| -> Vec<f64> {
            (0..200)
                .map(|k| peak * ((k as f64) * 0.05).sin().abs())
                .collect()
        };
        assert_eq!(gyro_unit(&walk(9.6)).0, "rad/s");
        assert_eq!(gyro_unit(&walk(550.0)).0, "deg/s");
        assert_eq!(gyro_unit(&[0.6; 50]).0, "deg/s");
        assert_eq!(gyro_unit(&[0.01; 50]).0, "rad/s");
        assert!(gyro_unit(&[0.01; 50]).1.contains("weak guess"));
    }

    #[test]
    fn time_units_from_the_rate() {
        let at = |dt: f64| -> Vec<f64> { (0..50).map(|k| k as f64 * dt).collect() };
        assert_eq!(time_unit("f", "t", &at(0.005)).unwrap().0, "s");
        assert_eq!(time_unit("f", "t", &at(5.0)).unwrap().0, "ms");
        assert_eq!(time_unit("f", "t", &at(4_000.0)).unwrap().0, "us");
        assert_eq!(time_unit("f", "t", &at(1e7)).unwrap().0, "ns");
        assert!(time_unit("f", "t", &at(0.15)).is_err());
    }
}

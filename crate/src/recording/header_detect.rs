//! Columns recognised from a CSV header: the time, each IMU's accelerometer and gyroscope axes, toe and heel,
//! ultrasound. Units come from `Name (unit)` or `Name [unit]` headers where the header gives them; where it
//! does not, [`super::unit_inference`] reads them off the data. Names in the layouts people have are
//! recognised: `Accelerometer X (g)` (x-io, pyshoe), `acc_x` / `gyr_x` (gaitmap, imucal), camelCase
//! `inertial-…:scaledAccelX` (MicroStrain SensorConnect), `Acceleration x (m/s^2)` (phyphox).
use super::column_map::{ColumnRef, UltrasoundColumns, ValueColumn};
use super::units::{accepted_units, split_unit, Quantity};
use crate::error::{Error, Result};
use std::collections::BTreeMap;

/// Accelerometer or gyroscope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    Accel,
    Gyro,
}

/// Lower-case words of a name, split at punctuation and at camelCase humps (`scaledAccelX` -> scaled, accel, x).
fn words(name: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut current = String::new();
    let mut previous_lower = false;
    for c in name.chars() {
        if !c.is_alphanumeric() {
            out.extend((!current.is_empty()).then(|| std::mem::take(&mut current)));
            previous_lower = false;
            continue;
        }
        if c.is_uppercase() && previous_lower {
            out.push(std::mem::take(&mut current));
        }
        previous_lower = c.is_lowercase() || c.is_ascii_digit();
        current.extend(c.to_lowercase());
    }
    out.extend((!current.is_empty()).then_some(current));
    out
}

/// Recognise group, kind and axis from a header name such as `imu0 accel x`, `Accelerometer X`, `gyr_z`,
/// `scaledGyroZ`, `Acceleration x`.
fn classify(name: &str) -> Option<(String, Kind, usize)> {
    let tokens = words(name);
    let kind_at = tokens
        .iter()
        .position(|t| t.starts_with("acc") || t.starts_with("gyr"))?;
    let kind = if tokens[kind_at].starts_with("acc") {
        Kind::Accel
    } else {
        Kind::Gyro
    };
    let token = &tokens[kind_at];
    let axis_char = match tokens.get(kind_at + 1) {
        Some(t) if t.len() == 1 => t.chars().next(),
        // `accelx`, `gyroz`: axis glued on
        _ => token
            .chars()
            .last()
            .filter(|c| matches!(c, 'x' | 'y' | 'z') && token.len() > 4),
    }?;
    let axis = match axis_char {
        'x' => 0,
        'y' => 1,
        'z' => 2,
        _ => return None,
    };
    // Words before the sensor name group the axes of one IMU; a leading `scaled` (SensorConnect) is dropped.
    let group: Vec<&str> = tokens[..kind_at]
        .iter()
        .map(String::as_str)
        .filter(|t| *t != "scaled")
        .collect();
    Some((group.join(" "), kind, axis))
}

/// Where the sample times are, as far as the header tells.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum DetectedTime {
    /// A time column; its unit when the header gives one.
    Column { index: usize, unit: Option<String> },
    /// No time column. `counter` names a column that looks like a sample counter, for the message.
    Missing { counter: Option<String> },
}

/// One IMU's columns, units where the header gives them.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct DetectedImu {
    /// The words before the sensor names (`left sensor`, `imu0`), empty for a single unnamed IMU.
    pub group: String,
    pub accel: [usize; 3],
    pub accel_unit: Option<String>,
    pub gyro: [usize; 3],
    pub gyro_unit: Option<String>,
}

/// What a header says about its columns.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct DetectedColumns {
    pub time: DetectedTime,
    pub imus: Vec<DetectedImu>,
    pub toe: Option<ValueColumn>,
    pub heel: Option<ValueColumn>,
    pub ultrasound: Option<UltrasoundColumns>,
    /// Notes on what was chosen (for the import report).
    pub notes: Vec<String>,
}

/// Names of columns that count samples rather than time them.
fn is_counter(lower: &str) -> bool {
    let w = words(lower);
    lower.is_empty()
        || w.iter().any(|t| {
            matches!(
                t.as_str(),
                "sample" | "samples" | "index" | "packet" | "counter" | "count" | "frame"
            )
        })
        || w == ["sensor", "axis"]
}

/// Recognise the columns of a header. An IMU with some of its six axes is an error naming the missing one; no
/// IMU at all is left for the caller to judge (a column map may name them).
pub(super) fn detect_columns(file: &str, names: &[String]) -> Result<DetectedColumns> {
    let missing_unit = |name: &str, q: Quantity| Error::File {
        file: file.to_string(),
        message: format!(
            "column `{name}` has no unit in its header (expected `Name (unit)` with one of {}): \
             pass a column map (--columns) that gives the units",
            accepted_units(q)
        ),
    };
    let mut time = None;
    let mut counter = None;
    let mut groups: BTreeMap<String, AxisSlots> = BTreeMap::new();
    let (mut toe, mut heel, mut us_tx) = (None, None, None);
    let mut us_tof: Vec<(usize, usize)> = Vec::new();
    for (i, header) in names.iter().enumerate() {
        let (name, unit) = split_unit(header);
        let lower = name.to_ascii_lowercase();
        let unit = unit.map(str::to_string);
        let is_time = matches!(
            lower.as_str(),
            "time" | "timestamp" | "t" | "seconds_elapsed" | "elapsed time" | "time_s"
        );
        if is_time && time.is_none() {
            time = Some(DetectedTime::Column { index: i, unit });
        } else if let Some((group, kind, axis)) = classify(name) {
            let slot = &mut groups.entry(group).or_default()[kind as usize][axis];
            match slot {
                None => *slot = Some((i, unit)),
                // The same name twice: which one is the axis cannot be told (a copy-paste slip, usually).
                Some((first, _)) if names[*first] == *header => {
                    return Err(Error::Parse {
                        at: crate::error::Location {
                            file: file.to_string(),
                            line: 1,
                            column: Some(i + 1),
                        },
                        message: format!(
                            "the header names `{header}` twice (columns {} and {}); rename one, or give the \
                             columns by number in a column map",
                            *first + 1,
                            i + 1
                        ),
                    });
                }
                Some(_) => {}
            }
        } else if lower == "toe" || lower == "heel" {
            let unit = unit.ok_or_else(|| missing_unit(header, Quantity::Length))?;
            let v = Some(ValueColumn {
                column: ColumnRef::Name(header.clone()),
                unit,
            });
            if lower == "toe" {
                toe = v
            } else {
                heel = v
            }
        } else if lower == "us tx" {
            us_tx = Some(i);
        } else if let Some(r) = lower
            .strip_prefix("us tof ")
            .and_then(|r| r.trim().parse::<usize>().ok())
        {
            us_tof.push((r, i));
        } else if counter.is_none() && is_counter(&lower) {
            counter = Some(header.clone());
        }
    }
    let mut imus = Vec::new();
    for (group, kinds) in &groups {
        imus.push(imu_columns(file, group, kinds)?);
    }
    let mut notes = Vec::new();
    one_foot(&mut imus, names, &mut notes);
    us_tof.sort();
    let ultrasound = us_tx.map(|tx| UltrasoundColumns {
        transmitter: ColumnRef::Index(tx + 1),
        tof_us: us_tof
            .iter()
            .map(|&(_, i)| ColumnRef::Index(i + 1))
            .collect(),
    });
    Ok(DetectedColumns {
        time: time.unwrap_or(DetectedTime::Missing { counter }),
        imus,
        toe,
        heel,
        ultrasound,
        notes,
    })
}

/// Sensors named for the left and the right foot (gaitmap's `left_sensor`, `right_sensor`) are two feet, not
/// two IMUs on one shoe: the first is tracked, and a note says how to track the other.
fn one_foot(imus: &mut Vec<DetectedImu>, names: &[String], notes: &mut Vec<String>) {
    let foot = |g: &str| {
        let w = words(g);
        w.iter().any(|t| t == "left" || t == "right")
    };
    if imus.len() < 2 || !imus.iter().any(|i| foot(&i.group)) {
        return;
    }
    let first = imus
        .iter()
        .position(|i| words(&i.group).iter().any(|t| t == "left"))
        .unwrap_or(0);
    let kept = imus.swap_remove(first);
    let others: Vec<String> = imus
        .iter()
        .map(|i| format!("`{}`…", names[i.accel[0]]))
        .collect();
    notes.push(format!(
        "the file holds one IMU per foot: tracking `{}`…; for {} give a column map naming its columns",
        names[kept.accel[0]],
        others.join(", ")
    ));
    *imus = vec![kept];
}

/// Per sensor group (an IMU's header prefix): [accelerometer, gyroscope] -> axis -> (column, unit).
type AxisSlots = [[Option<(usize, Option<String>)>; 3]; 2];

/// One IMU's six columns from the header's axis columns of its group: every axis present, one unit a sensor.
fn imu_columns(file: &str, group: &str, kinds: &AxisSlots) -> Result<DetectedImu> {
    let label = if group.is_empty() {
        String::new()
    } else {
        format!("{group} ")
    };
    let mut cols: Vec<([usize; 3], Option<String>)> = Vec::new();
    for (k, axes) in kinds.iter().enumerate() {
        let kind_name = if k == 0 { "accelerometer" } else { "gyroscope" };
        let mut index = [0; 3];
        let mut units: Vec<&Option<String>> = Vec::new();
        for (a, slot) in axes.iter().enumerate() {
            let (i, u) = slot.as_ref().ok_or_else(|| Error::File {
                file: file.to_string(),
                message: format!(
                    "{label}{kind_name} axis {} not found in the header",
                    ["x", "y", "z"][a]
                ),
            })?;
            index[a] = *i;
            units.push(u);
        }
        if units.iter().any(|u| *u != units[0]) {
            let shown: Vec<&str> = units
                .iter()
                .map(|u| u.as_deref().unwrap_or("none"))
                .collect();
            return Err(Error::File {
                file: file.to_string(),
                message: format!(
                    "{label}{kind_name} axes have different units ({})",
                    shown.join(", ")
                ),
            });
        }
        cols.push((index, units[0].clone()));
    }
    let (gyro, gyro_unit) = cols.pop().expect("gyro");
    let (accel, accel_unit) = cols.pop().expect("accel");
    Ok(DetectedImu {
        group: group.to_string(),
        accel,
        accel_unit,
        gyro,
        gyro_unit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_split_camel_case_and_punctuation() {
        assert_eq!(
            words("inertial-6253.76535:scaledAccelX"),
            ["inertial", "6253", "76535", "scaled", "accel", "x"]
        );
        assert_eq!(words("left_sensor/gyr_z"), ["left", "sensor", "gyr", "z"]);
        assert_eq!(words("Accelerometer X"), ["accelerometer", "x"]);
    }

    #[test]
    fn classify_knows_the_layouts() {
        assert_eq!(
            classify("inertial-6253.76535:scaledGyroZ"),
            Some(("inertial 6253 76535".into(), Kind::Gyro, 2))
        );
        assert_eq!(
            classify("Acceleration y"),
            Some((String::new(), Kind::Accel, 1))
        );
        assert_eq!(classify("accelx"), Some((String::new(), Kind::Accel, 0)));
        assert_eq!(classify("scaledMagX"), None);
    }
}

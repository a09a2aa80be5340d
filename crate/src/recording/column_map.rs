//! Column maps: which column of a CSV holds what, in which unit. Given as JSON (`--columns`, the page's dialog),
//! or detected from `Name (unit)` headers; resolved against a file's header to column indices and unit factors.
use super::units::{accepted_units, parse_unit, Quantity};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A column by header name (exact, then case-insensitive) or by 1-based position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ColumnRef {
    /// 1-based column number.
    Index(usize),
    /// Header text; with two header rows, the rows joined by `/` (e.g. `left_sensor/acc_x`).
    Name(String),
}

/// A column holding one quantity, and the unit it is in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
// A misspelt field (`acel`) is an error naming the fields there are, not a map that silently lacks it.
#[serde(deny_unknown_fields)]
pub struct ValueColumn {
    /// The column.
    pub column: ColumnRef,
    /// Its unit, e.g. `s`, `m`.
    pub unit: String,
}

/// Where sample times come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum TimeSource {
    /// A time column with its unit (`s`, `ms`, `us`).
    Column {
        /// The column.
        column: ColumnRef,
        /// `s`, `ms` or `us`.
        unit: String,
    },
    /// No time column: row k is at k / rate.
    Rate {
        /// Sample rate, Hz.
        sample_rate_hz: f64,
    },
}

impl<'de> Deserialize<'de> for TimeSource {
    /// `{column, unit}` or `{sample_rate_hz}`; an unknown field, or a mix of the two, is an error that says which
    /// fields there are (serde's untagged enums only say that nothing matched).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Fields {
            column: Option<ColumnRef>,
            unit: Option<String>,
            sample_rate_hz: Option<f64>,
        }
        let f = Fields::deserialize(d)?;
        match (f.column, f.unit, f.sample_rate_hz) {
            (Some(column), Some(unit), None) => Ok(TimeSource::Column { column, unit }),
            (None, None, Some(sample_rate_hz)) => Ok(TimeSource::Rate { sample_rate_hz }),
            (Some(_), None, None) => Err(D::Error::custom(
                "time: the column needs its `unit` (s, ms or us)",
            )),
            _ => Err(D::Error::custom(
                "time: give `column` and `unit`, or `sample_rate_hz`, one of the two",
            )),
        }
    }
}

/// The six columns of one IMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
// A misspelt field (`acel`) is an error naming the fields there are, not a map that silently lacks it.
#[serde(deny_unknown_fields)]
pub struct ImuColumns {
    /// Accelerometer x, y, z.
    pub accel: [ColumnRef; 3],
    /// `g`, `mg` or `m/s^2`.
    pub accel_unit: String,
    /// Gyroscope x, y, z.
    pub gyro: [ColumnRef; 3],
    /// `deg/s` or `rad/s`.
    pub gyro_unit: String,
}

/// Ultrasound columns: transmitter id and one time of flight (µs, empty = no echo) per receiver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
// A misspelt field (`acel`) is an error naming the fields there are, not a map that silently lacks it.
#[serde(deny_unknown_fields)]
pub struct UltrasoundColumns {
    /// Active transmitter id.
    pub transmitter: ColumnRef,
    /// Time of flight per receiver, µs.
    pub tof_us: Vec<ColumnRef>,
}

/// Which column holds what. JSON-serialisable; the CLI takes it with `--columns`, the page edits it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
// A misspelt field (`acel`) is an error naming the fields there are, not a map that silently lacks it.
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// Time column or sample rate.
    pub time: TimeSource,
    /// One or two IMUs.
    pub imus: Vec<ImuColumns>,
    /// Toe proximity range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub toe: Option<ValueColumn>,
    /// Heel proximity range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heel: Option<ValueColumn>,
    /// Ultrasound frames.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ultrasound: Option<UltrasoundColumns>,
    /// Number of header rows (1 or 2); detected when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header_rows: Option<usize>,
}

pub(super) struct Resolved {
    pub time: Option<(usize, f64)>,
    pub rate_hz: Option<f64>,
    pub imus: Vec<([usize; 3], f64, [usize; 3], f64)>,
    pub toe: Option<(usize, f64)>,
    pub heel: Option<(usize, f64)>,
    pub us: Option<(usize, Vec<usize>)>,
}

impl Resolved {
    pub fn imu_columns(&self) -> impl Iterator<Item = usize> + '_ {
        self.imus
            .iter()
            .flat_map(|(a, _, g, _)| a.iter().chain(g.iter()).copied())
    }
}

fn split_unit(header: &str) -> (&str, Option<&str>) {
    let h = header.trim();
    if let (Some(open), true) = (h.rfind('('), h.ends_with(')')) {
        (h[..open].trim(), Some(h[open + 1..h.len() - 1].trim()))
    } else if let (Some(open), true) = (h.rfind('['), h.ends_with(']')) {
        (h[..open].trim(), Some(h[open + 1..h.len() - 1].trim()))
    } else {
        (h, None)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Accel,
    Gyro,
}

/// Recognise `group`, kind and axis from a header name such as `imu0 accel x`, `Accelerometer X`, `gyr_z`.
fn classify(name: &str) -> Option<(String, Kind, usize)> {
    let lower = name.to_ascii_lowercase();
    let tokens: Vec<&str> = lower
        .split(|c: char| !c.is_alphanumeric())
        .filter(|t| !t.is_empty())
        .collect();
    let kind_at = tokens
        .iter()
        .position(|t| t.starts_with("acc") || t.starts_with("gyr"))?;
    let kind = if tokens[kind_at].starts_with("acc") {
        Kind::Accel
    } else {
        Kind::Gyro
    };
    let token = tokens[kind_at];
    let axis_char = match tokens.get(kind_at + 1) {
        Some(&t) if t.len() == 1 => t.chars().next(),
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
    let group = tokens[..kind_at].join(" ");
    Some((group, kind, axis))
}

/// Build a column map from `Name (unit)` headers. Fails, naming the column, when a unit is missing.
pub fn detect_column_map(file: &str, names: &[String]) -> Result<ColumnMap> {
    let missing_unit = |name: &str, q: Quantity| Error::File {
        file: file.to_string(),
        message: format!(
            "column `{name}` has no unit in its header (expected `Name (unit)` with one of {}): \
             pass a column map (--columns) that gives the units",
            accepted_units(q)
        ),
    };
    let mut time = None;
    let mut groups: BTreeMap<String, AxisSlots> = BTreeMap::new();
    let mut toe = None;
    let mut heel = None;
    let mut us_tx = None;
    let mut us_tof: Vec<(usize, usize)> = Vec::new();
    for (i, header) in names.iter().enumerate() {
        let (name, unit) = split_unit(header);
        let lower = name.to_ascii_lowercase();
        if time.is_none() && (lower == "time" || lower == "timestamp" || lower == "t") {
            let unit = unit.ok_or_else(|| missing_unit(header, Quantity::Time))?;
            time = Some(TimeSource::Column {
                column: ColumnRef::Name(header.clone()),
                unit: unit.to_string(),
            });
        } else if let Some((group, kind, axis)) = classify(name) {
            let q = if kind == Kind::Accel {
                Quantity::Acceleration
            } else {
                Quantity::AngularRate
            };
            let unit = unit.ok_or_else(|| missing_unit(header, q))?;
            let slot = &mut groups.entry(group).or_default()[kind as usize][axis];
            if slot.is_none() {
                *slot = Some((i, unit.to_string()));
            }
        } else if lower == "toe" || lower == "heel" {
            let unit = unit.ok_or_else(|| missing_unit(header, Quantity::Length))?;
            let v = Some(ValueColumn {
                column: ColumnRef::Name(header.clone()),
                unit: unit.to_string(),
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
        }
    }
    let time = time.ok_or_else(|| Error::File {
        file: file.to_string(),
        message:
            "no time column (a header `Time (s)`, `Time (ms)` or `Time (us)`): pass a column map \
                  with a time column or a sample rate"
                .into(),
    })?;
    let mut imus = Vec::new();
    for (group, kinds) in groups {
        imus.push(imu_columns(file, names, &group, &kinds)?);
    }
    if imus.is_empty() {
        return Err(Error::File {
            file: file.to_string(),
            message: "no accelerometer and gyroscope columns recognised (headers like `Accelerometer X (g)`, \
                      `Gyroscope X (deg/s)`): pass a column map"
                .into(),
        });
    }
    us_tof.sort();
    let ultrasound = us_tx.map(|tx| UltrasoundColumns {
        transmitter: ColumnRef::Index(tx + 1),
        tof_us: us_tof
            .iter()
            .map(|&(_, i)| ColumnRef::Index(i + 1))
            .collect(),
    });
    Ok(ColumnMap {
        time,
        imus,
        toe,
        heel,
        ultrasound,
        header_rows: None,
    })
}

/// Per sensor group (an IMU's header prefix): [accelerometer, gyroscope] -> axis -> (column, unit).
type AxisSlots = [[Option<(usize, String)>; 3]; 2];

/// One IMU's six columns from the header's axis columns of its group: every axis present, one unit a sensor.
fn imu_columns(file: &str, names: &[String], group: &str, kinds: &AxisSlots) -> Result<ImuColumns> {
    let label = if group.is_empty() {
        String::new()
    } else {
        format!("{group} ")
    };
    let mut cols: Vec<([ColumnRef; 3], String)> = Vec::new();
    for (k, axes) in kinds.iter().enumerate() {
        let kind_name = if k == 0 { "accelerometer" } else { "gyroscope" };
        let mut refs = Vec::new();
        let mut unit = String::new();
        for (a, slot) in axes.iter().enumerate() {
            let (i, u) = slot.as_ref().ok_or_else(|| Error::File {
                file: file.to_string(),
                message: format!(
                    "{label}{kind_name} axis {} not found in the header",
                    ["x", "y", "z"][a]
                ),
            })?;
            if !unit.is_empty() && &unit != u {
                return Err(Error::File {
                    file: file.to_string(),
                    message: format!(
                        "{label}{kind_name} axes have different units ({unit} and {u})"
                    ),
                });
            }
            unit = u.clone();
            refs.push(ColumnRef::Name(names[*i].clone()));
        }
        let refs: [ColumnRef; 3] = refs.try_into().expect("three axes");
        cols.push((refs, unit));
    }
    let (gyro, gyro_unit) = cols.pop().expect("gyro");
    let (accel, accel_unit) = cols.pop().expect("accel");
    Ok(ImuColumns {
        accel,
        accel_unit,
        gyro,
        gyro_unit,
    })
}

fn resolve_column(file: &str, names: &[String], c: &ColumnRef, role: &str) -> Result<usize> {
    match c {
        ColumnRef::Index(i) if *i >= 1 && *i <= names.len() => Ok(i - 1),
        ColumnRef::Index(i) => Err(Error::File {
            file: file.to_string(),
            message: format!(
                "{role}: column {i} does not exist (the file has {} columns)",
                names.len()
            ),
        }),
        ColumnRef::Name(n) => {
            let found = names
                .iter()
                .position(|h| h == n)
                .or_else(|| names.iter().position(|h| h.eq_ignore_ascii_case(n)))
                .or_else(|| {
                    names
                        .iter()
                        .position(|h| split_unit(h).0.eq_ignore_ascii_case(n))
                })
                .ok_or_else(|| Error::File {
                    file: file.to_string(),
                    message: format!(
                        "{role}: no column named `{n}`; the columns are: {}",
                        names.join(", ")
                    ),
                })?;
            // Two columns of that name: which one holds the data is a guess, so it is an error.
            if let Some(other) = names
                .iter()
                .enumerate()
                .position(|(i, h)| i != found && h == &names[found])
            {
                return Err(Error::Parse {
                    at: crate::error::Location {
                        file: file.to_string(),
                        line: 1,
                        column: Some(other + 1),
                    },
                    message: format!(
                        "{role}: the header names `{}` twice (columns {} and {}); rename one, or give the \
                         column by number in a column map",
                        names[found],
                        found + 1,
                        other + 1
                    ),
                });
            }
            Ok(found)
        }
    }
}

fn resolve_unit(q: Quantity, text: &str, role: &str) -> Result<f64> {
    parse_unit(q, text).map(|u| u.to_si).ok_or_else(|| {
        crate::error::setting(
            &format!("columns.{role}"),
            format!("unknown unit `{text}`; use one of {}", accepted_units(q)),
        )
    })
}

pub(super) fn resolve(file: &str, names: &[String], map: &ColumnMap) -> Result<Resolved> {
    let (time, rate_hz) = match &map.time {
        TimeSource::Column { column, unit } => (
            Some((
                resolve_column(file, names, column, "time")?,
                resolve_unit(Quantity::Time, unit, "time.unit")?,
            )),
            None,
        ),
        TimeSource::Rate { sample_rate_hz } => {
            if !(sample_rate_hz.is_finite() && *sample_rate_hz > 0.0) {
                return Err(crate::error::setting(
                    "columns.time.sample_rate_hz",
                    format!("must be a positive number of Hz, got {sample_rate_hz}"),
                ));
            }
            (None, Some(*sample_rate_hz))
        }
    };
    if map.imus.is_empty() || map.imus.len() > 2 {
        return Err(crate::error::setting(
            "columns.imus",
            format!("need one or two IMUs, got {}", map.imus.len()),
        ));
    }
    let mut imus = Vec::new();
    for (k, imu) in map.imus.iter().enumerate() {
        let mut a = [0; 3];
        let mut g = [0; 3];
        for axis in 0..3 {
            let xyz = ["x", "y", "z"][axis];
            a[axis] = resolve_column(
                file,
                names,
                &imu.accel[axis],
                &format!("imu {k} accel {xyz}"),
            )?;
            g[axis] = resolve_column(file, names, &imu.gyro[axis], &format!("imu {k} gyro {xyz}"))?;
        }
        let au = resolve_unit(
            Quantity::Acceleration,
            &imu.accel_unit,
            &format!("imus[{k}].accel_unit"),
        )?;
        let gu = resolve_unit(
            Quantity::AngularRate,
            &imu.gyro_unit,
            &format!("imus[{k}].gyro_unit"),
        )?;
        imus.push((a, au, g, gu));
    }
    let value = |v: &Option<ValueColumn>, role: &str| -> Result<Option<(usize, f64)>> {
        v.as_ref()
            .map(|v| {
                Ok((
                    resolve_column(file, names, &v.column, role)?,
                    resolve_unit(Quantity::Length, &v.unit, &format!("{role}.unit"))?,
                ))
            })
            .transpose()
    };
    let toe = value(&map.toe, "toe")?;
    let heel = value(&map.heel, "heel")?;
    if toe.is_some() != heel.is_some() {
        return Err(crate::error::setting(
            "columns.toe",
            "give both toe and heel proximity columns, or neither",
        ));
    }
    let us = match &map.ultrasound {
        None => None,
        Some(u) => Some((
            resolve_column(file, names, &u.transmitter, "ultrasound transmitter")?,
            u.tof_us
                .iter()
                .enumerate()
                .map(|(i, c)| resolve_column(file, names, c, &format!("ultrasound receiver {i}")))
                .collect::<Result<Vec<_>>>()?,
        )),
    };
    Ok(Resolved {
        time,
        rate_hz,
        imus,
        toe,
        heel,
        us,
    })
}

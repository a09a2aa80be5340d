//! Column maps: which column of a CSV holds what, in which unit. Given as JSON (`--columns`, the page's dialog),
//! or detected from `Name (unit)` headers; resolved against a file's header to column indices and unit factors.
use super::units::{accepted_units, parse_unit, split_unit, Quantity};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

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

/// Which column holds what. JSON-serialisable; the CLI takes it with `--columns`, the page edits it. A map may
/// give only part (only `time`, say, for a file without a time column): the rest is recognised from the header
/// and its data ([`super::unit_inference`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
// A misspelt field (`acel`) is an error naming the fields there are, not a map that silently lacks it.
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// Time column or sample rate; recognised from the header when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<TimeSource>,
    /// One or two IMUs; recognised from the header when absent.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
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
    pub imus: Vec<ImuResolved>,
    pub toe: Option<(usize, f64)>,
    pub heel: Option<(usize, f64)>,
    pub us: Option<(usize, Vec<usize>)>,
    /// Whether the accelerometer and the gyroscope are in raw counts (any IMU), see [`super::RawCounts`].
    pub counts: super::RawCounts,
}

impl ColumnMap {
    /// True when the map names the time and the IMUs, so the header is not consulted.
    pub fn is_complete(&self) -> bool {
        self.time.is_some() && !self.imus.is_empty()
    }
}

impl Resolved {
    pub fn imu_columns(&self) -> impl Iterator<Item = usize> + '_ {
        self.imus
            .iter()
            .flat_map(|(a, _, g, _)| a.iter().chain(g.iter()).copied())
    }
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

/// Where a unit came from: the user's column map (a setting), or the file's header (line 1, that column).
#[derive(Clone, Copy)]
enum UnitsFrom<'a> {
    /// A column map the user gave.
    Map,
    /// The header of `file`, whose column names are `names`.
    Header(&'a str, &'a [String]),
}

fn resolve_unit(
    q: Quantity,
    text: &str,
    role: &str,
    from: UnitsFrom,
    column: usize,
) -> Result<f64> {
    parse_unit(q, text).map(|u| u.to_si).ok_or_else(|| {
        let what = format!("unknown unit `{text}`; use one of {}", accepted_units(q));
        match from {
            UnitsFrom::Map => crate::error::setting(&format!("columns.{role}"), what),
            UnitsFrom::Header(file, names) => Error::Parse {
                at: crate::error::Location {
                    file: file.to_string(),
                    line: 1,
                    column: Some(column + 1),
                },
                message: format!("`{}`: {what}", names.get(column).map_or("", String::as_str)),
            },
        }
    })
}

/// One IMU's columns and the factors to SI of its units, per IMU of the map.
type ImuResolved = ([usize; 3], f64, [usize; 3], f64);

/// The IMUs' columns and units, and which sensors are in counts.
fn resolve_imus(
    file: &str,
    names: &[String],
    imus_map: &[ImuColumns],
    imus_from: UnitsFrom,
) -> Result<(Vec<ImuResolved>, super::RawCounts)> {
    let mut imus = Vec::new();
    let mut counts = super::RawCounts::default();
    for (k, imu) in imus_map.iter().enumerate() {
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
            imus_from,
            a[0],
        )?;
        let gu = resolve_unit(
            Quantity::AngularRate,
            &imu.gyro_unit,
            &format!("imus[{k}].gyro_unit"),
            imus_from,
            g[0],
        )?;
        counts.accel |= super::units::is_counts(&imu.accel_unit);
        counts.gyro |= super::units::is_counts(&imu.gyro_unit);
        imus.push((a, au, g, gu));
    }
    Ok((imus, counts))
}

/// The columns of `map` in a file whose header is `names`. `user` is the map the user gave, if any: a unit it
/// gives is blamed on the setting, a unit from the header on the header's cell.
pub(super) fn resolve(
    file: &str,
    names: &[String],
    map: &ColumnMap,
    user: Option<&ColumnMap>,
) -> Result<Resolved> {
    let header = UnitsFrom::Header(file, names);
    let from = |given: bool| if given { UnitsFrom::Map } else { header };
    let (time_from, imus_from) = (
        from(user.is_some_and(|m| m.time.is_some())),
        from(user.is_some_and(|m| !m.imus.is_empty())),
    );
    let Some(time) = &map.time else {
        return Err(crate::error::setting(
            "columns.time",
            "missing: give `{\"column\": …, \"unit\": …}` or `{\"sample_rate_hz\": …}`",
        ));
    };
    let (time, rate_hz) = match time {
        TimeSource::Column { column, unit } => {
            let c = resolve_column(file, names, column, "time")?;
            (
                Some((
                    c,
                    resolve_unit(Quantity::Time, unit, "time.unit", time_from, c)?,
                )),
                None,
            )
        }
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
    let (imus, counts) = resolve_imus(file, names, &map.imus, imus_from)?;
    let value = |v: &Option<ValueColumn>, role: &str| -> Result<Option<(usize, f64)>> {
        v.as_ref()
            .map(|v| {
                let c = resolve_column(file, names, &v.column, role)?;
                let unit = resolve_unit(
                    Quantity::Length,
                    &v.unit,
                    &format!("{role}.unit"),
                    UnitsFrom::Map,
                    c,
                )?;
                Ok((c, unit))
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
        counts,
    })
}

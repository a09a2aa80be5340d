//! Generic CSV import: columns recognised from `Name (unit)` headers, or set by an explicit [`ColumnMap`].
//!
//! Also reads the Footpath format, which is this CSV with canonical headers and `# key: value` metadata.
//! Every problem is either handled and reported in [`ImportReport`] (duplicate rows, blank lines, a truncated
//! last line, gaps) or returned as an error naming the file, line and column (bad numbers, NaN, time going
//! backwards, missing columns). Nothing here panics on input.
use super::units::{accepted_units, parse_unit, Quantity};
use super::{median_dt_s, ImuStream, Proximity, Recording, UltrasoundFrame};
use crate::error::{Error, Location, Result};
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
pub struct ValueColumn {
    /// The column.
    pub column: ColumnRef,
    /// Its unit, e.g. `s`, `m`.
    pub unit: String,
}

/// Where sample times come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

/// The six columns of one IMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
pub struct UltrasoundColumns {
    /// Active transmitter id.
    pub transmitter: ColumnRef,
    /// Time of flight per receiver, µs.
    pub tof_us: Vec<ColumnRef>,
}

/// Which column holds what. JSON-serialisable; the CLI takes it with `--columns`, the page edits it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

/// A gap in the sample times.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gap {
    /// Line of the sample after the gap.
    pub line: u64,
    /// Time before the gap, s.
    pub from_s: f64,
    /// Time after the gap, s.
    pub to_s: f64,
}

/// What the importer did besides producing samples.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ImportReport {
    /// File name as given.
    pub file: String,
    /// Header names (two header rows joined by `/`).
    pub header: Vec<String>,
    /// The column map used (detected or given).
    pub column_map: Option<ColumnMap>,
    /// Data rows read (excluding header, comment and blank lines).
    pub rows: usize,
    /// IMU samples kept.
    pub samples: usize,
    /// Rows dropped because their timestamp repeated the previous one.
    pub duplicate_rows_dropped: usize,
    /// Blank lines skipped.
    pub blank_lines: usize,
    /// True when the last line was cut short and dropped.
    pub truncated_last_line: bool,
    /// Gaps longer than 3 median intervals.
    pub gaps: Vec<Gap>,
    /// Human-readable notes on all of the above.
    pub warnings: Vec<String>,
}

struct Resolved {
    time: Option<(usize, f64)>,
    rate_hz: Option<f64>,
    imus: Vec<([usize; 3], f64, [usize; 3], f64)>,
    toe: Option<(usize, f64)>,
    heel: Option<(usize, f64)>,
    us: Option<(usize, Vec<usize>)>,
}

impl Resolved {
    fn imu_columns(&self) -> impl Iterator<Item = usize> + '_ {
        self.imus
            .iter()
            .flat_map(|(a, _, g, _)| a.iter().chain(g.iter()).copied())
    }
}

/// Read the header rows of a CSV and return the column names (for a column-map dialog).
pub fn read_header(file: &str, bytes: &[u8], header_rows: Option<usize>) -> Result<Vec<String>> {
    let mut reader = reader(bytes);
    let mut records = reader.byte_records();
    header_names(file, &mut records, header_rows).map(|(names, _)| names)
}

fn reader(bytes: &[u8]) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(bytes)
}

type Records<'r, 'a> = csv::ByteRecordsIter<'r, &'a [u8]>;

fn csv_error(file: &str, e: csv::Error) -> Error {
    let line = e.position().map(|p| p.line()).unwrap_or(0);
    Error::Parse {
        at: Location {
            file: file.to_string(),
            line,
            column: None,
        },
        message: format!("unreadable CSV: {e}"),
    }
}

/// Field `i` without surrounding ASCII whitespace (empty when missing). Trimmed here, not by the reader,
/// whose trimming copies every record.
fn field(record: &csv::ByteRecord, i: usize) -> &[u8] {
    record.get(i).unwrap_or(b"").trim_ascii()
}

/// Every field empty or whitespace.
fn is_blank(record: &csv::ByteRecord) -> bool {
    record.iter().all(|f| f.trim_ascii().is_empty())
}

fn field_text(record: &csv::ByteRecord, i: usize) -> String {
    String::from_utf8_lossy(field(record, i)).into_owned()
}

fn is_number(text: &str) -> bool {
    text.parse::<f64>().is_ok()
}

/// Returns the names and, if the first data row was read while detecting a second header row, that row.
fn header_names(
    file: &str,
    records: &mut Records<'_, '_>,
    header_rows: Option<usize>,
) -> Result<(Vec<String>, Option<csv::ByteRecord>)> {
    let first = loop {
        match records.next() {
            None => {
                return Err(Error::File {
                    file: file.to_string(),
                    message: "no header line: the file is empty".into(),
                })
            }
            Some(Err(e)) => return Err(csv_error(file, e)),
            Some(Ok(r)) if is_blank(&r) => continue,
            Some(Ok(r)) => break r,
        }
    };
    let mut names: Vec<String> = (0..first.len()).map(|i| field_text(&first, i)).collect();
    if names.iter().all(|n| is_number(n)) && header_rows != Some(1) {
        return Err(Error::File {
            file: file.to_string(),
            message: "the first line holds numbers, not column names: add a header line".into(),
        });
    }
    let second = match records.next() {
        None => None,
        Some(Err(e)) => return Err(csv_error(file, e)),
        Some(Ok(r)) => Some(r),
    };
    let two_rows = match header_rows {
        Some(2) => true,
        Some(1) => false,
        Some(n) => {
            return Err(crate::error::setting(
                "columns.header_rows",
                format!("must be 1 or 2, got {n}"),
            ));
        }
        None => second.as_ref().is_some_and(|r| {
            let texts: Vec<String> = (0..r.len()).map(|i| field_text(r, i)).collect();
            texts
                .iter()
                .filter(|t| !t.is_empty())
                .any(|t| !is_number(t))
                && texts.iter().all(|t| !is_number(t))
        }),
    };
    if two_rows {
        let second = second.ok_or_else(|| Error::File {
            file: file.to_string(),
            message: "two header rows expected, found one line".into(),
        })?;
        for (i, name) in names.iter_mut().enumerate() {
            let sub = field_text(&second, i);
            if !sub.is_empty() {
                *name = if name.is_empty() {
                    sub
                } else {
                    format!("{name}/{sub}")
                };
            }
        }
        Ok((names, None))
    } else {
        Ok((names, second))
    }
}

/// Split `Name (unit)` into name and unit.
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
    // group name -> [accel, gyro] -> axis -> (column, unit)
    type AxisSlots = [[Option<(usize, String)>; 3]; 2];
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
        imus.push(ImuColumns {
            accel,
            accel_unit,
            gyro,
            gyro_unit,
        });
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
        ColumnRef::Name(n) => names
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
            }),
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

fn resolve(file: &str, names: &[String], map: &ColumnMap) -> Result<Resolved> {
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

/// Parse `# key: value` lines at the top of the file.
fn read_metadata(bytes: &[u8]) -> BTreeMap<String, String> {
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
    let mut rdr = reader(bytes);
    let mut records = rdr.byte_records();
    let (names, pending) = header_names(file, &mut records, map.and_then(|m| m.header_rows))?;
    let detected;
    let map = match map {
        Some(m) => m,
        None => {
            detected = detect_column_map(file, &names)?;
            &detected
        }
    };
    let cols = resolve(file, &names, map)?;
    let imu_cols: Vec<usize> = cols.imu_columns().collect();
    let needed = imu_cols
        .iter()
        .copied()
        .chain(cols.time.map(|t| t.0))
        .chain(cols.toe.map(|t| t.0))
        .chain(cols.heel.map(|t| t.0))
        .max()
        .unwrap_or(0)
        + 1;

    let mut rec = Recording {
        metadata: read_metadata(bytes),
        ..Default::default()
    };
    rec.imus = vec![ImuStream::default(); cols.imus.len()];
    let mut proximity = cols.toe.map(|_| Proximity::default());
    let mut report = ImportReport {
        file: file.to_string(),
        header: names.clone(),
        ..Default::default()
    };
    let mut lines: Vec<u64> = Vec::new();
    let mut last_line_of_prev = 0u64;
    let mut row_index = 0usize;
    let mut values = vec![0.0f64; names.len()];

    // Two records, reused, one read ahead so the last line is known: no allocation per row. A read error of
    // the next line is raised when that line's turn comes, after this line's own errors.
    let mut record = csv::ByteRecord::new();
    let mut next = csv::ByteRecord::new();
    let mut next_read: std::result::Result<bool, csv::Error> = match pending {
        Some(r) => {
            next = r;
            Ok(true)
        }
        None => rdr.read_byte_record(&mut next),
    };
    while next_read.map_err(|e| csv_error(file, e))? {
        std::mem::swap(&mut record, &mut next);
        next_read = rdr.read_byte_record(&mut next);
        let line = record.position().map(|p| p.line()).unwrap_or(0);
        if is_blank(&record) {
            report.blank_lines += 1;
            continue;
        }
        report.rows += 1;
        let is_last = matches!(next_read, Ok(false));
        if record.len() < needed {
            if is_last {
                report.truncated_last_line = true;
                report.warnings.push(format!(
                    "{file}:{line}: last line has {} of {} fields (cut short?); dropped",
                    record.len(),
                    names.len()
                ));
                break;
            }
            return Err(Error::Parse {
                at: Location {
                    file: file.into(),
                    line,
                    column: Some(record.len() + 1),
                },
                message: format!(
                    "line has {} fields, the header has {}",
                    record.len(),
                    names.len()
                ),
            });
        }
        let parse = |i: usize, values: &mut [f64]| -> Result<Option<f64>> {
            let raw = field(&record, i);
            if raw.is_empty() {
                return Ok(None);
            }
            let text = std::str::from_utf8(raw).unwrap_or("");
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => {
                    values[i] = v;
                    Ok(Some(v))
                }
                Ok(_) => Err(Error::Parse {
                    at: Location {
                        file: file.into(),
                        line,
                        column: Some(i + 1),
                    },
                    message: format!("`{}` is {text}, not a finite number", names[i]),
                }),
                Err(_) => Err(Error::Parse {
                    at: Location {
                        file: file.into(),
                        line,
                        column: Some(i + 1),
                    },
                    message: format!(
                        "`{}`: expected a number, found `{}`",
                        names[i],
                        String::from_utf8_lossy(raw)
                    ),
                }),
            }
        };
        let time_s = match (cols.time, cols.rate_hz) {
            (Some((i, to_s)), _) => match parse(i, &mut values)? {
                Some(v) => v * to_s,
                None => {
                    return Err(Error::Parse {
                        at: Location {
                            file: file.into(),
                            line,
                            column: Some(i + 1),
                        },
                        message: format!("`{}` is empty", names[i]),
                    })
                }
            },
            (None, Some(hz)) => row_index as f64 / hz,
            (None, None) => unreachable!("resolve sets one time source"),
        };
        row_index += 1;
        // Ultrasound frame, when this row carries one.
        if let Some((tx_col, tof_cols)) = &cols.us {
            if let Some(tx) = parse(*tx_col, &mut values)? {
                let mut tof_us = Vec::with_capacity(tof_cols.len());
                for &c in tof_cols {
                    tof_us.push(parse(c, &mut values)?.filter(|v| *v > 0.0));
                }
                rec.ultrasound.push(UltrasoundFrame {
                    time_s,
                    transmitter: tx.clamp(0.0, 255.0) as u8,
                    tof_us,
                });
            }
        }
        let mut present = 0;
        for &c in &imu_cols {
            if parse(c, &mut values)?.is_some() {
                present += 1;
            }
        }
        if present == 0 && cols.us.is_some() {
            continue; // an ultrasound-only row
        }
        if present < imu_cols.len() {
            let c = imu_cols
                .iter()
                .copied()
                .find(|&c| field(&record, c).is_empty())
                .unwrap_or(0);
            return Err(Error::Parse {
                at: Location {
                    file: file.into(),
                    line,
                    column: Some(c + 1),
                },
                message: format!("`{}` is empty", names[c]),
            });
        }
        if let Some(&prev) = rec.time_s.last() {
            if time_s == prev {
                report.duplicate_rows_dropped += 1;
                continue;
            }
            if time_s < prev {
                return Err(Error::Parse {
                    at: Location {
                        file: file.into(),
                        line,
                        column: cols.time.map(|t| t.0 + 1),
                    },
                    message: format!(
                        "time goes backwards: {time_s} s after {prev} s on line {last_line_of_prev}"
                    ),
                });
            }
        }
        let mut prox = [0.0; 2];
        for (k, c) in [cols.toe, cols.heel].iter().enumerate() {
            if let Some((i, to_m)) = c {
                prox[k] = parse(*i, &mut values)?.ok_or_else(|| Error::Parse {
                    at: Location {
                        file: file.into(),
                        line,
                        column: Some(i + 1),
                    },
                    message: format!("`{}` is empty", names[*i]),
                })? * to_m;
            }
        }
        if let Some(p) = proximity.as_mut() {
            p.toe_m.push(prox[0]);
            p.heel_m.push(prox[1]);
        }
        for (stream, (a, au, g, gu)) in rec.imus.iter_mut().zip(&cols.imus) {
            stream.accel_in_body_mps2.push([
                values[a[0]] * au,
                values[a[1]] * au,
                values[a[2]] * au,
            ]);
            stream.gyro_in_body_radps.push([
                values[g[0]] * gu,
                values[g[1]] * gu,
                values[g[2]] * gu,
            ]);
        }
        rec.time_s.push(time_s);
        lines.push(line);
        last_line_of_prev = line;
    }
    rec.proximity = proximity;
    report.samples = rec.time_s.len();
    if rec.time_s.len() < 2 {
        return Err(Error::File {
            file: file.into(),
            message: format!("needs at least 2 IMU samples, found {}", rec.time_s.len()),
        });
    }
    let dt = median_dt_s(&rec.time_s);
    for (k, w) in rec.time_s.windows(2).enumerate() {
        if w[1] - w[0] > 3.0 * dt {
            report.gaps.push(Gap {
                line: lines[k + 1],
                from_s: w[0],
                to_s: w[1],
            });
        }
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
    if let Some(g) = report.gaps.first() {
        report.warnings.push(format!(
            "{file}:{}: {} gaps of more than three sample intervals (median interval {:.2} ms), the first from {} s to {} s; the tracker interpolates the lost samples",
            g.line,
            report.gaps.len(),
            dt * 1e3,
            g.from_s,
            g.to_s
        ));
    }
    report.column_map = Some(map.clone());
    Ok((rec, report))
}

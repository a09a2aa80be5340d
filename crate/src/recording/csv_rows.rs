//! The CSV read row by row: header names, the columns resolved, then one IMU sample at a time in SI units, so a
//! recording of any length can be read in bounded memory ([`CsvRows`]). What reading did goes in the
//! [`ImportReport`]. Errors name the file, the line and the column. [`super::csv_import`] builds the whole-file
//! import on it.
use super::column_map::{resolve, ColumnMap, Resolved};
use super::header_detect::detect_columns;
use super::line_limit::LineLimit;
use super::plausibility::Plausibility;
use super::sniff::{not_text, HEAD_BYTES};
use super::unit_inference::{complete, needs_data, LOOKAHEAD_ROWS};
use super::UltrasoundFrame;
use crate::error::{Error, Location, Result};
use std::io::Read as _;

pub use super::import_report::{Gap, ImportReport};

pub(super) fn reader<R: std::io::Read>(source: R) -> csv::Reader<R> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        // Big reads: the tokenizer is fastest with few, large refills.
        .buffer_capacity(1 << 16)
        .from_reader(source)
}

type Records<'r, R> = csv::ByteRecordsIter<'r, R>;

fn csv_error(file: &str, e: csv::Error) -> Error {
    // A line over the limit (LineLimit): its own message, which names the line.
    if let csv::ErrorKind::Io(io) = e.kind() {
        if let Some(t) = io
            .get_ref()
            .and_then(|e| e.downcast_ref::<super::line_limit::LineTooLong>())
        {
            return Error::Parse {
                at: Location {
                    file: file.to_string(),
                    line: t.line,
                    column: None,
                },
                message: t.message(),
            };
        }
        if io.kind() == std::io::ErrorKind::InvalidData {
            return Error::File {
                file: file.to_string(),
                message: io.to_string(),
            };
        }
    }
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
pub(super) fn header_names<R: std::io::Read>(
    file: &str,
    records: &mut Records<'_, R>,
    header_rows: Option<usize>,
) -> Result<(Vec<String>, Option<csv::ByteRecord>, Option<csv::Error>)> {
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
    // A second line that cannot be read (too long, say) is no header row: its error waits for the rows.
    let (second, deferred) = match records.next() {
        None => (None, None),
        Some(Err(e)) if header_rows != Some(2) => (None, Some(e)),
        Some(Err(e)) => return Err(csv_error(file, e)),
        Some(Ok(r)) => (Some(r), None),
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
        Ok((names, None, None))
    } else {
        Ok((names, second, deferred))
    }
}

/// One IMU sample as read from a row, in SI units: time, each IMU's specific force (m/s²) and angular rate
/// (rad/s) in its own body frame, and the proximity ranges (m) when the file has them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CsvSample {
    /// Time, s (the time column's, before any regular clock is applied).
    pub time_s: f64,
    /// Line of the row in the file.
    pub line: u64,
    /// Per IMU: specific force, m/s², and angular rate, rad/s, body frame.
    pub imus: Vec<([f64; 3], [f64; 3])>,
    /// Toe and heel range, m.
    pub toe_heel_m: Option<[f64; 2]>,
}

/// The one reader type the wasm build reads CSVs through (the whole-file import and the page's streamed file
/// alike), so the row reader is compiled once into it.
pub type Source<'a> = Box<dyn std::io::Read + 'a>;

/// A CSV read row by row, so a recording of any length can be read in bounded memory: the reader holds two
/// records and the ultrasound frames. [`import_csv`] is this over a whole file.
pub struct CsvRows<R: std::io::Read> {
    file: String,
    /// The file's head (read first, to tell binary data from text) and then the rest of it, no line over 1 MiB.
    rdr: csv::Reader<LineLimit<std::io::Chain<std::io::Cursor<Vec<u8>>, R>>>,
    names: Vec<String>,
    cols: Resolved,
    imu_cols: Vec<usize>,
    needed: usize,
    values: Vec<f64>,
    record: csv::ByteRecord,
    next: csv::ByteRecord,
    /// Whether `next` holds the next record; a read error is raised when that line's turn comes.
    next_read: std::result::Result<bool, csv::Error>,
    /// Rows read ahead to infer units, handed out before the rest of the file, and the read error that ended
    /// them, if one did.
    lookahead: std::collections::VecDeque<csv::ByteRecord>,
    lookahead_end: Option<csv::Error>,
    report: ImportReport,
    /// Data rows with a time so far (a row's time is `row_index / rate` without a time column).
    row_index: usize,
    /// The previous sample's time and line.
    previous: Option<(f64, u64)>,
    ultrasound: Vec<UltrasoundFrame>,
    done: bool,
    /// Read only each sample's time: the IMU fields are checked for presence, not parsed (a first pass over the
    /// time column).
    times_only: bool,
    /// Rows that carried an ultrasound frame.
    ultrasound_rows: usize,
    /// What the samples say about the declared units.
    plausibility: Plausibility,
}

impl<R: std::io::Read> CsvRows<R> {
    /// Read the header of `source` (named `file` in errors) and resolve its columns.
    pub fn open(file: &str, mut source: R, map: Option<&ColumnMap>) -> Result<Self> {
        let user_map = map;
        let mut head = Vec::with_capacity(HEAD_BYTES);
        (&mut source)
            .take(HEAD_BYTES as u64)
            .read_to_end(&mut head)
            .map_err(|e| Error::File {
                file: file.to_string(),
                message: e.to_string(),
            })?;
        if let Some(kind) = not_text(&head) {
            return Err(Error::File {
                file: file.to_string(),
                message: format!("this is {kind}"),
            });
        }
        let mut rdr = reader(LineLimit::new(std::io::Cursor::new(head).chain(source)));
        let (names, pending, mut deferred) = {
            let mut records = rdr.byte_records();
            header_names(file, &mut records, map.and_then(|m| m.header_rows))?
        };
        let mut lookahead = std::collections::VecDeque::new();
        let mut lookahead_end = None;
        let (map, notes) = match map {
            Some(m) if m.is_complete() => (m.clone(), Vec::new()),
            partial => {
                let detected = detect_columns(file, &names)?;
                let mut rows = Vec::new();
                if needs_data(&detected, partial) {
                    if let Some(e) = deferred.take() {
                        return Err(csv_error(file, e));
                    }
                    // Units from the data: read rows ahead, and hand them out again before the rest.
                    lookahead.extend(pending.clone());
                    let mut record = csv::ByteRecord::new();
                    while lookahead.len() < LOOKAHEAD_ROWS {
                        match rdr.read_byte_record(&mut record) {
                            Ok(true) => lookahead.push_back(record.clone()),
                            Ok(false) => break,
                            Err(e) => {
                                lookahead_end = Some(e);
                                break;
                            }
                        }
                    }
                    rows = lookahead.iter().map(|r| numbers(r, names.len())).collect();
                }
                complete(file, &names, detected, partial, &rows)?
            }
        };
        let cols = resolve(file, &names, &map, user_map)?;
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
        let report = ImportReport {
            file: file.to_string(),
            header: names.clone(),
            column_map: Some(map),
            time_column: cols.time.map(|(i, _)| names[i].clone()),
            notes,
            ..Default::default()
        };
        let mut rows = Self {
            file: file.to_string(),
            rdr,
            values: vec![0.0f64; names.len()],
            names,
            cols,
            imu_cols,
            needed,
            record: csv::ByteRecord::new(),
            next: csv::ByteRecord::new(),
            next_read: Ok(false),
            lookahead,
            lookahead_end,
            report,
            row_index: 0,
            previous: None,
            ultrasound: Vec::new(),
            done: false,
            times_only: false,
            ultrasound_rows: 0,
            plausibility: Plausibility::default(),
        };
        rows.next_read = match pending {
            _ if deferred.is_some() => Err(deferred.take().expect("checked")),
            Some(r) if rows.lookahead.is_empty() => {
                rows.next = r;
                Ok(true)
            }
            _ => rows.read_next(),
        };
        Ok(rows)
    }

    /// The next record into `self.next`: the rows read ahead first, then the file.
    fn read_next(&mut self) -> std::result::Result<bool, csv::Error> {
        next_record(
            &mut self.lookahead,
            &mut self.lookahead_end,
            &mut self.rdr,
            &mut self.next,
        )
    }

    /// Read only the samples' times from here on ([`CsvSample::imus`] stays empty, ultrasound is not kept): a
    /// first pass over a file, about twice as fast. A bad IMU number is found by the full pass.
    pub fn times_only(mut self) -> Self {
        self.times_only = true;
        self
    }

    /// IMUs per sample.
    pub fn imu_count(&self) -> usize {
        self.cols.imus.len()
    }

    /// Which sensors the file gives in raw counts.
    pub fn raw_counts(&self) -> super::RawCounts {
        self.cols.counts
    }

    /// True when the file has toe and heel proximity columns.
    pub fn has_proximity(&self) -> bool {
        self.cols.toe.is_some()
    }

    /// Read up to the next IMU sample into `out`; `false` at the end of the file. Blank lines, rows repeating the
    /// previous time and a cut-short last line are skipped and counted in the report; ultrasound frames are kept
    /// ([`CsvRows::take_ultrasound`]).
    pub fn next_sample(&mut self, out: &mut CsvSample) -> Result<bool> {
        let file = self.file.as_str();
        while !self.done {
            let has = std::mem::replace(&mut self.next_read, Ok(false));
            if !has.map_err(|e| csv_error(file, e))? {
                self.done = true;
                break;
            }
            std::mem::swap(&mut self.record, &mut self.next);
            self.next_read = next_record(
                &mut self.lookahead,
                &mut self.lookahead_end,
                &mut self.rdr,
                &mut self.next,
            );
            let record = &self.record;
            let line = record.position().map(|p| p.line()).unwrap_or(0);
            if is_blank(record) {
                self.report.blank_lines += 1;
                continue;
            }
            self.report.rows += 1;
            let is_last = matches!(self.next_read, Ok(false));
            let row = Row {
                record,
                file,
                line,
                names: &self.names,
            };
            if record.len() < self.needed {
                if is_last {
                    self.report.truncated_last_line = true;
                    self.report.warnings.push(format!(
                        "{file}:{line}: last line has {} of {} fields (cut short?); dropped",
                        record.len(),
                        self.names.len()
                    ));
                    self.done = true;
                    break;
                }
                return Err(row.error(
                    Some(record.len() + 1),
                    format!(
                        "line has {} fields, the header has {}",
                        record.len(),
                        self.names.len()
                    ),
                ));
            }
            // More fields than the header names: what they hold cannot be told (an unnamed column, or a value
            // split by a decimal comma). Empty trailing fields (a trailing delimiter) are fine.
            if let Some(extra) =
                (self.names.len()..record.len()).find(|&i| !field(record, i).is_empty())
            {
                return Err(row.error(
                    Some(extra + 1),
                    format!(
                        "line has {} fields, the header names {}: a column without a name, or a decimal \
                         comma splitting a number?",
                        record.len(),
                        self.names.len()
                    ),
                ));
            }
            let mut state = RowState {
                cols: &self.cols,
                imu_cols: &self.imu_cols,
                values: &mut self.values,
                row_index: &mut self.row_index,
                previous: self.previous,
                ultrasound: &mut self.ultrasound,
                times_only: self.times_only,
                ultrasound_rows: &mut self.ultrasound_rows,
            };
            match read_row(&row, &mut state, out)? {
                RowKind::RepeatedTime => self.report.duplicate_rows_dropped += 1,
                RowKind::UltrasoundOnly => {}
                RowKind::Sample => {
                    out.line = line;
                    self.previous = Some((out.time_s, line));
                    self.report.samples += 1;
                    if !self.times_only {
                        self.plausibility.see(&out.imus, out.line);
                    }
                    return Ok(true);
                }
            }
        }
        Ok(false)
    }

    /// Rows read so far that carried an ultrasound frame (counted in a times-only pass too).
    pub fn ultrasound_rows(&self) -> usize {
        self.ultrasound_rows
    }

    /// Receivers per ultrasound frame (0 without ultrasound columns).
    pub fn ultrasound_receivers(&self) -> usize {
        self.cols.us.as_ref().map_or(0, |(_, tof)| tof.len())
    }

    /// The ultrasound frames read so far, taken out of the reader.
    pub fn take_ultrasound(&mut self) -> Vec<UltrasoundFrame> {
        std::mem::take(&mut self.ultrasound)
    }

    /// What was read and skipped so far (the gaps and the regular clock are the caller's: they need every
    /// sample's time).
    pub fn into_report(mut self) -> ImportReport {
        let w = self
            .plausibility
            .warnings(&self.file, &self.cols, &self.names);
        self.report.warnings.extend(w);
        self.report
    }
}

/// What a row held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RowKind {
    /// An IMU sample (and maybe an ultrasound frame).
    Sample,
    /// Only an ultrasound frame.
    UltrasoundOnly,
    /// The previous sample's time again: dropped.
    RepeatedTime,
}

/// The next record into `next`: the rows read ahead first (then the error that ended them), then the file.
fn next_record<R: std::io::Read>(
    lookahead: &mut std::collections::VecDeque<csv::ByteRecord>,
    lookahead_end: &mut Option<csv::Error>,
    rdr: &mut csv::Reader<R>,
    next: &mut csv::ByteRecord,
) -> std::result::Result<bool, csv::Error> {
    if let Some(r) = lookahead.pop_front() {
        *next = r;
        return Ok(true);
    }
    match lookahead_end.take() {
        Some(e) => Err(e),
        None => rdr.read_byte_record(next),
    }
}

/// A record's first `n` fields as numbers, NaN where a field is not one (for inferring units).
fn numbers(record: &csv::ByteRecord, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| parse_f64(field(record, i)).unwrap_or(f64::NAN))
        .collect()
}

/// One data row, for reading its fields: errors name the file, the line and the column.
struct Row<'a> {
    record: &'a csv::ByteRecord,
    file: &'a str,
    line: u64,
    names: &'a [String],
}

impl Row<'_> {
    fn error(&self, column: Option<usize>, message: String) -> Error {
        Error::Parse {
            at: Location {
                file: self.file.into(),
                line: self.line,
                column,
            },
            message,
        }
    }

    /// Field `i` as a finite number, also kept in `values[i]`; `None` when it is empty.
    #[inline]
    fn number(&self, i: usize, values: &mut [f64]) -> Result<Option<f64>> {
        let raw = field(self.record, i);
        if raw.is_empty() {
            return Ok(None);
        }
        match parse_f64(raw) {
            Ok(v) if v.is_finite() => {
                values[i] = v;
                Ok(Some(v))
            }
            Ok(_) => Err(self.error(
                Some(i + 1),
                format!(
                    "`{}` is {}, not a finite number",
                    self.names[i],
                    String::from_utf8_lossy(raw)
                ),
            )),
            Err(_) => Err(self.error(
                Some(i + 1),
                format!(
                    "`{}`: expected a number, found `{}`",
                    self.names[i],
                    String::from_utf8_lossy(raw)
                ),
            )),
        }
    }

    /// Field `i`, which must hold a number.
    fn required(&self, i: usize, values: &mut [f64]) -> Result<f64> {
        self.number(i, values)?
            .ok_or_else(|| self.error(Some(i + 1), format!("`{}` is empty", self.names[i])))
    }
}

/// A number from a field's bytes. Natively fast-float2 reads the bytes as they are (no UTF-8 pass), several
/// times faster than `str::parse`; in wasm `str::parse` keeps the page's first module 18 KB smaller. Both round
/// exactly, so the values are the same bits.
#[cfg(not(target_arch = "wasm32"))]
fn parse_f64(raw: &[u8]) -> std::result::Result<f64, ()> {
    fast_float2::parse::<f64, _>(raw).map_err(|_| ())
}

#[cfg(target_arch = "wasm32")]
fn parse_f64(raw: &[u8]) -> std::result::Result<f64, ()> {
    std::str::from_utf8(raw)
        .map_err(|_| ())
        .and_then(|t| t.parse::<f64>().map_err(|_| ()))
}

/// What reading a row needs besides the row: the columns, the values buffer, and the reader's running state.
struct RowState<'a> {
    cols: &'a Resolved,
    imu_cols: &'a [usize],
    values: &'a mut [f64],
    row_index: &'a mut usize,
    /// The previous sample's time and line.
    previous: Option<(f64, u64)>,
    ultrasound: &'a mut Vec<UltrasoundFrame>,
    times_only: bool,
    ultrasound_rows: &'a mut usize,
}

/// Read one data row into `out`: its time, an ultrasound frame if it has one, then the IMU sample with its
/// proximity ranges, in SI units.
fn read_row(row: &Row, st: &mut RowState, out: &mut CsvSample) -> Result<RowKind> {
    let cols = st.cols;
    let values = &mut *st.values;
    let time_s = match (cols.time, cols.rate_hz) {
        (Some((i, to_s)), _) => row.required(i, values)? * to_s,
        (None, Some(hz)) => *st.row_index as f64 / hz,
        (None, None) => unreachable!("resolve sets one time source"),
    };
    *st.row_index += 1;
    if let Some((tx_col, _)) = &cols.us {
        if !field(row.record, *tx_col).is_empty() {
            *st.ultrasound_rows += 1;
        }
    }
    if st.times_only {
        return read_time_only(row, st, out, time_s);
    }
    // Ultrasound frame, when this row carries one.
    if let Some((tx_col, tof_cols)) = &cols.us {
        if let Some(tx) = row.number(*tx_col, values)? {
            let mut tof_us = Vec::with_capacity(tof_cols.len());
            for &c in tof_cols {
                tof_us.push(row.number(c, values)?.filter(|v| *v > 0.0));
            }
            st.ultrasound.push(UltrasoundFrame {
                time_s,
                transmitter: tx.clamp(0.0, 255.0) as u8,
                tof_us,
            });
        }
    }
    let mut present = 0;
    for &c in st.imu_cols {
        if row.number(c, values)?.is_some() {
            present += 1;
        }
    }
    if let Some(kind) = not_a_sample(row, (st.cols, st.imu_cols, st.previous), present, time_s)? {
        return Ok(kind);
    }
    let mut prox = [0.0; 2];
    for (k, c) in [cols.toe, cols.heel].iter().enumerate() {
        if let Some((i, to_m)) = c {
            prox[k] = row.required(*i, values)? * to_m;
        }
    }
    out.toe_heel_m = cols.toe.map(|_| prox);
    out.imus.clear();
    for (a, au, g, gu) in &cols.imus {
        out.imus.push((
            [values[a[0]] * au, values[a[1]] * au, values[a[2]] * au],
            [values[g[0]] * gu, values[g[1]] * gu, values[g[2]] * gu],
        ));
    }
    out.time_s = time_s;
    Ok(RowKind::Sample)
}

/// [`read_row`] for a first pass: which rows are samples, and their times; the values are not parsed.
fn read_time_only(row: &Row, st: &RowState, out: &mut CsvSample, time_s: f64) -> Result<RowKind> {
    let present = st
        .imu_cols
        .iter()
        .filter(|&&c| !field(row.record, c).is_empty())
        .count();
    if let Some(kind) = not_a_sample(row, (st.cols, st.imu_cols, st.previous), present, time_s)? {
        return Ok(kind);
    }
    out.imus.clear();
    out.time_s = time_s;
    Ok(RowKind::Sample)
}

/// What a row with `present` of its IMU fields filled, at `time_s`, is when it is not a sample: only an
/// ultrasound frame, or the previous time repeated; an error when IMU fields are missing or time goes back.
fn not_a_sample(
    row: &Row,
    (cols, imu_cols, previous): (&Resolved, &[usize], Option<(f64, u64)>),
    present: usize,
    time_s: f64,
) -> Result<Option<RowKind>> {
    if present == 0 && cols.us.is_some() {
        return Ok(Some(RowKind::UltrasoundOnly));
    }
    if present < imu_cols.len() {
        let c = imu_cols
            .iter()
            .copied()
            .find(|&c| field(row.record, c).is_empty())
            .unwrap_or(0);
        return Err(row.error(Some(c + 1), format!("`{}` is empty", row.names[c])));
    }
    if let Some((prev, previous_line)) = previous {
        if time_s == prev {
            return Ok(Some(RowKind::RepeatedTime));
        }
        if time_s < prev {
            return Err(row.error(
                cols.time.map(|t| t.0 + 1),
                format!("time goes backwards: {time_s} s after {prev} s on line {previous_line}"),
            ));
        }
    }
    Ok(None)
}

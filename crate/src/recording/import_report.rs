//! What an import did besides producing samples: rows read and dropped, gaps, the clock, the column map used,
//! warnings and notes. Filled by the CSV reader ([`super::csv_rows`]) and the separate-file reader
//! ([`super::separate_sensors`]).
use super::column_map::ColumnMap;
use serde::Serialize;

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
    /// The regular clock the samples were given, when the time column bunched around one
    /// ([`crate::recording::timing`]).
    pub regular_clock: Option<super::timing::RegularClock>,
    /// The time column's header name, when the file has one (for the sample-rate check's message).
    pub time_column: Option<String>,
    /// Human-readable notes on all of the above.
    pub warnings: Vec<String>,
    /// What was inferred or chosen where the header did not say: units read off the data, the foot tracked.
    pub notes: Vec<String>,
}

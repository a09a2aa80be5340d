//! The recording model and its file formats.
//!
//! A [`Recording`] holds time-stamped IMU samples (one or two IMUs on one foot), optional toe/heel proximity
//! ranges per IMU sample, and ultrasound frames at their own rate. Arrays are struct-of-arrays so that bulk data
//! crosses to JS as flat typed arrays.
pub mod capture;
pub mod clock_scan;
pub mod column_map;
pub mod csv_import;
pub mod csv_rows;
mod decoder;
pub mod footpath_format;
mod header_detect;
pub mod import_report;
pub mod line_limit;
mod plausibility;
pub mod protocol;
pub mod raw_counts;
pub mod separate_sensors;
pub mod sniff;
pub mod timing;
mod unit_inference;
pub mod units;

pub use column_map::{ColumnMap, ColumnRef, ImuColumns, TimeSource};
pub use csv_import::{detect_column_map, import_csv, read_header, ImportReport};
pub use footpath_format::write_footpath_csv;
pub use raw_counts::RawCounts;

use std::collections::BTreeMap;

/// Samples of one IMU, in its own body frame, in SI units.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImuStream {
    /// Specific force per sample, m/s^2, body frame.
    pub accel_in_body_mps2: Vec<[f64; 3]>,
    /// Angular rate per sample, rad/s, body frame.
    pub gyro_in_body_radps: Vec<[f64; 3]>,
}

/// Toe and heel proximity (PSD) ranges to the floor, one per IMU sample, metres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Proximity {
    /// Toe sensor range, m.
    pub toe_m: Vec<f64>,
    /// Heel sensor range, m.
    pub heel_m: Vec<f64>,
}

/// One ultrasound ranging frame (its own rate, not tied to IMU samples).
#[derive(Debug, Clone, PartialEq)]
pub struct UltrasoundFrame {
    /// Time of the transmit pulse, s, on the recording's clock.
    pub time_s: f64,
    /// Active transmitter id on the right foot (0 = front, 1 = back).
    pub transmitter: u8,
    /// One-way time of flight per receiver, µs; `None` where no echo arrived.
    pub tof_us: Vec<Option<f64>>,
}

/// A recording from one foot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    /// Free-form device metadata (`device`, `board_id`, `firmware`, `foot`, ...), kept in file order by key.
    pub metadata: BTreeMap<String, String>,
    /// Sample times, s, strictly increasing.
    pub time_s: Vec<f64>,
    /// One or two IMUs; every stream has `time_s.len()` samples.
    pub imus: Vec<ImuStream>,
    /// Optional proximity ranges, one per sample.
    pub proximity: Option<Proximity>,
    /// Ultrasound frames, sorted by time.
    pub ultrasound: Vec<UltrasoundFrame>,
}

impl Recording {
    /// Which sensors are in raw counts (from the metadata's `raw_counts`).
    pub fn raw_counts(&self) -> RawCounts {
        RawCounts::from_metadata(&self.metadata)
    }

    /// Number of IMU samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when there are no IMU samples.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Median sample interval, s (0 when fewer than two samples).
    pub fn median_dt_s(&self) -> f64 {
        median_dt_s(&self.time_s)
    }

    /// Duration from first to last sample, s.
    pub fn duration_s(&self) -> f64 {
        match (self.time_s.first(), self.time_s.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }
}

/// Median of successive differences, s.
pub fn median_dt_s(time_s: &[f64]) -> f64 {
    if time_s.len() < 2 {
        return 0.0;
    }
    let mut dts: Vec<f64> = time_s.windows(2).map(|w| w[1] - w[0]).collect();
    let mid = dts.len() / 2;
    let (_, m, _) = dts.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    *m
}

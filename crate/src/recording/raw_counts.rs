//! Raw ADC counts: a recording's accelerometer or gyroscope in the sensor's own integer units, as the board and
//! many lab loggers write them. Their scale and bias come from a calibration solved on a session in counts
//! (`calibration::calibrate_session`); tracking such a recording without one is an error, not a guess.
//!
//! A recording in counts says so in its metadata (`raw_counts: accel, gyro`), so the Footpath format keeps it.
use std::collections::BTreeMap;

/// The metadata key that marks a recording's sensors in counts.
pub const RAW_COUNTS_KEY: &str = "raw_counts";

/// Which of a recording's sensors are in raw counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RawCounts {
    /// The accelerometer (of any IMU) is in counts.
    pub accel: bool,
    /// The gyroscope (of any IMU) is in counts.
    pub gyro: bool,
}

impl RawCounts {
    /// True when either sensor is in counts.
    pub fn any(self) -> bool {
        self.accel || self.gyro
    }

    /// The sensors in counts, in words: `accelerometer and gyroscope`.
    pub fn describe(self) -> &'static str {
        match (self.accel, self.gyro) {
            (true, true) => "accelerometer and gyroscope",
            (true, false) => "accelerometer",
            (false, true) => "gyroscope",
            (false, false) => "no sensor",
        }
    }

    /// The marker in a recording's metadata (absent: SI units).
    pub fn from_metadata(metadata: &BTreeMap<String, String>) -> Self {
        let value = metadata
            .get(RAW_COUNTS_KEY)
            .map(String::as_str)
            .unwrap_or("");
        let has = |name: &str| value.split(',').any(|v| v.trim() == name);
        Self {
            accel: has("accel"),
            gyro: has("gyro"),
        }
    }

    /// Put the marker into `metadata` (or take it out when neither sensor is in counts).
    pub fn write_metadata(self, metadata: &mut BTreeMap<String, String>) {
        let parts: Vec<&str> = [("accel", self.accel), ("gyro", self.gyro)]
            .into_iter()
            .filter_map(|(n, on)| on.then_some(n))
            .collect();
        if parts.is_empty() {
            metadata.remove(RAW_COUNTS_KEY);
        } else {
            metadata.insert(RAW_COUNTS_KEY.into(), parts.join(", "));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_marker_round_trips_through_metadata() {
        for counts in [
            RawCounts::default(),
            RawCounts {
                accel: true,
                gyro: false,
            },
            RawCounts {
                accel: false,
                gyro: true,
            },
            RawCounts {
                accel: true,
                gyro: true,
            },
        ] {
            let mut m = BTreeMap::new();
            counts.write_metadata(&mut m);
            assert_eq!(RawCounts::from_metadata(&m), counts);
            assert_eq!(m.contains_key(RAW_COUNTS_KEY), counts.any());
        }
    }
}

//! The board's sensors as raw ADC counts: what its ADXL345 (full resolution, 256 counts per g) and ITG-3200
//! (14.375 counts per deg/s) put on the bus before any scaling, with a zero offset per axis as real parts have.
//! A simulated recording in counts tries the calibration of counts (`calibration::calibrate_session`) end to end.
use crate::recording::units::STANDARD_GRAVITY_MPS2;
use crate::recording::{RawCounts, Recording};

/// ADXL345 at full resolution: counts per m/s².
pub const ACCEL_COUNTS_PER_MPS2: f64 = 256.0 / STANDARD_GRAVITY_MPS2;
/// ITG-3200: counts per rad/s.
pub const GYRO_COUNTS_PER_RADPS: f64 = 14.375 * 180.0 / std::f64::consts::PI;
/// Zero offsets, counts per axis (within the datasheets' ±150 mg and ±40 deg/s).
pub const ACCEL_OFFSET_COUNTS: [f64; 3] = [12.0, -7.0, 20.0];
/// Gyro zero offsets, counts per axis.
pub const GYRO_OFFSET_COUNTS: [f64; 3] = [-31.0, 18.0, 4.0];

/// `rec` in whole counts of the board's sensors, marked as such: count = round(value · counts per unit + offset).
pub fn board_counts(rec: &Recording) -> Recording {
    let mut c = rec.clone();
    let to_counts = |v: &mut [f64; 3], per: f64, offset: [f64; 3]| {
        for axis in 0..3 {
            v[axis] = (v[axis] * per + offset[axis]).round();
        }
    };
    for imu in &mut c.imus {
        for v in &mut imu.accel_in_body_mps2 {
            to_counts(v, ACCEL_COUNTS_PER_MPS2, ACCEL_OFFSET_COUNTS);
        }
        for v in &mut imu.gyro_in_body_radps {
            to_counts(v, GYRO_COUNTS_PER_RADPS, GYRO_OFFSET_COUNTS);
        }
    }
    RawCounts {
        accel: true,
        gyro: true,
    }
    .write_metadata(&mut c.metadata);
    c
}

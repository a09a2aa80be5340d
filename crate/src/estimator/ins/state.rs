//! Named slices of the 15-element error state (Eq. 6) and its 5x5 blocks of 3x3.
use std::ops::Range;

/// Attitude error δφ, rad, nav frame (C_true = exp([δφ]×) C_est).
pub const ATT: Range<usize> = 0..3;
/// Gyro bias error δω, rad/s, body frame.
pub const GYRO_BIAS: Range<usize> = 3..6;
/// Position error δr, m, nav frame.
pub const POS: Range<usize> = 6..9;
/// Velocity error δv, m/s, nav frame.
pub const VEL: Range<usize> = 9..12;
/// Accelerometer bias error δa, m/s^2, body frame.
pub const ACCEL_BIAS: Range<usize> = 12..15;
/// Number of error states.
pub const N: usize = 15;

/// Block index of a slice (0..5), for the block-structured covariance.
pub const fn block(r: Range<usize>) -> usize {
    r.start / 3
}
/// Block index of [`ATT`].
pub const B_ATT: usize = block(ATT);
/// Block index of [`GYRO_BIAS`].
pub const B_GYRO_BIAS: usize = block(GYRO_BIAS);
/// Block index of [`POS`].
pub const B_POS: usize = block(POS);
/// Block index of [`VEL`].
pub const B_VEL: usize = block(VEL);
/// Block index of [`ACCEL_BIAS`].
pub const B_ACCEL_BIAS: usize = block(ACCEL_BIAS);

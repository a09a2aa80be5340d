//! Benchmark inputs and baselines: an hour-long input tiled from a real walk, and free strapdown integration.
use crate::calibration::ImuSamples;
use crate::estimator::ins::strapdown::attitude_from_gravity;
use crate::estimator::ins::NavState;
use nalgebra::Vector3;

/// Free strapdown integration with no filter, from the first sample's attitude: the baseline the benchmarks
/// compare the full pipeline with. Returns the final position, m.
pub fn strapdown_only(samples: &ImuSamples, gravity_mps2: f64) -> [f64; 3] {
    let Some(first) = samples.accel_in_body_mps2.first() else {
        return [0.0; 3];
    };
    let mut nav = NavState::at_rest(
        attitude_from_gravity(&Vector3::from(*first)),
        Vector3::zeros(),
    );
    for i in 1..samples.time_s.len() {
        let dt = samples.time_s[i] - samples.time_s[i - 1];
        nav.propagate(
            &Vector3::from(samples.accel_in_body_mps2[i]),
            &Vector3::from(samples.gyro_in_body_radps[i]),
            dt,
            gravity_mps2,
        );
    }
    nav.pos_in_nav_m.into()
}

/// An hour-long (or any length) 200 Hz benchmark input: the bundled demo walk's samples, relabelled at
/// `rate_hz` and repeated until `n` samples (none when `samples` is empty). Deterministic.
pub fn tiled(samples: &ImuSamples, n: usize, rate_hz: f64) -> ImuSamples {
    let m = samples.time_s.len();
    if m == 0 {
        return ImuSamples::default();
    }
    ImuSamples {
        time_s: (0..n).map(|i| i as f64 / rate_hz).collect(),
        accel_in_body_mps2: (0..n).map(|i| samples.accel_in_body_mps2[i % m]).collect(),
        gyro_in_body_radps: (0..n).map(|i| samples.gyro_in_body_radps[i % m]).collect(),
    }
}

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

/// An hour-long (or any length) benchmark input at `rate_hz`: the bundled demo walk's samples, every k-th of them
/// (k = the walk's own rate / `rate_hz`, at least 1, so the motion keeps its speed), repeated on a regular clock
/// until `n` samples (none when `samples` is empty). Deterministic. (Relabelling a 400 Hz walk at 200 Hz instead
/// halves every motion's speed against its forces: a walk no filter can follow, whose cost is not a walk's.)
pub fn tiled(samples: &ImuSamples, n: usize, rate_hz: f64) -> ImuSamples {
    let m = samples.time_s.len();
    if m == 0 {
        return ImuSamples::default();
    }
    let span_s = samples.time_s[m - 1] - samples.time_s[0];
    let own_rate_hz = if span_s > 0.0 {
        (m - 1) as f64 / span_s
    } else {
        rate_hz
    };
    let k = ((own_rate_hz / rate_hz).round() as usize).max(1);
    let kept: Vec<usize> = (0..m).step_by(k).collect();
    let m = kept.len();
    ImuSamples {
        time_s: (0..n).map(|i| i as f64 / rate_hz).collect(),
        accel_in_body_mps2: (0..n)
            .map(|i| samples.accel_in_body_mps2[kept[i % m]])
            .collect(),
        gyro_in_body_radps: (0..n)
            .map(|i| samples.gyro_in_body_radps[kept[i % m]])
            .collect(),
    }
}

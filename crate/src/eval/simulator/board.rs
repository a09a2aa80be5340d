//! What the seed board adds to its sensors beyond white noise, bias and calibration residuals (issue 28): bias
//! drift as the board warms, the ATmega's sample clock and stamp jitter, and the heel strike's shock and mount
//! flex. Drawn from streams of their own, so the `ideal` model's draws are unchanged.
use super::imu::{normal, normal3, ImuModel};
use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;

/// Ringing frequency of the shoe mount after a heel strike, Hz.
pub const RING_HZ: f64 = 35.0;
/// Decay time of that ringing, s.
pub const RING_DECAY_S: f64 = 0.012;

/// The board's own errors for one IMU on one walk, as signals on the sample grid.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardSignals {
    /// The true sample interval, s (the nominal one times 1 + the clock error).
    pub dt_s: f64,
    /// Accelerometer bias drift from warming, m/s² per s (a ramp from t = 0).
    pub accel_drift_mps2_per_s: Vector3<f64>,
    /// Gyro bias drift from warming, rad/s per s.
    pub gyro_drift_radps_per_s: Vector3<f64>,
    /// Specific force the mount's ringing adds, body frame, m/s², per sample.
    pub shock_mps2: Vec<Vector3<f64>>,
    /// Tilt of the board on its mount, body frame, rad, per sample (small-angle rotation vector).
    pub flex_rad: Vec<Vector3<f64>>,
    /// Rate of that tilt, rad/s, per sample.
    pub flex_rate_radps: Vec<Vector3<f64>>,
}

impl BoardSignals {
    /// Draw the board signals for `n` samples `dt_s` apart with heel strikes at `heel_strikes_s`.
    pub fn draw(
        model: &ImuModel,
        heel_strikes_s: &[f64],
        n: usize,
        dt_s: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let accel_drift_mps2_per_s = normal3(rng, model.accel_bias_drift_std_mps2_per_s);
        let gyro_drift_radps_per_s = normal3(rng, model.gyro_bias_drift_std_radps_per_s);
        let mut shock_mps2 = vec![Vector3::zeros(); n];
        let mut flex_rad = vec![Vector3::zeros(); n];
        let mut flex_rate_radps = vec![Vector3::zeros(); n];
        let omega = 2.0 * std::f64::consts::PI * RING_HZ;
        let ring_samples = (6.0 * RING_DECAY_S / dt_s).ceil() as usize;
        for &t0 in heel_strikes_s.iter().filter(|t| t.is_finite()) {
            // Each strike rings with its own amplitude, mostly along the sole's normal (z) and forward (x), and
            // tilts the board mostly in pitch (y).
            let shock = Vector3::new(0.5 * normal(rng), 0.25 * normal(rng), normal(rng))
                * model.heel_strike_shock_mps2;
            let tilt = Vector3::new(0.3 * normal(rng), normal(rng), 0.3 * normal(rng))
                * model.mount_flex_rad;
            let first = (t0 / dt_s).ceil().max(0.0) as usize;
            for k in first..(first + ring_samples).min(n) {
                // x(t) = e^{−t/τ} sin(ω t): the mount's ringing, zero at the strike and after it.
                let t = k as f64 * dt_s - t0;
                let decay = (-t / RING_DECAY_S).exp();
                let (s, c) = (omega * t).sin_cos();
                shock_mps2[k] += shock * decay * s;
                flex_rad[k] += tilt * decay * s;
                // dx/dt = e^{−t/τ} (ω cos ωt − sin ωt / τ)
                flex_rate_radps[k] += tilt * decay * (omega * c - s / RING_DECAY_S);
            }
        }
        Self {
            dt_s,
            accel_drift_mps2_per_s,
            gyro_drift_radps_per_s,
            shock_mps2,
            flex_rad,
            flex_rate_radps,
        }
    }
}

/// The board's sample clock against the nominal rate: the true interval is (1 + error) times the nominal one.
pub fn clock_error(model: &ImuModel, rng: &mut impl Rng) -> f64 {
    (normal(rng) * model.sample_clock_error_std).clamp(-0.2, 0.2)
}

/// Recorded time stamps: the nominal grid, each stamp late by |jitter| (the read happens after the sample),
/// kept increasing.
pub fn stamps(n: usize, dt_s: f64, jitter_std_s: f64, rng: &mut impl Rng) -> Vec<f64> {
    let cap = 0.4 * dt_s;
    (0..n)
        .map(|k| {
            let late = if jitter_std_s > 0.0 {
                (normal(rng) * jitter_std_s).abs().min(cap)
            } else {
                0.0
            };
            k as f64 * dt_s + late
        })
        .collect()
}

/// The board's attitude on the shoe: foot_from_board, the model's yaw with a tilt drawn per walk (yaw, then
/// pitch, then roll).
pub fn mount(model: &ImuModel, rng: &mut impl Rng) -> UnitQuaternion<f64> {
    let yaw = model.mount_yaw_rad;
    let pitch = normal(rng) * model.mount_tilt_std_rad;
    let roll = normal(rng) * model.mount_tilt_std_rad;
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

//! One IMU's measured samples: the ideal motion at its lever arm, the board's own signals, the device's errors,
//! noise, quantisation to counts and saturation.
use super::board::BoardSignals;
use super::imu::{normal3, ImuErrors, ImuModel};
use nalgebra::Vector3;
use rand::Rng;

fn quantise(v: f64, lsb: f64, range: f64) -> f64 {
    (v.clamp(-range, range) / lsb).round() * lsb
}

/// One IMU's measured samples from the ideal body motion: lever arm (sign ±1), the board's own signals
/// (`board`), errors, noise, quantisation to counts and saturation. With `ideal`, only the lever arm applies.
#[allow(clippy::too_many_arguments)]
pub fn measure(
    model: &ImuModel,
    errors: &ImuErrors,
    arm_sign: f64,
    accel_at_origin: &[Vector3<f64>],
    gyro: &[Vector3<f64>],
    board: Option<&BoardSignals>,
    ideal: bool,
    rng: &mut impl Rng,
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let n = gyro.len();
    let dt = board.map_or(1.0 / model.sample_rate_hz, |b| b.dt_s);
    let arm = Vector3::from(model.lever_arm_m) * arm_sign;
    let noise_scale = (model.sample_rate_hz / 100.0).sqrt();
    let accel_noise =
        Vector3::from(model.accel_noise_counts_at_100hz) * noise_scale * model.accel_lsb_mps2;
    let mut bias = errors.gyro_bias_radps;
    let flat_specific_force = Vector3::new(0.0, 0.0, 9.80665);
    let mut accel_out = Vec::with_capacity(n);
    let mut gyro_out = Vec::with_capacity(n);
    for k in 0..n {
        let w = gyro[k];
        let alpha = if k == 0 || k + 1 == n {
            Vector3::zeros()
        } else {
            (gyro[k + 1] - gyro[k - 1]) / (2.0 * dt)
        };
        let mut f = accel_at_origin[k] + alpha.cross(&arm) + w.cross(&w.cross(&arm));
        if ideal {
            accel_out.push(f.into());
            gyro_out.push(w.into());
            continue;
        }
        let mut w = w;
        let mut drift = (Vector3::zeros(), Vector3::zeros());
        if let Some(b) = board {
            // The board tilted by θ on its mount sees f_b = f − θ × f + shock and ω_b = ω + dθ/dt.
            f += b.shock_mps2[k] - b.flex_rad[k].cross(&f);
            w += b.flex_rate_radps[k];
            let t = k as f64 * dt;
            drift = (b.accel_drift_mps2_per_s * t, b.gyro_drift_radps_per_s * t);
        }
        let f_meas = f
            + errors.accel_scale * f
            + errors.accel_bias_mps2
            + drift.0
            + accel_noise.component_mul(&normal3(rng, 1.0));
        bias += normal3(rng, model.gyro_bias_walk_std * dt.sqrt());
        let w_meas = w
            + errors.gyro_scale * w
            + errors.gyro_g_sensitivity * (f - flat_specific_force)
            + bias
            + drift.1
            + normal3(rng, model.gyro_noise_std_radps);
        accel_out.push(
            f_meas
                .map(|v| quantise(v, model.accel_lsb_mps2, model.accel_range_mps2))
                .into(),
        );
        gyro_out.push(
            w_meas
                .map(|v| quantise(v, model.gyro_lsb_radps, model.gyro_range_radps))
                .into(),
        );
    }
    (accel_out, gyro_out)
}

//! Equipment-free calibration (§2.1): the accelerometer from static poses (Eq. 3, [`super::accel`]), the
//! gyroscope bias from rest and its E_ω from the rotations between poses (Eq. 5, [`super::gyro`]), each by
//! Levenberg–Marquardt; this file runs them per IMU and per session.
//!
//! Parametrisation of E_a: upper triangular (6 values) with the bias (3). Eq. 3 only sees |E_a (a − b)|, which
//! any rotation R leaves unchanged (|R E_a v| = |E_a v|), so a full 3×3 E_a has three directions the data
//! cannot fix and singular normal equations. Every E_a factors as R·U (QR) with U upper triangular, so U is the
//! one identifiable representative: the calibrated x axis lies along the sensor's x axis, and y in its x-y
//! plane. With 6 to 8 distinct orientations a diagonal E_a (scale only) is solved instead, since 9 unknowns
//! need 9 equations. E_ω is a full 3×3: gravity directions in the calibrated accelerometer frame fix its
//! rotation, so it also aligns the gyroscope with the accelerometer.
use super::gyro::{gravity_error_deg, integrate};
use super::report::{ImuReport, Parameter, SessionCalibration};
use super::segment::{segment, Segmentation};
use super::settings::CalibrationSettings;
use super::{accel, gyro};
use super::{CalibrationFile, ImuCalibration, CALIBRATION_VERSION};
use crate::error::setting;
use crate::recording::Recording;
use crate::Result;
use nalgebra::Matrix3;

fn calibrate_imu(
    imu: usize,
    accel: &[[f64; 3]],
    gyro: &[[f64; 3]],
    rate_hz: f64,
    seg: &Segmentation,
    settings: &CalibrationSettings,
) -> Result<(ImuCalibration, ImuReport)> {
    let mut warnings = Vec::new();
    // Accelerometer, Eq. 3.
    accel::check_poses(accel, seg, settings.gravity_mps2)?;
    let fit = accel::solve(accel, seg, settings, &mut warnings)?;
    // Gyroscope: the bias from rest, E_ω from the rotations, Eq. 5.
    let (bg, bias_std) = gyro::rest_bias(gyro, seg);
    let (rotations, mut reports) =
        gyro::rotations(gyro, seg, &fit, rate_hz, settings, &mut warnings);
    gyro::check_rotations(&reports, settings)?;
    let gyro::GyroFit {
        eg,
        estimated: gyro_scale_estimated,
        stds: gstds,
    } = gyro::solve(&rotations, &reports, &mut warnings);
    let accel::AccelFit {
        ea,
        ba,
        triangular,
        parameters: accel_parameters,
        poses,
        rms_percent: accel_rms_percent,
        ..
    } = fit;
    let mut gyro_parameters = Vec::new();
    if gyro_scale_estimated {
        for r in 0..3 {
            for c in 0..3 {
                gyro_parameters.push(Parameter {
                    name: format!("E_w[{r}][{c}]"),
                    value: eg[(r, c)],
                    std: gstds[3 * r + c],
                });
            }
        }
    }
    for axis in 0..3 {
        gyro_parameters.push(Parameter {
            name: format!("b_w[{axis}] (rad/s)"),
            value: bg[axis],
            std: bias_std,
        });
    }
    let dt = 1.0 / rate_hz;
    let (mut k_used, mut sq) = (0usize, 0.0);
    // Every motion's error and angle with the final calibration.
    for (r, d) in reports.iter_mut().zip(&rotations) {
        let e = gravity_error_deg(d, &eg);
        r.error_after_deg = e;
        r.angle_deg = integrate(&d.gyro, &eg, dt).angle().to_degrees();
        if r.used {
            k_used += 1;
            sq += e * e;
        }
    }
    let gyro_rms_deg = (sq / k_used.max(1) as f64).sqrt();
    let rows = |m: Matrix3<f64>| [0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]]);
    Ok((
        ImuCalibration {
            imu,
            accel_correction: rows(ea),
            accel_bias_mps2: ba.into(),
            gyro_correction: rows(eg),
            gyro_bias_radps: bg.into(),
            residuals: Some(super::Residuals {
                accel_model: if triangular {
                    "upper-triangular"
                } else {
                    "diagonal"
                }
                .into(),
                gyro_scale_estimated,
                accel_pose_error_percent: poses.iter().map(|p| p.error_after_percent).collect(),
                gyro_rotation_error_deg: reports.iter().map(|r| r.error_after_deg).collect(),
                accel_rms_percent,
                gyro_rms_deg,
            }),
        },
        ImuReport {
            imu,
            accel_model: if triangular {
                "upper-triangular"
            } else {
                "diagonal"
            }
            .into(),
            distinct_orientations: seg.distinct_orientations,
            poses,
            rotations: reports,
            accel_parameters,
            gyro_parameters,
            gyro_scale_estimated,
            accel_rms_percent,
            gyro_rms_deg,
            warnings,
        },
    ))
}

/// Calibrate every IMU of a session recording. The session is segmented on IMU 0 (the IMUs share the board).
pub fn calibrate_session(
    rec: &Recording,
    settings: &CalibrationSettings,
) -> Result<SessionCalibration> {
    settings.validate()?;
    if rec.imus.is_empty() {
        return Err(setting("recording.imus", "the session has no IMU"));
    }
    for (k, imu) in rec.imus.iter().enumerate() {
        for (what, x) in [
            ("accelerometer", &imu.accel_in_body_mps2),
            ("gyro", &imu.gyro_in_body_radps),
        ] {
            if let Some(i) = x.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
                return Err(setting(
                    "calibration.session",
                    format!("IMU {k} {what}, sample {i}: not a finite number"),
                ));
            }
        }
    }
    let dt = rec.median_dt_s();
    if dt.is_nan() || dt <= 0.0 {
        return Err(setting(
            "calibration.session",
            "the session needs at least two samples",
        ));
    }
    let rate = 1.0 / dt;
    let first = &rec.imus[0];
    let seg = segment(
        &first.accel_in_body_mps2,
        &first.gyro_in_body_radps,
        rate,
        &settings.segment,
    )?;
    let mut imus = Vec::new();
    let mut reports = Vec::new();
    for (k, imu) in rec.imus.iter().enumerate() {
        let (c, r) = calibrate_imu(
            k,
            &imu.accel_in_body_mps2,
            &imu.gyro_in_body_radps,
            rate,
            &seg,
            settings,
        )?;
        imus.push(c);
        reports.push(r);
    }
    Ok(SessionCalibration {
        file: CalibrationFile {
            version: CALIBRATION_VERSION,
            device: rec.metadata.get("device").cloned().unwrap_or_default(),
            date: String::new(),
            units: super::Units::default(),
            imus,
        },
        reports,
        segmentation: seg,
    })
}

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
    let counts = rec.raw_counts();
    for (k, imu) in rec.imus.iter().enumerate() {
        let (accel, gyro) = (&imu.accel_in_body_mps2, &imu.gyro_in_body_radps);
        // Counts: one scale per sensor first (super::counts), so the solver starts near the answer.
        let k_a = match counts.accel {
            true => super::counts::accel_scale(accel, &seg, settings.gravity_mps2)?,
            false => 1.0,
        };
        let k_g = match counts.gyro {
            true => super::counts::gyro_scale(gyro, accel, &seg, rate)?,
            false => 1.0,
        };
        let scaled = |x: &[[f64; 3]], k: f64| -> Vec<[f64; 3]> {
            x.iter().map(|v| v.map(|c| c * k)).collect()
        };
        let (mut c, mut r) = if counts.any() {
            calibrate_imu(
                k,
                &scaled(accel, k_a),
                &scaled(gyro, k_g),
                rate,
                &seg,
                settings,
            )?
        } else {
            calibrate_imu(k, accel, gyro, rate, &seg, settings)?
        };
        fold_count_scales(&mut c, &mut r, counts, k_a, k_g);
        imus.push(c);
        reports.push(r);
    }
    Ok(SessionCalibration {
        file: CalibrationFile {
            version: CALIBRATION_VERSION,
            device: rec.metadata.get("device").cloned().unwrap_or_default(),
            date: String::new(),
            units: super::Units::of(counts),
            imus,
        },
        reports,
        segmentation: seg,
    })
}

/// A session in counts was solved on its scaled copy: fold the scales back in, so the file maps counts to SI
/// (E' = k E, b' = b / k), and say what was found.
fn fold_count_scales(
    c: &mut ImuCalibration,
    r: &mut ImuReport,
    counts: crate::recording::RawCounts,
    k_a: f64,
    k_g: f64,
) {
    let fold = |e: &mut [[f64; 3]; 3], b: &mut [f64; 3], k: f64| {
        e.iter_mut().flatten().for_each(|v| *v *= k);
        b.iter_mut().for_each(|v| *v /= k);
    };
    let parameters = |ps: &mut Vec<Parameter>, k: f64, unit: &str| {
        for p in ps {
            let f = if p.name.starts_with("b_") { 1.0 / k } else { k };
            p.value *= f;
            p.std = p.std.map(|s| s * f);
            p.name = p.name.replace(unit, "(counts)");
        }
    };
    // Counts per unit along the axes, from the folded E's diagonal: what the sensor's datasheet calls its scale.
    let per_unit = |e: &[[f64; 3]; 3]| 3.0 / (e[0][0] + e[1][1] + e[2][2]);
    if counts.accel {
        fold(&mut c.accel_correction, &mut c.accel_bias_mps2, k_a);
        parameters(&mut r.accel_parameters, k_a, "(m/s^2)");
        r.warnings.push(format!(
            "accelerometer in counts: 1 g reads about {:.1} counts; the calibration turns counts into m/s²",
            9.80665 * per_unit(&c.accel_correction)
        ));
    }
    if counts.gyro {
        fold(&mut c.gyro_correction, &mut c.gyro_bias_radps, k_g);
        parameters(&mut r.gyro_parameters, k_g, "(rad/s)");
        if !r.gyro_scale_estimated {
            // E_ω = I on the scaled session is k_g I in counts: estimated from the turns all the same.
            r.gyro_parameters.insert(
                0,
                Parameter {
                    name: "E_w scale (rad/s per count)".into(),
                    value: k_g,
                    std: None,
                },
            );
        }
        r.warnings.push(format!(
            "gyroscope in counts: 1 deg/s reads about {:.2} counts; the calibration turns counts into rad/s",
            std::f64::consts::PI / 180.0 * per_unit(&c.gyro_correction)
        ));
    }
}

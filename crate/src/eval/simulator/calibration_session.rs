//! A simulated calibration session (§2.1): the board held still in `poses` orientations, turned about 180°
//! between them, with the uncalibrated (raw) sensor of the same device as a walk with
//! the same seed. The truth is the calibration that undoes the device's errors, and the segment boundaries.
use super::imu;
use super::scene::SensorSettings;
use crate::calibration::CalibrationFile;
use crate::error::setting;
use crate::recording::{ImuStream, Recording};
use crate::Result;
use nalgebra::{Unit, UnitQuaternion, Vector3};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Session settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationSessionSettings {
    /// Static orientations, the first one included (24 spread them well enough for 0.1 % scale; 12 often not).
    pub poses: usize,
    /// Rest at the first pose, s (the gyro bias comes from it).
    pub first_hold_s: f64,
    /// Rest at every later pose, s.
    pub hold_s: f64,
    /// Duration of each rotation, s.
    pub rotation_s: f64,
    /// Nominal rotation angle, deg.
    pub rotation_deg: f64,
    /// Variation of the angle, 1-sigma, deg.
    pub rotation_std_deg: f64,
}

impl Default for CalibrationSessionSettings {
    fn default() -> Self {
        Self {
            poses: 24,
            first_hold_s: 5.0,
            hold_s: 3.0,
            rotation_s: 2.0,
            rotation_deg: 180.0,
            rotation_std_deg: 15.0,
        }
    }
}

/// What a segment of the session is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SegmentKind {
    /// Held still.
    Static,
    /// Turning.
    Rotation,
}

/// A segment: kind and its first and last sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    /// Static or rotation.
    pub kind: SegmentKind,
    /// First sample.
    pub first: usize,
    /// Last sample.
    pub last: usize,
}

/// A simulated session with its truth.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationSession {
    /// Raw IMU samples (accelerometer in m/s^2 and gyro in rad/s at the nominal scale factors).
    pub recording: Recording,
    /// The calibration that undoes the device's errors, per IMU.
    pub truth: CalibrationFile,
    /// True segments, in time order.
    pub segments: Vec<Segment>,
    /// True rotation angle of each rotation, deg.
    pub rotation_angles_deg: Vec<f64>,
}

impl CalibrationSessionSettings {
    /// Check every setting, naming the one that is wrong.
    pub fn validate(&self) -> Result<()> {
        let session = self;
        if !(2..=100).contains(&session.poses) {
            return Err(setting("session.poses", "must be 2 to 100"));
        }
        for (name, v) in [
            ("first_hold_s", session.first_hold_s),
            ("hold_s", session.hold_s),
            ("rotation_s", session.rotation_s),
        ] {
            if !(v.is_finite() && (0.2..=600.0).contains(&v)) {
                return Err(setting(&format!("session.{name}"), "must be 0.2 to 600 s"));
            }
        }
        if !(session.rotation_deg.is_finite()
            && session.rotation_std_deg.is_finite()
            && session.rotation_std_deg >= 0.0)
        {
            return Err(setting("session.rotation_deg", "must be finite"));
        }
        Ok(())
    }
}

/// Simulate a session for the device of `seed` (sensor models from `sensors`; the output is forced to raw).
pub fn simulate_calibration_session(
    session: &CalibrationSessionSettings,
    sensors: &SensorSettings,
    seed: u64,
) -> Result<CalibrationSession> {
    session.validate()?;
    let mut model = sensors.imu.clone();
    model.output = imu::ImuOutput::Raw;
    model.validate()?;
    let rate = model.sample_rate_hz;
    let dt = 1.0 / rate;
    let mut rng = super::rng(seed, 50);

    // Orientation keyframes: each rotation turns by about `rotation_deg`.
    let mut attitude = Vec::new();
    let mut segments = Vec::new();
    let mut angles = Vec::new();
    let mut c = UnitQuaternion::identity();
    let push_hold = |attitude: &mut Vec<UnitQuaternion<f64>>,
                     segments: &mut Vec<Segment>,
                     c: UnitQuaternion<f64>,
                     seconds: f64| {
        let first = attitude.len();
        let n = (seconds * rate).round() as usize;
        attitude.extend(std::iter::repeat_n(c, n));
        segments.push(Segment {
            kind: SegmentKind::Static,
            first,
            last: attitude.len() - 1,
        });
    };
    push_hold(&mut attitude, &mut segments, c, session.first_hold_s);
    for _ in 1..session.poses {
        // A random azimuth and an elevation within ±60°: the hand re-grips the board between turns. About a
        // horizontal axis, 180° would only flip gravity's sign in the body frame; the elevation gives new
        // orientations.
        let azimuth = rng.random::<f64>() * std::f64::consts::TAU;
        let elevation = (rng.random::<f64>() * 2.0 - 1.0) * 60f64.to_radians();
        let axis = Unit::new_normalize(Vector3::new(
            azimuth.cos() * elevation.cos(),
            azimuth.sin() * elevation.cos(),
            elevation.sin(),
        ));
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        let gauss: f64 = rng.sample(rand_distr::StandardNormal);
        let angle = sign
            * (session.rotation_deg + session.rotation_std_deg * gauss.clamp(-3.0, 3.0))
                .to_radians();
        angles.push(angle.abs().to_degrees());
        let n = (session.rotation_s * rate).round() as usize;
        let first = attitude.len();
        for k in 1..=n {
            let u = k as f64 / n as f64;
            // Minimum-jerk angle profile: 10u³ − 15u⁴ + 6u⁵.
            let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
            attitude.push(UnitQuaternion::from_axis_angle(&axis, angle * s) * c);
        }
        segments.push(Segment {
            kind: SegmentKind::Rotation,
            first,
            last: attitude.len() - 1,
        });
        c = UnitQuaternion::from_axis_angle(&axis, angle) * c;
        push_hold(&mut attitude, &mut segments, c, session.hold_s);
    }
    let n = attitude.len();
    let pos = vec![Vector3::zeros(); n];
    let (accel, gyro) = imu::ideal_body_motion(&pos, &attitude, dt, sensors.gravity_mps2);
    let mut imus = Vec::new();
    let mut truth = Vec::new();
    for k in 0..sensors.imu_count {
        let mut r = super::rng(seed, 10 + k as u64);
        let errors = super::device_errors(&model, false, seed, k, &mut r);
        // The board turns about the IMUs' midpoint, so each IMU sees its lever arm.
        let arm_sign = match (sensors.imu_count, k) {
            (1, _) => 0.0,
            (_, 0) => 1.0,
            _ => -1.0,
        };
        let (a, g) = super::measure::measure(
            &model, &errors, arm_sign, &accel, &gyro, None, false, &mut r,
        );
        imus.push(ImuStream {
            accel_in_body_mps2: a,
            gyro_in_body_radps: g,
        });
        truth.push(errors.true_calibration(k));
    }
    let mut recording = Recording {
        time_s: (0..n).map(|i| i as f64 * dt).collect(),
        imus,
        ..Default::default()
    };
    recording
        .metadata
        .insert("device".into(), "footpath simulator".into());
    recording
        .metadata
        .insert("session".into(), "calibration".into());
    recording.metadata.insert("seed".into(), seed.to_string());
    recording.metadata.insert(
        "imu".into(),
        format!("{} x ADXL345 + ITG-3200 (raw)", sensors.imu_count),
    );
    Ok(CalibrationSession {
        recording,
        truth: CalibrationFile {
            version: crate::calibration::CALIBRATION_VERSION,
            device: format!("footpath simulator, seed {seed}"),
            date: String::new(),
            units: Default::default(),
            imus: truth,
        },
        segments,
        rotation_angles_deg: angles,
    })
}

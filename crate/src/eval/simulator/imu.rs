//! The IMU model: two ADXL345 accelerometers and two ITG-3200 gyroscopes on the left foot.
//!
//! The ideal specific force and angular rate come from the true poses by inverting the tracker's own
//! discretisation (`NavState::propagate`), so that noise-free samples integrate back to the true path exactly:
//!   C_{k-1} f_k = (r_{k+1} − 2 r_k + r_{k−1}) / dt² − g,   ω_k = log(C_{k−1}ᵀ C_k) / dt.
//! Each IMU sits at a lever arm from the body origin and sees f + α × r + ω × (ω × r); the two arms are
//! opposite, so their average is the origin's specific force.
use crate::error::setting;
use crate::Result;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Error model of one accelerometer + gyroscope pair, as calibrated (§2.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuModel {
    /// Which model the unset fields come from: `ideal` (white noise, quantisation and the paper's calibration
    /// residuals only: the defaults below) or `seed-board` (that, plus the board's drift, clock, jitter, shock and
    /// flex, fitted to the paper's Tables 1 and 2: `ImuModel::seed_board`, docs/SCENES.md).
    pub model: ImuModelKind,
    /// Sample rate, Hz (ADXL345 ODR and ITG-3200 rate divider both allow 100 and 200 Hz).
    pub sample_rate_hz: f64,
    /// ADXL345 full-resolution scale factor, m/s^2 per count (datasheet: 3.9 mg/LSB typ).
    pub accel_lsb_mps2: f64,
    /// ADXL345 range, m/s^2 (±16 g in full resolution).
    pub accel_range_mps2: f64,
    /// ADXL345 noise, 1-sigma per sample, counts, x/y/z at 100 Hz ODR (datasheet: 0.75, 0.75, 1.1 LSB rms);
    /// scaled by sqrt(rate / 100 Hz).
    pub accel_noise_counts_at_100hz: [f64; 3],
    /// Residual scale and misalignment after calibration, 1-sigma per element of E − I (paper §2.4: 0.265 %).
    pub accel_scale_error_std: f64,
    /// Residual accelerometer bias after calibration, 1-sigma per axis, m/s^2 (0.265 % of g).
    pub accel_bias_std_mps2: f64,
    /// ITG-3200 scale factor, rad/s per count (datasheet: 14.375 LSB per °/s).
    pub gyro_lsb_radps: f64,
    /// ITG-3200 range, rad/s (±2000 °/s).
    pub gyro_range_radps: f64,
    /// ITG-3200 total noise, 1-sigma per sample, rad/s (datasheet: 0.38 °/s rms at 100 Hz bandwidth).
    pub gyro_noise_std_radps: f64,
    /// Residual gyro scale and misalignment after calibration, 1-sigma per element (paper §2.4: 1 %).
    pub gyro_scale_error_std: f64,
    /// ITG-3200 linear acceleration sensitivity, 1-sigma per element, rad/s per m/s^2 (datasheet: 0.1 °/s/g).
    /// The rest calibration with the foot flat absorbs its static part, so it acts on f − (0, 0, g).
    pub gyro_g_sensitivity_std: f64,
    /// Residual gyro bias after the rest calibration, 1-sigma per axis, rad/s.
    pub gyro_bias_std_radps: f64,
    /// Gyro bias random walk, 1-sigma per sqrt(s), rad/s/sqrt(s).
    pub gyro_bias_walk_std: f64,
    /// Gyro bias drift as the board warms after the rest calibration, 1-sigma per axis, rad/s per s (ITG-3200:
    /// zero-rate output drifts ±40 °/s over 125 °C, about 0.3 °/s/°C; at 1 °C a minute, 0.005 °/s per s).
    pub gyro_bias_drift_std_radps_per_s: f64,
    /// Accelerometer bias drift as the board warms, 1-sigma per axis, m/s² per s (ADXL345: 0.8 mg/°C x/y,
    /// 4.5 mg/°C z; at 1 °C a minute, about 0.0004 m/s² per s).
    pub accel_bias_drift_std_mps2_per_s: f64,
    /// The board's sample clock against its nominal rate, 1-sigma fraction (the ATmega328P's ceramic resonator:
    /// ±0.5 %). The recording's stamps keep the nominal rate.
    pub sample_clock_error_std: f64,
    /// Each stamp is late by |N(0, σ)|, σ in s (the I²C read after the sample; at most 0.4 of an interval).
    pub stamp_jitter_std_s: f64,
    /// Heel-strike shock: 1-sigma peak of the mount's ringing along the sole's normal, m/s² (a 35 Hz ring decaying
    /// in 12 ms, `board.rs`).
    pub heel_strike_shock_mps2: f64,
    /// Mount flex at heel strike: 1-sigma peak pitch of the board on the shoe, rad, ringing with the shock.
    pub mount_flex_rad: f64,
    /// The board's yaw on the shoe against the foot's long axis, rad: one board strapped once, the same in
    /// every trial (set by eye; a prior of ±10°). The tracked path does not see it; a heading taken from the
    /// sensor frame does (§3.1's alignment).
    pub mount_yaw_rad: f64,
    /// What the walker knows of that yaw, 1-sigma, rad: the particle filter's start heading spread in the eval
    /// gets it (the board set by eye: 10°).
    pub mount_yaw_prior_std_rad: f64,
    /// The board's roll and pitch on the shoe, 1-sigma each, rad (the rest levelling absorbs them).
    pub mount_tilt_std_rad: f64,
    /// Lever arm of IMU 0 from the body origin, m, body frame (IMU 1 sits at the opposite arm).
    pub lever_arm_m: [f64; 3],
    /// What the recording holds: `calibrated` (the residual errors above) or `raw` (the uncalibrated sensor
    /// below, the same device for the same seed in walks and calibration sessions).
    pub output: ImuOutput,
    /// Uncalibrated accelerometer scale error, 1-sigma per axis (ADXL345: 3.5–4.3 mg/LSB, so about 3 %).
    pub raw_accel_scale_std: f64,
    /// Uncalibrated accelerometer cross-axis coupling, 1-sigma per element (ADXL345: ±1 %).
    pub raw_accel_cross_axis_std: f64,
    /// Uncalibrated accelerometer zero-g offset, 1-sigma per axis, m/s^2 (ADXL345: ±40 mg x/y, ±80 mg z).
    pub raw_accel_bias_std_mps2: [f64; 3],
    /// Uncalibrated gyro scale error, 1-sigma per axis (ITG-3200: ±6 %).
    pub raw_gyro_scale_std: f64,
    /// Uncalibrated gyro cross-axis coupling, 1-sigma per element (ITG-3200: ±2 %).
    pub raw_gyro_cross_axis_std: f64,
    /// Uncalibrated gyro zero-rate offset, 1-sigma per axis, rad/s (ITG-3200: ±40 °/s).
    pub raw_gyro_bias_std_radps: f64,
}

/// Where an `ImuModel`'s unset fields come from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ImuModelKind {
    /// White noise, quantisation, range and the paper's calibration residuals (the simulator before issue 28).
    #[default]
    Ideal,
    /// The seed board as the paper's hardware errs: `ImuModel::seed_board`.
    SeedBoard,
}

impl std::str::FromStr for ImuModelKind {
    type Err = String;
    /// The names scenes use: `ideal`, `seed-board`.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "ideal" => Ok(Self::Ideal),
            "seed-board" => Ok(Self::SeedBoard),
            _ => Err(format!(
                "unknown IMU model `{s}` (expected `ideal` or `seed-board`)"
            )),
        }
    }
}

/// Which errors the simulated IMU output carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ImuOutput {
    /// After the §2.1 calibration: the paper's residual errors.
    Calibrated,
    /// Before any calibration: the datasheet's tolerances.
    Raw,
}

impl Default for ImuModel {
    fn default() -> Self {
        let g = 9.80665;
        Self {
            model: ImuModelKind::Ideal,
            sample_rate_hz: 200.0,
            accel_lsb_mps2: 0.0039 * g,
            accel_range_mps2: 16.0 * g,
            accel_noise_counts_at_100hz: [0.75, 0.75, 1.1],
            accel_scale_error_std: 0.00265,
            accel_bias_std_mps2: 0.00265 * g,
            gyro_lsb_radps: (1.0f64 / 14.375).to_radians(),
            gyro_range_radps: 2000f64.to_radians(),
            gyro_noise_std_radps: 0.38f64.to_radians(),
            gyro_scale_error_std: 0.01,
            gyro_g_sensitivity_std: 0.1f64.to_radians() / g,
            gyro_bias_std_radps: 0.02f64.to_radians(),
            gyro_bias_walk_std: 0.002f64.to_radians(),
            gyro_bias_drift_std_radps_per_s: 0.0,
            accel_bias_drift_std_mps2_per_s: 0.0,
            sample_clock_error_std: 0.0,
            stamp_jitter_std_s: 0.0,
            heel_strike_shock_mps2: 0.0,
            mount_flex_rad: 0.0,
            mount_yaw_rad: 0.0,
            mount_yaw_prior_std_rad: 0.0,
            mount_tilt_std_rad: 0.0,
            lever_arm_m: [0.0, 0.015, 0.0],
            output: ImuOutput::Calibrated,
            raw_accel_scale_std: 0.03,
            raw_accel_cross_axis_std: 0.01,
            raw_accel_bias_std_mps2: [0.015 * g, 0.015 * g, 0.027 * g],
            raw_gyro_scale_std: 0.02,
            raw_gyro_cross_axis_std: 0.007,
            raw_gyro_bias_std_radps: 10f64.to_radians(),
        }
    }
}

impl ImuModel {
    /// The seed board (issue 28): the datasheets' drift, clock and jitter, and the heel strike's shock and flex,
    /// with the free magnitudes fitted to the paper's Tables 1 and 2 (docs/RESULTS.md, "The seed-board fit").
    pub fn seed_board() -> Self {
        Self {
            model: ImuModelKind::SeedBoard,
            // Fitted (docs/RESULTS.md, "The seed-board fit"): the warming drift at a quarter of the datasheet
            // prior, and the board's yaw on the shoe.
            gyro_bias_drift_std_radps_per_s: 2e-5,
            mount_yaw_rad: 0.4,
            mount_yaw_prior_std_rad: 10f64.to_radians(),
            // Datasheet priors.
            accel_bias_drift_std_mps2_per_s: 0.0004,
            sample_clock_error_std: 0.005,
            stamp_jitter_std_s: 0.0002,
            heel_strike_shock_mps2: 30.0,
            mount_flex_rad: 0.01,
            mount_tilt_std_rad: 3f64.to_radians(),
            ..Self::default()
        }
    }

    /// The model `kind`'s values.
    pub fn preset(kind: ImuModelKind) -> Self {
        match kind {
            ImuModelKind::Ideal => Self::default(),
            ImuModelKind::SeedBoard => Self::seed_board(),
        }
    }

    /// Whether any of the board's signal errors (`board.rs`: drift, shock, flex, mount) is set. The clock and
    /// the stamps act on the time axis and are checked apart.
    pub fn has_board_errors(&self) -> bool {
        [
            self.gyro_bias_drift_std_radps_per_s,
            self.accel_bias_drift_std_mps2_per_s,
            self.heel_strike_shock_mps2,
            self.mount_flex_rad,
            self.mount_yaw_rad,
            self.mount_tilt_std_rad,
        ]
        .iter()
        .any(|v| *v != 0.0)
    }

    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(setting(&format!("sensors.imu.{name}"), "must be positive"))
            }
        };
        let nonneg = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(setting(
                    &format!("sensors.imu.{name}"),
                    "must be zero or positive",
                ))
            }
        };
        if !(10.0..=2000.0).contains(&self.sample_rate_hz) {
            return Err(setting(
                "sensors.imu.sample_rate_hz",
                "must be 10 to 2000 Hz",
            ));
        }
        pos("accel_lsb_mps2", self.accel_lsb_mps2)?;
        pos("accel_range_mps2", self.accel_range_mps2)?;
        pos("gyro_lsb_radps", self.gyro_lsb_radps)?;
        pos("gyro_range_radps", self.gyro_range_radps)?;
        for v in self.accel_noise_counts_at_100hz {
            nonneg("accel_noise_counts_at_100hz", v)?;
        }
        nonneg("accel_scale_error_std", self.accel_scale_error_std)?;
        nonneg("accel_bias_std_mps2", self.accel_bias_std_mps2)?;
        nonneg("gyro_noise_std_radps", self.gyro_noise_std_radps)?;
        nonneg("gyro_scale_error_std", self.gyro_scale_error_std)?;
        nonneg("gyro_g_sensitivity_std", self.gyro_g_sensitivity_std)?;
        nonneg("gyro_bias_std_radps", self.gyro_bias_std_radps)?;
        nonneg("gyro_bias_walk_std", self.gyro_bias_walk_std)?;
        nonneg("raw_accel_scale_std", self.raw_accel_scale_std)?;
        nonneg("raw_accel_cross_axis_std", self.raw_accel_cross_axis_std)?;
        for v in self.raw_accel_bias_std_mps2 {
            nonneg("raw_accel_bias_std_mps2", v)?;
        }
        nonneg("raw_gyro_scale_std", self.raw_gyro_scale_std)?;
        nonneg("raw_gyro_cross_axis_std", self.raw_gyro_cross_axis_std)?;
        nonneg("raw_gyro_bias_std_radps", self.raw_gyro_bias_std_radps)?;
        // The board's terms, each within what a shoe-mounted board could show (finite, so no sum overflows).
        for (name, v, max, unit) in [
            (
                "gyro_bias_drift_std_radps_per_s",
                self.gyro_bias_drift_std_radps_per_s,
                0.01,
                "rad/s per s",
            ),
            (
                "accel_bias_drift_std_mps2_per_s",
                self.accel_bias_drift_std_mps2_per_s,
                0.1,
                "m/s² per s",
            ),
            (
                "heel_strike_shock_mps2",
                self.heel_strike_shock_mps2,
                2000.0,
                "m/s²",
            ),
            ("mount_flex_rad", self.mount_flex_rad, 0.5, "rad"),
            ("mount_yaw_rad", self.mount_yaw_rad.abs(), 0.8, "rad"),
            (
                "mount_yaw_prior_std_rad",
                self.mount_yaw_prior_std_rad,
                0.8,
                "rad",
            ),
            ("mount_tilt_std_rad", self.mount_tilt_std_rad, 0.8, "rad"),
            (
                "sample_clock_error_std",
                self.sample_clock_error_std,
                0.1,
                "(a fraction, 1-sigma)",
            ),
            ("stamp_jitter_std_s", self.stamp_jitter_std_s, 0.01, "s"),
        ] {
            if !(0.0..=max).contains(&v) {
                let sign = if name == "mount_yaw_rad" {
                    "±"
                } else {
                    "0 to "
                };
                return Err(setting(
                    &format!("sensors.imu.{name}"),
                    format!("must be {sign}{max} {unit}"),
                ));
            }
        }
        if self
            .lever_arm_m
            .iter()
            .any(|v| !v.is_finite() || v.abs() > 0.2)
        {
            return Err(setting(
                "sensors.imu.lever_arm_m",
                "must be finite and under 0.2 m",
            ));
        }
        Ok(())
    }
}

/// The drawn errors of one IMU for one trial (truth for the calibration stage).
#[derive(Debug, Clone, PartialEq)]
pub struct ImuErrors {
    /// Accelerometer: measured = (I + scale) f + bias.
    pub accel_scale: Matrix3<f64>,
    /// Accelerometer bias, m/s^2.
    pub accel_bias_mps2: Vector3<f64>,
    /// Gyroscope: measured = (I + scale) ω + bias.
    pub gyro_scale: Matrix3<f64>,
    /// Gyro bias at the start, rad/s.
    pub gyro_bias_radps: Vector3<f64>,
    /// Gyroscope g-sensitivity: measured += G f, rad/s per m/s^2.
    pub gyro_g_sensitivity: Matrix3<f64>,
}

/// One standard normal draw.
pub(crate) fn normal(rng: &mut impl Rng) -> f64 {
    rng.sample(StandardNormal)
}

/// Three independent normal draws of 1-sigma `std`, x then y then z.
pub(crate) fn normal3(rng: &mut impl Rng, std: f64) -> Vector3<f64> {
    Vector3::new(normal(rng), normal(rng), normal(rng)) * std
}

fn matrix(rng: &mut impl Rng, std: f64) -> Matrix3<f64> {
    Matrix3::from_fn(|_, _| normal(rng) * std)
}

fn scale_and_coupling(rng: &mut impl Rng, scale_std: f64, cross_std: f64) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| normal(rng) * if r == c { scale_std } else { cross_std })
}

impl ImuErrors {
    /// Draw one device's uncalibrated errors (`ImuOutput::Raw`).
    pub fn draw_raw(model: &ImuModel, rng: &mut impl Rng) -> Self {
        let accel_scale = scale_and_coupling(
            rng,
            model.raw_accel_scale_std,
            model.raw_accel_cross_axis_std,
        );
        let b = model.raw_accel_bias_std_mps2;
        let accel_bias_mps2 =
            Vector3::new(normal(rng) * b[0], normal(rng) * b[1], normal(rng) * b[2]);
        let gyro_scale =
            scale_and_coupling(rng, model.raw_gyro_scale_std, model.raw_gyro_cross_axis_std);
        Self {
            accel_scale,
            accel_bias_mps2,
            gyro_scale,
            gyro_bias_radps: normal3(rng, model.raw_gyro_bias_std_radps),
            gyro_g_sensitivity: matrix(rng, model.gyro_g_sensitivity_std),
        }
    }

    /// The calibration that undoes these errors (Eqs. 2 and 4): measured = (I + S) x + b, so
    /// E = (I + S)⁻¹ and the bias is b.
    pub fn true_calibration(&self, imu: usize) -> crate::calibration::ImuCalibration {
        let inv = |s: &Matrix3<f64>| {
            (Matrix3::identity() + s)
                .try_inverse()
                .unwrap_or_else(Matrix3::identity)
        };
        let rows = |m: Matrix3<f64>| [0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]]);
        crate::calibration::ImuCalibration {
            imu,
            accel_correction: rows(inv(&self.accel_scale)),
            accel_bias_mps2: self.accel_bias_mps2.into(),
            gyro_correction: rows(inv(&self.gyro_scale)),
            gyro_bias_radps: self.gyro_bias_radps.into(),
            residuals: None,
        }
    }

    /// Draw one IMU's errors; all zero when `ideal`.
    pub fn draw(model: &ImuModel, ideal: bool, rng: &mut impl Rng) -> Self {
        if ideal {
            return Self {
                accel_scale: Matrix3::zeros(),
                accel_bias_mps2: Vector3::zeros(),
                gyro_scale: Matrix3::zeros(),
                gyro_bias_radps: Vector3::zeros(),
                gyro_g_sensitivity: Matrix3::zeros(),
            };
        }
        Self {
            accel_scale: matrix(rng, model.accel_scale_error_std),
            accel_bias_mps2: normal3(rng, model.accel_bias_std_mps2),
            gyro_scale: matrix(rng, model.gyro_scale_error_std),
            gyro_bias_radps: normal3(rng, model.gyro_bias_std_radps),
            gyro_g_sensitivity: matrix(rng, model.gyro_g_sensitivity_std),
        }
    }
}

/// Ideal specific force and angular rate at the body origin per sample, body frame, as an IMU measures them at
/// the sample time t_k: f_k = C_kᵀ (a_k − g) with a_k the central second difference of position, and ω_k the
/// mean of the body rates over the intervals before and after t_k.
pub fn ideal_body_motion(
    pos_in_nav_m: &[Vector3<f64>],
    nav_from_body: &[UnitQuaternion<f64>],
    dt_s: f64,
    gravity_mps2: f64,
) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let n = pos_in_nav_m.len();
    let g = Vector3::new(0.0, 0.0, -gravity_mps2);
    let mut accel = Vec::with_capacity(n);
    let mut gyro = Vec::with_capacity(n);
    // Body rate over the interval from sample k − 1 to k, in the body frame (zero outside the data).
    let rate = |k: usize| {
        if k == 0 || k >= n {
            Vector3::zeros()
        } else {
            (nav_from_body[k - 1].inverse() * nav_from_body[k]).scaled_axis() / dt_s
        }
    };
    for k in 0..n {
        // At the ends, the foot is at rest (the walk starts and ends standing).
        let second_difference = if k == 0 || k + 1 == n {
            Vector3::zeros()
        } else {
            (pos_in_nav_m[k + 1] - 2.0 * pos_in_nav_m[k] + pos_in_nav_m[k - 1]) / (dt_s * dt_s)
        };
        accel.push(nav_from_body[k].inverse_transform_vector(&(second_difference - g)));
        gyro.push((rate(k) + rate(k + 1)) * 0.5);
    }
    (accel, gyro)
}

/// Deserialize `sensors.imu` with its unset fields taken from the model it names (`"model": "seed-board"`).
pub fn deserialize_with_preset<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<ImuModel, D::Error> {
    use serde::de::Error;
    let given = serde_json::Value::deserialize(d)?;
    let serde_json::Value::Object(fields) = given else {
        return Err(D::Error::custom("sensors.imu must be an object"));
    };
    let kind = match fields.get("model") {
        Some(v) => ImuModelKind::deserialize(v)
            .map_err(|e| D::Error::custom(format!("sensors.imu.model: {e}")))?,
        None => ImuModelKind::Ideal,
    };
    let serde_json::Value::Object(mut merged) =
        serde_json::to_value(ImuModel::preset(kind)).map_err(D::Error::custom)?
    else {
        return Err(D::Error::custom("sensors.imu preset"));
    };
    merged.extend(fields);
    ImuModel::deserialize(serde_json::Value::Object(merged))
        .map_err(|e| D::Error::custom(format!("sensors.imu: {e}")))
}

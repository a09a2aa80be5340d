//! IMU calibration (§2.1): the calibration file and its application (Eqs. 2 and 4), averaging two IMUs, and the
//! equipment-free solver: [`segment`] splits a session into static poses and rotations, [`solve`] finds E and b.
mod accel;
mod counts;
mod gyro;
mod lsq;
pub mod report;
pub mod segment;
pub mod settings;
pub mod solve;

pub use report::SessionCalibration;
pub use settings::CalibrationSettings;
pub use solve::calibrate_session;

use crate::error::{setting, Result};
use crate::recording::Recording;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Calibration file format version.
pub const CALIBRATION_VERSION: u32 = 1;

/// One IMU's calibration: a_c = E_a (a_r − b_a) (Eq. 2), ω_c = E_ω (ω_r − b_ω) (Eq. 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImuCalibration {
    /// IMU index on the board (0 or 1).
    pub imu: usize,
    /// E_a, row-major 3x3, dimensionless.
    pub accel_correction: [[f64; 3]; 3],
    /// b_a, m/s^2.
    pub accel_bias_mps2: [f64; 3],
    /// E_ω, row-major 3x3, dimensionless.
    pub gyro_correction: [[f64; 3]; 3],
    /// b_ω, rad/s.
    pub gyro_bias_radps: [f64; 3],
    /// How well the session fitted (absent in hand-written files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residuals: Option<Residuals>,
}

/// The fit quality of a solved calibration, stored with it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Residuals {
    /// `upper-triangular` or `diagonal` E_a.
    pub accel_model: String,
    /// Whether E_ω was estimated (else the identity).
    pub gyro_scale_estimated: bool,
    /// (|a_c| − g) / g per static pose after calibration, %.
    pub accel_pose_error_percent: Vec<f64>,
    /// Gravity prediction error per rotation after calibration, deg.
    pub gyro_rotation_error_deg: Vec<f64>,
    /// RMS of the pose errors, %.
    pub accel_rms_percent: f64,
    /// RMS of the rotation errors used in the solve, deg.
    pub gyro_rms_deg: f64,
}

/// Units of the numbers in a calibration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Units {
    /// Accelerometer bias unit: `m/s^2`.
    pub accel: String,
    /// Gyro bias unit: `rad/s`.
    pub gyro: String,
}

impl Units {
    /// The units of a calibration solved on a session whose sensors are in `counts` where it says so.
    pub fn of(counts: crate::recording::RawCounts) -> Self {
        let d = Self::default();
        Self {
            accel: if counts.accel {
                "counts".into()
            } else {
                d.accel
            },
            gyro: if counts.gyro { "counts".into() } else { d.gyro },
        }
    }

    /// Which sensors the calibration takes in counts.
    pub fn counts(&self) -> crate::recording::RawCounts {
        crate::recording::RawCounts {
            accel: self.accel == "counts",
            gyro: self.gyro == "counts",
        }
    }
}

impl Default for Units {
    fn default() -> Self {
        Self {
            accel: "m/s^2".into(),
            gyro: "rad/s".into(),
        }
    }
}

impl ImuCalibration {
    /// The identity calibration for IMU `imu`.
    pub fn identity(imu: usize) -> Self {
        let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        Self {
            imu,
            accel_correction: eye,
            accel_bias_mps2: [0.0; 3],
            gyro_correction: eye,
            gyro_bias_radps: [0.0; 3],
            residuals: None,
        }
    }
}

/// A calibration file: units are fixed by the field names (m/s^2, rad/s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationFile {
    /// Format version; [`CALIBRATION_VERSION`].
    pub version: u32,
    /// Device or board id the calibration belongs to.
    #[serde(default)]
    pub device: String,
    /// ISO 8601 date of the calibration session.
    #[serde(default)]
    pub date: String,
    /// Units of the biases (E is dimensionless).
    #[serde(default)]
    pub units: Units,
    /// One entry per calibrated IMU.
    pub imus: Vec<ImuCalibration>,
}

fn matrix(rows: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| rows[r][c])
}

impl CalibrationFile {
    /// Parse and check a calibration file.
    pub fn from_json(file: &str, text: &str) -> Result<Self> {
        let cal: CalibrationFile = serde_json::from_str(text)
            .map_err(|e| crate::error::json_error(file, "calibration file", &e))?;
        if cal.version != CALIBRATION_VERSION {
            return Err(setting(
                "calibration.version",
                format!("version {} is not supported", cal.version),
            ));
        }
        for (field, value, si) in [
            ("accel", &cal.units.accel, "m/s^2"),
            ("gyro", &cal.units.gyro, "rad/s"),
        ] {
            if value != si && value != "counts" {
                return Err(setting(
                    &format!("calibration.units.{field}"),
                    format!("`{value}`: the {field} bias is in {si}, or in counts for a sensor read in counts"),
                ));
            }
        }
        for c in &cal.imus {
            let all = c
                .accel_correction
                .iter()
                .chain(c.gyro_correction.iter())
                .flatten();
            let biases = c.accel_bias_mps2.iter().chain(c.gyro_bias_radps.iter());
            if !all.chain(biases).all(|v| v.is_finite()) {
                return Err(setting(
                    &format!("calibration.imus[{}]", c.imu),
                    "contains a non-finite number",
                ));
            }
            for (name, e) in [
                ("accel_correction", &c.accel_correction),
                ("gyro_correction", &c.gyro_correction),
            ] {
                // Singular relative to its size (a matrix in counts has entries of 10⁻³ and a tiny determinant):
                // |det E| over the product of its rows' lengths (Hadamard's ratio, 1 for orthogonal rows).
                let m = matrix(e);
                let rows: f64 = (0..3).map(|r| m.row(r).norm()).product();
                if !(rows > 0.0 && m.determinant().abs() / rows >= 1e-6) {
                    return Err(setting(
                        &format!("calibration.imus[{}].{name}", c.imu),
                        "matrix is singular",
                    ));
                }
            }
        }
        Ok(cal)
    }
}

/// Calibrated, averaged IMU samples: the tracker's input.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImuSamples {
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Specific force, m/s^2, body frame.
    pub accel_in_body_mps2: Vec<[f64; 3]>,
    /// Angular rate, rad/s, body frame.
    pub gyro_in_body_radps: Vec<[f64; 3]>,
}

/// Apply each IMU's calibration (identity where none is given), then average the IMUs (§2.1).
pub fn calibrate_and_average(rec: &Recording, cal: Option<&CalibrationFile>) -> Result<ImuSamples> {
    if rec.imus.is_empty() {
        return Err(setting("recording.imus", "the recording has no IMU"));
    }
    let calibrator = Calibrator::new(cal, rec.imus.len(), rec.raw_counts())?;
    let n = rec.len();
    let mut out = ImuSamples {
        time_s: rec.time_s.clone(),
        accel_in_body_mps2: Vec::with_capacity(n),
        gyro_in_body_radps: Vec::with_capacity(n),
    };
    let mut readings = Vec::with_capacity(rec.imus.len());
    for i in 0..n {
        readings.clear();
        readings.extend(
            rec.imus
                .iter()
                .map(|imu| (imu.accel_in_body_mps2[i], imu.gyro_in_body_radps[i])),
        );
        let (a, w) = calibrator.apply(&readings);
        out.accel_in_body_mps2.push(a);
        out.gyro_in_body_radps.push(w);
    }
    Ok(out)
}

/// One IMU's correction: E_a, b_a (m/s²), E_ω, b_ω (rad/s).
type Correction = (Matrix3<f64>, Vector3<f64>, Matrix3<f64>, Vector3<f64>);

/// Each IMU's calibration, applied one sample at a time (for a recording streamed from a file).
#[derive(Debug, Clone)]
pub struct Calibrator {
    imus: Vec<Correction>,
    weight: f64,
}

impl Calibrator {
    /// The calibration of `imu_count` IMUs from `cal` (identity where it has none). A calibration none of
    /// whose IMUs the recording has is an error: it was made for another board. (A board's calibration of two
    /// IMUs applies to a one-IMU recording's IMU 0.)
    /// `counts`: which of the recording's sensors are in raw counts; they need a calibration made for counts.
    pub fn new(
        cal: Option<&CalibrationFile>,
        imu_count: usize,
        counts: crate::recording::RawCounts,
    ) -> Result<Self> {
        check_counts(cal, imu_count, counts)?;
        if let Some(c) = cal {
            if !c.imus.is_empty() && c.imus.iter().all(|i| i.imu >= imu_count) {
                let listed: Vec<String> = c.imus.iter().map(|i| i.imu.to_string()).collect();
                return Err(setting(
                    "calibration.imus",
                    format!(
                        "calibrates IMU {}, and the recording has {imu_count} IMU{} (0 to {}): a calibration for \
                         another board?",
                        listed.join(", "),
                        if imu_count == 1 { "" } else { "s" },
                        imu_count.saturating_sub(1)
                    ),
                ));
            }
        }
        let imus = (0..imu_count)
            .map(|k| {
                let c = cal
                    .and_then(|c| c.imus.iter().find(|i| i.imu == k))
                    .cloned()
                    .unwrap_or_else(|| ImuCalibration::identity(k));
                (
                    matrix(&c.accel_correction),
                    Vector3::from(c.accel_bias_mps2),
                    matrix(&c.gyro_correction),
                    Vector3::from(c.gyro_bias_radps),
                )
            })
            .collect();
        Ok(Self {
            imus,
            weight: 1.0 / imu_count.max(1) as f64,
        })
    }

    /// One sample of every IMU calibrated in place, each on its own (not averaged): what `footpath convert
    /// --calibration` writes.
    pub fn apply_each(&self, readings: &mut [([f64; 3], [f64; 3])]) {
        for ((ea, ba, eg, bg), (a, w)) in self.imus.iter().zip(readings) {
            // Eqs. (2) and (4), as in `apply`.
            *a = (ea * (Vector3::from(*a) - ba)).into();
            *w = (eg * (Vector3::from(*w) - bg)).into();
        }
    }

    /// One sample of every IMU (specific force, m/s², angular rate, rad/s, each in its body frame), calibrated
    /// and averaged.
    pub fn apply(&self, readings: &[([f64; 3], [f64; 3])]) -> ([f64; 3], [f64; 3]) {
        let (mut accel, mut gyro) = ([0.0; 3], [0.0; 3]);
        for ((ea, ba, eg, bg), (a_raw, w_raw)) in self.imus.iter().zip(readings) {
            // Eq. (2): a_c = E_a (a_r − b_a)
            let a = ea * (Vector3::from(*a_raw) - ba);
            // Eq. (4): ω_c = E_ω (ω_r − b_ω)
            let w = eg * (Vector3::from(*w_raw) - bg);
            for axis in 0..3 {
                accel[axis] += self.weight * a[axis];
                gyro[axis] += self.weight * w[axis];
            }
        }
        (accel, gyro)
    }
}

/// A recording in counts needs a calibration made for counts, for every IMU; a calibration for counts does not
/// apply to a recording in SI units.
fn check_counts(
    cal: Option<&CalibrationFile>,
    imu_count: usize,
    counts: crate::recording::RawCounts,
) -> Result<()> {
    let how = "solve one from a session of still poses and turns in counts (`footpath calibrate session.csv --out \
               cal.json`, then `footpath track … --calibration cal.json`; on the page: Calibrate, then Use for \
               processing; docs/CALIBRATION.md)";
    let Some(c) = cal else {
        if counts.any() {
            return Err(setting(
                "calibration",
                format!(
                    "the recording's {} {} in counts (raw ADC values) and no calibration is given to turn them \
                     into m/s² and rad/s: {how}",
                    counts.describe(),
                    if counts.accel && counts.gyro { "are" } else { "is" }
                ),
            ));
        }
        return Ok(());
    };
    let made_for = c.units.counts();
    for (sensor, in_counts, cal_counts) in [
        ("accelerometer", counts.accel, made_for.accel),
        ("gyroscope", counts.gyro, made_for.gyro),
    ] {
        if in_counts != cal_counts {
            let (rec_unit, cal_unit) = if in_counts {
                ("counts", "SI units")
            } else {
                ("SI units", "counts")
            };
            return Err(setting(
                "calibration.units",
                format!(
                    "the calibration takes the {sensor} in {cal_unit}, and the recording gives it in {rec_unit}: \
                     a calibration for another logger or setting?{}",
                    if in_counts { format!(" For counts, {how}") } else { String::new() }
                ),
            ));
        }
    }
    if counts.any() {
        if let Some(missing) = (0..imu_count).find(|k| !c.imus.iter().any(|i| i.imu == *k)) {
            return Err(setting(
                "calibration.imus",
                format!("the recording's IMU {missing} is in counts and the calibration has no entry for it: {how}"),
            ));
        }
    }
    Ok(())
}

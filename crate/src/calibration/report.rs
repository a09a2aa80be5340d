//! What a calibration found, per IMU and per session: the tables the CLI and the page show.
use super::segment::Segmentation;
use super::CalibrationFile;
use serde::Serialize;

/// One static pose before and after calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseReport {
    /// First sample.
    pub first: usize,
    /// Last sample.
    pub last: usize,
    /// Distinct-orientation index.
    pub orientation: usize,
    /// |a| uncalibrated, m/s^2.
    pub norm_before_mps2: f64,
    /// |a_c| calibrated, m/s^2.
    pub norm_after_mps2: f64,
    /// (|a| − g) / g uncalibrated, %.
    pub error_before_percent: f64,
    /// (|a_c| − g) / g calibrated, %.
    pub error_after_percent: f64,
}

/// One motion between poses: its angle and the gravity prediction error (Eq. 5) before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RotationReport {
    /// First moving sample.
    pub first: usize,
    /// Last moving sample.
    pub last: usize,
    /// Net rotation from pose to pose by the calibrated gyro, deg.
    pub angle_deg: f64,
    /// Total angle turned, ∫|ω| dt, deg (a full turn about the vertical nets 0° but turns 360°).
    pub turned_deg: f64,
    /// Angle between predicted and measured gravity, uncalibrated sensor, deg.
    pub error_before_deg: f64,
    /// The same after calibration, deg.
    pub error_after_deg: f64,
    /// Whether it entered the E_ω solve.
    pub used: bool,
}

/// A solved value with its 1-sigma uncertainty (absent when the data leave no degrees of freedom).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    /// Name, e.g. `E_a[0][1]` or `b_a[2] (m/s^2)`.
    pub name: String,
    /// Value.
    pub value: f64,
    /// 1-sigma from s² (JᵀJ)⁻¹.
    pub std: Option<f64>,
}

/// What the calibration of one IMU found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImuReport {
    /// IMU index.
    pub imu: usize,
    /// `upper-triangular` or `diagonal`.
    pub accel_model: String,
    /// Distinct orientations among the poses.
    pub distinct_orientations: usize,
    /// Per pose.
    pub poses: Vec<PoseReport>,
    /// Per motion.
    pub rotations: Vec<RotationReport>,
    /// E_a and b_a.
    pub accel_parameters: Vec<Parameter>,
    /// E_ω (when estimated) and b_ω.
    pub gyro_parameters: Vec<Parameter>,
    /// Whether E_ω was estimated (otherwise the identity is kept).
    pub gyro_scale_estimated: bool,
    /// RMS of (|a_c| − g)/g over the poses after calibration, %.
    pub accel_rms_percent: f64,
    /// RMS gravity prediction error over the used rotations after calibration, deg.
    pub gyro_rms_deg: f64,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

/// The result of calibrating a session.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SessionCalibration {
    /// The calibration file (the date is left to the caller: the core has no clock).
    pub file: CalibrationFile,
    /// Per IMU.
    pub reports: Vec<ImuReport>,
    /// The segmentation (of IMU 0), for display.
    pub segmentation: Segmentation,
}

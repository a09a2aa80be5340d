//! Equipment-free calibration (§2.1): the accelerometer from static poses (Eq. 3), the gyroscope bias from rest
//! and its E_ω from the rotations between poses (Eq. 5), each by Levenberg–Marquardt.
//!
//! Parametrisation of E_a: upper triangular (6 values) with the bias (3). Eq. 3 only sees |E_a (a − b)|, which
//! any rotation R leaves unchanged (|R E_a v| = |E_a v|), so a full 3×3 E_a has three directions the data
//! cannot fix and singular normal equations. Every E_a factors as R·U (QR) with U upper triangular, so U is the
//! one identifiable representative: the calibrated x axis lies along the sensor's x axis, and y in its x-y
//! plane. With 6 to 8 distinct orientations a diagonal E_a (scale only) is solved instead, since 9 unknowns
//! need 9 equations. E_ω is a full 3×3: gravity directions in the calibrated accelerometer frame fix its
//! rotation, so it also aligns the gyroscope with the accelerometer.
use super::segment::{segment, SegmentSettings, Segmentation};
use super::{CalibrationFile, ImuCalibration, CALIBRATION_VERSION};
use crate::error::setting;
use crate::math::quat_exp;
use crate::recording::Recording;
use crate::Result;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, Owned, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Calibration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationSettings {
    /// Segmentation.
    pub segment: SegmentSettings,
    /// Motions turning (∫|ω| dt) less than this are not used as rotations, deg.
    pub min_rotation_deg: f64,
    /// Rotations of at least `large_rotation_deg` needed for E_ω.
    pub min_rotations: usize,
    /// What counts as a large rotation, deg (the paper turns about 180°).
    pub large_rotation_deg: f64,
    /// Local gravity, m/s^2.
    pub gravity_mps2: f64,
    /// Distinct orientations needed for the triangular E_a (fewer, down to 6, gives a diagonal E_a).
    pub min_orientations_triangular: usize,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        Self {
            segment: SegmentSettings::default(),
            min_rotation_deg: 30.0,
            min_rotations: 3,
            large_rotation_deg: 90.0,
            gravity_mps2: 9.80665,
            min_orientations_triangular: 9,
        }
    }
}

impl CalibrationSettings {
    /// Check ranges; names the setting.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(setting(&format!("calibration.{name}"), "must be positive"))
            }
        };
        positive("segment.window_s", self.segment.window_s)?;
        positive("segment.threshold_factor", self.segment.threshold_factor)?;
        positive("segment.min_static_s", self.segment.min_static_s)?;
        positive(
            "segment.distinct_angle_deg",
            self.segment.distinct_angle_deg,
        )?;
        positive("min_rotation_deg", self.min_rotation_deg)?;
        positive("large_rotation_deg", self.large_rotation_deg)?;
        if !(0.0..=100.0).contains(&self.segment.floor_percentile) {
            return Err(setting(
                "calibration.segment.floor_percentile",
                "must be 0 to 100",
            ));
        }
        if !(9.7..=9.9).contains(&self.gravity_mps2) {
            return Err(setting(
                "calibration.gravity_mps2",
                "must be 9.7 to 9.9 m/s^2",
            ));
        }
        if self.min_rotations == 0 || !(6..=1000).contains(&self.min_orientations_triangular) {
            return Err(setting(
                "calibration.min_rotations",
                "min_rotations must be at least 1 and min_orientations_triangular at least 6",
            ));
        }
        Ok(())
    }
}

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

fn unpack_accel(x: &DVector<f64>, triangular: bool) -> (Matrix3<f64>, Vector3<f64>) {
    if triangular {
        (
            Matrix3::new(x[0], x[1], x[2], 0.0, x[3], x[4], 0.0, 0.0, x[5]),
            Vector3::new(x[6], x[7], x[8]),
        )
    } else {
        (
            Matrix3::from_diagonal(&Vector3::new(x[0], x[1], x[2])),
            Vector3::new(x[3], x[4], x[5]),
        )
    }
}

/// (row, col) of each E_a parameter.
fn accel_slots(triangular: bool) -> Vec<(usize, usize)> {
    if triangular {
        vec![(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]
    } else {
        vec![(0, 0), (1, 1), (2, 2)]
    }
}

struct AccelProblem<'a> {
    means: &'a [Vector3<f64>],
    g2: f64,
    triangular: bool,
    x: DVector<f64>,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for AccelProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    /// Eq. 3, one residual per pose: r_p = (|g|² − |E_a (a_p − b_a)|²) / |g|².
    fn residuals(&self) -> Option<DVector<f64>> {
        let (e, b) = unpack_accel(&self.x, self.triangular);
        Some(DVector::from_iterator(
            self.means.len(),
            self.means
                .iter()
                .map(|a| (self.g2 - (e * (a - b)).norm_squared()) / self.g2),
        ))
    }

    /// ∂r/∂E_ij = −2 c_i v_j / |g|², ∂r/∂b = 2 E_aᵀ c / |g|², with v = a − b and c = E_a v.
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let (e, b) = unpack_accel(&self.x, self.triangular);
        let slots = accel_slots(self.triangular);
        let np = self.x.len();
        let mut j = DMatrix::zeros(self.means.len(), np);
        for (p, a) in self.means.iter().enumerate() {
            let v = a - b;
            let c = e * v;
            for (k, &(r, col)) in slots.iter().enumerate() {
                j[(p, k)] = -2.0 * c[r] * v[col] / self.g2;
            }
            let db = e.transpose() * c * (2.0 / self.g2);
            for axis in 0..3 {
                j[(p, slots.len() + axis)] = db[axis];
            }
        }
        Some(j)
    }
}

/// The data of one rotation for Eq. 5.
struct RotationData {
    /// Bias-corrected raw gyro, rad/s, from the last sample of the pose before to the first of the pose after.
    gyro: Vec<Vector3<f64>>,
    dt_s: f64,
    g_before: Vector3<f64>,
    g_after: Vector3<f64>,
}

/// Attitude change over a rotation with the midpoint rule (second order): R = Π exp([½(ω_k + ω_{k+1}) dt]×).
fn integrate(gyro: &[Vector3<f64>], e: &Matrix3<f64>, dt: f64) -> UnitQuaternion<f64> {
    let mut q = UnitQuaternion::identity();
    for w in gyro.windows(2) {
        q *= quat_exp(&(e * (w[0] + w[1]) * (0.5 * dt)));
    }
    q
}

/// Eq. 5 residual: gravity predicted after the rotation, Rᵀ g_before, minus the gravity measured then, over |g|.
fn gravity_residual(r: &RotationData, e: &Matrix3<f64>) -> Vector3<f64> {
    let q = integrate(&r.gyro, e, r.dt_s);
    (q.inverse_transform_vector(&r.g_before) - r.g_after) / r.g_before.norm()
}

/// Angle between the predicted and the measured gravity after a rotation, deg.
fn gravity_error_deg(r: &RotationData, e: &Matrix3<f64>) -> f64 {
    let q = integrate(&r.gyro, e, r.dt_s);
    let predicted = q.inverse_transform_vector(&r.g_before);
    let c = predicted.dot(&r.g_after) / (predicted.norm() * r.g_after.norm());
    c.clamp(-1.0, 1.0).acos().to_degrees()
}

struct GyroProblem<'a> {
    rotations: &'a [&'a RotationData],
    x: DVector<f64>,
}

fn unpack_gyro(x: &DVector<f64>) -> Matrix3<f64> {
    Matrix3::from_row_slice(x.as_slice())
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for GyroProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let e = unpack_gyro(&self.x);
        let mut out = DVector::zeros(3 * self.rotations.len());
        for (k, r) in self.rotations.iter().enumerate() {
            out.fixed_rows_mut::<3>(3 * k)
                .copy_from(&gravity_residual(r, &e));
        }
        Some(out)
    }

    /// Central differences (the integral over a rotation has no convenient closed-form derivative).
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let h = 1e-6;
        let mut j = DMatrix::zeros(3 * self.rotations.len(), 9);
        for p in 0..9 {
            let mut plus = self.x.clone();
            let mut minus = self.x.clone();
            plus[p] += h;
            minus[p] -= h;
            let (ep, em) = (unpack_gyro(&plus), unpack_gyro(&minus));
            for (k, r) in self.rotations.iter().enumerate() {
                let d = (gravity_residual(r, &ep) - gravity_residual(r, &em)) / (2.0 * h);
                for a in 0..3 {
                    j[(3 * k + a, p)] = d[a];
                }
            }
        }
        Some(j)
    }
}

/// 1-sigma of each parameter from s² (JᵀJ)⁻¹, s² = SSR / (m − n); `None` without degrees of freedom.
fn parameter_std(j: &DMatrix<f64>, residuals: &DVector<f64>) -> Vec<Option<f64>> {
    let (m, n) = j.shape();
    let jtj = j.transpose() * j;
    match (m > n, jtj.clone().try_inverse()) {
        (true, Some(inv)) => {
            let s2 = residuals.norm_squared() / (m - n) as f64;
            (0..n)
                .map(|k| Some((s2 * inv[(k, k)]).max(0.0).sqrt()))
                .collect()
        }
        _ => vec![None; n],
    }
}

/// Ratio of the smallest to the largest singular value of J (0 = some direction is not determined).
fn conditioning(j: &DMatrix<f64>) -> f64 {
    let sv = j.clone().svd(false, false).singular_values;
    let max = sv.max();
    if max > 0.0 {
        sv.min() / max
    } else {
        0.0
    }
}

/// Clipping: at least 5 consecutive samples at the largest magnitude of an axis, when that magnitude exceeds
/// `above`. Returns (axis, value).
fn clipped(
    x: &[[f64; 3]],
    range: std::ops::RangeInclusive<usize>,
    above: f64,
) -> Option<(usize, f64)> {
    let x = &x[range];
    for axis in 0..3 {
        let peak = x.iter().map(|v| v[axis].abs()).fold(0.0, f64::max);
        if peak <= above {
            continue;
        }
        let mut run = 0;
        for v in x {
            run = if v[axis].abs() >= peak * (1.0 - 1e-9) {
                run + 1
            } else {
                0
            };
            if run >= 5 {
                return Some((axis, peak));
            }
        }
    }
    None
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn local_gyro_bias(
    gyro: &[[f64; 3]],
    a: &super::segment::StaticPose,
    b: &super::segment::StaticPose,
) -> Vector3<f64> {
    (pose_mean(gyro, a) + pose_mean(gyro, b)) / 2.0
}

fn pose_mean(x: &[[f64; 3]], p: &super::segment::StaticPose) -> Vector3<f64> {
    let sum = x[p.first..=p.last]
        .iter()
        .fold(Vector3::zeros(), |s, a| s + Vector3::from(*a));
    sum / (p.last - p.first + 1) as f64
}

fn calibrate_imu(
    imu: usize,
    accel: &[[f64; 3]],
    gyro: &[[f64; 3]],
    rate_hz: f64,
    seg: &Segmentation,
    settings: &CalibrationSettings,
) -> Result<(ImuCalibration, ImuReport)> {
    let g = settings.gravity_mps2;
    let mut warnings = Vec::new();
    let need = 6;
    if seg.distinct_orientations < need {
        return Err(setting(
            "calibration.session",
            format!(
                "found {} distinct static orientations, need at least {need} (9 for the full model): add poses \
                 with the board on its edges and upside down",
                seg.distinct_orientations
            ),
        ));
    }
    for (k, p) in seg.poses.iter().enumerate() {
        // This IMU's own pose means (the segmentation is shared by the IMUs of the board).
        let norm = pose_mean(accel, p).norm();
        if let Some((axis, v)) = clipped(accel, p.first..=p.last, 1.5 * g) {
            return Err(setting(
                "calibration.session",
                format!(
                    "pose {}: the accelerometer's {} axis saturates at {v:.2} m/s^2",
                    k + 1,
                    AXES[axis]
                ),
            ));
        }
        if !(0.7 * g..=1.3 * g).contains(&norm) {
            return Err(setting(
                "calibration.session",
                format!(
                    "pose {} (samples {}-{}): |a| = {norm:.2} m/s^2 is not gravity; is the accelerometer in m/s^2?",
                    k + 1,
                    p.first,
                    p.last
                ),
            ));
        }
    }
    // Accelerometer, Eq. 3, on the pose means.
    let triangular = seg.distinct_orientations >= settings.min_orientations_triangular;
    if !triangular {
        warnings.push(format!(
            "{} distinct orientations: solved a diagonal E_a (scale and bias, no misalignment); {} or more give \
             the full model",
            seg.distinct_orientations, settings.min_orientations_triangular
        ));
    }
    let means: Vec<Vector3<f64>> = seg.poses.iter().map(|p| pose_mean(accel, p)).collect();
    let mean_norm = means.iter().map(|a| a.norm()).sum::<f64>() / means.len() as f64;
    let s0 = g / mean_norm;
    let x0 = if triangular {
        DVector::from_vec(vec![s0, 0.0, 0.0, s0, 0.0, s0, 0.0, 0.0, 0.0])
    } else {
        DVector::from_vec(vec![s0, s0, s0, 0.0, 0.0, 0.0])
    };
    let problem = AccelProblem {
        means: &means,
        g2: g * g,
        triangular,
        x: x0,
    };
    let (problem, report) = LevenbergMarquardt::new().minimize(problem);
    if !report.termination.was_successful() {
        return Err(setting(
            "calibration.session",
            format!(
                "the accelerometer solve did not converge ({:?})",
                report.termination
            ),
        ));
    }
    let j = problem.jacobian().expect("jacobian");
    if conditioning(&j) < 1e-6 {
        return Err(setting(
            "calibration.session",
            "the static poses cannot separate scale from bias (degenerate): add poses with other axes up and down",
        ));
    }
    let res = problem.residuals().expect("residuals");
    let stds = parameter_std(&j, &res);
    let (ea, ba) = unpack_accel(&problem.x, triangular);
    if !ea.iter().chain(ba.iter()).all(|v| v.is_finite()) || ea.determinant().abs() < 1e-3 {
        return Err(setting(
            "calibration.session",
            "the accelerometer solve is degenerate",
        ));
    }
    let slots = accel_slots(triangular);
    let worst_scale_std = [0, 1, 2]
        .iter()
        .filter_map(|&k| stds[slots.iter().position(|&s| s == (k, k)).expect("diagonal")])
        .fold(0.0, f64::max);
    if worst_scale_std > 1e-3 {
        warnings.push(format!(
            "the poses are poorly spread: the accelerometer scale is only known to ±{:.2} %; add poses between \
             the ones you have (tilted, on edges, corners up)",
            100.0 * worst_scale_std
        ));
    }
    let mut accel_parameters: Vec<Parameter> = slots
        .iter()
        .enumerate()
        .map(|(k, &(r, c))| Parameter {
            name: format!("E_a[{r}][{c}]"),
            value: ea[(r, c)],
            std: stds[k],
        })
        .collect();
    for axis in 0..3 {
        accel_parameters.push(Parameter {
            name: format!("b_a[{axis}] (m/s^2)"),
            value: ba[axis],
            std: stds[slots.len() + axis],
        });
    }
    let poses: Vec<PoseReport> = seg
        .poses
        .iter()
        .zip(&means)
        .map(|(p, a)| {
            let after = (ea * (a - ba)).norm();
            PoseReport {
                first: p.first,
                last: p.last,
                orientation: p.orientation,
                norm_before_mps2: a.norm(),
                norm_after_mps2: after,
                error_before_percent: 100.0 * (a.norm() - g) / g,
                error_after_percent: 100.0 * (after - g) / g,
            }
        })
        .collect();
    let accel_rms_percent = (poses
        .iter()
        .map(|p| p.error_after_percent.powi(2))
        .sum::<f64>()
        / poses.len() as f64)
        .sqrt();

    // Gyroscope bias from rest (§2.1): the mean over the first pose, where the session starts still (and, as
    // the walk does, flat: the gyro's g-sensitivity makes the bias depend a little on the orientation).
    let rest = &seg.poses[0];
    let rest_samples = &gyro[rest.first..=rest.last];
    let count = rest_samples.len();
    let bg = rest_samples
        .iter()
        .fold(Vector3::zeros(), |s, w| s + Vector3::from(*w))
        / count as f64;
    // Rotations between poses, Eq. 5.
    let dt = 1.0 / rate_hz;
    let mut rotations = Vec::new();
    let mut reports = Vec::new();
    for (k, m) in seg.motions.iter().enumerate() {
        let (a, b) = (&seg.poses[m.from_pose], &seg.poses[m.to_pose]);
        let raw: Vec<Vector3<f64>> = gyro[a.last..=b.first]
            .iter()
            .map(|w| Vector3::from(*w))
            .collect();
        // Through the turn, the bias is taken as the mean of the two poses' rates around it: the g-sensitivity
        // makes it depend a little on the orientation.
        let local_bias = local_gyro_bias(gyro, a, b);
        let unbiased: Vec<Vector3<f64>> = raw.iter().map(|w| w - local_bias).collect();
        let angle = integrate(&unbiased, &Matrix3::identity(), dt)
            .angle()
            .to_degrees();
        let turned = unbiased
            .iter()
            .map(|w| w.norm() * dt)
            .sum::<f64>()
            .to_degrees();
        let before = RotationData {
            gyro: raw,
            dt_s: dt,
            g_before: means[m.from_pose],
            g_after: means[m.to_pose],
        };
        let err_before = gravity_error_deg(&before, &Matrix3::identity());
        let data = RotationData {
            gyro: unbiased,
            dt_s: dt,
            g_before: ea * (means[m.from_pose] - ba),
            g_after: ea * (means[m.to_pose] - ba),
        };
        let clip = clipped(gyro, a.last..=b.first, 1.0);
        let used = turned >= settings.min_rotation_deg && clip.is_none();
        if let Some((axis, v)) = clip {
            warnings.push(format!(
                "rotation {}: the gyro's {} axis clips at {:.0} deg/s, not used: turn more slowly",
                k + 1,
                AXES[axis],
                v.to_degrees()
            ));
        }
        reports.push(RotationReport {
            first: m.first,
            last: m.last,
            angle_deg: angle,
            turned_deg: turned,
            error_before_deg: err_before,
            error_after_deg: 0.0,
            used,
        });
        rotations.push(data);
    }
    let large: Vec<usize> = reports
        .iter()
        .enumerate()
        .filter(|(_, r)| r.used && r.turned_deg >= settings.large_rotation_deg)
        .map(|(k, _)| k)
        .collect();
    if large.len() < settings.min_rotations {
        let small = reports
            .iter()
            .enumerate()
            .find(|(_, r)| r.turned_deg < settings.large_rotation_deg)
            .map(|(k, r)| format!(" (rotation {} is only {:.0}°)", k + 1, r.turned_deg))
            .unwrap_or_default();
        return Err(setting(
            "calibration.session",
            format!(
                "found {} rotations of at least {:.0}°, need {}{small}: turn the board by about 180° between poses",
                large.len(),
                settings.large_rotation_deg,
                settings.min_rotations
            ),
        ));
    }
    let used_data: Vec<&RotationData> = rotations
        .iter()
        .zip(&reports)
        .filter(|(_, r)| r.used)
        .map(|(d, _)| d)
        .collect();
    let identity = DVector::from_row_slice(Matrix3::<f64>::identity().as_slice());
    let problem = GyroProblem {
        rotations: &used_data,
        x: identity.clone(),
    };
    let (problem, report) = LevenbergMarquardt::new().minimize(problem);
    let j = problem.jacobian().expect("jacobian");
    let observable = report.termination.was_successful() && conditioning(&j) > 1e-3;
    let (eg, gyro_scale_estimated) = if observable {
        (unpack_gyro(&problem.x), true)
    } else {
        warnings.push(
            "the rotations do not reveal the gyro scale (they turn about the vertical, or about too few axes): \
             E_ω = I kept, only the bias applied; turn the board about horizontal axes"
                .into(),
        );
        (Matrix3::identity(), false)
    };
    let gstds = if observable {
        parameter_std(&j, &problem.residuals().expect("residuals"))
    } else {
        vec![None; 9]
    };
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
    // Standard error of the mean over the rest pose, per axis (the noise averaged over the axes).
    let bias_std = (count > 1).then(|| {
        let v: f64 = rest_samples
            .iter()
            .map(|w| (Vector3::from(*w) - bg).norm_squared())
            .sum();
        (v / (3 * (count - 1)) as f64 / count as f64).sqrt()
    });
    for axis in 0..3 {
        gyro_parameters.push(Parameter {
            name: format!("b_w[{axis}] (rad/s)"),
            value: bg[axis],
            std: bias_std,
        });
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq3_jacobian_matches_finite_differences() {
        let means = vec![
            Vector3::new(9.9, 0.3, -0.2),
            Vector3::new(-0.1, 9.6, 1.0),
            Vector3::new(0.4, -0.5, -9.7),
        ];
        for triangular in [true, false] {
            let x = if triangular {
                DVector::from_vec(vec![1.01, 0.02, -0.01, 0.98, 0.03, 1.02, 0.1, -0.2, 0.05])
            } else {
                DVector::from_vec(vec![1.01, 0.98, 1.02, 0.1, -0.2, 0.05])
            };
            let mut p = AccelProblem {
                means: &means,
                g2: 9.80665f64.powi(2),
                triangular,
                x: x.clone(),
            };
            let j = p.jacobian().unwrap();
            let h = 1e-6;
            for k in 0..x.len() {
                let mut plus = x.clone();
                plus[k] += h;
                let mut minus = x.clone();
                minus[k] -= h;
                p.set_params(&plus);
                let rp = p.residuals().unwrap();
                p.set_params(&minus);
                let rm = p.residuals().unwrap();
                let fd = (rp - rm) / (2.0 * h);
                for r in 0..means.len() {
                    assert!(
                        (fd[r] - j[(r, k)]).abs() < 1e-7,
                        "param {k}, pose {r}: {} vs {}",
                        fd[r],
                        j[(r, k)]
                    );
                }
            }
        }
    }

    #[test]
    fn a_perfect_rotation_has_no_gravity_error_and_a_scaled_gyro_does() {
        // 180° about x in 1 s at 200 Hz, gravity starting along +z in the body.
        let n = 201;
        let rate = std::f64::consts::PI;
        let gyro: Vec<Vector3<f64>> = (0..n).map(|_| Vector3::new(rate, 0.0, 0.0)).collect();
        let g = Vector3::new(0.0, 0.0, 9.80665);
        let r = RotationData {
            gyro,
            dt_s: 1.0 / 200.0,
            g_before: g,
            g_after: -g,
        };
        assert!(gravity_error_deg(&r, &Matrix3::identity()) < 1e-6);
        // A 1 % scale error turns 1.8° too far.
        let e = Matrix3::from_diagonal(&Vector3::new(1.01, 1.0, 1.0));
        assert!((gravity_error_deg(&r, &e) - 1.8).abs() < 1e-6);
    }
}

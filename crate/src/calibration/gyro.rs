//! The gyroscope (§2.1, Eq. 5): its bias from rest, and E_ω from the rotations between poses, by
//! Levenberg–Marquardt on the gravity each rotation predicts.
use super::accel::AccelFit;
use super::lsq::{clipped, conditioning, parameter_std, pose_mean, AXES};
use super::report::RotationReport;
use super::segment::Segmentation;
use super::settings::CalibrationSettings;
use crate::error::setting;
use crate::math::quat_exp;
use crate::Result;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, Owned, UnitQuaternion, Vector3};

/// The gyro bias from rest, rad/s, and its standard error per axis.
pub(super) fn rest_bias(gyro: &[[f64; 3]], seg: &Segmentation) -> (Vector3<f64>, Option<f64>) {
    // Gyroscope bias from rest (§2.1): the mean over the first pose, where the session starts still (and, as
    // the walk does, flat: the gyro's g-sensitivity makes the bias depend a little on the orientation).
    let rest = &seg.poses[0];
    let rest_samples = &gyro[rest.first..=rest.last];
    let count = rest_samples.len();
    let bg = rest_samples
        .iter()
        .fold(Vector3::zeros(), |s, w| s + Vector3::from(*w))
        / count as f64;
    // Standard error of the mean over the rest pose, per axis (the noise averaged over the axes).
    let bias_std = (count > 1).then(|| {
        let v: f64 = rest_samples
            .iter()
            .map(|w| (Vector3::from(*w) - bg).norm_squared())
            .sum();
        (v / (3 * (count - 1)) as f64 / count as f64).sqrt()
    });
    (bg, bias_std)
}

/// Each motion between poses as Eq. 5's data, and its report (angle, turn, gravity error before).
pub(super) fn rotations(
    gyro: &[[f64; 3]],
    seg: &Segmentation,
    fit: &AccelFit,
    rate_hz: f64,
    settings: &CalibrationSettings,
    warnings: &mut Vec<String>,
) -> (Vec<RotationData>, Vec<RotationReport>) {
    let (ea, ba, means) = (fit.ea, fit.ba, &fit.means);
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
    (rotations, reports)
}

/// Enough large rotations for E_ω, or the error that says how to turn the board.
pub(super) fn check_rotations(
    reports: &[RotationReport],
    settings: &CalibrationSettings,
) -> Result<()> {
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
    Ok(())
}

/// E_ω, when the rotations reveal it (else the identity), and the sigmas of its entries.
pub(super) struct GyroFit {
    /// E_ω.
    pub eg: Matrix3<f64>,
    /// Whether E_ω was estimated.
    pub estimated: bool,
    /// 1-sigma of E_ω's entries, row by row.
    pub stds: Vec<Option<f64>>,
}

/// Eq. 5 over the used rotations.
pub(super) fn solve(
    rotations: &[RotationData],
    reports: &[RotationReport],
    warnings: &mut Vec<String>,
) -> GyroFit {
    let used_data: Vec<&RotationData> = rotations
        .iter()
        .zip(reports)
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
    GyroFit {
        eg,
        estimated: gyro_scale_estimated,
        stds: gstds,
    }
}

/// The data of one rotation for Eq. 5.
pub(super) struct RotationData {
    /// Bias-corrected raw gyro, rad/s, from the last sample of the pose before to the first of the pose after.
    pub gyro: Vec<Vector3<f64>>,
    pub dt_s: f64,
    pub g_before: Vector3<f64>,
    pub g_after: Vector3<f64>,
}

/// Attitude change over a rotation with the midpoint rule (second order): R = Π exp([½(ω_k + ω_{k+1}) dt]×).
pub(super) fn integrate(gyro: &[Vector3<f64>], e: &Matrix3<f64>, dt: f64) -> UnitQuaternion<f64> {
    let mut q = UnitQuaternion::identity();
    for w in gyro.windows(2) {
        q *= quat_exp(&(e * (w[0] + w[1]) * (0.5 * dt)));
    }
    q
}

/// Eq. 5 residual: gravity predicted after the rotation, Rᵀ g_before, minus the gravity measured then, over |g|.
pub(super) fn gravity_residual(r: &RotationData, e: &Matrix3<f64>) -> Vector3<f64> {
    let q = integrate(&r.gyro, e, r.dt_s);
    (q.inverse_transform_vector(&r.g_before) - r.g_after) / r.g_before.norm()
}

/// Angle between the predicted and the measured gravity after a rotation, deg.
pub(super) fn gravity_error_deg(r: &RotationData, e: &Matrix3<f64>) -> f64 {
    let q = integrate(&r.gyro, e, r.dt_s);
    let predicted = q.inverse_transform_vector(&r.g_before);
    let c = predicted.dot(&r.g_after) / (predicted.norm() * r.g_after.norm());
    c.clamp(-1.0, 1.0).acos().to_degrees()
}

struct GyroProblem<'a> {
    rotations: &'a [&'a RotationData],
    x: DVector<f64>,
}

pub(super) fn unpack_gyro(x: &DVector<f64>) -> Matrix3<f64> {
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

pub(super) fn local_gyro_bias(
    gyro: &[[f64; 3]],
    a: &super::segment::StaticPose,
    b: &super::segment::StaticPose,
) -> Vector3<f64> {
    (pose_mean(gyro, a) + pose_mean(gyro, b)) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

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

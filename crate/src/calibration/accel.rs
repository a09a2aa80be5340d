//! The accelerometer (Eq. 3): E_a and b_a from the static poses' mean specific force, by Levenberg–Marquardt.
use super::lsq::{clipped, conditioning, parameter_std, pose_mean, AXES};
use super::report::{Parameter, PoseReport};
use super::segment::Segmentation;
use super::settings::CalibrationSettings;
use crate::error::setting;
use crate::Result;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, Owned, Vector3};

/// The accelerometer's calibration, with what the report shows of it.
pub(super) struct AccelFit {
    /// E_a.
    pub ea: Matrix3<f64>,
    /// b_a, m/s^2.
    pub ba: Vector3<f64>,
    /// Whether E_a is upper triangular (else diagonal).
    pub triangular: bool,
    /// Each pose's mean specific force, uncalibrated, m/s^2.
    pub means: Vec<Vector3<f64>>,
    /// E_a and b_a with their sigmas.
    pub parameters: Vec<Parameter>,
    /// Each pose before and after.
    pub poses: Vec<PoseReport>,
    /// RMS of (|a_c| − g)/g over the poses after calibration, %.
    pub rms_percent: f64,
}

/// The checks every pose passes before Eq. 3: enough distinct orientations, no clipping, |a| near g.
pub(super) fn check_poses(accel: &[[f64; 3]], seg: &Segmentation, g: f64) -> Result<()> {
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
    Ok(())
}

/// Eq. 3 on the pose means; `warnings` gets what the user should know (a diagonal model, poorly spread poses).
pub(super) fn solve(
    accel: &[[f64; 3]],
    seg: &Segmentation,
    settings: &CalibrationSettings,
    warnings: &mut Vec<String>,
) -> Result<AccelFit> {
    let g = settings.gravity_mps2;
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
    Ok(AccelFit {
        ea,
        ba,
        triangular,
        means,
        parameters: accel_parameters,
        poses,
        rms_percent: accel_rms_percent,
    })
}

pub(super) fn unpack_accel(x: &DVector<f64>, triangular: bool) -> (Matrix3<f64>, Vector3<f64>) {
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
pub(super) fn accel_slots(triangular: bool) -> Vec<(usize, usize)> {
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
}

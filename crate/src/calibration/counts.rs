//! Sessions in raw ADC counts (imu_tk style: still poses between rotations). The solver of [`super::solve`]
//! starts from E = I, so each sensor is first brought near m/s² and rad/s by one scale factor found from the
//! session itself; the full calibration is then solved on the scaled session and the factor folded back in, so
//! the file turns counts straight into SI units: a_c = (k_a E_a) (a_r − b_a / k_a).
//!
//! - Accelerometer: k_a = g / median |ā| over the static poses (gravity is the only force there).
//! - Gyroscope: k_g minimises Σ ∠(R(k_g ω)ᵀ ĝ_before, ĝ_after)² over the rotations (Eq. 5 with E = k_g I).
//!   A scale 3x too large turns a half turn by 540°, which may also land near the gravity measured after it,
//!   so the first minimum from small k_g (the aliases lie above it) within 2x of the best cost is taken.
use super::gyro::{gravity_error_deg, local_gyro_bias, RotationData};
use super::lsq::pose_mean;
use super::segment::Segmentation;
use crate::error::setting;
use crate::Result;
use nalgebra::{Matrix3, Vector3};

/// Scales searched for the gyroscope, rad/s per count: 10⁻⁷ … 1 (an ITG-3200 is 1.2·10⁻³, an MPU6050 at its
/// finest range 1.3·10⁻⁴), on a log grid of this many points a decade.
const GYRO_SCALE_DECADES: (f64, f64) = (-7.0, 0.0);
const GRID_PER_DECADE: usize = 100;

/// m/s² per count of the accelerometer: g over the median |ā| of the static poses.
pub(super) fn accel_scale(
    accel: &[[f64; 3]],
    seg: &Segmentation,
    gravity_mps2: f64,
) -> Result<f64> {
    let mut norms: Vec<f64> = seg
        .poses
        .iter()
        .map(|p| pose_mean(accel, p).norm())
        .collect();
    norms.sort_by(f64::total_cmp);
    let median = norms.get(norms.len() / 2).copied().unwrap_or(0.0);
    if !(median.is_finite() && median > 0.0) {
        return Err(setting(
            "calibration.session",
            "the accelerometer reads 0 counts in every still pose: are its columns empty?",
        ));
    }
    Ok(gravity_mps2 / median)
}

/// The rotations between poses with the gyro in counts, bias removed; gravity directions from the poses.
fn rotations(
    gyro: &[[f64; 3]],
    accel: &[[f64; 3]],
    seg: &Segmentation,
    dt_s: f64,
) -> Vec<RotationData> {
    seg.motions
        .iter()
        .map(|m| {
            let (a, b) = (&seg.poses[m.from_pose], &seg.poses[m.to_pose]);
            let bias = local_gyro_bias(gyro, a, b);
            RotationData {
                gyro: gyro[a.last..=b.first]
                    .iter()
                    .map(|w| Vector3::from(*w) - bias)
                    .collect(),
                dt_s,
                g_before: pose_mean(accel, a),
                g_after: pose_mean(accel, b),
            }
        })
        .collect()
}

/// Mean squared gravity error over the rotations, deg², with E_ω = k I.
fn cost(rotations: &[RotationData], k: f64) -> f64 {
    let e = Matrix3::identity() * k;
    rotations
        .iter()
        .map(|r| gravity_error_deg(r, &e).powi(2))
        .sum::<f64>()
        / rotations.len() as f64
}

/// rad/s per count of the gyroscope, from the rotations between the session's poses.
pub(super) fn gyro_scale(
    gyro: &[[f64; 3]],
    accel: &[[f64; 3]],
    seg: &Segmentation,
    rate_hz: f64,
) -> Result<f64> {
    let rotations = rotations(gyro, accel, seg, 1.0 / rate_hz);
    if rotations.is_empty() {
        return Err(setting(
            "calibration.session",
            "the gyroscope is in counts and the session has no rotation between still poses to find its scale",
        ));
    }
    let (lo, hi) = GYRO_SCALE_DECADES;
    let n = ((hi - lo) * GRID_PER_DECADE as f64) as usize;
    let grid: Vec<f64> = (0..=n)
        .map(|i| 10f64.powf(lo + i as f64 / GRID_PER_DECADE as f64))
        .collect();
    let costs: Vec<f64> = grid.iter().map(|&k| cost(&rotations, k)).collect();
    let best = costs.iter().copied().fold(f64::INFINITY, f64::min);
    let first = (1..n)
        .find(|&i| {
            costs[i] <= costs[i - 1] && costs[i] <= costs[i + 1] && costs[i] <= 2.0 * best + 1.0
        })
        .unwrap_or_else(|| {
            costs
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(b.1))
                .map_or(0, |m| m.0)
        });
    // Golden-section search between the grid points either side, in log k.
    let (mut a, mut b) = (
        grid[first.saturating_sub(1)].ln(),
        grid[(first + 1).min(n)].ln(),
    );
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..40 {
        let (c, d) = (b - phi * (b - a), a + phi * (b - a));
        if cost(&rotations, c.exp()) <= cost(&rotations, d.exp()) {
            b = d;
        } else {
            a = c;
        }
    }
    let k = ((a + b) / 2.0).exp();
    let rms_deg = cost(&rotations, k).sqrt();
    if rms_deg > 20.0 {
        return Err(setting(
            "calibration.session",
            format!(
                "the gyroscope is in counts and no single scale makes its turns match the poses (best {k:.3e} \
                 rad/s per count leaves {rms_deg:.0}° of gravity error, RMS): are these the gyroscope's columns?"
            ),
        ));
    }
    Ok(k)
}

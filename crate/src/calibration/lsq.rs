//! Helpers of both solves: parameter sigmas, conditioning, clipping and pose means.
use nalgebra::{DMatrix, DVector, Vector3};

/// 1-sigma of each parameter from s² (JᵀJ)⁻¹, s² = SSR / (m − n); `None` without degrees of freedom.
pub(super) fn parameter_std(j: &DMatrix<f64>, residuals: &DVector<f64>) -> Vec<Option<f64>> {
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
pub(super) fn conditioning(j: &DMatrix<f64>) -> f64 {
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
pub(super) fn clipped(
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

pub(super) const AXES: [&str; 3] = ["x", "y", "z"];

pub(super) fn pose_mean(x: &[[f64; 3]], p: &super::segment::StaticPose) -> Vector3<f64> {
    let sum = x[p.first..=p.last]
        .iter()
        .fold(Vector3::zeros(), |s, a| s + Vector3::from(*a));
    sum / (p.last - p.first + 1) as f64
}

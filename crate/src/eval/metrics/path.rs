//! Errors against a truth track with a position at every sample (motion capture): pyshoe's ARMSE, the height
//! error, and how often the truth lies inside the filter's own 95 % region.
use super::{align_on_first_step, dist, inside_95};
use serde::Serialize;

/// Errors of an estimated track against a truth track sampled at the same instants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathErrors {
    /// pyshoe's "ARMSE" after alignment, m: the mean over samples of the RMS of the x and y errors,
    /// sqrt((e_x² + e_y²) / 2), which is the horizontal error's length over √2.
    pub armse_m: f64,
    /// RMS over samples of the height error, both heights relative to their start, m.
    pub height_rms_m: f64,
    /// Share of samples whose true horizontal position lies inside the filter's own 95 % region (0..1).
    pub coverage_95: f64,
    /// The alignment's rotation (estimate onto truth), rad.
    pub rotation_rad: f64,
    /// Samples compared (finite truth).
    pub samples: usize,
}

/// Compare `estimate` with `truth` (same length, nav frame, z up). Both start at their first point. The heading
/// is aligned as pyshoe aligns it: the estimate is turned about the start so that its first point at least
/// `align_after_m` horizontally from the start points the way the truth's point of the same sample does (pyshoe
/// uses 0.8 m). Samples with a NaN truth are skipped. `None` when the lengths differ or the estimate never gets
/// `align_after_m` from its start.
pub fn path_errors(
    estimate: &[[f64; 3]],
    pos_cov_xx_xy_yy_zz_m2: &[[f64; 4]],
    truth: &[[f64; 3]],
    align_after_m: f64,
) -> Option<PathErrors> {
    if estimate.len() != truth.len() || estimate.len() != pos_cov_xx_xy_yy_zz_m2.len() {
        return None;
    }
    let (e0, t0) = (
        *estimate.first()?,
        *truth.iter().find(|t| t[0].is_finite())?,
    );
    let xy = |p: [f64; 3]| [p[0], p[1]];
    let k = estimate
        .iter()
        .zip(truth)
        .position(|(e, t)| t[0].is_finite() && dist(xy(*e), xy(e0)) >= align_after_m)?;
    // The start onto the truth's start, and the estimate's point k onto the truth's direction to it.
    let a = align_on_first_step(&[xy(e0), xy(estimate[k])], &[xy(t0), xy(truth[k])], 1)?;
    let (mut sum_h, mut sum_z2, mut inside, mut n) = (0.0, 0.0, 0usize, 0usize);
    for ((e, t), c) in estimate.iter().zip(truth).zip(pos_cov_xx_xy_yy_zz_m2) {
        if !t.iter().all(|v| v.is_finite()) {
            continue;
        }
        let p = a.apply(xy(*e));
        let err = [t[0] - p[0], t[1] - p[1]];
        // RMSE_k = sqrt((e_x² + e_y²) / 2), as pyshoe's compute_error has it
        sum_h += err[0].hypot(err[1]) * std::f64::consts::FRAC_1_SQRT_2;
        sum_z2 += ((t[2] - t0[2]) - (e[2] - e0[2])).powi(2);
        inside += usize::from(inside_95(&a, [c[0], c[1], c[2]], err));
        n += 1;
    }
    if n == 0 {
        return None;
    }
    Some(PathErrors {
        armse_m: sum_h / n as f64,
        height_rms_m: (sum_z2 / n as f64).sqrt(),
        coverage_95: inside as f64 / n as f64,
        rotation_rad: a.rotation_rad,
        samples: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turned_copy_has_no_error_and_an_offset_is_measured() {
        // The truth walks along x, the estimate the same path along y (turned by +90°), 1 cm above.
        let truth: Vec<[f64; 3]> = (0..50).map(|k| [0.1 * k as f64, 0.0, 0.0]).collect();
        let est: Vec<[f64; 3]> = truth.iter().map(|t| [5.0, 2.0 + t[0], 0.01]).collect();
        let cov = vec![[1e-4, 0.0, 1e-4, 1e-4]; 50];
        let e = path_errors(&est, &cov, &truth, 0.8).unwrap();
        assert!(e.armse_m < 1e-12 && (e.rotation_rad + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(
            e.height_rms_m < 1e-12,
            "both heights are taken from their start"
        );
        assert_eq!(e.coverage_95, 1.0);
        // Shifted back along the path by 0.1 m after the start (the heading stays): error 0.1 m on 49 of 50
        // samples, outside σ = 1 cm; pyshoe divides the length by √2.
        let shifted: Vec<[f64; 3]> = est
            .iter()
            .enumerate()
            .map(|(k, p)| [p[0], p[1] - if k > 0 { 0.1 } else { 0.0 }, p[2]])
            .collect();
        let e = path_errors(&shifted, &cov, &truth, 0.8).unwrap();
        assert!(e.coverage_95 < 0.05, "{e:?}");
        assert!(
            (e.armse_m - 0.1 * 49.0 / 50.0 * std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9,
            "{e:?}"
        );
        assert!(
            path_errors(&est[..8], &cov[..8], &truth[..8], 0.8).is_none(),
            "never 0.8 m away"
        );
    }
}

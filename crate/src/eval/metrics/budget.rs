//! Error budget against footprints: how much of the per-step error comes from the strides' directions and how
//! much from their lengths. Each stride of the aligned estimate is rebuilt twice from the true start, once with
//! the footprints' direction and its own length, once with its own direction and the footprints' length.
use super::{dist, Alignment2d};
use serde::Serialize;

/// Stride statistics and the substituted walks' errors. Strides run from footprint k−1 to k.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ErrorBudget {
    /// Mean of (estimated − measured) stride length, m: negative when the strides come out short.
    pub stride_length_bias_m: f64,
    /// Mean |estimated − measured stride length|, m.
    pub stride_length_mae_m: f64,
    /// Root mean square of the stride direction error under the alignment, deg.
    pub stride_direction_rms_deg: f64,
    /// Mean per-step error, m, had every stride taken the footprints' direction and kept its own length.
    pub mean_with_true_directions_m: f64,
    /// Final error, m, of the same walk.
    pub final_with_true_directions_m: f64,
    /// Mean per-step error, m, had every stride taken the footprints' length and kept its own direction.
    pub mean_with_true_lengths_m: f64,
    /// Final error, m, of the same walk.
    pub final_with_true_lengths_m: f64,
}

/// One line for reports (the CLI, the datasets test): "strides 1.6 cm short on average (mean |error| 2.3 cm),
/// …", the substituted walks' mean and final errors.
impl std::fmt::Display for ErrorBudget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let way = if self.stride_length_bias_m < 0.0 {
            "short"
        } else {
            "long"
        };
        write!(
            f,
            "strides {:.1} cm {way} on average (mean |error| {:.1} cm), directions {:.1}° RMS off; mean error \
             with the footprints' stride directions {:.3} m (final {:.3} m), with their stride lengths {:.3} m \
             (final {:.3} m)",
            100.0 * self.stride_length_bias_m.abs(),
            100.0 * self.stride_length_mae_m,
            self.stride_direction_rms_deg,
            self.mean_with_true_directions_m,
            self.final_with_true_directions_m,
            self.mean_with_true_lengths_m,
            self.final_with_true_lengths_m
        )
    }
}

/// The budget of `estimate` (nav frame, one point per footprint, footprint 0 the start) against `truth` under
/// `alignment`. Zero-length strides have direction 0, so the result is always finite.
pub fn error_budget(
    estimate: &[[f64; 2]],
    truth: &[[f64; 2]],
    alignment: &Alignment2d,
) -> ErrorBudget {
    let n = estimate.len().min(truth.len());
    if n < 2 {
        return ErrorBudget::default();
    }
    let aligned: Vec<[f64; 2]> = estimate[..n].iter().map(|&p| alignment.apply(p)).collect();
    let stride = |p: &[[f64; 2]], k: usize| {
        let (dx, dy) = (p[k][0] - p[k - 1][0], p[k][1] - p[k - 1][1]);
        (dx.hypot(dy), dy.atan2(dx))
    };
    let (mut bias, mut mae, mut dir2) = (0.0, 0.0, 0.0);
    let mut with_dir = truth[0];
    let mut with_len = truth[0];
    let (mut sum_dir, mut sum_len) = (0.0, 0.0);
    let (mut last_dir, mut last_len) = (0.0, 0.0);
    for k in 1..n {
        let (len_est, dir_est) = stride(&aligned, k);
        let (len_true, dir_true) = stride(truth, k);
        bias += len_est - len_true;
        mae += (len_est - len_true).abs();
        dir2 += crate::math::wrap_angle(dir_est - dir_true).powi(2);
        // p_k = p_{k−1} + L (cos θ, sin θ), with one of L, θ taken from the footprints.
        with_dir = [
            with_dir[0] + len_est * dir_true.cos(),
            with_dir[1] + len_est * dir_true.sin(),
        ];
        with_len = [
            with_len[0] + len_true * dir_est.cos(),
            with_len[1] + len_true * dir_est.sin(),
        ];
        last_dir = dist(with_dir, truth[k]);
        last_len = dist(with_len, truth[k]);
        sum_dir += last_dir;
        sum_len += last_len;
    }
    // The start's error (0 by construction) counts in the mean, as in `step_errors`.
    let strides = (n - 1) as f64;
    ErrorBudget {
        stride_length_bias_m: bias / strides,
        stride_length_mae_m: mae / strides,
        stride_direction_rms_deg: (dir2 / strides).sqrt().to_degrees(),
        mean_with_true_directions_m: sum_dir / n as f64,
        final_with_true_directions_m: last_dir,
        mean_with_true_lengths_m: sum_len / n as f64,
        final_with_true_lengths_m: last_len,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::metrics::{align_on_first_step, step_errors};

    /// A zig-zag walk of 1.4 m strides.
    fn footprints() -> Vec<[f64; 2]> {
        let mut p = vec![[0.0, 0.0]];
        for k in 1..12 {
            let dir = if k % 2 == 0 { 0.2 } else { -0.1 } + 0.15 * (k / 4) as f64;
            let last = p[k - 1];
            p.push([last[0] + 1.4 * f64::cos(dir), last[1] + 1.4 * f64::sin(dir)]);
        }
        p
    }

    /// Each stride of `truth` scaled by `scale` and turned by `turn(k)`.
    fn distort(truth: &[[f64; 2]], scale: f64, turn: impl Fn(usize) -> f64) -> Vec<[f64; 2]> {
        let mut p = vec![truth[0]];
        for k in 1..truth.len() {
            let (dx, dy) = (truth[k][0] - truth[k - 1][0], truth[k][1] - truth[k - 1][1]);
            let (s, c) = turn(k).sin_cos();
            let last = p[k - 1];
            p.push([
                last[0] + scale * (c * dx - s * dy),
                last[1] + scale * (s * dx + c * dy),
            ]);
        }
        p
    }

    fn budget(estimate: &[[f64; 2]], truth: &[[f64; 2]]) -> (ErrorBudget, f64) {
        let a = align_on_first_step(estimate, truth, 1).unwrap();
        (
            error_budget(estimate, truth, &a),
            step_errors(estimate, truth, &a).mean_m,
        )
    }

    #[test]
    fn short_strides_are_length_error_and_the_true_lengths_remove_it() {
        let truth = footprints();
        let (b, mean) = budget(&distort(&truth, 0.98, |_| 0.0), &truth);
        assert!((b.stride_length_bias_m + 0.028).abs() < 1e-12, "{b:?}");
        assert!((b.stride_length_mae_m - 0.028).abs() < 1e-12, "{b:?}");
        assert!(b.stride_direction_rms_deg < 1e-9, "{b:?}");
        assert!(b.mean_with_true_lengths_m < 1e-12, "{b:?}");
        // Exact directions leave the walk as it is.
        assert!((b.mean_with_true_directions_m - mean).abs() < 1e-12 && mean > 0.1);
    }

    #[test]
    fn a_heading_drift_is_direction_error_and_the_true_directions_remove_it() {
        let truth = footprints();
        // From the second stride on, each is turned 1° more than the last (the first fixes the alignment).
        let drift = |k: usize| (k as f64 - 1.0) * 1f64.to_radians();
        let (b, mean) = budget(&distort(&truth, 1.0, drift), &truth);
        assert!(b.stride_length_bias_m.abs() < 1e-12 && b.stride_length_mae_m < 1e-12);
        let rms = ((0..11).map(|j| (j * j) as f64).sum::<f64>() / 11.0).sqrt();
        assert!((b.stride_direction_rms_deg - rms).abs() < 1e-9, "{b:?}");
        assert!(b.mean_with_true_directions_m < 1e-12, "{b:?}");
        assert!((b.mean_with_true_lengths_m - mean).abs() < 1e-12 && mean > 0.3);
        assert!(b.final_with_true_lengths_m > b.mean_with_true_lengths_m);
    }

    #[test]
    fn the_report_line_says_short_or_long() {
        let truth = footprints();
        let (short, _) = budget(&distort(&truth, 0.98, |_| 0.0), &truth);
        let (long, _) = budget(&distort(&truth, 1.01, |_| 0.0), &truth);
        assert!(
            short
                .to_string()
                .starts_with("strides 2.8 cm short on average (mean |error| 2.8 cm)"),
            "{short}"
        );
        assert!(
            long.to_string().starts_with("strides 1.4 cm long"),
            "{long}"
        );
    }

    #[test]
    fn a_perfect_walk_has_no_budget_and_degenerate_walks_stay_finite() {
        let truth = footprints();
        let (b, _) = budget(&truth, &truth);
        assert!(b.mean_with_true_directions_m < 1e-12 && b.mean_with_true_lengths_m < 1e-12);
        // A walk that never leaves the start: every stride is zero-length, directions 0.
        let still = vec![[0.0, 0.0]; truth.len()];
        let none = Alignment2d {
            rotation_rad: 0.0,
            translation_m: [0.0, 0.0],
        };
        let b = error_budget(&still, &truth, &none);
        for v in [
            b.stride_length_bias_m,
            b.stride_direction_rms_deg,
            b.mean_with_true_directions_m,
            b.mean_with_true_lengths_m,
        ] {
            assert!(v.is_finite(), "{b:?}");
        }
        assert!((b.stride_length_bias_m + 1.4).abs() < 1e-12);
        assert_eq!(
            error_budget(&still[..1], &truth, &none),
            ErrorBudget::default()
        );
    }
}

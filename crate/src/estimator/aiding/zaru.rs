//! ZARU, the zero angular rate update (beyond the paper; off by default, `ekf.zaru_enabled`): in stance the
//! foot does not turn, so the gyroscope reads its own bias.
use crate::estimator::ins::state::B_GYRO_BIAS;
use crate::estimator::ins::{ekf::UpdateReport, ErrorStateEkf, NavState};
use nalgebra::{Matrix3, Vector3};

/// ZARU over `samples` still samples whose measured angular rate averages `mean_gyro_in_body_radps`:
/// z = ω_m = b + n (the true rate is zero), h(x̂) = b̂, so y = ω̄_m − b̂ with H = [0 I 0 0 0] on the gyro bias
/// and R = σ² I / samples (`ekf.zaru_rate_var_rad2ps2` for one sample; the mean of n carries n times the
/// information).
pub fn zaru(
    ekf: &mut ErrorStateEkf,
    nav: &mut NavState,
    mean_gyro_in_body_radps: &Vector3<f64>,
    samples: usize,
) -> UpdateReport {
    let r = ekf.settings().zaru_rate_var_rad2ps2 / samples.max(1) as f64;
    // y = z − h(x̂) = ω̄_m − b̂
    let y = mean_gyro_in_body_radps - nav.gyro_bias_radps;
    ekf.update_block(nav, B_GYRO_BIAS, &y, &Matrix3::from_diagonal_element(r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::ins::ekf::test_support::*;
    use crate::estimator::ins::state::{GYRO_BIAS, N};
    use crate::estimator::ins::EkfSettings;
    use nalgebra::SMatrix;

    #[test]
    fn zaru_equals_a_dense_kalman_update_and_pulls_the_bias_towards_the_still_rate() {
        let p0 = random_spd(17);
        let mut ekf = with_covariance(&p0);
        let mut est = nav();
        let before = est;
        // A still foot whose gyro reads 0.02 rad/s more than the bias estimate on x.
        let still_rate = before.gyro_bias_radps + Vector3::new(0.02, 0.0, 0.0);
        let report = zaru(&mut ekf, &mut est, &still_rate, 4);
        let mut h = SMatrix::<f64, 3, N>::zeros();
        h.fixed_view_mut::<3, 3>(0, GYRO_BIAS.start)
            .copy_from(&Matrix3::identity());
        let r = Matrix3::identity() * EkfSettings::default().zaru_rate_var_rad2ps2 / 4.0;
        let s = h * p0 * h.transpose() + r;
        let k = p0 * h.transpose() * s.try_inverse().unwrap();
        let ikh = SMatrix::<f64, N, N>::identity() - k * h;
        // Joseph form
        let joseph = ikh * p0 * ikh.transpose() + k * r * k.transpose();
        assert!((ekf.covariance() - joseph).abs().max() < 1e-12);
        let y = Vector3::new(0.02, 0.0, 0.0);
        let dx = k * y;
        let moved = est.gyro_bias_radps - before.gyro_bias_radps;
        assert!((moved - dx.fixed_rows::<3>(GYRO_BIAS.start)).norm() < 1e-12);
        assert!(moved.x > 0.0, "the bias moves towards the still rate");
        let nis = (y.transpose() * s.try_inverse().unwrap() * y)[0];
        assert!((report.nis - nis).abs() < 1e-9 * nis.max(1.0));
    }
}

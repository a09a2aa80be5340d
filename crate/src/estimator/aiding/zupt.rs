//! ZUPT (§2.2): in stance the foot is still, so its velocity is a measurement of zero.
use crate::estimator::ins::state::B_VEL;
use crate::estimator::ins::{ekf::UpdateReport, EkfSettings, ErrorStateEkf, NavState};
use nalgebra::Matrix3;

/// ZUPT standing for `samples` consecutive still samples: z = 0 = v + noise, H = [0 0 0 I 0],
/// R = σ² I / samples (`ekf.zupt_velocity_var_m2ps2`; n independent zero-velocity measurements of a foot that
/// does not move carry n times the information of one). Corrects `nav` and resets δx.
pub fn zupt(ekf: &mut ErrorStateEkf, nav: &mut NavState, samples: usize) -> UpdateReport {
    let r = ekf.settings().zupt_velocity_var_m2ps2 / samples.max(1) as f64;
    // y = z − H x̂ = −v̂
    let y = -nav.vel_in_nav_mps;
    ekf.update_block(nav, B_VEL, &y, &Matrix3::from_diagonal_element(r))
}

/// Whether the stance sample just added, the `count`-th since the last ZUPT, carries the ZUPT: every
/// `every`-th (`ekf.zupt_max_rate_hz`), or every one while the filter's speed `speed_mps` is above
/// `ekf.zupt_every_sample_above_mps` (0 = off).
pub fn due(count: usize, every: usize, speed_mps: f64, s: &EkfSettings) -> bool {
    let fast_mps = s.zupt_every_sample_above_mps;
    count >= every || (count > 0 && fast_mps > 0.0 && speed_mps > fast_mps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::ins::ekf::test_support::*;
    use crate::estimator::ins::state::{N, POS, VEL};
    use nalgebra::SMatrix;

    #[test]
    fn a_fast_foot_is_stopped_at_every_sample_a_slow_one_at_the_rate() {
        let s = EkfSettings::default();
        assert_eq!(s.zupt_every_sample_above_mps, 0.5);
        // A runner's foot landing at 1.2 m/s: its first stance sample carries the ZUPT.
        assert!(due(1, 16, 1.2, &s));
        // A walker's at 0.2 m/s waits for the 16th, and so does any foot with the rule off.
        assert!(!due(1, 16, 0.2, &s) && due(16, 16, 0.2, &s));
        let off = EkfSettings {
            zupt_every_sample_above_mps: 0.0,
            ..s.clone()
        };
        assert!(!due(1, 16, 1.2, &off));
        // No sample since the last ZUPT: nothing to update with.
        assert!(!due(0, 16, 1.2, &s));
    }

    #[test]
    fn zupt_equals_dense_kalman_update() {
        let p0 = random_spd(11);
        let mut ekf = with_covariance(&p0);
        let mut est = nav();
        let before = est;
        zupt(&mut ekf, &mut est, 1);
        let mut h = SMatrix::<f64, 3, N>::zeros();
        h.fixed_view_mut::<3, 3>(0, VEL.start)
            .copy_from(&Matrix3::identity());
        let r = Matrix3::identity() * EkfSettings::default().zupt_velocity_var_m2ps2;
        let s = h * p0 * h.transpose() + r;
        let k = p0 * h.transpose() * s.try_inverse().unwrap();
        let ikh = SMatrix::<f64, N, N>::identity() - k * h;
        // Joseph form
        let joseph = ikh * p0 * ikh.transpose() + k * r * k.transpose();
        assert!((ekf.covariance() - joseph).abs().max() < 1e-12);
        let dx = k * (-before.vel_in_nav_mps);
        let moved = est.pos_in_nav_m - before.pos_in_nav_m;
        assert!((moved - dx.fixed_rows::<3>(POS.start)).norm() < 1e-12);
    }
}

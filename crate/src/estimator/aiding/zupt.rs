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

/// Which stance samples carry the ZUPT: every n-th (`ekf.zupt_max_rate_hz`: n = floor(rate / max rate), 1 when
/// 0), and, in a stance's first n samples, every one while the filter's speed is above
/// `ekf.zupt_every_sample_above_mps` (0 = off). A running stance is over by then; a longer stance goes on at
/// the rate, so a filter that stays fast (after a gap, or on a walk it cannot follow) costs at most n extra
/// updates a stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// n.
    pub every: usize,
    /// The speed above which every sample carries it, m/s (0 = off).
    pub fast_mps: f64,
}

impl Schedule {
    /// The schedule of the settings at `sample_rate_hz`.
    pub fn new(s: &EkfSettings, sample_rate_hz: f64) -> Self {
        let every = if s.zupt_max_rate_hz > 0.0 {
            ((sample_rate_hz / s.zupt_max_rate_hz).floor() as usize).max(1)
        } else {
            1
        };
        Self {
            every,
            fast_mps: s.zupt_every_sample_above_mps,
        }
    }

    /// Whether the stance sample just added carries the ZUPT: it is the `count`-th since the last ZUPT and `into`
    /// samples into its stance (before it), with the filter at `speed_mps`.
    pub fn due(&self, (count, into): (usize, usize), speed_mps: f64) -> bool {
        let fast = self.fast_mps > 0.0 && speed_mps > self.fast_mps;
        count >= self.every || (count > 0 && into < self.every && fast)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::ins::ekf::test_support::*;
    use crate::estimator::ins::state::{N, POS, VEL};
    use nalgebra::SMatrix;

    #[test]
    fn a_fast_foot_is_stopped_at_every_sample_a_slow_one_at_the_rate() {
        let s = Schedule::new(&EkfSettings::default(), 200.0);
        assert_eq!(
            s,
            Schedule {
                every: 16,
                fast_mps: 0.5
            }
        );
        // A runner's foot landing at 1.2 m/s: its first stance sample carries the ZUPT.
        assert!(s.due((1, 0), 1.2));
        // A walker's at 0.2 m/s waits for the 16th, and so does any foot with the rule off.
        assert!(!s.due((1, 0), 0.2) && s.due((16, 15), 0.2));
        // Past the stance's first 16 samples, the rate again, however fast the filter still is.
        assert!(s.due((1, 15), 1.2) && !s.due((1, 16), 1.2));
        let off = Schedule { fast_mps: 0.0, ..s };
        assert!(!off.due((1, 0), 1.2));
        // No sample since the last ZUPT: nothing to update with.
        assert!(!s.due((0, 0), 1.2));
        // The paper's schedule: every sample.
        let paper = EkfSettings {
            zupt_max_rate_hz: 0.0,
            ..EkfSettings::default()
        };
        assert_eq!(Schedule::new(&paper, 200.0).every, 1);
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

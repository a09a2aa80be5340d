//! Aiding measurements, one file each (§2.2, §2.4 and beyond the paper). Each builds its innovation y, its H
//! and its R and applies them through one of the filter's generic updates
//! ([`ErrorStateEkf::update_block`](crate::estimator::ins::ErrorStateEkf::update_block),
//! [`scalar_update`](crate::estimator::ins::ErrorStateEkf::scalar_update),
//! [`dense_update`](crate::estimator::ins::ErrorStateEkf::dense_update)); each says when it applies. The
//! tracker ([`crate::estimator::tracker`]) only schedules them.
//!
//! | file | measures | H on | when |
//! |---|---|---|---|
//! | [`zupt`] | velocity = 0 | VEL | every stance sample (or every n-th, `ekf.zupt_max_rate_hz`) |
//! | [`zaru`] | angular rate = 0 | GYRO_BIAS | with the ZUPT, when `ekf.zaru_enabled` (off by default) |
//! | [`level`] | height = the floor's | POS z | with the ZUPT, near the floor's height |
//! | [`hdr`] | yaw = the previous footstep's (Eq. 7) | ATT | at the end of a stance, when |Δψ| ≤ 5° |
//! | [`hde`] | yaw = the building's grid | ATT | at the end of a straight stride near the grid (off by default) |
//! | [`range`] | horizontal ranges to the other foot | POS, ATT | at an ultrasound pulse ([`range::PulseAiding`]) |
pub mod hde;
pub mod hdr;
pub mod heading;
pub mod level;
pub mod range;
pub mod zaru;
pub mod zupt;

use nalgebra::Vector3;

/// The still samples a stance update stands for, gathered by the tracker since the previous one: what every
/// stance measurement reads (the count scales R; the mean rate is ZARU's measurement). A new stance
/// measurement takes what it needs from here (add a sum when one needs it), and is one more line in the
/// tracker's `stance_update`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StanceSamples {
    /// Samples.
    pub count: usize,
    /// Sum of the measured angular rate, rad/s, body frame.
    pub gyro_sum_radps: Vector3<f64>,
}

impl StanceSamples {
    /// One more still sample.
    pub fn add(&mut self, gyro_in_body_radps: &[f64; 3]) {
        self.count += 1;
        self.gyro_sum_radps += Vector3::from(*gyro_in_body_radps);
    }

    /// Their mean measured angular rate, rad/s, body frame.
    pub fn mean_gyro_radps(&self) -> Vector3<f64> {
        self.gyro_sum_radps / self.count.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use crate::estimator::ins::ekf::test_support::*;
    use crate::estimator::ins::{EkfSettings, ErrorStateEkf};
    use nalgebra::Vector3;

    #[test]
    fn covariance_stays_symmetric_positive_definite_over_a_long_run() {
        let mut ekf = ErrorStateEkf::new(&EkfSettings::default());
        let mut est = nav();
        for k in 0..200_000 {
            let t = k as f64 * 0.005;
            let accel = Vector3::new(
                3.0 * (7.0 * t).sin(),
                2.0 * (5.0 * t).cos(),
                9.8 + 4.0 * (9.0 * t).sin(),
            );
            let gyro = Vector3::new(
                2.0 * (3.0 * t).sin(),
                4.0 * (6.0 * t).cos(),
                0.5 * (2.0 * t).sin(),
            );
            let lin = est.propagate(&accel, &gyro, 0.005, 9.81);
            ekf.predict(&lin);
            if (k / 100) % 2 == 0 {
                super::zupt::zupt(&mut ekf, &mut est, 1);
                let floor = est.pos_in_nav_m.z - 0.02;
                let _ = super::level::level_hold(&mut ekf, &mut est, floor, 1);
            }
            if k % 200 == 199 {
                let reference = est.yaw_rad() + 0.01;
                let _ = super::hdr::hdr(&mut ekf, &mut est, reference);
            }
        }
        let p = ekf.covariance();
        assert_eq!(p, p.transpose());
        let eig = p.symmetric_eigenvalues();
        assert!(eig.iter().all(|&e| e > 0.0), "eigenvalues {eig}");
    }
}

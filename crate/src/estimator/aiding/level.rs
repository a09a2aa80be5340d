//! Level-floor hold (not in the paper; HDR's rule applied to height): a stance near the height of the floor
//! the foot stands on is taken to stand on that floor, and the difference is drift.
use crate::estimator::ins::state::B_POS;
use crate::estimator::ins::{ekf::UpdateReport, EkfSettings, ErrorStateEkf, NavState};
use nalgebra::Vector3;

/// The height of the floor the foot stands on, m: the start's, until a footstep lands beyond
/// `ekf.level_threshold_m` from it (a stair or a slope); that footstep's height is then the new floor. The
/// footstep must have stood: a stance that began moving and never slowed (a foot lowered down a stair) stood on
/// nothing, and the real floor is below it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Floor {
    /// Height, m, nav frame.
    pub height_m: f64,
}

impl Floor {
    /// A footstep landed at height `z_m`, the foot standing on it (`stood`) or not: beyond the threshold a
    /// standing footstep is a new floor.
    pub fn footstep(&mut self, s: &EkfSettings, z_m: f64, stood: bool) {
        if stood && (z_m - self.height_m).abs() > s.level_threshold_m {
            self.height_m = z_m;
        }
    }
}

/// A stance whose height is within `ekf.level_threshold_m` of the floor height `reference_height_m` stands on
/// that floor: scalar update z = p_z with H = e_z on the position block, y = −(p_z − floor),
/// R = `ekf.level_height_var_m2` / samples. `None` (no update) when disabled or when the difference exceeds
/// the threshold: a stair or a slope.
pub fn level_hold(
    ekf: &mut ErrorStateEkf,
    nav: &mut NavState,
    reference_height_m: f64,
    samples: usize,
) -> Option<UpdateReport> {
    let s = ekf.settings();
    let delta = nav.pos_in_nav_m.z - reference_height_m;
    if !s.level_enabled || delta.abs() > s.level_threshold_m {
        return None;
    }
    let var = s.level_height_var_m2 / samples.max(1) as f64;
    Some(ekf.scalar_update(nav, B_POS, &Vector3::z(), -delta, var))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::ins::ekf::test_support::*;
    use crate::estimator::ins::state::{N, POS};
    use nalgebra::SMatrix;

    #[test]
    fn level_hold_equals_dense_kalman_update_and_leaves_a_stair_alone() {
        let p0 = random_spd(13);
        let settings = EkfSettings::default();
        let mut ekf = with_covariance(&p0);
        let mut est = nav();
        est.pos_in_nav_m.z = 0.04;
        let before = est;
        let report = level_hold(&mut ekf, &mut est, 0.0, 2).expect("within the threshold");
        let mut h = SMatrix::<f64, 1, N>::zeros();
        h[(0, POS.start + 2)] = 1.0;
        let r = settings.level_height_var_m2 / 2.0;
        let s = (h * p0 * h.transpose())[0] + r;
        let k = p0 * h.transpose() / s;
        let ikh = SMatrix::<f64, N, N>::identity() - k * h;
        let joseph = ikh * p0 * ikh.transpose() + k * r * k.transpose();
        assert!((ekf.covariance() - joseph).abs().max() < 1e-12);
        let dx = k * (-0.04);
        let moved = est.pos_in_nav_m - before.pos_in_nav_m;
        assert!((moved - dx.fixed_rows::<3>(POS.start)).norm() < 1e-12);
        assert!(
            moved.z < 0.0 && est.pos_in_nav_m.z > 0.0,
            "pulled down, not past"
        );
        assert!((report.nis - 0.04 * 0.04 / s).abs() < 1e-12);
        // A riser above the threshold is a real change of level: no update.
        let mut stair = nav();
        stair.pos_in_nav_m.z = settings.level_threshold_m + 0.01;
        let mut ekf = with_covariance(&p0);
        assert!(level_hold(&mut ekf, &mut stair, 0.0, 1).is_none());
        assert_eq!(stair.pos_in_nav_m.z, settings.level_threshold_m + 0.01);
        assert!((ekf.covariance() - p0).abs().max() < 1e-15);
    }

    #[test]
    fn only_a_footstep_that_stood_sets_a_floor() {
        let s = EkfSettings::default();
        let mut floor = Floor::default();
        // Within the threshold: the same floor, whether it stood or not.
        floor.footstep(&s, 0.05, true);
        assert_eq!(floor.height_m, 0.0);
        // A stance taken mid-descent (the foot never slowed) 0.4 m up: no floor there.
        floor.footstep(&s, 0.4, false);
        assert_eq!(floor.height_m, 0.0);
        // A foot that stood 0.4 m up: a stair, the new floor.
        floor.footstep(&s, 0.4, true);
        assert_eq!(floor.height_m, 0.4);
        // Lowered past the threshold without standing: the floor stays until the foot stands.
        floor.footstep(&s, 0.15, false);
        assert_eq!(floor.height_m, 0.4);
        floor.footstep(&s, 0.02, true);
        assert_eq!(floor.height_m, 0.02);
    }
}

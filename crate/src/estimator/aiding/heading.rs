//! The heading as a measurement: the yaw model HDR and HDE share.
use crate::estimator::ins::state::B_ATT;
use crate::estimator::ins::{ekf::UpdateReport, ErrorStateEkf, NavState};
use nalgebra::Vector3;

/// ∂ψ/∂δφ for ψ = atan2(C_10, C_00) under C_true = exp([δφ]×) C:
/// dψ = δφ_z − (C_00 C_20 δφ_x + C_10 C_20 δφ_y) / (C_00² + C_10²).
pub fn yaw_jacobian(nav: &NavState) -> Vector3<f64> {
    let c = nav.nav_from_body.to_rotation_matrix();
    let (c00, c10, c20) = (c[(0, 0)], c[(1, 0)], c[(2, 0)]);
    let n = (c00 * c00 + c10 * c10).max(1e-12);
    Vector3::new(-c00 * c20 / n, -c10 * c20 / n, 1.0)
}

/// The heading is `error_rad` off: scalar update y = −error, H = ∂ψ/∂δφ, R = `var_rad2`.
pub fn yaw_update(
    ekf: &mut ErrorStateEkf,
    nav: &mut NavState,
    error_rad: f64,
    var_rad2: f64,
) -> UpdateReport {
    let h = yaw_jacobian(nav);
    ekf.scalar_update(nav, B_ATT, &h, -error_rad, var_rad2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::ins::ekf::inject;
    use crate::estimator::ins::ekf::test_support::*;
    use crate::math::wrap_angle;

    #[test]
    fn yaw_jacobian_matches_finite_differences() {
        let est = nav();
        let h = yaw_jacobian(&est);
        let eps = 1e-7;
        for j in 0..3 {
            let mut dx = [Vector3::zeros(); 5];
            dx[B_ATT][j] = eps;
            let mut t = est;
            inject(&mut t, &dx);
            let numeric = wrap_angle(t.yaw_rad() - est.yaw_rad()) / eps;
            assert!(
                (numeric - h[j]).abs() < 1e-5,
                "H[{j}]: analytic {} numeric {numeric}",
                h[j]
            );
        }
    }
}

//! HDR, Heuristic Drift Reduction (Eq. 7): a footstep's heading should equal the previous footstep's.
use super::heading::yaw_update;
use crate::estimator::ins::{ekf::UpdateReport, ErrorStateEkf, NavState};
use crate::math::wrap_angle;

/// HDR against the previous footstep's yaw `reference_yaw_rad`: scalar update with H = ∂ψ/∂δφ and
/// R = `ekf.hdr_yaw_var_rad2`. `None` (no update) when disabled or when |Δψ| exceeds `ekf.hdr_threshold_deg`:
/// a real turn.
pub fn hdr(
    ekf: &mut ErrorStateEkf,
    nav: &mut NavState,
    reference_yaw_rad: f64,
) -> Option<UpdateReport> {
    let yaw = nav.yaw_rad();
    let delta = wrap_angle(yaw - reference_yaw_rad);
    // Eq. (7): m_HDR = Δψ if |Δψ| <= 5°, else 0 (no update)
    let s = ekf.settings();
    if !s.hdr_enabled || delta.abs() > s.hdr_threshold_deg.to_radians() {
        return None;
    }
    let var = s.hdr_yaw_var_rad2;
    Some(yaw_update(ekf, nav, delta, var))
}

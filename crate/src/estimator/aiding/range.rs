//! Inter-foot ranges as an EKF measurement (beyond the paper): horizontal ranges from receivers on this foot
//! to a point on the other foot. Where the point comes from (the right foot's transmitter, fixed while it
//! stands) is the IMU/US system's business: it plugs into the tracker as a [`PulseAiding`].
use crate::estimator::ins::state::{ATT, N, POS};
use crate::estimator::ins::{ErrorStateEkf, NavState};
use crate::recording::UltrasoundFrame;
use nalgebra::{DMatrix, DVector, Matrix2, Vector3};
use serde::Serialize;

/// Horizontal range from a receiver on the foot to a point in the nav frame, and its Jacobian row.
/// h = |P(p + C r_b) − L| with P the horizontal projection. Under δp and C_true = exp([δφ]×) C the receiver
/// moves by δp + δφ × (C r_b), so with u the horizontal unit vector towards the receiver:
/// ∂h/∂δp = uᵀ and ∂h/∂δφ = ((C r_b) × u)ᵀ.
pub fn horizontal_range(
    nav: &NavState,
    receiver_in_body_m: &Vector3<f64>,
    point_in_nav_m: &[f64; 2],
) -> (f64, Vector3<f64>, Vector3<f64>) {
    let arm = nav.nav_from_body * receiver_in_body_m;
    let at = nav.pos_in_nav_m + arm;
    let d = Vector3::new(at.x - point_in_nav_m[0], at.y - point_in_nav_m[1], 0.0);
    let h = d.norm();
    let u = if h > 1e-9 { d / h } else { Vector3::zeros() };
    (h, u, arm.cross(&u))
}

/// One pulse's ranges to a point of the other foot.
#[derive(Debug, Clone, Copy)]
pub struct RangeMeasurement<'a> {
    /// Receivers on this foot, m, body frame.
    pub receivers_in_body_m: &'a [Vector3<f64>],
    /// Horizontal range from each receiver to the point, m.
    pub ranges_m: &'a [f64],
    /// The point's horizontal position, m, nav frame.
    pub point_in_nav_m: [f64; 2],
    /// Its covariance, m^2.
    pub point_cov_m2: Matrix2<f64>,
    /// Range noise, variance, m^2.
    pub range_var_m2: f64,
    /// Updates whose NIS exceeds this are rejected.
    pub nis_gate: f64,
}

/// Outcome of an inter-foot range update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeUpdateReport {
    /// Ranges in the update.
    pub ranges: usize,
    /// RMS innovation, m.
    pub rms_innovation_m: f64,
    /// Normalised innovation squared.
    pub nis: f64,
    /// Whether it was applied (false: the NIS gate rejected it).
    pub applied: bool,
}

/// The range update: y_i = ρ_i − h_i(x̂), H rows from [`horizontal_range`] on POS and ATT,
/// R = σ² I + U Σ_L Uᵀ (the point's error is common to all ranges; U stacks the unit vectors). Rejected when
/// the NIS exceeds the gate. `None` without ranges or when S is singular.
pub fn range_update(
    ekf: &mut ErrorStateEkf,
    nav: &mut NavState,
    z: &RangeMeasurement,
) -> Option<RangeUpdateReport> {
    let m = z.ranges_m.len().min(z.receivers_in_body_m.len());
    if m == 0 {
        return None;
    }
    let mut h = DMatrix::<f64>::zeros(m, N);
    let mut y = DVector::<f64>::zeros(m);
    let mut u2 = DMatrix::<f64>::zeros(m, 2);
    for i in 0..m {
        let (pred, u, d_att) = horizontal_range(nav, &z.receivers_in_body_m[i], &z.point_in_nav_m);
        y[i] = z.ranges_m[i] - pred;
        for k in 0..3 {
            h[(i, POS.start + k)] = u[k];
            h[(i, ATT.start + k)] = d_att[k];
        }
        u2[(i, 0)] = u.x;
        u2[(i, 1)] = u.y;
    }
    // R = σ² I + U Σ_L Uᵀ
    let r = DMatrix::<f64>::identity(m, m) * z.range_var_m2 + &u2 * z.point_cov_m2 * u2.transpose();
    let rms = (y.norm_squared() / m as f64).sqrt();
    let done = ekf.dense_update(nav, &h, &y, r, z.nis_gate)?;
    Some(RangeUpdateReport {
        ranges: m,
        rms_innovation_m: rms,
        nis: done.nis,
        applied: done.applied,
    })
}

/// Counters of the range aiding.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RangeAidingDiagnostics {
    /// Right-foot positions fixed (one per right-leading window with a fix).
    pub anchors: usize,
    /// Range updates applied.
    pub updates: usize,
    /// Range updates rejected by the NIS gate.
    pub rejected: usize,
    /// Mean NIS of the applied updates.
    pub mean_nis: f64,
    /// Mean RMS innovation of the applied updates, m.
    pub mean_rms_innovation_m: f64,
}

/// A source of range updates that the tracker drives: stance ends and pulses, in time order. The IMU/US
/// system's [`RangeAiding`](crate::systems::imu_us::RangeAiding) is one.
pub trait PulseAiding: std::fmt::Debug + Send {
    /// A stance of this foot ended at `time_s`, at height `pos_z_m` with heading `heading_rad`.
    fn stance_ended(&mut self, time_s: f64, pos_z_m: f64, heading_rad: f64);
    /// A pulse, at the filter's time: update `nav` and `ekf` if it carries a range measurement.
    fn pulse(&mut self, pulse: &UltrasoundFrame, nav: &mut NavState, ekf: &mut ErrorStateEkf);
    /// Counters so far.
    fn diagnostics(&self) -> RangeAidingDiagnostics;
    /// A copy, for [`Clone`] of the tracker.
    fn boxed_clone(&self) -> Box<dyn PulseAiding>;
}

impl Clone for Box<dyn PulseAiding> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::ins::ekf::inject;
    use crate::estimator::ins::ekf::test_support::*;
    use crate::estimator::ins::state::{B_ATT, B_POS};
    use nalgebra::SMatrix;

    #[test]
    fn range_jacobian_matches_finite_differences() {
        let est = nav();
        let rx = Vector3::new(-0.1, 0.045, 0.015);
        let point = [1.4, -1.7];
        let (h0, dp, da) = horizontal_range(&est, &rx, &point);
        let eps = 1e-7;
        for (b, analytic) in [(B_POS, dp), (B_ATT, da)] {
            for j in 0..3 {
                let mut dx = [Vector3::zeros(); 5];
                dx[b][j] = eps;
                let mut t = est;
                inject(&mut t, &dx);
                let numeric = (horizontal_range(&t, &rx, &point).0 - h0) / eps;
                assert!(
                    (numeric - analytic[j]).abs() < 1e-6,
                    "block {b} [{j}]: analytic {} numeric {numeric}",
                    analytic[j]
                );
            }
        }
    }

    #[test]
    fn range_update_equals_a_dense_kalman_update_and_pulls_towards_the_ranges() {
        let p0 = random_spd(11);
        let mut ekf = with_covariance(&p0);
        let mut est = nav();
        let receivers = [
            Vector3::new(-0.075, 0.045, 0.015),
            Vector3::new(-0.095, 0.025, 0.015),
            Vector3::new(-0.105, 0.0, 0.015),
        ];
        let point = [0.6, -2.3];
        // Ranges from a foot 2 cm further along x than the estimate.
        let mut truth = est;
        truth.pos_in_nav_m.x += 0.02;
        let ranges: Vec<f64> = receivers
            .iter()
            .map(|r| horizontal_range(&truth, r, &point).0)
            .collect();
        let cov = nalgebra::Matrix2::new(1e-5, 2e-6, 2e-6, 4e-5);
        let var = 0.004f64.powi(2);
        let before = est;
        let z = RangeMeasurement {
            receivers_in_body_m: &receivers,
            ranges_m: &ranges,
            point_in_nav_m: point,
            point_cov_m2: cov,
            range_var_m2: var,
            nis_gate: 1e9,
        };
        let report = range_update(&mut ekf, &mut est, &z).unwrap();
        assert!(report.applied && report.ranges == 3);
        // Dense reference: K = P Hᵀ S⁻¹, P⁺ = (I − K H) P.
        let h = SMatrix::<f64, 3, N>::from_fn(|i, c| {
            let (_, dp, da) = horizontal_range(&before, &receivers[i], &point);
            match c {
                c if POS.contains(&c) => dp[c - POS.start],
                c if ATT.contains(&c) => da[c - ATT.start],
                _ => 0.0,
            }
        });
        let u = SMatrix::<f64, 3, 2>::from_fn(|i, k| h[(i, POS.start + k)]);
        let r = nalgebra::Matrix3::identity() * var + u * cov * u.transpose();
        let s = h * p0 * h.transpose() + r;
        let k = p0 * h.transpose() * s.try_inverse().unwrap();
        let want = (SMatrix::<f64, N, N>::identity() - k * h) * p0;
        let got = ekf.covariance();
        assert!((got - want).abs().max() < 1e-12);
        assert!((got - got.transpose()).abs().max() == 0.0);
        let y = nalgebra::Vector3::from_fn(|i, _| {
            ranges[i] - horizontal_range(&before, &receivers[i], &point).0
        });
        let dx = k * y;
        assert!(
            (est.pos_in_nav_m - before.pos_in_nav_m - dx.fixed_rows::<3>(POS.start)).norm() < 1e-12
        );
        // Moved towards the true position along x.
        assert!(est.pos_in_nav_m.x > before.pos_in_nav_m.x);
        // A gate below the NIS leaves state and covariance alone.
        let mut ekf2 = with_covariance(&p0);
        let mut est2 = before;
        let gated = RangeMeasurement {
            nis_gate: 1e-9,
            ..z
        };
        let r2 = range_update(&mut ekf2, &mut est2, &gated).unwrap();
        assert!(!r2.applied);
        assert_eq!(est2.pos_in_nav_m, before.pos_in_nav_m);
        assert!((ekf2.covariance() - p0).abs().max() == 0.0);
    }
}

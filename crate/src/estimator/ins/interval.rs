//! One interval between two samples through the strapdown and the covariance: n steps of one sample period
//! when samples were lost on the link, the lost ones interpolated; one step capped at `ekf.max_dt_s` when the
//! interval is longer than that. (Past `ekf.gap_restart_s` the tracker does not integrate at all:
//! [`super::ErrorStateEkf::restart_after_gap`].)
use super::{EkfSettings, ErrorStateEkf, NavState};
use nalgebra::Vector3;

/// A sample's specific force (m/s², body) and angular rate (rad/s, body).
pub type Motion = (Vector3<f64>, Vector3<f64>);

/// How an interval was integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interval {
    /// One step: no sample lost.
    Step,
    /// n ≥ 2 steps, the lost samples interpolated.
    Bridged,
    /// One step capped at `ekf.max_dt_s`; the rest of the interval is lost.
    Capped,
}

/// Integrate from `before` to `after`, `(dt_s, period_s)`: `dt_s` apart at a nominal sample period `period_s`. A gap of n
/// sample intervals is bridged in n steps, the missing samples interpolated linearly (the j-th at j/n of the
/// way); one sample for the whole gap would turn the foot at one rate through it. `repair_var_radps2` is the
/// gyro repair's variance of the sample after.
pub fn integrate(
    nav: &mut NavState,
    ekf: &mut ErrorStateEkf,
    (a0, g0): Motion,
    (a1, g1): Motion,
    (mut dt_s, period_s): (f64, f64),
    repair_var_radps2: Vector3<f64>,
    s: &EkfSettings,
) -> Interval {
    let capped = dt_s > s.max_dt_s;
    let n = if capped {
        dt_s = s.max_dt_s;
        1
    } else {
        ((dt_s / period_s).round() as usize).clamp(1, 64)
    };
    for j in 1..=n {
        // The last step takes the sample after as it is.
        let (accel, gyro) = if j == n {
            (a1, g1)
        } else {
            let u = j as f64 / n as f64;
            (a0.lerp(&a1, u), g0.lerp(&g1, u))
        };
        let mut lin = nav.propagate(&accel, &gyro, dt_s / n as f64, s.gravity_mps2);
        lin.gyro_repair_var_radps2 = repair_var_radps2;
        ekf.predict(&lin);
    }
    match n {
        _ if capped => Interval::Capped,
        1 => Interval::Step,
        _ => Interval::Bridged,
    }
}

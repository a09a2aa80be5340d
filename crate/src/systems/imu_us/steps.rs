//! The IMU/US system (§2.5): each left-foot step from two ultrasound fixes of the standing right foot, fused with
//! the IMU step by the paper's weighted average, and fed back into the trajectory.
//!
//! Leading-leg selection (Fig. 1): when the left foot's stance ends, the right foot lands ahead: the right's back
//! transmitter (id 1) and the left's forward receivers are active. When the left foot lands again, it leads:
//! the right's front transmitter (id 0) and the left's backward receivers. Each fix is a transmitter position in
//! the navigation frame, from the receivers placed by the INS pose at the pulse time (so the left foot may be
//! rocking), in the horizontal plane: ranges are reduced by the height difference. The right foot stands still
//! between the two fixes, so
//!   step_US = (T_back − L_k) − (T_front − L_{k+1}) + Rz(ψ_R) (tx_front − tx_back),
//! with ψ_R taken as the mean of the left foot's headings at the two stances.
use super::trilateration::{trilaterate, Fix, FixFailure, TrilaterationSettings};
use super::UltrasoundGeometry;
use crate::error::setting;
use crate::estimator::Trajectory;
use crate::recording::UltrasoundFrame;
use crate::Result;
use nalgebra::{Matrix2, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// IMU/US settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UltrasoundSettings {
    /// Transducer geometry and the speed of sound.
    pub geometry: UltrasoundGeometry,
    /// Trilateration.
    pub trilateration: TrilaterationSettings,
    /// The right foot lands about this long after the left foot's stance ends (the heel rises first); pulses
    /// before it see a moving foot, s.
    pub right_landing_delay_s: f64,
    /// Pulses used up to this long after the end of a stance (right foot landing ahead), s.
    pub after_stance_s: f64,
    /// Pulses used before the start of the next stance (left foot landing), s.
    pub before_stance_s: f64,
    /// Fixes of one window further than this from their median are dropped, m.
    pub cluster_radius_m: f64,
    /// Fixes kept per window, from the end where the right foot stands still: the last ones after it lands
    /// (it is still settling through its heel rocker before), the first ones before the left lands (its heel
    /// rises after). Pulses in between see a moving transmitter.
    pub settled_fixes: usize,
    /// How the ultrasound and IMU steps are combined.
    pub fusion: StepFusion,
    /// Paper's fusion: IMU step error, 1-sigma, as a fraction of the displacement on each axis. Not given in
    /// the paper; an assumption.
    pub imu_error_fraction: f64,
    /// Paper's fusion: ultrasound step error, 1-sigma, as a fraction of the displacement on each axis.
    pub us_error_fraction: f64,
    /// Floor of both sigmas, m (so a zero displacement on an axis does not get infinite weight).
    pub error_floor_m: f64,
    /// An ultrasound step further than this from the IMU step is not used, m.
    pub max_disagreement_m: f64,
    /// Covariance fusion: IMU step error along the step, 1-sigma, fraction of the step length.
    pub imu_along_error_fraction: f64,
    /// Covariance fusion: IMU step error across the step, 1-sigma, fraction of the step length. Heading drift is
    /// not in it: the ultrasound step is turned into the nav frame by the same INS heading and shares it.
    pub imu_cross_error_fraction: f64,
    /// Covariance fusion: error of the ultrasound step beyond the fixes' covariances (the right foot's rocking
    /// between the fixes, and biases that repeat from step to step), 1-sigma per axis, m. 0.05: of 0.005, 0.01,
    /// 0.02 and 0.05, the one that brought IMU/US closest to IMU on simulated fit seeds (issue 28, docs/RESULTS.md
    /// "Fusion that never hurts"); at 0.005 IMU/US was 114 % of IMU there.
    pub us_model_error_m: f64,
}

/// How the ultrasound step and the IMU step are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StepFusion {
    /// §2.5: a weighted average per nav axis, each sensor's sigma proportional to the displacement it measures.
    Paper,
    /// Beyond the paper: inverse-covariance weighting, the ultrasound step with the covariance of its two fixes
    /// (tight along the step, loose across it: the receivers span a few centimetres), the IMU step with sigmas
    /// along and across the step.
    Covariance,
}

impl Default for UltrasoundSettings {
    fn default() -> Self {
        Self {
            geometry: UltrasoundGeometry::default(),
            trilateration: TrilaterationSettings::default(),
            right_landing_delay_s: 0.12,
            after_stance_s: 0.45,
            before_stance_s: 0.35,
            cluster_radius_m: 0.03,
            settled_fixes: 1,
            fusion: StepFusion::Covariance,
            imu_error_fraction: 0.05,
            us_error_fraction: 0.02,
            error_floor_m: 0.005,
            max_disagreement_m: 0.15,
            imu_along_error_fraction: 0.01,
            imu_cross_error_fraction: 0.005,
            us_model_error_m: 0.05,
        }
    }
}

impl UltrasoundSettings {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        self.geometry.validate("ultrasound.geometry")?;
        self.trilateration.validate()?;
        if self.settled_fixes == 0 {
            return Err(setting("ultrasound.settled_fixes", "must be at least 1"));
        }
        for (name, v) in [
            ("right_landing_delay_s", self.right_landing_delay_s),
            ("after_stance_s", self.after_stance_s),
            ("before_stance_s", self.before_stance_s),
            ("cluster_radius_m", self.cluster_radius_m),
            ("imu_error_fraction", self.imu_error_fraction),
            ("us_error_fraction", self.us_error_fraction),
            ("error_floor_m", self.error_floor_m),
            ("max_disagreement_m", self.max_disagreement_m),
            ("imu_along_error_fraction", self.imu_along_error_fraction),
            ("imu_cross_error_fraction", self.imu_cross_error_fraction),
            ("us_model_error_m", self.us_model_error_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(setting(&format!("ultrasound.{name}"), "must be positive"));
            }
        }
        Ok(())
    }
}

/// One window's combined fix: the transmitter in the nav frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowFix {
    /// Transmitter (0 = front, 1 = back).
    pub transmitter: u8,
    /// Pulses with a fix / pulses in the window.
    pub fixes: usize,
    /// Pulses in the window from that transmitter.
    pub pulses: usize,
    /// Transmitter position, m, nav frame (horizontal).
    pub pos_in_nav_m: [f64; 2],
    /// Its covariance, m².
    pub covariance_m2: [[f64; 2]; 2],
    /// RMS range residual over the fixes used, m.
    pub rms_residual_m: f64,
    /// Why pulses gave no fix, with counts.
    pub failures: Vec<(String, usize)>,
}

/// One left-foot step of the IMU/US system.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UltrasoundStep {
    /// Index of the step it ends at (into the trajectory's steps).
    pub step: usize,
    /// Fix with the right foot leading (after the previous stance).
    pub right_leading: Option<WindowFix>,
    /// Fix with the left foot leading (around this stance's start).
    pub left_leading: Option<WindowFix>,
    /// The IMU step, m, nav.
    pub imu_step_m: [f64; 2],
    /// The ultrasound step, m, nav.
    pub us_step_m: Option<[f64; 2]>,
    /// The step used: fused, or the IMU step alone.
    pub fused_step_m: [f64; 2],
    /// Whether ultrasound entered this step.
    pub used: bool,
    /// Why not, when it did not.
    pub reason: Option<String>,
}

fn sample_at(time_s: &[f64], t: f64) -> Option<usize> {
    if time_s.is_empty() || t < time_s[0] || t > *time_s.last()? {
        return None;
    }
    let k = time_s.partition_point(|&x| x < t);
    Some(
        if k > 0 && (t - time_s[k - 1]) < (time_s[k.min(time_s.len() - 1)] - t) {
            k - 1
        } else {
            k.min(time_s.len() - 1)
        },
    )
}

fn attitude(t: &Trajectory, i: usize) -> UnitQuaternion<f64> {
    let q = t.nav_from_body_wxyz[i];
    UnitQuaternion::new_normalize(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// One pulse's ranges to the receivers of `receivers`, placed in the nav frame by the pose (`pos`, `att`).
pub(crate) struct PulseRanges {
    /// Receivers, horizontal position, m, nav.
    pub receivers_xy_m: Vec<[f64; 2]>,
    /// One-way ranges reduced to the horizontal at the transmitter's height `tx_z`, m; `None` where no echo.
    pub ranges_m: Vec<Option<f64>>,
    /// Sum of the receivers' horizontal pointing directions (which side the transmitter is on).
    pub ahead: [f64; 2],
}

pub(crate) fn pulse_ranges(
    f: &UltrasoundFrame,
    pos: &Vector3<f64>,
    att: &UnitQuaternion<f64>,
    rx: &[super::Transducer],
    receivers: std::ops::Range<usize>,
    tx_z: f64,
    speed_of_sound_mps: f64,
) -> PulseRanges {
    let mut out = PulseRanges {
        receivers_xy_m: Vec::with_capacity(receivers.len()),
        ranges_m: Vec::with_capacity(receivers.len()),
        ahead: [0.0; 2],
    };
    for k in receivers {
        let r = &rx[k];
        let at = pos + att * Vector3::from(r.pos_in_body_m);
        let dir = att * Vector3::from(r.direction_in_body());
        out.ahead[0] += dir.x;
        out.ahead[1] += dir.y;
        out.receivers_xy_m.push([at.x, at.y]);
        // One-way time of flight to a horizontal range at the transmitter's height.
        let range = f.tof_us.get(k).copied().flatten().and_then(|tof| {
            let slant = tof * 1e-6 * speed_of_sound_mps;
            let dz = tx_z - at.z;
            (slant > dz.abs()).then(|| (slant * slant - dz * dz).sqrt())
        });
        out.ranges_m.push(range);
    }
    out
}

/// Which end of a fix window has the right foot standing still.
#[derive(Debug, Clone, Copy, PartialEq)]
enum StillAt {
    End,
    Start,
}

/// Fixes of one transmitter in `[t0, t1]`, combined. `stance_z` is the IMU height at the nearby stance.
#[allow(clippy::too_many_arguments)]
fn window_fix(
    frames: &[UltrasoundFrame],
    traj: &Trajectory,
    settings: &UltrasoundSettings,
    tx: u8,
    receivers: std::ops::Range<usize>,
    t0: f64,
    t1: f64,
    stance_z: f64,
    still_at: StillAt,
) -> Option<WindowFix> {
    let geo = &settings.geometry;
    let c = geo.speed_of_sound_mps();
    let rx: Vec<_> = geo.receivers().cloned().collect();
    let tx_z = stance_z + geo.transmitter(tx).pos_in_body_m[2];
    let first = frames.partition_point(|f| f.time_s < t0);
    let mut fixes: Vec<Fix> = Vec::new();
    let mut failures: Vec<(String, usize)> = Vec::new();
    let mut pulses = 0;
    for f in frames[first..].iter().take_while(|f| f.time_s <= t1) {
        if f.transmitter != tx {
            continue;
        }
        pulses += 1;
        let Some(i) = sample_at(&traj.time_s, f.time_s) else {
            continue;
        };
        let q = attitude(traj, i);
        let p = Vector3::from(traj.pos_in_nav_m[i]);
        let pr = pulse_ranges(f, &p, &q, &rx, receivers.clone(), tx_z, c);
        let (pos, ranges, ahead) = (pr.receivers_xy_m, pr.ranges_m, pr.ahead);
        match trilaterate(&pos, &ranges, ahead, &settings.trilateration) {
            Ok(fix) => fixes.push(fix),
            Err(e) => {
                let name = match e {
                    FixFailure::TooFewRanges { .. } => "too few ranges (no line of sight)",
                    FixFailure::Collinear { .. } => "receivers with ranges nearly collinear",
                    FixFailure::Inconsistent { .. } => "inconsistent ranges",
                    FixFailure::NotConverged => "not converged",
                };
                match failures.iter_mut().find(|(n, _)| n == name) {
                    Some((_, c)) => *c += 1,
                    None => failures.push((name.to_string(), 1)),
                }
            }
        }
    }
    if fixes.is_empty() {
        // Pulses but no fix: reported with the reasons; no pulses at all: nothing to report.
        return (pulses > 0).then_some(WindowFix {
            transmitter: tx,
            fixes: 0,
            pulses,
            pos_in_nav_m: [0.0; 2],
            covariance_m2: [[0.0; 2]; 2],
            rms_residual_m: 0.0,
            failures,
        });
    }
    // The right foot stands still through the window: keep the fixes near the median position.
    let median = |k: usize| {
        let mut v: Vec<f64> = fixes.iter().map(|f| f.pos_m[k]).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let m = Vector2::new(median(0), median(1));
    let mut kept: Vec<&Fix> = fixes
        .iter()
        .filter(|f| (Vector2::from(f.pos_m) - m).norm() <= settings.cluster_radius_m)
        .collect();
    let keep = settings.settled_fixes.min(kept.len());
    match still_at {
        StillAt::End => kept.drain(..kept.len() - keep),
        StillAt::Start => kept.drain(keep..),
    };
    // Inverse-covariance weighted mean.
    let mut info = Matrix2::zeros();
    let mut acc = Vector2::zeros();
    let (mut sq, mut n) = (0.0, 0usize);
    for f in &kept {
        if let Some(ci) = matrix(&f.covariance_m2).try_inverse() {
            info += ci;
            acc += ci * Vector2::from(f.pos_m);
        }
        sq += f.residuals_m.iter().map(|r| r * r).sum::<f64>();
        n += f.residuals_m.len();
    }
    let cov = info.try_inverse()?;
    let pos = cov * acc;
    Some(WindowFix {
        transmitter: tx,
        fixes: kept.len(),
        pulses,
        pos_in_nav_m: pos.into(),
        covariance_m2: [[cov[(0, 0)], cov[(0, 1)]], [cov[(1, 0)], cov[(1, 1)]]],
        rms_residual_m: (sq / n.max(1) as f64).sqrt(),
        failures,
    })
}

/// Paper's fusion, per axis: weights 1/σ², σ = fraction · |displacement| + floor, for each sensor.
fn fuse(imu: Vector2<f64>, us: Vector2<f64>, s: &UltrasoundSettings) -> Vector2<f64> {
    Vector2::from_fn(|k, _| {
        let si = s.imu_error_fraction * imu[k].abs() + s.error_floor_m;
        let su = s.us_error_fraction * us[k].abs() + s.error_floor_m;
        let (wi, wu) = (1.0 / (si * si), 1.0 / (su * su));
        (wi * imu[k] + wu * us[k]) / (wi + wu)
    })
}

fn matrix(c: &[[f64; 2]; 2]) -> Matrix2<f64> {
    Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1])
}

/// Inverse-covariance fusion: x = (Σ_I⁻¹ + Σ_U⁻¹)⁻¹ (Σ_I⁻¹ imu + Σ_U⁻¹ us). Σ_U is the sum of the two fixes'
/// covariances (the step is their difference) plus the model error; Σ_I has its axes along and across the IMU
/// step. Falls back to the IMU step if a covariance cannot be inverted.
fn fuse_covariance(
    imu: Vector2<f64>,
    us: Vector2<f64>,
    fixes_cov_m2: Matrix2<f64>,
    s: &UltrasoundSettings,
) -> Vector2<f64> {
    let len = imu.norm();
    let along = if len > 1e-9 { imu / len } else { Vector2::x() };
    let cross = Vector2::new(-along.y, along.x);
    let sa = s.imu_along_error_fraction * len + s.error_floor_m;
    let sc = s.imu_cross_error_fraction * len + s.error_floor_m;
    let cov_imu = along * along.transpose() * (sa * sa) + cross * cross.transpose() * (sc * sc);
    let cov_us = fixes_cov_m2 + Matrix2::identity() * (s.us_model_error_m * s.us_model_error_m);
    match (cov_imu.try_inverse(), cov_us.try_inverse()) {
        (Some(wi), Some(wu)) => match (wi + wu).try_inverse() {
            Some(c) => c * (wi * imu + wu * us),
            None => imu,
        },
        _ => imu,
    }
}

/// Run the IMU/US system on a tracked trajectory: per step the fixes and the fused step, and the trajectory
/// with the fused steps fed back (positions shifted by the accumulated correction, interpolated over swings).
pub fn apply_ultrasound(
    traj: &Trajectory,
    frames: &[UltrasoundFrame],
    settings: &UltrasoundSettings,
) -> Result<(Trajectory, Vec<UltrasoundStep>)> {
    settings.validate()?;
    let geo = &settings.geometry;
    let nf = geo.forward_receivers.len();
    let nb = geo.backward_receivers.len();
    let steps = &traj.steps;
    // Receivers are placed at pulse times in the swing, where the INS still carries the drift the next stance's
    // ZUPTs remove; the step positions are taken after them.
    let placed = traj.with_swing_drift_removed();
    let mut out = Vec::new();
    let mut corrected: Vec<Vector2<f64>> = Vec::with_capacity(steps.len());
    if let Some(s0) = steps.first() {
        corrected.push(Vector2::new(s0.pos_in_nav_m[0], s0.pos_in_nav_m[1]));
    }
    let d_tx = {
        let (f, b) = (
            geo.front_transmitter.pos_in_body_m,
            geo.back_transmitter.pos_in_body_m,
        );
        Vector2::new(f[0] - b[0], f[1] - b[1])
    };
    for k in 1..steps.len() {
        let (prev, this) = (&steps[k - 1], &steps[k]);
        let l0 = Vector2::new(prev.pos_in_nav_m[0], prev.pos_in_nav_m[1]);
        let l1 = Vector2::new(this.pos_in_nav_m[0], this.pos_in_nav_m[1]);
        let imu = l1 - l0;
        let t_end = traj.time_s[prev.stance_last];
        let t_start = traj.time_s[this.stance_first];
        let a = window_fix(
            frames,
            &placed,
            settings,
            1,
            0..nf,
            t_end + settings.right_landing_delay_s,
            (t_end + settings.after_stance_s).min(t_start),
            prev.pos_in_nav_m[2],
            StillAt::End,
        );
        let b = window_fix(
            frames,
            &placed,
            settings,
            0,
            nf..nf + nb,
            (t_start - settings.before_stance_s).max(t_end),
            t_start + 0.1,
            this.pos_in_nav_m[2],
            StillAt::Start,
        );
        let mut reason = None;
        let mut us = None;
        match (&a, &b) {
            (Some(fa), Some(fb)) if fa.fixes > 0 && fb.fixes > 0 => {
                let psi = crate::math::mean_angle(prev.heading_rad, this.heading_rad);
                let (s, c) = psi.sin_cos();
                let rd = Vector2::new(c * d_tx.x - s * d_tx.y, s * d_tx.x + c * d_tx.y);
                let v_a = Vector2::from(fa.pos_in_nav_m) - l0;
                let v_b = Vector2::from(fb.pos_in_nav_m) - l1;
                let step = v_a - v_b + rd;
                if (step - imu).norm() > settings.max_disagreement_m {
                    reason = Some(format!(
                        "ultrasound step is {:.3} m from the IMU step",
                        (step - imu).norm()
                    ));
                }
                us = Some(step);
            }
            _ => {
                let which = match (&a, &b) {
                    (Some(f), _) if f.fixes == 0 => "no fix with the right foot leading",
                    (None, _) => "no pulse with the right foot leading",
                    (_, Some(f)) if f.fixes == 0 => "no fix with the left foot leading",
                    _ => "no pulse with the left foot leading",
                };
                reason = Some(which.to_string());
            }
        }
        let used = us.is_some() && reason.is_none();
        let fused = match (used, us, &a, &b) {
            (true, Some(u), Some(fa), Some(fb)) => match settings.fusion {
                StepFusion::Paper => fuse(imu, u, settings),
                StepFusion::Covariance => fuse_covariance(
                    imu,
                    u,
                    matrix(&fa.covariance_m2) + matrix(&fb.covariance_m2),
                    settings,
                ),
            },
            _ => imu,
        };
        let prev_corrected = *corrected.last().expect("step 0");
        corrected.push(prev_corrected + fused);
        out.push(UltrasoundStep {
            step: k,
            right_leading: a,
            left_leading: b,
            imu_step_m: imu.into(),
            us_step_m: us.map(Into::into),
            fused_step_m: fused.into(),
            used,
            reason,
        });
    }
    // Feed back: each stance moves by its accumulated correction; swings interpolate between two stances.
    let xy: Vec<[f64; 2]> = corrected.iter().map(|c| [c.x, c.y]).collect();
    let t = traj.moved_to_steps(&xy);
    Ok((t, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covariance_fusion_takes_each_axis_from_the_sensor_that_measures_it_better() {
        // A 5 mm model error (the default is 5 cm, for a step whose bias repeats).
        let s = UltrasoundSettings {
            us_model_error_m: 0.005,
            ..Default::default()
        };
        // A 1.2 m step along x. The ultrasound step is 2 cm longer and 4 cm to the side; its fixes are tight
        // along the step (3 mm) and loose across it (5 cm).
        let imu = Vector2::new(1.2, 0.0);
        let us = Vector2::new(1.22, 0.04);
        let cov = Matrix2::new(0.003f64.powi(2), 0.0, 0.0, 0.05f64.powi(2));
        let f = fuse_covariance(imu, us, cov, &s);
        // Along: σ_US = sqrt(3² + 5²) mm = 5.8 mm against σ_IMU = 1 % of 1.2 m + 5 mm = 17 mm.
        let (su, si) = (
            (0.003f64.powi(2) + s.us_model_error_m.powi(2)).sqrt(),
            s.imu_along_error_fraction * 1.2 + s.error_floor_m,
        );
        let w = si.powi(2) / (si.powi(2) + su.powi(2));
        assert!((f.x - (1.2 + 0.02 * w)).abs() < 1e-12, "{f}");
        assert!(f.x > 1.217);
        // Across: the IMU's 11 mm beats the ultrasound's 50 mm.
        assert!(f.y.abs() < 0.003, "{f}");
        // A useless ultrasound step leaves the IMU step; a perfect one replaces it.
        let huge = Matrix2::identity() * 1e6;
        assert!((fuse_covariance(imu, us, huge, &s) - imu).norm() < 1e-6);
        let exact = UltrasoundSettings {
            us_model_error_m: 1e-9,
            ..s.clone()
        };
        let tiny = Matrix2::identity() * 1e-18;
        assert!((fuse_covariance(imu, us, tiny, &exact) - us).norm() < 1e-6);
        // The paper's fusion weights each nav axis by displacement: with the IMU's 5 % against 2 %, the
        // ultrasound dominates both axes here.
        let p = fuse(imu, us, &s);
        assert!(p.x > 1.21 && p.y > 0.01, "{p}");
    }
}

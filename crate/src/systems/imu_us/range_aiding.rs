//! Beyond the paper: the inter-foot ranges as a direct EKF measurement, inside the tracker, causally.
//!
//! After a left stance ends, the right foot lands ahead and stands still. The last fix of its back transmitter
//! in the right-leading window (the foot settled; see [`UltrasoundSettings::settled_fixes`]) places it in the
//! nav frame. When the left foot has swung past, its backward receivers hear the right foot's front
//! transmitter, whose position follows from the same still foot:
//!   T_front = T_back + Rz(ψ_R) (tx_front − tx_back),
//! with ψ_R the mean of the left heading at the last stance and now. Each of the first `settled_fixes` such
//! pulses is an EKF update of the left foot's pose by its horizontal ranges
//! ([`crate::estimator::aiding::range`]).
//! The step then comes out of the INS directly: no fusion, and the correction reaches velocity and attitude
//! through P.
use super::steps::{pulse_ranges, UltrasoundSettings};
use super::trilateration::trilaterate;
use super::Transducer;
use crate::calibration::ImuSamples;
use crate::estimator::aiding::range::{
    range_update, PulseAiding, RangeAidingDiagnostics, RangeMeasurement,
};
use crate::estimator::ins::{ErrorStateEkf, NavState};
use crate::estimator::{track_aided, BatchOptions, TrackerSettings, Trajectory};
use crate::math::mean_angle;
use crate::recording::{Proximity, UltrasoundFrame};
use nalgebra::{Matrix2, Vector2, Vector3};

/// χ² at 0.999 for 3, 4 and 5 degrees of freedom: innovations beyond it are rejected as outliers.
const NIS_GATE_999: [f64; 3] = [16.27, 18.47, 20.52];

#[derive(Debug, Clone)]
enum Phase {
    Idle,
    /// Fixing the back transmitter of the right foot as it lands.
    RightLanding {
        from_s: f64,
        until_s: f64,
        stance_z_m: f64,
        heading_rad: f64,
        latest: Option<([f64; 2], Matrix2<f64>)>,
    },
    /// Updating the left foot by ranges to the front transmitter.
    LeftPassing {
        back_xy_m: [f64; 2],
        cov_m2: Matrix2<f64>,
        stance_z_m: f64,
        heading_rad: f64,
        updates_left: usize,
    },
}

/// The state machine the tracker drives: stance ends and pulses, in time order.
#[derive(Debug, Clone)]
pub struct RangeAiding {
    settings: UltrasoundSettings,
    rx: Vec<Transducer>,
    phase: Phase,
    diagnostics: RangeAidingDiagnostics,
    nis_sum: f64,
    rms_sum: f64,
}

impl RangeAiding {
    /// Aiding with `settings` (geometry, trilateration, windows).
    pub fn new(settings: &UltrasoundSettings) -> crate::Result<Self> {
        settings.validate()?;
        Ok(Self {
            rx: settings.geometry.receivers().cloned().collect(),
            settings: settings.clone(),
            phase: Phase::Idle,
            diagnostics: RangeAidingDiagnostics::default(),
            nis_sum: 0.0,
            rms_sum: 0.0,
        })
    }

    /// Close the right-leading window once `time_s` is past it.
    fn advance_to(&mut self, time_s: f64) {
        if let Phase::RightLanding {
            until_s,
            stance_z_m,
            heading_rad,
            latest,
            ..
        } = &self.phase
        {
            if time_s > *until_s {
                self.phase = match latest {
                    Some((xy, cov)) => {
                        self.diagnostics.anchors += 1;
                        let model = self.settings.us_model_error_m.powi(2);
                        Phase::LeftPassing {
                            back_xy_m: *xy,
                            cov_m2: cov + Matrix2::identity() * model,
                            stance_z_m: *stance_z_m,
                            heading_rad: *heading_rad,
                            updates_left: self.settings.settled_fixes,
                        }
                    }
                    None => Phase::Idle,
                };
            }
        }
    }
}

impl PulseAiding for RangeAiding {
    fn boxed_clone(&self) -> Box<dyn PulseAiding> {
        Box::new(self.clone())
    }

    /// Counters so far.
    fn diagnostics(&self) -> RangeAidingDiagnostics {
        let mut d = self.diagnostics.clone();
        let n = d.updates.max(1) as f64;
        d.mean_nis = self.nis_sum / n;
        d.mean_rms_innovation_m = self.rms_sum / n;
        d
    }

    /// A left stance ended at `time_s` with the foot at height `pos_z_m` and heading `heading_rad`.
    fn stance_ended(&mut self, time_s: f64, pos_z_m: f64, heading_rad: f64) {
        let s = &self.settings;
        self.phase = Phase::RightLanding {
            from_s: time_s + s.right_landing_delay_s,
            until_s: time_s + s.after_stance_s,
            stance_z_m: pos_z_m,
            heading_rad,
            latest: None,
        };
    }

    /// One pulse at the current INS pose: a fix of the landing right foot, or a range update of the left.
    fn pulse(&mut self, f: &UltrasoundFrame, nav: &mut NavState, ekf: &mut ErrorStateEkf) {
        self.advance_to(f.time_s);
        let geo = &self.settings.geometry;
        let c = geo.speed_of_sound_mps();
        let (nf, nb) = (geo.forward_receivers.len(), geo.backward_receivers.len());
        match &mut self.phase {
            Phase::Idle => {}
            Phase::RightLanding {
                from_s,
                stance_z_m,
                latest,
                ..
            } => {
                if f.transmitter != 1 || f.time_s < *from_s {
                    return;
                }
                let pr = pulse_ranges(
                    f,
                    &nav.pos_in_nav_m,
                    &nav.nav_from_body,
                    &self.rx,
                    0..nf,
                    *stance_z_m + geo.back_transmitter.pos_in_body_m[2],
                    c,
                );
                if let Ok(fix) = trilaterate(
                    &pr.receivers_xy_m,
                    &pr.ranges_m,
                    pr.ahead,
                    &self.settings.trilateration,
                ) {
                    let cv = fix.covariance_m2;
                    *latest = Some((
                        fix.pos_m,
                        Matrix2::new(cv[0][0], cv[0][1], cv[1][0], cv[1][1]),
                    ));
                }
            }
            Phase::LeftPassing {
                back_xy_m,
                cov_m2,
                stance_z_m,
                heading_rad,
                updates_left,
            } => {
                if f.transmitter != 0 {
                    return;
                }
                let pr = pulse_ranges(
                    f,
                    &nav.pos_in_nav_m,
                    &nav.nav_from_body,
                    &self.rx,
                    nf..nf + nb,
                    *stance_z_m + geo.front_transmitter.pos_in_body_m[2],
                    c,
                );
                let (mut bodies, mut ranges) = (Vec::new(), Vec::new());
                for (k, r) in pr.ranges_m.iter().enumerate() {
                    if let Some(r) = r {
                        bodies.push(Vector3::from(self.rx[nf + k].pos_in_body_m));
                        ranges.push(*r);
                    }
                }
                if ranges.len() < 3 {
                    return;
                }
                // ψ_R between the last stance's heading and now (the foot that lands next).
                let now = nav.yaw_rad();
                let psi = mean_angle(*heading_rad, now);
                let (fr, bk) = (
                    geo.front_transmitter.pos_in_body_m,
                    geo.back_transmitter.pos_in_body_m,
                );
                let d = Vector2::new(fr[0] - bk[0], fr[1] - bk[1]);
                let (sn, cs) = psi.sin_cos();
                let front = [
                    back_xy_m[0] + cs * d.x - sn * d.y,
                    back_xy_m[1] + sn * d.x + cs * d.y,
                ];
                let var = self.settings.trilateration.range_std_m.powi(2);
                let z = RangeMeasurement {
                    receivers_in_body_m: &bodies,
                    ranges_m: &ranges,
                    point_in_nav_m: front,
                    point_cov_m2: *cov_m2,
                    range_var_m2: var,
                    nis_gate: NIS_GATE_999[ranges.len().min(5) - 3],
                };
                if let Some(rep) = range_update(ekf, nav, &z) {
                    if rep.applied {
                        self.diagnostics.updates += 1;
                        self.nis_sum += rep.nis;
                        self.rms_sum += rep.rms_innovation_m;
                    } else {
                        self.diagnostics.rejected += 1;
                    }
                }
                *updates_left -= 1;
                if *updates_left == 0 {
                    self.phase = Phase::Idle;
                }
            }
        }
    }
}

/// Batch run with the inter-foot ranges as EKF updates (the IMU/US system's "ekf" method): the tracker with a
/// [`RangeAiding`], every pulse pushed before the samples (they are applied at their times); `log_updates`
/// keeps the IMU tracker's update records.
pub fn track_with_range_updates(
    samples: &ImuSamples,
    proximity: Option<&Proximity>,
    pulses: &[UltrasoundFrame],
    settings: &TrackerSettings,
    ultrasound: &UltrasoundSettings,
    log_updates: bool,
) -> crate::Result<Trajectory> {
    let aiding = Box::new(RangeAiding::new(ultrasound)?);
    let options = BatchOptions {
        ranging: Some((pulses, aiding)),
        log_updates,
    };
    track_aided(samples, proximity, options, settings, &mut |_, _| {})
}

//! The tracker: the state machine that runs the IMU pipeline sample by sample (§2.2–2.4). It feeds the stance
//! detector, integrates the strapdown INS, predicts the EKF, and schedules the aiding measurements
//! ([`crate::estimator::aiding`]): ZUPT, ZARU and the level hold in stance, HDR and HDE when a stance closes,
//! ranges when pulses arrive. Push samples, drain samples and steps as they become final.
use crate::error::{setting, Error, Result};
use crate::estimator::aiding::hde::DominantDirections;
use crate::estimator::aiding::range::PulseAiding;
use crate::estimator::aiding::{hde, hdr, level, zaru, zupt, StanceSamples};
use crate::estimator::ins::ekf::UpdateReport;
use crate::estimator::ins::interval::{self, Interval};
use crate::estimator::ins::strapdown::attitude_from_gravity;
use crate::estimator::ins::{ErrorStateEkf, NavState};
use crate::estimator::saturation::{GyroDesaturator, Repairable};
use crate::estimator::settings::TrackerSettings;
use crate::estimator::stance::moving::MovingStance;
use crate::estimator::stance::times::StanceTimes;
use crate::estimator::stance::{DetectorInput, StanceDecision, StanceDetector, StanceDetectorKind};
use crate::estimator::trajectory::{Diagnostics, Step, TrackSample, Trajectory, UpdateRecord};
use crate::estimator::white_noise::white_noise_var;
use crate::math::wrap_angle;
use crate::recording::UltrasoundFrame;
use nalgebra::Vector3;
use std::collections::VecDeque;

#[derive(Debug, Clone, Copy)]
struct Input {
    time_s: f64,
    detector: DetectorInput,
    /// A repaired clipped gyro sample's variance per axis, (rad/s)² (0 otherwise).
    gyro_repair_var_radps2: [f64; 3],
}

/// What rides with a sample through the saturation repair: specific force and proximity.
type Passenger = ([f64; 3], Option<[f64; 2]>);

/// Noise from the rest at the start is at most this many times the setting's.
const NOISE_FROM_REST_CAP: f64 = 10.0;

/// The longest clipped run repaired, s (gdins's running swing clips for up to 0.18 s).
const MAX_CLIPPED_RUN_S: f64 = 0.3;

#[derive(Debug, Clone)]
struct Filter {
    nav: NavState,
    ekf: ErrorStateEkf,
}

/// Streaming tracker: push samples in time order, drain samples and steps as they become final.
#[derive(Debug, Clone)]
pub struct Tracker {
    settings: TrackerSettings,
    /// The gyro's saturation repair, ahead of everything else (`ekf.gyro_desaturate`).
    desaturator: Option<GyroDesaturator<Passenger>>,
    /// Samples the repair has released, waiting to be taken in (a buffer kept between pushes).
    released: Vec<Repairable<Passenger>>,
    detector: StanceDetector,
    init_samples: usize,
    pending: VecDeque<Input>,
    /// Index of `pending[0]`.
    pending_start: usize,
    pushed: usize,
    last_time_s: Option<f64>,
    filter: Option<Filter>,
    /// The previous sample integrated (bridging a gap interpolates from it).
    prev: Option<Input>,
    /// Nominal sample interval, s.
    sample_period_s: f64,
    stance_first: Option<usize>,
    /// The times of the current stance's samples from its middle on (the step takes the middle one's): half a
    /// long rest, not all of it.
    stance_times_s: StanceTimes,
    /// Which stance samples carry the ZUPT.
    zupts: zupt::Schedule,
    /// Whether the current stance began with the foot still moving.
    moving: MovingStance,

    /// The stance samples since the last stance update.
    stance: StanceSamples,
    last_step: Option<Step>,
    /// HDE's dominant directions and the previous stride (`ekf.hde_*`).
    grid: DominantDirections,
    /// The floor the foot stands on, for the level-floor hold.
    floor: level::Floor,
    out_samples: Vec<TrackSample>,
    out_steps: Vec<Step>,
    diagnostics: Diagnostics,
    nis_sum: f64,
    finished: bool,
    /// Every update's record, when asked for ([`Tracker::with_update_log`]).
    update_log: Option<Vec<UpdateRecord>>,
    /// Inter-foot range updates and the pulses waiting for their sample time.
    ranging: Option<(Box<dyn PulseAiding>, VecDeque<UltrasoundFrame>)>,
}

impl Tracker {
    /// A tracker for samples at about `sample_rate_hz`.
    pub fn new(settings: &TrackerSettings, sample_rate_hz: f64) -> Result<Self> {
        settings.validate()?;
        let detector = StanceDetector::new(&settings.stance, sample_rate_hz)?;
        let ekf = &settings.ekf;
        let log_statistic = settings.stance.detector != StanceDetectorKind::Paper;
        Ok(Self {
            settings: settings.clone(),
            desaturator: ekf.gyro_desaturate.then(|| {
                GyroDesaturator::new(
                    ekf.gyro_range_dps,
                    ekf.gyro_saturation_min_dps,
                    MAX_CLIPPED_RUN_S,
                    sample_rate_hz,
                )
            }),
            released: Vec::new(),
            detector,
            init_samples: ((settings.ekf.init_duration_s * sample_rate_hz).round() as usize).max(1),
            pending: VecDeque::new(),
            pending_start: 0,
            pushed: 0,
            last_time_s: None,
            filter: None,
            prev: None,
            sample_period_s: 1.0 / sample_rate_hz,
            stance_first: None,
            stance_times_s: StanceTimes::default(),
            zupts: zupt::Schedule::new(&settings.ekf, sample_rate_hz),
            stance: StanceSamples::default(),
            moving: MovingStance::new(
                settings.ekf.moving_stance_speed_mps,
                settings.ekf.moving_stance_max_speed_mps,
                sample_rate_hz,
            )
            .with_floor_depth(settings.ekf.level_floor_min_depth_decades, log_statistic),
            last_step: None,
            grid: DominantDirections::new(&settings.ekf),
            floor: level::Floor::default(),
            out_samples: Vec::new(),
            out_steps: Vec::new(),
            diagnostics: Diagnostics::default(),
            nis_sum: 0.0,
            finished: false,
            ranging: None,
            update_log: None,
        })
    }

    /// Also apply `aiding`'s measurements (the inter-foot ranges of the IMU/US system); pulses come in by
    /// [`Tracker::push_ultrasound`].
    pub fn with_pulse_aiding(mut self, aiding: Box<dyn PulseAiding>) -> Self {
        self.ranging = Some((aiding, VecDeque::new()));
        self
    }

    /// Also keep a record of every measurement update (kind, sample, time, innovation, NIS), drained with
    /// [`Tracker::drain_updates`]. Off by default: it costs a push per update.
    pub fn with_update_log(mut self) -> Self {
        self.update_log = Some(Vec::new());
        self
    }

    /// Take the update records made since the last call (none without [`Tracker::with_update_log`]).
    pub fn drain_updates(&mut self) -> Vec<UpdateRecord> {
        self.update_log
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// Keep `reports` of the updates applied at sample `sample`, time `time_s`, when logging.
    fn log(
        &mut self,
        sample: usize,
        time_s: f64,
        reports: &[(&'static str, Option<UpdateReport>)],
    ) {
        if let Some(log) = self.update_log.as_mut() {
            for (kind, r) in reports {
                if let Some(r) = r {
                    log.push(UpdateRecord {
                        kind,
                        sample,
                        time_s,
                        dim: r.dim,
                        innovation: r.innovation,
                        nis: r.nis,
                    });
                }
            }
        }
    }

    /// Add one ultrasound pulse (times must not decrease). It is applied when the filter reaches its time.
    /// Without [`Tracker::with_pulse_aiding`] it is ignored.
    pub fn push_ultrasound(&mut self, frame: &UltrasoundFrame) -> Result<()> {
        let Some((_, queue)) = self.ranging.as_mut() else {
            return Ok(());
        };
        if !frame.time_s.is_finite() {
            return Err(setting("ultrasound.time_s", "not a finite time"));
        }
        if let Some(last) = queue.back() {
            if frame.time_s < last.time_s {
                return Err(setting(
                    "ultrasound.time_s",
                    format!(
                        "pulse at {} s is before the previous one at {} s",
                        frame.time_s, last.time_s
                    ),
                ));
            }
        }
        queue.push_back(frame.clone());
        Ok(())
    }

    /// Add one calibrated sample. Times must increase; every value must be finite.
    pub fn push(
        &mut self,
        time_s: f64,
        accel_in_body_mps2: [f64; 3],
        gyro_in_body_radps: [f64; 3],
        toe_heel_m: Option<[f64; 2]>,
    ) -> Result<()> {
        let index = self.pushed;
        if self.finished {
            return Err(setting("tracker", "push after finish"));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let bad = if !time_s.is_finite() {
            Some("time_s")
        } else if !finite(&accel_in_body_mps2) {
            Some("accel_in_body_mps2")
        } else if !finite(&gyro_in_body_radps) {
            Some("gyro_in_body_radps")
        } else if !toe_heel_m.is_none_or(|p| finite(&p)) {
            Some("toe_heel_m")
        } else {
            None
        };
        if let Some(field) = bad {
            return Err(Error::Sample {
                index,
                time_s: time_s.is_finite().then_some(time_s),
                field: field.into(),
                message: "not a finite number (NaN or infinite)".into(),
            });
        }
        if let Some(prev) = self.last_time_s {
            if time_s <= prev {
                return Err(Error::Sample {
                    index,
                    time_s: Some(time_s),
                    field: "time_s".into(),
                    message: format!("time {time_s} s does not increase (previous {prev} s)"),
                });
            }
        }
        self.last_time_s = Some(time_s);
        self.pushed += 1;
        let sample = Repairable {
            time_s,
            gyro_in_body_radps,
            repair_var_radps2: [0.0; 3],
            rest: (accel_in_body_mps2, toe_heel_m),
        };
        // One buffer, kept between pushes, carries the released samples either way.
        let mut released = std::mem::take(&mut self.released);
        match self.desaturator.as_mut() {
            Some(d) => d.push(sample, &mut released),
            None => released.push(sample),
        }
        self.take_in(&mut released);
        self.released = released;
        Ok(())
    }

    /// Samples out of the saturation repair go to the stance detector and wait for its decisions.
    fn take_in(&mut self, samples: &mut Vec<Repairable<Passenger>>) {
        for s in samples.drain(..) {
            let (accel_in_body_mps2, toe_heel_m) = s.rest;
            let detector = DetectorInput {
                accel_in_body_mps2,
                gyro_in_body_radps: s.gyro_in_body_radps,
                toe_heel_m,
            };
            self.detector.push(&detector);
            self.pending.push_back(Input {
                time_s: s.time_s,
                detector,
                gyro_repair_var_radps2: s.repair_var_radps2,
            });
            self.advance(false);
        }
    }

    /// End of data: decide and process what is still buffered.
    pub fn finish(&mut self) {
        if self.finished {
            return;
        }
        self.finished = true;
        if let Some(d) = self.desaturator.as_mut() {
            let mut released = Vec::new();
            d.finish(&mut released);
            self.take_in(&mut released);
        }
        self.detector.finish();
        self.advance(true);
        if self.stance_first.is_some() {
            if let Some(last) = self.pending_start.checked_sub(1) {
                self.end_stance(last);
            }
        }
        if let Some(f) = self.filter.as_mut() {
            let d = &mut self.diagnostics;
            let [xx, _, yy, zz] = f.ekf.final_position_cov_m2(f.nav.pos_in_nav_m.xy());
            d.final_position_std_m = [xx.sqrt(), yy.sqrt(), zz.sqrt()];
            d.final_gyro_bias_radps = f.nav.gyro_bias_radps.into();
            d.final_accel_bias_mps2 = f.nav.accel_bias_mps2.into();
        }
    }

    /// Samples finalised and not yet drained.
    pub fn ready_samples(&self) -> usize {
        self.out_samples.len()
    }

    /// Append the samples finalised since the last call to `out`, keeping the buffer for the next ones.
    pub fn drain_samples_into(&mut self, out: &mut Trajectory) {
        out.extend(&self.out_samples);
        self.out_samples.clear();
    }

    /// Take the samples finalised since the last call.
    pub fn drain_samples(&mut self) -> Vec<TrackSample> {
        std::mem::take(&mut self.out_samples)
    }

    /// Take the steps finalised since the last call.
    pub fn drain_steps(&mut self) -> Vec<Step> {
        std::mem::take(&mut self.out_steps)
    }

    /// Counters so far.
    pub fn diagnostics(&self) -> Diagnostics {
        let mut d = self.diagnostics.clone();
        d.zupt_mean_nis = if d.zupt_updates > 0 {
            self.nis_sum / d.zupt_updates as f64
        } else {
            0.0
        };
        d.range_aiding = self.ranging.as_ref().map(|(a, _)| a.diagnostics());
        d.moving_stances = self.moving.held_stances;
        if let Some(r) = self.desaturator.as_ref() {
            d.gyro_clipped_runs_repaired = r.repaired_runs;
            d.gyro_clipped_runs_unrepaired = r.unrepaired_runs;
        }
        d
    }

    fn advance(&mut self, at_end: bool) {
        if self.filter.is_none() {
            if self.pending.len() < self.init_samples && !at_end {
                return;
            }
            self.initialise();
        }
        // Decisions wait in the detector until the filter is initialised.
        while let Some(decision) = self.detector.pop() {
            let Some(input) = self.pending.pop_front() else {
                break;
            };
            let index = self.pending_start;
            self.pending_start += 1;
            debug_assert_eq!(decision.index, index);
            self.process(index, &input, decision);
        }
    }

    fn initialise(&mut self) {
        let n = self.pending.len().min(self.init_samples).max(1);
        let mut accel = Vector3::zeros();
        let mut gyro = Vector3::zeros();
        let mut gyro_max = 0.0f64;
        for s in self.pending.iter().take(n) {
            accel += Vector3::from(s.detector.accel_in_body_mps2);
            let w = Vector3::from(s.detector.gyro_in_body_radps);
            gyro += w;
            gyro_max = gyro_max.max(w.norm());
        }
        accel /= n as f64;
        gyro /= n as f64;
        // Scatter of ω about its mean, per axis, (rad/s)².
        let mut scatter = Vector3::<f64>::zeros();
        for s in self.pending.iter().take(n) {
            let d = Vector3::from(s.detector.gyro_in_body_radps) - gyro;
            scatter += d.component_mul(&d);
        }
        let scatter_radps = (scatter / n as f64).map(f64::sqrt).max();
        let ekf = &self.settings.ekf;
        let g = ekf.gravity_mps2;
        // At rest: |ω| stays under `ekf.init_rest_gyro_max_dps` (the paper's 20 °/s) and the mean |a| is within
        // `ekf.init_rest_accel_tolerance` (5 %) of g.
        let at_rest = gyro_max < ekf.init_rest_gyro_max_dps.to_radians()
            && (accel.norm() - g).abs() < ekf.init_rest_accel_tolerance * g;
        // Still enough that the mean ω is the gyro's bias: ω scatters no more than a still gyro's noise.
        let still = at_rest && scatter_radps <= ekf.init_still_gyro_std_dps.to_radians();
        self.diagnostics.init_at_rest = at_rest;
        self.diagnostics.init_gyro_scatter_radps = scatter_radps;
        let from_rest = still && ekf.init_gyro_bias_from_rest;
        self.diagnostics.init_gyro_bias_from_rest = from_rest;
        let bias = if from_rest { gyro } else { Vector3::zeros() };
        let nav = NavState::at_rest(attitude_from_gravity(&accel), bias);
        // Noise from the data: at a start at rest, Q's white noise is at least this sensor's there, σ = sqrt(mean
        // of the three axes' white-noise variances), capped at NOISE_FROM_REST_CAP times the setting.
        let mut q = self.settings.ekf.clone();
        if at_rest && q.noise_from_rest {
            let (gyro_white, accel_white) = white_noise_var(
                self.pending
                    .iter()
                    .take(n)
                    .map(|s| (s.detector.gyro_in_body_radps, s.detector.accel_in_body_mps2)),
            );
            let measured = |var: Vector3<f64>, set: f64| {
                (var.sum() / 3.0)
                    .sqrt()
                    .clamp(set, NOISE_FROM_REST_CAP * set)
            };
            q.gyro_noise_std_radps = measured(gyro_white, q.gyro_noise_std_radps);
            q.accel_noise_std_mps2 = measured(accel_white, q.accel_noise_std_mps2);
        }
        self.diagnostics.gyro_noise_std_radps = q.gyro_noise_std_radps;
        self.diagnostics.accel_noise_std_mps2 = q.accel_noise_std_mps2;
        self.filter = Some(Filter {
            nav,
            ekf: ErrorStateEkf::new(&q),
        });
    }

    fn process(&mut self, index: usize, input: &Input, decision: StanceDecision) {
        if decision.stance && decision.filled && self.stance_first.is_none() {
            self.diagnostics.filled_stances += 1;
        }
        if self.stance_first.is_some() && !decision.stance {
            self.end_stance(index - 1);
        }
        let ekf_settings = &self.settings.ekf;
        let Some(f) = self.filter.as_mut() else {
            return;
        };
        if let Some(prev) = self.prev {
            let dt = input.time_s - prev.time_s;
            if dt >= 1.5 * self.sample_period_s {
                self.diagnostics
                    .gaps
                    .add(prev.time_s, dt, self.sample_period_s);
            }
            if dt > ekf_settings.gap_restart_s {
                // Too long a gap to bridge: not integrated; velocity restarts at rest, position uncertainty grows.
                self.diagnostics.gaps.restarts += 1;
                f.nav.vel_in_nav_mps = Vector3::zeros();
                f.ekf.restart_after_gap(dt);
            } else {
                let motion = |x: &Input| {
                    (
                        Vector3::from(x.detector.accel_in_body_mps2),
                        Vector3::from(x.detector.gyro_in_body_radps),
                    )
                };
                match interval::integrate(
                    &mut f.nav,
                    &mut f.ekf,
                    motion(&prev),
                    motion(input),
                    (dt, self.sample_period_s),
                    input.gyro_repair_var_radps2.into(),
                    ekf_settings,
                ) {
                    Interval::Bridged => self.diagnostics.bridged_gaps += 1,
                    Interval::Capped => self.diagnostics.capped_steps += 1,
                    Interval::Step => {}
                }
            }
        }
        self.prev = Some(*input);
        let mut stance_reports = None;
        let stance_begins = decision.stance && self.stance_first.is_none();
        // The filter's speed after propagation, before any stance update: the moving check's and the ZUPTs' own.
        let speed_mps = f.nav.vel_in_nav_mps.norm();
        let held = self.moving.sample(speed_mps, stance_begins);
        if decision.stance {
            self.moving.stance_sample(&decision);
            // A foot still moving (`held`): its stance samples carry no stance updates.
            if !held {
                self.stance.add(&input.detector.gyro_in_body_radps);
            }
            let samples = (self.stance.count, self.stance_times_s.len());
            if self.zupts.due(samples, speed_mps) {
                let reports = stance_update(f, &self.stance, self.floor);
                self.stance = StanceSamples::default();
                if let Some(z) = reports.zupt {
                    self.nis_sum += z.nis;
                    self.diagnostics.zupt_updates += 1;
                }
                stance_reports = Some(reports);
            }
            self.diagnostics.stance_samples += 1;
            if self.stance_first.is_none() {
                self.stance_first = Some(index);
            }
            self.stance_times_s.push(input.time_s);
        }
        if let Some((aiding, queue)) = self.ranging.as_mut() {
            while queue.front().is_some_and(|p| p.time_s <= input.time_s) {
                let pulse = queue.pop_front().expect("checked");
                aiding.pulse(&pulse, &mut f.nav, &mut f.ekf);
            }
        }
        self.diagnostics.samples += 1;
        self.out_samples.push(TrackSample {
            index,
            time_s: input.time_s,
            pos_in_nav_m: f.nav.pos_in_nav_m.into(),
            vel_in_nav_mps: f.nav.vel_in_nav_mps.into(),
            nav_from_body_wxyz: {
                let q = f.nav.nav_from_body.quaternion();
                [q.w, q.i, q.j, q.k]
            },
            pos_cov_xx_xy_yy_zz_m2: f.ekf.sample_position_cov_m2(f.nav.pos_in_nav_m.xy()),
            stance: decision,
        });
        if let Some(r) = stance_reports {
            self.log(index, input.time_s, &r.records());
        }
    }

    /// Close a stance phase that ended at sample `last`: HDR, then the step event.
    fn end_stance(&mut self, last: usize) {
        let Some(first) = self.stance_first.take() else {
            return;
        };
        let Some(mut f) = self.filter.take() else {
            return;
        };
        let closed = self.close_stance(&mut f, first, last);
        self.filter = Some(f);
        self.stance = StanceSamples::default();
        let stood = self.moving.stood();
        self.moving.stance_ended();
        if let Some(z) = closed.stance.and_then(|r| r.zupt) {
            self.nis_sum += z.nis;
            self.diagnostics.zupt_updates += 1;
        }
        self.diagnostics.hdr_updates += usize::from(closed.step.hdr_applied);
        self.diagnostics.hde_updates += usize::from(closed.hde.is_some());
        if self.update_log.is_some() {
            // At the stance's last sample, the time of the sample integrated last.
            let t = self.prev.map_or(0.0, |p| p.time_s);
            if let Some(r) = closed.stance {
                self.log(last, t, &r.records());
            }
            self.log(last, t, &[("hdr", closed.hdr), ("hde", closed.hde)]);
        }
        self.stance_times_s.clear();
        let step = closed.step;
        self.floor
            .footstep(&self.settings.ekf, step.pos_in_nav_m[2], stood);
        let (direction, length) = closed.stride;
        self.grid.observe(&self.settings.ekf, direction, length);
        self.last_step = Some(step);
        self.out_steps.push(step);
        if let (Some((aiding, _)), Some(t)) = (self.ranging.as_mut(), self.prev.map(|p| p.time_s)) {
            aiding.stance_ended(t, step.pos_in_nav_m[2], step.heading_rad);
        }
    }

    /// The step the current stance gives if the swing that has just begun lasts: a tentative step, for a live
    /// display that cannot wait out the detector's `stance.min_swing_s` hold (the hold rejects flicker, a
    /// swing that short inside a stance). `None` unless a stance has ended provisionally. If the swing lasts,
    /// the step drained later is identical to this one; if it was flicker, the stance goes on and this step is
    /// withdrawn (the next call gives `None`, or a later step). Costs one copy of the filter state.
    pub fn tentative_step(&self) -> Option<Step> {
        let first = self.stance_first?;
        if !self.detector.stance_end_held() {
            return None;
        }
        let mut f = self.filter.clone()?;
        // The held swing starts at the first sample not yet processed.
        let last = self.pending_start.checked_sub(1)?;
        Some(self.close_stance(&mut f, first, last).step)
    }

    /// Close the stance of samples `first..=last` on filter `f` (the tracker's own, or a copy): the ZUPT and
    /// level-floor hold still due for the stance samples since the last ones, HDR (Eq. 7) against the previous
    /// step, HDE when enabled, then the step event at mid-stance.
    fn close_stance(&self, f: &mut Filter, first: usize, last: usize) -> ClosedStance {
        let stance = (self.stance.count > 0 && !self.moving.holding())
            .then(|| stance_update(f, &self.stance, self.floor));
        let previous = self.last_step.as_ref();
        let hdr = previous.and_then(|p| hdr::hdr(&mut f.ekf, &mut f.nav, p.heading_rad));
        // The stride from the previous footstep, before HDE turns the heading for the strides to come.
        let stride = previous.map_or((0.0, 0.0), |p| {
            let d = [
                f.nav.pos_in_nav_m.x - p.pos_in_nav_m[0],
                f.nav.pos_in_nav_m.y - p.pos_in_nav_m[1],
            ];
            (d[1].atan2(d[0]), d[0].hypot(d[1]))
        });
        // No previous footstep: a zero stride, which HDE never takes.
        let hde = self
            .grid
            .deviation(&self.settings.ekf, stride.0, stride.1)
            .map(|error| hde::hde(&mut f.ekf, &mut f.nav, error));
        let pos = f.nav.pos_in_nav_m;
        let heading = f.nav.yaw_rad();
        let (length_m, heading_change_rad, number) = match previous {
            Some(p) => (
                ((pos.x - p.pos_in_nav_m[0]).powi(2) + (pos.y - p.pos_in_nav_m[1]).powi(2)).sqrt(),
                wrap_angle(heading - p.heading_rad),
                p.number + 1,
            ),
            None => ((pos.x.powi(2) + pos.y.powi(2)).sqrt(), 0.0, 0),
        };
        let mid = (first + last) / 2;
        let time_s = self
            .stance_times_s
            .get(mid - first)
            .unwrap_or(self.prev.map_or(0.0, |p| p.time_s));
        ClosedStance {
            step: Step {
                number,
                index: mid,
                stance_first: first,
                stance_last: last,
                time_s,
                pos_in_nav_m: pos.into(),
                heading_rad: heading,
                length_m,
                heading_change_rad,
                hdr_applied: hdr.is_some(),
            },
            stance,
            hdr,
            hde,
            stride,
        }
    }
}

/// The stance measurements of the still samples `still`, in order: the ZUPT (unless `ekf.zupt_enabled` is off,
/// for teaching), ZARU (when enabled), then the level-floor hold against the height of the floor the walk is on.
fn stance_update(f: &mut Filter, still: &StanceSamples, floor: level::Floor) -> StanceReports {
    let n = still.count;
    let zupt = f
        .ekf
        .settings()
        .zupt_enabled
        .then(|| zupt::zupt(&mut f.ekf, &mut f.nav, n));
    let zaru = f
        .ekf
        .settings()
        .zaru_enabled
        .then(|| zaru::zaru(&mut f.ekf, &mut f.nav, &still.mean_gyro_radps(), n));
    let level = level::level_hold(&mut f.ekf, &mut f.nav, floor.height_m, n);
    StanceReports { zupt, zaru, level }
}

/// What a stance update did: each measurement's report, `None` where it did not apply.
#[derive(Debug, Clone, Copy)]
struct StanceReports {
    zupt: Option<UpdateReport>,
    zaru: Option<UpdateReport>,
    level: Option<UpdateReport>,
}

impl StanceReports {
    fn records(&self) -> [(&'static str, Option<UpdateReport>); 3] {
        [
            ("zupt", self.zupt),
            ("zaru", self.zaru),
            ("level", self.level),
        ]
    }
}

/// What closing a stance did.
struct ClosedStance {
    step: Step,
    /// The stance's last stance update, if one was still due.
    stance: Option<StanceReports>,
    /// HDR's update, when it applied.
    hdr: Option<UpdateReport>,
    /// HDE's update, when it turned the heading.
    hde: Option<UpdateReport>,
    /// The stride from the previous footstep: direction, rad, and length, m.
    stride: (f64, f64),
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::calibration::ImuSamples;
    use crate::estimator::batch::track;

    #[test]
    fn the_gyro_bias_is_taken_from_a_still_start_only() {
        // Two seconds standing with a gyro bias of (0.2, -0.1, 0.3) deg/s and a small alternating noise; then
        // the same with a sway of 0.5 deg/s about z, which is motion, not bias.
        let bias = [0.2f64, -0.1, 0.3].map(f64::to_radians);
        let walk = |sway_dps: f64| {
            let n = 400;
            let mut s = ImuSamples {
                time_s: (0..n).map(|i| i as f64 * 0.005).collect(),
                accel_in_body_mps2: vec![[0.0, 0.0, 9.80665]; n],
                gyro_in_body_radps: Vec::with_capacity(n),
            };
            for i in 0..n {
                let noise = if i % 2 == 0 { 5e-4 } else { -5e-4 };
                let sway = sway_dps.to_radians() * (i as f64 * 0.005 * 3.0).sin();
                s.gyro_in_body_radps
                    .push([bias[0] + noise, bias[1] - noise, bias[2] + sway]);
            }
            s
        };
        // On by default.
        let mut settings = TrackerSettings::default();
        let still = track(&walk(0.0), None, &settings).unwrap();
        let d = &still.diagnostics;
        assert!(d.init_at_rest && d.init_gyro_bias_from_rest, "{d:?}");
        assert!((d.init_gyro_scatter_radps - 5e-4).abs() < 1e-9, "{d:?}");
        for (got, want) in d.final_gyro_bias_radps.iter().zip(bias) {
            assert!((got - want).abs() < 2e-5, "{d:?}");
        }
        // The sway scatters by more than the 0.15 deg/s gate: at rest, but not still; no bias taken.
        let swaying = track(&walk(0.5), None, &settings).unwrap();
        let d = &swaying.diagnostics;
        assert!(d.init_at_rest && !d.init_gyro_bias_from_rest, "{d:?}");
        assert!(
            d.final_gyro_bias_radps.iter().all(|b| b.abs() < 1e-4),
            "{d:?}"
        );
        // Off: never.
        settings.ekf.init_gyro_bias_from_rest = false;
        let off = track(&walk(0.0), None, &settings).unwrap();
        assert!(!off.diagnostics.init_gyro_bias_from_rest);
    }

    #[test]
    fn noise_from_rest_is_the_start_s_allan_white_noise_and_ignores_a_slow_sway() {
        // A still start whose gyro and accelerometer carry white noise of 5 times the settings (a deterministic
        // pseudo-random sequence), with and without a slow 0.2 Hz sway of 2 deg/s about z.
        let set = TrackerSettings::default();
        let (sg, sa) = (
            5.0 * set.ekf.gyro_noise_std_radps,
            5.0 * set.ekf.accel_noise_std_mps2,
        );
        let walk = |sway_dps: f64| {
            let n = 400;
            let mut state = 12345u64;
            let mut gauss = move || {
                // Sum of 12 uniforms − 6: near-Gaussian, unit variance.
                (0..12)
                    .map(|_| {
                        state = state
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        (state >> 11) as f64 / (1u64 << 53) as f64
                    })
                    .sum::<f64>()
                    - 6.0
            };
            let mut s = ImuSamples {
                time_s: (0..n).map(|i| i as f64 * 0.005).collect(),
                accel_in_body_mps2: Vec::with_capacity(n),
                gyro_in_body_radps: Vec::with_capacity(n),
            };
            for i in 0..n {
                let sway =
                    sway_dps.to_radians() * (i as f64 * 0.005 * 0.4 * std::f64::consts::PI).sin();
                s.gyro_in_body_radps
                    .push([sg * gauss(), sg * gauss(), sg * gauss() + sway]);
                s.accel_in_body_mps2
                    .push([sa * gauss(), sa * gauss(), 9.80665 + sa * gauss()]);
            }
            s
        };
        let mut on = set.clone();
        on.ekf.noise_from_rest = true;
        for sway in [0.0, 2.0] {
            let d = track(&walk(sway), None, &on).unwrap().diagnostics;
            assert!(d.init_at_rest, "{d:?}");
            // 100 samples give 12 blocks: the estimate is within about ±40 % of the truth.
            for (got, want) in [(d.gyro_noise_std_radps, sg), (d.accel_noise_std_mps2, sa)] {
                assert!(
                    (got / want - 1.0).abs() < 0.4,
                    "sway {sway}: {got} for {want}"
                );
            }
        }
        // Off (the default): the settings.
        let d = track(&walk(0.0), None, &set).unwrap().diagnostics;
        assert_eq!(d.gyro_noise_std_radps, set.ekf.gyro_noise_std_radps);
        assert_eq!(d.accel_noise_std_mps2, set.ekf.accel_noise_std_mps2);
    }
}

//! The IMU pipeline end to end (§2.2–2.4): stance detection, strapdown INS, EKF with ZUPT and HDR, steps.
//!
//! [`Tracker`] is the streaming API (push samples, drain outputs and steps); [`track`] is the batch API and
//! runs the same `Tracker`, so the two give bit-identical results.
use crate::calibration::ImuSamples;
use crate::error::{setting, Error, Result};
use crate::ins::ekf::{wrap_angle, UpdateReport};
use crate::ins::hde::DominantDirections;
use crate::ins::state::POS;
use crate::ins::strapdown::attitude_from_gravity;
use crate::ins::{EkfSettings, ErrorStateEkf, NavState};
use crate::recording::{Proximity, UltrasoundFrame};
use crate::stance::{DetectorInput, StanceDecision, StanceDetector, StanceSettings};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// All tracker settings; JSON-serialisable with the paper's defaults.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerSettings {
    /// Stance detection.
    pub stance: StanceSettings,
    /// INS / EKF.
    pub ekf: EkfSettings,
}

impl TrackerSettings {
    /// The indoor preset (`docs/configs/indoors.json`), for real walks in buildings: the paper's defaults with HDE
    /// on (corridors on a rectangular grid) and the gyro bias taken from a still start.
    pub fn indoors() -> Self {
        let mut s = Self::default();
        s.ekf.hde_enabled = true;
        s.ekf.init_gyro_bias_from_rest = true;
        s
    }

    /// Check every setting.
    pub fn validate(&self) -> Result<()> {
        self.stance.validate()?;
        self.ekf.validate()
    }
}

/// One footstep: a stance phase of the tracked foot. Consumed by the ultrasound and particle-filter stages.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Step {
    /// Step number, 0 = the stance at the start.
    pub number: usize,
    /// Sample index of mid-stance.
    pub index: usize,
    /// First and last stance sample.
    pub stance_first: usize,
    /// Last stance sample.
    pub stance_last: usize,
    /// Time of mid-stance, s.
    pub time_s: f64,
    /// Foot position at the end of stance, m, nav frame.
    pub pos_in_nav_m: [f64; 3],
    /// Heading (yaw) at the end of stance, rad.
    pub heading_rad: f64,
    /// Horizontal distance from the previous step, m.
    pub length_m: f64,
    /// Heading change from the previous step, rad.
    pub heading_change_rad: f64,
    /// Whether HDR corrected the heading at this step.
    pub hdr_applied: bool,
}

/// One output sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSample {
    /// Sample index.
    pub index: usize,
    /// Time, s.
    pub time_s: f64,
    /// Position, m, nav frame.
    pub pos_in_nav_m: [f64; 3],
    /// Velocity, m/s, nav frame.
    pub vel_in_nav_mps: [f64; 3],
    /// Attitude `nav_from_body` as a unit quaternion (w, x, y, z).
    pub nav_from_body_wxyz: [f64; 4],
    /// Stance decision and detector statistic.
    pub stance: StanceDecision,
}

/// Counters and final uncertainties.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Diagnostics {
    /// Samples processed.
    pub samples: usize,
    /// Samples in stance.
    pub stance_samples: usize,
    /// ZUPT updates applied.
    pub zupt_updates: usize,
    /// HDR updates applied.
    pub hdr_updates: usize,
    /// HDE updates applied (`ekf.hde_*`).
    pub hde_updates: usize,
    /// Integration steps capped at `ekf.max_dt_s`.
    pub capped_steps: usize,
    /// Gaps of two or more sample intervals bridged by interpolated steps.
    pub bridged_gaps: usize,
    /// Whether the initial window was at rest (the initial attitude and gyro bias assume it).
    pub init_at_rest: bool,
    /// Largest per-axis scatter (1-sigma) of the angular rate in the initial window, rad/s.
    pub init_gyro_scatter_radps: f64,
    /// Whether the initial gyro bias was taken from the initial window (`ekf.init_gyro_bias_from_rest`, and the
    /// window still to within `ekf.init_still_gyro_std_dps`).
    pub init_gyro_bias_from_rest: bool,
    /// Mean normalised innovation squared of the ZUPTs (about 3 when R fits).
    pub zupt_mean_nis: f64,
    /// Final position 1-sigma, m, nav x/y/z.
    pub final_position_std_m: [f64; 3],
    /// Final gyro bias estimate, rad/s.
    pub final_gyro_bias_radps: [f64; 3],
    /// Final accelerometer bias estimate, m/s^2.
    pub final_accel_bias_mps2: [f64; 3],
    /// Inter-foot range updates, when the tracker ran with them ([`track_with_range_updates`]).
    pub range_aiding: Option<crate::ultrasound::RangeAidingDiagnostics>,
}

/// Batch output, struct-of-arrays.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// Times, s.
    pub time_s: Vec<f64>,
    /// Positions, m, nav frame.
    pub pos_in_nav_m: Vec<[f64; 3]>,
    /// Velocities, m/s, nav frame.
    pub vel_in_nav_mps: Vec<[f64; 3]>,
    /// Attitude `nav_from_body` per sample, unit quaternion (w, x, y, z); Euler angles from
    /// [`Trajectory::roll_pitch_yaw_rad`] (computed on demand: three transcendental calls a sample).
    pub nav_from_body_wxyz: Vec<[f64; 4]>,
    /// Stance decisions.
    pub stance: Vec<bool>,
    /// Detector statistic per sample (see [`StanceDecision::statistic`]).
    pub stance_statistic: Vec<f64>,
    /// Detector threshold per sample.
    pub stance_threshold: Vec<f64>,
    /// Footsteps.
    pub steps: Vec<Step>,
    /// Diagnostics.
    pub diagnostics: Diagnostics,
}

impl Trajectory {
    fn with_capacity(n: usize) -> Self {
        Self {
            time_s: Vec::with_capacity(n),
            pos_in_nav_m: Vec::with_capacity(n),
            vel_in_nav_mps: Vec::with_capacity(n),
            nav_from_body_wxyz: Vec::with_capacity(n),
            stance: Vec::with_capacity(n),
            stance_statistic: Vec::with_capacity(n),
            stance_threshold: Vec::with_capacity(n),
            ..Default::default()
        }
    }

    /// Append samples, one column at a time (each `extend` reserves once and runs a tight loop).
    fn extend(&mut self, samples: &[TrackSample]) {
        self.time_s.extend(samples.iter().map(|s| s.time_s));
        self.pos_in_nav_m
            .extend(samples.iter().map(|s| s.pos_in_nav_m));
        self.vel_in_nav_mps
            .extend(samples.iter().map(|s| s.vel_in_nav_mps));
        self.nav_from_body_wxyz
            .extend(samples.iter().map(|s| s.nav_from_body_wxyz));
        self.stance.extend(samples.iter().map(|s| s.stance.stance));
        self.stance_statistic
            .extend(samples.iter().map(|s| s.stance.statistic));
        self.stance_threshold
            .extend(samples.iter().map(|s| s.stance.threshold));
    }

    /// A walk of footsteps alone, one still stance sample a footstep, 1 s apart, headings along each step
    /// (the first along the second step): the input the step-level systems need, for tests and benchmarks.
    pub fn from_footsteps(xy_m: &[[f64; 2]]) -> Trajectory {
        let mut t = Trajectory::default();
        let heading = |k: usize| {
            let (a, b) = match k {
                0 => (0, 1.min(xy_m.len() - 1)),
                _ => (k - 1, k),
            };
            (xy_m[b][1] - xy_m[a][1]).atan2(xy_m[b][0] - xy_m[a][0])
        };
        for (k, p) in xy_m.iter().enumerate() {
            let h = heading(k);
            let (s, c) = (0.5 * h).sin_cos();
            t.time_s.push(k as f64);
            t.pos_in_nav_m.push([p[0], p[1], 0.0]);
            t.vel_in_nav_mps.push([0.0; 3]);
            t.nav_from_body_wxyz.push([c, 0.0, 0.0, s]);
            t.stance.push(true);
            t.stance_statistic.push(0.0);
            t.stance_threshold.push(0.0);
            t.steps.push(Step {
                number: k,
                index: k,
                stance_first: k,
                stance_last: k,
                time_s: k as f64,
                pos_in_nav_m: [p[0], p[1], 0.0],
                heading_rad: h,
                length_m: if k == 0 {
                    0.0
                } else {
                    (p[0] - xy_m[k - 1][0]).hypot(p[1] - xy_m[k - 1][1])
                },
                heading_change_rad: if k < 2 {
                    0.0
                } else {
                    wrap_angle(h - heading(k - 1))
                },
                hdr_applied: false,
            });
        }
        t
    }

    /// The same walk with each stance moved horizontally to `corrected_xy_m[k]` (one per step): every stance
    /// sample moves by its step's correction, swing samples interpolate between the two stances' corrections,
    /// and step lengths are recomputed. Used to feed the IMU/US and IUP steps back into the trajectory.
    pub fn moved_to_steps(&self, corrected_xy_m: &[[f64; 2]]) -> Trajectory {
        let mut t = self.clone();
        let steps = &self.steps;
        if steps.is_empty() || corrected_xy_m.len() != steps.len() {
            return t;
        }
        let offsets: Vec<[f64; 2]> = steps
            .iter()
            .zip(corrected_xy_m)
            .map(|(s, c)| [c[0] - s.pos_in_nav_m[0], c[1] - s.pos_in_nav_m[1]])
            .collect();
        for (i, p) in t.pos_in_nav_m.iter_mut().enumerate() {
            let k = steps.partition_point(|s| s.stance_first <= i);
            let o = if k == 0 {
                offsets[0]
            } else if k == steps.len() || i <= steps[k - 1].stance_last {
                offsets[k - 1]
            } else {
                let (a, b) = (steps[k - 1].stance_last, steps[k].stance_first);
                let u = (i - a) as f64 / (b - a).max(1) as f64;
                [
                    offsets[k - 1][0] * (1.0 - u) + offsets[k][0] * u,
                    offsets[k - 1][1] * (1.0 - u) + offsets[k][1] * u,
                ]
            };
            p[0] += o[0];
            p[1] += o[1];
        }
        for (k, s) in t.steps.iter_mut().enumerate() {
            s.pos_in_nav_m[0] = corrected_xy_m[k][0];
            s.pos_in_nav_m[1] = corrected_xy_m[k][1];
            if k > 0 {
                let p = corrected_xy_m[k - 1];
                s.length_m = (corrected_xy_m[k][0] - p[0]).hypot(corrected_xy_m[k][1] - p[1]);
            }
        }
        t
    }

    /// The walk with each swing's position drift removed: the foot is taken as still through each stance, so its
    /// position at the end of the stance holds through it, and the error this shows at landing (what the ZUPTs
    /// corrected during the stance) is spread over the swing in proportion to time, as a constant velocity error
    /// left by the previous stance would grow. Attitudes and steps are unchanged. The ultrasound fixes use it to
    /// place the receivers at pulse times in the swing.
    pub fn with_swing_drift_removed(&self) -> Trajectory {
        let mut t = self.clone();
        for w in self.steps.windows(2) {
            let (a, b, end) = (w[0].stance_last, w[1].stance_first, w[1].stance_last);
            if !(a < b && b <= end && end < t.pos_in_nav_m.len()) {
                continue;
            }
            let still = w[1].pos_in_nav_m;
            let landing = self.pos_in_nav_m[b];
            let drift = [0, 1, 2].map(|k| still[k] - landing[k]);
            let (ta, tb) = (self.time_s[a], self.time_s[b]);
            for i in a + 1..b {
                let u = if tb > ta {
                    (self.time_s[i] - ta) / (tb - ta)
                } else {
                    0.0
                };
                for (p, d) in t.pos_in_nav_m[i].iter_mut().zip(drift) {
                    *p += d * u;
                }
            }
            for p in &mut t.pos_in_nav_m[b..=end] {
                *p = still;
            }
        }
        t
    }

    /// The same walk in another horizontal frame: rotated by `yaw_rad` about the vertical through `pivot_m`,
    /// then moved so the pivot lands on `to_m`. Positions, velocities, attitudes and step headings turn with it.
    pub fn transformed(&self, yaw_rad: f64, pivot_m: [f64; 2], to_m: [f64; 2]) -> Trajectory {
        let mut t = self.clone();
        let (s, c) = yaw_rad.sin_cos();
        let rot = |p: &mut [f64; 3], about: [f64; 2], to: [f64; 2]| {
            let (x, y) = (p[0] - about[0], p[1] - about[1]);
            p[0] = c * x - s * y + to[0];
            p[1] = s * x + c * y + to[1];
        };
        for p in &mut t.pos_in_nav_m {
            rot(p, pivot_m, to_m);
        }
        for v in &mut t.vel_in_nav_mps {
            rot(v, [0.0; 2], [0.0; 2]);
        }
        let turn = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad);
        for q in &mut t.nav_from_body_wxyz {
            let [w, x, y, z] = *q;
            let r = turn
                * nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, x, y, z));
            *q = [r.w, r.i, r.j, r.k];
        }
        for st in &mut t.steps {
            rot(&mut st.pos_in_nav_m, pivot_m, to_m);
            st.heading_rad = wrap_angle(st.heading_rad + yaw_rad);
        }
        t
    }

    /// Horizontal path length along the steps, m.
    pub fn path_length_m(&self) -> f64 {
        self.steps.iter().map(|s| s.length_m).sum()
    }

    /// Roll, pitch, yaw (ZYX Euler angles) of sample `i`, rad.
    pub fn roll_pitch_yaw_rad(&self, i: usize) -> [f64; 3] {
        let [w, x, y, z] = self.nav_from_body_wxyz[i];
        let q = nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, x, y, z));
        let (r, p, yaw) = q.euler_angles();
        [r, p, yaw]
    }

    /// Footsteps taken: the steps after the stance at the start.
    pub fn step_count(&self) -> usize {
        self.steps.len().saturating_sub(1)
    }

    /// First to last sample, s.
    pub fn duration_s(&self) -> f64 {
        match (self.time_s.first(), self.time_s.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Loop misclosure between the first and last sample, against the step path length.
    pub fn loop_misclosure(&self) -> crate::metrics::Misclosure {
        let first = self.pos_in_nav_m.first().copied().unwrap_or_default();
        let last = self.pos_in_nav_m.last().copied().unwrap_or_default();
        crate::metrics::misclosure(first, last, self.path_length_m())
    }
}

#[derive(Debug, Clone, Copy)]
struct Input {
    time_s: f64,
    detector: DetectorInput,
}

#[derive(Debug, Clone)]
struct Filter {
    nav: NavState,
    ekf: ErrorStateEkf,
}

/// Streaming tracker: push samples in time order, drain samples and steps as they become final.
#[derive(Debug, Clone)]
pub struct Tracker {
    settings: TrackerSettings,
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
    stance_times_s: Vec<f64>,
    /// Every n-th stance sample carries the ZUPT (`ekf.zupt_max_rate_hz`).
    zupt_every: usize,
    /// Stance samples since the last ZUPT.
    zupt_pending: usize,
    last_step: Option<Step>,
    /// HDE's dominant directions and the previous stride (`ekf.hde_*`).
    grid: DominantDirections,
    /// Height of the floor the foot stands on, m: the start's, until a footstep lands beyond
    /// `ekf.level_threshold_m` from it (a stair or a slope); that footstep's height is then the new floor.
    floor_height_m: f64,
    out_samples: Vec<TrackSample>,
    out_steps: Vec<Step>,
    diagnostics: Diagnostics,
    nis_sum: f64,
    finished: bool,
    /// Inter-foot range updates and the pulses waiting for their sample time.
    ranging: Option<(crate::ultrasound::RangeAiding, VecDeque<UltrasoundFrame>)>,
}

impl Tracker {
    /// A tracker for samples at about `sample_rate_hz`.
    pub fn new(settings: &TrackerSettings, sample_rate_hz: f64) -> Result<Self> {
        settings.validate()?;
        let detector = StanceDetector::new(&settings.stance, sample_rate_hz)?;
        Ok(Self {
            settings: settings.clone(),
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
            stance_times_s: Vec::new(),
            zupt_every: if settings.ekf.zupt_max_rate_hz > 0.0 {
                ((sample_rate_hz / settings.ekf.zupt_max_rate_hz).floor() as usize).max(1)
            } else {
                1
            },
            zupt_pending: 0,
            last_step: None,
            grid: DominantDirections::new(&settings.ekf),
            floor_height_m: 0.0,
            out_samples: Vec::new(),
            out_steps: Vec::new(),
            diagnostics: Diagnostics::default(),
            nis_sum: 0.0,
            finished: false,
            ranging: None,
        })
    }

    /// Also apply the inter-foot ranges as EKF updates ([`crate::ultrasound::range_aiding`]); pulses come in
    /// by [`Tracker::push_ultrasound`].
    pub fn with_range_updates(
        mut self,
        settings: &crate::ultrasound::UltrasoundSettings,
    ) -> Result<Self> {
        self.ranging = Some((
            crate::ultrasound::RangeAiding::new(settings)?,
            VecDeque::new(),
        ));
        Ok(self)
    }

    /// Add one ultrasound pulse (times must not decrease). It is applied when the filter reaches its time.
    /// Without [`Tracker::with_range_updates`] it is ignored.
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
        if !(time_s.is_finite()
            && finite(&accel_in_body_mps2)
            && finite(&gyro_in_body_radps)
            && toe_heel_m.is_none_or(|p| finite(&p)))
        {
            return Err(Error::Setting {
                name: format!("samples[{index}]"),
                message: "sample has a NaN or infinite value".into(),
            });
        }
        if let Some(prev) = self.last_time_s {
            if time_s <= prev {
                return Err(Error::Setting {
                    name: format!("samples[{index}].time_s"),
                    message: format!("time {time_s} s does not increase (previous {prev} s)"),
                });
            }
        }
        self.last_time_s = Some(time_s);
        self.pushed += 1;
        let detector = DetectorInput {
            accel_in_body_mps2,
            gyro_in_body_radps,
            toe_heel_m,
        };
        self.detector.push(&detector);
        self.pending.push_back(Input { time_s, detector });
        self.advance(false);
        Ok(())
    }

    /// End of data: decide and process what is still buffered.
    pub fn finish(&mut self) {
        if self.finished {
            return;
        }
        self.finished = true;
        self.detector.finish();
        self.advance(true);
        if self.stance_first.is_some() {
            if let Some(last) = self.pending_start.checked_sub(1) {
                self.end_stance(last);
            }
        }
        if let Some(f) = self.filter.as_mut() {
            let d = &mut self.diagnostics;
            d.final_position_std_m = f.ekf.std_of(POS);
            d.final_gyro_bias_radps = f.nav.gyro_bias_radps.into();
            d.final_accel_bias_mps2 = f.nav.accel_bias_mps2.into();
        }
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
        // Scatter of ω about its mean, per axis, rad/s.
        let mut scatter = Vector3::<f64>::zeros();
        for s in self.pending.iter().take(n) {
            let d = Vector3::from(s.detector.gyro_in_body_radps) - gyro;
            scatter += d.component_mul(&d);
        }
        let scatter_radps = (scatter / n as f64).map(f64::sqrt).max();
        let ekf = &self.settings.ekf;
        let g = ekf.gravity_mps2;
        // At rest: |ω| stays under the paper's 20 °/s and the mean |a| is within 5 % of g.
        let at_rest = gyro_max < 20f64.to_radians() && (accel.norm() - g).abs() < 0.05 * g;
        // Still enough that the mean ω is the gyro's bias: ω scatters no more than a still gyro's noise.
        let still = at_rest && scatter_radps <= ekf.init_still_gyro_std_dps.to_radians();
        self.diagnostics.init_at_rest = at_rest;
        self.diagnostics.init_gyro_scatter_radps = scatter_radps;
        let from_rest = still && ekf.init_gyro_bias_from_rest;
        self.diagnostics.init_gyro_bias_from_rest = from_rest;
        let bias = if from_rest { gyro } else { Vector3::zeros() };
        let nav = NavState::at_rest(attitude_from_gravity(&accel), bias);
        self.filter = Some(Filter {
            nav,
            ekf: ErrorStateEkf::new(&self.settings.ekf),
        });
    }

    fn process(&mut self, index: usize, input: &Input, decision: StanceDecision) {
        if self.stance_first.is_some() && !decision.stance {
            self.end_stance(index - 1);
        }
        let ekf_settings = &self.settings.ekf;
        let Some(f) = self.filter.as_mut() else {
            return;
        };
        if let Some(prev) = self.prev {
            let mut dt = input.time_s - prev.time_s;
            // A gap of n sample intervals (samples lost on the link) is bridged in n steps, the missing
            // samples interpolated linearly between the ones either side; one sample for the whole gap would
            // turn the foot at one rate through it. Longer than `max_dt_s`, the step is capped instead.
            let n = if dt > ekf_settings.max_dt_s {
                dt = ekf_settings.max_dt_s;
                self.diagnostics.capped_steps += 1;
                1
            } else {
                ((dt / self.sample_period_s).round() as usize).clamp(1, 64)
            };
            if n > 1 {
                self.diagnostics.bridged_gaps += 1;
            }
            let (a0, g0) = (
                Vector3::from(prev.detector.accel_in_body_mps2),
                Vector3::from(prev.detector.gyro_in_body_radps),
            );
            let (a1, g1) = (
                Vector3::from(input.detector.accel_in_body_mps2),
                Vector3::from(input.detector.gyro_in_body_radps),
            );
            for j in 1..=n {
                // The last step takes this sample as it is.
                let (accel, gyro) = if j == n {
                    (a1, g1)
                } else {
                    let u = j as f64 / n as f64;
                    (a0.lerp(&a1, u), g0.lerp(&g1, u))
                };
                let lin = f
                    .nav
                    .propagate(&accel, &gyro, dt / n as f64, ekf_settings.gravity_mps2);
                f.ekf.predict(&lin);
            }
        }
        self.prev = Some(*input);
        if decision.stance {
            self.zupt_pending += 1;
            if self.zupt_pending >= self.zupt_every {
                let report = stance_update(f, self.zupt_pending, self.floor_height_m);
                self.zupt_pending = 0;
                self.nis_sum += report.nis;
                self.diagnostics.zupt_updates += 1;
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
            stance: decision,
        });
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
        self.zupt_pending = 0;
        if let Some(nis) = closed.zupt_nis {
            self.nis_sum += nis;
            self.diagnostics.zupt_updates += 1;
        }
        self.diagnostics.hdr_updates += usize::from(closed.step.hdr_applied);
        self.diagnostics.hde_updates += usize::from(closed.hde_applied);
        self.stance_times_s.clear();
        let step = closed.step;
        if (step.pos_in_nav_m[2] - self.floor_height_m).abs() > self.settings.ekf.level_threshold_m
        {
            self.floor_height_m = step.pos_in_nav_m[2];
        }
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
        let zupt_nis = (self.zupt_pending > 0)
            .then(|| stance_update(f, self.zupt_pending, self.floor_height_m).nis);
        let previous = self.last_step.as_ref();
        let hdr_applied = previous.is_some_and(|p| f.ekf.hdr(&mut f.nav, p.heading_rad).is_some());
        // The stride from the previous footstep, before HDE turns the heading for the strides to come.
        let stride = previous.map_or((0.0, 0.0), |p| {
            let d = [
                f.nav.pos_in_nav_m.x - p.pos_in_nav_m[0],
                f.nav.pos_in_nav_m.y - p.pos_in_nav_m[1],
            ];
            (d[1].atan2(d[0]), d[0].hypot(d[1]))
        });
        // No previous footstep: a zero stride, which HDE never takes.
        let hde_applied = self
            .grid
            .deviation(&self.settings.ekf, stride.0, stride.1)
            .map(|error| f.ekf.hde(&mut f.nav, error))
            .is_some();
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
            .copied()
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
                hdr_applied,
            },
            zupt_nis,
            hde_applied,
            stride,
        }
    }
}

/// The measurements of `samples` still stance samples: the ZUPT, then the level-floor hold against the height of
/// the floor the walk is on. Returns the ZUPT's report.
fn stance_update(f: &mut Filter, samples: usize, floor_height_m: f64) -> UpdateReport {
    let report = f.ekf.zupt_for(&mut f.nav, samples);
    let _ = f.ekf.level_hold(&mut f.nav, floor_height_m, samples);
    report
}

/// What closing a stance did.
struct ClosedStance {
    step: Step,
    /// NIS of the stance's last ZUPT, if one was still due.
    zupt_nis: Option<f64>,
    /// Whether HDE turned the heading.
    hde_applied: bool,
    /// The stride from the previous footstep: direction, rad, and length, m.
    stride: (f64, f64),
}

/// Batch API: run the streaming tracker over all samples.
pub fn track(
    samples: &ImuSamples,
    proximity: Option<&Proximity>,
    settings: &TrackerSettings,
) -> Result<Trajectory> {
    track_inner(samples, proximity, None, settings, &mut |_, _| {})
}

/// [`track`] that reports its progress: `progress(done, total)` in samples, every 4096 samples and once at the
/// end (for a progress bar on long recordings); `done` increases and ends at `total`.
pub fn track_with_progress(
    samples: &ImuSamples,
    proximity: Option<&Proximity>,
    settings: &TrackerSettings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Trajectory> {
    track_inner(samples, proximity, None, settings, progress)
}

/// Batch API with the inter-foot ranges as EKF updates (the IMU/US system's "ekf" method): the tracker with
/// [`Tracker::with_range_updates`], every pulse pushed before the samples (they are applied at their times).
pub fn track_with_range_updates(
    samples: &ImuSamples,
    proximity: Option<&Proximity>,
    pulses: &[UltrasoundFrame],
    settings: &TrackerSettings,
    ultrasound: &crate::ultrasound::UltrasoundSettings,
) -> Result<Trajectory> {
    track_inner(
        samples,
        proximity,
        Some((pulses, ultrasound)),
        settings,
        &mut |_, _| {},
    )
}

fn track_inner(
    samples: &ImuSamples,
    proximity: Option<&Proximity>,
    ranging: Option<(&[UltrasoundFrame], &crate::ultrasound::UltrasoundSettings)>,
    settings: &TrackerSettings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Trajectory> {
    let n = samples.time_s.len();
    if n < 2 {
        return Err(setting(
            "samples",
            format!("need at least 2 samples, got {n}"),
        ));
    }
    let dt = crate::recording::median_dt_s(&samples.time_s);
    if dt.is_nan() || dt <= 0.0 {
        return Err(setting("samples.time_s", "times do not increase"));
    }
    let mut tracker = Tracker::new(settings, 1.0 / dt)?;
    if let Some((pulses, us)) = ranging {
        tracker = tracker.with_range_updates(us)?;
        for p in pulses {
            tracker.push_ultrasound(p)?;
        }
    }
    let mut out = Trajectory::with_capacity(n);
    for i in 0..n {
        let prox = proximity.map(|p| [p.toe_m[i], p.heel_m[i]]);
        tracker.push(
            samples.time_s[i],
            samples.accel_in_body_mps2[i],
            samples.gyro_in_body_radps[i],
            prox,
        )?;
        if tracker.out_samples.len() >= 4096 {
            out.extend(&tracker.out_samples);
            tracker.out_samples.clear();
        }
        if i % 4096 == 4095 {
            progress(i + 1, n);
        }
    }
    tracker.finish();
    if !n.is_multiple_of(4096) {
        progress(n, n);
    }
    out.extend(&tracker.out_samples);
    tracker.out_samples.clear();
    out.steps = tracker.drain_steps();
    out.diagnostics = tracker.diagnostics();
    if let Some(i) = out
        .pos_in_nav_m
        .iter()
        .position(|p| !p.iter().all(|v| v.is_finite()))
    {
        return Err(Error::Setting {
            name: "ekf".into(),
            message: format!(
                "the filter diverged at sample {i} (t = {} s); check the units of the data",
                out.time_s[i]
            ),
        });
    }
    Ok(out)
}

/// Free strapdown integration with no filter, from the first sample's attitude: the baseline the benchmarks
/// compare the full pipeline with. Returns the final position, m.
pub fn strapdown_only(samples: &ImuSamples, gravity_mps2: f64) -> [f64; 3] {
    let Some(first) = samples.accel_in_body_mps2.first() else {
        return [0.0; 3];
    };
    let mut nav = NavState::at_rest(
        attitude_from_gravity(&Vector3::from(*first)),
        Vector3::zeros(),
    );
    for i in 1..samples.time_s.len() {
        let dt = samples.time_s[i] - samples.time_s[i - 1];
        nav.propagate(
            &Vector3::from(samples.accel_in_body_mps2[i]),
            &Vector3::from(samples.gyro_in_body_radps[i]),
            dt,
            gravity_mps2,
        );
    }
    nav.pos_in_nav_m.into()
}

/// An hour-long (or any length) 200 Hz benchmark input: the bundled demo walk's samples, relabelled at
/// `rate_hz` and repeated until `n` samples (none when `samples` is empty). Deterministic.
pub fn tiled(samples: &ImuSamples, n: usize, rate_hz: f64) -> ImuSamples {
    let m = samples.time_s.len();
    if m == 0 {
        return ImuSamples::default();
    }
    ImuSamples {
        time_s: (0..n).map(|i| i as f64 / rate_hz).collect(),
        accel_in_body_mps2: (0..n).map(|i| samples.accel_in_body_mps2[i % m]).collect(),
        gyro_in_body_radps: (0..n).map(|i| samples.gyro_in_body_radps[i % m]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let mut settings = TrackerSettings::default();
        settings.ekf.init_gyro_bias_from_rest = true;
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
        // Off (the default): never.
        let off = track(&walk(0.0), None, &TrackerSettings::default()).unwrap();
        assert!(!off.diagnostics.init_gyro_bias_from_rest);
    }

    #[test]
    fn the_indoor_preset_file_is_the_preset_the_page_offers() {
        let file: TrackerSettings =
            serde_json::from_str(include_str!("../../docs/configs/indoors.json")).unwrap();
        assert_eq!(file, TrackerSettings::indoors());
        assert!(file.ekf.hde_enabled && !TrackerSettings::default().ekf.hde_enabled);
        assert!(file.ekf.init_gyro_bias_from_rest);
    }

    fn step(number: usize, first: usize, last: usize, pos: [f64; 3]) -> Step {
        Step {
            number,
            index: (first + last) / 2,
            stance_first: first,
            stance_last: last,
            time_s: 0.0,
            pos_in_nav_m: pos,
            heading_rad: 0.0,
            length_m: 0.0,
            heading_change_rad: 0.0,
            hdr_applied: false,
        }
    }

    #[test]
    fn swing_drift_removal_takes_out_a_constant_velocity_error() {
        // Truth: still at 0 for samples 0..=10, a swing to 1 m at sample 30, still there to sample 40. The
        // estimate carries a 0.05 m/s error through the swing (0.01 m at landing, 20 samples of 0.01 s), which
        // the stance's ZUPTs take out by its end.
        let n = 41;
        let time_s: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let truth = |i: usize| -> [f64; 3] {
            let x = ((i as f64 - 10.0) / 20.0).clamp(0.0, 1.0);
            [x, 0.0, 0.0]
        };
        let pos_in_nav_m: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let mut p = truth(i);
                let err = 0.05 * (time_s[i] - 0.10).clamp(0.0, 0.20);
                let fade = if i > 30 { (40 - i) as f64 / 10.0 } else { 1.0 };
                p[0] += err * fade;
                p[2] -= err * fade;
                p
            })
            .collect();
        let t = Trajectory {
            time_s,
            nav_from_body_wxyz: vec![[1.0, 0.0, 0.0, 0.0]; n],
            pos_in_nav_m,
            steps: vec![step(0, 0, 10, [0.0; 3]), step(1, 30, 40, [1.0, 0.0, 0.0])],
            ..Default::default()
        };
        let fixed = t.with_swing_drift_removed();
        for i in 0..n {
            for k in 0..3 {
                assert!(
                    (fixed.pos_in_nav_m[i][k] - truth(i)[k]).abs() < 1e-12,
                    "sample {i} axis {k}: {:?} vs {:?}",
                    fixed.pos_in_nav_m[i],
                    truth(i)
                );
            }
        }
        assert_eq!(fixed.steps, t.steps);
        assert_eq!(fixed.nav_from_body_wxyz, t.nav_from_body_wxyz);
    }
}

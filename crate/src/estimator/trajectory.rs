//! The tracker's output: per-sample states, footsteps, diagnostics, and the post-processing the systems above
//! apply to a whole walk (moving its steps, removing swing drift, changing frame). A leaf: it uses only the
//! types it holds.
use crate::estimator::aiding::range::RangeAidingDiagnostics;
use crate::estimator::stance::StanceDecision;
use crate::math::{rotate_cov2, wrap_angle};
use nalgebra::Vector3;
use serde::Serialize;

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
    /// The filter's position covariance, m^2, nav frame: (xx, xy, yy, zz), as of its last propagation
    /// ([`crate::estimator::ins::ErrorStateEkf::reported_position_cov_as_propagated`]).
    pub pos_cov_xx_xy_yy_zz_m2: [f64; 4],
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
    /// Stances that began with the foot still moving, whose updates waited
    /// ([`crate::estimator::stance::moving`]).
    pub moving_stances: usize,
    /// Stances the normal threshold missed and the shallower one filled in (`stance.adaptive_fill_*`).
    pub filled_stances: usize,
    /// HDE updates applied (`ekf.hde_*`).
    pub hde_updates: usize,
    /// Integration steps capped at `ekf.max_dt_s`.
    pub capped_steps: usize,
    /// Intervals of 1.5 sample periods or more (two or more steps once rounded) bridged by interpolated steps.
    /// The import's gap warning counts only those over three periods.
    pub bridged_gaps: usize,
    /// Intervals of 1.5 sample periods or more, bridged, capped or restarted after.
    pub gaps: GapDiagnostics,
    /// Whether the initial window was at rest (the initial attitude and gyro bias assume it).
    pub init_at_rest: bool,
    /// Largest per-axis scatter (1-sigma) of the angular rate in the initial window, rad/s.
    pub init_gyro_scatter_radps: f64,
    /// Whether the initial gyro bias was taken from the initial window (`ekf.init_gyro_bias_from_rest`, and the
    /// window still to within `ekf.init_still_gyro_std_dps`).
    pub init_gyro_bias_from_rest: bool,
    /// The gyro's white noise the filter used, 1-sigma per sample, rad/s: `ekf.gyro_noise_std_radps`, or more
    /// where the start at rest scattered more (`ekf.noise_from_rest`).
    pub gyro_noise_std_radps: f64,
    /// The accelerometer's white noise the filter used, 1-sigma per sample, m/s^2 (likewise).
    pub accel_noise_std_mps2: f64,
    /// Runs of samples where the gyro sat at its range and was repaired ([`crate::estimator::saturation`]).
    pub gyro_clipped_runs_repaired: usize,
    /// Clipped runs left as measured: too long, or without unclipped samples either side.
    pub gyro_clipped_runs_unrepaired: usize,
    /// Mean normalised innovation squared of the ZUPTs (about 3 when R fits).
    pub zupt_mean_nis: f64,
    /// Final position 1-sigma, m, nav x/y/z.
    pub final_position_std_m: [f64; 3],
    /// Final gyro bias estimate, rad/s.
    pub final_gyro_bias_radps: [f64; 3],
    /// Final accelerometer bias estimate, m/s^2.
    pub final_accel_bias_mps2: [f64; 3],
    /// Inter-foot range updates, when the tracker ran with them ([`crate::estimator::aiding::range::PulseAiding`]).
    pub range_aiding: Option<RangeAidingDiagnostics>,
}

/// The mean ZUPT NIS past which a result is not to be trusted: over 300 times the 3 of a filter that knows its
/// uncertainty. The shared real recordings give at most 55; input read wrongly (a unit, a column) gives thousands.
pub const MAX_TRUSTED_ZUPT_NIS: f64 = 1000.0;

impl Diagnostics {
    /// The summary's warnings about the run itself: gaps the tracker restarted after, and ZUPTs that disagree
    /// with the filter by orders of magnitude more than its noise.
    pub fn warnings(&self) -> impl Iterator<Item = String> {
        let nis = self.zupt_mean_nis;
        let untrusted = (self.zupt_updates > 0 && nis > MAX_TRUSTED_ZUPT_NIS).then(|| {
            format!(
                "the tracked path is not to be trusted: its zero-velocity updates disagree with the filter by far \
                 more than its noise (mean ZUPT NIS {nis:.3e}, against about 3 for a consistent filter; warned \
                 past {MAX_TRUSTED_ZUPT_NIS}); check the units and the sample rate the file was read with"
            )
        });
        self.gaps.warning().into_iter().chain(untrusted)
    }
}

/// The gaps in the samples the tracker saw: intervals of 1.5 sample periods or more.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct GapDiagnostics {
    /// How many.
    pub count: usize,
    /// The time lost in them, each interval less one sample period, s.
    pub lost_s: f64,
    /// The longest interval, s.
    pub longest_s: f64,
    /// The time the longest one began, s.
    pub longest_from_s: f64,
    /// Those over `ekf.gap_restart_s`: not integrated, the velocity restarted at rest
    /// ([`crate::estimator::ins::ErrorStateEkf::restart_after_gap`]).
    pub restarts: usize,
}

impl GapDiagnostics {
    /// Count an interval of `interval_s` from `from_s` at a sample period of `period_s`.
    pub fn add(&mut self, from_s: f64, interval_s: f64, period_s: f64) {
        self.count += 1;
        self.lost_s += (interval_s - period_s).max(0.0);
        if interval_s > self.longest_s {
            self.longest_s = interval_s;
            self.longest_from_s = from_s;
        }
    }

    /// The summary's warning when the tracker restarted after a gap: what it did and what is lost.
    pub fn warning(&self) -> Option<String> {
        (self.restarts > 0).then(|| {
            format!(
                "{} {} longer than ekf.gap_restart_s, the longest {:.3} s from {:.3} s: not integrated; the \
                 velocity restarted at rest and the position's uncertainty grew by what a walker covers in that \
                 time. The motion during {} is lost: the path goes on from where it stopped",
                self.restarts,
                if self.restarts == 1 { "gap" } else { "gaps" },
                self.longest_s,
                self.longest_from_s,
                if self.restarts == 1 { "it" } else { "them" },
            )
        })
    }
}

/// One measurement update, as `footpath track --diagnostics` writes it (a filter is consistent when the NIS of
/// a measurement of dimension d averages about d).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UpdateRecord {
    /// `zupt`, `zaru`, `level`, `hdr` or `hde`.
    pub kind: &'static str,
    /// The sample it was applied at.
    pub sample: usize,
    /// Its time, s.
    pub time_s: f64,
    /// Dimension of the measurement: 3 (ZUPT, ZARU) or 1.
    pub dim: usize,
    /// Innovation y, the first `dim` entries (m/s, rad/s, m or rad).
    pub innovation: [f64; 3],
    /// Normalised innovation squared yᵀ S⁻¹ y.
    pub nis: f64,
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
    /// The filter's position covariance per sample, m^2, nav frame: (xx, xy, yy, zz) (see
    /// [`TrackSample::pos_cov_xx_xy_yy_zz_m2`]). Zero for walks made of footsteps alone.
    pub pos_cov_xx_xy_yy_zz_m2: Vec<[f64; 4]>,
    /// Stance decisions.
    pub stance: Vec<bool>,
    /// Detector statistic per sample (see [`StanceDecision::statistic`]).
    pub stance_statistic: Vec<f64>,
    /// Detector threshold per sample.
    pub stance_threshold: Vec<f64>,
    /// Footsteps.
    pub steps: Vec<Step>,
    /// Every measurement update, when the run logged them (empty otherwise).
    pub updates: Vec<UpdateRecord>,
    /// Diagnostics.
    pub diagnostics: Diagnostics,
}

impl Trajectory {
    /// Empty, with room for `n` samples.
    pub(crate) fn with_capacity(n: usize) -> Self {
        Self {
            time_s: Vec::with_capacity(n),
            pos_in_nav_m: Vec::with_capacity(n),
            vel_in_nav_mps: Vec::with_capacity(n),
            nav_from_body_wxyz: Vec::with_capacity(n),
            pos_cov_xx_xy_yy_zz_m2: Vec::with_capacity(n),
            stance: Vec::with_capacity(n),
            stance_statistic: Vec::with_capacity(n),
            stance_threshold: Vec::with_capacity(n),
            ..Default::default()
        }
    }

    /// Append samples, one column at a time (each `extend` reserves once and runs a tight loop).
    pub(crate) fn extend(&mut self, samples: &[TrackSample]) {
        self.time_s.extend(samples.iter().map(|s| s.time_s));
        self.pos_in_nav_m
            .extend(samples.iter().map(|s| s.pos_in_nav_m));
        self.vel_in_nav_mps
            .extend(samples.iter().map(|s| s.vel_in_nav_mps));
        self.nav_from_body_wxyz
            .extend(samples.iter().map(|s| s.nav_from_body_wxyz));
        self.pos_cov_xx_xy_yy_zz_m2
            .extend(samples.iter().map(|s| s.pos_cov_xx_xy_yy_zz_m2));
        self.stance.extend(samples.iter().map(|s| s.stance.stance));
        self.stance_statistic
            .extend(samples.iter().map(|s| s.stance.statistic));
        self.stance_threshold
            .extend(samples.iter().map(|s| s.stance.threshold));
    }

    /// Sample `i` as the tracker gave it (the inverse of `extend`; a walk without covariances gives zeros).
    pub fn sample(&self, i: usize) -> TrackSample {
        TrackSample {
            index: i,
            time_s: self.time_s[i],
            pos_in_nav_m: self.pos_in_nav_m[i],
            vel_in_nav_mps: self.vel_in_nav_mps[i],
            nav_from_body_wxyz: self.nav_from_body_wxyz[i],
            pos_cov_xx_xy_yy_zz_m2: self
                .pos_cov_xx_xy_yy_zz_m2
                .get(i)
                .copied()
                .unwrap_or_default(),
            stance: StanceDecision {
                index: i,
                stance: self.stance[i],
                statistic: self.stance_statistic[i],
                threshold: self.stance_threshold[i],
                filled: false,
            },
        }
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
            t.pos_cov_xx_xy_yy_zz_m2.push([0.0; 4]);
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
        // Σ' = R Σ Rᵀ for the horizontal block; zz is unchanged.
        for v in &mut t.pos_cov_xx_xy_yy_zz_m2 {
            let [xx, xy, yy] = rotate_cov2((s, c), [v[0], v[1], v[2]]);
            *v = [xx, xy, yy, v[3]];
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

    /// 1-sigma position of sample `i`, m, nav frame x, y, z (0 where the walk has no covariance).
    pub fn pos_std_m(&self, i: usize) -> [f64; 3] {
        pos_std_m(
            self.pos_cov_xx_xy_yy_zz_m2
                .get(i)
                .copied()
                .unwrap_or_default(),
        )
    }

    /// Roll, pitch, yaw (ZYX Euler angles) of sample `i`, rad.
    pub fn roll_pitch_yaw_rad(&self, i: usize) -> [f64; 3] {
        roll_pitch_yaw_rad(self.nav_from_body_wxyz[i])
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
    pub fn loop_misclosure(&self) -> Misclosure {
        let first = self.pos_in_nav_m.first().copied().unwrap_or_default();
        let last = self.pos_in_nav_m.last().copied().unwrap_or_default();
        misclosure(first, last, self.path_length_m())
    }
}

/// 1-sigma position, m, nav frame x, y, z, from the covariance (xx, xy, yy, zz), m².
pub fn pos_std_m([xx, _, yy, zz]: [f64; 4]) -> [f64; 3] {
    [xx.max(0.0).sqrt(), yy.max(0.0).sqrt(), zz.max(0.0).sqrt()]
}

/// Roll, pitch, yaw (ZYX Euler angles), rad, of the attitude `nav_from_body` (w, x, y, z).
pub fn roll_pitch_yaw_rad([w, x, y, z]: [f64; 4]) -> [f64; 3] {
    let q = nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, x, y, z));
    let (r, p, yaw) = q.euler_angles();
    [r, p, yaw]
}

/// Loop misclosure: how far the end of a walk is from its start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Misclosure {
    /// Horizontal misclosure, m.
    pub horizontal_m: f64,
    /// 3-D misclosure, m.
    pub full_m: f64,
    /// Path length used for the percentages, m.
    pub path_length_m: f64,
    /// Horizontal misclosure, % of path length.
    pub horizontal_percent: f64,
    /// 3-D misclosure, % of path length.
    pub full_percent: f64,
}

/// Loop misclosure between `start` and `end` over a path of `path_length_m`.
pub fn misclosure(start: [f64; 3], end: [f64; 3], path_length_m: f64) -> Misclosure {
    let d = [end[0] - start[0], end[1] - start[1], end[2] - start[2]];
    let horizontal_m = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let full_m = (horizontal_m * horizontal_m + d[2] * d[2]).sqrt();
    let pct = |v: f64| {
        if path_length_m > 0.0 {
            100.0 * v / path_length_m
        } else {
            0.0
        }
    };
    Misclosure {
        horizontal_m,
        full_m,
        path_length_m,
        horizontal_percent: pct(horizontal_m),
        full_percent: pct(full_m),
    }
}

/// Fastest average ground speed of a foot over a whole recording that a person reaches, m/s (a sprint: about 10).
pub const MAX_PLAUSIBLE_SPEED_MPS: f64 = 12.0;
/// Longest plausible stride of one foot, footstep to footstep, m (a sprinter's: about 5).
pub const MAX_PLAUSIBLE_STRIDE_M: f64 = 6.0;

/// Warnings for a result no person walks: a mean speed or a mean stride beyond what a sprinter reaches. Such a
/// path comes from input read wrongly (units, rate, a column), not from a walk, so it must not pass as one.
/// `path_m` is the distance along the footsteps, `steps` their number, `duration_s` the recording's, and
/// `end_from_start_m` how far the last position is from the first (3-D): a walk whose end ran away faster than
/// a sprint is garbage even when it found no footsteps.
pub fn implausible_result(
    path_m: f64,
    steps: usize,
    duration_s: f64,
    end_from_start_m: f64,
) -> Vec<String> {
    let mut w = Vec::new();
    let hint = "check the units and the sample rate the file was read with";
    if !path_m.is_finite() || !end_from_start_m.is_finite() {
        w.push(format!("the tracked distance is not finite: {hint}"));
        return w;
    }
    if duration_s > 0.0 && end_from_start_m / duration_s > MAX_PLAUSIBLE_SPEED_MPS {
        w.push(format!(
            "the tracked path is implausible: it ends {end_from_start_m:.3e} m from its start after \
             {duration_s:.1} s, {:.3e} m/s on average, faster than a sprint ({MAX_PLAUSIBLE_SPEED_MPS} m/s); {hint}",
            end_from_start_m / duration_s
        ));
    }
    if duration_s > 0.0 && path_m / duration_s > MAX_PLAUSIBLE_SPEED_MPS {
        w.push(format!(
            "the tracked path is implausible: {:.3e} m in {duration_s:.1} s is {:.1} m/s on average, faster than a sprint ({MAX_PLAUSIBLE_SPEED_MPS} m/s); {hint}",
            path_m,
            path_m / duration_s
        ));
    }
    if steps > 0 && path_m / steps as f64 > MAX_PLAUSIBLE_STRIDE_M {
        w.push(format!(
            "the tracked strides are implausible: {:.1} m each on average over {steps} footsteps (a sprinter's are about 5 m); {hint}",
            path_m / steps as f64
        ));
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn a_filter_whose_zupts_disagree_by_orders_of_magnitude_is_not_trusted() {
        let mut d = Diagnostics {
            zupt_updates: 10,
            zupt_mean_nis: 55.0,
            ..Default::default()
        };
        assert_eq!(d.warnings().count(), 0);
        d.zupt_mean_nis = 1.6e4;
        let w: Vec<String> = d.warnings().collect();
        assert_eq!(w.len(), 1);
        assert!(
            w[0].contains("not to be trusted") && w[0].contains("1.600e4"),
            "{}",
            w[0]
        );
        // No ZUPT, no verdict.
        d.zupt_updates = 0;
        assert_eq!(d.warnings().count(), 0);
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

    #[test]
    fn a_path_no_person_walks_is_named_and_a_walk_is_not() {
        // The demo walk: 43 m in 42 s over 36 footsteps.
        assert!(implausible_result(43.0, 36, 42.0, 0.3).is_empty());
        // A sprint at the limit passes; a wrong unit does not.
        assert!(implausible_result(100.0, 22, 10.0, 90.0).is_empty());
        let w = implausible_result(8.0e4, 1, 41.6, 10.0);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(
            w[0].contains("1923.1 m/s") && w[0].contains("units"),
            "{}",
            w[0]
        );
        assert!(w[1].contains("80000.0 m each"), "{}", w[1]);
        assert_eq!(implausible_result(f64::INFINITY, 3, 1.0, 0.0).len(), 1);
        // No footsteps, but the end ran away: 1e28 m in 4 s.
        let w = implausible_result(0.0, 0, 4.0, 2.0e28);
        assert!(
            w.len() == 1 && w[0].contains("ends 2.000e28 m from its start"),
            "{w:?}"
        );
    }
}

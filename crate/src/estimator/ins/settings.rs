//! EKF settings. Paper values (§2.2–2.4) are the defaults; each field states its unit and sigma or variance.
use crate::error::setting;
use serde::{Deserialize, Serialize};

/// Error-state EKF settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EkfSettings {
    /// §2.4: gyroscope white noise, 1-sigma per sample, rad/s.
    pub gyro_noise_std_radps: f64,
    /// §2.4: accelerometer white noise, 1-sigma per sample, m/s^2.
    pub accel_noise_std_mps2: f64,
    /// §2.4: residual accelerometer calibration error, 1-sigma, fraction of the measured value (0.265 %).
    pub accel_scale_error_std: f64,
    /// §2.4: residual gyroscope calibration error, 1-sigma, fraction of the measured value (1 %).
    pub gyro_scale_error_std: f64,
    /// Accelerometer error that grows with the foot's own acceleration (the specific force less gravity, per
    /// body axis): heel-strike shock, vibration, mounting flex, nonlinearity. 1-sigma, fraction of that
    /// acceleration; a still foot gets none. It enters the horizontal velocity channels only (the height keeps
    /// its tight prior). Not in the paper: 0.04, fitted on the pyshoe-vicon walking trials and graded on the
    /// rest (docs/RESULTS.md); 0 turns it off.
    pub accel_motion_error_std: f64,
    /// Gyro bias random walk, 1-sigma per sqrt(s), rad/s/sqrt(s). Not in the paper.
    pub gyro_bias_walk_std: f64,
    /// The gyro bias's initial uncertainty as the reported covariance takes it, 1-sigma, deg/s: the honest
    /// prior, where `init_gyro_bias_std_dps` is the gain's ([`crate::estimator::ins::consider`]). Below the gain's,
    /// the gain's is used.
    pub consider_gyro_bias_std_dps: f64,
    /// The gyro bias's random walk as the reported covariance takes it, 1-sigma, rad/s per √s (the gain's is
    /// `gyro_bias_walk_std`; below it, that is used).
    pub consider_gyro_bias_walk_std: f64,
    /// The stride length's scale error as the reported covariance takes it, 1-sigma, fraction of the length
    /// (0.025 = 2.5 %): a walk whose every stride is off by this fraction is off by it along its whole
    /// horizontal displacement from the start, so the reported position covariance gains σ² d dᵀ
    /// ([`crate::estimator::ins::consider::stride_scale_cov_m2`]). The gain and every estimate keep their own.
    /// Not in the paper: the RMS of our stride length over Vicon's, less 1, on the pyshoe-vicon walking trials
    /// (docs/RESULTS.md); 0 turns it off.
    pub consider_stride_scale_std: f64,
    /// Accelerometer bias random walk, 1-sigma per sqrt(s), m/s^2/sqrt(s). Not in the paper.
    pub accel_bias_walk_std: f64,
    /// Apply the zero-velocity update at all (§2.4). Off only to see what it does: the strapdown integration
    /// alone drifts by metres within seconds.
    pub zupt_enabled: bool,
    /// §2.4: ZUPT measurement noise, variance per axis, (m/s)^2 (R = 0.01 I).
    pub zupt_velocity_var_m2ps2: f64,
    /// Eq. 7: HDR applies when |Δψ| between successive footsteps is at most this, deg.
    pub hdr_threshold_deg: f64,
    /// §2.4: HDR measurement noise, variance, rad^2 (the fourth diagonal of R = 0.01 I).
    pub hdr_yaw_var_rad2: f64,
    /// Apply HDR at all.
    pub hdr_enabled: bool,
    /// Heuristic Drift Elimination (not in the paper; off by default): straight strides near a building's
    /// dominant directions are pulled onto them ([`crate::estimator::aiding::hde`]).
    pub hde_enabled: bool,
    /// HDE: the dominant directions repeat every this, deg (90: a rectangular grid of corridors).
    pub hde_spacing_deg: f64,
    /// HDE: one dominant direction in the nav frame (x = 0°, counter-clockwise), deg. `null`: learned from the
    /// walk's first `hde_learn_strides` straight strides (their mean direction modulo the spacing).
    pub hde_base_deg: Option<f64>,
    /// HDE: straight strides averaged for the dominant direction when `hde_base_deg` is `null`.
    pub hde_learn_strides: usize,
    /// HDE: a straight stride within this of a dominant direction is taken to follow it, deg.
    pub hde_threshold_deg: f64,
    /// HDE: a stride is straight when its direction is within this of the previous stride's, deg.
    pub hde_straight_deg: f64,
    /// HDE: strides shorter than this (shuffling, turning on the spot) are neither straight nor used, m.
    pub hde_min_stride_m: f64,
    /// HDE: measurement noise of the heading against the dominant direction, variance, rad^2 (4e-4 = (1.15°)²; chosen on the real walks, docs/RESULTS.md).
    pub hde_yaw_var_rad2: f64,
    /// Level-floor hold (not in the paper): during a stance within `level_threshold_m` of the height of the
    /// floor the foot stands on, each ZUPT also measures the height as that floor's. A footstep further away (a
    /// stair) sets the new floor. Turn it off on ramps.
    pub level_enabled: bool,
    /// The level-floor hold applies when the stance height differs from the floor height by at most this, m;
    /// a footstep further away sets the new floor height. A stair's riser (0.15-0.2 m) is above it.
    pub level_threshold_m: f64,
    /// Level-floor hold measurement noise, variance of one update standing for one stance sample, m^2
    /// (scaled like the ZUPT's R, see `zupt_max_rate_hz`).
    pub level_height_var_m2: f64,
    /// The footstep right after a stance that began moving (`moving_stance_speed_mps`) sets a new floor only if
    /// the foot stood: its stance's detector statistic (log10 T, SHOE and adaptive detectors) went at least this
    /// far under the threshold, decades. On the pyshoe stairs a standing foot goes 2.5–3 decades under, a foot
    /// moved through a stair at a steady speed at most 0.7. 0 = any stance.
    pub level_floor_min_depth_decades: f64,
    /// Initial roll and pitch uncertainty, 1-sigma, deg.
    pub init_tilt_std_deg: f64,
    /// Initial yaw uncertainty, 1-sigma, deg (heading is defined by the start, so small).
    pub init_yaw_std_deg: f64,
    /// Initial gyro bias uncertainty, 1-sigma, deg/s. Tight by default: on the real walks in `../shared/data`
    /// looser bias priors let stance-phase motion leak into the bias and the heading drifts (docs/ALGORITHMS.md).
    pub init_gyro_bias_std_dps: f64,
    /// Initial accelerometer bias uncertainty, 1-sigma, m/s^2.
    pub init_accel_bias_std_mps2: f64,
    /// Initial velocity uncertainty, 1-sigma, m/s.
    pub init_velocity_std_mps: f64,
    /// Time at the start averaged for the initial attitude (from gravity) and gyro bias, s.
    pub init_duration_s: f64,
    /// Take the initial gyro bias from the rest at the start: the mean angular rate of the initial window, when
    /// that window is still (see `init_still_gyro_std_dps`). On by default: on the shared recordings it applies
    /// to gdins 31 alone (0.308 -> 0.219 m) and leaves every other figure as it was (docs/RESULTS.md).
    pub init_gyro_bias_from_rest: bool,
    /// The initial window is still, for `init_gyro_bias_from_rest`, when each gyro axis scatters by at most this,
    /// 1-sigma, deg/s. A start that sways or shifts is not a bias measurement. Set it just above the gyro's
    /// noise at rest (a MEMS gyro like the ITG-3200 scatters by about 0.3 deg/s per sample).
    pub init_still_gyro_std_dps: f64,
    /// The initial window is at rest (its mean specific force is gravity, and it sets the initial attitude) when
    /// |ω| stays under this, deg/s (the paper's 20 °/s stance rule, §2.3).
    pub init_rest_gyro_max_dps: f64,
    /// ... and its mean |a| is within this fraction of g (0.05 = 5 %).
    pub init_rest_accel_tolerance: f64,
    /// Noise from the data (off by default, docs/RESULTS.md): when the start is at rest, the gyro and
    /// accelerometer white noise in Q are at least the sensor's there, from the Allan variance of 8-sample
    /// blocks (up to 10 times the settings above, which stay the floor).
    pub noise_from_rest: bool,
    /// ZARU, the zero angular rate update (not in the paper; off by default): in stance the gyro reads its bias
    /// ([`crate::estimator::aiding::zaru`]).
    pub zaru_enabled: bool,
    /// ZARU measurement noise, variance per axis of one stance sample's rate, (rad/s)^2 (scaled like the
    /// ZUPT's R, see `zupt_max_rate_hz`); it includes the foot's own roll in stance, so well above the
    /// gyro's white noise. 1e-4 = (0.57 deg/s)^2.
    pub zaru_rate_var_rad2ps2: f64,
    /// Repair clipped gyro runs before the INS and the stance detector use them
    /// ([`crate::estimator::saturation`]): a running swing exceeds many gyros' range.
    pub gyro_desaturate: bool,
    /// The gyro's range, deg/s: |ω| at this is clipped. 0 = inferred, the largest |ω| on the axis so far.
    pub gyro_range_dps: f64,
    /// An inferred range below this is not a saturation (a slow walk's peak), deg/s.
    pub gyro_saturation_min_dps: f64,
    /// Samples without a measurement whose transitions are multiplied before P is propagated once
    /// (1 = propagate at every sample). Not in the paper: a speed setting, see `ErrorStateEkf::predict`.
    pub covariance_window_samples: usize,
    /// Highest rate of ZUPT updates, Hz. At higher sample rates every n-th stance sample carries the ZUPT, with
    /// R / n, which is what n per-sample ZUPTs of a still foot amount to; 0 = a ZUPT at every stance sample, as
    /// in the paper. Not in the paper: a speed setting (docs/ALGORITHMS.md).
    pub zupt_max_rate_hz: f64,
    /// While the filter's speed in a stance is above this, m/s, every stance sample carries its ZUPT, whatever
    /// `zupt_max_rate_hz` says: a running foot lands with the swing's velocity error (1–1.7 m/s on the
    /// pyshoe-vicon running trials) and stands for 100–200 ms, so waiting for the n-th sample integrates that
    /// error through half its stance. A walking foot lands under 0.3 m/s and is left to the rate. 0 = off.
    /// Not in the paper (docs/ALGORITHMS.md).
    pub zupt_every_sample_above_mps: f64,
    /// A stance that begins with the filter faster than this and without slowing into it is a foot still moving
    /// (a steady stair descent): its ZUPTs and level hold wait until the speed falls to this, m/s; 0 = off
    /// ([`crate::estimator::stance::moving`]). Not in the paper.
    pub moving_stance_speed_mps: f64,
    /// Above this speed at a stance's start the filter is wrong, not the foot moving: the stance is not held
    /// back, m/s.
    pub moving_stance_max_speed_mps: f64,
    /// Gaps in the data up to this are bridged, one step per lost sample interval with the samples interpolated
    /// between the ones either side; longer steps are capped to it, s.
    pub max_dt_s: f64,
    /// A gap in the data longer than this is not integrated: the filter restarts its velocity at rest and grows
    /// the position's uncertainty by what a walker could cover in it (`ErrorStateEkf::restart_after_gap`), s.
    pub gap_restart_s: f64,
    /// Local gravity magnitude, m/s^2.
    pub gravity_mps2: f64,
}

impl Default for EkfSettings {
    fn default() -> Self {
        Self {
            gyro_noise_std_radps: 8.15e-4,
            accel_noise_std_mps2: 0.0381,
            accel_scale_error_std: 0.00265,
            gyro_scale_error_std: 0.01,
            accel_motion_error_std: 0.04,
            gyro_bias_walk_std: 1.0e-6,
            consider_gyro_bias_std_dps: 0.3,
            consider_gyro_bias_walk_std: 0.0,
            consider_stride_scale_std: 0.025,
            accel_bias_walk_std: 1.0e-6,
            zupt_velocity_var_m2ps2: 0.01,
            hdr_threshold_deg: 5.0,
            hdr_yaw_var_rad2: 0.01,
            hdr_enabled: true,
            zupt_enabled: true,
            hde_enabled: false,
            hde_spacing_deg: 90.0,
            hde_base_deg: None,
            hde_learn_strides: 5,
            hde_threshold_deg: 10.0,
            hde_straight_deg: 5.0,
            hde_min_stride_m: 0.3,
            hde_yaw_var_rad2: 4e-4,
            level_enabled: true,
            level_threshold_m: 0.1,
            level_height_var_m2: 1e-4,
            level_floor_min_depth_decades: 1.5,
            init_tilt_std_deg: 1.0,
            init_yaw_std_deg: 0.1,
            init_gyro_bias_std_dps: 0.001,
            init_accel_bias_std_mps2: 0.001,
            init_velocity_std_mps: 0.01,
            init_duration_s: 0.5,
            init_gyro_bias_from_rest: true,
            init_still_gyro_std_dps: 0.15,
            init_rest_gyro_max_dps: 20.0,
            init_rest_accel_tolerance: 0.05,
            noise_from_rest: false,
            zaru_enabled: false,
            zaru_rate_var_rad2ps2: 1e-4,
            gyro_desaturate: true,
            gyro_range_dps: 0.0,
            gyro_saturation_min_dps: 200.0,
            covariance_window_samples: 16,
            zupt_max_rate_hz: 12.5,
            zupt_every_sample_above_mps: 0.5,
            moving_stance_speed_mps: 0.3,
            moving_stance_max_speed_mps: 1.5,
            max_dt_s: 0.1,
            gap_restart_s: 1.0,
            gravity_mps2: 9.80665,
        }
    }
}

impl EkfSettings {
    /// Check every number, naming the setting that is wrong.
    pub fn validate(&self) -> crate::Result<()> {
        let positive = [
            ("ekf.gyro_noise_std_radps", self.gyro_noise_std_radps),
            ("ekf.accel_noise_std_mps2", self.accel_noise_std_mps2),
            ("ekf.zupt_velocity_var_m2ps2", self.zupt_velocity_var_m2ps2),
            ("ekf.hdr_yaw_var_rad2", self.hdr_yaw_var_rad2),
            ("ekf.level_height_var_m2", self.level_height_var_m2),
            ("ekf.init_tilt_std_deg", self.init_tilt_std_deg),
            ("ekf.init_yaw_std_deg", self.init_yaw_std_deg),
            ("ekf.init_gyro_bias_std_dps", self.init_gyro_bias_std_dps),
            (
                "ekf.init_accel_bias_std_mps2",
                self.init_accel_bias_std_mps2,
            ),
            ("ekf.init_velocity_std_mps", self.init_velocity_std_mps),
            ("ekf.max_dt_s", self.max_dt_s),
            ("ekf.gap_restart_s", self.gap_restart_s),
            ("ekf.init_still_gyro_std_dps", self.init_still_gyro_std_dps),
            ("ekf.gravity_mps2", self.gravity_mps2),
            ("ekf.init_rest_gyro_max_dps", self.init_rest_gyro_max_dps),
            (
                "ekf.init_rest_accel_tolerance",
                self.init_rest_accel_tolerance,
            ),
            ("ekf.zaru_rate_var_rad2ps2", self.zaru_rate_var_rad2ps2),
            ("ekf.gyro_saturation_min_dps", self.gyro_saturation_min_dps),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(setting(name, format!("must be a positive number, got {v}")));
            }
        }
        let non_negative = [
            ("ekf.accel_scale_error_std", self.accel_scale_error_std),
            ("ekf.gyro_scale_error_std", self.gyro_scale_error_std),
            ("ekf.accel_motion_error_std", self.accel_motion_error_std),
            ("ekf.gyro_bias_walk_std", self.gyro_bias_walk_std),
            (
                "ekf.consider_gyro_bias_std_dps",
                self.consider_gyro_bias_std_dps,
            ),
            (
                "ekf.consider_gyro_bias_walk_std",
                self.consider_gyro_bias_walk_std,
            ),
            (
                "ekf.consider_stride_scale_std",
                self.consider_stride_scale_std,
            ),
            ("ekf.accel_bias_walk_std", self.accel_bias_walk_std),
            ("ekf.hdr_threshold_deg", self.hdr_threshold_deg),
            ("ekf.level_threshold_m", self.level_threshold_m),
            (
                "ekf.level_floor_min_depth_decades",
                self.level_floor_min_depth_decades,
            ),
            ("ekf.zupt_max_rate_hz", self.zupt_max_rate_hz),
            (
                "ekf.zupt_every_sample_above_mps",
                self.zupt_every_sample_above_mps,
            ),
            ("ekf.moving_stance_speed_mps", self.moving_stance_speed_mps),
            (
                "ekf.moving_stance_max_speed_mps",
                self.moving_stance_max_speed_mps,
            ),
            ("ekf.init_duration_s", self.init_duration_s),
            ("ekf.gyro_range_dps", self.gyro_range_dps),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(setting(name, format!("must be zero or positive, got {v}")));
            }
        }
        validate_hde(self)
    }
}

/// Check the HDE settings (`ekf.hde_*`), naming the one that is wrong.
fn validate_hde(s: &EkfSettings) -> crate::Result<()> {
    for (name, v) in [
        ("ekf.hde_spacing_deg", s.hde_spacing_deg),
        ("ekf.hde_threshold_deg", s.hde_threshold_deg),
        ("ekf.hde_straight_deg", s.hde_straight_deg),
        ("ekf.hde_min_stride_m", s.hde_min_stride_m),
        ("ekf.hde_yaw_var_rad2", s.hde_yaw_var_rad2),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(setting(name, format!("must be a positive number, got {v}")));
        }
    }
    if s.hde_spacing_deg > 360.0 {
        return Err(setting(
            "ekf.hde_spacing_deg",
            format!("must be at most 360, got {}", s.hde_spacing_deg),
        ));
    }
    if s.hde_threshold_deg >= s.hde_spacing_deg / 2.0 {
        return Err(setting(
            "ekf.hde_threshold_deg",
            format!(
                "must be below half of hde_spacing_deg ({}), got {}",
                s.hde_spacing_deg / 2.0,
                s.hde_threshold_deg
            ),
        ));
    }
    if s.hde_learn_strides == 0 {
        return Err(setting("ekf.hde_learn_strides", "must be at least 1"));
    }
    if s.hde_base_deg.is_some_and(|b| !b.is_finite()) {
        return Err(setting("ekf.hde_base_deg", "must be a number or null"));
    }
    Ok(())
}

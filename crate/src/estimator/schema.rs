//! The settings' schema: for every tracker setting its path, label, unit, range and help, in one place. The
//! page's settings panel is generated from it (wasm `settingsSchema`), and a test holds it to the settings'
//! JSON and to their checks (`validate`), so a new setting cannot go undescribed.
use serde::Serialize;

/// One setting as a person sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SettingInfo {
    /// Dotted path in the settings JSON, e.g. `ekf.zupt_velocity_var_m2ps2`.
    pub path: &'static str,
    /// Short label.
    pub label: &'static str,
    /// Unit as shown ("" for none, `fraction`, `samples`, ...); the help says whether a number is a sigma or
    /// a variance.
    pub unit: &'static str,
    /// Lowest accepted value, if any.
    pub min: Option<f64>,
    /// Whether `min` itself is refused.
    pub min_exclusive: bool,
    /// Highest accepted value, if any.
    pub max: Option<f64>,
    /// Whether `max` itself is refused.
    pub max_exclusive: bool,
    /// The accepted words, for a setting that is a choice.
    pub choices: &'static [&'static str],
    /// What it does, in a line.
    pub help: &'static str,
}

/// The groups of the settings JSON, with their titles.
pub const TRACKER_SETTING_GROUPS: &[(&str, &str)] = &[
    ("stance", "Stance detection (§2.3)"),
    ("ekf", "Filter: noise, updates and start (§2.2–2.4)"),
];

/// Every setting of [`crate::estimator::TrackerSettings`], in the order the page shows them. Cross-setting rules
/// (a lower bound below its upper bound) are `validate`'s alone.
pub const TRACKER_SETTINGS: &[SettingInfo] = &[
    SettingInfo {
        path: "stance.detector",
        label: "Detector",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &["adaptive", "shoe", "paper"],
        help: "adaptive: SHOE with a threshold that follows the gait (default, works from slow to fast walking); shoe: SHOE with a fixed threshold; paper: the three fixed conditions of §2.3.",
    },
    SettingInfo {
        path: "stance.accel_min_mps2",
        label: "|a| lower bound",
        unit: "m/s²",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "Paper detector (Eq. 9): in stance the specific force is at least this.",
    },
    SettingInfo {
        path: "stance.accel_max_mps2",
        label: "|a| upper bound",
        unit: "m/s²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "Paper detector (Eq. 9): in stance the specific force is at most this.",
    },
    SettingInfo {
        path: "stance.gyro_max_dps",
        label: "|ω| bound",
        unit: "deg/s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(2000.0),
        max_exclusive: false,
        choices: &[],
        help: "Paper detector (§2.3): in stance the angular rate stays below this.",
    },
    SettingInfo {
        path: "stance.proximity_factor",
        label: "Proximity factor",
        unit: "",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "Paper detector (Eq. 8): the toe/heel range is at most this times the range at rest, when the board has proximity sensors.",
    },
    SettingInfo {
        path: "stance.proximity_init_s",
        label: "Proximity rest time",
        unit: "s",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(60.0),
        max_exclusive: false,
        choices: &[],
        help: "The range at rest is averaged over this long at the start.",
    },
    SettingInfo {
        path: "stance.window_s",
        label: "SHOE window",
        unit: "s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(2.0),
        max_exclusive: false,
        choices: &[],
        help: "Length of the SHOE test window.",
    },
    SettingInfo {
        path: "stance.shoe_accel_std_mps2",
        label: "SHOE accel noise σ",
        unit: "m/s²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "1-sigma accelerometer noise that weights the specific-force term.",
    },
    SettingInfo {
        path: "stance.shoe_gyro_std_dps",
        label: "SHOE gyro noise σ",
        unit: "deg/s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "1-sigma gyroscope noise that weights the angular-rate term.",
    },
    SettingInfo {
        path: "stance.shoe_threshold",
        label: "SHOE threshold γ",
        unit: "",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(1e12),
        max_exclusive: false,
        choices: &[],
        help: "Fixed threshold on the SHOE statistic T (shoe detector).",
    },
    SettingInfo {
        path: "stance.adaptive_fraction",
        label: "Adaptive fraction",
        unit: "",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(1.0),
        max_exclusive: true,
        choices: &[],
        help: "Adaptive detector: the threshold sits this far from the stance floor to the swing peak of log10 T (0 to 1).",
    },
    SettingInfo {
        path: "stance.adaptive_memory_s",
        label: "Adaptive memory",
        unit: "s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(60.0),
        max_exclusive: false,
        choices: &[],
        help: "How long the floor and peak trackers remember (about two strides).",
    },
    SettingInfo {
        path: "stance.adaptive_min_threshold",
        label: "Adaptive lowest γ",
        unit: "",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(1e12),
        max_exclusive: false,
        choices: &[],
        help: "The adaptive threshold never goes below this, so quiet standing stays stance.",
    },
    SettingInfo {
        path: "stance.adaptive_max_threshold",
        label: "Adaptive highest γ",
        unit: "",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(1e12),
        max_exclusive: false,
        choices: &[],
        help: "The adaptive threshold never goes above this, so a swing is never stance.",
    },
    SettingInfo {
        path: "stance.adaptive_rest_s",
        label: "Rest",
        unit: "s",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(60.0),
        max_exclusive: false,
        choices: &[],
        help: "Adaptive detector: a stance longer than this is a rest; when it ends the floor is learnt again from the gait (0 = never).",
    },
    SettingInfo {
        path: "stance.min_stance_s",
        label: "Shortest stance",
        unit: "s",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(5.0),
        max_exclusive: false,
        choices: &[],
        help: "Stance runs shorter than this are dropped as noise.",
    },
    SettingInfo {
        path: "stance.min_swing_s",
        label: "Shortest swing",
        unit: "s",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(5.0),
        max_exclusive: false,
        choices: &[],
        help: "Swings shorter than this between two stances are flicker and become stance.",
    },
    SettingInfo {
        path: "ekf.gyro_noise_std_radps",
        label: "Gyro noise σ",
        unit: "rad/s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(1.0),
        max_exclusive: false,
        choices: &[],
        help: "§2.4: gyroscope white noise, 1-sigma per sample.",
    },
    SettingInfo {
        path: "ekf.accel_noise_std_mps2",
        label: "Accel noise σ",
        unit: "m/s²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "§2.4: accelerometer white noise, 1-sigma per sample.",
    },
    SettingInfo {
        path: "ekf.accel_scale_error_std",
        label: "Accel calibration error σ",
        unit: "fraction",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(1.0),
        max_exclusive: false,
        choices: &[],
        help: "§2.4: residual accelerometer calibration error (0.265 %).",
    },
    SettingInfo {
        path: "ekf.gyro_scale_error_std",
        label: "Gyro calibration error σ",
        unit: "fraction",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(1.0),
        max_exclusive: false,
        choices: &[],
        help: "§2.4: residual gyroscope calibration error (1 %).",
    },
    SettingInfo {
        path: "ekf.gyro_bias_walk_std",
        label: "Gyro bias walk σ",
        unit: "rad/s/√s",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(1.0),
        max_exclusive: false,
        choices: &[],
        help: "Random walk of the gyro bias (not in the paper).",
    },
    SettingInfo {
        path: "ekf.accel_bias_walk_std",
        label: "Accel bias walk σ",
        unit: "m/s²/√s",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "Random walk of the accelerometer bias (not in the paper).",
    },
    SettingInfo {
        path: "ekf.zupt_velocity_var_m2ps2",
        label: "ZUPT noise (variance)",
        unit: "(m/s)²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "§2.4: R of the zero-velocity update, per axis (R = 0.01 I).",
    },
    SettingInfo {
        path: "ekf.zupt_enabled",
        label: "ZUPT on",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &[],
        help: "§2.4: in stance the foot's velocity is measured as zero. Off, the strapdown integration alone drifts by metres within seconds (for teaching).",
    },
    SettingInfo {
        path: "ekf.hdr_enabled",
        label: "HDR on",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &[],
        help: "Heuristic drift reduction (Eq. 7): nearly equal headings of successive footsteps are taken as drift.",
    },
    SettingInfo {
        path: "ekf.hdr_threshold_deg",
        label: "HDR threshold",
        unit: "deg",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(180.0),
        max_exclusive: false,
        choices: &[],
        help: "Eq. 7: a heading change up to this between footsteps counts as drift.",
    },
    SettingInfo {
        path: "ekf.hdr_yaw_var_rad2",
        label: "HDR noise (variance)",
        unit: "rad²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "§2.4: R of the HDR update (the fourth diagonal of R = 0.01 I).",
    },
    SettingInfo {
        path: "ekf.hde_enabled",
        label: "HDE on",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &[],
        help: "Not in the paper, off by default: Heuristic Drift Elimination. Straight strides close to a building's dominant directions (corridors 90° apart) are pulled onto them. For walks in buildings.",
    },
    SettingInfo {
        path: "ekf.hde_spacing_deg",
        label: "HDE grid spacing",
        unit: "deg",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(360.0),
        max_exclusive: false,
        choices: &[],
        help: "The dominant directions repeat every this (90: a rectangular grid of corridors).",
    },
    SettingInfo {
        path: "ekf.hde_base_deg",
        label: "HDE grid direction",
        unit: "deg",
        min: Some(-360.0),
        min_exclusive: false,
        max: Some(360.0),
        max_exclusive: false,
        choices: &[],
        help: "One dominant direction in the track's frame (x = 0°, counter-clockwise). Empty: learnt from the first straight strides.",
    },
    SettingInfo {
        path: "ekf.hde_learn_strides",
        label: "HDE strides learnt",
        unit: "strides",
        min: Some(1.0),
        min_exclusive: false,
        max: Some(1000.0),
        max_exclusive: false,
        choices: &[],
        help: "Straight strides averaged for the grid direction when it is left empty.",
    },
    SettingInfo {
        path: "ekf.hde_threshold_deg",
        label: "HDE threshold",
        unit: "deg",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(180.0),
        max_exclusive: false,
        choices: &[],
        help: "A straight stride within this of a dominant direction is taken to follow it.",
    },
    SettingInfo {
        path: "ekf.hde_straight_deg",
        label: "HDE straight",
        unit: "deg",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(180.0),
        max_exclusive: false,
        choices: &[],
        help: "A stride is straight when its direction is within this of the previous stride's.",
    },
    SettingInfo {
        path: "ekf.hde_min_stride_m",
        label: "HDE shortest stride",
        unit: "m",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "Shorter strides (shuffling, turning on the spot) are neither straight nor used.",
    },
    SettingInfo {
        path: "ekf.hde_yaw_var_rad2",
        label: "HDE noise (variance)",
        unit: "rad²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "R of the HDE heading update.",
    },
    SettingInfo {
        path: "ekf.level_enabled",
        label: "Level floor on",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &[],
        help: "Not in the paper: a stance within the level threshold of the floor height is held at that height (HDR's rule, for height). Turn off on ramps.",
    },
    SettingInfo {
        path: "ekf.level_threshold_m",
        label: "Level threshold",
        unit: "m",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "A footstep further than this from the floor height is a stair or a slope and sets the new floor.",
    },
    SettingInfo {
        path: "ekf.level_height_var_m2",
        label: "Level noise (variance)",
        unit: "m²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "R of the level-floor update for one stance sample (scaled like the ZUPT's).",
    },
    SettingInfo {
        path: "ekf.init_tilt_std_deg",
        label: "Initial tilt σ",
        unit: "deg",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(180.0),
        max_exclusive: false,
        choices: &[],
        help: "Uncertainty of roll and pitch from gravity at rest.",
    },
    SettingInfo {
        path: "ekf.init_yaw_std_deg",
        label: "Initial yaw σ",
        unit: "deg",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(360.0),
        max_exclusive: false,
        choices: &[],
        help: "Uncertainty of the starting heading (the start defines it, so small).",
    },
    SettingInfo {
        path: "ekf.init_gyro_bias_std_dps",
        label: "Initial gyro bias σ",
        unit: "deg/s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "Tight by default: looser priors let stance motion leak into the bias.",
    },
    SettingInfo {
        path: "ekf.init_accel_bias_std_mps2",
        label: "Initial accel bias σ",
        unit: "m/s²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "Uncertainty of the accelerometer bias at the start.",
    },
    SettingInfo {
        path: "ekf.init_velocity_std_mps",
        label: "Initial velocity σ",
        unit: "m/s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "Uncertainty of the velocity at the start.",
    },
    SettingInfo {
        path: "ekf.init_duration_s",
        label: "Initial rest",
        unit: "s",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(60.0),
        max_exclusive: false,
        choices: &[],
        help: "Time at the start averaged for the initial attitude.",
    },
    SettingInfo {
        path: "ekf.init_gyro_bias_from_rest",
        label: "Gyro bias from rest",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &[],
        help: "Take the initial gyro bias from the rest at the start, when the start is still (below).",
    },
    SettingInfo {
        path: "ekf.init_still_gyro_std_dps",
        label: "Still start",
        unit: "deg/s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "The start counts as still when each gyro axis scatters by at most this (1-sigma). Set it just above your gyro's noise at rest (an ITG-3200 scatters by about 0.3 deg/s).",
    },
    SettingInfo {
        path: "ekf.init_rest_gyro_max_dps",
        label: "Rest: |ω| bound",
        unit: "deg/s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(2000.0),
        max_exclusive: false,
        choices: &[],
        help: "The start counts as at rest (and sets the initial attitude) while |ω| stays below this (the paper's 20 deg/s).",
    },
    SettingInfo {
        path: "ekf.init_rest_accel_tolerance",
        label: "Rest: |a| tolerance",
        unit: "fraction",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(1.0),
        max_exclusive: false,
        choices: &[],
        help: "The start counts as at rest only while its mean |a| is within this fraction of gravity (0.05 = 5 %).",
    },
    SettingInfo {
        path: "ekf.noise_from_rest",
        label: "Noise from the still start",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &[],
        help: "Off by default. When the recording starts at rest, the filter takes the sensor's noise as at least what it measures there, so a noisier sensor than the settings say is not trusted too much.",
    },
    SettingInfo {
        path: "ekf.zaru_enabled",
        label: "ZARU on",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &[],
        help: "Not in the paper, off by default: zero angular rate update. In stance the gyro reads its own bias, which the filter then estimates.",
    },
    SettingInfo {
        path: "ekf.zaru_rate_var_rad2ps2",
        label: "ZARU noise (variance)",
        unit: "(rad/s)²",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        max_exclusive: false,
        choices: &[],
        help: "R of the ZARU for one stance sample (scaled like the ZUPT's); it includes the foot's own roll in stance.",
    },
    SettingInfo {
        path: "ekf.gyro_desaturate",
        label: "Repair a clipped gyro",
        unit: "",
        min: None,
        min_exclusive: false,
        max: None,
        max_exclusive: false,
        choices: &[],
        help: "Where the gyro sat at its range (a running swing), a curve fitted to the samples either side replaces the clipped run, and the filter is told how unsure that is.",
    },
    SettingInfo {
        path: "ekf.gyro_range_dps",
        label: "Gyro range",
        unit: "°/s",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(10000.0),
        max_exclusive: false,
        choices: &[],
        help: "The gyro's full-scale range; 0 = found from the data (the largest rate on each axis).",
    },
    SettingInfo {
        path: "ekf.gyro_saturation_min_dps",
        label: "Smallest clipping range",
        unit: "°/s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(10000.0),
        max_exclusive: false,
        choices: &[],
        help: "With the range found from the data, a largest rate below this is a slow walk's peak, not a clipped gyro.",
    },
    SettingInfo {
        path: "ekf.covariance_window_samples",
        label: "Covariance window",
        unit: "samples",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(10000.0),
        max_exclusive: false,
        choices: &[],
        help: "Samples between covariance propagations when no update comes (a speed setting; 1 = every sample).",
    },
    SettingInfo {
        path: "ekf.zupt_max_rate_hz",
        label: "Highest ZUPT rate",
        unit: "Hz",
        min: Some(0.0),
        min_exclusive: false,
        max: Some(10000.0),
        max_exclusive: false,
        choices: &[],
        help: "A speed setting: above it every n-th stance sample carries the ZUPT with R/n (0 = every sample, as in the paper).",
    },
    SettingInfo {
        path: "ekf.max_dt_s",
        label: "Longest step",
        unit: "s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(10.0),
        max_exclusive: false,
        choices: &[],
        help: "Gaps in the data up to this are bridged, the lost samples interpolated; longer ones are capped to it.",
    },
    SettingInfo {
        path: "ekf.gap_restart_s",
        label: "Restart after a gap",
        unit: "s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(86400.0),
        max_exclusive: false,
        choices: &[],
        help: "A gap in the data longer than this is not integrated: velocity restarts at rest and the position's uncertainty grows by what a walker covers in it.",
    },
    SettingInfo {
        path: "ekf.gravity_mps2",
        label: "Gravity",
        unit: "m/s²",
        min: Some(9.7),
        min_exclusive: false,
        max: Some(9.9),
        max_exclusive: false,
        choices: &[],
        help: "Local gravity magnitude: 9.78 at the equator to 9.83 at the poles, at sea level.",
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::TrackerSettings;

    fn paths_of(v: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
        if let Some(m) = v.as_object() {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                if x.is_object() {
                    paths_of(x, &p, out);
                } else {
                    out.push(p);
                }
            }
        }
    }

    #[test]
    fn every_setting_is_described_once() {
        let mut json = Vec::new();
        paths_of(
            &serde_json::to_value(TrackerSettings::default()).unwrap(),
            "",
            &mut json,
        );
        let mut schema: Vec<String> = TRACKER_SETTINGS
            .iter()
            .map(|s| s.path.to_string())
            .collect();
        json.sort();
        schema.sort();
        assert_eq!(json, schema);
        assert!(TRACKER_SETTINGS
            .iter()
            .all(|s| !s.label.is_empty() && !s.help.is_empty()));
    }

    fn with(path: &str, v: f64) -> TrackerSettings {
        let mut json = serde_json::to_value(TrackerSettings::default()).unwrap();
        let (group, key) = path.split_once('.').unwrap();
        json[group][key] = if json[group][key].is_u64() {
            serde_json::json!(v as u64)
        } else {
            serde_json::json!(v)
        };
        serde_json::from_value(json).unwrap()
    }

    #[test]
    fn the_ranges_are_the_ones_validate_enforces() {
        assert!(TrackerSettings::default().validate().is_ok());
        for s in TRACKER_SETTINGS {
            let default = &serde_json::to_value(TrackerSettings::default()).unwrap()
                [s.path.split_once('.').unwrap().0][s.path.split_once('.').unwrap().1];
            if !default.is_number() {
                continue;
            }
            let integer = default.is_u64();
            for (bound, exclusive, outside) in [
                (s.min, s.min_exclusive, -1.0),
                (s.max, s.max_exclusive, 1.0),
            ] {
                let Some(b) = bound else { continue };
                let beyond = if exclusive { b } else { b + outside };
                if integer && beyond < 0.0 {
                    continue; // an unsigned setting cannot be given below 0
                }
                let e = with(s.path, beyond)
                    .validate()
                    .expect_err(s.path)
                    .to_string();
                assert!(e.contains(s.path), "{}: {e}", s.path);
            }
        }
    }
}

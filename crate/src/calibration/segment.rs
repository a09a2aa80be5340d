//! Automatic segmentation of a calibration session into static poses and the motions between them (§2.1).
//!
//! A sample is static when the moving variance of the accelerometer and of the gyroscope, over a centred window,
//! are both below `threshold_factor` times their noise floor. The floors are low percentiles of the same
//! variances over the whole session, so the threshold adapts to each sensor's noise (and the gyro bias does not
//! matter: it is a variance, not a magnitude).
use crate::error::setting;
use crate::Result;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Segmentation settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SegmentSettings {
    /// Moving-variance window, s.
    pub window_s: f64,
    /// Static when both variances are below this many times their noise floor.
    pub threshold_factor: f64,
    /// Percentile of the moving variances taken as the noise floor, 0–100.
    pub floor_percentile: f64,
    /// Shortest static pose, s.
    pub min_static_s: f64,
    /// Two poses are distinct orientations when their gravity directions differ by more than this, deg.
    pub distinct_angle_deg: f64,
}

impl Default for SegmentSettings {
    fn default() -> Self {
        Self {
            window_s: 0.5,
            threshold_factor: 9.0,
            floor_percentile: 10.0,
            min_static_s: 1.0,
            distinct_angle_deg: 15.0,
        }
    }
}

/// A static pose: a run of still samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticPose {
    /// First and last sample.
    pub first: usize,
    /// Last sample.
    pub last: usize,
    /// Mean raw specific force, m/s^2.
    pub mean_accel_mps2: [f64; 3],
    /// Mean raw angular rate, rad/s.
    pub mean_gyro_radps: [f64; 3],
    /// Index of the distinct orientation this pose belongs to.
    pub orientation: usize,
}

/// The motion between two consecutive static poses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Motion {
    /// First moving sample.
    pub first: usize,
    /// Last moving sample.
    pub last: usize,
    /// Poses before and after (indices into [`Segmentation::poses`]).
    pub from_pose: usize,
    /// Pose after.
    pub to_pose: usize,
}

/// The segmentation of one IMU's session.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segmentation {
    /// Static poses in time order.
    pub poses: Vec<StaticPose>,
    /// Motions between consecutive poses.
    pub motions: Vec<Motion>,
    /// Number of distinct orientations among the poses.
    pub distinct_orientations: usize,
    /// The per-sample static decision.
    pub is_static: Vec<bool>,
    /// Noise floors found: accelerometer variance (m/s^2)^2 and gyro variance (rad/s)^2, summed over axes.
    pub noise_floor: [f64; 2],
}

fn moving_variance(x: &[[f64; 3]], half: usize) -> Vec<f64> {
    let n = x.len();
    // Prefix sums of values and squares per axis.
    let mut s = vec![[0.0; 3]; n + 1];
    let mut q = vec![[0.0; 3]; n + 1];
    for i in 0..n {
        for a in 0..3 {
            s[i + 1][a] = s[i][a] + x[i][a];
            q[i + 1][a] = q[i][a] + x[i][a] * x[i][a];
        }
    }
    (0..n)
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
            let m = (hi - lo) as f64;
            (0..3)
                .map(|a| {
                    let mean = (s[hi][a] - s[lo][a]) / m;
                    ((q[hi][a] - q[lo][a]) / m - mean * mean).max(0.0)
                })
                .sum()
        })
        .collect()
}

fn percentile(v: &[f64], p: f64) -> f64 {
    let mut s: Vec<f64> = v.to_vec();
    s.sort_by(f64::total_cmp);
    let k = ((p / 100.0) * (s.len() - 1) as f64).round() as usize;
    s[k.min(s.len() - 1)]
}

/// Segment a session of raw samples at `rate_hz`.
pub fn segment(
    accel_mps2: &[[f64; 3]],
    gyro_radps: &[[f64; 3]],
    rate_hz: f64,
    settings: &SegmentSettings,
) -> Result<Segmentation> {
    let n = accel_mps2.len();
    let half = ((settings.window_s * rate_hz) / 2.0).round().max(1.0) as usize;
    if n < 4 * half + 2 {
        return Err(setting(
            "calibration.session",
            format!("the session has {n} samples; it needs several seconds of poses and rotations"),
        ));
    }
    let va = moving_variance(accel_mps2, half);
    let vg = moving_variance(gyro_radps, half);
    // A floor of exactly zero (quantised, perfectly still data) would make every sample moving.
    let fa = percentile(&va, settings.floor_percentile).max(1e-10);
    let fg = percentile(&vg, settings.floor_percentile).max(1e-12);
    let f = settings.threshold_factor;
    let is_static: Vec<bool> = (0..n).map(|i| va[i] < f * fa && vg[i] < f * fg).collect();
    let min_len = (settings.min_static_s * rate_hz).round() as usize;
    let mut poses: Vec<StaticPose> = Vec::new();
    let mut i = 0;
    while i < n {
        if !is_static[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && is_static[i] {
            i += 1;
        }
        // Drop the half-window at each end: the window blurs the edges of a pose.
        let (first, last) = (start + half, (i - 1).saturating_sub(half));
        if last > first && last - first + 1 >= min_len {
            let mut ma = Vector3::zeros();
            let mut mg = Vector3::zeros();
            for k in first..=last {
                ma += Vector3::from(accel_mps2[k]);
                mg += Vector3::from(gyro_radps[k]);
            }
            let m = (last - first + 1) as f64;
            poses.push(StaticPose {
                first,
                last,
                mean_accel_mps2: (ma / m).into(),
                mean_gyro_radps: (mg / m).into(),
                orientation: 0,
            });
        }
    }
    // Distinct orientations: greedy clustering of the gravity directions.
    let cos_distinct = settings.distinct_angle_deg.to_radians().cos();
    let mut centres: Vec<Vector3<f64>> = Vec::new();
    for p in &mut poses {
        let d = Vector3::from(p.mean_accel_mps2).normalize();
        match centres.iter().position(|c| c.dot(&d) > cos_distinct) {
            Some(k) => p.orientation = k,
            None => {
                p.orientation = centres.len();
                centres.push(d);
            }
        }
    }
    let motions = poses
        .windows(2)
        .enumerate()
        .map(|(k, w)| Motion {
            first: w[0].last + 1,
            last: w[1].first - 1,
            from_pose: k,
            to_pose: k + 1,
        })
        .collect();
    Ok(Segmentation {
        distinct_orientations: centres.len(),
        poses,
        motions,
        is_static,
        noise_floor: [fa, fg],
    })
}

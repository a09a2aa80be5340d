//! Toe and heel proximity (PSD) sensors: short-range infrared rangers aimed down from the sole's edge
//! (§2.3, C1). Range limits follow the Sharp GP2Y0A51SK0F class of sensor (2–15 cm).
use super::walker::FootPose;
use crate::error::setting;
use crate::Result;
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Proximity sensor settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProximityModel {
    /// Simulate the sensors at all.
    pub enabled: bool,
    /// Toe sensor position in the foot frame, m (x forward, z up from the IMU).
    pub toe_in_body_m: [f64; 3],
    /// Heel sensor position in the foot frame, m.
    pub heel_in_body_m: [f64; 3],
    /// Shortest range reported, m.
    pub min_range_m: f64,
    /// Longest range reported; beyond it the sensor reads this, m.
    pub max_range_m: f64,
    /// Range noise, 1-sigma, m.
    pub noise_std_m: f64,
}

impl Default for ProximityModel {
    fn default() -> Self {
        Self {
            enabled: true,
            toe_in_body_m: [0.15, 0.0, -0.015],
            heel_in_body_m: [-0.07, 0.0, -0.015],
            min_range_m: 0.02,
            max_range_m: 0.15,
            noise_std_m: 0.001,
        }
    }
}

impl ProximityModel {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        if !(self.min_range_m >= 0.0
            && self.max_range_m > self.min_range_m
            && self.max_range_m.is_finite())
        {
            return Err(setting(
                "sensors.proximity.max_range_m",
                "need 0 <= min_range_m < max_range_m",
            ));
        }
        if !(self.noise_std_m.is_finite() && self.noise_std_m >= 0.0) {
            return Err(setting(
                "sensors.proximity.noise_std_m",
                "must be zero or positive",
            ));
        }
        Ok(())
    }

    /// Range along the sensor's beam (the foot's −z axis) to the floor z = 0, clamped to the sensor's limits.
    fn range(&self, pose: &FootPose, mount_in_body: [f64; 3], noise: f64) -> f64 {
        let r = pose.nav_from_body.to_rotation_matrix();
        let origin = pose.pos_in_nav_m + r * Vector3::from(mount_in_body);
        let down = r * Vector3::new(0.0, 0.0, -1.0);
        let range = if down.z < -0.1 && origin.z > 0.0 {
            origin.z / -down.z
        } else {
            self.max_range_m
        };
        (range + noise).clamp(self.min_range_m, self.max_range_m)
    }

    /// Toe and heel ranges at one pose, m.
    pub fn measure(&self, pose: &FootPose, ideal: bool, rng: &mut impl Rng) -> (f64, f64) {
        let mut noise = || {
            if ideal {
                0.0
            } else {
                self.noise_std_m * rng.sample::<f64, _>(StandardNormal)
            }
        };
        let (a, b) = (noise(), noise());
        (
            self.range(pose, self.toe_in_body_m, a),
            self.range(pose, self.heel_in_body_m, b),
        )
    }
}

//! The calibration's settings (§2.1), with units; JSON, with the defaults for absent fields.
use super::segment::SegmentSettings;
use crate::error::setting;
use crate::Result;
use serde::{Deserialize, Serialize};

/// Calibration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationSettings {
    /// Segmentation.
    pub segment: SegmentSettings,
    /// Motions turning (∫|ω| dt) less than this are not used as rotations, deg.
    pub min_rotation_deg: f64,
    /// Rotations of at least `large_rotation_deg` needed for E_ω.
    pub min_rotations: usize,
    /// What counts as a large rotation, deg (the paper turns about 180°).
    pub large_rotation_deg: f64,
    /// Local gravity, m/s^2.
    pub gravity_mps2: f64,
    /// Distinct orientations needed for the triangular E_a (fewer, down to 6, gives a diagonal E_a).
    pub min_orientations_triangular: usize,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        Self {
            segment: SegmentSettings::default(),
            min_rotation_deg: 30.0,
            min_rotations: 3,
            large_rotation_deg: 90.0,
            gravity_mps2: 9.80665,
            min_orientations_triangular: 9,
        }
    }
}

impl CalibrationSettings {
    /// Check ranges; names the setting.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(setting(&format!("calibration.{name}"), "must be positive"))
            }
        };
        positive("segment.window_s", self.segment.window_s)?;
        positive("segment.threshold_factor", self.segment.threshold_factor)?;
        positive("segment.min_static_s", self.segment.min_static_s)?;
        positive(
            "segment.distinct_angle_deg",
            self.segment.distinct_angle_deg,
        )?;
        positive("min_rotation_deg", self.min_rotation_deg)?;
        positive("large_rotation_deg", self.large_rotation_deg)?;
        if !(0.0..=100.0).contains(&self.segment.floor_percentile) {
            return Err(setting(
                "calibration.segment.floor_percentile",
                "must be 0 to 100",
            ));
        }
        if !(9.7..=9.9).contains(&self.gravity_mps2) {
            return Err(setting(
                "calibration.gravity_mps2",
                "must be 9.7 to 9.9 m/s^2",
            ));
        }
        if self.min_rotations == 0 || !(6..=1000).contains(&self.min_orientations_triangular) {
            return Err(setting(
                "calibration.min_rotations",
                "min_rotations must be at least 1 and min_orientations_triangular at least 6",
            ));
        }
        Ok(())
    }
}

//! The HC-SR04 ranging model between the feet (§2.5, Figs. 1 and 2): one-way time of flight from a
//! transmitter on the right foot to each receiver on the left, the pulse start marked by the IR LEDs.
//! A receiver hears the pulse only when each transducer lies inside the other's beam cone.
use super::walker::FootPose;
use crate::error::setting;
use crate::recording::UltrasoundFrame;
use crate::systems::imu_us::{Transducer, UltrasoundGeometry};
use crate::Result;
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Ultrasound sensor settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UltrasoundModel {
    /// Simulate the ultrasound at all.
    pub enabled: bool,
    /// Geometry and propagation.
    pub geometry: UltrasoundGeometry,
    /// Time between pulses, s; the front and back transmitters alternate.
    pub frame_interval_s: f64,
    /// Range noise per receiver, 1-sigma, m (HC-SR04 resolution 3 mm).
    pub range_noise_std_m: f64,
    /// IR synchronisation jitter common to all receivers of a pulse, 1-sigma, µs.
    pub sync_jitter_std_us: f64,
    /// Chance that a receiver in line of sight still misses the pulse.
    pub dropout_probability: f64,
    /// Shortest and longest range the HC-SR04 reports, m (datasheet: 2 cm to 4 m).
    pub min_range_m: f64,
    /// Longest range, m.
    pub max_range_m: f64,
}

impl Default for UltrasoundModel {
    fn default() -> Self {
        Self {
            enabled: true,
            geometry: UltrasoundGeometry::default(),
            frame_interval_s: 0.025,
            range_noise_std_m: 0.003,
            sync_jitter_std_us: 5.0,
            dropout_probability: 0.05,
            min_range_m: 0.02,
            max_range_m: 4.0,
        }
    }
}

impl UltrasoundModel {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        self.geometry.validate("sensors.ultrasound.geometry")?;
        if !(self.frame_interval_s >= 0.005 && self.frame_interval_s <= 1.0) {
            return Err(setting(
                "sensors.ultrasound.frame_interval_s",
                "must be 0.005 to 1 s",
            ));
        }
        if !(0.0..=1.0).contains(&self.dropout_probability) {
            return Err(setting(
                "sensors.ultrasound.dropout_probability",
                "must be between 0 and 1",
            ));
        }
        for (name, v) in [
            ("range_noise_std_m", self.range_noise_std_m),
            ("sync_jitter_std_us", self.sync_jitter_std_us),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(setting(
                    &format!("sensors.ultrasound.{name}"),
                    "must be zero or positive",
                ));
            }
        }
        if !(self.min_range_m >= 0.0 && self.max_range_m > self.min_range_m) {
            return Err(setting(
                "sensors.ultrasound.max_range_m",
                "need 0 <= min_range_m < max_range_m",
            ));
        }
        Ok(())
    }
}

/// Position and pointing direction of a transducer in the nav frame.
pub fn transducer_in_nav(pose: &FootPose, t: &Transducer) -> (Vector3<f64>, Vector3<f64>) {
    let r = pose.nav_from_body.to_rotation_matrix();
    (
        pose.pos_in_nav_m + r * Vector3::from(t.pos_in_body_m),
        r * Vector3::from(t.direction_in_body()),
    )
}

/// True when `to` lies inside the cone of half-angle `half_angle_rad` around `dir` at `from`.
fn in_cone(from: &Vector3<f64>, dir: &Vector3<f64>, to: &Vector3<f64>, cos_half: f64) -> bool {
    let d = to - from;
    let n = d.norm();
    n > 0.0 && d.dot(dir) >= cos_half * n
}

/// The geometric range from transmitter `tx` on the right foot to every receiver on the left, m; `None` where
/// line of sight is lost (outside either cone or the sensor's range).
pub fn geometric_ranges(
    model: &UltrasoundModel,
    left: &FootPose,
    right: &FootPose,
    tx: u8,
) -> Vec<Option<f64>> {
    let geo = &model.geometry;
    let cos_half = geo.beam_half_angle_deg.to_radians().cos();
    let (tx_pos, tx_dir) = transducer_in_nav(right, geo.transmitter(tx));
    geo.receivers()
        .map(|rx| {
            let (rx_pos, rx_dir) = transducer_in_nav(left, rx);
            let range = (rx_pos - tx_pos).norm();
            let visible = in_cone(&tx_pos, &tx_dir, &rx_pos, cos_half)
                && in_cone(&rx_pos, &rx_dir, &tx_pos, cos_half)
                && range >= model.min_range_m
                && range <= model.max_range_m;
            visible.then_some(range)
        })
        .collect()
}

/// One pulse: time of flight per receiver, µs, with noise, jitter and dropouts unless `ideal`.
pub fn measure(
    model: &UltrasoundModel,
    time_s: f64,
    left: &FootPose,
    right: &FootPose,
    tx: u8,
    ideal: bool,
    rng: &mut impl Rng,
) -> UltrasoundFrame {
    let c = model.geometry.speed_of_sound_mps();
    let jitter_us = if ideal {
        0.0
    } else {
        model.sync_jitter_std_us * rng.sample::<f64, _>(StandardNormal)
    };
    let tof_us = geometric_ranges(model, left, right, tx)
        .into_iter()
        .map(|r| {
            let r = r?;
            if ideal {
                return Some(r / c * 1e6);
            }
            if rng.random::<f64>() < model.dropout_probability {
                return None;
            }
            let noisy = r + model.range_noise_std_m * rng.sample::<f64, _>(StandardNormal);
            // The HC-SR04 timer resolves 1 µs.
            Some((noisy / c * 1e6 + jitter_us).max(0.0).round())
        })
        .collect();
    UltrasoundFrame {
        time_s,
        transmitter: tx,
        tof_us,
    }
}

//! Where the HC-SR04 transducers sit on each foot (Fig. 1), in the foot (body) frame: x forward, y left, z up,
//! origin at the IMU.
//!
//! How Fig. 1 is read: five receivers pointing forward on the toe of the left foot and five pointing backward
//! on its heel, on the curve of the shoe so that they are not collinear (Eq. 12 needs two independent columns);
//! the right foot carries a forward and a backward transmitter. The receivers point 10° to the right and the
//! transmitters are toed in 20° toward the other foot, so that at a normal step (0.6–0.8 m, feet 0.18 m apart)
//! the other foot sits inside every cone. When the right leg leads (Fig. 1a) the back transmitter and the
//! forward receivers are active; when the left leg leads (Fig. 1b), the front transmitter and the backward
//! receivers.
use crate::error::setting;
use crate::Result;
use serde::{Deserialize, Serialize};

/// One transducer: position and pointing direction in the foot frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transducer {
    /// Position in the foot frame, m.
    pub pos_in_body_m: [f64; 3],
    /// Pointing direction as a yaw in the foot frame, deg (0 = forward, 90 = left, 180 = backward).
    pub yaw_in_body_deg: f64,
    /// Tilt of the pointing direction above the sole's plane, deg.
    #[serde(default)]
    pub elevation_deg: f64,
}

impl Transducer {
    const fn at(x: f64, y: f64, z: f64, yaw_deg: f64, elevation_deg: f64) -> Self {
        Self {
            pos_in_body_m: [x, y, z],
            yaw_in_body_deg: yaw_deg,
            elevation_deg,
        }
    }

    /// Unit pointing direction in the foot frame.
    pub fn direction_in_body(&self) -> [f64; 3] {
        let (sy, cy) = self.yaw_in_body_deg.to_radians().sin_cos();
        let (se, ce) = self.elevation_deg.to_radians().sin_cos();
        [ce * cy, ce * sy, se]
    }
}

/// The ultrasound geometry and the propagation settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UltrasoundGeometry {
    /// Receivers on the left foot pointing forward (Fig. 1a, red).
    pub forward_receivers: Vec<Transducer>,
    /// Receivers on the left foot pointing backward (Fig. 1b, blue).
    pub backward_receivers: Vec<Transducer>,
    /// Transmitter on the right foot pointing forward (id 0).
    pub front_transmitter: Transducer,
    /// Transmitter on the right foot pointing backward (id 1).
    pub back_transmitter: Transducer,
    /// Half-angle of the beam cone of transmitters and receivers, deg. The HC-SR04 datasheet gives a 15°
    /// "measuring angle" for echoes off a target; one-way reception at under 1.5 m works over a wider cone.
    pub beam_half_angle_deg: f64,
    /// Air temperature, °C; sets the speed of sound.
    pub temperature_c: f64,
}

/// Every transducer is tilted up by this much: in double support the rocking feet pitch the sole by 20–50°
/// (heel strike toe-up, push-off heel-up), which would otherwise aim the beams at the floor.
const ELEVATION_DEG: f64 = 20.0;

impl Default for UltrasoundGeometry {
    fn default() -> Self {
        // 1.5 cm above the floor (the IMU is 5 cm up), close to the heel and toe contact points about which the
        // feet rock in double support, so that the rocking moves them little.
        let h = -0.035;
        Self {
            forward_receivers: vec![
                Transducer::at(0.150, 0.050, h, -10.0, ELEVATION_DEG),
                Transducer::at(0.175, 0.028, h, -10.0, ELEVATION_DEG),
                Transducer::at(0.185, 0.000, h, -10.0, ELEVATION_DEG),
                Transducer::at(0.175, -0.028, h, -10.0, ELEVATION_DEG),
                Transducer::at(0.150, -0.050, h, -10.0, ELEVATION_DEG),
            ],
            backward_receivers: vec![
                Transducer::at(-0.075, 0.045, h, 190.0, ELEVATION_DEG),
                Transducer::at(-0.095, 0.025, h, 190.0, ELEVATION_DEG),
                Transducer::at(-0.105, 0.000, h, 190.0, ELEVATION_DEG),
                Transducer::at(-0.095, -0.025, h, 190.0, ELEVATION_DEG),
                Transducer::at(-0.075, -0.045, h, 190.0, ELEVATION_DEG),
            ],
            front_transmitter: Transducer::at(0.17, 0.0, h, 20.0, ELEVATION_DEG),
            back_transmitter: Transducer::at(-0.09, 0.0, h, 160.0, ELEVATION_DEG),
            beam_half_angle_deg: 30.0,
            temperature_c: 20.0,
        }
    }
}

impl UltrasoundGeometry {
    /// Speed of sound in dry air, m/s: c = 331.3 √(1 + T/273.15).
    pub fn speed_of_sound_mps(&self) -> f64 {
        331.3 * (1.0 + self.temperature_c / 273.15).sqrt()
    }

    /// All receivers, forward first: the receiver index used in ultrasound frames.
    pub fn receivers(&self) -> impl Iterator<Item = &Transducer> {
        self.forward_receivers
            .iter()
            .chain(self.backward_receivers.iter())
    }

    /// Transmitter by id (0 = front, 1 = back).
    pub fn transmitter(&self, id: u8) -> &Transducer {
        if id == 0 {
            &self.front_transmitter
        } else {
            &self.back_transmitter
        }
    }

    /// Check the settings.
    pub fn validate(&self, name: &str) -> Result<()> {
        if !(self.beam_half_angle_deg > 0.0 && self.beam_half_angle_deg <= 90.0) {
            return Err(setting(
                &format!("{name}.beam_half_angle_deg"),
                "must be in (0, 90] deg",
            ));
        }
        if !(-50.0..=60.0).contains(&self.temperature_c) {
            return Err(setting(
                &format!("{name}.temperature_c"),
                "must be between -50 and 60 °C",
            ));
        }
        let all = self
            .receivers()
            .chain([&self.front_transmitter, &self.back_transmitter]);
        for t in all {
            if t.pos_in_body_m.iter().any(|v| !v.is_finite()) || !t.yaw_in_body_deg.is_finite() {
                return Err(setting(
                    name,
                    "transducer positions and yaws must be finite",
                ));
            }
        }
        Ok(())
    }
}

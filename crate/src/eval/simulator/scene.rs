//! Scene files (JSON, `docs/SCENES.md`): the path walked, the walker, the sensors and the floor plan.
use super::imu::ImuModel;
use super::proximity::ProximityModel;
use super::ultrasound::UltrasoundModel;
use super::walker::WalkerSettings;
use crate::error::setting;
use crate::systems::iup::FloorPlan;
use crate::Result;
use serde::{Deserialize, Serialize};

/// Scene format version.
pub const SCENE_VERSION: u32 = 1;

/// A scene: everything needed to simulate one walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Format version (1).
    pub version: u32,
    /// Short name, used in file names and tables.
    pub name: String,
    /// One line for people.
    #[serde(default)]
    pub description: String,
    /// The path walked.
    pub path: PathSpec,
    /// Gait settings.
    #[serde(default)]
    pub walker: WalkerSettings,
    /// Sensor models.
    #[serde(default)]
    pub sensors: SensorSettings,
    /// Walls and landmarks (may be empty).
    #[serde(default)]
    pub map: FloorPlan,
    /// How the evaluation puts the estimate in the truth's frame (§3.1).
    #[serde(default)]
    pub alignment: Alignment,
}

/// How an estimate is put in the truth's frame before its errors are taken.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Alignment {
    /// The first footstep onto the truth's, and the first stride's direction onto the truth's: what a walk
    /// without motion capture allows (Type 2).
    #[default]
    FirstStride,
    /// The first footstep onto the truth's, and the sensor's heading there onto the foot's: §3.1's "the first
    /// footstep was used to align the IMU sensor frame with the Vicon coordinate system" (Type 1).
    SensorFrame,
}

/// The centre line as waypoints, in metres, in the map frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Waypoints; the walker rounds the corners by `walker.turn_radius_m`.
    pub waypoints: Vec<Waypoint>,
    /// Times round the loop (needs the last waypoint equal to the first when above 1).
    #[serde(default = "one")]
    pub laps: usize,
    /// Flights of stairs along the centre line (none: a level floor).
    #[serde(default)]
    pub stairs: Vec<StairFlight>,
}

/// A flight of stairs on the centre line: `risers` steps of `rise_m` each, `tread_m` deep, the first riser at
/// arc length `start_m`. After the flight the floor stays at its top (or bottom).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StairFlight {
    /// Arc length of the first riser along the centre line, m.
    pub start_m: f64,
    /// Number of risers.
    pub risers: usize,
    /// Height of one riser, m (negative: down).
    pub rise_m: f64,
    /// Depth of one tread, m.
    pub tread_m: f64,
}

impl PathSpec {
    /// Floor height at arc length `s_m` along the centre line, m (0 at the start).
    pub fn floor_height_m(&self, s_m: f64) -> f64 {
        self.stairs
            .iter()
            .map(|f| {
                let treads = ((s_m - f.start_m) / f.tread_m)
                    .ceil()
                    .clamp(0.0, f.risers as f64);
                treads * f.rise_m
            })
            .sum()
    }
}

fn one() -> usize {
    1
}

/// One waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Position, m.
    pub x_m: f64,
    /// Position, m.
    pub y_m: f64,
    /// Stand still here, feet together, for this long, s (0 = walk through).
    #[serde(default)]
    pub pause_s: f64,
}

/// Which sensors, and their models.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSettings {
    /// Perfect sensors: no noise, bias, scale error, quantisation, dropouts (for tests).
    pub ideal: bool,
    /// IMUs on the left foot (1 or 2; the seed hardware has 2).
    pub imu_count: usize,
    /// The IMU model; its unset fields come from the model `imu.model` names.
    #[serde(deserialize_with = "super::imu::deserialize_with_preset")]
    pub imu: ImuModel,
    /// Toe and heel proximity.
    pub proximity: ProximityModel,
    /// Ultrasound between the feet.
    pub ultrasound: UltrasoundModel,
    /// Gravity, m/s^2.
    pub gravity_mps2: f64,
}

impl Default for SensorSettings {
    fn default() -> Self {
        Self {
            ideal: false,
            imu_count: 2,
            imu: ImuModel::default(),
            proximity: ProximityModel::default(),
            ultrasound: UltrasoundModel::default(),
            gravity_mps2: 9.80665,
        }
    }
}

impl Scene {
    /// This scene with its IMU model replaced by `kind`'s (the rate and lever arm kept).
    pub fn with_imu_model(&self, kind: super::imu::ImuModelKind) -> Self {
        let mut s = self.clone();
        let old = &self.sensors.imu;
        s.sensors.imu = super::imu::ImuModel {
            sample_rate_hz: old.sample_rate_hz,
            lever_arm_m: old.lever_arm_m,
            output: old.output,
            ..super::imu::ImuModel::preset(kind)
        };
        s
    }

    /// Parse and check a scene file; errors name the file, line and column, or the setting.
    pub fn from_json(file: &str, text: &str) -> Result<Self> {
        let scene: Scene =
            serde_json::from_str(text).map_err(|e| crate::error::json_error(file, "scene", &e))?;
        scene.validate()?;
        Ok(scene)
    }

    /// Check every setting.
    pub fn validate(&self) -> Result<()> {
        if self.version != SCENE_VERSION {
            return Err(setting(
                "version",
                format!(
                    "scene version {} is not supported (expected {SCENE_VERSION})",
                    self.version
                ),
            ));
        }
        let wp = &self.path.waypoints;
        if wp.len() < 2 {
            return Err(setting("path.waypoints", "need at least two waypoints"));
        }
        for (i, w) in wp.iter().enumerate() {
            if !w.x_m.is_finite() || !w.y_m.is_finite() || !(0.0..=3600.0).contains(&w.pause_s) {
                return Err(setting(
                    &format!("path.waypoints[{i}]"),
                    "coordinates must be finite and pause_s between 0 and 3600 s",
                ));
            }
        }
        if !(1..=100).contains(&self.path.laps) {
            return Err(setting("path.laps", "must be 1 to 100"));
        }
        let (a, b) = (wp[0], wp[wp.len() - 1]);
        if self.path.laps > 1 && (a.x_m - b.x_m).hypot(a.y_m - b.y_m) > 1e-6 {
            return Err(setting(
                "path.laps",
                "more than one lap needs the last waypoint equal to the first",
            ));
        }
        for (i, f) in self.path.stairs.iter().enumerate() {
            let ok = f.start_m.is_finite()
                && f.start_m >= 0.0
                && (1..=200).contains(&f.risers)
                && f.rise_m.is_finite()
                && f.rise_m.abs() <= 0.25
                && f.tread_m.is_finite()
                && (0.2..=0.6).contains(&f.tread_m);
            if !ok {
                return Err(setting(
                    &format!("path.stairs[{i}]"),
                    "start_m must be >= 0, risers 1 to 200, |rise_m| at most 0.25 m and tread_m 0.2 to 0.6 m",
                ));
            }
        }
        self.walker.validate()?;
        let s = &self.sensors;
        if !(1..=2).contains(&s.imu_count) {
            return Err(setting("sensors.imu_count", "must be 1 or 2"));
        }
        if !(9.7..=9.9).contains(&s.gravity_mps2) {
            return Err(setting("sensors.gravity_mps2", "must be 9.7 to 9.9 m/s^2"));
        }
        s.imu.validate()?;
        s.proximity.validate()?;
        s.ultrasound.validate()?;
        self.map.validate("map")
    }

    /// The waypoints walked, laps unrolled: (x, y) and the pause at each.
    pub fn unrolled_waypoints(&self) -> Vec<([f64; 2], f64)> {
        let wp = &self.path.waypoints;
        let mut out: Vec<([f64; 2], f64)> = vec![([wp[0].x_m, wp[0].y_m], wp[0].pause_s)];
        for _ in 0..self.path.laps {
            out.extend(wp[1..].iter().map(|w| ([w.x_m, w.y_m], w.pause_s)));
        }
        out
    }
}

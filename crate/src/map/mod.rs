//! Floor plans: walls as line segments (doors are gaps) and landmarks, used by the simulator's scenes and by
//! the map-constrained particle filter of §2.6 ([`particles`]). Format: `docs/SCENES.md`.
pub mod particles;

use crate::error::setting;
use crate::Result;
use serde::{Deserialize, Serialize};

/// A floor plan in a local metric frame (x east, y north, metres).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FloorPlan {
    /// Walls as segments `[x1, y1, x2, y2]`, m. A door is a gap between two walls.
    pub walls: Vec<[f64; 4]>,
    /// Named points with known positions (room entries, U-turns), used for the maximum error (Table 3).
    pub landmarks: Vec<Landmark>,
}

/// A named point on the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Landmark {
    /// Label shown on the page and in tables.
    pub name: String,
    /// Position, m.
    pub x_m: f64,
    /// Position, m.
    pub y_m: f64,
}

impl FloorPlan {
    /// Check every coordinate is finite and no wall has zero length.
    pub fn validate(&self, name: &str) -> Result<()> {
        for (i, w) in self.walls.iter().enumerate() {
            if w.iter().any(|v| !v.is_finite()) {
                return Err(setting(
                    &format!("{name}.walls[{i}]"),
                    "coordinates must be finite",
                ));
            }
            if (w[0] - w[2]).hypot(w[1] - w[3]) < 1e-9 {
                return Err(setting(
                    &format!("{name}.walls[{i}]"),
                    "wall has zero length",
                ));
            }
        }
        for (i, l) in self.landmarks.iter().enumerate() {
            if !l.x_m.is_finite() || !l.y_m.is_finite() {
                return Err(setting(
                    &format!("{name}.landmarks[{i}]"),
                    "coordinates must be finite",
                ));
            }
        }
        Ok(())
    }
}

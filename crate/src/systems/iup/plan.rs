//! Floor plans: walls as line segments (doors are gaps) and landmarks, used by the simulator's scenes and by
//! the map-constrained particle filter of §2.6 ([`super::particles`]). Format: `docs/SCENES.md`.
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
    /// Where the walk starts, when known (the particle filter needs it).
    pub start: Option<StartPose>,
}

/// The start of a walk on the plan: the left foot's first stance and heading, with 1-sigma uncertainties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StartPose {
    /// Position, m.
    pub x_m: f64,
    /// Position, m.
    pub y_m: f64,
    /// Heading of the foot, deg, counter-clockwise from +x.
    pub heading_deg: f64,
    /// Position uncertainty, 1-sigma per axis, m.
    pub position_std_m: f64,
    /// Heading uncertainty, 1-sigma, deg.
    pub heading_std_deg: f64,
}

impl StartPose {
    /// Check the pose is finite and its spreads zero or positive; `name` labels errors.
    pub fn validate(&self, name: &str) -> Result<()> {
        if ![self.x_m, self.y_m, self.heading_deg]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(setting(name, "x_m, y_m and heading_deg must be finite"));
        }
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !(ok(self.position_std_m) && ok(self.heading_std_deg)) {
            return Err(setting(
                name,
                "position_std_m and heading_std_deg must be zero or positive",
            ));
        }
        Ok(())
    }
}

impl Default for StartPose {
    fn default() -> Self {
        Self {
            x_m: 0.0,
            y_m: 0.0,
            heading_deg: 0.0,
            position_std_m: 0.05,
            heading_std_deg: 2.0,
        }
    }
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

/// The largest coordinate of a plan, m (100 km).
pub const MAX_COORDINATE_M: f64 = 1e5;

impl FloorPlan {
    /// Check every coordinate is finite and within 100 km, and no wall has zero length.
    pub fn validate(&self, name: &str) -> Result<()> {
        for (i, w) in self.walls.iter().enumerate() {
            if w.iter().any(|v| !v.is_finite()) {
                return Err(setting(
                    &format!("{name}.walls[{i}]"),
                    "coordinates must be finite",
                ));
            }
            // A building fits in 100 km; a number past that is a unit slip (mm for m) or garbage.
            if let Some(v) = w.iter().find(|v| v.abs() > MAX_COORDINATE_M) {
                return Err(setting(
                    &format!("{name}.walls[{i}]"),
                    format!("coordinate {v:e} m is more than 100 km from the plan's origin: a unit slip (mm for m)?"),
                ));
            }
            if (w[0] - w[2]).hypot(w[1] - w[3]) < 1e-9 {
                return Err(setting(
                    &format!("{name}.walls[{i}]"),
                    "wall has zero length",
                ));
            }
        }
        if let Some(st) = &self.start {
            st.validate(&format!("{name}.start"))?;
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

impl FloorPlan {
    /// Read a floor plan from JSON (format: `docs/MAPS.md`); `name` labels errors.
    pub fn from_json(name: &str, text: &str) -> Result<Self> {
        let plan: FloorPlan = serde_json::from_str(text)
            .map_err(|e| crate::error::json_error(name, "floor plan", &e))?;
        plan.validate(name)?;
        Ok(plan)
    }

    /// Distance from `p` to the nearest wall, m (`None` without walls).
    pub fn nearest_wall_m(&self, p: [f64; 2]) -> Option<f64> {
        self.walls
            .iter()
            .map(|w| crate::math::point_segment_distance2(p, w))
            .reduce(f64::min)
            .map(f64::sqrt)
    }

    /// Bounding box of the walls [x_min, y_min, x_max, y_max], m (`None` without walls).
    pub fn bounds_m(&self) -> Option<[f64; 4]> {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for w in &self.walls {
            b = [
                b[0].min(w[0]).min(w[2]),
                b[1].min(w[1]).min(w[3]),
                b[2].max(w[0]).max(w[2]),
                b[3].max(w[1]).max(w[3]),
            ];
        }
        (!self.walls.is_empty()).then_some(b)
    }
}

/// A synthetic plan for benchmarks and tests: a 50 m × 50 m grid of rooms 2.5 m apart, 400 walls along x with
/// 0.5 m doors at x = 2.5 j and 100 walls along y in the first five rows (500 walls).
pub fn room_grid_500_walls() -> FloorPlan {
    let mut plan = FloorPlan::default();
    for i in 0..20 {
        for j in 0..20 {
            let (x, y) = (2.5 * j as f64 + 0.25, 2.5 * i as f64);
            plan.walls.push([x, y, x + 2.0, y]);
        }
    }
    for k in 0..100 {
        let (x, y) = (2.5 * (k % 20) as f64, 2.5 * (k / 20) as f64 + 0.25);
        plan.walls.push([x, y, x, y + 2.0]);
    }
    plan
}

/// A lap of [`room_grid_500_walls`] in 0.7 m steps: east along the corridor y = 16.25, north through the door
/// at (30, 17.5), west along y = 18.75, south through the door at (2.5, 17.5). Returns the start and the steps.
pub fn room_grid_lap() -> ([f64; 2], Vec<[f64; 2]>) {
    let corners: [[f64; 2]; 5] = [
        [2.5, 16.25],
        [30.0, 16.25],
        [30.0, 18.75],
        [2.5, 18.75],
        [2.5, 16.25],
    ];
    let mut steps = Vec::new();
    for w in corners.windows(2) {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        let n = (dx.hypot(dy) / 0.7).round() as usize;
        steps.extend(std::iter::repeat_n([dx / n as f64, dy / n as f64], n));
    }
    (corners[0], steps)
}

/// [`room_grid_lap`] as a walk of footsteps (the start first), with its start pose (1-sigma 0.1 m and 2°): the
/// whole IUP system's benchmark input.
pub fn room_grid_lap_walk() -> (StartPose, crate::estimator::Trajectory) {
    let (start, steps) = room_grid_lap();
    let mut xy = vec![start];
    for d in &steps {
        let p = *xy.last().expect("the start");
        xy.push([p[0] + d[0], p[1] + d[1]]);
    }
    let pose = StartPose {
        x_m: start[0],
        y_m: start[1],
        heading_deg: 0.0,
        position_std_m: 0.1,
        heading_std_deg: 2.0,
    };
    (pose, crate::estimator::Trajectory::from_footsteps(&xy))
}

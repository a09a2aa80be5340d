//! Text outputs shared by the CLI and the wasm API: trajectory and step CSVs with units in the header.
use crate::estimator::trajectory::{
    pos_std_m, roll_pitch_yaw_rad, Step, TrackSample, UpdateRecord,
};
use crate::estimator::Trajectory;
use std::fmt::Write;

/// Trajectory CSV, one row per sample, every column.
pub fn trajectory_csv(t: &Trajectory) -> String {
    let columns = TrajectoryColumns::default();
    let mut out = String::with_capacity(t.time_s.len() * 200);
    out.push_str(&columns.header());
    let mut f = Formatter::default();
    for i in 0..t.time_s.len() {
        columns.push_row(&mut out, &mut f, &t.sample(i));
    }
    out
}

/// The trajectory CSV's columns, in order: the key that names each (`footpath track --columns-out`) and its
/// header.
pub const TRAJECTORY_COLUMNS: [(&str, &str); 16] = [
    ("time", "time (s)"),
    ("x", "x (m)"),
    ("y", "y (m)"),
    ("z", "z (m)"),
    ("vx", "vx (m/s)"),
    ("vy", "vy (m/s)"),
    ("vz", "vz (m/s)"),
    ("roll", "roll (rad)"),
    ("pitch", "pitch (rad)"),
    ("yaw", "yaw (rad)"),
    ("stance", "stance"),
    ("statistic", "stance statistic"),
    ("threshold", "stance threshold"),
    ("sigma_x", "sigma x (m)"),
    ("sigma_y", "sigma y (m)"),
    ("sigma_z", "sigma z (m)"),
];

/// A choice of the trajectory CSV's columns (indices into [`TRAJECTORY_COLUMNS`], in the order written).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrajectoryColumns(Vec<usize>);

impl Default for TrajectoryColumns {
    /// Every column, in the standard order.
    fn default() -> Self {
        Self((0..TRAJECTORY_COLUMNS.len()).collect())
    }
}

impl TrajectoryColumns {
    /// Columns from their keys, comma-separated (`time,x,y,sigma_x`); `flag` names the input in errors.
    pub fn parse(flag: &str, keys: &str) -> crate::Result<Self> {
        let mut out = Vec::new();
        for key in keys.split(',').map(str::trim) {
            let Some(i) = TRAJECTORY_COLUMNS.iter().position(|(k, _)| *k == key) else {
                let valid: Vec<&str> = TRAJECTORY_COLUMNS.iter().map(|(k, _)| *k).collect();
                return Err(crate::Error::Flag {
                    flag: flag.into(),
                    message: format!(
                        "unknown column `{key}`; the columns are {}",
                        valid.join(", ")
                    ),
                });
            };
            if out.contains(&i) {
                return Err(crate::Error::Flag {
                    flag: flag.into(),
                    message: format!("column `{key}` is given twice"),
                });
            }
            out.push(i);
        }
        Ok(Self(out))
    }

    /// The header line for these columns.
    pub fn header(&self) -> String {
        let names: Vec<&str> = self.0.iter().map(|&i| TRAJECTORY_COLUMNS[i].1).collect();
        format!("{}\n", names.join(","))
    }

    /// The header names of these columns, in order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.0.iter().map(|&i| TRAJECTORY_COLUMNS[i].1)
    }

    /// Whether column `k` (in the order written) is the stance flag (0 or 1; every other column is a float).
    pub fn is_flag(&self, k: usize) -> bool {
        self.0[k] == 10
    }

    /// One sample's values of these columns, in order, to `put(k, value)`; the stance flag as 0 or 1.
    #[inline]
    pub fn for_each_value(&self, s: &TrackSample, mut put: impl FnMut(usize, f64)) {
        let wants = |from: usize, to: usize| self.0.iter().any(|&i| (from..to).contains(&i));
        let rpy = if wants(7, 10) {
            roll_pitch_yaw_rad(s.nav_from_body_wxyz)
        } else {
            [0.0; 3]
        };
        let sd = if wants(13, 16) {
            pos_std_m(s.pos_cov_xx_xy_yy_zz_m2)
        } else {
            [0.0; 3]
        };
        let (p, v) = (s.pos_in_nav_m, s.vel_in_nav_mps);
        for (k, &i) in self.0.iter().enumerate() {
            put(
                k,
                match i {
                    0 => s.time_s,
                    1..=3 => p[i - 1],
                    4..=6 => v[i - 4],
                    7..=9 => rpy[i - 7],
                    10 => f64::from(u8::from(s.stance.stance)),
                    11 => s.stance.statistic,
                    12 => s.stance.threshold,
                    _ => sd[i - 13],
                },
            )
        }
    }

    /// Append one sample's row with these columns.
    pub fn push_row(&self, out: &mut String, f: &mut Formatter, s: &TrackSample) {
        let last = self.0.len() - 1;
        self.for_each_value(s, |k, v| {
            let sep = if k == last { b'\n' } else { b',' };
            if self.is_flag(k) {
                f.int(out, v as u8, sep);
            } else {
                f.float(out, v, sep);
            }
        });
    }
}

/// Number formatting for the CSV outputs: floats as the shortest text that reads back to the same bits (zmij),
/// integers by itoa; no locale.
#[derive(Default)]
pub struct Formatter {
    int: itoa::Buffer,
    float: zmij::Buffer,
}

impl Formatter {
    /// `v` then `sep`; a non-finite value (never in a trajectory) as `NaN` or `inf`.
    #[inline]
    fn float(&mut self, out: &mut String, v: f64, sep: u8) {
        if v.is_finite() {
            out.push_str(self.float.format_finite(v));
        } else {
            out.push_str(&v.to_string());
        }
        out.push(char::from(sep));
    }

    #[inline]
    fn int(&mut self, out: &mut String, v: impl itoa::Integer, sep: u8) {
        out.push_str(self.int.format(v));
        out.push(char::from(sep));
    }

    fn step_row(&mut self, out: &mut String, s: &Step) {
        let p = s.pos_in_nav_m;
        self.int(out, s.number, b',');
        self.int(out, s.index, b',');
        for x in [s.time_s, p[0], p[1], p[2], s.heading_rad, s.length_m] {
            self.float(out, x, b',');
        }
        self.float(out, s.heading_change_rad, b',');
        self.int(out, u8::from(s.hdr_applied), b'\n');
    }

    fn update_row(&mut self, out: &mut String, u: &UpdateRecord) {
        out.push_str(u.kind);
        out.push(',');
        self.int(out, u.sample, b',');
        self.float(out, u.time_s, b',');
        self.int(out, u.dim, b',');
        for k in 0..3 {
            if k < u.dim {
                self.float(out, u.innovation[k], b',');
            } else {
                out.push(',');
            }
        }
        self.float(out, u.nis, b'\n');
    }
}

/// The step CSV's header line.
pub const STEPS_CSV_HEADER: &str =
    "step,index,time (s),x (m),y (m),z (m),heading (rad),length (m),heading change (rad),hdr\n";

/// The update CSV's header line.
pub const UPDATES_CSV_HEADER: &str =
    "kind,sample,time (s),dim,innovation 1,innovation 2,innovation 3,nis\n";

/// Append the step CSV's rows for `steps`.
pub fn push_step_rows(out: &mut String, f: &mut Formatter, steps: &[Step]) {
    for s in steps {
        f.step_row(out, s);
    }
}

/// Append the update CSV's rows for `updates`.
pub fn push_update_rows(out: &mut String, f: &mut Formatter, updates: &[UpdateRecord]) {
    for u in updates {
        f.update_row(out, u);
    }
}

/// Step CSV, one row per footstep.
pub fn steps_csv(t: &Trajectory) -> String {
    let mut out = String::from(STEPS_CSV_HEADER);
    push_step_rows(&mut out, &mut Formatter::default(), &t.steps);
    out
}

/// Update CSV, one row per measurement update (`footpath track --diagnostics`): the kind, the sample and time it
/// was applied at, its dimension, the innovation's entries (m/s for `zupt`, rad/s for `zaru`, m for `level`,
/// rad for `hdr` and `hde`; empty past the dimension) and the NIS.
pub fn updates_csv(t: &Trajectory) -> String {
    let mut out = String::from(UPDATES_CSV_HEADER);
    push_update_rows(&mut out, &mut Formatter::default(), &t.updates);
    out
}

/// GeoJSON of the walk in its local metric frame: a LineString of the path (x, y, z in m) and one Point per
/// footstep with its number, time, length and heading. RFC 7946 asks for WGS84 longitude and latitude; a foot
/// track has no geographic anchor, so the coordinates are metres in the navigation frame, and the foreign
/// member `footpath_frame` says so. Samples are thinned to at most `max_path_points`.
pub fn trajectory_geojson(t: &Trajectory, max_path_points: usize) -> String {
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let n = t.pos_in_nav_m.len();
    let stride = n.div_ceil(max_path_points.max(2)).max(1);
    let mut out = String::with_capacity(n / stride * 40 + t.steps.len() * 160 + 400);
    out.push_str(
        "{\"type\":\"FeatureCollection\",\"footpath_frame\":\"local metric: metres in the navigation frame, \
         x along the starting heading, y to its left, z up; not WGS84\",\"features\":[\
         {\"type\":\"Feature\",\"properties\":{\"name\":\"path\",\"samples\":",
    );
    let _ = write!(out, "{n},\"every_nth_sample\":{stride}}},\"geometry\":{{\"type\":\"LineString\",\"coordinates\":[");
    let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
    if n > 0 && idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    for (k, &i) in idx.iter().enumerate() {
        let p = t.pos_in_nav_m[i];
        let sep = if k == 0 { "" } else { "," };
        let _ = write!(
            out,
            "{sep}[{:.4},{:.4},{:.4}]",
            finite(p[0]),
            finite(p[1]),
            finite(p[2])
        );
    }
    out.push_str("]}}");
    for s in &t.steps {
        let p = s.pos_in_nav_m;
        let _ = write!(
            out,
            ",{{\"type\":\"Feature\",\"properties\":{{\"step\":{},\"time_s\":{:.4},\"length_m\":{:.4},\
             \"heading_deg\":{:.3},\"hdr\":{}}},\"geometry\":{{\"type\":\"Point\",\"coordinates\":[{:.4},{:.4},{:.4}]}}}}",
            s.number,
            finite(s.time_s),
            finite(s.length_m),
            finite(s.heading_rad.to_degrees()),
            s.hdr_applied,
            finite(p[0]),
            finite(p[1]),
            finite(p[2])
        );
    }
    out.push_str("]}");
    out
}

/// The IUP run per filter step (§2.6), CSV with units: the step's position on the IUP path (smoothed, see
/// `smoothing_lag_steps`) and whether it was moved round a wall, the filter's own estimate, the cloud's covariance
/// and spread, its size, the particles a wall stopped, and whether the step was held back.
pub fn iup_steps_csv(run: &crate::systems::iup::run::IupRun) -> String {
    let mut out = String::from(
        "step,position x (m),position y (m),moved around a wall,filter estimate x (m),filter estimate y (m),\
         cov xx (m^2),cov xy (m^2),cov yy (m^2),spread (m),particles,blocked particles,all blocked\n",
    );
    for s in &run.steps {
        let o = &s.outcome;
        let c = o.covariance_m2;
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            s.step,
            s.position_m[0],
            s.position_m[1],
            u8::from(s.moved_around_wall),
            o.estimate_m[0],
            o.estimate_m[1],
            c[0],
            c[1],
            c[2],
            o.spread_m(),
            o.particles,
            o.blocked,
            u8::from(o.all_blocked),
        ));
    }
    out
}

/// Every particle cloud the run kept (the start is step 0), one particle a row, CSV with units.
pub fn particles_csv(run: &crate::systems::iup::run::IupRun) -> String {
    let mut out = String::from("step,x (m),y (m)\n");
    let mut xy = run.particles_xy_m.chunks_exact(2);
    for (step, &n) in run.particle_counts.iter().enumerate() {
        for p in xy.by_ref().take(n as usize) {
            out.push_str(&format!("{step},{},{}\n", p[0], p[1]));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geojson_is_valid_json_with_the_path_and_every_step() {
        let mut t = Trajectory {
            time_s: (0..11).map(|i| i as f64 * 0.1).collect(),
            pos_in_nav_m: (0..11).map(|i| [i as f64 * 0.1, 0.0, 0.0]).collect(),
            ..Default::default()
        };
        t.steps = vec![
            crate::estimator::Step {
                number: 0,
                index: 0,
                stance_first: 0,
                stance_last: 1,
                time_s: 0.05,
                pos_in_nav_m: [0.0; 3],
                heading_rad: 0.0,
                length_m: 0.0,
                heading_change_rad: 0.0,
                hdr_applied: false,
            };
            2
        ];
        t.steps[1].number = 1;
        t.steps[1].pos_in_nav_m = [0.9, 0.0, f64::NAN];
        let v: serde_json::Value = serde_json::from_str(&trajectory_geojson(&t, 4)).unwrap();
        assert_eq!(v["type"], "FeatureCollection");
        let f = v["features"].as_array().unwrap();
        assert_eq!(f.len(), 3);
        let line = f[0]["geometry"]["coordinates"].as_array().unwrap();
        // Every third sample (11 into at most 4: 0, 3, 6, 9), plus the last one.
        assert_eq!(line.len(), 5);
        assert_eq!(line.last().unwrap()[0], 1.0);
        assert_eq!(f[2]["properties"]["step"], 1);
        // A NaN never reaches the output (it is not JSON).
        assert_eq!(f[2]["geometry"]["coordinates"][2], 0.0);
    }
}

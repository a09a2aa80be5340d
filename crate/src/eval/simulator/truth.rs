//! The simulator's truth: both feet's poses per sample and the footsteps, with CSV writers.
use super::walker::{FootPose, GaitPhase};
use std::fmt::Write;

/// One foot's poses per sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FootTrack {
    /// IMU position, m, nav frame.
    pub pos_in_nav_m: Vec<[f64; 3]>,
    /// Attitude `nav_from_body`, unit quaternion (w, x, y, z).
    pub nav_from_body_wxyz: Vec<[f64; 4]>,
    /// Gait phase.
    pub phase: Vec<GaitPhase>,
}

/// One true footstep: a foot-flat interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthStep {
    /// Step number of this foot, 0 = the standing start.
    pub number: usize,
    /// First and last foot-flat sample.
    pub stance_first: usize,
    /// Last foot-flat sample.
    pub stance_last: usize,
    /// IMU position while flat, m.
    pub pos_in_nav_m: [f64; 3],
    /// Heading, rad.
    pub heading_rad: f64,
}

/// Everything the simulator knows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Truth {
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Left foot (the tracked one).
    pub left: FootTrack,
    /// Right foot.
    pub right: FootTrack,
    /// Left-foot steps.
    pub left_steps: Vec<TruthStep>,
    /// Right-foot steps.
    pub right_steps: Vec<TruthStep>,
}

fn track(poses: &[FootPose]) -> FootTrack {
    FootTrack {
        pos_in_nav_m: poses.iter().map(|p| p.pos_in_nav_m.into()).collect(),
        nav_from_body_wxyz: poses
            .iter()
            .map(|p| {
                let q = p.nav_from_body.quaternion();
                [q.w, q.i, q.j, q.k]
            })
            .collect(),
        phase: poses.iter().map(|p| p.phase).collect(),
    }
}

fn steps(poses: &[FootPose]) -> Vec<TruthStep> {
    let mut out = Vec::new();
    let mut first = None;
    for (i, p) in poses.iter().enumerate() {
        let flat = p.phase == GaitPhase::FootFlat;
        match (flat, first) {
            (true, None) => first = Some(i),
            (false, Some(f)) => {
                out.push(step(poses, out.len(), f, i - 1));
                first = None;
            }
            _ => {}
        }
    }
    if let Some(f) = first {
        out.push(step(poses, out.len(), f, poses.len() - 1));
    }
    out
}

fn step(poses: &[FootPose], number: usize, first: usize, last: usize) -> TruthStep {
    let p = &poses[last];
    let (_, _, yaw) = p.nav_from_body.euler_angles();
    TruthStep {
        number,
        stance_first: first,
        stance_last: last,
        pos_in_nav_m: p.pos_in_nav_m.into(),
        heading_rad: yaw,
    }
}

impl Truth {
    pub(super) fn from_poses(time_s: &[f64], left: &[FootPose], right: &[FootPose]) -> Self {
        Self {
            time_s: time_s.to_vec(),
            left: track(left),
            right: track(right),
            left_steps: steps(left),
            right_steps: steps(right),
        }
    }

    /// Horizontal distance walked by the left foot, m (sum over its steps).
    pub fn left_path_length_m(&self) -> f64 {
        self.left_steps
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0].pos_in_nav_m, w[1].pos_in_nav_m);
                (a[0] - b[0]).hypot(a[1] - b[1])
            })
            .sum()
    }

    /// Per-sample truth CSV: time, both feet's position, attitude quaternion and phase.
    pub fn samples_csv(&self) -> String {
        let mut out = String::with_capacity(self.time_s.len() * 200);
        out.push_str("# footpath-truth: 1\n");
        let mut header = vec!["time (s)".to_string()];
        for foot in ["left", "right"] {
            for a in ["x", "y", "z"] {
                header.push(format!("{foot} {a} (m)"));
            }
            for a in ["qw", "qx", "qy", "qz"] {
                header.push(format!("{foot} {a}"));
            }
            header.push(format!("{foot} phase"));
        }
        out.push_str(&header.join(","));
        out.push('\n');
        for i in 0..self.time_s.len() {
            let _ = write!(out, "{}", self.time_s[i]);
            for f in [&self.left, &self.right] {
                for v in f.pos_in_nav_m[i] {
                    let _ = write!(out, ",{v}");
                }
                for v in f.nav_from_body_wxyz[i] {
                    let _ = write!(out, ",{v}");
                }
                let phase = match f.phase[i] {
                    GaitPhase::HeelRocker => "heel-rocker",
                    GaitPhase::FootFlat => "foot-flat",
                    GaitPhase::ToeRocker => "toe-rocker",
                    GaitPhase::Swing => "swing",
                };
                let _ = write!(out, ",{phase}");
            }
            out.push('\n');
        }
        out
    }

    /// Per-step truth CSV for both feet.
    pub fn steps_csv(&self) -> String {
        let mut out = String::from(
            "foot,step,stance first sample,stance last sample,x (m),y (m),z (m),heading (deg)\n",
        );
        for (foot, list) in [("left", &self.left_steps), ("right", &self.right_steps)] {
            for s in list {
                let p = s.pos_in_nav_m;
                let _ = writeln!(
                    out,
                    "{foot},{},{},{},{},{},{},{}",
                    s.number,
                    s.stance_first,
                    s.stance_last,
                    p[0],
                    p[1],
                    p[2],
                    s.heading_rad.to_degrees()
                );
            }
        }
        out
    }
}

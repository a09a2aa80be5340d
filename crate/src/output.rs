//! Text outputs shared by the CLI and the wasm API: trajectory and step CSVs with units in the header.
use crate::tracker::Trajectory;
use std::fmt::Write;

/// Trajectory CSV, one row per sample.
pub fn trajectory_csv(t: &Trajectory) -> String {
    let mut out = String::with_capacity(t.time_s.len() * 120);
    out.push_str(
        "time (s),x (m),y (m),z (m),vx (m/s),vy (m/s),vz (m/s),roll (rad),pitch (rad),yaw (rad),stance,\
         stance statistic,stance threshold\n",
    );
    for i in 0..t.time_s.len() {
        let (p, v, a) = (
            t.pos_in_nav_m[i],
            t.vel_in_nav_mps[i],
            t.roll_pitch_yaw_rad(i),
        );
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            t.time_s[i],
            p[0],
            p[1],
            p[2],
            v[0],
            v[1],
            v[2],
            a[0],
            a[1],
            a[2],
            u8::from(t.stance[i]),
            t.stance_statistic[i],
            t.stance_threshold[i]
        );
    }
    out
}

/// Step CSV, one row per footstep.
pub fn steps_csv(t: &Trajectory) -> String {
    let mut out = String::from(
        "step,index,time (s),x (m),y (m),z (m),heading (rad),length (m),heading change (rad),hdr\n",
    );
    for s in &t.steps {
        let p = s.pos_in_nav_m;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            s.number,
            s.index,
            s.time_s,
            p[0],
            p[1],
            p[2],
            s.heading_rad,
            s.length_m,
            s.heading_change_rad,
            u8::from(s.hdr_applied)
        );
    }
    out
}

//! The Footpath recording format (documented in `docs/FORMAT.md`).
//!
//! A CSV that opens in any spreadsheet: `# key: value` metadata lines, one header line whose names carry their
//! units, then one row per IMU sample. Ultrasound frames sit in their own columns; a frame at a time with no
//! IMU sample gets a row whose IMU cells are empty. Numbers are written in Rust's shortest round-trip form, so
//! reading a written file gives back bit-identical values.
use super::Recording;
use std::fmt::Write;

/// Format version written in the `footpath-recording` metadata line.
pub const FORMAT_VERSION: u32 = 1;

/// Write a recording in the Footpath format.
pub fn write_footpath_csv(rec: &Recording) -> String {
    let mut out = String::with_capacity(rec.len() * 64 * rec.imus.len().max(1));
    let _ = writeln!(out, "# footpath-recording: {FORMAT_VERSION}");
    for (k, v) in &rec.metadata {
        if k != "footpath-recording" {
            let _ = writeln!(out, "# {}: {}", k.replace(':', "_"), v.replace('\n', " "));
        }
    }
    let receivers = rec
        .ultrasound
        .iter()
        .map(|f| f.tof_us.len())
        .max()
        .unwrap_or(0);
    let mut header = vec!["time (s)".to_string()];
    for i in 0..rec.imus.len() {
        for axis in ["x", "y", "z"] {
            header.push(format!("imu{i} accel {axis} (m/s^2)"));
        }
        for axis in ["x", "y", "z"] {
            header.push(format!("imu{i} gyro {axis} (rad/s)"));
        }
    }
    if rec.proximity.is_some() {
        header.push("toe (m)".into());
        header.push("heel (m)".into());
    }
    if !rec.ultrasound.is_empty() {
        header.push("us tx".into());
        for r in 0..receivers {
            header.push(format!("us tof {r} (us)"));
        }
    }
    out.push_str(&header.join(","));
    out.push('\n');
    let imu_cells = rec.imus.len() * 6 + if rec.proximity.is_some() { 2 } else { 0 };
    let mut us = rec.ultrasound.iter().peekable();
    let write_us = |out: &mut String, f: &super::UltrasoundFrame| {
        let _ = write!(out, ",{}", f.transmitter);
        for r in 0..receivers {
            match f.tof_us.get(r).copied().flatten() {
                Some(v) => {
                    let _ = write!(out, ",{v}");
                }
                None => out.push(','),
            }
        }
    };
    for (i, &t) in rec.time_s.iter().enumerate() {
        while let Some(f) = us.next_if(|f| f.time_s < t) {
            let _ = write!(out, "{}", f.time_s);
            out.push_str(&",".repeat(imu_cells));
            write_us(&mut out, f);
            out.push('\n');
        }
        let _ = write!(out, "{t}");
        for imu in &rec.imus {
            let a = imu.accel_in_body_mps2[i];
            let g = imu.gyro_in_body_radps[i];
            let _ = write!(
                out,
                ",{},{},{},{},{},{}",
                a[0], a[1], a[2], g[0], g[1], g[2]
            );
        }
        if let Some(p) = &rec.proximity {
            let _ = write!(out, ",{},{}", p.toe_m[i], p.heel_m[i]);
        }
        if !rec.ultrasound.is_empty() {
            match us.next_if(|f| f.time_s == t) {
                Some(f) => write_us(&mut out, f),
                None => out.push_str(&",".repeat(receivers + 1)),
            }
        }
        out.push('\n');
    }
    for f in us {
        let _ = write!(out, "{}", f.time_s);
        out.push_str(&",".repeat(imu_cells));
        write_us(&mut out, f);
        out.push('\n');
    }
    out
}

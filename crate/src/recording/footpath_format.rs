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

/// A file that says it is a Footpath recording of another format version than this reader's is an error (its
/// columns may mean something else); a file without the line is a generic CSV.
pub fn check_version(
    file: &str,
    metadata: &std::collections::BTreeMap<String, String>,
) -> crate::Result<()> {
    match metadata.get("footpath-recording") {
        Some(v) if v.trim() != FORMAT_VERSION.to_string() => Err(crate::Error::File {
            file: file.to_string(),
            message: format!(
                "`# footpath-recording: {v}`: this reader reads format version {FORMAT_VERSION} (docs/FORMAT.md)"
            ),
        }),
        _ => Ok(()),
    }
}

/// Write a recording in the Footpath format.
pub fn write_footpath_csv(rec: &Recording) -> String {
    let mut w = FootpathWriter::new(&RecordingShape::of(rec));
    let mut out = String::with_capacity(rec.len() * 64 * rec.imus.len().max(1));
    w.header(&mut out, &rec.metadata);
    w.rows(&mut out, rec);
    w.finish(&mut out);
    out
}

/// What the Footpath format's header depends on: the IMUs, whether there is proximity, and the ultrasound
/// frames' receivers (none: no ultrasound columns).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordingShape {
    /// IMUs per sample.
    pub imus: usize,
    /// The recording has toe and heel ranges.
    pub proximity: bool,
    /// Ultrasound frames in the whole recording.
    pub ultrasound_frames: usize,
    /// The most receivers an ultrasound frame has.
    pub receivers: usize,
}

impl RecordingShape {
    /// The shape of a whole recording.
    pub fn of(rec: &Recording) -> Self {
        let mut s = Self::default();
        s.see(rec);
        s
    }

    /// Take in one part of a recording (a streamed recording's shape is known after its last part).
    pub fn see(&mut self, part: &Recording) {
        self.imus = self.imus.max(part.imus.len());
        self.proximity |= part.proximity.is_some();
        self.ultrasound_frames += part.ultrasound.len();
        for f in &part.ultrasound {
            self.receivers = self.receivers.max(f.tof_us.len());
        }
    }
}

/// Writes the Footpath format part by part: the header, then the rows of each part of a recording in turn
/// (ultrasound frames interleaved by time across the parts), then [`FootpathWriter::finish`].
#[derive(Debug, Clone)]
pub struct FootpathWriter {
    shape: RecordingShape,
    /// Ultrasound frames not yet written: later than the last sample written.
    pending: std::collections::VecDeque<super::UltrasoundFrame>,
}

impl FootpathWriter {
    /// A writer for a recording of this shape.
    pub fn new(shape: &RecordingShape) -> Self {
        Self {
            shape: shape.clone(),
            pending: Default::default(),
        }
    }

    /// The metadata lines and the header line.
    pub fn header(&self, out: &mut String, metadata: &std::collections::BTreeMap<String, String>) {
        let _ = writeln!(out, "# footpath-recording: {FORMAT_VERSION}");
        for (k, v) in metadata {
            if k != "footpath-recording" {
                let _ = writeln!(out, "# {}: {}", k.replace(':', "_"), v.replace('\n', " "));
            }
        }
        let mut header = vec!["time (s)".to_string()];
        // A recording in counts stays in counts (its calibration gives the scale, super::raw_counts).
        let counts = super::RawCounts::from_metadata(metadata);
        let (accel_unit, gyro_unit) = (
            if counts.accel { "counts" } else { "m/s^2" },
            if counts.gyro { "counts" } else { "rad/s" },
        );
        for i in 0..self.shape.imus {
            for axis in ["x", "y", "z"] {
                header.push(format!("imu{i} accel {axis} ({accel_unit})"));
            }
            for axis in ["x", "y", "z"] {
                header.push(format!("imu{i} gyro {axis} ({gyro_unit})"));
            }
        }
        if self.shape.proximity {
            header.push("toe (m)".into());
            header.push("heel (m)".into());
        }
        if self.shape.ultrasound_frames > 0 {
            header.push("us tx".into());
            for r in 0..self.shape.receivers {
                header.push(format!("us tof {r} (us)"));
            }
        }
        out.push_str(&header.join(","));
        out.push('\n');
    }

    fn ultrasound_cells(&self, out: &mut String, f: &super::UltrasoundFrame) {
        let _ = write!(out, ",{}", f.transmitter);
        for r in 0..self.shape.receivers {
            match f.tof_us.get(r).copied().flatten() {
                Some(v) => {
                    let _ = write!(out, ",{v}");
                }
                None => out.push(','),
            }
        }
    }

    /// A row holding only an ultrasound frame.
    fn ultrasound_row(&self, out: &mut String, f: &super::UltrasoundFrame) {
        let imu_cells = self.shape.imus * 6 + if self.shape.proximity { 2 } else { 0 };
        let _ = write!(out, "{}", f.time_s);
        out.push_str(&",".repeat(imu_cells));
        self.ultrasound_cells(out, f);
        out.push('\n');
    }

    /// The rows of one part: its samples, with its ultrasound frames and the earlier parts' later ones
    /// interleaved by time; frames after its last sample wait for the next part.
    pub fn rows(&mut self, out: &mut String, part: &Recording) {
        self.pending.extend(part.ultrasound.iter().cloned());
        for (i, &t) in part.time_s.iter().enumerate() {
            while self.pending.front().is_some_and(|f| f.time_s < t) {
                let f = self.pending.pop_front().expect("checked");
                self.ultrasound_row(out, &f);
            }
            let _ = write!(out, "{t}");
            for imu in &part.imus {
                let a = imu.accel_in_body_mps2[i];
                let g = imu.gyro_in_body_radps[i];
                let _ = write!(
                    out,
                    ",{},{},{},{},{},{}",
                    a[0], a[1], a[2], g[0], g[1], g[2]
                );
            }
            if let Some(p) = &part.proximity {
                let _ = write!(out, ",{},{}", p.toe_m[i], p.heel_m[i]);
            }
            if self.shape.ultrasound_frames > 0 {
                if self.pending.front().is_some_and(|f| f.time_s == t) {
                    let f = self.pending.pop_front().expect("checked");
                    self.ultrasound_cells(out, &f);
                } else {
                    out.push_str(&",".repeat(self.shape.receivers + 1));
                }
            }
            out.push('\n');
        }
    }

    /// The frames after the last sample.
    pub fn finish(&mut self, out: &mut String) {
        while let Some(f) = self.pending.pop_front() {
            self.ultrasound_row(out, &f);
        }
    }
}

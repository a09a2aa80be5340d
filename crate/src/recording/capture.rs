//! Between a capture of the board's stream and a [`Recording`]: the builder that turns decoded messages into
//! samples (live, or drained part by part for a capture of any length), and the encoder that turns a recording
//! back into the bytes the board would send.
use super::protocol::{
    encode, ClockUnwrap, Conversion, Decoder, DecoderStats, Hello, ImuFrame, Message, UltrasoundRaw,
};
use super::{ImuStream, Proximity, Recording, UltrasoundFrame};

/// Builds a [`Recording`] from decoded messages (the page's live view and `footpath convert` of a capture).
#[derive(Debug, Clone, Default)]
pub struct RecordingBuilder {
    /// What has been built so far.
    pub recording: Recording,
    clock: ClockUnwrap,
    conversion: Option<Conversion>,
    /// IMU frames dropped because no hello had arrived, or with the wrong IMU count, or not after the last.
    pub skipped: u64,
    /// Time of the last IMU sample taken, s (kept when the samples are drained).
    last_time_s: Option<f64>,
    /// Messages before the first hello (its scales are needed to read them), held up to [`HELD_BEFORE_HELLO`].
    held: Vec<Message>,
    /// A hello came since the last IMU sample: a clock that goes back now is the board starting again.
    after_hello: bool,
    /// Added to the board's clock after a restart, so the segments follow one another, s.
    offset_s: f64,
    /// Segments after the first: times the board started again within the capture.
    pub restarts: u64,
    /// The sample rate the last hello announced, Hz.
    announced_rate_hz: f64,
}

/// Frames held while waiting for the first hello: 20 s at 200 Hz.
pub const HELD_BEFORE_HELLO: usize = 4000;

impl RecordingBuilder {
    /// An empty recording.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add one message.
    pub fn push(&mut self, m: &Message) {
        match m {
            Message::Hello(h) => {
                let meta = &mut self.recording.metadata;
                meta.insert("device".into(), "footpath board".into());
                meta.insert("board_id".into(), h.board_id.to_string());
                meta.insert(
                    "firmware".into(),
                    format!("{}.{}.{}", h.firmware[0], h.firmware[1], h.firmware[2]),
                );
                meta.insert("protocol".into(), h.protocol.to_string());
                self.announced_rate_hz = f64::from(h.imu_rate_hz);
                if self.recording.imus.is_empty() {
                    self.recording.imus = vec![ImuStream::default(); h.imu_count as usize];
                }
                self.conversion = Conversion::new(h);
                self.after_hello = true;
                // What came before the first hello, read now with its scales.
                for m in std::mem::take(&mut self.held) {
                    self.push(&m);
                }
            }
            Message::Imu(_) | Message::Ultrasound(_) if self.conversion.is_none() => {
                if self.held.len() < HELD_BEFORE_HELLO {
                    self.held.push(m.clone());
                } else if matches!(m, Message::Imu(_)) {
                    self.skipped += 1;
                }
            }
            Message::Imu(f) => {
                let Some(conv) = self.conversion.clone() else {
                    return;
                };
                let mut t = self.clock.seconds(f.time_us) + self.offset_s;
                if let (true, Some(last)) = (self.after_hello, self.last_time_s) {
                    if t <= last {
                        // The board started again: a new clock, placed one sample period after the last sample.
                        self.clock = ClockUnwrap::default();
                        self.offset_s = last + 1.0 / self.rate_hz();
                        t = self.clock.seconds(f.time_us) + self.offset_s;
                        self.restarts += 1;
                    }
                }
                self.after_hello = false;
                if f.imus.len() != self.recording.imus.len()
                    || self.last_time_s.is_some_and(|last| t <= last)
                {
                    self.skipped += 1;
                    return;
                }
                self.last_time_s = Some(t);
                self.recording.time_s.push(t);
                for (stream, raw) in self.recording.imus.iter_mut().zip(&f.imus) {
                    stream
                        .accel_in_body_mps2
                        .push(conv.accel_mps2([raw[0], raw[1], raw[2]]));
                    stream
                        .gyro_in_body_radps
                        .push(conv.gyro_radps([raw[3], raw[4], raw[5]]));
                }
                let p = self
                    .recording
                    .proximity
                    .get_or_insert_with(Proximity::default);
                p.toe_m.push(conv.proximity_m(f.proximity_counts[0]));
                p.heel_m.push(conv.proximity_m(f.proximity_counts[1]));
            }
            Message::Ultrasound(u) => {
                let t = self.clock.seconds(u.time_us) + self.offset_s;
                self.recording.ultrasound.push(UltrasoundFrame {
                    time_s: t,
                    transmitter: u.transmitter,
                    tof_us: u
                        .tof_us
                        .iter()
                        .map(|&v| (v != 0).then_some(v as f64))
                        .collect(),
                });
            }
            Message::Status(_) | Message::Error(..) => {}
        }
    }
}

impl RecordingBuilder {
    /// The board's sample rate, from its hello (200 Hz when it gives none).
    fn rate_hz(&self) -> f64 {
        if self.announced_rate_hz > 0.0 {
            self.announced_rate_hz
        } else {
            200.0
        }
    }

    /// Take out the samples and ultrasound frames built so far, with the metadata as it stands; the builder
    /// keeps what the next messages need (the IMU count, the clock, the conversion, the last time). For a
    /// capture of any length in bounded memory.
    pub fn drain(&mut self) -> Recording {
        let rec = &mut self.recording;
        Recording {
            metadata: rec.metadata.clone(),
            time_s: std::mem::take(&mut rec.time_s),
            imus: rec
                .imus
                .iter_mut()
                .map(|s| ImuStream {
                    accel_in_body_mps2: std::mem::take(&mut s.accel_in_body_mps2),
                    gyro_in_body_radps: std::mem::take(&mut s.gyro_in_body_radps),
                })
                .collect(),
            proximity: rec.proximity.as_mut().map(|p| Proximity {
                toe_m: std::mem::take(&mut p.toe_m),
                heel_m: std::mem::take(&mut p.heel_m),
            }),
            ultrasound: std::mem::take(&mut rec.ultrasound),
        }
    }
}

/// Encode a recording as the board would send it: a hello, then every IMU sample (counts rounded with the
/// hello's scales, saturated to i16) interleaved in time with the ultrasound cycles. For the simulator's walks,
/// the tests and the benchmarks. Times are taken modulo 2³² µs, as on the board.
pub fn encode_recording(rec: &Recording, hello: &Hello) -> Vec<u8> {
    let mut out = encode(&Message::Hello(hello.clone()));
    let Some(conv) = Conversion::new(hello) else {
        return out;
    };
    let count = |v: f64| v.round().clamp(i16::MIN as f64, i16::MAX as f64) as i16;
    let us_of = |t: f64| ((t * 1e6).round() as i64).rem_euclid(1 << 32) as u32;
    let prox_counts = |m: f64| {
        // Inverse of range_mm = k / (counts − offset).
        let mm = (m * 1000.0).max(1.0);
        (conv.k_mm / mm + conv.offset).round().clamp(0.0, 1023.0) as u16
    };
    let mut us = rec.ultrasound.iter().enumerate().peekable();
    for i in 0..rec.len() {
        let t = rec.time_s[i];
        while let Some((k, f)) = us.next_if(|(_, f)| f.time_s <= t) {
            out.extend(encode(&Message::Ultrasound(UltrasoundRaw {
                time_us: us_of(f.time_s),
                seq: k as u16,
                transmitter: f.transmitter,
                tof_us: f
                    .tof_us
                    .iter()
                    .map(|v| v.map_or(0, |x| x.round().clamp(1.0, 65535.0) as u16))
                    .collect(),
            })));
        }
        let imus = rec
            .imus
            .iter()
            .map(|s| {
                let a = s.accel_in_body_mps2[i];
                let g = s.gyro_in_body_radps[i];
                [
                    count(a[0] / conv.accel_mps2_per_count),
                    count(a[1] / conv.accel_mps2_per_count),
                    count(a[2] / conv.accel_mps2_per_count),
                    count(g[0] / conv.gyro_radps_per_count),
                    count(g[1] / conv.gyro_radps_per_count),
                    count(g[2] / conv.gyro_radps_per_count),
                ]
            })
            .collect();
        let proximity_counts = rec.proximity.as_ref().map_or([0, 0], |p| {
            [prox_counts(p.toe_m[i]), prox_counts(p.heel_m[i])]
        });
        out.extend(encode(&Message::Imu(ImuFrame {
            time_us: us_of(t),
            seq: i as u16,
            imus,
            proximity_counts,
        })));
    }
    out
}

/// Decode a whole byte capture into a recording and the decoder's counters.
pub fn decode_capture(bytes: &[u8]) -> (Recording, DecoderStats, u64) {
    let mut d = Decoder::new();
    let mut b = RecordingBuilder::new();
    for chunk in bytes.chunks(4096) {
        for m in d.feed(chunk) {
            b.push(&m);
        }
    }
    (b.recording, d.stats, b.skipped)
}

//! The board's serial protocol, version 1 (`docs/PROTOCOL.md`): COBS frames delimited by 0x00, each
//! `[type][payload][CRC-16/CCITT-FALSE, little-endian]`. A streaming decoder that takes arbitrary chunks,
//! resynchronises at the next delimiter after corruption, counts lost frames from sequence numbers, unwraps the
//! 32-bit µs clock and converts raw counts with the hello's ranges; and the encoder the simulator and the tests
//! use. No I/O, no panics on any input.
pub use super::capture::{decode_capture, encode_recording, RecordingBuilder};

/// Protocol version carried in the hello.
pub const PROTOCOL_VERSION: u8 = 1;
/// Longest frame body (type + payload + CRC) the decoder accepts, bytes; longer runs are discarded as garbage.
pub const MAX_FRAME: usize = 254;

/// Message types.
pub mod kind {
    /// Board description, sent at start-up and every few seconds.
    pub const HELLO: u8 = 0x01;
    /// One IMU sample of every IMU, with the proximity readings.
    pub const IMU: u8 = 0x02;
    /// One ultrasound ranging cycle.
    pub const ULTRASOUND: u8 = 0x03;
    /// Periodic health counters.
    pub const STATUS: u8 = 0x04;
    /// A fault the firmware detected, with a short text.
    pub const ERROR: u8 = 0x05;
}

const CRC: crc::Crc<u16> = crc::Crc::<u16>::new(&crc::CRC_16_IBM_3740);

/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor).
pub fn crc16(bytes: &[u8]) -> u16 {
    CRC.checksum(bytes)
}

/// Board description (type 0x01).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Hello {
    /// Protocol version (1).
    pub protocol: u8,
    /// Firmware version major, minor, patch.
    pub firmware: [u8; 3],
    /// Board id (the firmware's serial number).
    pub board_id: u32,
    /// IMU sample rate, Hz.
    pub imu_rate_hz: u16,
    /// Ultrasound cycles per second, Hz.
    pub ultrasound_rate_hz: u16,
    /// IMUs per sample (1 or 2).
    pub imu_count: u8,
    /// Receivers per ultrasound cycle.
    pub receivers: u8,
    /// Accelerometer resolution, µg per count (ADXL345 full resolution: 3906).
    pub accel_ug_per_count: u16,
    /// Accelerometer range, ±g.
    pub accel_range_g: u8,
    /// Gyro sensitivity, counts per (°/s) × 1000 (ITG-3200: 14375).
    pub gyro_counts_per_dps_x1000: u32,
    /// Gyro range, ±°/s.
    pub gyro_range_dps: u16,
    /// Proximity model: range_mm = k / (counts − offset) (Sharp GP2Y0A-style inverse law); k, in mm·counts.
    pub proximity_k_mm_counts: u32,
    /// Proximity model offset, counts.
    pub proximity_offset_counts: u16,
}

impl Default for Hello {
    fn default() -> Self {
        Self {
            protocol: PROTOCOL_VERSION,
            firmware: [0, 1, 0],
            board_id: 0,
            imu_rate_hz: 200,
            ultrasound_rate_hz: 40,
            imu_count: 2,
            receivers: 10,
            accel_ug_per_count: 3906,
            accel_range_g: 16,
            gyro_counts_per_dps_x1000: 14375,
            gyro_range_dps: 2000,
            proximity_k_mm_counts: 30_000,
            proximity_offset_counts: 20,
        }
    }
}

/// One IMU sample (type 0x02), raw.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuFrame {
    /// Board clock at the sample, µs (wraps at 2³²).
    pub time_us: u32,
    /// Sequence number (wraps at 2¹⁶).
    pub seq: u16,
    /// Per IMU: accelerometer x y z, then gyro x y z, counts, in the board's body frame.
    pub imus: Vec<[i16; 6]>,
    /// Toe and heel proximity ADC readings, counts.
    pub proximity_counts: [u16; 2],
}

/// One ultrasound cycle (type 0x03), raw.
#[derive(Debug, Clone, PartialEq)]
pub struct UltrasoundRaw {
    /// Board clock at the transmit pulse (IR sync), µs.
    pub time_us: u32,
    /// Cycle sequence number.
    pub seq: u16,
    /// Active transmitter (0 front, 1 back).
    pub transmitter: u8,
    /// Time of flight per receiver, µs; 0 = no echo.
    pub tof_us: Vec<u16>,
}

/// Health counters (type 0x04).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Status {
    /// Board clock, µs.
    pub time_us: u32,
    /// IMU samples the firmware could not send (its transmit buffer was full).
    pub dropped_samples: u16,
    /// I2C transfers that failed.
    pub i2c_errors: u16,
    /// Bit flags: 1 = IMU 1 missing, 2 = IMU 2 missing, 4 = synthetic mode.
    pub flags: u8,
}

/// A message from the board.
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    /// Type 0x01.
    Hello(Hello),
    /// Type 0x02.
    Imu(ImuFrame),
    /// Type 0x03.
    Ultrasound(UltrasoundRaw),
    /// Type 0x04.
    Status(Status),
    /// Type 0x05: code and text.
    Error(u8, String),
}

fn put_u16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

impl Message {
    /// The frame body: type, payload (little-endian fields), no CRC.
    pub fn body(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(48);
        match self {
            Message::Hello(h) => {
                b.push(kind::HELLO);
                b.push(h.protocol);
                b.extend_from_slice(&h.firmware);
                put_u32(&mut b, h.board_id);
                put_u16(&mut b, h.imu_rate_hz);
                put_u16(&mut b, h.ultrasound_rate_hz);
                b.push(h.imu_count);
                b.push(h.receivers);
                put_u16(&mut b, h.accel_ug_per_count);
                b.push(h.accel_range_g);
                put_u32(&mut b, h.gyro_counts_per_dps_x1000);
                put_u16(&mut b, h.gyro_range_dps);
                put_u32(&mut b, h.proximity_k_mm_counts);
                put_u16(&mut b, h.proximity_offset_counts);
            }
            Message::Imu(f) => {
                b.push(kind::IMU);
                put_u32(&mut b, f.time_us);
                put_u16(&mut b, f.seq);
                for imu in &f.imus {
                    for v in imu {
                        b.extend_from_slice(&v.to_le_bytes());
                    }
                }
                put_u16(&mut b, f.proximity_counts[0]);
                put_u16(&mut b, f.proximity_counts[1]);
            }
            Message::Ultrasound(u) => {
                b.push(kind::ULTRASOUND);
                put_u32(&mut b, u.time_us);
                put_u16(&mut b, u.seq);
                b.push(u.transmitter);
                b.push(u.tof_us.len() as u8);
                for &t in &u.tof_us {
                    put_u16(&mut b, t);
                }
            }
            Message::Status(s) => {
                b.push(kind::STATUS);
                put_u32(&mut b, s.time_us);
                put_u16(&mut b, s.dropped_samples);
                put_u16(&mut b, s.i2c_errors);
                b.push(s.flags);
            }
            Message::Error(code, text) => {
                b.push(kind::ERROR);
                b.push(*code);
                b.extend(text.bytes().take(64));
            }
        }
        b
    }
}

/// COBS-encode `data` (no zero bytes in the output) and append the 0x00 delimiter.
pub fn cobs_encode(data: &[u8], out: &mut Vec<u8>) {
    let mut code_at = out.len();
    out.push(0);
    let mut code = 1u8;
    for &byte in data {
        if byte == 0 {
            out[code_at] = code;
            code_at = out.len();
            out.push(0);
            code = 1;
        } else {
            out.push(byte);
            code += 1;
            if code == 0xff {
                out[code_at] = code;
                code_at = out.len();
                out.push(0);
                code = 1;
            }
        }
    }
    out[code_at] = code;
    out.push(0);
}

/// Decode one COBS frame (without its delimiter); `None` when it is malformed.
pub fn cobs_decode(frame: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(frame.len());
    let mut i = 0;
    while i < frame.len() {
        let code = frame[i] as usize;
        let end = i + code;
        if code == 0 || end > frame.len() {
            return None;
        }
        out.extend_from_slice(&frame[i + 1..end]);
        i = end;
        if code < 0xff && i < frame.len() {
            out.push(0);
        }
    }
    Some(out)
}

/// A message as bytes on the wire: COBS(body + CRC) + 0x00.
pub fn encode(message: &Message) -> Vec<u8> {
    let mut body = message.body();
    let crc = crc16(&body);
    body.extend_from_slice(&crc.to_le_bytes());
    let mut out = Vec::with_capacity(body.len() + 3);
    cobs_encode(&body, &mut out);
    out
}

struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn u8(&mut self) -> Option<u8> {
        let (&v, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(v)
    }
    fn u16(&mut self) -> Option<u16> {
        let (v, rest) = self.0.split_first_chunk::<2>()?;
        self.0 = rest;
        Some(u16::from_le_bytes(*v))
    }
    fn i16(&mut self) -> Option<i16> {
        self.u16().map(|v| v as i16)
    }
    fn u32(&mut self) -> Option<u32> {
        let (v, rest) = self.0.split_first_chunk::<4>()?;
        self.0 = rest;
        Some(u32::from_le_bytes(*v))
    }
}

/// Parse a frame body (type + payload, CRC removed). `imu_count` comes from the hello (2 before one arrived).
pub(super) fn parse(body: &[u8], imu_count: usize) -> Result<Message, &'static str> {
    let (&t, payload) = body.split_first().ok_or("empty frame")?;
    let mut r = Reader(payload);
    let short = "payload shorter than its type needs";
    let m = match t {
        kind::HELLO => Message::Hello(Hello {
            protocol: r.u8().ok_or(short)?,
            firmware: [
                r.u8().ok_or(short)?,
                r.u8().ok_or(short)?,
                r.u8().ok_or(short)?,
            ],
            board_id: r.u32().ok_or(short)?,
            imu_rate_hz: r.u16().ok_or(short)?,
            ultrasound_rate_hz: r.u16().ok_or(short)?,
            imu_count: r.u8().ok_or(short)?,
            receivers: r.u8().ok_or(short)?,
            accel_ug_per_count: r.u16().ok_or(short)?,
            accel_range_g: r.u8().ok_or(short)?,
            gyro_counts_per_dps_x1000: r.u32().ok_or(short)?,
            gyro_range_dps: r.u16().ok_or(short)?,
            proximity_k_mm_counts: r.u32().ok_or(short)?,
            proximity_offset_counts: r.u16().ok_or(short)?,
        }),
        kind::IMU => {
            let time_us = r.u32().ok_or(short)?;
            let seq = r.u16().ok_or(short)?;
            let mut imus = Vec::with_capacity(imu_count);
            for _ in 0..imu_count {
                let mut v = [0i16; 6];
                for x in &mut v {
                    *x = r.i16().ok_or(short)?;
                }
                imus.push(v);
            }
            let proximity_counts = [r.u16().ok_or(short)?, r.u16().ok_or(short)?];
            Message::Imu(ImuFrame {
                time_us,
                seq,
                imus,
                proximity_counts,
            })
        }
        kind::ULTRASOUND => {
            let time_us = r.u32().ok_or(short)?;
            let seq = r.u16().ok_or(short)?;
            let transmitter = r.u8().ok_or(short)?;
            let n = r.u8().ok_or(short)?;
            let tof_us = (0..n)
                .map(|_| r.u16().ok_or(short))
                .collect::<Result<_, _>>()?;
            Message::Ultrasound(UltrasoundRaw {
                time_us,
                seq,
                transmitter,
                tof_us,
            })
        }
        kind::STATUS => Message::Status(Status {
            time_us: r.u32().ok_or(short)?,
            dropped_samples: r.u16().ok_or(short)?,
            i2c_errors: r.u16().ok_or(short)?,
            flags: r.u8().ok_or(short)?,
        }),
        kind::ERROR => {
            let code = r.u8().ok_or(short)?;
            Message::Error(code, String::from_utf8_lossy(r.0).into_owned())
        }
        _ => return Err("unknown message type"),
    };
    if t != kind::ERROR && !r.0.is_empty() {
        return Err("payload longer than its type allows");
    }
    // The board has one or two IMUs; any other count would make every IMU frame unreadable or empty.
    if let Message::Hello(h) = &m {
        if !(1..=2).contains(&h.imu_count) {
            return Err("hello with an IMU count other than 1 or 2");
        }
    }
    Ok(m)
}

pub use super::decoder::{ClockUnwrap, Decoder, DecoderStats};

/// Raw counts to SI units with the hello's ranges.
#[derive(Debug, Clone, PartialEq)]
pub struct Conversion {
    /// Accelerometer scale, m/s² per count.
    pub accel_mps2_per_count: f64,
    /// Gyroscope scale, rad/s per count.
    pub gyro_radps_per_count: f64,
    /// Proximity model range_mm = k / (counts − offset): k, mm·counts.
    pub k_mm: f64,
    /// Proximity model offset, counts.
    pub offset: f64,
}

impl Conversion {
    /// From a hello (`None` if a scale in it is zero).
    pub fn new(h: &Hello) -> Option<Self> {
        if h.accel_ug_per_count == 0 || h.gyro_counts_per_dps_x1000 == 0 {
            return None;
        }
        Some(Self {
            accel_mps2_per_count: h.accel_ug_per_count as f64 * 1e-6 * 9.80665,
            gyro_radps_per_count: (1000.0 / h.gyro_counts_per_dps_x1000 as f64).to_radians(),
            k_mm: h.proximity_k_mm_counts as f64,
            offset: h.proximity_offset_counts as f64,
        })
    }

    /// Accelerometer counts to m/s².
    pub fn accel_mps2(&self, c: [i16; 3]) -> [f64; 3] {
        c.map(|v| v as f64 * self.accel_mps2_per_count)
    }

    /// Gyro counts to rad/s.
    pub fn gyro_radps(&self, c: [i16; 3]) -> [f64; 3] {
        c.map(|v| v as f64 * self.gyro_radps_per_count)
    }

    /// Proximity counts to metres (the sensor's far limit, 0.8 m, at or below the offset).
    pub fn proximity_m(&self, counts: u16) -> f64 {
        let d = counts as f64 - self.offset;
        if d <= 0.0 {
            0.8
        } else {
            (self.k_mm / d * 1e-3).min(0.8)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::{ImuStream, Proximity, Recording, UltrasoundFrame};
    use rand::{Rng, SeedableRng};

    fn sample(seq: u16, t: u32) -> Message {
        Message::Imu(ImuFrame {
            time_us: t,
            seq,
            imus: vec![[1, -2, 256, 0, 14, -14]; 2],
            proximity_counts: [300, 0],
        })
    }

    #[test]
    fn crc_is_ccitt_false() {
        assert_eq!(crc16(b"123456789"), 0x29b1);
    }

    #[test]
    fn cobs_round_trips_every_length_and_zero_pattern() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for len in 0..600 {
            let data: Vec<u8> = (0..len)
                .map(|_| {
                    if rng.random::<f64>() < 0.2 {
                        0
                    } else {
                        rng.random()
                    }
                })
                .collect();
            let mut enc = Vec::new();
            cobs_encode(&data, &mut enc);
            assert_eq!(enc.last(), Some(&0));
            assert!(!enc[..enc.len() - 1].contains(&0));
            assert_eq!(
                cobs_decode(&enc[..enc.len() - 1]).as_deref(),
                Some(&data[..]),
                "len {len}"
            );
        }
        assert_eq!(cobs_decode(&[0x05, 1, 2]), None);
    }

    #[test]
    fn every_message_round_trips_through_any_chunking() {
        let msgs = vec![
            Message::Hello(Hello::default()),
            sample(0, 0),
            Message::Ultrasound(UltrasoundRaw {
                time_us: 5000,
                seq: 0,
                transmitter: 1,
                tof_us: vec![0, 612, 700, 0, 0, 0, 0, 0, 0, 1],
            }),
            Message::Status(Status {
                time_us: 9,
                dropped_samples: 0,
                i2c_errors: 3,
                flags: 4,
            }),
            Message::Error(7, "IMU 2 not found".into()),
            sample(1, 5000),
        ];
        let wire: Vec<u8> = msgs.iter().flat_map(encode).collect();
        for chunk in [1, 2, 3, 7, 64, wire.len()] {
            let mut d = Decoder::new();
            let got: Vec<Message> = wire.chunks(chunk).flat_map(|c| d.feed(c)).collect();
            assert_eq!(got, msgs, "chunks of {chunk}");
            assert_eq!(d.stats.crc_errors + d.stats.bad_frames, 0);
        }
    }

    #[test]
    fn with_1_percent_corruption_every_intact_frame_is_recovered_and_the_lost_count_is_exact() {
        for seed in 0..20 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            // Frames with their byte ranges on the wire (each range ends with its delimiter).
            let mut wire = encode(&Message::Hello(Hello::default()));
            let mut ranges = Vec::new();
            let n = 3000u32;
            for k in 0..n {
                let start = wire.len();
                wire.extend(encode(&sample(k as u16, k * 5000)));
                ranges.push((k as u16, start, wire.len()));
            }
            // 1 % of the bytes flipped (one random bit) or dropped, after some boot garbage.
            let garbage: Vec<u8> = (0..200).map(|_| rng.random()).collect();
            let mut damaged = vec![false; wire.len()];
            let mut noisy = garbage.clone();
            for (i, &b) in wire.iter().enumerate() {
                if rng.random::<f64>() < 0.01 {
                    damaged[i] = true;
                    if rng.random::<bool>() {
                        noisy.push(b ^ (1 << rng.random_range(0..8)));
                    }
                } else {
                    noisy.push(b);
                }
            }
            let mut d = Decoder::new();
            let mut got = Vec::new();
            let mut at = 0;
            while at < noisy.len() {
                let len = rng.random_range(1..200).min(noisy.len() - at);
                got.extend(d.feed(&noisy[at..at + len]));
                at += len;
            }
            let seqs: Vec<u16> = got
                .iter()
                .filter_map(|m| {
                    if let Message::Imu(f) = m {
                        Some(f.seq)
                    } else {
                        None
                    }
                })
                .collect();
            // Intact: no damaged byte in the frame, nor in the delimiter before it (which ends the previous one).
            for &(seq, start, end) in &ranges {
                let intact = !damaged[start.saturating_sub(1)..end].iter().any(|&x| x);
                if intact {
                    assert!(seqs.contains(&seq), "seed {seed}: intact frame {seq} lost");
                }
            }
            // Every decoded frame is a true one, in order.
            assert!(
                seqs.windows(2).all(|w| w[0] < w[1]),
                "seed {seed}: out of order"
            );
            // Lost = the gaps between decoded sequence numbers, exactly.
            let gaps: u64 = seqs.windows(2).map(|w| (w[1] - w[0] - 1) as u64).sum();
            assert_eq!(d.stats.lost_imu_frames, gaps, "seed {seed}");
            assert_eq!(d.stats.imu_frames, seqs.len() as u64);
        }
    }

    #[test]
    fn a_hello_with_an_impossible_imu_count_is_a_bad_frame() {
        let mut d = Decoder::new();
        let bad = Hello {
            imu_count: 0,
            ..Hello::default()
        };
        assert!(d.feed(&encode(&Message::Hello(bad))).is_empty());
        assert_eq!((d.stats.bad_frames, d.hello.is_none()), (1, true));
    }

    #[test]
    fn random_bytes_never_panic() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut d = Decoder::new();
        for _ in 0..200 {
            let chunk: Vec<u8> = (0..rng.random_range(0..400))
                .map(|_| rng.random())
                .collect();
            for m in d.feed(&chunk) {
                let _ = m;
            }
        }
        assert!(d.stats.bytes > 0);
    }

    #[test]
    fn an_encoded_recording_decodes_to_itself_within_one_count() {
        let mut rec = Recording {
            imus: vec![ImuStream::default(); 2],
            ..Default::default()
        };
        let mut p = Proximity::default();
        for i in 0..500 {
            let t = 0.123 + i as f64 * 0.005;
            rec.time_s.push(t);
            for (k, s) in rec.imus.iter_mut().enumerate() {
                s.accel_in_body_mps2
                    .push([0.1 * k as f64, (t * 3.0).sin(), 9.81]);
                s.gyro_in_body_radps.push([0.5, -0.25, (t * 5.0).cos()]);
            }
            p.toe_m.push(0.05 + 0.1 * (t * 2.0).sin().abs());
            p.heel_m.push(0.12);
        }
        rec.proximity = Some(p);
        rec.ultrasound.push(UltrasoundFrame {
            time_s: 0.5,
            transmitter: 1,
            tof_us: vec![Some(812.0), None],
        });
        let h = Hello::default();
        let (back, stats, skipped) = decode_capture(&encode_recording(&rec, &h));
        assert_eq!(
            (
                stats.crc_errors,
                stats.bad_frames,
                stats.lost_imu_frames,
                skipped
            ),
            (0, 0, 0, 0)
        );
        assert_eq!(back.len(), 500);
        let c = Conversion::new(&h).unwrap();
        for i in 0..500 {
            for k in 0..2 {
                for a in 0..3 {
                    let (x, y) = (
                        rec.imus[k].accel_in_body_mps2[i][a],
                        back.imus[k].accel_in_body_mps2[i][a],
                    );
                    assert!((x - y).abs() <= 0.5 * c.accel_mps2_per_count + 1e-12);
                }
            }
            assert!((back.time_s[i] - (rec.time_s[i] - rec.time_s[0])).abs() < 1e-6);
        }
        assert_eq!(back.ultrasound.len(), 1);
        assert_eq!(back.ultrasound[0].tof_us, vec![Some(812.0), None]);
    }

    #[test]
    fn the_clock_unwraps_after_71_minutes() {
        let mut c = ClockUnwrap::default();
        assert_eq!(c.seconds(u32::MAX - 999), 0.0);
        let t = c.seconds(4000); // 5000 µs later, after the wrap
        assert!((t - 0.005).abs() < 1e-12, "{t}");
        let t = c.seconds(u32::MAX / 2);
        assert!((t - (u32::MAX / 2) as f64 * 1e-6 - 0.001).abs() < 1e-6);
    }

    #[test]
    fn a_capture_becomes_a_recording_in_si_units() {
        let mut wire = Vec::new();
        wire.extend(encode(&sample(0, 100))); // before the hello: held, and read once it comes
        wire.extend(encode(&Message::Hello(Hello::default())));
        for k in 0..10u32 {
            wire.extend(encode(&sample(k as u16 + 1, 1000 + k * 5000)));
        }
        let (rec, stats, skipped) = decode_capture(&wire);
        assert_eq!(skipped, 0);
        assert_eq!(stats.frames, 12);
        assert_eq!(rec.len(), 11);
        assert!((rec.time_s[1] - 0.0009).abs() < 1e-12);
        assert!((rec.time_s[2] - rec.time_s[1] - 0.005).abs() < 1e-12);
        let a = rec.imus[1].accel_in_body_mps2[0];
        assert!((a[2] - 256.0 * 3.906e-3 * 9.80665).abs() < 1e-9, "{a:?}");
        let g = rec.imus[0].gyro_in_body_radps[0];
        assert!((g[1] - (14.0f64 / 14.375).to_radians()).abs() < 1e-12);
        let p = rec.proximity.as_ref().unwrap();
        assert!((p.toe_m[0] - 30.0 / 280.0).abs() < 1e-12 && p.heel_m[0] == 0.8);
        assert_eq!(rec.metadata["firmware"], "0.1.0");
    }
}

//! The streaming decoder of the board's serial protocol (docs/PROTOCOL.md): COBS frames between zero bytes, each
//! with a CRC-16. It survives what a real port delivers:
//! - boot garbage and corrupt bytes: a run between delimiters that is not a frame is searched for a frame that
//!   ends it (garbage without a zero byte runs straight into the next frame, the hello often), so every intact
//!   frame is recovered;
//! - a board that restarts (two captures appended, a reset mid-walk): a hello followed by a sequence number
//!   that goes back starts a new segment, and the jump is not counted as lost frames.
use super::protocol::{cobs_decode, crc16, parse, Hello, Message, MAX_FRAME};

/// What the decoder has seen.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct DecoderStats {
    /// Bytes fed.
    pub bytes: u64,
    /// Frames that passed COBS and CRC and parsed.
    pub frames: u64,
    /// Frames whose CRC did not match.
    pub crc_errors: u64,
    /// Delimited runs that were not a frame: bad COBS, too long, too short, unknown type, wrong length.
    pub bad_frames: u64,
    /// IMU samples missing, from gaps in the sequence numbers.
    pub lost_imu_frames: u64,
    /// Ultrasound cycles missing, from their sequence numbers.
    pub lost_ultrasound_frames: u64,
    /// IMU frames decoded.
    pub imu_frames: u64,
    /// Ultrasound frames decoded.
    pub ultrasound_frames: u64,
    /// Times the board started again (a hello, then sequence numbers from the start): each begins a segment.
    pub restarts: u64,
}

/// Unwraps a 32-bit µs clock into seconds since its first reading.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClockUnwrap {
    last: Option<u32>,
    wraps: u64,
    first: Option<u64>,
}

impl ClockUnwrap {
    /// Seconds since the first reading. A reading behind the last one by more than half the range counts as a
    /// wrap (the clock wraps every 2³² µs = 71.6 min); one slightly behind (reordered) is not.
    pub fn seconds(&mut self, t_us: u32) -> f64 {
        if let Some(last) = self.last {
            if t_us < last && last - t_us > u32::MAX / 2 {
                self.wraps += 1;
            }
        }
        self.last = Some(t_us);
        let full = (self.wraps << 32) + t_us as u64;
        let first = *self.first.get_or_insert(full);
        full.saturating_sub(first) as f64 * 1e-6
    }
}

/// Why a run between delimiters is not a frame.
enum Refused {
    Cobs,
    Crc,
    Parse,
}

/// Streaming decoder: feed it chunks as they arrive, take the messages.
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    frame: Vec<u8>,
    overflow: bool,
    /// The last hello (sets the IMU count and the conversions).
    pub hello: Option<Hello>,
    /// Counters.
    pub stats: DecoderStats,
    last_imu_seq: Option<u16>,
    last_us_seq: Option<u16>,
    /// A hello came since the last IMU frame: a sequence that goes back now is a restart, not a loss.
    after_hello: bool,
}

impl Decoder {
    /// A decoder with nothing seen.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feed bytes; returns the messages completed by them. Corrupt frames are counted and skipped: decoding
    /// resumes at the next delimiter, so one bad byte costs at most the frame it is in.
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Message> {
        let mut out = Vec::new();
        self.stats.bytes += bytes.len() as u64;
        for &b in bytes {
            if b != 0 {
                // Past the longest frame only its last bytes can still be one: keep those.
                if self.frame.len() == 2 * (MAX_FRAME + 2) {
                    self.frame.drain(..MAX_FRAME + 2);
                    self.overflow = true;
                }
                self.frame.push(b);
                continue;
            }
            // A delimiter: decode what came before it.
            if self.frame.is_empty() {
                continue;
            }
            let frame = std::mem::take(&mut self.frame);
            if let Some(m) = self.frame_done(&frame) {
                out.push(m);
            }
            self.frame = frame;
            self.frame.clear();
        }
        out
    }

    fn decode(&self, frame: &[u8]) -> Result<Message, Refused> {
        let body = cobs_decode(frame)
            .filter(|b| b.len() >= 3)
            .ok_or(Refused::Cobs)?;
        let (data, crc) = body.split_at(body.len() - 2);
        if crc16(data) != u16::from_le_bytes([crc[0], crc[1]]) {
            return Err(Refused::Crc);
        }
        let imu_count = self.hello.as_ref().map_or(2, |h| h.imu_count as usize);
        parse(data, imu_count).map_err(|_| Refused::Parse)
    }

    fn frame_done(&mut self, frame: &[u8]) -> Option<Message> {
        let overflow = std::mem::replace(&mut self.overflow, false);
        let whole = if overflow || frame.len() > MAX_FRAME + 2 {
            Err(Refused::Cobs)
        } else {
            self.decode(frame)
        };
        let m = match whole {
            Ok(m) => m,
            Err(why) => {
                // The run is garbage, or garbage followed by a frame whose leading delimiter it swallowed:
                // the longest tail that is a whole frame is that frame.
                // A tail is a candidate only where COBS's chain of codes from its first byte lands exactly on
                // the end (one pass from the back), so a run of garbage costs O(n), not a decode per byte.
                let n = frame.len();
                let mut lands = vec![false; n + 1];
                lands[n] = true;
                for i in (0..n).rev() {
                    let code = usize::from(frame[i]);
                    lands[i] = code != 0 && i + code <= n && lands[i + code];
                }
                let start = n.saturating_sub(MAX_FRAME + 2).max(1);
                let found = (start..n.saturating_sub(2))
                    .filter(|&s| lands[s])
                    .find_map(|s| self.decode(&frame[s..]).ok());
                match why {
                    Refused::Crc if found.is_none() => self.stats.crc_errors += 1,
                    _ => self.stats.bad_frames += 1,
                }
                found?
            }
        };
        self.stats.frames += 1;
        match &m {
            Message::Hello(h) => {
                self.hello = Some(h.clone());
                self.after_hello = true;
            }
            Message::Imu(f) => {
                self.stats.imu_frames += 1;
                let restart =
                    self.after_hello && self.last_imu_seq.is_some_and(|last| f.seq <= last);
                if restart {
                    // The board began again: its sequence restarts, the ultrasound's too.
                    self.stats.restarts += 1;
                    self.last_us_seq = None;
                } else if let Some(last) = self.last_imu_seq {
                    self.stats.lost_imu_frames +=
                        u64::from(f.seq.wrapping_sub(last).wrapping_sub(1));
                }
                self.after_hello = false;
                self.last_imu_seq = Some(f.seq);
            }
            Message::Ultrasound(u) => {
                self.stats.ultrasound_frames += 1;
                let restart =
                    self.after_hello && self.last_us_seq.is_some_and(|last| u.seq <= last);
                if let (Some(last), false) = (self.last_us_seq, restart) {
                    self.stats.lost_ultrasound_frames +=
                        u64::from(u.seq.wrapping_sub(last).wrapping_sub(1));
                }
                self.last_us_seq = Some(u.seq);
            }
            _ => {}
        }
        Some(m)
    }
}

//! Live tracking from the board's byte stream: bytes → protocol decoder → recording → calibration and averaging
//! → the streaming tracker. Feed chunks as they arrive; drain what is new. No I/O, no clock.
use crate::calibration::{calibrate_and_average, CalibrationFile};
use crate::estimator::{Step, TrackSample, Tracker, TrackerSettings};
use crate::recording::protocol::{Decoder, DecoderStats, Hello, RecordingBuilder};
use crate::recording::Recording;
use crate::Result;

/// One decoded sample for the live plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveSensor {
    /// Time, s since the first sample.
    pub time_s: f64,
    /// |a| of the averaged IMUs, m/s².
    pub accel_norm_mps2: f64,
    /// |ω|, rad/s.
    pub gyro_norm_radps: f64,
    /// Toe and heel proximity, m (NaN when absent).
    pub toe_heel_m: [f64; 2],
}

/// A live session.
#[derive(Debug)]
pub struct LiveSession {
    decoder: Decoder,
    builder: RecordingBuilder,
    settings: TrackerSettings,
    calibration: Option<CalibrationFile>,
    tracker: Option<Tracker>,
    tracked: usize,
    sensors: Vec<LiveSensor>,
    samples: Vec<TrackSample>,
    steps: Vec<Step>,
    /// Why tracking stopped, if it did (the decoding and recording go on).
    pub tracking_error: Option<String>,
}

impl LiveSession {
    /// A session; the tracker starts when the first hello gives the sample rate.
    pub fn new(settings: TrackerSettings, calibration: Option<CalibrationFile>) -> Result<Self> {
        // Check the settings now, not at the first hello.
        settings.validate()?;
        Ok(Self {
            decoder: Decoder::new(),
            builder: RecordingBuilder::new(),
            settings,
            calibration,
            tracker: None,
            tracked: 0,
            sensors: Vec::new(),
            samples: Vec::new(),
            steps: Vec::new(),
            tracking_error: None,
        })
    }

    /// Feed bytes from the port.
    pub fn feed(&mut self, bytes: &[u8]) {
        for m in self.decoder.feed(bytes) {
            self.builder.push(&m);
        }
        let rec = &self.builder.recording;
        if self.tracker.is_none() && self.tracking_error.is_none() {
            if let Some(h) = &self.decoder.hello {
                match Tracker::new(&self.settings, h.imu_rate_hz.max(1) as f64) {
                    Ok(t) => self.tracker = Some(t),
                    Err(e) => self.tracking_error = Some(e.to_string()),
                }
            }
        }
        if rec.len() <= self.tracked {
            return;
        }
        let new = tail(rec, self.tracked);
        self.tracked = rec.len();
        let samples = match calibrate_and_average(&new, self.calibration.as_ref()) {
            Ok(s) => s,
            Err(e) => {
                self.tracking_error = Some(e.to_string());
                return;
            }
        };
        for i in 0..samples.time_s.len() {
            let a = samples.accel_in_body_mps2[i];
            let g = samples.gyro_in_body_radps[i];
            let th = new
                .proximity
                .as_ref()
                .map_or([f64::NAN; 2], |p| [p.toe_m[i], p.heel_m[i]]);
            self.sensors.push(LiveSensor {
                time_s: samples.time_s[i],
                accel_norm_mps2: norm(a),
                gyro_norm_radps: norm(g),
                toe_heel_m: th,
            });
            if let Some(t) = &mut self.tracker {
                let prox = th.iter().all(|v| v.is_finite()).then_some(th);
                if let Err(e) = t.push(samples.time_s[i], a, g, prox) {
                    self.tracking_error = Some(e.to_string());
                    self.tracker = None;
                    break;
                }
            }
        }
        if let Some(t) = &mut self.tracker {
            self.samples.extend(t.drain_samples());
            self.steps.extend(t.drain_steps());
        }
    }

    /// New sensor rows since the last call.
    pub fn drain_sensors(&mut self) -> Vec<LiveSensor> {
        std::mem::take(&mut self.sensors)
    }

    /// Tracked samples (positions, stance) finalised since the last call; they lag the sensors by the
    /// detector's window.
    pub fn drain_samples(&mut self) -> Vec<TrackSample> {
        std::mem::take(&mut self.samples)
    }

    /// Steps finalised since the last call.
    pub fn drain_steps(&mut self) -> Vec<Step> {
        std::mem::take(&mut self.steps)
    }

    /// The step of a stance that has just ended, before the detector's flicker hold confirms it
    /// ([`Tracker::tentative_step`]); `None` when there is none. Draw it as tentative: it becomes final
    /// unchanged, or is withdrawn.
    pub fn tentative_step(&self) -> Option<Step> {
        self.tracker.as_ref()?.tentative_step()
    }

    /// Decoder counters.
    pub fn stats(&self) -> &DecoderStats {
        &self.decoder.stats
    }

    /// The board's last hello.
    pub fn hello(&self) -> Option<&Hello> {
        self.decoder.hello.as_ref()
    }

    /// Everything recorded so far (all samples, SI units).
    pub fn recording(&self) -> &Recording {
        &self.builder.recording
    }

    /// The samples from `time_s` on, with the board's metadata (a calibration session recorded live).
    pub fn recording_since(&self, time_s: f64) -> Recording {
        let rec = &self.builder.recording;
        let from = rec.time_s.partition_point(|&t| t < time_s);
        Recording {
            metadata: rec.metadata.clone(),
            ..tail(rec, from)
        }
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The samples of `rec` from `from` on, as a recording (metadata and ultrasound left out).
fn tail(rec: &Recording, from: usize) -> Recording {
    Recording {
        metadata: Default::default(),
        time_s: rec.time_s[from..].to_vec(),
        imus: rec
            .imus
            .iter()
            .map(|s| crate::recording::ImuStream {
                accel_in_body_mps2: s.accel_in_body_mps2[from..].to_vec(),
                gyro_in_body_radps: s.gyro_in_body_radps[from..].to_vec(),
            })
            .collect(),
        proximity: rec.proximity.as_ref().map(|p| crate::recording::Proximity {
            toe_m: p.toe_m[from..].to_vec(),
            heel_m: p.heel_m[from..].to_vec(),
        }),
        ultrasound: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::protocol::{encode, Hello, ImuFrame, Message};

    #[test]
    fn a_byte_stream_in_odd_chunks_is_decoded_and_tracked() {
        let mut wire = encode(&Message::Hello(Hello::default()));
        for k in 0..2000u32 {
            wire.extend(encode(&Message::Imu(ImuFrame {
                time_us: k * 5000,
                seq: k as u16,
                imus: vec![[0, 0, 256, 0, 0, 0]; 2],
                proximity_counts: [300, 300],
            })));
        }
        let mut live = LiveSession::new(TrackerSettings::default(), None).unwrap();
        let mut sensors = 0;
        let mut positions = 0;
        for chunk in wire.chunks(37) {
            live.feed(chunk);
            sensors += live.drain_sensors().len();
            positions += live.drain_samples().len();
        }
        assert_eq!(sensors, 2000);
        assert!(positions > 1500, "{positions} tracked so far");
        assert_eq!(live.recording().len(), 2000);
        assert!(live.tracking_error.is_none());
        assert_eq!(live.stats().crc_errors, 0);
    }
}

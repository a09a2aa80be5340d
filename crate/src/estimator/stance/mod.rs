//! Stance-phase detection (§2.3), three selectable detectors behind one streaming interface.
//!
//! - [`StanceDetectorKind::Paper`]: the paper's three conditions on each sample: proximity (Eq. 8, when
//!   present), 9.3 <= |a| <= 10.3 m/s^2 (Eq. 9) and |ω| < 20 °/s.
//! - [`StanceDetectorKind::Shoe`]: the SHOE / GLRT statistic of Skog et al. 2010 with a fixed threshold.
//! - [`StanceDetectorKind::Adaptive`] (default): the SHOE statistic with a threshold that follows the gait,
//!   in the spirit of the paper's refs [8, 9]: between the recent stance floor and swing peak of log T,
//!   so slow, fast and variable-pace walking all keep their stance phases.
//!
//! The adaptive detector also fills in a stance its threshold missed, where a shallower threshold finds one
//! alone in a long swing (`stance.adaptive_fill_*`).
//!
//! The detector is causal with a look-ahead of half a SHOE window (plus the short-stance filter's hold, and
//! while a filled run is pending, the run and `stance.adaptive_fill_after_s` of swing after it):
//! [`StanceDetector::pop`] returns decisions once final. Batch and streaming use the same code.
mod fill;
pub mod moving;
mod shoe;
pub mod times;

use serde::{Deserialize, Serialize};
pub use shoe::ShoeWindow;
use std::collections::VecDeque;

/// Which detector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StanceDetectorKind {
    /// The paper's fixed thresholds (§2.3).
    Paper,
    /// SHOE with a fixed threshold.
    Shoe,
    /// SHOE with a gait-adaptive threshold.
    Adaptive,
}

/// Stance-detector settings. Defaults are the paper's values where it gives them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StanceSettings {
    /// Which detector runs.
    pub detector: StanceDetectorKind,
    /// Paper, Eq. 9: lower bound of |a| in stance, m/s^2.
    pub accel_min_mps2: f64,
    /// Paper, Eq. 9: upper bound of |a| in stance, m/s^2.
    pub accel_max_mps2: f64,
    /// Paper, §2.3 C3: |ω| must be below this in stance, deg/s.
    pub gyro_max_dps: f64,
    /// Paper, Eq. 8: proximity range must be <= this factor times the initial range (dimensionless).
    pub proximity_factor: f64,
    /// Time over which the initial proximity range D_init is averaged, s.
    pub proximity_init_s: f64,
    /// SHOE window length, s (rounded to an odd number of samples, at least 3).
    pub window_s: f64,
    /// SHOE accelerometer noise, 1-sigma, m/s^2 (weights the specific-force term).
    pub shoe_accel_std_mps2: f64,
    /// SHOE gyroscope noise, 1-sigma, deg/s (weights the angular-rate term).
    pub shoe_gyro_std_dps: f64,
    /// Fixed SHOE threshold γ on T (dimensionless), used by `shoe`.
    pub shoe_threshold: f64,
    /// Adaptive: fraction of the way from the stance floor to the swing peak of log10 T (0..1).
    pub adaptive_fraction: f64,
    /// Adaptive: memory of the floor and peak trackers, s (about two strides).
    pub adaptive_memory_s: f64,
    /// Adaptive: the threshold never goes below this γ, so quiet standing stays stance.
    pub adaptive_min_threshold: f64,
    /// Adaptive: a stance longer than this is a rest, s. When it ends, the floor tracker forgets it, so the
    /// rest's deep floor does not hold the threshold down through the first strides after it (0 = never).
    pub adaptive_rest_s: f64,
    /// Adaptive: the threshold never goes above this γ, so a swing is never stance.
    pub adaptive_max_threshold: f64,
    /// Stance runs shorter than this are discarded as noise, s.
    pub min_stance_s: f64,
    /// Swings shorter than this between two stance phases are detector flicker and become stance, s
    /// (a real swing lasts about 0.3 s or more, even running).
    pub min_swing_s: f64,
    /// Adaptive: a stance the threshold missed is filled in where a shallower threshold finds one with at
    /// least this much swing on both sides, s: alone in a swing too long for one stride (0 = never).
    pub adaptive_fill_after_s: f64,
    /// Adaptive: the shallower threshold's floor lies at most this many decades of T under the swing peak
    /// (decades of log10 T; the threshold is the same fraction of the way from that floor to the peak).
    pub adaptive_fill_depth_decades: f64,
}

impl Default for StanceSettings {
    fn default() -> Self {
        Self {
            detector: StanceDetectorKind::Adaptive,
            accel_min_mps2: 9.3,
            accel_max_mps2: 10.3,
            gyro_max_dps: 20.0,
            proximity_factor: 1.05,
            proximity_init_s: 0.5,
            window_s: 0.05,
            shoe_accel_std_mps2: 0.01,
            shoe_gyro_std_dps: 0.1,
            shoe_threshold: 3.0e5,
            adaptive_fraction: 0.3,
            adaptive_memory_s: 2.5,
            adaptive_min_threshold: 3.0e4,
            adaptive_rest_s: 1.0,
            adaptive_max_threshold: 3.0e7,
            min_stance_s: 0.04,
            min_swing_s: 0.1,
            adaptive_fill_after_s: 0.5,
            adaptive_fill_depth_decades: 2.0,
        }
    }
}

impl StanceSettings {
    /// Check every number, naming the setting that is wrong.
    pub fn validate(&self) -> crate::Result<()> {
        let positive = [
            ("stance.accel_max_mps2", self.accel_max_mps2),
            ("stance.gyro_max_dps", self.gyro_max_dps),
            ("stance.proximity_factor", self.proximity_factor),
            ("stance.window_s", self.window_s),
            ("stance.shoe_accel_std_mps2", self.shoe_accel_std_mps2),
            ("stance.shoe_gyro_std_dps", self.shoe_gyro_std_dps),
            ("stance.shoe_threshold", self.shoe_threshold),
            ("stance.adaptive_memory_s", self.adaptive_memory_s),
            ("stance.adaptive_min_threshold", self.adaptive_min_threshold),
            ("stance.adaptive_max_threshold", self.adaptive_max_threshold),
            (
                "stance.adaptive_fill_depth_decades",
                self.adaptive_fill_depth_decades,
            ),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(crate::error::setting(
                    name,
                    format!("must be a positive number, got {v}"),
                ));
            }
        }
        for (name, v) in [
            ("stance.accel_min_mps2", self.accel_min_mps2),
            ("stance.min_stance_s", self.min_stance_s),
            ("stance.adaptive_rest_s", self.adaptive_rest_s),
            ("stance.min_swing_s", self.min_swing_s),
            ("stance.adaptive_fill_after_s", self.adaptive_fill_after_s),
            ("stance.proximity_init_s", self.proximity_init_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(crate::error::setting(
                    name,
                    format!("must be zero or positive, got {v}"),
                ));
            }
        }
        if self.accel_min_mps2 >= self.accel_max_mps2 {
            return Err(crate::error::setting(
                "stance.accel_min_mps2",
                "must be below stance.accel_max_mps2",
            ));
        }
        if !(self.adaptive_fraction > 0.0 && self.adaptive_fraction < 1.0) {
            return Err(crate::error::setting(
                "stance.adaptive_fraction",
                "must be between 0 and 1",
            ));
        }
        if self.adaptive_min_threshold >= self.adaptive_max_threshold {
            return Err(crate::error::setting(
                "stance.adaptive_min_threshold",
                "must be below stance.adaptive_max_threshold",
            ));
        }
        Ok(())
    }
}

/// One input sample: calibrated, averaged IMU and optional proximity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorInput {
    /// Specific force, m/s^2, body frame.
    pub accel_in_body_mps2: [f64; 3],
    /// Angular rate, rad/s, body frame.
    pub gyro_in_body_radps: [f64; 3],
    /// Toe and heel range, m, when the board has proximity sensors.
    pub toe_heel_m: Option<[f64; 2]>,
}

/// The decision for one sample, with the statistic that made it (for plotting).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceDecision {
    /// Sample index.
    pub index: usize,
    /// In stance.
    pub stance: bool,
    /// Detector statistic: log10 T for SHOE/adaptive; |ω| in deg/s for the paper's detector.
    pub statistic: f64,
    /// The threshold the statistic was compared with, same units.
    pub threshold: f64,
    /// In stance by the shallower threshold alone (`stance.adaptive_fill_after_s`): a stance the normal
    /// threshold missed, filled in.
    pub filled: bool,
}

/// Sliding minimum (`MAX = false`) or maximum over a trailing window (monotonic deque, O(1) amortised; it
/// grows with the entries it holds, at most `window` + 1).
#[derive(Debug, Clone)]
struct SlidingExtreme<const MAX: bool> {
    window: usize,
    deque: VecDeque<(usize, f64)>,
}

impl<const MAX: bool> SlidingExtreme<MAX> {
    fn new(window: usize) -> Self {
        Self {
            window: window.max(1),
            deque: VecDeque::new(),
        }
    }

    /// The extreme over the window that ended at the last entry pushed, if any.
    fn current(&self) -> Option<f64> {
        self.deque.front().map(|f| f.1)
    }

    /// Forget every entry (keeps the allocation).
    fn clear(&mut self) {
        self.deque.clear();
    }

    fn push(&mut self, index: usize, v: f64) -> f64 {
        // Drop entries that the new value dominates, from the back.
        while let Some(&(_, back)) = self.deque.back() {
            let dominated = if MAX { back <= v } else { back >= v };
            if !dominated {
                break;
            }
            self.deque.pop_back();
        }
        self.deque.push_back((index, v));
        // Drop entries that left the window, from the front (the newest entry always stays).
        while let Some(&(i, _)) = self.deque.front() {
            if i + self.window > index {
                break;
            }
            self.deque.pop_front();
        }
        self.deque.front().map_or(v, |f| f.1)
    }
}

/// Streaming stance detector.
#[derive(Debug, Clone)]
pub struct StanceDetector {
    settings: StanceSettings,
    shoe: ShoeWindow,
    floor: SlidingExtreme<false>,
    peak: SlidingExtreme<true>,
    /// Samples in the current run of raw (unfiltered) stance decisions.
    raw_stance_run: usize,
    /// `adaptive_rest_s` in samples.
    rest_samples: usize,
    /// Samples since the last raw stance decision, and `adaptive_fill_after_s` in samples (0 = off).
    since_stance: usize,
    fill_after_samples: usize,
    /// The current raw stance run began under the shallower threshold.
    in_fill: bool,
    /// Holds a filled run until it is known whether it stands alone in a long swing.
    fill_gate: fill::FillGate,
    gated: VecDeque<StanceDecision>,
    prox_init: Option<[f64; 2]>,
    prox_sum: [f64; 2],
    prox_count: usize,
    prox_init_samples: usize,
    pushed: usize,
    /// log10 of the adaptive minimum, maximum and the fixed SHOE threshold.
    log10_thresholds: [f64; 3],
    short_stance: ShortRunFilter,
    short_swing: ShortRunFilter,
    staged: VecDeque<StanceDecision>,
    ready: VecDeque<StanceDecision>,
}

impl StanceDetector {
    /// A detector for samples at `sample_rate_hz`.
    pub fn new(settings: &StanceSettings, sample_rate_hz: f64) -> crate::Result<Self> {
        settings.validate()?;
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(crate::error::setting(
                "sample_rate_hz",
                format!("must be positive, got {sample_rate_hz}"),
            ));
        }
        let half = ((settings.window_s * sample_rate_hz / 2.0).round() as usize).max(1);
        let memory = (settings.adaptive_memory_s * sample_rate_hz).round() as usize;
        Ok(Self {
            settings: settings.clone(),
            shoe: ShoeWindow::new(
                half,
                settings.shoe_accel_std_mps2,
                settings.shoe_gyro_std_dps.to_radians(),
            ),
            floor: SlidingExtreme::new(memory),
            peak: SlidingExtreme::new(memory),
            raw_stance_run: 0,
            rest_samples: (settings.adaptive_rest_s * sample_rate_hz).round() as usize,
            since_stance: 0,
            fill_after_samples: (settings.adaptive_fill_after_s * sample_rate_hz).round() as usize,
            in_fill: false,
            fill_gate: fill::FillGate::new(
                (settings.adaptive_fill_after_s * sample_rate_hz).round() as usize,
                (fill::MAX_FILLED_RUN_S * sample_rate_hz).round() as usize,
                (settings.min_stance_s * sample_rate_hz).round() as usize,
            ),
            gated: VecDeque::new(),
            prox_init: None,
            prox_sum: [0.0; 2],
            prox_count: 0,
            prox_init_samples: ((settings.proximity_init_s * sample_rate_hz).round() as usize)
                .max(1),
            pushed: 0,
            log10_thresholds: [
                settings.adaptive_min_threshold.log10(),
                settings.adaptive_max_threshold.log10(),
                settings.shoe_threshold.log10(),
            ],
            short_stance: ShortRunFilter::new(
                true,
                (settings.min_stance_s * sample_rate_hz).round() as usize,
                false,
            ),
            short_swing: ShortRunFilter::new(
                false,
                (settings.min_swing_s * sample_rate_hz).round() as usize,
                true,
            ),
            staged: VecDeque::new(),
            ready: VecDeque::new(),
        })
    }

    /// Add one sample. Final decisions become available from [`StanceDetector::pop`].
    pub fn push(&mut self, s: &DetectorInput) {
        let index = self.pushed;
        self.pushed += 1;
        if let Some(p) = s.toe_heel_m {
            if self.prox_count < self.prox_init_samples {
                self.prox_sum[0] += p[0];
                self.prox_sum[1] += p[1];
                self.prox_count += 1;
                let n = self.prox_count as f64;
                self.prox_init = Some([self.prox_sum[0] / n, self.prox_sum[1] / n]);
            }
        }
        match self.settings.detector {
            StanceDetectorKind::Paper => {
                let d = self.paper_decision(index, s);
                self.filter(d);
            }
            _ => {
                if let Some((i, t)) = self.shoe.push(s) {
                    let d = self.shoe_decision(i, t);
                    self.fill_gate.push(d, &mut self.gated);
                    self.filter_gated();
                }
            }
        }
    }

    /// Flush at the end of the data: decide the samples still inside the window.
    pub fn finish(&mut self) {
        while let Some((i, t)) = self.shoe.flush_one() {
            let d = self.shoe_decision(i, t);
            self.fill_gate.push(d, &mut self.gated);
        }
        self.fill_gate.finish(&mut self.gated);
        self.filter_gated();
        self.flush_filters();
    }

    /// Next final decision, in sample order.
    pub fn pop(&mut self) -> Option<StanceDecision> {
        self.ready.pop_front()
    }

    /// A stance has ended, but only provisionally: a swing has begun after it and is still shorter than
    /// `min_swing_s`, so the swing's decisions are held back (a swing that short inside a stance is flicker and
    /// is filled). Every decision before the swing has been taken by [`StanceDetector::pop`].
    pub fn stance_end_held(&self) -> bool {
        let swing = &self.short_swing;
        swing.other_seen && !swing.confirmed && !swing.held.is_empty() && self.ready.is_empty()
    }

    fn paper_decision(&self, index: usize, s: &DetectorInput) -> StanceDecision {
        let st = &self.settings;
        let a = norm(s.accel_in_body_mps2);
        let w_dps = norm(s.gyro_in_body_radps).to_degrees();
        // Eq. (8): C1 = D_k <= 1.05 D_init, for toe and heel
        let c1 = match (s.toe_heel_m, self.prox_init) {
            (Some(d), Some(d0)) => {
                d[0] <= st.proximity_factor * d0[0] && d[1] <= st.proximity_factor * d0[1]
            }
            _ => true,
        };
        // Eq. (9): C2 = 9.3 <= |a_c| <= 10.3 m/s^2
        let c2 = a >= st.accel_min_mps2 && a <= st.accel_max_mps2;
        // §2.3 C3: |ω_c| < 20 °/s
        let c3 = w_dps < st.gyro_max_dps;
        StanceDecision {
            index,
            stance: c1 && c2 && c3,
            statistic: w_dps,
            threshold: st.gyro_max_dps,
            filled: false,
        }
    }

    fn shoe_decision(&mut self, index: usize, t: f64) -> StanceDecision {
        let st = &self.settings;
        let log_t = t.max(1e-12).log10();
        let threshold = match st.detector {
            StanceDetectorKind::Adaptive => {
                let floor = self.floor.push(index, log_t);
                let peak = self.peak.push(index, log_t);
                // log γ_k = floor + α (peak − floor), clamped to [γ_min, γ_max]
                let adaptive = floor + st.adaptive_fraction * (peak - floor);
                let normal = adaptive.clamp(self.log10_thresholds[0], self.log10_thresholds[1]);
                // A swing already `adaptive_fill_after_s` long: the shallower threshold too. A run under it
                // alone is a filled run (`fill::FillGate` keeps it only if a long swing follows it too).
                let fill = self.fill_after_samples > 0
                    && (self.in_fill || self.since_stance >= self.fill_after_samples);
                if fill {
                    let shallow = fill::shallow_threshold(
                        floor,
                        peak,
                        st.adaptive_fraction,
                        st.adaptive_fill_depth_decades,
                    )
                    .clamp(self.log10_thresholds[0], self.log10_thresholds[1]);
                    if log_t < normal {
                        // Under the normal threshold: a stance of its own, not a filled one.
                        self.in_fill = false;
                    } else if log_t < shallow {
                        self.in_fill = true;
                    }
                    if self.in_fill {
                        shallow.max(normal)
                    } else {
                        normal
                    }
                } else {
                    normal
                }
            }
            _ => self.log10_thresholds[2],
        };
        let stance = log_t < threshold;
        if stance {
            self.raw_stance_run += 1;
            self.since_stance = 0;
        } else {
            self.since_stance += 1;
            self.in_fill = false;
            if self.rest_samples > 0 && self.raw_stance_run >= self.rest_samples {
                // A rest has ended: the floor is learnt again from the gait that follows.
                self.floor.clear();
            }
            self.raw_stance_run = 0;
        }
        StanceDecision {
            index,
            stance,
            statistic: log_t,
            threshold,
            filled: stance && self.in_fill,
        }
    }

    fn filter_gated(&mut self) {
        while let Some(d) = self.gated.pop_front() {
            self.filter(d);
        }
    }

    /// Drop stance runs shorter than `min_stance_s`, then fill swings shorter than `min_swing_s`.
    fn filter(&mut self, d: StanceDecision) {
        self.short_stance.push(d, &mut self.staged);
        while let Some(d) = self.staged.pop_front() {
            self.short_swing.push(d, &mut self.ready);
        }
    }

    fn flush_filters(&mut self) {
        self.short_stance.finish(&mut self.staged);
        while let Some(d) = self.staged.pop_front() {
            self.short_swing.push(d, &mut self.ready);
        }
        self.short_swing.finish(&mut self.ready);
    }
}

/// Flips runs of one decision value shorter than `min_len`. A run is held until it is long enough (then it is
/// final) or ends (then it is flipped). With `bounded_only`, only runs with the other value on both sides flip:
/// a short swing inside a stance is filled, a short swing at the start or end of the data is not.
#[derive(Debug, Clone)]
struct ShortRunFilter {
    value: bool,
    min_len: usize,
    bounded_only: bool,
    held: Vec<StanceDecision>,
    confirmed: bool,
    other_seen: bool,
}

impl ShortRunFilter {
    fn new(value: bool, min_len: usize, bounded_only: bool) -> Self {
        Self {
            value,
            min_len,
            bounded_only,
            held: Vec::new(),
            confirmed: false,
            other_seen: false,
        }
    }

    fn push(&mut self, d: StanceDecision, out: &mut VecDeque<StanceDecision>) {
        if d.stance == self.value {
            if self.confirmed {
                out.push_back(d);
            } else {
                self.held.push(d);
                if self.held.len() >= self.min_len {
                    self.confirmed = true;
                    out.extend(self.held.drain(..));
                }
            }
            return;
        }
        self.release(true, out);
        self.confirmed = false;
        self.other_seen = true;
        out.push_back(d);
    }

    fn finish(&mut self, out: &mut VecDeque<StanceDecision>) {
        self.release(false, out);
    }

    /// Release a held (short) run that ended; `bounded_right` when the other value follows it.
    fn release(&mut self, bounded_right: bool, out: &mut VecDeque<StanceDecision>) {
        let flip =
            !self.held.is_empty() && (!self.bounded_only || (self.other_seen && bounded_right));
        out.extend(self.held.drain(..).map(|mut d| {
            if flip {
                d.stance = !d.stance;
            }
            d
        }));
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(pattern: &str, filter: &mut ShortRunFilter) -> String {
        let mut out = VecDeque::new();
        for (index, c) in pattern.chars().enumerate() {
            let d = StanceDecision {
                index,
                stance: c == 'S',
                statistic: 0.0,
                threshold: 0.0,
                filled: false,
            };
            filter.push(d, &mut out);
        }
        filter.finish(&mut out);
        assert!(
            out.iter().enumerate().all(|(i, d)| d.index == i),
            "order kept"
        );
        out.iter()
            .map(|d| if d.stance { 'S' } else { '.' })
            .collect()
    }

    #[test]
    fn short_stances_are_dropped_and_short_swings_inside_a_stance_filled() {
        assert_eq!(
            run("..SS...SSSS..S", &mut ShortRunFilter::new(true, 3, false)),
            ".......SSSS..."
        );
        // A 2-sample swing between stances is filled; the ones at the start and end are not.
        assert_eq!(
            run("..SSS..SSS.", &mut ShortRunFilter::new(false, 3, true)),
            "..SSSSSSSS."
        );
        assert_eq!(
            run("SSS...SSS", &mut ShortRunFilter::new(false, 3, true)),
            "SSS...SSS"
        );
    }

    #[test]
    fn shoe_running_sums_equal_the_direct_formula() {
        let samples: Vec<DetectorInput> = (0..40)
            .map(|k| {
                let t = k as f64 * 0.01;
                DetectorInput {
                    accel_in_body_mps2: [(3.0 * t).sin(), 0.5 * t, 9.8 + (7.0 * t).cos()],
                    gyro_in_body_radps: [0.1 * t, (5.0 * t).sin(), 0.02],
                    toe_heel_m: None,
                }
            })
            .collect();
        let (half, sa, sg) = (2usize, 0.01, 0.1f64.to_radians());
        let mut w = ShoeWindow::new(half, sa, sg);
        let mut got: Vec<(usize, f64)> = samples.iter().filter_map(|s| w.push(s)).collect();
        while let Some(x) = w.flush_one() {
            got.push(x);
        }
        assert_eq!(got.len(), samples.len());
        for (k, t) in got {
            let win = &samples[k.saturating_sub(half)..(k + half + 1).min(samples.len())];
            let mean: Vec<f64> = (0..3)
                .map(|i| {
                    win.iter().map(|s| s.accel_in_body_mps2[i]).sum::<f64>() / win.len() as f64
                })
                .collect();
            let n = (mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]).sqrt();
            let direct: f64 = win
                .iter()
                .map(|s| {
                    let a = s.accel_in_body_mps2;
                    let da: f64 = (0..3).map(|i| (a[i] - 9.80665 * mean[i] / n).powi(2)).sum();
                    let w2: f64 = s.gyro_in_body_radps.iter().map(|v| v * v).sum();
                    da / (sa * sa) + w2 / (sg * sg)
                })
                .sum::<f64>()
                / win.len() as f64;
            assert!(
                (t - direct).abs() < 1e-6 * direct.max(1.0),
                "sample {k}: {t} vs {direct}"
            );
        }
    }

    #[test]
    fn paper_detector_applies_the_three_conditions() {
        let mut s = StanceSettings {
            detector: StanceDetectorKind::Paper,
            min_stance_s: 0.0,
            min_swing_s: 0.0,
            ..Default::default()
        };
        s.proximity_init_s = 0.02;
        let mut d = StanceDetector::new(&s, 100.0).unwrap();
        let at = |a: f64, w_dps: f64, prox: f64| DetectorInput {
            accel_in_body_mps2: [0.0, 0.0, a],
            gyro_in_body_radps: [w_dps.to_radians(), 0.0, 0.0],
            toe_heel_m: Some([prox, prox]),
        };
        let inputs = [
            at(9.8, 1.0, 0.02),
            at(9.8, 1.0, 0.02),
            at(9.8, 25.0, 0.02),
            at(10.5, 1.0, 0.02),
            at(9.8, 1.0, 0.0215),
            at(9.8, 1.0, 0.0205),
        ];
        for i in &inputs {
            d.push(i);
        }
        d.finish();
        let got: Vec<bool> = std::iter::from_fn(|| d.pop()).map(|x| x.stance).collect();
        // gyro 25 °/s fails C3; |a| 10.5 fails C2; a proximity range 7.5 % above D_init fails C1 (Eq. 8).
        assert_eq!(got, vec![true, true, false, false, false, true]);
    }

    /// Stance runs (first sample, last sample) the detector finds at 200 Hz: 3 s at rest, then gait cycles of
    /// 0.6 s swing (|ω| = 5 rad/s, log10 T ≈ 6.9) and 0.5 s stance (|ω| = 0.35 rad/s, log10 T ≈ 4.6, just above
    /// the adaptive threshold's lowest value, as in a brisk walk).
    fn stances_after_a_rest(settings: &StanceSettings) -> Vec<(usize, usize)> {
        let rate = 200.0;
        let mut d = StanceDetector::new(settings, rate).unwrap();
        let rest = 600;
        let cycle = 220;
        let n = rest + 6 * cycle;
        let mut decisions = Vec::new();
        for i in 0..n {
            let w = if i < rest {
                0.0
            } else if (i - rest) % cycle < 120 {
                5.0
            } else {
                0.35
            };
            d.push(&DetectorInput {
                accel_in_body_mps2: [0.0, 0.0, 9.81],
                gyro_in_body_radps: [0.0, 0.0, w],
                toe_heel_m: None,
            });
            decisions.extend(std::iter::from_fn(|| d.pop()));
        }
        d.finish();
        decisions.extend(std::iter::from_fn(|| d.pop()));
        let mut runs = Vec::new();
        for k in 0..decisions.len() {
            let starts = decisions[k].stance && (k == 0 || !decisions[k - 1].stance);
            if starts {
                let len = decisions[k..].iter().take_while(|x| x.stance).count();
                runs.push((k, k + len - 1));
            }
        }
        runs
    }

    /// Stance runs (first, last sample, whether filled) at 200 Hz for a walk given as segments of (samples, |ω|
    /// in rad/s), the specific force at g throughout.
    fn runs_of(settings: &StanceSettings, segments: &[(usize, f64)]) -> Vec<(usize, usize, bool)> {
        let mut d = StanceDetector::new(settings, 200.0).unwrap();
        let mut decisions = Vec::new();
        for &(n, w) in segments {
            for _ in 0..n {
                d.push(&DetectorInput {
                    accel_in_body_mps2: [0.0, 0.0, 9.81],
                    gyro_in_body_radps: [0.0, 0.0, w],
                    toe_heel_m: None,
                });
                decisions.extend(std::iter::from_fn(|| d.pop()));
            }
        }
        d.finish();
        decisions.extend(std::iter::from_fn(|| d.pop()));
        let mut runs = Vec::new();
        for k in 0..decisions.len() {
            assert_eq!(decisions[k].index, k);
            assert!(!decisions[k].filled || decisions[k].stance);
            if decisions[k].stance && (k == 0 || !decisions[k - 1].stance) {
                let len = decisions[k..].iter().take_while(|x| x.stance).count();
                runs.push((k, k + len - 1, decisions[k].filled));
            }
        }
        runs
    }

    /// A run after a 3 s rest: 0.6 s swings (|ω| = 5 rad/s, log10 T ≈ 6.9) and 0.2 s stances (0.35 rad/s, log10 T
    /// ≈ 4.6), the fourth stance shallow (0.875 rad/s, log10 T ≈ 5.4: above the threshold, 4.6 + 0.3 (6.9 − 4.6)
    /// = 5.3, under the shallower one, 4.9 + 0.3 (6.9 − 4.9) = 5.5), then `tail`.
    fn run_with_a_shallow_stance(tail: &[(usize, f64)]) -> Vec<(usize, f64)> {
        let mut segments = vec![(600, 0.0)];
        for k in 0..6 {
            segments.push((120, 5.0));
            segments.push((40, if k == 3 { 0.875 } else { 0.35 }));
        }
        segments.extend_from_slice(tail);
        segments
    }

    #[test]
    fn a_stance_missed_alone_in_a_long_swing_is_filled_in() {
        let walk = run_with_a_shallow_stance(&[(120, 5.0), (100, 0.0)]);
        let runs = runs_of(&StanceSettings::default(), &walk);
        // The rest, six stances and the final rest; the fourth stance filled.
        assert_eq!(runs.len(), 8, "{runs:?}");
        let fourth = runs[4];
        let start = 600 + 3 * 160 + 120;
        assert!(fourth.2, "{runs:?}");
        assert!(
            fourth.0.abs_diff(start) <= 6 && fourth.1.abs_diff(start + 39) <= 6,
            "{runs:?}"
        );
        assert_eq!(runs.iter().filter(|r| r.2).count(), 1, "{runs:?}");
        // Off, it is missed: one stride of two.
        let off = StanceSettings {
            adaptive_fill_after_s: 0.0,
            ..StanceSettings::default()
        };
        let runs = runs_of(&off, &walk);
        assert_eq!(runs.len(), 7, "{runs:?}");
        assert!(runs.iter().all(|r| !r.2));
    }

    #[test]
    fn a_shallow_dip_close_to_a_stance_is_not_filled() {
        // The foot slowing into a stance: a shallow dip that runs into a stance the threshold finds, or that a
        // stance follows within 0.5 s. Neither is a stance of its own, and the stance does not start early.
        let approach = [(20, 0.875), (40, 0.35)];
        let soon_after = [(20, 0.875), (60, 5.0), (40, 0.35)];
        for (name, tail) in [
            ("runs into", &approach[..]),
            ("followed by", &soon_after[..]),
        ] {
            let mut walk = vec![(600, 0.0)];
            for _ in 0..4 {
                walk.extend([(120, 5.0), (40, 0.35)]);
            }
            walk.push((120, 5.0));
            walk.extend_from_slice(tail);
            walk.push((120, 5.0));
            let runs = runs_of(&StanceSettings::default(), &walk);
            assert_eq!(runs.len(), 6, "{name}: {runs:?}");
            assert!(runs.iter().all(|r| !r.2), "{name}: {runs:?}");
            let last_stance_start =
                600 + 4 * 160 + 120 + tail[..tail.len() - 1].iter().map(|t| t.0).sum::<usize>();
            assert!(
                runs[5].0.abs_diff(last_stance_start) <= 6,
                "{name}: {runs:?}"
            );
        }
    }

    #[test]
    fn a_long_shallow_stretch_is_neither_held_long_nor_filled() {
        // After a walk, 10 s at the shallow level (a foot moving slowly, a sensor on a vibrating table): the
        // detector's decisions lag the samples by no more than the longest filled run, and none is filled.
        let mut d = StanceDetector::new(&StanceSettings::default(), 200.0).unwrap();
        let mut walk = run_with_a_shallow_stance(&[]);
        walk.extend([(120, 5.0), (2000, 0.875)]);
        let (mut pushed, mut popped, mut most_behind) = (0usize, Vec::new(), 0usize);
        for (n, w) in walk {
            for _ in 0..n {
                d.push(&DetectorInput {
                    accel_in_body_mps2: [0.0, 0.0, 9.81],
                    gyro_in_body_radps: [0.0, 0.0, w],
                    toe_heel_m: None,
                });
                pushed += 1;
                popped.extend(std::iter::from_fn(|| d.pop()));
                most_behind = most_behind.max(pushed - popped.len());
            }
        }
        let limit = ((fill::MAX_FILLED_RUN_S + 0.1) * 200.0) as usize;
        assert!(
            most_behind <= limit,
            "{most_behind} samples behind, limit {limit}"
        );
        let stretch = &popped[popped.len() - 1800..];
        assert!(
            stretch.iter().all(|x| !x.filled),
            "nothing in the stretch is filled"
        );
    }

    #[test]
    fn the_first_stances_after_a_rest_are_found() {
        let runs = stances_after_a_rest(&StanceSettings::default());
        // The rest, then one stance in each of the six cycles.
        assert_eq!(runs.len(), 7, "{runs:?}");
        assert!(runs[0].0 == 0 && runs[0].1 >= 590, "{runs:?}");
        for (k, r) in runs[1..].iter().enumerate() {
            let start = 600 + k * 220 + 120;
            assert!(
                r.0.abs_diff(start) <= 6 && r.1.abs_diff(start + 99) <= 6,
                "cycle {k}: {r:?}"
            );
        }
        // Without forgetting the rest, its deep floor holds the threshold at its lowest value for the floor
        // tracker's memory (2.5 s), and the stances in it are lost (unless filled in: filling off here).
        let settings = StanceSettings {
            adaptive_rest_s: 0.0,
            adaptive_fill_after_s: 0.0,
            ..StanceSettings::default()
        };
        let runs = stances_after_a_rest(&settings);
        assert!(runs.len() < 7, "{runs:?}");
        assert!(runs[1].0 > 600 + 2 * 220, "{runs:?}");
    }

    #[test]
    fn sliding_extremes_match_a_brute_force_window() {
        // Values with runs, repeats and plateaus (a hash of the index, coarsely quantised).
        let mut values: Vec<f64> = (0..2000u64)
            .map(|i| ((i.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 58) as f64).min(40.0))
            .collect();
        // Long monotonic runs fill the deque, so its ring has to grow.
        values.extend((0..300).map(|i| 100.0 - i as f64));
        values.extend((0..300).map(|i| i as f64));
        for window in [1, 2, 3, 7, 64, 200, 1000] {
            let (mut lo, mut hi) = (
                SlidingExtreme::<false>::new(window),
                SlidingExtreme::<true>::new(window),
            );
            for (i, &v) in values.iter().enumerate() {
                let past = &values[(i + 1).saturating_sub(window)..=i];
                let want_lo = past.iter().copied().fold(f64::INFINITY, f64::min);
                let want_hi = past.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(lo.push(i, v), want_lo, "min, window {window}, sample {i}");
                assert_eq!(hi.push(i, v), want_hi, "max, window {window}, sample {i}");
            }
        }
    }

    #[test]
    fn windows_longer_than_the_data_cost_no_memory_up_front() {
        // 10^9 s windows at 200 Hz would be 10^11 samples; the buffers grow with the data instead.
        let settings = StanceSettings {
            window_s: 1e9,
            adaptive_memory_s: 1e9,
            ..Default::default()
        };
        let mut d = StanceDetector::new(&settings, 200.0).unwrap();
        let still = DetectorInput {
            accel_in_body_mps2: [0.0, 0.0, 9.81],
            gyro_in_body_radps: [0.0; 3],
            toe_heel_m: None,
        };
        for _ in 0..500 {
            d.push(&still);
        }
        d.finish();
        let decisions: Vec<StanceDecision> = std::iter::from_fn(|| d.pop()).collect();
        assert_eq!(decisions.len(), 500);
        assert!(decisions
            .iter()
            .all(|x| x.stance && x.statistic.is_finite()));
    }
}

//! Gyroscope saturation repair. A foot's pitch rate in a running swing exceeds many gyros' range (gdins walk 35
//! sits at its ±8.85 rad/s limit for up to 35 samples; the pyshoe-vicon running trials at ±9.1 rad/s), and the
//! rotation lost on the clipped plateau (tenths of a radian) tilts the INS for the rest of the swing: metres
//! per second of velocity error at the next stance.
//!
//! A clipped run is repaired from its shoulders: a quadratic in time is fitted by least squares to the `K`
//! unclipped samples either side and replaces the run where it exceeds the measurement,
//! ω̂(t) = s · max(s · (c₀ + c₁ t + c₂ t²), |ω(t)|) with s the run's sign. The repair is uncertain, so each
//! repaired sample carries a process-noise variance of half its correction squared, (½ (ω̂ − ω))², added to
//! the gyro's white noise in the EKF's Q.
//!
//! The range is the setting `ekf.gyro_range_dps`, or inferred: the largest |ω| seen so far on the axis, when
//! above `ekf.gyro_saturation_min_dps`. A run is clipped where at least `MIN_RUN` successive samples are within
//! `HOT_FRACTION` of the range. A true smooth peak that passes for a clipped run is refitted by a quadratic
//! through its own shoulders, which reproduces it: a repair that lifts a run by less than `PEAK_LIFT_FRACTION`
//! of the range is not made. Streaming: a sample that can no longer be part of a clipped run (cold on every
//! axis, or inside a run already decided) passes at once; one that may be part of one (within the warm level
//! of the range, a swing's peak) waits `max_run + K + 1` samples, and the samples after it wait with it. So a
//! stance is delayed only when it begins within that delay of a peak. The output is the same, to the bit, as
//! with the delay on every sample: deciding a run sooner would infer a range from fewer samples.
use std::collections::VecDeque;

/// Unclipped samples fitted on each side of a clipped run.
const K: usize = 4;
/// A sample is clipped when |ω| ≥ (1 − HOT_FRACTION) × range (soft limits round the plateau off by ~1 %).
const HOT_FRACTION: f64 = 0.015;
/// The run repaired extends over the samples above this fraction of the range (the plateau's shoulders).
const WARM_FRACTION: f64 = 0.955;
/// Successive clipped samples that make a run.
const MIN_RUN: usize = 3;
/// A run whose repair would lift it by less than this fraction of the range is a true peak, not a clip.
const PEAK_LIFT_FRACTION: f64 = 0.02;

/// One sample passing through: its time, gyro (repaired in place) and the repair's variance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repairable<T> {
    /// Sample time, s.
    pub time_s: f64,
    /// Angular rate, rad/s, body frame (repaired when it was clipped).
    pub gyro_in_body_radps: [f64; 3],
    /// Variance of the repair per axis, (rad/s)² (0 where the sample was not repaired).
    pub repair_var_radps2: [f64; 3],
    /// Whatever else travels with the sample.
    pub rest: T,
}

/// Streaming repair of clipped gyro runs.
#[derive(Debug, Clone)]
pub struct GyroDesaturator<T> {
    /// Fixed range, rad/s, or `None` to infer it.
    range_radps: Option<f64>,
    /// An inferred range below this is no saturation, rad/s.
    min_range_radps: f64,
    /// Largest |ω| seen per axis, rad/s.
    max_abs_radps: [f64; 3],
    /// Samples waiting; `buf[0]` is the oldest.
    buf: VecDeque<Repairable<T>>,
    /// The last `K` samples released (time and gyro), for the fit's left shoulder.
    history: VecDeque<(f64, [f64; 3])>,
    /// Per axis: samples at the front of `buf` already inside a repaired (or skipped) run.
    done_until: [usize; 3],
    /// The longest run repaired, samples.
    max_run: usize,
    /// Clipped runs repaired.
    pub repaired_runs: usize,
    /// Clipped runs left as they are: too long, or without unclipped shoulders.
    pub unrepaired_runs: usize,
}

impl<T: Copy> GyroDesaturator<T> {
    /// `range_dps`: the gyro's range, °/s, or 0 to infer it; runs up to `max_run_s` at `sample_rate_hz` are
    /// repaired.
    pub fn new(range_dps: f64, min_range_dps: f64, max_run_s: f64, sample_rate_hz: f64) -> Self {
        Self {
            range_radps: (range_dps > 0.0).then(|| range_dps.to_radians()),
            min_range_radps: min_range_dps.to_radians(),
            max_abs_radps: [0.0; 3],
            buf: VecDeque::new(),
            history: VecDeque::with_capacity(K + 1),
            done_until: [0; 3],
            max_run: ((max_run_s * sample_rate_hz).round() as usize).max(MIN_RUN),
            repaired_runs: 0,
            unrepaired_runs: 0,
        }
    }

    /// Add a sample; returns the samples now final, oldest first, into `out`.
    pub fn push(&mut self, s: Repairable<T>, out: &mut Vec<Repairable<T>>) {
        self.take(s);
        while self.buf.len() > self.max_run + K + 1 || self.front_is_final() {
            self.release(out);
        }
    }

    /// Buffer `s` and let its |ω| raise the inferred ranges.
    fn take(&mut self, s: Repairable<T>) {
        for a in 0..3 {
            self.max_abs_radps[a] = self.max_abs_radps[a].max(s.gyro_in_body_radps[a].abs());
        }
        self.buf.push_back(s);
    }

    /// Whether `buf[0]` can no longer change: on every axis it is inside a run already decided, or below the
    /// warm level of any range the axis can still have (an inferred range only grows, from at least
    /// `min_range_radps`). Releasing it now gives what the full delay would: `try_repair` leaves it alone.
    fn front_is_final(&self) -> bool {
        let Some(s) = self.buf.front() else {
            return false;
        };
        (0..3).all(|axis| {
            let floor = self.range(axis).unwrap_or(self.min_range_radps);
            self.done_until[axis] > 0 || s.gyro_in_body_radps[axis].abs() < WARM_FRACTION * floor
        })
    }

    /// End of data: release everything.
    pub fn finish(&mut self, out: &mut Vec<Repairable<T>>) {
        while !self.buf.is_empty() {
            self.release(out);
        }
    }

    fn range(&self, axis: usize) -> Option<f64> {
        match self.range_radps {
            Some(r) => Some(r),
            None => {
                let r = self.max_abs_radps[axis];
                (r >= self.min_range_radps).then_some(r)
            }
        }
    }

    fn release(&mut self, out: &mut Vec<Repairable<T>>) {
        for axis in 0..3 {
            if self.done_until[axis] == 0 {
                self.try_repair(axis);
            }
        }
        let s = self.buf.pop_front().expect("release on a non-empty buffer");
        for d in &mut self.done_until {
            *d = d.saturating_sub(1);
        }
        if self.history.len() == K {
            self.history.pop_front();
        }
        self.history.push_back((s.time_s, s.gyro_in_body_radps));
        out.push(s);
    }

    /// If a clipped run on `axis` starts at `buf[0]`, repair it (when it is complete and short enough) and mark
    /// it done.
    fn try_repair(&mut self, axis: usize) {
        let Some(range) = self.range(axis) else {
            return;
        };
        let w = |s: &Repairable<T>| s.gyro_in_body_radps[axis];
        let warm = |v: f64| v.abs() >= WARM_FRACTION * range;
        let hot = |v: f64| v.abs() >= (1.0 - HOT_FRACTION) * range;
        if !warm(w(&self.buf[0])) {
            return;
        }
        // The warm region from buf[0], and its longest run of clipped samples.
        let (mut end, mut run, mut longest) = (0, 0, 0);
        while end < self.buf.len() && warm(w(&self.buf[end])) {
            run = if hot(w(&self.buf[end])) { run + 1 } else { 0 };
            longest = longest.max(run);
            end += 1;
        }
        self.done_until[axis] = end;
        if longest < MIN_RUN {
            return;
        }
        let sign = w(&self.buf[0]).signum();
        // K shoulders either side: the history before, and K samples after the region, all unclipped.
        if end + K > self.buf.len() || self.history.len() < K || end > self.max_run {
            self.unrepaired_runs += 1;
            return;
        }
        let t0 = self.buf[0].time_s;
        let after = (end..end + K).map(|i| (self.buf[i].time_s, w(&self.buf[i])));
        let points: Vec<(f64, f64)> = self
            .history
            .iter()
            .map(|&(t, g)| (t, g[axis]))
            .chain(after)
            .map(|(t, v)| (t - t0, v))
            .collect();
        if points.iter().any(|&(_, v)| warm(v) || v.signum() != sign) {
            self.unrepaired_runs += 1;
            return;
        }
        let Some(c) = fit_quadratic(&points) else {
            self.unrepaired_runs += 1;
            return;
        };
        // ω̂ = s · max(s · (c₀ + c₁ t + c₂ t²), |ω|)
        let repair = |s: &Repairable<T>| {
            let t = s.time_s - t0;
            let fit = c[0] + c[1] * t + c[2] * t * t;
            sign * (sign * fit).max(w(s).abs())
        };
        // A curve through the shoulders that hardly rises above the run is a true peak's: left as it is.
        let lift = self
            .buf
            .iter()
            .take(end)
            .map(|s| (repair(s) - w(s)).abs())
            .fold(0.0, f64::max);
        if lift < PEAK_LIFT_FRACTION * range {
            return;
        }
        for s in self.buf.iter_mut().take(end) {
            let (v, repaired) = (w(s), repair(s));
            s.gyro_in_body_radps[axis] = repaired;
            // σ² = (½ (ω̂ − ω))²
            s.repair_var_radps2[axis] = (0.5 * (repaired - v)).powi(2);
        }
        self.repaired_runs += 1;
    }
}

/// Least-squares c₀ + c₁ t + c₂ t² through `points` (t, v): the normal equations (AᵀA) c = Aᵀv, solved by
/// Cramer's rule (AᵀA is 3 × 3 and symmetric, with the power sums m_j = Σ tʲ).
fn fit_quadratic(points: &[(f64, f64)]) -> Option<[f64; 3]> {
    let (mut m, mut r) = ([0.0f64; 5], [0.0f64; 3]);
    for &(t, v) in points {
        let mut p = 1.0;
        for (j, mj) in m.iter_mut().enumerate() {
            *mj += p;
            if j < 3 {
                r[j] += p * v;
            }
            p *= t;
        }
    }
    let a = [[m[0], m[1], m[2]], [m[1], m[2], m[3]], [m[2], m[3], m[4]]];
    let det3 = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det3(a);
    if d.abs() <= 1e-300 {
        return None;
    }
    // c_k = det(A with column k replaced by r) / det(A)
    let c: [f64; 3] = std::array::from_fn(|k| {
        let mut ak = a;
        for (row, rv) in ak.iter_mut().zip(r) {
            row[k] = rv;
        }
        det3(ak) / d
    });
    c.iter().all(|x| x.is_finite()).then_some(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A swing-like pitch rate: a smooth bump of peak `peak` rad/s, 0.3 s wide, at 200 Hz, twice.
    fn bumps(peak: f64) -> Vec<f64> {
        (0..400)
            .map(|k| {
                let t = (k % 200) as f64 / 200.0;
                let u = (t - 0.5) / 0.15;
                if u.abs() < 1.0 {
                    peak * (std::f64::consts::FRAC_PI_2 * u).cos().powi(2)
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// Sample `k` at 200 Hz with pitch rate `v`.
    fn sample(k: usize, v: f64) -> Repairable<()> {
        Repairable {
            time_s: k as f64 / 200.0,
            gyro_in_body_radps: [0.1, v, 0.0],
            repair_var_radps2: [0.0; 3],
            rest: (),
        }
    }

    fn run(gyro_y: &[f64], range_dps: f64) -> (Vec<Repairable<()>>, usize) {
        let mut d = GyroDesaturator::new(range_dps, 200.0, 0.3, 200.0);
        let mut out = Vec::new();
        for (k, &v) in gyro_y.iter().enumerate() {
            d.push(sample(k, v), &mut out);
        }
        d.finish(&mut out);
        (out, d.repaired_runs)
    }

    #[test]
    fn a_clipped_swing_gets_most_of_its_lost_rotation_back() {
        // A cos² bump clipped at 74 % of its peak loses 0.42 rad; the quadratic gives back about 80 % of it.
        let truth = bumps(-12.0);
        let clip = 8.85;
        let clipped: Vec<f64> = truth.iter().map(|v| v.clamp(-clip, clip)).collect();
        let angle = |v: &[f64]| v.iter().sum::<f64>() / 200.0;
        let lost = angle(&truth) - angle(&clipped);
        for range_dps in [0.0, clip.to_degrees()] {
            let (out, runs) = run(&clipped, range_dps);
            assert_eq!(out.len(), truth.len(), "every sample comes out, in order");
            assert!(out.windows(2).all(|w| w[0].time_s < w[1].time_s));
            assert_eq!(runs, 2, "both swings repaired (range {range_dps})");
            let repaired: Vec<f64> = out.iter().map(|s| s.gyro_in_body_radps[1]).collect();
            let left = angle(&truth) - angle(&repaired);
            assert!(
                left.abs() < 0.25 * lost.abs(),
                "lost {lost:.3} rad clipped, {left:.3} rad after the repair"
            );
            assert!(
                out.iter().all(|s| s.gyro_in_body_radps[0] == 0.1),
                "other axes untouched"
            );
            let var: f64 = out.iter().map(|s| s.repair_var_radps2[1]).sum();
            assert!(var > 0.0 && out[0].repair_var_radps2 == [0.0; 3]);
        }
    }

    /// The same repair with every sample held the full delay: the reference the early release must match.
    fn run_held(gyro_y: &[f64], range_dps: f64) -> Vec<Repairable<()>> {
        let mut d = GyroDesaturator::new(range_dps, 200.0, 0.3, 200.0);
        let mut out = Vec::new();
        for (k, &v) in gyro_y.iter().enumerate() {
            d.take(sample(k, v));
            while d.buf.len() > d.max_run + K + 1 {
                d.release(&mut out);
            }
        }
        d.finish(&mut out);
        out
    }

    #[test]
    fn a_still_sample_passes_at_once_and_the_repair_is_the_same() {
        let clipped: Vec<f64> = bumps(-12.0).iter().map(|v| v.clamp(-8.85, 8.85)).collect();
        for range_dps in [0.0, 8.85f64.to_degrees()] {
            assert_eq!(run(&clipped, range_dps).0, run_held(&clipped, range_dps));
        }
        // Once the swing's warm samples (about 0.43-0.57 s) have waited their delay (65 samples), each still
        // sample comes out as it goes in.
        let mut d = GyroDesaturator::new(0.0, 200.0, 0.3, 200.0);
        let mut out = Vec::new();
        for (k, &v) in clipped.iter().enumerate().take(260) {
            d.push(sample(k, v), &mut out);
            if k >= 185 {
                assert_eq!(out.len(), k + 1, "sample {k} held");
            }
        }
    }

    #[test]
    fn an_unclipped_signal_passes_unchanged() {
        let truth = bumps(-12.0);
        // Its peaks pass for clipped runs with an inferred range, but the quadratic through their shoulders
        // hardly rises above them (a true peak's): nothing is changed.
        let (out, runs) = run(&truth, 0.0);
        assert_eq!(runs, 0);
        assert!(out
            .iter()
            .zip(&truth)
            .all(|(s, v)| s.gyro_in_body_radps[1] == *v));
        // A slow walk, under the minimum range, is never touched.
        let slow = bumps(-3.0);
        let (out, runs) = run(&slow, 0.0);
        assert_eq!(runs, 0);
        assert!(out
            .iter()
            .zip(&slow)
            .all(|(s, v)| s.gyro_in_body_radps[1] == *v));
    }
}

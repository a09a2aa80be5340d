//! The SHOE statistic (Skog et al. 2010, "Zero-velocity detection: an algorithm evaluation", Eq. 11):
//!
//! T_k = (1/W) Σ_{j ∈ Ω_k} ( |a_j − g ā/|ā||² / σ_a² + |ω_j|² / σ_ω² )
//!
//! over a centred window Ω_k of W samples. Running sums make it O(1) per sample:
//! Σ|a_j − g u|² = Σ|a_j|² − 2 g |Σ a_j| + W g², with u = ā/|ā|.
use super::DetectorInput;
use std::collections::VecDeque;

/// Gravity magnitude used by SHOE, m/s^2.
const GRAVITY_MPS2: f64 = 9.80665;

/// Centred SHOE window over a stream.
#[derive(Debug, Clone)]
pub struct ShoeWindow {
    half: usize,
    inv_var_accel: f64,
    inv_var_gyro: f64,
    window: VecDeque<([f64; 3], f64, f64)>,
    sum_accel: [f64; 3],
    sum_accel_sq: f64,
    sum_gyro_sq: f64,
    pushed: usize,
    emitted: usize,
}

impl ShoeWindow {
    /// A window of `2 half + 1` samples; noise 1-sigma in m/s^2 and rad/s.
    pub fn new(half: usize, accel_std_mps2: f64, gyro_std_radps: f64) -> Self {
        Self {
            half,
            inv_var_accel: 1.0 / (accel_std_mps2 * accel_std_mps2),
            inv_var_gyro: 1.0 / (gyro_std_radps * gyro_std_radps),
            window: VecDeque::new(),
            sum_accel: [0.0; 3],
            sum_accel_sq: 0.0,
            sum_gyro_sq: 0.0,
            pushed: 0,
            emitted: 0,
        }
    }

    /// Half-window, samples.
    pub fn half(&self) -> usize {
        self.half
    }

    /// Add a sample; returns (index, T) for the sample `half` back, once its window is full.
    pub fn push(&mut self, s: &DetectorInput) -> Option<(usize, f64)> {
        let a = s.accel_in_body_mps2;
        let a2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        let w = s.gyro_in_body_radps;
        let w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        self.window.push_back((a, a2, w2));
        self.add(a, a2, w2, 1.0);
        self.pushed += 1;
        // Keep samples [emitted - half, emitted + half].
        if self.window.len() > 2 * self.half + 1 {
            if let Some((a, a2, w2)) = self.window.pop_front() {
                self.add(a, a2, w2, -1.0);
            }
        }
        if self.pushed > self.emitted + self.half {
            return Some(self.emit());
        }
        None
    }

    /// At the end of data: the next remaining sample with a truncated window.
    pub fn flush_one(&mut self) -> Option<(usize, f64)> {
        if self.emitted >= self.pushed {
            return None;
        }
        // Drop the oldest sample once the window reaches back more than `half`.
        if self.emitted > self.half && self.window.len() + self.emitted > self.pushed + self.half {
            if let Some((a, a2, w2)) = self.window.pop_front() {
                self.add(a, a2, w2, -1.0);
            }
        }
        Some(self.emit())
    }

    fn add(&mut self, a: [f64; 3], a2: f64, w2: f64, sign: f64) {
        for (s, v) in self.sum_accel.iter_mut().zip(a) {
            *s += sign * v;
        }
        self.sum_accel_sq += sign * a2;
        self.sum_gyro_sq += sign * w2;
    }

    fn emit(&mut self) -> (usize, f64) {
        let index = self.emitted;
        self.emitted += 1;
        let n = self.window.len() as f64;
        let s = self.sum_accel;
        let sum_norm = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        // Σ|a_j − g u|² = Σ|a_j|² − 2 g |Σ a_j| + W g²  (clamped: rounding can make it slightly negative)
        let accel_term = (self.sum_accel_sq - 2.0 * GRAVITY_MPS2 * sum_norm
            + n * GRAVITY_MPS2 * GRAVITY_MPS2)
            .max(0.0);
        let t = (accel_term * self.inv_var_accel + self.sum_gyro_sq * self.inv_var_gyro) / n;
        (index, t)
    }
}

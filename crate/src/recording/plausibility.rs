//! Plausibility of the declared units, from the samples themselves: at rest |a| is near 1 g and |ω| near 0,
//! and no IMU measures beyond 400 g or 8000 °/s. A misfit is a warning that names the unit that fits
//! ("that is 1 g in m/s². Is the unit m/s²?"); the reader ([`super::csv_rows`]) feeds it every sample.
use super::column_map::Resolved;

/// Samples at the start whose magnitudes are compared with gravity and with rest.
const REST_WINDOW: usize = 100;
/// No IMU measures beyond these: 400 g, and 8000 °/s.
const MAX_ACCEL_MPS2: f64 = 400.0 * 9.80665;
const MAX_GYRO_RADPS: f64 = 139.6;

/// What the first samples and every sample's magnitude say about the declared units (IMU 0).
#[derive(Debug, Clone, Default)]
pub(super) struct Plausibility {
    /// Over the first `REST_WINDOW` samples: Σ|a|, Σ|a|², Σ|ω|, in SI units.
    n: usize,
    sum_a: f64,
    sum_a2: f64,
    sum_w: f64,
    /// Samples beyond any IMU's range, the first one's line, and the largest magnitudes seen.
    beyond: usize,
    first_beyond_line: u64,
    max_a: f64,
    max_w: f64,
}

impl Plausibility {
    /// Take in one sample: each IMU's specific force, m/s², and angular rate, rad/s; its line.
    pub(super) fn see(&mut self, imus: &[([f64; 3], [f64; 3])], line: u64) {
        let Some((a, w)) = imus.first() else {
            return;
        };
        let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let (a, w) = (norm(a), norm(w));
        if self.n < REST_WINDOW {
            self.n += 1;
            self.sum_a += a;
            self.sum_a2 += a * a;
            self.sum_w += w;
        }
        if a > MAX_ACCEL_MPS2 || w > MAX_GYRO_RADPS {
            if self.beyond == 0 {
                self.first_beyond_line = line;
            }
            self.beyond += 1;
        }
        self.max_a = self.max_a.max(a);
        self.max_w = self.max_w.max(w);
    }

    /// Warnings naming the unit that fits, from the start at rest: |a| near 1 g, |ω| near 0.
    pub(super) fn warnings(&self, file: &str, cols: &Resolved, names: &[String]) -> Vec<String> {
        let mut out = Vec::new();
        // Counts have no physical scale until calibrated: nothing here to compare with 1 g or a sensor's range.
        if cols.counts.any() {
            return out;
        }
        let Some((a_cols, to_mps2, g_cols, to_radps)) = cols.imus.first() else {
            return out;
        };
        if self.beyond > 0 {
            out.push(format!(
                "{file}:{}: {} samples beyond any IMU's range (|a| up to {:.3e} m/s², |ω| up to {:.3e} rad/s \
                 in the declared units): a wrong unit, or not sensor data?",
                self.first_beyond_line, self.beyond, self.max_a, self.max_w
            ));
        }
        if self.n < 20 {
            return out;
        }
        let n = self.n as f64;
        let (mean_a, mean_w) = (self.sum_a / n, self.sum_w / n);
        let sd_a = (self.sum_a2 / n - mean_a * mean_a).max(0.0).sqrt();
        if mean_a < 1e-9 {
            out.push(format!(
                "{file}: the accelerometer reads 0 over the first {} samples, where gravity reads 1 g: are \
                 the accelerometer columns empty or zero-filled?",
                self.n
            ));
            return out;
        }
        // Still: |a| steady over the first samples (a foot at rest, or a sensor on a table).
        if sd_a > 0.05 * mean_a {
            return out;
        }
        const G: f64 = 9.80665;
        let accel_name = &names[a_cols[0]];
        if (mean_a - G).abs() > 0.1 * G {
            let raw = mean_a / to_mps2;
            let fits = [("g", G), ("m/s²", 1.0), ("mg", G * 1e-3)]
                .into_iter()
                .find(|(_, si)| (raw * si - G).abs() <= 0.1 * G);
            out.push(match fits {
                Some((unit, _)) => format!(
                    "{file}: at rest the accelerometer reads {raw:.4} as written in `{accel_name}` ({mean_a:.3} m/s²): \
                     that is 1 g in {unit}. Is the unit {unit}?"
                ),
                None => format!(
                    "{file}: at rest the accelerometer reads {mean_a:.3} m/s² from `{accel_name}`, not 9.81 \
                     (1 g): a wrong unit or scale?"
                ),
            });
        }
        // A still gyro reads its bias and noise: well under 0.2 rad/s (11 °/s).
        if mean_w > 0.2 {
            let raw = mean_w / to_radps;
            let gyro_name = &names[g_cols[0]];
            out.push(if raw * std::f64::consts::PI / 180.0 <= 0.2 {
                format!(
                    "{file}: at rest the gyroscope reads {raw:.3} as written in `{gyro_name}` ({mean_w:.3} rad/s): as \
                     deg/s that is a still gyro. Is the unit deg/s?"
                )
            } else {
                format!(
                    "{file}: at rest the gyroscope reads {mean_w:.3} rad/s from `{gyro_name}`: a wrong unit \
                     or scale, or a start that is not still?"
                )
            });
        }
        out
    }
}

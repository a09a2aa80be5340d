//! Trilateration of a transmitter from the ranges to several receivers (§2.5, Eqs. 10–19), in the plane.
//!
//! The linear least-squares solution (Eqs. 11–16) starts Gauss–Newton on the range residuals (Eqs. 17–19).
//! The published Eq. 12 repeats x_i − x_1 in its second column; the derivation needs y_i − y_1, used here.
use crate::error::setting;
use crate::Result;
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// Trilateration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrilaterationSettings {
    /// Range noise, 1-sigma, m (HC-SR04: 3 mm); scales the fix covariance.
    pub range_std_m: f64,
    /// Gauss–Newton iteration cap.
    pub max_iterations: usize,
    /// Converged when the step is shorter than this, m.
    pub tolerance_m: f64,
    /// A range whose residual exceeds this many sigmas is dropped (while 4 or more remain, at most one in three).
    pub outlier_sigmas: f64,
    /// Ranges inconsistent with any point: RMS residual above this after outlier rejection, m.
    pub max_rms_residual_m: f64,
    /// Receivers are too close to a line when the smaller spread of their positions, as a fraction of the
    /// larger, is below this (Eq. 12 then has dependent columns).
    pub min_spread_ratio: f64,
}

impl Default for TrilaterationSettings {
    fn default() -> Self {
        Self {
            range_std_m: 0.003,
            max_iterations: 20,
            tolerance_m: 1e-7,
            outlier_sigmas: 4.0,
            max_rms_residual_m: 0.02,
            min_spread_ratio: 0.02,
        }
    }
}

/// A position fix.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fix {
    /// Transmitter position, m, in the receivers' frame.
    pub pos_m: [f64; 2],
    /// Covariance σ² (JᵀJ)⁻¹, m².
    pub covariance_m2: [[f64; 2]; 2],
    /// Receivers used (indices into the inputs).
    pub used: Vec<usize>,
    /// Range residual |R − B_i| − r_i of each used receiver, m.
    pub residuals_m: Vec<f64>,
    /// Receivers dropped as outliers.
    pub rejected: Vec<usize>,
    /// Gauss–Newton iterations taken.
    pub iterations: usize,
}

/// Why no fix.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FixFailure {
    /// Fewer than three ranges.
    TooFewRanges {
        /// Ranges available.
        have: usize,
    },
    /// The receivers (with ranges) lie close to a line.
    Collinear {
        /// Spread ratio found.
        spread_ratio: f64,
    },
    /// No point fits the ranges.
    Inconsistent {
        /// RMS residual, m.
        rms_residual_m: f64,
    },
    /// Gauss–Newton did not converge within the cap.
    NotConverged,
}

impl std::fmt::Display for FixFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FixFailure::TooFewRanges { have } => write!(f, "{have} ranges, need at least 3"),
            FixFailure::Collinear { spread_ratio } => {
                write!(
                    f,
                    "receivers nearly collinear (spread ratio {spread_ratio:.4})"
                )
            }
            FixFailure::Inconsistent { rms_residual_m } => {
                write!(
                    f,
                    "ranges inconsistent with any point (RMS residual {rms_residual_m:.3} m)"
                )
            }
            FixFailure::NotConverged => write!(f, "Gauss-Newton did not converge"),
        }
    }
}

impl TrilaterationSettings {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("range_std_m", self.range_std_m),
            ("tolerance_m", self.tolerance_m),
            ("outlier_sigmas", self.outlier_sigmas),
            ("max_rms_residual_m", self.max_rms_residual_m),
            ("min_spread_ratio", self.min_spread_ratio),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(setting(
                    &format!("ultrasound.trilateration.{name}"),
                    "must be positive",
                ));
            }
        }
        if self.max_iterations == 0 {
            return Err(setting(
                "ultrasound.trilateration.max_iterations",
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

/// Eqs. 11–16: A x̂ = b with rows [x_i − x_1, y_i − y_1] and b_i = ½(r_1² − r_i² + (x_i − x_1)² + (y_i − y_1)²);
/// R_1 = (AᵀA)⁻¹ Aᵀ b + B_1.
pub fn linear_fix(receivers: &[Vector2<f64>], ranges: &[f64]) -> Option<Vector2<f64>> {
    let (b1, r1) = (receivers[0], ranges[0]);
    let mut ata = Matrix2::zeros();
    let mut atb = Vector2::zeros();
    for (bi, &ri) in receivers.iter().zip(ranges).skip(1) {
        let a = bi - b1;
        let b = 0.5 * (r1 * r1 - ri * ri + a.norm_squared());
        ata += a * a.transpose();
        atb += a * b;
    }
    ata.try_inverse().map(|inv| inv * atb + b1)
}

/// Eq. 17 residuals f_i = |R − B_i| − r_i and Eq. 19 Jacobian rows ∂f_i/∂R = (R − B_i)ᵀ / |R − B_i|.
pub fn residuals_and_jacobian(
    r: &Vector2<f64>,
    receivers: &[Vector2<f64>],
    ranges: &[f64],
) -> (Vec<f64>, Vec<Vector2<f64>>) {
    receivers
        .iter()
        .zip(ranges)
        .map(|(b, &ri)| {
            let d = r - b;
            let n = d.norm().max(1e-12);
            (n - ri, d / n)
        })
        .unzip()
}

fn gauss_newton(
    start: Vector2<f64>,
    receivers: &[Vector2<f64>],
    ranges: &[f64],
    s: &TrilaterationSettings,
) -> Option<(Vector2<f64>, usize)> {
    let mut r = start;
    for it in 1..=s.max_iterations {
        let (f, j) = residuals_and_jacobian(&r, receivers, ranges);
        let mut jtj = Matrix2::zeros();
        let mut jtf = Vector2::zeros();
        for (fi, ji) in f.iter().zip(&j) {
            jtj += ji * ji.transpose();
            jtf += ji * *fi;
        }
        // Eq. 18: R_{k+1} = R_k − (JᵀJ)⁻¹ Jᵀ f.
        let step = jtj.try_inverse()? * jtf;
        r -= step;
        if step.norm() < s.tolerance_m {
            return Some((r, it));
        }
    }
    None
}

fn spread_ratio(points: &[Vector2<f64>]) -> f64 {
    let c = points.iter().sum::<Vector2<f64>>() / points.len() as f64;
    let mut m = Matrix2::zeros();
    for p in points {
        m += (p - c) * (p - c).transpose();
    }
    let e = m.symmetric_eigenvalues();
    let (lo, hi) = (e.min(), e.max());
    if hi > 0.0 {
        (lo.max(0.0) / hi).sqrt()
    } else {
        0.0
    }
}

/// Trilaterate from `receivers` (positions, m) and `ranges` (m; `None` = no echo). `ahead` is the direction the
/// receivers face: of the two mirror solutions about the receivers' line, the one in front is kept.
pub fn trilaterate(
    receivers: &[[f64; 2]],
    ranges: &[Option<f64>],
    ahead: [f64; 2],
    s: &TrilaterationSettings,
) -> std::result::Result<Fix, FixFailure> {
    let mut idx: Vec<usize> = (0..receivers.len().min(ranges.len()))
        .filter(|&i| ranges[i].is_some_and(|r| r.is_finite() && r > 0.0))
        .collect();
    let mut rejected = Vec::new();
    let ahead = Vector2::from(ahead);
    loop {
        if idx.len() < 3 {
            return Err(FixFailure::TooFewRanges { have: idx.len() });
        }
        let b: Vec<Vector2<f64>> = idx.iter().map(|&i| Vector2::from(receivers[i])).collect();
        let r: Vec<f64> = idx.iter().map(|&i| ranges[i].expect("filtered")).collect();
        let ratio = spread_ratio(&b);
        if ratio < s.min_spread_ratio {
            return Err(FixFailure::Collinear {
                spread_ratio: ratio,
            });
        }
        let centroid = b.iter().sum::<Vector2<f64>>() / b.len() as f64;
        let mut start = linear_fix(&b, &r).ok_or(FixFailure::Collinear {
            spread_ratio: ratio,
        })?;
        if (start - centroid).dot(&ahead) < 0.0 {
            // Reflect the start across the receivers' principal line, to the side they face.
            let mut m = Matrix2::zeros();
            for p in &b {
                m += (p - centroid) * (p - centroid).transpose();
            }
            let eig = m.symmetric_eigen();
            let k = if eig.eigenvalues[0] > eig.eigenvalues[1] {
                0
            } else {
                1
            };
            let along = eig.eigenvectors.column(k).into_owned();
            let d = start - centroid;
            start = centroid + 2.0 * along * along.dot(&d) - d;
        }
        let (pos, iterations) = gauss_newton(start, &b, &r, s).ok_or(FixFailure::NotConverged)?;
        let (f, j) = residuals_and_jacobian(&pos, &b, &r);
        let rms = (f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64).sqrt();
        let (worst, worst_abs) = f
            .iter()
            .enumerate()
            .map(|(k, v)| (k, v.abs()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        // At most one range in three is an outlier; past that the ranges disagree as a whole.
        let may_reject = rejected.len() < (idx.len() + rejected.len()) / 3;
        if idx.len() > 3 && may_reject && worst_abs > s.outlier_sigmas * s.range_std_m {
            rejected.push(idx.remove(worst));
            continue;
        }
        if rms > s.max_rms_residual_m {
            return Err(FixFailure::Inconsistent {
                rms_residual_m: rms,
            });
        }
        let mut jtj = Matrix2::zeros();
        for ji in &j {
            jtj += ji * ji.transpose();
        }
        let cov = jtj.try_inverse().ok_or(FixFailure::Collinear {
            spread_ratio: ratio,
        })? * (s.range_std_m * s.range_std_m);
        return Ok(Fix {
            pos_m: pos.into(),
            covariance_m2: [[cov[(0, 0)], cov[(0, 1)]], [cov[(1, 0)], cov[(1, 1)]]],
            used: idx,
            residuals_m: f,
            rejected,
            iterations,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn arc() -> Vec<[f64; 2]> {
        // The default forward receivers, in the foot's x-y plane.
        crate::systems::imu_us::UltrasoundGeometry::default()
            .forward_receivers
            .iter()
            .map(|t| [t.pos_in_body_m[0], t.pos_in_body_m[1]])
            .collect()
    }

    fn ranges(rx: &[[f64; 2]], t: [f64; 2]) -> Vec<Option<f64>> {
        rx.iter()
            .map(|b| Some((t[0] - b[0]).hypot(t[1] - b[1])))
            .collect()
    }

    #[test]
    fn exact_ranges_give_the_transmitter_within_a_millimetre() {
        let rx = arc();
        for t in [[0.6, -0.18], [0.45, -0.1], [0.9, -0.25], [0.5, 0.05]] {
            let fix = trilaterate(
                &rx,
                &ranges(&rx, t),
                [1.0, 0.0],
                &TrilaterationSettings::default(),
            )
            .unwrap();
            let e = (fix.pos_m[0] - t[0]).hypot(fix.pos_m[1] - t[1]);
            assert!(e < 1e-3, "{t:?}: {e} m");
            assert!(fix.iterations <= 10);
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let rx: Vec<Vector2<f64>> = arc().into_iter().map(Vector2::from).collect();
        let r: Vec<f64> = vec![0.5, 0.52, 0.55, 0.53, 0.51];
        let p = Vector2::new(0.6, -0.15);
        let (_, j) = residuals_and_jacobian(&p, &rx, &r);
        let h = 1e-7;
        for axis in 0..2 {
            let mut dp = Vector2::zeros();
            dp[axis] = h;
            let (fp, _) = residuals_and_jacobian(&(p + dp), &rx, &r);
            let (fm, _) = residuals_and_jacobian(&(p - dp), &rx, &r);
            for i in 0..rx.len() {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!((fd - j[i][axis]).abs() < 1e-7, "receiver {i}, axis {axis}");
            }
        }
    }

    #[test]
    fn the_covariance_holds_about_95_percent_of_noisy_fixes_in_its_95_percent_ellipse() {
        let rx = arc();
        let s = TrilaterationSettings::default();
        let truth = [0.6, -0.18];
        let exact = ranges(&rx, truth);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut inside, mut n) = (0, 0);
        for _ in 0..1000 {
            let noisy: Vec<Option<f64>> = exact
                .iter()
                .map(|r| {
                    r.map(|r| r + s.range_std_m * rng.sample::<f64, _>(rand_distr::StandardNormal))
                })
                .collect();
            let Ok(fix) = trilaterate(&rx, &noisy, [1.0, 0.0], &s) else {
                continue;
            };
            n += 1;
            let c = Matrix2::new(
                fix.covariance_m2[0][0],
                fix.covariance_m2[0][1],
                fix.covariance_m2[1][0],
                fix.covariance_m2[1][1],
            );
            let d = Vector2::new(fix.pos_m[0] - truth[0], fix.pos_m[1] - truth[1]);
            // Mahalanobis distance against the χ²(2) 95 % point.
            if (d.transpose() * c.try_inverse().unwrap() * d)[0] <= 5.991 {
                inside += 1;
            }
        }
        let share = inside as f64 / n as f64;
        assert!(n >= 950, "{n} fixes of 1000");
        assert!(
            (0.92..=0.975).contains(&share),
            "{:.1} % inside the 95 % ellipse",
            100.0 * share
        );
    }

    #[test]
    fn degenerate_cases_say_what_is_wrong() {
        let s = TrilaterationSettings::default();
        let rx = arc();
        let mut two = ranges(&rx, [0.6, -0.1]);
        for r in &mut two[2..] {
            *r = None;
        }
        assert_eq!(
            trilaterate(&rx, &two, [1.0, 0.0], &s),
            Err(FixFailure::TooFewRanges { have: 2 })
        );
        let line = [[0.15, 0.05], [0.15, 0.0], [0.15, -0.05], [0.15, 0.02]];
        assert!(matches!(
            trilaterate(&line, &ranges(&line, [0.6, 0.0]), [1.0, 0.0], &s),
            Err(FixFailure::Collinear { .. })
        ));
        // Ranges no point can satisfy: far apart values on receivers 10 cm apart.
        let bad = vec![Some(0.3), Some(0.9), Some(0.3), Some(0.9), Some(0.3)];
        let got = trilaterate(&rx, &bad, [1.0, 0.0], &s);
        assert!(
            matches!(
                got,
                Err(FixFailure::Inconsistent { .. }) | Err(FixFailure::NotConverged)
            ),
            "{got:?}"
        );
        // One bad range among five is dropped, and the fix stays good.
        let truth = [0.6, -0.18];
        let mut one_off = ranges(&rx, truth);
        one_off[3] = one_off[3].map(|r| r + 0.05);
        let fix = trilaterate(&rx, &one_off, [1.0, 0.0], &s).unwrap();
        assert_eq!(fix.rejected, vec![3]);
        assert!((fix.pos_m[0] - truth[0]).hypot(fix.pos_m[1] - truth[1]) < 1e-3);
    }

    #[test]
    fn the_mirror_solution_behind_the_receivers_is_not_taken() {
        let rx = arc();
        let truth = [0.5, -0.2];
        let fix = trilaterate(
            &rx,
            &ranges(&rx, truth),
            [1.0, 0.0],
            &TrilaterationSettings::default(),
        )
        .unwrap();
        assert!(fix.pos_m[0] > 0.3, "{:?}", fix.pos_m);
    }
}

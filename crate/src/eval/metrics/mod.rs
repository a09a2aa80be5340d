//! Evaluation metrics (§3): alignment, per-step error, loop misclosure.
pub mod budget;
pub mod matching;
pub mod path;
pub mod truth;

pub use crate::estimator::trajectory::{misclosure, Misclosure};
pub use budget::{error_budget, ErrorBudget};
pub use matching::{landmark_visits, match_stances, LandmarkVisit};
pub use path::{path_errors, PathErrors};

use serde::Serialize;

/// A 2-D similarity-free alignment: rotate by `rotation_rad` about the origin, then translate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Alignment2d {
    /// Rotation, rad.
    pub rotation_rad: f64,
    /// Translation after the rotation, m.
    pub translation_m: [f64; 2],
}

impl Alignment2d {
    /// The point that `apply` maps to `q`.
    pub fn invert(&self, q: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.rotation_rad.sin_cos();
        let (x, y) = (q[0] - self.translation_m[0], q[1] - self.translation_m[1]);
        [c * x + s * y, -s * x + c * y]
    }

    /// Apply to a point.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.rotation_rad.sin_cos();
        [
            c * p[0] - s * p[1] + self.translation_m[0],
            s * p[0] + c * p[1] + self.translation_m[1],
        ]
    }
}

/// §3.1: align on the first footstep: the estimate's start goes onto the truth's start, and the direction of the
/// estimate's first step onto the truth's first step. `first` picks the step that fixes the heading.
pub fn align_on_first_step(
    estimate: &[[f64; 2]],
    truth: &[[f64; 2]],
    first: usize,
) -> Option<Alignment2d> {
    let (e0, t0) = (estimate.first()?, truth.first()?);
    let (e1, t1) = (estimate.get(first)?, truth.get(first)?);
    let he = (e1[1] - e0[1]).atan2(e1[0] - e0[0]);
    let ht = (t1[1] - t0[1]).atan2(t1[0] - t0[0]);
    Some(rigid_through(e0, t0, ht - he))
}

/// §3.1 as the paper states it: "the first footstep was used to align the IMU sensor frame": the estimate's
/// first footstep goes onto the truth's, and the sensor's heading there onto the foot's. A board turned on the
/// shoe keeps its yaw as a heading offset of the whole walk.
pub fn align_on_first_pose(
    estimate_xy: [f64; 2],
    estimate_heading_rad: f64,
    truth_xy: [f64; 2],
    truth_heading_rad: f64,
) -> Alignment2d {
    rigid_through(
        &estimate_xy,
        &truth_xy,
        truth_heading_rad - estimate_heading_rad,
    )
}

fn rigid_through(e0: &[f64; 2], t0: &[f64; 2], rotation_rad: f64) -> Alignment2d {
    let (s, c) = rotation_rad.sin_cos();
    let r0 = [c * e0[0] - s * e0[1], s * e0[0] + c * e0[1]];
    Alignment2d {
        rotation_rad,
        translation_m: [t0[0] - r0[0], t0[1] - r0[1]],
    }
}

/// Best-fit 2-D rotation about the common start point (least squares over all pairs, Kabsch in 2-D), for data
/// whose first step is unusable.
pub fn align_best_fit_rotation(estimate: &[[f64; 2]], truth: &[[f64; 2]]) -> Option<Alignment2d> {
    let (e0, t0) = (estimate.first()?, truth.first()?);
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for (e, t) in estimate.iter().zip(truth) {
        let (ex, ey) = (e[0] - e0[0], e[1] - e0[1]);
        let (tx, ty) = (t[0] - t0[0], t[1] - t0[1]);
        // θ = atan2(Σ e × t, Σ e · t)
        sxx += ex * tx + ey * ty;
        sxy += ex * ty - ey * tx;
    }
    Some(rigid_through(e0, t0, sxy.atan2(sxx)))
}

/// Per-step errors after alignment.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StepErrors {
    /// |estimate − truth| per step, m.
    pub absolute_m: Vec<f64>,
    /// Absolute error as a percentage of the distance travelled along the truth so far (NaN-free: 0 at start).
    pub percent: Vec<f64>,
    /// Distance travelled along the truth, m.
    pub travelled_m: Vec<f64>,
    /// Mean absolute error, m.
    pub mean_m: f64,
    /// Largest absolute error, m.
    pub max_m: f64,
    /// Final absolute error, m.
    pub final_m: f64,
    /// Final error as a percentage of the total truth distance.
    pub final_percent: f64,
    /// Cumulative absolute error: area under the absolute-error curve over step number, m·step (Table 1).
    pub cumulative_m: f64,
    /// Cumulative percentage error: area under the percentage curve, %·step (Table 1).
    pub cumulative_percent: f64,
}

/// Per-step absolute and percentage error of aligned estimates against truth positions.
pub fn step_errors(
    estimate: &[[f64; 2]],
    truth: &[[f64; 2]],
    alignment: &Alignment2d,
) -> StepErrors {
    let n = estimate.len().min(truth.len());
    let mut out = StepErrors::default();
    let mut travelled = 0.0;
    for i in 0..n {
        if i > 0 {
            travelled += dist(truth[i], truth[i - 1]);
        }
        let e = dist(alignment.apply(estimate[i]), truth[i]);
        out.absolute_m.push(e);
        out.travelled_m.push(travelled);
        out.percent.push(if travelled > 0.0 {
            100.0 * e / travelled
        } else {
            0.0
        });
    }
    if n > 0 {
        out.mean_m = out.absolute_m.iter().sum::<f64>() / n as f64;
        out.max_m = out.absolute_m.iter().copied().fold(0.0, f64::max);
        out.final_m = out.absolute_m[n - 1];
        out.final_percent = if travelled > 0.0 {
            100.0 * out.final_m / travelled
        } else {
            0.0
        };
        out.cumulative_m = trapezoid(&out.absolute_m);
        out.cumulative_percent = trapezoid(&out.percent);
    }
    out
}

fn trapezoid(v: &[f64]) -> f64 {
    v.windows(2).map(|w| 0.5 * (w[0] + w[1])).sum()
}

pub(crate) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// χ² with 2 degrees of freedom at 0.95: a horizontal error inside the 95 % region has a Mahalanobis distance
/// squared below it.
pub const CHI2_2DOF_95: f64 = 5.991;

/// The share of the footprints after the start that lie inside the filter's own 95 % horizontal region, after
/// first-step alignment (§3.1): e = t − (R x̂ + d), Σ' = R Σ Rᵀ with Σ the estimate's horizontal covariance at
/// the footprint's sample, inside when eᵀ Σ'⁻¹ e ≤ χ²₂(0.95). A consistent filter gives about 0.95. `None`
/// without covariances or footprints, or when the indices do not fit the walk.
pub fn footprint_coverage_95(
    positions: &[[f64; 3]],
    pos_cov_xx_xy_yy_zz_m2: &[[f64; 4]],
    footprints: &[[f64; 2]],
    sample_indices: &[usize],
) -> Option<f64> {
    if footprints.len() < 2 || footprints.len() != sample_indices.len() {
        return None;
    }
    let estimate: Vec<[f64; 2]> = sample_indices
        .iter()
        .map(|&i| positions.get(i).map(|p| [p[0], p[1]]))
        .collect::<Option<_>>()?;
    let a = align_on_first_step(&estimate, footprints, 1)?;
    let mut inside = 0;
    for k in 1..footprints.len() {
        let [xx, xy, yy, _] = *pos_cov_xx_xy_yy_zz_m2.get(sample_indices[k])?;
        let p = a.apply(estimate[k]);
        let e = [footprints[k][0] - p[0], footprints[k][1] - p[1]];
        inside += usize::from(inside_95(&a, [xx, xy, yy], e));
    }
    Some(inside as f64 / (footprints.len() - 1) as f64)
}

/// Whether the error `e` (truth − aligned estimate, m) lies inside the 95 % region of the estimate's horizontal
/// covariance `[xx, xy, yy]` (m²) turned by the alignment `a`: Σ' = R Σ Rᵀ, eᵀ Σ'⁻¹ e ≤ χ²₂(0.95). False
/// without a region (a covariance that is not positive definite).
pub(crate) fn inside_95(a: &Alignment2d, cov_xx_xy_yy_m2: [f64; 3], e: [f64; 2]) -> bool {
    let [pxx, pxy, pyy] = crate::math::rotate_cov2(a.rotation_rad.sin_cos(), cov_xx_xy_yy_m2);
    let det = pxx * pyy - pxy * pxy;
    // eᵀ Σ'⁻¹ e with Σ'⁻¹ = [pyy, −pxy; −pxy, pxx] / det
    det > 0.0
        && (pyy * e[0] * e[0] - 2.0 * pxy * e[0] * e[1] + pxx * e[1] * e[1]) / det <= CHI2_2DOF_95
}

/// Per-step errors against measured footprints under both alignments.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FootprintErrors {
    /// §3.1: aligned on the start and the first footstep.
    pub first_step: StepErrors,
    /// Aligned on the start with the best-fit rotation.
    pub best_fit: StepErrors,
    /// The footprints in the estimate's frame (the §3.1 alignment undone), m, for drawing them over the walk.
    pub truth_in_nav_m: Vec<[f64; 2]>,
    /// The estimate at each footprint's stance sample, m, nav frame.
    pub estimate_in_nav_m: Vec<[f64; 2]>,
    /// Under the §3.1 alignment: the share of stride direction and stride length in the error.
    pub budget: ErrorBudget,
}

/// Compare the estimated positions at each footprint's stance sample with the measured footprints
/// (footprint 0 is the start). `positions` are per sample, nav frame.
pub fn footprint_errors(
    positions: &[[f64; 3]],
    footprints: &[[f64; 2]],
    sample_indices: &[usize],
) -> crate::Result<FootprintErrors> {
    use crate::error::setting;
    if footprints.len() != sample_indices.len() {
        return Err(setting(
            "footprints",
            format!(
                "{} footprints but {} stance sample indices",
                footprints.len(),
                sample_indices.len()
            ),
        ));
    }
    if footprints.len() < 2 {
        return Err(setting(
            "footprints",
            "need the start and at least one footstep",
        ));
    }
    let mut estimate = Vec::with_capacity(sample_indices.len());
    for (k, &i) in sample_indices.iter().enumerate() {
        let p = positions.get(i).ok_or_else(|| {
            setting(
                "footprints",
                format!(
                    "footprint {k} is at sample {i}, but the walk has {} samples",
                    positions.len()
                ),
            )
        })?;
        estimate.push([p[0], p[1]]);
    }
    let first = align_on_first_step(&estimate, footprints, 1).expect("two points");
    let best = align_best_fit_rotation(&estimate, footprints).expect("two points");
    Ok(FootprintErrors {
        first_step: step_errors(&estimate, footprints, &first),
        best_fit: step_errors(&estimate, footprints, &best),
        budget: error_budget(&estimate, footprints, &first),
        truth_in_nav_m: footprints.iter().map(|&p| first.invert(p)).collect(),
        estimate_in_nav_m: estimate,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_counts_the_footprints_inside_the_turned_95_percent_region() {
        // The estimate walks along y, the footprints along x: first-step alignment turns it by −90°. Its
        // covariance is long along y (σ 0.3 m) and narrow along x (σ 0.01 m): turned, long along x.
        let n = 11;
        let positions: Vec<[f64; 3]> = (0..n).map(|k| [0.0, k as f64, 0.0]).collect();
        let cov = vec![[0.01f64.powi(2), 0.0, 0.3f64.powi(2), 0.0]; n];
        let idx: Vec<usize> = (0..n).collect();
        // Footprints off the aligned estimate by 0.3 m along x (inside: 1 σ of the long axis) for the even
        // steps, by 0.3 m along y (outside: 30 σ of the narrow axis) for the odd ones; the first step exact.
        let truth: Vec<[f64; 2]> = (0..n)
            .map(|k| match k {
                0 | 1 => [k as f64, 0.0],
                k if k % 2 == 0 => [k as f64 + 0.3, 0.0],
                k => [k as f64, 0.3],
            })
            .collect();
        let c = footprint_coverage_95(&positions, &cov, &truth, &idx).unwrap();
        // Step 1 and the 5 even steps inside, the 4 odd ones after step 1 outside: 6 of 10.
        assert!((c - 0.6).abs() < 1e-12, "{c}");
        assert!(footprint_coverage_95(&positions, &cov, &truth[..1], &idx[..1]).is_none());
    }

    #[test]
    fn footprints_in_another_frame_come_back_onto_a_perfect_walk() {
        // The walk in its nav frame; the footprints are the same points turned by 30° and moved.
        let walk: Vec<[f64; 3]> = (0..5)
            .map(|k| [0.7 * k as f64, 0.1 * (k * k) as f64, 0.0])
            .collect();
        let turn = Alignment2d {
            rotation_rad: 30f64.to_radians(),
            translation_m: [2.0, -1.0],
        };
        let feet: Vec<[f64; 2]> = walk.iter().map(|p| turn.apply([p[0], p[1]])).collect();
        let back = turn.invert(turn.apply([0.3, -0.4]));
        assert!((back[0] - 0.3).abs() < 1e-12 && (back[1] + 0.4).abs() < 1e-12);
        let e = footprint_errors(&walk, &feet, &[0, 1, 2, 3, 4]).unwrap();
        assert!(
            e.first_step.max_m < 1e-9 && e.best_fit.max_m < 1e-9,
            "{e:?}"
        );
        for (t, p) in e.truth_in_nav_m.iter().zip(&walk) {
            assert!((t[0] - p[0]).abs() < 1e-9 && (t[1] - p[1]).abs() < 1e-9);
        }
        assert!(footprint_errors(&walk, &feet, &[0, 1, 2, 3, 9])
            .unwrap_err()
            .to_string()
            .contains("footprint 4 is at sample 9, but the walk has 5 samples"));
    }

    #[test]
    fn indexed_footprints_take_indices_and_floor_positions_from_their_files_and_name_problems() {
        let idx = "strideIndex,timestamp,gcpX,gcpY\n286,1.4,0,0\n498,2.5,-0.645,0.108\n";
        let gcp = "stride_no,gcp_x_m,gcp_y_m\n0,0,0\n1,0.654,-0.004\n";
        // One file: its own coordinates.
        let (xy, i) = truth::indexed_footprints(&[("s.csv", idx.as_bytes())]).unwrap();
        assert_eq!(i, vec![286, 498]);
        assert_eq!(xy[1], [-0.645, 0.108]);
        // With the floor positions beside it, in either order: those positions.
        for files in [
            [("s.csv", idx.as_bytes()), ("g.csv", gcp.as_bytes())],
            [("g.csv", gcp.as_bytes()), ("s.csv", idx.as_bytes())],
        ] {
            let (xy, i) = truth::indexed_footprints(&files).unwrap();
            assert_eq!((xy[1], i[1]), ([0.654, -0.004], 498));
        }
        let bad = "strideIndex,gcpX,gcpY\n286,0,0\nx,1,1\n";
        let e = truth::indexed_footprints(&[("s.csv", bad.as_bytes())])
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.csv:3:1"), "{e}");
        let e = truth::indexed_footprints(&[("g.csv", gcp.as_bytes())])
            .unwrap_err()
            .to_string();
        assert!(e.contains("no column `strideIndex`"), "{e}");
        let short = "stride_no,gcp_x_m,gcp_y_m\n0,0,0\n";
        let e =
            truth::indexed_footprints(&[("s.csv", idx.as_bytes()), ("g.csv", short.as_bytes())])
                .unwrap_err()
                .to_string();
        assert!(
            e.contains("s.csv has 2 stride indices but g.csv has 1 footprints"),
            "{e}"
        );
    }
}

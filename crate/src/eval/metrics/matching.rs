//! Pairing estimated footsteps with true ones, and the landmark errors of Table 3.
use crate::systems::iup::Landmark;
use serde::Serialize;

/// Pair each true stance interval (first, last sample) with the estimated stance that overlaps it most. Each
/// estimate is used once; true stances with no overlapping estimate are left out. Returns (truth, estimate)
/// index pairs in time order. Both lists must be sorted by time.
pub fn match_stances(truth: &[(usize, usize)], estimate: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    let mut j0 = 0;
    for (i, &(a, b)) in truth.iter().enumerate() {
        while j0 < estimate.len() && estimate[j0].1 < a {
            j0 += 1;
        }
        let mut best: Option<(usize, usize)> = None;
        let mut j = j0;
        while j < estimate.len() && estimate[j].0 <= b {
            let overlap = b.min(estimate[j].1) + 1 - a.max(estimate[j].0);
            if best.is_none_or(|(_, o)| overlap > o) {
                best = Some((j, overlap));
            }
            j += 1;
        }
        if let Some((j, _)) = best {
            if pairs.last().is_none_or(|&(_, pj)| pj < j) {
                pairs.push((i, j));
                j0 = j + 1;
            }
        }
    }
    pairs
}

/// One pass of the walk by a landmark.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LandmarkVisit {
    /// Landmark name.
    pub name: String,
    /// Index into the step lists of the step closest to the landmark on this pass.
    pub step: usize,
    /// Distance of that true step from the landmark, m.
    pub distance_m: f64,
    /// |aligned estimate − truth| at that step, m.
    pub error_m: f64,
}

/// Table 3: for each pass within `radius_m` of a landmark, the error at the step closest to it. A pass is a run
/// of consecutive steps within the radius. `truth` and `aligned_estimate` are per-step positions.
pub fn landmark_visits(
    truth: &[[f64; 2]],
    aligned_estimate: &[[f64; 2]],
    landmarks: &[Landmark],
    radius_m: f64,
) -> Vec<LandmarkVisit> {
    let n = truth.len().min(aligned_estimate.len());
    let mut out = Vec::new();
    for lm in landmarks {
        let d = |i: usize| (truth[i][0] - lm.x_m).hypot(truth[i][1] - lm.y_m);
        let mut i = 0;
        while i < n {
            if d(i) > radius_m {
                i += 1;
                continue;
            }
            let mut best = i;
            while i < n && d(i) <= radius_m {
                if d(i) < d(best) {
                    best = i;
                }
                i += 1;
            }
            let (e, t) = (aligned_estimate[best], truth[best]);
            out.push(LandmarkVisit {
                name: lm.name.clone(),
                step: best,
                distance_m: d(best),
                error_m: (e[0] - t[0]).hypot(e[1] - t[1]),
            });
        }
    }
    out.sort_by_key(|v| v.step);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stances_pair_by_overlap_and_skip_misses() {
        let truth = [(0, 10), (20, 30), (40, 50), (60, 70)];
        // The second true stance is split in two, the third missed.
        let est = [(2, 9), (21, 24), (25, 29), (62, 71)];
        assert_eq!(match_stances(&truth, &est), vec![(0, 0), (1, 2), (3, 3)]);
    }

    #[test]
    fn landmark_visits_take_the_closest_step_of_each_pass() {
        let truth: Vec<[f64; 2]> = (0..10).map(|i| [i as f64 * 0.5, 0.0]).collect();
        // Back past the same point: steps 10..20 walk back.
        let truth: Vec<[f64; 2]> = truth.iter().chain(truth.iter().rev()).copied().collect();
        let est: Vec<[f64; 2]> = truth.iter().map(|p| [p[0], p[1] + 0.1]).collect();
        let lm = [Landmark {
            name: "door".into(),
            x_m: 2.0,
            y_m: 0.2,
        }];
        let v = landmark_visits(&truth, &est, &lm, 0.6);
        assert_eq!(v.len(), 2, "{v:?}");
        assert_eq!(v[0].step, 4);
        assert_eq!(v[1].step, 15);
        assert!(v.iter().all(|v| (v.error_m - 0.1).abs() < 1e-12));
    }
}

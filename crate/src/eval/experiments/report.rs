//! One system on one trial, evaluated as §3 does: per-step errors after first-step alignment (or in the map's
//! frame), their areas, the misclosure and the landmark errors.
use crate::estimator::Trajectory;
use crate::eval::metrics::{self, LandmarkVisit, Misclosure, StepErrors};
use crate::eval::simulator::scene::Alignment;
use crate::eval::simulator::{Scene, Simulation};
use crate::{error::setting, Result};
use serde::Serialize;
use std::fmt::Write;

/// A step within this distance of a landmark counts as passing it, m.
pub const LANDMARK_RADIUS_M: f64 = 0.8;

/// One system on one trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialReport {
    /// Scene name.
    pub scene: String,
    /// Seed.
    pub seed: u64,
    /// System name ("IMU").
    pub system: String,
    /// True left-foot steps, the standing start included.
    pub true_steps: usize,
    /// True steps paired with an estimated one.
    pub matched_steps: usize,
    /// Estimated steps.
    pub estimated_steps: usize,
    /// Distance walked by the left foot according to the truth, m.
    pub path_length_m: f64,
    /// Per-step errors after §3.1 alignment (first footstep).
    pub errors: StepErrors,
    /// Loop misclosure of the estimate (start to end), percentages of the true path length.
    pub misclosure: Misclosure,
    /// Distance between the true start and end, m (0 for a closed scene).
    pub truth_misclosure_m: f64,
    /// Each pass by a landmark.
    pub landmark_visits: Vec<LandmarkVisit>,
    /// Largest landmark error, m (Table 3), when the scene has landmarks.
    pub max_landmark_error_m: Option<f64>,
    /// IMU/US only: steps whose ultrasound entered the fusion, of all steps.
    pub ultrasound_steps: Option<[usize; 2]>,
    /// IUP only: estimates that moved through a wall, and estimates outside the plan.
    pub map_violations: Option<[usize; 2]>,
    /// IUP only: mean RMS spread of the particle cloud over the steps, m.
    pub mean_spread_m: Option<f64>,
    /// The estimate's closest approach to a wall of the scene's plan, over its matched footsteps after
    /// alignment, m (`None` without walls): how near the map's constraint came.
    pub nearest_wall_m: Option<f64>,
    /// The §3.1 alignment applied to the estimate.
    pub alignment: metrics::Alignment2d,
    /// For each matched pair, the index of the estimated step (into the trajectory's steps).
    pub matched_estimate_steps: Vec<usize>,
    /// Matched true step positions, m.
    pub truth_xy: Vec<[f64; 2]>,
    /// Matched estimated step positions after alignment, m.
    pub estimate_xy: Vec<[f64; 2]>,
}

/// Evaluate an IMU-system trajectory against a simulation's truth, after the §3.1 first-step alignment.
pub fn evaluate(
    scene: &Scene,
    seed: u64,
    system: &str,
    sim: &Simulation,
    trajectory: &Trajectory,
) -> Result<TrialReport> {
    evaluate_in(scene, seed, system, sim, trajectory, true)
}

/// Evaluate a trajectory already in the truth's frame (the IUP system's map frame): no alignment.
pub fn evaluate_in_map_frame(
    scene: &Scene,
    seed: u64,
    system: &str,
    sim: &Simulation,
    trajectory: &Trajectory,
) -> Result<TrialReport> {
    evaluate_in(scene, seed, system, sim, trajectory, false)
}

pub(super) fn evaluate_in(
    scene: &Scene,
    seed: u64,
    system: &str,
    sim: &Simulation,
    trajectory: &Trajectory,
    align: bool,
) -> Result<TrialReport> {
    let truth = &sim.truth;
    let true_steps = truth.left_steps.len();
    let pairs = matched_steps(sim, trajectory);
    if pairs.len() < 2 || pairs[0].0 != 0 {
        return Err(setting(
            "tracker",
            format!(
                "{}: only {} of {} true steps were detected (the standing start among them: {})",
                scene.name,
                pairs.len(),
                true_steps,
                pairs.first().is_some_and(|p| p.0 == 0)
            ),
        ));
    }
    let xy = |p: [f64; 3]| [p[0], p[1]];
    let truth_xy: Vec<[f64; 2]> = pairs
        .iter()
        .map(|&(i, _)| xy(truth.left_steps[i].pos_in_nav_m))
        .collect();
    let est_xy: Vec<[f64; 2]> = pairs
        .iter()
        .map(|&(_, j)| xy(trajectory.steps[j].pos_in_nav_m))
        .collect();
    let alignment = if align {
        align_steps(scene.alignment, &est_xy, &truth_xy, trajectory, sim, &pairs)
            .expect("two pairs")
    } else {
        metrics::Alignment2d {
            rotation_rad: 0.0,
            translation_m: [0.0; 2],
        }
    };
    let errors = metrics::step_errors(&est_xy, &truth_xy, &alignment);
    let aligned: Vec<[f64; 2]> = est_xy.iter().map(|p| alignment.apply(*p)).collect();
    let visits =
        metrics::landmark_visits(&truth_xy, &aligned, &scene.map.landmarks, LANDMARK_RADIUS_M);
    let path_length_m = truth.left_path_length_m();
    let first = trajectory.pos_in_nav_m.first().copied().unwrap_or_default();
    let last = trajectory.pos_in_nav_m.last().copied().unwrap_or_default();
    let (t0, t1) = (
        truth.left.pos_in_nav_m.first().copied().unwrap_or_default(),
        truth.left.pos_in_nav_m.last().copied().unwrap_or_default(),
    );
    Ok(TrialReport {
        scene: scene.name.clone(),
        seed,
        system: system.into(),
        true_steps,
        matched_steps: pairs.len(),
        estimated_steps: trajectory.steps.len(),
        path_length_m,
        errors,
        misclosure: metrics::misclosure(first, last, path_length_m),
        truth_misclosure_m: (t1[0] - t0[0]).hypot(t1[1] - t0[1]),
        max_landmark_error_m: visits.iter().map(|v| v.error_m).reduce(f64::max),
        ultrasound_steps: None,
        map_violations: None,
        mean_spread_m: None,
        nearest_wall_m: aligned
            .iter()
            .filter_map(|p| scene.map.nearest_wall_m(*p))
            .reduce(f64::min),
        landmark_visits: visits,
        alignment,
        matched_estimate_steps: pairs.iter().map(|&(_, j)| j).collect(),
        truth_xy,
        estimate_xy: aligned,
    })
}

/// The estimate's matched footsteps `est_xy` put on the truth's `truth_xy` by `rule`; `pairs` are the (truth,
/// estimate) step indices, whose first pair fixes the sensor-frame heading.
pub fn align_steps(
    rule: Alignment,
    est_xy: &[[f64; 2]],
    truth_xy: &[[f64; 2]],
    trajectory: &Trajectory,
    sim: &Simulation,
    pairs: &[(usize, usize)],
) -> Option<metrics::Alignment2d> {
    match rule {
        Alignment::FirstStride => metrics::align_on_first_step(est_xy, truth_xy, 1),
        Alignment::SensorFrame => {
            let &(i, j) = pairs.first()?;
            Some(metrics::align_on_first_pose(
                *est_xy.first()?,
                trajectory.steps[j].heading_rad,
                *truth_xy.first()?,
                sim.truth.left_steps[i].heading_rad,
            ))
        }
    }
}

/// Each true left-foot step paired with the estimated step whose stance overlaps it most: (truth, estimate)
/// indices, in time order.
pub(super) fn matched_steps(sim: &Simulation, trajectory: &Trajectory) -> Vec<(usize, usize)> {
    let t_int: Vec<(usize, usize)> = sim
        .truth
        .left_steps
        .iter()
        .map(|s| (s.stance_first, s.stance_last))
        .collect();
    let e_int: Vec<(usize, usize)> = trajectory
        .steps
        .iter()
        .map(|s| (s.stance_first, s.stance_last))
        .collect();
    metrics::match_stances(&t_int, &e_int)
}

/// Per-step errors as CSV: step, true x y, aligned estimate x y, absolute error, percentage error.
pub fn step_errors_csv(r: &TrialReport) -> String {
    let mut s = String::from(
        "step,truth x (m),truth y (m),estimate x (m),estimate y (m),error (m),error (%)\n",
    );
    for (k, (t, e)) in r.truth_xy.iter().zip(&r.estimate_xy).enumerate() {
        let _ = writeln!(
            s,
            "{k},{},{},{},{},{},{}",
            t[0], t[1], e[0], e[1], r.errors.absolute_m[k], r.errors.percent[k]
        );
    }
    s
}

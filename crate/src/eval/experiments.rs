//! The paper's experiments (§3) on simulated walks: per trial, the per-step errors after first-step alignment
//! (Fig. 4b, c), their areas (Table 1), the loop misclosure (Table 2) and the landmark errors (Table 3). Only
//! systems that exist are evaluated; the IMU/US and IUP columns join as those stages land.
use crate::calibration::calibrate_and_average;
use crate::estimator::{track, TrackerSettings, Trajectory};
use crate::eval::metrics::{self, LandmarkVisit, Misclosure, StepErrors};
use crate::eval::simulator::{simulate, Scene, Simulation};
use crate::systems::iup::particle_settings::ParticleSettings;
use crate::systems::iup::run::{run_iup, IupRun};
use crate::systems::iup::StartPose;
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

fn evaluate_in(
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
        metrics::align_on_first_step(&est_xy, &truth_xy, 1).expect("two pairs")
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

/// Each true left-foot step paired with the estimated step whose stance overlaps it most: (truth, estimate)
/// indices, in time order.
fn matched_steps(sim: &Simulation, trajectory: &Trajectory) -> Vec<(usize, usize)> {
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

/// The best any inter-foot step sensor could do on a tracked trial: each step for which `exact_at(j)` holds (`j`
/// the index of the estimated step it ends at) exact in the left foot's frame at its first stance, and turned
/// into the navigation frame by the INS heading there, as §2.5 turns the ultrasound step; the others the IMU's
/// own. What is left is the INS heading error, which no step measurement sees. Returns the cumulative absolute
/// error after the §3.1 alignment and the start-to-end distance of the footsteps, m.
pub fn exact_step_ceiling(
    sim: &Simulation,
    trajectory: &Trajectory,
    exact_at: &dyn Fn(usize) -> bool,
) -> Option<(f64, f64)> {
    let pairs = matched_steps(sim, trajectory);
    let truth = &sim.truth.left_steps;
    let xy = |p: [f64; 3]| [p[0], p[1]];
    let truth_xy: Vec<[f64; 2]> = pairs
        .iter()
        .map(|&(i, _)| xy(truth[i].pos_in_nav_m))
        .collect();
    let mut exact = vec![xy(trajectory.steps[pairs.first()?.1].pos_in_nav_m)];
    for (m, w) in pairs.windows(2).enumerate() {
        let ((ia, ja), (_, jb)) = (w[0], w[1]);
        let p = exact[m];
        if !exact_at(jb) {
            let (a, b) = (
                trajectory.steps[ja].pos_in_nav_m,
                trajectory.steps[jb].pos_in_nav_m,
            );
            exact.push([p[0] + b[0] - a[0], p[1] + b[1] - a[1]]);
            continue;
        }
        // The INS heading error at the step's first stance turns the true step.
        let (sn, cs) = (trajectory.steps[ja].heading_rad - truth[ia].heading_rad).sin_cos();
        let d = [
            truth_xy[m + 1][0] - truth_xy[m][0],
            truth_xy[m + 1][1] - truth_xy[m][1],
        ];
        exact.push([p[0] + cs * d[0] - sn * d[1], p[1] + sn * d[0] + cs * d[1]]);
    }
    let alignment = metrics::align_on_first_step(&exact, &truth_xy, 1)?;
    let errors = metrics::step_errors(&exact, &truth_xy, &alignment);
    let (a, b) = (exact.first()?, exact.last()?);
    Some((errors.cumulative_m, (b[0] - a[0]).hypot(b[1] - a[1])))
}

/// The ceiling of step measurements ([`exact_step_ceiling`]) beside IMU and IMU/US, at each error factor
/// (means over the seeds), as Markdown.
pub fn markdown_step_ceiling(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    factors: &[f64],
    settings: &TrackerSettings,
) -> Result<String> {
    let mut s = String::from(
        "**The ceiling of any step measurement (IMU/US's §2.5 chain).** Every step exact in the left foot's frame, \
         turned into the navigation frame by the INS heading at its first stance: what an error-free inter-foot \
         sensor would give. What is left is heading error. \"Where used\": exact only on the steps where IMU/US \
         used its ultrasound (line of sight), the IMU's step elsewhere. Type 2: the distance from the first \
         footstep to the last (the footsteps' misclosure). Mean over the seeds; the error factor as in the table \
         above.\n\n\
         | error factor | Type 1 cum. error IMU (m) | IMU/US | exact steps | exact where used | IMU/US / IMU | exact / IMU | exact where used / IMU | Type 2 footstep misclosure IMU (m) | IMU/US | exact steps | exact where used |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let n = seeds.len().max(1) as f64;
    let ends = |t: &Trajectory| -> f64 {
        match (t.steps.first(), t.steps.last()) {
            (Some(a), Some(b)) => {
                (b.pos_in_nav_m[0] - a.pos_in_nav_m[0]).hypot(b.pos_in_nav_m[1] - a.pos_in_nav_m[1])
            }
            _ => 0.0,
        }
    };
    for &f in factors {
        let (s1, s2) = (scale_imu_errors(type1, f), scale_imu_errors(type2, f));
        // Per scene: IMU, IMU/US, exact steps, exact where used (Type 1 cumulative error, Type 2 footsteps'
        // start to end).
        let mut v = [[0.0; 4]; 2];
        for &seed in seeds {
            for (k, scene) in [&s1, &s2].into_iter().enumerate() {
                let t = tracked_trial(scene, seed, settings)?;
                let Some((us_t, us_steps, us)) = imu_us_trial(scene, seed, &t.sim, &t.trajectory)?
                else {
                    return Err(setting(
                        "scenes",
                        "the step ceiling needs ultrasound in both scenes",
                    ));
                };
                let used: std::collections::HashSet<usize> =
                    us_steps.iter().filter(|u| u.used).map(|u| u.step).collect();
                let few = || setting("tracker", "a trial has fewer than two matched steps");
                let all = exact_step_ceiling(&t.sim, &t.trajectory, &|_| true).ok_or_else(few)?;
                let where_used = exact_step_ceiling(&t.sim, &t.trajectory, &|j| used.contains(&j))
                    .ok_or_else(few)?;
                let figures = if k == 0 {
                    [
                        t.imu.errors.cumulative_m,
                        us.errors.cumulative_m,
                        all.0,
                        where_used.0,
                    ]
                } else {
                    [ends(&t.trajectory), ends(&us_t), all.1, where_used.1]
                };
                for (acc, x) in v[k].iter_mut().zip(figures) {
                    *acc += x / n;
                }
            }
        }
        let share = |x: f64| 100.0 * x / v[0][0].max(1e-12);
        let _ = writeln!(
            s,
            "| ×{f} | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} % | {:.0} % | {:.0} % | {:.3} | {:.3} | {:.3} | {:.3} |",
            v[0][0],
            v[0][1],
            v[0][2],
            v[0][3],
            share(v[0][1]),
            share(v[0][2]),
            share(v[0][3]),
            v[1][0],
            v[1][1],
            v[1][2],
            v[1][3],
        );
    }
    Ok(s)
}

/// How one scene's IMU/US steps split by the walker's turn: steps, steps with a fix in both windows, steps whose
/// ultrasound was used; straight (index 0) and turning (index 1).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct LineOfSight {
    /// Steps, per class.
    pub steps: [usize; 2],
    /// Steps with a fix in both windows, per class.
    pub both_fixes: [usize; 2],
    /// Steps whose ultrasound step was used, per class.
    pub used: [usize; 2],
    /// Steps with no fix with the right foot leading (after the left's stance), and with the left leading.
    pub no_fix: [usize; 2],
}

/// A step turns when the true heading of the left foot changes by more than this over it, degrees.
pub const TURNING_STEP_DEG: f64 = 10.0;

/// Line of sight on a tracked trial's IMU/US steps, split by the true turn of each step (more than
/// [`TURNING_STEP_DEG`] is turning).
pub fn line_of_sight(
    sim: &Simulation,
    trajectory: &Trajectory,
    us_steps: &[crate::systems::imu_us::UltrasoundStep],
) -> LineOfSight {
    let truth = &sim.truth.left_steps;
    // The truth step each estimated step ends at.
    let truth_of: std::collections::HashMap<usize, usize> = matched_steps(sim, trajectory)
        .into_iter()
        .map(|(i, j)| (j, i))
        .collect();
    let mut out = LineOfSight::default();
    let has_fix =
        |w: &Option<crate::systems::imu_us::WindowFix>| w.as_ref().is_some_and(|w| w.fixes > 0);
    for u in us_steps {
        let (Some(&ib), Some(&ia)) = (truth_of.get(&u.step), truth_of.get(&(u.step - 1))) else {
            continue;
        };
        let turn = crate::math::wrap_angle(truth[ib].heading_rad - truth[ia].heading_rad);
        let c = usize::from(turn.abs().to_degrees() > TURNING_STEP_DEG);
        out.steps[c] += 1;
        let (a, b) = (has_fix(&u.right_leading), has_fix(&u.left_leading));
        out.both_fixes[c] += usize::from(a && b);
        out.used[c] += usize::from(u.used);
        out.no_fix[0] += usize::from(!a);
        out.no_fix[1] += usize::from(!b);
    }
    out
}

/// [`line_of_sight`] for each scene and seed, as Markdown.
pub fn markdown_line_of_sight(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    settings: &TrackerSettings,
) -> Result<String> {
    let mut s = format!(
        "**Where the ultrasound has line of sight** (IMU/US, the steps split by the true turn of the left foot \
         over the step: more than {TURNING_STEP_DEG}° is turning). \"Both fixes\": a fix in each window, so an \
         ultrasound step exists; \"used\": it was within the gate of the IMU step. \"No fix\": steps with no fix \
         with the right foot leading / with the left foot leading.\n\n\
         | scene | seed | straight steps | both fixes | used | turning steps | both fixes | used | no fix (right leading / left leading) |\n\
         |---|---|---|---|---|---|---|---|---|\n"
    );
    for (name, scene) in [("Type 1", type1), ("Type 2", type2)] {
        for &seed in seeds {
            let t = tracked_trial(scene, seed, settings)?;
            let Some((_, us_steps, _)) = imu_us_trial(scene, seed, &t.sim, &t.trajectory)? else {
                continue;
            };
            let l = line_of_sight(&t.sim, &t.trajectory, &us_steps);
            let _ = writeln!(
                s,
                "| {name} | {seed} | {} | {} | {} | {} | {} | {} | {} / {} |",
                l.steps[0],
                l.both_fixes[0],
                l.used[0],
                l.steps[1],
                l.both_fixes[1],
                l.used[1],
                l.no_fix[0],
                l.no_fix[1]
            );
        }
    }
    Ok(s)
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

/// Simulate `scene` with `seed` and evaluate the IMU system on it.
pub fn run_imu_trial(scene: &Scene, seed: u64, settings: &TrackerSettings) -> Result<TrialReport> {
    Ok(run_trial(scene, seed, settings)?.imu)
}

/// The three systems on one trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialReports {
    /// IMU.
    pub imu: TrialReport,
    /// IMU/US, when the walk has ultrasound.
    pub imu_us: Option<TrialReport>,
    /// IUP, when the scene has walls.
    pub iup: Option<TrialReport>,
}

/// A simulated walk tracked by the IMU system, with its evaluation: what the IMU/US and IUP systems start from.
pub struct TrackedTrial {
    /// The simulation (recording and truth).
    pub sim: Simulation,
    /// The IMU system's trajectory.
    pub trajectory: Trajectory,
    /// Its evaluation.
    pub imu: TrialReport,
}

/// Simulate `scene` with `seed` and track it with the IMU system.
pub fn tracked_trial(scene: &Scene, seed: u64, settings: &TrackerSettings) -> Result<TrackedTrial> {
    let sim = simulate(scene, seed)?;
    let samples = calibrate_and_average(&sim.recording, None)?;
    let trajectory = track(&samples, sim.recording.proximity.as_ref(), settings)?;
    let imu = evaluate(scene, seed, "IMU", &sim, &trajectory)?;
    Ok(TrackedTrial {
        sim,
        trajectory,
        imu,
    })
}

/// The IUP system with `particles` on a tracked trial (`None` when the scene has no walls). It runs on the IMU
/// steps: in simulation the IMU/US steps are not yet better than the IMU's (issue 5), so the filter gets the
/// better input. `footpath track --mode iup --iup-input imu-us` runs the paper's chain.
pub fn iup_report(
    scene: &Scene,
    seed: u64,
    t: &TrackedTrial,
    particles: &ParticleSettings,
) -> Result<Option<TrialReport>> {
    Ok(iup_trial(scene, seed, &t.sim, &t.trajectory, &t.imu, particles, false)?.map(|(_, r)| r))
}

/// Simulate `scene` with `seed`; evaluate the IMU system, the IMU/US system when the walk has ultrasound, and
/// the particle filter (default settings) on the IMU steps when the scene has walls.
pub fn run_trial(scene: &Scene, seed: u64, settings: &TrackerSettings) -> Result<TrialReports> {
    let t = tracked_trial(scene, seed, settings)?;
    let us = imu_us_trial(scene, seed, &t.sim, &t.trajectory)?;
    let iup = iup_report(scene, seed, &t, &ParticleSettings::default())?;
    Ok(TrialReports {
        imu: t.imu,
        imu_us: us.map(|(_, _, r)| r),
        iup,
    })
}

/// The start pose a trial gives the particle filter: the true first stance, and the heading that puts the
/// input's first step on the true first step (the same information the §3.1 alignment gives the other
/// systems), with the default start uncertainty. `input_alignment` is the input's §3.1 alignment (from its
/// [`evaluate`] report); `None` when the input has no step.
pub fn trial_start(
    input: &Trajectory,
    input_alignment: &metrics::Alignment2d,
) -> Option<StartPose> {
    let first = input.steps.first()?;
    let p = input_alignment.apply([first.pos_in_nav_m[0], first.pos_in_nav_m[1]]);
    Some(StartPose {
        x_m: p[0],
        y_m: p[1],
        heading_deg: (first.heading_rad + input_alignment.rotation_rad).to_degrees(),
        ..Default::default()
    })
}

/// The IUP system on a simulated walk already tracked (by IMU or IMU/US) and evaluated (`input_report`; `None`
/// when the scene has no walls): the filter's run and its evaluation in the map frame, with wall checks and the
/// cloud's spread.
pub fn iup_trial(
    scene: &Scene,
    seed: u64,
    sim: &Simulation,
    input: &Trajectory,
    input_report: &TrialReport,
    settings: &ParticleSettings,
    keep_particles: bool,
) -> Result<Option<(IupRun, TrialReport)>> {
    if scene.map.walls.is_empty() {
        return Ok(None);
    }
    let start = trial_start(input, &input_report.alignment)
        .ok_or_else(|| setting("iup", "the tracked walk has no step"))?;
    let run = run_iup(input, &scene.map, &start, settings, seed, keep_particles)?;
    let mut report = evaluate_in_map_frame(scene, seed, "IUP", sim, &run.trajectory)?;
    let summary = run.summary();
    let (through, outside) = summary.map_violations;
    report.map_violations = Some([through, outside]);
    report.mean_spread_m = Some(summary.mean_spread_m);
    Ok(Some((run, report)))
}

/// The IMU/US system on a simulated walk already tracked by the IMU system (`None` without ultrasound): the
/// corrected trajectory, its per-step ultrasound record and its evaluation.
pub fn imu_us_trial(
    scene: &Scene,
    seed: u64,
    sim: &Simulation,
    imu: &Trajectory,
) -> Result<
    Option<(
        Trajectory,
        Vec<crate::systems::imu_us::UltrasoundStep>,
        TrialReport,
    )>,
> {
    if sim.recording.ultrasound.is_empty() {
        return Ok(None);
    }
    let settings = trial_ultrasound_settings(scene);
    let (corrected, steps) =
        crate::systems::imu_us::apply_ultrasound(imu, &sim.recording.ultrasound, &settings)?;
    let mut report = evaluate(scene, seed, "IMU/US", sim, &corrected)?;
    report.ultrasound_steps = Some([steps.iter().filter(|s| s.used).count(), steps.len()]);
    Ok(Some((corrected, steps, report)))
}

/// The ultrasound settings a simulated trial uses: the defaults with the scene's geometry, and `fusion`.
pub fn trial_ultrasound_settings(scene: &Scene) -> crate::systems::imu_us::UltrasoundSettings {
    crate::systems::imu_us::UltrasoundSettings {
        geometry: scene.sensors.ultrasound.geometry.clone(),
        ..Default::default()
    }
}

/// The IMU/US system's "ekf" method on a simulated walk (`None` without ultrasound): the inter-foot ranges as
/// EKF updates inside the tracker, evaluated like the others.
pub fn imu_us_ekf_trial(
    scene: &Scene,
    seed: u64,
    sim: &Simulation,
    settings: &TrackerSettings,
) -> Result<Option<(Trajectory, TrialReport)>> {
    if sim.recording.ultrasound.is_empty() {
        return Ok(None);
    }
    let samples = calibrate_and_average(&sim.recording, None)?;
    let t = crate::systems::imu_us::track_with_range_updates(
        &samples,
        sim.recording.proximity.as_ref(),
        &sim.recording.ultrasound,
        settings,
        &trial_ultrasound_settings(scene),
    )?;
    let report = evaluate(scene, seed, "IMU/US (EKF ranges)", sim, &t)?;
    Ok(Some((t, report)))
}

/// The two IMU/US methods side by side on the same trials: the paper's step fusion (default covariance
/// weighting, and §2.5's rule) and the inter-foot range update in the EKF, as Markdown.
pub fn markdown_us_methods(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    settings: &TrackerSettings,
) -> Result<String> {
    let mut s = String::from(
        "**IMU/US methods on the same trials.** Step fusion with covariance weights (the default), with §2.5's \
         displacement weights, and the inter-foot ranges as EKF updates (beyond the paper). Type 1: cumulative \
         absolute error; Type 2: loop misclosure.\n\n\
         | scene | seed | IMU (m) | fusion, covariance | fusion, paper | EKF ranges | range updates applied / rejected |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for (scene, type1_scene) in [(type1, true), (type2, false)] {
        for &seed in seeds {
            let sim = simulate(scene, seed)?;
            let samples = calibrate_and_average(&sim.recording, None)?;
            let t = track(&samples, sim.recording.proximity.as_ref(), settings)?;
            let figure = |r: &TrialReport| {
                if type1_scene {
                    r.errors.cumulative_m
                } else {
                    r.misclosure.horizontal_m
                }
            };
            let imu = evaluate(scene, seed, "IMU", &sim, &t)?;
            let mut fused = Vec::new();
            for fusion in [
                crate::systems::imu_us::StepFusion::Covariance,
                crate::systems::imu_us::StepFusion::Paper,
            ] {
                let us = crate::systems::imu_us::UltrasoundSettings {
                    fusion,
                    ..trial_ultrasound_settings(scene)
                };
                let (c, _) =
                    crate::systems::imu_us::apply_ultrasound(&t, &sim.recording.ultrasound, &us)?;
                fused.push(figure(&evaluate(scene, seed, "IMU/US", &sim, &c)?));
            }
            let Some((ekf_t, ekf)) = imu_us_ekf_trial(scene, seed, &sim, settings)? else {
                continue;
            };
            let d = ekf_t.diagnostics.range_aiding.unwrap_or_default();
            let _ = writeln!(
                s,
                "| {} | {seed} | {:.3} | {:.3} | {:.3} | {:.3} | {} / {} |",
                scene.name,
                figure(&imu),
                fused[0],
                fused[1],
                figure(&ekf),
                d.updates,
                d.rejected
            );
        }
    }
    Ok(s)
}

/// The paper's Table 1 (Type 1): cumulative absolute error (m) and percentage error, IMU / IMU-US / IUP.
pub const PAPER_TABLE1: [([f64; 3], [f64; 3]); 3] = [
    ([14.80, 12.42, 6.956], [108.5, 84.35, 56.65]),
    ([19.84, 16.45, 7.323], [140.6, 104.2, 52.05]),
    ([14.65, 13.15, 6.068], [100.7, 97.53, 53.90]),
];
/// The paper's Table 2 (Type 2): loop misclosure (m) and percentage, IMU / IMU-US / IUP.
pub const PAPER_TABLE2: [([f64; 3], [f64; 3]); 3] = [
    ([0.176, 0.143, 0.592], [0.319, 0.26, 1.07]),
    ([0.319, 0.551, 0.423], [0.579, 1.00, 0.77]),
    ([0.553, 0.439, 0.326], [1.005, 0.79, 0.59]),
];
/// The paper's Table 3 (Type 2): estimated maximum error (m), IMU / IMU-US.
pub const PAPER_TABLE3_MAX_M: [[f64; 2]; 3] = [[0.47, 0.48], [1.19, 0.92], [1.80, 1.74]];

/// Type 1 and Type 2 trials.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Type 1 trials, one per seed.
    pub type1: Vec<TrialReport>,
    /// Type 2 trials, one per seed.
    pub type2: Vec<TrialReport>,
    /// The same Type 1 trials through the IMU/US system (empty when the scene has no ultrasound).
    pub type1_us: Vec<TrialReport>,
    /// Type 2 through IMU/US.
    pub type2_us: Vec<TrialReport>,
    /// Type 1 through IUP (empty without walls).
    pub type1_iup: Vec<TrialReport>,
    /// Type 2 through IUP.
    pub type2_iup: Vec<TrialReport>,
}

/// Run the trials of both scenes for each seed with the IMU system.
pub fn evaluate_all(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    settings: &TrackerSettings,
) -> Result<Evaluation> {
    type Columns = (Vec<TrialReport>, Vec<TrialReport>, Vec<TrialReport>);
    let run = |scene: &Scene| -> Result<Columns> {
        let (mut imu, mut us, mut iup) = (Vec::new(), Vec::new(), Vec::new());
        for &s in seeds {
            let r = run_trial(scene, s, settings)?;
            imu.push(r.imu);
            us.extend(r.imu_us);
            iup.extend(r.iup);
        }
        Ok((imu, us, iup))
    };
    let (type1, type1_us, type1_iup) = run(type1)?;
    let (type2, type2_us, type2_iup) = run(type2)?;
    Ok(Evaluation {
        type1,
        type2,
        type1_us,
        type2_us,
        type1_iup,
        type2_iup,
    })
}

fn paper(i: usize, v: f64) -> String {
    if i < 3 {
        format!("{v}")
    } else {
        "–".into()
    }
}

/// The analogues of Tables 1–3 as Markdown, the paper's values beside ours, then the IUP checks.
pub fn markdown_tables(eval: &Evaluation) -> String {
    let mut s = String::new();
    let col = |v: &[TrialReport], i: usize, f: &dyn Fn(&TrialReport) -> String| {
        v.get(i).map_or("–".to_string(), f)
    };
    // One figure for the three systems of trial i: "IMU | IMU/US | IUP".
    let systems = |r: &TrialReport,
                   us: &[TrialReport],
                   iup: &[TrialReport],
                   i: usize,
                   f: &dyn Fn(&TrialReport) -> String| {
        format!("{} | {} | {}", f(r), col(us, i, f), col(iup, i, f))
    };
    let used = |u: &TrialReport| {
        u.ultrasound_steps
            .map_or("–".into(), |[a, b]| format!("{a}/{b}"))
    };
    let _ = writeln!(
        s,
        "**Table 1 analogue (Type 1).** Area under the per-step absolute and percentage error curves (§3.1), \
         IMU, IMU/US and IUP; IMU and IMU/US after first-step alignment, IUP in the map frame. Paper values \
         from its Table 1.\n"
    );
    s.push_str("| trial | seed | steps matched | path (m) | cum. abs. error IMU (m) | IMU/US | IUP | paper IMU | paper IMU/US | paper IUP | cum. % error IMU | IMU/US | IUP | paper IMU | paper IMU/US | paper IUP | ultrasound steps used |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let cum = |u: &TrialReport| format!("{:.2}", u.errors.cumulative_m);
    let cum_pc = |u: &TrialReport| format!("{:.1}", u.errors.cumulative_percent);
    for (i, r) in eval.type1.iter().enumerate() {
        let p = PAPER_TABLE1.get(i);
        // The paper's three systems for figure k (0: m, 1: %).
        let pp = |k: usize| {
            (0..3)
                .map(|j| p.map_or("–".into(), |p| paper(i, [p.0, p.1][k][j])))
                .collect::<Vec<_>>()
                .join(" | ")
        };
        let ours =
            |f: &dyn Fn(&TrialReport) -> String| systems(r, &eval.type1_us, &eval.type1_iup, i, f);
        let _ = writeln!(
            s,
            "| {} | {} | {}/{} | {:.1} | {} | {} | {} | {} | {} |",
            i + 1,
            r.seed,
            r.matched_steps,
            r.true_steps,
            r.path_length_m,
            ours(&cum),
            pp(0),
            ours(&cum_pc),
            pp(1),
            col(&eval.type1_us, i, &used),
        );
    }
    let _ = writeln!(
        s,
        "\n**Tables 2 and 3 analogue (Type 2).** Loop misclosure (horizontal, start to end of the estimate) and \
         the largest error at a landmark pass (within {LANDMARK_RADIUS_M} m), IMU, IMU/US and IUP; paper values \
         from its Tables 2 and 3 (Table 3 has no IUP column).\n"
    );
    s.push_str("| trial | seed | path (m) | misclosure IMU (m) | IMU/US | IUP | paper IMU | paper IMU/US | paper IUP | misclosure % IMU | IMU/US | IUP | paper IMU | paper IMU/US | paper IUP | max landmark error IMU (m) | IMU/US | IUP | paper IMU | paper IMU/US | ultrasound steps used |\n");
    s.push_str(
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let lm = |r: &TrialReport| {
        r.max_landmark_error_m
            .map_or("–".into(), |v| format!("{v:.3}"))
    };
    let mis = |u: &TrialReport| format!("{:.3}", u.misclosure.horizontal_m);
    let mis_pc = |u: &TrialReport| format!("{:.2}", u.misclosure.horizontal_percent);
    for (i, r) in eval.type2.iter().enumerate() {
        let p2 = PAPER_TABLE2.get(i);
        let p3 = PAPER_TABLE3_MAX_M.get(i);
        let pp = |k: usize| {
            (0..3)
                .map(|j| p2.map_or("–".into(), |p| paper(i, [p.0, p.1][k][j])))
                .collect::<Vec<_>>()
                .join(" | ")
        };
        let ours =
            |f: &dyn Fn(&TrialReport) -> String| systems(r, &eval.type2_us, &eval.type2_iup, i, f);
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} |",
            i + 1,
            r.seed,
            r.path_length_m,
            ours(&mis),
            pp(0),
            ours(&mis_pc),
            pp(1),
            ours(&lm),
            p3.map_or("–".into(), |p| paper(i, p[0])),
            p3.map_or("–".into(), |p| paper(i, p[1])),
            col(&eval.type2_us, i, &used),
        );
    }
    let _ = writeln!(
        s,
        "\n**IUP checks.** Cumulative absolute error of IUP as a share of IMU's; the largest per-step percentage \
         error after the fifth step; estimates that moved through a wall or lie outside the plan; the mean RMS \
         spread of the particle cloud ({} particles); how close the aligned IMU footsteps came to a wall, beside \
         the IMU's largest error: a map corrects only the error that brings the track near a wall.\n",
        ParticleSettings::default().particles
    );
    s.push_str("| scene | seed | IUP / IMU cum. error | max % error after step 5 | through a wall | outside the plan | mean cloud spread (m) | IMU footsteps' nearest wall (m) | IMU largest error (m) |\n|---|---|---|---|---|---|---|---|---|\n");
    for (imu, iup) in eval
        .type1
        .iter()
        .zip(&eval.type1_iup)
        .chain(eval.type2.iter().zip(&eval.type2_iup))
    {
        let after5 = iup
            .errors
            .percent
            .iter()
            .skip(6)
            .cloned()
            .fold(0.0, f64::max);
        let [through, outside] = iup.map_violations.unwrap_or([0, 0]);
        let _ = writeln!(
            s,
            "| {} | {} | {:.0} % | {:.2} % | {} | {} | {:.3} | {} | {:.3} |",
            iup.scene,
            iup.seed,
            100.0 * iup.errors.cumulative_m / imu.errors.cumulative_m.max(1e-12),
            after5,
            through,
            outside,
            iup.mean_spread_m.unwrap_or(0.0),
            imu.nearest_wall_m
                .map_or("–".to_string(), |d| format!("{d:.2}")),
            imu.errors.max_m
        );
    }
    s
}

/// One row of the sensor-error ablation: the trials rerun with only some error sources switched on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AblationRow {
    /// Which error sources are on.
    pub variant: String,
    /// Type 1: mean over seeds of the cumulative absolute error, m·step.
    pub type1_cumulative_m: f64,
    /// Type 1: mean over seeds of the mean per-step error, m.
    pub type1_mean_error_m: f64,
    /// Type 2: mean over seeds of the loop misclosure, m.
    pub type2_misclosure_m: f64,
    /// Type 2: mean over seeds of the largest landmark error, m.
    pub type2_max_landmark_m: f64,
}

/// The IMU error sources switched on one at a time (with quantisation), then all together: which part of the
/// sensor model drives the error.
pub fn sensor_ablation(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    settings: &TrackerSettings,
) -> Result<Vec<AblationRow>> {
    type Edit = fn(&mut crate::eval::simulator::imu::ImuModel);
    fn quiet(m: &mut crate::eval::simulator::imu::ImuModel) {
        m.accel_noise_counts_at_100hz = [0.0; 3];
        m.gyro_noise_std_radps = 0.0;
        m.accel_scale_error_std = 0.0;
        m.gyro_scale_error_std = 0.0;
        m.accel_bias_std_mps2 = 0.0;
        m.gyro_bias_std_radps = 0.0;
        m.gyro_bias_walk_std = 0.0;
        m.gyro_g_sensitivity_std = 0.0;
    }
    let d = crate::eval::simulator::imu::ImuModel::default();
    let variants: Vec<(&str, Option<Edit>)> = vec![
        ("ideal sensors", None),
        ("quantisation only", Some(|_| {})),
        (
            "+ white noise",
            Some(|m| {
                let d = crate::eval::simulator::imu::ImuModel::default();
                m.accel_noise_counts_at_100hz = d.accel_noise_counts_at_100hz;
                m.gyro_noise_std_radps = d.gyro_noise_std_radps;
            }),
        ),
        (
            "+ residual biases and bias walk",
            Some(|m| {
                let d = crate::eval::simulator::imu::ImuModel::default();
                m.accel_bias_std_mps2 = d.accel_bias_std_mps2;
                m.gyro_bias_std_radps = d.gyro_bias_std_radps;
                m.gyro_bias_walk_std = d.gyro_bias_walk_std;
            }),
        ),
        (
            "+ residual scale and misalignment",
            Some(|m| {
                let d = crate::eval::simulator::imu::ImuModel::default();
                m.accel_scale_error_std = d.accel_scale_error_std;
                m.gyro_scale_error_std = d.gyro_scale_error_std;
            }),
        ),
        (
            "+ gyro g-sensitivity",
            Some(|m| {
                m.gyro_g_sensitivity_std =
                    crate::eval::simulator::imu::ImuModel::default().gyro_g_sensitivity_std;
            }),
        ),
    ];
    let mut rows = Vec::new();
    let mut run = |name: &str, edit: &dyn Fn(&mut Scene)| -> Result<()> {
        let (mut a, mut b) = (type1.clone(), type2.clone());
        edit(&mut a);
        edit(&mut b);
        let n = seeds.len().max(1) as f64;
        let (mut c1, mut m1, mut c2, mut l2) = (0.0, 0.0, 0.0, 0.0);
        for &s in seeds {
            let r1 = run_imu_trial(&a, s, settings)?;
            let r2 = run_imu_trial(&b, s, settings)?;
            c1 += r1.errors.cumulative_m / n;
            m1 += r1.errors.mean_m / n;
            c2 += r2.misclosure.horizontal_m / n;
            l2 += r2.max_landmark_error_m.unwrap_or(0.0) / n;
        }
        rows.push(AblationRow {
            variant: name.into(),
            type1_cumulative_m: c1,
            type1_mean_error_m: m1,
            type2_misclosure_m: c2,
            type2_max_landmark_m: l2,
        });
        Ok(())
    };
    for (name, edit) in &variants {
        match edit {
            None => run(name, &|s: &mut Scene| s.sensors.ideal = true)?,
            Some(f) => run(name, &|s: &mut Scene| {
                s.sensors.imu = d.clone();
                quiet(&mut s.sensors.imu);
                f(&mut s.sensors.imu);
            })?,
        }
    }
    run("all (the default model)", &|_: &mut Scene| {})?;
    Ok(rows)
}

/// The ablation as a Markdown table.
pub fn markdown_ablation(rows: &[AblationRow]) -> String {
    let mut s = String::from(
        "**Sensor-error ablation (IMU system, mean over the seeds).** Each row adds one error source to \
         quantisation alone; the last row is the full default model.\n\n\
         | sensor model | Type 1 cumulative error (m) | Type 1 mean error (m) | Type 2 misclosure (m) | Type 2 max landmark error (m) |\n\
         |---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.3} | {:.3} | {:.3} |",
            r.variant,
            r.type1_cumulative_m,
            r.type1_mean_error_m,
            r.type2_misclosure_m,
            r.type2_max_landmark_m
        );
    }
    s
}

/// The IMU's calibration residuals, biases and g-sensitivity multiplied by `factor`: a worse-calibrated board,
/// up to the paper's error level (×10 gives Type 1 cumulative errors like its Table 1).
pub fn scale_imu_errors(scene: &Scene, factor: f64) -> Scene {
    let mut s = scene.clone();
    let m = &mut s.sensors.imu;
    m.accel_scale_error_std *= factor;
    m.gyro_scale_error_std *= factor;
    m.gyro_g_sensitivity_std *= factor;
    m.gyro_bias_std_radps *= factor;
    m.gyro_bias_walk_std *= factor;
    s
}

/// Particle-filter noise for an IMU whose errors are `factor` times the simulated one's: heading noise
/// 0.4°·factor a step, length noise 5 %, 3,000 particles. Chosen by a small grid on the ×10 trials themselves
/// (in-sample), so it shows what the filter can do at that error level, not a tuned prediction.
pub fn particles_for_error_factor(factor: f64) -> ParticleSettings {
    ParticleSettings {
        heading_std_deg: 0.4 * factor,
        length_std: 0.05,
        particles: 3000,
        ..Default::default()
    }
}

/// The three systems as the sensor errors grow (means over the seeds), as Markdown.
pub fn markdown_error_scaling(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    factors: &[f64],
    settings: &TrackerSettings,
) -> Result<String> {
    let mut s = String::from(
        "**The three systems as the sensor errors grow (mean over the seeds).** The IMU's calibration residuals, \
         biases and g-sensitivity multiplied by a factor; ×10 reaches the paper's IMU error level. IUP runs with \
         the default particle noise (tuned to the ×1 IMU), and as \"IUP, noise ×f\" with noise for the error level \
         (`particles_for_error_factor`: 0.4°·f heading and 5 % length a step, 3,000 particles).\n\n\
         | error factor | Type 1 cum. error IMU (m) | IMU/US | IUP | IUP, noise ×f | IMU/US / IMU | IUP / IMU | IUP, noise ×f / IMU | Type 2 misclosure IMU (m) | IMU/US | IUP | IUP, noise ×f | Type 2 max landmark error IMU (m) | IMU/US | IUP | IUP, noise ×f | IUP estimates through a wall |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for &f in factors {
        let n = seeds.len().max(1) as f64;
        // Per system (IMU, IMU/US, IUP, IUP with scaled noise): Type 1 cumulative error, Type 2 misclosure,
        // Type 2 landmark error.
        let mut v = [[0.0; 3]; 4];
        let mut through = 0;
        let scaled = particles_for_error_factor(f);
        let (s1, s2) = (scale_imu_errors(type1, f), scale_imu_errors(type2, f));
        for &seed in seeds {
            // Each walk is simulated and tracked once; the two filters run on the same steps.
            let systems = |scene: &Scene| -> Result<[Option<TrialReport>; 4]> {
                let t = tracked_trial(scene, seed, settings)?;
                let us = imu_us_trial(scene, seed, &t.sim, &t.trajectory)?.map(|(_, _, r)| r);
                let iup = iup_report(scene, seed, &t, &ParticleSettings::default())?;
                let iup_scaled = iup_report(scene, seed, &t, &scaled)?;
                Ok([Some(t.imu), us, iup, iup_scaled])
            };
            let (sa, sb) = (systems(&s1)?, systems(&s2)?);
            for (k, (ra, rb)) in sa.into_iter().zip(sb).enumerate() {
                let (Some(ra), Some(rb)) = (ra, rb) else {
                    return Err(setting(
                        "scenes",
                        "the error-scaling table needs ultrasound and walls in both scenes",
                    ));
                };
                v[k][0] += ra.errors.cumulative_m / n;
                v[k][1] += rb.misclosure.horizontal_m / n;
                v[k][2] += rb.max_landmark_error_m.unwrap_or(0.0) / n;
                if k >= 2 {
                    through += ra.map_violations.unwrap_or_default()[0]
                        + rb.map_violations.unwrap_or_default()[0];
                }
            }
        }
        let share = |x: f64| 100.0 * x / v[0][0].max(1e-12);
        let _ = writeln!(
            s,
            "| ×{f} | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} % | {:.0} % | {:.0} % | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {through} |",
            v[0][0],
            v[1][0],
            v[2][0],
            v[3][0],
            share(v[1][0]),
            share(v[2][0]),
            share(v[3][0]),
            v[0][1],
            v[1][1],
            v[2][1],
            v[3][1],
            v[0][2],
            v[1][2],
            v[2][2],
            v[3][2],
        );
    }
    Ok(s)
}

/// The generated part of `docs/RESULTS.md`: Tables 1-3 and the ablation for these seeds.
pub fn results_markdown(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    settings: &TrackerSettings,
) -> Result<String> {
    let eval = evaluate_all(type1, type2, seeds, settings)?;
    let ablation = sensor_ablation(type1, type2, seeds, settings)?;
    let scaling = markdown_error_scaling(type1, type2, seeds, &[5.0, 10.0], settings)?;
    let methods = markdown_us_methods(type1, type2, seeds, settings)?;
    let ceiling = markdown_step_ceiling(type1, type2, seeds, &[1.0, 5.0, 10.0], settings)?;
    let sight = markdown_line_of_sight(type1, type2, seeds, settings)?;
    Ok(format!(
        "{}\n{}\n{}\n{}\n{}\n{}",
        markdown_tables(&eval),
        methods,
        scaling,
        ceiling,
        sight,
        markdown_ablation(&ablation)
    ))
}

//! The trials: a scene simulated with a seed, and tracked by the IMU, IMU/US and IUP systems.
use super::report::{evaluate, evaluate_in_map_frame, TrialReport};
use crate::calibration::calibrate_and_average;
use crate::estimator::{track, TrackerSettings, Trajectory};
use crate::eval::metrics;
use crate::eval::simulator::{simulate, Scene, Simulation};
use crate::systems::iup::particle_settings::ParticleSettings;
use crate::systems::iup::run::{run_iup, IupRun};
use crate::systems::iup::StartPose;
use crate::{error::setting, Result};
use serde::Serialize;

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
/// systems). Its heading spread is the default's (2°) combined with what the walker knows of the board's yaw on
/// the shoe (`mount_yaw_prior_std_rad`). `input_alignment` is the input's §3.1 alignment (from its
/// [`evaluate`] report); `None` when the input has no step.
pub fn trial_start(
    input: &Trajectory,
    input_alignment: &metrics::Alignment2d,
    mount_yaw_prior_std_rad: f64,
) -> Option<StartPose> {
    let first = input.steps.first()?;
    let p = input_alignment.apply([first.pos_in_nav_m[0], first.pos_in_nav_m[1]]);
    let default = StartPose::default();
    Some(StartPose {
        x_m: p[0],
        y_m: p[1],
        heading_deg: (first.heading_rad + input_alignment.rotation_rad).to_degrees(),
        // σ² = σ_default² + σ_mount²
        heading_std_deg: default
            .heading_std_deg
            .hypot(mount_yaw_prior_std_rad.to_degrees()),
        ..default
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
    let start = trial_start(
        input,
        &input_report.alignment,
        scene.sensors.imu.mount_yaw_prior_std_rad,
    )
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
        false,
    )?;
    let report = evaluate(scene, seed, "IMU/US (EKF ranges)", sim, &t)?;
    Ok(Some((t, report)))
}

//! The paper's experiments (§3) on simulated walks: per trial, the per-step errors after first-step alignment
//! (Fig. 4b, c), their areas (Table 1), the loop misclosure (Table 2) and the landmark errors (Table 3). Only
//! systems that exist are evaluated; the IMU/US and IUP columns join as those stages land.
use crate::calibration::calibrate_and_average;
use crate::metrics::{self, LandmarkVisit, Misclosure, StepErrors};
use crate::simulator::{simulate, Scene, Simulation};
use crate::tracker::{track, TrackerSettings, Trajectory};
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
    /// The §3.1 alignment applied to the estimate.
    pub alignment: metrics::Alignment2d,
    /// For each matched pair, the index of the estimated step (into the trajectory's steps).
    pub matched_estimate_steps: Vec<usize>,
    /// Matched true step positions, m.
    pub truth_xy: Vec<[f64; 2]>,
    /// Matched estimated step positions after alignment, m.
    pub estimate_xy: Vec<[f64; 2]>,
}

/// Evaluate an IMU-system trajectory against a simulation's truth.
pub fn evaluate(
    scene: &Scene,
    seed: u64,
    system: &str,
    sim: &Simulation,
    trajectory: &Trajectory,
) -> Result<TrialReport> {
    let truth = &sim.truth;
    let t_int: Vec<(usize, usize)> = truth
        .left_steps
        .iter()
        .map(|s| (s.stance_first, s.stance_last))
        .collect();
    let e_int: Vec<(usize, usize)> = trajectory
        .steps
        .iter()
        .map(|s| (s.stance_first, s.stance_last))
        .collect();
    let pairs = metrics::match_stances(&t_int, &e_int);
    if pairs.len() < 2 || pairs[0].0 != 0 {
        return Err(setting(
            "tracker",
            format!(
                "{}: only {} of {} true steps were detected (the standing start among them: {})",
                scene.name,
                pairs.len(),
                t_int.len(),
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
    let alignment = metrics::align_on_first_step(&est_xy, &truth_xy, 1).expect("two pairs");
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
        true_steps: t_int.len(),
        matched_steps: pairs.len(),
        estimated_steps: e_int.len(),
        path_length_m,
        errors,
        misclosure: metrics::misclosure(first, last, path_length_m),
        truth_misclosure_m: (t1[0] - t0[0]).hypot(t1[1] - t0[1]),
        max_landmark_error_m: visits.iter().map(|v| v.error_m).reduce(f64::max),
        ultrasound_steps: None,
        landmark_visits: visits,
        alignment,
        matched_estimate_steps: pairs.iter().map(|&(_, j)| j).collect(),
        truth_xy,
        estimate_xy: aligned,
    })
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
    Ok(run_trial(scene, seed, settings)?.0)
}

/// Simulate `scene` with `seed`; evaluate the IMU system, and the IMU/US system when the walk has ultrasound.
pub fn run_trial(
    scene: &Scene,
    seed: u64,
    settings: &TrackerSettings,
) -> Result<(TrialReport, Option<TrialReport>)> {
    let sim = simulate(scene, seed)?;
    let samples = calibrate_and_average(&sim.recording, None)?;
    let t = track(&samples, sim.recording.proximity.as_ref(), settings)?;
    let imu = evaluate(scene, seed, "IMU", &sim, &t)?;
    let us = imu_us_trial(scene, seed, &sim, &t)?.map(|(_, _, r)| r);
    Ok((imu, us))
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
        Vec<crate::ultrasound::UltrasoundStep>,
        TrialReport,
    )>,
> {
    if sim.recording.ultrasound.is_empty() {
        return Ok(None);
    }
    let settings = crate::ultrasound::UltrasoundSettings {
        geometry: scene.sensors.ultrasound.geometry.clone(),
        ..Default::default()
    };
    let (corrected, steps) =
        crate::ultrasound::apply_ultrasound(imu, &sim.recording.ultrasound, &settings)?;
    let mut report = evaluate(scene, seed, "IMU/US", sim, &corrected)?;
    report.ultrasound_steps = Some([steps.iter().filter(|s| s.used).count(), steps.len()]);
    Ok(Some((corrected, steps, report)))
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
}

/// Run the trials of both scenes for each seed with the IMU system.
pub fn evaluate_all(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    settings: &TrackerSettings,
) -> Result<Evaluation> {
    let run = |scene: &Scene| -> Result<(Vec<TrialReport>, Vec<TrialReport>)> {
        let mut imu = Vec::new();
        let mut us = Vec::new();
        for &s in seeds {
            let (a, b) = run_trial(scene, s, settings)?;
            imu.push(a);
            us.extend(b);
        }
        Ok((imu, us))
    };
    let (type1, type1_us) = run(type1)?;
    let (type2, type2_us) = run(type2)?;
    Ok(Evaluation {
        type1,
        type2,
        type1_us,
        type2_us,
    })
}

fn paper(i: usize, v: f64) -> String {
    if i < 3 {
        format!("{v}")
    } else {
        "–".into()
    }
}

/// The analogues of Tables 1–3 as Markdown, the paper's values beside ours.
pub fn markdown_tables(eval: &Evaluation) -> String {
    let mut s = String::new();
    let us = |v: &[TrialReport], i: usize, f: &dyn Fn(&TrialReport) -> String| {
        v.get(i).map_or("–".to_string(), f)
    };
    let used = |u: &TrialReport| {
        u.ultrasound_steps
            .map_or("–".into(), |[a, b]| format!("{a}/{b}"))
    };
    let _ = writeln!(
        s,
        "**Table 1 analogue (Type 1).** Area under the per-step absolute and percentage error curves after \
         first-step alignment (§3.1), IMU and IMU/US systems; paper values from its Table 1.\n"
    );
    s.push_str("| trial | seed | steps matched | path (m) | cum. abs. error IMU (m) | IMU/US | paper IMU | paper IMU/US | cum. % error IMU | IMU/US | paper IMU | paper IMU/US | ultrasound steps used |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (i, r) in eval.type1.iter().enumerate() {
        let p = PAPER_TABLE1.get(i);
        let _ = writeln!(
            s,
            "| {} | {} | {}/{} | {:.1} | {:.2} | {} | {} | {} | {:.1} | {} | {} | {} | {} |",
            i + 1,
            r.seed,
            r.matched_steps,
            r.true_steps,
            r.path_length_m,
            r.errors.cumulative_m,
            us(&eval.type1_us, i, &|u| format!(
                "{:.2}",
                u.errors.cumulative_m
            )),
            p.map_or("–".into(), |p| paper(i, p.0[0])),
            p.map_or("–".into(), |p| paper(i, p.0[1])),
            r.errors.cumulative_percent,
            us(&eval.type1_us, i, &|u| format!(
                "{:.1}",
                u.errors.cumulative_percent
            )),
            p.map_or("–".into(), |p| paper(i, p.1[0])),
            p.map_or("–".into(), |p| paper(i, p.1[1])),
            us(&eval.type1_us, i, &used),
        );
    }
    let _ = writeln!(
        s,
        "\n**Tables 2 and 3 analogue (Type 2).** Loop misclosure (horizontal, start to end of the estimate) and \
         the largest error at a landmark pass (within {LANDMARK_RADIUS_M} m), IMU and IMU/US; paper values from \
         its Tables 2 and 3.\n"
    );
    s.push_str("| trial | seed | path (m) | misclosure IMU (m) | IMU/US | paper IMU | paper IMU/US | misclosure % IMU | IMU/US | paper IMU | paper IMU/US | max landmark error IMU (m) | IMU/US | paper IMU | paper IMU/US | ultrasound steps used |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let lm = |r: &TrialReport| {
        r.max_landmark_error_m
            .map_or("–".into(), |v| format!("{v:.3}"))
    };
    for (i, r) in eval.type2.iter().enumerate() {
        let p2 = PAPER_TABLE2.get(i);
        let p3 = PAPER_TABLE3_MAX_M.get(i);
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} | {:.3} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} |",
            i + 1,
            r.seed,
            r.path_length_m,
            r.misclosure.horizontal_m,
            us(&eval.type2_us, i, &|u| format!("{:.3}", u.misclosure.horizontal_m)),
            p2.map_or("–".into(), |p| paper(i, p.0[0])),
            p2.map_or("–".into(), |p| paper(i, p.0[1])),
            r.misclosure.horizontal_percent,
            us(&eval.type2_us, i, &|u| format!("{:.2}", u.misclosure.horizontal_percent)),
            p2.map_or("–".into(), |p| paper(i, p.1[0])),
            p2.map_or("–".into(), |p| paper(i, p.1[1])),
            lm(r),
            us(&eval.type2_us, i, &lm),
            p3.map_or("–".into(), |p| paper(i, p[0])),
            p3.map_or("–".into(), |p| paper(i, p[1])),
            us(&eval.type2_us, i, &used),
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
    type Edit = fn(&mut crate::simulator::imu::ImuModel);
    fn quiet(m: &mut crate::simulator::imu::ImuModel) {
        m.accel_noise_counts_at_100hz = [0.0; 3];
        m.gyro_noise_std_radps = 0.0;
        m.accel_scale_error_std = 0.0;
        m.gyro_scale_error_std = 0.0;
        m.accel_bias_std_mps2 = 0.0;
        m.gyro_bias_std_radps = 0.0;
        m.gyro_bias_walk_std = 0.0;
        m.gyro_g_sensitivity_std = 0.0;
    }
    let d = crate::simulator::imu::ImuModel::default();
    let variants: Vec<(&str, Option<Edit>)> = vec![
        ("ideal sensors", None),
        ("quantisation only", Some(|_| {})),
        (
            "+ white noise",
            Some(|m| {
                let d = crate::simulator::imu::ImuModel::default();
                m.accel_noise_counts_at_100hz = d.accel_noise_counts_at_100hz;
                m.gyro_noise_std_radps = d.gyro_noise_std_radps;
            }),
        ),
        (
            "+ residual biases and bias walk",
            Some(|m| {
                let d = crate::simulator::imu::ImuModel::default();
                m.accel_bias_std_mps2 = d.accel_bias_std_mps2;
                m.gyro_bias_std_radps = d.gyro_bias_std_radps;
                m.gyro_bias_walk_std = d.gyro_bias_walk_std;
            }),
        ),
        (
            "+ residual scale and misalignment",
            Some(|m| {
                let d = crate::simulator::imu::ImuModel::default();
                m.accel_scale_error_std = d.accel_scale_error_std;
                m.gyro_scale_error_std = d.gyro_scale_error_std;
            }),
        ),
        (
            "+ gyro g-sensitivity",
            Some(|m| {
                m.gyro_g_sensitivity_std =
                    crate::simulator::imu::ImuModel::default().gyro_g_sensitivity_std;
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

/// The generated part of `docs/RESULTS.md`: Tables 1-3 and the ablation for these seeds.
pub fn results_markdown(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    settings: &TrackerSettings,
) -> Result<String> {
    let eval = evaluate_all(type1, type2, seeds, settings)?;
    let ablation = sensor_ablation(type1, type2, seeds, settings)?;
    Ok(format!(
        "{}\n{}",
        markdown_tables(&eval),
        markdown_ablation(&ablation)
    ))
}

//! Tables 1-3 over the seeds, beside the paper's values, and the IMU/US methods compared on the same trials.
use super::report::{evaluate, TrialReport, LANDMARK_RADIUS_M};
use super::trials::{imu_us_ekf_trial, run_trial, trial_ultrasound_settings};
use crate::calibration::calibrate_and_average;
use crate::estimator::{track, TrackerSettings};
use crate::eval::simulator::{simulate, Scene};
use crate::systems::iup::particle_settings::ParticleSettings;
use crate::Result;
use serde::Serialize;
use std::fmt::Write;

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

pub(super) fn paper(i: usize, v: f64) -> String {
    if i < 3 {
        format!("{v}")
    } else {
        "–".into()
    }
}

/// The analogues of Tables 1–3 as Markdown, the paper's values beside ours, then the IUP checks.
pub fn markdown_tables(eval: &Evaluation) -> String {
    let mut s = String::new();
    table1(&mut s, eval);
    tables2_3(&mut s, eval);
    iup_checks(&mut s, eval);
    s
}

/// Figure `f` of trial `i` of a system's reports, or a dash when the system has no such trial.
fn col(v: &[TrialReport], i: usize, f: &dyn Fn(&TrialReport) -> String) -> String {
    v.get(i).map_or("–".to_string(), f)
}

/// One figure for the three systems of trial i: "IMU | IMU/US | IUP".
fn systems(
    r: &TrialReport,
    us: &[TrialReport],
    iup: &[TrialReport],
    i: usize,
    f: &dyn Fn(&TrialReport) -> String,
) -> String {
    format!("{} | {} | {}", f(r), col(us, i, f), col(iup, i, f))
}

/// The ultrasound steps an IMU/US trial used, "used/all".
fn used(u: &TrialReport) -> String {
    u.ultrasound_steps
        .map_or("–".into(), |[a, b]| format!("{a}/{b}"))
}

/// Table 1's analogue: Type 1's cumulative errors.
fn table1(s: &mut String, eval: &Evaluation) {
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
}

/// Tables 2 and 3's analogue: Type 2's misclosure and landmark errors.
fn tables2_3(s: &mut String, eval: &Evaluation) {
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
}

/// IUP's checks: its share of IMU's error, wall violations, the cloud's spread, the nearest wall.
fn iup_checks(s: &mut String, eval: &Evaluation) {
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
}

//! What bounds IMU/US: the ceiling of any step measurement, and where the ultrasound has line of sight.
use super::report::matched_steps;
use super::trials::{imu_us_trial, tracked_trial};
use crate::estimator::{TrackerSettings, Trajectory};
use crate::eval::metrics;
use crate::eval::simulator::scene::Alignment;
use crate::eval::simulator::{Scene, Simulation};
use crate::{error::setting, Result};
use serde::Serialize;
use std::fmt::Write;

/// The best any inter-foot step sensor could do on a tracked trial: each step for which `exact_at(j)` holds (`j`
/// the index of the estimated step it ends at) exact in the left foot's frame at its first stance, and turned
/// into the navigation frame by the INS heading there, as §2.5 turns the ultrasound step; the others the IMU's
/// own. What is left is the INS heading error, which no step measurement sees. Returns the cumulative absolute
/// error after the §3.1 alignment and the start-to-end distance of the footsteps, m.
pub fn exact_step_ceiling(
    sim: &Simulation,
    trajectory: &Trajectory,
    alignment: Alignment,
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
    let alignment =
        super::report::align_steps(alignment, &exact, &truth_xy, trajectory, sim, &pairs)?;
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
    levels: &[super::ErrorLevel],
    settings: &TrackerSettings,
) -> Result<String> {
    let mut s = String::from(
        "**The ceiling of any step measurement (IMU/US's §2.5 chain).** Every step exact in the left foot's frame, \
         turned into the navigation frame by the INS heading at its first stance: what an error-free inter-foot \
         sensor would give. What is left is heading error. \"Where used\": exact only on the steps where IMU/US \
         used its ultrasound (line of sight), the IMU's step elsewhere. Type 2: the distance from the first \
         footstep to the last (the footsteps' misclosure). Mean over the seeds; the IMU and error factor as in the table \
         above.\n\n\
         | IMU, error factor | Type 1 cum. error IMU (m) | IMU/US | exact steps | exact where used | IMU/US / IMU | exact / IMU | exact where used / IMU | Type 2 footstep misclosure IMU (m) | IMU/US | exact steps | exact where used |\n\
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
    for level in levels {
        let (s1, s2) = (level.scene(type1), level.scene(type2));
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
                let all = exact_step_ceiling(&t.sim, &t.trajectory, scene.alignment, &|_| true)
                    .ok_or_else(few)?;
                let where_used = exact_step_ceiling(&t.sim, &t.trajectory, scene.alignment, &|j| {
                    used.contains(&j)
                })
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
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} % | {:.0} % | {:.0} % | {:.3} | {:.3} | {:.3} | {:.3} |",
            level.label(),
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

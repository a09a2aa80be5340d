//! The sensor models' share of the error (the ablation), and the three systems as the sensor errors grow.
use super::report::TrialReport;
use super::trials::{imu_us_trial, iup_report, run_imu_trial, tracked_trial};
use crate::estimator::TrackerSettings;
use crate::eval::simulator::Scene;
use crate::systems::iup::particle_settings::ParticleSettings;
use crate::{error::setting, Result};
use serde::Serialize;
use std::fmt::Write;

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

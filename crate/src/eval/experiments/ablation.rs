//! The sensor models' share of the error (the ablation), and the three systems as the sensor errors grow.
use super::report::TrialReport;
use super::trials::{imu_us_trial, iup_report, run_imu_trial, tracked_trial};
use crate::estimator::TrackerSettings;
use crate::eval::simulator::imu::ImuModelKind;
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

/// The IMU's calibration residuals, biases and g-sensitivity, and the board's drift, shock, flex and mount,
/// multiplied by `factor` (the mount at most 0.8 rad): a worse-calibrated board.
pub fn scale_imu_errors(scene: &Scene, factor: f64) -> Scene {
    let mut s = scene.clone();
    let m = &mut s.sensors.imu;
    m.accel_scale_error_std *= factor;
    m.gyro_scale_error_std *= factor;
    m.gyro_g_sensitivity_std *= factor;
    m.gyro_bias_std_radps *= factor;
    m.gyro_bias_walk_std *= factor;
    m.gyro_bias_drift_std_radps_per_s *= factor;
    m.accel_bias_drift_std_mps2_per_s *= factor;
    m.heel_strike_shock_mps2 *= factor;
    m.mount_flex_rad *= factor;
    m.mount_yaw_rad = (m.mount_yaw_rad * factor).clamp(-0.8, 0.8);
    m.mount_tilt_std_rad = (m.mount_tilt_std_rad * factor).min(0.8);
    s
}

/// One row of the error-level tables: an IMU model with its calibration residuals scaled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorLevel {
    /// The model the scene's IMU is replaced by.
    pub model: ImuModelKind,
    /// The factor on its calibration residuals, biases and g-sensitivity (`scale_imu_errors`).
    pub factor: f64,
    /// The factor `particles_for_error_factor` gets for the "IUP, noise ×f" column.
    pub particle_factor: f64,
}

impl ErrorLevel {
    /// The `ideal` model with its errors times `factor`.
    pub fn ideal(factor: f64) -> Self {
        Self {
            model: ImuModelKind::Ideal,
            factor,
            particle_factor: factor,
        }
    }

    /// The seed board as fitted; its particle noise is the ×10 level's (its errors are the paper's).
    pub fn seed_board() -> Self {
        Self {
            model: ImuModelKind::SeedBoard,
            factor: 1.0,
            particle_factor: 10.0,
        }
    }

    /// The row's label.
    pub fn label(&self) -> String {
        match self.model {
            ImuModelKind::Ideal => format!("ideal ×{}", self.factor),
            ImuModelKind::SeedBoard => format!("seed-board ×{}", self.factor),
        }
    }

    /// `scene` at this level.
    pub fn scene(&self, scene: &Scene) -> Scene {
        scale_imu_errors(&scene.with_imu_model(self.model), self.factor)
    }
}

/// The levels the eval's tables show: the ideal model ×1, ×5 and ×10, and the seed board.
pub fn eval_error_levels() -> [ErrorLevel; 4] {
    [
        ErrorLevel::ideal(1.0),
        ErrorLevel::ideal(5.0),
        ErrorLevel::ideal(10.0),
        ErrorLevel::seed_board(),
    ]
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
    levels: &[ErrorLevel],
    settings: &TrackerSettings,
) -> Result<String> {
    let mut s = String::from(
        "**The three systems as the sensor errors grow (mean over the seeds).** The ideal IMU with its calibration \
         residuals, biases and g-sensitivity multiplied by a factor, and the seed board (docs/SCENES.md), whose \
         Type 1 and Type 2 errors are the paper's. IUP runs with the default particle noise (tuned to the ideal ×1 \
         IMU), and as \"IUP, noise ×f\" with noise for the error level (`particles_for_error_factor`: 0.4°·f \
         heading and 5 % length a step, 3,000 particles; the seed board takes f = 10).\n\n\
         | IMU, error factor | Type 1 cum. error IMU (m) | IMU/US | IUP | IUP, noise ×f | IMU/US / IMU | IUP / IMU | IUP, noise ×f / IMU | Type 2 misclosure IMU (m) | IMU/US | IUP | IUP, noise ×f | Type 2 max landmark error IMU (m) | IMU/US | IUP | IUP, noise ×f | IUP estimates through a wall |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for level in levels {
        let n = seeds.len().max(1) as f64;
        // Per system (IMU, IMU/US, IUP, IUP with scaled noise): Type 1 cumulative error, Type 2 misclosure,
        // Type 2 landmark error.
        let mut v = [[0.0; 3]; 4];
        let mut through = 0;
        let scaled = particles_for_error_factor(level.particle_factor);
        let (s1, s2) = (level.scene(type1), level.scene(type2));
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
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} % | {:.0} % | {:.0} % | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {through} |",
            level.label(),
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

//! The paper's experiments (§3) on simulated walks: per trial, the per-step errors after first-step alignment
//! (Fig. 4b, c), their areas (Table 1), the loop misclosure (Table 2) and the landmark errors (Table 3). Only
//! systems that exist are evaluated; the IMU/US and IUP columns join as those stages land.
mod ablation;
mod ceiling;
mod report;
mod tables;
mod trials;

pub use ablation::*;
pub use ceiling::*;
pub use report::*;
pub use tables::*;
pub use trials::*;

use crate::estimator::TrackerSettings;
use crate::eval::simulator::imu::ImuModelKind;
use crate::eval::simulator::Scene;
use crate::Result;

/// The generated part of `docs/RESULTS.md`: Tables 1-3 and the ablation for these seeds, with the scenes' IMU
/// replaced by `imu_model`'s (`None`: as the scenes say), and the error-level tables from the ideal model up.
pub fn results_markdown(
    type1: &Scene,
    type2: &Scene,
    seeds: &[u64],
    imu_model: Option<ImuModelKind>,
    settings: &TrackerSettings,
) -> Result<String> {
    let (t1, t2) = match imu_model {
        Some(kind) => (type1.with_imu_model(kind), type2.with_imu_model(kind)),
        None => (type1.clone(), type2.clone()),
    };
    let (type1, type2) = (&t1, &t2);
    let eval = evaluate_all(type1, type2, seeds, settings)?;
    let ablation = sensor_ablation(type1, type2, seeds, settings)?;
    let levels = eval_error_levels();
    let scaling = markdown_error_scaling(type1, type2, seeds, &levels, settings)?;
    let methods = markdown_us_methods(type1, type2, seeds, settings)?;
    let ceiling = markdown_step_ceiling(type1, type2, seeds, &levels, settings)?;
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

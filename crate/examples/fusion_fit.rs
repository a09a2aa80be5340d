//! IMU against IMU/US on the simulated Type 1 and Type 2 walks, for tuning the step fusion (issue 28 item 3):
//!
//!     cargo run --release -p footpath --example fusion_fit -- '<ultrasound settings JSON>' <ideal|seed-board> <factor> [seeds]
//!
//! Prints the means over the seeds of each system's Type 1 cumulative error and Type 2 misclosure, and the ratio.
use footpath::estimator::TrackerSettings;
use footpath::eval::experiments::{
    evaluate, scale_imu_errors, tracked_trial, trial_ultrasound_settings,
};
use footpath::eval::simulator::imu::ImuModelKind;
use footpath::eval::simulator::Scene;
use footpath::systems::imu_us::{apply_ultrasound, UltrasoundSettings};

fn scene(name: &str) -> Scene {
    let p = format!("{}/../www/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::from_json(&p, &std::fs::read_to_string(&p).unwrap()).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let patch: serde_json::Value = serde_json::from_str(&args[0]).expect("settings JSON");
    let kind = if args[1] == "seed-board" {
        ImuModelKind::SeedBoard
    } else {
        ImuModelKind::Ideal
    };
    let factor: f64 = args[2].parse().unwrap();
    let seeds: Vec<u64> = args
        .get(3)
        .map_or("1,2,3", |s| s.as_str())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let settings = TrackerSettings::default();
    let run = |name: &str, type1: bool| -> (f64, f64, usize, usize) {
        let sc = scale_imu_errors(&scene(name).with_imu_model(kind), factor);
        let mut us_settings = serde_json::to_value(trial_ultrasound_settings(&sc)).unwrap();
        if let (Some(o), Some(p)) = (us_settings.as_object_mut(), patch.as_object()) {
            for (k, v) in p {
                o.insert(k.clone(), v.clone());
            }
        }
        let us_settings: UltrasoundSettings = serde_json::from_value(us_settings).unwrap();
        let figure = |r: &footpath::eval::experiments::TrialReport| {
            if type1 {
                r.errors.cumulative_m
            } else {
                r.misclosure.horizontal_m
            }
        };
        let (mut a, mut b, mut used, mut all) = (0.0, 0.0, 0, 0);
        for &seed in &seeds {
            let t = tracked_trial(&sc, seed, &settings).unwrap();
            let (c, steps) =
                apply_ultrasound(&t.trajectory, &t.sim.recording.ultrasound, &us_settings).unwrap();
            let r = evaluate(&sc, seed, "IMU/US", &t.sim, &c).unwrap();
            a += figure(&t.imu);
            b += figure(&r);
            used += steps.iter().filter(|s| s.used).count();
            all += steps.len();
        }
        let n = seeds.len() as f64;
        (a / n, b / n, used, all)
    };
    let (a1, b1, u1, n1) = run("type1-gait-lab", true);
    let (a2, b2, u2, n2) = run("type2-rooms", false);
    println!(
        "Type 1: IMU {a1:.3} IMU/US {b1:.3} ({:.0} %, used {u1}/{n1})  Type 2: IMU {a2:.3} IMU/US {b2:.3} ({:.0} %, used {u2}/{n2})",
        100.0 * b1 / a1,
        100.0 * b2 / a2
    );
}

//! The simulated IMU against the paper's Tables 1 and 2, for fitting `sensors.imu` (issue 28):
//!
//!     cargo run --release -p footpath --example imu_fit -- '{"model": "seed-board", ...}' [seeds, e.g. 11,12,13]
//!
//! Prints, per seed, the IMU system's Type 1 cumulative absolute error and Type 2 loop misclosure and largest
//! landmark error, then their means beside the paper's.
use footpath::estimator::TrackerSettings;
use footpath::eval::experiments::run_imu_trial;
use footpath::eval::simulator::Scene;

fn scene(name: &str, imu: &serde_json::Value) -> Scene {
    let p = format!("{}/../www/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
    v["sensors"]["imu"] = imu.clone();
    if name.starts_with("type1") {
        v["alignment"] = "sensor-frame".into();
    }
    Scene::from_json(&p, &v.to_string()).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let imu: serde_json::Value =
        serde_json::from_str(args.first().map_or("{}", |s| s.as_str())).expect("sensors.imu JSON");
    let seeds: Vec<u64> = args
        .get(1)
        .map_or("1,2,3", |s| s.as_str())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let (t1, t2) = (scene("type1-gait-lab", &imu), scene("type2-rooms", &imu));
    let settings = TrackerSettings::default();
    let rows: Vec<(u64, f64, f64, f64)> = std::thread::scope(|s| {
        let handles: Vec<_> = seeds
            .iter()
            .map(|&seed| {
                let (t1, t2, settings) = (&t1, &t2, &settings);
                s.spawn(move || {
                    let a = run_imu_trial(t1, seed, settings).unwrap();
                    let b = run_imu_trial(t2, seed, settings).unwrap();
                    (
                        seed,
                        a.errors.cumulative_m,
                        b.misclosure.horizontal_m,
                        b.max_landmark_error_m.unwrap_or(f64::NAN),
                    )
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for r in &rows {
        println!(
            "seed {:>3}: type1 cum {:6.2} m  type2 misclosure {:.3} m  landmark {:.3} m",
            r.0, r.1, r.2, r.3
        );
    }
    let mean =
        |f: fn(&(u64, f64, f64, f64)) -> f64| rows.iter().map(f).sum::<f64>() / rows.len() as f64;
    println!(
        "mean: type1 cum {:.2} m (paper 16.43, ratio {:.2})  type2 misclosure {:.3} m (paper 0.349, ratio {:.2})  landmark {:.3} m (paper 1.15)",
        mean(|r| r.1),
        mean(|r| r.1) / 16.43,
        mean(|r| r.2),
        mean(|r| r.2) / 0.349,
        mean(|r| r.3)
    );
}

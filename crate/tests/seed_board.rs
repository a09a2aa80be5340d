//! The seed-board IMU model (issue 28): how a scene names it, what it adds, and its fit to the paper's Tables 1
//! and 2 graded on seeds it was not fitted on.
#![cfg(not(target_arch = "wasm32"))]
use footpath::estimator::TrackerSettings;
use footpath::eval::experiments::run_imu_trial;
use footpath::eval::simulator::board;
use footpath::eval::simulator::imu::{ImuModel, ImuModelKind};
use footpath::eval::simulator::{simulate, Scene};
use rand::SeedableRng;

fn scene_with(name: &str, imu: &str) -> footpath::Result<Scene> {
    let p = format!("{}/../www/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    v["sensors"] =
        serde_json::json!({ "imu": serde_json::from_str::<serde_json::Value>(imu).unwrap() });
    Scene::from_json(&p, &v.to_string())
}

/// `f` of each seed, on two threads (half the seeds each); the results in the seeds' order.
fn per_seed<R: Send>(seeds: &[u64], f: impl Fn(u64) -> R + Sync) -> Vec<R> {
    let f = &f;
    std::thread::scope(|s| {
        let handles: Vec<_> = seeds
            .chunks(seeds.len().div_ceil(2).max(1))
            .map(|chunk| s.spawn(move || chunk.iter().map(|&seed| f(seed)).collect::<Vec<R>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    })
}

#[test]
fn a_scene_names_the_model_and_its_own_fields_win() {
    let s = scene_with(
        "type1-gait-lab",
        r#"{"model": "seed-board", "mount_yaw_rad": 0.1}"#,
    )
    .unwrap();
    let want = ImuModel {
        mount_yaw_rad: 0.1,
        ..ImuModel::seed_board()
    };
    assert_eq!(s.sensors.imu, want);
    let ideal = scene_with("type1-gait-lab", r#"{"model": "ideal"}"#).unwrap();
    assert_eq!(ideal.sensors.imu, ImuModel::default());
    assert!(!ImuModel::default().has_board_errors());
    assert_eq!(
        scene_with("type1-gait-lab", "{}").unwrap().sensors.imu,
        ImuModel::default()
    );
}

#[test]
fn a_wrong_model_or_field_is_named() {
    let e = scene_with("type1-gait-lab", r#"{"model": "seedboard"}"#)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sensors.imu.model") && e.contains("seed-board"),
        "{e}"
    );
    let e = scene_with(
        "type1-gait-lab",
        r#"{"model": "seed-board", "mount_yaw": 1}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("mount_yaw"), "{e}");
    let e = scene_with("type1-gait-lab", r#"{"mount_yaw_rad": 2}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sensors.imu.mount_yaw_rad"), "{e}");
    // A magnitude no board shows is refused before it can overflow a sum into a NaN.
    let e = scene_with("type1-gait-lab", r#"{"heel_strike_shock_mps2": 1e300}"#)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sensors.imu.heel_strike_shock_mps2") && e.contains("2000"),
        "{e}"
    );
}

#[test]
fn stamps_stay_increasing_and_within_their_interval() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let t = board::stamps(10_000, 0.005, 0.004, &mut rng);
    assert!(t.windows(2).all(|w| w[1] > w[0]));
    assert!(t
        .iter()
        .enumerate()
        .all(|(k, v)| (v - k as f64 * 0.005) >= -1e-12 && (v - k as f64 * 0.005) <= 0.002 + 1e-12));
}

#[test]
fn the_heel_strike_rings_and_dies_out() {
    let model = ImuModel::seed_board();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let dt = 0.005;
    let b = board::BoardSignals::draw(&model, &[f64::NEG_INFINITY, 1.0], 400, dt, &mut rng);
    // Nothing before the strike at 1 s or 0.1 s after it; something in between.
    let peak = |r: std::ops::Range<usize>| {
        r.map(|k| b.shock_mps2[k].norm() + b.flex_rad[k].norm())
            .fold(0.0, f64::max)
    };
    assert_eq!(peak(0..200), 0.0);
    assert!(peak(200..220) > 0.0);
    assert!(peak(220..400) < 1e-3 * peak(200..220));
}

#[test]
fn the_board_changes_the_recording_and_the_ideal_model_does_not() {
    let ideal = simulate(&scene_with("type1-gait-lab", "{}").unwrap(), 1).unwrap();
    let board = simulate(
        &scene_with("type1-gait-lab", r#"{"model": "seed-board"}"#).unwrap(),
        1,
    )
    .unwrap();
    // Same walk, same truth, different sensors and stamps.
    assert_eq!(ideal.truth.left_steps.len(), board.truth.left_steps.len());
    assert_ne!(ideal.recording.imus, board.recording.imus);
    assert_ne!(ideal.recording.time_s, board.recording.time_s);
    // The stamps keep the nominal grid within the jitter's cap.
    assert!(board
        .recording
        .time_s
        .iter()
        .enumerate()
        .all(|(k, t)| (t - k as f64 * 0.005).abs() <= 0.002 + 1e-12));
}

/// The fit of docs/RESULTS.md ("The seed-board fit"), graded on seeds 1-12 (the fit used 101-112): the mean Type
/// 1 cumulative absolute error and Type 2 loop misclosure of the IMU system each within a factor of 1.5 of the
/// paper's means (16.43 m, 0.349 m).
#[test]
fn the_seed_board_gives_the_papers_errors_on_seeds_it_was_not_fitted_on() {
    let t1 = scene_with("type1-gait-lab", "{}")
        .unwrap()
        .with_imu_model(ImuModelKind::SeedBoard);
    let t2 = scene_with("type2-rooms", "{}")
        .unwrap()
        .with_imu_model(ImuModelKind::SeedBoard);
    let settings = TrackerSettings::default();
    let seeds: Vec<u64> = (1..=12).collect();
    let figures = per_seed(&seeds, |seed| {
        let a = run_imu_trial(&t1, seed, &settings).unwrap();
        let b = run_imu_trial(&t2, seed, &settings).unwrap();
        (a.errors.cumulative_m, b.misclosure.horizontal_m)
    });
    let n = figures.len() as f64;
    let type1 = figures.iter().map(|f| f.0).sum::<f64>() / n;
    let type2 = figures.iter().map(|f| f.1).sum::<f64>() / n;
    println!("seed board, seeds 1-12: Type 1 cumulative {type1:.2} m (paper 16.43), Type 2 misclosure {type2:.3} m (paper 0.349)");
    let within = |x: f64, paper: f64| (x / paper) <= 1.5 && (paper / x) <= 1.5;
    assert!(within(type1, 16.43), "Type 1 cumulative {type1:.2} m");
    assert!(within(type2, 0.349), "Type 2 misclosure {type2:.3} m");
}

/// Issue 28's targets that the seed board meets, graded on seeds 1-12 like the fit above (nothing was fitted on
/// them; three seeds swing the landmark share by more than the target's margin, docs/RESULTS.md), means over the
/// seeds: IUP at most half of IMU's Type 1 cumulative error; on Type 2 IUP's misclosure no worse than IMU's and
/// its largest landmark error at most 70 % of IMU's. IMU/US against IMU at every level of the eval's error-level
/// table is held within 1.5 % of IMU: its ≤ 100 % target is missed by up to 0.9 % on Type 2 at the ideal levels,
/// where even error-free steps in the ultrasound's place give 109 % (the eval's ceiling table: one or two ranged
/// steps of 41 move the misclosure by chance), and its ≤ 90 % target is not met (docs/RESULTS.md).
#[test]
fn the_seed_board_targets_that_are_met_stay_met() {
    use footpath::eval::experiments::{
        eval_error_levels, evaluate_all, imu_us_trial, tracked_trial, Evaluation, TrialReport,
    };
    let seeds: Vec<u64> = (1..=12).collect();
    let settings = TrackerSettings::default();
    let (t1, t2) = (
        scene_with("type1-gait-lab", "{}").unwrap(),
        scene_with("type2-rooms", "{}").unwrap(),
    );
    let board = |s: &Scene| s.with_imu_model(ImuModelKind::SeedBoard);
    let (b1, b2) = (board(&t1), board(&t2));
    let parts: Vec<Evaluation> = per_seed(&seeds, |seed| {
        evaluate_all(&b1, &b2, &[seed], &settings).unwrap()
    });
    let column = |f: fn(&Evaluation) -> &Vec<TrialReport>| -> Vec<TrialReport> {
        parts.iter().flat_map(|e| f(e).iter().cloned()).collect()
    };
    let (type1, type1_iup) = (column(|e| &e.type1), column(|e| &e.type1_iup));
    let (type2, type2_iup) = (column(|e| &e.type2), column(|e| &e.type2_iup));
    assert_eq!(type1_iup.len(), seeds.len());
    let mean = |v: &[TrialReport], f: fn(&TrialReport) -> f64| {
        v.iter().map(f).sum::<f64>() / v.len() as f64
    };
    let cumulative = |r: &TrialReport| r.errors.cumulative_m;
    let closure = |r: &TrialReport| r.misclosure.horizontal_m;
    let landmark = |r: &TrialReport| r.max_landmark_error_m.unwrap();
    let iup_share = mean(&type1_iup, cumulative) / mean(&type1, cumulative);
    println!(
        "seed board, seeds 1-12: IUP / IMU on Type 1 {:.0} %",
        100.0 * iup_share
    );
    assert!(iup_share <= 0.5, "IUP / IMU {iup_share}");
    let (closure_iup, closure_imu) = (mean(&type2_iup, closure), mean(&type2, closure));
    let (landmark_iup, landmark_imu) = (mean(&type2_iup, landmark), mean(&type2, landmark));
    println!("seed board, seeds 1-12, Type 2: misclosure IUP {closure_iup:.3} m, IMU {closure_imu:.3} m; largest landmark error IUP {landmark_iup:.3} m, IMU {landmark_imu:.3} m ({:.0} %)", 100.0 * landmark_iup / landmark_imu);
    assert!(closure_iup <= closure_imu);
    assert!(landmark_iup <= 0.7 * landmark_imu);
    for level in eval_error_levels() {
        for (scene, type1) in [(&t1, true), (&t2, false)] {
            let scene = level.scene(scene);
            let figure = if type1 { cumulative } else { closure };
            let pairs = per_seed(&seeds, |seed| {
                let t = tracked_trial(&scene, seed, &settings).unwrap();
                let (_, _, r) = imu_us_trial(&scene, seed, &t.sim, &t.trajectory)
                    .unwrap()
                    .unwrap();
                (figure(&t.imu), figure(&r))
            });
            let (imu, us) = pairs.iter().fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
            println!(
                "{}: IMU/US / IMU {:.2} % ({})",
                level.label(),
                100.0 * us / imu,
                scene.name
            );
            assert!(
                us <= imu * 1.015,
                "{}: IMU/US {us} against IMU {imu} ({})",
                level.label(),
                scene.name
            );
        }
    }
}

//! Replay the bundled real walk and compare with the committed reference output; check streaming == batch.
//! Regenerate the reference with `FOOTPATH_BLESS=1 cargo test --release --test replay` after an intended change.
#![cfg(not(target_arch = "wasm32"))]
use footpath::calibration::calibrate_and_average;
use footpath::estimator::{track, Tracker, TrackerSettings};
use footpath::recording::import_csv;

const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../www/demo/short_walk.csv");
const REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/reference/short_walk_steps.csv"
);

fn demo() -> footpath::calibration::ImuSamples {
    let (rec, _) = import_csv("demo", &std::fs::read(DEMO).unwrap(), None).unwrap();
    calibrate_and_average(&rec, None).unwrap()
}

/// Push sample `k` of `s` into the streaming tracker.
fn push(tracker: &mut Tracker, s: &footpath::calibration::ImuSamples, k: usize) {
    let (a, g) = (s.accel_in_body_mps2[k], s.gyro_in_body_radps[k]);
    tracker.push(s.time_s[k], a, g, None).unwrap();
}

#[test]
fn demo_walk_matches_committed_reference() {
    let t = track(&demo(), None, &TrackerSettings::default()).unwrap();
    let csv = footpath::export::steps_csv(&t);
    if std::env::var_os("FOOTPATH_BLESS").is_some() {
        std::fs::create_dir_all(std::path::Path::new(REFERENCE).parent().unwrap()).unwrap();
        std::fs::write(REFERENCE, &csv).unwrap();
    }
    let reference =
        std::fs::read_to_string(REFERENCE).expect("reference missing: run with FOOTPATH_BLESS=1");
    let parse = |s: &str| -> Vec<Vec<f64>> {
        s.lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect()
    };
    let (got, want) = (parse(&csv), parse(&reference));
    assert_eq!(got.len(), want.len(), "step count changed");
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g[1], w[1], "stance index changed at step {}", w[0]);
        // Positions and angles within 1 mm / 1 mrad: native and wasm differ only in the last bits.
        for c in 3..9 {
            assert!(
                (g[c] - w[c]).abs() < 1e-3,
                "step {} column {c}: {} vs reference {}",
                w[0],
                g[c],
                w[c]
            );
        }
    }
}

#[test]
fn streaming_in_odd_chunks_equals_batch() {
    let s = demo();
    let settings = TrackerSettings::default();
    let batch = track(&s, None, &settings).unwrap();
    let dt = footpath::recording::median_dt_s(&s.time_s);
    let mut tracker = Tracker::new(&settings, 1.0 / dt).unwrap();
    let (mut positions, mut steps) = (Vec::new(), Vec::new());
    let mut i = 0;
    let mut chunk = 1;
    while i < s.time_s.len() {
        let end = (i + chunk).min(s.time_s.len());
        for k in i..end {
            push(&mut tracker, &s, k);
        }
        positions.extend(tracker.drain_samples().into_iter().map(|x| x.pos_in_nav_m));
        steps.extend(tracker.drain_steps());
        i = end;
        chunk = chunk * 7 % 97 + 1;
    }
    tracker.finish();
    positions.extend(tracker.drain_samples().into_iter().map(|x| x.pos_in_nav_m));
    steps.extend(tracker.drain_steps());
    assert_eq!(positions, batch.pos_in_nav_m);
    assert_eq!(steps, batch.steps);
}

/// Live displays show a tentative step as soon as a stance ends, before the detector's flicker hold
/// (`stance.min_swing_s`) confirms it. Each final step must first appear as a tentative step equal to it, a hold
/// earlier; the demo walk has flicker, so some tentative steps must also be withdrawn.
#[test]
fn tentative_steps_come_a_hold_early_and_equal_the_final_steps() {
    let s = demo();
    let settings = TrackerSettings::default();
    let rate_hz = 1.0 / footpath::recording::median_dt_s(&s.time_s);
    let hold = (settings.stance.min_swing_s * rate_hz).round() as usize;
    let mut tracker = Tracker::new(&settings, rate_hz).unwrap();
    // (push count when first seen, step) for each distinct tentative step; (push count, step) for final ones.
    let (mut tentative, mut finals) = (Vec::new(), Vec::new());
    for k in 0..s.time_s.len() {
        push(&mut tracker, &s, k);
        finals.extend(tracker.drain_steps().into_iter().map(|st| (k, st)));
        if let Some(t) = tracker.tentative_step() {
            if tentative.last().is_none_or(|(_, last)| *last != t) {
                tentative.push((k, t));
            }
        }
    }
    tracker.finish();
    let batch = track(&s, None, &settings).unwrap();
    // The walk ends standing: the last stance closes at the end of the data, with no swing and no tentative step.
    assert_eq!(
        finals.len() + tracker.drain_steps().len(),
        batch.steps.len()
    );
    let mut withdrawn = tentative.len();
    let mut lag_samples = Vec::new();
    for (k_final, step) in &finals {
        let (k_seen, _) = tentative
            .iter()
            .find(|(_, t)| t == step)
            .unwrap_or_else(|| panic!("step {} was never shown tentatively", step.number));
        withdrawn -= 1;
        lag_samples.push(k_seen - step.stance_last);
        // The final step waits out the hold after its stance's last sample; the tentative one does not.
        assert!(
            k_final - step.stance_last >= hold && k_seen < k_final,
            "step {}: stance ends at sample {}, tentative at {k_seen}, final at {k_final}, hold {hold}",
            step.number,
            step.stance_last
        );
    }
    lag_samples.sort_unstable();
    // The live display's bound (docs/RESULTS.md, the live stream: p99 under 50 ms): the tentative step within
    // 0.05 s of data after its stance's last sample. Only the detector's own decision delay is in it: the gyro's
    // saturation repair holds a sample back only near a swing's peak.
    let bound = (0.05 * rate_hz).round() as usize;
    assert!(
        lag_samples.iter().all(|&l| l <= bound),
        "a stance's last sample to its tentative step: {lag_samples:?} samples, bound {bound}"
    );
    eprintln!(
        "{} final steps, {} tentative, {withdrawn} withdrawn; hold {hold} samples; a stance's last sample to its \
         tentative step: {lag_samples:?} samples (bound {bound})",
        finals.len(),
        tentative.len()
    );
    assert!(
        withdrawn > 0,
        "the demo's flicker should withdraw some tentative steps"
    );
    // A withdrawn tentative step was a stance that went on: a final step with the same start exists.
    for (_, t) in &tentative {
        assert!(batch.steps.iter().any(|b| b.stance_first == t.stance_first));
    }
}

#[test]
fn bad_samples_and_settings_are_errors_not_panics() {
    let mut s = demo();
    s.accel_in_body_mps2[100][1] = f64::NAN;
    let e = track(&s, None, &TrackerSettings::default())
        .unwrap_err()
        .to_string();
    let t = s.time_s[100];
    assert_eq!(
        e,
        format!(
            "sample 100 (t = {t} s), `accel_in_body_mps2`: not a finite number (NaN or infinite)"
        )
    );
    let mut settings = TrackerSettings::default();
    settings.ekf.zupt_velocity_var_m2ps2 = -1.0;
    let e = track(&demo(), None, &settings).unwrap_err().to_string();
    assert!(
        e.starts_with("setting `ekf.zupt_velocity_var_m2ps2`: must be a positive number"),
        "{e}"
    );
    let e: Result<TrackerSettings, _> = serde_json::from_str(r#"{"ekf":{"zupt_var":1}}"#);
    assert!(e
        .unwrap_err()
        .to_string()
        .contains("unknown field `zupt_var`"));
}

const SIM_REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/reference/type1_seed1_step_errors.csv"
);

/// The simulated Type 1 trial, seed 1, through the IMU system: per-step errors against the committed reference
/// (the wasm tests compare with the same file).
fn type1_scene() -> footpath::eval::simulator::Scene {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../www/scenes/type1-gait-lab.json"
    );
    footpath::eval::simulator::Scene::from_json(p, &std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Compare a step-errors CSV with a committed reference, columns 1-5 within `tolerance_m`
/// (`FOOTPATH_BLESS=1` rewrites the reference).
fn matches_reference(csv: &str, reference: &str, tolerance_m: f64) {
    if std::env::var_os("FOOTPATH_BLESS").is_some() {
        std::fs::write(reference, csv).unwrap();
    }
    let want =
        std::fs::read_to_string(reference).expect("reference missing: run with FOOTPATH_BLESS=1");
    let rows = |s: &str| -> Vec<Vec<f64>> {
        s.lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect()
    };
    let (got, want) = (rows(csv), rows(&want));
    assert_eq!(got.len(), want.len(), "matched step count changed");
    for (g, w) in got.iter().zip(&want) {
        for c in 1..6 {
            assert!(
                (g[c] - w[c]).abs() < tolerance_m,
                "step {} column {c}: {} vs {}",
                w[0],
                g[c],
                w[c]
            );
        }
    }
}

#[test]
fn simulated_type1_trial_matches_committed_reference() {
    let r =
        footpath::eval::experiments::run_imu_trial(&type1_scene(), 1, &TrackerSettings::default())
            .unwrap();
    matches_reference(
        &footpath::eval::experiments::step_errors_csv(&r),
        SIM_REFERENCE,
        1e-4,
    );
}

const IUP_REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/reference/type1_seed1_iup_steps.csv"
);

/// The IUP system on the simulated Type 1 trial, seed 1: the particle filter is deterministic for a seed, and
/// its per-step estimates match the committed reference (the wasm tests compare with the same file).
#[test]
fn simulated_type1_iup_matches_committed_reference() {
    let scene = type1_scene();
    let r = footpath::eval::experiments::run_trial(&scene, 1, &TrackerSettings::default()).unwrap();
    let iup = r.iup.expect("the scene has walls");
    assert_eq!(iup.map_violations, Some([0, 0]));
    let again =
        footpath::eval::experiments::run_trial(&scene, 1, &TrackerSettings::default()).unwrap();
    assert_eq!(again.iup.unwrap(), iup, "same seed, same run");
    matches_reference(
        &footpath::eval::experiments::step_errors_csv(&iup),
        IUP_REFERENCE,
        1e-6,
    );
}

/// docs/RESULTS.md carries the output of `footpath eval`; this keeps it current.
#[test]
fn results_doc_matches_footpath_eval() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../www/scenes/");
    let load = |n: &str| {
        let p = format!("{dir}{n}");
        footpath::eval::simulator::Scene::from_json(&p, &std::fs::read_to_string(&p).unwrap())
            .unwrap()
    };
    let tables = footpath::eval::experiments::results_markdown(
        &load("type1-gait-lab.json"),
        &load("type2-rooms.json"),
        &[1, 2, 3],
        Some(footpath::eval::simulator::imu::ImuModelKind::SeedBoard),
        &TrackerSettings::default(),
    )
    .unwrap();
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/RESULTS.md"))
        .unwrap();
    assert!(
        doc.contains(&tables),
        "docs/RESULTS.md is out of date: run `cargo run --release --bin footpath -- eval --update docs/RESULTS.md`"
    );
}

/// The update log (`footpath track --diagnostics`) records every update without changing the result: the same
/// trajectory, as many ZUPT and HDR records as the counters say, and their mean NIS the one the diagnostics give.
#[test]
fn the_update_log_records_every_update_and_changes_nothing() {
    let s = demo();
    let plain = track(&s, None, &TrackerSettings::default()).unwrap();
    let options = footpath::estimator::BatchOptions {
        log_updates: true,
        ..Default::default()
    };
    let logged = footpath::estimator::track_aided(
        &s,
        None,
        options,
        &TrackerSettings::default(),
        &mut |_, _| {},
    )
    .unwrap();
    assert!(plain.updates.is_empty());
    assert_eq!(plain.pos_in_nav_m, logged.pos_in_nav_m);
    assert_eq!(plain.steps, logged.steps);
    let d = &logged.diagnostics;
    let of = |k: &str| {
        logged
            .updates
            .iter()
            .filter(|u| u.kind == k)
            .collect::<Vec<_>>()
    };
    let zupts = of("zupt");
    assert_eq!(zupts.len(), d.zupt_updates);
    assert_eq!(of("hdr").len(), d.hdr_updates);
    assert!(!of("level").is_empty(), "the level hold is on by default");
    let mean = zupts.iter().map(|u| u.nis).sum::<f64>() / zupts.len() as f64;
    assert!((mean - d.zupt_mean_nis).abs() < 1e-9 * mean.max(1.0));
    assert!(zupts
        .iter()
        .all(|u| u.dim == 3 && u.nis.is_finite() && u.nis >= 0.0));
    // In time order, each at a sample of the walk.
    assert!(logged
        .updates
        .windows(2)
        .all(|w| w[0].time_s <= w[1].time_s));
    assert!(logged
        .updates
        .iter()
        .all(|u| u.sample < logged.time_s.len() && logged.time_s[u.sample] == u.time_s));
    let csv = footpath::export::updates_csv(&logged);
    assert_eq!(csv.lines().count(), logged.updates.len() + 1);
    assert!(csv.starts_with("kind,sample,time (s),dim,"));
}

//! The equipment-free calibration (§2.1) on the real imucal session and on simulated sessions with known truth.
#![cfg(not(target_arch = "wasm32"))]
use footpath::calibration::{
    calibrate_and_average, calibrate_session, CalibrationFile, CalibrationSettings,
};
use footpath::eval::simulator::calibration_session::{
    simulate_calibration_session, CalibrationSessionSettings,
};
use footpath::eval::simulator::scene::SensorSettings;
use footpath::recording::{import_csv, ColumnMap};
use nalgebra::Matrix3;
use std::path::PathBuf;

fn shared_data() -> Option<PathBuf> {
    let p = std::env::var_os("FOOTPATH_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/data"))
        });
    if p.join("imucal-ferraris").is_dir() {
        Some(p)
    } else {
        eprintln!(
            "SKIPPED: {} has no imucal-ferraris (set FOOTPATH_SHARED_DATA)",
            p.display()
        );
        None
    }
}

fn matrix(rows: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| rows[r][c])
}

#[test]
fn the_imucal_session_segments_and_calibrates() {
    let Some(dir) = shared_data() else { return };
    let d = dir.join("imucal-ferraris");
    let map: ColumnMap = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../docs/column-maps/imucal-ferraris.json"
        ))
        .unwrap(),
    )
    .unwrap();
    let csv = std::fs::read(d.join("example_ferraris_session.csv")).unwrap();
    let (rec, _) = import_csv("example_ferraris_session.csv", &csv, Some(&map)).unwrap();
    let cal = calibrate_session(&rec, &CalibrationSettings::default()).unwrap();
    let seg = &cal.segmentation;
    let rate = 102.4;
    let list: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("example_ferraris_session_list.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        seg.distinct_orientations, 6,
        "six distinct static orientations"
    );
    for (name, v) in list.as_object().unwrap() {
        let (a, b) = (
            v["start"].as_u64().unwrap() as usize,
            v["end"].as_u64().unwrap() as usize,
        );
        // The listed sections are hand-picked parts of each pose or turn: the detected segment must contain the
        // listed one (within 0.2 s) and extend past it by under 2 s at either end.
        let found = if name.ends_with("_rot") {
            seg.motions
                .iter()
                .map(|m| (m.first, m.last))
                .find(|&(f, l)| f <= a + 20 && l + 20 >= b)
        } else {
            seg.poses
                .iter()
                .map(|p| (p.first, p.last))
                .find(|&(f, l)| f <= a + 20 && l + 20 >= b)
        };
        let (first, last) =
            found.unwrap_or_else(|| panic!("{name} ({a}-{b}) is not inside any detected segment"));
        let (da, db) = (
            (first as f64 - a as f64) / rate,
            (last as f64 - b as f64) / rate,
        );
        eprintln!("{name}: listed {a}-{b}, found {first}-{last} ({da:+.2} s, {db:+.2} s)");
        assert!(
            da > -2.0 && db < 2.0,
            "{name} boundaries off by {da:.2} s and {db:.2} s"
        );
    }
    let r = &cal.reports[0];
    let worst_before = r
        .poses
        .iter()
        .map(|p| p.error_before_percent.abs())
        .fold(0.0, f64::max);
    let worst_after = r
        .poses
        .iter()
        .map(|p| p.error_after_percent.abs())
        .fold(0.0, f64::max);
    eprintln!("|a| error: up to {worst_before:.2} % before, {worst_after:.4} % after");
    assert!(worst_before > 5.0);
    assert!(
        worst_after < 0.1,
        "after calibration |a_c| is up to {worst_after} % off g"
    );
    for (k, q) in r.rotations.iter().enumerate() {
        eprintln!(
            "rotation {}: {:.3}° before, {:.3}° after",
            k + 1,
            q.error_before_deg,
            q.error_after_deg
        );
        assert!(q.error_after_deg < q.error_before_deg, "rotation {}", k + 1);
    }
}

/// E_true = Q U_true (QR): the solver can only find U up to that rotation. The calibrated frame is Qᵀ · truth,
/// so the gyro's E comes out as Qᵀ E_ω,true.
fn upper_factor(e: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let qr = e.qr();
    let (mut q, mut u) = (qr.q(), qr.r());
    for k in 0..3 {
        if u[(k, k)] < 0.0 {
            for c in 0..3 {
                u[(k, c)] = -u[(k, c)];
                q[(c, k)] = -q[(c, k)];
            }
        }
    }
    (q, u)
}

#[test]
fn simulated_sessions_recover_the_true_calibration() {
    let sensors = SensorSettings::default();
    let mut session = CalibrationSessionSettings::default();
    if let Ok(p) = std::env::var("POSES") {
        session.poses = p.parse().unwrap();
    }
    let (mut worst_scale, mut worst_mis, mut worst_bias, mut worst_gyro) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for seed in 1..=10 {
        let s = simulate_calibration_session(&session, &sensors, seed).unwrap();
        let cal = calibrate_session(&s.recording, &CalibrationSettings::default()).unwrap();
        for (est, truth) in cal.file.imus.iter().zip(&s.truth.imus) {
            let (q, u_true) = upper_factor(&matrix(&truth.accel_correction));
            let u = matrix(&est.accel_correction);
            for k in 0..3 {
                worst_scale = worst_scale.max((u[(k, k)] / u_true[(k, k)] - 1.0).abs());
                worst_bias =
                    worst_bias.max((est.accel_bias_mps2[k] - truth.accel_bias_mps2[k]).abs());
            }
            for (r, c) in [(0, 1), (0, 2), (1, 2)] {
                worst_mis =
                    worst_mis.max((u[(r, c)] / u[(r, r)] - u_true[(r, c)] / u_true[(r, r)]).abs());
            }
            let eg = q * matrix(&est.gyro_correction);
            let eg_true = matrix(&truth.gyro_correction);
            for k in 0..3 {
                worst_gyro = worst_gyro.max((eg[(k, k)] / eg_true[(k, k)] - 1.0).abs());
            }
        }
    }
    eprintln!(
        "10 seeds x 2 IMUs: accel scale within {:.4} %, misalignment within {:.3} mrad, bias within {:.2} mg, \
         gyro scale within {:.3} %",
        100.0 * worst_scale,
        1e3 * worst_mis,
        1e3 * worst_bias / 9.80665,
        100.0 * worst_gyro
    );
    assert!(worst_scale < 0.001, "accel scale {worst_scale}");
    assert!(worst_mis < 1e-3, "misalignment {worst_mis}");
    assert!(worst_bias < 0.005 * 9.80665, "bias {worst_bias}");
    assert!(worst_gyro < 0.003, "gyro scale {worst_gyro}");
}

#[test]
fn a_calibrated_walk_beats_the_uncalibrated_one() {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../www/scenes/type2-rooms.json"
    );
    let mut scene =
        footpath::eval::simulator::Scene::from_json(p, &std::fs::read_to_string(p).unwrap())
            .unwrap();
    scene.sensors.imu.output = footpath::eval::simulator::imu::ImuOutput::Raw;
    let settings = footpath::estimator::TrackerSettings::default();
    for seed in [1, 2, 3] {
        let session = simulate_calibration_session(
            &CalibrationSessionSettings::default(),
            &scene.sensors,
            seed,
        )
        .unwrap();
        let cal = calibrate_session(&session.recording, &CalibrationSettings::default()).unwrap();
        let sim = footpath::eval::simulator::simulate(&scene, seed).unwrap();
        let run = |c: Option<&CalibrationFile>, bias_from_rest: bool| {
            let mut settings = settings.clone();
            settings.ekf.init_gyro_bias_from_rest = bias_from_rest;
            let samples = calibrate_and_average(&sim.recording, c).unwrap();
            let t =
                footpath::estimator::track(&samples, sim.recording.proximity.as_ref(), &settings)
                    .unwrap();
            footpath::eval::experiments::evaluate(&scene, seed, "IMU", &sim, &t)
        };
        let with = run(Some(&cal.file), false).unwrap();
        // Raw, and raw with the tracker taking the gyro bias from the first half second of rest (what one
        // gets without a calibration session).
        for (label, bias_from_rest) in [("raw", false), ("raw + bias from rest", true)] {
            let (mis, cum) = match run(None, bias_from_rest) {
                Ok(r) => (r.misclosure.horizontal_m, r.errors.cumulative_m),
                // Uncalibrated, the tracker may not even find the steps: that is losing too.
                Err(e) => {
                    eprintln!("seed {seed}: {label}: {e}");
                    (f64::INFINITY, f64::INFINITY)
                }
            };
            eprintln!(
                "seed {seed}: misclosure {:.3} m calibrated vs {mis:.3} m {label}; cumulative {:.2} vs {cum:.2} m",
                with.misclosure.horizontal_m, with.errors.cumulative_m
            );
            assert!(with.misclosure.horizontal_m < mis, "{label}");
            assert!(with.errors.cumulative_m < cum, "{label}");
        }
    }
}

fn session_error(
    edit: impl Fn(&mut CalibrationSessionSettings),
    tamper: impl Fn(&mut footpath::recording::Recording),
) -> String {
    let mut settings = CalibrationSessionSettings::default();
    edit(&mut settings);
    let mut s = simulate_calibration_session(&settings, &SensorSettings::default(), 5).unwrap();
    tamper(&mut s.recording);
    calibrate_session(&s.recording, &CalibrationSettings::default())
        .map(|_| "accepted".to_string())
        .unwrap_or_else(|e| e.to_string())
}

#[test]
fn bad_sessions_say_what_to_do() {
    let few = session_error(|s| s.poses = 4, |_| {});
    assert!(
        few.contains("distinct static orientations, need at least 6"),
        "{few}"
    );
    let small = session_error(
        |s| {
            s.rotation_deg = 40.0;
            s.rotation_std_deg = 0.0;
        },
        |_| {},
    );
    assert!(small.contains("is only 4"), "{small}");
    assert!(small.contains("turn the board by about 180°"), "{small}");
    let nan = session_error(|_| {}, |r| r.imus[0].gyro_in_body_radps[1234][1] = f64::NAN);
    assert!(
        nan.contains("IMU 0 gyro, sample 1234: not a finite number"),
        "{nan}"
    );
    let saturated = session_error(
        |_| {},
        |r| {
            // The first pose, clipped at 2 g on x as a ±2 g accelerometer would be if it were pressed hard.
            for a in &mut r.imus[0].accel_in_body_mps2[100..900] {
                a[0] = 2.0 * 9.80665;
            }
        },
    );
    assert!(saturated.contains("saturates"), "{saturated}");
    let wrong_unit = session_error(
        |_| {},
        |r| {
            for imu in &mut r.imus {
                for a in &mut imu.accel_in_body_mps2 {
                    for v in a.iter_mut() {
                        *v /= 9.80665;
                    }
                }
            }
        },
    );
    assert!(
        wrong_unit.contains("is the accelerometer in m/s^2"),
        "{wrong_unit}"
    );
    let short = session_error(
        |s| {
            s.poses = 2;
            s.first_hold_s = 0.2;
            s.hold_s = 0.2;
            s.rotation_s = 0.2;
        },
        |_| {},
    );
    assert!(
        short.contains("samples") || short.contains("orientations"),
        "{short}"
    );
}

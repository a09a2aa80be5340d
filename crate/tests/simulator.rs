//! Tests of the simulator itself: exactness, gait realism, stance truth, noise statistics, ultrasound.
use footpath::calibration::calibrate_and_average;
use footpath::estimator::ins::strapdown::NavState;
use footpath::estimator::{track, TrackerSettings};
use footpath::eval::simulator::imu::{ImuErrors, ImuModel};
use footpath::eval::simulator::measure::measure;
use footpath::eval::simulator::ultrasound::{geometric_ranges, transducer_in_nav, UltrasoundModel};
use footpath::eval::simulator::walker::FootPose;
use footpath::eval::simulator::{simulate, GaitPhase, Scene};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::SeedableRng;

fn scene(name: &str) -> Scene {
    let p = format!("{}/../www/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::from_json(&p, &std::fs::read_to_string(&p).unwrap()).unwrap()
}

fn ideal(name: &str) -> Scene {
    let mut s = scene(name);
    s.sensors.ideal = true;
    s
}

/// The IMU system with default settings on a simulated walk.
fn track_default(sim: &footpath::eval::simulator::Simulation) -> footpath::estimator::Trajectory {
    let samples = calibrate_and_average(&sim.recording, None).unwrap();
    track(
        &samples,
        sim.recording.proximity.as_ref(),
        &TrackerSettings::default(),
    )
    .unwrap()
}

fn quat(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3]))
}

#[test]
fn noise_free_samples_integrate_back_to_the_true_path_within_millimetres() {
    // The samples are what an IMU measures at each sample time, not the inverse of the tracker's own
    // integrator: each stride, integrated free from the truth at the last foot-flat sample before it, must land
    // on the truth at the next foot-flat within a few millimetres (what is left is the integrator's own
    // second-order error at 200 Hz).
    for name in ["type1-gait-lab", "type2-rooms"] {
        let sim = simulate(&ideal(name), 1).unwrap();
        let samples = calibrate_and_average(&sim.recording, None).unwrap();
        let truth = &sim.truth.left;
        let mut worst: f64 = 0.0;
        for pair in sim.truth.left_steps.windows(2) {
            let (from, to) = (pair[0].stance_last, pair[1].stance_first);
            let mut nav = NavState::at_rest(quat(truth.nav_from_body_wxyz[from]), Vector3::zeros());
            nav.pos_in_nav_m = Vector3::from(truth.pos_in_nav_m[from]);
            for i in from + 1..=to {
                let dt = samples.time_s[i] - samples.time_s[i - 1];
                nav.propagate(
                    &Vector3::from(samples.accel_in_body_mps2[i]),
                    &Vector3::from(samples.gyro_in_body_radps[i]),
                    dt,
                    9.80665,
                );
            }
            worst = worst.max((nav.pos_in_nav_m - Vector3::from(truth.pos_in_nav_m[to])).norm());
        }
        println!("{name}: worst free stride {worst:.4} m off the truth");
        assert!(
            worst < 5e-3,
            "{name}: a free stride lands {worst} m off the truth"
        );
    }
}

#[test]
fn noise_free_walk_through_the_whole_tracker_stays_within_a_centimetre() {
    let mut settings = TrackerSettings::default();
    settings.ekf.hdr_enabled = false;
    let sc = ideal("type1-gait-lab");
    let sim = simulate(&sc, 1).unwrap();
    let samples = calibrate_and_average(&sim.recording, None).unwrap();
    let t = track(&samples, sim.recording.proximity.as_ref(), &settings).unwrap();
    let r = footpath::eval::experiments::evaluate(&sc, 1, "IMU", &sim, &t).unwrap();
    assert_eq!(r.matched_steps, r.true_steps);
    assert!(
        r.errors.max_m < 0.01,
        "max per-step error {}",
        r.errors.max_m
    );
}

#[test]
fn the_same_seed_gives_the_same_walk_and_another_seed_a_different_one() {
    let sc = scene("type1-gait-lab");
    let a = simulate(&sc, 7).unwrap();
    let b = simulate(&sc, 7).unwrap();
    let c = simulate(&sc, 8).unwrap();
    assert_eq!(a, b);
    assert_ne!(
        a.recording.imus[0].gyro_in_body_radps,
        c.recording.imus[0].gyro_in_body_radps
    );
}

#[test]
fn gait_looks_like_walking() {
    let sc = scene("type2-rooms");
    let sim = simulate(&sc, 2).unwrap();
    let t = &sim.truth;
    let dt = sim.recording.median_dt_s();
    let p = &t.left.pos_in_nav_m;
    let mut peak_speed: f64 = 0.0;
    let mut peak_pitch_rate: f64 = 0.0;
    for i in 1..p.len() {
        let v = Vector3::from(p[i]) - Vector3::from(p[i - 1]);
        peak_speed = peak_speed.max(v.norm() / dt);
        let q0 = quat(t.left.nav_from_body_wxyz[i - 1]);
        let q1 = quat(t.left.nav_from_body_wxyz[i]);
        peak_pitch_rate = peak_pitch_rate.max((q0.inverse() * q1).angle() / dt);
    }
    // Foot speed peaks at 2–4 times walking speed (about 1.3 m/s here); the foot turns at several hundred °/s.
    assert!(
        (3.0..7.0).contains(&peak_speed),
        "peak swing speed {peak_speed} m/s"
    );
    let peak_dps = peak_pitch_rate.to_degrees();
    assert!(
        (250.0..900.0).contains(&peak_dps),
        "peak angular rate {peak_dps} °/s"
    );
    // Stance (foot flat) durations of steady walking: 0.2–0.45 s.
    let flats: Vec<f64> = t.left_steps[1..t.left_steps.len() - 1]
        .iter()
        .map(|s| (s.stance_last - s.stance_first) as f64 * dt)
        .collect();
    let mut sorted = flats.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    assert!((0.2..0.45).contains(&median), "median foot-flat {median} s");
    // Heel and toe never go through the floor; the toe clears it in mid-swing; the heel rises 15–35 cm.
    let walker = footpath::eval::simulator::walker::Gait::plan(
        &footpath::eval::simulator::path::CentreLine::new(&[[0.0, 0.0], [10.0, 0.0]], 0.5).unwrap(),
        &[],
        &|_| 0.0,
        &sc.walker,
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(1),
    );
    let mut cursor = 0;
    let (mut lowest, mut heel_max, mut toe_mid_swing_min) = (f64::MAX, 0.0f64, f64::MAX);
    let mut time = 0.0;
    let mut swing_toe: Vec<f64> = Vec::new();
    while time < walker.end_s {
        let pose: FootPose = walker.pose(footpath::eval::simulator::Foot::Left, time, &mut cursor);
        let (heel, toe) = walker.heel_and_toe_height_m(&pose);
        lowest = lowest.min(heel).min(toe);
        heel_max = heel_max.max(heel);
        if pose.phase == GaitPhase::Swing {
            swing_toe.push(toe);
        } else if !swing_toe.is_empty() {
            // The middle third of each swing.
            let n = swing_toe.len();
            for &t in &swing_toe[n / 3..2 * n / 3] {
                toe_mid_swing_min = toe_mid_swing_min.min(t);
            }
            swing_toe.clear();
        }
        time += 0.002;
    }
    assert!(lowest > -0.003, "heel or toe {lowest} m below the floor");
    assert!((0.15..0.35).contains(&heel_max), "heel rises {heel_max} m");
    assert!(
        toe_mid_swing_min > 0.01,
        "toe clearance {toe_mid_swing_min} m"
    );
}

#[test]
fn detected_stances_match_the_walkers_truth() {
    let sc = scene("type1-gait-lab");
    let sim = simulate(&sc, 3).unwrap();
    let t = track_default(&sim);
    let truth: Vec<(usize, usize)> = sim
        .truth
        .left_steps
        .iter()
        .map(|s| (s.stance_first, s.stance_last))
        .collect();
    let est: Vec<(usize, usize)> = t
        .steps
        .iter()
        .map(|s| (s.stance_first, s.stance_last))
        .collect();
    let pairs = footpath::eval::metrics::match_stances(&truth, &est);
    assert_eq!(pairs.len(), truth.len(), "every true stance is found");
    assert_eq!(est.len(), truth.len(), "and no extra ones");
    // Walking stances (not the standing start and end): the detected interval lies inside the foot-flat
    // interval or overlaps it by at least 60 %.
    for &(i, j) in &pairs[1..pairs.len() - 1] {
        let (a, b) = truth[i];
        let (c, d) = est[j];
        let overlap = b.min(d) as f64 - a.max(c) as f64;
        assert!(
            overlap / (b - a) as f64 > 0.6,
            "step {i}: truth {a}..{b}, detected {c}..{d}"
        );
    }
}

#[test]
fn static_noise_statistics_match_the_configured_model() {
    let model = ImuModel::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let errors = ImuErrors::draw(&model, false, &mut rng);
    let n = 200_000;
    let f = vec![Vector3::new(0.0, 0.0, 9.80665); n];
    let w = vec![Vector3::zeros(); n];
    let mut m = model.clone();
    m.gyro_bias_walk_std = 0.0;
    let (a, g) = measure(&m, &errors, 0.0, &f, &w, None, false, &mut rng);
    let stats = |v: &[[f64; 3]], k: usize| {
        let mean = v.iter().map(|x| x[k]).sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x[k] - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
        (mean, var.sqrt())
    };
    let scale = (m.sample_rate_hz / 100.0).sqrt();
    for k in 0..3 {
        let (mean, std) = stats(&a, k);
        let expected_std = m.accel_noise_counts_at_100hz[k] * scale * m.accel_lsb_mps2;
        // Quantisation adds lsb²/12 of variance.
        let with_q = (expected_std.powi(2) + m.accel_lsb_mps2.powi(2) / 12.0).sqrt();
        assert!(
            (std / with_q - 1.0).abs() < 0.02,
            "accel {k}: std {std}, expected {with_q}"
        );
        let expected_mean = (errors.accel_scale * f[0] + errors.accel_bias_mps2)[k] + f[0][k];
        assert!(
            (mean - expected_mean).abs() < 5e-4,
            "accel {k}: mean {mean}, expected {expected_mean}"
        );
        let (gmean, gstd) = stats(&g, k);
        let gq = (m.gyro_noise_std_radps.powi(2) + m.gyro_lsb_radps.powi(2) / 12.0).sqrt();
        assert!(
            (gstd / gq - 1.0).abs() < 0.02,
            "gyro {k}: std {gstd}, expected {gq}"
        );
        let expected_gmean = errors.gyro_bias_radps[k];
        assert!((gmean - expected_gmean).abs() < 1e-4);
    }
    // Quantised to whole counts.
    let counts = a[10][0] / m.accel_lsb_mps2;
    assert!((counts - counts.round()).abs() < 1e-9);
}

#[test]
fn ultrasound_ranges_are_geometric_without_noise_and_drop_out_without_line_of_sight() {
    let sc = ideal("type1-gait-lab");
    let sim = simulate(&sc, 1).unwrap();
    let geo = &sc.sensors.ultrasound.geometry;
    let c = geo.speed_of_sound_mps();
    let truth = &sim.truth;
    let dt = sim.recording.median_dt_s();
    let pose = |foot: &footpath::eval::simulator::FootTrack, t: f64| {
        // Frames sit between samples; use the exact walker pose instead of interpolating the truth.
        let i = (t / dt).round() as usize;
        FootPose {
            pos_in_nav_m: Vector3::from(foot.pos_in_nav_m[i]),
            nav_from_body: quat(foot.nav_from_body_wxyz[i]),
            phase: foot.phase[i],
        }
    };
    let mut both_flat_frames = 0;
    let mut checked = 0;
    for f in &sim.recording.ultrasound {
        let i = (f.time_s / dt).round() as usize;
        // Frames on a sample instant: the truth poses are the walker's poses then.
        if (i as f64 * dt - f.time_s).abs() < 1e-9 && i < truth.time_s.len() {
            both_flat_frames += 1;
            let l = pose(&truth.left, f.time_s);
            let r = pose(&truth.right, f.time_s);
            let (tx, _) = transducer_in_nav(&r, geo.transmitter(f.transmitter));
            for (k, (tof, rx)) in f.tof_us.iter().zip(geo.receivers()).enumerate() {
                if let Some(tof) = tof {
                    let (rx_pos, _) = transducer_in_nav(&l, rx);
                    let range = (rx_pos - tx).norm();
                    assert!((tof * 1e-6 * c - range).abs() < 1e-9, "receiver {k}");
                    checked += 1;
                }
            }
        }
    }
    assert!(
        both_flat_frames > 10 && checked > 30,
        "{both_flat_frames} frames, {checked} ranges"
    );

    // Line of sight: feet side by side facing forward see nothing through the forward cones; turning the
    // right foot 90° away hides everything; the right foot one step ahead is seen by all forward receivers.
    let model = UltrasoundModel::default();
    let at = |x: f64, y: f64, yaw_deg: f64| FootPose {
        pos_in_nav_m: Vector3::new(x, y, 0.05),
        nav_from_body: UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_deg.to_radians()),
        phase: GaitPhase::FootFlat,
    };
    let left = at(0.0, 0.09, 0.0);
    let ahead = geometric_ranges(&model, &left, &at(0.7, -0.09, 0.0), 1);
    assert!(ahead[..5].iter().all(|r| r.is_some()), "{ahead:?}");
    assert!(ahead[5..].iter().all(|r| r.is_none()));
    let turned = geometric_ranges(&model, &left, &at(0.7, -0.09, -90.0), 1);
    assert!(turned.iter().all(|r| r.is_none()), "{turned:?}");
    let behind = geometric_ranges(&model, &left, &at(-0.7, -0.09, 0.0), 0);
    assert!(
        behind[5..].iter().filter(|r| r.is_some()).count() >= 3,
        "{behind:?}"
    );
}

#[test]
fn bad_scenes_are_errors_naming_the_place() {
    let e = Scene::from_json("bad.json", "{\n  \"version\": 1,\n  \"name\": 3\n}").unwrap_err();
    assert!(e.to_string().starts_with("bad.json:3:"), "{e}");
    let mut sc = scene("type1-gait-lab");
    sc.walker.cadence_steps_per_min = f64::NAN;
    assert!(simulate(&sc, 1)
        .unwrap_err()
        .to_string()
        .contains("walker.cadence_steps_per_min"));
    let mut sc = scene("type2-rooms");
    sc.path.laps = 2;
    sc.path.waypoints.last_mut().unwrap().x_m += 1.0;
    assert!(sc.validate().unwrap_err().to_string().contains("path.laps"));
    let text = r#"{"version":1,"name":"x","path":{"waypoints":[{"x_m":0,"y_m":0},{"x_m":5,"y_m":0}]},"colour":1}"#;
    assert!(Scene::from_json("x.json", text)
        .unwrap_err()
        .to_string()
        .contains("colour"));
}

#[test]
fn a_pause_at_a_waypoint_stops_both_feet_side_by_side() {
    let text = r#"{"version": 1, "name": "stop", "path": {"waypoints": [
        {"x_m": 0, "y_m": 0}, {"x_m": 5, "y_m": 0, "pause_s": 4}, {"x_m": 5, "y_m": 5}]}}"#;
    let sc = Scene::from_json("stop.json", text).unwrap();
    let sim = simulate(&sc, 4).unwrap();
    let t = &sim.truth;
    let dt = sim.recording.median_dt_s();
    // The longest interval with both feet flat, after the start.
    let start = (sc.walker.stand_start_s / dt) as usize + 1;
    let (mut best, mut run, mut at) = (0, 0, 0);
    for i in start..t.time_s.len() {
        if t.left.phase[i] == GaitPhase::FootFlat && t.right.phase[i] == GaitPhase::FootFlat {
            run += 1;
            if run > best {
                best = run;
                at = i;
            }
        } else {
            run = 0;
        }
    }
    let still_s = best as f64 * dt;
    assert!(
        (3.95..4.6).contains(&still_s),
        "both feet flat for {still_s} s"
    );
    let (l, r) = (t.left.pos_in_nav_m[at], t.right.pos_in_nav_m[at]);
    // Side by side across the heading (45° mid-corner here), a step width apart, at the rounded corner.
    let apart = (l[0] - r[0]).hypot(l[1] - r[1]);
    assert!((apart - sc.walker.step_width_m).abs() < 0.01, "{l:?} {r:?}");
    let mid = [(l[0] + r[0]) / 2.0, (l[1] + r[1]) / 2.0];
    assert!((mid[0] - 5.0).hypot(mid[1]) < 0.3, "stopped at {mid:?}");
    // The tracker sees one long stance there, not a walk on the spot.
    let tr = track_default(&sim);
    let longest = tr
        .steps
        .iter()
        .skip(1)
        .map(|s| (s.stance_last - s.stance_first) as f64 * dt)
        .fold(0.0, f64::max);
    assert!(
        longest > 3.5,
        "longest detected stance after the start {longest} s"
    );
}

#[test]
fn a_calibration_session_carries_its_true_calibration() {
    use footpath::eval::simulator::calibration_session::{
        simulate_calibration_session, CalibrationSessionSettings, SegmentKind,
    };
    let sensors = footpath::eval::simulator::scene::SensorSettings::default();
    let s =
        simulate_calibration_session(&CalibrationSessionSettings::default(), &sensors, 9).unwrap();
    let statics: Vec<_> = s
        .segments
        .iter()
        .filter(|g| g.kind == SegmentKind::Static)
        .collect();
    assert_eq!(statics.len(), CalibrationSessionSettings::default().poses);
    let raw = calibrate_and_average(&s.recording, None).unwrap();
    let fixed = calibrate_and_average(&s.recording, Some(&s.truth)).unwrap();
    let mean_norm = |x: &footpath::calibration::ImuSamples, a: usize, b: usize| {
        let m = (a..=b).fold(Vector3::zeros(), |acc, i| {
            acc + Vector3::from(x.accel_in_body_mps2[i])
        });
        (m / (b - a + 1) as f64).norm()
    };
    let (mut worst_raw, mut worst_fixed) = (0.0f64, 0.0f64);
    for g in &statics {
        worst_raw = worst_raw.max((mean_norm(&raw, g.first, g.last) / 9.80665 - 1.0).abs());
        worst_fixed = worst_fixed.max((mean_norm(&fixed, g.first, g.last) / 9.80665 - 1.0).abs());
    }
    // Raw: off by percent; with the true calibration: within noise and quantisation.
    assert!(worst_raw > 0.01, "raw |a| at most {worst_raw} off");
    assert!(
        worst_fixed < 5e-4,
        "calibrated |a| at most {worst_fixed} off"
    );
    // The same seed's walk with raw output has the same device: the true calibration fixes it as well.
    let mut sc = scene("type1-gait-lab");
    sc.sensors.imu.output = footpath::eval::simulator::imu::ImuOutput::Raw;
    let walk = simulate(&sc, 9).unwrap();
    let w = calibrate_and_average(&walk.recording, Some(&s.truth)).unwrap();
    let n = 200; // standing still at the start
    assert!((mean_norm(&w, 0, n) / 9.80665 - 1.0).abs() < 5e-4);
}

#[test]
fn ultrasound_steps_from_ideal_ranges_match_the_true_steps_on_straights() {
    let sc = ideal("type1-gait-lab");
    let sim = simulate(&sc, 1).unwrap();
    let t = track_default(&sim);
    let (corrected, us) = footpath::systems::imu_us::apply_ultrasound(
        &t,
        &sim.recording.ultrasound,
        &Default::default(),
    )
    .unwrap();
    assert_eq!(corrected.pos_in_nav_m.len(), t.pos_in_nav_m.len());
    let (mut straight, mut worst) = (0, 0.0f64);
    for s in &us {
        let imu = s.imu_step_m;
        // Straight steps (IMU step along one axis of the rectangle), where line of sight holds.
        let along_axis = imu[0].abs().min(imu[1].abs()) < 0.05 && imu[0].hypot(imu[1]) > 1.0;
        if let (true, Some(u)) = (along_axis, s.us_step_m) {
            let e = (u[0] - imu[0]).hypot(u[1] - imu[1]);
            // Fixes from the pulses where the right foot stands still, receivers placed by the drift-free
            // swing. Left: the right foot's heading, taken as the mean of the left's (the transmitters are
            // 0.26 m apart, so in a turn a few degrees put the step a few cm aside), and its last rocking.
            assert!(e < 0.05, "step {}: ultrasound {u:?} vs IMU {imu:?}", s.step);
            worst = worst.max(e);
            straight += 1;
        }
    }
    assert!(straight >= 8, "{straight} straight steps with ultrasound");
    println!("{straight} straight steps, worst ultrasound step error {worst:.4} m");
    // In the corners the right foot leaves the cones: those steps say so and use the IMU alone.
    let lost = us.iter().filter(|s| !s.used).count();
    assert!(lost > 0 && us.iter().filter(|s| !s.used).all(|s| s.reason.is_some()));
    assert!(us
        .iter()
        .filter(|s| !s.used)
        .all(|s| s.fused_step_m == s.imu_step_m));
}

#[test]
fn ultrasound_step_lengths_match_the_truth_to_about_a_centimetre() {
    // The default noisy walk: each used ultrasound step's length against the true step, beside the IMU step's.
    let sc = scene("type1-gait-lab");
    for seed in 1..=3 {
        let sim = simulate(&sc, seed).unwrap();
        let t = track_default(&sim);
        let settings = footpath::systems::imu_us::UltrasoundSettings {
            geometry: sc.sensors.ultrasound.geometry.clone(),
            ..Default::default()
        };
        let (_, us) =
            footpath::systems::imu_us::apply_ultrasound(&t, &sim.recording.ultrasound, &settings)
                .unwrap();
        let truth = &sim.truth.left_steps;
        assert_eq!(truth.len(), t.steps.len(), "every step found, one to one");
        let (mut imu_err, mut us_err) = (Vec::new(), Vec::new());
        for s in us.iter().filter(|s| s.used) {
            let (a, b) = (truth[s.step - 1].pos_in_nav_m, truth[s.step].pos_in_nav_m);
            let true_len = (b[0] - a[0]).hypot(b[1] - a[1]);
            let u = s.us_step_m.expect("used steps have one");
            imu_err.push((s.imu_step_m[0].hypot(s.imu_step_m[1]) - true_len).abs());
            us_err.push((u[0].hypot(u[1]) - true_len).abs());
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        println!(
            "seed {seed}: {} ultrasound steps used; mean |step length error| IMU {:.4} m, ultrasound {:.4} m",
            us_err.len(),
            mean(&imu_err),
            mean(&us_err)
        );
        assert!(us_err.len() >= 8, "seed {seed}: {} steps", us_err.len());
        assert!(mean(&us_err) < 0.015, "seed {seed}: {:.4} m", mean(&us_err));
    }
}

#[test]
fn inter_foot_range_updates_run_inside_the_filter_and_keep_the_steps() {
    let sc = scene("type1-gait-lab");
    let us = footpath::eval::experiments::trial_ultrasound_settings(&sc);
    let sim = simulate(&sc, 1).unwrap();
    let samples = calibrate_and_average(&sim.recording, None).unwrap();
    let prox = sim.recording.proximity.as_ref();
    let settings = TrackerSettings::default();
    let plain = track(&samples, prox, &settings).unwrap();
    let aided = footpath::systems::imu_us::track_with_range_updates(
        &samples,
        prox,
        &sim.recording.ultrasound,
        &settings,
        &us,
        false,
    )
    .unwrap();
    let d = aided.diagnostics.range_aiding.clone().expect("aiding ran");
    println!("{d:?}");
    assert!(plain.diagnostics.range_aiding.is_none());
    // About one update per left step where the beams meet (10-12 of 25 on this walk), innovations consistent
    // with R (the NIS of 4-5 ranges averages 4-5 when it fits).
    assert!(d.anchors >= 10 && d.updates >= 8, "{d:?}");
    assert!(d.rejected <= 2, "{d:?}");
    assert!(d.mean_nis > 1.0 && d.mean_nis < 10.0, "{d:?}");
    assert!(d.mean_rms_innovation_m < 0.03, "{d:?}");
    // The same steps are found and every position is finite; each step length stays within 3 cm of the truth.
    assert_eq!(aided.steps.len(), plain.steps.len());
    assert!(aided.pos_in_nav_m.iter().flatten().all(|v| v.is_finite()));
    let truth = &sim.truth.left_steps;
    for k in 1..truth.len() {
        let (p, q) = (truth[k - 1].pos_in_nav_m, truth[k].pos_in_nav_m);
        let e = aided.steps[k].length_m - (q[0] - p[0]).hypot(q[1] - p[1]);
        assert!(e.abs() < 0.03, "step {k}: {e:+.4} m");
    }
    // Pulses out of time order are refused with the setting named.
    let aiding = footpath::systems::imu_us::RangeAiding::new(&us).unwrap();
    let mut tr = footpath::estimator::Tracker::new(&settings, 200.0)
        .unwrap()
        .with_pulse_aiding(Box::new(aiding));
    let f = &sim.recording.ultrasound;
    tr.push_ultrasound(&f[5]).unwrap();
    let err = tr.push_ultrasound(&f[4]).unwrap_err().to_string();
    assert!(err.contains("ultrasound.time_s"), "{err}");
}

#[test]
fn tracking_with_progress_reports_every_chunk_and_gives_the_batch_result() {
    let sim = simulate(&scene("type2-rooms"), 1).unwrap();
    let samples = calibrate_and_average(&sim.recording, None).unwrap();
    let prox = sim.recording.proximity.as_ref();
    let settings = TrackerSettings::default();
    let mut calls = Vec::new();
    let t = footpath::estimator::track_with_progress(&samples, prox, &settings, &mut |d, n| {
        calls.push((d, n))
    })
    .unwrap();
    let n = samples.time_s.len();
    assert_eq!(calls.len(), n.div_ceil(4096));
    assert!(calls.windows(2).all(|w| w[0].0 < w[1].0));
    assert!(calls.iter().all(|&(_, total)| total == n));
    assert_eq!(calls.last(), Some(&(n, n)));
    assert_eq!(t, track(&samples, prox, &settings).unwrap());
}

#[test]
fn the_error_scaling_table_names_a_scene_without_walls_instead_of_panicking() {
    let t1 = scene("type1-gait-lab");
    let mut t2 = scene("type2-rooms");
    t2.map.walls.clear();
    let e = footpath::eval::experiments::markdown_error_scaling(
        &t1,
        &t2,
        &[1],
        &[footpath::eval::experiments::ErrorLevel::ideal(1.0)],
        &TrackerSettings::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("scenes") && e.contains("needs ultrasound and walls"),
        "{e}"
    );
}

/// A straight walk with a flight of stairs (10 risers of 0.17 m at 3 m) and level floor before and after it;
/// `rise_m` negative walks down.
fn stairs_scene(rise_m: f64) -> Scene {
    let text = format!(
        r#"{{"version": 1, "name": "stairs",
            "path": {{"waypoints": [{{"x_m": 0, "y_m": 0}}, {{"x_m": 9, "y_m": 0}}],
                      "stairs": [{{"start_m": 2.85, "risers": 10, "rise_m": {rise_m}, "tread_m": 0.3}}]}},
            "walker": {{"step_length_m": 0.3, "step_length_std": 0, "cadence_steps_per_min": 90}}}}"#
    );
    Scene::from_json("stairs.json", &text).unwrap()
}

#[test]
fn stairs_keep_their_height_under_the_level_floor_hold_and_a_level_walk_stays_level() {
    for (ideal, rise_m) in [(true, 0.17), (true, -0.17), (false, 0.17), (false, -0.17)] {
        let mut sc = stairs_scene(rise_m);
        sc.sensors.ideal = ideal;
        let sim = simulate(&sc, 1).unwrap();
        let truth_z: Vec<f64> = sim
            .truth
            .left
            .pos_in_nav_m
            .iter()
            .map(|p| p[2] - sim.truth.left.pos_in_nav_m[0][2])
            .collect();
        assert!((truth_z[truth_z.len() - 1] - 10.0 * rise_m).abs() < 1e-9);
        let samples = calibrate_and_average(&sim.recording, None).unwrap();
        let mut off = TrackerSettings::default();
        off.ekf.level_enabled = false;
        // Each footstep's height against the true foot's at that time: the worst, and the last.
        let errors = |settings: &TrackerSettings| {
            let t = track(&samples, None, settings).unwrap();
            let e: Vec<f64> = t
                .steps
                .iter()
                .map(|s| s.pos_in_nav_m[2] - truth_z[s.index])
                .collect();
            (e.iter().fold(0.0f64, |m, v| m.max(v.abs())), e[e.len() - 1])
        };
        let (worst_on, last_on) = errors(&TrackerSettings::default());
        let (worst_off, _) = errors(&off);
        println!(
            "stairs, {rise_m:+} m a riser, ideal {ideal}: worst footstep height error {worst_on:.3} m with \
             the level hold, {worst_off:.3} m without; at the top or bottom {last_on:+.3} m"
        );
        // The flight is climbed, not flattened, and the hold makes no footstep worse than the filter alone.
        assert!(worst_on <= worst_off + 0.005, "{worst_on} vs {worst_off}");
        if ideal {
            assert!(worst_on < 0.005, "ideal sensors: {worst_on} m");
        } else {
            assert!(
                last_on.abs() < 0.08 * 1.7,
                "{last_on} m off after a 1.7 m flight"
            );
        }
    }
    let bad = r#"{"version": 1, "name": "s", "path": {"waypoints": [{"x_m": 0, "y_m": 0}, {"x_m": 9, "y_m": 0}],
        "stairs": [{"start_m": 1, "risers": 3, "rise_m": 0.17, "tread_m": 0}]}}"#;
    let e = Scene::from_json("s.json", bad).unwrap_err().to_string();
    assert!(e.contains("path.stairs[0]") && e.contains("tread_m"), "{e}");
    // On the level, the hold keeps every footstep within a centimetre of the floor.
    let sim = simulate(&scene("type2-rooms"), 1).unwrap();
    let t = track_default(&sim);
    let worst = t
        .steps
        .iter()
        .map(|s| s.pos_in_nav_m[2].abs())
        .fold(0.0, f64::max);
    println!("type2-rooms: worst footstep height {worst:.4} m");
    assert!(worst < 0.01, "a level footstep is {worst} m off the floor");
}

#[test]
fn the_step_ceiling_is_the_imu_itself_with_no_exact_step_and_exact_steps_leave_only_heading() {
    use footpath::eval::experiments::{exact_step_ceiling, tracked_trial};
    let settings = TrackerSettings::default();
    let t1 = scene("type1-gait-lab");
    let t = tracked_trial(&t1, 1, &settings).unwrap();
    // No step replaced: the IMU's own cumulative error, by the same alignment.
    let (none, _) = exact_step_ceiling(&t.sim, &t.trajectory, t1.alignment, &|_| false).unwrap();
    assert!(
        (none - t.imu.errors.cumulative_m).abs() < 1e-9,
        "{none} against {}",
        t.imu.errors.cumulative_m
    );
    let (all, _) = exact_step_ceiling(&t.sim, &t.trajectory, t1.alignment, &|_| true).unwrap();
    println!("Type 1 seed 1: IMU {none:.3} m, exact steps {all:.3} m");
    assert!(all < none, "{all} against {none}");
    // With ideal sensors the INS heading is right to the integrator's own error, so exact steps leave
    // millimetres a footstep.
    let ideal_trial = tracked_trial(&ideal("type1-gait-lab"), 1, &settings).unwrap();
    let (cum, end) = exact_step_ceiling(
        &ideal_trial.sim,
        &ideal_trial.trajectory,
        t1.alignment,
        &|_| true,
    )
    .unwrap();
    let per_step = cum / ideal_trial.imu.errors.absolute_m.len() as f64;
    println!(
        "ideal sensors: IMU {:.3} m, exact steps {cum:.3} m cumulative, loop {end:.4} m",
        ideal_trial.imu.errors.cumulative_m
    );
    assert!(
        per_step < 0.002,
        "ideal sensors, exact steps: {per_step} m a footstep"
    );
    assert!(cum < ideal_trial.imu.errors.cumulative_m);
    assert!(
        end < 0.01,
        "ideal sensors, exact steps: the loop closes within {end} m"
    );
}

#[test]
fn lost_samples_are_bridged_by_interpolation() {
    // A noise-free walk with two samples of every sixteen lost (gaps of three sample intervals), against the
    // same walk with each gap filled by copies of the sample after it, which is what turning the foot at one
    // rate through the gap amounts to. Each is compared footstep by footstep with the track of every sample.
    let mut settings = TrackerSettings::default();
    settings.ekf.hdr_enabled = false;
    let sim = simulate(&ideal("type1-gait-lab"), 1).unwrap();
    let full = calibrate_and_average(&sim.recording, None).unwrap();
    let lost = |i: usize| i > 200 && (3..5).contains(&(i % 16));
    let mut gappy = footpath::calibration::ImuSamples::default();
    let mut held = footpath::calibration::ImuSamples::default();
    for i in 0..full.time_s.len() {
        if !lost(i) {
            gappy.time_s.push(full.time_s[i]);
            gappy.accel_in_body_mps2.push(full.accel_in_body_mps2[i]);
            gappy.gyro_in_body_radps.push(full.gyro_in_body_radps[i]);
        }
        // The held copy: a lost sample takes the values of the next sample that arrives.
        let next = (i..full.time_s.len()).find(|&j| !lost(j)).unwrap_or(i);
        held.time_s.push(full.time_s[i]);
        held.accel_in_body_mps2.push(full.accel_in_body_mps2[next]);
        held.gyro_in_body_radps.push(full.gyro_in_body_radps[next]);
    }
    // Footsteps are paired by time: once samples are lost the sample indices differ, the times do not.
    let reference = track(&full, None, &settings).unwrap();
    let deviation = |samples: &footpath::calibration::ImuSamples| {
        let t = track(samples, None, &settings).unwrap();
        assert_eq!(t.steps.len(), reference.steps.len());
        let worst = t
            .steps
            .iter()
            .zip(&reference.steps)
            .map(|(a, b)| {
                assert!(
                    (a.time_s - b.time_s).abs() < 0.2,
                    "{} s against {} s",
                    a.time_s,
                    b.time_s
                );
                (a.pos_in_nav_m[0] - b.pos_in_nav_m[0]).hypot(a.pos_in_nav_m[1] - b.pos_in_nav_m[1])
            })
            .fold(0.0, f64::max);
        (worst, t.diagnostics.bridged_gaps)
    };
    let ((gappy_m, gaps), (held_m, held_gaps)) = (deviation(&gappy), deviation(&held));
    println!(
        "largest footstep deviation from the track of every sample: 2 of 16 lost and bridged {gappy_m:.4} m \
         ({gaps} gaps), lost and held {held_m:.4} m"
    );
    assert_eq!((reference.diagnostics.bridged_gaps, held_gaps), (0, 0));
    assert!(gaps > 300, "{gaps} gaps bridged");
    assert!(gappy_m < 0.06, "bridged: {gappy_m} m");
    assert!(
        gappy_m < 0.5 * held_m,
        "bridged {gappy_m} m against held {held_m} m"
    );
}

#[test]
fn a_gap_past_the_restart_bound_restarts_the_velocity_and_the_covariance_covers_the_lost_walk() {
    // 2.5 s of a noise-free walk lost mid-walk. The track of every sample stands for the truth in the filter's
    // frame: after the gap the foot is where that track is, metres from where the gappy track resumes. With
    // the restart (the default, ekf.gap_restart_s = 1 s) the position's own 95 % region holds the truth; with
    // the gap only capped (restart off) the filter claims centimetres and its next ZUPTs are far outside theirs.
    let sim = simulate(&ideal("type1-gait-lab"), 1).unwrap();
    let full = calibrate_and_average(&sim.recording, None).unwrap();
    let (from_s, to_s) = (6.0, 8.5);
    let mut gappy = footpath::calibration::ImuSamples::default();
    for i in 0..full.time_s.len() {
        if !(from_s..to_s).contains(&full.time_s[i]) {
            gappy.time_s.push(full.time_s[i]);
            gappy.accel_in_body_mps2.push(full.accel_in_body_mps2[i]);
            gappy.gyro_in_body_radps.push(full.gyro_in_body_radps[i]);
        }
    }
    let mut settings = TrackerSettings::default();
    settings.ekf.hdr_enabled = false;
    // No filled stances: the detector's window across the splice reads as a shallow stance in a long swing
    // (it fills one at the joint, with the restart or without), which is the detector's matter, not the gap's.
    settings.stance.adaptive_fill_after_s = 0.0;
    let reference = track(&full, None, &settings).unwrap();
    let run = |restart_s: f64| {
        let mut s = settings.clone();
        s.ekf.gap_restart_s = restart_s;
        let t = track(&gappy, None, &s).unwrap();
        // The first sample after the gap, and the reference's sample at that time.
        let i = t.time_s.iter().position(|&x| x >= to_s).unwrap();
        let j = full.time_s.iter().position(|&x| x >= t.time_s[i]).unwrap();
        let (p, q) = (t.pos_in_nav_m[i], reference.pos_in_nav_m[j]);
        let [xx, xy, yy, _] = t.pos_cov_xx_xy_yy_zz_m2[i];
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        // Horizontal Mahalanobis distance squared: inside the 95 % region below 5.99 (χ², 2 degrees of freedom).
        let det = xx * yy - xy * xy;
        let d2 = (yy * dx * dx - 2.0 * xy * dx * dy + xx * dy * dy) / det;
        (t.diagnostics.clone(), dx.hypot(dy), d2)
    };
    let ((on, on_m, on_d2), (off, off_m, off_d2)) = (run(1.0), run(1.0e4));
    println!(
        "after a 2.5 s gap: restart {on_m:.2} m off, Mahalanobis² {on_d2:.2}, mean ZUPT NIS {:.2}; capped only \
         {off_m:.2} m off, Mahalanobis² {off_d2:.0}, mean ZUPT NIS {:.1}",
        on.zupt_mean_nis, off.zupt_mean_nis
    );
    assert_eq!((on.gaps.count, on.gaps.restarts), (1, 1));
    assert!((on.gaps.longest_s - 2.5).abs() < 0.02, "{:?}", on.gaps);
    assert!(
        (on.gaps.longest_from_s - from_s).abs() < 0.02,
        "{:?}",
        on.gaps
    );
    assert!(on
        .gaps
        .warning()
        .unwrap()
        .contains("velocity restarted at rest"));
    assert_eq!((off.gaps.restarts, off.capped_steps), (0, 1));
    assert!(off.gaps.warning().is_none());
    assert!(on_m > 1.0, "the lost walk: {on_m} m");
    assert!(on_d2 < 5.99, "the truth inside the 95 % region: {on_d2}");
    assert!(
        off_d2 > 100.0,
        "capped only, the filter claims far too much: {off_d2}"
    );
    assert!(on.zupt_mean_nis < off.zupt_mean_nis);
}

#[test]
fn type1_turns_take_the_line_of_sight_that_straight_steps_have() {
    // Type 1 walks a 4 m x 2 m rectangle in 1.2 m strides, so most of its steps turn. The receivers' and
    // transmitters' cones (Fig. 1) overlap on the straight steps between the standing start and stop, and on
    // fewer of the turning ones.
    let sc = scene("type1-gait-lab");
    for seed in 1..=3 {
        let t = footpath::eval::experiments::tracked_trial(&sc, seed, &TrackerSettings::default())
            .unwrap();
        let (_, us, _) =
            footpath::eval::experiments::imu_us_trial(&sc, seed, &t.sim, &t.trajectory)
                .unwrap()
                .unwrap();
        let l = footpath::eval::experiments::line_of_sight(&t.sim, &t.trajectory, &us);
        println!("seed {seed}: {l:?}");
        assert_eq!(l.steps[0] + l.steps[1], us.len(), "every step classed");
        assert!(l.steps[1] > 2 * l.steps[0], "mostly turning: {l:?}");
        for c in 0..2 {
            assert!(l.used[c] <= l.both_fixes[c] && l.both_fixes[c] <= l.steps[c]);
        }
        // Straight: all but the first (feet side by side) and the last.
        assert!(l.both_fixes[0] + 2 >= l.steps[0], "{l:?}");
        let share = |c: usize| l.both_fixes[c] as f64 / l.steps[c] as f64;
        assert!(share(1) < 0.6 && share(1) < share(0), "{l:?}");
    }
}

#[test]
fn hde_pulls_the_straight_corridor_strides_of_type2_back_onto_the_building_grid() {
    // Type 2's rooms and corridor run along x and y. HDE (off by default) takes straight strides near those
    // directions as following them, so the heading drift of each turn does not carry on down the corridor.
    // Type 1 has no two straight strides in a row on its 4 m x 2 m rectangle, so HDE leaves it alone.
    for (name, must_help) in [("type2-rooms", true), ("type1-gait-lab", false)] {
        let sc = scene(name);
        for seed in 1..=3 {
            let mut on = TrackerSettings::default();
            on.ekf.hde_enabled = true;
            let off =
                footpath::eval::experiments::run_imu_trial(&sc, seed, &TrackerSettings::default())
                    .unwrap();
            let with = footpath::eval::experiments::run_imu_trial(&sc, seed, &on).unwrap();
            println!(
                "{name} seed {seed}: max error {:.3} m without HDE, {:.3} m with; mean {:.3} / {:.3} m",
                off.errors.max_m, with.errors.max_m, off.errors.mean_m, with.errors.mean_m
            );
            if must_help && seed == 1 {
                // Streamed in odd chunks with HDE on, the walk is the batch walk.
                let sim = simulate(&sc, seed).unwrap();
                let samples = calibrate_and_average(&sim.recording, None).unwrap();
                let prox = sim.recording.proximity.as_ref();
                let batch = track(&samples, prox, &on).unwrap();
                assert!(batch.diagnostics.hde_updates > 5, "{:?}", batch.diagnostics);
                let rate = 1.0 / sim.recording.median_dt_s();
                let mut tracker = footpath::estimator::Tracker::new(&on, rate).unwrap();
                let (mut steps, mut chunk, mut i) = (Vec::new(), 1, 0);
                while i < samples.time_s.len() {
                    let end = (i + chunk).min(samples.time_s.len());
                    for k in i..end {
                        let p = prox.map(|p| [p.toe_m[k], p.heel_m[k]]);
                        let (a, g) = (samples.accel_in_body_mps2[k], samples.gyro_in_body_radps[k]);
                        tracker.push(samples.time_s[k], a, g, p).unwrap();
                    }
                    steps.extend(tracker.drain_steps());
                    i = end;
                    chunk = chunk * 7 % 97 + 1;
                }
                tracker.finish();
                steps.extend(tracker.drain_steps());
                assert_eq!(steps, batch.steps);
            }
            if must_help {
                assert!(with.errors.max_m < 0.8 * off.errors.max_m, "seed {seed}");
                assert!(with.errors.mean_m < off.errors.mean_m, "seed {seed}");
            } else {
                assert_eq!(
                    with.errors.cumulative_m, off.errors.cumulative_m,
                    "seed {seed}"
                );
            }
        }
    }
}

//! Raw ADC counts as a unit (issue 27): a calibration session in counts is solved into a calibration that turns
//! counts into m/s² and rad/s, and a walk in counts tracks with it as the same walk in SI units does. Without
//! such a calibration, or with one made for SI units, the walk is refused with a message that says what to do.
use footpath::calibration::{
    calibrate_and_average, calibrate_session, CalibrationFile, CalibrationSettings,
};
use footpath::eval::simulator::calibration_session::{
    simulate_calibration_session, CalibrationSessionSettings,
};
use footpath::eval::simulator::{imu::ImuOutput, simulate, Scene};
use footpath::recording::{import_csv, write_footpath_csv, RawCounts, Recording};

use footpath::eval::simulator::counts::{
    board_counts, ACCEL_COUNTS_PER_MPS2, ACCEL_OFFSET_COUNTS, GYRO_COUNTS_PER_RADPS,
    GYRO_OFFSET_COUNTS,
};

/// The recording in whole counts, written in the Footpath format and read back (so the header's `(counts)`
/// and the metadata carry it).
fn in_counts(rec: &Recording, name: &str) -> Recording {
    let c = board_counts(rec);
    let text = write_footpath_csv(&c);
    assert!(
        text.contains("imu0 accel x (counts)"),
        "the header says counts"
    );
    let (back, _) = import_csv(name, text.as_bytes(), None).unwrap();
    assert_eq!(
        back.raw_counts(),
        RawCounts {
            accel: true,
            gyro: true
        }
    );
    back
}

fn scene() -> Scene {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../www/scenes/type2-rooms.json"
    );
    let mut scene = Scene::from_json(p, &std::fs::read_to_string(p).unwrap()).unwrap();
    scene.sensors.imu.output = ImuOutput::Raw;
    scene
}

#[test]
fn a_session_in_counts_calibrates_a_walk_in_counts_as_well_as_si_units_do() {
    let scene = scene();
    let settings = footpath::estimator::TrackerSettings::default();
    for seed in [1, 2] {
        let session = simulate_calibration_session(
            &CalibrationSessionSettings::default(),
            &scene.sensors,
            seed,
        )
        .unwrap();
        let si = calibrate_session(&session.recording, &CalibrationSettings::default()).unwrap();
        let counts_session = in_counts(&session.recording, "session.csv");
        let counts = calibrate_session(&counts_session, &CalibrationSettings::default()).unwrap();
        assert_eq!(
            (
                counts.file.units.accel.as_str(),
                counts.file.units.gyro.as_str()
            ),
            ("counts", "counts")
        );
        // The file round-trips through JSON (its matrices are 10⁻³ in size, yet not singular).
        let json = serde_json::to_string(&counts.file).unwrap();
        let file = CalibrationFile::from_json("cal.json", &json).unwrap();
        // It is the SI calibration in counts: E_counts = E_si / (counts per unit), b_counts = b_si · (counts
        // per unit) + offset, to within the rounding to whole counts.
        let (c, s) = (&file.imus[0], &si.file.imus[0]);
        for r in 0..3 {
            for col in 0..3 {
                let ea =
                    c.accel_correction[r][col] * ACCEL_COUNTS_PER_MPS2 - s.accel_correction[r][col];
                let eg =
                    c.gyro_correction[r][col] * GYRO_COUNTS_PER_RADPS - s.gyro_correction[r][col];
                assert!(
                    ea.abs() < 0.01,
                    "seed {seed}: E_a[{r}][{col}] differs by {ea}"
                );
                assert!(
                    eg.abs() < 0.01,
                    "seed {seed}: E_ω[{r}][{col}] differs by {eg}"
                );
            }
            let ba = c.accel_bias_mps2[r]
                - (s.accel_bias_mps2[r] * ACCEL_COUNTS_PER_MPS2 + ACCEL_OFFSET_COUNTS[r]);
            let bg = c.gyro_bias_radps[r]
                - (s.gyro_bias_radps[r] * GYRO_COUNTS_PER_RADPS + GYRO_OFFSET_COUNTS[r]);
            assert!(
                ba.abs() < 1.0,
                "seed {seed}: b_a[{r}] differs by {ba} counts"
            );
            assert!(
                bg.abs() < 0.5,
                "seed {seed}: b_ω[{r}] differs by {bg} counts"
            );
        }
        let note = counts.reports[0].warnings.join("; ");
        // The simulated parts read a few per cent off their nominal 256 and 14.375 (scale errors §2.1 removes).
        let figure = |after: &str| -> f64 {
            let rest = &note[note.find(after).unwrap() + after.len()..];
            rest.split_whitespace().next().unwrap().parse().unwrap()
        };
        assert!(
            (240.0..275.0).contains(&figure("1 g reads about ")),
            "{note}"
        );
        assert!(
            (13.5..15.5).contains(&figure("1 deg/s reads about ")),
            "{note}"
        );
        // The same walk, in SI units with the SI calibration and in counts with the counts one.
        let sim = simulate(&scene, seed).unwrap();
        let walk_counts = in_counts(&sim.recording, "walk.csv");
        let run = |rec: &Recording, cal: &CalibrationFile| {
            let samples = calibrate_and_average(rec, Some(cal)).unwrap();
            let t =
                footpath::estimator::track(&samples, rec.proximity.as_ref(), &settings).unwrap();
            footpath::eval::experiments::evaluate(&scene, seed, "IMU", &sim, &t).unwrap()
        };
        let (a, b) = (run(&sim.recording, &si.file), run(&walk_counts, &file));
        eprintln!(
            "seed {seed}: cumulative error {:.2} m (SI) vs {:.2} m (counts); misclosure {:.3} vs {:.3} m",
            a.errors.cumulative_m, b.errors.cumulative_m, a.misclosure.horizontal_m, b.misclosure.horizontal_m
        );
        assert_eq!(
            a.errors.absolute_m.len(),
            b.errors.absolute_m.len(),
            "the same steps"
        );
        assert!(b.errors.cumulative_m <= 1.25 * a.errors.cumulative_m + 0.5);
        assert!(b.misclosure.horizontal_m <= 1.25 * a.misclosure.horizontal_m + 0.1);
    }
}

#[test]
fn counts_without_a_calibration_for_counts_are_refused_with_what_to_do() {
    let scene = scene();
    let sim = simulate(&scene, 1).unwrap();
    let walk = in_counts(&sim.recording, "walk.csv");
    let e = calibrate_and_average(&walk, None).unwrap_err().to_string();
    assert!(
        e.contains("accelerometer and gyroscope are in counts"),
        "{e}"
    );
    assert!(e.contains("footpath calibrate"), "{e}");
    // A calibration solved in SI units does not apply to counts, nor one for counts to SI units.
    let session =
        simulate_calibration_session(&CalibrationSessionSettings::default(), &scene.sensors, 1)
            .unwrap();
    let si = calibrate_session(&session.recording, &CalibrationSettings::default()).unwrap();
    let e = calibrate_and_average(&walk, Some(&si.file))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("takes the accelerometer in SI units, and the recording gives it in counts"),
        "{e}"
    );
    let counts = calibrate_session(
        &in_counts(&session.recording, "s.csv"),
        &CalibrationSettings::default(),
    )
    .unwrap();
    let e = calibrate_and_average(&sim.recording, Some(&counts.file))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("takes the accelerometer in counts, and the recording gives it in SI units"),
        "{e}"
    );
    // A unit the calibration file does not know is named.
    let mut bad = serde_json::to_value(&counts.file).unwrap();
    bad["units"]["gyro"] = "lsb".into();
    let e = CalibrationFile::from_json("c.json", &bad.to_string())
        .unwrap_err()
        .to_string();
    assert!(e.contains("calibration.units.gyro"), "{e}");
}

#[test]
fn a_column_map_and_a_header_take_counts() {
    let csv =
        "t (s),acc_x (counts),acc_y (counts),acc_z (counts),gyr_x (lsb),gyr_y (lsb),gyr_z (lsb)\n\
               0.00,1,2,256,3,4,5\n0.01,1,2,255,3,4,6\n0.02,0,2,256,3,4,5\n";
    let (rec, report) = import_csv("board.csv", csv.as_bytes(), None).unwrap();
    assert_eq!(
        rec.raw_counts(),
        RawCounts {
            accel: true,
            gyro: true
        }
    );
    assert_eq!(
        rec.imus[0].accel_in_body_mps2[0],
        [1.0, 2.0, 256.0],
        "kept as read"
    );
    assert!(
        report.warnings.iter().all(|w| !w.contains("at rest")),
        "{:?}",
        report.warnings
    );
}

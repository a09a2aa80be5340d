//! Files in the layouts people have open without a column map, with the right units: the fixtures in
//! `tests/fixtures/formats` (excerpts of the MIT-licensed recordings in `../shared/data`, see its README), and
//! every gdins and gaitmap recording of `../shared/data`, which must track exactly as with their column maps.
#![cfg(not(target_arch = "wasm32"))]
#[path = "common/recordings.rs"]
mod recordings;

use footpath::recording::{import_csv, ColumnMap, ImportReport, Recording, TimeSource};
use std::path::PathBuf;

fn fixture(name: &str) -> (String, Vec<u8>) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/formats")
        .join(name);
    (name.to_string(), std::fs::read(&p).unwrap())
}

fn open(name: &str, map: Option<&ColumnMap>) -> (Recording, ImportReport) {
    let (file, bytes) = fixture(name);
    import_csv(&file, &bytes, map).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The accelerometer and gyroscope units of IMU 0 in the map the file was read with.
fn units(report: &ImportReport) -> (String, String) {
    let imu = &report.column_map.as_ref().unwrap().imus[0];
    (imu.accel_unit.clone(), imu.gyro_unit.clone())
}

/// Mean |a| over the first 100 samples, m/s² (the fixtures start at rest or walking: about 1 g either way).
fn mean_accel_mps2(rec: &Recording) -> f64 {
    let a = &rec.imus[0].accel_in_body_mps2[..100];
    a.iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .sum::<f64>()
        / 100.0
}

fn rate_only(hz: f64) -> ColumnMap {
    serde_json::from_str(&format!(r#"{{"time": {{"sample_rate_hz": {hz}}}}}"#)).unwrap()
}

#[test]
fn sensorconnect_without_units_reads_g_and_rad_per_s() {
    let (rec, report) = open("sensorconnect.csv", None);
    assert_eq!(units(&report), ("g".into(), "rad/s".into()));
    assert!((mean_accel_mps2(&rec) - 9.81).abs() < 1.0);
    assert!(
        report
            .notes
            .iter()
            .any(|n| n.contains("gyroscope") && n.contains("read as rad/s")),
        "{:?}",
        report.notes
    );
    // `Time` without a unit: its steps of 5 ms are seconds.
    assert!(report
        .notes
        .iter()
        .any(|n| n.contains("time `Time` read as s")));
    assert!((1.0 / rec.median_dt_s() - 200.0).abs() < 5.0);
}

#[test]
fn gaitmap_reads_one_foot_in_m_per_s2_and_deg_per_s_once_given_its_rate() {
    let (file, bytes) = fixture("gaitmap.csv");
    let e = import_csv(&file, &bytes, None).unwrap_err().to_string();
    assert!(
        e.contains("no time column") && e.contains("`sensor/axis` counts samples"),
        "{e}"
    );
    assert!(e.contains("--sample-rate-hz"), "{e}");
    let (rec, report) = open("gaitmap.csv", Some(&rate_only(204.8)));
    assert_eq!(units(&report), ("m/s^2".into(), "deg/s".into()));
    assert_eq!(rec.imus.len(), 1, "two feet are not two IMUs of one shoe");
    let map = report.column_map.as_ref().unwrap();
    assert!(format!("{:?}", map.imus[0].accel[0]).contains("left_sensor/acc_x"));
    assert!(report.notes.iter().any(|n| n.contains("one IMU per foot")));
    assert!((mean_accel_mps2(&rec) - 9.81).abs() < 1.0);
}

#[test]
fn imucal_and_ximu_ask_for_the_rate_and_then_open() {
    let (rec, report) = open("imucal.csv", Some(&rate_only(102.4)));
    assert_eq!(units(&report), ("m/s^2".into(), "deg/s".into()));
    assert!((mean_accel_mps2(&rec) - 9.81).abs() < 1.0);
    let (file, bytes) = fixture("ximu.csv");
    let e = import_csv(&file, &bytes, None).unwrap_err().to_string();
    assert!(e.contains("`Packet number` counts samples"), "{e}");
    let (rec, report) = open("ximu.csv", Some(&rate_only(400.0)));
    assert_eq!(units(&report), ("g".into(), "deg/s".into()));
    assert!(report.notes.is_empty(), "the header gives every unit");
    assert!((mean_accel_mps2(&rec) - 9.81).abs() < 1.0);
}

#[test]
fn files_whose_headers_give_units_open_as_before() {
    for (name, accel, gyro) in [("pyshoe.csv", "m/s^2", "rad/s"), ("xio.csv", "g", "deg/s")] {
        let (rec, report) = open(name, None);
        assert_eq!(units(&report), (accel.into(), gyro.into()), "{name}");
        assert!(report.notes.is_empty(), "{name}: {:?}", report.notes);
        assert!((mean_accel_mps2(&rec) - 9.81).abs() < 1.5, "{name}");
    }
}

#[test]
fn a_partial_map_overrides_only_what_it_names() {
    // The time unit given, the IMU columns still recognised and their units inferred.
    let map: ColumnMap =
        serde_json::from_str(r#"{"time": {"column": "Time", "unit": "s"}}"#).unwrap();
    let (_, report) = open("sensorconnect.csv", Some(&map));
    assert_eq!(units(&report), ("g".into(), "rad/s".into()));
    assert!(!report.notes.iter().any(|n| n.contains("time `Time`")));
    assert!(matches!(
        report.column_map.unwrap().time,
        Some(TimeSource::Column { .. })
    ));
}

#[test]
fn shared_recordings_track_the_same_without_their_column_maps() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let settings = footpath::estimator::TrackerSettings::default();
    let gdins = d.join("gdins-footprints");
    let mut n = 0;
    for entry in std::fs::read_dir(&gdins).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let is_walk = name.starts_with("SensorConnectData_")
            && name.trim_end_matches(".csv").split('_').count() == 2;
        if !is_walk {
            continue;
        }
        let with_map = recordings::run(
            &p,
            Some(&recordings::column_map("gdins-sensorconnect.json")),
            &settings,
        );
        let without = recordings::run(&p, None, &settings);
        assert_eq!(with_map.pos_in_nav_m, without.pos_in_nav_m, "{name}");
        n += 1;
    }
    assert!(n >= 6, "gdins walks found: {n}");
    let imu = d.join("gaitmap-example/imu_sample.csv");
    let with_map = recordings::run(
        &imu,
        Some(&recordings::column_map("gaitmap-left.json")),
        &settings,
    );
    let without = recordings::run(&imu, Some(&rate_only(204.8)), &settings);
    assert_eq!(with_map.pos_in_nav_m, without.pos_in_nav_m, "gaitmap left");
}

/// The accelerometer and gyroscope of one walk saved to two files (phone apps), merged onto the accelerometer's
/// clock: the same walk as the file they were made from (`pyshoe.csv`, its gyroscope at half the rate).
fn separate(dir: &str, accel: &str, gyro: &str) -> (Recording, ImportReport) {
    let (a, ab) = fixture(&format!("{dir}/{accel}"));
    let (g, gb) = fixture(&format!("{dir}/{gyro}"));
    footpath::recording::separate_sensors::import_separate(&a, &ab, &g, &gb)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
}

#[test]
fn phone_apps_separate_files_merge_onto_one_clock() {
    let (whole, _) = open("pyshoe.csv", None);
    for (dir, accel, gyro, from_row) in [
        ("sensor-logger", "TotalAcceleration.csv", "Gyroscope.csv", 0),
        ("phyphox", "Accelerometer.csv", "Gyroscope.csv", 1),
    ] {
        let (rec, report) = separate(dir, accel, gyro);
        // The accelerometer's samples within the gyroscope's span, in m/s²; the gyroscope in rad/s.
        let first = whole
            .time_s
            .iter()
            .position(|t| *t >= rec.time_s[0])
            .unwrap();
        assert_eq!(first, from_row, "{dir}");
        assert_eq!(rec.time_s, whole.time_s[first..first + rec.len()], "{dir}");
        assert_eq!(
            rec.imus[0].accel_in_body_mps2,
            whole.imus[0].accel_in_body_mps2[first..first + rec.len()],
            "{dir}"
        );
        // Where the gyroscope has a sample, the merged value is that sample.
        for k in (0..rec.len()).step_by(2) {
            let g = rec.imus[0].gyro_in_body_radps[k];
            let w = whole.imus[0].gyro_in_body_radps[first + k];
            assert!(
                (0..3).all(|i| (g[i] - w[i]).abs() < 1e-12),
                "{dir} sample {k}: {g:?} vs {w:?}"
            );
        }
        assert!(
            report
                .notes
                .iter()
                .any(|n| n.contains("interpolated onto the accelerometer's clock")),
            "{dir}: {:?}",
            report.notes
        );
        // Sensor Logger's header has no units: read off the data.
        if dir == "sensor-logger" {
            assert!(
                report.notes.iter().any(|n| n.contains("read as m/s^2")),
                "{:?}",
                report.notes
            );
            assert!(
                report.notes.iter().any(|n| n.contains("read as rad/s")),
                "{:?}",
                report.notes
            );
        }
        let settings = footpath::estimator::TrackerSettings::default();
        let track = |r: &Recording| {
            let samples = footpath::calibration::calibrate_and_average(r, None).unwrap();
            footpath::estimator::track(&samples, None, &settings).unwrap()
        };
        let (a, b) = (track(&rec), track(&whole));
        let end = |t: &footpath::estimator::Trajectory| *t.pos_in_nav_m.last().unwrap();
        let (ea, eb) = (end(&a), end(&b));
        let d = ((ea[0] - eb[0]).powi(2) + (ea[1] - eb[1]).powi(2)).sqrt();
        assert!(d < 0.05, "{dir}: ends {d:.3} m from the whole file's end");
    }
}

#[test]
fn separate_files_that_do_not_fit_are_refused_by_name() {
    let (a, ab) = fixture("phyphox/Accelerometer.csv");
    let linear = String::from_utf8(ab.clone())
        .unwrap()
        .replace("Acceleration x", "Linear Acceleration x");
    let (g, gb) = fixture("phyphox/Gyroscope.csv");
    let import = footpath::recording::separate_sensors::import_separate;
    let e = import(&a, linear.as_bytes(), &g, &gb)
        .unwrap_err()
        .to_string();
    assert!(e.contains("gravity taken out"), "{e}");
    // Sensor Logger's Accelerometer.csv: gravity taken out, told by its name.
    let (sl, slb) = fixture("sensor-logger/TotalAcceleration.csv");
    let (sg, sgb) = fixture("sensor-logger/Gyroscope.csv");
    let e = import("sensor-logger/Accelerometer.csv", &slb, &sg, &sgb)
        .unwrap_err()
        .to_string();
    assert!(e.contains("TotalAcceleration.csv"), "{e}");
    assert!(import(&sl, &slb, &sg, &sgb).is_ok());
    // A gyroscope from another time: no overlap.
    let later = String::from_utf8(gb)
        .unwrap()
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return l.to_string();
            }
            let (t, rest) = l.split_once(',').unwrap();
            format!("{},{rest}", t.parse::<f64>().unwrap() + 1000.0)
        })
        .collect::<Vec<_>>()
        .join("\n");
    let e = import(&a, &ab, &g, later.as_bytes())
        .unwrap_err()
        .to_string();
    assert!(e.contains("do not overlap"), "{e}");
    let e = import(
        "TotalAcceleration.csv",
        b"time,seconds_elapsed,z,y,x\n1,0,0,0,x\n",
        &g,
        b"",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(":2:") && e.contains("`x`: expected a number"),
        "{e}"
    );
}

//! Import: header recognition, column maps, and every kind of bad input named by file, line and column.
#![cfg(not(target_arch = "wasm32"))]
use footpath::recording::{import_csv, write_footpath_csv, ColumnMap};
use footpath::Error;

const HEADER: &str = "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),\
Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)";

fn rows(n: usize) -> String {
    let mut s = String::from(HEADER);
    s.push('\n');
    for i in 0..n {
        s.push_str(&format!("{},1,2,3,0,0,1\n", i as f64 * 0.01));
    }
    s
}

fn err(text: &str) -> String {
    match import_csv("walk.csv", text.as_bytes(), None) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("expected an error"),
    }
}

#[test]
fn units_in_headers_are_recognised_and_converted() {
    let (rec, report) = import_csv("walk.csv", rows(5).as_bytes(), None).unwrap();
    assert_eq!(rec.len(), 5);
    assert_eq!(report.samples, 5);
    let a = rec.imus[0].accel_in_body_mps2[0];
    assert!((a[2] - 9.80665).abs() < 1e-12);
    let g = rec.imus[0].gyro_in_body_radps[0];
    assert!((g[0] - 1f64.to_radians()).abs() < 1e-15);
    let ms = rows(3).replace("Time (s)", "Time (ms)");
    let (rec, _) = import_csv("walk.csv", ms.as_bytes(), None).unwrap();
    assert!((rec.time_s[1] - 0.01e-3).abs() < 1e-15);
}

#[test]
fn bad_number_names_line_and_column() {
    let text = rows(5).replace("\n0.02,1,", "\n0.02,x1,");
    assert_eq!(
        err(&text),
        "walk.csv:4:2: `Gyroscope X (deg/s)`: expected a number, found `x1`"
    );
}

#[test]
fn nan_is_an_error_with_position() {
    let text = rows(5).replace("\n0.03,1,2,3,0,0,1", "\n0.03,1,2,3,NaN,0,1");
    assert_eq!(
        err(&text),
        "walk.csv:5:5: `Accelerometer X (g)` is NaN, not a finite number"
    );
}

#[test]
fn time_going_backwards_is_an_error() {
    let text = rows(5).replace("\n0.03,", "\n0.005,");
    let e = err(&text);
    assert!(
        e.starts_with("walk.csv:5:1: time goes backwards: 0.005 s after 0.02 s on line 4"),
        "{e}"
    );
}

#[test]
fn duplicate_rows_blank_lines_and_a_truncated_last_line_are_handled_and_reported() {
    let mut text = rows(6).replace(
        "\n0.02,1,2,3,0,0,1\n",
        "\n0.02,1,2,3,0,0,1\n0.02,1,2,3,0,0,1\n\n",
    );
    text.push_str("0.06,1,2");
    let (rec, report) = import_csv("walk.csv", text.as_bytes(), None).unwrap();
    assert_eq!(rec.len(), 6);
    assert_eq!(report.duplicate_rows_dropped, 1);
    assert!(report.truncated_last_line);
    assert!(
        report
            .warnings
            .iter()
            .any(|w| w.contains("walk.csv:10: last line has 3 of 7 fields")),
        "{:?}",
        report.warnings
    );
}

#[test]
fn short_line_in_the_middle_is_an_error() {
    let text = rows(5).replace("\n0.02,1,2,3,0,0,1", "\n0.02,1,2");
    assert_eq!(
        err(&text),
        "walk.csv:4:4: line has 3 fields, the header has 7"
    );
}

#[test]
fn gaps_are_reported() {
    let text = rows(20)
        .replace("\n0.1,", "\n0.5,")
        .replace("\n0.11,", "\n0.51,");
    let text = (12..20).fold(text, |t, i| {
        t.replace(
            &format!("\n{},", i as f64 * 0.01),
            &format!("\n{},", 0.4 + i as f64 * 0.01),
        )
    });
    let (_, report) = import_csv("walk.csv", text.as_bytes(), None).unwrap();
    assert_eq!(report.gaps.len(), 1);
    assert_eq!(report.gaps[0].line, 12);
}

#[test]
fn missing_units_and_columns_say_what_to_do() {
    let e = err("sample,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,1\n");
    assert!(e.contains("no time column"), "{e}");
    // Units the header lacks are read off the data, and said; where the data fits no unit, that is an error.
    let text =
        "Time (s),acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n0,0,0,9.8,0.5,0,0\n0.01,0,0,9.8,0.6,0,0\n";
    let (rec, report) = import_csv("walk.csv", text.as_bytes(), None).unwrap();
    assert_eq!(rec.imus[0].accel_in_body_mps2[0], [0.0, 0.0, 9.8]);
    assert!(report.notes[0].contains("accelerometer `acc_x`… read as m/s^2"));
    assert!(report.notes[1].contains("gyroscope `gyr_x`… read as deg/s, a weak guess"));
    let e =
        err("Time (s),acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n0,0,0,256,0,0,0\n0.01,0,0,256,0,0,0\n");
    assert!(
        e.contains("cannot tell the accelerometer's unit") && e.contains("--columns"),
        "{e}"
    );
    assert!(err("").contains("empty"));
    assert!(err("1,2,3\n4,5,6\n").contains("numbers, not column names"));
}

#[test]
fn explicit_column_map_with_two_header_rows_and_a_sample_rate() {
    let text = "sensor,left,right,left,right,left,right,left,right,left,right,left,right\n\
                axis,acc_x,acc_x,acc_y,acc_y,acc_z,acc_z,gyr_x,gyr_x,gyr_y,gyr_y,gyr_z,gyr_z\n\
                0,1,2,3,4,5,6,7,8,9,10,11,12\n1,1,2,3,4,5,6,7,8,9,10,11,12\n";
    let map: ColumnMap = serde_json::from_str(
        r#"{"time":{"sample_rate_hz":200},"imus":[{"accel":["right/acc_x","right/acc_y","right/acc_z"],
        "accel_unit":"m/s^2","gyro":["right/gyr_x","right/gyr_y","right/gyr_z"],"gyro_unit":"rad/s"}]}"#,
    )
    .unwrap();
    let (rec, report) = import_csv("gm.csv", text.as_bytes(), Some(&map)).unwrap();
    assert_eq!(report.header[1], "left/acc_x");
    assert_eq!(rec.time_s, vec![0.0, 0.005]);
    assert_eq!(rec.imus[0].accel_in_body_mps2[0], [2.0, 4.0, 6.0]);
    assert_eq!(rec.imus[0].gyro_in_body_radps[0], [8.0, 10.0, 12.0]);
    let mut bad = map.clone();
    bad.imus[0].gyro_unit = "furlongs".into();
    let e = import_csv("gm.csv", text.as_bytes(), Some(&bad)).unwrap_err();
    assert!(matches!(e, Error::Setting { .. }));
    assert!(e.to_string().contains("unknown unit `furlongs`"), "{e}");
    bad = map;
    bad.imus[0].accel[0] = footpath::recording::ColumnRef::Name("nope".into());
    assert!(import_csv("gm.csv", text.as_bytes(), Some(&bad))
        .unwrap_err()
        .to_string()
        .contains("no column named `nope`"));
}

#[test]
fn footpath_format_round_trips_bit_for_bit() {
    let demo = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../www/demo/short_walk.csv"
    ))
    .unwrap();
    let (mut rec, _) = import_csv("demo", &demo, None).unwrap();
    rec.metadata.insert("device".into(), "x-io NGIMU".into());
    rec.ultrasound.push(footpath::recording::UltrasoundFrame {
        time_s: rec.time_s[10] + 1e-4,
        transmitter: 1,
        tof_us: vec![Some(1234.5), None, Some(99.0)],
    });
    let text = write_footpath_csv(&rec);
    assert!(text.starts_with(
        "# footpath-recording: 1\n# device: x-io NGIMU\ntime (s),imu0 accel x (m/s^2)"
    ));
    let (back, report) = import_csv("fp.csv", text.as_bytes(), None).unwrap();
    assert_eq!(report.duplicate_rows_dropped, 0);
    assert_eq!(
        back.metadata.get("footpath-recording").map(String::as_str),
        Some("1")
    );
    rec.metadata.insert("footpath-recording".into(), "1".into());
    assert_eq!(back.metadata, rec.metadata);
    assert!(back.time_s == rec.time_s, "times differ");
    assert!(back.imus == rec.imus, "IMU samples differ");
    assert!(
        back.ultrasound == rec.ultrasound,
        "ultrasound frames differ"
    );
}

#[test]
fn spaces_around_fields_and_whitespace_only_lines_are_ignored() {
    let spaced = rows(5)
        .replace(',', " , ")
        .replace("\n0.02 ", "\n  \t \n0.02 ")
        .replace("Time (s)", " Time (s)");
    let (rec, report) = import_csv("walk.csv", spaced.as_bytes(), None).unwrap();
    let (plain, _) = import_csv("walk.csv", rows(5).as_bytes(), None).unwrap();
    assert_eq!(rec.time_s, plain.time_s);
    assert_eq!(rec.imus, plain.imus);
    assert_eq!(report.blank_lines, 1);
    // A space-only number is empty, and named as such.
    let text = rows(5).replace("\n0.02,1,", "\n0.02,  ,");
    assert_eq!(err(&text), "walk.csv:4:2: `Gyroscope X (deg/s)` is empty");
}

#[test]
fn two_columns_of_one_name_and_fields_past_the_header_are_errors() {
    use footpath::recording::import_csv;
    let head =
        "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),\
                Accelerometer Y (g),Accelerometer Z (g)";
    let dup = format!("{head},Accelerometer X (g)\n0,1,2,3,0,0,1,5\n0.1,1,2,3,0,0,1,5\n");
    let e = import_csv("dup.csv", dup.as_bytes(), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("dup.csv:1:8:") && e.contains("twice (columns 5 and 8)"),
        "{e}"
    );
    let extra = format!("{head}\n0,1,2,3,0,0,1\n0.1,1,2,3,0,0,1,5,5\n0.2,1,2,3,0,0,1\n");
    let e = import_csv("extra.csv", extra.as_bytes(), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("extra.csv:3:8:") && e.contains("9 fields, the header names 7"),
        "{e}"
    );
    // A trailing delimiter (an empty last field) is fine.
    let trailing = format!("{head},\n0,1,2,3,0,0,1,\n0.1,1,2,3,0,0,1,\n");
    assert!(import_csv("trailing.csv", trailing.as_bytes(), None).is_ok());
}

/// A still start of `n` rows at 100 Hz: `accel_z` along z, `gyro` on each axis, times in seconds.
fn still_rows(n: usize, accel_z: f64, gyro: f64) -> String {
    (0..n)
        .map(|k| {
            let wobble = 1e-3 * ((k % 5) as f64 - 2.0);
            format!(
                "{},{gyro},{gyro},{gyro},0,0,{}\n",
                k as f64 * 0.01,
                accel_z * (1.0 + wobble)
            )
        })
        .collect()
}

#[test]
fn implausible_units_are_warned_with_the_unit_that_fits() {
    use footpath::recording::import_csv;
    let warnings = |header: &str, rows: String| {
        let text = format!("{header}\n{rows}");
        let (_, report) = import_csv("u.csv", text.as_bytes(), None).unwrap();
        report.warnings.join("\n")
    };
    let head = |a: &str, g: &str, t: &str| {
        format!(
            "Time ({t}),Gyroscope X ({g}),Gyroscope Y ({g}),Gyroscope Z ({g}),Accelerometer X ({a}),\
             Accelerometer Y ({a}),Accelerometer Z ({a})"
        )
    };
    // Declared g, written in m/s²: 9.81 g at rest.
    let w = warnings(&head("g", "deg/s", "s"), still_rows(200, 9.81, 0.1));
    assert!(w.contains("that is 1 g in m/s²"), "{w}");
    // Declared m/s², written in g.
    let w = warnings(&head("m/s^2", "deg/s", "s"), still_rows(200, 1.0, 0.1));
    assert!(w.contains("that is 1 g in g"), "{w}");
    // Declared rad/s, written in deg/s: a still gyro's 0.5 deg/s read as 0.5 rad/s on each axis.
    let w = warnings(&head("g", "rad/s", "s"), still_rows(200, 1.0, 0.5));
    assert!(w.contains("Is the unit deg/s?"), "{w}");
    // Declared ms, written in s: 100 kHz.
    let w = warnings(&head("g", "deg/s", "ms"), still_rows(200, 1.0, 0.1));
    assert!(
        w.contains("beyond any IMU's rate: is the unit of `Time (ms)` right?"),
        "{w}"
    );
    // Values of 1e30.
    let mut rows = still_rows(200, 1.0, 0.1);
    rows.push_str("2.0,1e30,0,0,0,0,1\n");
    let w = warnings(&head("g", "deg/s", "s"), rows);
    assert!(
        w.contains("u.csv:202: 1 samples beyond any IMU's range"),
        "{w}"
    );
    // The plausible file says nothing.
    assert_eq!(
        warnings(&head("g", "deg/s", "s"), still_rows(200, 1.0, 0.1)),
        ""
    );
}

#[test]
fn a_misspelt_column_map_field_a_newer_format_and_a_foreign_calibration_are_errors() {
    use footpath::calibration::{calibrate_and_average, CalibrationFile, ImuCalibration};
    // A typo in a column map names the fields there are.
    let typo = r#"{"time":{"column":"Time","unit":"s"},"imus":[{"acel":["a","b","c"],"accel_unit":"g","gyro":["d","e","f"],"gyro_unit":"rad/s"}]}"#;
    let e = serde_json::from_str::<ColumnMap>(typo)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown field `acel`, expected one of `accel`"),
        "{e}"
    );
    let time = r#"{"time":{"column":"Time","unit":"s","units":"s"},"imus":[]}"#;
    let e = serde_json::from_str::<ColumnMap>(time)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `units`"), "{e}");
    let rate = r#"{"time":{"sample_rate_hz":100},"imus":[]}"#;
    assert!(serde_json::from_str::<ColumnMap>(rate).is_ok());
    // A Footpath recording of format version 99.
    let rec = footpath::recording::import_csv("a.csv", rows(20).as_bytes(), None)
        .unwrap()
        .0;
    let v99 =
        write_footpath_csv(&rec).replace("# footpath-recording: 1", "# footpath-recording: 99");
    let e = err_of(import_csv("v99.csv", v99.as_bytes(), None));
    assert!(
        e.contains("v99.csv: `# footpath-recording: 99`: this reader reads format version 1"),
        "{e}"
    );
    // A calibration for IMU 5 on a one-IMU recording.
    let mut cal = ImuCalibration::identity(5);
    cal.imu = 5;
    let file = CalibrationFile {
        version: footpath::calibration::CALIBRATION_VERSION,
        device: String::new(),
        date: String::new(),
        units: Default::default(),
        imus: vec![cal],
    };
    let e = calibrate_and_average(&rec, Some(&file))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("calibration.imus")
            && e.contains("calibrates IMU 5, and the recording has 1 IMU"),
        "{e}"
    );
    // A board's two-IMU calibration applies to a one-IMU recording's IMU 0.
    let mut two = file.clone();
    two.imus = vec![ImuCalibration::identity(0), ImuCalibration::identity(1)];
    assert!(calibrate_and_average(&rec, Some(&two)).is_ok());
    // An all-zero accelerometer is named.
    let zeros =
        "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),\
                 Accelerometer Y (g),Accelerometer Z (g)\n"
            .to_string()
            + &(0..50)
                .map(|k| format!("{},0,0,0,0,0,0\n", k as f64 * 0.01))
                .collect::<String>();
    let (_, report) = import_csv("zeros.csv", zeros.as_bytes(), None).unwrap();
    assert!(
        report
            .warnings
            .iter()
            .any(|w| w.contains("the accelerometer reads 0")),
        "{:?}",
        report.warnings
    );
}

fn err_of<T>(r: footpath::Result<T>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

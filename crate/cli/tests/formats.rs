//! `footpath track` on files without units or a time column: the units it inferred are notes on standard
//! error, a file without a time column asks for `--sample-rate-hz`, and the flag opens it.
use std::path::PathBuf;
use std::process::Command;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/formats")
        .join(name)
}

fn track(args: &[&str]) -> (bool, String, String) {
    footpath(&[&["track"], args].concat())
}

#[test]
fn inferred_units_are_notes_and_a_missing_time_asks_for_the_rate() {
    let file = fixture("sensorconnect.csv");
    let (ok, stdout, stderr) = track(&[file.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("samples       1000"), "{stdout}");
    assert!(
        stderr.contains("note: gyroscope `inertial-6253.76535:scaledGyroX`… read as rad/s"),
        "{stderr}"
    );

    let file = fixture("gaitmap.csv");
    let (ok, _, stderr) = track(&[file.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        stderr.contains("no time column (`sensor/axis` counts samples)")
            && stderr.contains("--sample-rate-hz"),
        "{stderr}"
    );
    let (ok, stdout, stderr) = track(&[file.to_str().unwrap(), "--sample-rate-hz", "204.8"]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("(204.8 Hz)"), "{stdout}");
    assert!(stderr.contains("note: the file holds one IMU per foot"));

    let (ok, _, stderr) = track(&[file.to_str().unwrap(), "--sample-rate-hz=-3"]);
    assert!(
        !ok && stderr.contains("--sample-rate-hz: must be a positive number of Hz"),
        "{stderr}"
    );
    let (ok, _, stderr) = track(&[
        file.to_str().unwrap(),
        "--sample-rate-hz",
        "100",
        "--columns",
        r#"{"time": {"sample_rate_hz": 204.8}}"#,
    ]);
    assert!(!ok && stderr.contains("already gives the time"), "{stderr}");
}

#[test]
fn a_phone_apps_two_files_track_as_one_recording() {
    let accel = fixture("sensor-logger/TotalAcceleration.csv");
    let gyro = fixture("sensor-logger/Gyroscope.csv");
    let (ok, stdout, stderr) = track(&[accel.to_str().unwrap(), "--gyro", gyro.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("samples       999"), "{stdout}");
    assert!(
        stderr.contains("interpolated onto the accelerometer's clock"),
        "{stderr}"
    );
    let (ok, _, stderr) = track(&[
        accel.to_str().unwrap(),
        "--gyro",
        gyro.to_str().unwrap(),
        "--sample-rate-hz",
        "100",
    ]);
    assert!(!ok && stderr.contains("--gyro"), "{stderr}");
}

#[test]
fn a_phone_apps_two_files_convert_to_one_recording() {
    let accel = fixture("sensor-logger/TotalAcceleration.csv");
    let gyro = fixture("sensor-logger/Gyroscope.csv");
    let out = std::env::temp_dir().join(format!("footpath-merged-{}.csv", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_footpath"))
        .args([
            "convert",
            accel.to_str().unwrap(),
            "--gyro",
            gyro.to_str().unwrap(),
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    // The merged recording tracks as the two files do.
    let (ok, stdout, stderr) = track(&[out.to_str().unwrap()]);
    assert!(
        ok && stdout.contains("samples       999"),
        "{stdout}{stderr}"
    );
    std::fs::remove_file(&out).unwrap();
}

fn footpath(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_footpath"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_session_in_counts_calibrates_and_a_walk_in_counts_needs_it() {
    let dir = std::env::temp_dir().join(format!("footpath-counts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (session, cal) = (dir.join("session.csv"), dir.join("cal.json"));
    let (session, cal) = (session.to_str().unwrap(), cal.to_str().unwrap());
    let (ok, stdout, stderr) = footpath(&["simulate-session", "--counts", "--out", session]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("in counts (256 per g"), "{stdout}");
    assert!(std::fs::read_to_string(session)
        .unwrap()
        .contains("imu0 gyro x (counts)"));
    // Tracked without a calibration: refused, naming the command that makes one.
    let (ok, _, stderr) = footpath(&["track", session]);
    assert!(!ok);
    assert!(
        stderr.contains("are in counts") && stderr.contains("footpath calibrate"),
        "{stderr}"
    );
    let (ok, stdout, stderr) = footpath(&["calibrate", session, "--out", cal]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("1 g reads about 25") && stdout.contains("1 deg/s reads about 14."),
        "{stdout}"
    );
    assert!(std::fs::read_to_string(cal)
        .unwrap()
        .contains("\"accel\": \"counts\""));
    let (ok, stdout, stderr) = footpath(&["track", session, "--calibration", cal]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("steps"), "{stdout}");
    // convert keeps counts as counts, marked; with the calibration it writes SI units, which track the same.
    let (counts_out, si_out) = (dir.join("c.csv"), dir.join("si.csv"));
    let (counts_out, si_out) = (counts_out.to_str().unwrap(), si_out.to_str().unwrap());
    let (ok, _, stderr) = footpath(&["convert", session, "--out", counts_out]);
    assert!(ok, "{stderr}");
    let text = std::fs::read_to_string(counts_out).unwrap();
    assert!(text.contains("# raw_counts: accel, gyro") && text.contains("(counts)"));
    let (ok, _, stderr) = footpath(&["convert", session, "--calibration", cal, "--out", si_out]);
    assert!(ok, "{stderr}");
    let text = std::fs::read_to_string(si_out).unwrap();
    assert!(
        !text.contains("raw_counts")
            && text.contains("imu0 accel x (m/s^2)")
            && text.contains("# calibrated: with")
    );
    let line = |out: &str| {
        out.lines()
            .find(|l| l.starts_with("misclosure"))
            .unwrap_or("")
            .to_string()
    };
    let (ok, converted, stderr) = footpath(&["track", si_out]);
    assert!(ok, "{stderr}");
    assert_eq!(line(&converted), line(&stdout));
    // A calibration for counts on a file in SI units is refused, by convert as by track.
    let (ok, _, stderr) = footpath(&["convert", si_out, "--calibration", cal, "--out", counts_out]);
    assert!(
        !ok && stderr.contains("takes the accelerometer in counts"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

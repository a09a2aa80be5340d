//! The CLI in scripts: `--set key=value`, inline `--config`, `track --json`, `completions`.
use std::path::PathBuf;
use std::process::Command;

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/formats")
        .join(name)
        .display()
        .to_string()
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

fn summary_json(args: &[&str]) -> serde_json::Value {
    let file = fixture("sensorconnect.csv");
    let mut all = vec!["track", file.as_str(), "--json"];
    all.extend(args);
    let (ok, stdout, stderr) = footpath(&all);
    assert!(ok, "{stderr}");
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

#[test]
fn json_summary_is_one_object_with_the_notes() {
    let s = summary_json(&[]);
    assert_eq!(s["samples"], 1000);
    assert!((s["sample_rate_hz"].as_f64().unwrap() - 200.0).abs() < 1.0);
    assert!(s["distance_m"].as_f64().unwrap() > 0.0);
    assert!(s["misclosure"]["horizontal_m"].is_number());
    assert!(s["diagnostics"]["zupt_updates"].as_u64().unwrap() > 0);
    let notes: Vec<&str> = s["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        notes.iter().any(|n| n.contains("read as rad/s")),
        "{notes:?}"
    );
    // The trajectory on standard output and the JSON cannot share it.
    let file = fixture("sensorconnect.csv");
    let (ok, _, stderr) = footpath(&["track", &file, "--json", "--out", "/dev/stdout"]);
    assert!(!ok && stderr.contains("--json"), "{stderr}");
}

#[test]
fn set_and_inline_config_change_the_settings_as_a_file_would() {
    let plain = summary_json(&[]);
    // A fixed SHOE threshold far above any stance: fewer samples in stance than with the default.
    let set = summary_json(&[
        "--set",
        "stance.detector=shoe",
        "--set",
        "stance.shoe_threshold=1e9",
    ]);
    let inline = summary_json(&[
        "--config",
        r#"{"stance": {"detector": "shoe", "shoe_threshold": 1e9}}"#,
    ]);
    assert_eq!(set["diagnostics"], inline["diagnostics"]);
    assert_ne!(
        set["diagnostics"]["stance_samples"],
        plain["diagnostics"]["stance_samples"]
    );
    let file = fixture("sensorconnect.csv");
    let (ok, _, stderr) = footpath(&["track", &file, "--set", "stance.shoe_treshold=1"]);
    assert!(
        !ok && stderr.contains("did you mean `stance.shoe_threshold`?"),
        "{stderr}"
    );
    let (ok, _, stderr) = footpath(&["track", &file, "--set", "ekf.zupt_velocity_var_m2ps2=-1"]);
    assert!(
        !ok && stderr.contains("setting `ekf.zupt_velocity_var_m2ps2`: must be"),
        "{stderr}"
    );
    let (ok, _, stderr) = footpath(&["track", &file, "--config", "{\"ekf\": {"]);
    assert!(!ok && stderr.contains("--config"), "{stderr}");
}

#[test]
fn completions_cover_the_flags() {
    for shell in ["bash", "zsh", "fish"] {
        let (ok, stdout, stderr) = footpath(&["completions", shell]);
        assert!(ok, "{stderr}");
        assert!(
            stdout.contains("sample-rate-hz") && stdout.contains("imu-model"),
            "{shell}"
        );
    }
}

#[test]
fn strict_turns_warnings_into_exit_status_3() {
    let (clean, xio) = (fixture("pyshoe.csv"), fixture("xio.csv"));
    let status = |file: &str| {
        Command::new(env!("CARGO_BIN_EXE_footpath"))
            .args(["track", file, "--strict"])
            .output()
            .unwrap()
    };
    assert_eq!(status(&clean).status.code(), Some(0));
    let out = status(&xio);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("error: --strict:"));
    // Without --strict the same run succeeds, warnings and all.
    let (ok, _, stderr) = footpath(&["track", &xio]);
    assert!(ok && stderr.contains("warning:"), "{stderr}");
}

#[test]
fn archives_and_binary_files_are_named_not_printed() {
    let dir = std::env::temp_dir().join(format!("footpath-binary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes, says) in [
        ("walk.csv.gz", vec![0x1f, 0x8b, 8, 0, 0, 0], "gzip archive"),
        ("walk.xlsx", b"PK\x03\x04\x14\x00".to_vec(), "zip archive"),
        (
            "capture.csv",
            vec![0x7e, 0, 1, 0x9c, 2, 3, 0xff],
            "binary data",
        ),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, &bytes).unwrap();
        let (ok, _, stderr) = footpath(&["track", p.to_str().unwrap()]);
        assert!(!ok && stderr.contains(says), "{name}: {stderr}");
        assert!(
            !stderr.contains('\u{fffd}'),
            "{name}: raw bytes in {stderr}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

//! Bad input through the CLI (issue 26): a generated table of broken files, settings, maps, calibrations, plans
//! and flags. Each case states what it must get: an error (exit 1) whose message names the right place (file,
//! line and column; the setting's path; the flag) and leaves no output file, or a warning (exit 0, exit 3 under
//! `--strict`) that says what is wrong. Never a panic, a NaN in an output, or a silent success.
//! `cargo test --release -p footpath-cli --test bad_input -- --nocapture` prints the figures.
use std::path::{Path, PathBuf};
use std::process::Command;

const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../www/demo/short_walk.csv");
const CAPTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/fixtures/synthetic-capture.bin"
);
const HEADER: &str = "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)";

/// What a case must get.
#[derive(Clone)]
enum Expect {
    /// Exit 1; the message contains this place (`walk.csv:12:3`, `setting \`ekf.x\``, `--start`) and, when
    /// given, the second text.
    Error(String, Option<&'static str>),
    /// Exit 0 with a warning containing this text, and exit 3 under `--strict`.
    Warning(&'static str),
    /// A usage error from the argument parser: exit 2 (the convention), naming the flag.
    Usage(&'static str),
    /// Input that looks broken but is recovered whole: exit 0, standard output saying this.
    Recovered(&'static str),
}

struct Case {
    name: String,
    /// Files written into the case's folder before the run: name, bytes.
    files: Vec<(&'static str, Vec<u8>)>,
    /// The command line; `{dir}` is the case's folder.
    args: Vec<String>,
    expect: Expect,
}

fn err(place: impl Into<String>) -> Expect {
    Expect::Error(place.into(), None)
}

fn err_with(place: impl Into<String>, text: &'static str) -> Expect {
    Expect::Error(place.into(), Some(text))
}

fn demo_lines() -> Vec<String> {
    std::fs::read_to_string(DEMO)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// The demo with line `line` (1-based) replaced by `f(old)`.
fn demo_with(line: usize, f: impl Fn(&str) -> String) -> Vec<u8> {
    let mut lines = demo_lines();
    lines[line - 1] = f(&lines[line - 1]);
    (lines.join("\n") + "\n").into_bytes()
}

/// The demo with field `column` (1-based) of line `line` set to `value`.
fn field(line: usize, column: usize, value: &str) -> Vec<u8> {
    demo_with(line, |old| {
        let mut f: Vec<String> = old.split(',').map(str::to_string).collect();
        f[column - 1] = value.to_string();
        f.join(",")
    })
}

/// `n` rows at `rate_hz` of a still sensor (|a| = `accel_z` in the header's unit), then a few lines of walk.
fn still(header: &str, n: usize, rate_hz: f64, accel_z: f64, gyro: f64) -> Vec<u8> {
    let mut s = format!("{header}\n");
    for i in 0..n {
        let wobble = ((i * 7919) % 13) as f64 * 1e-4;
        s.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            i as f64 / rate_hz,
            gyro + wobble,
            -wobble,
            wobble,
            wobble,
            -wobble,
            accel_z + wobble
        ));
    }
    s.into_bytes()
}

/// Deterministic bytes with zeros among them, as a board's boot garbage.
fn noise(n: usize) -> Vec<u8> {
    let mut x: u64 = 88172645463325252;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect()
}

fn track(file: &str, extra: &[&str]) -> Vec<String> {
    let mut a = vec![
        "track".to_string(),
        format!("{{dir}}/{file}"),
        "--out".into(),
        "{dir}/out.csv".into(),
    ];
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// `footpath track walk.csv` through the particle filter on `{dir}/plan.json`, from `start`.
fn track_on_plan(start: &str) -> Vec<String> {
    track(
        "walk.csv",
        &[
            "--mode",
            "iup",
            "--map",
            "{dir}/plan.json",
            "--start",
            start,
        ],
    )
}

fn csv_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    // Every column of a row in the middle and of the last row, each with values that are not numbers.
    let garbage = [
        "abc", "NaN", "inf", "-inf", "1e999", "0x1F", "1.2.3", "--1", "", "1 2",
    ];
    for (line, tag) in [(500, "middle"), (9000, "late")] {
        for column in 1..=7 {
            for g in garbage {
                // An empty field or a number past f64 is not a number either.
                cases.push(Case {
                    name: format!("{tag} row, column {column}: `{g}`"),
                    files: vec![("walk.csv", field(line, column, g))],
                    args: track("walk.csv", &[]),
                    expect: err(format!("walk.csv:{line}:{column}")),
                });
            }
        }
    }
    let text = |s: &str| s.as_bytes().to_vec();
    let one = |name: &str, bytes: Vec<u8>, expect: Expect| Case {
        name: name.to_string(),
        files: vec![("walk.csv", bytes)],
        args: track("walk.csv", &[]),
        expect,
    };
    cases.extend([
        one("an empty file", vec![], err("walk.csv")),
        one(
            "a header alone",
            text(&format!("{HEADER}\n")),
            err("walk.csv"),
        ),
        one(
            "a header and one row",
            text(&format!("{HEADER}\n0,0,0,0,0,0,1\n")),
            err("walk.csv"),
        ),
        one("only blank lines", text("\n\n\n"), err("walk.csv")),
        one(
            "numbers without a header",
            text("0,1,2,3,4,5,6\n0.01,1,2,3,4,5,6\n"),
            err("walk.csv"),
        ),
        one(
            "a header naming a column twice",
            demo_with(1, |h| {
                h.replace("Gyroscope Y (deg/s)", "Gyroscope X (deg/s)")
            }),
            err("walk.csv:1"),
        ),
        one(
            "a row with more fields than the header",
            demo_with(300, |l| format!("{l},7")),
            err("walk.csv:300"),
        ),
        one(
            "a row with fewer fields",
            demo_with(300, |l| l.rsplit_once(',').unwrap().0.to_string()),
            err("walk.csv:300"),
        ),
        one(
            "time going backwards",
            field(400, 1, "0.5"),
            err("walk.csv:400"),
        ),
        one(
            "an unknown unit",
            demo_with(1, |h| h.replace("Time (s)", "Time (fortnights)")),
            err_with("walk.csv:1:1", "fortnights"),
        ),
        one(
            "an unknown accelerometer unit",
            demo_with(1, |h| h.replace("(g)", "(furlongs)")),
            err_with("walk.csv:1:5", "furlongs"),
        ),
        one(
            "accelerometer axes in two units",
            demo_with(1, |h| {
                h.replace("Accelerometer X (g)", "Accelerometer X (m/s^2)")
            }),
            err_with("walk.csv", "different units"),
        ),
        one(
            "no time column",
            demo_with(1, |h| h.replace("Time (s)", "Counter")),
            err("walk.csv"),
        ),
        one(
            "semicolons for commas",
            demo_lines().join("\n").replace(',', ";").into_bytes(),
            err("walk.csv"),
        ),
        one(
            "tabs for commas",
            demo_lines().join("\n").replace(',', "\t").into_bytes(),
            err("walk.csv"),
        ),
        one(
            "a decimal comma",
            demo_lines()
                .iter()
                .map(|l| l.replace(',', ";").replace('.', ","))
                .collect::<Vec<_>>()
                .join("\n")
                .into_bytes(),
            err("walk.csv"),
        ),
        one(
            "gzip",
            [0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3, 1, 2, 3].to_vec(),
            err_with("walk.csv", "gzip"),
        ),
        one(
            "zip",
            b"PK\x03\x04\x14\x00\x00\x00rest".to_vec(),
            err_with("walk.csv", "zip"),
        ),
        one(
            "a PDF",
            b"%PDF-1.7\n%binary\n".to_vec(),
            err_with("walk.csv", "PDF"),
        ),
        one(
            "a PNG",
            b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR".to_vec(),
            err_with("walk.csv", "image"),
        ),
        one(
            "random bytes",
            (0..4096u32)
                .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
                .collect(),
            err("walk.csv"),
        ),
        one(
            "NUL bytes in a row",
            demo_with(200, |l| format!("{l}\0\0")),
            err("walk.csv"),
        ),
        one(
            "a line of 2 MiB",
            demo_with(200, |_| "9".repeat(2 << 20)),
            err("walk.csv:200"),
        ),
        one(
            "a 50 MB header line",
            text(&format!("{}\n", "a,".repeat(25 << 20))),
            err("walk.csv:1"),
        ),
        one(
            "UTF-16",
            std::iter::once([0xff, 0xfe])
                .flatten()
                .chain(
                    format!("{HEADER}\n")
                        .encode_utf16()
                        .flat_map(|u| u.to_le_bytes()),
                )
                .collect(),
            err_with("walk.csv", "UTF-16"),
        ),
        one(
            "a newer Footpath format",
            text(&format!(
                "# footpath-recording: 99\n{}",
                std::fs::read_to_string(DEMO).unwrap()
            )),
            err_with("walk.csv", "99"),
        ),
        one(
            "a row of commas",
            demo_with(300, |_| ",,,,,,".into()),
            Expect::Warning("blank lines skipped"),
        ),
        // Garbage that parses: each a warning that names what is wrong.
        one(
            "accelerometer in m/s² labelled g",
            still(HEADER, 400, 100.0, 9.81, 0.0),
            Expect::Warning("m/s²"),
        ),
        one(
            "accelerometer in mg labelled g",
            still(HEADER, 400, 100.0, 1000.0, 0.0),
            Expect::Warning("mg"),
        ),
        one(
            "an all-zero recording",
            still(HEADER, 400, 100.0, 0.0, 0.0),
            Expect::Warning("implausible"),
        ),
        one(
            "values of 1e30",
            still(HEADER, 400, 100.0, 1e30, 0.0),
            Expect::Warning("beyond any IMU's range"),
        ),
        one(
            "seconds labelled ms",
            still(
                &HEADER.replace("Time (s)", "Time (ms)"),
                400,
                100.0,
                1.0,
                0.0,
            ),
            Expect::Warning("Hz"),
        ),
        one(
            "milliseconds labelled s",
            still(HEADER, 400, 0.1, 1.0, 0.0),
            Expect::Warning("Hz"),
        ),
        one(
            "a time that jumps 1000 s ahead and back",
            field(5000, 1, "1030"),
            err("walk.csv:5001"),
        ),
        one(
            "a clock that jumps 1e200 s ahead",
            {
                let lines = demo_lines();
                let jumped: Vec<String> = lines
                    .iter()
                    .enumerate()
                    .map(|(i, l)| match l.split_once(',') {
                        Some((t, rest)) if i > 8000 => {
                            format!("{},{rest}", t.parse::<f64>().unwrap() + 1e200)
                        }
                        _ => l.clone(),
                    })
                    .collect();
                (jumped.join("\n") + "\n").into_bytes()
            },
            Expect::Warning("velocity restarted at rest"),
        ),
        one(
            "a gap of 1.7 s in the walk",
            {
                // 665 samples (1.7 s at 400 Hz) gone: the tracker restarts instead of bridging.
                let lines = demo_lines();
                let kept = [&lines[..4000], &lines[4665..]].concat();
                (kept.join("\n") + "\n").into_bytes()
            },
            Expect::Warning("velocity restarted at rest"),
        ),
    ]);
    cases
}

fn json_cases() -> Vec<Case> {
    let demo = || vec![("walk.csv", std::fs::read(DEMO).unwrap())];
    let with = |name: &str, file: &'static str, json: &str, flag: &str, expect: Expect| Case {
        name: name.to_string(),
        files: [demo(), vec![(file, json.as_bytes().to_vec())]].concat(),
        args: track("walk.csv", &[flag, &format!("{{dir}}/{file}")]),
        expect,
    };
    let mut cases = vec![
        with(
            "column map: not JSON",
            "map.json",
            "{ time: s }",
            "--columns",
            err("map.json:1"),
        ),
        with(
            "column map: a misspelt field",
            "map.json",
            r#"{"tim": {"column": 1, "unit": "s"}}"#,
            "--columns",
            err_with("map.json", "time"),
        ),
        with(
            "column map: an unknown unit",
            "map.json",
            r#"{"time": {"column": 1, "unit": "fortnight"}}"#,
            "--columns",
            err_with("columns.time.unit", "fortnight"),
        ),
        with(
            "column map: column 99",
            "map.json",
            r#"{"time": {"column": 99, "unit": "s"}}"#,
            "--columns",
            err_with("walk.csv", "column 99"),
        ),
        with(
            "column map: a rate of 0",
            "map.json",
            r#"{"time": {"sample_rate_hz": 0}}"#,
            "--columns",
            err("columns.time.sample_rate_hz"),
        ),
        with(
            "column map: a unit without a column",
            "map.json",
            r#"{"time": {"unit": "s"}}"#,
            "--columns",
            err("map.json"),
        ),
        with(
            "settings: not JSON",
            "s.json",
            "{\"ekf\": ",
            "--config",
            err("s.json:1"),
        ),
        with(
            "settings: a misspelt group",
            "s.json",
            r#"{"ekff": {}}"#,
            "--config",
            err_with("s.json", "ekf"),
        ),
        with(
            "settings: a misspelt field",
            "s.json",
            r#"{"ekf": {"zupt_enabld": false}}"#,
            "--config",
            err_with("s.json", "zupt_enabled"),
        ),
        with(
            "settings: a string for a number",
            "s.json",
            r#"{"ekf": {"max_dt_s": "0.1"}}"#,
            "--config",
            err("s.json:1"),
        ),
        with(
            "calibration: not JSON",
            "cal.json",
            "[",
            "--calibration",
            err("cal.json:1"),
        ),
        with(
            "calibration: version 99",
            "cal.json",
            r#"{"version": 99, "imus": []}"#,
            "--calibration",
            err("calibration.version"),
        ),
        with(
            "calibration: an unknown unit",
            "cal.json",
            r#"{"version": 1, "units": {"accel": "g", "gyro": "rad/s"}, "imus": []}"#,
            "--calibration",
            err("calibration.units.accel"),
        ),
        with(
            "calibration: a singular matrix",
            "cal.json",
            r#"{"version": 1, "imus": [{"imu": 0, "accel_correction": [[1,0,0],[0,1,0],[0,0,0]], "accel_bias_mps2": [0,0,0], "gyro_correction": [[1,0,0],[0,1,0],[0,0,1]], "gyro_bias_radps": [0,0,0]}]}"#,
            "--calibration",
            err("calibration.imus[0].accel_correction"),
        ),
        with(
            "calibration: for IMU 5",
            "cal.json",
            r#"{"version": 1, "imus": [{"imu": 5, "accel_correction": [[1,0,0],[0,1,0],[0,0,1]], "accel_bias_mps2": [0,0,0], "gyro_correction": [[1,0,0],[0,1,0],[0,0,1]], "gyro_bias_radps": [0,0,0]}]}"#,
            "--calibration",
            err("calibration.imus"),
        ),
        with(
            "calibration: an entry of 1e300",
            "cal.json",
            r#"{"version": 1, "imus": [{"imu": 0, "accel_correction": [[1e300,0,0],[0,1,0],[0,0,1]], "accel_bias_mps2": [0,0,0], "gyro_correction": [[1,0,0],[0,1,0],[0,0,1]], "gyro_bias_radps": [0,0,0]}]}"#,
            "--calibration",
            err("calibration.imus[0]"),
        ),
        with(
            "calibration: a misspelt field",
            "cal.json",
            r#"{"version": 1, "imu": []}"#,
            "--calibration",
            err("cal.json"),
        ),
    ];
    // Floor plans, through the particle filter.
    let plan = |name: &str, json: &str, expect: Expect| Case {
        name: format!("floor plan: {name}"),
        files: [demo(), vec![("plan.json", json.as_bytes().to_vec())]].concat(),
        args: track_on_plan("0,0,0"),
        expect,
    };
    cases.extend([
        plan("not JSON", "{\"walls\": [[0, 0", err("plan.json:1")),
        plan(
            "a misspelt field",
            r#"{"wals": []}"#,
            err_with("plan.json", "walls"),
        ),
        plan(
            "a wall at 1e308",
            r#"{"walls": [[0, 0, 1e308, 0]]}"#,
            err_with("plan.json.walls[0]", "100 km"),
        ),
        plan(
            "a wall of zero length",
            r#"{"walls": [[1, 1, 1, 1]]}"#,
            err_with("walls[0]", "zero length"),
        ),
        plan(
            "a wall 1000 km away",
            r#"{"walls": [[1e6, 0, 1e6, 1]]}"#,
            err_with("walls[0]", "100 km"),
        ),
    ]);
    // SVG plans, parsed as data.
    let svg = |name: &str, text: &str, expect: Expect| Case {
        name: format!("SVG plan: {name}"),
        files: [demo(), vec![("plan.svg", text.as_bytes().to_vec())]].concat(),
        args: track(
            "walk.csv",
            &[
                "--mode",
                "iup",
                "--map",
                "{dir}/plan.svg",
                "--svg-scale",
                "0.01",
                "--start",
                "0,0,0",
            ],
        ),
        expect,
    };
    let ns = r#"xmlns="http://www.w3.org/2000/svg""#;
    cases.extend([
        svg("not XML", "<svg><line", err("plan.svg")),
        svg(
            "a transform whose `)` comes before its `(` (it panicked, found by fuzzing)",
            &format!(
                r#"<svg {ns}><g transform="a)b("><line x1="0" y1="0" x2="100" y2="0"/></g></svg>"#
            ),
            err("plan.svg:1:"),
        ),
        svg(
            "a line at 1e300",
            &format!(r#"<svg {ns}><line x1="0" y1="0" x2="1e300" y2="0"/></svg>"#),
            err("plan.svg"),
        ),
    ]);
    cases
}

fn setting_cases() -> Vec<Case> {
    let out = Command::new(env!("CARGO_BIN_EXE_footpath"))
        .arg("settings")
        .output()
        .unwrap();
    let defaults: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut cases = Vec::new();
    let demo = || vec![("walk.csv", std::fs::read(DEMO).unwrap())];
    for (group, fields) in defaults.as_object().unwrap() {
        for (key, v) in fields.as_object().unwrap() {
            let path = format!("{group}.{key}");
            let values: &[&str] = match v {
                serde_json::Value::Number(_) => &["-1", "1e300"],
                serde_json::Value::Bool(_) => &["yes"],
                serde_json::Value::String(_) => &["7"],
                // hde_base_deg: null for "learnt from the walk".
                _ => &["1e300"],
            };
            for value in values {
                cases.push(Case {
                    name: format!("--set {path}={value}"),
                    files: demo(),
                    args: track("walk.csv", &["--set", &format!("{path}={value}")]),
                    expect: err(format!("`{path}`")),
                });
            }
        }
    }
    cases.push(Case {
        name: "--set an unknown setting".into(),
        files: demo(),
        args: track("walk.csv", &["--set", "ekf.zupt_enabld=false"]),
        expect: err_with("--set", "zupt_enabled"),
    });
    cases
}

fn flag_cases() -> Vec<Case> {
    let demo = || vec![("walk.csv", std::fs::read(DEMO).unwrap())];
    let flags = |name: &str, args: &[&str], expect: Expect| Case {
        name: name.to_string(),
        files: demo(),
        args: track("walk.csv", args),
        expect,
    };
    let plan = r#"{"walls": [[-5, -5, 5, -5]]}"#.as_bytes().to_vec();
    let mut cases = vec![
        flags(
            "--sample-rate-hz 0",
            &["--sample-rate-hz", "0"],
            err("--sample-rate-hz"),
        ),
        flags(
            "--sample-rate-hz -5",
            &["--sample-rate-hz", "-5"],
            err("--sample-rate-hz"),
        ),
        flags(
            "--sample-rate-hz NaN",
            &["--sample-rate-hz", "NaN"],
            err("--sample-rate-hz"),
        ),
        flags(
            "--mode walkies",
            &["--mode", "walkies"],
            Expect::Usage("--mode"),
        ),
        flags("--jobs 0", &["--jobs", "0"], err("--jobs")),
        flags(
            "--out-format arrow on one recording",
            &["--out-format", "arrow"],
            err("--out-format"),
        ),
        flags(
            "--out-format parquet",
            &["--out-format", "parquet"],
            Expect::Usage("--out-format"),
        ),
        flags(
            "--columns-out nonsense",
            &["--columns-out", "nonsense"],
            err("--columns-out"),
        ),
        flags("a file that is not there", &[], err("missing.csv")),
    ];
    cases.last_mut().unwrap().args[1] = "{dir}/missing.csv".into();
    for start in ["NaN", "1,2", "a,b,c", "1e308,0,0", "0,0,inf"] {
        cases.push(Case {
            name: format!("--start {start}"),
            files: [demo(), vec![("plan.json", plan.clone())]].concat(),
            args: track_on_plan(start),
            expect: err("--start"),
        });
    }
    // The serial decoder.
    let capture = std::fs::read(CAPTURE).unwrap();
    let decode = |name: &str, bytes: Vec<u8>, expect: Expect| Case {
        name: format!("decode: {name}"),
        files: vec![("capture.bin", bytes)],
        args: vec![
            "decode".into(),
            "{dir}/capture.bin".into(),
            "--out".into(),
            "{dir}/out.csv".into(),
        ],
        expect,
    };
    cases.extend([
        decode("an empty capture", vec![], err("capture.bin")),
        decode(
            "random bytes",
            (0..20000u32)
                .map(|i| (i.wrapping_mul(2654435761) >> 11) as u8)
                .collect(),
            err("capture.bin"),
        ),
        decode(
            "a CSV given as a capture",
            std::fs::read(DEMO).unwrap(),
            err("capture.bin"),
        ),
        decode(
            "2 s of boot garbage before the hello",
            [noise(50_000), capture.clone()].concat(),
            Expect::Recovered("799 over"),
        ),
        decode(
            "two captures appended",
            [capture.clone(), capture.clone()].concat(),
            Expect::Recovered("segments      2"),
        ),
    ]);
    cases
}

struct Outcome {
    ok: bool,
    /// Why not, when not.
    why: String,
    /// Whether the message names a line of a file, or a setting's path or a flag (the issue's "where").
    names_place: bool,
}

fn run(dir: &Path, case: &Case, strict: bool) -> (i32, String, String) {
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| a.replace("{dir}", dir.to_str().unwrap()))
        .collect();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_footpath"));
    if strict {
        cmd.arg("--strict");
    }
    let out = cmd.args(&args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn check(root: &Path, k: usize, case: &Case) -> Outcome {
    let dir = root.join(format!("case-{k}"));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in &case.files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let (code, stdout, stderr) = run(&dir, case, false);
    let out_file: PathBuf = dir.join("out.csv");
    let output = std::fs::read_to_string(&out_file).unwrap_or_default();
    let fail = |why: String| Outcome {
        ok: false,
        why,
        names_place: false,
    };
    if code == 101 || stderr.contains("panicked") {
        return fail(format!("panicked: {stderr}"));
    }
    if output.contains("NaN") || stdout.contains("NaN") || output.contains("inf") {
        return fail("NaN or an infinity in the output".into());
    }
    let message = stderr.trim().to_string();
    let names_place = message.contains(".csv:")
        || message.contains(".json:")
        || message.contains("setting `")
        || message.contains("--");
    match &case.expect {
        Expect::Error(place, text) => {
            if code != 1 {
                return fail(format!(
                    "exit {code}, expected an error naming {place}; stderr: {message}"
                ));
            }
            if !message.contains(place.as_str()) {
                return fail(format!("the error does not name {place}: {message}"));
            }
            if let Some(t) = text {
                if !message.contains(t) {
                    return fail(format!("the error does not say `{t}`: {message}"));
                }
            }
            if out_file.exists() {
                return fail("an output file was left by a failed run".into());
            }
        }
        Expect::Usage(flag) => {
            if code != 2 || !message.contains(flag) {
                return fail(format!(
                    "exit {code}, expected a usage error naming {flag}: {message}"
                ));
            }
        }
        Expect::Recovered(text) => {
            if code != 0 || !stdout.contains(text) {
                return fail(format!(
                    "exit {code}, expected `{text}` on standard output: {stdout}{message}"
                ));
            }
        }
        Expect::Warning(text) => {
            if code != 0 || !message.contains("warning:") || !message.contains(text) {
                return fail(format!(
                    "exit {code}, expected a warning with `{text}`: {message}"
                ));
            }
            std::fs::remove_file(&out_file).ok();
            let (strict, _, _) = run(&dir, case, true);
            if strict != 3 {
                return fail(format!("--strict exits {strict}, not 3"));
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    Outcome {
        ok: true,
        why: String::new(),
        names_place,
    }
}

#[test]
fn bad_input_is_refused_or_warned_and_named() {
    let root = std::env::temp_dir().join(format!("footpath-bad-input-{}", std::process::id()));
    let groups = [
        ("CSV files", csv_cases()),
        ("JSON inputs", json_cases()),
        ("settings", setting_cases()),
        ("flags and captures", flag_cases()),
    ];
    let total: usize = groups.iter().map(|g| g.1.len()).sum();
    assert!(total >= 150, "{total} cases");
    let mut failures = Vec::new();
    let (mut errors, mut named) = (0, 0);
    let mut k = 0;
    for (group, cases) in &groups {
        let mut passed = 0;
        for case in cases {
            k += 1;
            let o = check(&root, k, case);
            if o.ok {
                passed += 1;
            } else {
                failures.push(format!("{group}: {}: {}", case.name, o.why));
            }
            if matches!(case.expect, Expect::Error(..)) {
                errors += 1;
                named += o.names_place as usize;
            }
        }
        eprintln!("{group}: {passed} of {} cases as expected", cases.len());
    }
    eprintln!(
        "{total} bad inputs: {} as expected; errors naming a file's line, a setting's path or a flag: {named} of {errors} ({:.0} %)",
        total - failures.len(),
        100.0 * named as f64 / errors.max(1) as f64
    );
    std::fs::remove_dir_all(&root).ok();
    assert!(
        failures.is_empty(),
        "{} cases not as expected:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

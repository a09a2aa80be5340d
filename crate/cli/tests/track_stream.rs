//! `footpath track` streams: the same bits as the batch run, whole-or-absent outputs, and flat memory.
use footpath::calibration::calibrate_and_average;
use footpath::estimator::{track_aided, BatchOptions, TrackerSettings, Trajectory};
use footpath::export;
use footpath::recording::import_csv;
use std::path::{Path, PathBuf};
use std::process::Command;

fn demo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../www/demo/short_walk.csv")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("footpath-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn footpath(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_footpath"))
        .args(args)
        .output()
        .unwrap()
}

/// The library's batch run over the whole file, with the update log.
fn batch(path: &Path) -> Trajectory {
    let bytes = std::fs::read(path).unwrap();
    let (rec, _) = import_csv(&path.display().to_string(), &bytes, None).unwrap();
    let samples = calibrate_and_average(&rec, None).unwrap();
    let options = BatchOptions {
        log_updates: true,
        ..Default::default()
    };
    track_aided(
        &samples,
        rec.proximity.as_ref(),
        options,
        &TrackerSettings::default(),
        &mut |_, _| {},
    )
    .unwrap()
}

/// The demo walk with its time column stamped in bunches of three (as gdins 40 is): the streamed run must find
/// the same regular clock under it as the batch import.
fn bunched_demo(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(demo()).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for (k, line) in lines.enumerate() {
        let rest = &line[line.find(',').unwrap()..];
        // Arrival stamps: every third sample's time, to the ms.
        let t = ((k / 3 * 3) as f64 * 2.5).floor() / 1000.0 + 0.001 * (k % 3) as f64 * 0.1;
        out.push_str(&format!("{t}{rest}\n"));
    }
    let p = dir.join("bunched.csv");
    std::fs::write(&p, out).unwrap();
    p
}

#[test]
fn streamed_outputs_are_the_batch_run_to_the_bit() {
    let dir = temp_dir("stream-bits");
    for input in [demo(), bunched_demo(&dir)] {
        let (o, s, u) = (dir.join("o.csv"), dir.join("s.csv"), dir.join("u.csv"));
        let run = footpath(&[
            "track",
            input.to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
            "--steps",
            s.to_str().unwrap(),
            "--diagnostics",
            u.to_str().unwrap(),
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let t = batch(&input);
        let out = std::fs::read_to_string(&o).unwrap();
        assert!(
            out == export::trajectory_csv(&t),
            "{}: trajectory differs",
            input.display()
        );
        assert_eq!(std::fs::read_to_string(&s).unwrap(), export::steps_csv(&t));
        assert_eq!(
            std::fs::read_to_string(&u).unwrap(),
            export::updates_csv(&t)
        );
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            stdout.contains(&format!("steps         {}\n", t.step_count())),
            "{stdout}"
        );
        // Round trip: the CSV reads back to the trajectory's bits.
        for (i, row) in out.lines().skip(1).enumerate() {
            let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(v[0].to_bits(), t.time_s[i].to_bits());
            for k in 0..3 {
                assert_eq!(v[1 + k].to_bits(), t.pos_in_nav_m[i][k].to_bits());
                assert_eq!(v[4 + k].to_bits(), t.vel_in_nav_mps[i][k].to_bits());
            }
            assert_eq!(v[13].to_bits(), t.pos_std_m(i)[0].to_bits());
        }
    }
    let stderr =
        String::from_utf8_lossy(&footpath(&["track", bunched_demo(&dir).to_str().unwrap()]).stderr)
            .into_owned();
    assert!(stderr.contains("stamped in bunches"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_that_fails_leaves_the_old_output_and_no_partial_file() {
    let dir = temp_dir("stream-fail");
    let text = std::fs::read_to_string(demo()).unwrap();
    let n = text.lines().count();
    // A bad number two lines before the end: found after most of the walk was read.
    let bad: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == n - 2 {
                "41.6,1,2,x,4,5,6\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let input = dir.join("bad.csv");
    std::fs::write(&input, bad).unwrap();
    let o = dir.join("o.csv");
    std::fs::write(&o, "old\n").unwrap();
    let run = footpath(&[
        "track",
        input.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains(&format!("bad.csv:{}:4", n - 1)), "{stderr}");
    assert_eq!(std::fs::read_to_string(&o).unwrap(), "old\n");
    assert!(!dir.join("o.csv.partial").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Run `footpath` with `args`, `input` written to its standard input from another thread, and return its
/// peak resident memory, bytes: the largest `VmHWM` (the process's own high-water mark since its exec, unlike
/// rusage, which also counts the forked test process) read from `/proc` every 5 ms while it runs.
#[cfg(target_os = "linux")]
fn peak_rss_bytes(
    args: &[&str],
    input: impl FnOnce(&mut dyn std::io::Write) + Send + 'static,
) -> u64 {
    let mut child = Command::new(env!("CARGO_BIN_EXE_footpath"))
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, &mut stdin);
        input(&mut w);
    });
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0u64;
    loop {
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            if let Some(kb) = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak_kb = peak_kb.max(kb);
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success());
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    feeder.join().unwrap();
    assert!(peak_kb > 0, "no VmHWM read");
    peak_kb * 1024
}

/// Write `hours` of 200 Hz walking to `w`: the demo walk (every other sample of its 400 Hz) repeated, on a
/// regular clock.
fn long_walk(hours: f64) -> impl FnOnce(&mut dyn std::io::Write) + Send + 'static {
    let text = std::fs::read_to_string(demo()).unwrap();
    move |w| {
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        let rows: Vec<Vec<f64>> = lines
            .step_by(2)
            .map(|l| l.split(',').skip(1).map(|x| x.parse().unwrap()).collect())
            .collect();
        writeln!(w, "{header}").unwrap();
        let n = (hours * 3600.0 * 200.0) as usize;
        for k in 0..n {
            let r = &rows[k % rows.len()];
            writeln!(
                w,
                "{:.3},{:.3},{:.3},{:.3},{:.4},{:.4},{:.4}",
                k as f64 * 0.005,
                r[0],
                r[1],
                r[2],
                r[3],
                r[4],
                r[5]
            )
            .unwrap();
        }
        w.flush().unwrap();
    }
}

#[cfg(target_os = "linux")]
#[test]
fn memory_stays_flat_from_one_hour_to_ten() {
    let dir = temp_dir("stream-rss");
    let out = dir.join("out.csv");
    // One hour to a file (every sample written), ten to /dev/null (2 GB of text formatted all the same).
    let one = peak_rss_bytes(
        &["track", "-", "--out", out.to_str().unwrap()],
        long_walk(1.0),
    );
    let rows = std::io::BufRead::lines(std::io::BufReader::new(std::fs::File::open(&out).unwrap()))
        .count();
    assert_eq!(rows, 3600 * 200 + 1, "every sample written");
    let ten = peak_rss_bytes(&["track", "-", "--out", "/dev/null"], long_walk(10.0));
    println!(
        "peak RSS: 1 h {:.1} MB, 10 h {:.1} MB",
        one as f64 / 1e6,
        ten as f64 / 1e6
    );
    assert!(one <= 64_000_000 && ten <= 64_000_000, "{one} {ten}");
    assert!(
        ten as f64 <= 1.1 * one as f64,
        "10 h within 10 % of 1 h: {one} {ten}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn standard_input_is_tracked_like_the_file() {
    let input = demo();
    let from_file = footpath(&["track", input.to_str().unwrap()]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_footpath"))
        .args(["track", "-"])
        .stdin(std::fs::File::open(&input).unwrap())
        .output()
        .unwrap();
    assert!(
        child.status.success(),
        "{}",
        String::from_utf8_lossy(&child.stderr)
    );
    let (a, b) = (
        String::from_utf8_lossy(&from_file.stdout).into_owned(),
        String::from_utf8_lossy(&std::mem::take(&mut child.stdout)).into_owned(),
    );
    // The same walk: the lines after `file`.
    let tail = |s: &str| s.lines().skip(1).take(4).collect::<Vec<_>>().join("\n");
    assert_eq!(tail(&a), tail(&b));
}

#[test]
fn a_batch_reports_every_file_and_a_bad_one_stops_no_other() {
    let dir = temp_dir("batch");
    let inputs = dir.join("in");
    std::fs::create_dir_all(&inputs).unwrap();
    std::fs::copy(demo(), inputs.join("a.csv")).unwrap();
    let bunched = bunched_demo(&dir);
    std::fs::copy(&bunched, inputs.join("b.csv")).unwrap();
    std::fs::write(
        inputs.join("c-bad.csv"),
        "Time (s),Gyroscope X (deg/s)\n0,x\n",
    )
    .unwrap();
    std::fs::write(inputs.join("d-empty.csv"), "").unwrap();
    std::fs::write(inputs.join("notes.txt"), "not a recording").unwrap();
    let (out, summary) = (dir.join("out"), dir.join("summary.csv"));
    let run = footpath(&[
        "track",
        inputs.to_str().unwrap(),
        "--out-dir",
        out.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert!(!run.status.success(), "a failed file makes the batch fail");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("tracked 2 of 4 recordings"), "{stderr}");
    let table = std::fs::read_to_string(&summary).unwrap();
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(rows.len(), 5, "{table}");
    assert!(rows[0].starts_with("file,samples,duration (s),steps,distance (m)"));
    for (row, input) in rows[1..3].iter().zip([demo(), bunched]) {
        let t = batch(&input);
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields[1], t.time_s.len().to_string(), "{row}");
        assert_eq!(fields[3], t.step_count().to_string(), "{row}");
        assert!(row.ends_with(','), "no error: {row}");
    }
    assert!(rows[3].contains("c-bad.csv") && rows[3].contains("not found in the header"));
    assert!(rows[4].contains("d-empty.csv") && rows[4].contains("the file is empty"));
    // Every good output is whole: the single-file run's bytes.
    for name in ["a", "b"] {
        let single = dir.join("single.csv");
        let input = inputs.join(format!("{name}.csv"));
        let r = footpath(&[
            "track",
            input.to_str().unwrap(),
            "--out",
            single.to_str().unwrap(),
        ]);
        assert!(r.status.success());
        assert_eq!(
            std::fs::read(out.join(format!("{name}.trajectory.csv"))).unwrap(),
            std::fs::read(&single).unwrap()
        );
        assert!(out.join(format!("{name}.steps.csv")).is_file());
    }
    assert!(!out.join("c-bad.trajectory.csv").exists());
    assert!(!out.join("c-bad.trajectory.csv.partial").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn columns_out_writes_the_chosen_columns_with_the_same_text() {
    let dir = temp_dir("columns-out");
    let (all, some) = (dir.join("all.csv"), dir.join("some.csv"));
    let input = demo();
    let input = input.to_str().unwrap();
    assert!(footpath(&["track", input, "--out", all.to_str().unwrap()])
        .status
        .success());
    let run = footpath(&[
        "track",
        input,
        "--out",
        some.to_str().unwrap(),
        "--columns-out",
        "sigma_y,time,yaw,stance",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let all = std::fs::read_to_string(&all).unwrap();
    let some = std::fs::read_to_string(&some).unwrap();
    assert_eq!(all.lines().count(), some.lines().count());
    for (k, (a, s)) in all.lines().zip(some.lines()).enumerate() {
        let a: Vec<&str> = a.split(',').collect();
        let want = [a[14], a[0], a[9], a[10]].join(",");
        assert_eq!(s, want, "line {}", k + 1);
    }
    let bad = footpath(&["track", input, "--columns-out", "time,speed"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--columns-out: unknown column `speed`"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_streamed_convert_writes_the_whole_file_importers_recording() {
    let dir = temp_dir("convert");
    // A simulated walk with proximity and ultrasound, long enough for several parts.
    let mut scene = footpath::eval::simulator::Scene::from_json(
        "type1",
        &std::fs::read_to_string(
            demo()
                .parent()
                .unwrap()
                .join("../scenes/type1-gait-lab.json"),
        )
        .unwrap(),
    )
    .unwrap();
    scene.path.laps = 3;
    let sim = footpath::eval::simulator::simulate(&scene, 2).unwrap();
    let simulated = dir.join("sim.csv");
    std::fs::write(
        &simulated,
        footpath::recording::write_footpath_csv(&sim.recording),
    )
    .unwrap();
    for input in [demo(), bunched_demo(&dir), simulated] {
        let out = dir.join("out.footpath.csv");
        let run = footpath(&[
            "convert",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let bytes = std::fs::read(&input).unwrap();
        let (rec, _) = import_csv(&input.display().to_string(), &bytes, None).unwrap();
        assert!(
            std::fs::read_to_string(&out).unwrap() == footpath::recording::write_footpath_csv(&rec),
            "{}",
            input.display()
        );
        assert!(!dir.join("out.footpath.csv.partial").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A file read with a wrong unit gives a path no one walks: the run says so instead of printing it as a result.
#[test]
fn an_implausible_path_is_warned_about() {
    let text = std::fs::read_to_string(demo()).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for line in lines {
        let mut f: Vec<String> = line.split(',').map(String::from).collect();
        // Accelerometer X read 30 times too large: a wrong unit on one axis.
        f[4] = (f[4].parse::<f64>().unwrap() * 30.0).to_string();
        out.push_str(&f.join(","));
        out.push('\n');
    }
    let p = temp_dir("implausible").join("walk.csv");
    std::fs::write(&p, out).unwrap();
    let run = footpath(&["track", p.to_str().unwrap()]);
    assert!(run.status.success());
    let e = String::from_utf8_lossy(&run.stderr);
    assert!(e.contains("the tracked path is implausible"), "{e}");
    // The demo itself passes.
    let plain = footpath(&["track", demo().to_str().unwrap()]);
    assert!(!String::from_utf8_lossy(&plain.stderr).contains("implausible"));
}

#[test]
fn a_run_killed_mid_write_leaves_the_old_output_whole() {
    // An input long enough to be killed while writing: 0.7 h of 200 Hz walking (504,000 samples).
    let dir = temp_dir("stream-kill");
    let input = dir.join("long.csv");
    let mut file = std::io::BufWriter::new(std::fs::File::create(&input).unwrap());
    long_walk(0.7)(&mut file);
    drop(file);
    let last_time_s = (0.7 * 3600.0 * 200.0 - 1.0) * 0.005;
    let o = dir.join("o.csv");
    std::fs::write(&o, "old\n").unwrap();
    let partial = dir.join("o.csv.partial");
    let mut child = Command::new(env!("CARGO_BIN_EXE_footpath"))
        .args([
            "track",
            input.to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Killed once a part of the output is on disk.
    let start = std::time::Instant::now();
    while std::fs::metadata(&partial).map_or(0, |m| m.len()) < 1 << 20 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before it could be killed"
        );
        assert!(start.elapsed().as_secs() < 60);
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The old output is as it was; what was being written is only ever the `.partial` file.
    assert_eq!(std::fs::read_to_string(&o).unwrap(), "old\n");
    assert!(partial.exists());
    // Run to the end, the output is whole: every sample a row, and the partial file gone.
    let run = footpath(&[
        "track",
        input.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let out = std::fs::read_to_string(&o).unwrap();
    // Whole: every row has the header's fields, and the last is the walk's end.
    let data: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    let fields = data[0].split(',').count();
    assert!(out.ends_with('\n') && data.iter().all(|l| l.split(',').count() == fields));
    let last_s: f64 = data
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((last_s - last_time_s).abs() < 0.01, "{last_s}");
    assert!(!partial.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An Arrow IPC file's columns: name, and every value as f64 (the stance flag widened).
fn read_arrow(path: &Path) -> Vec<(String, Vec<f64>)> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, UInt8Type};
    use arrow_array::Array;
    let reader =
        arrow_ipc::reader::FileReader::try_new(std::fs::File::open(path).unwrap(), None).unwrap();
    let schema = reader.schema();
    let mut columns: Vec<(String, Vec<f64>)> = schema
        .fields()
        .iter()
        .map(|f| (f.name().clone(), Vec::new()))
        .collect();
    for batch in reader {
        let batch = batch.unwrap();
        for (k, a) in batch.columns().iter().enumerate() {
            match a.data_type() {
                arrow_schema::DataType::Float64 => columns[k]
                    .1
                    .extend(a.as_primitive::<Float64Type>().values().iter()),
                arrow_schema::DataType::UInt8 => columns[k].1.extend(
                    a.as_primitive::<UInt8Type>()
                        .values()
                        .iter()
                        .map(|&v| f64::from(v)),
                ),
                other => panic!("column {k} is {other}"),
            }
        }
    }
    columns
}

#[test]
fn an_arrow_output_holds_the_csvs_columns_to_the_bit() {
    let dir = temp_dir("arrow");
    let (csv, arrow) = (dir.join("o.csv"), dir.join("o.arrow"));
    for out in [&csv, &arrow] {
        let run = footpath(&[
            "track",
            demo().to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let columns = read_arrow(&arrow);
    assert_eq!(
        columns.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        header,
        "the CSV's names, in its order"
    );
    let mut rows = 0;
    for (i, row) in lines.enumerate() {
        for (k, x) in row.split(',').enumerate() {
            let v: f64 = x.parse().unwrap();
            assert_eq!(
                v.to_bits(),
                columns[k].1[i].to_bits(),
                "row {i} column {}",
                header[k]
            );
        }
        rows += 1;
    }
    assert_eq!(columns[0].1.len(), rows, "every sample");
    // Chosen columns.
    let chosen = dir.join("c.arrow");
    let run = footpath(&[
        "track",
        demo().to_str().unwrap(),
        "--out",
        chosen.to_str().unwrap(),
        "--columns-out",
        "stance,x,sigma_z",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let c = read_arrow(&chosen);
    let names: Vec<&str> = c.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["stance", "x (m)", "sigma z (m)"]);
    assert_eq!(c[1].1, columns[1].1);
    assert!(c[0].1.iter().all(|&s| s == 0.0 || s == 1.0));
    // A batch's --out-dir, with --out-format arrow.
    let (inputs, outs) = (dir.join("in"), dir.join("out"));
    std::fs::create_dir_all(&inputs).unwrap();
    std::fs::copy(demo(), inputs.join("walk.csv")).unwrap();
    std::fs::copy(demo(), inputs.join("again.csv")).unwrap();
    let run = footpath(&[
        "track",
        inputs.to_str().unwrap(),
        "--out-dir",
        outs.to_str().unwrap(),
        "--out-format",
        "arrow",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(
        read_arrow(&outs.join("walk.trajectory.arrow"))[1].1,
        columns[1].1
    );
    // A walk tracked whole (two files of a phone app) writes Arrow too, with the CSV's values.
    let fixtures = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/formats/sensor-logger");
    let (accel, gyro) = (
        fixtures.join("TotalAcceleration.csv"),
        fixtures.join("Gyroscope.csv"),
    );
    let (wc, wa) = (dir.join("w.csv"), dir.join("w.feather"));
    for out in [&wc, &wa] {
        let run = footpath(&[
            "track",
            accel.to_str().unwrap(),
            "--gyro",
            gyro.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    let w = read_arrow(&wa);
    let text = std::fs::read_to_string(&wc).unwrap();
    assert_eq!(w[0].1.len(), text.lines().count() - 1);
    for (i, row) in text.lines().skip(1).enumerate() {
        let x: f64 = row.split(',').nth(1).unwrap().parse().unwrap();
        assert_eq!(x.to_bits(), w[1].1[i].to_bits());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

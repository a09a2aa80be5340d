//! The native command-line face of Footpath: a thin edge around the core (file I/O and printing only).
use clap::{Parser, Subcommand};
use footpath::calibration::{calibrate_and_average, CalibrationFile};
use footpath::estimator::{track, TrackerSettings};
use footpath::eval::metrics;
use footpath::eval::simulator::{simulate, Scene};
use footpath::recording::{import_csv, write_footpath_csv, ColumnMap};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "footpath",
    version,
    about = "Foot-mounted inertial pedestrian tracking (Zizzo & Ren 2017)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args)]
struct InputArgs {
    /// Recording: Footpath format or any CSV with `Name (unit)` headers (or give --columns).
    file: PathBuf,
    /// Column map: a JSON file, or inline JSON starting with `{` (see docs/FORMAT.md and docs/column-maps/).
    #[arg(long)]
    columns: Option<String>,
    /// Calibration file (JSON) applied to each IMU before averaging.
    #[arg(long)]
    calibration: Option<PathBuf>,
}

// Parsed once per run: the size difference between the subcommands costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Track a walk with the IMU system and print distance, steps and loop misclosure.
    Track {
        #[command(flatten)]
        input: InputArgs,
        /// Settings (JSON); absent fields keep the paper's defaults. `footpath settings` prints them all; `docs/configs/indoors.json` turns on HDE for walks in buildings.
        #[arg(long)]
        config: Option<PathBuf>,
        /// `imu` (the IMU system), `imu-us` (steps corrected by ultrasound between the feet, §2.5) or `iup`
        /// (the steps through the map-constrained particle filter, §2.6; needs --map).
        #[arg(long, default_value = "imu", value_parser = ["imu", "imu-us", "iup"])]
        mode: String,
        /// Floor plan for --mode iup: JSON (docs/MAPS.md) or SVG (lines, polylines, polygons, rects).
        #[arg(long)]
        map: Option<PathBuf>,
        /// Metres per SVG user unit, for an SVG --map.
        #[arg(long)]
        svg_scale: Option<f64>,
        /// Start pose `x_m,y_m,heading_deg` on the map (overrides the plan's `start`).
        #[arg(long)]
        start: Option<String>,
        /// Steps the particle filter runs on: `imu` or `imu-us` (the paper's chain; needs ultrasound).
        #[arg(long, default_value = "imu", value_parser = ["imu", "imu-us"])]
        iup_input: String,
        /// How ultrasound enters: `fusion` (§2.5: a step from two fixes, fused with the IMU step; the weighting
        /// is `fusion` in --us-config) or `ekf` (the inter-foot ranges as EKF updates, beyond the paper).
        #[arg(long, default_value = "fusion", value_parser = ["fusion", "ekf"])]
        us_method: String,
        /// Ultrasound settings (JSON): geometry, trilateration, windows, fusion. `footpath settings --ultrasound`.
        #[arg(long)]
        us_config: Option<PathBuf>,
        /// Particle filter settings (JSON); absent fields keep the defaults. `footpath settings --particles`.
        #[arg(long)]
        pf_config: Option<PathBuf>,
        /// Particle filter seed (the filter is deterministic for a seed).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Write the per-sample trajectory CSV here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the per-step CSV here.
        #[arg(long)]
        steps: Option<PathBuf>,
        /// With --mode iup: write the filter's per-step CSV here (estimate, covariance, spread, particles,
        /// blocked particles, held-back steps).
        #[arg(long)]
        iup_steps: Option<PathBuf>,
        /// With --mode iup: write every particle cloud here (`step, x (m), y (m)`, the start as step 0; 8 bytes a
        /// particle a step in memory, about 30 on disk).
        #[arg(long)]
        particles_out: Option<PathBuf>,
        /// Measured footprints (`stride_no, gcp_x_m, gcp_y_m`, as gdins `_gcp.csv`): print per-step errors.
        #[arg(long, requires = "footprint_samples")]
        footprints: Option<PathBuf>,
        /// The sample index of each footprint's stance (`strideIndex` column, as gdins `_strideIndex_...csv`).
        #[arg(long, requires = "footprints")]
        footprint_samples: Option<PathBuf>,
    },
    /// Calibrate the IMUs from a session of static poses and ~180° rotations (§2.1, Eqs. 3 and 5); prints the
    /// per-pose and per-rotation tables and writes the calibration file.
    Calibrate {
        /// Session recording: raw (uncalibrated) samples, any supported CSV.
        file: PathBuf,
        /// Column map: a JSON file, or inline JSON starting with `{`.
        #[arg(long)]
        columns: Option<String>,
        /// Calibration settings (JSON); absent fields keep the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Device or board id written into the file (default: the recording's `device` metadata).
        #[arg(long)]
        device: Option<String>,
        /// Calibration file to write (JSON).
        #[arg(long)]
        out: PathBuf,
    },
    /// Convert any supported CSV into the Footpath recording format.
    Convert {
        #[command(flatten)]
        input: InputArgs,
        /// Output file (Footpath format).
        #[arg(long)]
        out: PathBuf,
    },
    /// Decode a raw byte capture of the board's serial stream (docs/PROTOCOL.md): print the frame counts, CRC
    /// errors, lost frames and the sample rate; optionally write the Footpath recording.
    Decode {
        /// The capture (the bytes as they came from the serial port).
        file: PathBuf,
        /// Write the decoded recording here (Footpath format).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print the default settings as JSON, with the paper's values.
    Settings {
        /// Print the particle filter's settings instead of the tracker's.
        #[arg(long, conflicts_with = "ultrasound")]
        particles: bool,
        /// Print the ultrasound (IMU/US) settings instead of the tracker's.
        #[arg(long)]
        ultrasound: bool,
    },
    /// Run the paper's experiments on simulated walks (3 seeded trials of Type 1 and Type 2) and print the
    /// analogues of Tables 1-3 beside the paper's numbers.
    Eval {
        /// Folder with `type1-gait-lab.json` and `type2-rooms.json`.
        #[arg(long, default_value = "www/scenes")]
        scenes: PathBuf,
        /// Seeds, one trial each.
        #[arg(long, value_delimiter = ',', default_values_t = [1u64, 2, 3])]
        seeds: Vec<u64>,
        /// Tracker settings (JSON); absent fields keep the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Replace the section between `<!-- eval:begin -->` and `<!-- eval:end -->` in this Markdown file.
        #[arg(long)]
        update: Option<PathBuf>,
    },
    /// Simulate a calibration session (static poses and ~180° turns) of the raw device for `--seed`; writes the
    /// recording, `<stem>.truth.json` (the calibration that undoes the device's errors) and
    /// `<stem>.segments.csv`. A walk simulated with `sensors.imu.output = "raw"` and the same seed uses the same
    /// device.
    SimulateSession {
        /// Session settings (JSON, docs/SCENES.md); absent fields keep the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Random seed: the device and the session.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Recording to write (Footpath format).
        #[arg(long)]
        out: PathBuf,
    },
    /// Simulate a scene: writes the recording (Footpath format) and its truth beside it.
    Simulate {
        /// Scene file (JSON, docs/SCENES.md), e.g. www/scenes/type1-gait-lab.json.
        scene: PathBuf,
        /// Random seed; the same seed gives the same walk and noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Recording to write (Footpath format). The truth goes to `<stem>.truth.csv` and
        /// `<stem>.truth-steps.csv`, the floor plan to `<stem>.map.json`.
        #[arg(long)]
        out: PathBuf,
    },
}

fn read(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

fn load_columns(arg: &Option<String>) -> Result<Option<ColumnMap>, String> {
    let Some(arg) = arg else { return Ok(None) };
    let (label, text) = if arg.trim_start().starts_with('{') {
        ("--columns".to_string(), arg.clone())
    } else {
        (
            arg.clone(),
            String::from_utf8_lossy(&read(Path::new(arg))?).into_owned(),
        )
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| format!("{label}:{}:{}: column map: {e}", e.line(), e.column()))
}

fn load_input(
    input: &InputArgs,
) -> Result<(footpath::recording::Recording, Option<CalibrationFile>), String> {
    let columns = load_columns(&input.columns)?;
    let name = input.file.display().to_string();
    let (rec, report) =
        import_csv(&name, &read(&input.file)?, columns.as_ref()).map_err(|e| e.to_string())?;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let calibration = match &input.calibration {
        Some(p) => Some(
            CalibrationFile::from_json(
                &p.display().to_string(),
                &String::from_utf8_lossy(&read(p)?),
            )
            .map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    Ok((rec, calibration))
}

/// Today's date (UTC) as YYYY-MM-DD, from the system clock (the core has none).
fn today() -> String {
    let days = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() / 86_400)
        .unwrap_or(0) as i64;
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

fn print_calibration(cal: &footpath::calibration::SessionCalibration) {
    for r in &cal.reports {
        println!(
            "IMU {}: {} static poses, {} distinct orientations, E_a {}; {} rotations{}",
            r.imu,
            r.poses.len(),
            r.distinct_orientations,
            r.accel_model,
            r.rotations.len(),
            if r.gyro_scale_estimated {
                ", E_w estimated"
            } else {
                ", E_w = I (not observable)"
            }
        );
        println!("  pose  samples        |a| before (m/s^2)  error    |a_c| after  error");
        for (k, p) in r.poses.iter().enumerate() {
            println!(
                "  {:>4}  {:>6}-{:<6}  {:>10.4}       {:>+7.3} %  {:>10.4}  {:>+7.4} %",
                k + 1,
                p.first,
                p.last,
                p.norm_before_mps2,
                p.error_before_percent,
                p.norm_after_mps2,
                p.error_after_percent
            );
        }
        println!("  rotation  samples        net / turned (deg)  gravity error before  after (deg)  used");
        for (k, q) in r.rotations.iter().enumerate() {
            println!(
                "  {:>8}  {:>6}-{:<6}  {:>6.1} / {:>6.1}     {:>10.3}            {:>8.3}     {}",
                k + 1,
                q.first,
                q.last,
                q.angle_deg,
                q.turned_deg,
                q.error_before_deg,
                q.error_after_deg,
                if q.used { "yes" } else { "no" }
            );
        }
        println!("  parameters (value ± 1 sigma):");
        for p in r.accel_parameters.iter().chain(&r.gyro_parameters) {
            match p.std {
                Some(s) => println!("    {:<20} {:>+12.6} ± {:.6}", p.name, p.value, s),
                None => println!(
                    "    {:<20} {:>+12.6}   (no degrees of freedom left)",
                    p.name, p.value
                ),
            }
        }
        println!(
            "  after: |a_c| RMS error {:.4} % of g; gravity prediction RMS error {:.3} deg",
            r.accel_rms_percent, r.gyro_rms_deg
        );
        for w in &r.warnings {
            println!("  note: {w}");
        }
    }
}

/// A settings file (`what` names it in errors, with file:line:column), or the defaults without one.
fn load_json<T: serde::de::DeserializeOwned + Default>(
    path: &Option<PathBuf>,
    what: &str,
) -> Result<T, String> {
    match path {
        Some(p) => serde_json::from_slice(&read(p)?)
            .map_err(|e| format!("{}:{}:{}: {what}: {e}", p.display(), e.line(), e.column())),
        None => Ok(T::default()),
    }
}

fn load_settings(config: &Option<PathBuf>) -> Result<TrackerSettings, String> {
    load_json(config, "settings")
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Decode { file, out } => {
            let bytes = read(&file)?;
            let (rec, stats, skipped) = footpath::recording::protocol::decode_capture(&bytes);
            println!("file          {}", file.display());
            println!(
                "bytes         {} in {} frames ({} IMU, {} ultrasound)",
                stats.bytes, stats.frames, stats.imu_frames, stats.ultrasound_frames
            );
            println!(
                "errors        {} CRC errors, {} bad frames, {} IMU and {} ultrasound frames lost",
                stats.crc_errors,
                stats.bad_frames,
                stats.lost_imu_frames,
                stats.lost_ultrasound_frames
            );
            if let Some(fw) = rec.metadata.get("firmware") {
                println!(
                    "board         {} firmware {fw}",
                    rec.metadata.get("board_id").map_or("?", |s| s.as_str())
                );
            }
            if rec.len() > 1 {
                println!(
                    "samples       {} over {:.3} s: {:.3} Hz measured",
                    rec.len(),
                    rec.duration_s(),
                    (rec.len() - 1) as f64 / rec.duration_s()
                );
            }
            if skipped > 0 {
                println!(
                    "skipped       {skipped} IMU frames before the first hello or out of order"
                );
            }
            if let Some(out) = out {
                if rec.is_empty() {
                    return Err(format!("{}: no IMU samples to write", file.display()));
                }
                std::fs::write(&out, write_footpath_csv(&rec))
                    .map_err(|e| format!("{}: {e}", out.display()))?;
                println!("wrote {}", out.display());
            }
        }
        Command::Settings {
            particles,
            ultrasound,
        } => {
            let json = if particles {
                serde_json::to_string_pretty(
                    &footpath::systems::iup::particle_settings::ParticleSettings::default(),
                )
            } else if ultrasound {
                serde_json::to_string_pretty(
                    &footpath::systems::imu_us::UltrasoundSettings::default(),
                )
            } else {
                serde_json::to_string_pretty(&TrackerSettings::default())
            };
            println!("{}", json.expect("serialisable"));
        }
        Command::Eval {
            scenes,
            seeds,
            config,
            update,
        } => {
            let settings = load_settings(&config)?;
            let load = |name: &str| -> Result<Scene, String> {
                let p = scenes.join(name);
                Scene::from_json(
                    &p.display().to_string(),
                    &String::from_utf8_lossy(&read(&p)?),
                )
                .map_err(|e| e.to_string())
            };
            let (t1, t2) = (load("type1-gait-lab.json")?, load("type2-rooms.json")?);
            let tables = footpath::eval::experiments::results_markdown(&t1, &t2, &seeds, &settings)
                .map_err(|e| e.to_string())?;
            println!("{tables}");
            if let Some(p) = update {
                let text = String::from_utf8_lossy(&read(&p)?).into_owned();
                let (begin, end) = ("<!-- eval:begin -->", "<!-- eval:end -->");
                let (Some(a), Some(b)) = (text.find(begin), text.find(end)) else {
                    return Err(format!("{}: no {begin} ... {end} section", p.display()));
                };
                let generated = format!(
                    "{begin}\n<!-- generated by `cargo run --release --bin footpath -- eval --update {}`; do not edit -->\n\n{tables}\n",
                    p.display()
                );
                let new = format!("{}{generated}{}", &text[..a], &text[b..]);
                std::fs::write(&p, new).map_err(|e| format!("{}: {e}", p.display()))?;
                println!("updated {}", p.display());
            }
        }
        Command::SimulateSession { config, seed, out } => {
            use footpath::eval::simulator::calibration_session::{
                simulate_calibration_session, CalibrationSessionSettings,
            };
            let settings: CalibrationSessionSettings = load_json(&config, "session settings")?;
            let sensors = footpath::eval::simulator::scene::SensorSettings::default();
            let s = simulate_calibration_session(&settings, &sensors, seed)
                .map_err(|e| e.to_string())?;
            let stem = out
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let write = |p: PathBuf, text: String| {
                std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
            };
            write(out.clone(), write_footpath_csv(&s.recording))?;
            write(
                out.with_file_name(format!("{stem}.truth.json")),
                serde_json::to_string_pretty(&s.truth).expect("serialisable"),
            )?;
            let mut seg = String::from("kind,first sample,last sample\n");
            for g in &s.segments {
                seg.push_str(&format!(
                    "{},{},{}\n",
                    serde_json::to_string(&g.kind).unwrap().trim_matches('"'),
                    g.first,
                    g.last
                ));
            }
            write(out.with_file_name(format!("{stem}.segments.csv")), seg)?;
            println!(
                "calibration session, seed {seed}: {:.1} s, {} samples, {} static poses, rotations of {} deg",
                s.recording.duration_s(),
                s.recording.len(),
                settings.poses,
                s.rotation_angles_deg.iter().map(|a| format!("{a:.0}")).collect::<Vec<_>>().join(", ")
            );
        }
        Command::Simulate { scene, seed, out } => {
            let name = scene.display().to_string();
            let scene = Scene::from_json(&name, &String::from_utf8_lossy(&read(&scene)?))
                .map_err(|e| e.to_string())?;
            let sim = simulate(&scene, seed).map_err(|e| e.to_string())?;
            let sibling = |suffix: &str| {
                let stem = out.file_stem().map(|s| s.to_string_lossy().into_owned());
                out.with_file_name(format!("{}{suffix}", stem.unwrap_or_default()))
            };
            let write = |p: &Path, text: String| {
                std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display()))
            };
            write(&out, write_footpath_csv(&sim.recording))?;
            write(&sibling(".truth.csv"), sim.truth.samples_csv())?;
            write(&sibling(".truth-steps.csv"), sim.truth.steps_csv())?;
            // The plan with the walk's true start, so `track --mode iup --map <stem>.map.json` runs as is.
            let mut plan = scene.map.clone();
            if let Some(s0) = sim.truth.left_steps.first() {
                plan.start = Some(footpath::systems::iup::StartPose {
                    x_m: s0.pos_in_nav_m[0],
                    y_m: s0.pos_in_nav_m[1],
                    heading_deg: s0.heading_rad.to_degrees(),
                    ..plan.start.unwrap_or_default()
                });
            }
            write(
                &sibling(".map.json"),
                serde_json::to_string_pretty(&plan).expect("serialisable"),
            )?;
            let rec = &sim.recording;
            println!(
                "scene {} seed {seed}: {:.1} s, {} samples, {} left steps, {:.1} m walked, {} ultrasound frames",
                scene.name,
                rec.duration_s(),
                rec.len(),
                sim.truth.left_steps.len().saturating_sub(1),
                sim.truth.left_path_length_m(),
                rec.ultrasound.len()
            );
            println!("wrote {} and its truth", out.display());
        }
        Command::Calibrate {
            file,
            columns,
            config,
            device,
            out,
        } => {
            let settings: footpath::calibration::CalibrationSettings =
                load_json(&config, "calibration settings")?;
            let columns = load_columns(&columns)?;
            let name = file.display().to_string();
            let (rec, report) =
                import_csv(&name, &read(&file)?, columns.as_ref()).map_err(|e| e.to_string())?;
            for w in &report.warnings {
                eprintln!("warning: {w}");
            }
            let mut cal = footpath::calibration::calibrate_session(&rec, &settings)
                .map_err(|e| format!("{name}: {e}"))?;
            cal.file.date = today();
            if let Some(d) = device {
                cal.file.device = d;
            }
            print_calibration(&cal);
            std::fs::write(
                &out,
                serde_json::to_string_pretty(&cal.file).expect("serialisable"),
            )
            .map_err(|e| format!("{}: {e}", out.display()))?;
            println!("wrote {}", out.display());
        }
        Command::Convert { input, out } => {
            let (rec, _) = load_input(&input)?;
            std::fs::write(&out, write_footpath_csv(&rec))
                .map_err(|e| format!("{}: {e}", out.display()))?;
            println!("wrote {} samples to {}", rec.len(), out.display());
        }
        Command::Track {
            input,
            config,
            out,
            steps,
            iup_steps,
            particles_out,
            footprints,
            footprint_samples,
            mode,
            map,
            svg_scale,
            start,
            iup_input,
            us_method,
            us_config,
            pf_config,
            seed,
        } => {
            let settings = load_settings(&config)?;
            let us_settings: footpath::systems::imu_us::UltrasoundSettings =
                load_json(&us_config, "ultrasound settings")?;
            let (rec, calibration) = load_input(&input)?;
            let samples =
                calibrate_and_average(&rec, calibration.as_ref()).map_err(|e| e.to_string())?;
            if mode != "iup" && (iup_steps.is_some() || particles_out.is_some()) {
                return Err("--iup-steps and --particles-out need --mode iup".into());
            }
            let wants_us = mode == "imu-us" || (mode == "iup" && iup_input == "imu-us");
            if wants_us && rec.ultrasound.is_empty() {
                return Err(format!(
                    "{}: --mode {mode} with ultrasound needs ultrasound frames, and the recording has none",
                    input.file.display()
                ));
            }
            let mut t = if wants_us && us_method == "ekf" {
                let t = footpath::systems::imu_us::track_with_range_updates(
                    &samples,
                    rec.proximity.as_ref(),
                    &rec.ultrasound,
                    &settings,
                    &us_settings,
                )
                .map_err(|e| e.to_string())?;
                let d = t.diagnostics.range_aiding.clone().unwrap_or_default();
                println!(
                    "ultrasound    {} range updates in the EKF ({} rejected by the NIS gate), mean NIS {:.2}, \
                     RMS innovation {:.4} m; {} right-foot fixes",
                    d.updates, d.rejected, d.mean_nis, d.mean_rms_innovation_m, d.anchors
                );
                t
            } else {
                track(&samples, rec.proximity.as_ref(), &settings).map_err(|e| e.to_string())?
            };
            let iup = if mode == "iup" {
                Some(load_iup_inputs(&map, svg_scale, &start, &pf_config)?)
            } else {
                None
            };
            if wants_us && us_method == "fusion" {
                let (corrected, us) =
                    footpath::systems::imu_us::apply_ultrasound(&t, &rec.ultrasound, &us_settings)
                        .map_err(|e| e.to_string())?;
                let used = us.iter().filter(|s| s.used).count();
                println!(
                    "ultrasound    {used} of {} steps corrected; the others use the IMU alone",
                    us.len()
                );
                for s in us.iter().filter(|s| !s.used) {
                    println!(
                        "              step {}: {}",
                        s.step,
                        s.reason.as_deref().unwrap_or("-")
                    );
                }
                t = corrected;
            }
            if let Some((plan, start, ps)) = iup {
                let run = footpath::systems::iup::run::run_iup(
                    &t,
                    &plan,
                    &start,
                    &ps,
                    seed,
                    particles_out.is_some(),
                )
                .map_err(|e| e.to_string())?;
                for (path, text) in [
                    (
                        &iup_steps,
                        footpath::export::iup_steps_csv as fn(&_) -> String,
                    ),
                    (&particles_out, footpath::export::particles_csv),
                ] {
                    if let Some(p) = path {
                        std::fs::write(p, text(&run))
                            .map_err(|e| format!("{}: {e}", p.display()))?;
                    }
                }
                let u = run.summary();
                println!(
                    "particles     {} on {} walls; mean cloud spread {:.3} m; {} steps fully blocked, \
                     {} estimates kept out of a wall",
                    ps.particles,
                    plan.walls.len(),
                    u.mean_spread_m,
                    u.all_blocked_steps,
                    u.moved_around_wall
                );
                t = run.trajectory;
            }
            let path_m = t.path_length_m();
            let m = t.loop_misclosure();
            let d = &t.diagnostics;
            println!("file          {}", input.file.display());
            println!(
                "samples       {} over {:.1} s ({:.1} Hz)",
                rec.len(),
                rec.duration_s(),
                1.0 / rec.median_dt_s()
            );
            println!("steps         {}", t.step_count());
            println!("distance      {path_m:.3} m");
            println!(
                "misclosure    {:.3} m horizontal ({:.2} %), {:.3} m 3-D ({:.2} %)",
                m.horizontal_m, m.horizontal_percent, m.full_m, m.full_percent
            );
            println!(
                "stance        {:.1} % of samples; {} ZUPTs, {} HDR updates; mean ZUPT NIS {:.2}",
                100.0 * d.stance_samples as f64 / d.samples.max(1) as f64,
                d.zupt_updates,
                d.hdr_updates,
                d.zupt_mean_nis
            );
            if settings.ekf.hde_enabled {
                println!(
                    "hde           {} of {} strides pulled onto the dominant directions",
                    d.hde_updates,
                    t.step_count().saturating_sub(1)
                );
            }
            if settings.ekf.init_gyro_bias_from_rest {
                let scatter = d.init_gyro_scatter_radps.to_degrees();
                if d.init_gyro_bias_from_rest {
                    let b = d.final_gyro_bias_radps.map(f64::to_degrees);
                    println!(
                        "gyro bias     from the still start (scatter {scatter:.3} deg/s): final ({:.3}, {:.3}, {:.3}) deg/s",
                        b[0], b[1], b[2]
                    );
                } else {
                    println!(
                        "gyro bias     not from the start: it scatters by {scatter:.3} deg/s, over ekf.init_still_gyro_std_dps = {}",
                        settings.ekf.init_still_gyro_std_dps
                    );
                }
            }
            if d.bridged_gaps + d.capped_steps > 0 {
                println!(
                    "gaps          {} bridged (the lost samples interpolated), {} longer than {} s capped",
                    d.bridged_gaps, d.capped_steps, settings.ekf.max_dt_s
                );
            }
            if !d.init_at_rest {
                eprintln!(
                    "warning: the first {} s are not at rest; the initial attitude may be off",
                    settings.ekf.init_duration_s
                );
            }
            if let (Some(fp), Some(fs)) = (&footprints, &footprint_samples) {
                let (fp_name, fs_name) = (fp.display().to_string(), fs.display().to_string());
                let (fp_bytes, fs_bytes) = (read(fp)?, read(fs)?);
                let (truth, idx) = metrics::truth::indexed_footprints(&[
                    (&fp_name, &fp_bytes),
                    (&fs_name, &fs_bytes),
                ])
                .map_err(|e| e.to_string())?;
                let e = metrics::footprint_errors(&t.pos_in_nav_m, &truth, &idx)
                    .map_err(|e| e.to_string())?;
                for (name, s) in [
                    ("first-step alignment", &e.first_step),
                    ("best-fit rotation", &e.best_fit),
                ] {
                    println!(
                        "footprints    {name}: mean {:.3} m, max {:.3} m, final {:.3} m ({:.2} % of {:.1} m), cumulative {:.2} m·step",
                        s.mean_m,
                        s.max_m,
                        s.final_m,
                        s.final_percent,
                        s.travelled_m.last().copied().unwrap_or(0.0),
                        s.cumulative_m
                    );
                }
                println!("footprints    {}", e.budget);
            }
            if let Some(p) = out {
                std::fs::write(&p, footpath::export::trajectory_csv(&t))
                    .map_err(|e| format!("{}: {e}", p.display()))?;
            }
            if let Some(p) = steps {
                std::fs::write(&p, footpath::export::steps_csv(&t))
                    .map_err(|e| format!("{}: {e}", p.display()))?;
            }
        }
    }
    Ok(())
}

pub fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The floor plan (JSON or SVG), start pose and particle settings for `--mode iup`.
fn load_iup_inputs(
    map: &Option<PathBuf>,
    svg_scale: Option<f64>,
    start: &Option<String>,
    pf_config: &Option<PathBuf>,
) -> Result<
    (
        footpath::systems::iup::FloorPlan,
        footpath::systems::iup::StartPose,
        footpath::systems::iup::particle_settings::ParticleSettings,
    ),
    String,
> {
    let Some(map) = map else {
        return Err("--mode iup needs --map plan.json (or plan.svg with --svg-scale)".into());
    };
    let name = map.display().to_string();
    let text = std::fs::read_to_string(map).map_err(|e| format!("{name}: {e}"))?;
    let mut plan = if name.to_ascii_lowercase().ends_with(".svg") {
        let Some(scale) = svg_scale else {
            return Err(format!(
                "{name}: an SVG floor plan needs --svg-scale (metres per SVG unit)"
            ));
        };
        let (plan, skipped) = footpath::systems::iup::svg::floor_plan_from_svg(&name, &text, scale)
            .map_err(|e| e.to_string())?;
        if !skipped.is_empty() {
            eprintln!(
                "warning: {name}: skipped {} curved or text elements ({})",
                skipped.len(),
                skipped.join(", ")
            );
        }
        plan
    } else {
        footpath::systems::iup::FloorPlan::from_json(&name, &text).map_err(|e| e.to_string())?
    };
    if let Some(s) = start {
        let v: Vec<f64> = s
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("--start {s}: expected x_m,y_m,heading_deg"))?;
        let [x_m, y_m, heading_deg] = v[..] else {
            return Err(format!(
                "--start {s}: expected three numbers x_m,y_m,heading_deg"
            ));
        };
        plan.start = Some(footpath::systems::iup::StartPose {
            x_m,
            y_m,
            heading_deg,
            ..plan.start.unwrap_or_default()
        });
    }
    let Some(start) = plan.start.clone() else {
        return Err(format!(
            "{name}: the plan has no `start`; give --start x_m,y_m,heading_deg"
        ));
    };
    plan.validate(&name).map_err(|e| e.to_string())?;
    let ps: footpath::systems::iup::particle_settings::ParticleSettings =
        load_json(pf_config, "particle settings")?;
    ps.validate().map_err(|e| e.to_string())?;
    Ok((plan, start, ps))
}

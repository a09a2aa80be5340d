//! The command line: every subcommand's arguments, with their help (clap's derive).
use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "footpath",
    version,
    about = "Foot-mounted inertial pedestrian tracking (Zizzo & Ren 2017)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Treat warnings as failures: after the command's work, exit with status 3 when it printed any warning
    /// (a unit in doubt, a gap, a path no person walks). Errors still exit with 1.
    #[arg(long, global = true)]
    pub strict: bool,
}

#[derive(clap::Args)]
pub struct InputArgs {
    /// Recording: Footpath format or any CSV with `Name (unit)` headers (or give --columns). For `track`,
    /// `-` reads standard input in one pass (its sample interval from the first 4096 samples).
    pub file: PathBuf,
    /// Column map: a JSON file, or inline JSON starting with `{` (see docs/FORMAT.md and docs/column-maps/). It
    /// may give only part, e.g. `{"time": {"column": "t", "unit": "ms"}}`: the rest is recognised.
    #[arg(long)]
    pub columns: Option<String>,
    /// Sample rate, Hz, for a file without a time column (row k is at k / rate); the columns are still
    /// recognised from the header.
    // A negative number is the flag's value (and refused by its check), not an unknown flag.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub sample_rate_hz: Option<f64>,
    /// The gyroscope's own file, when the accelerometer (FILE) and the gyroscope were saved apart, as phone
    /// apps save them (Sensor Logger: TotalAcceleration.csv and Gyroscope.csv; phyphox: Accelerometer.csv and
    /// Gyroscope.csv). The gyroscope is interpolated onto the accelerometer's clock.
    #[arg(long, value_name = "FILE")]
    pub gyro: Option<PathBuf>,
    /// Calibration file (JSON) applied to each IMU before averaging.
    #[arg(long)]
    pub calibration: Option<PathBuf>,
}

// Parsed once per run: the size difference between the subcommands costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
pub enum Command {
    /// Track a walk with the IMU system and print distance, steps and loop misclosure.
    Track(TrackArgs),
    /// Calibrate the IMUs from a session of static poses and ~180° rotations (§2.1, Eqs. 3 and 5); prints the
    /// per-pose and per-rotation tables and writes the calibration file.
    Calibrate(CalibrateArgs),
    /// Convert any supported CSV into the Footpath recording format.
    Convert(ConvertArgs),
    /// Decode a raw byte capture of the board's serial stream (docs/PROTOCOL.md): print the frame counts, CRC
    /// errors, lost frames and the sample rate; optionally write the Footpath recording.
    Decode(DecodeArgs),
    /// Print the default settings as JSON, with the paper's values.
    Settings(SettingsArgs),
    /// Run the paper's experiments on simulated walks (3 seeded trials of Type 1 and Type 2) and print the
    /// analogues of Tables 1-3 beside the paper's numbers.
    Eval(EvalArgs),
    /// Simulate a calibration session (static poses and ~180° turns) of the raw device for `--seed`; writes the
    /// recording, `<stem>.truth.json` (the calibration that undoes the device's errors) and
    /// `<stem>.segments.csv`. A walk simulated with `sensors.imu.output = "raw"` and the same seed uses the same
    /// device.
    SimulateSession(SimulateSessionArgs),
    /// Simulate a scene: writes the recording (Footpath format) and its truth beside it.
    Simulate(SimulateArgs),
    /// Print a shell completion script, e.g. `footpath completions bash >
    /// ~/.local/share/bash-completion/completions/footpath` (bash, zsh, fish, elvish, powershell).
    Completions(CompletionsArgs),
}

/// Arguments of `footpath completions`.
#[derive(clap::Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    pub shell: clap_complete::Shell,
}

/// Arguments of `footpath track`.
#[derive(clap::Args)]
pub struct TrackArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Settings (a JSON file, or inline JSON starting with `{`); absent fields keep the paper's defaults.
    /// `footpath settings` prints them all; `docs/configs/indoors.json` turns on HDE for walks in buildings.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Change one setting by its dotted path, after --config: `--set ekf.hde_enabled=true`,
    /// `--set stance.detector=shoe`. Repeatable; checked as a settings file is.
    #[arg(long, value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print the summary as one JSON object on standard output (what the page's summary shows: distance,
    /// steps, misclosure, diagnostics, notes, warnings).
    #[arg(long)]
    pub json: bool,
    /// `imu` (the IMU system), `imu-us` (steps corrected by ultrasound between the feet, §2.5) or `iup`
    /// (the steps through the map-constrained particle filter, §2.6; needs --map).
    #[arg(long, default_value = "imu", value_parser = ["imu", "imu-us", "iup"])]
    pub mode: String,
    /// Floor plan for --mode iup: JSON (docs/MAPS.md) or SVG (lines, polylines, polygons, rects).
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Metres per SVG user unit, for an SVG --map.
    #[arg(long, allow_negative_numbers = true)]
    pub svg_scale: Option<f64>,
    /// Start pose `x_m,y_m,heading_deg` on the map (overrides the plan's `start`), e.g. `-1.5,2,90`.
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Steps the particle filter runs on: `imu` or `imu-us` (the paper's chain; needs ultrasound).
    #[arg(long, default_value = "imu", value_parser = ["imu", "imu-us"])]
    pub iup_input: String,
    /// How ultrasound enters: `fusion` (§2.5: a step from two fixes, fused with the IMU step; the weighting
    /// is `fusion` in --us-config) or `ekf` (the inter-foot ranges as EKF updates, beyond the paper).
    #[arg(long, default_value = "fusion", value_parser = ["fusion", "ekf"])]
    pub us_method: String,
    /// Ultrasound settings (JSON): geometry, trilateration, windows, fusion. `footpath settings --ultrasound`.
    #[arg(long)]
    pub us_config: Option<PathBuf>,
    /// Particle filter settings (JSON); absent fields keep the defaults. `footpath settings --particles`.
    #[arg(long)]
    pub pf_config: Option<PathBuf>,
    /// Particle filter seed (the filter is deterministic for a seed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the per-sample trajectory CSV here; a name ending in `.arrow`, `.feather` or `.ipc` writes it as
    /// an Arrow IPC file instead (the same columns and bits, for pandas `read_feather`, polars `read_ipc`;
    /// faster and half the size). With --mode imu the run streams (flat memory on any length; the file is
    /// written as `<out>.partial` and renamed when whole); --mode imu-us, iup and --footprints hold the whole
    /// walk.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The trajectory CSV's columns, comma-separated, in the order wanted: time, x, y, z, vx, vy, vz, roll,
    /// pitch, yaw, stance, statistic, threshold, sigma_x, sigma_y, sigma_z (default: all). Fewer columns
    /// write faster.
    #[arg(long, value_name = "KEYS")]
    pub columns_out: Option<String>,
    /// Write the per-step CSV here.
    #[arg(long)]
    pub steps: Option<PathBuf>,
    /// Write every measurement update of the IMU tracker here (CSV: kind, sample, time, dimension,
    /// innovation, NIS), to check the filter's consistency: the NIS of a d-dimensional update averages d.
    #[arg(long)]
    pub diagnostics: Option<PathBuf>,
    /// With --mode iup: write the filter's per-step CSV here (estimate, covariance, spread, particles,
    /// blocked particles, held-back steps).
    #[arg(long)]
    pub iup_steps: Option<PathBuf>,
    /// With --mode iup: write every particle cloud here (`step, x (m), y (m)`, the start as step 0; 8 bytes a
    /// particle a step in memory, about 30 on disk).
    #[arg(long)]
    pub particles_out: Option<PathBuf>,
    /// More recordings, or folders of them (every `.csv` directly inside): a batch run on every core, one row
    /// per recording in the summary table (--summary) and one trajectory each (--out-dir). A folder as the
    /// only input is a batch too.
    #[arg(value_name = "MORE")]
    pub more: Vec<PathBuf>,
    /// Batch: write `<name>.trajectory.csv` (or `.arrow`, with --out-format arrow) and `<name>.steps.csv` for
    /// each recording into this folder.
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Batch: the trajectories' format in --out-dir: `csv`, or `arrow` (Arrow IPC files).
    #[arg(long, value_parser = ["csv", "arrow"], default_value = "csv")]
    pub out_format: String,
    /// Batch: write the summary table (CSV, a row per recording) here; without it, it goes to standard output.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Batch: recordings tracked at once (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Measured footprints (`stride_no, gcp_x_m, gcp_y_m`, as gdins `_gcp.csv`): print per-step errors.
    #[arg(long, requires = "footprint_samples")]
    pub footprints: Option<PathBuf>,
    /// The sample index of each footprint's stance (`strideIndex` column, as gdins `_strideIndex_...csv`).
    #[arg(long, requires = "footprints")]
    pub footprint_samples: Option<PathBuf>,
}

/// Arguments of `footpath calibrate`.
#[derive(clap::Args)]
pub struct CalibrateArgs {
    /// Session recording: raw (uncalibrated) samples, any supported CSV.
    pub file: PathBuf,
    /// Column map: a JSON file, or inline JSON starting with `{`; it may give only part.
    #[arg(long)]
    pub columns: Option<String>,
    /// Sample rate, Hz, for a file without a time column.
    // A negative number is the flag's value (and refused by its check), not an unknown flag.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub sample_rate_hz: Option<f64>,
    /// Calibration settings (JSON); absent fields keep the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Device or board id written into the file (default: the recording's `device` metadata).
    #[arg(long)]
    pub device: Option<String>,
    /// Calibration file to write (JSON).
    #[arg(long)]
    pub out: PathBuf,
}

/// Arguments of `footpath convert`.
#[derive(clap::Args)]
pub struct ConvertArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Output file (Footpath format).
    #[arg(long)]
    pub out: PathBuf,
}

/// Arguments of `footpath decode`.
#[derive(clap::Args)]
pub struct DecodeArgs {
    /// The capture (the bytes as they came from the serial port).
    pub file: PathBuf,
    /// Write the decoded recording here (Footpath format).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Arguments of `footpath settings`.
#[derive(clap::Args)]
pub struct SettingsArgs {
    /// Print the particle filter's settings instead of the tracker's.
    #[arg(long, conflicts_with = "ultrasound")]
    pub particles: bool,
    /// Print the ultrasound (IMU/US) settings instead of the tracker's.
    #[arg(long)]
    pub ultrasound: bool,
}

/// Arguments of `footpath eval`.
#[derive(clap::Args)]
pub struct EvalArgs {
    /// Folder with `type1-gait-lab.json` and `type2-rooms.json`.
    #[arg(long, default_value = "www/scenes")]
    pub scenes: PathBuf,
    /// Seeds, one trial each.
    #[arg(long, value_delimiter = ',', default_values_t = [1u64, 2, 3])]
    pub seeds: Vec<u64>,
    /// Tracker settings (JSON); absent fields keep the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The simulated IMU for Tables 1-3: `seed-board` (the paper's error level, docs/SCENES.md), `ideal` (white
    /// noise and the paper's calibration residuals only) or `scene` (as the scene files say).
    #[arg(long, default_value = "seed-board", value_parser = ["seed-board", "ideal", "scene"])]
    pub imu_model: String,
    /// Replace the section between `<!-- eval:begin -->` and `<!-- eval:end -->` in this Markdown file.
    #[arg(long)]
    pub update: Option<PathBuf>,
}

/// Arguments of `footpath simulate-session`.
#[derive(clap::Args)]
pub struct SimulateSessionArgs {
    /// Session settings (JSON, docs/SCENES.md); absent fields keep the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Random seed: the device and the session.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Recording to write (Footpath format).
    #[arg(long)]
    pub out: PathBuf,
    /// Write the sensors as the board's raw ADC counts (ADXL345 256 counts per g, ITG-3200 14.375 counts per
    /// deg/s, with zero offsets), to try `calibrate` and `track --calibration` on counts.
    #[arg(long)]
    pub counts: bool,
}

/// Arguments of `footpath simulate`.
#[derive(clap::Args)]
pub struct SimulateArgs {
    /// Scene file (JSON, docs/SCENES.md), e.g. www/scenes/type1-gait-lab.json.
    pub scene: PathBuf,
    /// Random seed; the same seed gives the same walk and noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Recording to write (Footpath format). The truth goes to `<stem>.truth.csv` and
    /// `<stem>.truth-steps.csv`, the floor plan to `<stem>.map.json`.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace the scene's IMU with this model: `seed-board` (the paper's error level) or `ideal`
    /// (docs/SCENES.md, "The IMU model"). Without it, the scene's `sensors.imu` is used as written.
    #[arg(long)]
    pub imu_model: Option<footpath::eval::simulator::imu::ImuModelKind>,
}

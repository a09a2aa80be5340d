//! The wasm edge (crate `footpath-wasm`): thin wrappers that convert at the boundary. Bulk data crosses as flat typed arrays
//! (layouts in docs/API.md); settings and reports as plain JS objects; errors as JS `Error`.
//!
//! This file is the core half: CSV import, tracking (batch, with progress, streaming) and the exports, what the
//! page's first trajectory needs. `lab.rs` (feature `lab`, on by default) adds the rest: calibration files,
//! ultrasound, captures, the simulator, floor plans, IUP, truth, live sessions and the benchmarks.
#![cfg(target_arch = "wasm32")]
#![deny(missing_docs)]
use footpath::calibration::{calibrate_and_average, CalibrationFile, ImuSamples};
use footpath::estimator::{track, Step, TrackSample, Tracker, TrackerSettings, Trajectory};
use footpath::recording::{csv_import, import_csv, ColumnMap, Recording};
use js_sys::{Float64Array, Uint8Array};
use serde::Serialize;
use wasm_bindgen::prelude::*;

#[cfg(feature = "lab")]
mod bench;
#[cfg(feature = "lab")]
mod lab;
mod stream;
mod types;
#[cfg(feature = "lab")]
pub use bench::*;
#[cfg(feature = "lab")]
pub use lab::*;
pub use stream::*;

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsError> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(js_err)
}

fn settings_from(v: JsValue) -> Result<TrackerSettings, JsError> {
    let s: TrackerSettings = optional_json(&v, "settings")?;
    s.validate().map_err(js_err)?;
    Ok(s)
}

/// Through JSON text, so unknown fields are rejected (serde-wasm-bindgen skips them) and messages say where.
/// `v` as settings of type `T`, or the defaults when it is `null` or `undefined`.
fn optional_json<T: serde::de::DeserializeOwned + Default>(
    v: &JsValue,
    what: &str,
) -> Result<T, JsError> {
    if v.is_undefined() || v.is_null() {
        Ok(T::default())
    } else {
        from_json_value(v, what)
    }
}

fn from_json_value<T: serde::de::DeserializeOwned>(v: &JsValue, what: &str) -> Result<T, JsError> {
    let text: String = js_sys::JSON::stringify(v)
        .map_err(|_| js_err(format!("{what}: not JSON-serialisable")))?
        .into();
    serde_json::from_str(&text).map_err(|e| js_err(format!("{what}: {e}")))
}

fn flat3(v: &[[f64; 3]]) -> Float64Array {
    // Safe copy: `as_flattened` gives the [x0, y0, z0, x1, ...] layout documented in docs/API.md.
    Float64Array::from(v.as_flattened())
}

/// This build's version (the crate's), for files that record what made them.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The paper's default settings as a plain object.
#[wasm_bindgen(js_name = defaultSettings)]
pub fn default_settings() -> Result<JsValue, JsError> {
    to_js(&TrackerSettings::default())
}

/// The indoor preset (the defaults with HDE on; `docs/configs/indoors.json`)
/// as a plain object.
#[wasm_bindgen(js_name = indoorSettings)]
pub fn indoor_settings() -> Result<JsValue, JsError> {
    to_js(&TrackerSettings::indoors())
}

/// Column names of a CSV file (two header rows joined by `/`), for the column-map dialog.
#[wasm_bindgen(js_name = readHeader)]
pub fn read_header(file: &str, bytes: &[u8]) -> Result<Vec<String>, JsError> {
    csv_import::read_header(file, bytes, None).map_err(js_err)
}

/// The column map a file opens with: recognised from its header, units the header lacks inferred from its first
/// rows. Throws, naming what is missing, when it cannot.
#[wasm_bindgen(js_name = detectColumnMap, unchecked_return_type = "ColumnMap")]
pub fn detect_column_map(file: &str, bytes: &[u8]) -> Result<JsValue, JsError> {
    to_js(&footpath::recording::detect_column_map(file, bytes).map_err(js_err)?)
}

/// An imported recording.
#[wasm_bindgen]
pub struct RawRecording {
    rec: Recording,
    report: csv_import::ImportReport,
}

/// Import a CSV (Footpath format or generic); `columnMap` is optional (detected from headers when absent).
#[wasm_bindgen(js_name = importCsv)]
pub fn import(file: &str, bytes: &[u8], column_map: JsValue) -> Result<RawRecording, JsError> {
    let map: Option<ColumnMap> = if column_map.is_undefined() || column_map.is_null() {
        None
    } else {
        Some(from_json_value(&column_map, "column map")?)
    };
    let (rec, report) = import_csv(file, bytes, map.as_ref()).map_err(js_err)?;
    Ok(RawRecording { rec, report })
}

/// What a file's first bytes say it is when it is not CSV text (`a gzip archive: …`, `binary data, …`), or
/// `undefined` for text: the page sends binary data to the capture decoder, and names the rest.
#[wasm_bindgen(js_name = notText)]
pub fn not_text(head: &[u8]) -> Option<String> {
    footpath::recording::sniff::not_text(
        &head[..head.len().min(footpath::recording::sniff::HEAD_BYTES)],
    )
    .map(str::to_string)
}

/// A recording whose accelerometer and gyroscope were saved to two files (Sensor Logger, phyphox): the
/// gyroscope interpolated onto the accelerometer's clock; the report's notes say what was read and merged.
#[wasm_bindgen(js_name = importSeparate)]
pub fn import_separate(
    accel_file: &str,
    accel_bytes: &[u8],
    gyro_file: &str,
    gyro_bytes: &[u8],
) -> Result<RawRecording, JsError> {
    let (rec, report) = footpath::recording::separate_sensors::import_separate(
        accel_file,
        accel_bytes,
        gyro_file,
        gyro_bytes,
    )
    .map_err(js_err)?;
    Ok(RawRecording { rec, report })
}

/// Recording from flat arrays: `time_s` (n), `accel_mps2` and `gyro_radps` (3n, x y z per sample).
#[wasm_bindgen(js_name = recordingFromArrays)]
pub fn recording_from_arrays(
    time_s: &[f64],
    accel_mps2: &[f64],
    gyro_radps: &[f64],
) -> Result<RawRecording, JsError> {
    let n = time_s.len();
    if accel_mps2.len() != 3 * n || gyro_radps.len() != 3 * n {
        return Err(js_err(format!(
            "arrays: accel ({}) and gyro ({}) need 3 x {n} values",
            accel_mps2.len(),
            gyro_radps.len()
        )));
    }
    let triples = |v: &[f64]| {
        v.chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect::<Vec<_>>()
    };
    let rec = Recording {
        time_s: time_s.to_vec(),
        imus: vec![footpath::recording::ImuStream {
            accel_in_body_mps2: triples(accel_mps2),
            gyro_in_body_radps: triples(gyro_radps),
        }],
        ..Default::default()
    };
    Ok(RawRecording {
        rec,
        report: csv_import::ImportReport {
            samples: n,
            ..Default::default()
        },
    })
}

impl RawRecording {
    /// The samples calibrated with `calibration` (a calibration file's JSON text) when given, and averaged.
    fn calibrated(&self, calibration: Option<String>) -> Result<ImuSamples, JsError> {
        let cal = calibration_from(calibration)?;
        calibrate_and_average(&self.rec, cal.as_ref()).map_err(js_err)
    }
}

#[wasm_bindgen]
impl RawRecording {
    /// Number of IMU samples.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> usize {
        self.rec.len()
    }
    /// Number of IMUs.
    #[wasm_bindgen(getter, js_name = imuCount)]
    pub fn imu_count(&self) -> usize {
        self.rec.imus.len()
    }
    /// Number of ultrasound pulses (0 when the recording has none; `trackImuUs` needs some).
    #[wasm_bindgen(getter, js_name = ultrasoundCount)]
    pub fn ultrasound_count(&self) -> usize {
        self.rec.ultrasound.len()
    }
    /// Sample times, s.
    #[wasm_bindgen(js_name = timeS)]
    pub fn time_s(&self) -> Float64Array {
        Float64Array::from(&self.rec.time_s[..])
    }
    /// IMU `imu`'s specific force, m/s^2, flat x y z per sample.
    #[wasm_bindgen(js_name = accelMps2)]
    pub fn accel_mps2(&self, imu: usize) -> Result<Float64Array, JsError> {
        let s = self
            .rec
            .imus
            .get(imu)
            .ok_or_else(|| js_err(format!("no IMU {imu}")))?;
        Ok(flat3(&s.accel_in_body_mps2))
    }
    /// IMU `imu`'s angular rate, rad/s, flat x y z per sample.
    #[wasm_bindgen(js_name = gyroRadps)]
    pub fn gyro_radps(&self, imu: usize) -> Result<Float64Array, JsError> {
        let s = self
            .rec
            .imus
            .get(imu)
            .ok_or_else(|| js_err(format!("no IMU {imu}")))?;
        Ok(flat3(&s.gyro_in_body_radps))
    }
    /// The import report: warnings, dropped rows, gaps, the column map used.
    #[wasm_bindgen(unchecked_return_type = "ImportReport")]
    pub fn report(&self) -> Result<JsValue, JsError> {
        to_js(&self.report)
    }
    /// Metadata lines.
    #[wasm_bindgen(unchecked_return_type = "Record<string, string>")]
    pub fn metadata(&self) -> Result<JsValue, JsError> {
        to_js(&self.rec.metadata)
    }
    /// Run the IMU system. `settings` and `calibration` (a calibration file's JSON text) are optional.
    pub fn track(
        &self,
        settings: JsValue,
        calibration: Option<String>,
    ) -> Result<RawTrajectory, JsError> {
        let settings = settings_from(settings)?;
        let samples = self.calibrated(calibration)?;
        let t = track(&samples, self.rec.proximity.as_ref(), &settings).map_err(js_err)?;
        Ok(RawTrajectory { t, us: None })
    }
    /// `track` that calls `progress(done, total)` (in samples) every 4096 samples and at the end, so a worker
    /// can post a progress bar's value while a long recording is processed. It also keeps every update's record
    /// (`updateTimesS`, `updateNis`).
    #[wasm_bindgen(js_name = trackWithProgress)]
    pub fn track_with_progress(
        &self,
        settings: JsValue,
        calibration: Option<String>,
        progress: &js_sys::Function,
    ) -> Result<RawTrajectory, JsError> {
        let settings = settings_from(settings)?;
        let samples = self.calibrated(calibration)?;
        // The update log rides along (a few records per stance), for the page's consistency plot.
        let options = footpath::estimator::BatchOptions {
            log_updates: true,
            ..Default::default()
        };
        let t = footpath::estimator::track_aided(
            &samples,
            self.rec.proximity.as_ref(),
            options,
            &settings,
            &mut |done, total| {
                // A throwing callback must not stop the tracking: its error is ignored.
                let _ = progress.call2(
                    &JsValue::NULL,
                    &(done as f64).into(),
                    &(total as f64).into(),
                );
            },
        )
        .map_err(js_err)?;
        Ok(RawTrajectory { t, us: None })
    }
}

/// A calibration file's JSON text, read.
#[cfg(feature = "lab")]
fn calibration_from(text: Option<String>) -> Result<Option<CalibrationFile>, JsError> {
    text.map(|t| CalibrationFile::from_json("calibration", &t).map_err(js_err))
        .transpose()
}

/// The first module has no calibration reader (the page sends calibrated work to the whole API).
#[cfg(not(feature = "lab"))]
fn calibration_from(text: Option<String>) -> Result<Option<CalibrationFile>, JsError> {
    match text {
        None => Ok(None),
        Some(_) => Err(js_err(
            "calibration: footpath_core does not read calibration files; use footpath.js, the whole API",
        )),
    }
}

/// The values of one step in [`RawTrajectory::steps`] (and the live session's), in order, with their units.
pub const STEP_FIELD_NAMES: [&str; 8] = [
    "index",
    "time_s",
    "x_m",
    "y_m",
    "z_m",
    "heading_rad",
    "length_m",
    "heading_change_rad",
];

/// Values per step in [`RawTrajectory::steps`].
pub const STEP_FIELDS: usize = STEP_FIELD_NAMES.len();

/// The names of the values of one step in the flat step arrays, in order (`steps()`, `drainSteps()`): the
/// page reads the layout from here instead of repeating it.
#[wasm_bindgen(js_name = stepFields)]
pub fn step_fields() -> Vec<String> {
    STEP_FIELD_NAMES.iter().map(|s| s.to_string()).collect()
}

/// The settings' schema: `{groups: [[key, title]], settings: [{path, label, unit, min, min_exclusive, max,
/// max_exclusive, choices, help}]}`, every tracker setting in the page's order. The settings panel is made
/// from it.
#[wasm_bindgen(js_name = settingsSchema)]
pub fn settings_schema() -> Result<JsValue, JsError> {
    #[derive(Serialize)]
    struct Schema {
        groups: &'static [(&'static str, &'static str)],
        settings: &'static [footpath::estimator::schema::SettingInfo],
    }
    to_js(&Schema {
        groups: footpath::estimator::schema::TRACKER_SETTING_GROUPS,
        settings: footpath::estimator::schema::TRACKER_SETTINGS,
    })
}

fn steps_flat(steps: &[Step]) -> Float64Array {
    let mut v = Vec::with_capacity(steps.len() * STEP_FIELDS);
    for s in steps {
        // In the order of STEP_FIELD_NAMES.
        v.extend_from_slice(&[
            s.index as f64,
            s.time_s,
            s.pos_in_nav_m[0],
            s.pos_in_nav_m[1],
            s.pos_in_nav_m[2],
            s.heading_rad,
            s.length_m,
            s.heading_change_rad,
        ]);
    }
    Float64Array::from(&v[..])
}

/// A tracked trajectory.
#[wasm_bindgen]
pub struct RawTrajectory {
    t: Trajectory,
    /// The IMU/US fusion's per-step record, when it made this trajectory (always `None` without `lab`).
    #[cfg_attr(not(feature = "lab"), allow(dead_code))]
    us: Option<Vec<footpath::systems::imu_us::UltrasoundStep>>,
}

impl RawTrajectory {
    fn updates<'a>(
        &'a self,
        kind: &'a str,
    ) -> impl Iterator<Item = &'a footpath::estimator::UpdateRecord> + 'a {
        self.t.updates.iter().filter(move |u| u.kind == kind)
    }
}

#[wasm_bindgen]
impl RawTrajectory {
    /// Number of samples.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> usize {
        self.t.time_s.len()
    }
    /// Times, s.
    #[wasm_bindgen(js_name = timeS)]
    pub fn time_s(&self) -> Float64Array {
        Float64Array::from(&self.t.time_s[..])
    }
    /// Positions, m, nav frame, flat x y z per sample.
    #[wasm_bindgen(js_name = positionsM)]
    pub fn positions_m(&self) -> Float64Array {
        flat3(&self.t.pos_in_nav_m)
    }
    /// The filter's 1-sigma position, m, nav frame, flat x y z per sample (as of its last propagation of P).
    #[wasm_bindgen(js_name = positionStdM)]
    pub fn position_std_m(&self) -> Float64Array {
        let sd: Vec<[f64; 3]> = (0..self.t.time_s.len())
            .map(|i| self.t.pos_std_m(i))
            .collect();
        flat3(&sd)
    }
    /// Times of the updates of one `kind` (`zupt`, `zaru`, `level`, `hdr`, `hde`), s; empty unless the run kept
    /// its update log (`trackWithProgress` does).
    #[wasm_bindgen(js_name = updateTimesS)]
    pub fn update_times_s(&self, kind: &str) -> Float64Array {
        let v: Vec<f64> = self.updates(kind).map(|u| u.time_s).collect();
        Float64Array::from(&v[..])
    }
    /// The normalised innovation squared of each update of `kind`, in the order of `updateTimesS` (a consistent
    /// filter's d-dimensional NIS averages d).
    #[wasm_bindgen(js_name = updateNis)]
    pub fn update_nis(&self, kind: &str) -> Float64Array {
        let v: Vec<f64> = self.updates(kind).map(|u| u.nis).collect();
        Float64Array::from(&v[..])
    }
    /// Velocities, m/s, nav frame, flat x y z per sample.
    #[wasm_bindgen(js_name = velocitiesMps)]
    pub fn velocities_mps(&self) -> Float64Array {
        flat3(&self.t.vel_in_nav_mps)
    }
    /// Attitude quaternions `nav_from_body`, flat w x y z per sample.
    #[wasm_bindgen(js_name = attitudeWxyz)]
    pub fn attitude_wxyz(&self) -> Float64Array {
        Float64Array::from(self.t.nav_from_body_wxyz.as_flattened())
    }
    /// Roll, pitch, yaw, rad, flat per sample.
    #[wasm_bindgen(js_name = attitudeRad)]
    pub fn attitude_rad(&self) -> Float64Array {
        let v: Vec<[f64; 3]> = (0..self.t.time_s.len())
            .map(|i| self.t.roll_pitch_yaw_rad(i))
            .collect();
        flat3(&v)
    }
    /// Stance flags, 1 = stance.
    pub fn stance(&self) -> Uint8Array {
        let v: Vec<u8> = self.t.stance.iter().map(|&b| u8::from(b)).collect();
        Uint8Array::from(&v[..])
    }
    /// Detector statistic per sample (log10 T, or |ω| in deg/s for the paper's detector).
    #[wasm_bindgen(js_name = stanceStatistic)]
    pub fn stance_statistic(&self) -> Float64Array {
        Float64Array::from(&self.t.stance_statistic[..])
    }
    /// Detector threshold per sample, same units.
    #[wasm_bindgen(js_name = stanceThreshold)]
    pub fn stance_threshold(&self) -> Float64Array {
        Float64Array::from(&self.t.stance_threshold[..])
    }
    /// Steps, flat, [`STEP_FIELDS`] per step: index, time s, x, y, z m, heading rad, length m, heading change rad.
    pub fn steps(&self) -> Float64Array {
        steps_flat(&self.t.steps)
    }
    /// Steps as objects (for display; use `steps()` for bulk work).
    #[wasm_bindgen(js_name = stepList, unchecked_return_type = "Step[]")]
    pub fn step_list(&self) -> Result<JsValue, JsError> {
        to_js(&self.t.steps)
    }
    /// Diagnostics and a summary: distance, steps, loop misclosure, and warnings when the path is one no person
    /// walks (the CLI's text).
    #[wasm_bindgen(unchecked_return_type = "Summary")]
    pub fn summary(&self) -> Result<JsValue, JsError> {
        let (distance_m, steps, duration_s) = (
            self.t.path_length_m(),
            self.t.step_count(),
            self.t.duration_s(),
        );
        let misclosure = self.t.loop_misclosure();
        summary_js(
            distance_m,
            steps,
            duration_s,
            misclosure,
            &self.t.diagnostics,
            footpath::estimator::trajectory::implausible_result(
                distance_m,
                steps,
                duration_s,
                misclosure.full_m,
            )
            .into_iter()
            .chain(self.t.diagnostics.warnings())
            .collect(),
        )
    }
    /// Trajectory CSV with units in the header.
    #[wasm_bindgen(js_name = toCsv)]
    pub fn to_csv(&self) -> String {
        footpath::export::trajectory_csv(&self.t)
    }
    /// Steps CSV.
    #[wasm_bindgen(js_name = stepsCsv)]
    pub fn steps_csv(&self) -> String {
        footpath::export::steps_csv(&self.t)
    }
    /// GeoJSON in the local metric frame: the path (at most `maxPathPoints` points) and a Point per step.
    #[wasm_bindgen(js_name = toGeojson)]
    pub fn to_geojson(&self, max_path_points: usize) -> String {
        footpath::export::trajectory_geojson(&self.t, max_path_points)
    }
}

/// The `Summary` object of a trajectory (its interface in types.rs).
fn summary_js(
    distance_m: f64,
    steps: usize,
    duration_s: f64,
    misclosure: footpath::eval::metrics::Misclosure,
    diagnostics: &footpath::estimator::Diagnostics,
    warnings: Vec<String>,
) -> Result<JsValue, JsError> {
    #[derive(Serialize)]
    struct Summary<'a> {
        distance_m: f64,
        steps: usize,
        duration_s: f64,
        misclosure: footpath::eval::metrics::Misclosure,
        diagnostics: &'a footpath::estimator::Diagnostics,
        warnings: Vec<String>,
    }
    to_js(&Summary {
        distance_m,
        steps,
        duration_s,
        misclosure,
        diagnostics,
        warnings,
    })
}

/// Streaming tracker: push chunks of calibrated samples, drain what is final.
#[wasm_bindgen]
pub struct StreamTracker {
    inner: Tracker,
    samples: Vec<TrackSample>,
}

#[wasm_bindgen]
impl StreamTracker {
    /// A tracker for samples at about `sampleRateHz`.
    #[wasm_bindgen(constructor)]
    pub fn new(settings: JsValue, sample_rate_hz: f64) -> Result<StreamTracker, JsError> {
        let s = settings_from(settings)?;
        Ok(Self {
            inner: Tracker::new(&s, sample_rate_hz).map_err(js_err)?,
            samples: Vec::new(),
        })
    }
    /// Push a chunk: `time_s` (k), `accel_mps2` and `gyro_radps` (3k).
    pub fn push(
        &mut self,
        time_s: &[f64],
        accel_mps2: &[f64],
        gyro_radps: &[f64],
    ) -> Result<(), JsError> {
        let k = time_s.len();
        if accel_mps2.len() != 3 * k || gyro_radps.len() != 3 * k {
            return Err(js_err(format!("push: accel and gyro need 3 x {k} values")));
        }
        for i in 0..k {
            let a = [
                accel_mps2[3 * i],
                accel_mps2[3 * i + 1],
                accel_mps2[3 * i + 2],
            ];
            let g = [
                gyro_radps[3 * i],
                gyro_radps[3 * i + 1],
                gyro_radps[3 * i + 2],
            ];
            self.inner.push(time_s[i], a, g, None).map_err(js_err)?;
        }
        self.samples.extend(self.inner.drain_samples());
        Ok(())
    }
    /// End of data.
    pub fn finish(&mut self) {
        self.inner.finish();
        self.samples.extend(self.inner.drain_samples());
    }
    /// Positions finalised since the last drain, flat x y z, m.
    #[wasm_bindgen(js_name = drainPositionsM)]
    pub fn drain_positions_m(&mut self) -> Float64Array {
        let v: Vec<[f64; 3]> = self.samples.drain(..).map(|s| s.pos_in_nav_m).collect();
        flat3(&v)
    }
    /// Steps finalised since the last drain, flat as [`RawTrajectory::steps`].
    #[wasm_bindgen(js_name = drainSteps)]
    pub fn drain_steps(&mut self) -> Float64Array {
        steps_flat(&self.inner.drain_steps())
    }
    /// The step of a stance that has just ended, before the detector's flicker hold confirms it: one row as
    /// [`RawTrajectory::steps`], or empty. It later drains unchanged, or is withdrawn (the stance went on).
    #[wasm_bindgen(js_name = tentativeStep)]
    pub fn tentative_step(&self) -> Float64Array {
        steps_flat(self.inner.tentative_step().as_slice())
    }
}

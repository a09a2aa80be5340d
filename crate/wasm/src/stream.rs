//! A CSV file tracked as it is read, for the page's worker: the file never enters wasm memory whole, and the
//! per-sample results go straight into typed arrays sized by the first pass. Memory is about 61 bytes a sample
//! (what the page draws) instead of the file, the recording and the trajectory at once.
use super::{from_json_value, js_err, settings_from, steps_flat, summary_js};
use footpath::estimator::Step;
use footpath::recording::clock_scan::{scan_clock, Clock};
use footpath::recording::csv_import::{read_metadata, CsvRows, Source};
use footpath::recording::ColumnMap;
use footpath::systems::imu_stream::{track_rows, Drained, Reading, Streamed};
use js_sys::{Float32Array, Float64Array, Uint8Array};
use std::io::{BufReader, Read};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// A file read through JS, a range at a time: `read(offset, length)` returns a `Uint8Array` of at most
/// `length` bytes from `offset` (empty at the end). In a worker, `FileReaderSync` over `file.slice` does it.
#[wasm_bindgen]
pub struct FileSource {
    read: js_sys::Function,
    size_bytes: f64,
}

#[wasm_bindgen]
impl FileSource {
    /// A source of `sizeBytes` bytes read by `read(offset, length)`.
    #[wasm_bindgen(constructor)]
    pub fn new(read: js_sys::Function, size_bytes: f64) -> FileSource {
        Self { read, size_bytes }
    }
}

/// Bytes asked of JS at a time.
const READ_BYTES: usize = 1 << 20;

/// A reader from the start of a [`FileSource`].
struct SourceReader<'a> {
    source: &'a FileSource,
    offset: f64,
}

impl Read for SourceReader<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let want = buf
            .len()
            .min((self.source.size_bytes - self.offset).max(0.0) as usize);
        if want == 0 {
            return Ok(0);
        }
        let got = self
            .source
            .read
            .call2(&JsValue::NULL, &self.offset.into(), &(want as f64).into())
            .map_err(|e| {
                let message = match e.dyn_ref::<js_sys::Error>() {
                    Some(error) => String::from(error.message()),
                    None => e
                        .as_string()
                        .unwrap_or_else(|| "the file could not be read".into()),
                };
                std::io::Error::other(message)
            })?;
        let bytes = Uint8Array::new(&got);
        let n = (bytes.length() as usize).min(want);
        bytes.subarray(0, n as u32).copy_to(&mut buf[..n]);
        self.offset += n as f64;
        Ok(n)
    }
}

fn open<'a>(
    file: &str,
    source: &'a FileSource,
    map: Option<&ColumnMap>,
) -> footpath::Result<CsvRows<Source<'a>>> {
    let reader = SourceReader {
        source,
        offset: 0.0,
    };
    // The whole-file import's reader type: the row reader is compiled once into the module.
    CsvRows::open(
        file,
        Box::new(BufReader::with_capacity(READ_BYTES, reader)),
        map,
    )
}

/// The column map `source` opens with, as `detectColumnMap` gives it for the whole file.
#[wasm_bindgen(js_name = detectColumnMapIn, unchecked_return_type = "ColumnMap")]
pub fn detect_column_map_in(file: &str, source: &FileSource) -> Result<JsValue, JsError> {
    let rows = open(file, source, None).map_err(js_err)?;
    super::to_js(&rows.into_report().column_map)
}

/// The checks and the first pass of a streamed file: its version, its clock; then its rows, opened again.
fn first_pass<'a>(
    file: &str,
    source: &'a FileSource,
    column_map: &JsValue,
) -> Result<(Clock, CsvRows<Source<'a>>), JsError> {
    let map: Option<ColumnMap> = if column_map.is_undefined() || column_map.is_null() {
        None
    } else {
        Some(from_json_value(column_map, "column map")?)
    };
    let mut head = Vec::new();
    SourceReader {
        source,
        offset: 0.0,
    }
    .take(1 << 20)
    .read_to_end(&mut head)
    .map_err(|e| js_err(format!("{file}: {e}")))?;
    footpath::recording::footpath_format::check_version(file, &read_metadata(&head))
        .map_err(js_err)?;
    let clock: Clock =
        scan_clock(file, &mut || open(file, source, map.as_ref())).map_err(js_err)?;
    let rows = open(file, source, map.as_ref()).map_err(js_err)?;
    Ok((clock, rows))
}

/// Bytes of CSV text handed to JS at a time by [`export_stream`].
const EXPORT_CHUNK_BYTES: usize = 4 << 20;

/// The trajectory CSV (`format` `"trajectory-csv"`) or the steps CSV (`"steps-csv"`) of the CSV `file` read
/// from `source`, tracked again as it is read: `onChunk(Uint8Array)` gets the text's UTF-8 bytes about 4 MiB at
/// a time, so neither the file nor the output is ever held whole in wasm. The text is
/// `RawTrajectory.toCsv()` / `.stepsCsv()`'s of the same walk, byte for byte.
#[wasm_bindgen(js_name = exportStream)]
pub fn export_stream(
    file: &str,
    source: &FileSource,
    column_map: JsValue,
    settings: JsValue,
    format: &str,
    on_chunk: &js_sys::Function,
) -> Result<(), JsError> {
    use footpath::export::{self, Formatter, TrajectoryColumns};
    let trajectory = match format {
        "trajectory-csv" => true,
        "steps-csv" => false,
        other => return Err(js_err(format!("exportStream: unknown format \"{other}\""))),
    };
    let (clock, rows) = first_pass(file, source, &column_map)?;
    let settings = settings_from(settings)?;
    let columns = TrajectoryColumns::default();
    let mut text = String::with_capacity(EXPORT_CHUNK_BYTES + (1 << 16));
    text.push_str(&if trajectory {
        columns.header()
    } else {
        export::STEPS_CSV_HEADER.to_string()
    });
    let mut f = Formatter::default();
    let hand_on = |text: &mut String, last: bool| -> footpath::Result<()> {
        if text.len() >= EXPORT_CHUNK_BYTES || (last && !text.is_empty()) {
            on_chunk
                .call1(&JsValue::NULL, &Uint8Array::from(text.as_bytes()).into())
                .map_err(|_| footpath::Error::File {
                    file: file.to_string(),
                    message: "the export's receiver failed".into(),
                })?;
            text.clear();
        }
        Ok(())
    };
    track_rows(file, rows, &clock, None, &settings, false, &mut |_, d| {
        if trajectory {
            for s in &d.samples {
                columns.push_row(&mut text, &mut f, s);
            }
        } else {
            export::push_step_rows(&mut text, &mut f, &d.steps);
        }
        hand_on(&mut text, false)
    })
    .map_err(js_err)?;
    hand_on(&mut text, true).map_err(js_err)
}

/// The per-sample arrays, filled as the tracker finalises samples.
struct Columns {
    time_s: Float64Array,
    positions_m: Float64Array,
    position_std_m: Float32Array,
    stance: Uint8Array,
    statistic: Float32Array,
    threshold: Float32Array,
    gyro_dps: Float32Array,
    accel_mps2: Float32Array,
    /// Samples and readings written so far.
    samples: u32,
    readings: u32,
}

impl Columns {
    fn new(n: u32) -> Self {
        Self {
            time_s: Float64Array::new_with_length(n),
            positions_m: Float64Array::new_with_length(3 * n),
            position_std_m: Float32Array::new_with_length(3 * n),
            stance: Uint8Array::new_with_length(n),
            statistic: Float32Array::new_with_length(n),
            threshold: Float32Array::new_with_length(n),
            gyro_dps: Float32Array::new_with_length(n),
            accel_mps2: Float32Array::new_with_length(n),
            samples: 0,
            readings: 0,
        }
    }

    /// The magnitudes of the readings the tracker was given, for the trace: |ω| in deg/s, |f| in m/s².
    fn push_readings(&mut self, readings: &[Reading]) -> Result<(), footpath::Error> {
        let at = self.readings;
        let end = at + readings.len() as u32;
        if end > self.time_s.length() {
            return Err(changed());
        }
        let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let gyro: Vec<f32> = readings
            .iter()
            .map(|r| (norm(r.gyro_in_body_radps).to_degrees()) as f32)
            .collect();
        let accel: Vec<f32> = readings
            .iter()
            .map(|r| norm(r.accel_in_body_mps2) as f32)
            .collect();
        self.gyro_dps.subarray(at, end).copy_from(&gyro);
        self.accel_mps2.subarray(at, end).copy_from(&accel);
        self.readings = end;
        Ok(())
    }

    fn push_samples(&mut self, d: &Drained) -> Result<(), footpath::Error> {
        let at = self.samples;
        let end = at + d.samples.len() as u32;
        if end > self.time_s.length() {
            return Err(changed());
        }
        let s = &d.samples;
        let time: Vec<f64> = s.iter().map(|s| s.time_s).collect();
        let pos: Vec<f64> = s.iter().flat_map(|s| s.pos_in_nav_m).collect();
        let std: Vec<f32> = s
            .iter()
            .flat_map(|s| footpath::estimator::trajectory::pos_std_m(s.pos_cov_xx_xy_yy_zz_m2))
            .map(|v| v as f32)
            .collect();
        let stance: Vec<u8> = s.iter().map(|s| u8::from(s.stance.stance)).collect();
        let statistic: Vec<f32> = s.iter().map(|s| s.stance.statistic as f32).collect();
        let threshold: Vec<f32> = s.iter().map(|s| s.stance.threshold as f32).collect();
        self.time_s.subarray(at, end).copy_from(&time);
        self.positions_m.subarray(3 * at, 3 * end).copy_from(&pos);
        self.position_std_m
            .subarray(3 * at, 3 * end)
            .copy_from(&std);
        self.stance.subarray(at, end).copy_from(&stance);
        self.statistic.subarray(at, end).copy_from(&statistic);
        self.threshold.subarray(at, end).copy_from(&threshold);
        self.samples = end;
        Ok(())
    }
}

/// More samples than the first pass counted: the file changed while it was read.
fn changed() -> footpath::Error {
    footpath::Error::File {
        file: "input".into(),
        message: "the file changed while it was read (more samples than its first pass found)"
            .into(),
    }
}

/// A recording tracked as it was read ([`trackStream`]).
#[wasm_bindgen]
pub struct StreamedTrack {
    columns: Columns,
    steps: Vec<Step>,
    zupt_time_s: Vec<f64>,
    zupt_nis: Vec<f64>,
    streamed: Streamed,
}

/// Track the CSV `file` read from `source` as it is read (the IMU system, `--mode imu`), with `columnMap`
/// (detected from the header when absent) and `settings` (the defaults when absent); `progress(done, total)`
/// in samples every 4096. The figures are `importCsv(...).trackWithProgress(...)`'s, to the bit; the file is read
/// twice (its time column first, for the sample clock) and never held.
#[wasm_bindgen(js_name = trackStream)]
pub fn track_stream(
    file: &str,
    source: &FileSource,
    column_map: JsValue,
    settings: JsValue,
    progress: &js_sys::Function,
) -> Result<StreamedTrack, JsError> {
    let (clock, rows) = first_pass(file, source, &column_map)?;
    let settings = settings_from(settings)?;
    let total = clock.samples;
    let mut columns = Columns::new(total as u32);
    let (mut steps, mut zupt_time_s, mut zupt_nis) = (Vec::new(), Vec::new(), Vec::new());
    let streamed = track_rows(
        file,
        rows,
        &clock,
        None,
        &settings,
        true,
        &mut |readings, drained| {
            columns.push_readings(readings)?;
            columns.push_samples(&drained)?;
            for u in drained.updates.iter().filter(|u| u.kind == "zupt") {
                zupt_time_s.push(u.time_s);
                zupt_nis.push(u.nis);
            }
            steps.extend(drained.steps);
            // A throwing callback must not stop the tracking: its error is ignored.
            let _ = progress.call2(
                &JsValue::NULL,
                &(columns.readings as f64).into(),
                &(total as f64).into(),
            );
            Ok(())
        },
    )
    .map_err(js_err)?;
    Ok(StreamedTrack {
        columns,
        steps,
        zupt_time_s,
        zupt_nis,
        streamed,
    })
}

#[wasm_bindgen]
impl StreamedTrack {
    /// Number of samples.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> usize {
        self.columns.samples as usize
    }
    /// The import report (as `RawRecording.report()`).
    #[wasm_bindgen(unchecked_return_type = "ImportReport")]
    pub fn report(&self) -> Result<JsValue, JsError> {
        super::to_js(&self.streamed.report)
    }
    /// The summary (as `RawTrajectory.summary()`).
    #[wasm_bindgen(unchecked_return_type = "Summary")]
    pub fn summary(&self) -> Result<JsValue, JsError> {
        let w = &self.streamed.walk;
        summary_js(
            w.path_m,
            w.step_count(),
            w.duration_s(),
            w.misclosure(),
            &self.streamed.diagnostics,
            w.warnings(&self.streamed.diagnostics),
        )
    }
    /// Times, s.
    #[wasm_bindgen(js_name = timeS)]
    pub fn time_s(&self) -> Float64Array {
        self.columns.time_s.subarray(0, self.columns.samples)
    }
    /// Positions, m, nav frame, flat x y z per sample.
    #[wasm_bindgen(js_name = positionsM)]
    pub fn positions_m(&self) -> Float64Array {
        self.columns
            .positions_m
            .subarray(0, 3 * self.columns.samples)
    }
    /// The reported 1-sigma position, m, flat x y z per sample (single precision: for drawing).
    #[wasm_bindgen(js_name = positionStdM)]
    pub fn position_std_m(&self) -> Float32Array {
        self.columns
            .position_std_m
            .subarray(0, 3 * self.columns.samples)
    }
    /// Stance flags, 1 = stance.
    pub fn stance(&self) -> Uint8Array {
        self.columns.stance.subarray(0, self.columns.samples)
    }
    /// Detector statistic per sample (single precision).
    #[wasm_bindgen(js_name = stanceStatistic)]
    pub fn stance_statistic(&self) -> Float32Array {
        self.columns.statistic.subarray(0, self.columns.samples)
    }
    /// Detector threshold per sample (single precision).
    #[wasm_bindgen(js_name = stanceThreshold)]
    pub fn stance_threshold(&self) -> Float32Array {
        self.columns.threshold.subarray(0, self.columns.samples)
    }
    /// |ω| of the samples the tracker was given (calibrated, averaged over the IMUs), deg/s.
    #[wasm_bindgen(js_name = gyroNormDps)]
    pub fn gyro_norm_dps(&self) -> Float32Array {
        self.columns.gyro_dps.subarray(0, self.columns.readings)
    }
    /// |f| of the samples the tracker was given, m/s².
    #[wasm_bindgen(js_name = accelNormMps2)]
    pub fn accel_norm_mps2(&self) -> Float32Array {
        self.columns.accel_mps2.subarray(0, self.columns.readings)
    }
    /// Steps, flat as `RawTrajectory.steps()`.
    pub fn steps(&self) -> Float64Array {
        steps_flat(&self.steps)
    }
    /// Times of the ZUPTs, s.
    #[wasm_bindgen(js_name = zuptTimesS)]
    pub fn zupt_times_s(&self) -> Float64Array {
        Float64Array::from(&self.zupt_time_s[..])
    }
    /// The NIS of each ZUPT, in the order of `zuptTimesS`.
    #[wasm_bindgen(js_name = zuptNis)]
    pub fn zupt_nis(&self) -> Float64Array {
        Float64Array::from(&self.zupt_nis[..])
    }
}

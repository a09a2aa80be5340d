//! The lab half of the wasm edge (feature `lab`): calibration, ultrasound (IMU/US), captures, the simulator,
//! floor plans and the IUP system, truth, live sessions and the benchmarks. The page loads it on first use; the
//! core half in `lib.rs` is what the first trajectory needs.
use super::*;
use footpath::recording::write_footpath_csv;
use js_sys::{Float32Array, Uint32Array};

/// A simulated walk as the board would stream it (docs/PROTOCOL.md): `laps` overrides the scene's (0 keeps it).
/// For `npm run bench` and tests of the live path.
#[wasm_bindgen(js_name = simulatedCapture)]
pub fn simulated_capture(
    file: &str,
    scene_json: &str,
    seed: u32,
    laps: u32,
) -> Result<Vec<u8>, JsError> {
    let mut scene =
        footpath::eval::simulator::Scene::from_json(file, scene_json).map_err(js_err)?;
    if laps > 0 {
        scene.path.laps = laps as usize;
    }
    let sim = footpath::eval::simulator::simulate(&scene, seed.into()).map_err(js_err)?;
    Ok(footpath::recording::protocol::encode_recording(
        &sim.recording,
        &footpath::recording::protocol::Hello::default(),
    ))
}

/// Read a floor plan (docs/MAPS.md): JSON, or SVG when `svg_metres_per_unit` is given. Returns the plan as
/// `{walls: [[x1, y1, x2, y2], ...], landmarks, start}`; errors name the file, line and column.
#[wasm_bindgen(js_name = parseFloorPlan)]
pub fn parse_floor_plan(
    file: &str,
    text: &str,
    svg_metres_per_unit: Option<f64>,
) -> Result<JsValue, JsError> {
    let plan = match svg_metres_per_unit {
        Some(scale) => {
            footpath::systems::iup::svg::floor_plan_from_svg(file, text, scale)
                .map_err(js_err)?
                .0
        }
        None => footpath::systems::iup::FloorPlan::from_json(file, text).map_err(js_err)?,
    };
    to_js(&plan)
}

/// The IUP system (§2.6) on a tracked walk: its steps through the map-constrained particle filter.
#[wasm_bindgen]
pub struct IupResult {
    run: footpath::systems::iup::run::IupRun,
}

#[wasm_bindgen]
impl IupResult {
    /// IUP positions per sample, map frame, [x0, y0, z0, ...], m.
    #[wasm_bindgen(js_name = positionsM)]
    pub fn positions_m(&self) -> Float64Array {
        flat3(&self.run.trajectory.pos_in_nav_m)
    }
    /// How the input walk was put on the plan, `{yaw_rad, pivot_m, to_m}`: p_map = R(yaw) (p − pivot) + to.
    #[wasm_bindgen(js_name = mapFromInput)]
    pub fn map_from_input(&self) -> Result<JsValue, JsError> {
        to_js(&self.run.map_from_input)
    }
    /// Per filter step: the outcome (estimate, covariance, blocked particles, particle count), plain objects.
    pub fn steps(&self) -> Result<JsValue, JsError> {
        to_js(&self.run.steps)
    }
    /// Totals (blocked and held-back steps, distance, spread) and `map_violations`: [estimates that moved
    /// through a wall, estimates outside the plan].
    pub fn summary(&self) -> Result<JsValue, JsError> {
        to_js(&self.run.summary())
    }
    /// Every particle cloud, the start first: x y interleaved, m (empty unless kept); `particleCounts()` splits it.
    #[wasm_bindgen(js_name = particlesXyM)]
    pub fn particles_xy_m(&self) -> Float32Array {
        Float32Array::from(&self.run.particles_xy_m[..])
    }
    /// Particles in each cloud of `particlesXyM()`.
    #[wasm_bindgen(js_name = particleCounts)]
    pub fn particle_counts(&self) -> Uint32Array {
        Uint32Array::from(&self.run.particle_counts[..])
    }
    /// The IUP trajectory as CSV (the `toCsv` layout, map frame).
    #[wasm_bindgen(js_name = toCsv)]
    pub fn to_csv(&self) -> String {
        footpath::export::trajectory_csv(&self.run.trajectory)
    }
}

/// Import a raw byte capture of the board's serial stream (docs/PROTOCOL.md). The report's warnings carry the
/// decoder's counters (CRC errors, bad and lost frames).
#[wasm_bindgen(js_name = importCapture)]
pub fn import_capture(file: &str, bytes: &[u8]) -> Result<RawRecording, JsError> {
    let (rec, stats, skipped) = footpath::recording::protocol::decode_capture(bytes);
    if rec.len() < 2 {
        return Err(js_err(format!(
            "{file}: no IMU samples in this capture ({} bytes, {} frames, {} CRC errors, {} bad frames)",
            stats.bytes, stats.frames, stats.crc_errors, stats.bad_frames
        )));
    }
    let report = csv_import::ImportReport {
        file: file.into(),
        rows: stats.imu_frames as usize,
        samples: rec.len(),
        warnings: vec![format!(
            "capture: {} frames, {} CRC errors, {} bad frames, {} IMU frames lost, {} skipped",
            stats.frames, stats.crc_errors, stats.bad_frames, stats.lost_imu_frames, skipped
        )],
        ..Default::default()
    };
    Ok(RawRecording { rec, report })
}

impl RawRecording {
    /// The step fusion of this recording's ultrasound on its tracked walk `t`.
    fn fuse(
        &self,
        t: &Trajectory,
        us: &footpath::systems::imu_us::UltrasoundSettings,
    ) -> Result<RawTrajectory, JsError> {
        if self.rec.ultrasound.is_empty() {
            return Err(js_err("IMU/US: the recording has no ultrasound frames"));
        }
        let (t, steps) = footpath::systems::imu_us::apply_ultrasound(t, &self.rec.ultrasound, us)
            .map_err(js_err)?;
        Ok(RawTrajectory { t, us: Some(steps) })
    }
}

#[wasm_bindgen]
impl RawRecording {
    /// The IMU/US step fusion (§2.5) on `trajectory`, this recording's IMU-system track (from `track` or
    /// `trackWithProgress`): the same as `trackImuUs(settings, ultrasoundSettings, "fusion")` without tracking
    /// again. `ultrasoundSettings` is optional.
    #[wasm_bindgen(js_name = imuUsFusion)]
    pub fn imu_us_fusion(
        &self,
        trajectory: &RawTrajectory,
        ultrasound_settings: JsValue,
    ) -> Result<RawTrajectory, JsError> {
        let us: footpath::systems::imu_us::UltrasoundSettings =
            optional_json(&ultrasound_settings, "ultrasound settings")?;
        self.fuse(&trajectory.t, &us)
    }
    /// The recording in the Footpath format.
    #[wasm_bindgen(js_name = toFootpathCsv)]
    pub fn to_footpath_csv(&self) -> String {
        write_footpath_csv(&self.rec)
    }
    /// The recording as the board would stream it (docs/PROTOCOL.md), for tests of the live path.
    #[wasm_bindgen(js_name = toCapture)]
    pub fn to_capture(&self) -> Vec<u8> {
        footpath::recording::protocol::encode_recording(
            &self.rec,
            &footpath::recording::protocol::Hello::default(),
        )
    }
    /// Run the IMU/US system (§2.5). `method` is `"fusion"` (a step from two fixes fused with the IMU step;
    /// `ultrasoundSettings.fusion` picks the weighting) or `"ekf"` (the inter-foot ranges as EKF updates).
    /// `settings`, `ultrasoundSettings` and `calibration` are optional. Errors when the recording has no
    /// ultrasound.
    #[wasm_bindgen(js_name = trackImuUs)]
    pub fn track_imu_us(
        &self,
        settings: JsValue,
        ultrasound_settings: JsValue,
        method: &str,
        calibration: Option<String>,
    ) -> Result<RawTrajectory, JsError> {
        let settings = settings_from(settings)?;
        let us: footpath::systems::imu_us::UltrasoundSettings =
            optional_json(&ultrasound_settings, "ultrasound settings")?;
        us.validate().map_err(js_err)?;
        if self.rec.ultrasound.is_empty() {
            return Err(js_err("IMU/US: the recording has no ultrasound frames"));
        }
        let samples = self.calibrated(calibration)?;
        let prox = self.rec.proximity.as_ref();
        match method {
            "fusion" => {
                let t = track(&samples, prox, &settings).map_err(js_err)?;
                self.fuse(&t, &us)
            }
            "ekf" => {
                let t = footpath::systems::imu_us::track_with_range_updates(
                    &samples,
                    prox,
                    &self.rec.ultrasound,
                    &settings,
                    &us,
                    false,
                )
                .map_err(js_err)?;
                Ok(RawTrajectory { t, us: None })
            }
            other => Err(js_err(format!(
                "IMU/US method: \"{other}\" is not one of \"fusion\", \"ekf\""
            ))),
        }
    }
    /// Calibrate from this recording as a calibration session (§2.1). `settings` is optional.
    pub fn calibrate(&self, settings: JsValue) -> Result<RawCalibration, JsError> {
        let settings: footpath::calibration::CalibrationSettings =
            optional_json(&settings, "calibration settings")?;
        let cal = footpath::calibration::calibrate_session(&self.rec, &settings).map_err(js_err)?;
        Ok(RawCalibration { cal })
    }
}

#[wasm_bindgen]
impl RawTrajectory {
    /// The IMU/US fusion's steps (fixes, residuals, whether used and why not, the fused step), or `null` when
    /// the trajectory did not come from `trackImuUs(..., "fusion")`. Range-update counters are in `summary()`'s
    /// diagnostics (`range_aiding`).
    #[wasm_bindgen(js_name = ultrasoundSteps)]
    pub fn ultrasound_steps(&self) -> Result<JsValue, JsError> {
        match &self.us {
            Some(s) => to_js(s),
            None => Ok(JsValue::NULL),
        }
    }
    /// Per-step errors against measured footprints (§3), from one CSV or two (`file2`, `bytes2` may be
    /// undefined): the stride indices from the file with `strideIndex` (the sample of each footprint's stance),
    /// the positions from `gcp_x_m, gcp_y_m` (gdins `_gcp.csv`) or else `gcpX, gcpY`. Returns
    /// `{first_step, best_fit, truth_in_nav_m, estimate_in_nav_m, budget}`: the errors under the §3.1 alignment
    /// and the best-fit rotation, the footprints put in this walk's frame, the walk at each footprint, and the
    /// error budget (stride length and direction errors, and the mean error with either taken from the truth).
    #[wasm_bindgen(js_name = footprintErrors)]
    pub fn footprint_errors(
        &self,
        file: &str,
        bytes: &[u8],
        file2: Option<String>,
        bytes2: Option<Vec<u8>>,
    ) -> Result<JsValue, JsError> {
        let mut files = vec![(file, bytes)];
        if let (Some(f), Some(b)) = (&file2, &bytes2) {
            files.push((f.as_str(), b.as_slice()));
        }
        let (xy, idx) =
            footpath::eval::metrics::truth::indexed_footprints(&files).map_err(js_err)?;
        let e = footpath::eval::metrics::footprint_errors(&self.t.pos_in_nav_m, &xy, &idx)
            .map_err(|e| js_err(format!("{file}: {e}")))?;
        to_js(&e)
    }
    /// The IUP system on this walk: `plan` is a floor plan object (docs/MAPS.md) with a `start`;
    /// `particleSettings` null for the defaults; the same `seed` gives the same run. With `keepParticles`, every
    /// cloud is kept for display (8 bytes a particle a step). Errors name the setting (`map.walls[3]`,
    /// `particles.particles`, `map.start`).
    pub fn iup(
        &self,
        plan: JsValue,
        particle_settings: JsValue,
        seed: u32,
        keep_particles: bool,
    ) -> Result<IupResult, JsError> {
        let plan: footpath::systems::iup::FloorPlan = from_json_value(&plan, "map")?;
        plan.validate("map").map_err(js_err)?;
        let Some(start) = plan.start.clone() else {
            return Err(js_err(
                "map.start: the plan has no start; set where the walk starts and the way it faces",
            ));
        };
        let settings: footpath::systems::iup::particle_settings::ParticleSettings =
            optional_json(&particle_settings, "particles")?;
        let run = footpath::systems::iup::run::run_iup(
            &self.t,
            &plan,
            &start,
            &settings,
            seed.into(),
            keep_particles,
        )
        .map_err(js_err)?;
        Ok(IupResult { run })
    }
}

/// Live tracking from the board's bytes (docs/PROTOCOL.md): feed chunks from Web Serial (or a capture), drain
/// what is new as flat arrays.
#[wasm_bindgen]
pub struct LiveSession {
    inner: footpath::live::LiveSession,
}

#[wasm_bindgen]
impl LiveSession {
    /// `settings` as for `track` (null: defaults); `calibration_json`: a calibration file's text, or null.
    #[wasm_bindgen(constructor)]
    pub fn new(
        settings: JsValue,
        calibration_json: Option<String>,
    ) -> Result<LiveSession, JsError> {
        let settings = settings_from(settings)?;
        let cal = match calibration_json {
            Some(text) => Some(CalibrationFile::from_json("calibration", &text).map_err(js_err)?),
            None => None,
        };
        Ok(Self {
            inner: footpath::live::LiveSession::new(settings, cal).map_err(js_err)?,
        })
    }
    /// Feed bytes as they came from the port.
    pub fn feed(&mut self, bytes: &[u8]) {
        self.inner.feed(bytes);
    }
    /// New sensor rows, flat [t_s, |a| m/s², |ω| rad/s, toe m, heel m] per sample.
    #[wasm_bindgen(js_name = drainSensors)]
    pub fn drain_sensors(&mut self) -> Float64Array {
        let v: Vec<f64> = self
            .inner
            .drain_sensors()
            .iter()
            .flat_map(|s| {
                [
                    s.time_s,
                    s.accel_norm_mps2,
                    s.gyro_norm_radps,
                    s.toe_heel_m[0],
                    s.toe_heel_m[1],
                ]
            })
            .collect();
        Float64Array::from(&v[..])
    }
    /// New tracked samples, flat [t_s, x, y, z, stance (0/1)] per sample.
    #[wasm_bindgen(js_name = drainTrack)]
    pub fn drain_track(&mut self) -> Float64Array {
        let v: Vec<f64> = self
            .inner
            .drain_samples()
            .iter()
            .flat_map(|s| {
                let p = s.pos_in_nav_m;
                [
                    s.time_s,
                    p[0],
                    p[1],
                    p[2],
                    f64::from(u8::from(s.stance.stance)),
                ]
            })
            .collect();
        Float64Array::from(&v[..])
    }
    /// New steps, flat as `RawTrajectory.steps()`.
    #[wasm_bindgen(js_name = drainSteps)]
    pub fn drain_steps(&mut self) -> Float64Array {
        steps_flat(&self.inner.drain_steps())
    }
    /// The step of a stance that has just ended, before the detector's flicker hold (`stance.min_swing_s`)
    /// confirms it: 8 values as one row of `drainSteps`, or none. It later comes out of `drainSteps` unchanged,
    /// or is withdrawn (the stance went on).
    #[wasm_bindgen(js_name = tentativeStep)]
    pub fn tentative_step(&self) -> Float64Array {
        steps_flat(self.inner.tentative_step().as_slice())
    }
    /// Counters `{bytes, frames, crc_errors, bad_frames, lost_imu_frames, ...}`, the hello (or null), the
    /// samples recorded and the tracking error (or null).
    pub fn stats(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct Stats<'a> {
            decoder: &'a footpath::recording::protocol::DecoderStats,
            hello: Option<&'a footpath::recording::protocol::Hello>,
            samples: usize,
            duration_s: f64,
            tracking_error: Option<&'a str>,
        }
        let rec = self.inner.recording();
        to_js(&Stats {
            decoder: self.inner.stats(),
            hello: self.inner.hello(),
            samples: rec.len(),
            duration_s: rec.duration_s(),
            tracking_error: self.inner.tracking_error.as_deref(),
        })
    }
    /// Everything recorded so far, in the Footpath recording format.
    #[wasm_bindgen(js_name = recordingCsv)]
    pub fn recording_csv(&self) -> String {
        write_footpath_csv(self.inner.recording())
    }
    /// The samples from `timeS` on (s since the first sample), in the Footpath recording format.
    #[wasm_bindgen(js_name = recordingCsvSince)]
    pub fn recording_csv_since(&self, time_s: f64) -> String {
        write_footpath_csv(&self.inner.recording_since(time_s))
    }
}

/// A simulated trial: the scene's walk, its truth, the IMU system's estimate and the §3 evaluation.
#[wasm_bindgen]
pub struct SimTrial {
    scene: footpath::eval::simulator::Scene,
    sim: footpath::eval::simulator::Simulation,
    t: Trajectory,
    report: footpath::eval::experiments::TrialReport,
    /// The IMU/US system on the same walk, when it has ultrasound.
    us: Option<(
        Trajectory,
        Vec<footpath::systems::imu_us::UltrasoundStep>,
        footpath::eval::experiments::TrialReport,
    )>,
    /// The particle filter on the IMU steps, when the scene has walls.
    iup: Option<(
        footpath::systems::iup::run::IupRun,
        footpath::eval::experiments::TrialReport,
    )>,
}

/// Simulate a scene file (JSON text) with `seed`, track it with the IMU system and evaluate it.
#[wasm_bindgen(js_name = simulateTrial)]
pub fn simulate_trial(
    file: &str,
    scene_json: &str,
    seed: u32,
    settings: JsValue,
    particle_settings: JsValue,
) -> Result<SimTrial, JsError> {
    let settings = settings_from(settings)?;
    let scene = footpath::eval::simulator::Scene::from_json(file, scene_json).map_err(js_err)?;
    let sim = footpath::eval::simulator::simulate(&scene, seed.into()).map_err(js_err)?;
    let samples = calibrate_and_average(&sim.recording, None).map_err(js_err)?;
    let t = track(&samples, sim.recording.proximity.as_ref(), &settings).map_err(js_err)?;
    let report = footpath::eval::experiments::evaluate(&scene, seed.into(), "IMU", &sim, &t)
        .map_err(js_err)?;
    let us =
        footpath::eval::experiments::imu_us_trial(&scene, seed.into(), &sim, &t).map_err(js_err)?;
    let particles: footpath::systems::iup::particle_settings::ParticleSettings =
        if particle_settings.is_null_or_undefined() {
            Default::default()
        } else {
            serde_wasm_bindgen::from_value(particle_settings)
                .map_err(|e| JsError::new(&format!("particle settings: {e}")))?
        };
    let iup = footpath::eval::experiments::iup_trial(
        &scene,
        seed.into(),
        &sim,
        &t,
        &report,
        &particles,
        true,
    )
    .map_err(js_err)?;
    Ok(SimTrial {
        scene,
        sim,
        t,
        report,
        us,
        iup,
    })
}

#[wasm_bindgen]
impl SimTrial {
    /// The evaluation (per-step errors, misclosure, landmark passes) as a plain object.
    pub fn report(&self) -> Result<JsValue, JsError> {
        to_js(&self.report)
    }
    /// The IMU/US evaluation (same layout as `report()`), or `null` when the walk has no ultrasound.
    #[wasm_bindgen(js_name = usReport)]
    pub fn us_report(&self) -> Result<JsValue, JsError> {
        match &self.us {
            Some((_, _, r)) => to_js(r),
            None => Ok(JsValue::NULL),
        }
    }
    /// IMU/US positions per sample after the §3.1 alignment, [x0, y0, z0, ...], m (empty without ultrasound).
    #[wasm_bindgen(js_name = usEstimatePositionsM)]
    pub fn us_estimate_positions_m(&self) -> Float64Array {
        let Some((t, _, r)) = &self.us else {
            return Float64Array::new_with_length(0);
        };
        let v: Vec<[f64; 3]> = t
            .pos_in_nav_m
            .iter()
            .map(|p| {
                let q = r.alignment.apply([p[0], p[1]]);
                [q[0], q[1], p[2]]
            })
            .collect();
        flat3(&v)
    }
    /// Per tracked step after the first: 1 when ultrasound entered it, 0 when the IMU alone was used.
    #[wasm_bindgen(js_name = usStepsUsed)]
    pub fn us_steps_used(&self) -> Uint8Array {
        let v: Vec<u8> = self
            .us
            .as_ref()
            .map(|(_, s, _)| s.iter().map(|s| u8::from(s.used)).collect())
            .unwrap_or_default();
        Uint8Array::from(&v[..])
    }
    /// The IMU/US steps: fixes, residuals, whether used and why not, the fused step (plain objects).
    #[wasm_bindgen(js_name = usSteps)]
    pub fn us_steps(&self) -> Result<JsValue, JsError> {
        match &self.us {
            Some((_, s, _)) => to_js(s),
            None => Ok(JsValue::NULL),
        }
    }
    /// The IUP evaluation (same layout as `report()`, with `map_violations` and `mean_spread_m`), or `null`
    /// when the scene has no walls.
    #[wasm_bindgen(js_name = iupReport)]
    pub fn iup_report(&self) -> Result<JsValue, JsError> {
        match &self.iup {
            Some((_, r)) => to_js(r),
            None => Ok(JsValue::NULL),
        }
    }
    /// IUP positions per sample, map frame, [x0, y0, z0, ...], m (empty without walls).
    #[wasm_bindgen(js_name = iupPositionsM)]
    pub fn iup_positions_m(&self) -> Float64Array {
        self.iup.as_ref().map_or_else(
            || Float64Array::new_with_length(0),
            |(r, _)| flat3(&r.trajectory.pos_in_nav_m),
        )
    }
    /// Per filter step: the outcome (estimate, covariance, blocked particles, particle count, whether the
    /// estimate was kept out of a wall), plain objects.
    #[wasm_bindgen(js_name = iupSteps)]
    pub fn iup_steps(&self) -> Result<JsValue, JsError> {
        match &self.iup {
            Some((r, _)) => to_js(&r.steps),
            None => Ok(JsValue::NULL),
        }
    }
    /// Every particle cloud, the start first: x y interleaved, m, as one flat array; `particleCounts()` splits it.
    #[wasm_bindgen(js_name = particlesXyM)]
    pub fn particles_xy_m(&self) -> Float32Array {
        Float32Array::from(
            self.iup
                .as_ref()
                .map_or(&[][..], |(r, _)| &r.particles_xy_m[..]),
        )
    }
    /// Particles in each cloud of `particlesXyM()`.
    #[wasm_bindgen(js_name = particleCounts)]
    pub fn particle_counts(&self) -> Uint32Array {
        Uint32Array::from(
            self.iup
                .as_ref()
                .map_or(&[][..], |(r, _)| &r.particle_counts[..]),
        )
    }
    /// True left-foot IMU positions per sample, [x0, y0, z0, x1, ...], m.
    #[wasm_bindgen(js_name = truthPositionsM)]
    pub fn truth_positions_m(&self) -> Float64Array {
        flat3(&self.sim.truth.left.pos_in_nav_m)
    }
    /// Estimated positions per sample after the §3.1 alignment, [x0, y0, z0, ...], m, map frame.
    #[wasm_bindgen(js_name = estimatePositionsM)]
    pub fn estimate_positions_m(&self) -> Float64Array {
        let a = &self.report.alignment;
        let v: Vec<[f64; 3]> = self
            .t
            .pos_in_nav_m
            .iter()
            .map(|p| {
                let q = a.apply([p[0], p[1]]);
                [q[0], q[1], p[2]]
            })
            .collect();
        flat3(&v)
    }
    /// Walls, [x1, y1, x2, y2, ...], m.
    pub fn walls(&self) -> Float64Array {
        Float64Array::from(self.scene.map.walls.as_flattened())
    }
    /// Landmarks as `{name, x_m, y_m}` objects.
    pub fn landmarks(&self) -> Result<JsValue, JsError> {
        to_js(&self.scene.map.landmarks)
    }
    /// The simulated recording.
    pub fn recording(&self) -> RawRecording {
        RawRecording {
            rec: self.sim.recording.clone(),
            report: csv_import::ImportReport {
                samples: self.sim.recording.len(),
                ..Default::default()
            },
        }
    }
    /// The recording in the Footpath format.
    #[wasm_bindgen(js_name = recordingCsv)]
    pub fn recording_csv(&self) -> String {
        write_footpath_csv(&self.sim.recording)
    }
    /// Per-sample truth CSV.
    #[wasm_bindgen(js_name = truthCsv)]
    pub fn truth_csv(&self) -> String {
        self.sim.truth.samples_csv()
    }
}

/// The result of a calibration session.
#[wasm_bindgen]
pub struct RawCalibration {
    cal: footpath::calibration::SessionCalibration,
}

#[wasm_bindgen]
impl RawCalibration {
    /// The calibration file as JSON text, with `date` (YYYY-MM-DD) filled in by the caller's clock.
    #[wasm_bindgen(js_name = fileJson)]
    pub fn file_json(&self, date: &str) -> String {
        let mut f = self.cal.file.clone();
        f.date = date.to_string();
        serde_json::to_string_pretty(&f).unwrap_or_default()
    }
    /// Per IMU: poses, rotations, parameters with uncertainty, warnings (plain objects).
    pub fn reports(&self) -> Result<JsValue, JsError> {
        to_js(&self.cal.reports)
    }
    /// Per sample: 1 = static (IMU 0's segmentation).
    #[wasm_bindgen(js_name = isStatic)]
    pub fn is_static(&self) -> Uint8Array {
        let v: Vec<u8> = self
            .cal
            .segmentation
            .is_static
            .iter()
            .map(|&b| u8::from(b))
            .collect();
        Uint8Array::from(&v[..])
    }
    /// The static poses and the motions between them, `{ poses: [{first, last, orientation, ...}], motions:
    /// [{first, last, from_pose, to_pose}], distinct_orientations, noise_floor }`.
    pub fn segments(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct Segments<'a> {
            poses: &'a [footpath::calibration::segment::StaticPose],
            motions: &'a [footpath::calibration::segment::Motion],
            distinct_orientations: usize,
            noise_floor: [f64; 2],
        }
        let s = &self.cal.segmentation;
        to_js(&Segments {
            poses: &s.poses,
            motions: &s.motions,
            distinct_orientations: s.distinct_orientations,
            noise_floor: s.noise_floor,
        })
    }
}

/// A simulated calibration session of the device with `seed` (docs/SCENES.md), as a recording to calibrate.
#[wasm_bindgen(js_name = simulateCalibrationSession)]
pub fn simulate_calibration_session(seed: u32) -> Result<RawRecording, JsError> {
    use footpath::eval::simulator::calibration_session as cs;
    let s = cs::simulate_calibration_session(
        &cs::CalibrationSessionSettings::default(),
        &footpath::eval::simulator::scene::SensorSettings::default(),
        seed.into(),
    )
    .map_err(js_err)?;
    let samples = s.recording.len();
    Ok(RawRecording {
        rec: s.recording,
        report: csv_import::ImportReport {
            file: format!("simulated session, seed {seed}"),
            samples,
            ..Default::default()
        },
    })
}

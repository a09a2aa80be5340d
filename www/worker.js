// Processing runs here, off the main thread: import, track, and hand back flat typed arrays.
// Two builds of the same core (scripts/build-wasm.sh): `footpath_core` (CSV import, tracking, exports) is
// loaded at once, so the first trajectory waits only for it; the whole API (calibration files, ultrasound,
// captures, simulator, IUP, truth) is loaded on first use.
import initCore, * as core from './pkg/footpath_core.js';
import { reply, messageOf, stepLayout } from './protocol.js';

// A byte capture of the board's serial stream (docs/PROTOCOL.md): COBS frames hold zero bytes, text never does.
/** A raw capture of the board: a `.bin` file, or binary data of no other kind (`notText`: an archive, an image
 * or UTF-16 text is named by the CSV import instead). */
const isCapture = (name, data) => /\.bin$/i.test(name) || /^binary data/.test(core.notText(data.subarray(0, 512)) ?? '');

/** The message of an error, for its reply. A wasm trap (a Rust panic) or exhausted memory leaves the module in
 * no state to go on: the error is also thrown again, uncaught, and the page replaces this worker (app.js). */
function failed(e) {
  if (e instanceof WebAssembly.RuntimeError || e instanceof RangeError) setTimeout(() => { throw e; });
  return messageOf(e);
}

const ready = initCore({ module_or_path: new URL('./pkg/footpath_core_bg.wasm', import.meta.url) });
let labModule = null;
/** The whole API, compiled once on first use. */
function lab() {
  labModule ??= import('./pkg/footpath.js').then(async (m) => {
    await m.default({ module_or_path: new URL('./pkg/footpath_bg.wasm', import.meta.url) });
    return m;
  });
  return labModule;
}

async function simulate({ id, name, sceneText, seed, settings }) {
  try {
    const { simulateTrial } = await lab();
    const trial = simulateTrial(name, sceneText, seed, settings ?? null);
    const result = reply.simResult(id, {
      name, seed, report: trial.report(), landmarks: trial.landmarks(),
      truth: trial.truthPositionsM(), estimate: trial.estimatePositionsM(), walls: trial.walls(),
      recordingCsv: trial.recordingCsv(), truthCsv: trial.truthCsv(),
      usReport: trial.usReport(), usEstimate: trial.usEstimatePositionsM(),
      iupReport: trial.iupReport(), iupEstimate: trial.iupPositionsM(), iupSteps: trial.iupSteps(),
      particles: trial.particlesXyM(), particleCounts: trial.particleCounts(),
    });
    if (result.usReport) {
      // Per matched step: did ultrasound enter it? (Step k > 0 is entry k - 1 of the IMU/US steps.)
      const used = trial.usStepsUsed();
      result.usReport.us_used_per_match = result.usReport.matched_estimate_steps.map((j) => j > 0 && used[j - 1] === 1);
    }
    trial.free();
    self.postMessage(result, [result.truth.buffer, result.estimate.buffer, result.walls.buffer, result.usEstimate.buffer,
      result.iupEstimate.buffer, result.particles.buffer, result.particleCounts.buffer]);
  } catch (e) {
    self.postMessage(reply.simError(id, name, failed(e)));
  }
}

/** Import a session file; posts `needs-columns` and returns null when its columns are not self-describing. */
function importSession(api, id, name, data, columnMap) {
  let map = columnMap ?? null;
  const kind = api.notText(data.subarray(0, 512));
  if (kind) throw new Error(`${name}: this is ${kind}`);
  if (!map) {
    try { map = api.detectColumnMap(name, data); } catch (e) {
      // No header to choose from (an empty file, numbers on the first line): an error, not the dialog.
      const header = api.readHeader(name, data);
      self.postMessage(reply.needsColumns(id, name, header, e.message));
      return null;
    }
  }
  return api.importCsv(name, data, columnMap ?? null);
}

async function calibrate({ id, name, bytes, columnMap, simulatedSeed }) {
  try {
    const api = await lab();
    const rec = simulatedSeed !== undefined
      ? api.simulateCalibrationSession(simulatedSeed)
      : importSession(api, id, name, new Uint8Array(bytes), columnMap);
    if (!rec) return;
    let cal;
    try { cal = rec.calibrate(null); } catch (e) { rec.free(); throw e; }
    const time = rec.timeS();
    const g = rec.gyroRadps(0);
    const gyroDps = new Float64Array(time.length);
    for (let i = 0; i < gyroDps.length; i++) gyroDps[i] = (180 / Math.PI) * Math.hypot(g[3 * i], g[3 * i + 1], g[3 * i + 2]);
    const result = reply.calResult(id, {
      name, reports: cal.reports(), segments: cal.segments(), isStatic: cal.isStatic(),
      time, gyroDps, fileJson: cal.fileJson(new Date().toISOString().slice(0, 10)),
    });
    cal.free();
    rec.free();
    self.postMessage(result, [result.time.buffer, result.gyroDps.buffer, result.isStatic.buffer]);
  } catch (e) {
    self.postMessage(reply.calError(id, name, failed(e)));
  }
}

/** The defaults, or whether `settings` are valid (the core's message names the setting). */
async function settingsRequest({ id, kind, settings }) {
  await ready;
  if (kind === 'defaults') {
    self.postMessage(reply.defaults(id, {
      settings: core.defaultSettings(), indoors: core.indoorSettings(), version: core.version(),
      schema: core.settingsSchema(), stepFields: core.stepFields(),
    }));
    return;
  }
  try {
    new core.StreamTracker(settings, 200).free();
    self.postMessage(reply.settingsOk(id));
  } catch (e) {
    self.postMessage(reply.settingsError(id, failed(e)));
  }
}

// The last recording's trajectory stays here, so its exports are made only when asked for: `t` from module
// `api`, and the `job` that made it, to make it again in the whole API when IUP or truth is asked for.
let shown = null;

/** The trajectory on show, made in module `api` (the whole API unless said): tracked again there, the same
 * walk, when another module made it or it was streamed (a file's second reading, whole, only when an export,
 * IUP or truth asks for it). */
async function shownIn(api) {
  api ??= await lab();
  if (shown.api !== api || !shown.t) {
    const { name, file, map, settings, calibration, gyroName, gyroBytes } = shown.job;
    const data = shown.job.data ?? new Uint8Array(await file.arrayBuffer());
    const rec = gyroBytes ? api.importSeparate(name, data, gyroName, new Uint8Array(gyroBytes)) : api.importCsv(name, data, map);
    try {
      const t = rec.track(settings ?? null, calibration ?? undefined);
      shown.t?.free();
      shown = { ...shown, t, api };
    } finally { rec.free(); }
  }
  return shown.t;
}

/** Progress of request `id` for the page's bar: phase, done and total (bytes or samples), at most ~50 a phase. */
function progressReporter(id, phase) {
  let last = -1;
  return (done, total) => {
    const step = Math.floor((50 * done) / Math.max(1, total));
    if (step === last && done < total) return;
    last = step;
    self.postMessage(reply.progress(id, phase, done, total));
  };
}

/** A File read in chunks through its stream, reporting progress. */
async function readFile(id, file) {
  const report = progressReporter(id, 'reading');
  const chunks = [];
  let done = 0;
  const reader = file.stream().getReader();
  for (;;) {
    const { value, done: end } = await reader.read();
    if (end) break;
    chunks.push(value);
    done += value.length;
    report(done, file.size);
  }
  const out = new Uint8Array(done);
  let at = 0;
  for (const c of chunks) { out.set(c, at); at += c.length; }
  return out;
}

/** A File for the wasm's streaming readers (`FileSource`): read by ranges with FileReaderSync, each range
 * reported to `onRead(end)` when given. */
function sourceOf(file, onRead) {
  const slices = new FileReaderSync();
  return new core.FileSource((offset, length) => {
    onRead?.(Math.min(offset + length, file.size));
    return new Uint8Array(slices.readAsArrayBuffer(file.slice(offset, offset + length)));
  }, file.size);
}

/** `file`, tracked again, read and written as it goes: the trajectory or steps CSV as a Blob of 4 MiB parts
 * (exportStream), so an export of a long recording holds neither the file nor the whole text in wasm. */
function exportStreamed(job, format) {
  const source = sourceOf(job.file);
  const parts = [];
  // The map as the processing had it (null: detected from the header again, as then).
  core.exportStream(job.name, source, job.givenMap, job.settings ?? null, format, (bytes) => { parts.push(bytes); });
  return new Blob(parts, { type: 'text/csv' });
}

async function exportRequest({ id, format }) {
  await processed;
  if (!shown) { self.postMessage(reply.error(id, 'nothing processed yet')); return; }
  if (!shown.t && shown.job.file && format !== 'geojson') {
    try { self.postMessage(reply.export(id, exportStreamed(shown.job, format))); } catch (e) { self.postMessage(reply.error(id, failed(e))); }
    return;
  }
  let t;
  try { t = await shownIn(shown.api); } catch (e) { self.postMessage(reply.error(id, failed(e))); return; }
  const text = format === 'trajectory-csv' ? t.toCsv()
    : format === 'steps-csv' ? t.stepsCsv()
      : format === 'geojson' ? t.toGeojson(20000) : null;
  if (text === null) self.postMessage(reply.error(id, `unknown export "${format}"`));
  else self.postMessage(reply.export(id, text));
}

/** The IUP system (§2.6) on the recording on show, with a floor plan that has a start. */
async function iupRequest({ id, plan, particleSettings, seed }) {
  await processed;
  if (!shown) { self.postMessage(reply.error(id, 'open a recording first')); return; }
  try {
    const t = await shownIn();
    const steps = t.steps().length / stepLayout(core.stepFields()).stride;
    const particles = particleSettings?.particles ?? 1000;
    // Every cloud kept for the scrubber while that stays under ~20 MB (8 bytes a particle a step).
    const keep = steps * particles <= 2_500_000;
    const run = t.iup(plan, particleSettings ?? null, seed, keep);
    const result = reply.iupResult(id, {
      positions: run.positionsM(), mapFromInput: run.mapFromInput(), steps: run.steps(),
      summary: run.summary(), particles: run.particlesXyM(), particleCounts: run.particleCounts(),
    });
    run.free();
    self.postMessage(result, [result.positions.buffer, result.particles.buffer, result.particleCounts.buffer]);
  } catch (e) {
    self.postMessage(reply.error(id, failed(e)));
  }
}

/** Per-step errors of the recording on show against a footprints file. */
async function truthRequest({ id, files }) {
  await processed;
  if (!shown) { self.postMessage(reply.error(id, 'open a recording first')); return; }
  try {
    const [a, b] = files;
    const errors = (await shownIn()).footprintErrors(a.name, new Uint8Array(a.bytes), b?.name, b ? new Uint8Array(b.bytes) : undefined);
    self.postMessage(reply.truthResult(id, errors));
  } catch (e) {
    self.postMessage(reply.error(id, failed(e)));
  }
}

// The last recording's processing, settled: a request about the recording on show waits for it, so an export
// asked for while a recording is on its way is of that recording.
let processed = Promise.resolve();
self.onmessage = (event) => {
  if (event.data.kind === 'process') processed = processRequest(event.data);
  else request(event);
};

function request(event) {
  if (event.data.kind === 'truth') { truthRequest(event.data); return; }
  if (event.data.kind === 'iup') { iupRequest(event.data); return; }
  if (event.data.kind === 'defaults' || event.data.kind === 'check-settings') { settingsRequest(event.data); return; }
  if (event.data.kind === 'export') { exportRequest(event.data); return; }
  if (event.data.kind === 'simulate') { simulate(event.data); return; }
  if (event.data.kind === 'calibrate') { calibrate(event.data); return; }
}

/** Post a tracked recording's result (its fields as `reply.result` takes them, with what every result shares),
 * handing over each typed array's buffer instead of copying it. */
function postResult(id, fields, settings) {
  const result = reply.result(id, {
    ...fields, stepFields: core.stepFields(), detector: (settings ?? {}).stance?.detector ?? 'adaptive',
  });
  const buffers = new Set(Object.values(result).filter(ArrayBuffer.isView).map((a) => a.buffer));
  self.postMessage(result, [...buffers]);
}

/** A CSV file tracked as it is read (`trackStream`): read twice in 1 MiB slices, never held whole, so a
 * recording larger than the tab's memory opens, and the tab holds about 61 bytes a sample of what is drawn.
 * Returns false, having done nothing, for what takes the whole-file path: ultrasound (the IMU/US system). */
async function streamFile(id, name, file, columnMap, settings) {
  const reading = progressReporter(id, 'reading');
  let tracking = false;
  // The first pass over the time column is the "reading" phase; the second, the tracking, reports samples.
  const source = sourceOf(file, (end) => { if (!tracking) reading(end, file.size); });
  // Enough for two lines of the longest the import reads (1 MiB each), so an overlong one is named as a whole read would.
  const head = new Uint8Array(await file.slice(0, (2 << 20) + 16).arrayBuffer());
  const header = core.readHeader(name, head);
  let map = columnMap ?? null;
  if (!map) {
    try { map = core.detectColumnMapIn(name, source); } catch (e) {
      self.postMessage(reply.needsColumns(id, name, header, e.message));
      return true;
    }
  }
  if (map.ultrasound) return false;
  const report = progressReporter(id, 'tracking');
  const s = core.trackStream(name, source, columnMap ?? null, settings ?? null, (done, total) => { tracking = true; report(done, total); });
  try {
    const fields = {
      name, header, columnMap: map, report: s.report(), usPositions: null, usSummary: null, summary: s.summary(),
      time: s.timeS(), positions: s.positionsM(), positionStd: s.positionStdM(), stance: s.stance(),
      statistic: s.stanceStatistic(), threshold: s.stanceThreshold(), steps: s.steps(), gyroDps: s.gyroNormDps(),
      accelMps2: s.accelNormMps2(), zuptTime: s.zuptTimesS(), zuptNis: s.zuptNis(), calibrated: false,
    };
    shown?.t?.free();
    // No trajectory is kept: a CSV export tracks the file again as it reads it (exportStreamed); GeoJSON, IUP
    // and truth track it again whole (shownIn).
    shown = { t: null, api: core, job: { name, file, map, settings, givenMap: columnMap ?? null } };
    postResult(id, fields, settings);
  } finally { s.free(); }
  return true;
}

/** Import and track a recording (ask.process); settles when its reply has been posted. */
async function processRequest(data) {
  const { id, name, bytes, file, columnMap, settings, calibration, gyroName, gyroBytes } = data;
  try {
    await ready;
    // Not text (an archive, an image, UTF-16): named from the first bytes, before a file is read; other
    // binary data may be a capture of the board.
    const head = file ? new Uint8Array(await file.slice(0, 512).arrayBuffer()) : new Uint8Array(bytes, 0, Math.min(512, bytes.byteLength));
    const kind = gyroBytes ? null : core.notText(head);
    if (kind && !/^binary data/.test(kind)) throw new Error(`${name}: this is ${kind}`);
    if (file && !gyroBytes && !calibration && !kind && !/\.bin$/i.test(name)
      && await streamFile(id, name, file, columnMap, settings)) return;
    const data = file ? await readFile(id, file) : new Uint8Array(bytes);
    self.postMessage(reply.progress(id, 'importing', 0, 1));
    let header = [];
    let map = columnMap ?? null;
    let rec, api = core;
    if (gyroBytes) {
      // The accelerometer and the gyroscope of one walk in two files: merged onto the accelerometer's clock.
      if (calibration) api = await lab();
      rec = api.importSeparate(name, data, gyroName, new Uint8Array(gyroBytes));
      map = rec.report().column_map ?? null;
    } else if (isCapture(name, data)) {
      api = await lab();
      try { rec = api.importCapture(name, data); } catch (e) {
        // Binary data that is no capture either: say what it is rather than what the decoder missed.
        const kind = core.notText(data.subarray(0, 512));
        if (!/\.bin$/i.test(name) && kind) throw new Error(`${name}: this is ${kind}`);
        throw e;
      }
    } else {
      // No header to choose columns from (an empty file, numbers on the first line): the error says so.
      header = core.readHeader(name, data);
      if (!map) {
        try { map = core.detectColumnMap(name, data); } catch (e) {
          self.postMessage(reply.needsColumns(id, name, header, e.message));
          return;
        }
      }
      // The first module tracks IMU-only recordings; a calibration or ultrasound needs the whole API.
      if (calibration || map.ultrasound) api = await lab();
      // Without a map the import recognises the columns again, so its report says what it inferred.
      rec = api.importCsv(name, data, columnMap ?? null);
    }
    const report = rec.report();
    const t = rec.trackWithProgress(settings ?? null, calibration ?? undefined, progressReporter(id, 'tracking'));
    // Magnitudes of IMU 0 for the trace, per sample.
    const norms = (flat, scale) => {
      const out = new Float64Array(flat.length / 3);
      for (let i = 0; i < out.length; i++) out[i] = scale * Math.hypot(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
      return out;
    };
    const gyroDps = norms(rec.gyroRadps(0), 180 / Math.PI);
    const accelMps2 = norms(rec.accelMps2(0), 1);
    // With ultrasound between the feet, the IMU/US system too (§2.5, the default fusion), for the top view.
    let usPositions = null, usSummary = null;
    if (rec.ultrasoundCount > 0) {
      const us = rec.imuUsFusion(t, null);
      usPositions = us.positionsM();
      const used = us.ultrasoundSteps().filter((x) => x.used).length;
      usSummary = { ...us.summary(), usedSteps: used, stepsWithUs: us.ultrasoundSteps().length };
      us.free();
    }
    const fields = {
      name, header, columnMap: map, report, usPositions, usSummary, summary: t.summary(),
      time: t.timeS(), positions: t.positionsM(), positionStd: t.positionStdM(), stance: t.stance(),
      statistic: t.stanceStatistic(), threshold: t.stanceThreshold(), steps: t.steps(), gyroDps, accelMps2,
      zuptTime: t.updateTimesS('zupt'), zuptNis: t.updateNis('zupt'), calibrated: Boolean(calibration),
    };
    rec.free();
    shown?.t?.free();
    shown = { t, api, job: { name, data, map, settings, calibration, gyroName, gyroBytes } };
    postResult(id, fields, settings);
  } catch (e) {
    self.postMessage(reply.error(id, failed(e), name));
  }
}

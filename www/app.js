// The page: file loading, the column-map dialog, and drawing. All computation happens in worker.js; the
// view's state is one object (state.js), its processing phase changed only through enter() and settle().
import { initSimulate, lastSimulated } from './simulate.js';
import { initShare, adoptViewSettings } from './share.js';
import { initLive } from './live.js';
import { initMapEditor, walkChanged, currentPlan, iupSummary, loadPlan, constrainWalk } from './mapedit.js';
import { initCalibrate, storedCalibration, useCalibration } from './calibrate.js';
import { initSettings, storedSettings, useSettings, defaultSettingsValues } from './settings.js';
import { FORMAT, VERSION, recordingEntry, embeddedBytes, parseExperiment, resultFigures, compareFigures, sha256 } from './experiment.js';
import { Trace } from './trace.js';
import { fillDefinitions } from './ui.js';
import { ask, stepLayout } from './protocol.js';
import { state, enter, settle } from './state.js';
import { initTabs, showTab, currentTab } from './tabs.js';

initTabs();

adoptViewSettings(); // before the settings are read: app.js may run before boot.js on a first visit
state.settingsInUse = storedSettings();

const $ = (id) => document.getElementById(id);


/** Note request `id` as the recording on show-to-be (re-opening, the comparison, the experiment file) and wait
 * for its reply. */
function begin(id, name, source, columnMap) {
  state.sources.set(name, source);
  state.lastInput = { name, bytes: source, run: (map) => process(name, source, map) };
  state.lastRecording = state.lastInput;
  state.lastOpened.set(name, () => process(name, source, columnMap));
  setStatus(`Processing ${name}…`);
  // `processing` until this request ends (read by the e2e tests, with `processed` from show()).
  enter('processing');
  showProgress(id, 'reading', 0, 1);
  return new Promise((resolve) => state.pending.set(id, resolve));
}

/** Process a recording: `source` is its bytes, or a File the worker streams in (large files never pass
 * through the page's thread). */
function process(name, source, columnMap) {
  const id = state.nextId++;
  const done = begin(id, name, source, columnMap);
  state.worker.postMessage(ask.process(id, name, inputOf(source), columnMap, state.settingsInUse, storedCalibration()));
  return done;
}
/** A recording's source as the worker takes it: a File, streamed; bytes, copied (the page keeps its own); or a
 * phone app's two files (openFiles), the accelerometer's and the gyroscope's to merge onto its clock. */
function inputOf(source) {
  return source instanceof Blob ? { file: source }
    : source.gyro ? { bytes: source.accel.slice(0), gyroName: source.gyro.name, gyroBytes: source.gyro.bytes.slice(0) }
      : { bytes: source.slice(0) };
}

// Progress of the recording being processed, with Cancel.
const PHASES = { reading: 'Reading the file', importing: 'Reading the columns', tracking: 'Tracking' };
function showProgress(id, phase, done, total) {
  state.inFlight = id;
  $('progress-box').hidden = false;
  $('progress').value = phase === 'tracking' ? 0.5 + 0.5 * (done / total) : phase === 'importing' ? 0.45 : 0.45 * (done / total);
  $('progress-label').textContent = `${PHASES[phase] ?? phase}… ${Math.round(100 * $('progress').value)} %`;
}
function hideProgress() { state.inFlight = null; $('progress-box').hidden = true; }
/** Stop the worker and start a fresh one; every open request ends with `message`. The recording on show stays
 * drawn, and the fresh worker opens it again (quietly) so its exports and panels go on working. */
function replaceWorker(message) {
  state.worker.terminate();
  for (const [id, resolve] of state.pending) { state.requested.delete(id); resolve({ id, type: 'error', message }); }
  state.pending.clear();
  hideProgress();
  settle();
  boot = null;
  startWorker();
  const r = state.current;
  const source = r && state.sources.get(r.name);
  if (source) request(ask.process(0, r.name, inputOf(source), r.columnMap, state.settingsInUse, storedCalibration()));
}
$('cancel').addEventListener('click', () => {
  // The worker is stopped mid-computation and a fresh one takes over; every open request ends as cancelled.
  replaceWorker('cancelled');
  setStatus(state.current ? `Cancelled. Still showing ${state.current.name}.` : 'Cancelled.');
});
// A worker that failed (an uncaught error, a wasm trap, memory exhausted) is replaced, up to three times a
// minute: past that something is wrong with the page itself, and a reload is the way out.
const failures = [];
function onWorkerError(e) {
  e.preventDefault?.();
  const now = Date.now();
  failures.push(now);
  while (failures[0] < now - 60_000) failures.shift();
  // A wasm trap has already answered its request with an error: keep that message in front.
  const said = $('status').classList.contains('error') ? `${$('status').textContent} ` : '';
  const what = state.inFlight !== null && state.lastInput ? ` while processing ${state.lastInput.name}` : '';
  const reason = (e.message || 'no reason given').replace(/^Uncaught /, '');
  if (failures.length > 3) {
    hideProgress();
    setStatus(`${said}The processing worker failed again${what} (${reason}): reload the page.`, true);
    return;
  }
  replaceWorker(`the processing worker failed: ${reason}`);
  setStatus(`${said}The processing worker failed${what} (${reason}); a fresh one has taken over.${state.current ? ` Still showing ${state.current.name}.` : ''}`, true);
}

function onWorkerMessage(event) {
  const msg = event.data;
  if (msg.type === 'progress') { if (!state.requested.has(msg.id)) showProgress(msg.id, msg.phase, msg.done, msg.total); return; }
  state.pending.get(msg.id)?.(msg);
  state.pending.delete(msg.id);
  if (state.requested.delete(msg.id)) return;
  if (msg.id === state.inFlight) {
    hideProgress();
    if (msg.type !== 'result') settle();
  }
  if (msg.type === 'result') show(msg);
  else if (msg.type === 'needs-columns') {
    const known = rememberedMap(msg.header);
    if (known && state.lastInput) { state.nextNote = ' Opened with the column map you confirmed for these columns before (Columns… changes it).'; state.lastInput.run(known); }
    else openColumns(msg.header, msg.reason, null);
  }
  else if (msg.type === 'error') setStatus(`Could not process ${msg.name}: ${msg.message}`, true);
}
// The first worker is boot.js's, already compiling the wasm and processing the demo; later ones (after Cancel)
// are new.
let boot = window.footpathBoot ?? null;
function startWorker() {
  state.worker = boot?.worker ?? new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  if (!boot) state.worker.onmessage = onWorkerMessage;
  state.worker.onerror = onWorkerError;
}
startWorker();

// Column maps confirmed in the dialog, kept per header (the exact column names), so a file of the same kind
// opens directly the next time.
const COLUMNS_KEY = 'footpath.columnMaps';
const headerKey = (header) => header.join('\u001f');
function rememberedMap(header) {
  try { return JSON.parse(localStorage.getItem(COLUMNS_KEY) || '{}')[headerKey(header)] ?? null; } catch { return null; }
}
function rememberMap(header, map) {
  try {
    const all = JSON.parse(localStorage.getItem(COLUMNS_KEY) || '{}');
    all[headerKey(header)] = map;
    localStorage.setItem(COLUMNS_KEY, JSON.stringify(all));
  } catch { /* storage unavailable: the dialog asks again next time */ }
}

function setStatus(text, isError = false) {
  const s = $('status');
  s.textContent = text;
  s.classList.toggle('error', isError);
}

function fmt(v, digits = 2) { return Number.isFinite(v) ? v.toFixed(digits) : '–'; }

// Every recording opened in this visit, for the comparison: { name, positions, steps, summary, visible }.
// The current one has all its arrays; the others keep only what the top view and the table need.
const PALETTE = ['#d9730d', '#7b3fb5', '#1f9d3a', '#c62828', '#8a6d00', '#00838f'];
function remember(r) {
  const i = state.recordings.findIndex((x) => x.name === r.name);
  const entry = { name: r.name, positions: r.positions, steps: r.steps, summary: r.summary, visible: true };
  if (i >= 0) state.recordings[i] = { ...entry, visible: state.recordings[i].visible, colour: state.recordings[i].colour };
  else state.recordings.push({ ...entry, colour: PALETTE[state.recordings.length % PALETTE.length] });
  if (state.recordings.length > 12) state.recordings.shift();
}
function showRecordings() {
  const rows = state.recordings.map((r, k) => {
    const tr = document.createElement('tr');
    tr.classList.toggle('current', r.name === state.current?.name);
    const m = r.summary.misclosure;
    const show = Object.assign(document.createElement('input'), { type: 'checkbox', checked: r.visible, ariaLabel: `Show ${r.name} on the top view` });
    show.addEventListener('change', () => { r.visible = show.checked; drawTrajectory(); });
    const swatch = Object.assign(document.createElement('span'), { className: 'swatch' });
    swatch.style.background = r.name === state.current?.name ? cssVar('--path') : r.colour;
    const pick = Object.assign(document.createElement('button'), { type: 'button', className: 'link', textContent: r.name, title: 'Show this recording\'s details' });
    pick.addEventListener('click', () => { if (r.name !== state.current?.name) state.lastOpened.get(r.name)?.(); });
    const remove = Object.assign(document.createElement('button'), { type: 'button', textContent: 'Remove', ariaLabel: `Remove ${r.name} from the comparison` });
    remove.disabled = r.name === state.current?.name;
    remove.addEventListener('click', () => { state.recordings.splice(k, 1); showRecordings(); drawTrajectory(); });
    const cells = [[show, swatch], [pick], [`${fmt(r.summary.distance_m)} m`], [`${r.summary.steps}`], [`${fmt(m.horizontal_m, 3)} m (${fmt(m.horizontal_percent)} %)`], [remove]];
    tr.append(...cells.map((c) => { const td = document.createElement('td'); td.append(...c); return td; }));
    return tr;
  });
  $('recordings-body').replaceChildren(...rows);
  $('recordings').hidden = state.recordings.length < 2;
  $('compare-empty').hidden = state.recordings.length >= 2;
}
// How to re-open each recording (its source and column map), so the table can switch between them.

function show(r) {
  if (state.current?.name !== r.name) state.topView = null;
  // Footprints belong to one recording: keep them when the same one is processed again (other settings).
  const truth = state.current?.name === r.name ? state.current.truth : null;
  state.current = r;
  state.current.truth = truth;
  state.current.stepLayout = stepLayout(r.stepFields);
  remember(r);
  const s = r.summary;
  setStatus(`${r.name}: ${r.report.samples.toLocaleString()} samples processed${r.calibrated ? ', with the stored calibration' : ''}.${state.nextNote}`);
  state.nextNote = '';
  const warnings = $('warnings');
  // What the import inferred (units the header lacks, the foot tracked) first, then what it changed or doubts.
  const item = (text, className) => Object.assign(document.createElement('li'), { textContent: text, className });
  warnings.replaceChildren(...(r.report.notes ?? []).map((n) => item(`Read: ${n}`, 'note')),
    ...[...r.report.warnings, ...(s.warnings ?? [])].map((w) => item(w, 'warning')));
  const d = s.diagnostics;
  const rows = [
    ['Distance', `${fmt(s.distance_m)} m`],
    ['Steps', `${s.steps}`],
    ['Duration', `${fmt(s.duration_s, 1)} s`],
    ['Loop misclosure', `${fmt(s.misclosure.horizontal_m, 3)} m (${fmt(s.misclosure.horizontal_percent)} %) horizontal`],
    ['3-D misclosure', `${fmt(s.misclosure.full_m, 3)} m (${fmt(s.misclosure.full_percent)} %)`],
    ['Stance', `${fmt((100 * d.stance_samples) / Math.max(1, d.samples), 1)} % of samples`],
    ['Updates', `${d.zupt_updates.toLocaleString()} ZUPT, ${d.hdr_updates} HDR${state.settingsInUse?.ekf?.hde_enabled ? `, ${d.hde_updates} HDE` : ''}`],
  ];
  if (d.moving_stances > 0) {
    rows.push(['Moving stances', `${d.moving_stances}: ZUPTs waited until the foot slowed`]);
  }
  if (d.filled_stances > 0) {
    rows.push(['Filled stances', `${d.filled_stances}: missed by the threshold, found alone in a long swing`]);
  }
  if (d.gyro_clipped_runs_repaired + d.gyro_clipped_runs_unrepaired > 0) {
    rows.push(['Gyro clipping', `${d.gyro_clipped_runs_repaired} runs at the gyro's range repaired${d.gyro_clipped_runs_unrepaired ? `, ${d.gyro_clipped_runs_unrepaired} left as measured` : ''}`]);
  }
  if (d.gaps.count > 0) {
    const g = d.gaps;
    const how = [`${d.bridged_gaps} interpolated`, d.capped_steps && `${d.capped_steps} capped to one step`,
      g.restarts && `${g.restarts} restarted (velocity at rest)`].filter(Boolean).join(', ');
    const span = (t) => (t < 1 ? `${fmt(1000 * t, 1)} ms` : `${fmt(t, 2)} s`);
    rows.push(['Gaps', `${g.count}, ${span(g.lost_s)} lost, the longest ${span(g.longest_s)} at ${fmt(g.longest_from_s, 1)} s: ${how}`]);
  }
  if (r.usSummary) {
    const u = r.usSummary;
    rows.push(['IMU/US distance', `${fmt(u.distance_m)} m`],
      ['IMU/US misclosure', `${fmt(u.misclosure.horizontal_m, 3)} m (${fmt(u.misclosure.horizontal_percent)} %)`],
      ['Ultrasound', `${u.usedSteps} of ${u.stepsWithUs} steps`]);
  }
  $('us-legend').hidden = !r.usPositions;
  fillDefinitions($('summary'), rows);
  for (const id of ['download-experiment', 'columns-button', 'download-trajectory', 'download-steps', 'download-geojson', 'download-png']) $(id).disabled = false;
  showRecordings();
  drawTrajectory();
  drawTrace();
  drawNis();
  drawHeight();
  walkChanged();
  if (truth) requestTruth(truth.files); else { $('truth').hidden = true; $('truth-empty').hidden = false; $('truth-legend').hidden = true; }
  // Milliseconds from navigation start to the first trajectory on screen (read by the e2e tests).
  const first = document.body.dataset.firstShownMs === undefined;
  document.body.dataset.firstShownMs ??= String(Math.round(performance.now()));
  enter('processed');
  // A shared link's panel and simulated walk, once the first recording is on screen.
  if (first) restoreView();
}

function cssVar(name) { return getComputedStyle(document.documentElement).getPropertyValue(name).trim(); }

function niceStep(span) {
  const raw = span / 6;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * p).find((v) => v >= raw) ?? raw;
}

function drawTrajectory() {
  const c = $('trajectory');
  const ctx = c.getContext('2d');
  const { positions, steps, stepLayout: L } = state.current;
  const n = positions.length / 3;
  // Step positions (mm) for tests and scripts comparing this view with the Live panel.
  const xy = [];
  for (let k = 0; k < steps.length; k += L.stride) xy.push([Math.round(steps[k + L.x_m] * 1000), Math.round(steps[k + L.y_m] * 1000)]);
  c.dataset.steps = JSON.stringify(xy);
  // The other recordings shown beside this one (the comparison table's checkboxes), each in its frame.
  const others = state.recordings.filter((r) => r.visible && r.name !== state.current.name);
  c.dataset.overlays = String(others.length);
  let [minX, maxX, minY, maxY] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const p of [positions, ...others.map((r) => r.positions)]) {
    for (let i = 0; i < p.length / 3; i++) {
      const x = p[3 * i], y = p[3 * i + 1];
      minX = Math.min(minX, x); maxX = Math.max(maxX, x); minY = Math.min(minY, y); maxY = Math.max(maxY, y);
    }
  }
  const pad = 36;
  const fitScale = Math.min((c.width - 2 * pad) / Math.max(maxX - minX, 1e-3), (c.height - 2 * pad) / Math.max(maxY - minY, 1e-3));
  // The fitted view, or the one the person zoomed and panned to (topView).
  const { cx, cy, scale } = state.topView ?? { cx: (minX + maxX) / 2, cy: (minY + maxY) / 2, scale: fitScale };
  const span = Math.max(Math.min(c.width, c.height) / scale, 1e-3);
  const px = (x) => c.width / 2 + (x - cx) * scale;
  const py = (y) => c.height / 2 - (y - cy) * scale; // y up
  state.view = { px, py, scale, cx, cy, fitScale };
  c.dataset.scale = scale.toFixed(3);
  c.dataset.centre = `${cx.toFixed(3)},${cy.toFixed(3)}`;
  ctx.fillStyle = cssVar('--panel'); ctx.fillRect(0, 0, c.width, c.height);
  // grid
  const g = niceStep(span);
  ctx.strokeStyle = cssVar('--grid'); ctx.lineWidth = 1; ctx.beginPath();
  for (let x = Math.floor((cx - c.width / 2 / scale) / g) * g; px(x) < c.width; x += g) { ctx.moveTo(px(x), 0); ctx.lineTo(px(x), c.height); }
  for (let y = Math.floor((cy - c.height / 2 / scale) / g) * g; py(y) > 0; y += g) { ctx.moveTo(0, py(y)); ctx.lineTo(c.width, py(y)); }
  ctx.stroke();
  // grid labels, in metres: x along the bottom edge, y along the left edge, with the axes' titles
  const label = (v) => String(Number(v.toFixed(6)));
  const labels = { x: [], y: [] };
  ctx.font = '12px system-ui'; ctx.fillStyle = cssVar('--muted');
  ctx.textAlign = 'center';
  for (let x = Math.ceil((cx - c.width / 2 / scale) / g) * g; px(x) < c.width - 24; x += g) {
    if (px(x) < 40) continue;
    ctx.fillText(label(x), px(x), c.height - 6); labels.x.push(label(x));
  }
  ctx.textAlign = 'left';
  for (let y = Math.ceil((cy - c.height / 2 / scale) / g) * g; py(y) > 30; y += g) {
    if (py(y) > c.height - 24) continue;
    ctx.fillText(label(y), 4, py(y) - 3); labels.y.push(label(y));
  }
  ctx.fillText('y (m)', 4, 16);
  ctx.textAlign = 'right'; ctx.fillText('x (m)', c.width - 6, c.height - 6); ctx.textAlign = 'left';
  c.dataset.gridLabels = JSON.stringify(labels);
  // scale bar, bottom right
  ctx.strokeStyle = cssVar('--fg'); ctx.fillStyle = cssVar('--fg'); ctx.lineWidth = 2; ctx.beginPath();
  const barEnd = c.width - 50;
  ctx.moveTo(barEnd - g * scale, c.height - 24); ctx.lineTo(barEnd, c.height - 24); ctx.stroke();
  ctx.font = '13px system-ui'; ctx.textAlign = 'right'; ctx.fillText(`${label(g)} m`, barEnd, c.height - 30); ctx.textAlign = 'left';
  // the other recordings, thinner, under this one
  for (const r of others) {
    const p = r.positions, m = p.length / 3, st = Math.max(1, Math.floor(m / 20000));
    ctx.strokeStyle = r.colour; ctx.lineWidth = 1.5; ctx.beginPath();
    for (let i = 0; i < m; i += st) { if (i === 0) ctx.moveTo(px(p[0]), py(p[1])); else ctx.lineTo(px(p[3 * i]), py(p[3 * i + 1])); }
    ctx.stroke();
    ctx.fillStyle = r.colour; ctx.beginPath(); ctx.arc(px(p[0]), py(p[1]), 5, 0, 2 * Math.PI); ctx.fill();
  }
  // the IMU/US path of this recording, when it has ultrasound and the toggle is on
  const usp = state.current.usPositions;
  c.dataset.imuUs = usp && $('show-imu-us').checked ? 'drawn' : 'none';
  if (c.dataset.imuUs === 'drawn') {
    ctx.strokeStyle = cssVar('--us'); ctx.lineWidth = 2; ctx.setLineDash([6, 4]); ctx.beginPath();
    const m = usp.length / 3, st = Math.max(1, Math.floor(m / 20000));
    for (let i = 0; i < m; i += st) { if (i === 0) ctx.moveTo(px(usp[0]), py(usp[1])); else ctx.lineTo(px(usp[3 * i]), py(usp[3 * i + 1])); }
    ctx.stroke(); ctx.setLineDash([]);
  }
  // measured footprints, in this walk's frame, with a line from each to where the walk has it
  const tr = state.current.truth?.errors;
  if (tr) {
    ctx.strokeStyle = cssVar('--muted'); ctx.lineWidth = 1.5; ctx.setLineDash([5, 4]); ctx.beginPath();
    tr.truth_in_nav_m.forEach((p, k) => (k === 0 ? ctx.moveTo(px(p[0]), py(p[1])) : ctx.lineTo(px(p[0]), py(p[1]))));
    ctx.stroke(); ctx.setLineDash([]);
    ctx.strokeStyle = cssVar('--end'); ctx.lineWidth = 1; ctx.beginPath();
    tr.truth_in_nav_m.forEach((p, k) => { const e = tr.estimate_in_nav_m[k]; ctx.moveTo(px(p[0]), py(p[1])); ctx.lineTo(px(e[0]), py(e[1])); });
    ctx.stroke();
    ctx.strokeStyle = cssVar('--muted'); ctx.lineWidth = 1.5;
    for (const p of tr.truth_in_nav_m) ctx.strokeRect(px(p[0]) - 4, py(p[1]) - 4, 8, 8);
  }
  c.dataset.truth = tr ? String(tr.truth_in_nav_m.length) : '0';
  // path
  ctx.strokeStyle = cssVar('--path'); ctx.lineWidth = 2; ctx.beginPath();
  const stride = Math.max(1, Math.floor(n / 20000));
  for (let i = 0; i < n; i += stride) {
    const X = px(positions[3 * i]), Y = py(positions[3 * i + 1]);
    if (i === 0) ctx.moveTo(X, Y); else ctx.lineTo(X, Y);
  }
  ctx.stroke();
  // steps
  ctx.fillStyle = cssVar('--fg');
  for (let k = 0; k < steps.length / L.stride; k++) {
    ctx.beginPath(); ctx.arc(px(steps[k * L.stride + L.x_m]), py(steps[k * L.stride + L.y_m]), 3, 0, 2 * Math.PI); ctx.fill();
  }
  // start and end, and the starting heading (+x) as an arrow from the start
  const [sx, sy] = [px(positions[0]), py(positions[1])];
  ctx.strokeStyle = cssVar('--start'); ctx.fillStyle = cssVar('--start'); ctx.lineWidth = 2.5; ctx.beginPath();
  ctx.moveTo(sx, sy); ctx.lineTo(sx + 34, sy); ctx.stroke();
  ctx.beginPath(); ctx.moveTo(sx + 42, sy); ctx.lineTo(sx + 32, sy - 5); ctx.lineTo(sx + 32, sy + 5); ctx.closePath(); ctx.fill();
  ctx.fillStyle = cssVar('--start'); ctx.beginPath(); ctx.arc(sx, sy, 7, 0, 2 * Math.PI); ctx.fill();
  ctx.fillStyle = cssVar('--end');
  ctx.fillRect(px(positions[3 * (n - 1)]) - 5, py(positions[3 * (n - 1) + 1]) - 5, 10, 10);
  ctx.fillStyle = cssVar('--muted'); ctx.textAlign = 'right'; ctx.fillText('start ● (arrow: the starting heading, +x)   end ■', c.width - 10, 18); ctx.textAlign = 'left';
}

const SIGNALS = {
  statistic: (r) => ({ values: r.statistic, threshold: r.threshold, unit: r.detector === 'paper' ? '|ω| deg/s' : 'log10 T' }),
  gyro: (r) => ({ values: r.gyroDps, threshold: null, unit: 'deg/s' }),
  accel: (r) => ({ values: r.accelMps2, threshold: null, unit: 'm/s²' }),
};

const SIGNAL_LABELS = { statistic: 'detector statistic', gyro: '|ω|', accel: '|a|' };
const trace = new Trace($('trace'));
function drawTrace() {
  const { values, threshold, unit } = SIGNALS[$('trace-signal').value](state.current);
  trace.show({ time: state.current.time, values, threshold, stance: state.current.stance, unit, label: SIGNAL_LABELS[$('trace-signal').value] });
}
$('trace-signal').addEventListener('change', () => state.current && drawTrace());

// The ZUPT's NIS over the same time axis: χ²₃ has mean 3 and 95 % of its mass below 7.81.
const nisPlot = new Trace($('nis'));
function drawNis() {
  const { zuptTime, zuptNis, time } = state.current;
  // A walk without ZUPTs (no stance found) has nothing to plot: hide the last walk's plot rather than keep it.
  $('nis').hidden = !zuptTime?.length;
  if ($('nis').hidden) return;
  // NIS of 0 cannot sit on a log axis: floor it at 1e-3.
  const values = zuptNis.map((v) => Math.max(v, 1e-3));
  nisPlot.show({ time: zuptTime, values, threshold: new Float64Array(values.length).fill(7.81), stance: null,
    unit: 'NIS', label: 'ZUPT NIS', t0: time[0], thresholdLabel: 'χ² 95 % (7.81)', logY: true, pointsOnly: true });
}

// Height against the horizontal distance walked: stairs and ramps show as slopes, level walking as a flat line.
const heightPlot = new Trace($('height'));
function drawHeight() {
  const { positions } = state.current;
  const n = positions.length / 3;
  // Every sample's distance is summed, every `stride`-th kept: height changes over steps, not milliseconds, and an
  // hour at 200 Hz keeps 60,000 points instead of 720,000.
  const stride = Math.max(1, Math.ceil(n / 60000));
  const m = Math.ceil(n / stride);
  const dist = new Float64Array(m), z = new Float64Array(m);
  // The filter's own 95 % band of the height (±1.96 σ_z): where it stops believing itself, the band widens.
  const sd = state.current.positionStd;
  const withBand = sd && sd.length === 3 * n;
  const lo = withBand ? new Float64Array(m) : null, hi = withBand ? new Float64Array(m) : null;
  let walked = 0;
  for (let i = 0; i < n; i++) {
    if (i > 0) walked += Math.hypot(positions[3 * i] - positions[3 * i - 3], positions[3 * i + 1] - positions[3 * i - 2]);
    if (i % stride) continue;
    const k = i / stride;
    dist[k] = walked;
    z[k] = positions[3 * i + 2] - positions[2];
    if (withBand) { lo[k] = z[k] - 1.96 * sd[3 * i + 2]; hi[k] = z[k] + 1.96 * sd[3 * i + 2]; }
  }
  const band = withBand ? { lo, hi, label: 'filter 95 %' } : null;
  heightPlot.show({ time: dist, values: z, threshold: null, stance: null, unit: 'height (m)', label: 'height', xLabel: 'distance walked (m)', band });
}

$('trajectory').addEventListener('mousemove', (e) => {
  const tip = $('tooltip');
  if (!state.current || !state.view) return;
  const c = e.currentTarget, rect = c.getBoundingClientRect();
  const mx = ((e.clientX - rect.left) / rect.width) * c.width, my = ((e.clientY - rect.top) / rect.height) * c.height;
  const { steps, stepLayout: L } = state.current;
  let best = -1, bestD = 12 * 12;
  for (let k = 0; k < steps.length / L.stride; k++) {
    const dx = state.view.px(steps[k * L.stride + L.x_m]) - mx, dy = state.view.py(steps[k * L.stride + L.y_m]) - my;
    if (dx * dx + dy * dy < bestD) { bestD = dx * dx + dy * dy; best = k; }
  }
  tip.hidden = best < 0;
  if (best >= 0) {
    tip.textContent = `step ${best}: ${fmt(steps[best * L.stride + L.length_m])} m at ${fmt(steps[best * L.stride + L.time_s], 1)} s`;
    tip.style.left = `${(mx / c.width) * rect.width + 10}px`; tip.style.top = `${(my / c.height) * rect.height - 24}px`;
  }
});
$('trajectory').addEventListener('mouseleave', () => { $('tooltip').hidden = true; });

// Top view zoom and pan: the wheel or a pinch zooms, dragging (mouse or finger) pans, double-click or Home fits the
// walk again; with the view focused, arrow keys pan and + / − zoom.
function canvasPoint(e) {
  const c = $('trajectory'), rect = c.getBoundingClientRect();
  return [((e.clientX - rect.left) / rect.width) * c.width, ((e.clientY - rect.top) / rect.height) * c.height];
}
function zoomTop(factor, at) {
  if (!state.current || !state.view) return;
  const c = $('trajectory');
  const [mx, my] = at ?? [c.width / 2, c.height / 2];
  // The world point under the cursor stays put.
  const wx = state.view.cx + (mx - c.width / 2) / state.view.scale, wy = state.view.cy - (my - c.height / 2) / state.view.scale;
  const scale = Math.min(Math.max(state.view.scale * factor, state.view.fitScale / 20), state.view.fitScale * 500);
  state.topView = { cx: wx - (mx - c.width / 2) / scale, cy: wy + (my - c.height / 2) / scale, scale };
  drawTrajectory();
}
function panTop(dxPx, dyPx) {
  if (!state.current || !state.view) return;
  state.topView = { cx: state.view.cx - dxPx / state.view.scale, cy: state.view.cy + dyPx / state.view.scale, scale: state.view.scale };
  drawTrajectory();
}
function fitTop() { state.topView = null; if (state.current) drawTrajectory(); }
$('show-imu-us').addEventListener('change', () => state.current && drawTrajectory());
$('trajectory').addEventListener('wheel', (e) => { e.preventDefault(); zoomTop(e.deltaY < 0 ? 1.25 : 0.8, canvasPoint(e)); }, { passive: false });
$('trajectory').addEventListener('dblclick', fitTop);
// Pointers (mouse, pen, touch): one drags the view, two pinch it (zoom about their midpoint, pan with it).
const touches = new Map();
$('trajectory').addEventListener('pointerdown', (e) => {
  try { e.currentTarget.setPointerCapture(e.pointerId); } catch { /* a synthetic pointer cannot be captured */ }
  touches.set(e.pointerId, canvasPoint(e));
});
$('trajectory').addEventListener('pointermove', (e) => {
  const last = touches.get(e.pointerId);
  if (!last) return;
  const p = canvasPoint(e);
  if (touches.size === 1) panTop(p[0] - last[0], p[1] - last[1]);
  else if (touches.size === 2) {
    const [other] = [...touches].filter(([id]) => id !== e.pointerId).map(([, q]) => q);
    const d0 = Math.hypot(last[0] - other[0], last[1] - other[1]), d1 = Math.hypot(p[0] - other[0], p[1] - other[1]);
    const m0 = [(last[0] + other[0]) / 2, (last[1] + other[1]) / 2], m1 = [(p[0] + other[0]) / 2, (p[1] + other[1]) / 2];
    panTop(m1[0] - m0[0], m1[1] - m0[1]);
    if (d0 > 1) zoomTop(d1 / d0, m1);
  }
  touches.set(e.pointerId, p);
});
for (const type of ['pointerup', 'pointercancel']) $('trajectory').addEventListener(type, (e) => touches.delete(e.pointerId));
$('trajectory').addEventListener('keydown', (e) => {
  const step = 40;
  const keys = {
    ArrowLeft: () => panTop(step, 0), ArrowRight: () => panTop(-step, 0), ArrowUp: () => panTop(0, step), ArrowDown: () => panTop(0, -step),
    '+': () => zoomTop(1.25), '=': () => zoomTop(1.25), '-': () => zoomTop(0.8), Home: fitTop,
  };
  if (keys[e.key]) { e.preventDefault(); keys[e.key](); }
});

// Ground truth for the recording on show: measured footprints (gdins), errors per step as in §3.
const truthAbs = new Trace($('truth-abs'));
const truthPct = new Trace($('truth-pct'));
/** `files`: one or two { name, bytes } (gdins: the stride-index file, and `_gcp.csv` for the floor positions). */
async function requestTruth(files) {
  const name = files.map((f) => f.name).join(' and ');
  const reply = await request(ask.truth(files.map((f) => ({ name: f.name, bytes: f.bytes.slice(0) }))));
  if (reply.type !== 'truth-result') {
    setStatus(`Could not compare with ${name}: ${reply.message}`, true);
    state.current.truth = null;
    return;
  }
  state.current.truth = { name, files, errors: reply.errors };
  const e = reply.errors.first_step;
  setStatus(`${state.current.name} against ${name}: mean error per step ${fmt(e.mean_m, 3)} m, final ${fmt(e.final_percent)} % of the distance walked.`);
  showTruth();
  drawTrajectory();
}
function showTruth() {
  const { name, errors } = state.current.truth;
  const e = errors.first_step, b = errors.best_fit;
  $('truth').hidden = false;
  $('truth-empty').hidden = true;
  $('truth-legend').hidden = false;
  $('truth-status').textContent = `${name}: ${e.absolute_m.length} footprints (the start and ${e.absolute_m.length - 1} steps) against ${state.current.name}.`;
  const walked = e.travelled_m.at(-1) ?? 0;
  const rows = [
    ['Distance walked (truth)', `${fmt(walked)} m`],
    ['Mean error', `${fmt(e.mean_m, 3)} m`],
    ['Largest error', `${fmt(e.max_m, 3)} m`],
    ['Final error', `${fmt(e.final_m, 3)} m (${fmt(e.final_percent)} %)`],
    ['Cumulative error (Table 1)', `${fmt(e.cumulative_m)} m, ${fmt(e.cumulative_percent, 1)} %`],
    ['Mean error, best-fit rotation', `${fmt(b.mean_m, 3)} m`],
  ];
  // The error budget: which part of the error is the strides' lengths, which their directions.
  const u = errors.budget;
  rows.push(
    ['Stride length error', `${fmt(Math.abs(100 * u.stride_length_bias_m), 1)} cm ${u.stride_length_bias_m < 0 ? 'short' : 'long'} (|error| ${fmt(100 * u.stride_length_mae_m, 1)} cm)`],
    ['Stride direction error', `${fmt(u.stride_direction_rms_deg, 1)}° RMS`],
    ['Mean error, true stride directions', `${fmt(u.mean_with_true_directions_m, 3)} m`],
    ['Mean error, true stride lengths', `${fmt(u.mean_with_true_lengths_m, 3)} m`],
  );
  fillDefinitions($('truth-summary'), rows);
  const stepNo = Float64Array.from(e.absolute_m, (_, k) => k);
  truthAbs.show({ time: stepNo, values: Float64Array.from(e.absolute_m), threshold: null, stance: null, unit: 'error (m)', label: 'error', xLabel: 'footstep' });
  truthPct.show({ time: stepNo, values: Float64Array.from(e.percent), threshold: null, stance: null, unit: 'error (%)', label: 'error', xLabel: 'footstep' });
  $('truth').dataset.mean = e.mean_m.toFixed(4);
}
$('truth-file').addEventListener('change', async (e) => {
  const fs = [...(e.target.files ?? [])].slice(0, 2);
  e.target.value = '';
  if (!fs.length || !state.current) return;
  await requestTruth(await Promise.all(fs.map(async (f) => ({ name: f.name, bytes: new Uint8Array(await f.arrayBuffer()) }))));
  if (state.current?.truth) showTab('truth');
});

// Column-map dialog
function fillSelect(select, header, preferred) {
  select.replaceChildren(...header.map((h, i) => Object.assign(document.createElement('option'), { value: h, textContent: h || `column ${i + 1}` })));
  if (preferred !== undefined && header.includes(preferred)) select.value = preferred;
}
function guess(header, kind, axis) {
  const re = new RegExp(`${kind}.*${axis}\\b|${kind}.*${axis}$`, 'i');
  return header.find((h) => re.test(h.replace(/\(.*\)/, '').trim()));
}
function openColumns(header, reason, map) {
  state.dialogHeader = header;
  $('columns-reason').textContent = reason || 'Confirm or change which column holds what.';
  const imu = map?.imus?.[0];
  fillSelect($('time-column'), header, map?.time?.column ?? header.find((h) => /time|stamp/i.test(h)));
  ['x', 'y', 'z'].forEach((a, i) => {
    fillSelect($(`a${a}`), header, imu?.accel?.[i] ?? guess(header, 'acc', a));
    fillSelect($(`g${a}`), header, imu?.gyro?.[i] ?? guess(header, 'gyr', a));
  });
  // Every spelling of raw counts (counts, lsb, raw, adc) is the dialog's one `counts`.
  const unit = (u) => (/^(counts?|lsb|raw|adc)$/i.test(u) ? 'counts' : u);
  if (imu) { $('accel-unit').value = unit(imu.accel_unit); $('gyro-unit').value = unit(imu.gyro_unit); }
  if (map?.time?.unit) $('time-unit').value = map.time.unit;
  const rate = map?.time?.sample_rate_hz;
  $('time-source').value = rate ? 'rate' : 'column';
  if (rate) $('rate').value = rate;
  syncTimeSource();
  // `columns` while the dialog waits for the person: nothing is processed until it closes.
  enter('columns');
  // Escape closes without a value, so the last Process must not linger.
  $('columns-dialog').returnValue = '';
  $('columns-dialog').showModal();
}
function syncTimeSource() {
  const rate = $('time-source').value === 'rate';
  $('rate-label').hidden = !rate; $('time-column-label').hidden = rate; $('time-unit-label').hidden = rate;
}
$('time-source').addEventListener('change', syncTimeSource);
$('columns-dialog').addEventListener('close', () => {
  if ($('columns-dialog').returnValue !== 'ok' || !state.lastInput) {
    if (state.lastInput && /^Processing /.test($('status').textContent)) {
      setStatus(`${state.lastInput.name} was not opened: its columns were not chosen. Open it again to choose them.`);
    }
    settle();
    return;
  }
  const time = $('time-source').value === 'rate'
    ? { sample_rate_hz: Number($('rate').value) }
    : { column: $('time-column').value, unit: $('time-unit').value };
  const map = {
    time,
    imus: [{
      accel: ['ax', 'ay', 'az'].map((id) => $(id).value), accel_unit: $('accel-unit').value,
      gyro: ['gx', 'gy', 'gz'].map((id) => $(id).value), gyro_unit: $('gyro-unit').value,
    }],
  };
  if (state.dialogHeader?.length) rememberMap(state.dialogHeader, map);
  state.lastInput.run(map);
});
$('columns-button').addEventListener('click', () => state.current && openColumns(state.current.header, null, state.current.columnMap));

// Files
/** Open files one after another; each joins the comparison, the last stays on show. */
/** A phone app's accelerometer and gyroscope saved apart (Sensor Logger, phyphox): the pair among `files`. */
function sensorPair(files) {
  const base = (f) => f.name.toLowerCase().replace(/\s*\(\d+\)(?=\.csv$)/, '');
  const accel = files.find((f) => ['totalacceleration.csv', 'accelerometer.csv'].includes(base(f)));
  const gyro = files.find((f) => base(f) === 'gyroscope.csv');
  return accel && gyro ? { accel, gyro } : null;
}

// The tabs that show the walk on show; opening a recording from any other goes to Track.
const WALK_TABS = ['track', 'compare', 'truth', 'plan'];
async function openFiles(files) {
  if (!WALK_TABS.includes(currentTab())) showTab('track');
  const pair = sensorPair(files);
  const recordings = files.length - (pair ? 1 : 0);
  if (pair) {
    files = files.filter((f) => f !== pair.accel && f !== pair.gyro);
    const [accel, gyro] = await Promise.all([pair.accel, pair.gyro].map(async (f) => new Uint8Array(await f.arrayBuffer())));
    await process(pair.accel.name, { accel, gyro: { name: pair.gyro.name, bytes: gyro } }, null);
  }
  for (const f of files) {
    if (/\.experiment\.json$/i.test(f.name)) { await openExperiment(f); continue; }
    if (state.pendingExperiment) {
      const { doc, file } = state.pendingExperiment;
      state.pendingExperiment = null;
      const bytes = new Uint8Array(await f.arrayBuffer());
      if ((await sha256(bytes)) === doc.recording.sha256) { await finishExperiment(doc, file, bytes); continue; }
      state.nextNote = ` This is not the recording of ${file} (its SHA-256 differs), so it opened as a new recording.`;
    }
    await process(f.name, f, null);
  }
  if (recordings >= 2 && state.recordings.length >= 2) showTab('compare');
}
$('file-input').addEventListener('change', (e) => { const fs = [...(e.target.files ?? [])]; e.target.value = ''; if (fs.length) openFiles(fs); });
const zone = document.body;
zone.addEventListener('dragover', (e) => { e.preventDefault(); $('drop-zone').classList.add('dragging'); });
zone.addEventListener('dragleave', () => $('drop-zone').classList.remove('dragging'));
zone.addEventListener('drop', (e) => {
  e.preventDefault();
  $('drop-zone').classList.remove('dragging');
  const fs = [...(e.dataTransfer?.files ?? [])];
  if (fs.length) openFiles(fs);
});

function download(name, content, type = 'text/csv') {
  const url = URL.createObjectURL(content instanceof Blob ? content : new Blob([content], { type }));
  const a = Object.assign(document.createElement('a'), { href: url, download: name });
  a.click();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}
const base = () => (state.current?.name ?? 'walk').replace(/\.[^.]*$/, '');
// Exports are made in the worker when asked for (an hour's trajectory CSV is about 100 MB).
async function exportAs(format, name, type) {
  if (!state.current) return;
  const reply = await request(ask.export(format));
  if (reply.type === 'export') download(name, reply.text, type);
  else setStatus(`Could not export ${name}: ${reply.message}`, true);
}
$('download-trajectory').addEventListener('click', () => exportAs('trajectory-csv', `${base()}-trajectory.csv`, 'text/csv'));
$('download-steps').addEventListener('click', () => exportAs('steps-csv', `${base()}-steps.csv`, 'text/csv'));
$('download-geojson').addEventListener('click', () => exportAs('geojson', `${base()}.geojson`, 'application/geo+json'));
$('download-png').addEventListener('click', () => state.current && $('trajectory').toBlob((png) => png && download(`${base()}-trajectory.png`, png), 'image/png'));

// The experiment file (experiment.js, docs/EXPERIMENT.md): save the piece of work on show, and reopen one.
async function saveExperiment() {
  if (!state.current) return;
  const source = state.sources.get(state.current.name);
  if (source?.gyro) { setStatus('An experiment file holds one recording file; this walk was merged from two. Merge them into one file first: footpath convert TotalAcceleration.csv --gyro Gyroscope.csv --out walk.csv, then open walk.csv.', true); return; }
  const bytes = source instanceof Blob ? new Uint8Array(await source.arrayBuffer()) : source;
  const calibration = storedCalibration();
  const doc = {
    format: FORMAT, version: VERSION, saved: new Date().toISOString(), footpath_version: state.footpathVersion,
    recording: await recordingEntry(state.current.name, bytes, state.current.columnMap),
    settings: state.settingsInUse ?? defaultSettingsValues(),
    calibration: calibration ? JSON.parse(calibration) : null,
    map: currentPlan(),
    results: resultFigures(state.current.summary, state.current.usSummary, iupSummary()),
  };
  download(`${base()}.experiment.json`, JSON.stringify(doc, null, 1), 'application/json');
  setStatus(`Saved the experiment: ${state.current.name}${doc.recording.text || doc.recording.base64 ? ' (embedded)' : ' (referenced by its SHA-256; too large to embed)'}, settings, ${doc.calibration ? 'calibration, ' : ''}${doc.map ? 'floor plan, ' : ''}and results.`);
}

async function openExperiment(file) {
  let doc;
  try { doc = parseExperiment(file.name, await file.text()); } catch (e) { setStatus(`Could not open the experiment: ${e.message}`, true); return; }
  if (doc.settings) {
    const check = await request(ask.checkSettings(doc.settings));
    if (check.type !== 'settings-ok') { setStatus(`Could not open the experiment: ${file.name}: settings: ${check.message}`, true); return; }
  }
  state.settingsInUse = doc.settings ?? null;
  useSettings(state.settingsInUse);
  useCalibration(doc.calibration ? JSON.stringify(doc.calibration) : null);
  loadPlan(doc.map ?? { walls: [], landmarks: [], start: null }, doc.map ? `The floor plan of ${file.name}.` : '');
  const bytes = embeddedBytes(doc.recording);
  if (!bytes) {
    state.pendingExperiment = { doc, file: file.name };
    setStatus(`${file.name}: settings${doc.calibration ? ', calibration' : ''}${doc.map ? ' and floor plan' : ''} restored. Now open ${doc.recording.name} (${doc.recording.bytes.toLocaleString()} bytes) to finish.`);
    return;
  }
  await finishExperiment(doc, file.name, bytes);
}

async function finishExperiment(doc, fileName, bytes) {
  const r = doc.recording;
  if ((await sha256(bytes)) !== r.sha256) { setStatus(`${fileName}: the recording's bytes do not match its SHA-256 (${r.sha256.slice(0, 12)}…): not reopened.`, true); return; }
  const reply = await process(r.name, bytes, r.column_map);
  if (reply.type !== 'result') return; // the status already says why
  let iup = null;
  if (doc.map?.start && doc.results?.iup) iup = await constrainWalk();
  const differences = compareFigures(doc.results, resultFigures(state.current.summary, state.current.usSummary, iup));
  const what = `${r.name} with its settings${doc.calibration ? ', calibration' : ''}${doc.map ? ', floor plan' : ''}${iup ? ' and IUP run' : ''}`;
  if (differences.length) setStatus(`Reopened ${fileName}: ${what}. These results differ from the saved ones (saved by Footpath ${doc.footpath_version ?? '?'}): ${differences.join('; ')}.`, true);
  else setStatus(`Reopened ${fileName}: ${what}. The results match the saved ones.`);
  document.body.dataset.experiment = differences.length ? 'differs' : 'matches';
}

$('download-experiment').addEventListener('click', saveExperiment);
$('experiment-open').addEventListener('change', (e) => { const f = e.target.files?.[0]; e.target.value = ''; if (f) { if (!WALK_TABS.includes(currentTab())) showTab('track'); openExperiment(f); } });

/** Take over boot.js's demo request, then hear the worker's replies, the early ones first. */
async function adoptBootDemo() {
  const { worker: w, early, demo } = boot;
  const bytes = await demo.ready;
  if (bytes) begin(demo.id, demo.name, bytes, null);
  boot = null;
  w.onmessage = onWorkerMessage;
  for (const event of early.splice(0)) onWorkerMessage(event);
  if (!bytes) loadDemo();
}

async function loadDemo() {
  const res = await fetch('demo/short_walk.csv');
  if (!res.ok) { setStatus('The demo walk could not be loaded.', true); return; }
  process('short_walk.csv (demo: x-io, MIT)', new Uint8Array(await res.arrayBuffer()), null);
}
$('demo-button').addEventListener('click', loadDemo);
window.addEventListener('resize', () => { if (state.current) drawTrajectory(); });
matchMedia('(prefers-color-scheme: dark)').addEventListener('change', () => { if (state.current) { drawTrajectory(); drawTrace(); drawNis(); drawHeight(); } });
function request(message) {
  const id = state.nextId++;
  state.requested.add(id);
  return new Promise((resolve) => { state.pending.set(id, resolve); state.worker.postMessage({ ...message, id }); });
}
initSimulate(request, download);
const restoreView = initShare({ settingsInUse: () => state.settingsInUse, defaults: defaultSettingsValues, simulated: lastSimulated, tab: currentTab, showTab });
request(ask.defaults()).then((r) => { state.footpathVersion = r.version; });
const calibrateFromSession = initCalibrate(request, download, (header, reason, run) => {
  state.lastInput = { name: 'session', bytes: null, run };
  openColumns(header, reason, null);
});
initLive(download, calibrateFromSession);
initMapEditor(download, request, () => state.current && { name: state.current.name, positions: state.current.positions, usPositions: state.current.usPositions });
if (boot) adoptBootDemo(); else loadDemo();
initSettings(request, download, async (values) => {
  const check = await request(ask.checkSettings(values));
  if (check.type !== 'settings-ok') return check.message;
  state.settingsInUse = values;
  if (state.lastRecording) {
    const reply = await state.lastRecording.run(state.current?.columnMap ?? null);
    if (reply.type === 'error') return reply.message;
  }
  return null;
});

// File pickers are labels styled as buttons (the inputs are hidden): make them reachable and usable from the
// keyboard, as buttons are.
for (const label of document.querySelectorAll('label.button[for]')) {
  label.tabIndex = 0;
  label.setAttribute('role', 'button');
  label.addEventListener('keydown', (e) => {
    if (e.key !== 'Enter' && e.key !== ' ') return;
    e.preventDefault();
    document.getElementById(label.htmlFor)?.click();
  });
}

// Offline use: a service worker keeps the page's files (sw.js). Pages opened from file:// have none.
if ('serviceWorker' in navigator && location.protocol.startsWith('http')) {
  navigator.serviceWorker.register('sw.js')
    .then(() => navigator.serviceWorker.ready)
    .then(() => {
      $('offline-state').textContent = 'Saved for offline use: this page works without a network from now on.';
      document.body.dataset.offline = 'ready';
    })
    .catch((e) => { $('offline-state').textContent = `Not available offline (${e.message}).`; });
}

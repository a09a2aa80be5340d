// The "Calibrate the IMUs" panel: a session file goes to the worker, which segments it and solves Eqs. 3 and 5;
// the page shows the segments, the before/after tables, and keeps the calibration in browser storage.
import { Trace } from './trace.js';
import { ask } from './protocol.js';

const $ = (id) => document.getElementById(id);
const fmt = (v, d = 2) => (Number.isFinite(v) ? v.toFixed(d) : '–');
export const STORAGE_KEY = 'footpath.calibration';
let current = null;

/** The calibration kept for processing (JSON text), or null. */
export function storedCalibration() {
  try { return localStorage.getItem(STORAGE_KEY); } catch { return null; }
}

/** Keep `text` (a calibration file's JSON) for processing, or forget the calibration when null. */
export function useCalibration(text) {
  try { if (text) localStorage.setItem(STORAGE_KEY, text); else localStorage.removeItem(STORAGE_KEY); } catch { /* storage unavailable */ }
  showCalibrationState();
}

export function showCalibrationState() {
  const text = storedCalibration();
  const state = $('calibration-state');
  if (!text) {
    state.textContent = 'No calibration in use: the sensor values are taken as they are.';
    state.classList.remove('active');
    $('forget-calibration').hidden = true;
    return;
  }
  let label = 'a stored calibration';
  try { const f = JSON.parse(text); label = `${f.device || 'device'}, ${f.date || 'undated'}`; } catch { /* shown as is */ }
  state.textContent = `Calibration in use: ${label}.`;
  state.classList.add('active');
  $('forget-calibration').hidden = false;
}

/** Before any session: say what will appear here instead of an empty box. */
function drawEmpty() {
  const el = $('cal-trace');
  if (el.querySelector('.trace-empty') || calTrace?.plot) return;
  el.append(Object.assign(document.createElement('p'), {
    className: 'trace-empty',
    textContent: 'No session yet. Open a calibration session, or try a simulated one: its angular rate appears here, with the still poses shaded.',
  }));
}

let calTrace = null;
/** The session's angular rate with the still poses shaded and the turns numbered (uPlot: zoom and pan as in the
 * sensor trace). */
function drawTrace() {
  const { time, gyroDps, segments } = current;
  const still = new Uint8Array(time.length);
  for (const p of segments.poses) still.fill(1, p.first, p.last + 1);
  const marks = segments.motions.map((m, k) => [(time[m.first] + time[m.last]) / 2, `${k + 1}`]);
  calTrace ??= new Trace($('cal-trace'));
  calTrace.show({ time, values: gyroDps, threshold: null, stance: still, unit: '|ω| (°/s)', label: '|ω|', marks });
}

function cell(text, cls) { return Object.assign(document.createElement('td'), { textContent: text, className: cls ?? '' }); }

function showTables() {
  const imu = Number($('cal-imu').value);
  const r = current.reports[imu];
  $('cal-poses').tBodies[0].replaceChildren(...r.poses.map((p, k) => {
    const tr = document.createElement('tr');
    tr.append(cell(`${k + 1}`), cell(`${p.first}–${p.last}`), cell(fmt(p.norm_before_mps2, 4)),
      cell(`${fmt(p.error_before_percent, 2)} %`, Math.abs(p.error_before_percent) > 0.1 ? 'bad' : ''),
      cell(fmt(p.norm_after_mps2, 4)), cell(`${fmt(p.error_after_percent, 3)} %`, Math.abs(p.error_after_percent) <= 0.1 ? 'good' : 'bad'));
    return tr;
  }));
  $('cal-rotations').tBodies[0].replaceChildren(...r.rotations.map((q, k) => {
    const tr = document.createElement('tr');
    tr.append(cell(`${k + 1}`), cell(`${q.first}–${q.last}`), cell(fmt(q.turned_deg, 0)), cell(fmt(q.error_before_deg, 2)),
      cell(fmt(q.error_after_deg, 2), q.error_after_deg < q.error_before_deg ? 'good' : 'bad'), cell(q.used ? 'yes' : 'no'));
    return tr;
  }));
  const notes = [
    `E_a ${r.accel_model} from ${r.distinct_orientations} distinct orientations; |a| RMS error after: ${fmt(r.accel_rms_percent, 3)} % of g.`,
    r.gyro_scale_estimated ? `E_ω estimated; gravity prediction RMS error after: ${fmt(r.gyro_rms_deg, 2)}°.` : 'E_ω not estimated (identity kept); the gyro bias is applied.',
    ...r.warnings,
  ];
  $('cal-notes').replaceChildren(...notes.map((t) => Object.assign(document.createElement('li'), { textContent: t })));
}

function show(reply) {
  current = reply;
  const r0 = reply.reports[0];
  $('cal-status').textContent = `${reply.name}: ${r0.poses.length} static poses (${r0.distinct_orientations} distinct orientations) and ${r0.rotations.length} turns found; ${reply.reports.length} IMU${reply.reports.length > 1 ? 's' : ''} calibrated.`;
  $('cal-status').classList.remove('error');
  $('cal-imu').replaceChildren(...reply.reports.map((r) => Object.assign(document.createElement('option'), { value: `${r.imu}`, textContent: `${r.imu}` })));
  $('cal-download').disabled = false;
  $('cal-use').disabled = false;
  drawTrace();
  showTables();
  document.body.dataset.calibration = 'done';
}

/** Wire the panel: `request(message)` talks to the worker, `askColumns(header, reason, run)` opens the dialog. */
export function initCalibrate(request, download, askColumns) {
  const run = async (name, bytes, columnMap, simulatedSeed) => {
    $('cal-status').textContent = `Calibrating from ${name}…`;
    $('cal-status').classList.remove('error');
    const reply = await request(simulatedSeed === undefined
      ? ask.calibrate({ name, bytes: bytes.slice(0), columnMap })
      : ask.calibrate({ name, simulatedSeed }));
    if (reply.type === 'cal-result') { show(reply); return reply; }
    if (reply.type === 'needs-columns') askColumns(reply.header, reply.reason, (map) => run(name, bytes, map));
    else {
      $('cal-status').textContent = `Could not calibrate from ${name}: ${reply.message}`;
      $('cal-status').classList.add('error');
    }
    return null;
  };
  $('cal-file').addEventListener('change', async (e) => {
    const f = e.target.files?.[0];
    e.target.value = '';
    if (f) run(f.name, new Uint8Array(await f.arrayBuffer()), null);
  });
  let seed = 0;
  $('cal-simulated').addEventListener('click', () => { seed += 1; run(`simulated session (seed ${seed})`, null, null, seed); });
  $('cal-imu').addEventListener('change', () => current && showTables());
  $('cal-download').addEventListener('click', () => current && download('calibration.json', current.fileJson, 'application/json'));
  $('cal-use').addEventListener('click', () => {
    if (!current) return;
    try { localStorage.setItem(STORAGE_KEY, current.fileJson); } catch (err) {
      $('cal-status').textContent = `The browser would not store the calibration: ${err.message}`;
      $('cal-status').classList.add('error');
      return;
    }
    showCalibrationState();
    $('cal-status').textContent = 'Kept: recordings opened from now on are processed with this calibration.';
  });
  $('forget-calibration').addEventListener('click', () => {
    try { localStorage.removeItem(STORAGE_KEY); } catch { /* nothing stored */ }
    showCalibrationState();
  });
  matchMedia('(prefers-color-scheme: dark)').addEventListener('change', () => current && drawTrace());
  drawEmpty();
  showCalibrationState();
  // For the Live panel's wizard: solve from a session recorded live and keep the result.
  return async (name, bytes) => {
    const reply = await run(name, bytes, null);
    if (!reply) return false;
    try { localStorage.setItem(STORAGE_KEY, reply.fileJson); } catch { return false; }
    showCalibrationState();
    return true;
  };
}

// The "Calibrate the IMUs" panel: a session file goes to the worker, which segments it and solves Eqs. 3 and 5;
// the page shows the segments, the before/after tables, and keeps the calibration in browser storage.
const $ = (id) => document.getElementById(id);
const css = (name) => getComputedStyle(document.documentElement).getPropertyValue(name).trim();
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
  const c = $('cal-trace');
  const ctx = c.getContext('2d');
  ctx.fillStyle = css('--panel'); ctx.fillRect(0, 0, c.width, c.height);
  ctx.fillStyle = css('--muted'); ctx.font = '15px system-ui'; ctx.textAlign = 'center';
  ctx.fillText('No session yet. Open a calibration session, or try a simulated one: its angular rate appears here,', c.width / 2, c.height / 2 - 10);
  ctx.fillText('with the still poses shaded.', c.width / 2, c.height / 2 + 14);
  ctx.textAlign = 'left';
}

function drawTrace() {
  const c = $('cal-trace');
  const ctx = c.getContext('2d');
  const { time, gyroDps, isStatic, segments } = current;
  const n = time.length;
  const pad = { l: 44, r: 8, t: 8, b: 22 };
  let hi = 1;
  for (let i = 0; i < n; i++) hi = Math.max(hi, gyroDps[i]);
  const t0 = time[0], t1 = time[n - 1];
  const X = (t) => pad.l + ((t - t0) / (t1 - t0 || 1)) * (c.width - pad.l - pad.r);
  const Y = (v) => c.height - pad.b - (v / hi) * (c.height - pad.t - pad.b);
  ctx.fillStyle = css('--panel'); ctx.fillRect(0, 0, c.width, c.height);
  ctx.fillStyle = css('--stance');
  for (const p of segments.poses) ctx.fillRect(X(time[p.first]), pad.t, Math.max(1, X(time[p.last]) - X(time[p.first])), c.height - pad.t - pad.b);
  ctx.strokeStyle = css('--path'); ctx.lineWidth = 1; ctx.beginPath();
  let col = -1, mn = 0, mx = 0;
  const flush = () => { if (col >= 0) { ctx.moveTo(col + 0.5, Y(mn)); ctx.lineTo(col + 0.5, Y(mx) - 0.5); } };
  for (let i = 0; i < n; i++) {
    const x = Math.floor(X(time[i]));
    if (x !== col) { flush(); col = x; mn = mx = gyroDps[i]; } else { mn = Math.min(mn, gyroDps[i]); mx = Math.max(mx, gyroDps[i]); }
  }
  flush(); ctx.stroke();
  ctx.fillStyle = css('--fg'); ctx.font = '12px system-ui';
  segments.motions.forEach((m, k) => ctx.fillText(`${k + 1}`, X((time[m.first] + time[m.last]) / 2) - 3, pad.t + 12));
  ctx.fillStyle = css('--muted');
  ctx.fillText(`${fmt(hi, 0)}`, 4, pad.t + 10); ctx.fillText('0', 4, c.height - pad.b); ctx.fillText('|ω| °/s', 4, pad.t + 24);
  for (let k = 0; k <= 5; k++) { const t = t0 + ((t1 - t0) * k) / 5; ctx.fillText(`${fmt(t - t0, 0)} s`, X(t) - (k === 5 ? 30 : 0), c.height - 6); }
  void isStatic;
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
      ? { kind: 'calibrate', name, bytes: bytes.slice(0), columnMap }
      : { kind: 'calibrate', name, simulatedSeed });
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
  window.addEventListener('resize', () => current && drawTrace());
  matchMedia('(prefers-color-scheme: dark)').addEventListener('change', () => (current ? drawTrace() : drawEmpty()));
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

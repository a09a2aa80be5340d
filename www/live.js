// The "Live" panel: Web Serial from the board (docs/PROTOCOL.md), or a byte capture replayed at the wire's pace,
// through the wasm LiveSession; live sensor plots with stance shading, the live trajectory, and the counters.
import init, { LiveSession, stepFields } from './pkg/footpath.js';
import { storedCalibration } from './calibrate.js';
import { LiveTrace } from './trace.js';
import { stepLayout } from './protocol.js';

const $ = (id) => document.getElementById(id);
const css = (name) => getComputedStyle(document.documentElement).getPropertyValue(name).trim();
const PORT_KEY = 'footpath.serial.port';
const WINDOW_S = 10;

let session = null;
let capture = [];       // raw bytes received, for the capture download
let sensors = [];       // [t, |a|, |ω|, toe, heel]
let track = [];         // [t, x, y, z, stance]
let stepsXy = [];       // finalised steps, [x, y] in mm
let tentativeXy = null; // the step of a stance that has just ended, before the flicker hold confirms it, m
let tentativeKey = '';  // that step's values, to count each tentative step once
let tentativeShown = 0; // tentative steps shown so far
let paused = false;
let port = null;
let reader = null;
let replayTimer = null;
let drawPending = false;

function status(text, isError = false) {
  $('live-status').textContent = text;
  $('live-status').classList.toggle('error', isError);
}

async function newSession() {
  await init({ module_or_path: new URL('./pkg/footpath_bg.wasm', import.meta.url) });
  session?.free();
  session = new LiveSession(null, storedCalibration());
  capture = [];
  sensors = [];
  track = [];
  stepsXy = [];
  tentativeXy = null;
  tentativeKey = '';
  tentativeShown = 0;
  $('live-download-capture').disabled = true;
  $('live-download-recording').disabled = true;
}

// The guided calibration (§2.1): poses held still, turns between them; then the solver on these samples.
const POSES = ['flat, top up', 'upside down (turn it over about its long side)', 'on its left edge', 'on its right edge',
  'nose up (standing on its back end)', 'nose down', 'flat again, turned half a turn', 'tilted, resting on a corner',
  'upside down again, the other way round', 'on its left edge, tilted back', 'on its right edge, tilted forward',
  'tilted, resting on the opposite corner'];
// Still: over the last 0.5 s, mean |ω| under 0.2 rad/s (far above any gyro bias) and the spread of |a| under
// 0.15 m/s² (1-sigma; raw data: |a| is off g by a few percent, but steady). Moving: |ω| over 0.5 rad/s.
const STILL_RADPS = 0.2;
const STEADY_MPS2 = 0.15;
const STEADY_S = 0.5;
const MOVE_RADPS = 0.5;
const HOLD_S = 2;
let wizard = null; // { start, pose, stillSince, moved }
let onCalibrated = null;

function wizardRender() {
  const list = $('live-wizard-steps');
  list.replaceChildren(...POSES.map((p, k) => Object.assign(document.createElement('li'), {
    textContent: p, className: k < wizard.pose ? 'done' : (k === wizard.pose ? 'now' : ''),
  })));
}

function wizardTick(rows) {
  if (!wizard || wizard.solving) return;
  for (const r of rows) {
    if (wizard.start === null) wizard.start = r[0];
    const recent = wizard.recent;
    recent.push([r[0], r[1], r[2]]);
    while (recent[0][0] < r[0] - STEADY_S) recent.shift();
    let sa = 0, saa = 0, sw = 0;
    for (const [, a, w] of recent) { sa += a; saa += a * a; sw += w; }
    const n = recent.length;
    const spread = Math.sqrt(Math.max(0, saa / n - (sa / n) ** 2));
    const still = sw / n < STILL_RADPS && spread < STEADY_MPS2 && r[0] - recent[0][0] >= 0.8 * STEADY_S;
    if (r[2] > MOVE_RADPS) wizard.moved = true;
    if (!still) { wizard.stillSince = null; continue; }
    // A pose counts once the board moved since the last one (the first pose needs no move) and is still long enough.
    if (!(wizard.moved || wizard.pose === 0)) continue;
    wizard.stillSince ??= r[0];
    if (r[0] - wizard.stillSince >= HOLD_S) {
      wizard.pose += 1;
      wizard.moved = false;
      wizard.stillSince = null;
      if (wizard.pose === POSES.length) { wizardSolve(r[0]); return; }
      wizardRender();
    }
  }
  const held = wizard.stillSince === null ? 0 : Math.min(1, (rows.at(-1)?.[0] - wizard.stillSince) / HOLD_S);
  $('live-wizard-progress').value = held;
  $('live-wizard-now').textContent = wizard.pose > 0 && !wizard.moved && wizard.stillSince === null
    ? `Pose ${wizard.pose} done. Now turn the board about half a turn into pose ${wizard.pose + 1}: ${POSES[wizard.pose]}.`
    : `Pose ${wizard.pose + 1} of ${POSES.length}: ${POSES[wizard.pose]}. ${held > 0 ? 'Hold still…' : 'Put it down and let go.'}`;
}

async function wizardSolve(endS) {
  wizard.solving = true;
  $('live-wizard-now').textContent = `All ${POSES.length} poses recorded. Solving the calibration…`;
  const csv = session.recordingCsvSince(Math.max(0, wizard.start - 1));
  const ok = await onCalibrated?.(`live calibration session (${(endS - wizard.start).toFixed(0)} s)`, new TextEncoder().encode(csv));
  $('live-wizard-now').textContent = ok
    ? 'Calibrated and kept: the next walk is processed with it. The tables are in the Calibrate panel.'
    : 'The solve failed; see the Calibrate panel for why, and try again with more distinct poses.';
  document.body.dataset.wizard = ok ? 'done' : 'failed';
  wizard = null;
}

function feed(bytes) {
  capture.push(bytes.slice());
  session.feed(bytes);
  const s = session.drainSensors();
  const rows = [];
  for (let i = 0; i < s.length; i += 5) rows.push([s[i], s[i + 1], s[i + 2], s[i + 3], s[i + 4]]);
  sensors.push(...rows);
  wizardTick(rows);
  const t = session.drainTrack();
  for (let i = 0; i < t.length; i += 5) track.push([t[i], t[i + 1], t[i + 2], t[i + 3], t[i + 4]]);
  const st = session.drainSteps();
  const L = stepLayout(stepFields());
  for (let k = 0; k < st.length; k += L.stride) stepsXy.push([Math.round(st[k + L.x_m] * 1000), Math.round(st[k + L.y_m] * 1000)]);
  // A stance that has just ended gives its step at once, drawn as tentative: the detector holds the step back
  // 0.1 s in case the swing is flicker, then it drains unchanged (or the stance goes on and it is withdrawn).
  const tent = session.tentativeStep();
  tentativeXy = tent.length ? [tent[L.x_m], tent[L.y_m]] : null;
  if (tent.length && tent.join() !== tentativeKey) tentativeShown++;
  tentativeKey = tent.length ? tent.join() : '';
  const trackEl = $('live-track');
  trackEl.dataset.steps = JSON.stringify(stepsXy);
  trackEl.dataset.tentativeShown = String(tentativeShown);
  // Keep the plots' window; the recording keeps everything.
  const cut = (rows) => { const t0 = (rows.at(-1)?.[0] ?? 0) - WINDOW_S; let k = 0; while (k < rows.length && rows[k][0] < t0) k++; return k; };
  sensors.splice(0, cut(sensors));
  $('live-download-capture').disabled = false;
  $('live-download-recording').disabled = false;
  if (!drawPending) { drawPending = true; requestAnimationFrame(() => { drawPending = false; if (!paused) draw(); showStats(); }); }
}

function showStats() {
  const st = session.stats();
  const d = st.decoder;
  const rate = sensors.length > 1 ? (sensors.length - 1) / (sensors.at(-1)[0] - sensors[0][0]) : 0;
  const hello = st.hello ? `board ${st.hello.board_id}, firmware ${st.hello.firmware.join('.')}, ${st.hello.imu_rate_hz} Hz announced` : 'waiting for the board\u2019s hello';
  $('live-stats').textContent = `${hello} · ${rate.toFixed(1)} Hz measured · ${st.samples} samples (${st.duration_s.toFixed(1)} s) · ${stepsXy.length} step${stepsXy.length === 1 ? "" : "s"}${tentativeXy ? ' (+1 tentative)' : ''} · `
    + `${d.lost_imu_frames} lost frames · ${d.crc_errors} CRC errors · ${d.bad_frames} bad frames`
    + (st.tracking_error ? ` · tracking stopped: ${st.tracking_error}` : '');
}

function draw() {
  drawSensors();
  drawTrack();
}

let liveTrace = null;
/** The last WINDOW_S seconds of |a| and |ω| (uPlot), stance shaded from the tracker (which lags by its window). */
function drawSensors() {
  if (sensors.length < 2) return;
  const t1 = sensors.at(-1)[0], t0 = t1 - WINDOW_S;
  // Stance runs [start, end] in the window, walking back from the newest tracked sample.
  const runs = [];
  let end = null;
  let i = track.length - 1;
  for (; i >= 0 && track[i][0] >= t0; i--) {
    const [t, , , , stance] = track[i];
    if (stance && end === null) end = t;
    if (stance && (i === 0 || !track[i - 1][4])) { runs.push([t, end]); end = null; }
  }
  if (end !== null) runs.push([t0, end]);
  liveTrace ??= new LiveTrace($('live-sensors'));
  liveTrace.update(sensors.map((r) => r[0]), sensors.map((r) => r[1]), sensors.map((r) => r[2]), runs);
}

function drawTrack() {
  const c = $('live-track');
  const ctx = c.getContext('2d');
  ctx.fillStyle = css('--panel'); ctx.fillRect(0, 0, c.width, c.height);
  if (!track.length) return;
  let [minX, maxX, minY, maxY] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const r of track) { minX = Math.min(minX, r[1]); maxX = Math.max(maxX, r[1]); minY = Math.min(minY, r[2]); maxY = Math.max(maxY, r[2]); }
  const span = Math.max(maxX - minX, maxY - minY, 2);
  const scale = (Math.min(c.width, c.height) - 40) / span;
  const cx = (minX + maxX) / 2, cy = (minY + maxY) / 2;
  const px = (x) => c.width / 2 + (x - cx) * scale, py = (y) => c.height / 2 - (y - cy) * scale;
  ctx.strokeStyle = css('--path'); ctx.lineWidth = 2; ctx.beginPath();
  track.forEach((r, i) => (i === 0 ? ctx.moveTo(px(r[1]), py(r[2])) : ctx.lineTo(px(r[1]), py(r[2]))));
  ctx.stroke();
  // Steps: dots.
  ctx.fillStyle = css('--path');
  for (const [x, y] of stepsXy) { ctx.beginPath(); ctx.arc(px(x / 1000), py(y / 1000), 3, 0, 2 * Math.PI); ctx.fill(); }
  ctx.fillStyle = css('--start'); ctx.beginPath(); ctx.arc(px(track[0][1]), py(track[0][2]), 6, 0, 2 * Math.PI); ctx.fill();
  const last = track.at(-1);
  ctx.fillStyle = css('--end'); ctx.beginPath(); ctx.arc(px(last[1]), py(last[2]), 6, 0, 2 * Math.PI); ctx.fill();
  // The tentative step (its stance has just ended, so it lies at the path's end): a ring around it.
  if (tentativeXy) {
    ctx.strokeStyle = css('--path'); ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(px(tentativeXy[0]), py(tentativeXy[1]), 10, 0, 2 * Math.PI); ctx.stroke();
  }
  ctx.fillStyle = css('--muted'); ctx.font = '12px system-ui';
  ctx.fillText(`${span.toFixed(1)} m across`, 8, c.height - 8);
}

async function readLoop() {
  let open = true;
  while (open && port?.readable) {
    reader = port.readable.getReader();
    try {
      for (;;) {
        const { value, done } = await reader.read();
        if (done) { open = false; break; }
        if (value?.length) feed(value);
      }
    } catch (e) {
      // A framing or overrun error from the port: keep going with a fresh reader. (An unplug ends the loop:
      // the port has no readable any more.)
      if (port) status(`Serial read error (${e.message}); continuing.`, true);
    } finally {
      reader.releaseLock();
      reader = null;
    }
  }
}

async function openPort(p, fresh = true) {
  const baud = Number($('live-baud').value);
  // A large buffer: Chromium's default of 255 bytes drops data at 250,000 baud.
  await p.open({ baudRate: baud, bufferSize: 1 << 16 });
  port = p;
  const info = p.getInfo?.() ?? {};
  try { localStorage.setItem(PORT_KEY, JSON.stringify(info)); } catch { /* storage off: no reconnect memory */ }
  if (fresh || !session) await newSession();
  status(`${fresh ? 'Connected' : 'Reconnected'} at ${baud} baud${info.usbVendorId ? ` (USB ${info.usbVendorId.toString(16)}:${info.usbProductId.toString(16)})` : ''}. The board resets on open; its first bytes are skipped until a frame starts.`);
  $('live-connect').textContent = 'Disconnect';
  readLoop();
}

async function disconnect() {
  const p = port;
  port = null;
  try { await reader?.cancel(); } catch { /* already closed */ }
  try { await p?.close(); } catch { /* unplugged */ }
  $('live-connect').textContent = 'Connect…';
}

function rememberedInfo() {
  try { return JSON.parse(localStorage.getItem(PORT_KEY) ?? 'null'); } catch { return null; }
}

function sameDevice(p, info) {
  const i = p.getInfo?.() ?? {};
  return info && i.usbVendorId === info.usbVendorId && i.usbProductId === info.usbProductId;
}

function replay(bytes) {
  clearInterval(replayTimer);
  // The wire's pace (250,000 baud is 25,000 bytes a second, sent every 40 ms) times the chosen speed.
  const per = 1000 * Number($('live-replay-speed').value);
  let at = 0;
  replayTimer = setInterval(() => {
    if (paused) return;
    feed(bytes.subarray(at, at + per));
    at += per;
    if (at >= bytes.length) {
      clearInterval(replayTimer);
      replayTimer = null;
      status(`Replayed ${bytes.length} bytes.`);
      document.body.dataset.live = 'replayed';
    }
  }, 40);
}

/** Wire the panel; `download(name, data, type)` saves a file; `calibrate(name, bytes)` solves and keeps a
 * calibration from a session recording and resolves to whether it worked. */
export function initLive(download, calibrate) {
  onCalibrated = calibrate;
  $('live-wizard-start').addEventListener('click', () => {
    wizard = { start: null, pose: 0, stillSince: null, moved: false, solving: false, recent: [] };
    $('live-wizard').hidden = false;
    wizardRender();
    $('live-wizard-now').textContent = `Pose 1 of ${POSES.length}: ${POSES[0]}. Put it down and let go.`;
    document.body.dataset.wizard = 'running';
  });
  $('live-wizard-cancel').addEventListener('click', () => { wizard = null; $('live-wizard').hidden = true; delete document.body.dataset.wizard; });
  const serial = 'serial' in navigator ? navigator.serial : null;
  if (!serial) {
    $('live-connect').disabled = true;
    status('This browser has no Web Serial (Chrome and Edge on a desktop have it; Firefox and Safari do not, nor does a frame without permission). You can still open files and replay a capture.');
  } else {
    status('Connect the board, or replay a capture.');
    serial.getPorts().then((ports) => {
      const info = rememberedInfo();
      const known = ports.find((p) => sameDevice(p, info));
      if (known) status('A board used before is allowed: press Connect to reconnect, or replay a capture.');
    });
    // Unplugged and plugged back: reopen the same device (matched by its USB ids).
    serial.addEventListener('connect', async (e) => {
      if (!port && sameDevice(e.target, rememberedInfo())) {
        // Same session: the recording and the path go on.
        try { await openPort(e.target, false); } catch (err) { status(`Could not reopen the board: ${err.message}`, true); }
      }
    });
    serial.addEventListener('disconnect', (e) => {
      if (port && e.target === port) { port = null; $('live-connect').textContent = 'Connect…'; status('The board was unplugged; plug it back in and it reconnects.', true); }
    });
  }
  $('live-connect').addEventListener('click', async () => {
    if (port) { await disconnect(); status('Disconnected.'); return; }
    try {
      const info = rememberedInfo();
      const ports = await serial.getPorts();
      const p = ports.find((q) => sameDevice(q, info)) ?? await serial.requestPort();
      await openPort(p);
    } catch (e) {
      status(e.name === 'NotFoundError' ? 'No port chosen.' : `Could not connect: ${e.message}`, e.name !== 'NotFoundError');
    }
  });
  $('live-replay').addEventListener('change', async (e) => {
    const file = e.target.files?.[0];
    if (!file) return;
    e.target.value = '';
    try {
      await newSession();
    } catch (err) {
      status(`Could not start a live session: ${err.message}`, true);
      return;
    }
    status(`Replaying ${file.name} as if it were live…`);
    replay(new Uint8Array(await file.arrayBuffer()));
  });
  $('live-pause').addEventListener('click', () => {
    paused = !paused;
    $('live-pause').textContent = paused ? 'Resume' : 'Pause';
    $('live-pause').setAttribute('aria-pressed', String(paused));
    if (!paused && session) draw();
  });
  $('live-download-capture').addEventListener('click', () => download('footpath-capture.bin', new Blob(capture), 'application/octet-stream'));
  $('live-download-recording').addEventListener('click', () => session && download('footpath-live.csv', session.recordingCsv()));
}

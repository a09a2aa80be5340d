// The "Simulate a walk" panel: runs a scene in the worker and draws truth, estimate and the per-step errors.
import { scrubber, fillDefinitions, particleStepText, drawCloud } from './ui.js';
import { ask } from './protocol.js';

const $ = (id) => document.getElementById(id);
const css = (name) => getComputedStyle(document.documentElement).getPropertyValue(name).trim();
const fmt = (v, d = 2) => (Number.isFinite(v) ? v.toFixed(d) : '–');
let current = null;

function niceStep(span, parts = 6) {
  const raw = span / parts;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * p).find((v) => v >= raw) ?? raw;
}

function drawMap() {
  const c = $('sim-map');
  const ctx = c.getContext('2d');
  const { truth, estimate, walls, landmarks, report } = current;
  const xs = [], ys = [];
  for (let i = 0; i < walls.length; i += 2) { xs.push(walls[i]); ys.push(walls[i + 1]); }
  for (const a of [truth, estimate, current.iupEstimate ?? []]) for (let i = 0; i < a.length; i += 3 * 20) { xs.push(a[i]); ys.push(a[i + 1]); }
  const [minX, maxX, minY, maxY] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const pad = 30;
  // Height follows the plan's aspect, so a long corridor does not leave the canvas half empty.
  const aspect = (maxY - minY) / Math.max(maxX - minX, 1e-3);
  c.height = Math.round(Math.min(640, Math.max(260, (c.width - 2 * pad) * aspect + 2 * pad)));
  const scale = Math.min((c.width - 2 * pad) / Math.max(maxX - minX, 1e-3), (c.height - 2 * pad) / Math.max(maxY - minY, 1e-3));
  const cx = (minX + maxX) / 2, cy = (minY + maxY) / 2;
  const px = (x) => c.width / 2 + (x - cx) * scale, py = (y) => c.height / 2 - (y - cy) * scale;
  ctx.fillStyle = css('--panel'); ctx.fillRect(0, 0, c.width, c.height);
  const g = niceStep(Math.max(maxX - minX, maxY - minY));
  ctx.strokeStyle = css('--grid'); ctx.lineWidth = 1; ctx.beginPath();
  for (let x = Math.floor((cx - c.width / 2 / scale) / g) * g; px(x) < c.width; x += g) { ctx.moveTo(px(x), 0); ctx.lineTo(px(x), c.height); }
  for (let y = Math.floor((cy - c.height / 2 / scale) / g) * g; py(y) > 0; y += g) { ctx.moveTo(0, py(y)); ctx.lineTo(c.width, py(y)); }
  ctx.stroke();
  ctx.strokeStyle = css('--fg'); ctx.lineWidth = 3; ctx.lineCap = 'round'; ctx.beginPath();
  for (let i = 0; i < walls.length; i += 4) { ctx.moveTo(px(walls[i]), py(walls[i + 1])); ctx.lineTo(px(walls[i + 2]), py(walls[i + 3])); }
  ctx.stroke();
  const path = (a, colour, width, dash) => {
    ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.setLineDash(dash); ctx.beginPath();
    for (let i = 0; i < a.length; i += 3) { if (i === 0) ctx.moveTo(px(a[i]), py(a[i + 1])); else ctx.lineTo(px(a[i]), py(a[i + 1])); }
    ctx.stroke(); ctx.setLineDash([]);
  };
  path(truth, css('--muted'), 2, [6, 4]);
  path(estimate, css('--path'), 2, []);
  ctx.fillStyle = css('--path');
  for (const p of report.estimate_xy) { ctx.beginPath(); ctx.arc(px(p[0]), py(p[1]), 3, 0, 2 * Math.PI); ctx.fill(); }
  const { usReport, usEstimate, iupReport, iupEstimate, particles, particleCounts } = current;
  if (iupReport && $('sim-show-iup').checked) {
    // The cloud after the scrubber's step (0 = the start), then the IUP path up to that step.
    const k = Number($('sim-step').value);
    ctx.fillStyle = css('--particle');
    drawCloud(ctx, particles, particleCounts, k, (x, y) => [px(x), py(y)]);
    path(iupEstimate, css('--iup'), 2, []);
    ctx.fillStyle = css('--iup');
    for (const p of iupReport.estimate_xy) { ctx.beginPath(); ctx.arc(px(p[0]), py(p[1]), 3, 0, 2 * Math.PI); ctx.fill(); }
    const e = k > 0 ? current.iupSteps[k - 1].position_m : iupReport.estimate_xy[0];
    ctx.strokeStyle = css('--iup'); ctx.lineWidth = 2.5;
    ctx.beginPath(); ctx.arc(px(e[0]), py(e[1]), 8, 0, 2 * Math.PI); ctx.stroke();
  }
  if (usReport && $('sim-show-us').checked) {
    path(usEstimate, css('--us'), 2, []);
    // Matched steps in time order; the first is the start. Filled: the step used ultrasound.
    const used = usReport.us_used_per_match ?? [];
    ctx.strokeStyle = css('--us'); ctx.fillStyle = css('--us'); ctx.lineWidth = 1.5;
    usReport.estimate_xy.forEach((p, k) => {
      ctx.beginPath(); ctx.arc(px(p[0]), py(p[1]), 3.5, 0, 2 * Math.PI);
      if (used[k]) ctx.fill(); else ctx.stroke();
    });
  }
  ctx.font = '12px system-ui'; ctx.fillStyle = css('--muted');
  for (const l of landmarks) {
    const X = px(l.x_m), Y = py(l.y_m);
    ctx.beginPath(); ctx.moveTo(X, Y - 6); ctx.lineTo(X + 6, Y); ctx.lineTo(X, Y + 6); ctx.lineTo(X - 6, Y); ctx.closePath(); ctx.fill();
    // Labels near the left edge go below their mark, clear of the paths starting there.
    const left = l.x_m < minX + 0.15 * (maxX - minX);
    ctx.fillText(l.name, X + 8, left ? Y + 16 : Y - 6);
  }
  ctx.fillStyle = css('--start'); ctx.beginPath(); ctx.arc(px(truth[0]), py(truth[1]), 7, 0, 2 * Math.PI); ctx.fill();
  ctx.strokeStyle = css('--fg'); ctx.fillStyle = css('--fg'); ctx.lineWidth = 2; ctx.beginPath();
  ctx.moveTo(16, c.height - 14); ctx.lineTo(16 + g * scale, c.height - 14); ctx.stroke();
  ctx.font = '13px system-ui'; ctx.fillText(`${g} m`, 16, c.height - 20);
}

function drawSeries(canvas, values, unit, digits, second, third) {
  const ctx = canvas.getContext('2d');
  const pad = { l: 46, r: 10, t: 18, b: 30 };
  const n = Math.max(values.length, second?.length ?? 0, third?.length ?? 0);
  const hi = Math.max(...values, ...(second ?? []), ...(third ?? []), 1e-6);
  const yStep = niceStep(hi, 4);
  const top = Math.ceil(hi / yStep) * yStep;
  const X = (k) => pad.l + (k / Math.max(n - 1, 1)) * (canvas.width - pad.l - pad.r);
  const Y = (v) => canvas.height - pad.b - (v / top) * (canvas.height - pad.t - pad.b);
  ctx.fillStyle = css('--panel'); ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.font = '12px system-ui'; ctx.fillStyle = css('--muted'); ctx.strokeStyle = css('--grid'); ctx.lineWidth = 1;
  ctx.beginPath();
  for (let v = 0; v <= top + 1e-12; v += yStep) {
    ctx.moveTo(pad.l, Y(v)); ctx.lineTo(canvas.width - pad.r, Y(v));
    ctx.fillText(v.toFixed(digits), 4, Y(v) + 4);
  }
  ctx.stroke();
  const xStep = niceStep(Math.max(n - 1, 1), 6);
  for (let k = 0; k < n; k += Math.max(1, Math.round(xStep))) ctx.fillText(`${k}`, X(k) - 4, canvas.height - pad.b + 14);
  ctx.fillText('step number', canvas.width / 2 - 30, canvas.height - 2);
  ctx.fillText(unit, 4, 11);
  const line = (vals, colour) => {
    ctx.strokeStyle = colour; ctx.lineWidth = 2; ctx.beginPath();
    vals.forEach((v, k) => (k === 0 ? ctx.moveTo(X(k), Y(v)) : ctx.lineTo(X(k), Y(v))));
    ctx.stroke();
    ctx.fillStyle = colour;
    vals.forEach((v, k) => { ctx.beginPath(); ctx.arc(X(k), Y(v), 2.5, 0, 2 * Math.PI); ctx.fill(); });
  };
  line(values, css('--path'));
  if (second) line(second, css('--us'));
  if (third) line(third, css('--iup'));
}

function showSimulation(r) {
  current = r;
  const rep = r.report, e = rep.errors;
  $('sim-status').textContent = `${rep.scene}, seed ${r.seed}: ${rep.matched_steps} of ${rep.true_steps} true steps found and compared.`;
  $('sim-status').classList.remove('error');
  const rows = [
    ['Walked (truth)', `${fmt(rep.path_length_m, 1)} m`],
    ['Mean error', `${fmt(e.mean_m, 3)} m`],
    ['Largest error', `${fmt(e.max_m, 3)} m`],
    ['Final error', `${fmt(e.final_m, 3)} m (${fmt(e.final_percent)} %)`],
    ['Cumulative error (Table 1)', `${fmt(e.cumulative_m)} m, ${fmt(e.cumulative_percent, 1)} %`],
    ['Loop misclosure (Table 2)', `${fmt(rep.misclosure.horizontal_m, 3)} m (${fmt(rep.misclosure.horizontal_percent)} %)`],
    ['Largest landmark error (Table 3)', rep.max_landmark_error_m == null ? '–' : `${fmt(rep.max_landmark_error_m, 3)} m`],
  ];
  const iup = r.iupReport;
  if (iup) {
    const [through, outside] = iup.map_violations ?? [0, 0];
    rows.push(
      ['IUP cumulative error', `${fmt(iup.errors.cumulative_m)} m, ${fmt(iup.errors.cumulative_percent, 1)} %`],
      ['IUP loop misclosure', `${fmt(iup.misclosure.horizontal_m, 3)} m (${fmt(iup.misclosure.horizontal_percent)} %)`],
      ['IUP estimates through a wall', `${through} (outside the plan: ${outside})`],
    );
    const slider = $('sim-step');
    slider.max = String(r.particleCounts.length - 1);
    slider.value = slider.max;
    $('sim-scrubber').hidden = false;
  } else {
    $('sim-scrubber').hidden = true;
  }
  const us = r.usReport;
  if (us) {
    rows.push(
      ['IMU/US cumulative error', `${fmt(us.errors.cumulative_m)} m, ${fmt(us.errors.cumulative_percent, 1)} %`],
      ['IMU/US loop misclosure', `${fmt(us.misclosure.horizontal_m, 3)} m (${fmt(us.misclosure.horizontal_percent)} %)`],
      ['Steps with ultrasound', us.ultrasound_steps ? `${us.ultrasound_steps[0]} of ${us.ultrasound_steps[1]}` : '–'],
    );
  }
  fillDefinitions($('sim-summary'), rows);
  $('sim-download-recording').disabled = false;
  $('sim-download-truth').disabled = false;
  redraw();
  document.body.dataset.sim = 'done';
}

function stepInfo() {
  const k = Number($('sim-step').value);
  if (!current?.iupSteps) return;
  $('sim-step-info').textContent = particleStepText(k, current.iupSteps, current.particleCounts);
}

function redraw() {
  if (!current) return;
  drawMap();
  stepInfo();
  const us = $('sim-show-us').checked ? current.usReport?.errors : null;
  const iup = $('sim-show-iup').checked ? current.iupReport?.errors : null;
  drawSeries($('sim-abs'), current.report.errors.absolute_m, 'm', 2, us?.absolute_m, iup?.absolute_m);
  drawSeries($('sim-pct'), current.report.errors.percent, '%', 1, us?.percent, iup?.percent);
}

/** The walk on show: `{ scene, seed, imu }`, or null before the first run (for "Share this view"). */
let lastRun = null;
export const lastSimulated = () => lastRun;

/** Wire the panel to `request(message) -> Promise<reply>` (the worker) and `download(name, text)`. */
export function initSimulate(request, download) {
  const run = async () => {
    const scene = $('sim-scene').value;
    const seed = Number($('sim-seed').value);
    if (!Number.isInteger(seed) || seed < 0 || seed > 4294967295) {
      $('sim-status').textContent = 'The seed must be a whole number from 0 to 4294967295.';
      $('sim-status').classList.add('error');
      return;
    }
    $('sim-status').textContent = `Simulating ${scene}…`;
    $('sim-run').disabled = true;
    try {
      const res = await fetch(`scenes/${scene}.json`);
      if (!res.ok) throw new Error(`scenes/${scene}.json: HTTP ${res.status}`);
      const sceneJson = await res.json();
      sceneJson.sensors = { ...sceneJson.sensors, imu: { ...sceneJson.sensors?.imu, model: $('sim-imu').value } };
      const reply = await request(ask.simulate(`${scene}.json`, JSON.stringify(sceneJson), seed));
      if (reply.type === 'sim-result') { showSimulation(reply); lastRun = { scene, seed, imu: $('sim-imu').value }; }
      else throw new Error(reply.message);
    } catch (err) {
      $('sim-status').textContent = `Could not simulate: ${err.message}`;
      $('sim-status').classList.add('error');
    } finally {
      $('sim-run').disabled = false;
    }
  };
  $('sim-run').addEventListener('click', run);
  $('sim-download-recording').addEventListener('click', () => current && download(`${current.report.scene}-seed${current.seed}.csv`, current.recordingCsv));
  $('sim-download-truth').addEventListener('click', () => current && download(`${current.report.scene}-seed${current.seed}.truth.csv`, current.truthCsv));
  $('sim-show-us').addEventListener('change', redraw);
  $('sim-show-iup').addEventListener('change', redraw);
  scrubber($('sim-step'), $('sim-play'), redraw);
  window.addEventListener('resize', redraw);
  matchMedia('(prefers-color-scheme: dark)').addEventListener('change', redraw);
  return run;
}

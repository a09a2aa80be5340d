// The floor-plan editor: draw, move and delete walls with the mouse, set the start pose, load JSON or SVG (with
// its scale) and save the plan as JSON (docs/MAPS.md). Coordinates are metres, snapped to 5 cm.
import init, { parseFloorPlan } from './pkg/footpath.js';
import { scrubber, particleStepText, drawCloud } from './ui.js';
import { ask } from './protocol.js';

const $ = (id) => document.getElementById(id);
const css = (name) => getComputedStyle(document.documentElement).getPropertyValue(name).trim();
const SNAP_M = 0.05;
const PICK_PX = 8;

let plan = { walls: [], landmarks: [], start: null };
let view = { cx: 8, cy: 4, scale: 40 }; // metres at the centre, pixels per metre
let drag = null;     // what the mouse is doing
let selected = null; // index of the selected wall
// The recording on show, put on the plan by the IUP run: { name, imu, us, iup, steps, summary, particles,
// particleCounts } (paths as flat [x, y, z, ...] in the plan's frame), or null.
let walk = null;
let walkSource = () => null; // the app's recording on show: { name, positions, usPositions } or null

const snap = (v) => Math.round(v / SNAP_M) * SNAP_M;
const round = (v) => Math.round(v * 1000) / 1000;

function toWorld(c, e) {
  const r = c.getBoundingClientRect();
  const px = ((e.clientX - r.left) / r.width) * c.width, py = ((e.clientY - r.top) / r.height) * c.height;
  return [view.cx + (px - c.width / 2) / view.scale, view.cy - (py - c.height / 2) / view.scale];
}
const toPx = (c, x, y) => [c.width / 2 + (x - view.cx) * view.scale, c.height / 2 - (y - view.cy) * view.scale];

function distToSegment(p, w) {
  const [x1, y1, x2, y2] = w;
  const dx = x2 - x1, dy = y2 - y1, l2 = dx * dx + dy * dy;
  const t = l2 > 0 ? Math.max(0, Math.min(1, ((p[0] - x1) * dx + (p[1] - y1) * dy) / l2)) : 0;
  return Math.hypot(p[0] - x1 - t * dx, p[1] - y1 - t * dy);
}

function pick(p) {
  const tol = PICK_PX / view.scale;
  for (let i = plan.walls.length - 1; i >= 0; i--) {
    const w = plan.walls[i];
    if (Math.hypot(p[0] - w[0], p[1] - w[1]) < tol) return { wall: i, end: 0 };
    if (Math.hypot(p[0] - w[2], p[1] - w[3]) < tol) return { wall: i, end: 1 };
  }
  for (let i = plan.walls.length - 1; i >= 0; i--) if (distToSegment(p, plan.walls[i]) < tol) return { wall: i, end: null };
  return null;
}

function fit() {
  const xs = [], ys = [];
  for (const w of plan.walls) { xs.push(w[0], w[2]); ys.push(w[1], w[3]); }
  if (plan.start) { xs.push(plan.start.x_m); ys.push(plan.start.y_m); }
  for (const p of walk ? [walk.imu, walk.iup] : []) for (let i = 0; i < p.length; i += 30) { xs.push(p[i]); ys.push(p[i + 1]); }
  if (!xs.length) return;
  const c = $('map-canvas');
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  view = { cx: (x0 + x1) / 2, cy: (y0 + y1) / 2, scale: Math.min((c.width - 60) / Math.max(x1 - x0, 1), (c.height - 60) / Math.max(y1 - y0, 1)) };
}

function draw() {
  const c = $('map-canvas');
  const ctx = c.getContext('2d');
  ctx.fillStyle = css('--panel'); ctx.fillRect(0, 0, c.width, c.height);
  // 1 m grid.
  ctx.strokeStyle = css('--grid'); ctx.lineWidth = 1; ctx.beginPath();
  const [wx0, wy1] = [view.cx - c.width / 2 / view.scale, view.cy + c.height / 2 / view.scale];
  for (let x = Math.floor(wx0); x < wx0 + c.width / view.scale; x++) { const [px] = toPx(c, x, 0); ctx.moveTo(px, 0); ctx.lineTo(px, c.height); }
  for (let y = Math.floor(wy1); y > wy1 - c.height / view.scale; y--) { const [, py] = toPx(c, 0, y); ctx.moveTo(0, py); ctx.lineTo(c.width, py); }
  ctx.stroke();
  plan.walls.forEach((w, i) => {
    ctx.strokeStyle = i === selected ? css('--accent') : css('--fg');
    ctx.lineWidth = i === selected ? 5 : 3; ctx.lineCap = 'round';
    const [a, b] = [toPx(c, w[0], w[1]), toPx(c, w[2], w[3])];
    ctx.beginPath(); ctx.moveTo(...a); ctx.lineTo(...b); ctx.stroke();
  });
  if (walk && walk.planKey !== planKey()) dropWalk('The plan changed: press "Constrain the walk" to run the filter again.');
  if (walk) drawWalk(c, ctx);
  if (drag?.kind === 'draw') {
    ctx.strokeStyle = css('--accent'); ctx.setLineDash([6, 4]); ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(...toPx(c, drag.from[0], drag.from[1])); ctx.lineTo(...toPx(c, drag.to[0], drag.to[1])); ctx.stroke();
    ctx.setLineDash([]);
  }
  for (const l of plan.landmarks ?? []) {
    const [X, Y] = toPx(c, l.x_m, l.y_m);
    ctx.fillStyle = css('--muted'); ctx.beginPath(); ctx.moveTo(X, Y - 6); ctx.lineTo(X + 6, Y); ctx.lineTo(X, Y + 6); ctx.lineTo(X - 6, Y); ctx.fill();
  }
  if (plan.start) {
    const s = plan.start, [X, Y] = toPx(c, s.x_m, s.y_m), h = (s.heading_deg * Math.PI) / 180;
    ctx.fillStyle = css('--start'); ctx.strokeStyle = css('--start'); ctx.lineWidth = 3;
    ctx.beginPath(); ctx.arc(X, Y, 7, 0, 2 * Math.PI); ctx.fill();
    ctx.beginPath(); ctx.moveTo(X, Y); ctx.lineTo(X + 24 * Math.cos(h), Y - 24 * Math.sin(h)); ctx.stroke();
  }
  // Scale bar: 1 m.
  ctx.strokeStyle = css('--fg'); ctx.fillStyle = css('--fg'); ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(14, c.height - 12); ctx.lineTo(14 + view.scale, c.height - 12); ctx.stroke();
  ctx.font = '12px system-ui'; ctx.fillText('1 m', 14, c.height - 18);
  const s = plan.start;
  $('map-info').textContent = `${plan.walls.length} wall${plan.walls.length === 1 ? '' : 's'}`
    + (s ? `; start at (${s.x_m.toFixed(2)}, ${s.y_m.toFixed(2)}) m heading ${s.heading_deg.toFixed(0)}°` : '; no start set')
    + (selected !== null ? `; selected wall ${selected + 1}: (${plan.walls[selected].map((v) => v.toFixed(2)).join(', ')})` : '');
  $('map-canvas').dataset.walls = String(plan.walls.length);
  syncIupButton();
}

/** The walk on the plan: IMU, IMU/US (dashed), the particle cloud after the scrubber's step, and IUP. */
function drawWalk(c, ctx) {
  const path = (p, colour, dash) => {
    ctx.strokeStyle = colour; ctx.lineWidth = 2; ctx.setLineDash(dash); ctx.beginPath();
    const n = p.length / 3, stride = Math.max(1, Math.floor(n / 20000));
    for (let i = 0; i < n; i += stride) { const [X, Y] = toPx(c, p[3 * i], p[3 * i + 1]); if (i === 0) ctx.moveTo(X, Y); else ctx.lineTo(X, Y); }
    ctx.stroke(); ctx.setLineDash([]);
  };
  if ($('map-show-imu').checked) path(walk.imu, css('--path'), []);
  if (walk.us && $('map-show-us').checked) path(walk.us, css('--us'), [6, 4]);
  if (!$('map-show-iup').checked) return;
  const k = Number($('map-step').value);
  ctx.fillStyle = css('--particle');
  drawCloud(ctx, walk.particles, walk.particleCounts, k, (x, y) => toPx(c, x, y));
  path(walk.iup, css('--iup'), []);
  if ($('map-show-filter').checked) {
    // The filter's estimate at each step, as it stood then (the path above is smoothed), from the start.
    ctx.strokeStyle = css('--iup'); ctx.lineWidth = 1.5; ctx.setLineDash([2, 3]); ctx.beginPath();
    [[walk.iup[0], walk.iup[1]], ...walk.steps.map((st) => st.outcome.estimate_m)].forEach(([x, y], i) => {
      const [X, Y] = toPx(c, x, y);
      if (i === 0) ctx.moveTo(X, Y); else ctx.lineTo(X, Y);
    });
    ctx.stroke(); ctx.setLineDash([]);
  }
  ctx.fillStyle = css('--iup');
  for (const st of walk.steps) { const [X, Y] = toPx(c, st.position_m[0], st.position_m[1]); ctx.beginPath(); ctx.arc(X, Y, 3, 0, 2 * Math.PI); ctx.fill(); }
  const e = k > 0 ? walk.steps[k - 1].position_m : [walk.iup[0], walk.iup[1]];
  const [X, Y] = toPx(c, e[0], e[1]);
  ctx.strokeStyle = css('--iup'); ctx.lineWidth = 2.5; ctx.beginPath(); ctx.arc(X, Y, 8, 0, 2 * Math.PI); ctx.stroke();
}

function stepInfo() {
  if (!walk) return;
  $('map-step-info').textContent = particleStepText(Number($('map-step').value), walk.steps, walk.particleCounts);
}

const planKey = () => JSON.stringify([plan.walls, plan.start]);

/** Put a path in the input's frame onto the plan: p_map = R(yaw) (p − pivot) + to. */
function onPlan(p, m) {
  if (!p) return null;
  const out = new Float64Array(p.length), c = Math.cos(m.yaw_rad), s = Math.sin(m.yaw_rad);
  for (let i = 0; i < p.length; i += 3) {
    const x = p[i] - m.pivot_m[0], y = p[i + 1] - m.pivot_m[1];
    out[i] = c * x - s * y + m.to_m[0]; out[i + 1] = s * x + c * y + m.to_m[1]; out[i + 2] = p[i + 2];
  }
  return out;
}

function showWalk(r, source) {
  walk = {
    name: source.name, imu: onPlan(source.positions, r.mapFromInput), us: onPlan(source.usPositions, r.mapFromInput),
    planKey: planKey(), iup: r.positions, steps: r.steps, summary: r.summary, particles: r.particles, particleCounts: r.particleCounts,
  };
  const u = r.summary, [through, outside] = u.map_violations;
  $('map-walk').hidden = false;
  $('map-show-us-label').hidden = !walk.us;
  const slider = $('map-step');
  slider.max = String(Math.max(0, r.particleCounts.length - 1));
  slider.value = slider.max;
  $('map-scrubber').hidden = r.particleCounts.length === 0;
  $('map-iup-summary').textContent = `IUP on ${source.name}: ${u.steps} steps, ${u.distance_m.toFixed(2)} m; `
    + `particles stopped by a wall in ${u.steps_with_blocked_particles} of them, ${u.all_blocked_steps} held back; `
    + `estimates through a wall: ${through}, outside the plan: ${outside}; cloud spread ${u.final_spread_m.toFixed(2)} m at the end (at most ${u.max_spread_m.toFixed(2)} m).`
    + (r.particleCounts.length ? '' : ' The walk is too long to keep every particle cloud, so there is no scrubber.');
  fit();
  draw();
  stepInfo();
  $('map-canvas').dataset.iup = String(u.steps);
}

/** The plan changed, or another recording is on show: the walk drawn no longer matches. */
function dropWalk(note) {
  if (!walk) return;
  walk = null;
  $('map-walk').hidden = true;
  delete $('map-canvas').dataset.iup;
  if (note) status(note);
}

function syncIupButton() {
  const r = walkSource();
  const b = $('map-iup');
  b.disabled = !(r && plan.start && plan.walls.length);
  b.title = !r ? 'Open a recording first' : !plan.start ? 'Set the start first (Start tool)' : !plan.walls.length ? 'Draw or open a plan first' : `Run ${r.name} through the particle filter on this plan`;
}

/** The app's recording on show changed (a new one, or processed again). */
export function walkChanged() {
  if (walk && walk.name !== walkSource()?.name) dropWalk();
  else if (walk) dropWalk(`The recording was processed again: press "Constrain the walk" to run the filter on it.`);
  syncIupButton();
}

let requestWorker = null;

/** Run the recording on show through the particle filter on the plan; resolves to the run's summary, or null. */
export async function constrainWalk() {
  const r = walkSource();
  if (!r || !plan.start) return null;
  status(`Running ${r.name} through the particle filter…`);
  $('map-iup').disabled = true;
  const reply = await requestWorker(ask.iup(plan, null, 1));
  syncIupButton();
  if (reply.type !== 'iup-result') { status(`Could not run the particle filter: ${reply.message}`, true); return null; }
  showWalk(reply, r);
  status(`${r.name} on the plan: blue IMU, purple IUP, with the particle cloud after the step the slider shows.`);
  return reply.summary;
}

/** The plan being edited (null when it has no walls), and the IUP run's summary on it (null when none). */
export function currentPlan() { return plan.walls.length ? structuredClone(plan) : null; }
export function iupSummary() { return walk?.summary ?? null; }
/** Show `p` (a floor plan object), as opening a file does. */
export function loadPlan(p, note) { setPlan(p, note); }

function status(text, isError = false) {
  $('map-status').textContent = text;
  $('map-status').classList.toggle('error', isError);
}

function mode() { return document.querySelector('input[name="map-mode"]:checked').value; }

function setPlan(p, note) {
  plan = { walls: p.walls ?? [], landmarks: p.landmarks ?? [], start: p.start ?? null };
  selected = null;
  dropWalk();
  fit();
  draw();
  status(note);
}

/** Wire the editor; `download(name, text, type)` saves a file, `request(message)` asks the worker, and
 * `source()` gives the recording on show. */
export function initMapEditor(download, request, source) {
  walkSource = source;
  requestWorker = request;
  const c = $('map-canvas');
  c.addEventListener('pointerdown', (e) => {
    const p = toWorld(c, e);
    c.setPointerCapture(e.pointerId);
    const m = mode();
    if (m === 'draw') drag = { kind: 'draw', from: [snap(p[0]), snap(p[1])], to: [snap(p[0]), snap(p[1])] };
    else if (m === 'start') {
      plan.start = { ...(plan.start ?? { position_std_m: 0.05, heading_std_deg: 2 }), x_m: round(snap(p[0])), y_m: round(snap(p[1])), heading_deg: plan.start?.heading_deg ?? 0 };
      drag = { kind: 'heading' };
    } else {
      const hit = pick(p);
      selected = hit?.wall ?? null;
      if (hit && m === 'delete') { plan.walls.splice(hit.wall, 1); selected = null; }
      else if (hit) drag = { kind: 'move', hit, last: p };
    }
    draw();
  });
  c.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const p = toWorld(c, e);
    if (drag.kind === 'draw') drag.to = [snap(p[0]), snap(p[1])];
    else if (drag.kind === 'heading') {
      const s = plan.start, dx = p[0] - s.x_m, dy = p[1] - s.y_m;
      if (Math.hypot(dx, dy) > 0.2) s.heading_deg = Math.round((Math.atan2(dy, dx) * 180) / Math.PI);
    } else if (drag.kind === 'move') {
      const w = plan.walls[drag.hit.wall];
      if (drag.hit.end === 0) { w[0] = round(snap(p[0])); w[1] = round(snap(p[1])); }
      else if (drag.hit.end === 1) { w[2] = round(snap(p[0])); w[3] = round(snap(p[1])); }
      else {
        const dx = snap(p[0] - drag.last[0]), dy = snap(p[1] - drag.last[1]);
        if (dx || dy) { w[0] = round(w[0] + dx); w[2] = round(w[2] + dx); w[1] = round(w[1] + dy); w[3] = round(w[3] + dy); drag.last = [drag.last[0] + dx, drag.last[1] + dy]; }
      }
    }
    draw();
  });
  c.addEventListener('pointerup', () => {
    if (drag?.kind === 'draw') {
      const [a, b] = [drag.from, drag.to];
      if (Math.hypot(b[0] - a[0], b[1] - a[1]) >= SNAP_M) { plan.walls.push([round(a[0]), round(a[1]), round(b[0]), round(b[1])]); selected = plan.walls.length - 1; }
    }
    drag = null;
    draw();
  });
  // Keyboard: Delete removes the selected wall; arrows move it by 5 cm.
  c.addEventListener('keydown', (e) => {
    if (selected === null) return;
    const w = plan.walls[selected];
    const d = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] }[e.key];
    if (e.key === 'Delete' || e.key === 'Backspace') { plan.walls.splice(selected, 1); selected = null; }
    else if (d) { w[0] = round(w[0] + d[0] * SNAP_M); w[2] = round(w[2] + d[0] * SNAP_M); w[1] = round(w[1] + d[1] * SNAP_M); w[3] = round(w[3] + d[1] * SNAP_M); }
    else return;
    e.preventDefault();
    draw();
  });
  $('map-load').addEventListener('change', async (e) => {
    const f = e.target.files?.[0];
    e.target.value = '';
    if (!f) return;
    await init({ module_or_path: new URL('./pkg/footpath_bg.wasm', import.meta.url) });
    const svg = /\.svg$/i.test(f.name);
    const scale = Number($('map-svg-scale').value);
    try {
      setPlan(parseFloorPlan(f.name, await f.text(), svg ? scale : undefined), `Loaded ${f.name}${svg ? ` at ${scale} m per SVG unit` : ''}.`);
    } catch (err) {
      status(`Could not load the plan: ${err.message}`, true);
    }
  });
  $('map-example').addEventListener('click', async () => {
    const res = await fetch('scenes/type2-rooms.json');
    const scene = await res.json();
    setPlan({ ...scene.map, start: { x_m: 1, y_m: 0.09, heading_deg: 0, position_std_m: 0.05, heading_std_deg: 2 } }, 'The Type 2 example: a corridor with three rooms.');
  });
  $('map-demo').addEventListener('click', async () => {
    const res = await fetch('demo/short_walk.plan.json');
    setPlan(await res.json(), 'A plan drawn around the demo walk (illustrative: the dataset has no floor plan). Load the demo walk and press "Constrain the walk".');
  });
  $('map-iup').addEventListener('click', constrainWalk);
  for (const id of ['map-show-imu', 'map-show-us', 'map-show-iup', 'map-show-filter']) $(id).addEventListener('change', draw);
  scrubber($('map-step'), $('map-play'), () => { draw(); stepInfo(); });
  $('map-clear').addEventListener('click', () => setPlan({ walls: [], landmarks: [], start: null }, 'Cleared.'));
  $('map-save').addEventListener('click', () => {
    const out = { walls: plan.walls, landmarks: plan.landmarks };
    if (plan.start) out.start = plan.start;
    download('floor-plan.json', JSON.stringify(out, null, 1), 'application/json');
  });
  draw();
}

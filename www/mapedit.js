// The floor-plan editor: draw, move and delete walls with the mouse, set the start pose, load JSON or SVG (with
// its scale) and save the plan as JSON (docs/MAPS.md). Coordinates are metres, snapped to 5 cm.
import init, { parseFloorPlan } from './pkg/footpath.js';

const $ = (id) => document.getElementById(id);
const css = (name) => getComputedStyle(document.documentElement).getPropertyValue(name).trim();
const SNAP_M = 0.05;
const PICK_PX = 8;

let plan = { walls: [], landmarks: [], start: null };
let view = { cx: 8, cy: 4, scale: 40 }; // metres at the centre, pixels per metre
let drag = null;     // what the mouse is doing
let selected = null; // index of the selected wall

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
}

function status(text, isError = false) {
  $('map-status').textContent = text;
  $('map-status').classList.toggle('error', isError);
}

function mode() { return document.querySelector('input[name="map-mode"]:checked').value; }

function setPlan(p, note) {
  plan = { walls: p.walls ?? [], landmarks: p.landmarks ?? [], start: p.start ?? null };
  selected = null;
  fit();
  draw();
  status(note);
}

/** Wire the editor; `download(name, text, type)` saves a file. */
export function initMapEditor(download) {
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
  $('map-clear').addEventListener('click', () => setPlan({ walls: [], landmarks: [], start: null }, 'Cleared.'));
  $('map-save').addEventListener('click', () => {
    const out = { walls: plan.walls, landmarks: plan.landmarks };
    if (plan.start) out.start = plan.start;
    download('floor-plan.json', JSON.stringify(out, null, 1), 'application/json');
  });
  draw();
}

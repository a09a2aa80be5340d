// The sensor trace with uPlot (MIT, www/vendor/, copied from node_modules by scripts/build-wasm.sh): stance
// phases shaded, the detector's threshold dashed, zoom by dragging or the wheel, pan by shift + drag or the
// arrow keys, double-click or Home to see everything. The visible range is kept in data-xmin / data-xmax.
import uPlot from './vendor/uPlot.esm.js';

const css = (name) => getComputedStyle(document.documentElement).getPropertyValue(name).trim();

/** Stance runs as [start, end] times, s from `t0`, from per-sample flags. */
function stanceRuns(time, stance, t0) {
  const runs = [];
  for (let i = 0; i < stance.length;) {
    if (!stance[i]) { i++; continue; }
    let j = i;
    while (j < stance.length && stance[j]) j++;
    runs.push([time[i] - t0, time[j - 1] - t0]);
    i = j;
  }
  return runs;
}

// A long recording is drawn as the lowest and highest value in each of BUCKETS buckets of the range in view
// (min/max decimation), computed again as the view zooms or pans: a few thousand points whatever the length,
// every spike kept, and every sample once few enough are in view.
const BUCKETS = 2000;

/** The first index whose `time[i] - t0` is at least `x` (time ascending). */
function lowerBound(time, t0, x) {
  let lo = 0, hi = time.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if (time[mid] - t0 < x) lo = mid + 1; else hi = mid;
  }
  return lo;
}

/** Indices of samples [i0, i1) to draw: all of them when few, else the ends and, per bucket, the lowest and
 * highest of `values`, in order. */
function picks(values, i0, i1) {
  const n = i1 - i0;
  if (n <= 2 * BUCKETS) return Uint32Array.from({ length: Math.max(0, n) }, (_, k) => i0 + k);
  const out = [i0];
  for (let b = 0; b < BUCKETS; b++) {
    const a = i0 + Math.floor((b * n) / BUCKETS), e = i0 + Math.floor(((b + 1) * n) / BUCKETS);
    let lo = a, hi = a;
    for (let i = a + 1; i < e; i++) {
      if (values[i] < values[lo]) lo = i;
      if (values[i] > values[hi]) hi = i;
    }
    if (lo === hi) out.push(lo); else out.push(Math.min(lo, hi), Math.max(lo, hi));
  }
  out.push(i1 - 1);
  return Uint32Array.from(out);
}

/** Fill [start, end] runs of x across the plot area. */
function shadeRuns(u, runs) {
  const ctx = u.ctx;
  const { left, top, width, height } = u.bbox;
  ctx.save();
  ctx.fillStyle = css('--stance');
  for (const [a, b] of runs) {
    const x0 = Math.max(left, u.valToPos(a, 'x', true));
    const x1 = Math.min(left + width, u.valToPos(b, 'x', true));
    if (x1 >= x0) ctx.fillRect(x0, top, Math.max(1, x1 - x0), height);
  }
  ctx.restore();
}

export class Trace {
  constructor(el) {
    this.el = el;
    this.plot = null;
    this.full = [0, 1];
    el.addEventListener('wheel', (e) => this.wheel(e), { passive: false });
    el.addEventListener('keydown', (e) => this.key(e));
    new ResizeObserver(() => this.plot?.setSize(this.size())).observe(el);
  }

  size() { return { width: Math.max(300, this.el.clientWidth), height: 220 }; }

  /** Draw `values` (and `threshold`, or null) against `time` (s, from the recording's start; or any x with
   * `xLabel`), `unit` on y, with the `stance` flags shaded when given, `marks` ([time, text], same time base
   * as `time`) written along the top, and `band` ({ lo, hi, label }, or null) as two dashed edges. `t0` is
   * the time the x axis starts from (default the first of `time`), `thresholdLabel` names the dashed line, and
   * `logY` draws y on a log scale, and `pointsOnly` draws `values` as dots (events, not a signal). */
  show({ time, values, threshold, stance, unit, label, xLabel = 'time (s)', marks = [], band = null, t0 = time[0] ?? 0,
    thresholdLabel = 'threshold', logY = false, pointsOnly = false }) {
    this.runs = stance ? stanceRuns(time, stance, t0) : [];
    this.marks = marks.map(([t, text]) => [t - t0, text]);
    this.el.querySelector('.trace-empty')?.remove();
    const previous = this.full;
    const n = time.length;
    this.full = [n ? time[0] - t0 : 0, n ? time[n - 1] - t0 : 1];
    // The full series, drawn through `window`.
    this.source = { time, t0, series: [values, threshold, band?.lo, band?.hi].filter(Boolean) };
    this.drawn = null;
    // The person's zoom is kept when the same x range is drawn again (another signal, a colour scheme), not
    // for new data: a walk processed again with other settings spans other distances.
    const sameRange = previous && previous[0] === this.full[0] && previous[1] === this.full[1];
    const keep = sameRange && this.plot && this.plot.scales.x.min !== undefined && this.unit === unit
      ? [this.plot.scales.x.min, this.plot.scales.x.max] : null;
    this.unit = unit;
    this.plot?.destroy();
    const axis = { stroke: css('--muted'), grid: { stroke: css('--grid'), width: 1 }, ticks: { stroke: css('--grid'), width: 1 } };
    const series = [{ label: xLabel, value: (u, v) => (v == null ? '–' : v.toFixed(2)) },
      { label, stroke: css('--path'), width: 1, value: (u, v) => (v == null ? '–' : v.toFixed(2)),
        // Separate events (one per update) are dots: a line between them would invent values in between.
        ...(pointsOnly ? { paths: () => null, points: { show: true, size: 4, fill: css('--path') } } : {}) }];
    const data = this.window(...(keep ?? this.full));
    if (threshold) {
      series.push({ label: thresholdLabel, stroke: css('--end'), width: 1, dash: [5, 4], value: (u, v) => (v == null ? '–' : v.toFixed(2)) });
    }
    // An uncertainty band, drawn as its two edges (`band.lo`, `band.hi`, same x as `values`).
    if (band) {
      for (const [edge, side] of [[band.lo, 'lower'], [band.hi, 'upper']]) {
        series.push({ label: `${band.label}, ${side}`, stroke: css('--muted'), width: 1, dash: [2, 3], value: (u, v) => (v == null ? '–' : v.toFixed(2)) });
      }
    }
    const opts = {
      ...this.size(),
      scales: { x: { time: false }, ...(logY ? { y: { distr: 3 } } : {}) },
      series,
      // Room for long tick labels (1,811.675 s when zoomed into an hour) so they never run together.
      axes: [{ ...axis, label: xLabel, space: 90 }, { ...axis, label: unit, size: 60 }],
      cursor: {
        drag: { x: true, y: false, setScale: true },
        // Shift + drag pans instead of selecting a range to zoom into.
        bind: { mousedown: (u, target, handler) => (e) => { if (e.shiftKey) { this.panStart(e); return null; } return handler(e); } },
      },
      hooks: {
        drawClear: [(u) => this.shade(u)],
        setScale: [(u, key) => {
          if (key !== 'x') return;
          this.el.dataset.xmin = u.scales.x.min;
          this.el.dataset.xmax = u.scales.x.max;
          this.follow(u);
        }],
      },
    };
    this.plot = new uPlot(opts, data, this.el);
    if (keep) this.setX(...keep);
  }

  /** The data to draw for x in [min, max] and a span either side (so a pan shows data at once): every sample
   * there, or its min/max decimation. Remembers which range it covers in `drawn`. */
  window(min, max) {
    const { time, t0, series } = this.source;
    const span = max - min;
    const i0 = Math.max(0, lowerBound(time, t0, min - span) - 1);
    const i1 = Math.min(time.length, lowerBound(time, t0, max + span) + 1);
    const idx = picks(series[0], i0, i1);
    this.drawn = { min: i0 > 0 ? time[i0] - t0 : -Infinity, max: i1 < time.length ? time[i1 - 1] - t0 : Infinity,
      span, all: idx.length === i1 - i0 };
    // What is drawn, for tests: the points, and whether they are every sample of the range.
    this.el.dataset.points = String(idx.length);
    this.el.dataset.everySample = String(this.drawn.all);
    return [Float64Array.from(idx, (i) => time[i] - t0), ...series.map((v) => Float64Array.from(idx, (i) => v[i]))];
  }

  /** After the x scale changed: new data when the view left the drawn range, or zoomed in past its decimation. */
  follow(u) {
    const d = this.drawn;
    if (!d || this.following) return;
    const { min, max } = u.scales.x;
    const inside = min >= d.min && max <= d.max;
    const fine = d.all || max - min > 0.5 * d.span;
    if (inside && fine) return;
    const data = this.window(min, max);
    // Outside uPlot's own scale update: the new data, then the same range again so y fits it.
    queueMicrotask(() => {
      this.following = true;
      u.setData(data, false);
      u.setScale('x', { min, max });
      this.following = false;
    });
  }

  /** Fill the stance phases behind the series, and write the marks. */
  shade(u) {
    shadeRuns(u, this.runs);
    if (!this.marks?.length) return;
    const ctx = u.ctx;
    const { left, top, width } = u.bbox;
    ctx.save();
    ctx.fillStyle = css('--fg');
    ctx.font = `${12 * devicePixelRatio}px system-ui`;
    ctx.textAlign = 'center';
    for (const [t, text] of this.marks) {
      const x = u.valToPos(t, 'x', true);
      if (x >= left && x <= left + width) ctx.fillText(text, x, top + 14 * devicePixelRatio);
    }
    ctx.restore();
  }

  setX(min, max) {
    const [lo, hi] = this.full;
    const span = Math.min(hi - lo, Math.max(max - min, 1e-3));
    const a = Math.max(lo, Math.min(min, hi - span));
    this.plot.setScale('x', { min: a, max: a + span });
  }

  range() { return [this.plot.scales.x.min, this.plot.scales.x.max]; }

  zoomAt(x, factor) {
    const [mn, mx] = this.range();
    this.setX(x - (x - mn) * factor, x + (mx - x) * factor);
  }

  wheel(e) {
    if (!this.plot) return;
    e.preventDefault();
    const rect = this.plot.over.getBoundingClientRect();
    const x = this.plot.posToVal(e.clientX - rect.left, 'x');
    this.zoomAt(x, e.deltaY < 0 ? 0.8 : 1.25);
  }

  key(e) {
    if (!this.plot) return;
    const [mn, mx] = this.range();
    const span = mx - mn;
    const moves = {
      ArrowLeft: () => this.setX(mn - 0.1 * span, mx - 0.1 * span),
      ArrowRight: () => this.setX(mn + 0.1 * span, mx + 0.1 * span),
      '+': () => this.zoomAt((mn + mx) / 2, 0.8),
      '=': () => this.zoomAt((mn + mx) / 2, 0.8),
      '-': () => this.zoomAt((mn + mx) / 2, 1.25),
      Home: () => this.setX(...this.full),
    };
    if (moves[e.key]) { e.preventDefault(); moves[e.key](); }
  }

  panStart(e) {
    const u = this.plot;
    const [mn, mx] = this.range();
    const perPx = (mx - mn) / u.over.clientWidth;
    const x0 = e.clientX;
    const move = (m) => this.setX(mn - (m.clientX - x0) * perPx, mx - (m.clientX - x0) * perPx);
    const up = () => { window.removeEventListener('mousemove', move); window.removeEventListener('mouseup', up); };
    window.addEventListener('mousemove', move);
    window.addEventListener('mouseup', up);
  }
}

/** The Live panel's rolling plot: |a| (m/s², left axis) and |ω| (rad/s, right axis) over the last seconds, with
 * stance runs shaded; `update` replaces the data (call it at most once an animation frame). */
export class LiveTrace {
  constructor(el) {
    this.el = el;
    this.runs = [];
    const axis = { stroke: css('--muted'), grid: { stroke: css('--grid'), width: 1 }, ticks: { stroke: css('--grid'), width: 1 } };
    const value = (u, v) => (v == null ? '–' : v.toFixed(2));
    this.plot = new uPlot({
      width: Math.max(300, el.clientWidth), height: 220,
      scales: { x: { time: false }, a: { range: [0, 40] }, w: { range: [0, 10] } },
      series: [{ label: 'time (s)', value },
        { label: '|a| (m/s²)', scale: 'a', stroke: css('--path'), width: 1.5, value },
        { label: '|ω| (rad/s)', scale: 'w', stroke: css('--us'), width: 1.5, value }],
      axes: [{ ...axis, label: 'time (s)' }, { ...axis, scale: 'a', label: '|a| (m/s²)', size: 50 },
        { ...axis, scale: 'w', side: 1, label: '|ω| (rad/s)', size: 50, grid: { show: false } }],
      cursor: { drag: { x: false, y: false } },
      hooks: { drawClear: [(u) => shadeRuns(u, this.runs)] },
    }, [[], [], []], el);
    new ResizeObserver(() => this.plot.setSize({ width: Math.max(300, el.clientWidth), height: 220 })).observe(el);
  }

  /** `time`, `accel`, `gyro`: arrays of the window's samples; `runs`: stance [start, end] times. */
  update(time, accel, gyro, runs) {
    this.runs = runs;
    this.plot.setData([time, accel, gyro]);
    this.el.dataset.points = String(time.length);
  }
}

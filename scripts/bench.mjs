// wasm-in-Node benchmark: median samples/s of the IMU pipeline on an hour of 200 Hz samples, and the
// strapdown-only baseline in the same process. Run by `npm run bench` after the release wasm build.
import footpath, { demoBytes } from '../tests/node/wasm-package.mjs';
import { record } from './bench-record.mjs';

const N = 200 * 3600;
const runs = Number(process.env.BENCH_RUNS || 7);
const rec = footpath.importCsv('short_walk.csv', demoBytes(), null);
const input = new footpath.BenchInput(rec, N, 200);
function median(f) {
  f(); // warm-up
  const times = [];
  for (let i = 0; i < runs; i++) {
    const t0 = performance.now();
    f();
    times.push((performance.now() - t0) / 1000);
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(times.length / 2)];
}
const full = median(() => input.runPipeline(null));
// The paper's schedule: a ZUPT at every stance sample and P propagated at every sample.
const exact = footpath.defaultSettings();
exact.ekf.zupt_max_rate_hz = 0;
exact.ekf.covariance_window_samples = 1;
const paper = median(() => input.runPipeline(exact));
const base = median(() => input.runStrapdownOnly());
const fmt = (s) => `${(N / s / 1e6).toFixed(2)} M samples/s (median of ${runs}: ${(s * 1000).toFixed(0)} ms per hour of data)`;
console.log(`wasm in Node ${process.version}, ${N} samples (1 h at 200 Hz)`);
console.log(`  full pipeline:           ${fmt(full)}`);
console.log(`  paper schedule (ZUPT and P every sample): ${fmt(paper)}`);
console.log(`  baseline strapdown only: ${fmt(base)}`);
console.log(`  ratio full / baseline time: ${(full / base).toFixed(2)}`);
console.log(`  vs the paper's ~3,000 samples/s: ${Math.round(N / full / 3000)}x`);
record('wasm in Node, full pipeline, in memory', N / full / 1e6, 'M samples/s', 2);
record('wasm in Node: full pipeline / strapdown-only time', full / base, 'x');

// The particle filter (§2.6): 10,000 particles on the 500-wall room grid walking its lap, one step =
// propagation + wall tests + resampling + clustering; baseline: the same steps without the plan.
{
  const STEPS = 200;
  const stepRate = (withWalls) => {
    const b = new footpath.ParticleBench(10000, withWalls);
    const s = median(() => b.steps(STEPS));
    b.free();
    return STEPS / s;
  };
  const walls = stepRate(true);
  const empty = stepRate(false);
  console.log(`particle filter, 10,000 particles, 500 walls (median of ${runs} runs of ${STEPS} steps):`);
  console.log(`  one step:                 ${walls.toFixed(0)} steps/s (${(1000 / walls).toFixed(3)} ms)`);
  console.log(`  baseline without walls:   ${empty.toFixed(0)} steps/s (${(1000 / empty).toFixed(3)} ms)`);
  console.log(`  ratio walls / baseline time: ${(empty / walls).toFixed(2)}; target 2,000 steps/s`);
  record('wasm: particle filter, 10,000 particles, 500 walls', walls, 'steps/s', 2000);
  // The whole IUP system over one lap (run_iup), the filter's estimates against the 20-step smoother's.
  const lapRate = (lag) => {
    const b = new footpath.IupLapBench(10000, lag);
    const s = median(() => b.run());
    const n = b.stepsPerLap();
    b.free();
    return n / s;
  };
  const filtered = lapRate(0);
  const smoothed = lapRate(20);
  console.log(`  a lap through runIup, filter estimates:    ${filtered.toFixed(0)} steps/s (${(1000 / filtered).toFixed(3)} ms a step)`);
  console.log(`  a lap through runIup, smoothed (20 steps): ${smoothed.toFixed(0)} steps/s (${(1000 / smoothed).toFixed(3)} ms a step); ratio ${(filtered / smoothed).toFixed(2)}`);
}

// Live: a simulated 10-minute walk (Type 1, 65 laps) streamed as the board sends it, fed to LiveSession in
// 20 ms chunks at full speed. Latency per step = stream time from the end of its stance (the first swing sample)
// to the chunk whose feed produced the step, plus that feed's compute time. Drawing adds at most one animation
// frame (16.7 ms). Two latencies: to the tentative step (`tentativeStep()`, shown as soon as the stance ends)
// and to the final step (`drainSteps()`, after the detector's 0.1 s flicker hold). Memory: the wasm heap after
// each minute of stream.
{
  const { readFileSync } = await import('node:fs');
  const scene = readFileSync(new URL('../www/scenes/type1-gait-lab.json', import.meta.url), 'utf8');
  const bytes = footpath.simulatedCapture('type1-gait-lab.json', scene, 1, 65);
  const live = new footpath.LiveSession(null, null);
  const rate = 9151; // bytes a second on the wire at 200 Hz (docs/PROTOCOL.md)
  const chunk = Math.round(rate * 0.02);
  const steps = []; // [mid-stance time, stream time when final, stream time when first tentative, compute ms]
  const tentative = new Map(); // the step's 8 values joined -> [stream time first seen, compute ms]
  const track = [];
  const heap = [];
  let last = 0;
  let nextMinute = 60;
  const { wasmExports } = await import('../tests/node/wasm-package.mjs');
  const wasmMemory = () => wasmExports.memory.buffer.byteLength;
  const t0 = performance.now();
  for (let at = 0; at < bytes.length; at += chunk) {
    const c0 = performance.now();
    live.feed(bytes.subarray(at, at + chunk));
    const s = live.drainSensors();
    const t = live.drainTrack();
    const st = live.drainSteps();
    const tent = live.tentativeStep();
    const ms = performance.now() - c0;
    if (s.length) last = s[s.length - 5];
    for (let i = 0; i < t.length; i += 5) track.push(t[i], t[i + 4]);
    if (tent.length && !tentative.has(tent.join())) tentative.set(tent.join(), [last, ms]);
    for (let k = 0; k < st.length; k += 8) {
      const seen = tentative.get(st.subarray(k, k + 8).join());
      steps.push([st[k + 1], last, ms, seen]);
    }
    if (last >= nextMinute) { heap.push([nextMinute / 60, wasmMemory()]); nextMinute += 60; }
  }
  const wall = (performance.now() - t0) / 1000;
  // End of each step's stance: the first tracked sample after mid-stance that is not stance.
  const [latFinal, latTentative] = [[], []];
  let j = 0;
  let early = 0;
  for (const [mid, out, ms, seen] of steps) {
    while (j < track.length && !(track[j] > mid && track[j + 1] === 0)) j += 2;
    if (j >= track.length) break;
    latFinal.push((out - track[j]) * 1000 + ms);
    // A step never shown tentatively counts at its final time.
    if (seen) early++;
    latTentative.push(seen ? (seen[0] - track[j]) * 1000 + seen[1] : (out - track[j]) * 1000 + ms);
  }
  const q = (lat, p) => { const s = [...lat].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.floor(p * s.length))]; };
  const stats = live.stats();
  console.log(`live stream, ${(bytes.length / 1e6).toFixed(1)} MB = ${(stats.duration_s / 60).toFixed(1)} min at 200 Hz, fed in ${chunk}-byte chunks at full speed, default settings:`);
  console.log(`  processed in ${wall.toFixed(2)} s (${(stats.duration_s / wall).toFixed(0)}x real time); ${stats.decoder.crc_errors} CRC errors, ${stats.decoder.lost_imu_frames} lost`);
  console.log(`  latency end of stance -> tentative step out (+ <= 16.7 ms to draw), ${latTentative.length} steps (${early} shown tentatively first, ${tentative.size - early} tentative steps withdrawn): median ${q(latTentative, 0.5).toFixed(1)} ms, p99 ${q(latTentative, 0.99).toFixed(1)} ms; target p99 < 50 ms`);
  console.log(`  latency end of stance -> final step out, after the 0.1 s flicker hold: median ${q(latFinal, 0.5).toFixed(1)} ms, p99 ${q(latFinal, 0.99).toFixed(1)} ms`);
  console.log(`  wasm memory by minute (MB): ${heap.map(([m, b]) => `${m}: ${(b / 1e6).toFixed(1)}`).join(', ')}`);
  live.free();
}

// wasm-in-Node benchmark: median samples/s of the IMU pipeline on an hour of 200 Hz samples, and the
// strapdown-only baseline in the same process. Run by `npm run bench` after the release wasm build.
import footpath, { demoBytes } from '../tests/node/wasm-package.mjs';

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
}

// The closing table of `npm run bench`: the native medians from criterion's files, then every row the other
// benchmark scripts recorded in this run (scripts/bench-record.mjs), each with its target and whether it is met.
import { existsSync, readFileSync } from 'node:fs';
import { cpus, totalmem } from 'node:os';

const N = 720000;
const rows = [];
/** criterion's median of `group/bench`, ms, or null when that benchmark did not run. */
function criterion(group, bench) {
  const f = `target/criterion/${group}/${bench}/new/estimates.json`;
  return existsSync(f) ? JSON.parse(readFileSync(f, 'utf8')).median.point_estimate / 1e6 : null;
}
const native = criterion('imu_pipeline_hour_200hz', 'full pipeline (stance + INS + EKF + steps)');
if (native) rows.push({ what: 'native filter, in memory (the hour, 720,000 samples)', value: N / native / 1e3, unit: 'M samples/s' });
const base = criterion('imu_pipeline_hour_200hz', 'baseline_ strapdown only');
if (base && native) rows.push({ what: 'native: full pipeline / strapdown-only time', value: native / base, unit: 'x' });
for (const [bench, name] of [["the time column's pass", 'time column pass'], ['reading every sample', 'reading every sample'],
  ['filtering', 'filtering'], ['formatting the trajectory (16 columns)', 'formatting the CSV']]) {
  const ms = criterion('cli_stages_hour_200hz', bench);
  if (ms) rows.push({ what: `CLI stage alone: ${name}`, value: ms, unit: 'ms' });
}
const recorded = process.env.BENCH_TABLE && existsSync(process.env.BENCH_TABLE)
  ? readFileSync(process.env.BENCH_TABLE, 'utf8').trim().split('\n').filter(Boolean).map((l) => JSON.parse(l)) : [];
rows.push(...recorded);
const wasm = recorded.find((r) => r.what.startsWith('wasm in Node, full pipeline'));
if (wasm && native) rows.push({ what: 'wasm / native, samples/s', value: wasm.value / (N / native / 1e3), unit: 'x', target: 0.7, better: 'higher' });

const fmt = (v) => (Math.abs(v) >= 100 ? v.toFixed(0) : Math.abs(v) >= 10 ? v.toFixed(1) : v.toFixed(2));
const met = (r) => (r.target == null ? '' : (r.better === 'lower' ? r.value <= r.target : r.value >= r.target) ? 'met' : 'not met');
console.log(`\nnpm run bench, ${new Date().toISOString().slice(0, 16)}Z, ${cpus().length} cores (${cpus()[0]?.model ?? '?'}), ${(totalmem() / 2 ** 30).toFixed(0)} GB; medians:`);
console.log('| what | median | unit | target | |');
console.log('| --- | --- | --- | --- | --- |');
for (const r of rows) {
  const target = r.target == null ? '' : `${r.better === 'lower' ? '≤' : '≥'} ${r.target}`;
  console.log(`| ${r.what} | ${fmt(r.value)} | ${r.unit} | ${target} | ${met(r)} |`);
}

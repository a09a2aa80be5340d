// CLI end-to-end benchmark: `footpath track` on an hour of 200 Hz walking (the demo walk repeated) without
// `--out`, with a CSV `--out` and with an Arrow one, run in turn; median wall time and the peak resident memory
// (VmHWM, read from /proc while it runs); and a batch of 20 such hours with one job and with one per core.
// Run by `npm run bench` after `cargo build --release --bin footpath`.
import { spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, statSync, symlinkSync, writeFileSync } from 'node:fs';
import { availableParallelism, tmpdir } from 'node:os';
import { join } from 'node:path';
import { record } from './bench-record.mjs';

const runs = Number(process.env.BENCH_RUNS || 5);
const bin = new URL('../target/release/footpath', import.meta.url).pathname;
const dir = mkdtempSync(join(tmpdir(), 'footpath-bench-'));

/** `hours` of 200 Hz: every other row of the 400 Hz demo walk, repeated on a regular clock. */
function walk(hours) {
  const lines = readFileSync(new URL('../www/demo/short_walk.csv', import.meta.url), 'utf8').trim().split('\n');
  const rows = lines.slice(1).filter((_, i) => i % 2 === 0).map((l) => l.slice(l.indexOf(',')));
  const n = Math.round(hours * 3600 * 200);
  const out = [lines[0]];
  for (let k = 0; k < n; k++) out.push(`${(k * 0.005).toFixed(3)}${rows[k % rows.length]}`);
  const file = join(dir, `walk-${hours}h.csv`);
  writeFileSync(file, out.join('\n') + '\n');
  return { file, n };
}

/** One run: wall seconds and peak RSS, bytes. */
function run(args) {
  return new Promise((resolve, reject) => {
    const t0 = performance.now();
    const child = spawn(bin, args, { stdio: ['ignore', 'ignore', 'pipe'] });
    let stderr = '';
    child.stderr.on('data', (d) => { stderr += d; });
    let peakKb = 0;
    const poll = setInterval(() => {
      try {
        const m = /VmHWM:\s+(\d+)/.exec(readFileSync(`/proc/${child.pid}/status`, 'utf8'));
        if (m) peakKb = Math.max(peakKb, Number(m[1]));
      } catch { /* exited */ }
    }, 5);
    child.on('exit', (code) => {
      clearInterval(poll);
      if (code !== 0) reject(new Error(`footpath ${args.join(' ')} exited ${code}: ${stderr}`));
      else resolve({ s: (performance.now() - t0) / 1000, rss: peakKb * 1024 });
    });
  });
}

const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const { file, n } = walk(1);
const out = join(dir, 'out.csv');
const cases = { 'without --out': [], 'with --out': [], 'with --out .arrow': [] };
for (let i = 0; i < runs; i++) {
  cases['without --out'].push(await run(['track', file]));
  cases['with --out'].push(await run(['track', file, '--out', out]));
  cases['with --out .arrow'].push(await run(['track', file, '--out', join(dir, 'out.arrow')]));
}
console.log(`CLI end to end (footpath track), ${n} samples (1 h at 200 Hz, ${(statSync(file).size / 1e6).toFixed(0)} MB of CSV), median of ${runs}, run in turn:`);
const t = {};
for (const [name, r] of Object.entries(cases)) {
  t[name] = median(r.map((x) => x.s));
  console.log(`  ${name.padEnd(18)} ${(n / t[name] / 1e6).toFixed(2)} M samples/s (${(t[name] * 1000).toFixed(0)} ms), peak RSS ${(Math.max(...r.map((x) => x.rss)) / 1e6).toFixed(1)} MB`);
  record(`CLI end to end, ${name}`, n / t[name] / 1e6, 'M samples/s', name === 'with --out' ? 1.5 : null);
  record(`CLI end to end, ${name}: peak RSS`, Math.max(...r.map((x) => x.rss)) / 1e6, 'MB', 64, 'lower');
}
record('CLI, with a CSV --out / without, speed', t['without --out'] / t['with --out'], 'x', 0.9);
record('CLI, with an Arrow --out / without, speed', t['without --out'] / t['with --out .arrow'], 'x');
console.log(`  with / without --out, speed: ${(t['without --out'] / t['with --out']).toFixed(2)} (target 0.9); Arrow: ${(t['without --out'] / t['with --out .arrow']).toFixed(2)}`);

// Batch: 20 copies of the hour (links to one file) in one folder, one job against one per core, in turn.
const folder = join(dir, 'batch');
mkdirSync(folder);
for (let i = 0; i < 20; i++) symlinkSync(file, join(folder, `walk${String(i).padStart(2, '0')}.csv`));
const cores = availableParallelism();
const batchRuns = Number(process.env.BENCH_BATCH_RUNS || 3);
const batch = { 1: [], [cores]: [] };
for (let i = 0; i < batchRuns; i++) {
  for (const jobs of [1, cores]) batch[jobs].push(await run(['track', folder, '--jobs', String(jobs), '--summary', join(dir, 'summary.csv')]));
}
const b1 = median(batch[1].map((x) => x.s));
const bn = median(batch[cores].map((x) => x.s));
console.log(`batch (footpath track folder/), 20 x 1 h, median of ${batchRuns}, run in turn:`);
console.log(`  --jobs 1:     ${(20 * n / b1 / 1e6).toFixed(2)} M samples/s (${b1.toFixed(2)} s), peak RSS ${(Math.max(...batch[1].map((x) => x.rss)) / 1e6).toFixed(1)} MB`);
console.log(`  --jobs ${cores}:     ${(20 * n / bn / 1e6).toFixed(2)} M samples/s (${bn.toFixed(2)} s), peak RSS ${(Math.max(...batch[cores].map((x) => x.rss)) / 1e6).toFixed(1)} MB`);
console.log(`  speed-up on ${cores} cores: ${(b1 / bn).toFixed(2)} (target 1.8 on 2)`);
record(`batch, 20 x the hour: speed-up on ${cores} cores over one`, b1 / bn, 'x', cores === 2 ? 1.8 : 0.9 * cores);
rmSync(dir, { recursive: true, force: true });

// CLI end-to-end benchmark: `footpath track` on an hour of 200 Hz walking (the demo walk repeated) with and
// without `--out`, run in turn; median wall time and the peak resident memory (VmHWM, read from /proc while it
// runs). Run by `npm run bench` after `cargo build --release --bin footpath`.
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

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
    const child = spawn(bin, args, { stdio: ['ignore', 'ignore', 'inherit'] });
    let peakKb = 0;
    const poll = setInterval(() => {
      try {
        const m = /VmHWM:\s+(\d+)/.exec(readFileSync(`/proc/${child.pid}/status`, 'utf8'));
        if (m) peakKb = Math.max(peakKb, Number(m[1]));
      } catch { /* exited */ }
    }, 5);
    child.on('exit', (code) => {
      clearInterval(poll);
      if (code !== 0) reject(new Error(`footpath ${args.join(' ')} exited ${code}`));
      else resolve({ s: (performance.now() - t0) / 1000, rss: peakKb * 1024 });
    });
  });
}

const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const { file, n } = walk(1);
const out = join(dir, 'out.csv');
const cases = { 'without --out': [], 'with --out': [] };
for (let i = 0; i < runs; i++) {
  cases['without --out'].push(await run(['track', file]));
  cases['with --out'].push(await run(['track', file, '--out', out]));
}
console.log(`CLI end to end (footpath track), ${n} samples (1 h at 200 Hz, ${(statSync(file).size / 1e6).toFixed(0)} MB of CSV), median of ${runs}, run in turn:`);
const t = {};
for (const [name, r] of Object.entries(cases)) {
  t[name] = median(r.map((x) => x.s));
  console.log(`  ${name.padEnd(15)} ${(n / t[name] / 1e6).toFixed(2)} M samples/s (${(t[name] * 1000).toFixed(0)} ms), peak RSS ${(Math.max(...r.map((x) => x.rss)) / 1e6).toFixed(1)} MB`);
}
console.log(`  with / without --out, speed: ${(t['without --out'] / t['with --out']).toFixed(2)} (target 0.9)`);
rmSync(dir, { recursive: true, force: true });

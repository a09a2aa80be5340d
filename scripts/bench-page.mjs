// The page's benchmark: an hour of 200 Hz walking (the demo walk repeated, 50 MB) dropped on the page in
// Debian's Chromium, timed from the file input's change to the drawn path (`body[data-state="processed"]`),
// median of several drops; the tab's peak memory (its renderer process, which runs the worker too) and the
// page's JS heap after it.
// Run by `npm run bench` after the release wasm build.
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { start, openPage } from '../tests/e2e/helpers.mjs';
import { record } from './bench-record.mjs';

const runs = Number(process.env.BENCH_PAGE_RUNS || 3);
const lines = readFileSync(new URL('../www/demo/short_walk.csv', import.meta.url), 'utf8').trim().split('\n');
const rows = lines.slice(1).filter((_, i) => i % 2 === 0).map((l) => l.slice(l.indexOf(',')));
const n = 720_000;
const out = [lines[0]];
for (let k = 0; k < n; k++) out.push(`${(k * 0.005).toFixed(3)}${rows[k % rows.length]}`);
const dir = mkdtempSync(join(tmpdir(), 'footpath-bench-page-'));
const file = join(dir, 'hour.csv');
const bytes = Buffer.from(out.join('\n') + '\n');
writeFileSync(file, bytes);

/** The largest peak RSS (VmHWM) among Chromium's renderer processes, bytes: the tab with its worker. */
function rendererPeak() {
  let peak = 0;
  for (const pid of readdirSync('/proc').filter((d) => /^\d+$/.test(d))) {
    try {
      const cmd = readFileSync(`/proc/${pid}/cmdline`, 'utf8');
      if (!cmd.includes('chromium') || !cmd.includes('--type=renderer')) continue;
      const m = /VmHWM:\s+(\d+)/.exec(readFileSync(`/proc/${pid}/status`, 'utf8'));
      if (m) peak = Math.max(peak, Number(m[1]) * 1024);
    } catch { /* gone */ }
  }
  return peak;
}

const env = await start();
try {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await page.waitForSelector('body[data-state="processed"]', { timeout: 60000 });
  // The tab with the page and its demo, before any drop: what the file adds is measured from here.
  const before = rendererPeak();
  const times = [];
  for (let i = 0; i < runs; i++) {
    await page.evaluate(() => { delete document.body.dataset.state; });
    const t0 = Date.now();
    await page.setInputFiles('#file-input', file, { timeout: 120000 });
    await page.waitForSelector('body[data-state="processed"]', { timeout: 120000 });
    times.push((Date.now() - t0) / 1000);
  }
  const cdp = await context.newCDPSession(page);
  await cdp.send('Performance.enable');
  const metrics = Object.fromEntries((await cdp.send('Performance.getMetrics')).metrics.map((m) => [m.name, m.value]));
  times.sort((a, b) => a - b);
  const median = times[Math.floor(times.length / 2)];
  const peak = rendererPeak();
  console.log(`page (Chromium ${env.browser.version()}), ${n} samples (1 h at 200 Hz, ${(bytes.length / 1e6).toFixed(0)} MB), median of ${runs} drops:`);
  console.log(`  file drop to drawn path: ${median.toFixed(2)} s (${(n / median / 1e6).toFixed(2)} M samples/s); target 3 s`);
  console.log(`  the tab's peak RSS (renderer process, page and worker): ${(peak / 1e6).toFixed(0)} MB = ${(peak / bytes.length).toFixed(1)}x the file; target 3x`);
  console.log(`  of which the page with its demo, before the drops: ${(before / 1e6).toFixed(0)} MB; what the drops added: ${((peak - before) / 1e6).toFixed(0)} MB = ${((peak - before) / bytes.length).toFixed(1)}x the file`);
  console.log(`  page JS heap after: ${(metrics.JSHeapUsedSize / 1e6).toFixed(0)} MB used of ${(metrics.JSHeapTotalSize / 1e6).toFixed(0)} MB (the worker's heap and wasm memory are not in it)`);
  record('the page: an hour-long file, drop to drawn path', median, 's', 3, 'lower');
  record("the page: the tab's peak / the file's size", peak / bytes.length, 'x', 3, 'lower');
  record('the page: what the drops added / the file', (peak - before) / bytes.length, 'x', 3, 'lower');
  if (problems.length) console.log(`  console problems: ${problems.join('; ')}`);
} finally {
  await env.browser.close();
  env.server.close();
  rmSync(dir, { recursive: true, force: true });
}

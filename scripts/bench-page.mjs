// The page's benchmark: an hour of 200 Hz walking (the demo walk repeated, 50 MB) dropped on the page in
// Debian's Chromium, timed from the file input's change to the drawn path (`body[data-state="processed"]`),
// median of several drops; the tab's peak memory (its renderer process, which runs the worker too) and the
// page's JS heap after it. The peak is read two ways: VmHWM, which counts the Chromium code and fonts the
// renderer maps from disk and shares with the browser's other processes, and the private footprint (RssAnon +
// RssShmem, what Chrome's task manager calls memory footprint), sampled every 10 ms; each after the first drop
// and over all of them (a drop's garbage is collected when the engine chooses, so later drops pile on it).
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

/** The largest of `field` (kB lines of /proc/PID/status, summed) among Chromium's renderer processes, bytes. */
function renderer(...fields) {
  let most = 0;
  for (const pid of readdirSync('/proc').filter((d) => /^\d+$/.test(d))) {
    try {
      const cmd = readFileSync(`/proc/${pid}/cmdline`, 'utf8');
      if (!cmd.includes('chromium') || !cmd.includes('--type=renderer')) continue;
      const status = readFileSync(`/proc/${pid}/status`, 'utf8');
      const kb = fields.map((f) => Number(new RegExp(`${f}:\\s+(\\d+)`).exec(status)?.[1] ?? 0));
      most = Math.max(most, kb.reduce((a, b) => a + b, 0) * 1024);
    } catch { /* gone */ }
  }
  return most;
}
/** The tab's peak RSS (VmHWM): the tab with its worker. */
const rendererPeak = () => renderer('VmHWM');
/** The tab's private memory now: what it alone holds. */
const rendererPrivate = () => renderer('RssAnon', 'RssShmem');

const env = await start();
try {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await page.waitForSelector('body[data-state="processed"]', { timeout: 60000 });
  // The tab with the page and its demo, before any drop: what the file adds is measured from here.
  const before = rendererPeak();
  const privateBefore = rendererPrivate();
  let privatePeak = privateBefore, sampling = true;
  const sampler = (async () => {
    while (sampling) { privatePeak = Math.max(privatePeak, rendererPrivate()); await new Promise((r) => setTimeout(r, 10)); }
  })();
  const times = [];
  let firstPeak = 0, firstPrivate = 0;
  for (let i = 0; i < runs; i++) {
    await page.evaluate(() => { delete document.body.dataset.state; });
    const t0 = Date.now();
    await page.setInputFiles('#file-input', file, { timeout: 120000 });
    await page.waitForSelector('body[data-state="processed"]', { timeout: 120000 });
    times.push((Date.now() - t0) / 1000);
    if (i === 0) { firstPeak = rendererPeak(); firstPrivate = privatePeak; }
  }
  sampling = false;
  await sampler;
  const cdp = await context.newCDPSession(page);
  await cdp.send('Performance.enable');
  const metrics = Object.fromEntries((await cdp.send('Performance.getMetrics')).metrics.map((m) => [m.name, m.value]));
  times.sort((a, b) => a - b);
  const median = times[Math.floor(times.length / 2)];
  const peak = rendererPeak();
  console.log(`page (Chromium ${env.browser.version()}), ${n} samples (1 h at 200 Hz, ${(bytes.length / 1e6).toFixed(0)} MB), median of ${runs} drops:`);
  console.log(`  file drop to drawn path: ${median.toFixed(2)} s (${(n / median / 1e6).toFixed(2)} M samples/s); target 3 s`);
  const mb = (v) => `${(v / 1e6).toFixed(0)} MB = ${(v / bytes.length).toFixed(1)}x the file`;
  console.log(`  the tab's peak RSS (renderer process, page and worker; VmHWM): first drop ${mb(firstPeak)}, all ${runs} ${mb(peak)}; target 3x`);
  console.log(`    of which the page with its demo, before the drops: ${mb(before)}; what the first drop added ${mb(firstPeak - before)}, all ${mb(peak - before)}`);
  console.log(`  the tab's private footprint (RssAnon + RssShmem, sampled): before ${mb(privateBefore)}; peak at the first drop ${mb(firstPrivate)}, over all ${mb(privatePeak)}`);
  console.log(`  page JS heap after: ${(metrics.JSHeapUsedSize / 1e6).toFixed(0)} MB used of ${(metrics.JSHeapTotalSize / 1e6).toFixed(0)} MB (the worker's heap and wasm memory are not in it)`);
  record('the page: an hour-long file, drop to drawn path', median, 's', 3, 'lower');
  record("the page: the tab's peak RSS / the file's size, one drop", firstPeak / bytes.length, 'x', 3, 'lower');
  record("the page: the tab's peak RSS / the file's size, all drops", peak / bytes.length, 'x', 3, 'lower');
  record("the page: the tab's private footprint / the file, one drop", firstPrivate / bytes.length, 'x', 3, 'lower');
  record('the page: what the first drop added / the file', (firstPeak - before) / bytes.length, 'x', 3, 'lower');
  if (problems.length) console.log(`  console problems: ${problems.join('; ')}`);
} finally {
  await env.browser.close();
  env.server.close();
  rmSync(dir, { recursive: true, force: true });
}

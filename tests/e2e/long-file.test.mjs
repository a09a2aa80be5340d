// An hour at 200 Hz (720,000 samples, about 50 MB): streamed into the worker with the progress bar moving,
// clicks answered at once while it runs, and Cancel stopping it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { start, openPage, OUTPUT, downloaded } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

/** An hour at about 200 Hz: the demo walk (about 400 Hz) taken every other row, with its own times, repeated
 * end to end (it starts and ends at rest) up to `samples` rows. */
function hourLong(samples = 720_000) {
  const lines = readFileSync(new URL('../../www/demo/short_walk.csv', import.meta.url), 'utf8').trim().split('\n');
  const rows = lines.slice(1).filter((_, i) => i % 2 === 0).map((l) => {
    const k = l.indexOf(',');
    return [Number(l.slice(0, k)), l.slice(k)];
  });
  const span = rows[rows.length - 1][0] - rows[0][0] + 0.005;
  const out = [lines[0]];
  for (let i = 0; i < samples; i++) {
    const [t, rest] = rows[i % rows.length];
    out.push(`${(Math.floor(i / rows.length) * span + t).toFixed(6)}${rest}`);
  }
  return Buffer.from(out.join('\n') + '\n');
}

/** In the page: how long each click waited before its handler ran (event timestamp to handler), ms. */
const watchClicks = (page) => page.evaluate(() => {
  window.clickDelays = [];
  document.getElementById('trace-signal').addEventListener('click', (e) => window.clickDelays.push(performance.now() - e.timeStamp));
});

test('an hour-long file is processed with progress, a responsive page, and a working Cancel', async (t) => {
  // On disk, so the browser reads the 50 MB itself: handed over as a buffer, Playwright sends it base64 over
  // the DevTools protocol, which took over 30 s on a slow machine.
  const dir = mkdtempSync(join(tmpdir(), 'footpath-long-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  const big = hourLong();
  const [hour, hourAgain] = ['hour.csv', 'hour-again.csv'].map((name) => {
    writeFileSync(join(dir, name), big);
    return join(dir, name);
  });
  const { page, problems, context } = await openPage(env.browser, env.url);
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  await watchClicks(page);
  // The bar's values, sampled in the page every 10 ms (the test's own polling below is too coarse to count on).
  await page.evaluate(() => {
    window.progressSeen = new Set();
    setInterval(() => { const p = document.getElementById('progress'); if (!document.getElementById('progress-box').hidden) window.progressSeen.add(Math.round(p.value * 20)); }, 10);
  });
  await page.evaluate(() => { delete document.body.dataset.state; });
  await page.setInputFiles('#file-input', hour, { timeout: 120000 });
  await page.waitForSelector('#progress-box:not([hidden])');
  const seen = new Set();
  let screenshot = false;
  while (!(await page.$('body[data-state="processed"]'))) {
    const v = await page.evaluate(() => document.getElementById('progress').value);
    seen.add(Math.round(v * 20));
    await page.click('#trace-signal');
    if (!screenshot && v > 0.5) {
      await page.evaluate(() => window.scrollTo(0, 0));
      await page.screenshot({ path: `${OUTPUT}long-file-progress.png` });
      screenshot = true;
    }
    await page.waitForTimeout(150);
  }
  const delays = await page.evaluate(() => window.clickDelays);
  for (const v of await page.evaluate(() => [...window.progressSeen])) seen.add(v);
  console.log(`progress values seen (of 20): ${[...seen].sort((a, b) => a - b).join(' ')}; click delays ms: max ${Math.max(...delays).toFixed(1)} over ${delays.length}`);
  assert.ok(seen.size >= 4, `the bar moved: ${[...seen]}`);
  // Processing on the main thread would hold a click for seconds. 200 ms, not the usual 100 ms: on a loaded
  // 2-core machine, with the worker, the browser and the test sharing it, clicks have waited up to 73 ms.
  assert.ok(delays.length >= 3 && Math.max(...delays) < 200, `click delays ${delays.map((d) => d.toFixed(0))}`);
  assert.match(await page.textContent('#status'), /hour\.csv: 7\d\d,\d{3} samples/);
  assert.ok(await page.isHidden('#progress-box'));
  const steps = Number(/Steps\s*(\d+)/.exec(await page.textContent('#summary'))[1]);
  assert.ok(steps > 1000, `${steps} steps in an hour`);
  await page.keyboard.press('Escape');
  // The trace draws the hour as the min and max of its buckets; zoomed to a few seconds, every sample again.
  const drawn = () => page.evaluate(() => { const d = document.getElementById('trace').dataset; return [Number(d.points), d.everySample]; });
  const [whole, wholeAll] = await drawn();
  assert.ok(whole <= 4002 && wholeAll === 'false', `the hour drawn as ${whole} points`);
  await page.focus('#trace');
  for (let i = 0; i < 40; i++) await page.keyboard.press('+');
  await page.waitForFunction(() => document.getElementById('trace').dataset.everySample === 'true');
  const [lo, hi] = await page.evaluate(() => [Number(document.getElementById('trace').dataset.xmin), Number(document.getElementById('trace').dataset.xmax)]);
  assert.ok(hi - lo < 1, `zoomed to ${lo}..${hi} s`);
  await page.locator('#trace').screenshot({ path: `${OUTPUT}long-file-trace-zoomed.png` });
  await page.keyboard.press('Home');
  await page.waitForFunction(() => document.getElementById('trace').dataset.everySample === 'false');
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: `${OUTPUT}long-file-done.png` });
  // Its exports: the worker kept no trajectory, so it tracks the file again as it writes the CSV.
  const csv = await downloaded(page, '#download-trajectory');
  assert.equal(csv.name, 'hour-trajectory.csv');
  const text = csv.bytes.toString('utf8');
  const lines = text.trimEnd().split('\n');
  assert.match(lines[0], /^time \(s\),x \(m\),y \(m\),z \(m\)/);
  assert.equal(lines.length, 1 + 720_000, 'a row per sample');
  assert.ok(lines.at(-1).split(',').every((v) => Number.isFinite(Number(v))), lines.at(-1));
  const stepRows = (await downloaded(page, '#download-steps')).bytes.toString('utf8').trimEnd().split('\n').length - 1;
  assert.equal(stepRows, steps + 1, 'a row per footfall');

  // Again, cancelled half-way: the page keeps the last result and processes the next file.
  await page.setInputFiles('#file-input', hourAgain, { timeout: 120000 });
  await page.waitForFunction(() => document.getElementById('progress').value > 0.1, null, { timeout: 30000 });
  await page.click('#cancel');
  await page.waitForFunction(() => /Cancelled/.test(document.getElementById('status').textContent));
  assert.ok(await page.isHidden('#progress-box'));
  await page.evaluate(() => { delete document.body.dataset.state; });
  await page.click('#demo-button');
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  assert.match(await page.textContent('#status'), /short_walk/);
  assert.deepEqual(problems, []);
  await context.close();
});

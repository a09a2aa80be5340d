// Several recordings side by side: open two at once, see them on one top view and in one table, switch, remove.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { start, openPage, OUTPUT, showTab } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

test('two recordings opened together are compared on one view and one table', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url, { acceptDownloads: true });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  // A simulated walk's recording as the second file.
  await showTab(page, 'simulate');
  await page.click('#sim-run');
  await page.waitForFunction(() => document.getElementById('sim-download-recording').disabled === false, null, { timeout: 60000 });
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#sim-download-recording')]);
  const sim = readFileSync(await dl.path());
  const demo = readFileSync(new URL('../../www/demo/short_walk.csv', import.meta.url));
  await page.evaluate(() => { delete document.body.dataset.state; });
  await page.setInputFiles('#file-input', [
    { name: 'walk-a.csv', mimeType: 'text/csv', buffer: demo },
    { name: 'walk-b.csv', mimeType: 'text/csv', buffer: sim },
  ]);
  await page.waitForFunction(() => /walk-b\.csv: [\d,]+ samples/.test(document.getElementById('status').textContent), null, { timeout: 60000 });
  // Two files opened together: the Compare tab opens, its table first.
  await page.waitForSelector('body[data-tab="compare"]');
  assert.match(page.url(), /#compare$/);
  // The demo loaded at start, then both files: three rows, the last opened on show, two drawn beside it.
  const rows = await page.$$eval('#recordings-body tr', (trs) => trs.map((t) => t.textContent));
  assert.equal(rows.length, 3, rows.join(' | '));
  assert.match(rows[2], /walk-b\.csv/);
  assert.equal(await page.getAttribute('#trajectory', 'data-overlays'), '2');
  // The simulated recording carries ultrasound: its IMU/US path is drawn too, with a toggle.
  assert.equal(await page.getAttribute('#trajectory', 'data-imu-us'), 'drawn');
  assert.match(await page.textContent('#summary'), /Ultrasound\s*\d+ of 25 steps/);
  await page.uncheck('#show-imu-us');
  assert.equal(await page.getAttribute('#trajectory', 'data-imu-us'), 'none');
  await page.check('#show-imu-us');
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: `${OUTPUT}compare.png` });
  await page.locator('#recordings').screenshot({ path: `${OUTPUT}compare-table.png` });
  // Hide one, then show walk-a's details.
  await page.locator('#recordings-body tr', { hasText: 'short_walk' }).locator('input[type=checkbox]').uncheck();
  assert.equal(await page.getAttribute('#trajectory', 'data-overlays'), '1');
  await page.evaluate(() => { delete document.body.dataset.state; });
  await page.click('#recordings-body button.link:text("walk-a.csv")');
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  assert.match(await page.textContent('#status'), /walk-a\.csv/);
  assert.match(await page.textContent('#recordings-body tr.current'), /walk-a\.csv/);
  assert.ok(await page.isHidden('#us-legend'), 'the demo has no ultrasound');
  // Remove walk-b from the comparison.
  await page.locator('#recordings-body tr', { hasText: 'walk-b.csv' }).locator('button', { hasText: 'Remove' }).click();
  assert.equal((await page.$$('#recordings-body tr')).length, 2);
  assert.equal(await page.getAttribute('#trajectory', 'data-overlays'), '0');
  assert.deepEqual(problems, []);
  await context.close();
});

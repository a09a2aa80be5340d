// Exports a person takes away: trajectory and step CSVs with units, GeoJSON, a picture, and a recording that
// opens again on the page.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, OUTPUT, showTab, downloaded } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

test('each export downloads in its format, and an exported recording opens again', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url, { acceptDownloads: true });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  const steps = Number(/Steps\s*(\d+)/.exec(await page.textContent('#summary'))[1]);

  const traj = await downloaded(page, '#download-trajectory');
  assert.match(traj.name, /-trajectory\.csv$/);
  const rows = traj.bytes.toString('utf8').trim().split('\n');
  assert.match(rows[0], /^time \(s\),x \(m\),y \(m\),z \(m\),vx \(m\/s\)/);
  assert.ok(rows.length > 1000 && rows.slice(1).every((r) => r.split(',').length === rows[0].split(',').length));

  const st = await downloaded(page, '#download-steps');
  const stepRows = st.bytes.toString('utf8').trim().split('\n');
  assert.match(stepRows[0], /length \(m\)/);
  assert.equal(stepRows.length - 1, steps + 1); // the standing start is step 0

  const geo = await downloaded(page, '#download-geojson');
  assert.match(geo.name, /\.geojson$/);
  const fc = JSON.parse(geo.bytes.toString('utf8'));
  assert.equal(fc.type, 'FeatureCollection');
  assert.match(fc.footpath_frame, /metres/);
  assert.equal(fc.features[0].geometry.type, 'LineString');
  assert.equal(fc.features.filter((f) => f.geometry.type === 'Point').length, steps + 1);

  const png = await downloaded(page, '#download-png');
  assert.deepEqual([...png.bytes.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  assert.ok(png.bytes.length > 5000, `${png.bytes.length} bytes`);

  // A simulated walk's recording, downloaded and opened again as a file.
  await showTab(page, 'simulate');
  await page.click('#sim-run');
  await page.waitForFunction(() => document.getElementById('sim-download-recording').disabled === false, null, { timeout: 60000 });
  const rec = await downloaded(page, '#sim-download-recording');
  await page.evaluate(() => { delete document.body.dataset.state; });
  await page.setInputFiles('#file-input', { name: rec.name, mimeType: 'text/csv', buffer: rec.bytes });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  // A recording opened from the Simulate tab is shown on Track.
  assert.equal(await page.getAttribute('body', 'data-tab'), 'track');
  assert.match(await page.textContent('#status'), new RegExp(rec.name.replace('.', '\\.')));
  const again = Number(/Steps\s*(\d+)/.exec(await page.textContent('#summary'))[1]);
  assert.ok(again >= 20, `${again} steps in the re-opened simulated walk`);
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: `${OUTPUT}export-reimport.png` });
  assert.deepEqual(problems, []);
  await context.close();
});

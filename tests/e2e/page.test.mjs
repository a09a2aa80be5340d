// What a person does on the page: see the demo, open files, fix the column map, meet bad input.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, OUTPUT, inkedPixels, showTab } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const processed = (page) => page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });

test('the page opens with the demo walk processed and drawn', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  const summary = await page.textContent('#summary');
  // Reported, not asserted (timings belong to benchmarks): navigation start to the demo's trajectory drawn.
  console.log(`first trajectory on screen ${await page.getAttribute('body', 'data-first-shown-ms')} ms after navigation start`);
  const steps = Number(/Steps\s*(\d+)/.exec(summary)[1]);
  // About 16 strides round a 23 m loop, plus the partial first and last ones.
  assert.ok(steps >= 15 && steps <= 22, `demo steps ${steps}`);
  assert.match(summary, /Loop misclosure/);
  // The trajectory canvas is not blank: count non-background pixels.
  const inked = await inkedPixels(page, 'trajectory');
  assert.ok(inked > 2000, `trajectory canvas has ${inked} drawn pixels`);
  // The grid lines are labelled in metres on both axes.
  const grid = JSON.parse(await page.getAttribute('#trajectory', 'data-grid-labels'));
  assert.ok(grid.x.length >= 3 && grid.y.length >= 3, `grid labels ${JSON.stringify(grid)}`);
  assert.ok(grid.x.every((v) => Number.isFinite(Number(v))), `x labels ${grid.x}`);
  // Height against distance: over the whole walk, from 0 m.
  const h = await page.evaluate(() => [Number(document.getElementById('height').dataset.xmin), Number(document.getElementById('height').dataset.xmax)]);
  assert.ok(h[0] === 0 && h[1] > 20, `height plot over ${h[0]}..${h[1]} m`);
  // With the filter's own 95 % band of the height, its two edges in the legend.
  const legend = await page.evaluate(() => [...document.querySelectorAll('#height .u-series .u-label')].map((e) => e.textContent));
  assert.ok(legend.includes('filter 95 %, lower') && legend.includes('filter 95 %, upper'), `height legend: ${legend}`);
  // The ZUPT's NIS over the walk's time, on a log axis, with the χ² 95 % line.
  const nis = await page.evaluate(() => ({
    labels: [...document.querySelectorAll('#nis .u-series .u-label')].map((e) => e.textContent),
    x: [Number(document.getElementById('nis').dataset.xmin), Number(document.getElementById('nis').dataset.xmax)],
  }));
  assert.ok(nis.labels.includes('ZUPT NIS') && nis.labels.includes('χ² 95 % (7.81)'), `NIS legend: ${nis.labels}`);
  assert.ok(nis.x[0] >= 0 && nis.x[1] > 30, `NIS plot over ${nis.x[0]}..${nis.x[1]} s`);
  await page.screenshot({ path: `${OUTPUT}demo.png`, fullPage: true });
  // The trace can show the angular rate instead of the detector statistic.
  const trace = () => page.evaluate(() => document.querySelector('#trace canvas').toDataURL());
  const before = await trace();
  await page.selectOption('#trace-signal', 'gyro');
  await page.waitForFunction((b) => document.querySelector('#trace canvas').toDataURL() !== b, before);
  await page.locator('#trace').screenshot({ path: `${OUTPUT}trace-gyro.png` });
  // Zoom and pan (uPlot): drag across a third of the plot, then the arrow keys, the wheel, and Home.
  const range = () => page.evaluate(() => [Number(document.getElementById('trace').dataset.xmin), Number(document.getElementById('trace').dataset.xmax)]);
  const [full0, full1] = await range();
  const box = await page.locator('#trace .u-over').boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.6, box.y + box.height / 2, { steps: 5 });
  await page.mouse.up();
  const [z0, z1] = await range();
  assert.ok(z1 - z0 < 0.45 * (full1 - full0) && z0 > full0, `zoomed to ${z0}..${z1} of ${full0}..${full1}`);
  await page.locator('#trace').screenshot({ path: `${OUTPUT}trace-zoomed.png` });
  await page.focus('#trace');
  await page.keyboard.press('ArrowRight');
  const [p0, p1] = await range();
  assert.ok(p0 > z0 && Math.abs((p1 - p0) - (z1 - z0)) < 1e-6, 'the arrow key pans');
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, -200);
  const [w0, w1] = await range();
  assert.ok(w1 - w0 < p1 - p0, 'the wheel zooms in');
  await page.keyboard.press('Home');
  assert.deepEqual(await range(), [full0, full1]);
  // The top view zooms at the cursor, pans by dragging, and fits again on double-click.
  const top = () => page.evaluate(() => ({ ...document.getElementById('trajectory').dataset }));
  const fit = await top();
  await page.locator('#trajectory').scrollIntoViewIfNeeded();
  const tb = await page.locator('#trajectory').boundingBox();
  await page.mouse.move(tb.x + tb.width * 0.3, tb.y + tb.height * 0.4);
  await page.mouse.wheel(0, -300);
  await page.waitForFunction((s) => document.getElementById('trajectory').dataset.scale !== s, fit.scale);
  const zoomed = await top();
  assert.ok(Number(zoomed.scale) > 1.2 * Number(fit.scale), `zoomed ${fit.scale} -> ${zoomed.scale}`);
  await page.mouse.down();
  await page.mouse.move(tb.x + tb.width * 0.5, tb.y + tb.height * 0.5, { steps: 4 });
  await page.mouse.up();
  assert.notEqual((await top()).centre, zoomed.centre);
  await page.locator('#trajectory').screenshot({ path: `${OUTPUT}trajectory-zoomed.png` });
  await page.dblclick('#trajectory');
  assert.equal((await top()).scale, fit.scale);
  assert.deepEqual(problems, []);
  await context.close();
});

test('dark mode renders the demo too', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url, { colorScheme: 'dark' });
  await processed(page);
  await page.screenshot({ path: `${OUTPUT}demo-dark.png`, fullPage: true });
  assert.deepEqual(problems, []);
  await context.close();
});

function syntheticCsv(header) {
  // 4 s at 100 Hz at rest, then the rows stop: enough to track (a stationary foot).
  const rows = [header];
  for (let i = 0; i < 400; i++) rows.push(`${i * 0.01},0.01,0.02,0.03,0,0,1`);
  return rows.join('\n') + '\n';
}

test('a SensorConnect file without units opens with the units read off its data, said on the page', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.setInputFiles('#file-input', new URL('../fixtures/formats/sensorconnect.csv', import.meta.url).pathname);
  await processed(page);
  assert.equal(await page.$('#columns-dialog[open]'), null);
  const notes = await page.$$eval('#warnings li.note', (li) => li.map((e) => e.textContent));
  assert.ok(notes.some((n) => /gyroscope .*read as rad\/s: \|ω\| reaches 7\.8/.test(n)), `notes: ${notes}`);
  assert.ok(notes.some((n) => /accelerometer .*read as g/.test(n)), `notes: ${notes}`);
  await page.screenshot({ path: `${OUTPUT}inferred-units-notes.png` });
  // The guess is one click from changing: the column dialog opens with it.
  await page.click('#columns-button');
  await page.waitForSelector('#columns-dialog[open]');
  assert.equal(await page.inputValue('#gyro-unit'), 'rad/s');
  assert.equal(await page.inputValue('#accel-unit'), 'g');
  await page.screenshot({ path: `${OUTPUT}inferred-units.png` });
  assert.equal(await page.inputValue('#time-unit'), 's');
  await page.click('#columns-dialog button[value=cancel]');
  assert.deepEqual(problems, []);
  await context.close();
});

test("a phone app's accelerometer and gyroscope files, dropped together, open as one walk", async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await page.evaluate(() => { document.body.dataset.state = ''; });
  const dir = new URL('../fixtures/formats/sensor-logger/', import.meta.url).pathname;
  await page.setInputFiles('#file-input', [`${dir}TotalAcceleration.csv`, `${dir}Gyroscope.csv`]);
  await processed(page);
  assert.match(await page.textContent('#status'), /TotalAcceleration\.csv: 999 samples/);
  const notes = await page.$$eval('#warnings li.note', (li) => li.map((e) => e.textContent));
  assert.ok(notes.some((n) => /interpolated onto the accelerometer's clock/.test(n)), `notes: ${notes}`);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a file without units asks for the column map, then processes', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.setInputFiles('#file-input', {
    name: 'no-units.csv', mimeType: 'text/csv', buffer: Buffer.from(syntheticCsv('t_s,gx,gy,gz,ax,ay,az')),
  });
  await page.waitForSelector('#columns-dialog[open]');
  assert.match(await page.textContent('#columns-reason'), /time column|no unit/);
  await page.selectOption('#time-column', 't_s');
  await page.selectOption('#ax', 'ax'); await page.selectOption('#ay', 'ay'); await page.selectOption('#az', 'az');
  await page.selectOption('#gx', 'gx'); await page.selectOption('#gy', 'gy'); await page.selectOption('#gz', 'gz');
  await page.selectOption('#accel-unit', 'g'); await page.selectOption('#gyro-unit', 'deg/s');
  await page.screenshot({ path: `${OUTPUT}columns-dialog.png` });
  await page.click('#columns-ok');
  await processed(page);
  assert.match(await page.textContent('#status'), /no-units\.csv: 400 samples/);
  // The next file with the same columns opens with the confirmed map, without the dialog.
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.setInputFiles('#file-input', {
    name: 'no-units-2.csv', mimeType: 'text/csv', buffer: Buffer.from(syntheticCsv('t_s,gx,gy,gz,ax,ay,az')),
  });
  await processed(page);
  assert.equal(await page.$('#columns-dialog[open]'), null);
  assert.match(await page.textContent('#status'), /no-units-2\.csv: 400 samples.*column map you confirmed/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a broken file gives an error naming the line and column, and the page keeps working', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  const bad = syntheticCsv('Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)')
    .replace('\n0.05,0.01', '\n0.05,abc');
  await page.setInputFiles('#file-input', { name: 'broken.csv', mimeType: 'text/csv', buffer: Buffer.from(bad) });
  await page.waitForSelector('#status.error');
  assert.match(await page.textContent('#status'), /broken\.csv:7:2: .*expected a number, found `abc`/);
  await page.screenshot({ path: `${OUTPUT}error.png` });
  // Still usable: the demo button works afterwards.
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.click('#demo-button');
  await processed(page);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a file read with a wrong unit is processed with a warning that the path is implausible', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  // The demo with its accelerometer X 30 times too large.
  const { readFileSync } = await import('node:fs');
  const [head, ...rows] = readFileSync(new URL('../../www/demo/short_walk.csv', import.meta.url), 'utf8').trim().split('\n');
  const text = [head, ...rows.map((line) => {
    const f = line.split(',');
    f[4] = String(Number(f[4]) * 30);
    return f.join(',');
  })].join('\n');
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.setInputFiles('#file-input', { name: 'wrong-unit.csv', mimeType: 'text/csv', buffer: Buffer.from(text) });
  await processed(page);
  assert.match(await page.textContent('#warnings'), /the tracked path is implausible: .* m\/s on average/);
  await page.screenshot({ path: `${OUTPUT}implausible.png` });
  assert.deepEqual(problems, []);
  await context.close();
});

test('simulating a scene draws truth, estimate and the per-step errors; a bad seed is refused', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await showTab(page, 'simulate');
  await page.selectOption('#sim-scene', 'type2-rooms');
  await page.fill('#sim-seed', '2');
  await page.click('#sim-run');
  await page.waitForSelector('body[data-sim="done"]', { timeout: 30000 });
  assert.match(await page.textContent('#sim-status'), /type2-rooms, seed 2: (\d+) of \1 true steps/);
  const summary = await page.textContent('#sim-summary');
  const walked = Number(/Walked \(truth\)\s*([\d.]+) m/.exec(summary)[1]);
  assert.ok(walked > 45 && walked < 65, `walked ${walked} m`);
  assert.match(summary, /Largest landmark error \(Table 3\)\s*0\.\d+ m/);
  for (const id of ['sim-map', 'sim-abs', 'sim-pct']) {
    const inked = await inkedPixels(page, id);
    assert.ok(inked > 500, `${id} has ${inked} drawn pixels`);
  }
  await page.locator('#simulate').screenshot({ path: `${OUTPUT}simulate.png` });
  // IUP: the particle filter's result, with no estimate through a wall; the scrubber shows each step's cloud.
  assert.match(summary, /IUP estimates through a wall\s*0 \(outside the plan: 0\)/);
  assert.equal(await page.isVisible('#sim-scrubber'), true);
  const last = Number(await page.getAttribute('#sim-step', 'max'));
  assert.ok(last > 30, `${last} filter steps`);
  await page.locator('#sim-step').fill('3');
  assert.match(await page.textContent('#sim-step-info'), /^step 3 of \d+: \d+ particles, spread \d+\.\d\d m/);
  await page.locator('#sim-step').fill('0');
  assert.match(await page.textContent('#sim-step-info'), /^start: 1000 particles/);
  await page.click('#sim-play');
  await page.waitForFunction(() => Number(document.getElementById('sim-step').value) >= 2, null, { timeout: 5000 });
  await page.click('#sim-play');
  await page.locator('#sim-step').fill('12');
  await page.locator('#simulate').screenshot({ path: `${OUTPUT}simulate-iup.png` });
  // The recording downloads in the Footpath format.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#sim-download-recording')]);
  assert.equal(download.suggestedFilename(), 'type2-rooms-seed2.csv');
  // The seed board errs at the paper's level: Type 1's cumulative error is metres, not decimetres (Table 1).
  await page.selectOption('#sim-scene', 'type1-gait-lab');
  await page.selectOption('#sim-imu', 'seed-board');
  await page.fill('#sim-seed', '1');
  await page.evaluate(() => { document.body.dataset.sim = ''; });
  await page.click('#sim-run');
  await page.waitForSelector('body[data-sim="done"]', { timeout: 30000 });
  const board = await page.textContent('#sim-summary');
  const cumulative = Number(/Cumulative error \(Table 1\)\s*([\d.]+) m/.exec(board)[1]);
  assert.ok(cumulative > 10 && cumulative < 25, `seed-board Type 1 cumulative error ${cumulative} m`);
  await page.locator('#simulate').screenshot({ path: `${OUTPUT}simulate-seed-board.png` });
  await page.fill('#sim-seed', '-3');
  await page.click('#sim-run');
  await page.waitForSelector('#sim-status.error');
  assert.match(await page.textContent('#sim-status'), /whole number/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('calibrating from a session shows the poses and turns, and the calibration is kept for processing', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await showTab(page, 'calibrate');
  await page.click('#cal-simulated');
  await page.waitForSelector('body[data-calibration="done"]', { timeout: 30000 });
  assert.match(await page.textContent('#cal-status'), /24 static poses \(\d+ distinct orientations\) and 23 turns found; 2 IMUs calibrated/);
  // Every pose ends within 0.1 % of g, every turn's gravity prediction improves.
  const afters = await page.$$eval('#cal-poses tbody tr td:last-child', (tds) => tds.map((t) => parseFloat(t.textContent)));
  assert.equal(afters.length, 24);
  assert.ok(afters.every((v) => Math.abs(v) <= 0.1), `pose errors after: ${afters}`);
  const turns = await page.$$eval('#cal-rotations tbody tr', (rows) => rows.map((r) => [...r.children].map((c) => c.textContent)));
  assert.ok(turns.every((r) => parseFloat(r[4]) < parseFloat(r[3])), JSON.stringify(turns));
  await page.locator('#calibrate').screenshot({ path: `${OUTPUT}calibrate.png` });
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#cal-download')]);
  assert.equal(download.suggestedFilename(), 'calibration.json');
  await page.click('#cal-use');
  assert.match(await page.textContent('#calibration-state'), /Calibration in use: footpath simulator, \d{4}-\d\d-\d\d/);
  // Kept across a reload, and used for the next recording.
  await page.reload();
  await processed(page);
  assert.match(await page.textContent('#calibration-state'), /Calibration in use/);
  assert.match(await page.textContent('#status'), /with the stored calibration/);
  await page.click('#forget-calibration');
  assert.match(await page.textContent('#calibration-state'), /No calibration in use/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a session that is not one gives a clear reason', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await showTab(page, 'calibrate');
  const rows = ['Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)'];
  for (let i = 0; i < 2000; i++) rows.push(`${i * 0.01},0.1,0.2,0.1,0.01,0.02,1`);
  await page.setInputFiles('#cal-file', { name: 'flat.csv', mimeType: 'text/csv', buffer: Buffer.from(rows.join('\n')) });
  await page.waitForSelector('#cal-status.error');
  assert.match(await page.textContent('#cal-status'), /flat\.csv: .*found 1 distinct static orientations, need at least 6/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a session in raw counts calibrates on the Calibrate tab, and a walk in counts tracks with it only', async () => {
  const { default: footpath } = await import('../node/wasm-package.mjs');
  // The simulated session, written as the board's ADC counts (256 per g, 14.375 per deg/s, with offsets).
  const session = footpath.simulateCalibrationSession(2);
  const si = session.toFootpathCsv();
  session.free();
  const lines = si.split('\n');
  const header = lines.findIndex((l) => l.startsWith('time (s)'));
  const g = 9.80665, dps = Math.PI / 180;
  const counts = [
    '# raw_counts: accel, gyro',
    lines[header].replace(/\((m\/s\^2|rad\/s)\)/g, '(counts)'),
    ...lines.slice(header + 1).filter((l) => l).map((l) => l.split(',').map((v, k) => {
      if (k === 0) return v;
      const axis = (k - 1) % 6;
      return String(Math.round(axis < 3 ? (Number(v) * 256) / g + 10 : Number(v) / dps * 14.375 - 20));
    }).join(',')),
  ].join('\n');
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  // A walk in counts without a calibration: refused, saying how to make one.
  await page.evaluate(() => { delete document.body.dataset.state; });
  await page.setInputFiles('#file-input', { name: 'counts-walk.csv', mimeType: 'text/csv', buffer: Buffer.from(counts) });
  await page.waitForFunction(() => document.getElementById('status').classList.contains('error'), null, { timeout: 30000 });
  assert.match(await page.textContent('#status'), /in counts .*Calibrate, then Use for processing/);
  // The session on the Calibrate tab: the scale found, in the notes.
  await showTab(page, 'calibrate');
  await page.setInputFiles('#cal-file', { name: 'counts-session.csv', mimeType: 'text/csv', buffer: Buffer.from(counts) });
  await page.waitForSelector('body[data-calibration="done"]', { timeout: 60000 });
  const notes = await page.textContent('#cal-notes');
  assert.match(notes, /1 g reads about 2\d\d\.\d counts/);
  assert.match(notes, /1 deg\/s reads about 1[34]\.\d\d counts/);
  await page.click('#cal-use');
  // Now the walk in counts tracks, with the calibration.
  await page.evaluate(() => { delete document.body.dataset.state; });
  await page.setInputFiles('#file-input', { name: 'counts-walk.csv', mimeType: 'text/csv', buffer: Buffer.from(counts) });
  await processed(page);
  assert.match(await page.textContent('#status'), /counts-walk\.csv: [\d,]+ samples processed, with the stored calibration/);
  assert.equal(await page.getAttribute('body', 'data-tab'), 'track');
  await page.click('#forget-calibration');
  assert.deepEqual(problems, []);
  await context.close();
});

// Each recording format in ../shared/data opened on the page the way a person would: self-describing files
// directly (gdins with its units read off the data), the others through the column dialog (the choices from docs/column-maps/). Skips, saying so, when
// ../shared/data is absent.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { start, openPage, OUTPUT } from './helpers.mjs';

const DATA = new URL('../../../shared/data/', import.meta.url).pathname;
const have = existsSync(DATA);
const map = (name) => JSON.parse(readFileSync(new URL(`../../docs/column-maps/${name}`, import.meta.url), 'utf8'));

// file, the column map to pick in the dialog (null: opens directly), what the status must say.
const CASES = [
  ['xio-gait-tracking/long_walk.csv', null, /long_walk\.csv: [\d,]+ samples/],
  // Its header has no units: they are read off the data, and the page lists what it read.
  ['gdins-footprints/SensorConnectData_32.csv', null, /SensorConnectData_32\.csv: [\d,]+ samples/],
  ['gaitmap-example/imu_sample.csv', map('gaitmap-left.json'), /imu_sample\.csv: [\d,]+ samples/],
  ['imucal-ferraris/example_ferraris_session.csv', map('imucal-ferraris.json'), /example_ferraris_session\.csv: [\d,]+ samples/],
];

let env;
before(async () => { if (have) env = await start(); });
after(async () => { if (env) { await env.browser.close(); env.server.close(); } });

async function pickColumns(page, m) {
  await page.waitForSelector('#columns-dialog[open]', { timeout: 30000 });
  if (m.time.sample_rate_hz) {
    await page.selectOption('#time-source', 'rate');
    await page.fill('#rate', String(m.time.sample_rate_hz));
  } else {
    await page.selectOption('#time-source', 'column');
    await page.selectOption('#time-column', m.time.column);
    await page.selectOption('#time-unit', m.time.unit);
  }
  const imu = m.imus[0];
  for (const [i, a] of ['x', 'y', 'z'].entries()) {
    await page.selectOption(`#a${a}`, imu.accel[i]);
    await page.selectOption(`#g${a}`, imu.gyro[i]);
  }
  await page.selectOption('#accel-unit', imu.accel_unit);
  await page.selectOption('#gyro-unit', imu.gyro_unit);
}

for (const [file, m, status] of CASES) {
  test(`${file} opens on the page${m ? ' through the column dialog' : ''}`, { skip: have ? false : `${DATA} is absent` }, async () => {
    const { page, problems, context } = await openPage(env.browser, env.url);
    await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
    await page.evaluate(() => { delete document.body.dataset.state; });
    const name = file.split('/').pop();
    await page.setInputFiles('#file-input', { name, mimeType: 'text/csv', buffer: readFileSync(DATA + file) });
    if (m) {
      await pickColumns(page, m);
      if (name === 'imu_sample.csv') await page.locator('#columns-dialog').screenshot({ path: `${OUTPUT}columns-gaitmap.png` });
      await page.click('#columns-ok');
    }
    await page.waitForSelector('body[data-state="processed"]', { timeout: 60000 });
    assert.match(await page.textContent('#status'), status);
    if (name.startsWith('SensorConnect')) {
      const notes = await page.$$eval('#warnings li.note', (li) => li.map((e) => e.textContent));
      assert.ok(notes.some((n) => /read as rad\/s/.test(n)) && notes.some((n) => /read as g\b/.test(n)), `notes: ${notes}`);
    }
    const steps = Number(/Steps\s*(\d+)/.exec(await page.textContent('#summary'))[1]);
    assert.ok(Number.isFinite(steps));
    console.log(`${file}: ${steps} steps; ${(await page.textContent('#status')).trim()}`);
    await page.screenshot({ path: `${OUTPUT}dataset-${name.replace(/\.csv$/, '')}.png` });
    assert.deepEqual(problems, []);
    await context.close();
  });
}

test('gdins walk 32 with its measured footprints: the errors per step and the footprints on the top view', { skip: have ? false : `${DATA} is absent` }, async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  await page.evaluate(() => { delete document.body.dataset.state; });
  const dir = `${DATA}gdins-footprints/`;
  await page.setInputFiles('#file-input', { name: 'SensorConnectData_32.csv', mimeType: 'text/csv', buffer: readFileSync(`${dir}SensorConnectData_32.csv`) });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 60000 });
  // A file without stride indices is refused by name, and the page keeps working.
  await page.setInputFiles('#truth-file', { name: 'SensorConnectData_32_gcp.csv', mimeType: 'text/csv', buffer: readFileSync(`${dir}SensorConnectData_32_gcp.csv`) });
  await page.waitForFunction(() => /Could not compare with SensorConnectData_32_gcp\.csv: .*no column `strideIndex`/.test(document.getElementById('status').textContent));
  // Both gdins files: the stride indices, and the measured floor positions.
  const truthFile = 'SensorConnectData_32_strideIndex_timestamp_gcpX_gcpY.csv';
  await page.setInputFiles('#truth-file', [truthFile, 'SensorConnectData_32_gcp.csv'].map((name) => ({ name, mimeType: 'text/csv', buffer: readFileSync(dir + name) })));
  await page.waitForSelector('#truth:not([hidden])', { timeout: 30000 });
  assert.match(await page.textContent('#status'), /SensorConnectData_32\.csv against .*: mean error per step 0\.\d+ m/);
  const footprints = readFileSync(dir + truthFile, 'utf8').trim().split('\n').length - 1;
  assert.equal(await page.getAttribute('#trajectory', 'data-truth'), String(footprints));
  const mean = Number(await page.getAttribute('#truth', 'data-mean'));
  // The same figure as `cargo test --test datasets` (gdins 32 with the defaults: 0.266 m), within the reporting
  // tolerance.
  assert.ok(mean > 0.15 && mean < 0.35, `mean per-step error ${mean} m`);
  assert.match(await page.textContent('#truth-summary'), /Cumulative error \(Table 1\)/);
  // The error budget: gdins 32's strides come out short, and the footprints' lengths would remove most error.
  const summary = await page.textContent('#truth-summary');
  assert.match(summary, /Stride length error\s*[\d.]+ cm short/);
  const withLengths = Number(summary.match(/true stride lengths\s*([\d.]+) m/)[1]);
  assert.ok(withLengths < mean, `with the true lengths ${withLengths} m, as estimated ${mean} m`);
  console.log(`gdins 32 against its footprints on the page: mean per-step error ${mean} m`);
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: `${OUTPUT}dataset-gdins32-truth.png`, fullPage: false });
  await page.locator('#truth').screenshot({ path: `${OUTPUT}dataset-gdins32-errors.png` });
  assert.deepEqual(problems, []);
  await context.close();
});

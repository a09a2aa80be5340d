// The experiment file: save the piece of work on show (recording, column map, settings, calibration, floor plan,
// results) and reopen it in a fresh browser; a changed, broken or foreign file is reported by name.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { start, openPage, OUTPUT, showTab } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const processed = (page) => page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
const openExperiment = (page, name, doc) => page.setInputFiles('#experiment-open', {
  name, mimeType: 'application/json', buffer: Buffer.from(typeof doc === 'string' ? doc : JSON.stringify(doc)),
});
const status = (page) => page.textContent('#status');

test('save an experiment with a plan and an IUP run, and reopen it in a fresh browser', async () => {
  const first = await openPage(env.browser, env.url, { acceptDownloads: true });
  await processed(first.page);
  // The paper's detector, so the file carries settings that are not the defaults.
  await first.page.click('#settings-all summary');
  await first.page.selectOption('#set-stance-detector', 'paper');
  await first.page.evaluate(() => { delete document.body.dataset.state; });
  await first.page.click('#settings-apply');
  await processed(first.page);
  await showTab(first.page, 'plan');
  await first.page.click('#map-demo');
  await first.page.waitForFunction(() => document.getElementById('map-canvas').dataset.walls === '9');
  await first.page.click('#map-iup');
  await first.page.waitForFunction(() => document.getElementById('map-canvas').dataset.iup);
  const [download] = await Promise.all([first.page.waitForEvent('download'), first.page.click('#download-experiment')]);
  assert.equal(download.suggestedFilename(), 'short_walk.experiment.json');
  const doc = JSON.parse(readFileSync(await download.path(), 'utf8'));
  assert.equal(doc.format, 'footpath-experiment');
  assert.equal(doc.version, 1);
  assert.equal(doc.recording.name, 'short_walk.csv (demo: x-io, MIT)');
  assert.equal(doc.recording.text, readFileSync(new URL('../../www/demo/short_walk.csv', import.meta.url), 'utf8'));
  assert.match(doc.recording.sha256, /^[0-9a-f]{64}$/);
  assert.equal(doc.settings.stance.detector, 'paper');
  assert.equal(doc.map.walls.length, 9);
  assert.ok(doc.results.imu.steps > 10 && doc.results.iup.steps === doc.results.imu.steps, JSON.stringify(doc.results));
  assert.deepEqual(doc.results.iup.map_violations, [0, 0]);
  assert.match(await status(first.page), /Saved the experiment: .*\(embedded\), settings, floor plan, and results/);
  assert.deepEqual(first.problems, []);
  await first.context.close();

  // A fresh browser (no stored settings): the file brings back the settings, the plan, the walk and the IUP run.
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await openExperiment(page, 'short_walk.experiment.json', doc);
  await page.waitForSelector('body[data-experiment]', { timeout: 30000 });
  assert.match(await status(page), /Reopened short_walk\.experiment\.json: .* with its settings, floor plan and IUP run\. The results match the saved ones\./);
  assert.equal(await page.getAttribute('body', 'data-experiment'), 'matches');
  await page.click('#settings-all summary');
  assert.equal(await page.inputValue('#set-stance-detector'), 'paper');
  assert.equal(await page.getAttribute('#map-canvas', 'data-iup'), String(doc.results.iup.steps));
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: `${OUTPUT}experiment-reopened.png` });

  // Results that do not match (a file edited, or another version) are listed, not hidden.
  const edited = structuredClone(doc);
  edited.results.imu.distance_m += 1;
  await page.evaluate(() => { delete document.body.dataset.experiment; });
  await openExperiment(page, 'edited.experiment.json', edited);
  await page.waitForSelector('body[data-experiment="differs"]', { timeout: 30000 });
  assert.match(await status(page), /differ from the saved ones .*imu\.distance_m: saved [\d.]+, now [\d.]+/);

  // A recording too large to embed is referenced: the page asks for it, and checks its SHA-256.
  const referenced = structuredClone(doc);
  delete referenced.recording.text;
  await page.evaluate(() => { delete document.body.dataset.experiment; });
  await openExperiment(page, 'big.experiment.json', referenced);
  await page.waitForFunction(() => /Now open short_walk\.csv \(demo: x-io, MIT\) \([\d,]+ bytes\) to finish/.test(document.getElementById('status').textContent));
  await page.setInputFiles('#file-input', { name: 'short_walk.csv', mimeType: 'text/csv', buffer: readFileSync(new URL('../../www/demo/short_walk.csv', import.meta.url)) });
  await page.waitForSelector('body[data-experiment="matches"]', { timeout: 30000 });

  // Broken and foreign files name the place.
  await openExperiment(page, 'broken.experiment.json', '{\n "format": "footpath-experiment",\n "version": 1,,\n}');
  await page.waitForFunction(() => document.getElementById('status').classList.contains('error') && /broken\.experiment\.json:3:\d+: not JSON/.test(document.getElementById('status').textContent));
  await openExperiment(page, 'settings.json', { stance: {} });
  await page.waitForFunction(() => /settings\.json: format: expected "footpath-experiment"/.test(document.getElementById('status').textContent));
  const badHash = structuredClone(doc);
  badHash.recording.sha256 = '0'.repeat(64);
  await openExperiment(page, 'tampered.experiment.json', badHash);
  await page.waitForFunction(() => /tampered\.experiment\.json: the recording's bytes do not match its SHA-256/.test(document.getElementById('status').textContent));
  const badSetting = structuredClone(doc);
  badSetting.settings.stance.gyro_max_dps = -5;
  await openExperiment(page, 'bad-setting.experiment.json', badSetting);
  await page.waitForFunction(() => /bad-setting\.experiment\.json: settings: .*stance\.gyro_max_dps/.test(document.getElementById('status').textContent));
  assert.deepEqual(problems, []);
  await context.close();
});

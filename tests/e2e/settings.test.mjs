// The Settings panel: change the detector and re-process, meet a bad value, reset, and keep settings across visits.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { start, openPage, OUTPUT } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const steps = async (page) => Number(/Steps\s*(\d+)/.exec(await page.textContent('#summary'))[1]);
const reprocessed = async (page, action) => {
  await page.evaluate(() => { delete document.body.dataset.state; });
  await action();
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
};

test('settings change the processing, bad values are named, and reset restores the defaults', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url, { acceptDownloads: true });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  const defaultSteps = await steps(page);
  const defaultSummary = await page.textContent('#summary');
  await page.click('#settings-all summary');
  await page.waitForSelector('#set-stance-detector');
  assert.match(await page.textContent('#settings-state'), /defaults/);
  // Labelled controls with their help line.
  assert.equal(await page.getAttribute('#set-ekf-zupt_velocity_var_m2ps2', 'aria-describedby'), 'set-ekf-zupt_velocity_var_m2ps2-help');

  // The paper's fixed-threshold detector on the demo walk.
  await page.selectOption('#set-stance-detector', 'paper');
  assert.match(await page.textContent('#settings-state'), /1 setting changed/);
  await reprocessed(page, () => page.click('#settings-apply'));
  await page.waitForFunction(() => /Applied/.test(document.getElementById('settings-status').textContent));
  const paperSteps = await steps(page);
  // The paper's detector finds other stance phases: the summary's figures move.
  assert.notEqual(await page.textContent('#summary'), defaultSummary);
  await page.locator('#settings').screenshot({ path: `${OUTPUT}settings-changed.png` });

  // A value the core refuses: the message names the setting, and nothing is re-processed.
  await page.fill('#set-stance-gyro_max_dps', '-5');
  await page.click('#settings-apply');
  await page.waitForFunction(() => document.getElementById('settings-status').classList.contains('error'));
  assert.match(await page.textContent('#settings-status'), /stance\.gyro_max_dps/);
  await page.fill('#set-stance-gyro_max_dps', 'twenty');
  await page.click('#settings-apply');
  await page.waitForFunction(() => /not a number/.test(document.getElementById('settings-status').textContent));
  assert.match(await page.textContent('#settings-status'), /stance\.gyro_max_dps: not a number/);

  // The settings file has every setting.
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#settings-download')]);
  const saved = JSON.parse(readFileSync(await dl.path(), 'utf8'));
  assert.equal(saved.stance.detector, 'paper');
  assert.equal(saved.ekf.zupt_velocity_var_m2ps2, 0.01);

  // Kept for the next visit.
  await page.reload();
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  assert.equal(await steps(page), paperSteps);
  await page.click('#settings-all summary');
  assert.equal(await page.inputValue('#set-stance-detector'), 'paper');

  await reprocessed(page, () => page.click('#settings-reset'));
  await page.waitForFunction(() => /Reset/.test(document.getElementById('settings-status').textContent));
  assert.equal(await steps(page), defaultSteps);
  assert.equal(await page.textContent('#summary'), defaultSummary);
  assert.equal(await page.inputValue('#set-stance-detector'), 'adaptive');
  assert.match(await page.textContent('#settings-state'), /defaults/);
  console.log(`demo steps: adaptive ${defaultSteps}, paper ${paperSteps}`);
  assert.deepEqual(problems, []);
  await context.close();
});

test('HDE is off by default; turned on it is counted, its learnt grid direction saves as null, a bad one is named, and the indoor preset turns it on', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url, { acceptDownloads: true });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  assert.doesNotMatch(await page.textContent('#summary'), /HDE/);
  await page.click('#settings-all summary');
  await page.waitForSelector('#set-ekf-hde_enabled');
  assert.equal(await page.isChecked('#set-ekf-hde_enabled'), false);
  // Learnt from the walk: an empty field, not the text "null".
  assert.equal(await page.inputValue('#set-ekf-hde_base_deg'), '');
  assert.match(await page.textContent('#set-ekf-hde_base_deg-help'), /Empty: learnt/);

  await page.check('#set-ekf-hde_enabled');
  assert.match(await page.textContent('#settings-state'), /1 setting changed/);
  await reprocessed(page, () => page.click('#settings-apply'));
  assert.match(await page.textContent('#summary'), /\d+ HDE/);
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#settings-download')]);
  const saved = JSON.parse(readFileSync(await dl.path(), 'utf8'));
  assert.equal(saved.ekf.hde_enabled, true);
  assert.equal(saved.ekf.hde_base_deg, null);

  // A grid direction given, then one that is not a number.
  await page.fill('#set-ekf-hde_base_deg', '12.5');
  assert.match(await page.textContent('#settings-state'), /2 settings changed/);
  await reprocessed(page, () => page.click('#settings-apply'));
  await page.fill('#set-ekf-hde_base_deg', 'north');
  await page.click('#settings-apply');
  await page.waitForFunction(() => /not a number/.test(document.getElementById('settings-status').textContent));
  assert.match(await page.textContent('#settings-status'), /ekf\.hde_base_deg: not a number/);
  await page.locator('#settings').screenshot({ path: `${OUTPUT}settings-hde.png` });

  await reprocessed(page, () => page.click('#settings-reset'));
  assert.equal(await page.inputValue('#set-ekf-hde_base_deg'), '');
  assert.doesNotMatch(await page.textContent('#summary'), /HDE/);

  // The indoor preset in one click: HDE on, nothing else changed.
  await reprocessed(page, () => page.click('#settings-indoors'));
  await page.waitForFunction(() => /indoor preset/.test(document.getElementById('settings-status').textContent));
  assert.equal(await page.isChecked('#set-ekf-hde_enabled'), true);
  assert.equal(await page.isChecked('#set-ekf-init_gyro_bias_from_rest'), true);
  assert.match(await page.textContent('#settings-state'), /^1 setting changed/);
  assert.match(await page.textContent('#summary'), /\d+ HDE/);
  assert.deepEqual(problems, []);
  await context.close();
});

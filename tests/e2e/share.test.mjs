// "Share this view": a link with the settings, the panel on screen and the simulated walk opens the same view in
// a browser that has never seen the page's storage.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, OUTPUT, showTab } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const processed = (page) => page.waitForSelector('body[data-state="processed"]', { timeout: 60000 });
const misclosure = (page) => page.$$eval('#summary dt', (dts) => dts.find((d) => d.textContent === 'Loop misclosure').nextElementSibling.textContent);

test('a shared link opens the same settings, tab and simulated walk elsewhere', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.click('#lab-strapdown');
  await processed(page);
  const shownHere = await misclosure(page);
  await showTab(page, 'simulate');
  await page.selectOption('#sim-scene', 'type2-rooms');
  await page.fill('#sim-seed', '7');
  await page.click('#sim-run');
  await page.waitForFunction(() => /seed 7: .*true steps found/.test(document.getElementById('sim-status').textContent), null, { timeout: 120000 });
  await page.click('#share-view');
  const url = await page.inputValue('#share-url');
  assert.match(url, /#view=/);
  const view = JSON.parse(decodeURIComponent(url.split('#view=')[1]));
  assert.deepEqual(view.settings.ekf, { zupt_enabled: false, hdr_enabled: false, level_enabled: false });
  assert.equal(view.tab, 'simulate');
  assert.deepEqual(view.simulate, { scene: 'type2-rooms', seed: 7, imu: 'ideal' });
  await context.close();

  // Elsewhere: a new browser context, nothing stored, the link opened.
  const other = await openPage(env.browser, url);
  await processed(other.page);
  assert.equal(await misclosure(other.page), shownHere);
  await other.page.waitForFunction(() => /type2-rooms, seed 7: .*true steps found/.test(document.getElementById('sim-status').textContent), null, { timeout: 120000 });
  // The Simulate tab is open, under its own address.
  assert.equal(await other.page.getAttribute('body', 'data-tab'), 'simulate');
  assert.equal(await other.page.isVisible('#simulate'), true);
  assert.match(other.page.url(), /#simulate$/);
  await other.page.screenshot({ path: `${OUTPUT}shared-view.png` });
  assert.deepEqual([...problems, ...other.problems], []);
  await other.context.close();
});

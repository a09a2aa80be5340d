// Offline: after one visit the page reloads without a network, processes its demo and simulates a walk.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, OUTPUT, inkedPixels, showTab } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

test('the page works offline after the first load', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  await page.waitForSelector('body[data-offline="ready"]', { timeout: 30000 });
  assert.match(await page.textContent('#offline-state'), /offline/);
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 10000 });
  await context.setOffline(true);
  // The network is really gone for the page: a file the cache does not hold fails (and Chromium logs it).
  const seen = problems.length;
  assert.equal(await page.evaluate(() => fetch('not-cached-probe.txt').then(() => 'online', () => 'offline')), 'offline');
  await page.waitForTimeout(100);
  assert.match(problems.splice(seen).join('\n'), /ERR_FAILED/);
  await page.reload();
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  assert.ok((await inkedPixels(page, 'trajectory')) > 2000, 'the demo trajectory is drawn offline');
  // The simulator's scenes come from the cache too.
  await showTab(page, 'simulate');
  await page.click('#sim-run');
  await page.waitForFunction(() => /Type 1|steps/.test(document.getElementById('sim-status').textContent)
    && document.getElementById('sim-download-recording').disabled === false, null, { timeout: 60000 });
  await page.screenshot({ path: `${OUTPUT}offline.png`, fullPage: false });
  assert.deepEqual(problems, []);
  await context.close();
});

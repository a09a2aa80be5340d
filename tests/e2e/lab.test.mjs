// docs/LAB.md, the classroom worksheet, walked step by step on the page: every figure the worksheet quotes
// ("The page shows: `…`") must be what the page shows at that step.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { start, openPage, OUTPUT, showTab } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

/** Per step number, the figures the worksheet quotes in its "the page shows:" paragraphs. */
function quotedFigures() {
  const text = readFileSync(new URL('../../docs/LAB.md', import.meta.url), 'utf8');
  const out = new Map();
  for (const section of text.split(/^## /m).slice(1)) {
    const n = Number(/^Step (\d+)/.exec(section)?.[1]);
    if (!n) continue;
    const figures = [];
    // Every code span of a paragraph that says "the page shows:" is a figure the page must show.
    for (const paragraph of section.split(/\n\s*\n/).filter((p) => /the page shows:/i.test(p))) {
      figures.push(...[...paragraph.matchAll(/`([^`]+)`/g)].map((m) => m[1].replace(/\s+/g, ' ')));
    }
    out.set(n, figures);
  }
  return out;
}

/** What a definition list (the summary panels) says, one "label value" line per row. */
const definitions = (page, id) => page.$$eval(`#${id} dt`, (dts) => dts.map((dt) => `${dt.textContent} ${dt.nextElementSibling.textContent}`.replace(/\s+/g, ' ')));

test('the lab worksheet: each step on the page shows the figures it quotes', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  const processed = () => page.waitForSelector('body[data-state="processed"]', { timeout: 60000 });
  const again = async (action) => {
    await page.evaluate(() => { document.body.dataset.state = ''; });
    await action();
    await processed();
  };
  const figures = quotedFigures();
  const shown = {};
  const check = async (step, lines) => {
    shown[step] = lines;
    assert.ok((figures.get(step) ?? []).length > 0, `step ${step} of the worksheet quotes no figure`);
    for (const f of figures.get(step) ?? []) {
      // The figure as a whole: `Steps 4` does not match `Steps 40`.
      const whole = (l) => { const i = l.indexOf(f); return i >= 0 && !/^\.?\d/.test(l.slice(i + f.length)); };
      assert.ok(lines.some(whole), `step ${step}: the worksheet quotes \`${f}\`; the page shows ${JSON.stringify(lines)}`);
    }
    console.log(`step ${step}: ${lines.join(' | ')}`);
  };
  assert.equal(figures.size, 7, 'the worksheet has seven steps');
  await processed();
  // 1. The demo walk with the defaults.
  await check(1, await definitions(page, 'summary'));
  // 2. Strapdown only: every aid off.
  await again(() => page.click('#lab-strapdown'));
  await check(2, await definitions(page, 'summary'));
  // The plots follow: the height along the walk now spans the drifted path's length.
  const heightSpan = await page.evaluate(() => Number(document.getElementById('height').dataset.xmax));
  assert.ok(heightSpan > 200, `height plot over ${heightSpan} m of the strapdown path`);
  await page.screenshot({ path: `${OUTPUT}lab-strapdown.png`, fullPage: true });
  // 3. ZUPT back on.
  await again(() => page.check('#lab-zupt'));
  await check(3, await definitions(page, 'summary'));
  // 4. The level hold, then HDR, back on: the defaults again.
  await again(() => page.check('#lab-level'));
  const withLevel = await definitions(page, 'summary');
  await again(() => page.check('#lab-hdr'));
  await check(4, [...withLevel.map((l) => `level: ${l}`), ...(await definitions(page, 'summary'))]);
  // 5. A fixed stance threshold, too high and too low.
  await page.click('#settings-all summary');
  await page.selectOption('#set-stance-detector', 'shoe');
  const threshold = async (value) => {
    await page.fill('#set-stance-shoe_threshold', value);
    await again(() => page.click('#settings-apply'));
    return (await definitions(page, 'summary')).map((l) => `${value}: ${l}`);
  };
  await check(5, [...(await threshold('3e7')), ...(await threshold('3e3')), ...(await threshold('300000'))]);
  await again(() => page.click('#settings-reset'));
  // 6. Calibration from a simulated session.
  await showTab(page, 'calibrate');
  await page.click('#cal-simulated');
  await page.waitForFunction(() => /static poses/.test(document.getElementById('cal-status').textContent), null, { timeout: 60000 });
  await check(6, [await page.textContent('#cal-status')]);
  // 7. A simulated walk against its truth.
  await showTab(page, 'simulate');
  await page.selectOption('#sim-scene', { index: 0 });
  await page.fill('#sim-seed', '1');
  await page.click('#sim-run');
  await page.waitForFunction(() => /true steps found/.test(document.getElementById('sim-status').textContent), null, { timeout: 120000 });
  const ideal = [await page.textContent('#sim-status'), ...(await definitions(page, 'sim-summary'))];
  // The same walk with the seed board's errors.
  await page.selectOption('#sim-imu', 'seed-board');
  await page.evaluate(() => { document.getElementById('sim-status').textContent = ''; });
  await page.click('#sim-run');
  await page.waitForFunction(() => /true steps found/.test(document.getElementById('sim-status').textContent), null, { timeout: 120000 });
  const board = (await definitions(page, 'sim-summary')).map((l) => `seed board: ${l}`);
  await page.screenshot({ path: `${OUTPUT}lab-simulate.png` });
  await check(7, [...ideal, ...board]);
  assert.deepEqual(problems, []);
  await context.close();
});

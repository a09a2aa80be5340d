// Keyboard and tablet: every control has a name a screen reader can read, the main path works from the keyboard
// alone, and the layout fits a tablet in both orientations with touch panning and pinch zoom on the top view.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, OUTPUT, showTab } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const processed = (page) => page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });

/** Controls without an accessible name (aria-label, aria-labelledby, a label, text or title). */
const unnamed = (page) => page.evaluate(() => {
  const nameOf = (el) => {
    if (el.getAttribute('aria-label')) return el.getAttribute('aria-label');
    const by = el.getAttribute('aria-labelledby');
    if (by) return by.split(' ').map((id) => document.getElementById(id)?.textContent ?? '').join(' ');
    if (el.labels?.length) return [...el.labels].map((l) => l.textContent).join(' ');
    if (el.closest('label')) return el.closest('label').textContent;
    return el.textContent || el.title || el.value;
  };
  const controls = document.querySelectorAll('button, input:not([type=hidden]), select, textarea, [tabindex]:not([tabindex="-1"])');
  return [...controls].filter((el) => !(nameOf(el) ?? '').trim()).map((el) => el.outerHTML.slice(0, 120));
});

test('every control is named, and the demo, the trace and the top view work from the keyboard', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  assert.deepEqual(await unnamed(page), []);
  // Tab from the top reaches the header's controls in order, each with a visible focus ring.
  await page.keyboard.press('Tab');
  const first = await page.evaluate(() => document.activeElement.textContent.trim());
  assert.equal(first, 'Open recording…');
  const ring = await page.evaluate(() => getComputedStyle(document.activeElement).outlineStyle);
  assert.notEqual(ring, 'none', 'focused controls show where the focus is');
  // Load the demo again with the keyboard only.
  await page.focus('#demo-button');
  await page.evaluate(() => { delete document.body.dataset.state; });
  await page.keyboard.press('Enter');
  await processed(page);
  // The top view and the trace take keys once focused.
  await page.focus('#trajectory');
  const before = await page.getAttribute('#trajectory', 'data-scale');
  await page.keyboard.press('+');
  assert.ok(Number(await page.getAttribute('#trajectory', 'data-scale')) > Number(before));
  await page.keyboard.press('Home');
  assert.equal(await page.getAttribute('#trajectory', 'data-scale'), before);
  await page.focus('#trace');
  await page.keyboard.press('+');
  const [lo, hi] = await page.evaluate(() => [Number(document.getElementById('trace').dataset.xmin), Number(document.getElementById('trace').dataset.xmax)]);
  assert.ok(hi - lo < 40, `zoomed to ${lo}..${hi} s`);
  // The tabs are links: Enter on one opens its section, and its address; Back returns to the one before.
  await page.focus('nav.tabs a[href="#simulate"]');
  await page.keyboard.press('Enter');
  await page.waitForSelector('body[data-tab="simulate"]');
  assert.equal(await page.isVisible('#sim-run'), true);
  assert.equal(await page.isVisible('#trajectory'), false);
  assert.equal(await page.getAttribute('nav.tabs a[href="#simulate"]', 'aria-current'), 'page');
  await page.goBack();
  await page.waitForSelector('body[data-tab="track"]');
  // The column dialog is a modal dialog: Escape closes it and focus returns to the page.
  await page.click('#columns-button');
  assert.equal(await page.isVisible('#columns-dialog'), true);
  assert.equal(await page.getAttribute('body', 'data-state'), 'columns');
  await page.keyboard.press('Escape');
  assert.equal(await page.isVisible('#columns-dialog'), false);
  // Closed without Process: the recording on show stays as it was, nothing is processed again.
  await page.waitForSelector('body[data-state="processed"]');
  assert.doesNotMatch(await page.textContent('#status'), /Processing/);
  assert.deepEqual(problems, []);
  await context.close();
});

for (const [label, viewport] of [['portrait', { width: 768, height: 1024 }], ['landscape', { width: 1024, height: 768 }]]) {
  test(`a tablet, ${label}: nothing wider than the screen, and touch pans and pinches the top view`, async () => {
    const { page, problems, context } = await openPage(env.browser, env.url, { viewport, hasTouch: true, isMobile: true, deviceScaleFactor: 2 });
    await processed(page);
    const overflow = await page.evaluate(() => {
      const w = document.documentElement.clientWidth;
      return [...document.querySelectorAll('body *')].filter((el) => {
        const r = el.getBoundingClientRect();
        return r.width > 0 && r.right > w + 1 && getComputedStyle(el).position !== 'fixed' && !el.closest('dialog');
      }).map((el) => `${el.tagName.toLowerCase()}#${el.id}.${el.className} right ${Math.round(el.getBoundingClientRect().right)} > ${w}`).slice(0, 10);
    });
    assert.deepEqual(overflow, []);
    assert.ok(await page.evaluate(() => document.documentElement.scrollWidth <= document.documentElement.clientWidth));
    await page.screenshot({ path: `${OUTPUT}tablet-${label}.png` });
    // One finger pans; two fingers spread apart zoom in (pointer events, as a touch screen sends them).
    const box = await page.locator('#trajectory').boundingBox();
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
    const centre = await page.getAttribute('#trajectory', 'data-centre');
    const scale = Number(await page.getAttribute('#trajectory', 'data-scale'));
    await page.evaluate(({ cx, cy }) => {
      const c = document.getElementById('trajectory');
      const ev = (type, id, x, y) => c.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: 'touch', clientX: x, clientY: y, bubbles: true, isPrimary: id === 1 }));
      ev('pointerdown', 1, cx, cy); ev('pointermove', 1, cx + 40, cy + 10); ev('pointerup', 1, cx + 40, cy + 10);
    }, { cx, cy });
    assert.notEqual(await page.getAttribute('#trajectory', 'data-centre'), centre, 'a one-finger drag pans');
    await page.evaluate(({ cx, cy }) => {
      const c = document.getElementById('trajectory');
      const ev = (type, id, x, y) => c.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: 'touch', clientX: x, clientY: y, bubbles: true, isPrimary: id === 1 }));
      ev('pointerdown', 1, cx - 20, cy); ev('pointerdown', 2, cx + 20, cy);
      ev('pointermove', 1, cx - 60, cy); ev('pointermove', 2, cx + 60, cy);
      ev('pointerup', 1, cx - 60, cy); ev('pointerup', 2, cx + 60, cy);
    }, { cx, cy });
    const zoomed = Number(await page.getAttribute('#trajectory', 'data-scale'));
    assert.ok(zoomed > 2.5 * scale, `pinch: scale ${scale} -> ${zoomed}`);
    assert.deepEqual(problems, []);
    await context.close();
  });
}

test('axe finds no serious or critical violation on the page, in light and dark colours', async () => {
  const { default: AxeBuilder } = await import('@axe-core/playwright');
  for (const colorScheme of ['light', 'dark']) {
    const { page, problems, context } = await openPage(env.browser, env.url, { colorScheme });
    await processed(page);
    // The panels that open on demand, open: every section (tab) is checked.
    await page.click('#settings-all summary');
    for (const tab of ['track', 'compare', 'truth', 'calibrate', 'simulate', 'live', 'plan']) {
      await showTab(page, tab);
      const results = await new AxeBuilder({ page }).analyze();
      const bad = results.violations.filter((v) => v.impact === 'serious' || v.impact === 'critical');
      const report = bad.map((v) => `${v.id} (${v.impact}): ${v.help}; ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join(', ')}`);
      const all = results.violations.map((v) => `${v.id} (${v.impact}) at ${v.nodes.map((n) => n.target.join(' ')).join(', ')}`);
      console.log(`axe, ${colorScheme}, #${tab}: ${bad.length} serious or critical; all violations: ${all.join('; ') || 'none'}; ${results.passes.length} rules passed`);
      assert.deepEqual(report, [], `${colorScheme}, #${tab}: ${report.join('\n')}`);
    }
    assert.deepEqual(problems, []);
    await context.close();
  }
});

// The floor-plan editor: draw, move and delete walls with the mouse, set the start, save, and open JSON and SVG.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { start, openPage, OUTPUT, showTab } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const processed = (page) => page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });

test('draw, move, delete, set the start, save and reopen a floor plan; open an SVG', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await showTab(page, 'plan');
  const canvas = page.locator('#map-canvas');
  await canvas.scrollIntoViewIfNeeded();
  const box = await canvas.boundingBox();
  const at = (fx, fy) => [box.x + fx * box.width, box.y + fy * box.height];
  const dragFrom = async (a, b) => { await page.mouse.move(...a); await page.mouse.down(); await page.mouse.move(...b, { steps: 5 }); await page.mouse.up(); };
  // Two walls.
  await dragFrom(at(0.1, 0.2), at(0.9, 0.2));
  await dragFrom(at(0.1, 0.8), at(0.9, 0.8));
  assert.equal(await canvas.getAttribute('data-walls'), '2');
  // Move the second wall's left end up; then delete the first wall.
  await page.check('input[name="map-mode"][value="move"]');
  await dragFrom(at(0.1, 0.8), at(0.1, 0.6));
  assert.match(await page.textContent('#map-info'), /selected wall 2: \(-?\d+\.\d\d, /);
  await page.check('input[name="map-mode"][value="delete"]');
  await page.mouse.click(...at(0.5, 0.2));
  assert.equal(await canvas.getAttribute('data-walls'), '1');
  // The start, facing right (east).
  await page.check('input[name="map-mode"][value="start"]');
  await dragFrom(at(0.5, 0.5), at(0.6, 0.5));
  assert.match(await page.textContent('#map-info'), /start at .* heading 0°/);
  await page.locator('#map-editor').screenshot({ path: `${OUTPUT}map-editor.png` });
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#map-save')]);
  const saved = JSON.parse(readFileSync(await download.path(), 'utf8'));
  assert.equal(saved.walls.length, 1);
  assert.equal(saved.start.heading_deg, 0);
  // Reopen what was saved; then an SVG at 1 cm per unit; then a broken file.
  await page.click('#map-clear');
  assert.equal(await canvas.getAttribute('data-walls'), '0');
  await page.setInputFiles('#map-load', { name: 'plan.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(saved)) });
  await page.waitForFunction(() => /Loaded plan\.json/.test(document.getElementById('map-status').textContent));
  assert.equal(await canvas.getAttribute('data-walls'), '1');
  const svg = '<svg xmlns="http://www.w3.org/2000/svg"><rect x="0" y="0" width="500" height="300"/><line x1="250" y1="0" x2="250" y2="200"/></svg>';
  await page.setInputFiles('#map-load', { name: 'plan.svg', mimeType: 'image/svg+xml', buffer: Buffer.from(svg) });
  await page.waitForFunction(() => /Loaded plan\.svg at 0\.01 m per SVG unit/.test(document.getElementById('map-status').textContent));
  assert.equal(await canvas.getAttribute('data-walls'), '5');
  await page.setInputFiles('#map-load', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{\n "walls": [[0, 0, 0, 0]]\n}') });
  await page.waitForSelector('#map-status.error');
  assert.match(await page.textContent('#map-status'), /bad\.json.*walls\[0\].*zero length/);
  await page.click('#map-example');
  await page.waitForFunction(() => document.getElementById('map-canvas').dataset.walls === '12');
  await page.locator('#map-editor').screenshot({ path: `${OUTPUT}map-editor-example.png` });
  assert.deepEqual(problems, []);
  await context.close();
});

test('the demo walk through the particle filter on the demo plan: IUP path, cloud and scrubber', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await showTab(page, 'plan');
  assert.equal(await page.isDisabled('#map-iup'), true, 'no plan yet: nothing to constrain');
  await page.click('#map-demo');
  await page.waitForFunction(() => document.getElementById('map-canvas').dataset.walls === '9');
  assert.equal(await page.isDisabled('#map-iup'), false);
  await page.click('#map-iup');
  await page.waitForFunction(() => document.getElementById('map-canvas').dataset.iup, null, { timeout: 30000 });
  const summary = await page.textContent('#map-iup-summary');
  assert.match(summary, /IUP on short_walk\.csv .*: 19 steps, 2\d\.\d\d m;/);
  assert.match(summary, /estimates through a wall: 0, outside the plan: 0/);
  // The scrubber: back to the start, then one step.
  assert.equal(await page.getAttribute('#map-step', 'max'), '19');
  await page.fill('#map-step', '0');
  await page.dispatchEvent('#map-step', 'input');
  assert.match(await page.textContent('#map-step-info'), /start: 1000 particles/);
  await page.focus('#map-step');
  await page.keyboard.press('ArrowRight');
  assert.match(await page.textContent('#map-step-info'), /step 1 of 19: 1000 particles, spread \d\.\d\d m/);
  await page.fill('#map-step', '10');
  await page.dispatchEvent('#map-step', 'input');
  await page.locator('#map-editor').screenshot({ path: `${OUTPUT}map-iup-demo.png` });
  // The filter's own estimates, before smoothing, draw a dotted line of their own (compared as pictures: reading
  // the canvas back twice would make Chromium warn).
  const without = await page.locator('#map-canvas').screenshot();
  await page.check('#map-show-filter');
  assert.ok(!without.equals(await page.locator('#map-canvas').screenshot()), 'the filter estimates add a line');
  await page.locator('#map-editor').screenshot({ path: `${OUTPUT}map-iup-filter.png` });
  await page.uncheck('#map-show-filter');
  // Editing the plan drops the run, and says so.
  await page.check('input[name="map-mode"][value="delete"]');
  await page.keyboard.press('Escape');
  const canvas = page.locator('#map-canvas');
  const box = await canvas.boundingBox();
  await page.check('input[name="map-mode"][value="draw"]');
  await page.mouse.move(box.x + 0.05 * box.width, box.y + 0.05 * box.height);
  await page.mouse.down();
  await page.mouse.move(box.x + 0.2 * box.width, box.y + 0.05 * box.height, { steps: 4 });
  await page.mouse.up();
  await page.waitForFunction(() => !document.getElementById('map-canvas').dataset.iup);
  assert.match(await page.textContent('#map-status'), /The plan changed/);
  assert.equal(await page.isHidden('#map-walk'), true);
  assert.deepEqual(problems, []);
  await context.close();
});

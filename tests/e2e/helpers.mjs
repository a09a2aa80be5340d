// Shared set-up for the Playwright tests: the static server and Debian's Chromium (never a downloaded one).
import { chromium } from 'playwright-core';
import { mkdirSync, readFileSync } from 'node:fs';
import { serve } from '../../scripts/serve.mjs';

export const OUTPUT = new URL('../output/', import.meta.url).pathname;
mkdirSync(OUTPUT, { recursive: true });

export async function start() {
  const server = await serve(0);
  const url = `http://127.0.0.1:${server.address().port}/`;
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  return { server, url, browser };
}

/** A page that records console warnings and errors, and requests leaving the origin. */
export async function openPage(browser, url, options = {}) {
  const { init, ...contextOptions } = options;
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, ...contextOptions });
  if (init) await context.addInitScript(init.script, init.arg);
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'warning' || m.type() === 'error') problems.push(`${m.type()}: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  // On the context, so requests from workers and the service worker count too.
  const origin = `${new URL(url).origin}/`;
  context.on('request', (r) => { if (!r.url().startsWith(origin) && !r.url().startsWith('blob:') && !r.url().startsWith('data:')) problems.push(`external request: ${r.url()}`); });
  await page.goto(url);
  return { page, problems, context };
}

/** Pixels of element `id`'s canvas (the element itself, or the first canvas inside it, as uPlot's) that differ
 * clearly from its top-left (background) pixel: "something is drawn". */
export const inkedPixels = (page, id) => page.evaluate((id) => {
  const el = document.getElementById(id);
  const c = el instanceof HTMLCanvasElement ? el : el.querySelector('canvas');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - d[0]) + Math.abs(d[i + 1] - d[1]) + Math.abs(d[i + 2] - d[2]) > 60) n++;
  return n;
}, id);

/** Open one of the page's tabs (#track, #compare, #truth, #calibrate, #simulate, #live, #plan) as a person does. */
export async function showTab(page, name) {
  await page.click(`nav.tabs a[href="#${name}"]`);
  await page.waitForSelector(`body[data-tab="${name}"]`);
}

/** Click `selector` and take the download it starts: its suggested name and bytes. */
export async function downloaded(page, selector) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  return { name: dl.suggestedFilename(), bytes: readFileSync(await dl.path()) };
}

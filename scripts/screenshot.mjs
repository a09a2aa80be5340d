// The README's picture: the page with its demo walk processed, made in Debian's Chromium so it stays current.
// `npm run screenshot` (after `npm run build` or `npm start`'s build) writes docs/img/page.png.
import { chromium } from 'playwright-core';
import { serve } from './serve.mjs';

const out = new URL('../docs/img/page.png', import.meta.url).pathname;
const server = await serve(0);
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--disable-gpu', '--no-first-run'] });
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 1180 } });
  await page.goto(`http://127.0.0.1:${server.address().port}/`);
  await page.waitForSelector('body[data-state="processed"]', { timeout: 60000 });
  await page.screenshot({ path: out });
  console.log(`[screenshot] ${out}`);
} finally {
  await browser.close();
  server.close();
}

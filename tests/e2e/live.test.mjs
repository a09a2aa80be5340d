// The Live panel: a capture replayed as if live, a fake Web Serial port streaming the same bytes, and a browser
// without Web Serial. The capture is the firmware's synthetic build run in simavr for 4 s
// (`make -C firmware capture SECONDS=4`).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { start, openPage, OUTPUT } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const CAPTURE = new URL('../fixtures/synthetic-capture.bin', import.meta.url).pathname;
const processed = (page) => page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
const inked = (page, id) => page.evaluate((id) => {
  const c = document.getElementById(id);
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - d[0]) + Math.abs(d[i + 1] - d[1]) + Math.abs(d[i + 2] - d[2]) > 60) n++;
  return n;
}, id);

test('a capture replays as if live: counters, sensor plot and path', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await page.setInputFiles('#live-replay', CAPTURE);
  await page.waitForSelector('body[data-live="replayed"]', { timeout: 20000 });
  await page.waitForFunction(() => /samples/.test(document.getElementById('live-stats').textContent));
  const stats = await page.textContent('#live-stats');
  assert.match(stats, /board 1, firmware 0\.1\.0, 200 Hz announced/);
  assert.match(stats, /200\.0 Hz measured/);
  assert.match(stats, / 0 lost frames · 0 CRC errors · 0 bad frames/);
  assert.ok((await inked(page, 'live-sensors')) > 300);
  assert.ok((await inked(page, 'live-track')) > 50);
  await page.locator('#live').screenshot({ path: `${OUTPUT}live.png` });
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#live-download-recording')]);
  assert.equal(download.suggestedFilename(), 'footpath-live.csv');
  assert.deepEqual(problems, []);
  await context.close();
});

test('Web Serial: the port opens at 250,000 baud with a large buffer, and its bytes stream through', async () => {
  const bytes = [...readFileSync(CAPTURE)];
  const script = (bytes) => {
    const opened = [];
    const port = {
      opened,
      readable: null,
      getInfo: () => ({ usbVendorId: 0x2341, usbProductId: 0x0043 }),
      async open(options) {
        opened.push(options);
        const data = new Uint8Array(bytes);
        let at = 0;
        this.readable = new ReadableStream({
          pull(controller) {
            // Odd chunk sizes, as a real port delivers them.
            return new Promise((resolve) => setTimeout(() => {
              if (at >= data.length) { controller.close(); resolve(); return; }
              controller.enqueue(data.slice(at, at + 777));
              at += 777;
              resolve();
            }, 5));
          },
        });
      },
      async close() {},
    };
    const serial = {
      getPorts: async () => [],
      requestPort: async () => port,
      addEventListener() {},
    };
    Object.defineProperty(Navigator.prototype, 'serial', { get: () => serial, configurable: true });
    window.__fakePort = port;
  };
  const { page, problems, context } = await openPage(env.browser, env.url, { init: { script, arg: bytes } });
  await processed(page);
  await page.click('#live-connect');
  await page.waitForFunction(() => /\b7\d\d samples/.test(document.getElementById('live-stats').textContent), null, { timeout: 20000 })
    .catch(async (e) => { throw new Error(`${e.message}; stats: ${await page.textContent('#live-stats')}; status: ${await page.textContent('#live-status')}; ${problems}`); });
  const options = await page.evaluate(() => window.__fakePort.opened[0]);
  assert.equal(options.baudRate, 250000);
  assert.ok(options.bufferSize >= 65536, `bufferSize ${options.bufferSize}`);
  assert.match(await page.textContent('#live-status'), /Connected at 250000 baud \(USB 2341:43\)/);
  assert.match(await page.textContent('#live-stats'), / 0 CRC errors/);
  assert.equal(await page.textContent('#live-connect'), 'Disconnect');
  assert.deepEqual(problems, []);
  await context.close();
});

test('without Web Serial the page says so, and files still work', async () => {
  const script = () => { delete Navigator.prototype.serial; };
  const { page, problems, context } = await openPage(env.browser, env.url, { init: { script } });
  await processed(page);
  assert.equal(await page.isDisabled('#live-connect'), true);
  assert.match(await page.textContent('#live-status'), /no Web Serial/);
  assert.match(await page.textContent('#summary'), /Steps/);
  assert.deepEqual(problems, []);
  await context.close();
});

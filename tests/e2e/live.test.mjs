// The Live panel: a capture replayed as if live, a fake Web Serial port streaming the same bytes, and a browser
// without Web Serial. The capture is the firmware's synthetic build run in simavr for 4 s
// (`make -C firmware capture SECONDS=4`).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { start, openPage, OUTPUT, inkedPixels, showTab } from './helpers.mjs';
import footpath from '../node/wasm-package.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const CAPTURE = new URL('../fixtures/synthetic-capture.bin', import.meta.url).pathname;
const processed = (page) => page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
const inked = inkedPixels;

test('a capture replays as if live: counters, sensor plot and path', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await showTab(page, 'live');
  await page.setInputFiles('#live-replay', CAPTURE);
  await page.waitForSelector('body[data-live="replayed"]', { timeout: 20000 });
  await page.waitForFunction(() => /samples/.test(document.getElementById('live-stats').textContent));
  const stats = await page.textContent('#live-stats');
  assert.match(stats, /board 1, firmware 0\.1\.0, 200 Hz announced/);
  assert.match(stats, /200\.0 Hz measured/);
  assert.match(stats, / 0 lost frames · 0 CRC errors · 0 bad frames/);
  assert.ok(Number(await page.getAttribute('#live-sensors', 'data-points')) > 600, 'the live plot holds the 4 s capture');
  assert.ok((await inked(page, 'live-sensors')) > 300);
  assert.ok((await inked(page, 'live-track')) > 50);
  await page.locator('#live').screenshot({ path: `${OUTPUT}live.png` });
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#live-download-recording')]);
  assert.equal(download.suggestedFilename(), 'footpath-live.csv');
  assert.deepEqual(problems, []);
  await context.close();
});

test('Web Serial: 250,000 baud, a large buffer, an unplug and replug mid-stream, and the same path as file mode', async () => {
  const bytes = [...readFileSync(CAPTURE)];
  const script = (bytes) => {
    const data = new Uint8Array(bytes);
    const listeners = { connect: [], disconnect: [] };
    let at = 0;
    let unplugged = false;
    const port = {
      opened: [],
      readable: null,
      getInfo: () => ({ usbVendorId: 0x2341, usbProductId: 0x0043 }),
      async open(options) {
        this.opened.push(options);
        const self = this;
        this.readable = new ReadableStream({
          pull(controller) {
            return new Promise((resolve) => setTimeout(() => {
              // Unplug once, 40 % of the way through: the port goes away, its stream errors, and it comes back.
              if (!unplugged && at > 0.4 * data.length) {
                unplugged = true;
                self.readable = null;
                for (const f of listeners.disconnect) f({ target: self });
                controller.error(new DOMException('The device has been lost.', 'NetworkError'));
                setTimeout(() => { for (const f of listeners.connect) f({ target: self }); }, 300);
                resolve();
                return;
              }
              if (at >= data.length) { controller.close(); resolve(); return; }
              // Odd chunk sizes, as a real port delivers them.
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
      addEventListener(kind, f) { listeners[kind]?.push(f); },
    };
    Object.defineProperty(Navigator.prototype, 'serial', { get: () => serial, configurable: true });
    window.__fakePort = port;
  };
  const { page, problems, context } = await openPage(env.browser, env.url, { init: { script, arg: bytes } });
  await processed(page);
  await showTab(page, 'live');
  await page.click('#live-connect');
  await page.waitForFunction(() => /\b799 samples/.test(document.getElementById('live-stats').textContent), null, { timeout: 20000 })
    .catch(async (e) => { throw new Error(`${e.message}; stats: ${await page.textContent('#live-stats')}; status: ${await page.textContent('#live-status')}; ${problems}`); });
  const opened = await page.evaluate(() => window.__fakePort.opened);
  assert.equal(opened.length, 2, 'opened, then reopened after the replug');
  for (const o of opened) {
    assert.equal(o.baudRate, 250000);
    assert.ok(o.bufferSize >= 65536, `bufferSize ${o.bufferSize}`);
  }
  assert.match(await page.textContent('#live-status'), /Reconnected at 250000 baud \(USB 2341:43\)/);
  const live = await page.textContent('#live-stats');
  assert.match(live, / 0 lost frames · 0 CRC errors · 0 bad frames/);
  assert.equal(await page.textContent('#live-connect'), 'Disconnect');
  const liveSteps = JSON.parse(await page.getAttribute('#live-track', 'data-steps'));
  // Each step was drawn tentatively (a ring) as soon as its stance ended, before the flicker hold confirmed it.
  const tentativeShown = Number(await page.getAttribute('#live-track', 'data-tentative-shown'));
  assert.ok(tentativeShown >= liveSteps.length, `${tentativeShown} tentative steps shown for ${liveSteps.length} final ones`);
  // The same capture in file mode: the same steps (the live ones are those finalised so far), the same counters.
  await page.setInputFiles('#file-input', CAPTURE);
  await page.waitForFunction(() => /synthetic-capture/.test(document.getElementById('status').textContent), null, { timeout: 20000 });
  await processed(page);
  const fileSteps = JSON.parse(await page.getAttribute('#trajectory', 'data-steps'));
  assert.ok(liveSteps.length >= 3, `${liveSteps.length} live steps`);
  assert.ok(fileSteps.length >= liveSteps.length);
  liveSteps.forEach((p, k) => assert.ok(Math.abs(p[0] - fileSteps[k][0]) <= 1 && Math.abs(p[1] - fileSteps[k][1]) <= 1, `step ${k}: ${p} vs ${fileSteps[k]}`));
  assert.match(await page.textContent('#warnings'), /capture: \d+ frames, 0 CRC errors, 0 bad frames, 0 IMU frames lost/);
  await showTab(page, 'live');
  await page.locator('#live').screenshot({ path: `${OUTPUT}live-serial.png` });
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

test('the calibration wizard walks through the poses of a live session, solves, and keeps the result', async () => {
  // A simulated calibration session of the raw device, streamed as the board would send it.
  const session = footpath.simulateCalibrationSession(1);
  const capture = Buffer.from(session.toCapture());
  session.free();
  const { page, problems, context } = await openPage(env.browser, env.url);
  await processed(page);
  await showTab(page, 'live');
  await page.click('#live-wizard-start');
  assert.equal(await page.isVisible('#live-wizard'), true);
  assert.match(await page.textContent('#live-wizard-now'), /Pose 1 of 12: flat, top up/);
  await page.selectOption('#live-replay-speed', '16');
  await page.setInputFiles('#live-replay', { name: 'session.bin', mimeType: 'application/octet-stream', buffer: capture });
  await page.waitForFunction(() => /Pose [2-9]/.test(document.getElementById('live-wizard-now').textContent), null, { timeout: 20000 });
  await page.locator('#live').screenshot({ path: `${OUTPUT}live-wizard.png` });
  await page.waitForSelector('body[data-wizard="done"]', { timeout: 60000 })
    .catch(async (e) => { throw new Error(`${e.message}: ${await page.textContent('#live-wizard-now')} / ${await page.textContent('#cal-status')}`); });
  assert.match(await page.textContent('#live-wizard-now'), /Calibrated and kept/);
  assert.match(await page.textContent('#calibration-state'), /Calibration in use/);
  assert.match(await page.textContent('#cal-status'), /live calibration session .*static poses/);
  assert.deepEqual(problems, []);
  await context.close();
});

// Files that are not recordings, dropped on the page one after another: each gets a message that says what it
// is, nothing in a file runs as script, the console stays clean, and a good file still processes afterwards.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync, appendFileSync, truncateSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { start, openPage, OUTPUT, downloaded } from './helpers.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env.browser.close(); env.server.close(); });

const HEADER = 'Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)';
const rows = (n, row) => Array.from({ length: n }, (_, i) => row(i)).join('\n');
const XSS = '<img src=x onerror="window.__pwned=1">';

// name, bytes, the status message expected (an error), or the warning expected (processed).
const CASES = [
  ['walk.csv.gz', Buffer.from([0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3]), { error: /walk\.csv\.gz: this is a gzip archive/ }],
  ['walk.xlsx', Buffer.from('PK\x03\x04\x14\x00\x06\x00'), { error: /this is a zip archive \(an \.xlsx workbook is one\)/ }],
  ['photo.csv', Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), { error: /this is an image/ }],
  ['noise.csv', Buffer.from(Array.from({ length: 600 }, (_, i) => (i * 7919) % 256)), { error: /this is binary data/ }],
  ['utf16.csv', Buffer.from(`\ufeff${HEADER}\n0,0,0,0,0,0,1\n`, 'utf16le'), { error: /UTF-16 text: save it as UTF-8/ }],
  ['empty.csv', Buffer.from(''), { error: /empty\.csv: no header line: the file is empty/ }],
  ['header-only.csv', Buffer.from(`${HEADER}\n`), { error: /needs at least 2 IMU samples/ }],
  ['nan.csv', Buffer.from(`${HEADER}\n${rows(20, (i) => `${i * 0.01},0,0,0,0,0,${i === 9 ? 'NaN' : 1}`)}\n`), { error: /nan\.csv:11:7: .*not a finite number/ }],
  ['numbers.csv', Buffer.from(`1,2,3\n4,5,6\n`), { error: /holds numbers, not column names/ }],
  ['zeros.csv', Buffer.from(`${HEADER}\n${rows(400, (i) => `${i * 0.01},0,0,0,0,0,0`)}\n`), { warning: /accelerometer reads 0/ }],
  // Spikes of 1e30 g: named by the range check; the filter stops the foot at every spike (its speed is past
  // ekf.zupt_every_sample_above_mps), so the path stays put, but its ZUPTs disagree with it by orders of magnitude.
  ['huge.csv', Buffer.from(`${HEADER}\n${rows(400, (i) => `${i * 0.01},0,0,0,0,0,${i % 50 ? 1 : 1e30}`)}\n`), { warning: /beyond any IMU's range[\s\S]*the tracked path is not to be trusted: .*mean ZUPT NIS/ }],
];

test('bad files get a message naming what they are; nothing runs; the page keeps working', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url);
  const settled = () => page.waitForFunction(() => ['processed', 'error', 'columns'].includes(document.body.dataset.state) || document.getElementById('status').classList.contains('error'), null, { timeout: 60000 });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  for (const [name, buffer, expect] of CASES) {
    await page.evaluate(() => { document.body.dataset.state = ''; document.getElementById('status').classList.remove('error'); });
    await page.setInputFiles('#file-input', { name, mimeType: 'text/csv', buffer });
    await settled();
    if (expect.error) {
      await page.waitForSelector('#status.error', { timeout: 30000 });
      const status = await page.textContent('#status');
      assert.match(status, expect.error, `${name}: ${status}`);
      assert.ok(!status.includes('\ufffd'), `${name}: raw bytes in the message: ${status}`);
    } else {
      await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
      assert.match(await page.textContent('#warnings'), expect.warning, name);
    }
  }
  // 200 MB files, from disk as a person opens them: an archive is named from its first bytes without reading
  // the rest; a CSV whose second line never ends is refused at that line.
  const dir = mkdtempSync(join(tmpdir(), 'footpath-big-'));
  const big = [
    ['big.csv.gz', Buffer.from([0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3]), /big\.csv\.gz: this is a gzip archive/],
    ['one-line.csv', Buffer.from(`${HEADER}\n0`), /one-line\.csv:2: .*longer than/],
  ];
  for (const [name, head, error] of big) {
    const path = join(dir, name);
    writeFileSync(path, head);
    // The archive's rest zeros (a sparse file); the CSV's rest digits, one line.
    if (name.endsWith('.gz')) truncateSync(path, 200 * 1024 * 1024);
    else for (let i = 0; i < 200; i++) appendFileSync(path, Buffer.alloc(1024 * 1024, '1'));
    await page.evaluate(() => { document.body.dataset.state = ''; document.getElementById('status').classList.remove('error'); });
    const started = Date.now();
    await page.setInputFiles('#file-input', path);
    await page.waitForSelector('#status.error', { timeout: 60000 });
    const status = await page.textContent('#status');
    assert.match(status, error, `${name}: ${status}`);
    console.log(`${name} (200 MB): refused in ${Date.now() - started} ms: ${status.slice(0, 120)}`);
  }
  rmSync(dir, { recursive: true });
  // A column name that is HTML: shown as text in the column dialog, never run.
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.setInputFiles('#file-input', { name: 'xss.csv', mimeType: 'text/csv', buffer: Buffer.from(`${XSS},b,c\n1,2,3\n2,3,4\n`) });
  await page.waitForSelector('#columns-dialog[open]', { timeout: 30000 });
  const options = await page.$$eval('#ax option', (o) => o.map((e) => e.textContent));
  assert.ok(options.includes(XSS), `the name is shown as text: ${options}`);
  await page.click('#columns-dialog button[value=cancel]');
  // The status is set once the dialog's close event has run: wait for it, not for the click.
  await page.waitForFunction(() => /was not opened/.test(document.getElementById('status').textContent), null, { timeout: 30000 });
  assert.match(await page.textContent('#status'), /xss\.csv was not opened: its columns were not chosen/);
  // An SVG plan with a script: parsed as data for its walls, never put into the page.
  const svg = '<svg xmlns="http://www.w3.org/2000/svg"><script>window.__pwned=2</script><line x1="0" y1="0" x2="100" y2="0" onload="window.__pwned=3"/></svg>';
  await page.setInputFiles('#map-load', { name: 'plan.svg', mimeType: 'image/svg+xml', buffer: Buffer.from(svg) });
  await page.waitForFunction(() => /plan\.svg/.test(document.getElementById('map-status').textContent), null, { timeout: 30000 });
  assert.equal(await page.evaluate(() => window.__pwned), undefined, 'no script from a file ran');
  await page.screenshot({ path: `${OUTPUT}bad-files.png` });
  // Still usable: a good file processes.
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.setInputFiles('#file-input', { name: 'good.csv', mimeType: 'text/csv', buffer: Buffer.from(`${HEADER}\n${rows(400, (i) => `${i * 0.01},0.01,0.02,0.03,0,0,1`)}\n`) });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  assert.match(await page.textContent('#status'), /good\.csv: 400 samples/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a processing worker that fails is replaced: the walk on show stays, exports and new files work', async () => {
  const { page, problems, context } = await openPage(env.browser, env.url, { acceptDownloads: true });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  const worker = page.workers().find((w) => w.url().endsWith('/worker.js'));
  assert.ok(worker, `the processing worker: ${page.workers().map((w) => w.url())}`);
  // An uncaught error in the worker, as a wasm trap or exhausted memory gives (worker.js throws those again).
  await worker.evaluate(() => { setTimeout(() => { throw new Error('simulated failure'); }); });
  await page.waitForFunction(() => /fresh one has taken over/.test(document.getElementById('status').textContent), null, { timeout: 30000 });
  assert.match(await page.textContent('#status'), /The processing worker failed \(Error: simulated failure\); a fresh one has taken over\. Still showing short_walk\.csv/);
  assert.equal(await page.getAttribute('body', 'data-state'), 'processed');
  // The fresh worker has the walk on show again: its export works.
  const traj = await downloaded(page, '#download-trajectory');
  assert.match(traj.bytes.toString('utf8').split('\n')[0], /^time \(s\),x \(m\)/);
  await page.evaluate(() => { document.body.dataset.state = ''; });
  await page.setInputFiles('#file-input', { name: 'good.csv', mimeType: 'text/csv', buffer: Buffer.from(`${HEADER}\n${rows(400, (i) => `${i * 0.01},0.01,0.02,0.03,0,0,1`)}\n`) });
  await page.waitForSelector('body[data-state="processed"]', { timeout: 30000 });
  assert.match(await page.textContent('#status'), /good\.csv: 400 samples/);
  // The failure itself is the one console error.
  assert.deepEqual(problems.filter((p) => !/simulated failure/.test(p)), []);
  await context.close();
});

// `npm run build`'s last stage: one static folder with the service worker's cache version stamped.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

test('the production build is one static folder whose service worker caches every file it serves', () => {
  const out = mkdtempSync(join(tmpdir(), 'footpath-dist-'));
  try {
    const log = execFileSync('node', [new URL('../../scripts/build-dist.mjs', import.meta.url).pathname, out], { encoding: 'utf8' });
    assert.match(log, /cache version [0-9a-f]{12}/);
    const sw = readFileSync(join(out, 'sw.js'), 'utf8');
    const version = /const VERSION = '([0-9a-f]{12})';/.exec(sw);
    assert.ok(version, 'the version is stamped');
    const files = [...sw.matchAll(/^\s+'([^']+)',$/gm)].map((m) => m[1]);
    assert.ok(['pkg/footpath_core_bg.wasm', 'pkg/footpath_bg.wasm', 'index.html'].every((f) => files.includes(f)));
    for (const f of files.filter((f) => f !== './')) assert.ok(existsSync(join(out, f)), `${f} is in the build`);
    // The same inputs give the same version.
    const again = execFileSync('node', [new URL('../../scripts/build-dist.mjs', import.meta.url).pathname, out], { encoding: 'utf8' });
    assert.equal(/cache version ([0-9a-f]{12})/.exec(again)[1], version[1]);
  } finally {
    rmSync(out, { recursive: true, force: true });
  }
});

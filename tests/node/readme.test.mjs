// The README's Node quick start, run as written from the repository's root (it reads the demo walk), so it stays
// true.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';

const root = new URL('../../', import.meta.url).pathname;

test("the README's Node example tracks a file", () => {
  const readme = readFileSync(`${root}README.md`, 'utf8');
  const block = /```js\n([\s\S]*?)```/.exec(readme);
  assert.ok(block, 'README has a ```js block');
  const code = block[1].split('\n').map((l) => l.replace(/^ {3}/, '')).join('\n');
  const script = `${root}.readme-example.mjs`;
  writeFileSync(script, code);
  try {
    const out = execFileSync(process.execPath, [script], { cwd: root, encoding: 'utf8' });
    assert.match(out, /distance_m/);
    assert.match(out, /steps/);
  } finally {
    rmSync(script, { force: true });
  }
});

// The production build: www/ (with the release wasm already in www/pkg) copied into one static folder that any
// static host can serve, with the service worker's cache version stamped from a hash of the files.
// Usage: node scripts/build-dist.mjs [outDir]   (default dist/). Fails when sw.js's file list and www/ disagree.
import { createHash } from 'node:crypto';
import { cpSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync, mkdirSync } from 'node:fs';
import { join, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const www = resolve(fileURLToPath(new URL('../www/', import.meta.url)));
const out = resolve(process.argv[2] ?? fileURLToPath(new URL('../dist/', import.meta.url)));

function walk(dir) {
  return readdirSync(dir).flatMap((name) => {
    const p = join(dir, name);
    return statSync(p).isDirectory() ? walk(p) : [relative(www, p).split('\\').join('/')];
  });
}

// What the page loads: everything but the demo's licence notes and the service worker itself.
const served = walk(www).filter((f) => !/\.md$/.test(f) && f !== 'sw.js').sort();
const sw = readFileSync(join(www, 'sw.js'), 'utf8');
const listed = [...sw.matchAll(/^\s+'([^']+)',$/gm)].map((m) => m[1]).filter((f) => f !== './').sort();
const missing = served.filter((f) => !listed.includes(f));
const stale = listed.filter((f) => !served.includes(f));
if (missing.length || stale.length) {
  console.error(`[dist] www/sw.js FILES is out of date: missing ${JSON.stringify(missing)}, not in www/ ${JSON.stringify(stale)}`);
  process.exit(1);
}
for (const w of ['pkg/footpath_core_bg.wasm', 'pkg/footpath_bg.wasm']) {
  if (!served.includes(w)) {
    console.error(`[dist] www/${w} is missing: run scripts/build-wasm.sh first`);
    process.exit(1);
  }
}
const hash = createHash('sha256');
for (const f of served) hash.update(f).update(readFileSync(join(www, f)));
const version = hash.digest('hex').slice(0, 12);

rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
cpSync(www, out, { recursive: true });
writeFileSync(join(out, 'sw.js'), sw.replace("const VERSION = 'dev';", `const VERSION = '${version}';`));
const bytes = served.reduce((n, f) => n + statSync(join(out, f)).size, 0);
const kib = (f) => (statSync(join(out, f)).size / 1024).toFixed(0);
console.log(`[dist] ${out}: ${served.length + 1} files, ${(bytes / 1024).toFixed(0)} KiB (wasm: first module ${kib('pkg/footpath_core_bg.wasm')} KiB, whole API ${kib('pkg/footpath_bg.wasm')} KiB), cache version ${version}`);

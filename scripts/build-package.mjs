// The npm package `footpath` (docs/API.md): the whole wasm API as an ES module with its TypeScript types, for
// Node >= 20 (already initialised: `import { importCsv } from 'footpath'`) and for bundlers (`await init()`).
// Run after scripts/build-wasm.sh; writes target/npm/footpath/ and, with --pack, `npm pack`s it there.
//   node scripts/build-package.mjs [--pack]
import { cpSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';

const root = new URL('../', import.meta.url).pathname;
const out = `${root}target/npm/footpath/`;
const version = JSON.parse(readFileSync(`${root}package.json`, 'utf8')).version;
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });

// The optimised module and its bindings as the page uses them; the types from the same wasm-bindgen run's
// input (the lab build that build-wasm.sh left in target/).
cpSync(`${root}www/pkg/footpath.js`, `${out}footpath.js`);
cpSync(`${root}www/pkg/footpath_bg.wasm`, `${out}footpath_bg.wasm`);
const types = `${root}target/npm/types/`;
execFileSync('wasm-bindgen', ['--target', 'web', '--out-dir', types,
  `${root}target/wasm32-unknown-unknown/release/footpath.wasm`], { stdio: 'inherit' });
// The classes are `Disposable` (`using rec = importCsv(…)`): their types need TypeScript's disposable lib, which
// a project targeting ES2022 does not load by itself.
writeFileSync(`${out}footpath.d.ts`,
  `/// <reference lib="esnext.disposable" />\n${readFileSync(`${types}footpath.d.ts`, 'utf8')}`);

// Node: the module initialised from the file beside it, so every call is ready on import.
writeFileSync(`${out}node.js`, `// Node entry: the wasm loaded from beside this file, so the API is ready on import.
import { readFileSync } from 'node:fs';
import { initSync } from './footpath.js';

initSync({ module: readFileSync(new URL('./footpath_bg.wasm', import.meta.url)) });
export * from './footpath.js';
export { default } from './footpath.js';
`);
writeFileSync(`${out}node.d.ts`, `export * from './footpath.js';
export { default } from './footpath.js';
`);
cpSync(`${root}LICENSE`, `${out}LICENSE`);
writeFileSync(`${out}README.md`, `# footpath

Foot-mounted inertial pedestrian tracking (Zizzo & Ren 2017) compiled to WebAssembly: import a recording, track
it, read the path as flat typed arrays. In Node >= 20 the module is ready on import:

\`\`\`js
import { readFileSync } from 'node:fs';
import { importCsv } from 'footpath';
const rec = importCsv('walk.csv', readFileSync('walk.csv'), null);
console.log(rec.track(null, undefined).summary());
\`\`\`

With a bundler (Vite, webpack 5, esbuild), call the default export once: \`import init, { importCsv } from
'footpath'; await init();\` (it fetches \`footpath_bg.wasm\` beside the module). The whole API:
https://github.com/footpath/footpath/blob/main/docs/API.md. MIT.
`);
writeFileSync(`${out}package.json`, `${JSON.stringify({
  name: 'footpath',
  version,
  description: 'Foot-mounted inertial pedestrian tracking in WebAssembly: import, track, export',
  license: 'MIT',
  type: 'module',
  engines: { node: '>=20' },
  sideEffects: ['./node.js'],
  exports: {
    '.': {
      node: { types: './node.d.ts', default: './node.js' },
      types: './footpath.d.ts',
      default: './footpath.js',
    },
    './footpath_bg.wasm': './footpath_bg.wasm',
    './package.json': './package.json',
  },
  types: './footpath.d.ts',
  files: ['footpath.js', 'footpath.d.ts', 'footpath_bg.wasm', 'node.js', 'node.d.ts', 'README.md', 'LICENSE'],
}, null, 2)}\n`);
console.log(`[package] ${out}`);
if (process.argv.includes('--pack')) {
  execFileSync('npm', ['pack', '--silent'], { cwd: out, stdio: 'inherit' });
}

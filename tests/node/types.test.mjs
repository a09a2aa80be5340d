// The TypeScript interfaces of the API's JSON results (crate/wasm/src/types.rs) against what the wasm returns:
// every key declared is there and every key returned is declared, so the types stay the API's.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import footpath, { demoBytes } from './wasm-package.mjs';

const source = readFileSync(new URL('../../crate/wasm/src/types.rs', import.meta.url), 'utf8');
/** interface name -> { key: optional? } from the TypeScript text. */
const interfaces = Object.fromEntries([...source.matchAll(/export interface (\w+) \{([\s\S]*?)\n\}/g)].map(([, name, body]) => [
  name,
  Object.fromEntries([...body.matchAll(/^ {2}(\w+)(\??):/gm)].map(([, key, q]) => [key, q === '?'])),
]));

function holds(name, value) {
  const declared = interfaces[name];
  assert.ok(declared, `interface ${name} is declared`);
  const got = Object.keys(value).sort();
  const required = Object.entries(declared).filter(([, optional]) => !optional).map(([k]) => k);
  for (const k of required) assert.ok(got.includes(k), `${name}.${k} is declared but not returned`);
  for (const k of got) assert.ok(k in declared, `${name}.${k} is returned but not declared`);
}

test('the declared result types are the keys the API returns', () => {
  const rec = footpath.importCsv('demo.csv', demoBytes(), null);
  const t = rec.track(undefined, undefined);
  const s = t.summary();
  holds('Summary', s);
  holds('Misclosure', s.misclosure);
  holds('Diagnostics', s.diagnostics);
  holds('Gaps', s.diagnostics.gaps);
  holds('Step', t.stepList()[0]);
  const report = rec.report();
  holds('ImportReport', report);
  holds('Gap', report.gaps[0]);
  holds('ColumnMap', report.column_map);
  holds('ColumnMap', footpath.detectColumnMap('demo.csv', demoBytes()));
  t.free();
  rec.free();
});

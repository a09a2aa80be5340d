// Load the release wasm package (www/pkg, ES-module "web" target) in Node without a browser.
import { readFileSync } from 'node:fs';
import * as footpath from '../../www/pkg/footpath.js';

/** The instance's exports (its `memory` for the benchmarks). */
export const wasmExports = footpath.initSync({ module: readFileSync(new URL('../../www/pkg/footpath_bg.wasm', import.meta.url)) });
export default footpath;
export const demoBytes = () => new Uint8Array(readFileSync(new URL('../../www/demo/short_walk.csv', import.meta.url)));

/** The page's first module (scripts/build-wasm.sh): the same core without the `lab` exports. */
export async function loadCore() {
  const core = await import('../../www/pkg/footpath_core.js');
  core.initSync({ module: readFileSync(new URL('../../www/pkg/footpath_core_bg.wasm', import.meta.url)) });
  return core;
}

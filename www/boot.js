// Starts the processing worker and the demo walk before the rest of the page has loaded, so the wasm compiles
// and the demo is read while app.js and its modules are still arriving. app.js adopts both
// (window.footpathBoot); the worker's replies that come before it does wait in `early`.
import { ask } from './protocol.js';
import { adoptViewSettings } from './share.js';
const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
const early = [];
worker.onmessage = (event) => early.push(event);
const stored = (key) => { try { return localStorage.getItem(key); } catch { return null; } };
// A shared view (share.js, `#view=…`) brings its settings: they become the settings in use, before the demo.
adoptViewSettings();
const demo = { id: 1_000_000_000, name: 'short_walk.csv (demo: x-io, MIT)' }; // an id app.js never gives
// Resolves to the demo's bytes once they are on their way to the worker, or null when the fetch failed.
demo.ready = fetch('demo/short_walk.csv')
  .then((res) => { if (!res.ok) throw new Error(`HTTP ${res.status}`); return res.arrayBuffer(); })
  .then((buffer) => {
    const bytes = new Uint8Array(buffer);
    // The settings and calibration in use, from the same storage app.js reads (settings.js, calibrate.js).
    const settings = JSON.parse(stored('footpath.settings') ?? 'null');
    worker.postMessage(ask.process(demo.id, demo.name, { bytes: bytes.slice(0) }, null, settings, stored('footpath.calibration')));
    return bytes;
  })
  .catch(() => null);
window.footpathBoot = { worker, early, demo };

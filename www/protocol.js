// The worker protocol: every message between the page and its worker (www/worker.js) is made here, so each
// message's fields are written once. A request carries `id` and `kind`; the worker answers with the same `id`
// and a `type`, after any number of `progress` messages. docs/API.md lists them.

/** What the page asks the worker. */
export const ask = Object.freeze({
  /** Import and track a recording: `input` is `{ bytes }` (an ArrayBuffer), `{ file }` (a File, streamed), or
   * `{ bytes, gyroName, gyroBytes }` (an accelerometer and a gyroscope saved apart, merged in the worker). */
  process: (id, name, input, columnMap, settings, calibration) =>
    ({ id, kind: 'process', name, ...input, columnMap: columnMap ?? null, settings: settings ?? null, calibration: calibration ?? null }),
  /** The default and indoor settings, the settings' schema, the step layout and the core's version. */
  defaults: () => ({ kind: 'defaults' }),
  /** Whether `settings` are valid (the reply's message names the setting that is not). */
  checkSettings: (settings) => ({ kind: 'check-settings', settings }),
  /** An export of the recording on show: `csv`, `steps-csv`, `geojson`. */
  export: (format) => ({ kind: 'export', format }),
  /** Per-step errors of the recording on show against footprints (gdins files). */
  truth: (files) => ({ kind: 'truth', files }),
  /** The IUP system on the recording on show. */
  iup: (plan, particleSettings, seed) => ({ kind: 'iup', plan, particleSettings: particleSettings ?? null, seed }),
  /** A simulated trial of a scene. */
  simulate: (name, sceneText, seed) => ({ kind: 'simulate', name, sceneText, seed }),
  /** Calibrate a session: a recording (`bytes`, `columnMap`) or a simulated one (`simulatedSeed`). */
  calibrate: (session) => ({ kind: 'calibrate', ...session }),
});

/** What the worker answers. Typed arrays in a reply are transferred, not copied. */
export const reply = Object.freeze({
  progress: (id, phase, done, total) => ({ id, type: 'progress', phase, done, total }),
  /** A tracked recording: `fields` holds its flat arrays (layouts in docs/API.md), summary and report. */
  result: (id, fields) => ({ id, type: 'result', ...fields }),
  /** The columns could not be recognised: the page asks which is which. */
  needsColumns: (id, name, header, reason) => ({ id, type: 'needs-columns', name, header, reason }),
  error: (id, message, name) => ({ id, type: 'error', message, ...(name === undefined ? {} : { name }) }),
  defaults: (id, fields) => ({ id, type: 'defaults', ...fields }),
  settingsOk: (id) => ({ id, type: 'settings-ok' }),
  settingsError: (id, message) => ({ id, type: 'settings-error', message }),
  // The export's text, or a Blob of it (a streamed recording's CSV).
  export: (id, text) => ({ id, type: 'export', text }),
  iupResult: (id, fields) => ({ id, type: 'iup-result', ...fields }),
  truthResult: (id, errors) => ({ id, type: 'truth-result', errors }),
  simResult: (id, fields) => ({ id, type: 'sim-result', ...fields }),
  simError: (id, name, message) => ({ id, type: 'sim-error', name, message }),
  calResult: (id, fields) => ({ id, type: 'cal-result', ...fields }),
  calError: (id, name, message) => ({ id, type: 'cal-error', name, message }),
});

/** The message of anything thrown, for an error reply. */
export const messageOf = (e) => e?.message ?? String(e);

/**
 * The layout of a flat step array from the core's field names (wasm `stepFields()`): `stride` values a step,
 * and the index of each field by name (`x_m`, `y_m`, `length_m`, `time_s`, ...).
 */
export function stepLayout(fields) {
  return Object.freeze({ stride: fields.length, ...Object.fromEntries(fields.map((n, i) => [n, i])) });
}

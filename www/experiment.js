// The experiment file: one JSON document that reopens a piece of work (docs/EXPERIMENT.md): the recording
// (embedded when small, else referenced by name, size and SHA-256), its column map, the settings, the
// calibration, the floor plan and the results, to compare with when it is reopened.

export const FORMAT = 'footpath-experiment';
export const VERSION = 1;
/** Recordings up to this size are embedded, so the file reopens on its own. */
export const EMBED_MAX_BYTES = 8 * 1024 * 1024;

/** Hex SHA-256 of bytes (Web Crypto; the page is served from 127.0.0.1 or https, a secure context). */
export async function sha256(bytes) {
  const digest = await crypto.subtle.digest('SHA-256', bytes);
  return [...new Uint8Array(digest)].map((b) => b.toString(16).padStart(2, '0')).join('');
}

function toBase64(bytes) {
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

function fromBase64(text) {
  const s = atob(text);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

/** The recording's entry: name, size, hash, column map, and its content when small (UTF-8 text or base64). */
export async function recordingEntry(name, bytes, columnMap) {
  const entry = { name, bytes: bytes.length, sha256: await sha256(bytes), column_map: columnMap ?? null };
  if (bytes.length <= EMBED_MAX_BYTES) {
    try {
      entry.text = new TextDecoder('utf-8', { fatal: true }).decode(bytes);
      if (entry.text.includes('\u0000')) throw new Error('binary');
    } catch {
      delete entry.text;
      entry.base64 = toBase64(bytes);
    }
  }
  return entry;
}

/** The embedded recording's bytes, or null when it is only referenced. */
export function embeddedBytes(recording) {
  if (typeof recording.text === 'string') return new TextEncoder().encode(recording.text);
  if (typeof recording.base64 === 'string') return fromBase64(recording.base64);
  return null;
}

/** Line and column (1-based) of character `at` in `text`. */
function lineColumn(text, at) {
  const before = text.slice(0, at).split('\n');
  return `${before.length}:${before[before.length - 1].length + 1}`;
}

/** Parse and check an experiment file; errors name the file and the field (or line:column for bad JSON). */
export function parseExperiment(fileName, text) {
  let doc;
  try {
    doc = JSON.parse(text);
  } catch (e) {
    const at = /position (\d+)/.exec(e.message);
    const where = /line (\d+) column (\d+)/.exec(e.message);
    const place = where ? `${where[1]}:${where[2]}` : at ? lineColumn(text, Number(at[1])) : '';
    throw new Error(`${fileName}${place ? `:${place}` : ''}: not JSON (${e.message})`);
  }
  const fail = (field, why) => { throw new Error(`${fileName}: ${field}: ${why}`); };
  if (doc === null || typeof doc !== 'object' || Array.isArray(doc)) fail('(top level)', 'expected an object');
  if (doc.format !== FORMAT) fail('format', `expected "${FORMAT}" (this is not a Footpath experiment file)`);
  if (doc.version !== VERSION) fail('version', `expected ${VERSION}, found ${JSON.stringify(doc.version)}`);
  const r = doc.recording;
  if (!r || typeof r !== 'object') fail('recording', 'missing');
  if (typeof r.name !== 'string' || !r.name) fail('recording.name', 'expected the file name');
  if (!Number.isInteger(r.bytes) || r.bytes < 0) fail('recording.bytes', 'expected the size in bytes');
  if (typeof r.sha256 !== 'string' || !/^[0-9a-f]{64}$/.test(r.sha256)) fail('recording.sha256', 'expected 64 hex digits');
  for (const key of ['settings', 'calibration', 'map', 'results']) {
    if (doc[key] !== undefined && doc[key] !== null && (typeof doc[key] !== 'object' || Array.isArray(doc[key]))) fail(key, 'expected an object or null');
  }
  if (doc.map && !Array.isArray(doc.map.walls)) fail('map.walls', 'expected a list of walls');
  return doc;
}

/** Figures kept as results, and compared when the experiment is reopened. */
export function resultFigures(summary, usSummary, iupSummary) {
  const out = {
    imu: { distance_m: summary.distance_m, steps: summary.steps, misclosure_horizontal_m: summary.misclosure.horizontal_m },
  };
  if (usSummary) out.imu_us = { distance_m: usSummary.distance_m, misclosure_horizontal_m: usSummary.misclosure.horizontal_m, ultrasound_steps_used: usSummary.usedSteps };
  if (iupSummary) out.iup = { distance_m: iupSummary.distance_m, steps: iupSummary.steps, all_blocked_steps: iupSummary.all_blocked_steps, map_violations: iupSummary.map_violations };
  return out;
}

/** Differences between saved and recomputed figures ("imu.distance_m: saved 22.805, now 22.811"); 1e-6 relative. */
export function compareFigures(saved, now) {
  const out = [];
  const walk = (a, b, path) => {
    if (a === undefined) return;
    if (b === undefined) { out.push(`${path}: saved, but not computed now`); return; }
    if (typeof a === 'number' && typeof b === 'number') {
      if (Math.abs(a - b) > 1e-6 * Math.max(1, Math.abs(a))) out.push(`${path}: saved ${a}, now ${b}`);
    } else if (a && typeof a === 'object') {
      for (const k of Object.keys(a)) walk(a[k], b?.[k], path ? `${path}.${k}` : k);
    } else if (JSON.stringify(a) !== JSON.stringify(b)) out.push(`${path}: saved ${JSON.stringify(a)}, now ${JSON.stringify(b)}`);
  };
  walk(saved ?? {}, now ?? {}, '');
  return out;
}

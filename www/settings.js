// The "Settings" panel: the stance detector and the filter's noise, with the paper's defaults (from the wasm's
// defaultSettings(), never copied here), units and a help line each. Changes re-process the open recording;
// the settings are kept in browser storage and download or open as JSON.
import { ask } from './protocol.js';
const $ = (id) => document.getElementById(id);
export const SETTINGS_KEY = 'footpath.settings';

// Every setting's label, unit, range and help come from the core's schema (wasm `settingsSchema()`, Rust
// `estimator::schema`), with the defaults: nothing about a setting is written here.
let schema = null; // { groups: [[key, title]], settings: [{ path, label, unit, min, max, choices, help, ... }] }
const infoOf = (group, key) => schema?.settings.find((s) => s.path === `${group}.${key}`);

/** The accepted range of a setting as a person reads it, e.g. "> 0", "0 to 360", "≥ 1". */
function rangeText(info) {
  if (!info) return '';
  const lo = info.min === null || info.min === undefined ? null : `${info.min_exclusive ? '>' : '≥'} ${info.min}`;
  const hi = info.max === null || info.max === undefined ? null : `${info.max_exclusive ? '<' : '≤'} ${info.max}`;
  return [lo, hi].filter(Boolean).join(' and ');
}

let defaults = null;

/** The settings in use: the stored ones, or null for the defaults. */
export function storedSettings() {
  try { const t = localStorage.getItem(SETTINGS_KEY); return t ? JSON.parse(t) : null; } catch { return null; }
}

function field(group, key, value) {
  const info = infoOf(group, key);
  const [label, unit] = [info?.label ?? key, info?.unit ?? ''];
  const range = rangeText(info);
  const help = `${info?.help ?? ''}${range ? ` Range: ${range}.` : ''}`;
  const id = `set-${group}-${key}`;
  const row = document.createElement('div');
  row.className = 'setting';
  const lab = Object.assign(document.createElement('label'), { htmlFor: id, textContent: label });
  let input;
  if (info?.choices?.length) {
    input = document.createElement('select');
    input.append(...info.choices.map((d) => Object.assign(document.createElement('option'), { value: d, textContent: d })));
    input.value = value;
  } else if (typeof value === 'boolean') {
    input = Object.assign(document.createElement('input'), { type: 'checkbox', checked: value });
  } else {
    // Text, not type=number: values like 1e-6 stay readable, and a typo is reported by name instead of dropped.
    // A setting whose default is null (learnt from the walk) is empty for null.
    input = Object.assign(document.createElement('input'), { type: 'text', inputMode: 'decimal', spellcheck: false, value: value === null ? '' : String(value) });
  }
  Object.assign(input, { id });
  input.dataset.group = group;
  input.dataset.key = key;
  const hint = Object.assign(document.createElement('span'), { className: 'help', id: `${id}-help`, textContent: help });
  input.setAttribute('aria-describedby', hint.id);
  const unitEl = Object.assign(document.createElement('span'), { className: 'unit', textContent: unit });
  const def = defaults[group][key];
  const defEl = Object.assign(document.createElement('span'), { className: 'default', textContent: def === null ? 'default: learnt' : `default ${def}` });
  row.append(lab, input, unitEl, defEl, hint);
  return row;
}

/** Show and keep `values` (null: the defaults), as opening an experiment does; the caller has checked them. */
export function useSettings(values) {
  try { if (values) localStorage.setItem(SETTINGS_KEY, JSON.stringify(values)); else localStorage.removeItem(SETTINGS_KEY); } catch { /* kept for this page only */ }
  if (defaults) { render(values ?? defaults); markChanged(); }
}

/** The paper's defaults as the worker gave them (null before the panel is ready). */
export function defaultSettingsValues() { return defaults; }

// The lab switches (docs/LAB.md): each mirrors one on/off setting, and applies at once.
const LAB_SWITCHES = { 'lab-zupt': 'set-ekf-zupt_enabled', 'lab-hdr': 'set-ekf-hdr_enabled', 'lab-level': 'set-ekf-level_enabled' };
const AIDING = ['zupt_enabled', 'hdr_enabled', 'hde_enabled', 'zaru_enabled', 'level_enabled'];

function syncLabSwitches() {
  for (const [lab, field] of Object.entries(LAB_SWITCHES)) {
    const f = $(field);
    if (f && $(lab)) $(lab).checked = f.checked;
  }
}

function render(values) {
  const box = $('settings-fields');
  box.replaceChildren(...Object.keys(defaults).map((group) => {
    const fs = document.createElement('fieldset');
    const title = schema?.groups.find(([g]) => g === group)?.[1] ?? group;
    fs.append(Object.assign(document.createElement('legend'), { textContent: title }));
    for (const key of Object.keys(defaults[group])) fs.append(field(group, key, values?.[group]?.[key] ?? defaults[group][key]));
    return fs;
  }));
  markChanged();
  syncLabSwitches();
}

/** The form's values, and the settings whose text is not a number (the core checks the ranges). */
function read() {
  const out = structuredClone(defaults);
  const bad = [];
  for (const el of $('settings-fields').querySelectorAll('[data-key]')) {
    const { group, key } = el.dataset;
    if (el.type === 'checkbox') out[group][key] = el.checked;
    else if (el.tagName === 'SELECT') out[group][key] = el.value;
    else if (defaults[group][key] === null && el.value.trim() === '') out[group][key] = null;
    else if (el.value.trim() === '' || !Number.isFinite(Number(el.value))) bad.push(`${group}.${key}`);
    else out[group][key] = Number(el.value);
  }
  return { values: out, bad };
}

function markChanged() {
  let changed = 0;
  for (const el of $('settings-fields').querySelectorAll('[data-key]')) {
    const { group, key } = el.dataset;
    const nullable = defaults[group][key] === null;
    const v = el.type === 'checkbox' ? el.checked : el.tagName === 'SELECT' ? el.value
      : nullable && el.value.trim() === '' ? null : Number(el.value);
    const differs = v !== defaults[group][key];
    el.closest('.setting').classList.toggle('changed', differs);
    changed += differs;
  }
  $('settings-state').textContent = changed ? `${changed} setting${changed > 1 ? 's' : ''} changed from the paper's defaults (marked).` : 'All settings at the paper\'s defaults.';
}

function setStatus(text, isError = false) {
  $('settings-status').textContent = text;
  $('settings-status').classList.toggle('error', isError);
}

/**
 * `request` asks the worker (for the defaults and to check settings), `download` saves a file, `reprocess(settings)`
 * runs the open recording again and resolves to its error message, or null.
 */
export async function initSettings(request, download, reprocess) {
  const reply = await request(ask.defaults());
  defaults = reply.settings;
  schema = reply.schema;
  const indoors = reply.indoors;
  render(storedSettings());
  $('settings-fields').addEventListener('input', () => { markChanged(); syncLabSwitches(); });
  const apply = async (values) => {
    setStatus('Checking and re-processing…');
    const error = await reprocess(values);
    if (error) { setStatus(error, true); return false; }
    try { localStorage.setItem(SETTINGS_KEY, JSON.stringify(values)); } catch { /* kept for this page only */ }
    setStatus('Applied: the recording was processed again with these settings, and they are kept for the next visit.');
    return true;
  };
  const applyForm = () => {
    const { values, bad } = read();
    if (bad.length) { setStatus(`${bad.join(', ')}: not a number`, true); return; }
    markChanged();
    apply(values);
  };
  for (const [lab, field] of Object.entries(LAB_SWITCHES)) {
    $(lab).addEventListener('change', () => { $(field).checked = $(lab).checked; applyForm(); });
  }
  $('lab-strapdown').addEventListener('click', () => {
    for (const key of AIDING) { const f = $(`set-ekf-${key}`); if (f) f.checked = false; }
    syncLabSwitches();
    applyForm();
  });
  $('settings-apply').addEventListener('click', () => {
    const { values, bad } = read();
    if (bad.length) { setStatus(`${bad.join(', ')}: not a number`, true); return; }
    apply(values);
  });
  $('settings-reset').addEventListener('click', async () => {
    render(defaults);
    try { localStorage.removeItem(SETTINGS_KEY); } catch { /* nothing stored */ }
    await reprocess(defaults);
    setStatus('Reset to the paper\'s defaults.');
  });
  $('settings-indoors').addEventListener('click', async () => {
    if (await apply(indoors)) {
      render(indoors);
      setStatus('Applied the indoor preset: HDE on (straight strides near the building\'s dominant directions are pulled onto them), and the gyro bias taken from a still start.');
    }
  });
  $('settings-download').addEventListener('click', () => download('footpath-settings.json', JSON.stringify(read().values, null, 2), 'application/json'));
  $('settings-open').addEventListener('change', async (e) => {
    const f = e.target.files?.[0];
    e.target.value = '';
    if (!f) return;
    let values;
    try { values = JSON.parse(await f.text()); } catch (err) { setStatus(`${f.name}: not JSON (${err.message})`, true); return; }
    if (await apply(values)) render(values);
  });
}

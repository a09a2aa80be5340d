// The "Settings" panel: the stance detector and the filter's noise, with the paper's defaults (from the wasm's
// defaultSettings(), never copied here), units and a help line each. Changes re-process the open recording;
// the settings are kept in browser storage and download or open as JSON.
const $ = (id) => document.getElementById(id);
export const SETTINGS_KEY = 'footpath.settings';

// Label, unit and help per setting (docs: the Rust settings structs). Unit '' = dimensionless.
const HELP = {
  stance: {
    detector: ['Detector', '', 'adaptive: SHOE with a threshold that follows the gait (default, works from slow to fast walking); shoe: SHOE with a fixed threshold; paper: the three fixed conditions of §2.3.'],
    accel_min_mps2: ['|a| lower bound', 'm/s²', 'Paper detector (Eq. 9): in stance the specific force is at least this.'],
    accel_max_mps2: ['|a| upper bound', 'm/s²', 'Paper detector (Eq. 9): in stance the specific force is at most this.'],
    gyro_max_dps: ['|ω| bound', 'deg/s', 'Paper detector (§2.3): in stance the angular rate stays below this.'],
    proximity_factor: ['Proximity factor', '', 'Paper detector (Eq. 8): the toe/heel range is at most this times the range at rest, when the board has proximity sensors.'],
    proximity_init_s: ['Proximity rest time', 's', 'The range at rest is averaged over this long at the start.'],
    window_s: ['SHOE window', 's', 'Length of the SHOE test window.'],
    shoe_accel_std_mps2: ['SHOE accel noise σ', 'm/s²', '1-sigma accelerometer noise that weights the specific-force term.'],
    shoe_gyro_std_dps: ['SHOE gyro noise σ', 'deg/s', '1-sigma gyroscope noise that weights the angular-rate term.'],
    shoe_threshold: ['SHOE threshold γ', '', 'Fixed threshold on the SHOE statistic T (shoe detector).'],
    adaptive_fraction: ['Adaptive fraction', '', 'Adaptive detector: the threshold sits this far from the stance floor to the swing peak of log10 T (0 to 1).'],
    adaptive_memory_s: ['Adaptive memory', 's', 'How long the floor and peak trackers remember (about two strides).'],
    adaptive_min_threshold: ['Adaptive lowest γ', '', 'The adaptive threshold never goes below this, so quiet standing stays stance.'],
    adaptive_max_threshold: ['Adaptive highest γ', '', 'The adaptive threshold never goes above this, so a swing is never stance.'],
    adaptive_rest_s: ['Rest', 's', 'Adaptive detector: a stance longer than this is a rest; when it ends the floor is learnt again from the gait (0 = never).'],
    min_stance_s: ['Shortest stance', 's', 'Stance runs shorter than this are dropped as noise.'],
    min_swing_s: ['Shortest swing', 's', 'Swings shorter than this between two stances are flicker and become stance.'],
  },
  ekf: {
    gyro_noise_std_radps: ['Gyro noise σ', 'rad/s', '§2.4: gyroscope white noise, 1-sigma per sample.'],
    accel_noise_std_mps2: ['Accel noise σ', 'm/s²', '§2.4: accelerometer white noise, 1-sigma per sample.'],
    accel_scale_error_std: ['Accel calibration error σ', 'fraction', '§2.4: residual accelerometer calibration error (0.265 %).'],
    gyro_scale_error_std: ['Gyro calibration error σ', 'fraction', '§2.4: residual gyroscope calibration error (1 %).'],
    gyro_bias_walk_std: ['Gyro bias walk σ', 'rad/s/√s', 'Random walk of the gyro bias (not in the paper).'],
    accel_bias_walk_std: ['Accel bias walk σ', 'm/s²/√s', 'Random walk of the accelerometer bias (not in the paper).'],
    zupt_velocity_var_m2ps2: ['ZUPT noise (variance)', '(m/s)²', '§2.4: R of the zero-velocity update, per axis (R = 0.01 I).'],
    hdr_enabled: ['HDR on', '', 'Heuristic drift reduction (Eq. 7): nearly equal headings of successive footsteps are taken as drift.'],
    hdr_threshold_deg: ['HDR threshold', 'deg', 'Eq. 7: a heading change up to this between footsteps counts as drift.'],
    hdr_yaw_var_rad2: ['HDR noise (variance)', 'rad²', '§2.4: R of the HDR update (the fourth diagonal of R = 0.01 I).'],
    hde_enabled: ['HDE on', '', 'Not in the paper, off by default: Heuristic Drift Elimination. Straight strides close to a building\'s dominant directions (corridors 90° apart) are pulled onto them. For walks in buildings.'],
    hde_spacing_deg: ['HDE grid spacing', 'deg', 'The dominant directions repeat every this (90: a rectangular grid of corridors).'],
    hde_base_deg: ['HDE grid direction', 'deg', 'One dominant direction in the track\'s frame (x = 0°, counter-clockwise). Empty: learnt from the first straight strides.'],
    hde_learn_strides: ['HDE strides learnt', 'strides', 'Straight strides averaged for the grid direction when it is left empty.'],
    hde_threshold_deg: ['HDE threshold', 'deg', 'A straight stride within this of a dominant direction is taken to follow it.'],
    hde_straight_deg: ['HDE straight', 'deg', 'A stride is straight when its direction is within this of the previous stride\'s.'],
    hde_min_stride_m: ['HDE shortest stride', 'm', 'Shorter strides (shuffling, turning on the spot) are neither straight nor used.'],
    hde_yaw_var_rad2: ['HDE noise (variance)', 'rad²', 'R of the HDE heading update.'],
    level_enabled: ['Level floor on', '', 'Not in the paper: a stance within the level threshold of the floor height is held at that height (HDR\'s rule, for height). Turn off on ramps.'],
    level_threshold_m: ['Level threshold', 'm', 'A footstep further than this from the floor height is a stair or a slope and sets the new floor.'],
    level_height_var_m2: ['Level noise (variance)', 'm²', 'R of the level-floor update for one stance sample (scaled like the ZUPT\'s).'],
    init_tilt_std_deg: ['Initial tilt σ', 'deg', 'Uncertainty of roll and pitch from gravity at rest.'],
    init_yaw_std_deg: ['Initial yaw σ', 'deg', 'Uncertainty of the starting heading (the start defines it, so small).'],
    init_gyro_bias_std_dps: ['Initial gyro bias σ', 'deg/s', 'Tight by default: looser priors let stance motion leak into the bias.'],
    init_accel_bias_std_mps2: ['Initial accel bias σ', 'm/s²', 'Uncertainty of the accelerometer bias at the start.'],
    init_velocity_std_mps: ['Initial velocity σ', 'm/s', 'Uncertainty of the velocity at the start.'],
    init_duration_s: ['Initial rest', 's', 'Time at the start averaged for the initial attitude.'],
    init_gyro_bias_from_rest: ['Gyro bias from rest', '', 'Take the initial gyro bias from the rest at the start, when the start is still (below).'],
    init_still_gyro_std_dps: ['Still start', 'deg/s', 'The start counts as still when each gyro axis scatters by at most this (1-sigma). Set it just above your gyro\'s noise at rest (an ITG-3200 scatters by about 0.3 deg/s).'],
    init_rest_gyro_max_dps: ['Rest: |ω| bound', 'deg/s', 'The start counts as at rest (and sets the initial attitude) while |ω| stays below this (the paper\'s 20 deg/s).'],
    init_rest_accel_tolerance: ['Rest: |a| tolerance', 'fraction', '... and while the mean |a| is within this fraction of gravity (0.05 = 5 %).'],
    zaru_enabled: ['ZARU on', '', 'Not in the paper, off by default: zero angular rate update. In stance the gyro reads its own bias, which the filter then estimates.'],
    zaru_rate_var_rad2ps2: ['ZARU noise (variance)', '(rad/s)²', 'R of the ZARU for one stance sample (scaled like the ZUPT\'s); it includes the foot\'s own roll in stance.'],
    covariance_window_samples: ['Covariance window', 'samples', 'Samples between covariance propagations when no update comes (a speed setting; 1 = every sample).'],
    zupt_max_rate_hz: ['Highest ZUPT rate', 'Hz', 'A speed setting: above it every n-th stance sample carries the ZUPT with R/n (0 = every sample, as in the paper).'],
    max_dt_s: ['Longest step', 's', 'Gaps in the data up to this are bridged, the lost samples interpolated; longer ones are capped to it.'],
    gravity_mps2: ['Gravity', 'm/s²', 'Local gravity magnitude.'],
  },
};
const GROUPS = { stance: 'Stance detection (§2.3)', ekf: 'Filter: noise, updates and start (§2.2–2.4)' };
const DETECTORS = ['adaptive', 'shoe', 'paper'];

let defaults = null;

/** The settings in use: the stored ones, or null for the defaults. */
export function storedSettings() {
  try { const t = localStorage.getItem(SETTINGS_KEY); return t ? JSON.parse(t) : null; } catch { return null; }
}

function field(group, key, value) {
  const [label, unit, help] = HELP[group]?.[key] ?? [key, '', ''];
  const id = `set-${group}-${key}`;
  const row = document.createElement('div');
  row.className = 'setting';
  const lab = Object.assign(document.createElement('label'), { htmlFor: id, textContent: label });
  let input;
  if (key === 'detector') {
    input = document.createElement('select');
    input.append(...DETECTORS.map((d) => Object.assign(document.createElement('option'), { value: d, textContent: d })));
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

function render(values) {
  const box = $('settings-fields');
  box.replaceChildren(...Object.keys(defaults).map((group) => {
    const fs = document.createElement('fieldset');
    fs.append(Object.assign(document.createElement('legend'), { textContent: GROUPS[group] ?? group }));
    for (const key of Object.keys(defaults[group])) fs.append(field(group, key, values?.[group]?.[key] ?? defaults[group][key]));
    return fs;
  }));
  markChanged();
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
  const reply = await request({ kind: 'defaults' });
  defaults = reply.settings;
  const indoors = reply.indoors;
  render(storedSettings());
  $('settings-fields').addEventListener('input', markChanged);
  const apply = async (values) => {
    setStatus('Checking and re-processing…');
    const error = await reprocess(values);
    if (error) { setStatus(error, true); return false; }
    try { localStorage.setItem(SETTINGS_KEY, JSON.stringify(values)); } catch { /* kept for this page only */ }
    setStatus('Applied: the recording was processed again with these settings, and they are kept for the next visit.');
    return true;
  };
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

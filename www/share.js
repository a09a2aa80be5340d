// "Share this view": the settings that differ from the defaults, the tab on show and the simulated walk (scene,
// seed, IMU) go into the page's address (#view=…), so a link opens the same view on any machine, and offline
// once the page has been visited. boot.js applies the settings before the demo is processed; this module opens
// the tab and re-runs the simulation.
const $ = (id) => document.getElementById(id);

/** The view in the address, or null. */
export function viewFromHash(hash = location.hash) {
  const m = /^#view=(.*)$/.exec(hash);
  if (!m) return null;
  try { return JSON.parse(decodeURIComponent(m[1])); } catch { return null; }
}

/**
 * A shared view's settings become the settings in use: stored where settings.js reads them. Called by boot.js
 * and by app.js before either reads the settings (whichever module runs first on a first visit), and once per
 * page load: the address then names only the tab (restore() below).
 */
export function adoptViewSettings() {
  if (adoptViewSettings.done) return;
  adoptViewSettings.done = true;
  const view = viewFromHash();
  if (!view?.settings) return;
  try { localStorage.setItem('footpath.settings', JSON.stringify(view.settings)); } catch { /* storage off: defaults */ }
}

/** Settings in `values` that differ from `defaults`, by group (an empty object when none does). */
function changed(values, defaults) {
  const out = {};
  for (const [group, fields] of Object.entries(values ?? {})) {
    for (const [key, v] of Object.entries(fields ?? {})) {
      if (JSON.stringify(v) !== JSON.stringify(defaults?.[group]?.[key])) (out[group] ??= {})[key] = v;
    }
  }
  return out;
}

// Links made before the page had tabs named the panel worked in last: the tab that holds it.
const TAB_OF_PANEL = { simulate: 'simulate', calibrate: 'calibrate', live: 'live', 'map-editor': 'plan', truth: 'truth', recordings: 'compare', settings: 'track' };

/**
 * Wire the button. `settingsInUse()` and `defaults()` give the settings; `simulated()` the last simulated walk's
 * `{ scene, seed, imu }` or null; `tab()` the tab on show and `showTab(name, options)` opens one (tabs.js).
 * Returns `restore()`, to call once the first recording is processed.
 */
export function initShare({ settingsInUse, defaults, simulated, tab, showTab }) {
  $('share-view').addEventListener('click', async () => {
    const view = { settings: changed(settingsInUse() ?? defaults(), defaults()), tab: tab() };
    const sim = simulated();
    if (sim) view.simulate = sim;
    const url = `${location.origin}${location.pathname}#view=${encodeURIComponent(JSON.stringify(view))}`;
    history.replaceState(null, '', url);
    $('share-url').value = url;
    $('share-url').hidden = false;
    let copied = false;
    try { await navigator.clipboard.writeText(url); copied = true; } catch { /* shown in the field instead */ }
    $('share-status').textContent = copied ? 'Link to this view copied.' : 'Link to this view: copy it from the field.';
  });
  // A link pasted into the address bar of a page already open changes only the hash: load it as a new visit,
  // so its settings are applied as they would be on any other machine.
  window.addEventListener('hashchange', () => { if (viewFromHash()) location.reload(); });
  return function restore() {
    const view = viewFromHash();
    if (!view) return;
    // The address becomes the tab's own, so a reload later keeps what the person has changed since.
    showTab(view.tab ?? TAB_OF_PANEL[view.panel] ?? 'track', { replace: true });
    if (view.simulate) {
      const { scene, seed, imu } = view.simulate;
      if (scene) $('sim-scene').value = scene;
      if (Number.isFinite(seed)) $('sim-seed').value = String(seed);
      if (imu) $('sim-imu').value = imu;
      $('sim-run').click();
    }
  };
}

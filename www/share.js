// "Share this view": the settings that differ from the defaults, the panel worked in last and the simulated walk
// (scene, seed, IMU) go into the page's address (#view=…), so a link opens the same view on any machine, and
// offline once the page has been visited. boot.js applies the settings before the demo is processed; this
// module scrolls to the panel and re-runs the simulation.
const $ = (id) => document.getElementById(id);

/** The view in the address, or null. */
export function viewFromHash(hash = location.hash) {
  const m = /^#view=(.*)$/.exec(hash);
  if (!m) return null;
  try { return JSON.parse(decodeURIComponent(m[1])); } catch { return null; }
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

/** The panel the person worked in last (clicked or focused in): the one a shared link scrolls to. */
let lastPanel = null;
for (const type of ['pointerdown', 'focusin']) {
  document.addEventListener(type, (e) => {
    const panel = e.target instanceof Element ? e.target.closest('section.panel[id]') : null;
    if (panel) lastPanel = panel.id;
  });
}

/**
 * Wire the button. `settingsInUse()` and `defaults()` give the settings; `simulated()` the last simulated walk's
 * `{ scene, seed, imu }` or null. Returns `restore()`, to call once the first recording is processed.
 */
export function initShare({ settingsInUse, defaults, simulated }) {
  $('share-view').addEventListener('click', async () => {
    const view = { settings: changed(settingsInUse() ?? defaults(), defaults()) };
    const panel = lastPanel;
    if (panel) view.panel = panel;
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
  return function restore() {
    const view = viewFromHash();
    if (!view) return;
    if (view.simulate) {
      const { scene, seed, imu } = view.simulate;
      if (scene) $('sim-scene').value = scene;
      if (Number.isFinite(seed)) $('sim-seed').value = String(seed);
      if (imu) $('sim-imu').value = imu;
      $('sim-run').click();
    }
    if (view.panel) $(view.panel)?.scrollIntoView();
  };
}

// The page's sections as tabs with their own addresses (#track, #compare, #truth, #calibrate, #simulate,
// #live, #plan): one visible at a time, deep-linkable, the browser's back button going to the last one. Panels
// name the tabs they belong to in `data-tabs`; switching only hides panels, so every panel keeps its state.
// A shared view (`#view=…`, share.js) names its tab inside the view.
export const TABS = ['track', 'compare', 'truth', 'calibrate', 'simulate', 'live', 'plan'];
const DEFAULT = 'track';

let current = DEFAULT;
const listeners = [];

/** The tab named by an address's hash, or null (a `#view=…` hash or an unknown name). */
export function tabFromHash(hash = location.hash) {
  const name = hash.replace(/^#/, '');
  return TABS.includes(name) ? name : null;
}

/** The tab on show. */
export const currentTab = () => current;

/** Call `fn(name)` whenever another tab is shown. */
export function onTab(fn) { listeners.push(fn); }

function apply(name) {
  current = name;
  for (const el of document.querySelectorAll('[data-tabs]')) {
    el.classList.toggle('off-tab', !el.dataset.tabs.split(' ').includes(name));
  }
  for (const a of document.querySelectorAll('nav.tabs a')) {
    if (a.hash === `#${name}`) a.setAttribute('aria-current', 'page'); else a.removeAttribute('aria-current');
  }
  document.body.dataset.tab = name;
  for (const fn of listeners) fn(name);
}

/**
 * Show tab `name`. Its address goes into the history (so Back returns to the tab before), unless `replace`, as
 * for a switch the page makes itself after opening a file.
 */
export function showTab(name, { replace = false } = {}) {
  if (!TABS.includes(name)) return;
  const url = `${location.pathname}${location.search}#${name}`;
  if (location.hash !== `#${name}`) {
    if (replace) history.replaceState(null, '', url); else history.pushState(null, '', url);
  }
  if (name !== current) { apply(name); window.scrollTo(0, 0); }
}

/** Show the tab the address names (the default one without), and follow the address from then on. */
export function initTabs() {
  apply(tabFromHash() ?? DEFAULT);
  // Back, forward, a typed or followed #name: the hash names the tab. The browser has already scrolled to an
  // element of the same id, if any; the tab opens at its top instead.
  window.addEventListener('hashchange', () => {
    const name = tabFromHash();
    if (name && name !== current) { apply(name); window.scrollTo(0, 0); }
  });
  window.addEventListener('popstate', () => {
    const name = tabFromHash() ?? (location.hash.startsWith('#view=') ? current : DEFAULT);
    if (name !== current) { apply(name); window.scrollTo(0, 0); }
  });
  for (const a of document.querySelectorAll('nav.tabs a')) {
    a.addEventListener('click', (e) => {
      if (e.button !== 0 || e.metaKey || e.ctrlKey || e.shiftKey || e.altKey) return; // a new tab or window
      e.preventDefault();
      showTab(a.hash.slice(1));
    });
  }
}

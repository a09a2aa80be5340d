// Offline support. The page's files are cached when the service worker installs; every request then goes to the
// network first (so a new version shows at once) and falls back to the cache when there is no network.
// `npm run build` stamps VERSION with a hash of the files, so a new build replaces the old cache.
const VERSION = 'dev';
const CACHE = `footpath-${VERSION}`;
// Every file the page can load. scripts/build-dist.mjs fails the build when this list and www/ disagree.
const FILES = [
  './',
  'index.html',
  'style.css',
  'trace.js',
  'boot.js',
  'app.js',
  'calibrate.js',
  'live.js',
  'mapedit.js',
  'settings.js',
  'simulate.js',
  'experiment.js',
  'ui.js',
  'worker.js',
  'protocol.js',
  'state.js',
  'share.js',
  'tabs.js',
  'pkg/footpath_core.js',
  'pkg/footpath_core_bg.wasm',
  'pkg/footpath.js',
  'pkg/footpath_bg.wasm',
  'vendor/uPlot.esm.js',
  'vendor/uPlot.min.css',
  'vendor/uPlot-LICENSE.txt',
  'demo/short_walk.csv',
  'demo/short_walk.plan.json',
  'scenes/type1-gait-lab.json',
  'scenes/type2-rooms.json',
];

self.addEventListener('install', (event) => {
  event.waitUntil(caches.open(CACHE).then((cache) => cache.addAll(FILES)).then(() => self.skipWaiting()));
});

self.addEventListener('activate', (event) => {
  event.waitUntil((async () => {
    for (const key of await caches.keys()) if (key.startsWith('footpath-') && key !== CACHE) await caches.delete(key);
    await self.clients.claim();
  })());
});

self.addEventListener('fetch', (event) => {
  const request = event.request;
  if (request.method !== 'GET' || new URL(request.url).origin !== self.location.origin) return;
  event.respondWith((async () => {
    const cache = await caches.open(CACHE);
    try {
      const response = await fetch(request);
      if (response.ok) await cache.put(request, response.clone());
      return response;
    } catch (error) {
      const cached = await cache.match(request, { ignoreSearch: true });
      if (cached) return cached;
      if (request.mode === 'navigate') return (await cache.match('./')) ?? Response.error();
      throw error;
    }
  })());
});

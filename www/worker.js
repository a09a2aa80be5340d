// Processing runs here, off the main thread: import, track, and hand back flat typed arrays.
import init, { importCsv, readHeader, detectColumnMap } from './pkg/footpath.js';

const ready = init({ module_or_path: new URL('./pkg/footpath_bg.wasm', import.meta.url) });

self.onmessage = async (event) => {
  const { id, name, bytes, columnMap, settings } = event.data;
  try {
    await ready;
    const data = new Uint8Array(bytes);
    let header = [];
    try { header = readHeader(name, data); } catch { /* reported by importCsv below */ }
    let map = columnMap ?? null;
    if (!map) {
      try { map = detectColumnMap(name, data); } catch (e) {
        self.postMessage({ id, type: 'needs-columns', name, header, reason: e.message });
        return;
      }
    }
    const rec = importCsv(name, data, map);
    const report = rec.report();
    const t = rec.track(settings ?? null, undefined);
    const result = {
      id, type: 'result', name, header, columnMap: map, report,
      summary: t.summary(),
      time: t.timeS(), positions: t.positionsM(), stance: t.stance(),
      statistic: t.stanceStatistic(), threshold: t.stanceThreshold(), steps: t.steps(),
      trajectoryCsv: t.toCsv(), stepsCsv: t.stepsCsv(),
    };
    rec.free();
    t.free();
    const transfer = [result.time, result.positions, result.stance, result.statistic, result.threshold, result.steps]
      .map((a) => a.buffer);
    self.postMessage(result, transfer);
  } catch (e) {
    self.postMessage({ id, type: 'error', name, message: e?.message ?? String(e) });
  }
};
